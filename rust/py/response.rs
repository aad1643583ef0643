//! Wrappers of `encoding`, `response` and `segment`.

use ndarray::{Axis, Slice};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;

use super::bank::PyPrimitiveBank;
use super::convert::response_config;
use super::{detached, errors::to_pyerr, in_parts};
use crate::encoding::{self, GradientStream};
use crate::memory;
use crate::response::{self, ResponseConfig};
use crate::segment as segmentation;

type Vector<'py, T> = Bound<'py, PyArray1<T>>;
type Matrix<'py> = Bound<'py, PyArray2<f64>>;

/// `encode(trajectory, min_step) -> (T - 1, d) gradients`.
#[pyfunction]
fn encode<'py>(
    py: Python<'py>,
    trajectory: PyReadonlyArray2<'py, f64>,
    min_step: f64,
) -> PyResult<Matrix<'py>> {
    let gradients = encoding::encode(trajectory.as_array(), min_step).map_err(to_pyerr)?;
    Ok(gradients.into_pyarray(py))
}

/// The trajectory encoded into owned Rust data (so the GIL can be released) and the config.
fn owned_inputs(
    trajectory: &PyReadonlyArray2<'_, f64>,
    min_step: f64,
    kernel: &str,
    threads: usize,
) -> PyResult<(GradientStream, ResponseConfig)> {
    let config = response_config(kernel, threads)?;
    let stream = GradientStream::encode_on(trajectory.as_array(), min_step, config.threads())
        .map_err(to_pyerr)?;
    Ok((stream, config))
}

/// `best_response(trajectory, bank, min_step, kernel, threads) -> (Q, L)`.
#[pyfunction]
fn best_response<'py>(
    py: Python<'py>,
    trajectory: PyReadonlyArray2<'py, f64>,
    bank: &Bound<'py, PyPrimitiveBank>,
    min_step: f64,
    kernel: &str,
    threads: usize,
) -> PyResult<(Vector<'py, i64>, Vector<'py, f64>)> {
    let (stream, config) = owned_inputs(&trajectory, min_step, kernel, threads)?;
    let bank = &bank.get().bank;
    let n = stream.len();
    let mut best = memory::filled("Q (one per frame)", &[n], -1_i64).map_err(to_pyerr)?;
    let mut response = memory::filled("L (one per frame)", &[n], 0.0).map_err(to_pyerr)?;
    // in parts, so Ctrl-C is seen within a part (the parts' results are the whole call's)
    in_parts(py, n, response::part_length(bank), |start, end| {
        let (q, l) = (&mut best[start..end], &mut response[start..end]);
        response::best_response_part(&stream, bank, &config, start, q, l)
    })?;
    Ok((best.into_pyarray(py), response.into_pyarray(py)))
}

/// `responses(trajectory, bank, min_step, kernel, threads) -> (R, Q, L)`.
#[pyfunction]
fn responses<'py>(
    py: Python<'py>,
    trajectory: PyReadonlyArray2<'py, f64>,
    bank: &Bound<'py, PyPrimitiveBank>,
    min_step: f64,
    kernel: &str,
    threads: usize,
) -> PyResult<(Matrix<'py>, Vector<'py, i64>, Vector<'py, f64>)> {
    let (stream, config) = owned_inputs(&trajectory, min_step, kernel, threads)?;
    let bank = &bank.get().bank;
    let n = stream.len();
    let what = "responses (descriptions x frames)";
    let mut matrix = memory::zeros(what, (bank.len(), n)).map_err(to_pyerr)?;
    let mut best = memory::filled("Q (one per frame)", &[n], -1_i64).map_err(to_pyerr)?;
    let mut response = memory::filled("L (one per frame)", &[n], 0.0).map_err(to_pyerr)?;
    in_parts(py, n, response::part_length(bank), |start, end| {
        let columns = matrix.slice_axis_mut(Axis(1), Slice::from(start..end));
        let (q, l) = (&mut best[start..end], &mut response[start..end]);
        response::responses_part(&stream, bank, &config, start, columns, q, l)
    })?;
    Ok((
        matrix.into_pyarray(py),
        best.into_pyarray(py),
        response.into_pyarray(py),
    ))
}

/// `segment(Q, L, threshold) -> (start, end, index, weight, valid)` as int64/float64/bool.
#[pyfunction]
#[allow(clippy::type_complexity)] // five parallel columns, named in the stub
fn segment<'py>(
    py: Python<'py>,
    best: PyReadonlyArray1<'py, i64>,
    response: PyReadonlyArray1<'py, f64>,
    threshold: f64,
) -> PyResult<(
    Vector<'py, i64>,
    Vector<'py, i64>,
    Vector<'py, i64>,
    Vector<'py, f64>,
    Vector<'py, bool>,
)> {
    let best = best.as_array().to_vec();
    let response = response.as_array().to_vec();
    let s = detached(py, move || {
        segmentation::segment(&best, &response, threshold)
    })?;
    let column = |f: fn(&segmentation::Segment) -> usize| -> Vec<i64> {
        s.segments
            .iter()
            .map(|x| i64::try_from(f(x)).unwrap_or(i64::MAX))
            .collect()
    };
    Ok((
        column(|x| x.start).into_pyarray(py),
        column(|x| x.end).into_pyarray(py),
        column(|x| x.index).into_pyarray(py),
        s.segments
            .iter()
            .map(|x| x.weight)
            .collect::<Vec<_>>()
            .into_pyarray(py),
        s.valid.clone().into_pyarray(py),
    ))
}

/// `instruction_sets() -> list[str]`: the sets this CPU runs, as `kernel="fast-<set>"`
/// names them, narrowest first.
#[pyfunction]
fn instruction_sets() -> Vec<&'static str> {
    response::InstructionSet::FORCED
        .into_iter()
        .filter(|s| s.is_available())
        .map(response::InstructionSet::name)
        .collect()
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(instruction_sets, m)?)?;
    m.add_function(wrap_pyfunction!(encode, m)?)?;
    m.add_function(wrap_pyfunction!(best_response, m)?)?;
    m.add_function(wrap_pyfunction!(responses, m)?)?;
    m.add_function(wrap_pyfunction!(segment, m)?)?;
    Ok(())
}

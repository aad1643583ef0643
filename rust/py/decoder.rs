//! Wrapper of `decoder`: a reusable model of a primitive set and its decoding of a stream.

use numpy::{IntoPyArray, PyArray1, PyArray2, PyReadonlyArray2};
use pyo3::prelude::*;

use super::bank::PyPrimitiveBank;
use super::{errors::to_pyerr, interruptible};
use crate::decoder::{decode_with_stop, steps, DecoderConfig, Model};
use crate::response::{InstructionSet, Kernel};

pub(super) type Vector<'py, T> = Bound<'py, PyArray1<T>>;
pub(super) type Matrix<'py> = Bound<'py, PyArray2<f64>>;

/// The segments as columns: description, first and last gradient, cost, confidence, turns.
pub(super) type Table<'py> = (
    Vector<'py, i64>,
    Vector<'py, i64>,
    Vector<'py, i64>,
    Vector<'py, f64>,
    Vector<'py, f64>,
    Vector<'py, f64>,
);

/// The runs as columns: first and last frame, jitter, floor.
type Runs<'py> = (
    Vector<'py, i64>,
    Vector<'py, i64>,
    Vector<'py, f64>,
    Vector<'py, f64>,
);

pub(super) fn to_i64(v: usize) -> i64 {
    i64::try_from(v).unwrap_or(i64::MAX)
}

/// `DecoderModel(bank, groups, kappa, segment_cost, warp_cost, max_stays, max_skip,
/// sample_step, tempo_range, lap, smoothing_frames, floor_sigmas, rest_radius, *,
/// kernel="fast")`: built once per set and config from the set's `PrimitiveBank`. `kernel` is
/// parsed as the response's (`convert::response_config`): its instruction set is the Viterbi
/// step's ("direct": scalar).
#[pyclass(name = "DecoderModel", module = "primimit._core", frozen)]
pub(super) struct PyDecoderModel {
    pub(super) model: Model,
}

#[pymethods]
impl PyDecoderModel {
    #[new]
    #[pyo3(signature = (bank, groups, kappa, segment_cost, warp_cost, max_stays, max_skip,
        sample_step, tempo_range, lap, smoothing_frames, floor_sigmas, rest_radius, *,
        kernel="fast"))]
    #[allow(clippy::too_many_arguments)] // the config's fields, one each
    fn new(
        bank: &Bound<'_, PyPrimitiveBank>,
        groups: Vec<usize>,
        kappa: f64,
        segment_cost: f64,
        warp_cost: f64,
        max_stays: usize,
        max_skip: usize,
        sample_step: f64,
        tempo_range: (f64, f64),
        lap: f64,
        smoothing_frames: f64,
        floor_sigmas: f64,
        rest_radius: f64,
        kernel: &str,
    ) -> PyResult<Self> {
        let forced = super::convert::response_config(kernel, 0)?;
        let instruction_set = match forced.kernel() {
            Kernel::Direct => InstructionSet::Scalar,
            Kernel::Fast => forced.instruction_set(),
        };
        let config = DecoderConfig::new(
            kappa,
            segment_cost,
            warp_cost,
            max_stays,
            max_skip,
            sample_step,
            tempo_range,
            lap,
            smoothing_frames,
            floor_sigmas,
            rest_radius,
        )
        .map_err(to_pyerr)?;
        let model = Model::new(&bank.get().views(), &groups, &config).map_err(to_pyerr)?;
        // response_config admitted only instruction sets this CPU runs
        let model = model.with_instruction_set(instruction_set).ok_or_else(|| {
            pyo3::exceptions::PyRuntimeError::new_err("instruction set not available")
        })?;
        Ok(Self { model })
    }

    /// Per modelled copy (a description at one tempo): its description, tempo, whether it
    /// is cyclic, and its states per lap (or chain).
    fn descriptions(&self) -> (Vec<usize>, Vec<f64>, Vec<bool>, Vec<usize>) {
        let d = self.model.descriptions();
        (
            d.iter().map(|m| m.description).collect(),
            d.iter().map(|m| m.tempo).collect(),
            d.iter().map(|m| m.cyclic).collect(),
            d.iter().map(|m| m.lap_states).collect(),
        )
    }

    /// The number of states.
    fn n_states(&self) -> usize {
        self.model.n_states()
    }

    /// `prepared(trajectory, extent=None) -> (gradients (m, d), weights (m,), frame (m,),
    /// positions (m, d), rest radius)`: the samples the decoder reads, for tests.
    #[pyo3(signature = (trajectory, extent=None))]
    #[allow(clippy::type_complexity)] // the sampled stream's fields, named in the stub
    fn prepared<'py>(
        &self,
        py: Python<'py>,
        trajectory: PyReadonlyArray2<'py, f64>,
        extent: Option<f64>,
    ) -> PyResult<(
        Matrix<'py>,
        Vector<'py, f64>,
        Vector<'py, i64>,
        Matrix<'py>,
        f64,
    )> {
        let view = trajectory.as_array();
        let d = view.ncols();
        let s = crate::decoder::prepared(view, &self.model, extent).map_err(to_pyerr)?;
        let rows = s.weights.len();
        let matrix = |v: Vec<f64>| {
            ndarray::Array2::from_shape_vec((rows, d), v)
                .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))
        };
        let (g, x) = (matrix(s.gradients)?, matrix(s.positions)?);
        let frame: Vec<i64> = s.frame.into_iter().map(to_i64).collect();
        Ok((
            g.into_pyarray(py),
            s.weights.into_pyarray(py),
            frame.into_pyarray(py),
            x.into_pyarray(py),
            s.radius,
        ))
    }

    /// The state graph, for tests: `(gradients (S, d), energy (S,), chance (S,), entry (S,), exits,
    /// owner (S,), phase (S,), edges, extra)`, edges `(from, to, penalty)` inside chains
    /// (stays included) and across them.
    #[allow(clippy::type_complexity)] // a plain tuple for the oracle test
    fn graph<'py>(
        &self,
        py: Python<'py>,
    ) -> (
        Matrix<'py>,
        Vector<'py, f64>,
        Vector<'py, f64>,
        Vector<'py, f64>,
        Vec<usize>,
        Vec<usize>,
        Vec<usize>,
        Vec<(usize, usize, f64)>,
        Vec<(usize, usize, f64)>,
    ) {
        let g = self.model.graph();
        (
            g.gradients.into_pyarray(py),
            g.energy.into_pyarray(py),
            g.chance.into_pyarray(py),
            g.entry.into_pyarray(py),
            g.exits,
            g.owner,
            g.phase,
            g.edges,
            g.extra,
        )
    }

    /// `decode(trajectory, threads, extent=None) -> (table, positions, phases, idle, runs)`.
    #[allow(clippy::type_complexity)] // plain columns for Python, named in the stub
    #[pyo3(signature = (trajectory, threads, extent=None))]
    fn decode<'py>(
        &self,
        py: Python<'py>,
        trajectory: PyReadonlyArray2<'py, f64>,
        threads: usize,
        extent: Option<f64>,
    ) -> PyResult<(
        Table<'py>,
        Vec<Matrix<'py>>,
        Vector<'py, i64>,
        Vector<'py, bool>,
        Runs<'py>,
    )> {
        let owned = trajectory.as_array().to_owned();
        let d = owned.ncols();
        let model = &self.model;
        let out = interruptible(py, move |stop| {
            decode_with_stop(owned.view(), model, threads, extent, stop)
        })?;
        let n_gradients = out.idle.len();
        let mut phases = vec![-1i64; n_gradients];
        let mut positions = Vec::with_capacity(out.segments.len());
        for s in &out.segments {
            for (k, &p) in s.phases.iter().enumerate() {
                phases[s.first + k] = to_i64(p);
            }
            let rows = s.positions.len() / d.max(1);
            let array = ndarray::Array2::from_shape_vec((rows, d), s.positions.clone())
                .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))?;
            positions.push(array.into_pyarray(py));
        }
        let seg = &out.segments;
        let table = (
            seg.iter()
                .map(|s| to_i64(s.description))
                .collect::<Vec<_>>()
                .into_pyarray(py),
            seg.iter()
                .map(|s| to_i64(s.first))
                .collect::<Vec<_>>()
                .into_pyarray(py),
            seg.iter()
                .map(|s| to_i64(s.last))
                .collect::<Vec<_>>()
                .into_pyarray(py),
            seg.iter()
                .map(|s| s.cost)
                .collect::<Vec<_>>()
                .into_pyarray(py),
            seg.iter()
                .map(|s| s.confidence)
                .collect::<Vec<_>>()
                .into_pyarray(py),
            seg.iter()
                .map(|s| s.turns)
                .collect::<Vec<_>>()
                .into_pyarray(py),
        );
        let r = &out.runs;
        let runs = (
            r.iter()
                .map(|x| to_i64(x.first_frame))
                .collect::<Vec<_>>()
                .into_pyarray(py),
            r.iter()
                .map(|x| to_i64(x.last_frame))
                .collect::<Vec<_>>()
                .into_pyarray(py),
            r.iter()
                .map(|x| x.jitter)
                .collect::<Vec<_>>()
                .into_pyarray(py),
            r.iter()
                .map(|x| x.floor)
                .collect::<Vec<_>>()
                .into_pyarray(py),
        );
        Ok((
            table,
            positions,
            phases.into_pyarray(py),
            out.idle.into_pyarray(py),
            runs,
        ))
    }
}

/// The config's defaults, in field order.
#[pyfunction]
#[allow(clippy::type_complexity)] // the fields in order, named in the stub
fn decoder_defaults() -> (
    f64,
    f64,
    f64,
    usize,
    usize,
    f64,
    (f64, f64),
    f64,
    f64,
    f64,
    f64,
) {
    let c = DecoderConfig::default();
    (
        c.kappa(),
        c.segment_cost(),
        c.warp_cost(),
        c.max_stays(),
        c.max_skip(),
        c.sample_step(),
        c.tempo_range(),
        c.lap(),
        c.smoothing_frames(),
        c.floor_sigmas(),
        c.rest_radius(),
    )
}

/// `stream_steps(trajectory, smoothing_frames, floor_sigmas) -> (lengths (n - 1,), jitter,
/// floor)`: the decoder's smoothed step lengths and noise floor of one finite stream
/// (trajectory units), for the boundary search of learning.
#[pyfunction]
fn stream_steps<'py>(
    py: Python<'py>,
    trajectory: PyReadonlyArray2<'py, f64>,
    smoothing_frames: f64,
    floor_sigmas: f64,
) -> PyResult<(Vector<'py, f64>, f64, f64)> {
    let d = DecoderConfig::default();
    let config = DecoderConfig::new(
        d.kappa(),
        d.segment_cost(),
        d.warp_cost(),
        d.max_stays(),
        d.max_skip(),
        d.sample_step(),
        d.tempo_range(),
        d.lap(),
        smoothing_frames,
        floor_sigmas,
        d.rest_radius(),
    )
    .map_err(to_pyerr)?;
    let view = trajectory.as_array().to_owned();
    let out = super::detached(py, || steps(view.view(), &config))?;
    Ok((out.lengths.into_pyarray(py), out.jitter, out.floor))
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyDecoderModel>()?;
    m.add_function(wrap_pyfunction!(decoder_defaults, m)?)?;
    m.add_function(wrap_pyfunction!(stream_steps, m)?)?;
    Ok(())
}

//! Wrapper of `matching`.

use numpy::{IntoPyArray, PyArray2, PyReadonlyArray2};
use pyo3::prelude::*;

use super::convert::bank;
use super::{detached, errors::to_pyerr};
use crate::matching::{self, MatchConfig};

/// `match_distances(segments, descriptions, length, band, threads) -> (S, N)` DTW costs.
/// The config is checked first, so a huge `length` is refused before anything is copied.
#[pyfunction]
fn match_distances<'py>(
    py: Python<'py>,
    segments: Vec<PyReadonlyArray2<'py, f64>>,
    descriptions: Vec<PyReadonlyArray2<'py, f64>>,
    length: usize,
    band: Option<usize>,
    threads: usize,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let config = MatchConfig::new(length, band, threads).map_err(to_pyerr)?;
    let bank = bank(&descriptions, None)?;
    let segments: Vec<_> = segments.iter().map(|s| s.as_array().to_owned()).collect();
    let out = detached(py, move || {
        let views: Vec<_> = segments.iter().map(|s| s.view()).collect();
        matching::distance_matrix(&views, &bank, &config)
    })?;
    Ok(out.into_pyarray(py))
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("MATCH_MAX_LENGTH", MatchConfig::MAX_LENGTH)?;
    m.add_function(wrap_pyfunction!(match_distances, m)?)?;
    Ok(())
}

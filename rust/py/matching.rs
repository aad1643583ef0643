//! Wrapper of `matching`.

use numpy::{IntoPyArray, PyArray2, PyArrayMethods};
use pyo3::prelude::*;

use super::bank::PyPrimitiveBank;
use super::{detached, errors::to_pyerr};
use crate::matching::{self, Descriptions, MatchConfig};

/// A set's bank, or the descriptions as a list of arrays.
#[derive(FromPyObject)]
enum DescriptionsArg<'py> {
    Bank(Bound<'py, PyPrimitiveBank>),
    Arrays(Vec<Bound<'py, PyArray2<f64>>>),
}

/// `match_distances(segments, descriptions, length, band, threads) -> (S, N)` DTW costs of
/// each segment against each description (`descriptions`: a `PrimitiveBank` or a list of
/// arrays).
///
/// Arrays are copied with `to_owned_array`, which takes no numpy borrow: registering and
/// releasing N borrows cost more than resampling and matching N descriptions at the
/// default length. Copying under the GIL is what makes that safe. The config is checked
/// first, so a huge `length` is refused before anything is copied.
#[pyfunction]
fn match_distances<'py>(
    py: Python<'py>,
    segments: Vec<Bound<'py, PyArray2<f64>>>,
    descriptions: DescriptionsArg<'py>,
    length: usize,
    band: Option<usize>,
    threads: usize,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let config = MatchConfig::new(length, band, threads).map_err(to_pyerr)?;
    let descriptions = match descriptions {
        DescriptionsArg::Bank(bank) => Descriptions::from_views(&bank.get().views()),
        DescriptionsArg::Arrays(arrays) => {
            let owned: Vec<_> = arrays.iter().map(PyArrayMethods::to_owned_array).collect();
            let views: Vec<_> = owned.iter().map(|a| a.view()).collect();
            Descriptions::from_views(&views)
        }
    }
    .map_err(to_pyerr)?;
    let segments: Vec<_> = segments
        .iter()
        .map(PyArrayMethods::to_owned_array)
        .collect();
    let out = detached(py, move || {
        let views: Vec<_> = segments.iter().map(|a| a.view()).collect();
        matching::distance_matrix(&views, &descriptions, &config)
    })?;
    Ok(out.into_pyarray(py))
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("MATCH_MAX_LENGTH", MatchConfig::MAX_LENGTH)?;
    m.add_function(wrap_pyfunction!(match_distances, m)?)?;
    Ok(())
}

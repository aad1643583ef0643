//! numpy <-> Rust conversions and the small parsers of string options.

use numpy::{PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;

use super::errors::ParameterError;
use crate::response::{Kernel, PrimitiveBank, ResponseConfig};

/// Parses `kernel` ("fast" or "direct") and `threads` into a config.
pub(crate) fn response_config(kernel: &str, threads: usize) -> PyResult<ResponseConfig> {
    let kernel = match kernel {
        "fast" => Kernel::Fast,
        "direct" => Kernel::Direct,
        other => {
            return Err(ParameterError::new_err(format!(
                "kernel: expected 'fast' or 'direct', got {other:?}"
            )))
        }
    };
    ResponseConfig::new(kernel, threads).map_err(super::errors::to_pyerr)
}

/// Copies the descriptions (and optional per-description response factors) into an owned,
/// validated bank, so the GIL can be released.
pub(crate) fn bank(
    descriptions: &[PyReadonlyArray2<'_, f64>],
    scales: Option<PyReadonlyArray1<'_, f64>>,
) -> PyResult<PrimitiveBank> {
    let views: Vec<_> = descriptions
        .iter()
        .map(PyReadonlyArray2::as_array)
        .collect();
    let bank = PrimitiveBank::new(&views).map_err(super::errors::to_pyerr)?;
    match scales {
        Some(scales) => bank
            .with_scales(&scales.as_array().to_vec())
            .map_err(super::errors::to_pyerr),
        None => Ok(bank),
    }
}

//! numpy <-> Rust conversions and the small parsers of string options.

use numpy::{PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;

use super::errors::ParameterError;
use crate::response::{InstructionSet, Kernel, PrimitiveBank, ResponseConfig};

/// Parses `kernel` ("fast", "direct", or "fast-<set>" forcing an instruction set) and
/// `threads` into a config.
pub(crate) fn response_config(kernel: &str, threads: usize) -> PyResult<ResponseConfig> {
    let expected = "kernel: expected 'fast', 'direct' or 'fast-<set>' for a set this CPU runs";
    let (name, forced) = match kernel.split_once('-') {
        Some((name, set)) => (name, Some(set)),
        None => (kernel, None),
    };
    let kernel = match (name, forced) {
        ("fast", _) => Kernel::Fast,
        ("direct", None) => Kernel::Direct,
        _ => {
            return Err(ParameterError::new_err(format!(
                "{expected}, got {kernel:?}"
            )))
        }
    };
    let config = ResponseConfig::new(kernel, threads).map_err(super::errors::to_pyerr)?;
    let Some(set) = forced else {
        return Ok(config);
    };
    InstructionSet::FORCED
        .into_iter()
        .find(|s| s.name() == set)
        .and_then(|s| config.with_instruction_set(s))
        .ok_or_else(|| {
            let runs: Vec<&str> = InstructionSet::FORCED
                .into_iter()
                .filter(|s| s.is_available())
                .map(InstructionSet::name)
                .collect();
            ParameterError::new_err(format!(
                "{expected} ({}), got 'fast-{set}'",
                runs.join(", ")
            ))
        })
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

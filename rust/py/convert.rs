//! numpy <-> Rust conversions and the small parsers of string options.

use pyo3::prelude::*;

use super::errors::ParameterError;
use crate::response::{InstructionSet, Kernel, ResponseConfig};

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

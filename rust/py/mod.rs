//! The `primimit._core` extension module: registration, and the one helper that releases
//! the GIL. Conversions live in `convert.rs`, the error map in `errors.rs`, and each core
//! module has one thin wrapper file. No algorithms here.

mod convert;
mod decoder;
mod errors;
mod matching;
mod response;
mod sim;

use pyo3::prelude::*;

use crate::error::Result;

/// Runs `work` with the GIL released and maps a core error to its Python exception.
/// Callers move their inputs into owned Rust data first: while the GIL is released another
/// Python thread may write to a borrowed numpy buffer.
pub(crate) fn detached<T, F>(py: Python<'_>, work: F) -> PyResult<T>
where
    T: Send,
    F: FnOnce() -> Result<T> + Send,
{
    py.detach(work).map_err(errors::to_pyerr)
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    decoder::register(m)?;
    matching::register(m)?;
    response::register(m)?;
    sim::register(m)?;
    Ok(())
}

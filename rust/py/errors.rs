//! The single map from core [`Error`] to Python exceptions (classes defined in
//! `primimit/errors.py`). Exhaustive, with no `_` arm: a new variant forces a decision.

use pyo3::exceptions::{PyKeyboardInterrupt, PyMemoryError};
use pyo3::PyErr;

use crate::error::Error;

pyo3::import_exception!(primimit.errors, ShapeError);
pyo3::import_exception!(primimit.errors, ParameterError);
pyo3::import_exception!(primimit.errors, SimulationError);

/// The Python exception for a core error; the message is the error's `Display`.
pub(crate) fn to_pyerr(error: Error) -> PyErr {
    let message = error.to_string();
    match error {
        Error::Shape { .. } | Error::Empty { .. } => ShapeError::new_err(message),
        Error::InvalidParameter { .. } | Error::NonFinite { .. } => {
            ParameterError::new_err(message)
        }
        Error::SimulationDiverged { .. } => SimulationError::new_err(message),
        // Python's own class for memory that is not there: callers that handle MemoryError
        // already handle this; the message names the buffer and its size
        Error::Allocation { .. } => PyMemoryError::new_err(message),
        // only when a stop was requested for Ctrl-C (`super::interruptible` raises the
        // signal handler's own exception instead, when it has one)
        Error::Interrupted => PyKeyboardInterrupt::new_err(message),
    }
}

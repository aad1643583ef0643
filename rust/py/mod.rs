//! The `primimit._core` extension module: registration, and the helpers that release the
//! GIL (for one call, for a call in parts with a Ctrl-C check between them, for a call on a
//! worker thread that a Ctrl-C stops). Conversions live in `convert.rs`, a set's descriptions
//! converted once in `bank.rs`, the error map in `errors.rs`, and each core module has one
//! thin wrapper file. No algorithms here.

mod bank;
mod convert;
mod decoder;
mod errors;
mod matching;
mod response;
mod sim;
mod sim_options;
mod stream;

use std::sync::{Condvar, Mutex, PoisonError};
use std::time::Duration;

use pyo3::prelude::*;

use crate::error::Result;
use crate::interrupt::Stop;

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

/// Runs `part(start, end)` over `0 .. n` in parts of `len` (> 0), each with the GIL released,
/// and checks for Ctrl-C between parts (a signal handler's exception ends the loop).
pub(crate) fn in_parts<F>(py: Python<'_>, n: usize, len: usize, mut part: F) -> PyResult<()>
where
    F: FnMut(usize, usize) -> Result<()> + Send,
{
    for start in (0..n).step_by(len.max(1)) {
        let end = n.min(start.saturating_add(len));
        detached(py, || part(start, end))?;
        py.check_signals()?;
    }
    Ok(())
}

/// How often [`interruptible`] wakes to check for Ctrl-C while its call runs.
const SIGNAL_POLL: Duration = Duration::from_millis(50);

/// Runs `work` on a worker thread with the GIL released; meanwhile this thread checks for
/// Ctrl-C every [`SIGNAL_POLL`] and, when a signal handler raises, requests `work`'s
/// [`Stop`], waits for it to return and raises the handler's exception. For core calls
/// that cannot be cut into independent parts (a dynamic programme over the whole stream).
pub(crate) fn interruptible<T, F>(py: Python<'_>, work: F) -> PyResult<T>
where
    T: Send,
    F: FnOnce(&Stop) -> Result<T> + Send,
{
    let stop = Stop::new();
    // set (and notified) by the worker when `work` returns; a panic is seen by is_finished
    let finished = (Mutex::new(false), Condvar::new());
    std::thread::scope(|scope| {
        let worker = scope.spawn(|| {
            let out = work(&stop);
            *finished.0.lock().unwrap_or_else(PoisonError::into_inner) = true;
            finished.1.notify_all();
            out
        });
        let mut raised = None;
        loop {
            let done = py.detach(|| {
                let (flag, wake) = (&finished.0, &finished.1);
                let done = flag.lock().unwrap_or_else(PoisonError::into_inner);
                let (done, _) = wake
                    .wait_timeout_while(done, SIGNAL_POLL, |done| !*done)
                    .unwrap_or_else(PoisonError::into_inner);
                *done
            });
            if done || worker.is_finished() {
                break;
            }
            if raised.is_none() {
                if let Err(e) = py.check_signals() {
                    stop.request();
                    raised = Some(e);
                }
            }
        }
        let out = match worker.join() {
            Ok(out) => out,
            Err(panic) => std::panic::resume_unwind(panic),
        };
        match raised {
            Some(e) => Err(e),
            None => out.map_err(errors::to_pyerr),
        }
    })
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    bank::register(m)?;
    decoder::register(m)?;
    matching::register(m)?;
    response::register(m)?;
    sim::register(m)?;
    stream::register(m)?;
    Ok(())
}

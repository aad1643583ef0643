//! Stopping a long core call from another thread: the caller keeps a [`Stop`], hands the
//! call a reference, and [`Stop::request`]s it; the call checks it between pieces of its
//! work and returns [`Error::Interrupted`]. The Python binding requests it on Ctrl-C
//! (`rust/py/mod.rs`); nothing here knows about Python.

use std::sync::atomic::{AtomicBool, Ordering};

use crate::error::{Error, Result};

/// A request to stop, shared by the caller and a running call.
#[derive(Debug, Default)]
pub struct Stop(AtomicBool);

impl Stop {
    /// No stop requested yet.
    #[must_use]
    pub const fn new() -> Self {
        Self(AtomicBool::new(false))
    }

    /// Asks the call holding this to stop at its next check.
    pub fn request(&self) {
        self.0.store(true, Ordering::Relaxed);
    }

    /// Whether a stop has been requested.
    #[must_use]
    pub fn requested(&self) -> bool {
        self.0.load(Ordering::Relaxed)
    }

    /// `Ok` unless a stop has been requested.
    ///
    /// # Errors
    /// [`Error::Interrupted`] once [`Stop::request`] has been called.
    ///
    /// # Examples
    /// ```
    /// use primimit::interrupt::Stop;
    /// let stop = Stop::new();
    /// assert!(stop.check().is_ok());
    /// stop.request();
    /// assert!(stop.check().is_err());
    /// ```
    pub fn check(&self) -> Result<()> {
        if self.requested() {
            Err(Error::Interrupted)
        } else {
            Ok(())
        }
    }
}

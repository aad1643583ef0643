//! primimit's numerical core: the Encoding layer of Jenkins, Matarić and Weber (2000)
//! (unit gradients, the sliding-window response of Eq. 5, segmentation by Eq. 6), the
//! reconstruction of Sec. 5.5 and the simulated torso with impedance control.
//!
//! Everything here builds and tests without Python; the `PyO3` binding lives in `py` behind
//! the `python` feature. Conventions (time on axis 0, pixels vs metres) are in
//! DESIGN.md section 2.

pub mod decoder;
pub mod encoding;
pub mod error;
pub mod interrupt;
pub mod matching;
mod memory;
mod parallel;
pub mod response;
pub mod segment;
pub mod sim;

#[cfg(feature = "python")]
mod py;

pub use error::{Error, Result};

//! The live stream's configuration: how long a decision may wait, and how the stream
//! learns the levels a batch run measures on the whole recording.
//!
//! `docs/live.md` says how each default was chosen and with which command.

use crate::error::{Error, Result};

/// Parameters of a [`super::Stream`]; build with [`StreamConfig::new`] or take
/// [`StreamConfig::default`]. The decoder's own parameters stay in
/// [`super::DecoderConfig`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StreamConfig {
    max_lag_s: f64,
    warmup_s: f64,
    beam: f64,
}

impl Default for StreamConfig {
    fn default() -> Self {
        Self {
            max_lag_s: 1.0,
            warmup_s: 3.0,
            beam: 6.0,
        }
    }
}

impl StreamConfig {
    /// Validates every field.
    ///
    /// - `max_lag_s` in (0, 86400]: the longest a piece of the explanation (a segment, an
    ///   idle run) waits, from its last frame, for every surviving path of the Viterbi
    ///   pass to agree on it; past that the stream commits the best path's pieces that old
    ///   and drops the hypotheses that disagree. A lag longer than the stream gives exactly
    ///   the batch decoder's segments. It is never shorter than the smoothing's look-ahead
    ///   plus one frame (6 frames at the default `smoothing_frames`), the time a frame
    ///   takes to become a gradient.
    /// - `warmup_s` in [0, 600]: when the caller gives no noise floor or no extent, the
    ///   stream holds its first `warmup_s` of finite frames, measures them there (the
    ///   batch's estimators on those frames alone), and then decodes; its first decisions
    ///   wait that long.
    /// - `beam > 0` (infinite allowed): a hypothesis costlier than the pool by more than
    ///   this (frame-cost units) is dropped. Exact Viterbi keeps every state alive (a loop
    ///   entered long ago runs on at a finite cost), so without a beam the survivors
    ///   seldom agree before the lag; infinite keeps the batch's result exactly.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the first field out of range.
    pub fn new(max_lag_s: f64, warmup_s: f64, beam: f64) -> Result<Self> {
        if !(max_lag_s.is_finite() && max_lag_s > 0.0 && max_lag_s <= 86_400.0) {
            return Err(Error::InvalidParameter {
                name: "max_lag_s",
                expected: "a number in (0, 86400]",
                got: max_lag_s,
            });
        }
        if !(warmup_s.is_finite() && (0.0..=600.0).contains(&warmup_s)) {
            return Err(Error::InvalidParameter {
                name: "warmup_s",
                expected: "a number in [0, 600]",
                got: warmup_s,
            });
        }
        if beam.is_nan() || beam <= 0.0 {
            return Err(Error::InvalidParameter {
                name: "beam",
                expected: "a number > 0 (infinite: no beam)",
                got: beam,
            });
        }
        Ok(Self {
            max_lag_s,
            warmup_s,
            beam,
        })
    }

    /// The longest a decision waits, seconds.
    #[must_use]
    pub fn max_lag_s(&self) -> f64 {
        self.max_lag_s
    }

    /// The warm-up that measures the floor and the extent, seconds.
    #[must_use]
    pub fn warmup_s(&self) -> f64 {
        self.warmup_s
    }

    /// The beam, frame-cost units.
    #[must_use]
    pub fn beam(&self) -> f64 {
        self.beam
    }
}

/// `seconds * fps` rounded up to whole frames (at least `at_least`), saturating.
pub(crate) fn frames_of(seconds: f64, fps: f64, at_least: usize) -> usize {
    let frames = (seconds * fps).ceil();
    #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)] // clamped, finite
    let frames = frames.clamp(0.0, 1e15) as usize;
    frames.max(at_least)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_is_valid_and_new_names_the_bad_field() {
        let d = StreamConfig::default();
        assert_eq!(
            StreamConfig::new(d.max_lag_s(), d.warmup_s(), d.beam()).unwrap(),
            d
        );
        let bad = StreamConfig::new(0.0, 1.0, 1.0).unwrap_err();
        assert!(bad.to_string().starts_with("max_lag_s:"));
        let bad = StreamConfig::new(1.0, f64::NAN, 1.0).unwrap_err();
        assert!(bad.to_string().starts_with("warmup_s:"));
        let bad = StreamConfig::new(1.0, 1.0, 0.0).unwrap_err();
        assert!(bad.to_string().starts_with("beam:"));
        assert_eq!(frames_of(1.0, 30.0, 1), 30);
        assert_eq!(frames_of(0.01, 30.0, 1), 1);
        assert_eq!(frames_of(0.0, 30.0, 1), 1);
    }
}

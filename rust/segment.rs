//! Segmentation and validation (Sec. 5.4, Eq. 6).
//!
//! The segments `U` are the maximal runs of equal `Q(t) >= 0` over consecutive window
//! starts (runs of `Q = -1` are not segments). A segment `[start, end]` is in window-start
//! indices; it explains position frames `start ..= end + l_Q`. Its weight is
//! `(1 + end - start) * sum_{t=start}^{end} L(t)`; with `m` the largest weight of the
//! stream, it is valid (in `W`) when `weight > a * m`, `0 < a <= 1`.

use crate::error::{Error, Result};
use crate::memory;

/// One segment of `U`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segment {
    /// First window start.
    pub start: usize,
    /// Last window start (inclusive).
    pub end: usize,
    /// The description `Q` over the run.
    pub index: usize,
    /// Eq. 6: `(1 + end - start) * sum L`.
    pub weight: f64,
}

/// `U` and which of its segments are valid.
#[derive(Debug, Clone, PartialEq)]
pub struct Segmentation {
    /// All segments, ordered by start, disjoint.
    pub segments: Vec<Segment>,
    /// `valid[s]`: segment `s` belongs to `W`.
    pub valid: Vec<bool>,
}

/// Checks the validation threshold `a`: `0 < a <= 1`.
///
/// # Errors
/// [`Error::InvalidParameter`] naming `threshold`.
pub fn check_threshold(threshold: f64) -> Result<()> {
    if threshold > 0.0 && threshold <= 1.0 {
        Ok(())
    } else {
        Err(Error::InvalidParameter {
            name: "threshold",
            expected: "a number in (0, 1]",
            got: threshold,
        })
    }
}

/// The segments `U` of `Q` with their weights.
///
/// # Errors
/// [`Error::Shape`] when `best` and `response` differ in length, [`Error::NonFinite`] for a
/// non-finite `L`, [`Error::InvalidParameter`] for `Q < -1`, [`Error::Allocation`] when
/// the segments do not fit in memory.
pub fn segments(best: &[i64], response: &[f64]) -> Result<Vec<Segment>> {
    if best.len() != response.len() {
        return Err(Error::shape(
            "response",
            format!("the length of best ({})", best.len()),
            &[response.len()],
        ));
    }
    if let Some(frame) = response.iter().position(|x| !x.is_finite()) {
        return Err(Error::NonFinite {
            name: "response",
            frame,
            value: response[frame],
        });
    }
    let mut out = Vec::new();
    let mut t = 0;
    while t < best.len() {
        let q = best[t];
        let start = t;
        let mut sum = 0.0;
        while t < best.len() && best[t] == q {
            sum += response[t];
            t += 1;
        }
        if q < -1 {
            return Err(Error::InvalidParameter {
                name: "best",
                expected: "description indices >= 0, or -1 for none",
                got: q as f64,
            });
        }
        if let Ok(index) = usize::try_from(q) {
            let end = t - 1;
            let segment = Segment {
                start,
                end,
                index,
                weight: (1 + end - start) as f64 * sum,
            };
            // up to one per frame: grown fallibly, as every buffer sized by the input
            memory::push("segments (up to one per frame)", &mut out, segment)?;
        }
    }
    Ok(out)
}

/// `U` and its validation against `threshold * max weight` (Eq. 6).
///
/// # Errors
/// As [`segments`] and [`check_threshold`].
///
/// # Examples
/// ```
/// let best = [0, 0, 0, 1, -1, 1];
/// let response = [2.0, 2.0, 2.0, 1.0, 0.0, 1.0];
/// let s = primimit::segment::segment(&best, &response, 0.5).unwrap();
/// assert_eq!(s.segments.len(), 3);
/// assert_eq!(s.segments[0].weight, 18.0);
/// assert_eq!(s.valid, vec![true, false, false]);
/// ```
pub fn segment(best: &[i64], response: &[f64], threshold: f64) -> Result<Segmentation> {
    check_threshold(threshold)?;
    let segments = segments(best, response)?;
    let max_weight = segments.iter().map(|s| s.weight).fold(0.0, f64::max);
    let mut valid = memory::with_capacity("segment validity", &[segments.len()])?;
    valid.extend(segments.iter().map(|s| s.weight > threshold * max_weight));
    Ok(Segmentation { segments, valid })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn runs_of_none_are_not_segments() {
        let s = segments(&[-1, -1, 2, 2, -1], &[0.0, 0.0, 1.0, 3.0, 0.0]).unwrap();
        assert_eq!(
            s,
            vec![Segment {
                start: 2,
                end: 3,
                index: 2,
                weight: 8.0
            }]
        );
    }

    #[test]
    fn heaviest_segment_is_always_valid() {
        let s = segment(&[0, 1, 1], &[1.0, 1.0, 1.0], 1.0).unwrap();
        assert_eq!(s.valid, vec![false, false]);
        let s = segment(&[0, 1, 1], &[1.0, 1.0, 1.0], 0.999).unwrap();
        assert_eq!(s.valid, vec![false, true]);
    }

    #[test]
    fn bad_input_is_refused() {
        assert!(matches!(
            segment(&[0], &[1.0], 0.0),
            Err(Error::InvalidParameter { .. })
        ));
        assert!(matches!(
            segment(&[0], &[1.0], 1.5),
            Err(Error::InvalidParameter { .. })
        ));
        assert!(matches!(
            segments(&[0, 1], &[1.0]),
            Err(Error::Shape { .. })
        ));
        assert!(matches!(
            segments(&[-2], &[1.0]),
            Err(Error::InvalidParameter { .. })
        ));
        assert!(matches!(
            segments(&[0], &[f64::NAN]),
            Err(Error::NonFinite { .. })
        ));
    }
}

//! The response of a long stream in parts, so that a caller can do something between them
//! (the Python binding checks for Ctrl-C) without changing a single bit of the result.
//!
//! A part is a run of window starts beginning at a multiple of [`BLOCK`]: its blocks are
//! exactly the blocks of a whole-stream call ([`super::best_response`], [`super::responses`])
//! and every window reads the whole stream, including the frames past the part's end, so
//! the concatenated parts equal the whole-stream call bit for bit, whatever the part
//! lengths.

use ndarray::ArrayViewMut2;

use super::{check_dims, run, PrimitiveBank, ResponseConfig, BLOCK};
use crate::encoding::GradientStream;
use crate::error::{Error, Result};

/// Products of a stream component by a description coefficient in one part: what
/// [`part_length`] divides by a window start's cost. About 25 ms of the fast kernel on one
/// core (1.2e7 frames/s against the benches' 24 descriptions, 1776 products a start), some
/// ten times that for the direct kernel: short for Ctrl-C, long beside a part's overhead.
const PART_PRODUCTS: usize = 1 << 29;

/// A part length for `bank`: the window starts of about 2^29 coefficient products (each
/// start costs `d sum_i l_i`), in whole blocks, at least one. Any multiple of [`BLOCK`]
/// gives the same result; this one keeps a part to tens of milliseconds of work.
#[must_use]
pub fn part_length(bank: &PrimitiveBank) -> usize {
    let per_start: usize = bank.lengths().iter().sum::<usize>() * bank.n_dims();
    let blocks = PART_PRODUCTS / per_start.max(1) / BLOCK;
    blocks.max(1) * BLOCK
}

/// Checks a part: `start` a multiple of [`BLOCK`], `start + len <= n`, and one `L` per `Q`.
fn check_part(
    stream: &GradientStream,
    bank: &PrimitiveBank,
    start: usize,
    best: &[i64],
    response: &[f64],
) -> Result<()> {
    check_dims(stream, bank)?;
    let len = best.len();
    if response.len() != len {
        return Err(Error::shape(
            "response",
            format!("one value per window start ({len})"),
            &[response.len()],
        ));
    }
    if start % BLOCK != 0 {
        return Err(Error::InvalidParameter {
            name: "start",
            expected: "a multiple of the kernel's block of 1024 window starts",
            got: start as f64,
        });
    }
    if start.checked_add(len).is_none_or(|end| end > stream.len()) {
        return Err(Error::shape(
            "best",
            format!(
                "at most {} window starts from start",
                stream.len().saturating_sub(start)
            ),
            &[len],
        ));
    }
    Ok(())
}

/// `Q(t)` and `L(t)` for `t = start .. start + best.len()`, written into `best` and
/// `response` (of equal length), as [`super::best_response`] computes them.
///
/// # Errors
/// [`Error::Shape`] when the stream's `d` differs from the bank's, the slices differ in
/// length or run past the stream; [`Error::InvalidParameter`] naming `start` unless it is a
/// multiple of [`BLOCK`]; [`Error::Allocation`] when the kernel's copy of the descriptions
/// does not fit.
///
/// # Examples
/// ```
/// use ndarray::{Array2, Axis, Slice};
/// use primimit::encoding::GradientStream;
/// use primimit::response::{best_response, best_response_part, PrimitiveBank, ResponseConfig};
/// let path = Array2::from_shape_fn((3000, 2), |(t, k)| ((t * (k + 2)) as f64 * 0.01).sin());
/// let stream = GradientStream::encode(path.view(), 0.0).unwrap();
/// let gradients = primimit::encoding::encode(path.view(), 0.0).unwrap();
/// let description = gradients.slice_axis(Axis(0), Slice::from(100..140));
/// let bank = PrimitiveBank::new(&[description]).unwrap();
/// let config = ResponseConfig::default();
/// let whole = best_response(&stream, &bank, &config).unwrap();
/// let (mut best, mut response) = (vec![0; 2999], vec![0.0; 2999]);
/// for (k, (b, r)) in best.chunks_mut(1024).zip(response.chunks_mut(1024)).enumerate() {
///     best_response_part(&stream, &bank, &config, k * 1024, b, r).unwrap();
/// }
/// assert_eq!((best, response), (whole.best, whole.response));
/// ```
pub fn best_response_part(
    stream: &GradientStream,
    bank: &PrimitiveBank,
    config: &ResponseConfig,
    start: usize,
    best: &mut [i64],
    response: &mut [f64],
) -> Result<()> {
    check_part(stream, bank, start, best, response)?;
    run(stream, bank, config, start, best, response, None)
}

/// As [`best_response_part`], and the responses of the part's window starts into the
/// `(N, best.len())` `matrix` (column `u` for start `start + u`), as [`super::responses`]
/// computes them; the entries of descriptions that do not fit are left as they are (a
/// zeroed matrix gives the whole call's zeros).
///
/// # Errors
/// As [`best_response_part`]; [`Error::Shape`] naming `matrix` unless it is
/// `(N, best.len())`.
pub fn responses_part(
    stream: &GradientStream,
    bank: &PrimitiveBank,
    config: &ResponseConfig,
    start: usize,
    matrix: ArrayViewMut2<'_, f64>,
    best: &mut [i64],
    response: &mut [f64],
) -> Result<()> {
    if matrix.dim() != (bank.len(), best.len()) {
        return Err(Error::shape(
            "matrix",
            format!("({}, {})", bank.len(), best.len()),
            &[matrix.nrows(), matrix.ncols()],
        ));
    }
    check_part(stream, bank, start, best, response)?;
    run(stream, bank, config, start, best, response, Some(matrix))
}

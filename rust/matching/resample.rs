//! A path resampled to `length + 1` positions evenly spaced in time, re-encoded to `length`
//! unit gradients: the common form in which whole-segment matching compares a pre-cut
//! movement with a description.
//!
//! The arithmetic is numpy's, so that the result equals
//! `encode(resample_path(path, length + 1))` of `primimit.matching` bit for bit:
//!
//! ```text
//! np.linspace(0, 1, n)[i] = i * (1 / (n - 1)), the last point exactly 1
//! np.interp(x, xp, fp)    = slope * (x - xp[j]) + fp[j]   where xp[j] <= x < xp[j + 1],
//!                           slope = (fp[j + 1] - fp[j]) / (xp[j + 1] - xp[j]);
//!                           fp[j] where x == xp[j]
//! ```

use ndarray::ArrayView2;

use super::Descriptions;
use crate::encoding::GradientStream;
use crate::error::{Error, Result};

/// Largest coordinate magnitude (and inverse of the smallest) used as given; beyond it the
/// positions are scaled by a power of two, which changes no direction (a power of two scales
/// every float operation exactly) but keeps differences and squares in range. The same
/// bound as `primimit.encoding.RANGE`.
const RANGE: f64 = 1e100;

/// Time `j` of `n >= 2` evenly spaced from 0 to 1 inclusive: `np.linspace(0, 1, n)[j]`.
#[inline]
fn time(j: usize, n: usize) -> f64 {
    if j + 1 == n {
        1.0
    } else {
        j as f64 * (1.0 / (n - 1) as f64)
    }
}

/// Multiplies `values` by the power of two that brings their largest magnitude near 1, if
/// it lies outside `[1 / RANGE, RANGE]` (as `primimit.encoding.in_range`).
fn bring_in_range(values: &mut [f64]) {
    let largest = values.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    if largest == 0.0 || (1.0 / RANGE..=RANGE).contains(&largest) {
        return;
    }
    #[allow(clippy::cast_possible_truncation)] // a float's exponent, -1075 .. 1024
    let exponent = -(largest.log2().floor() as i32);
    // one factor, as in Python; past 2^1000 (subnormal input) two, so neither overflows
    let (first, second) = if exponent.abs() <= 1000 {
        (exponent, 0)
    } else {
        (exponent / 2, exponent - exponent / 2)
    };
    let (first, second) = (2.0_f64.powi(first), 2.0_f64.powi(second));
    for v in values.iter_mut() {
        *v = *v * first * second;
    }
}

/// Row-major `(n_old, D)` positions (`n_old >= 2`) at the times `new` (evenly spaced from 0
/// to 1), as `np.interp` per coordinate, appended to `out`.
#[allow(clippy::float_cmp)] // np.interp's exact tests, reproduced bit for bit
fn interpolate<const D: usize>(positions: &[f64], new: &[f64], out: &mut Vec<f64>) {
    let n_old = positions.len() / D;
    debug_assert!(n_old >= 2 && positions.len() == n_old * D);
    let last = n_old - 1;
    // time(j, n_old), with its one division done once
    let step = 1.0 / last as f64;
    let old = |j: usize| if j == last { 1.0 } else { j as f64 * step };
    let mut j = 0;
    for &x in new {
        // the interval old[j] <= x < old[j + 1] (x and old both run from 0 to 1)
        while j < last && old(j + 1) <= x {
            j += 1;
        }
        let here = &positions[j * D..(j + 1) * D];
        if j == last || old(j) == x {
            out.extend_from_slice(here);
            continue;
        }
        let (x0, x1) = (old(j), old(j + 1));
        let next = &positions[(j + 1) * D..(j + 2) * D];
        for (&y0, &y1) in here.iter().zip(next) {
            let slope = (y1 - y0) / (x1 - x0);
            let mut y = slope * (x - x0) + y0;
            if y.is_nan() {
                // np.interp's fallback: from the other end, then the constant
                y = slope * (x - x1) + y1;
                if y.is_nan() && y0 == y1 {
                    y = y0;
                }
            }
            out.push(y);
        }
    }
}

/// Resamples sequences to `length + 1` positions each and encodes them all at once (one
/// encoding per batch of sequences, not one per sequence).
pub(crate) struct Resampler {
    n_dims: usize,
    length: usize,
    /// The `length + 1` times resampled at.
    times: Vec<f64>,
    /// The sequence being read, scaled into range.
    source: Vec<f64>,
    /// The resampled positions of every sequence so far, `length + 1` rows each.
    positions: Vec<f64>,
}

impl Resampler {
    /// An empty batch of `n_dims`-dimensional sequences, to be resampled to `length`
    /// gradients; room for `capacity` of them.
    pub(crate) fn new(n_dims: usize, length: usize, capacity: usize) -> Self {
        Self {
            n_dims,
            length,
            times: (0..=length).map(|i| time(i, length + 1)).collect(),
            source: Vec::new(),
            positions: Vec::with_capacity(capacity * (length + 1) * n_dims),
        }
    }

    fn resample_source(&mut self) {
        if self.n_dims == 2 {
            interpolate::<2>(&self.source, &self.times, &mut self.positions);
        } else {
            interpolate::<3>(&self.source, &self.times, &mut self.positions);
        }
    }

    /// Adds a `(T, d)` trajectory (checked: `d` the batch's, `T >= 2`, finite).
    pub(crate) fn push_trajectory(&mut self, trajectory: ArrayView2<'_, f64>) {
        self.source.clear();
        self.source.extend(trajectory.iter().copied());
        bring_in_range(&mut self.source);
        self.resample_source();
    }

    /// Adds description `i`'s path: its gradients summed from the origin, as
    /// `np.vstack([zeros, np.cumsum(gradients, 0)])` (`primimit.Primitive.path`).
    pub(crate) fn push_description(&mut self, descriptions: &Descriptions, i: usize) {
        if self.n_dims == 2 {
            self.push_path::<2>(descriptions.gradients(i));
        } else {
            self.push_path::<3>(descriptions.gradients(i));
        }
    }

    fn push_path<const D: usize>(&mut self, gradients: &[f64]) {
        self.source.clear();
        self.source.resize(D, 0.0);
        self.source.extend_from_slice(gradients);
        // scaled before summing, so that no partial sum overflows
        bring_in_range(&mut self.source[D..]);
        // The running sum in registers (a sum through memory waits on each store). Starting
        // from 0 rather than from the first gradient can only turn a -0 into +0, and the
        // sign of a zero coordinate changes no step, so no gradient.
        let mut sum = [0.0_f64; D];
        for row in self.source[D..].chunks_exact_mut(D) {
            for (s, x) in sum.iter_mut().zip(row.iter_mut()) {
                *s += *x;
                *x = *s;
            }
        }
        interpolate::<D>(&self.source, &self.times, &mut self.positions);
    }

    /// The unit gradients of every sequence, in the order added, row-major `length x d`.
    ///
    /// # Errors
    /// None in practice: the resampled positions of finite sequences scaled into range are
    /// finite; [`Error::NonFinite`] otherwise.
    pub(crate) fn finish(self) -> Result<Vec<Vec<f64>>> {
        let (d, rows) = (self.n_dims, self.length + 1);
        let n_sequences = self.positions.len() / (rows * d);
        if n_sequences == 0 {
            return Ok(Vec::new());
        }
        let view = ArrayView2::from_shape((n_sequences * rows, d), &self.positions)
            .map_err(|_| Error::shape("length", "a batch that fits in memory", &[rows, d]))?;
        // one stream over all sequences; the step from one sequence into the next is dropped
        let stream = GradientStream::encode(view, 0.0)?;
        Ok((0..n_sequences)
            .map(|s| {
                let mut flat = vec![0.0; self.length * d];
                for (k, comp) in stream.comps.iter().enumerate() {
                    let own = &comp[s * rows..s * rows + self.length];
                    for (row, &x) in flat.chunks_exact_mut(d).zip(own) {
                        row[k] = x;
                    }
                }
                flat
            })
            .collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ndarray::array;

    fn resampled(trajectory: ArrayView2<'_, f64>, length: usize) -> Vec<f64> {
        let mut r = Resampler::new(trajectory.ncols(), length, 1);
        r.push_trajectory(trajectory);
        r.finish().unwrap().remove(0)
    }

    #[test]
    #[allow(clippy::float_cmp)] // bit-identical is the claim
    fn times_are_numpys_linspace() {
        assert_eq!(
            (0..2).map(|j| time(j, 2)).collect::<Vec<_>>(),
            vec![0.0, 1.0]
        );
        let five: Vec<_> = (0..5).map(|j| time(j, 5)).collect();
        assert_eq!(five, vec![0.0, 0.25, 0.5, 0.75, 1.0]);
        assert_eq!(time(3, 33), 3.0 * (1.0 / 32.0));
        assert_eq!(time(32, 33), 1.0);
    }

    #[test]
    fn interpolation_keeps_the_ends_and_halves_a_step() {
        let mut out = Vec::new();
        interpolate::<2>(&[0.0, 0.0, 2.0, 4.0], &[0.0, 0.5, 1.0], &mut out);
        assert_eq!(out, vec![0.0, 0.0, 1.0, 2.0, 2.0, 4.0]);
    }

    #[test]
    fn a_straight_path_resamples_to_unit_steps() {
        let path = array![[0.0, 0.0], [3.0, 4.0], [6.0, 8.0]];
        let g = resampled(path.view(), 4);
        assert_eq!(g.len(), 8);
        for step in g.chunks(2) {
            approx::assert_relative_eq!(step[0], 0.6, epsilon = 1e-15);
            approx::assert_relative_eq!(step[1], 0.8, epsilon = 1e-15);
        }
    }

    #[test]
    fn huge_and_tiny_coordinates_keep_their_directions() {
        for scale in [1e300, 1e-300, 5e-324 * 4.0] {
            let path = array![[0.0, 0.0], [scale, 0.0], [scale, scale]];
            assert_eq!(
                resampled(path.view(), 2),
                vec![1.0, 0.0, 0.0, 1.0],
                "{scale}"
            );
            // a description of such steps: its partial sums must not overflow
            let steps = array![[scale, 0.0], [scale, 0.0], [0.0, scale]];
            let set = Descriptions::from_views(&[steps.view()]).unwrap();
            let mut r = Resampler::new(2, 3, 1);
            r.push_description(&set, 0);
            assert_eq!(r.finish().unwrap()[0], vec![1.0, 0.0, 1.0, 0.0, 0.0, 1.0]);
        }
    }

    #[test]
    fn a_batch_is_the_sequences_one_by_one() {
        let a = array![[0.0, 0.0], [1.0, 2.0], [1.0, 2.0], [4.0, -1.0]];
        let b = array![[5.0, 5.0], [5.0, 6.0]];
        let mut r = Resampler::new(2, 5, 2);
        r.push_trajectory(a.view());
        r.push_trajectory(b.view());
        assert_eq!(
            r.finish().unwrap(),
            vec![resampled(a.view(), 5), resampled(b.view(), 5)]
        );
        assert!(Resampler::new(3, 5, 0).finish().unwrap().is_empty());
    }
}

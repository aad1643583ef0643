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

use ndarray::{Array2, ArrayView2};

use crate::encoding::GradientStream;
use crate::error::Result;
use crate::response::PrimitiveBank;

/// Largest coordinate magnitude (and inverse of the smallest) used as given; beyond it the
/// positions are scaled by a power of two, which changes no direction (a power of two scales
/// every float operation exactly) but keeps differences and squares in range. The same
/// bound as `primimit.encoding.RANGE`.
const RANGE: f64 = 1e100;

/// `n` times evenly spaced from 0 to 1 inclusive (`n >= 2`), as `np.linspace(0, 1, n)`.
fn linspace(n: usize) -> Vec<f64> {
    let step = 1.0 / (n - 1) as f64;
    let mut times: Vec<f64> = (0..n).map(|i| i as f64 * step).collect();
    times[n - 1] = 1.0;
    times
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

/// Row-major `(n_positions, D)` positions resampled to `times.len()` positions evenly
/// spaced in time, as `np.interp` per coordinate. `positions` holds at least two rows.
#[allow(clippy::float_cmp)] // np.interp's exact tests, reproduced bit for bit
fn interpolate<const D: usize>(positions: &[f64], times: &[f64]) -> Vec<f64> {
    let n_old = positions.len() / D;
    debug_assert!(n_old >= 2 && positions.len() == n_old * D);
    let old = linspace(n_old);
    let mut out = Vec::with_capacity(times.len() * D);
    let mut j = 0;
    for &x in times {
        // the interval old[j] <= x < old[j + 1] (x and old both run from 0 to 1)
        while j + 1 < n_old && old[j + 1] <= x {
            j += 1;
        }
        let here = &positions[j * D..(j + 1) * D];
        if j + 1 == n_old || old[j] == x {
            out.extend_from_slice(here);
            continue;
        }
        let next = &positions[(j + 1) * D..(j + 2) * D];
        for (&y0, &y1) in here.iter().zip(next) {
            let slope = (y1 - y0) / (old[j + 1] - old[j]);
            let mut y = slope * (x - old[j]) + y0;
            if y.is_nan() {
                // np.interp's fallback: from the other end, then the constant
                y = slope * (x - old[j + 1]) + y1;
                if y.is_nan() && y0 == y1 {
                    y = y0;
                }
            }
            out.push(y);
        }
    }
    out
}

/// Unit gradients (row-major, `length x D`) of `positions` (row-major, at least two rows)
/// resampled to `length + 1` positions.
fn gradients_of<const D: usize>(positions: &mut [f64], length: usize) -> Result<Vec<f64>> {
    bring_in_range(positions);
    let resampled = interpolate::<D>(positions, &linspace(length + 1));
    let path = Array2::from_shape_fn((length + 1, D), |(t, k)| resampled[t * D + k]);
    let stream = GradientStream::encode(path.view(), 0.0)?;
    let mut flat = Vec::with_capacity(length * D);
    for t in 0..length {
        flat.extend(stream.comps.iter().map(|c| c[t]));
    }
    Ok(flat)
}

/// The resampled unit gradients of a `(T, d)` trajectory (checked: `d` 2 or 3, `T >= 2`,
/// finite), row-major `length x d`.
pub(crate) fn trajectory(trajectory: ArrayView2<'_, f64>, length: usize) -> Result<Vec<f64>> {
    let mut positions: Vec<f64> = trajectory.iter().copied().collect();
    if trajectory.ncols() == 2 {
        gradients_of::<2>(&mut positions, length)
    } else {
        gradients_of::<3>(&mut positions, length)
    }
}

/// The resampled unit gradients of description `i`'s path (its gradients summed from the
/// origin, `primimit.Primitive.path`), row-major `length x d`.
pub(crate) fn description(bank: &PrimitiveBank, i: usize, length: usize) -> Result<Vec<f64>> {
    let d = bank.n_dims();
    let l = bank.lengths()[i];
    // np.vstack([zeros, np.cumsum(gradients, 0)]): the first step is the first gradient
    let mut positions = vec![0.0; (l + 1) * d];
    for k in 0..d {
        positions[d + k] = bank.coef(i, 0, k);
    }
    for j in 1..l {
        for k in 0..d {
            positions[(j + 1) * d + k] = positions[j * d + k] + bank.coef(i, j, k);
        }
    }
    if d == 2 {
        gradients_of::<2>(&mut positions, length)
    } else {
        gradients_of::<3>(&mut positions, length)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ndarray::array;

    #[test]
    #[allow(clippy::float_cmp)] // bit-identical is the claim
    fn linspace_is_numpys() {
        assert_eq!(linspace(2), vec![0.0, 1.0]);
        assert_eq!(linspace(5), vec![0.0, 0.25, 0.5, 0.75, 1.0]);
        let t = linspace(33);
        assert_eq!(t[3], 3.0 * (1.0 / 32.0));
        assert_eq!(t[32], 1.0);
    }

    #[test]
    fn interpolation_keeps_the_ends_and_halves_a_step() {
        let positions = [0.0, 0.0, 2.0, 4.0];
        let out = interpolate::<2>(&positions, &linspace(3));
        assert_eq!(out, vec![0.0, 0.0, 1.0, 2.0, 2.0, 4.0]);
    }

    #[test]
    fn a_straight_path_resamples_to_unit_steps() {
        let path = array![[0.0, 0.0], [3.0, 4.0], [6.0, 8.0]];
        let g = trajectory(path.view(), 4).unwrap();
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
            let g = trajectory(path.view(), 2).unwrap();
            assert_eq!(g, vec![1.0, 0.0, 0.0, 1.0], "scale {scale}");
        }
    }
}

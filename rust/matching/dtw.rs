//! Dynamic time warping of two gradient sequences of equal length `n`, squared Euclidean
//! local cost, steps (1, 0), (0, 1) and (1, 1), optionally within a band `|i - j| <= band`.
//!
//! ```text
//! acc(0, 0) = 0,  acc(i, 0) = acc(0, j) = inf  (i, j >= 1)
//! acc(i, j) = ||a(i) - b(j)||^2 + min(acc(i-1, j-1), acc(i-1, j), acc(i, j-1))
//! cost = acc(n, n)
//! ```
//!
//! Out-of-band cells are infinite. The cost of a cell is summed over components in order and
//! the three predecessors are compared as `primimit.matching`'s former Python loop did, so
//! the result is that loop's bit for bit. Memory: two rows of `n + 1` per lane.

// pulp's target-feature dispatch reaches the kernel only through `#[inline(always)]`
// functions: inlining is what compiles them for AVX-512 / AVX2 / NEON.
#![allow(clippy::inline_always)]

use pulp::{Arch, Simd, WithSimd};

/// Descriptions compared side by side: the kernel runs `LANES` independent recurrences in
/// step, so the latency of one cell's add-and-min chain is hidden behind the others, and
/// the compiler vectorises across them (two AVX2 or one AVX-512 register).
pub(crate) const LANES: usize = 8;

/// One lane per description: `b[j * D + k][w]` is component `k` of gradient `j` of the
/// `w`-th description.
pub(crate) type Interleaved = Vec<[f64; LANES]>;

/// Scratch rows for the kernel, reused across its calls.
pub(crate) type Scratch = (Vec<[f64; LANES]>, Vec<[f64; LANES]>);

/// Up to [`LANES`] row-major `n x d` sequences (at least one) interleaved; missing lanes
/// repeat the last sequence (their results are to be ignored).
pub(crate) fn interleave(sequences: &[&[f64]]) -> Interleaved {
    debug_assert!(!sequences.is_empty() && sequences.len() <= LANES);
    let mut out = vec![[0.0; LANES]; sequences[0].len()];
    for w in 0..LANES {
        let sequence = sequences[w.min(sequences.len() - 1)];
        for (lanes, &x) in out.iter_mut().zip(sequence) {
            lanes[w] = x;
        }
    }
    out
}

/// Python's `min(a, b)`: `b` only if it is smaller (the same value as any minimum for the
/// finite-or-infinite costs here; one `minsd`, unlike `f64::min`'s NaN handling).
#[inline(always)] // inside the dispatched kernel
fn least(a: f64, b: f64) -> f64 {
    if b < a {
        b
    } else {
        a
    }
}

/// The DTW costs of `a` (row-major, `n x D`) against each lane of `b` within `band`
/// (`>= n` is no band).
#[inline(always)] // compiled for the instruction set `pulp` dispatches to
fn costs<const D: usize>(
    a: &[f64],
    b: &[[f64; LANES]],
    band: usize,
    (prev, cur): &mut Scratch,
) -> [f64; LANES] {
    let n = a.len() / D;
    debug_assert!(a.len() == n * D && b.len() == n * D && n >= 1);
    let inf = [f64::INFINITY; LANES];
    prev.clear();
    prev.resize(n + 1, inf);
    cur.clear();
    cur.resize(n + 1, inf);
    prev[0] = [0.0; LANES];
    for (i, ai) in (1..=n).zip(a.chunks_exact(D)) {
        let lo = i.saturating_sub(band).max(1);
        let hi = i.saturating_add(band).min(n);
        // Cells right of `hi` were never written in this buffer (the band moves right by one
        // per row); the one left of `lo` may hold row i - 2's value.
        cur[lo - 1] = inf;
        let mut left = inf;
        let above = prev[lo - 1..=hi].windows(2);
        let columns = b[(lo - 1) * D..hi * D].chunks_exact(D);
        for ((out, up), bj) in cur[lo..=hi].iter_mut().zip(above).zip(columns) {
            let mut local = [0.0; LANES];
            for (x, column) in ai.iter().zip(bj) {
                for (l, y) in local.iter_mut().zip(column) {
                    let e = x - y;
                    *l += e * e;
                }
            }
            for w in 0..LANES {
                left[w] = local[w] + least(least(up[0][w], up[1][w]), left[w]);
            }
            *out = left;
        }
        std::mem::swap(prev, cur);
    }
    prev[n]
}

/// The DTW costs of every row-major `n x d` sequence of `rows` (`d` 2 or 3, `n >= 1`)
/// against every lane of every group of `groups` ([`interleave`]d, same `n` and `d`) within
/// `band` (`None`: no band): `rows.len() x groups.len()` lane arrays, row by row.
///
/// Compiled for the best instruction set of the CPU (`pulp`); Rust never fuses a multiply
/// and an add, so every instruction set gives the same bits.
pub(crate) fn tile(
    rows: &[Vec<f64>],
    groups: &[Interleaved],
    n_dims: usize,
    band: Option<usize>,
) -> Vec<[f64; LANES]> {
    Arch::new().dispatch(Tile {
        rows,
        groups,
        n_dims,
        band: band.unwrap_or(usize::MAX),
    })
}

struct Tile<'a> {
    rows: &'a [Vec<f64>],
    groups: &'a [Interleaved],
    n_dims: usize,
    band: usize,
}

impl WithSimd for Tile<'_> {
    type Output = Vec<[f64; LANES]>;
    #[inline(always)] // the kernel inherits the dispatched target features
    fn with_simd<S: Simd>(self, _simd: S) -> Self::Output {
        let mut scratch = (Vec::new(), Vec::new());
        let mut out = Vec::with_capacity(self.rows.len() * self.groups.len());
        for a in self.rows {
            for b in self.groups {
                out.push(if self.n_dims == 2 {
                    costs::<2>(a, b, self.band, &mut scratch)
                } else {
                    costs::<3>(a, b, self.band, &mut scratch)
                });
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    #[allow(clippy::float_cmp)] // exact small integers
    fn band_zero_is_the_squared_eq3_distance_and_lanes_are_independent() {
        // (tests/rust/matching.rs holds the kernel to the full-matrix recurrence)
        // right, up, up against right, right, up: the turn one gradient late; and itself
        let a = vec![1.0, 0.0, 0.0, 1.0, 0.0, 1.0];
        let b = [1.0, 0.0, 1.0, 0.0, 0.0, 1.0];
        let both = [interleave(&[&b, &a])];
        let d = |band| tile(std::slice::from_ref(&a), &both, 2, band)[0];
        let mut want = [0.0; LANES]; // lanes past the second repeat `a`
        want[0] = 2.0;
        assert_eq!(d(Some(0)), want);
        assert_eq!(d(Some(1)), [0.0; LANES]);
        assert_eq!(d(None), [0.0; LANES]);
        let c = vec![1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 1.0, 0.0, 1.0, 1.0, 0.0];
        let lanes = [interleave(&[&c])];
        assert_eq!(tile(&[c], &lanes, 3, Some(1)), vec![[0.0; LANES]]);
    }
}

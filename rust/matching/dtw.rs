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
//! the result is that loop's bit for bit. Memory: two rows of `n + 1`.

/// The DTW cost of `a` and `b` (row-major, `n x D` each) within `band` (`>= n` is no band).
/// `prev` and `cur` are scratch rows of `n + 1`.
fn cost<const D: usize>(
    a: &[f64],
    b: &[f64],
    band: usize,
    prev: &mut Vec<f64>,
    cur: &mut Vec<f64>,
) -> f64 {
    let n = a.len() / D;
    debug_assert!(a.len() == n * D && b.len() == n * D && n >= 1);
    prev.clear();
    prev.resize(n + 1, f64::INFINITY);
    cur.clear();
    cur.resize(n + 1, f64::INFINITY);
    prev[0] = 0.0;
    for (i, ai) in (1..=n).zip(a.chunks_exact(D)) {
        let lo = i.saturating_sub(band).max(1);
        let hi = i.saturating_add(band).min(n);
        // Cells right of `hi` were never written in this buffer (the band moves right by one
        // per row); the one left of `lo` may hold row i - 2's value.
        cur[lo - 1] = f64::INFINITY;
        let mut left = f64::INFINITY;
        let above = prev[lo - 1..=hi].windows(2);
        let columns = b[(lo - 1) * D..hi * D].chunks_exact(D);
        for ((out, up), bj) in cur[lo..=hi].iter_mut().zip(above).zip(columns) {
            let mut local = 0.0;
            for (x, y) in ai.iter().zip(bj) {
                let e = x - y;
                local += e * e;
            }
            left = local + up[0].min(up[1]).min(left);
            *out = left;
        }
        std::mem::swap(prev, cur);
    }
    prev[n]
}

/// The DTW cost of two row-major `n x d` sequences (`d` 2 or 3, `n >= 1`) within `band`
/// (`None`: no band), with scratch rows reused across calls.
pub(crate) fn distance(
    a: &[f64],
    b: &[f64],
    n_dims: usize,
    band: Option<usize>,
    scratch: &mut (Vec<f64>, Vec<f64>),
) -> f64 {
    let band = band.unwrap_or(usize::MAX);
    let (prev, cur) = scratch;
    if n_dims == 2 {
        cost::<2>(a, b, band, prev, cur)
    } else {
        cost::<3>(a, b, band, prev, cur)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    #[allow(clippy::float_cmp)] // exact small integers
    fn band_zero_is_the_squared_eq3_distance_and_a_band_only_helps() {
        // (tests/rust/matching.rs holds the kernel to the full-matrix recurrence)
        let mut scratch = (Vec::new(), Vec::new());
        // right, up, up against right, right, up: the turn one gradient late
        let a = [1.0, 0.0, 0.0, 1.0, 0.0, 1.0];
        let b = [1.0, 0.0, 1.0, 0.0, 0.0, 1.0];
        assert_eq!(distance(&a, &b, 2, Some(0), &mut scratch), 2.0);
        assert_eq!(distance(&a, &b, 2, Some(1), &mut scratch), 0.0);
        assert_eq!(distance(&a, &b, 2, None, &mut scratch), 0.0);
        assert_eq!(distance(&a, &a, 2, None, &mut scratch), 0.0);
        let c = [1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 1.0, 0.0, 1.0, 1.0, 0.0];
        assert_eq!(distance(&c, &c, 3, Some(1), &mut scratch), 0.0);
    }
}

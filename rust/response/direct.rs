//! The direct kernel: Eq. 5 evaluated as written, one window and one description at a time.
//! Slow and obviously right; the fast kernel is tested against it.

use super::{direct_distance2, Block, PrimitiveBank, EPS, TIE};
use crate::encoding::GradientStream;

/// Fills one block of Q, L (and R's columns, when present).
pub(crate) fn block(stream: &GradientStream, bank: &PrimitiveBank, mut block: Block<'_>) {
    let n = stream.len();
    for u in 0..block.best.len() {
        let t = block.t0 + u;
        let (mut best, mut best_r) = (-1_i64, 0.0);
        for (i, &l) in bank.lengths().iter().enumerate() {
            if t + l > n {
                continue; // R_i(t) = 0: description i does not fit (the matrix holds 0)
            }
            let r = bank.scale(i) * l as f64 / direct_distance2(stream, bank, i, t).sqrt().max(EPS);
            if let Some(m) = block.matrix.as_mut() {
                m[[i, u]] = r;
            }
            // indices ascend, so a near tie keeps the earlier (lower) index
            if r > best_r * (1.0 + TIE) {
                best = index_of(i);
            }
            best_r = best_r.max(r);
        }
        block.best[u] = best;
        block.response[u] = best_r;
    }
}

/// A description index as the int64 label Python receives (indices are far below 2^63).
#[inline]
pub(crate) fn index_of(i: usize) -> i64 {
    i64::try_from(i).unwrap_or(i64::MAX)
}

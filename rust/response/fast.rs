//! The fast kernel: Eq. 5 through the correlation form of the distance.
//!
//! `dist^2(t, i) = W_{l_i}(t) + ||P_i||^2 - 2 C_i(t)` with the window energy
//! `W_l(t) = sum_{j<l} ||E(t+j)||^2` and the correlation `C_i(t) = sum_j E(t+j) . P_i(j)`.
//!
//! **Layout.** Descriptions are sorted by length and grouped into tiles of `D` (zero-padded
//! to the tile's longest; a zero coefficient adds nothing to a correlation). For a chunk of
//! `V` SIMD vectors of consecutive window starts, the kernel keeps `D x V` accumulators in
//! registers: each loaded stream vector serves `D` descriptions and each broadcast
//! coefficient `V` vectors. Ranking uses `max(dist^2, eps^2) / l^2`, so no square root or
//! division sits in the inner loop; `L` takes one square root per frame.
//!
//! **Cancellation guard.** Near an exact match the three terms nearly cancel and the
//! correlation form loses digits (absolute error about `l * 1e-16`). Wherever it yields
//! `dist^2 < GUARD * (W + ||P||^2)` the entry is recomputed with the direct formula, so
//! every `R` is within about `1e-10` relative of the direct kernel's wherever
//! `dist > 1e-6`. Windows that run past the stream's end, and the last partial chunk of a
//! block, take the scalar direct path too.
//!
//! **Dispatch.** `pulp::Arch` picks AVX-512, AVX2+FMA, NEON or scalar code at run time,
//! so a wheel built here needs no `target-cpu=native`.

// pulp's target-feature dispatch reaches the kernel only through `#[inline(always)]`
// functions: inlining is what compiles them for AVX-512 / AVX2 / NEON.
#![allow(clippy::inline_always)]

use ndarray::ArrayViewMut2;
use pulp::{Arch, Simd, WithSimd};

use super::{direct_distance2, Block, PrimitiveBank, EPS, TIE};
use crate::encoding::GradientStream;
use crate::error::Result;
use crate::{memory, parallel};

/// Relative threshold below which `dist^2` from the correlation form is recomputed exactly.
const GUARD: f64 = 1e-4;

/// More f64 lanes than any instruction set `pulp` dispatches to has (AVX-512: 8).
const MAX_LANES: usize = 16;

/// Descriptions grouped `rows` at a time, sorted by length.
struct Tiles {
    rows: usize,
    tiles: Vec<Tile>,
}

struct Tile {
    /// Original indices of the members; fewer than `rows` in the last tile.
    members: Vec<usize>,
    /// Longest member, the tile's loop length.
    len: usize,
    /// `coefs[(j * d + k) * rows + r]` = component `k` of gradient `j` of member `r`.
    coefs: Vec<f64>,
}

impl Tiles {
    /// # Errors
    /// [`Error::Allocation`](crate::error::Error::Allocation) when the padded copy of the
    /// descriptions does not fit in memory.
    fn new(bank: &PrimitiveBank, rows: usize) -> Result<Self> {
        let d = bank.n_dims();
        let mut order: Vec<usize> = (0..bank.len()).collect();
        order.sort_by_key(|&i| (bank.lengths()[i], i));
        let tiles = order
            .chunks(rows)
            .map(|members| {
                let len = members
                    .iter()
                    .map(|&i| bank.lengths()[i])
                    .max()
                    .unwrap_or(0);
                let mut coefs = memory::filled("descriptions in tiles", &[len, d, rows], 0.0)?;
                for (r, &i) in members.iter().enumerate() {
                    for j in 0..bank.lengths()[i] {
                        for k in 0..d {
                            coefs[(j * d + k) * rows + r] = bank.coef(i, j, k);
                        }
                    }
                }
                Ok(Tile {
                    members: members.to_vec(),
                    len,
                    coefs,
                })
            })
            .collect::<Result<_>>()?;
        Ok(Self { rows, tiles })
    }
}

/// Tile shape for an instruction set: `(rows, vectors)`, chosen so the `rows x vectors`
/// accumulators plus operands fit the register file.
const fn tile_shape(lanes: usize, registers: usize) -> (usize, usize) {
    if lanes >= 8 && registers >= 32 {
        (8, 2) // AVX-512: 16 accumulators of 8 lanes; 8 rows measured 27% faster than 4 x 4
    } else if lanes >= 2 {
        (3, 4) // AVX2 / NEON: 12 accumulators
    } else {
        (2, 4) // scalar
    }
}

struct ShapeOp;
impl WithSimd for ShapeOp {
    type Output = (usize, usize);
    #[inline(always)]
    fn with_simd<S: Simd>(self, _simd: S) -> (usize, usize) {
        tile_shape(S::F64_LANES, S::REGISTER_COUNT)
    }
}

/// Runs the fast kernel over all blocks on the best instruction set of this CPU.
pub(crate) fn run(
    stream: &GradientStream,
    bank: &PrimitiveBank,
    n_threads: usize,
    blocks: Vec<Block<'_>>,
) -> Result<()> {
    run_on(Arch::new(), stream, bank, n_threads, blocks)
}

/// As [`run`] on a given instruction set (tests pin the AVX2 and scalar paths with it).
pub(crate) fn run_on(
    arch: Arch,
    stream: &GradientStream,
    bank: &PrimitiveBank,
    n_threads: usize,
    blocks: Vec<Block<'_>>,
) -> Result<()> {
    let (rows, _) = arch.dispatch(ShapeOp);
    let tiles = Tiles::new(bank, rows)?;
    parallel::for_each(n_threads, blocks, |block| {
        arch.dispatch(BlockOp {
            stream,
            bank,
            tiles: &tiles,
            block,
        });
    });
    Ok(())
}

struct BlockOp<'a, 'b> {
    stream: &'a GradientStream,
    bank: &'a PrimitiveBank,
    tiles: &'a Tiles,
    block: Block<'b>,
}

impl WithSimd for BlockOp<'_, '_> {
    type Output = ();
    #[inline(always)]
    fn with_simd<S: Simd>(self, simd: S) {
        let d = self.stream.n_dims();
        match (self.tiles.rows, d) {
            (8, 2) => block::<S, 8, 2, 2>(simd, self),
            (8, _) => block::<S, 8, 2, 3>(simd, self),
            (3, 2) => block::<S, 3, 4, 2>(simd, self),
            (3, _) => block::<S, 3, 4, 3>(simd, self),
            (_, 2) => block::<S, 2, 4, 2>(simd, self),
            (_, _) => block::<S, 2, 4, 3>(simd, self),
        }
    }
}

/// Per-block running winner: score `max(dist^2, eps^2) / l^2` and index (as f64 so it
/// travels in SIMD registers; exact for any index below 2^53).
struct Winner {
    score: Vec<f64>,
    index: Vec<f64>,
}

#[inline(always)]
fn load<S: Simd>(slice: &[f64], at: usize) -> S::f64s {
    S::as_simd_f64s(&slice[at..at + S::F64_LANES]).0[0]
}

#[inline(always)]
fn store<S: Simd>(simd: S, slice: &mut [f64], at: usize, value: S::f64s) {
    simd.partial_store_f64s(&mut slice[at..at + S::F64_LANES], value);
}

#[inline(always)]
fn block<S: Simd, const D: usize, const V: usize, const DIMS: usize>(simd: S, op: BlockOp<'_, '_>) {
    let BlockOp {
        stream,
        bank,
        tiles,
        mut block,
    } = op;
    let n = stream.len();
    let lanes = S::F64_LANES;
    let chunk = V * lanes;
    let len = block.best.len();
    let mut winner = Winner {
        score: vec![f64::INFINITY; len],
        index: vec![-1.0; len],
    };
    // prefix[u] = sum of ||E||^2 over the block's first u gradients: block-local, so its
    // rounding error stays at the scale of one block (~1e-13), far below the guard.
    let span = (len + bank.max_length()).min(n - block.t0);
    let mut prefix = vec![0.0; len + bank.max_length() + lanes + 1];
    for u in 0..span {
        prefix[u + 1] = prefix[u] + stream.energy[block.t0 + u];
    }
    let mut c = 0;
    while c < len {
        let t = block.t0 + c;
        let fits_chunk = c + chunk <= len;
        for tile in &tiles.tiles {
            if fits_chunk && t + chunk - 1 + tile.len <= n {
                tile_chunk::<S, D, V, DIMS>(
                    simd,
                    stream,
                    bank,
                    tile,
                    t,
                    c,
                    &prefix,
                    &mut winner,
                    block.matrix.as_mut(),
                );
            } else {
                let end = (c + chunk).min(len);
                scalar_chunk(
                    stream,
                    bank,
                    tile,
                    block.t0,
                    c..end,
                    &mut winner,
                    block.matrix.as_mut(),
                );
            }
        }
        c += chunk;
    }
    for u in 0..len {
        if winner.index[u] >= 0.0 {
            // the index is an exact small integer stored in an f64
            #[allow(clippy::cast_possible_truncation)]
            let index = winner.index[u] as i64;
            block.best[u] = index;
            block.response[u] = 1.0 / winner.score[u].sqrt();
        } else {
            block.best[u] = -1;
            block.response[u] = 0.0;
        }
    }
}

/// One chunk of `V` vectors of window starts (`t .. t + V * lanes`, block offset `c`)
/// against one tile, every window inside the stream.
#[inline(always)]
#[allow(clippy::too_many_arguments)] // one call site; a struct would only rename them
fn tile_chunk<S: Simd, const D: usize, const V: usize, const DIMS: usize>(
    simd: S,
    stream: &GradientStream,
    bank: &PrimitiveBank,
    tile: &Tile,
    t: usize,
    c: usize,
    prefix: &[f64],
    winner: &mut Winner,
    mut matrix: Option<&mut ArrayViewMut2<'_, f64>>,
) {
    let lanes = S::F64_LANES;
    let zero = simd.splat_f64s(0.0);
    let mut acc = [[zero; V]; D];
    let comps: [&[f64]; DIMS] = core::array::from_fn(|k| stream.comps[k].as_slice());
    for j in 0..tile.len {
        let coefs = &tile.coefs[j * DIMS * D..(j + 1) * DIMS * D];
        for k in 0..DIMS {
            let e: [S::f64s; V] = core::array::from_fn(|v| load::<S>(comps[k], t + j + v * lanes));
            for r in 0..D {
                let p = simd.splat_f64s(coefs[k * D + r]);
                for v in 0..V {
                    acc[r][v] = simd.mul_add_e_f64s(e[v], p, acc[r][v]);
                }
            }
        }
    }
    let eps2 = simd.splat_f64s(EPS * EPS);
    let minus_two = simd.splat_f64s(-2.0);
    let guard = simd.splat_f64s(GUARD);
    let (below, above) = (
        simd.splat_f64s(1.0 - 2.0 * TIE),
        simd.splat_f64s(1.0 + 2.0 * TIE),
    );
    for (r, &i) in tile.members.iter().enumerate() {
        let l = bank.lengths()[i];
        let energy = simd.splat_f64s(bank.energy(i));
        // score = 1 / R^2 with R = scale * l / dist
        let scaled_l = bank.scale(i) * l as f64;
        let inv_l2 = simd.splat_f64s(1.0 / (scaled_l * scaled_l));
        let index = simd.splat_f64s(i as f64);
        for (v, &sum) in acc[r].iter().enumerate() {
            let rel = v * lanes;
            let window = simd.sub_f64s(load::<S>(prefix, c + rel + l), load::<S>(prefix, c + rel));
            let total = simd.add_f64s(window, energy);
            let mut dist2 = simd.mul_add_e_f64s(sum, minus_two, total);
            let unsure = simd.less_than_f64s(dist2, simd.mul_f64s(guard, total));
            if simd.first_true_m64s(unsure) < lanes {
                dist2 = exact_lanes(simd, stream, bank, i, t + rel);
            }
            let clipped = simd.max_f64s(dist2, eps2);
            let at = c + rel;
            let score = simd.mul_f64s(clipped, inv_l2);
            let best = load::<S>(&winner.score, at);
            let best_index = load::<S>(&winner.index, at);
            // scores are 1 / R^2, so a relative TIE in R is 2 TIE in the score
            let better = simd.less_than_f64s(score, simd.mul_f64s(best, below));
            let tie = simd.and_m64s(
                simd.less_than_or_equal_f64s(score, simd.mul_f64s(best, above)),
                simd.less_than_f64s(index, best_index),
            );
            let take = simd.or_m64s(better, tie);
            store(simd, &mut winner.score, at, simd.min_f64s(score, best));
            store(
                simd,
                &mut winner.index,
                at,
                simd.select_f64s(take, index, best_index),
            );
            if let Some(m) = matrix.as_mut() {
                let value = simd.div_f64s(simd.splat_f64s(scaled_l), simd.sqrt_f64s(clipped));
                let mut row = m.row_mut(i);
                if let Some(row) = row.as_slice_mut() {
                    store(simd, row, at, value);
                } else {
                    // a strided row (the decoder's start-major matrix): through a stack buffer
                    let mut out = [0.0; MAX_LANES];
                    store(simd, &mut out[..lanes], 0, value);
                    for (u, &x) in out[..lanes].iter().enumerate() {
                        row[at + u] = x;
                    }
                }
            }
        }
    }
}

/// `dist^2` of the `lanes` windows starting at `t` against description `i`, directly.
#[inline(never)]
fn exact_lanes<S: Simd>(
    simd: S,
    stream: &GradientStream,
    bank: &PrimitiveBank,
    i: usize,
    t: usize,
) -> S::f64s {
    let values: Vec<f64> = (0..S::F64_LANES)
        .map(|u| direct_distance2(stream, bank, i, t + u))
        .collect();
    simd.partial_load_f64s(&values)
}

/// Window starts `t0 + range` against one tile, scalar and direct: for chunks that are
/// partial or whose windows run past the stream's end.
fn scalar_chunk(
    stream: &GradientStream,
    bank: &PrimitiveBank,
    tile: &Tile,
    t0: usize,
    range: std::ops::Range<usize>,
    winner: &mut Winner,
    mut matrix: Option<&mut ArrayViewMut2<'_, f64>>,
) {
    let n = stream.len();
    for at in range {
        let t = t0 + at;
        for &i in &tile.members {
            let l = bank.lengths()[i];
            if t + l > n {
                continue;
            }
            let clipped = direct_distance2(stream, bank, i, t).max(EPS * EPS);
            let scaled_l = bank.scale(i) * l as f64;
            let score = clipped / (scaled_l * scaled_l);
            let index = i as f64;
            let (best, best_index) = (winner.score[at], winner.index[at]);
            if score < best * (1.0 - 2.0 * TIE)
                || (score <= best * (1.0 + 2.0 * TIE) && index < best_index)
            {
                winner.index[at] = index;
            }
            winner.score[at] = score.min(best);
            if let Some(m) = matrix.as_mut() {
                m[[i, at]] = scaled_l / clipped.sqrt();
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::response::{BestResponse, BLOCK};
    use ndarray::Array2;

    fn problem() -> (GradientStream, PrimitiveBank) {
        let path = Array2::from_shape_fn((3000, 2), |(t, k)| {
            let x = t as f64 * 0.05;
            if k == 0 {
                (3.0 * x).sin() * 40.0 + x
            } else {
                (2.0 * x).cos() * 30.0
            }
        });
        let stream = GradientStream::encode(path.view(), 0.0).unwrap();
        let cuts: Vec<Array2<f64>> = [(5, 17), (100, 60), (700, 33), (1500, 1), (2000, 44)]
            .iter()
            .map(|&(s, l)| {
                let rows = path.slice_axis(ndarray::Axis(0), ndarray::Slice::from(s..=s + l));
                crate::encoding::encode(rows, 0.0).unwrap()
            })
            .collect();
        let views: Vec<_> = cuts.iter().map(|c| c.view()).collect();
        (stream, PrimitiveBank::new(&views).unwrap())
    }

    fn best_on(arch: Arch, stream: &GradientStream, bank: &PrimitiveBank) -> BestResponse {
        let n = stream.len();
        let (mut best, mut response) = (vec![-1; n], vec![0.0; n]);
        let blocks = best
            .chunks_mut(BLOCK)
            .zip(response.chunks_mut(BLOCK))
            .enumerate()
            .map(|(b, (best, response))| Block {
                t0: b * BLOCK,
                best,
                response,
                matrix: None,
            })
            .collect();
        run_on(arch, stream, bank, 1, blocks).unwrap();
        BestResponse { best, response }
    }

    /// Every instruction-set path this CPU can run agrees with the scalar one: the same Q,
    /// and L within 1e-12 relative (FMA and plain multiply-add round differently).
    #[test]
    fn instruction_sets_agree() {
        let (stream, bank) = problem();
        let scalar = best_on(Arch::Scalar, &stream, &bank);
        let mut arches = vec![Arch::new()];
        #[cfg(target_arch = "x86_64")]
        if let Some(v3) = pulp::x86::V3::try_new() {
            arches.push(Arch::V3(v3));
        }
        for arch in arches {
            let other = best_on(arch, &stream, &bank);
            assert_eq!(other.best, scalar.best);
            for (a, b) in other.response.iter().zip(&scalar.response) {
                assert!((a - b).abs() <= 1e-12 * b.abs().max(1.0), "{a} vs {b}");
            }
        }
    }
}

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

use super::{direct_distance2, Block, InstructionSet, PrimitiveBank, ResponseConfig, EPS, TIE};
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
    /// Each member's constants for scoring, computed once (the same expressions as before
    /// they were hoisted, so the same bits).
    scoring: Vec<Scoring>,
}

/// One member's constants for scoring: `score = max(dist^2, eps^2) * inv_l2`.
struct Scoring {
    index: f64,
    len: usize,
    energy: f64,
    /// `scale * l`, so `R = scaled_l / dist`.
    scaled_l: f64,
    inv_l2: f64,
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
                let scoring = members
                    .iter()
                    .map(|&i| {
                        let scaled_l = bank.scale(i) * bank.lengths()[i] as f64;
                        Scoring {
                            index: i as f64,
                            len: bank.lengths()[i],
                            energy: bank.energy(i),
                            scaled_l,
                            inv_l2: 1.0 / (scaled_l * scaled_l),
                        }
                    })
                    .collect();
                Ok(Tile {
                    members: members.to_vec(),
                    len,
                    coefs,
                    scoring,
                })
            })
            .collect::<Result<_>>()?;
        Ok(Self { rows, tiles })
    }
}

/// A register tile: `rows` descriptions by `vectors` SIMD vectors of window starts, so
/// `rows x vectors` accumulators live in registers.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Shape {
    rows: usize,
    vectors: usize,
}

impl Shape {
    const fn new(rows: usize, vectors: usize) -> Self {
        Self { rows, vectors }
    }
}

/// Tile shape for an instruction set, chosen so the accumulators plus operands fit the
/// register file.
const fn tile_shape(lanes: usize, registers: usize) -> Shape {
    if lanes >= 8 && registers >= 32 {
        // AVX-512: 16 accumulators of 8 lanes; 8 rows measured 27% faster than 4 x 4
        Shape::new(8, 2)
    } else if lanes == 4 && registers == 16 {
        // AVX2: 12 accumulators + 2 stream vectors + 1 broadcast coefficient fill the 16
        // ymm registers; the fastest of the candidates measured on an AMD EPYC
        // (`fast/candidates.rs`, benches/README.md). Shapes needing more registers
        // spill accumulators to the stack (3 x 4 was 1.4x slower).
        Shape::new(6, 2)
    } else if lanes >= 2 {
        // NEON (32 registers of 2 lanes): 12 accumulators; not measured on a NEON host
        Shape::new(3, 4)
    } else {
        Shape::new(2, 4) // scalar
    }
}

/// Calls `$m!` on the tile shapes measured for the AVX2 choice (`fast/candidates.rs`); the
/// test build instantiates them all.
#[cfg(test)]
macro_rules! candidate_shapes {
    ($m:ident) => {
        $m!(
            (8, 2),
            (6, 2),
            (3, 4),
            (2, 4),
            (4, 3),
            (2, 6),
            (4, 2),
            (5, 2),
            (2, 5),
            (3, 3),
            (7, 2),
            (3, 5),
            (2, 3),
            (1, 8)
        )
    };
}

struct ShapeOp;
impl WithSimd for ShapeOp {
    type Output = Shape;
    #[inline(always)]
    fn with_simd<S: Simd>(self, _simd: S) -> Shape {
        tile_shape(S::F64_LANES, S::REGISTER_COUNT)
    }
}

/// The instruction set's `pulp` dispatcher, `None` when this CPU does not run it.
pub(crate) fn arch(instruction_set: InstructionSet) -> Option<Arch> {
    match instruction_set {
        InstructionSet::Best => Some(Arch::new()),
        InstructionSet::Scalar => Some(Arch::Scalar),
        #[cfg(target_arch = "x86_64")]
        InstructionSet::Avx2 => pulp::x86::V3::try_new().map(Arch::V3),
        #[cfg(target_arch = "x86_64")]
        InstructionSet::Avx512 => pulp::x86::V4::try_new().map(Arch::V4),
        #[cfg(not(target_arch = "x86_64"))]
        InstructionSet::Avx2 | InstructionSet::Avx512 => None,
    }
}

/// Runs the fast kernel over all blocks on the configuration's instruction set.
pub(crate) fn run(
    stream: &GradientStream,
    bank: &PrimitiveBank,
    config: &ResponseConfig,
    blocks: Vec<Block<'_>>,
) -> Result<()> {
    // a configuration holds only instruction sets this CPU runs; Best is the fallback
    let arch = arch(config.instruction_set()).unwrap_or_default();
    let shape = arch.dispatch(ShapeOp);
    run_shaped(arch, shape, stream, bank, config.threads(), blocks)
}

/// As [`run`] on `arch` with a given tile shape (one of those [`BlockOp`] instantiates).
fn run_shaped(
    arch: Arch,
    shape: Shape,
    stream: &GradientStream,
    bank: &PrimitiveBank,
    n_threads: usize,
    blocks: Vec<Block<'_>>,
) -> Result<()> {
    let tiles = Tiles::new(bank, shape.rows)?;
    parallel::for_each(n_threads, blocks, |block| {
        arch.dispatch(BlockOp {
            stream,
            bank,
            tiles: &tiles,
            vectors: shape.vectors,
            block,
        });
    });
    Ok(())
}

struct BlockOp<'a, 'b> {
    stream: &'a GradientStream,
    bank: &'a PrimitiveBank,
    tiles: &'a Tiles,
    vectors: usize,
    block: Block<'b>,
}

impl WithSimd for BlockOp<'_, '_> {
    type Output = ();
    #[inline(always)]
    fn with_simd<S: Simd>(self, simd: S) {
        let d = self.stream.n_dims();
        // Each arm instantiates the kernel for one shape and d; tests add the candidates
        // measured for the AVX2 choice (`tile_candidates`).
        macro_rules! shapes {
            ($(($rows:literal, $vectors:literal)),*) => {
                match (self.tiles.rows, self.vectors, d) {
                    $(
                        ($rows, $vectors, 2) => block::<S, $rows, $vectors, 2>(simd, self),
                        ($rows, $vectors, _) => block::<S, $rows, $vectors, 3>(simd, self),
                    )*
                    (_, _, 2) => block::<S, 2, 4, 2>(simd, self),
                    (_, _, _) => block::<S, 2, 4, 3>(simd, self),
                }
            };
        }
        #[cfg(not(test))]
        shapes!((8, 2), (6, 2), (3, 4));
        #[cfg(test)]
        candidate_shapes!(shapes);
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
        ..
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
    let mut acc = [[zero; D]; V];
    // The stream under the chunk's windows, sliced once so the loop's loads need no
    // bounds checks of their own (the caller checked `t + chunk - 1 + tile.len <= n`).
    let chunk = V * lanes;
    let comps: [&[f64]; DIMS] =
        core::array::from_fn(|k| &stream.comps[k][t..t + tile.len + chunk - 1]);
    for (j, coefs) in (0..tile.len).zip(tile.coefs.chunks_exact(DIMS * D)) {
        for k in 0..DIMS {
            let under = &comps[k][j..j + chunk];
            let e: [S::f64s; V] = core::array::from_fn(|v| load::<S>(under, v * lanes));
            for r in 0..D {
                let p = simd.splat_f64s(coefs[k * D + r]);
                for v in 0..V {
                    acc[v][r] = simd.mul_add_e_f64s(e[v], p, acc[v][r]);
                }
            }
        }
    }
    let chunk = Chunk {
        stream,
        bank,
        tile,
        t,
        c,
        prefix,
    };
    // The guard is checked once per chunk: if any lane was unsure, the chunk is scored
    // again from the same winners, each unsure vector recomputed directly (rare).
    if !settle::<S, D, V>(simd, &chunk, &acc, false, winner, matrix.as_deref_mut()) {
        settle::<S, D, V>(simd, &chunk, &acc, true, winner, matrix);
    }
}

/// What scoring a tile chunk reads.
struct Chunk<'a> {
    stream: &'a GradientStream,
    bank: &'a PrimitiveBank,
    tile: &'a Tile,
    t: usize,
    c: usize,
    prefix: &'a [f64],
}

/// Scores a tile chunk's correlations into the winners (and `R`). Unguarded, it returns
/// `false`, leaving the winners as they were, if any lane needs the direct formula.
#[inline(always)]
fn settle<S: Simd, const D: usize, const V: usize>(
    simd: S,
    chunk: &Chunk<'_>,
    acc: &[[S::f64s; D]; V],
    guarded: bool,
    winner: &mut Winner,
    mut matrix: Option<&mut ArrayViewMut2<'_, f64>>,
) -> bool {
    let Chunk {
        stream,
        bank,
        tile,
        t,
        c,
        prefix,
    } = *chunk;
    let lanes = S::F64_LANES;
    let eps2 = simd.splat_f64s(EPS * EPS);
    let minus_two = simd.splat_f64s(-2.0);
    let guard = simd.splat_f64s(GUARD);
    let (below, above) = (
        simd.splat_f64s(1.0 - 2.0 * TIE),
        simd.splat_f64s(1.0 + 2.0 * TIE),
    );
    let mut unsure_any = simd.less_than_f64s(eps2, simd.splat_f64s(0.0)); // all false
    let mut settled = [(eps2, eps2); V];
    // The winner of each vector of starts stays in registers across the tile's rows (the
    // same updates in the same order as one row at a time, so the same result).
    for ((v, sums), out) in acc.iter().enumerate().zip(&mut settled) {
        let rel = v * lanes;
        let at = c + rel;
        let mut best = load::<S>(&winner.score, at);
        let mut best_index = load::<S>(&winner.index, at);
        let start_energy = load::<S>(prefix, at);
        for ((r, row), &i) in tile.scoring.iter().enumerate().zip(&tile.members) {
            let window = simd.sub_f64s(load::<S>(prefix, at + row.len), start_energy);
            let total = simd.add_f64s(window, simd.splat_f64s(row.energy));
            let mut dist2 = simd.mul_add_e_f64s(sums[r], minus_two, total);
            let unsure = simd.less_than_f64s(dist2, simd.mul_f64s(guard, total));
            if !guarded {
                unsure_any = simd.or_m64s(unsure_any, unsure);
            } else if simd.first_true_m64s(unsure) < lanes {
                dist2 = exact_lanes(simd, stream, bank, i, t + rel);
            }
            let clipped = simd.max_f64s(dist2, eps2);
            // score = 1 / R^2 with R = scale * l / dist
            let score = simd.mul_f64s(clipped, simd.splat_f64s(row.inv_l2));
            let index = simd.splat_f64s(row.index);
            // scores are 1 / R^2, so a relative TIE in R is 2 TIE in the score
            let better = simd.less_than_f64s(score, simd.mul_f64s(best, below));
            let tie = simd.and_m64s(
                simd.less_than_or_equal_f64s(score, simd.mul_f64s(best, above)),
                simd.less_than_f64s(index, best_index),
            );
            let take = simd.or_m64s(better, tie);
            best = simd.min_f64s(score, best);
            best_index = simd.select_f64s(take, index, best_index);
            if let Some(m) = matrix.as_mut() {
                let scaled_l = simd.splat_f64s(row.scaled_l);
                let value = simd.div_f64s(scaled_l, simd.sqrt_f64s(clipped));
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
        *out = (best, best_index);
    }
    if !guarded && simd.first_true_m64s(unsure_any) < lanes {
        return false;
    }
    for (v, &(best, best_index)) in settled.iter().enumerate() {
        store(simd, &mut winner.score, c + v * lanes, best);
        store(simd, &mut winner.index, c + v * lanes, best_index);
    }
    true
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
mod candidates;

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

    pub(super) fn best_shaped(
        arch: Arch,
        shape: Shape,
        stream: &GradientStream,
        bank: &PrimitiveBank,
    ) -> BestResponse {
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
        run_shaped(arch, shape, stream, bank, 1, blocks).unwrap();
        BestResponse { best, response }
    }

    /// Every instruction-set path this CPU can run agrees with the scalar one: the same Q,
    /// and L within 1e-12 relative (FMA and plain multiply-add round differently).
    #[test]
    fn instruction_sets_agree() {
        let (stream, bank) = problem();
        let config = |isa| {
            ResponseConfig::default()
                .with_instruction_set(isa)
                .map(|c| crate::response::best_response(&stream, &bank, &c).unwrap())
        };
        let scalar = config(InstructionSet::Scalar).unwrap();
        let others = [
            InstructionSet::Best,
            InstructionSet::Avx2,
            InstructionSet::Avx512,
        ];
        for other in others.into_iter().filter_map(config) {
            assert_same(&other, &scalar);
        }
    }

    /// Every tile shape the release build instantiates (AVX-512's 8 x 2 too) agrees with
    /// the scalar path on every instruction set this CPU runs, so a host without AVX-512
    /// still runs that shape's code.
    #[test]
    fn tile_shapes_agree() {
        let (stream, bank) = problem();
        let scalar = best_shaped(Arch::Scalar, Shape::new(2, 4), &stream, &bank);
        let arches = InstructionSet::FORCED.into_iter().filter_map(arch);
        for arch in arches {
            for shape in [(8, 2), (6, 2), (3, 4), (2, 4)] {
                let shape = Shape::new(shape.0, shape.1);
                assert_same(&best_shaped(arch, shape, &stream, &bank), &scalar);
            }
        }
    }

    /// The same Q, and L within 1e-12 relative (FMA and plain multiply-add round
    /// differently).
    fn assert_same(other: &BestResponse, scalar: &BestResponse) {
        assert_eq!(other.best, scalar.best);
        for (a, b) in other.response.iter().zip(&scalar.response) {
            assert!((a - b).abs() <= 1e-12 * b.abs().max(1.0), "{a} vs {b}");
        }
    }
}

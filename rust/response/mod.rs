//! The sliding-window response of Eq. 5 and its winner, `Q(t)` and `L(t)`.
//!
//! For a stream of unit gradients `E` (length `n = T - 1`) and N descriptions `P_i` of
//! lengths `l_i`:
//!
//! ```text
//! R_i(t) = s_i l_i / max(dist(E[t .. t + l_i], P_i), eps)  for t = 0 ..= n - l_i, else 0
//! dist(A, B)^2 = sum_j ||A(j) - B(j)||^2                 (Eq. 2 and 3)
//! Q(t) = argmax_i R_i(t) (ties to the lowest i),  L(t) = max_i R_i(t);  Q = -1, L = 0
//!        where no description fits
//! ```
//!
//! **Ties.** Responses that are equal in exact arithmetic (a still window against two
//! descriptions of equal length, say) come out of floating point a few ulp apart, in an
//! order that depends on the summation order. So two responses within a relative [`TIE`]
//! of each other count as tied and the lower index wins; this makes `Q` the same for both
//! kernels and for any correct reference implementation.
//!
//! (`s_i = 1` in the paper's Eq. 5; [`PrimitiveBank::with_scales`] sets other factors.)
//!
//! Two kernels sit behind [`best_response`] and [`responses`]:
//!
//! - [`Kernel::Direct`] evaluates the formula as written, `O(d * sum_i l_i)` per frame.
//! - [`Kernel::Fast`] uses the correlation form `dist^2 = sum ||E||^2 + sum ||P||^2 -
//!   2 sum E.P`: SIMD over consecutive window starts, register tiles of several
//!   descriptions so every loaded gradient serves all of them, runtime CPU-feature dispatch
//!   (AVX-512, AVX2+FMA, NEON, scalar) through `pulp`. The correlation form cancels
//!   catastrophically near an exact match, so wherever it yields
//!   `dist^2 < 1e-4 (sum ||E||^2 + sum ||P||^2)` the kernel recomputes that entry with the
//!   direct formula (see `fast.rs`).
//!
//! Both split time into fixed blocks of 1024 window starts processed in parallel; block
//! boundaries never depend on the number of threads, so results do not either.
//! [`best_response`] never holds the `N x n` matrix: its memory is `O(n)`.

mod bank;
mod direct;
mod fast;
mod parts;

use ndarray::{Array2, ArrayViewMut2, Axis};

pub use bank::PrimitiveBank;
pub use parts::{best_response_part, part_length, responses_part};

use crate::encoding::GradientStream;
use crate::error::{Error, Result};
use crate::{memory, parallel};

/// The floor on the distance in Eq. 5, so an exact match scores `l_i / eps`, not infinity.
pub const EPS: f64 = 1e-9;

/// Relative difference below which two responses are tied (the lower index wins).
pub const TIE: f64 = 1e-11;

/// Window starts per work unit. Fixed, so block boundaries (and results) never depend on the
/// number of threads; a part of a long call ([`best_response_part`]) starts on one.
pub const BLOCK: usize = 1024;

/// What the fallible buffers are called in an allocation error.
const Q: &str = "Q (one per frame)";
const L: &str = "L (one per frame)";
const R: &str = "responses (descriptions x frames)";

/// Which kernel evaluates Eq. 5.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Kernel {
    /// The formula as written: the reference.
    Direct,
    /// The correlation form, vectorised and tiled.
    #[default]
    Fast,
}

/// The instruction set the fast kernel runs on. Every one gives the same `Q`, and `L`
/// within `1e-12` relative of the scalar code's (the vector paths fuse multiply-adds).
/// The decoder's Viterbi step takes one too ([`crate::decoder::Model::with_instruction_set`]),
/// where every one gives the scalar step's bits (no fused multiply-add there).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum InstructionSet {
    /// The widest this CPU runs, detected at run time: AVX-512, AVX2 + FMA, NEON or scalar.
    #[default]
    Best,
    /// Portable scalar code: every CPU.
    Scalar,
    /// x86-64 AVX2 + FMA (x86-64-v3).
    Avx2,
    /// x86-64 AVX-512 (x86-64-v4).
    Avx512,
}

impl InstructionSet {
    /// The ones that can be forced, narrowest first.
    pub const FORCED: [Self; 3] = [Self::Scalar, Self::Avx2, Self::Avx512];

    /// Its name: `"best"`, `"scalar"`, `"avx2"` or `"avx512"`.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Best => "best",
            Self::Scalar => "scalar",
            Self::Avx2 => "avx2",
            Self::Avx512 => "avx512",
        }
    }

    /// Whether this CPU runs it.
    #[must_use]
    pub fn is_available(self) -> bool {
        fast::arch(self).is_some()
    }

    /// Its `pulp` dispatcher, `None` when this CPU does not run it.
    pub(crate) fn arch(self) -> Option<pulp::Arch> {
        fast::arch(self)
    }
}

/// How to evaluate the response.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ResponseConfig {
    kernel: Kernel,
    threads: usize,
    instruction_set: InstructionSet,
}

impl ResponseConfig {
    /// Most threads accepted; more is certainly a mistake.
    pub const MAX_THREADS: usize = 1024;

    /// A configuration. `threads = 0` uses every core (rayon's global pool).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for `threads > MAX_THREADS`.
    pub fn new(kernel: Kernel, threads: usize) -> Result<Self> {
        if threads > Self::MAX_THREADS {
            return Err(Error::InvalidParameter {
                name: "threads",
                expected: "0 (all cores) .. 1024",
                got: threads as f64,
            });
        }
        Ok(Self {
            kernel,
            threads,
            instruction_set: InstructionSet::Best,
        })
    }

    /// The same configuration with the fast kernel forced onto one instruction set (for
    /// benchmarks and tests); `None` when this CPU does not run it.
    #[must_use]
    pub fn with_instruction_set(self, instruction_set: InstructionSet) -> Option<Self> {
        instruction_set.is_available().then_some(Self {
            instruction_set,
            ..self
        })
    }

    /// The instruction set the fast kernel runs on.
    #[must_use]
    pub fn instruction_set(&self) -> InstructionSet {
        self.instruction_set
    }

    /// The kernel.
    #[must_use]
    pub fn kernel(&self) -> Kernel {
        self.kernel
    }

    /// Threads; 0 means every core.
    #[must_use]
    pub fn threads(&self) -> usize {
        self.threads
    }
}

/// `Q(t)` and `L(t)` for `t = 0 .. n - 1`.
#[derive(Debug, Clone, PartialEq)]
pub struct BestResponse {
    /// `Q(t)`: index of the winning description, `-1` where none fits.
    pub best: Vec<i64>,
    /// `L(t)`: the winner's response, `0` where none fits.
    pub response: Vec<f64>,
}

/// The full response matrix and its winner.
#[derive(Debug, Clone, PartialEq)]
pub struct Responses {
    /// `R`, shape `(N, n)`.
    pub responses: Array2<f64>,
    /// `Q` and `L`, as [`best_response`] returns them.
    pub best: BestResponse,
}

fn check_dims(stream: &GradientStream, bank: &PrimitiveBank) -> Result<()> {
    if stream.n_dims() == bank.n_dims() {
        Ok(())
    } else {
        Err(Error::shape(
            "trajectory",
            format!("n_dims {} to match the primitive set", bank.n_dims()),
            &[stream.len() + 1, stream.n_dims()],
        ))
    }
}

/// `Q` and `L` without the `N x n` matrix: memory `O(n)`.
///
/// # Errors
/// [`Error::Shape`] when the stream's `d` differs from the bank's.
///
/// # Examples
/// ```
/// use ndarray::array;
/// use primimit::encoding::GradientStream;
/// use primimit::response::{best_response, PrimitiveBank, ResponseConfig};
/// let up = array![[0.0, -1.0], [0.0, -1.0]];
/// let right = array![[1.0, 0.0], [1.0, 0.0]];
/// let bank = PrimitiveBank::new(&[up.view(), right.view()]).unwrap();
/// let path = array![[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [2.0, -1.0], [2.0, -2.0]];
/// let stream = GradientStream::encode(path.view(), 0.0).unwrap();
/// let winner = best_response(&stream, &bank, &ResponseConfig::default()).unwrap();
/// assert_eq!(winner.best, vec![1, 0, 0, -1]);
/// ```
pub fn best_response(
    stream: &GradientStream,
    bank: &PrimitiveBank,
    config: &ResponseConfig,
) -> Result<BestResponse> {
    check_dims(stream, bank)?;
    let n = stream.len();
    let mut best = memory::filled(Q, &[n], -1_i64)?;
    let mut response = memory::filled(L, &[n], 0.0)?;
    best_response_part(stream, bank, config, 0, &mut best, &mut response)?;
    Ok(BestResponse { best, response })
}

/// The full `(N, n)` response matrix plus `Q` and `L`.
///
/// # Errors
/// [`Error::Shape`] when the stream's `d` differs from the bank's.
pub fn responses(
    stream: &GradientStream,
    bank: &PrimitiveBank,
    config: &ResponseConfig,
) -> Result<Responses> {
    check_dims(stream, bank)?;
    let n = stream.len();
    let mut matrix = memory::zeros(R, (bank.len(), n))?;
    let mut best = memory::filled(Q, &[n], -1_i64)?;
    let mut response = memory::filled(L, &[n], 0.0)?;
    let columns = matrix.view_mut();
    responses_part(stream, bank, config, 0, columns, &mut best, &mut response)?;
    Ok(Responses {
        responses: matrix,
        best: BestResponse { best, response },
    })
}

/// One block of window starts: `t0 .. t0 + best.len()`, its slices of Q and L, and its
/// columns of R when the full matrix is wanted.
pub(crate) struct Block<'a> {
    pub t0: usize,
    pub best: &'a mut [i64],
    pub response: &'a mut [f64],
    pub matrix: Option<ArrayViewMut2<'a, f64>>,
}

/// The kernel over window starts `start .. start + best.len()` (`start` a multiple of
/// [`BLOCK`], so the blocks are those of a whole-stream call and so are the values).
fn run(
    stream: &GradientStream,
    bank: &PrimitiveBank,
    config: &ResponseConfig,
    start: usize,
    best: &mut [i64],
    response: &mut [f64],
    matrix: Option<ArrayViewMut2<'_, f64>>,
) -> Result<()> {
    let mut columns: Vec<Option<ArrayViewMut2<'_, f64>>> = Vec::new();
    if let Some(mut rest) = matrix {
        // split_at keeps the views' lifetime, so each block owns its columns
        while rest.ncols() > BLOCK {
            let (head, tail) = rest.split_at(Axis(1), BLOCK);
            columns.push(Some(head));
            rest = tail;
        }
        columns.push(Some(rest));
    }
    columns.resize_with(best.len().div_ceil(BLOCK), || None);
    let blocks: Vec<Block<'_>> = best
        .chunks_mut(BLOCK)
        .zip(response.chunks_mut(BLOCK))
        .zip(columns)
        .enumerate()
        .map(|(b, ((best, response), matrix))| Block {
            t0: start + b * BLOCK,
            best,
            response,
            matrix,
        })
        .collect();
    match config.kernel() {
        Kernel::Direct => {
            parallel::for_each(config.threads(), blocks, |block| {
                direct::block(stream, bank, block);
            });
            Ok(())
        }
        Kernel::Fast => fast::run(stream, bank, config, blocks),
    }
}

/// `dist^2` of the window at `t` against description `i`, by the direct formula (Eq. 2, 3).
/// The caller guarantees the window fits: `t + l_i <= n`.
#[inline]
pub(crate) fn direct_distance2(
    stream: &GradientStream,
    bank: &PrimitiveBank,
    i: usize,
    t: usize,
) -> f64 {
    let l = bank.lengths()[i];
    debug_assert!(t + l <= stream.len());
    let mut sum = 0.0;
    for j in 0..l {
        for (k, comp) in stream.comps.iter().enumerate() {
            let diff = comp[t + j] - bank.coef(i, j, k);
            sum += diff * diff;
        }
    }
    sum
}

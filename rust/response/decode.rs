//! Segmental decoding of calibrated responses: the `"calibrated"` mode's classifier.
//!
//! Instead of taking the winner of Eq. 5 frame by frame, the stream is explained by a
//! sequence of non-overlapping description windows chosen to maximise a total gain. A
//! window of description `i` (length `l_i`) starting at gradient `s` gains
//!
//! ```text
//! g_i(s) = l_i (1 - dist_i(s)^2 / (kappa mu_i)) - penalty
//! ```
//!
//! where `dist_i(s)` is the Eq. 3 distance, `mu_i` the chance level of `dist_i^2` (its
//! expectation against random unit gradients, `l_i + sum ||P_i||^2`, computed by the
//! caller), `kappa` in (0, 1] the fraction of chance below which a window is worth
//! explaining, and `penalty >= 0` a cost per segment (so one long description beats a chain
//! of short ones that fit only slightly better). [`decode_with_boundaries`] scales the cost
//! per window by the caller's factors `c_k` in [0, 1] at the window's two ends, so
//! a window from `s` to `s + l_i` pays `penalty max(c_s, c_{s + l_i})` (a window between
//! two points where the movement stops can be cheaper than one that starts or ends in
//! mid-flight). Gradients no window explains gain 0. The optimum is a dynamic programme over gradient positions `k = 0 ..= n`:
//!
//! ```text
//! V(0) = 0,  V(k) = max(V(k - 1), max_{i : l_i <= k} V(k - l_i) + g_i(k - l_i))
//! ```
//!
//! solved forwards ("push": each window start `s` relaxes `V(s + l_i)`), ties resolved in
//! favour of skipping, then the lowest description index, so the result is deterministic.
//! Distances come from the response kernel ([`super::responses`]) on its blocks of window
//! starts (so the values are the whole-stream kernel's). The blocks run in parallel: each
//! computes its `N x block` responses into a reused buffer and keeps only the windows that
//! gain (about 8 per start of the 145 in the calibrated mode at 10^6 frames); the serial
//! programme relaxes those, one round of blocks while the next round is being computed.
//! Memory is `O(n + N * block * threads + windows per round)`.

use std::sync::{Mutex, PoisonError};

use ndarray::{Array2, ArrayView2, Axis, Slice};

use crate::encoding::GradientStream;
use crate::error::{Error, Result};
use crate::interrupt::Stop;

use super::{responses_into, PrimitiveBank, ResponseConfig, BLOCK};
use crate::{memory, parallel};

/// Pruning bounds of [`decode_with_boundaries`]: one per share of the penalty, from the
/// cheapest boundary factor to 1.
const BOUND_LEVELS: usize = 8;

/// Kernel blocks per round of [`decode_with_boundaries`]: the windows worth relaxing of two
/// rounds are held at once (the one being relaxed, the one being found; in the calibrated
/// mode about 8 per start, 24 bytes each: ~3 MB a round), so memory does not grow with the
/// stream. Measured at 10^6 frames (calibrated mode, 2 threads, `_core.decode` medians of
/// 5 in one run): 16 and 64 blocks both 0.31 to 0.33 s, peak RSS of `classify` 166 and
/// 175 MiB (main: 158 MiB); all blocks in one round 0.33 to 0.35 s and 252 MiB; rounds
/// of 16 or 64 without relaxing one round while finding the next 0.39 to 0.44 s.
const ROUND: usize = 16;

/// What the fallible buffers of the decoding are called in an allocation error.
const WINDOWS: &str = "decoding windows of positive gain (up to descriptions x block)";
const BUFFER: &str = "decoding responses (descriptions x block)";

/// A window of positive gain that ends inside the stream.
#[derive(Clone, Copy)]
struct Candidate {
    start: usize,
    index: usize,
    gain: f64,
}

/// Parameters of the gain; build with [`DecodeConfig::new`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DecodeConfig {
    kappa: f64,
    penalty: f64,
}

impl DecodeConfig {
    /// Validates `kappa` in (0, 1] and `penalty >= 0` (both finite).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming `kappa` or `penalty`.
    pub fn new(kappa: f64, penalty: f64) -> Result<Self> {
        if !(kappa > 0.0 && kappa <= 1.0) {
            return Err(Error::InvalidParameter {
                name: "kappa",
                expected: "a number in (0, 1]",
                got: kappa,
            });
        }
        if !(penalty.is_finite() && penalty >= 0.0) {
            return Err(Error::InvalidParameter {
                name: "penalty",
                expected: "a finite number >= 0",
                got: penalty,
            });
        }
        Ok(Self { kappa, penalty })
    }

    /// The chance fraction `kappa`.
    #[must_use]
    pub fn kappa(&self) -> f64 {
        self.kappa
    }

    /// The per-segment cost.
    #[must_use]
    pub fn penalty(&self) -> f64 {
        self.penalty
    }
}

/// The decoded windows, ordered by start, disjoint: window `j` explains gradients
/// `starts[j] .. starts[j] + l_{indices[j]}`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Decoded {
    /// First gradient of each window.
    pub starts: Vec<usize>,
    /// Description (bank index) of each window.
    pub indices: Vec<usize>,
    /// Gain `g_i(s)` of each window (> 0).
    pub gains: Vec<f64>,
}

/// The gain of a window from its Eq. 5 response `r = l / max(dist, eps)` (scales 1), with
/// the cost `penalty` (the configured one times the window's boundary factor).
fn gain(r: f64, l: f64, mu: f64, kappa: f64, penalty: f64) -> f64 {
    let dist = l / r;
    l * (1.0 - dist * dist / (kappa * mu)) - penalty
}

/// The response below which a window of length `l` and chance `mu` cannot gain: `g > 0`
/// needs `dist^2 < kappa mu (1 - penalty / l)`. Infinite when no fit can pay the penalty.
fn least_response(l: f64, mu: f64, kappa: f64, penalty: f64) -> f64 {
    let room = kappa * mu * (1.0 - penalty / l);
    if room > 0.0 {
        l / room.sqrt()
    } else {
        f64::INFINITY
    }
}

/// The gains of windows and their pruning bounds: a window starting where the boundary
/// factor is `c` pays at least `penalty c`, so it cannot gain unless its response exceeds
/// the bound of that share; bounds for [`BOUND_LEVELS`] shares from the cheapest factor to
/// 1, each start taking the largest share not above its own factor (the last: the full
/// penalty).
struct Gains<'a> {
    lengths: &'a [usize],
    chance: &'a [f64],
    kappa: f64,
    penalty: f64,
    boundaries: Option<&'a [f64]>,
    shares: Vec<f64>,
    /// `bounds[i][j]`: the least response of description `i` that can gain at share `j`.
    bounds: Vec<[f64; BOUND_LEVELS]>,
}

impl<'a> Gains<'a> {
    fn new(
        lengths: &'a [usize],
        chance: &'a [f64],
        config: &DecodeConfig,
        boundaries: Option<&'a [f64]>,
    ) -> Self {
        let (kappa, penalty) = (config.kappa, config.penalty);
        let cheapest = boundaries.map_or(1.0, |c| c.iter().copied().fold(1.0, f64::min));
        #[allow(clippy::cast_precision_loss)] // a few levels, lengths far below 2^52
        let shares: Vec<f64> = (0..BOUND_LEVELS)
            .map(|j| cheapest + (1.0 - cheapest) * j as f64 / (BOUND_LEVELS - 1) as f64)
            .map(|share| share.min(1.0))
            .collect();
        #[allow(clippy::cast_precision_loss)] // lengths are far below 2^52
        let bounds = lengths
            .iter()
            .zip(chance)
            .map(|(&l, &mu)| {
                core::array::from_fn(|j| least_response(l as f64, mu, kappa, penalty * shares[j]))
            })
            .collect();
        Self {
            lengths,
            chance,
            kappa,
            penalty,
            boundaries,
            shares,
            bounds,
        }
    }

    /// The bound level of windows starting at gradient `s`.
    fn level(&self, s: usize) -> usize {
        match self.boundaries {
            None => BOUND_LEVELS - 1,
            Some(c) if c[s] >= 1.0 => BOUND_LEVELS - 1,
            // the largest j with shares[j] <= c (shares[0] = cheapest <= c)
            Some(c) => self
                .shares
                .iter()
                .rposition(|&share| share <= c[s])
                .unwrap_or(0),
        }
    }

    /// The windows of positive gain among the responses `rows` (`N x m`, starts `s0 ..
    /// s0 + m`) that end inside the stream of `n` gradients, ordered by start, then
    /// description.
    fn windows(&self, rows: ArrayView2<'_, f64>, s0: usize, n: usize) -> Result<Vec<Candidate>> {
        let m = rows.ncols();
        let levels: Vec<usize> = (s0..s0 + m).map(|s| self.level(s)).collect();
        // found description by description; `per_start[u]` counts those starting at s0 + u
        let mut found = Vec::new();
        let mut per_start = vec![0_usize; m + 1];
        for (i, row) in rows.outer_iter().enumerate() {
            let l = self.lengths[i];
            let least = &self.bounds[i];
            // only windows that end inside the stream (the other entries are stale)
            let fit = (n + 1).saturating_sub(s0 + l).min(m);
            // the rows of the decoder's buffer are contiguous; a copy otherwise
            let copy: Vec<f64>;
            let row = if let Some(row) = row.to_slice() {
                row
            } else {
                copy = row.to_vec();
                &copy
            };
            for (u, &response) in row.iter().enumerate().take(fit) {
                if response <= least[levels[u]] {
                    continue;
                }
                let (s, k) = (s0 + u, s0 + u + l);
                let cost = self
                    .boundaries
                    .map_or(self.penalty, |c| self.penalty * c[s].max(c[k]));
                #[allow(clippy::cast_precision_loss)] // lengths are far below 2^52
                let g = gain(response, l as f64, self.chance[i], self.kappa, cost);
                if g > 0.0 {
                    // up to N x block of them: fallible, as every size from the input
                    let window = Candidate {
                        start: s,
                        index: i,
                        gain: g,
                    };
                    memory::push(WINDOWS, &mut found, window)?;
                    per_start[u + 1] += 1;
                }
            }
        }
        // a stable counting sort by start keeps the descriptions' order within each start
        for u in 0..m {
            per_start[u + 1] += per_start[u];
        }
        let mut sorted = memory::copied(WINDOWS, &found)?;
        for w in found {
            let at = &mut per_start[w.start - s0];
            sorted[*at] = w;
            *at += 1;
        }
        Ok(sorted)
    }
}

/// The checks of [`decode_with_boundaries`]: `n` gradients, `descriptions` in the bank.
fn check_inputs(
    n: usize,
    descriptions: usize,
    chance: &[f64],
    boundaries: Option<&[f64]>,
) -> Result<()> {
    if let Some(c) = boundaries {
        if c.len() != n + 1 {
            return Err(Error::shape(
                "boundaries",
                format!("one factor per gradient position ({})", n + 1),
                &[c.len()],
            ));
        }
        if let Some(&bad) = c.iter().find(|&&f| !(0.0..=1.0).contains(&f)) {
            return Err(Error::InvalidParameter {
                name: "boundaries",
                expected: "factors in [0, 1]",
                got: bad,
            });
        }
    }
    if chance.len() != descriptions {
        return Err(Error::shape(
            "chance",
            format!("one chance level per description ({descriptions})"),
            &[chance.len()],
        ));
    }
    if let Some(&bad) = chance.iter().find(|&&m| !(m.is_finite() && m > 0.0)) {
        return Err(Error::InvalidParameter {
            name: "chance",
            expected: "finite levels > 0",
            got: bad,
        });
    }
    Ok(())
}

/// Decodes a stream into the best-gain sequence of description windows.
///
/// `chance` holds `mu_i` per description (> 0, finite). The bank's scales must be 1.
///
/// # Errors
/// [`Error::Shape`] when `chance` does not have one entry per description or the stream's
/// `d` differs from the bank's; [`Error::InvalidParameter`] for a `mu_i` that is not
/// finite and positive.
///
/// # Examples
/// ```
/// use ndarray::array;
/// use primimit::encoding::GradientStream;
/// use primimit::response::{decode, DecodeConfig, PrimitiveBank, ResponseConfig};
/// let right = array![[1.0, 0.0], [1.0, 0.0]];
/// let bank = PrimitiveBank::new(&[right.view()]).unwrap();
/// let path = array![[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [3.0, 0.0], [4.0, 0.0]];
/// let stream = GradientStream::encode(path.view(), 0.0).unwrap();
/// let config = DecodeConfig::new(0.5, 0.0).unwrap();
/// let out = decode(&stream, &bank, &[4.0], &config, &ResponseConfig::default()).unwrap();
/// assert_eq!(out.starts, vec![0, 2]);
/// ```
pub fn decode(
    stream: &GradientStream,
    bank: &PrimitiveBank,
    chance: &[f64],
    config: &DecodeConfig,
    response_config: &ResponseConfig,
) -> Result<Decoded> {
    decode_with_boundaries(stream, bank, chance, config, response_config, None)
}

/// As [`decode`], the cost of a window from `s` to `k` scaled by `max(c[s], c[k])`.
///
/// `boundaries` holds one factor `c` per gradient position `0 ..= n` (in [0, 1]); `None`
/// is all ones ([`decode`]).
///
/// # Errors
/// As [`decode`]; [`Error::Shape`] when `boundaries` does not have `n + 1` entries,
/// [`Error::InvalidParameter`] for a factor outside [0, 1].
///
/// # Examples
/// ```
/// use ndarray::array;
/// use primimit::encoding::GradientStream;
/// use primimit::response::{decode_with_boundaries, DecodeConfig, PrimitiveBank, ResponseConfig};
/// let right = array![[1.0, 0.0], [1.0, 0.0]];
/// let bank = PrimitiveBank::new(&[right.view()]).unwrap();
/// let path = array![[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]];
/// let stream = GradientStream::encode(path.view(), 0.0).unwrap();
/// // a perfect fit of 2 gradients gains 2: it cannot pay a penalty of 3, but half of it
/// let config = DecodeConfig::new(0.5, 3.0).unwrap();
/// let rc = ResponseConfig::default();
/// assert!(decode_with_boundaries(&stream, &bank, &[4.0], &config, &rc, None)?.starts.is_empty());
/// let cheap = [0.5, 1.0, 0.5];
/// let out = decode_with_boundaries(&stream, &bank, &[4.0], &config, &rc, Some(&cheap))?;
/// assert_eq!(out.starts, vec![0]);
/// # Ok::<(), primimit::error::Error>(())
/// ```
pub fn decode_with_boundaries(
    stream: &GradientStream,
    bank: &PrimitiveBank,
    chance: &[f64],
    config: &DecodeConfig,
    response_config: &ResponseConfig,
    boundaries: Option<&[f64]>,
) -> Result<Decoded> {
    let never = Stop::new();
    decode_with_stop(
        stream,
        bank,
        chance,
        config,
        response_config,
        boundaries,
        &never,
    )
}

/// As [`decode_with_boundaries`], checking `stop` between rounds of blocks (a few
/// milliseconds of work each), so another thread can end a long call early.
///
/// # Errors
/// As [`decode_with_boundaries`]; [`Error::Interrupted`] once `stop` is requested;
/// [`Error::Allocation`] when a buffer that grows with the input (the `N x block`
/// responses, the windows of positive gain, the programme's `n + 1` values) does not fit.
pub fn decode_with_stop(
    stream: &GradientStream,
    bank: &PrimitiveBank,
    chance: &[f64],
    config: &DecodeConfig,
    response_config: &ResponseConfig,
    boundaries: Option<&[f64]>,
    stop: &Stop,
) -> Result<Decoded> {
    check_inputs(stream.len(), bank.len(), chance, boundaries)?;
    let n = stream.len();
    let gains = Gains::new(bank.lengths(), chance, config, boundaries);
    // the windows worth relaxing, found block by block in parallel (the kernel's blocks of
    // BLOCK starts, so the responses are the whole-stream kernel's), each block's ordered
    // by start, then description: the order in which the programme relaxes them
    let serial = ResponseConfig::new(response_config.kernel(), 1)?;
    let tasks: Vec<(usize, usize)> = (0..n)
        .step_by(BLOCK)
        .map(|s0| (s0, (s0 + BLOCK).min(n)))
        .collect();
    // response buffers (N x BLOCK), reused by the blocks of every round
    let spare = Mutex::new(Vec::<Array2<f64>>::new());
    let windows_of = |(s0, s1): (usize, usize)| {
        let end = (s1 + bank.max_length()).min(n);
        let piece = GradientStream {
            comps: stream
                .comps
                .iter()
                .map(|c| memory::copied("decoded stream piece", &c[s0..end]))
                .collect::<Result<_>>()?,
            energy: memory::copied("decoded stream piece", &stream.energy[s0..end])?,
        };
        let taken = spare.lock().unwrap_or_else(PoisonError::into_inner).pop();
        let mut buffer = match taken {
            Some(buffer) => buffer,
            None => memory::zeros(BUFFER, (bank.len(), BLOCK.min(n)))?,
        };
        let mut rows = buffer.slice_axis_mut(Axis(1), Slice::from(..s1 - s0));
        let found = responses_into(&piece, bank, &serial, rows.view_mut())
            .and_then(|()| gains.windows(rows.view(), s0, n));
        spare
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .push(buffer);
        found
    };
    let lengths = bank.lengths();
    // value[k]: best total gain over gradients 0 .. k; back[k]: the window ending at k
    // (description index + 1), 0 when gradient k - 1 is left unexplained.
    let mut value = memory::filled(
        "decoding values (one per gradient)",
        &[n + 1],
        f64::NEG_INFINITY,
    )?;
    let mut back = memory::filled(
        "decoding back-pointers (one per gradient)",
        &[n + 1],
        0_usize,
    )?;
    value[0] = 0.0;
    let mut s = 0;
    // the programme relaxes one round's windows while the next round's are being found
    let mut relax = |found: Vec<Result<Vec<Candidate>>>| -> Result<()> {
        for block in found {
            let block = block?;
            let mut windows = block.iter().peekable();
            let s1 = (s + BLOCK).min(n);
            while s < s1 {
                let here = value[s];
                if here > value[s + 1] {
                    value[s + 1] = here;
                    back[s + 1] = 0;
                }
                while let Some(w) = windows.next_if(|w| w.start == s) {
                    let k = s + lengths[w.index];
                    let candidate = here + w.gain;
                    if candidate > value[k] {
                        value[k] = candidate;
                        back[k] = w.index + 1;
                    }
                }
                s += 1;
            }
        }
        Ok(())
    };
    let threads = response_config.threads();
    let mut pending = Vec::new();
    for round in tasks.chunks(ROUND) {
        stop.check()?;
        let (found, relaxed) = parallel::join(
            threads,
            || parallel::map(threads, round.to_vec(), windows_of),
            || relax(std::mem::take(&mut pending)),
        );
        relaxed?;
        pending = found;
    }
    relax(pending)?;
    Ok(traceback(&value, &back, lengths))
}

/// The windows of the programme's optimum, from its values and back-pointers.
fn traceback(value: &[f64], back: &[usize], lengths: &[usize]) -> Decoded {
    let mut out = Decoded::default();
    let mut k = value.len() - 1;
    while k > 0 {
        match back[k] {
            0 => k -= 1,
            b => {
                let i = b - 1;
                let s = k - lengths[i];
                out.starts.push(s);
                out.indices.push(i);
                out.gains.push(value[k] - value[s]);
                k = s;
            }
        }
    }
    out.starts.reverse();
    out.indices.reverse();
    out.gains.reverse();
    out
}

#[cfg(test)]
mod tests;

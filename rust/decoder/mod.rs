//! The decoder: one dynamic programme that explains an end-point stream as a sequence of
//! description segments, idle runs and unexplained frames (DESIGN.md section 6b).
//!
//! - `prepare`: smoothing and the noise floor turn positions into unit gradients;
//! - [`model`]: every description a chain of states, a loop a cyclic chain with a lap to
//!   run before it may end;
//! - `viterbi`: the forward pass and the segment-level traceback;
//! - `align`: each segment's alignment, turns, laid path and confidence.
//!
//! A frame `g` on a state with gradient `p` costs `||g - p||^2 - w kappa (1 + ||p||^2)`:
//! its squared distance against `kappa` times the chance level (the expected squared
//! distance of a random unit gradient), so a frame explained better than that gains. The
//! frame's weight `w = min(1, step / typical step)` (its step length against the median
//! moving step of the stream) makes the credit follow the path covered while disagreement
//! counts in every frame: a hand that nearly stops to turn back (a cusp) earns a loop
//! nothing for the turn its direction makes there, and a slow stretch is neither evidence
//! for nor against. The idle state
//! is the zero gradient (a still hand gains `kappa`), unexplained frames cost 0, entering a
//! description costs `segment_cost`. Streams with NaN rows (tracker gaps) are decoded run
//! by run; runs and segments are processed in parallel, with results identical for any
//! number of threads.
//!
//! # Examples
//! ```
//! use ndarray::Array2;
//! use primimit::decoder::{decode, DecoderConfig, Model};
//! let right = Array2::from_shape_fn((20, 2), |(_, c)| if c == 0 { 1.0 } else { 0.0 });
//! let up = Array2::from_shape_fn((20, 2), |(_, c)| if c == 1 { -1.0 } else { 0.0 });
//! let model = Model::new(&[right.view(), up.view()], &[0, 1], &DecoderConfig::default()).unwrap();
//! // 30 frames right, then 30 frames up (y down)
//! let path = Array2::from_shape_fn((60, 2), |(t, c)| match (t < 30, c) {
//!     (true, 0) => t as f64,
//!     (true, _) => 0.0,
//!     (false, 0) => 29.0,
//!     (false, _) => -((t - 29) as f64),
//! });
//! let decoding = decode(path.view(), &model, 1).unwrap();
//! let names: Vec<usize> = decoding.segments.iter().map(|s| s.description).collect();
//! assert_eq!(names, vec![0, 1]);
//! ```

mod align;
mod config;
pub mod model;
mod prepare;
mod shape;
mod viterbi;

use ndarray::{ArrayView2, Axis};

pub use config::DecoderConfig;
pub use model::{DescriptionModel, Model};

use crate::error::{Error, Result};
use crate::interrupt::Stop;
use crate::parallel;
use viterbi::{forward, traceback, Ended};

/// One decoded segment of a description.
#[derive(Debug, Clone, PartialEq)]
pub struct DecodedSegment {
    /// The description.
    pub description: usize,
    /// Its first gradient (it explains position frames `first ..= last + 1`).
    pub first: usize,
    /// Its last gradient.
    pub last: usize,
    /// Its cost, segment cost included (negative: it explains the frames better than
    /// nothing).
    pub cost: f64,
    /// Its confidence in [0, 1] (the segment's cost against the best explanation of its frames by other kinds; `docs/decoder.md`).
    pub confidence: f64,
    /// Laps (cyclic) or passes (linear) of the description it ran.
    pub turns: f64,
    /// The description's phase (state of its lap or chain) at each gradient.
    pub phases: Vec<usize>,
    /// The description's path laid along the alignment, `(last - first + 2) x d` row-major,
    /// in the description's own units (unit steps).
    pub positions: Vec<f64>,
}

/// One finite run of the stream and what its preparation measured.
#[derive(Debug, Clone, PartialEq)]
pub struct Run {
    /// First position frame.
    pub first_frame: usize,
    /// Last position frame (inclusive).
    pub last_frame: usize,
    /// White-noise standard deviation, trajectory units.
    pub jitter: f64,
    /// Step length below which a step is no motion, trajectory units.
    pub floor: f64,
}

/// The decoder's explanation of a stream of `n` positions (`n - 1` gradients).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Decoding {
    /// The description segments, ordered by first gradient.
    pub segments: Vec<DecodedSegment>,
    /// Per gradient: `true` where the idle state explains it.
    pub idle: Vec<bool>,
    /// The finite runs decoded (runs of one frame have no gradient and are skipped).
    pub runs: Vec<Run>,
}

/// Runs of finite rows `[a, b)` with at least two rows; a non-finite value other than NaN
/// is an error.
fn finite_runs(trajectory: ArrayView2<'_, f64>) -> Result<Vec<(usize, usize)>> {
    let mut runs = Vec::new();
    let mut start = None;
    for (t, row) in trajectory.axis_iter(Axis(0)).enumerate() {
        if let Some(&value) = row.iter().find(|v| v.is_infinite()) {
            return Err(Error::NonFinite {
                name: "trajectory",
                frame: t,
                value,
            });
        }
        let finite = row.iter().all(|v| v.is_finite());
        match (finite, start) {
            (true, None) => start = Some(t),
            (false, Some(a)) => {
                if t - a >= 2 {
                    runs.push((a, t));
                }
                start = None;
            }
            _ => {}
        }
    }
    if let Some(a) = start {
        if trajectory.nrows() - a >= 2 {
            runs.push((a, trajectory.nrows()));
        }
    }
    Ok(runs)
}

/// Checks a trajectory is `(n_frames >= 2, d)` with the model's `d`; returns `n_frames`.
fn check_shape(trajectory: ArrayView2<'_, f64>, model: &Model) -> Result<usize> {
    let (n, d) = trajectory.dim();
    if d != model.n_dims || n < 2 {
        return Err(Error::shape(
            "trajectory",
            format!("shape (n_frames >= 2, {})", model.n_dims),
            &[n, d],
        ));
    }
    Ok(n)
}

/// Decodes a `(n_frames, d)` trajectory against `model` on `threads` threads (0: every
/// core). NaN rows split the stream into runs decoded on their own.
///
/// # Errors
/// [`Error::Shape`] for fewer than two frames or `d` not the model's, [`Error::NonFinite`]
/// for an infinite value; [`Error::Allocation`] when a buffer that grows with the stream
/// (the forward pass's record, a segment's alignment) does not fit in memory.
pub fn decode(trajectory: ArrayView2<'_, f64>, model: &Model, threads: usize) -> Result<Decoding> {
    decode_with_stop(trajectory, model, threads, &Stop::new())
}

/// As [`decode`], checking `stop` every thousand frames or so, so another thread can end a
/// long call early.
///
/// # Errors
/// As [`decode`]; [`Error::Interrupted`] once `stop` is requested.
pub fn decode_with_stop(
    trajectory: ArrayView2<'_, f64>,
    model: &Model,
    threads: usize,
    stop: &Stop,
) -> Result<Decoding> {
    let n = check_shape(trajectory, model)?;
    let runs = finite_runs(trajectory)?;
    let pieces = parallel::map(threads, runs, |(a, b)| {
        let path: Vec<f64> = trajectory
            .outer_iter()
            .skip(a)
            .take(b - a)
            .flat_map(|row| row.to_vec())
            .collect();
        decode_run(&path, a, model, threads, stop)
    });
    let mut out = Decoding {
        idle: vec![false; n - 1],
        ..Decoding::default()
    };
    for piece in pieces {
        let (run, segments, idle) = piece?;
        for (t, flag) in idle.into_iter().enumerate() {
            out.idle[run.first_frame + t] = flag;
        }
        out.segments.extend(segments);
        out.runs.push(run);
    }
    Ok(out)
}

/// The gradients and weights `decode` reads for a finite `(n, d)` trajectory, for tests.
///
/// # Errors
/// As [`decode`], and [`Error::NonFinite`] for any NaN.
pub fn prepared(trajectory: ArrayView2<'_, f64>, model: &Model) -> Result<(Vec<f64>, Vec<f64>)> {
    check_shape(trajectory, model)?;
    crate::encoding::check_finite("trajectory", trajectory)?;
    let path: Vec<f64> = trajectory.iter().copied().collect();
    let p = prepare::prepare(&path, model.n_dims, model.smoothing, model.floor_sigmas);
    Ok((p.gradients, p.weights))
}

/// One finite run (`path` row-major, first frame `offset`).
fn decode_run(
    path: &[f64],
    offset: usize,
    model: &Model,
    threads: usize,
    stop: &Stop,
) -> Result<(Run, Vec<DecodedSegment>, Vec<bool>)> {
    let d = model.n_dims;
    let frames = path.len() / d;
    let prepared = prepare::prepare(path, d, model.smoothing, model.floor_sigmas);
    let (g, w) = (&prepared.gradients, &prepared.weights);
    let everything = vec![true; model.descriptions.len()];
    let pieces = traceback(&forward(model, g, w, &everything, stop)?);
    let mut idle = vec![false; frames - 1];
    let mut wanted = Vec::new();
    for piece in pieces {
        match piece.ended {
            Ended::Idle => idle[piece.first..=piece.last].fill(true),
            Ended::Description(i) => wanted.push((i, piece)),
            Ended::Unexplained => {}
        }
    }
    let segments = parallel::map(threads, wanted, |(i, piece)| {
        let frames = &g[piece.first * d..(piece.last + 1) * d];
        let weights = &w[piece.first..=piece.last];
        let alignment = align::align(model, i, frames, weights)?;
        Ok(DecodedSegment {
            description: i,
            first: offset + piece.first,
            last: offset + piece.last,
            cost: piece.cost,
            confidence: align::confidence(model, i, frames, weights, piece.cost, stop)?,
            turns: alignment.turns,
            phases: alignment.phases,
            positions: alignment.positions,
        })
    });
    let segments = segments.into_iter().collect::<Result<_>>()?;
    let run = Run {
        first_frame: offset,
        last_frame: offset + frames - 1,
        jitter: prepared.jitter,
        floor: prepared.floor,
    };
    Ok((run, segments, idle))
}

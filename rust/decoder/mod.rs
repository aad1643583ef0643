//! The decoder: one dynamic programme that explains an end-point stream as a sequence of
//! description segments, idle runs and unexplained frames (DESIGN.md section 6b).
//!
//! - `prepare`: smoothing and the noise floor turn positions into unit gradients, read
//!   in equal steps of path length (samples);
//! - [`model`]: every description a chain of states per tempo, a loop a cyclic chain with
//!   a lap to run before it may end;
//! - `viterbi`: the forward pass and the segment-level traceback over the samples;
//! - `align`: each segment's alignment, turns, laid path and confidence.
//!
//! A sample `g` on a state with gradient `p` costs `||g - p||^2 - w kappa (1 + ||p||^2)`:
//! its squared distance against `kappa` times the chance level (the expected squared
//! distance of a random unit gradient), so a sample explained better than that gains. A
//! sample of path has weight `w = 1`; a still frame is one zero sample of weight 0 (it
//! earns no credit, and costs `||p||^2` on a description). The idle state is the zero
//! gradient (a still sample gains `kappa`; with a `rest_radius`, so does a sample that
//! winds about where the hand stood still), unexplained samples cost 0, entering a
//! description costs `segment_cost`. Pieces of the traceback are mapped back to frames
//! (`piece_frames`). Streams with NaN rows (tracker gaps) are decoded run by run; runs
//! and segments are processed in parallel, with results identical for any number of
//! threads.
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
//! let decoding = decode(path.view(), &model, 1, None).unwrap();
//! let names: Vec<usize> = decoding.segments.iter().map(|s| s.description).collect();
//! assert_eq!(names, vec![0, 1]);
//! ```

mod active;
mod align;
mod config;
mod dense;
pub mod model;
mod prepare;
mod shape;
mod stream;
mod stream_config;
mod stream_window;
mod viterbi;

use ndarray::{ArrayView2, Axis};

pub use config::DecoderConfig;
pub use model::{DescriptionModel, Model};
pub use prepare::Levels;
pub use stream::{Stream, StreamOutput};
pub use stream_config::StreamConfig;

use crate::error::{Error, Result};
use crate::interrupt::Stop;
use crate::parallel;
use viterbi::{forward, traceback, Ended, Piece, Read};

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
    /// The extent the sampling step is a fraction of, trajectory units.
    pub extent: f64,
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

/// Checks a workspace extent is finite and positive.
fn check_extent(extent: Option<f64>) -> Result<()> {
    match extent {
        Some(e) if !(e.is_finite() && e > 0.0) => Err(Error::InvalidParameter {
            name: "extent",
            expected: "a finite number > 0",
            got: e,
        }),
        _ => Ok(()),
    }
}

/// Checks given levels: an extent finite and positive, a floor finite and `>= 0`.
fn check_levels(levels: Levels) -> Result<()> {
    check_extent(levels.extent)?;
    match levels.floor {
        Some(f) if !(f.is_finite() && f >= 0.0) => Err(Error::InvalidParameter {
            name: "floor",
            expected: "a finite number >= 0",
            got: f,
        }),
        _ => Ok(()),
    }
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
/// core). NaN rows split the stream into runs decoded on their own. `extent` is the size
/// of the performer's workspace in the trajectory's units, which sets the sampling step
/// (`sample_step` of it); `None` takes each run's own robust extent.
///
/// # Errors
/// [`Error::Shape`] for fewer than two frames or `d` not the model's, [`Error::NonFinite`]
/// for an infinite value, [`Error::InvalidParameter`] for an `extent` not finite and
/// positive; [`Error::Allocation`] when a buffer that grows with the stream (the forward
/// pass's record, a segment's alignment) does not fit in memory.
pub fn decode(
    trajectory: ArrayView2<'_, f64>,
    model: &Model,
    threads: usize,
    extent: Option<f64>,
) -> Result<Decoding> {
    decode_with_stop(trajectory, model, threads, extent, &Stop::new())
}

/// As [`decode`], checking `stop` every thousand samples or so, so another thread can end
/// a long call early.
///
/// # Errors
/// As [`decode`]; [`Error::Interrupted`] once `stop` is requested.
pub fn decode_with_stop(
    trajectory: ArrayView2<'_, f64>,
    model: &Model,
    threads: usize,
    extent: Option<f64>,
    stop: &Stop,
) -> Result<Decoding> {
    let levels = Levels {
        floor: None,
        extent,
    };
    decode_given(trajectory, model, threads, levels, stop)
}

/// As [`decode_with_stop`], with the noise floor (smoothed step length, trajectory units)
/// and the extent given or measured per run ([`Levels`]): what a [`Stream`] reproduces.
///
/// # Errors
/// As [`decode_with_stop`]; [`Error::InvalidParameter`] for a floor not finite and `>= 0`.
pub fn decode_given(
    trajectory: ArrayView2<'_, f64>,
    model: &Model,
    threads: usize,
    levels: Levels,
    stop: &Stop,
) -> Result<Decoding> {
    let n = check_shape(trajectory, model)?;
    check_levels(levels)?;
    let runs = finite_runs(trajectory)?;
    let pieces = parallel::map(threads, runs, |(a, b)| {
        let path: Vec<f64> = trajectory
            .outer_iter()
            .skip(a)
            .take(b - a)
            .flat_map(|row| row.to_vec())
            .collect();
        decode_run(&path, a, model, (threads, levels), stop)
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

/// The samples [`decode`] reads of one finite stream ([`prepared`]).
#[derive(Debug, Clone, PartialEq)]
pub struct SampledStream {
    /// Per sample its gradient, `m x d` row-major.
    pub gradients: Vec<f64>,
    /// Per sample its weight (1 a step of path, 0 a still frame).
    pub weights: Vec<f64>,
    /// Per sample its frame (gradient index).
    pub frame: Vec<usize>,
    /// Per sample the hand's smoothed position, `m x d` row-major, trajectory units.
    pub positions: Vec<f64>,
    /// The rest radius, trajectory units.
    pub radius: f64,
}

/// The samples `decode` reads for a finite `(n, d)` trajectory (with `extent` as there),
/// for tests.
///
/// # Errors
/// As [`decode`], and [`Error::NonFinite`] for any NaN.
pub fn prepared(
    trajectory: ArrayView2<'_, f64>,
    model: &Model,
    extent: Option<f64>,
) -> Result<SampledStream> {
    check_shape(trajectory, model)?;
    check_extent(extent)?;
    crate::encoding::check_finite("trajectory", trajectory)?;
    let path: Vec<f64> = trajectory.iter().copied().collect();
    let p = prepare::prepare(
        &path,
        model.n_dims,
        (model.smoothing, model.floor_sigmas),
        None,
    );
    let samples = prepare::sample(&p, model.n_dims, model.steps(), extent);
    let positions = samples.positions.iter().map(|v| v * p.scale).collect();
    Ok(SampledStream {
        gradients: samples.gradients,
        weights: samples.weights,
        frame: samples.frame,
        positions,
        radius: samples.radius * p.scale,
    })
}

/// What the decoder's preparation measures of one finite stream: the speed a boundary
/// search reads and the floor it reads it against.
#[derive(Debug, Clone, PartialEq)]
pub struct Steps {
    /// Per gradient, the length of its smoothed step, trajectory units (`n - 1` values).
    pub lengths: Vec<f64>,
    /// White-noise standard deviation, trajectory units.
    pub jitter: f64,
    /// Step length below which a step is no motion, trajectory units.
    pub floor: f64,
}

/// The smoothed step lengths, noise and floor of a finite `(n_frames >= 2, d)` trajectory,
/// smoothed and floored as `config` has the decoder do (`smoothing_frames`,
/// `floor_sigmas`): the same estimator the decoder reads the stream with.
///
/// # Errors
/// [`Error::Shape`] for fewer than two frames or no coordinate, [`Error::NonFinite`] for a
/// value that is not finite.
pub fn steps(trajectory: ArrayView2<'_, f64>, config: &DecoderConfig) -> Result<Steps> {
    let (n, d) = trajectory.dim();
    if n < 2 || d == 0 {
        return Err(Error::shape(
            "trajectory",
            "shape (n_frames >= 2, n_dims >= 1)",
            &[n, d],
        ));
    }
    crate::encoding::check_finite("trajectory", trajectory)?;
    let path: Vec<f64> = trajectory.iter().copied().collect();
    let p = prepare::prepare(
        &path,
        d,
        (config.smoothing_frames(), config.floor_sigmas()),
        None,
    );
    Ok(Steps {
        lengths: p.lengths.iter().map(|v| v * p.scale).collect(),
        jitter: p.jitter,
        floor: p.floor,
    })
}

/// The frames (gradient indices) each piece of a traceback over samples covers: the piece
/// of samples `a ..= b` runs from the frame after sample `a - 1`'s (frame 0 for `a = 0`) to
/// sample `b`'s frame (the last frame for the last piece), so frames that yield no sample
/// (a hand slowing to turn back) join the piece that follows them and a frame shared by
/// two pieces goes to the first. `None` for a piece whose samples all lie in a frame the
/// piece before it already took.
fn piece_frames(pieces: &[Piece], frame: &[usize], n_frames: usize) -> Vec<Option<(usize, usize)>> {
    pieces
        .iter()
        .map(|piece| {
            let first = if piece.first == 0 {
                0
            } else {
                frame[piece.first - 1] + 1
            };
            let last = if piece.last + 1 == frame.len() {
                n_frames - 1
            } else {
                frame[piece.last]
            };
            (first <= last).then_some((first, last))
        })
        .collect()
}

/// Per frame of `first ..= last`, the alignment's phase at its last sample (the piece's
/// first sample for a frame before it), and the laid path at the frame's end (the
/// alignment's positions read at the frame's progress along the samples).
fn per_frame(
    alignment: &align::Alignment,
    samples: &prepare::Samples,
    (first_sample, first, last): (usize, usize, usize),
    d: usize,
) -> (Vec<usize>, Vec<f64>) {
    let m = alignment.phases.len();
    let mut phases = Vec::with_capacity(last + 1 - first);
    let mut positions = Vec::with_capacity((last + 2 - first) * d);
    positions.extend_from_slice(&alignment.positions[..d]);
    let mut k = 0usize; // samples of the piece read so far
    for t in first..=last {
        while k < m && samples.frame[first_sample + k] <= t {
            k += 1;
        }
        phases.push(alignment.phases[k.saturating_sub(1).min(m - 1)]);
        #[allow(clippy::cast_precision_loss)] // sample counts are far below 2^52
        let at = (samples.progress[t] - first_sample as f64).clamp(0.0, m as f64);
        #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)] // in 0 ..= m
        let i = (at.floor() as usize).min(m.saturating_sub(1));
        #[allow(clippy::cast_precision_loss)]
        let u = at - i as f64;
        let p = &alignment.positions;
        positions.extend((0..d).map(|c| p[i * d + c] + u * (p[(i + 1) * d + c] - p[i * d + c])));
    }
    (phases, positions)
}

/// One finite run (`path` row-major, first frame `offset`).
fn decode_run(
    path: &[f64],
    offset: usize,
    model: &Model,
    (threads, levels): (usize, Levels),
    stop: &Stop,
) -> Result<(Run, Vec<DecodedSegment>, Vec<bool>)> {
    let d = model.n_dims;
    let frames = path.len() / d;
    let smoothing = (model.smoothing, model.floor_sigmas);
    let prepared = prepare::prepare(path, d, smoothing, levels.floor);
    let samples = prepare::sample(&prepared, d, model.steps(), levels.extent);
    let (g, w, x) = (&samples.gradients, &samples.weights, &samples.positions);
    let everything = vec![true; model.descriptions.len()];
    let all = Read {
        gradients: g,
        weights: w,
        positions: x,
        radius: samples.radius,
    };
    let pieces = traceback(&forward(model, all, &everything, stop)?);
    let spans = piece_frames(&pieces, &samples.frame, frames - 1);
    let mut idle = vec![false; frames - 1];
    let mut wanted = Vec::new();
    for (piece, span) in pieces.into_iter().zip(spans) {
        let Some((first, last)) = span else { continue };
        match piece.ended {
            Ended::Idle => idle[first..=last].fill(true),
            Ended::Description(i) => wanted.push((i, piece, first, last)),
            Ended::Unexplained => {}
        }
    }
    let samples = &samples;
    let segments = parallel::map(threads, wanted, |(i, piece, first, last)| {
        let span = piece.first * d..(piece.last + 1) * d;
        let read = &g[span.clone()];
        let weights = &w[piece.first..=piece.last];
        let alignment = align::align(model, i, read, weights)?;
        let own = Read {
            gradients: read,
            weights,
            positions: &x[span],
            radius: samples.radius,
        };
        let (phases, positions) = per_frame(&alignment, samples, (piece.first, first, last), d);
        Ok(DecodedSegment {
            description: model.descriptions[i].description,
            first: offset + first,
            last: offset + last,
            cost: piece.cost,
            confidence: align::confidence(model, i, own, piece.cost, stop)?,
            turns: alignment.turns,
            phases,
            positions,
        })
    });
    let segments = segments.into_iter().collect::<Result<_>>()?;
    let run = Run {
        first_frame: offset,
        last_frame: offset + frames - 1,
        jitter: prepared.jitter,
        floor: prepared.floor,
        extent: levels.extent.unwrap_or(prepared.extent_units()),
    };
    Ok((run, segments, idle))
}

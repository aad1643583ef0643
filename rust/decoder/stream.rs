//! The decoder run live: frames in one at a time (or in chunks of any size), segments out
//! as they become final, in bounded memory (issue 24, `docs/live.md`).
//!
//! Each frame goes through the batch decoder's own steps, one frame at a time: Gaussian
//! smoothing (a frame is smoothed once the kernel's radius of frames after it has
//! arrived; the end of a run is reflected as the batch reflects it), the step against the
//! noise floor, the sampling along path length ([`super::prepare`]'s `Sampler`) and the
//! Viterbi step ([`super::viterbi`]'s `Lattice`), so with the batch's floor and extent and
//! a lag longer than the stream the segments are the batch's bit for bit. A piece of the
//! explanation is final when every surviving path agrees on it, or after
//! [`StreamConfig::max_lag_s`] (`stream_window`).
//!
//! **Levels.** The batch measures its noise floor (white noise from fourth differences)
//! and its extent on the whole run. A stream takes them from the caller ([`Levels`]), or
//! measures them on its first [`StreamConfig::warmup_s`] of finite frames, holding those
//! frames until then and then decoding them as if they had just arrived (so the forced
//! decisions keep their lag; only the reported decision frame waits). The measured levels
//! then hold for the rest of the stream, every run included: that is what they cost in
//! equivalence (`docs/live.md` measures it). NaN rows end a run, as in the batch.
//!
//! Memory: the raw frames of one kernel width, the window (samples since the last final
//! node; its length is the convergence time, at most the lag plus the open segment) and
//! the lattice. A loop that runs for minutes keeps its samples until it ends, as the
//! batch's alignment needs them.
//!
//! # Examples
//! ```
//! use ndarray::Array2;
//! use primimit::decoder::{decode, DecoderConfig, Levels, Model, Stream, StreamConfig};
//! let right = Array2::from_shape_fn((20, 2), |(_, c)| if c == 0 { 1.0 } else { 0.0 });
//! let up = Array2::from_shape_fn((20, 2), |(_, c)| if c == 1 { -1.0 } else { 0.0 });
//! let model = Model::new(&[right.view(), up.view()], &[0, 1], &DecoderConfig::default()).unwrap();
//! let path = Array2::from_shape_fn((60, 2), |(t, c)| match (t < 30, c) {
//!     (true, 0) => t as f64,
//!     (true, _) => 0.0,
//!     (false, 0) => 29.0,
//!     (false, _) => -((t - 29) as f64),
//! });
//! let batch = decode(path.view(), &model, 1, Some(40.0)).unwrap();
//! let levels = Levels { floor: Some(batch.runs[0].floor), extent: Some(40.0) };
//! let config = StreamConfig::new(10.0, 0.0, f64::INFINITY).unwrap();
//! let mut stream = Stream::new(model, config, 30.0, levels).unwrap();
//! let mut segments = Vec::new();
//! for row in path.outer_iter() {
//!     segments.extend(stream.push(row.insert_axis(ndarray::Axis(0))).unwrap().segments);
//! }
//! segments.extend(stream.flush().unwrap().segments);
//! assert_eq!(segments, batch.segments);
//! ```

use std::collections::VecDeque;

use ndarray::ArrayView2;

use super::prepare::{
    jitter, rest_radius, robust_extent, step_gain, unit_scale, unit_step, Levels, Sampler,
};
use super::shape::{kernel, smooth_row, smoothing_radius};
use super::stream_config::{frames_of, StreamConfig};
use super::stream_window::{Framed, Window};
use super::viterbi::Ended;
use super::viterbi::Read;
use super::{align, per_frame, prepare::Samples, DecodedSegment, Model, Run};
use crate::error::{Error, Result};
use crate::interrupt::Stop;

/// What one call of [`Stream::push`] or [`Stream::flush`] made final.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct StreamOutput {
    /// The segments that became final, in order, as [`super::decode`] reports them
    /// (frames are the stream's, counted from its first frame).
    pub segments: Vec<DecodedSegment>,
    /// Per segment, the newest position frame when it became final.
    pub decided: Vec<usize>,
    /// Idle runs that became final: first and last gradient (inclusive).
    pub idle: Vec<(usize, usize)>,
    /// The runs that ended (a NaN row, or the flush); `jitter` is NaN when the floor
    /// was given.
    pub runs: Vec<Run>,
}

/// The levels in use, and the preparation's unit scale.
#[derive(Debug, Clone, Copy)]
struct Resolved {
    scale: f64,
    unit_floor: f64,
    unit_step: f64,
    /// The rest radius, unit extent.
    unit_radius: f64,
    floor: f64,
    extent: f64,
    jitter: f64,
}

/// One finite run being decoded.
struct Live {
    /// Its first position frame in the stream.
    first_frame: usize,
    /// Raw rows received (unit scale).
    n_raw: usize,
    /// Raw rows from `raw_base` on, flat.
    raw: VecDeque<f64>,
    raw_base: usize,
    /// Row 0 (the start's reflection).
    first_row: Vec<f64>,
    /// The next row to smooth, and the last smoothed.
    next_smooth: usize,
    smoothed_prev: Option<Vec<f64>>,
    /// Gradients made so far.
    n_gradients: usize,
    sampler: Sampler,
    window: Window,
}

/// The decoder run live over one end-point stream ([`Stream::push`], [`Stream::flush`]).
pub struct Stream {
    model: Model,
    lag_frames: usize,
    warmup_frames: usize,
    beam: f64,
    given: Levels,
    resolved: Option<Resolved>,
    /// Frames held for the warm-up, flat (NaN rows included).
    held: Vec<f64>,
    held_finite: usize,
    /// Position frames received.
    received: usize,
    live: Option<Live>,
    kernel: Vec<f64>,
    radius: usize,
    stop: Stop,
}

impl Stream {
    /// A stream against `model` at `fps` frames per second; `levels` as given (each
    /// `None` measured on the warm-up).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for `fps` not in (0, 10000] or levels out of range.
    pub fn new(model: Model, config: StreamConfig, fps: f64, levels: Levels) -> Result<Self> {
        if !(fps.is_finite() && fps > 0.0 && fps <= 10_000.0) {
            return Err(Error::InvalidParameter {
                name: "fps",
                expected: "a number in (0, 10000]",
                got: fps,
            });
        }
        super::check_levels(levels)?;
        let radius = smoothing_radius(model.smoothing);
        let kernel = if radius > 0 {
            kernel(model.smoothing)
        } else {
            Vec::new()
        };
        let mut stream = Self {
            // a frame's gradient exists only once the smoothing has read its look-ahead
            lag_frames: frames_of(config.max_lag_s(), fps, radius + 2),
            warmup_frames: frames_of(config.warmup_s(), fps, 0),
            beam: config.beam(),
            given: levels,
            resolved: None,
            held: Vec::new(),
            held_finite: 0,
            received: 0,
            live: None,
            kernel,
            radius,
            stop: Stop::new(),
            model,
        };
        if levels.floor.is_some() && levels.extent.is_some() {
            stream.resolve();
        }
        Ok(stream)
    }

    /// Position frames received so far.
    #[must_use]
    pub fn received(&self) -> usize {
        self.received
    }

    /// The floor and extent in use (trajectory units), once known.
    #[must_use]
    pub fn levels(&self) -> Option<(f64, f64)> {
        self.resolved.map(|r| (r.floor, r.extent))
    }

    /// Feeds `(n, d)` frames (NaN rows are tracker gaps); the pieces that became final.
    ///
    /// # Errors
    /// [`Error::Shape`] for `d` not the model's, [`Error::NonFinite`] for an infinite
    /// value (nothing of the chunk is read then); [`Error::Allocation`] when a final
    /// segment's alignment does not fit in memory.
    pub fn push(&mut self, frames: ArrayView2<'_, f64>) -> Result<StreamOutput> {
        let d = self.model.n_dims;
        if frames.ncols() != d {
            return Err(Error::shape(
                "frames",
                format!("shape (n_frames, {d})"),
                &[frames.nrows(), frames.ncols()],
            ));
        }
        for (t, row) in frames.outer_iter().enumerate() {
            if let Some(&value) = row.iter().find(|v| v.is_infinite()) {
                return Err(Error::NonFinite {
                    name: "frames",
                    frame: self.received + t,
                    value,
                });
            }
        }
        let mut out = StreamOutput::default();
        for row in frames.outer_iter() {
            let row: Vec<f64> = row.iter().copied().collect();
            let index = self.received;
            self.received += 1;
            if self.resolved.is_none() {
                self.hold(&row, &mut out)?;
            } else {
                self.frame(&row, index, index, &mut out)?;
            }
        }
        Ok(out)
    }

    /// Ends the stream's current run: everything still open becomes final. The stream
    /// may go on with a new run.
    ///
    /// # Errors
    /// As [`Stream::push`].
    pub fn flush(&mut self) -> Result<StreamOutput> {
        let mut out = StreamOutput::default();
        if self.resolved.is_none() && !self.held.is_empty() {
            self.release_held(&mut out)?;
        }
        self.end_run(self.received.saturating_sub(1), &mut out)?;
        Ok(out)
    }

    /// The best guess beyond the final pieces: per open description segment its
    /// description, first and last gradient and cost (no alignment or confidence).
    #[must_use]
    pub fn partial(&self) -> Vec<(usize, usize, usize, f64)> {
        let Some(live) = &self.live else {
            return Vec::new();
        };
        let newest = live.n_gradients.saturating_sub(1);
        live.window
            .partial(newest)
            .into_iter()
            .filter_map(|(piece, span)| match (piece.ended, span) {
                (Ended::Description(i), Some((a, b))) => Some((
                    self.model.descriptions[i].description,
                    live.first_frame + a,
                    live.first_frame + b,
                    piece.cost,
                )),
                _ => None,
            })
            .collect()
    }

    /// A frame during the warm-up.
    fn hold(&mut self, row: &[f64], out: &mut StreamOutput) -> Result<()> {
        self.held.extend_from_slice(row);
        if row.iter().all(|v| v.is_finite()) {
            self.held_finite += 1;
        }
        if self.held_finite >= self.warmup_frames.max(1) {
            self.release_held(out)?;
        }
        Ok(())
    }

    /// Measures the levels on the held frames and decodes them.
    fn release_held(&mut self, out: &mut StreamOutput) -> Result<()> {
        self.resolve();
        let d = self.model.n_dims;
        let held = std::mem::take(&mut self.held);
        let first = self.received - held.len() / d;
        let now = self.received - 1;
        for (k, row) in held.chunks_exact(d).enumerate() {
            self.frame(row, first + k, now, out)?;
        }
        Ok(())
    }

    /// Fixes the levels: the given ones, the rest measured on the held frames.
    fn resolve(&mut self) {
        let d = self.model.n_dims;
        let rows: Vec<&[f64]> = self.held.chunks_exact(d).collect();
        let finite: Vec<f64> = rows
            .iter()
            .filter(|r| r.iter().all(|v| v.is_finite()))
            .flat_map(|r| r.iter().copied())
            .collect();
        let extent = self.given.extent.unwrap_or_else(|| {
            if finite.is_empty() {
                0.0
            } else {
                robust_extent(&finite, d)
            }
        });
        // the white noise of the longest finite run held
        let mut longest: &[&[f64]] = &[];
        for run in rows.split(|r| !r.iter().all(|v| v.is_finite())) {
            if run.len() > longest.len() {
                longest = run;
            }
        }
        let path: Vec<f64> = longest.iter().flat_map(|r| r.iter().copied()).collect();
        let measured = jitter(&path, d);
        let floor = self.given.floor.unwrap_or_else(|| {
            self.model.floor_sigmas * measured * step_gain(self.model.smoothing)
        });
        let scale = unit_scale(extent);
        self.resolved = Some(Resolved {
            scale,
            unit_floor: floor / scale,
            unit_step: self.model.sample_step * (extent / scale),
            unit_radius: rest_radius(self.model.rest_radius, extent / scale),
            floor,
            extent,
            jitter: if self.given.floor.is_some() {
                f64::NAN
            } else {
                measured
            },
        });
    }

    /// One frame of index `index`, decided (reported) at frame `now`.
    fn frame(
        &mut self,
        row: &[f64],
        index: usize,
        now: usize,
        out: &mut StreamOutput,
    ) -> Result<()> {
        if !row.iter().all(|v| v.is_finite()) {
            return self.end_run(now, out);
        }
        let Some(levels) = self.resolved else {
            return Ok(());
        };
        let live = self.live.get_or_insert_with(|| Live {
            first_frame: index,
            n_raw: 0,
            raw: VecDeque::new(),
            raw_base: 0,
            first_row: Vec::new(),
            next_smooth: 0,
            smoothed_prev: None,
            n_gradients: 0,
            sampler: Sampler::new(levels.unit_step, levels.unit_floor),
            window: Window::new(&self.model, levels.unit_radius),
        });
        let unit: Vec<f64> = row.iter().map(|v| v / levels.scale).collect();
        if live.n_raw == 0 {
            live.first_row.clone_from(&unit);
        }
        live.raw.extend(unit.iter().copied());
        live.n_raw += 1;
        while live.next_smooth + self.radius < live.n_raw {
            smooth_next(live, &self.kernel, &self.model, levels.unit_floor);
        }
        let clock = index - live.first_frame;
        let (pieces, from) = live.window.settle(clock, (self.lag_frames, self.beam));
        self.emit(&pieces, from, now, out)?;
        if let Some(live) = &mut self.live {
            live.window.release(&pieces);
        }
        Ok(())
    }

    /// Ends the current run: the rest smoothed with the end reflected, all of it final.
    fn end_run(&mut self, now: usize, out: &mut StreamOutput) -> Result<()> {
        let Some(mut live) = self.live.take() else {
            return Ok(());
        };
        let Some(levels) = self.resolved else {
            return Ok(());
        };
        while live.next_smooth < live.n_raw && live.n_raw >= 2 {
            smooth_next(&mut live, &self.kernel, &self.model, levels.unit_floor);
        }
        let (pieces, from) = live.window.finish(live.n_gradients);
        self.live = Some(live);
        self.emit(&pieces, from, now, out)?;
        if let Some(live) = self.live.take() {
            if live.n_raw >= 2 {
                out.runs.push(Run {
                    first_frame: live.first_frame,
                    last_frame: live.first_frame + live.n_raw - 1,
                    jitter: levels.jitter,
                    floor: levels.floor,
                    extent: levels.extent,
                });
            }
        }
        Ok(())
    }

    /// Turns final pieces (records from sample `from`) into segments and idle runs.
    fn emit(
        &self,
        pieces: &[Framed],
        from: usize,
        now: usize,
        out: &mut StreamOutput,
    ) -> Result<()> {
        let Some(live) = &self.live else {
            return Ok(());
        };
        for &(piece, span) in pieces {
            let Some((first, last)) = span else { continue };
            match piece.ended {
                Ended::Unexplained => {}
                Ended::Idle => out
                    .idle
                    .push((live.first_frame + first, live.first_frame + last)),
                Ended::Description(i) => {
                    let segment = self.segment(
                        live,
                        (i, piece.first - from, piece.last - from),
                        (first, last),
                        piece.cost,
                    )?;
                    out.segments.push(segment);
                    out.decided.push(now);
                }
            }
        }
        Ok(())
    }

    /// The final segment of copy `i` over window samples `a ..= b`, frames `first ..= last`.
    fn segment(
        &self,
        live: &Live,
        (i, a, b): (usize, usize, usize),
        (first, last): (usize, usize),
        cost: f64,
    ) -> Result<DecodedSegment> {
        let (model, window) = (&self.model, &live.window);
        let d = model.n_dims;
        let read: Vec<f64> = window
            .gradients
            .range(a * d..(b + 1) * d)
            .copied()
            .collect();
        let weights: Vec<f64> = window.weights.range(a..=b).copied().collect();
        let at: Vec<f64> = window
            .positions
            .range(a * d..(b + 1) * d)
            .copied()
            .collect();
        let alignment = align::align(model, i, &read, &weights)?;
        // the piece's samples and frames, counted from its own first ones (its first
        // sample may lie in the frame the piece before it took: frame 0 then)
        let first_sample = window.base() + a;
        #[allow(clippy::cast_precision_loss)] // sample counts are far below 2^52
        let offset = first_sample as f64;
        let samples = Samples {
            gradients: Vec::new(),
            weights: Vec::new(),
            positions: Vec::new(),
            radius: window.lattice.radius(),
            frame: window
                .frame
                .range(a..=b)
                .map(|f| f.saturating_sub(first))
                .collect(),
            progress: (first..=last)
                .map(|t| window.progress[t - window.progress_base] - offset)
                .collect(),
        };
        let (phases, positions) = per_frame(&alignment, &samples, (0, 0, last - first), d);
        Ok(DecodedSegment {
            description: model.descriptions[i].description,
            first: live.first_frame + first,
            last: live.first_frame + last,
            cost,
            confidence: align::confidence(
                model,
                i,
                Read {
                    gradients: &read,
                    weights: &weights,
                    positions: &at,
                    radius: window.lattice.radius(),
                },
                cost,
                &self.stop,
            )?,
            turns: alignment.turns,
            phases,
            positions,
        })
    }
}

/// Smooths the next raw row of `live` (reflecting the run's end if it is near), makes its
/// gradient and samples, and steps the pass over them.
fn smooth_next(live: &mut Live, kernel: &[f64], model: &Model, unit_floor: f64) {
    let d = model.n_dims;
    let t = live.next_smooth;
    let mut row = vec![0.0; d];
    if kernel.is_empty() || live.n_raw < 2 {
        let at = (t - live.raw_base) * d;
        row.copy_from_slice(&live.raw.range(at..at + d).copied().collect::<Vec<_>>());
    } else {
        let (raw, base, first) = (&live.raw, live.raw_base, &live.first_row);
        let at = |i: usize, c: usize| {
            if i == 0 {
                first[c]
            } else {
                raw[(i - base) * d + c]
            }
        };
        smooth_row(kernel, live.n_raw, at, t, &mut row);
    }
    live.next_smooth += 1;
    if let Some(prev) = &live.smoothed_prev {
        let frame = live.n_gradients;
        let mut g = vec![0.0; d];
        let length = unit_step(prev, &row, unit_floor, &mut g);
        let taken = live.sampler.frame(&g, length);
        let w = live.sampler.weight();
        if !live.sampler.moving {
            g.fill(0.0);
        }
        for _ in 0..taken {
            live.window.sample(model, (&g, w, &row), frame);
        }
        live.window.progress.push_back(live.sampler.progress());
        live.n_gradients += 1;
    }
    live.smoothed_prev = Some(row);
    // the rows a later smoothing still reads: those within the radius of the next row
    let keep = live.next_smooth.saturating_sub(kernel.len() / 2);
    while live.raw_base < keep {
        live.raw.drain(..d);
        live.raw_base += 1;
    }
}

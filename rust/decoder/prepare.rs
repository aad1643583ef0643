//! From positions to the gradients the decoder reads: smoothing and the noise floor.
//!
//! The noise floor assumes the tracker adds **white** noise of one standard deviation
//! `sigma` per coordinate to a movement that is smooth at the frame rate. Then the fourth
//! differences of a coordinate are the noise's (a smooth movement barely has any: a
//! minimum-jerk stroke of 9 frames has fourth differences under 2 % of its length), with
//! variance `70 sigma^2`, so `sigma = 1.4826 MAD(fourth differences) / sqrt(70)`, the median
//! making it robust to the movement's own share. After Gaussian smoothing with kernel `k`, a
//! step of that noise has standard deviation `sigma sqrt(sum_i (k_i - k_{i-1})^2)` per
//! coordinate; steps shorter than `floor_sigmas` of those are "no motion" (zero
//! gradients), which the idle state explains. A tracker whose noise is a slow wander
//! rather than white (Kinect) is under-estimated by this: its resting hand shows steps
//! above the floor, which the decoder leaves unexplained rather than idle
//! (`docs/decoder.md` measures it).

use super::shape::smooth;

/// The most samples one frame yields: a step of more than this many sampling steps (a
/// third of the stream's extent at the default `sample_step`) is a tracker jump, not a
/// movement, and is not read as a long stretch of path. It bounds the samples at this many
/// per frame (memory); no synthetic or recorded movement measured comes near it.
const MAX_SAMPLES_PER_FRAME: usize = 16;

/// What the preparation found and made.
pub(crate) struct Prepared {
    /// Gradients, `(n - 1) x d` row-major: unit, or zero below the floor.
    pub(crate) gradients: Vec<f64>,
    /// Per gradient, its smoothed step length (unit extent).
    pub(crate) lengths: Vec<f64>,
    /// The smoothed path, `n x d` row-major (unit extent).
    smoothed: Vec<f64>,
    /// The robust extent of the path (unit extent): the largest 2nd-to-98th percentile
    /// range of a coordinate.
    extent: f64,
    /// The floor, unit extent.
    unit_floor: f64,
    /// The trajectory units per unit extent (a power of two, [`unit_scale`]).
    pub(crate) scale: f64,
    /// The white-noise standard deviation estimated, in the trajectory's units.
    pub(crate) jitter: f64,
    /// The floor applied to the smoothed steps, in the trajectory's units.
    pub(crate) floor: f64,
}

fn median(values: &mut [f64]) -> f64 {
    if values.is_empty() {
        return 0.0;
    }
    let mid = values.len() / 2;
    let (_, m, _) = values.select_nth_unstable_by(mid, f64::total_cmp);
    *m
}

/// The white-noise standard deviation of a `(n, d)` row-major path (0 under 5 points).
pub(crate) fn jitter(path: &[f64], d: usize) -> f64 {
    let n = path.len() / d;
    if n < 5 {
        return 0.0;
    }
    let mut fourth = Vec::with_capacity((n - 4) * d);
    for t in 0..n - 4 {
        for c in 0..d {
            let x = |k: usize| path[(t + k) * d + c];
            fourth.push((x(0) - 4.0 * x(1) + 6.0 * x(2) - 4.0 * x(3) + x(4)).abs());
        }
    }
    1.4826 * median(&mut fourth) / 70f64.sqrt()
}

/// The largest 2nd-to-98th percentile range of a coordinate of a `(n, d)` path: its size,
/// not moved by a few tracker glitches.
pub(crate) fn robust_extent(path: &[f64], d: usize) -> f64 {
    let n = path.len() / d;
    let (lo, hi) = (n / 50, n - 1 - n / 50);
    (0..d)
        .map(|c| {
            let mut values: Vec<f64> = path.iter().skip(c).step_by(d).copied().collect();
            let a = *values.select_nth_unstable_by(lo, f64::total_cmp).1;
            let b = *values.select_nth_unstable_by(hi, f64::total_cmp).1;
            b - a
        })
        .fold(0.0, f64::max)
}

/// `sqrt(sum_i (k_i - k_{i-1})^2)` of the smoothing kernel (zero-padded): the standard
/// deviation of a smoothed step of unit white noise (`sqrt 2` unsmoothed).
pub(crate) fn step_gain(sigma: f64) -> f64 {
    if sigma <= 0.0 {
        return std::f64::consts::SQRT_2;
    }
    // the kernel as `smooth` applies it, read off an impulse
    #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)] // sigma <= 20
    let radius = (3.0 * sigma).ceil() as usize;
    let n = 4 * radius + 3;
    let mut impulse = vec![0.0; n];
    impulse[n / 2] = 1.0;
    let k = smooth(&impulse, 1, sigma);
    k.windows(2)
        .map(|w| (w[1] - w[0]).powi(2))
        .sum::<f64>()
        .sqrt()
}

/// What the preparation may take as given instead of measuring it on each run: a live
/// stream has no whole run to measure (`stream`).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Levels {
    /// The noise floor on the smoothed steps, trajectory units (`None`: `floor_sigmas`
    /// noise steps of the run's white-noise estimate).
    pub floor: Option<f64>,
    /// The workspace extent the sampling step is a fraction of, trajectory units (`None`:
    /// the run's robust extent).
    pub extent: Option<f64>,
}

/// A power of two near `extent` (1 for none): the preparation divides by it, so that its
/// arithmetic is exactly the same for any power-of-two rescaling of the stream, and two
/// preparations of one stream at different scales (a batch run's range, a live stream's
/// given extent) give the same bits.
pub(crate) fn unit_scale(extent: f64) -> f64 {
    if extent > 0.0 && extent.is_finite() {
        // |exponent| <= 1000 keeps 2^e normal; a stream that small or large is scaled
        // into range by a factor the arithmetic still carries exactly
        #[allow(clippy::cast_possible_truncation)] // clamped to +-1000
        let e = extent.log2().floor().clamp(-1000.0, 1000.0) as i32;
        2f64.powi(e)
    } else {
        1.0
    }
}

/// The unit gradient of the smoothed step `prev -> next` into `gradient` (zero where the
/// step is no longer than `floor` or zero); returns the step's length.
pub(crate) fn unit_step(prev: &[f64], next: &[f64], floor: f64, gradient: &mut [f64]) -> f64 {
    let step: Vec<f64> = next.iter().zip(prev).map(|(b, a)| b - a).collect();
    let len = step.iter().map(|v| v * v).sum::<f64>().sqrt();
    if len > floor && len > 0.0 {
        for (g, v) in gradient.iter_mut().zip(&step) {
            *g = v / len;
        }
    } else {
        gradient.fill(0.0);
    }
    len
}

/// Smooths a finite `(n, d)` path (`n >= 2`) and turns its steps into gradients; `floor`
/// as [`Levels::floor`].
pub(crate) fn prepare(
    path: &[f64],
    d: usize,
    (smoothing, floor_sigmas): (f64, f64),
    floor: Option<f64>,
) -> Prepared {
    let n = path.len() / d;
    // read at unit extent, so that the result does not depend on the units (a stream in
    // metres scaled by 1e-300 would otherwise lose its noise to subnormal arithmetic)
    let extent = (0..d)
        .map(|c| {
            let values = path.iter().skip(c).step_by(d);
            let lo = values.clone().copied().fold(f64::INFINITY, f64::min);
            let hi = values.copied().fold(f64::NEG_INFINITY, f64::max);
            hi - lo
        })
        .fold(0.0, f64::max);
    let scale = unit_scale(extent);
    let unit: Vec<f64> = path.iter().map(|v| v / scale).collect();
    let path = &unit[..];
    let jitter = jitter(path, d);
    let floor = floor.map_or(floor_sigmas * jitter * step_gain(smoothing), |f| f / scale);
    let smoothed = smooth(path, d, smoothing);
    let mut gradients = vec![0.0; (n - 1) * d];
    let mut lengths = vec![0.0; n - 1];
    for t in 0..n - 1 {
        lengths[t] = unit_step(
            &smoothed[t * d..(t + 1) * d],
            &smoothed[(t + 1) * d..(t + 2) * d],
            floor,
            &mut gradients[t * d..(t + 1) * d],
        );
    }
    Prepared {
        gradients,
        lengths,
        smoothed,
        extent: robust_extent(path, d),
        unit_floor: floor,
        scale,
        jitter: jitter * scale,
        floor: floor * scale,
    }
}

impl Prepared {
    /// The robust extent, trajectory units.
    pub(crate) fn extent_units(&self) -> f64 {
        self.extent * self.scale
    }
}

/// The stream read at equal steps of path length ([`sample`]).
pub(crate) struct Samples {
    /// Per sample its gradient, `m x d` row-major: the unit gradient of the frame it lies
    /// in, or zero for a still frame.
    pub(crate) gradients: Vec<f64>,
    /// Per sample its weight: 1 for a step of path, 0 for a still frame (which earns no
    /// chance credit).
    pub(crate) weights: Vec<f64>,
    /// Per sample the frame (gradient index) it lies in, non-decreasing.
    pub(crate) frame: Vec<usize>,
    /// Per sample, where the hand is: the smoothed position at the end of its frame, `m x
    /// d` row-major (unit extent). The idle state measures the rest radius on it.
    pub(crate) positions: Vec<f64>,
    /// The rest radius, unit extent ([`rest_radius`]).
    pub(crate) radius: f64,
    /// Per frame, the samples read by its end plus the fraction of a sampling step covered
    /// since the last one: where along the samples the frame ends.
    pub(crate) progress: Vec<f64>,
}

/// The rest radius (unit extent) of a stream read at extent `extent` (unit extent):
/// `rest_radius` of it.
pub(crate) fn rest_radius(rest_radius: f64, extent: f64) -> f64 {
    rest_radius * extent
}

/// Reads a prepared stream at equal steps of path length, one step being `sample_step`
/// times `extent` (trajectory units; `None`: the path's own robust extent) and at least
/// the noise floor, with the rest radius `rest` of the same extent: a frame that covers `k`
/// steps yields `k` samples (at most `MAX_SAMPLES_PER_FRAME`), a slow frame a share of one,
/// and a still frame (below the floor) one zero sample, so that stillness keeps its
/// duration. So the decoder's states advance with the path drawn, not with the clock: a
/// stroke performed fast or slow, or a circle whose speed varies within a turn, yields the
/// same samples, and a hand that slows to turn back (a cusp) yields none for the turn it
/// makes there.
pub(crate) fn sample(
    prepared: &Prepared,
    d: usize,
    (sample_step, rest): (f64, f64),
    extent: Option<f64>,
) -> Samples {
    let n = prepared.lengths.len();
    let extent = extent.map_or(prepared.extent, |e| e / prepared.scale);
    let mut sampler = Sampler::new(sample_step * extent, prepared.unit_floor);
    let mut out = Samples {
        gradients: Vec::with_capacity(n * d),
        weights: Vec::with_capacity(n),
        frame: Vec::with_capacity(n),
        positions: Vec::with_capacity(n * d),
        radius: rest_radius(rest, extent),
        progress: Vec::with_capacity(n),
    };
    for t in 0..n {
        let g = &prepared.gradients[t * d..(t + 1) * d];
        let taken = sampler.frame(g, prepared.lengths[t]);
        for _ in 0..taken {
            out.gradients
                .extend(g.iter().map(|&v| if sampler.moving { v } else { 0.0 }));
            out.weights.push(sampler.weight());
            out.frame.push(t);
            out.positions
                .extend_from_slice(&prepared.smoothed[(t + 1) * d..(t + 2) * d]);
        }
        out.progress.push(sampler.progress());
    }
    out
}

/// The sampling of [`sample`] one frame at a time (a live stream's, and the batch's).
pub(crate) struct Sampler {
    /// The sampling step, unit extent.
    step: f64,
    /// Path since the last sample, in sampling steps.
    covered: f64,
    /// Samples read so far.
    taken: usize,
    /// Whether the last frame moved (its samples are its gradient, of weight 1) or was
    /// still (one zero sample of weight 0).
    pub(crate) moving: bool,
}

impl Sampler {
    /// A sampler of step `step` (unit extent), never below `unit_floor`.
    pub(crate) fn new(step: f64, unit_floor: f64) -> Self {
        Self {
            step: step.max(unit_floor),
            covered: 0.0,
            taken: 0,
            moving: false,
        }
    }

    /// Reads one frame of gradient `g` and smoothed step length `length`: the number of
    /// samples it yields (each `g`, or one zero sample for a still frame).
    pub(crate) fn frame(&mut self, g: &[f64], length: f64) -> usize {
        self.moving = self.step > 0.0 && g.iter().any(|&v| v != 0.0);
        let mut taken = 0;
        if self.moving {
            self.covered += length / self.step;
            while self.covered >= 1.0 && taken < MAX_SAMPLES_PER_FRAME {
                self.covered -= 1.0;
                taken += 1;
            }
            if taken == MAX_SAMPLES_PER_FRAME {
                self.covered = 0.0; // the rest of a jump is not path
            }
        } else {
            taken = 1;
            self.covered = 0.0;
        }
        self.taken += taken;
        taken
    }

    /// The weight of the last frame's samples.
    pub(crate) fn weight(&self) -> f64 {
        if self.moving {
            1.0
        } else {
            0.0
        }
    }

    /// Where along the samples the last frame ends: samples read plus the fraction of a
    /// step covered since.
    pub(crate) fn progress(&self) -> f64 {
        #[allow(clippy::cast_precision_loss)] // sample counts are far below 2^52
        let read = self.taken as f64;
        read + self.covered
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn jitter_reads_white_noise_and_not_a_smooth_movement() {
        // a deterministic pseudo-random sequence of unit variance
        let mut state = 12345u64;
        let mut noise = || {
            let mut sum = 0.0;
            for _ in 0..12 {
                state = state
                    .wrapping_mul(6_364_136_223_846_793_005)
                    .wrapping_add(1);
                sum += (state >> 11) as f64 / (1u64 << 53) as f64;
            }
            sum - 6.0
        };
        let path: Vec<f64> = (0..4000)
            .flat_map(|t| {
                let a = f64::from(t) / 30.0;
                [
                    100.0 * a.sin() + 2.0 * noise(),
                    50.0 * a.cos() + 2.0 * noise(),
                ]
            })
            .collect();
        let sigma = jitter(&path, 2);
        assert!((sigma - 2.0).abs() < 0.15, "{sigma}");
        let smooth_only: Vec<f64> = (0..400)
            .flat_map(|t| {
                let a = f64::from(t) / 30.0;
                [100.0 * a.sin(), 50.0 * a.cos()]
            })
            .collect();
        assert!(jitter(&smooth_only, 2) < 0.01);
        assert!((step_gain(0.0) - std::f64::consts::SQRT_2).abs() < 1e-12);
        assert!(step_gain(1.5) < 0.5);
    }
}

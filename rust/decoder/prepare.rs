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

/// What the preparation found and made.
pub(crate) struct Prepared {
    /// Gradients, `(n - 1) x d` row-major: unit, or zero below the floor.
    pub(crate) gradients: Vec<f64>,
    /// Per gradient, its step against the median step above the floor, at most 1 (the
    /// share of its chance credit a frame can earn; capping at 2 or 4 measured the same or
    /// worse, `docs/decoder.md`).
    pub(crate) weights: Vec<f64>,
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

/// `sqrt(sum_i (k_i - k_{i-1})^2)` of the smoothing kernel (zero-padded): the standard
/// deviation of a smoothed step of unit white noise (`sqrt 2` unsmoothed).
fn step_gain(sigma: f64) -> f64 {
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

/// Smooths a finite `(n, d)` path (`n >= 2`) and turns its steps into gradients.
pub(crate) fn prepare(path: &[f64], d: usize, smoothing: f64, floor_sigmas: f64) -> Prepared {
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
    let scale = if extent > 0.0 && extent.is_finite() {
        extent
    } else {
        1.0
    };
    let unit: Vec<f64> = path.iter().map(|v| v / scale).collect();
    let path = &unit[..];
    let jitter = jitter(path, d);
    let floor = floor_sigmas * jitter * step_gain(smoothing);
    let smoothed = smooth(path, d, smoothing);
    let mut gradients = vec![0.0; (n - 1) * d];
    let mut lengths = vec![0.0; n - 1];
    for t in 0..n - 1 {
        let step: Vec<f64> = (0..d)
            .map(|c| smoothed[(t + 1) * d + c] - smoothed[t * d + c])
            .collect();
        let len = step.iter().map(|v| v * v).sum::<f64>().sqrt();
        lengths[t] = len;
        if len > floor && len > 0.0 {
            for c in 0..d {
                gradients[t * d + c] = step[c] / len;
            }
        }
    }
    let mut moving: Vec<f64> = lengths
        .iter()
        .copied()
        .filter(|&l| l > floor && l > 0.0)
        .collect();
    let typical = median(&mut moving);
    let weights = lengths
        .iter()
        .map(|&l| {
            if typical > 0.0 {
                (l / typical).min(1.0)
            } else {
                1.0
            }
        })
        .collect();
    Prepared {
        gradients,
        weights,
        jitter: jitter * scale,
        floor: floor * scale,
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

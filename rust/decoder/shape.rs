//! Path geometry the decoder needs: Gaussian smoothing, resampling along arc length and the
//! winding angle that tells a cyclic description (a loop) from a stroke.
//!
//! Paths are `(n_points, d)` row-major `Vec<f64>` with `d` 2 or 3.

/// The normalised Gaussian kernel of width `sigma` frames, truncated at 3 sigma.
pub(crate) fn kernel(sigma: f64) -> Vec<f64> {
    // sigma <= 20 is validated by the config, so the radius is small
    #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
    let radius = (3.0 * sigma).ceil() as usize;
    let weights: Vec<f64> = (0..=2 * radius)
        .map(|i| {
            let x = (i as f64 - radius as f64) / sigma;
            (-0.5 * x * x).exp()
        })
        .collect();
    let total: f64 = weights.iter().sum();
    weights.into_iter().map(|w| w / total).collect()
}

/// Gaussian smoothing along time, the path continued past its ends by point reflection
/// (`x(-k) = 2 x(0) - x(k)`), which keeps a movement's direction and speed at its ends
/// where holding the end point would slow it down; `sigma <= 0` or fewer than two points
/// returns a copy.
pub(crate) fn smooth(path: &[f64], d: usize, sigma: f64) -> Vec<f64> {
    let n = path.len() / d;
    if sigma <= 0.0 || n < 2 {
        return path.to_vec();
    }
    let k = kernel(sigma);
    let mut out = vec![0.0; path.len()];
    for (t, row) in out.chunks_exact_mut(d).enumerate() {
        smooth_row(&k, n, |i, c| path[i * d + c], t, row);
    }
    out
}

/// Radius (frames) of the kernel [`smooth`] uses for `sigma`: a smoothed point depends on
/// the points this many frames either side of it (0 for `sigma <= 0`).
pub(crate) fn smoothing_radius(sigma: f64) -> usize {
    if sigma <= 0.0 {
        0
    } else {
        (kernel(sigma).len() - 1) / 2
    }
}

/// Point `t` of [`smooth`] over a path of `n >= 2` points, `at(i, c)` its coordinate `c`
/// at point `i`, written into `out` (`d` values): the same arithmetic in the same order,
/// so a stream that has `at` only for the points near `t` (and point 0 while `t` is
/// within the kernel's radius of it) gets the batch's values bit for bit.
pub(crate) fn smooth_row(
    k: &[f64],
    n: usize,
    at: impl Fn(usize, usize) -> f64,
    t: usize,
    out: &mut [f64],
) {
    let r = (k.len() - 1) / 2;
    let last = n - 1;
    let end = isize::try_from(last).unwrap_or(isize::MAX);
    let value = |index: isize, c: usize| -> f64 {
        // reflect as often as needed (a kernel wider than the path)
        let mut i = index;
        let mut sign = 1.0;
        let mut base = 0.0;
        while i < 0 || i > end {
            if i < 0 {
                base += sign * 2.0 * at(0, c);
                i = -i;
            } else {
                base += sign * 2.0 * at(last, c);
                i = 2 * end - i;
            }
            sign = -sign;
        }
        #[allow(clippy::cast_sign_loss)] // 0 <= i <= last here
        let i = i as usize;
        base + sign * at(i, c)
    };
    out.fill(0.0);
    for (i, w) in k.iter().enumerate() {
        let src = isize::try_from(t + i).unwrap_or(isize::MAX) - isize::try_from(r).unwrap_or(0);
        for (c, o) in out.iter_mut().enumerate() {
            *o += w * value(src, c);
        }
    }
}

/// The path of a gradient sequence: positions `0, g_0, g_0 + g_1, ...` (`l + 1` points).
pub(crate) fn unravel(gradients: &[f64], d: usize) -> Vec<f64> {
    let l = gradients.len() / d;
    let mut path = vec![0.0; (l + 1) * d];
    for j in 0..l {
        for c in 0..d {
            path[(j + 1) * d + c] = path[j * d + c] + gradients[j * d + c];
        }
    }
    path
}

fn distance(path: &[f64], d: usize, a: usize, b: usize) -> f64 {
    (0..d)
        .map(|c| (path[b * d + c] - path[a * d + c]).powi(2))
        .sum::<f64>()
        .sqrt()
}

/// `n + 1` points evenly spaced along the path's arc length (first and last kept). A path
/// of zero length gives `n + 1` copies of its first point.
pub(crate) fn resample(path: &[f64], d: usize, n: usize) -> Vec<f64> {
    let m = path.len() / d;
    let mut travelled = vec![0.0; m];
    for i in 1..m {
        travelled[i] = travelled[i - 1] + distance(path, d, i - 1, i);
    }
    let total = travelled[m - 1];
    let mut out = vec![0.0; (n + 1) * d];
    let mut seg = 0;
    for k in 0..=n {
        let target = total * k as f64 / n as f64;
        while seg + 2 < m && travelled[seg + 1] < target {
            seg += 1;
        }
        let span = if m > 1 {
            travelled[seg + 1] - travelled[seg]
        } else {
            0.0
        };
        let u = if span > 0.0 {
            ((target - travelled[seg]) / span).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let next = (seg + 1).min(m - 1);
        for c in 0..d {
            out[k * d + c] = path[seg * d + c] + u * (path[next * d + c] - path[seg * d + c]);
        }
    }
    out
}

/// Unit gradients of consecutive points (zero where two points coincide).
pub(crate) fn unit_steps(path: &[f64], d: usize) -> Vec<f64> {
    let m = path.len() / d;
    let mut out = vec![0.0; (m.saturating_sub(1)) * d];
    for j in 0..m.saturating_sub(1) {
        let len = distance(path, d, j, j + 1);
        if len > 0.0 {
            for c in 0..d {
                out[j * d + c] = (path[(j + 1) * d + c] - path[j * d + c]) / len;
            }
        }
    }
    out
}

fn cross(a: &[f64; 3], b: &[f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn dot(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// The winding of the path around its centroid: the signed angle (radians) swept from the
/// first point to each point, about the path's own plane (for `d = 3` the normal of the
/// polygon's vector area; a 2-D path turns about the image normal). Returns one value per
/// point, the first 0.
pub(crate) fn winding(path: &[f64], d: usize) -> Vec<f64> {
    let m = path.len() / d;
    let mut centroid = [0.0; 3];
    for i in 0..m {
        for c in 0..d {
            centroid[c] += path[i * d + c] / m as f64;
        }
    }
    let arm = |i: usize| {
        let mut v = [0.0; 3];
        for c in 0..d {
            v[c] = path[i * d + c] - centroid[c];
        }
        v
    };
    let mut normal = [0.0, 0.0, 1.0];
    if d == 3 {
        let mut area = [0.0; 3];
        for i in 0..m.saturating_sub(1) {
            let s = cross(&arm(i), &arm(i + 1));
            for c in 0..3 {
                area[c] += s[c];
            }
        }
        let norm = dot(&area, &area).sqrt();
        if norm > 0.0 {
            normal = [area[0] / norm, area[1] / norm, area[2] / norm];
        }
    }
    let mut out = vec![0.0; m];
    for i in 1..m {
        let (a, b) = (arm(i - 1), arm(i));
        let sin = dot(&normal, &cross(&a, &b));
        // out of plane components of a 3-D path do not turn it about the normal
        let along = |v: &[f64; 3]| {
            let k = dot(v, &normal);
            [
                v[0] - k * normal[0],
                v[1] - k * normal[1],
                v[2] - k * normal[2],
            ]
        };
        let cos = dot(&along(&a), &along(&b));
        out[i] = out[i - 1] + sin.atan2(cos);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_abs_diff_eq;

    fn circle(n: usize, turns: f64) -> Vec<f64> {
        (0..=n)
            .flat_map(|i| {
                let a = turns * std::f64::consts::TAU * i as f64 / n as f64;
                [a.cos(), a.sin()]
            })
            .collect()
    }

    #[test]
    fn winding_counts_turns_of_a_loop_and_not_of_a_stroke() {
        let w = winding(&circle(40, 1.5), 2);
        assert!(w.last().unwrap().abs() > 1.4 * std::f64::consts::TAU);
        let stroke: Vec<f64> = (0..20)
            .flat_map(|i| [f64::from(i), 0.5 * f64::from(i)])
            .collect();
        assert!(winding(&stroke, 2).last().unwrap().abs() <= std::f64::consts::PI + 1e-9);
        // the same loop tilted into 3-D keeps its winding
        let tilted: Vec<f64> = circle(40, 1.0)
            .chunks(2)
            .flat_map(|p| [p[0], 0.6 * p[1], 0.8 * p[1]])
            .collect();
        assert_abs_diff_eq!(
            winding(&tilted, 3).last().unwrap().abs(),
            winding(&circle(40, 1.0), 2).last().unwrap().abs(),
            epsilon = 1e-9
        );
    }

    #[test]
    fn resample_spaces_points_evenly_and_keeps_the_ends() {
        let path = [0.0, 0.0, 1.0, 0.0, 3.0, 0.0];
        let out = resample(&path, 2, 3);
        assert_eq!(out, vec![0.0, 0.0, 1.0, 0.0, 2.0, 0.0, 3.0, 0.0]);
        let still = resample(&[2.0, 2.0, 2.0, 2.0], 2, 2);
        assert_eq!(still, vec![2.0; 6]);
    }

    #[test]
    fn smoothing_keeps_a_straight_line_to_its_ends() {
        let line: Vec<f64> = (0..30)
            .flat_map(|i| [f64::from(i), 0.5 * f64::from(i)])
            .collect();
        for (a, b) in smooth(&line, 2, 1.5).iter().zip(&line) {
            assert_abs_diff_eq!(a, b, epsilon = 1e-12);
        }
        // a kernel wider than the path still reflects
        let short = [0.0, 0.0, 1.0, 1.0, 2.0, 2.0];
        for (a, b) in smooth(&short, 2, 4.0).iter().zip(&short) {
            assert_abs_diff_eq!(a, b, epsilon = 1e-12);
        }
    }
}

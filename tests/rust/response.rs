//! Both response kernels against a naive transcription of Eq. 5, on random and edge-case
//! streams: Q identical, R and L within 1e-9 relative wherever the direct distance exceeds
//! 1e-6, results independent of the thread count.

use ndarray::{Array2, Axis, Slice};

// ndarray's `s!` expands to `allow(unsafe_code)`, which `forbid` rejects: rows are cut
// with `slice_axis` instead.
fn rows(a: &Array2<f64>, from: usize, to: usize) -> ndarray::ArrayView2<'_, f64> {
    a.slice_axis(Axis(0), Slice::from(from..to))
}
use proptest::prelude::*;

use primimit::encoding::GradientStream;
use primimit::response::{self, Kernel, PrimitiveBank, ResponseConfig, EPS, TIE};
use primimit::segment;

/// Eq. 5 straight from DESIGN.md 3.3 on `(n, d)` gradients; also returns the distances.
fn naive(gradients: &Array2<f64>, descriptions: &[Array2<f64>]) -> (Array2<f64>, Array2<f64>) {
    let n = gradients.nrows();
    let mut r = Array2::zeros((descriptions.len(), n));
    let mut dist = Array2::from_elem((descriptions.len(), n), f64::INFINITY);
    for (i, p) in descriptions.iter().enumerate() {
        let l = p.nrows();
        for t in 0..n {
            if t + l > n {
                continue;
            }
            let window = rows(gradients, t, t + l);
            let dd = (&window - p).mapv(|x| x * x).sum().sqrt();
            dist[[i, t]] = dd;
            r[[i, t]] = l as f64 / dd.max(EPS);
        }
    }
    (r, dist)
}

/// Two passes: the maximum, then the lowest index within a relative TIE of it.
fn naive_best(r: &Array2<f64>) -> (Vec<i64>, Vec<f64>) {
    let mut q = vec![-1; r.ncols()];
    let mut l = vec![0.0; r.ncols()];
    for t in 0..r.ncols() {
        let column = r.column(t);
        l[t] = column.fold(0.0, |a: f64, &b| a.max(b));
        if l[t] > 0.0 {
            q[t] = column
                .iter()
                .position(|&x| x >= l[t] * (1.0 - TIE))
                .unwrap() as i64;
        }
    }
    (q, l)
}

fn check_all(trajectory: &Array2<f64>, descriptions: &[Array2<f64>]) {
    let stream = GradientStream::encode(trajectory.view(), 0.0).unwrap();
    let gradients = stream.to_array();
    let views: Vec<_> = descriptions.iter().map(|a| a.view()).collect();
    let bank = PrimitiveBank::new(&views).unwrap();
    let (r_ref, dist) = naive(&gradients, descriptions);
    let (q_ref, l_ref) = naive_best(&r_ref);
    for kernel in [Kernel::Direct, Kernel::Fast] {
        for threads in [1, 2, 0] {
            let config = ResponseConfig::new(kernel, threads).unwrap();
            let full = response::responses(&stream, &bank, &config).unwrap();
            let lean = response::best_response(&stream, &bank, &config).unwrap();
            assert_eq!(
                full.best, lean,
                "{kernel:?}: Q/L mode differs from full mode"
            );
            for t in 0..q_ref.len() {
                if lean.best[t] != q_ref[t] {
                    let col: Vec<(f64, f64, f64)> = (0..descriptions.len())
                        .map(|i| (r_ref[[i, t]], full.responses[[i, t]], dist[[i, t]]))
                        .collect();
                    panic!(
                        "{kernel:?} t={t}: Q {} vs {}: {col:?}",
                        lean.best[t], q_ref[t]
                    );
                }
            }
            for ((&got, &want), &dd) in full.responses.iter().zip(&r_ref).zip(&dist) {
                if dd > 1e-6 || want == 0.0 {
                    assert!(
                        (got - want).abs() <= 1e-9 * want.abs(),
                        "{kernel:?}: R {got} vs {want} (dist {dd})"
                    );
                }
            }
            for (t, (&got, &want)) in lean.response.iter().zip(&l_ref).enumerate() {
                let dd = if q_ref[t] >= 0 {
                    dist[[q_ref[t] as usize, t]]
                } else {
                    1.0
                };
                if dd > 1e-6 {
                    assert!((got - want).abs() <= 1e-9 * want, "{kernel:?}: L at {t}");
                }
            }
        }
    }
}

fn random_walk(steps: &[(f64, f64, f64)], d: usize, still_every: usize) -> Array2<f64> {
    let mut out = Array2::zeros((steps.len() + 1, d));
    for (t, &(a, b, c)) in steps.iter().enumerate() {
        let delta = if still_every > 0 && t % still_every == 0 {
            [0.0; 3]
        } else {
            [a, b, c]
        };
        for k in 0..d {
            out[[t + 1, k]] = out[[t, k]] + delta[k];
        }
    }
    out
}

fn descriptions_from(trajectory: &Array2<f64>, cuts: &[(usize, usize)]) -> Vec<Array2<f64>> {
    cuts.iter()
        .map(|&(start, len)| {
            let seg = rows(trajectory, start, start + len + 1);
            primimit::encoding::encode(seg, 0.0).unwrap()
        })
        .collect()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn kernels_match_the_naive_formula(
        steps in prop::collection::vec((-2.0..2.0f64, -2.0..2.0f64, -2.0..2.0f64), 2..300),
        d in 2usize..=3,
        still in 0usize..5,
        cuts in prop::collection::vec((0usize..200, 1usize..70), 1..9),
    ) {
        let trajectory = random_walk(&steps, d, still);
        let n = trajectory.nrows() - 1;
        // descriptions cut from the stream itself give exact matches (the guard's case),
        // and some are longer than the stream
        let mut descriptions = descriptions_from(
            &trajectory,
            &cuts.iter().map(|&(s, l)| (s % n, l.min(n - s % n))).collect::<Vec<_>>(),
        );
        let other = random_walk(&steps.iter().rev().copied().collect::<Vec<_>>(), d, 0);
        descriptions.push(rows(&other, 0, (n + 5).min(steps.len())).mapv(f64::sin));
        check_all(&trajectory, &descriptions);
    }
}

#[test]
fn edge_cases() {
    let line = Array2::from_shape_fn((40, 2), |(t, k)| if k == 0 { t as f64 } else { 0.0 });
    let still = Array2::zeros((30, 2));
    let one_step = Array2::from_shape_vec((2, 2), vec![0.0, 0.0, 1.0, 1.0]).unwrap();
    let right = Array2::from_shape_fn((5, 2), |(_, k)| if k == 0 { 1.0 } else { 0.0 });
    let up = Array2::from_shape_fn((5, 2), |(_, k)| if k == 1 { -1.0 } else { 0.0 });
    // a description as long as the stream, longer than it, duplicates (ties), zero gradients
    let whole = primimit::encoding::encode(line.view(), 0.0).unwrap();
    let longer = Array2::from_elem((60, 2), 0.5);
    let idle = Array2::zeros((7, 2));
    for trajectory in [&line, &still, &one_step] {
        check_all(trajectory, std::slice::from_ref(&right));
        check_all(
            trajectory,
            &[up.clone(), right.clone(), right.clone(), up.clone()],
        );
        check_all(
            trajectory,
            &[whole.clone(), longer.clone(), idle.clone(), right.clone()],
        );
    }
}

#[test]
fn long_stream_crosses_many_blocks() {
    let steps: Vec<_> = (0..5000)
        .map(|t| {
            let x = t as f64 * 0.37;
            (x.sin(), (1.3 * x).cos(), (0.7 * x).sin())
        })
        .collect();
    let trajectory = random_walk(&steps, 2, 7);
    let descriptions = descriptions_from(
        &trajectory,
        &[(10, 15), (400, 60), (1200, 33), (3000, 45), (4000, 1)],
    );
    check_all(&trajectory, &descriptions);
}

#[test]
fn scales_multiply_the_responses_and_steer_the_winner() {
    let trajectory = random_walk(
        &(0..400)
            .map(|t| ((t as f64 * 0.3).sin(), (t as f64 * 0.17).cos(), 0.0))
            .collect::<Vec<_>>(),
        2,
        9,
    );
    let descriptions = descriptions_from(&trajectory, &[(3, 20), (50, 45), (200, 7)]);
    let views: Vec<_> = descriptions.iter().map(|a| a.view()).collect();
    let stream = GradientStream::encode(trajectory.view(), 0.0).unwrap();
    let plain = PrimitiveBank::new(&views).unwrap();
    let scales = [0.5, 2.0, 1.25];
    let scaled = plain.clone().with_scales(&scales).unwrap();
    for kernel in [Kernel::Direct, Kernel::Fast] {
        let config = ResponseConfig::new(kernel, 1).unwrap();
        let a = response::responses(&stream, &plain, &config).unwrap();
        let b = response::responses(&stream, &scaled, &config).unwrap();
        for (((i, _), _), (&x, &y)) in a
            .responses
            .indexed_iter()
            .zip(a.responses.iter().zip(&b.responses))
        {
            assert!((y - scales[i] * x).abs() <= 1e-12 * y.abs().max(1.0));
        }
        let (q, l) = naive_best(&b.responses);
        assert_eq!(b.best.best, q);
        for (got, want) in b.best.response.iter().zip(&l) {
            assert!((got - want).abs() <= 1e-9 * want.abs().max(1e-300));
        }
    }
    assert!(plain.clone().with_scales(&[1.0]).is_err());
    assert!(plain.with_scales(&[1.0, 0.0, 1.0]).is_err());
}

#[test]
fn mismatched_dimensions_are_refused() {
    let stream = GradientStream::encode(Array2::zeros((10, 3)).view(), 0.0).unwrap();
    let bank = PrimitiveBank::new(&[Array2::zeros((3, 2)).view()]).unwrap();
    let err = response::best_response(&stream, &bank, &ResponseConfig::default()).unwrap_err();
    assert!(
        err.to_string().starts_with("trajectory: expected n_dims 2"),
        "{err}"
    );
    assert!(PrimitiveBank::new(&[]).is_err());
    assert!(PrimitiveBank::new(&[Array2::zeros((0, 2)).view()]).is_err());
    assert!(ResponseConfig::new(Kernel::Fast, 5000).is_err());
}

#[test]
fn segments_follow_the_winner() {
    let trajectory = Array2::from_shape_fn((31, 2), |(t, k)| match (t < 15, k) {
        (true, 0) => t as f64,
        (true, _) => 0.0,
        (false, 0) => 14.0,
        (false, _) => -((t - 14) as f64),
    });
    let right = Array2::from_shape_fn((5, 2), |(_, k)| if k == 0 { 1.0 } else { 0.0 });
    let up = Array2::from_shape_fn((5, 2), |(_, k)| if k == 1 { -1.0 } else { 0.0 });
    let stream = GradientStream::encode(trajectory.view(), 0.0).unwrap();
    let bank = PrimitiveBank::new(&[right.view(), up.view()]).unwrap();
    let best = response::best_response(&stream, &bank, &ResponseConfig::default()).unwrap();
    let seg = segment::segment(&best.best, &best.response, 0.1).unwrap();
    let kinds: Vec<usize> = seg.segments.iter().map(|s| s.index).collect();
    assert_eq!(kinds[0], 0);
    assert_eq!(*kinds.last().unwrap(), 1);
    assert!(seg.valid.iter().any(|&v| v));
}

#[test]
fn encoding_is_the_same_on_any_number_of_threads() {
    let steps: Vec<_> = (0..200_000)
        .map(|t| {
            let x = t as f64 * 0.013;
            (x.sin(), (2.1 * x).cos(), 0.3)
        })
        .collect();
    let trajectory = random_walk(&steps, 3, 11);
    let one = GradientStream::encode_on(trajectory.view(), 0.0, 1).unwrap();
    for threads in [2, 0] {
        assert_eq!(
            GradientStream::encode_on(trajectory.view(), 0.0, threads).unwrap(),
            one
        );
    }
    assert_eq!(
        one.to_array(),
        primimit::encoding::encode(trajectory.view(), 0.0).unwrap()
    );
}

//! Whole-segment matching against a naive transcription (resample by linear interpolation in
//! time, encode, DTW over the full cost matrix): equal within 1e-9, identical for any thread
//! count, and every bad input refused with the crate's error naming the parameter.

use ndarray::Array2;
use proptest::prelude::*;

use primimit::encoding;
use primimit::matching::{distance_matrix, distances, Descriptions, MatchConfig};
use primimit::Error;

/// `np.linspace(0, 1, n)`: `i * (1 / (n - 1))`, the last exactly 1 (the grid decides which
/// resampled positions coincide, so the reference must use numpy's).
fn linspace(n: usize) -> Vec<f64> {
    let mut t: Vec<f64> = (0..n).map(|i| i as f64 * (1.0 / (n - 1) as f64)).collect();
    t[n - 1] = 1.0;
    t
}

/// `path` at `n` times evenly spaced from 0 to 1, linear between frames (`np.interp`).
fn resample(path: &Array2<f64>, n: usize) -> Array2<f64> {
    let old = linspace(path.nrows());
    let new = linspace(n);
    Array2::from_shape_fn((n, path.ncols()), |(i, k)| {
        let x = new[i];
        let j = (0..path.nrows()).rev().find(|&j| old[j] <= x).unwrap();
        if j + 1 == path.nrows() {
            return path[[j, k]];
        }
        let (y0, y1) = (path[[j, k]], path[[j + 1, k]]);
        (y1 - y0) / (old[j + 1] - old[j]) * (x - old[j]) + y0
    })
}

fn path_of(gradients: &Array2<f64>) -> Array2<f64> {
    let mut path = Array2::zeros((gradients.nrows() + 1, gradients.ncols()));
    for j in 0..gradients.nrows() {
        for k in 0..gradients.ncols() {
            path[[j + 1, k]] = path[[j, k]] + gradients[[j, k]];
        }
    }
    path
}

fn naive_dtw(a: &Array2<f64>, b: &Array2<f64>, band: Option<usize>) -> f64 {
    let n = a.nrows();
    let mut acc = vec![vec![f64::INFINITY; n + 1]; n + 1];
    acc[0][0] = 0.0;
    for i in 1..=n {
        for j in 1..=n {
            if band.is_some_and(|w| i.abs_diff(j) > w) {
                continue;
            }
            let c = (&a.row(i - 1) - &b.row(j - 1)).mapv(|x| x * x).sum();
            acc[i][j] = c + acc[i - 1][j - 1].min(acc[i - 1][j]).min(acc[i][j - 1]);
        }
    }
    acc[n][n]
}

fn naive(
    segment: &Array2<f64>,
    descriptions: &[Array2<f64>],
    length: usize,
    band: Option<usize>,
) -> Vec<f64> {
    let encode = |p: &Array2<f64>| encoding::encode(resample(p, length + 1).view(), 0.0).unwrap();
    let target = encode(segment);
    descriptions
        .iter()
        .map(|g| naive_dtw(&target, &encode(&path_of(g)), band))
        .collect()
}

/// Positions with some repeated frames (zero steps), `frames x d`.
fn trajectory(frames: usize, d: usize) -> impl Strategy<Value = Array2<f64>> {
    prop::collection::vec((-5.0..5.0_f64, prop::bool::weighted(0.8)), frames * d).prop_map(
        move |v| {
            let mut path = Array2::zeros((frames, d));
            for t in 1..frames {
                let moves = v[t * d].1;
                for k in 0..d {
                    path[[t, k]] = path[[t - 1, k]] + if moves { v[t * d + k].0 } else { 0.0 };
                }
            }
            path
        },
    )
}

/// Segments, description paths, the length and the band.
type Case = (Vec<Array2<f64>>, Vec<Array2<f64>>, usize, Option<usize>);

fn case() -> impl Strategy<Value = Case> {
    (2..=3_usize).prop_flat_map(|d| {
        (
            prop::collection::vec((2..40_usize).prop_flat_map(move |n| trajectory(n, d)), 1..4),
            prop::collection::vec(
                (2..30_usize)
                    .prop_map(move |n| n)
                    .prop_flat_map(move |n| trajectory(n, d)),
                1..5,
            ),
            1..40_usize,
            prop::option::of(0..6_usize),
        )
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn distances_equal_the_naive_transcription((segments, paths, length, band) in case()) {
        // descriptions are the gradients of random paths (unit or zero rows)
        let descriptions: Vec<Array2<f64>> = paths
            .iter()
            .map(|p| encoding::encode(p.view(), 0.0).unwrap())
            .collect();
        let views: Vec<_> = descriptions.iter().map(|a| a.view()).collect();
        let bank = Descriptions::from_views(&views).unwrap();
        let segment_views: Vec<_> = segments.iter().map(|a| a.view()).collect();
        let config = MatchConfig::new(length, band, 1).unwrap();
        let all = distance_matrix(&segment_views, &bank, &config).unwrap();
        for (s, segment) in segments.iter().enumerate() {
            let want = naive(segment, &descriptions, length, band);
            for (i, w) in want.iter().enumerate() {
                prop_assert!((all[[s, i]] - w).abs() <= 1e-9, "{} vs {}", all[[s, i]], w);
            }
            prop_assert_eq!(distances(segment.view(), &bank, &config).unwrap(), all.row(s).to_vec());
        }
        for threads in [0, 2, 3] {
            let config = MatchConfig::new(length, band, threads).unwrap();
            prop_assert_eq!(&distance_matrix(&segment_views, &bank, &config).unwrap(), &all);
        }
    }
}

#[test]
fn a_description_matches_its_own_path_exactly_and_tiles_cover_everything() {
    // 40 descriptions and 35 segments: partial tiles on both axes
    let descriptions: Vec<Array2<f64>> = (0..40)
        .map(|i| {
            let a = f64::from(i) * 0.3;
            Array2::from_shape_fn((5 + i as usize % 7, 2), |(j, k)| {
                let t = a + j as f64 * 0.2;
                if k == 0 {
                    t.cos()
                } else {
                    t.sin()
                }
            })
        })
        .collect();
    let views: Vec<_> = descriptions.iter().map(|a| a.view()).collect();
    let bank = Descriptions::from_views(&views).unwrap();
    let paths: Vec<Array2<f64>> = descriptions.iter().take(35).map(path_of).collect();
    let segment_views: Vec<_> = paths.iter().map(|a| a.view()).collect();
    let config = MatchConfig::new(16, Some(1), 2).unwrap();
    let all = distance_matrix(&segment_views, &bank, &config).unwrap();
    assert_eq!(all.dim(), (35, 40));
    for s in 0..35 {
        assert!(all[[s, s]] < 1e-20, "{s}: {}", all[[s, s]]);
        assert!(all.row(s).iter().all(|d| d.is_finite() && *d >= 0.0));
    }
    let none = distance_matrix(&[], &bank, &config).unwrap();
    assert_eq!(none.dim(), (0, 40));
}

#[test]
fn bad_parameters_are_refused_naming_them() {
    for length in [0, MatchConfig::MAX_LENGTH + 1, 1_000_000] {
        let e = MatchConfig::new(length, None, 0).unwrap_err();
        assert!(matches!(e, Error::InvalidParameter { name: "length", .. }));
        assert!(e.to_string().contains("from 1 to 4096"), "{e}");
    }
    assert_eq!(MatchConfig::MAX_LENGTH, 4096); // the message above spells it
    let e = MatchConfig::new(8, None, 5000).unwrap_err();
    assert!(matches!(
        e,
        Error::InvalidParameter {
            name: "threads",
            ..
        }
    ));
    let c = MatchConfig::new(8, Some(2), 3).unwrap();
    assert_eq!((c.length(), c.band(), c.threads()), (8, Some(2), 3));
}

#[test]
fn bad_segments_are_refused_naming_them() {
    let line = Array2::from_shape_fn((4, 2), |(j, k)| if k == 0 { j as f64 } else { 0.0 });
    let bank = Descriptions::from_views(&[ndarray::array![[1.0, 0.0]].view()]).unwrap();
    let config = MatchConfig::new(8, None, 1).unwrap();
    let one_frame = Array2::<f64>::zeros((1, 2));
    let three_d = Array2::<f64>::zeros((4, 3));
    let mut nan = line.clone();
    nan[[2, 1]] = f64::NAN;
    let e = distance_matrix(&[line.view(), one_frame.view()], &bank, &config).unwrap_err();
    assert!(
        matches!(
            e,
            Error::Shape {
                name: "segments",
                ..
            }
        ),
        "{e}"
    );
    let e = distances(three_d.view(), &bank, &config).unwrap_err();
    assert!(
        matches!(
            e,
            Error::Shape {
                name: "segment_trajectory",
                ..
            }
        ),
        "{e}"
    );
    assert!(e.to_string().contains("n_dims 2"), "{e}");
    let e = distances(nan.view(), &bank, &config).unwrap_err();
    assert!(matches!(e, Error::NonFinite { frame: 2, .. }), "{e}");
}

#[test]
fn a_longer_band_never_costs_more() {
    let segment = Array2::from_shape_fn((30, 2), |(j, k)| {
        let t = j as f64 * 0.25;
        if k == 0 {
            t.cos() * 10.0
        } else {
            (2.0 * t).sin() * 6.0
        }
    });
    let gradients = encoding::encode(segment.view(), 0.0).unwrap();
    let reversed = Array2::from_shape_fn(gradients.dim(), |(j, k)| {
        -gradients[[gradients.nrows() - 1 - j, k]]
    });
    let bank = Descriptions::from_views(&[reversed.view()]).unwrap();
    let mut last = f64::INFINITY;
    for band in [Some(0), Some(1), Some(2), Some(4), Some(8), None] {
        let d = distances(
            segment.view(),
            &bank,
            &MatchConfig::new(24, band, 1).unwrap(),
        )
        .unwrap();
        assert!(d[0] <= last, "band {band:?}: {} > {last}", d[0]);
        last = d[0];
    }
}

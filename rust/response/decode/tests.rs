//! Tests of the segmental decoding (`super`): hand-made cases, bad parameters, the blocked
//! kernels against a reference programme over the whole response matrix, and properties
//! (proptest).

use super::*;
use ndarray::{array, Array2};
use proptest::prelude::*;

fn run(path: &Array2<f64>, descriptions: &[Array2<f64>], penalty: f64) -> Decoded {
    let views: Vec<_> = descriptions.iter().map(|p| p.view()).collect();
    let bank = PrimitiveBank::new(&views).unwrap();
    let chance: Vec<f64> = descriptions
        .iter()
        .map(|p| p.nrows() as f64 + p.iter().map(|c| c * c).sum::<f64>())
        .collect();
    let stream = GradientStream::encode(path.view(), 0.0).unwrap();
    let config = DecodeConfig::new(0.5, penalty).unwrap();
    decode(&stream, &bank, &chance, &config, &ResponseConfig::default()).unwrap()
}

#[test]
fn a_line_then_a_turn() {
    let right = Array2::from_shape_fn((5, 2), |(_, k)| if k == 0 { 1.0 } else { 0.0 });
    let up = Array2::from_shape_fn((5, 2), |(_, k)| if k == 1 { -1.0 } else { 0.0 });
    let mut path = Array2::zeros((11, 2));
    for t in 1..11 {
        path[[t, 0]] = t.min(5) as f64;
        path[[t, 1]] = -(t.saturating_sub(5) as f64);
    }
    let out = run(&path, &[right, up], 1.0);
    assert_eq!(out.starts, vec![0, 5]);
    assert_eq!(out.indices, vec![0, 1]);
    for g in out.gains {
        approx::assert_relative_eq!(g, 4.0, epsilon = 1e-9);
    }
}

#[test]
fn nothing_fits_nothing_decoded() {
    let up = array![[0.0, -1.0], [0.0, -1.0], [0.0, -1.0]];
    let path = array![[0.0, 0.0], [0.0, 1.0], [0.0, 2.0], [0.0, 3.0], [0.0, 4.0]];
    assert!(run(&path, &[up], 0.0).starts.is_empty());
}

#[test]
fn a_stroke_between_stops_pays_less() {
    let right = Array2::from_shape_fn((2, 2), |(_, k)| if k == 0 { 1.0 } else { 0.0 });
    let path = array![[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [3.0, 0.0], [4.0, 0.0]];
    let views = [right.view()];
    let bank = PrimitiveBank::new(&views).unwrap();
    let stream = GradientStream::encode(path.view(), 0.0).unwrap();
    let config = DecodeConfig::new(0.5, 3.0).unwrap();
    let rc = ResponseConfig::default();
    let run = |c: &[f64]| decode_with_boundaries(&stream, &bank, &[4.0], &config, &rc, Some(c));
    // gain 2 - 3 max(c_s, c_k): only windows with both ends at 0.5 pay
    let out = run(&[0.5, 1.0, 0.5, 1.0, 1.0]).unwrap();
    assert_eq!(out.starts, vec![0]);
    approx::assert_relative_eq!(out.gains[0], 0.5, epsilon = 1e-9);
    assert!(run(&[0.5, 1.0, 1.0, 1.0, 0.5]).unwrap().starts.is_empty());
    assert_eq!(run(&[0.5, 1.0, 0.5, 1.0, 0.5]).unwrap().starts, vec![0, 2]);
    assert!(run(&[1.0; 4]).is_err());
    assert!(run(&[0.5, 1.0, 0.5, 1.0, 1.5]).is_err());
    assert!(run(&[0.5, 1.0, 0.5, 1.0, f64::NAN]).is_err());
}

#[test]
fn bad_parameters_are_errors() {
    assert!(DecodeConfig::new(0.0, 0.0).is_err());
    assert!(DecodeConfig::new(0.5, f64::NAN).is_err());
    let up = array![[0.0, -1.0]];
    let bank = PrimitiveBank::new(&[up.view()]).unwrap();
    let stream = GradientStream::encode(array![[0.0, 0.0], [0.0, 1.0]].view(), 0.0).unwrap();
    let config = DecodeConfig::new(0.5, 0.0).unwrap();
    let rc = ResponseConfig::default();
    assert!(decode(&stream, &bank, &[], &config, &rc).is_err());
    assert!(decode(&stream, &bank, &[-1.0], &config, &rc).is_err());
}

/// The decoding the obvious way: the whole `(N, n)` matrix, every window relaxed.
fn reference(
    stream: &GradientStream,
    bank: &PrimitiveBank,
    chance: &[f64],
    config: &DecodeConfig,
    boundaries: Option<&[f64]>,
) -> Vec<(usize, usize)> {
    let r = crate::response::responses(stream, bank, &ResponseConfig::default())
        .unwrap()
        .responses;
    let n = stream.len();
    let mut value = vec![f64::NEG_INFINITY; n + 1];
    let mut back = vec![0; n + 1];
    value[0] = 0.0;
    for s in 0..n {
        if value[s] > value[s + 1] {
            value[s + 1] = value[s];
            back[s + 1] = 0;
        }
        for (i, &l) in bank.lengths().iter().enumerate() {
            if s + l <= n && r[[i, s]] > 0.0 {
                let share = boundaries.map_or(1.0, |c| c[s].max(c[s + l]));
                let cost = config.penalty * share;
                let g = gain(r[[i, s]], l as f64, chance[i], config.kappa, cost);
                if g > 0.0 && value[s] + g > value[s + l] {
                    value[s + l] = value[s] + g;
                    back[s + l] = i + 1;
                }
            }
        }
    }
    let (mut out, mut k) = (Vec::new(), n);
    while k > 0 {
        if back[k] == 0 {
            k -= 1;
        } else {
            let i = back[k] - 1;
            k -= bank.lengths()[i];
            out.push((k, i));
        }
    }
    out.reverse();
    out
}

#[test]
fn blocks_and_kernels_agree_with_the_whole_matrix() {
    // 20 000 gradients cross two block boundaries; a wandering path with straight runs
    let n = 20_000;
    let mut path = Array2::zeros((n + 1, 2));
    let (mut heading, mut seed) = (0.0_f64, 12_345_u64);
    for t in 0..n {
        seed = seed.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1);
        let u = (seed >> 11) as f64 / (1_u64 << 53) as f64;
        heading += if (t / 40) % 3 == 0 {
            0.02
        } else {
            2.0 * u - 1.0
        };
        path[[t + 1, 0]] = path[[t, 0]] + heading.cos();
        path[[t + 1, 1]] = path[[t, 1]] + heading.sin();
    }
    let stream = GradientStream::encode(path.view(), 0.0).unwrap();
    let descriptions: Vec<Array2<f64>> = [(5, 0.0), (9, 0.3), (14, -0.2), (30, 0.1)]
        .iter()
        .map(|&(l, turn)| {
            Array2::from_shape_fn((l, 2), |(j, k)| {
                let a = turn * j as f64;
                if k == 0 {
                    a.cos()
                } else {
                    a.sin()
                }
            })
        })
        .collect();
    let views: Vec<_> = descriptions.iter().map(|p| p.view()).collect();
    let bank = PrimitiveBank::new(&views).unwrap();
    let chance: Vec<f64> = descriptions
        .iter()
        .map(|p| 2.0 * p.nrows() as f64)
        .collect();
    let config = DecodeConfig::new(0.5, 1.5).unwrap();
    // every third position a stop at a pseudo-random factor, the rest 1
    let cheap: Vec<f64> = (0..=n)
        .map(|k| {
            if k % 3 == 0 {
                ((k * 7919) % 101) as f64 / 100.0
            } else {
                1.0
            }
        })
        .collect();
    for (boundaries, kernel) in [
        (None, super::super::Kernel::Fast),
        (None, super::super::Kernel::Direct),
        (Some(cheap.as_slice()), super::super::Kernel::Fast),
    ] {
        let expected = reference(&stream, &bank, &chance, &config, boundaries);
        assert!(expected.len() > 100);
        for threads in [1, 2, 3] {
            let rc = ResponseConfig::new(kernel, threads).unwrap();
            let out =
                decode_with_boundaries(&stream, &bank, &chance, &config, &rc, boundaries).unwrap();
            let got: Vec<(usize, usize)> = out
                .starts
                .iter()
                .copied()
                .zip(out.indices.iter().copied())
                .collect();
            let first = got.iter().zip(&expected).position(|(a, b)| a != b);
            assert!(
                first.is_none() && got.len() == expected.len(),
                "{kernel:?}, {threads} threads: {} windows against {}, first difference at {first:?}",
                got.len(),
                expected.len()
            );
        }
    }
}

proptest! {
    #[test]
    fn windows_are_ordered_disjoint_and_gainful(
        steps in proptest::collection::vec((-1.0_f64..1.0, -1.0_f64..1.0), 2..80),
        lens in proptest::collection::vec(1_usize..12, 1..4),
        penalty in 0.0_f64..3.0,
    ) {
        let mut path = Array2::zeros((steps.len() + 1, 2));
        for (t, (dx, dy)) in steps.iter().enumerate() {
            path[[t + 1, 0]] = path[[t, 0]] + dx;
            path[[t + 1, 1]] = path[[t, 1]] + dy;
        }
        let descriptions: Vec<Array2<f64>> = lens
            .iter()
            .enumerate()
            .map(|(j, &l)| {
                let a = j as f64;
                Array2::from_shape_fn((l, 2), |(_, k)| if k == 0 { a.cos() } else { a.sin() })
            })
            .collect();
        let out = run(&path, &descriptions, penalty);
        let mut next = 0;
        for j in 0..out.starts.len() {
            prop_assert!(out.starts[j] >= next);
            next = out.starts[j] + lens[out.indices[j]];
            prop_assert!(next <= steps.len());
            prop_assert!(out.gains[j] > 0.0);
        }
        prop_assert_eq!(&out, &run(&path, &descriptions, penalty));
    }
}

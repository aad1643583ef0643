//! The measurement behind the AVX2 tile shape (`tile_shape`): every candidate shape on
//! one thread, results checked against the chosen one. Run with
//! `cargo test --release --lib tile_candidates -- --ignored --nocapture`; benches/README.md
//! has the figures.

use super::tests::best_shaped;
use super::{Arch, GradientStream, PrimitiveBank, Shape, ShapeOp};
use ndarray::Array2;

/// The AVX2 tile shape's measurement: every candidate shape on one thread, the issue's
/// case (a smooth random path, 24 descriptions of lengths 15..60, d = 2) at 2e5 frames,
/// median of 7, in turns. Run with
/// `cargo test --release --lib tile_candidates -- --ignored --nocapture`.
#[test]
#[ignore = "a measurement, minutes in debug builds"]
#[cfg(target_arch = "x86_64")]
fn tile_candidates() {
    let Some(v3) = pulp::x86::V3::try_new() else {
        return;
    };
    let arch = Arch::V3(v3);
    let mut seed = 7_u64;
    let mut uniform = move || {
        seed = seed
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (seed >> 11) as f64 / (1_u64 << 53) as f64
    };
    let mut path = |n: usize| {
        let (mut heading, mut x, mut y) = (0.0_f64, 0.0, 0.0);
        Array2::from_shape_fn((n, 2), |(_, k)| {
            if k == 0 {
                heading += (uniform() - 0.5) * 0.6;
                x += heading.cos() * 2.0 + (uniform() - 0.5);
                y += heading.sin() * 2.0 + (uniform() - 0.5);
                x
            } else {
                y
            }
        })
    };
    let trajectory = path(200_001);
    let source = path(3000);
    let lengths: Vec<usize> = (0..24).map(|i| 15 + (i * 37 + 11) % 46).collect();
    let cuts: Vec<Array2<f64>> = lengths
        .iter()
        .enumerate()
        .map(|(i, &l)| {
            let rows = source.slice_axis(
                ndarray::Axis(0),
                ndarray::Slice::from(i * 100..=i * 100 + l),
            );
            crate::encoding::encode(rows, 0.0).unwrap()
        })
        .collect();
    let views: Vec<_> = cuts.iter().map(|c| c.view()).collect();
    let bank = PrimitiveBank::new(&views).unwrap();
    let stream = GradientStream::encode(trajectory.view(), 0.0).unwrap();
    macro_rules! list {
        ($(($rows:literal, $vectors:literal)),*) => {
            [$(Shape::new($rows, $vectors)),*]
        };
    }
    let shapes = candidate_shapes!(list);
    let reference = best_shaped(arch, arch.dispatch(ShapeOp), &stream, &bank);
    // The host is shared: time on the CPU (Linux's per-thread schedstat, ns) is what
    // the shape decides; wall time is printed beside it.
    let on_cpu = || {
        std::fs::read_to_string("/proc/thread-self/schedstat")
            .ok()
            .and_then(|s| s.split_whitespace().next()?.parse::<f64>().ok())
            .map(|ns| ns * 1e-9)
    };
    let mut times = vec![(Vec::new(), Vec::new()); shapes.len()];
    for _ in 0..7 {
        for (shape, (cpu, wall)) in shapes.iter().zip(&mut times) {
            let (cpu0, wall0) = (on_cpu(), std::time::Instant::now());
            let got = best_shaped(arch, *shape, &stream, &bank);
            wall.push(wall0.elapsed().as_secs_f64());
            if let (Some(a), Some(b)) = (cpu0, on_cpu()) {
                cpu.push(b - a);
            }
            assert_eq!(got.best, reference.best);
        }
    }
    let median = |times: &mut Vec<f64>| {
        times.sort_by(f64::total_cmp);
        stream.len() as f64 / times.get(times.len() / 2).copied().unwrap_or(f64::NAN)
    };
    for (shape, (cpu, wall)) in shapes.iter().zip(&mut times) {
        eprintln!(
            "{} x {}: {:.3e} frames per CPU second, {:.3e} frames/s wall",
            shape.rows,
            shape.vectors,
            median(cpu),
            median(wall)
        );
    }
}

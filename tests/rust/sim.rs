//! The simulated torso through its public API: physics sanity, determinism, robustness and
//! tracking (DESIGN.md section 6, issue 4).

use ndarray::Array2;
use primimit::sim::kinematics::{kinetic_energy, potential_energy, Frames};
use primimit::sim::model::Model;
use primimit::sim::{
    Body, DampingMode, Engine, Gains, Record, RolloutOptions, Targets, TorsoConfig, TorsoSim, N_DOF,
};
use primimit::Error;
use proptest::prelude::*;

/// The physics tests hold for both engines.
const ENGINES: [Engine; 2] = [Engine::Rapier, Engine::Articulated];

fn random_pose(sim: &TorsoSim, seed: u64, margin: f64) -> [f64; N_DOF] {
    let limits = sim.joint_limits();
    let mut s = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
    std::array::from_fn(|j| {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        let u = (s >> 11) as f64 / (1_u64 << 53) as f64;
        let [lo, hi] = limits[j];
        lo + (margin + (1.0 - 2.0 * margin) * u) * (hi - lo)
    })
}

/// A circle of `radius_m` at `freq_hz` in the frontal (y-z) plane, `depth_m` in front of
/// each shoulder and `drop_m` below it, sampled at `fps` for `duration_s`.
fn circles(sim: &TorsoSim, fps: f64, duration_s: f64) -> [Array2<f64>; 2] {
    let (radius, freq, depth, drop) = (0.15, 0.5, 0.35, 0.15);
    // Truncation intended: a whole number of frames.
    #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
    let n = (duration_s * fps).round() as usize + 1;
    sim.shoulder_positions().map(|s| {
        Array2::from_shape_fn((n, 3), |(i, k)| {
            let phase = 2.0 * std::f64::consts::PI * freq * i as f64 / fps;
            let c = [s[0] + depth, s[1], s[2] - drop];
            [
                c[0],
                c[1] + radius * phase.cos(),
                c[2] + radius * phase.sin(),
            ][k]
        })
    })
}

fn hold(sim: &TorsoSim, offset: [f64; 3], n: usize) -> [Array2<f64>; 2] {
    sim.shoulder_positions()
        .map(|s| Array2::from_shape_fn((n, 3), |(_, k)| s[k] + offset[k]))
}

fn assert_finite(out: &primimit::sim::Rollout) {
    assert!(out.joint_angles.iter().all(|v| v.is_finite()));
    assert!(out.joint_velocities.iter().all(|v| v.is_finite()));
    assert!(out.torques.iter().all(|v| v.is_finite()));
    for side in 0..2 {
        assert!(out.hand_positions[side].iter().all(|v| v.is_finite()));
    }
}

#[test]
fn public_facts() {
    let sim = TorsoSim::new(&TorsoConfig::default()).unwrap();
    let names = sim.joint_names();
    assert_eq!(names.len(), 20);
    let unique: std::collections::BTreeSet<_> = names.iter().collect();
    assert_eq!(unique.len(), 20);
    let [l, r] = sim.shoulder_positions();
    assert!(l[1] > 0.15 && r[1] < -0.15 && (l[1] + r[1]).abs() < 1e-12);
    assert!(l[2] > 0.3 && l[2] < 0.5);
    assert!((0.55..0.7).contains(&sim.arm_length()));
    assert!(sim.torque_limits().iter().all(|&t| t > 0.0));
}

#[test]
#[allow(clippy::float_cmp)] // exactly zero torque is the claim
fn zero_gains_without_gravity_stay_still() {
    for engine in ENGINES {
        let mut sim = TorsoSim::new(&TorsoConfig::default().engine(engine).gravity(false)).unwrap();
        sim.set_gains(Gains::zero());
        let q = random_pose(&sim, 3, 0.1);
        sim.set_state(&q, &[0.0; N_DOF]).unwrap();
        let targets = Targets {
            positions: [[0.5, 0.5, 0.5], [0.5, -0.5, 0.5]],
            velocities: [[1.0, 0.0, 0.0]; 2],
        };
        for _ in 0..2000 {
            sim.step(&targets).unwrap();
        }
        let s = sim.state();
        assert_eq!(s.torques, [0.0; N_DOF]);
        for (j, (&a, &b)) in s.joint_angles.iter().zip(&q).enumerate() {
            assert!((a - b).abs() < 1e-12, "joint {j}");
            assert!(s.joint_velocities[j].abs() < 1e-12);
        }
    }
}

#[test]
fn gravity_compensation_alone_holds_any_pose_for_ten_seconds() {
    for engine in ENGINES {
        let mut sim = TorsoSim::new(&TorsoConfig::default().engine(engine)).unwrap();
        let gains = Gains::zero()
            .into_builder()
            .gravity_compensation(true)
            .build()
            .unwrap();
        sim.set_gains(gains);
        for seed in [1, 2, 3] {
            let q = random_pose(&sim, seed, 0.1);
            sim.set_state(&q, &[0.0; N_DOF]).unwrap();
            let start = sim.state();
            for _ in 0..10_000 {
                sim.step(&Targets::default()).unwrap();
            }
            let end = sim.state();
            for side in 0..2 {
                let d: f64 = (0..3)
                    .map(|k| (end.hand_positions[side][k] - start.hand_positions[side][k]).powi(2))
                    .sum::<f64>()
                    .sqrt();
                assert!(d < 1e-3, "{engine:?} seed {seed} side {side}: drift {d} m");
            }
            let worst = (0..N_DOF)
                .map(|j| (end.joint_angles[j] - q[j]).abs())
                .fold(0.0, f64::max);
            assert!(
                worst < 1e-3,
                "{engine:?} seed {seed}: joint drift {worst} rad"
            );
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 12, .. ProptestConfig::default() })]

    /// With only passive damping and no gravity, kinetic energy never grows.
    #[test]
    fn damping_without_input_never_adds_energy(
        seed in 0_u64..1_000_000,
        damping in 0.05_f64..5.0,
        speed in 0.0_f64..2.0,
        engine in prop_oneof![Just(Engine::Rapier), Just(Engine::Articulated)],
    ) {
        let config = TorsoConfig::default().gravity(false).engine(engine);
        let mut sim = TorsoSim::new(&config).unwrap();
        let gains = Gains::zero().into_builder().joint_damping(damping).build().unwrap();
        sim.set_gains(gains);
        let q = random_pose(&sim, seed, 0.3);
        let qd = random_pose(&sim, seed ^ 0xABCD, 0.0).map(|v| speed * v.sin());
        sim.set_state(&q, &qd).unwrap();
        let model = Model::new(&Body::default());
        let energy = |s: &primimit::sim::State| {
            kinetic_energy(&model, &Frames::new(&model, &s.joint_angles), &s.joint_velocities)
        };
        let mut previous = energy(&sim.state());
        for _ in 0..300 {
            let s = sim.step(&Targets::default()).unwrap();
            let e = energy(&s);
            prop_assert!(e <= previous * (1.0 + 1e-9) + 1e-12, "{} -> {}", previous, e);
            previous = e;
        }
    }
}

/// With gravity, passive damping and no input, the torso never holds more mechanical energy
/// (kinetic + potential) than it started with, although it falls onto its joint limits.
/// (Step to step it can gain a little at a limit: Rapier corrects a limit violation with a
/// velocity bias, which lifts the body against gravity; docs/torso.md.)
#[test]
fn damping_with_gravity_never_exceeds_the_initial_energy() {
    for engine in ENGINES {
        let model = Model::new(&Body::default());
        let g = nalgebra::Vector3::new(0.0, 0.0, -9.81);
        for seed in 0..6 {
            let mut sim = TorsoSim::new(&TorsoConfig::default().engine(engine)).unwrap();
            let gains = Gains::zero()
                .into_builder()
                .joint_damping(0.5)
                .build()
                .unwrap();
            sim.set_gains(gains);
            let q = random_pose(&sim, 100 + seed, 0.2);
            sim.set_state(&q, &[0.0; N_DOF]).unwrap();
            let energy = |s: &primimit::sim::State| {
                let f = Frames::new(&model, &s.joint_angles);
                kinetic_energy(&model, &f, &s.joint_velocities) + potential_energy(&model, &f, &g)
            };
            let start = energy(&sim.state());
            let mut end = start;
            for _ in 0..3000 {
                end = energy(&sim.step(&Targets::default()).unwrap());
                assert!(
                    end <= start + 1e-9,
                    "{engine:?} seed {seed}: {start} J -> {end} J"
                );
            }
            assert!(
                end < start - 1.0,
                "{engine:?} seed {seed}: the fall dissipates ({start} -> {end} J)"
            );
        }
    }
}

#[test]
#[allow(clippy::float_cmp)] // bit-identical is the claim
fn same_via_points_give_bit_identical_trajectories() {
    for engine in ENGINES {
        let run = || {
            let mut sim = TorsoSim::new(&TorsoConfig::default().engine(engine)).unwrap();
            let [l, r] = circles(&sim, 30.0, 1.0);
            let opts = RolloutOptions::default().record(Record::EveryStep);
            sim.rollout(l.view(), r.view(), 30.0, &Gains::default(), 0.001, &opts)
                .unwrap()
        };
        let (a, b) = (run(), run());
        assert_eq!(a.joint_angles, b.joint_angles);
        assert_eq!(a.torques, b.torques);
        assert_eq!(a.tracking_rms_m, b.tracking_rms_m);
    }
}

#[test]
fn chunked_rollout_equals_whole_rollout() {
    for engine in ENGINES {
        let mut sim = TorsoSim::new(&TorsoConfig::default().engine(engine)).unwrap();
        let [l, r] = circles(&sim, 30.0, 0.5);
        let (g, opts) = (Gains::default(), RolloutOptions::default());
        let whole = sim
            .rollout(l.view(), r.view(), 30.0, &g, 0.001, &opts)
            .unwrap();
        sim.reset();
        let mut run = sim
            .begin_rollout(l.view(), r.view(), 30.0, &g, 0.001, &opts)
            .unwrap();
        let mut chunks = 0;
        while !sim.advance(&mut run, 97).unwrap() {
            chunks += 1;
        }
        assert!(chunks > 3);
        let pieces = run.finish();
        assert_eq!(whole.joint_angles, pieces.joint_angles);
        assert_eq!(whole.n_steps, 500);
        // One row per via-point frame (16 frames, the last at 0.5 s is not simulated past).
        assert_eq!(whole.times_s.len(), 15);
    }
}

#[test]
fn rollouts_of_a_streams_next_frames_go_on_from_the_last_one() {
    // A stream's frames simulated a few at a time, each rollout given a frame before and two
    // after for the targets' spline and started from the simulator's state, follow the
    // whole rollout's hands; a start frame past the via-points is refused.
    for engine in ENGINES {
        let mut sim = TorsoSim::new(&TorsoConfig::default().engine(engine)).unwrap();
        let [l, r] = circles(&sim, 30.0, 2.0);
        let g = Gains::default();
        let whole = sim
            .rollout(
                l.view(),
                r.view(),
                30.0,
                &g,
                0.001,
                &RolloutOptions::default(),
            )
            .unwrap();
        sim.reset();
        let (n, chunk) = (l.nrows(), 7);
        let mut hands = Vec::new();
        for a in (0..n - 1).step_by(chunk) {
            let b = (a + chunk).min(n - 1);
            let (lo, hi) = (a.saturating_sub(1), (b + 2).min(n));
            let opts = RolloutOptions::default()
                .start_at_first_target(a == 0)
                .start_frame(a - lo)
                .duration_s((b - a) as f64 / 30.0);
            let part = sim
                .rollout(
                    l.slice_axis(ndarray::Axis(0), ndarray::Slice::from(lo..hi)),
                    r.slice_axis(ndarray::Axis(0), ndarray::Slice::from(lo..hi)),
                    30.0,
                    &g,
                    0.001,
                    &opts,
                )
                .unwrap();
            assert_finite(&part);
            hands.extend(
                part.hand_positions[0]
                    .rows()
                    .into_iter()
                    .map(|h| h.to_owned()),
            );
        }
        assert_eq!(hands.len(), whole.hand_positions[0].nrows());
        let sq: f64 = hands
            .iter()
            .zip(whole.hand_positions[0].rows())
            .map(|(a, b)| (a - &b).mapv(|v| v * v).sum())
            .sum();
        let rms = (sq / hands.len() as f64).sqrt();
        assert!(rms < 0.003, "{engine:?}: {rms} m");
        let past = RolloutOptions::default().start_frame(n);
        assert!(sim
            .rollout(l.view(), r.view(), 30.0, &g, 0.001, &past)
            .is_err());
    }
}

#[test]
fn tracks_a_circle_to_the_goal() {
    for engine in ENGINES {
        let mut sim = TorsoSim::new(&TorsoConfig::default().engine(engine)).unwrap();
        let [l, r] = circles(&sim, 30.0, 3.0);
        let opts = RolloutOptions::default().rms_after_s(1.0);
        let out = sim
            .rollout(l.view(), r.view(), 30.0, &Gains::default(), 0.001, &opts)
            .unwrap();
        assert_finite(&out);
        for side in 0..2 {
            assert!(
                out.tracking_rms_m[side] <= 0.005,
                "{:?}",
                out.tracking_rms_m
            );
        }
        assert_eq!(out.unreachable_frames, [0, 0]);
        assert_eq!(out.clipped_steps, 0);
    }
}

#[test]
fn absolute_damping_lags() {
    for engine in ENGINES {
        let mut sim = TorsoSim::new(&TorsoConfig::default().engine(engine)).unwrap();
        let [l, r] = circles(&sim, 30.0, 3.0);
        let opts = RolloutOptions::default().rms_after_s(1.0);
        let paper = Gains::builder()
            .damping_mode(DampingMode::Absolute)
            .build()
            .unwrap();
        let lagging = sim
            .rollout(l.view(), r.view(), 30.0, &paper, 0.001, &opts)
            .unwrap();
        sim.reset();
        let tracking = sim
            .rollout(l.view(), r.view(), 30.0, &Gains::default(), 0.001, &opts)
            .unwrap();
        assert!(lagging.tracking_rms_m[0] > 2.0 * tracking.tracking_rms_m[0]);
    }
}

#[test]
fn unreachable_via_points_saturate_and_are_counted() {
    for engine in ENGINES {
        let mut sim = TorsoSim::new(&TorsoConfig::default().engine(engine)).unwrap();
        let n = 60;
        let [mut l, mut r] = hold(&sim, [0.3, 0.0, -0.2], n);
        for i in 10..30 {
            l[[i, 0]] = 5.0; // far beyond arm length
            r[[i, 0]] = -1.0; // behind the body
        }
        let out = sim
            .rollout(
                l.view(),
                r.view(),
                30.0,
                &Gains::default(),
                0.001,
                &RolloutOptions::default(),
            )
            .unwrap();
        assert_finite(&out);
        assert_eq!(out.unreachable_frames, [20, 20]);
        let shoulders = sim.shoulder_positions();
        for (side, shoulder) in shoulders.iter().enumerate() {
            for row in out.targets[side].rows() {
                let d: f64 = (0..3)
                    .map(|k| (row[k] - shoulder[k]).powi(2))
                    .sum::<f64>()
                    .sqrt();
                assert!(d <= 0.95 * sim.arm_length() + 1e-9);
                assert!(row[0] >= -0.1 - 1e-12);
            }
        }
    }
}

#[test]
fn nan_gaps_and_a_one_metre_jump_stay_finite() {
    for engine in ENGINES {
        let mut sim = TorsoSim::new(&TorsoConfig::default().engine(engine)).unwrap();
        let n = 90;
        let [mut l, mut r] = hold(&sim, [0.3, 0.0, -0.2], n);
        for i in 20..40 {
            l.row_mut(i).fill(f64::NAN);
        }
        r[[0, 0]] = f64::NAN;
        for i in 45..n {
            r[[i, 2]] += 1.0; // a metre up in one frame (saturates at the boundary)
            l[[i, 1]] -= 1.0;
        }
        let out = sim
            .rollout(
                l.view(),
                r.view(),
                30.0,
                &Gains::default(),
                0.001,
                &RolloutOptions::default(),
            )
            .unwrap();
        assert_finite(&out);
        assert_eq!(out.gap_frames, [20, 1]);
        // During the gap the left target holds the last valid via-point.
        let before = out.targets[0].row(19).to_owned();
        assert_eq!(out.targets[0].row(30), before);
        let limits = sim.torque_limits();
        for row in out.torques.rows() {
            for j in 0..N_DOF {
                assert!(row[j].abs() <= limits[j] + 1e-9);
            }
        }
    }
}

#[test]
fn divergence_is_an_error_with_time_and_joint() {
    for engine in ENGINES {
        // A 10 ms step with a very stiff hand and no torque limits is explicitly unstable.
        let mut sim = TorsoSim::new(&TorsoConfig::default().engine(engine)).unwrap();
        let wild = Gains::builder()
            .hand_stiffness(1e7)
            .hand_damping(1e5)
            .torque_limit_scale(1e6)
            .build()
            .unwrap();
        let [l, r] = circles(&sim, 30.0, 2.0);
        let err = sim
            .rollout(
                l.view(),
                r.view(),
                30.0,
                &wild,
                0.01,
                &RolloutOptions::default(),
            )
            .unwrap_err();
        match err {
            Error::SimulationDiverged { time_s, joint, .. } => {
                assert!(time_s > 0.0 && time_s <= 2.0);
                assert!(sim.joint_names().contains(&joint.as_str()));
            }
            other => panic!("expected SimulationDiverged, got {other:?}"),
        }
    }
}

#[test]
fn bad_inputs_are_errors() {
    let mut sim = TorsoSim::new(&TorsoConfig::default()).unwrap();
    let g = Gains::default();
    let o = RolloutOptions::default();
    let ok = Array2::<f64>::zeros((5, 3));
    let bad = Array2::<f64>::zeros((5, 2));
    assert!(matches!(
        sim.rollout(bad.view(), ok.view(), 30.0, &g, 0.001, &o),
        Err(Error::Shape {
            name: "via_left",
            ..
        })
    ));
    assert!(matches!(
        sim.rollout(ok.view(), ok.view(), 30.0, &g, 0.0, &o),
        Err(Error::InvalidParameter { name: "dt_s", .. })
    ));
    assert!(matches!(
        sim.rollout(ok.view(), ok.view(), f64::NAN, &g, 0.001, &o),
        Err(Error::InvalidParameter { name: "fps", .. })
    ));
    let t = Targets {
        positions: [[f64::NAN, 0.0, 0.0], [0.0; 3]],
        ..Targets::default()
    };
    assert!(matches!(sim.step(&t), Err(Error::NonFinite { .. })));
    assert!(sim.set_state(&[10.0; N_DOF], &[0.0; N_DOF]).is_err());
}

/// Ten minutes of motion (600 000 steps) on each engine: finite throughout. About 60 s in
/// release (Rapier nearly all of it); run
/// with `cargo test --release --test rust -- --ignored`.
#[test]
#[ignore = "slow: 600 000 physics steps"]
fn ten_minute_trajectory_stays_finite() {
    for engine in ENGINES {
        let mut sim = TorsoSim::new(&TorsoConfig::default().engine(engine)).unwrap();
        let [l, r] = circles(&sim, 30.0, 600.0);
        let opts = RolloutOptions::default().record(Record::EveryNSteps(1000));
        let out = sim
            .rollout(l.view(), r.view(), 30.0, &Gains::default(), 0.001, &opts)
            .unwrap();
        assert_eq!(out.n_steps, 600_000);
        assert_eq!(out.times_s.len(), 600);
        assert_finite(&out);
        assert!(out.tracking_rms_m[0] < 0.01);
    }
}

#[test]
fn simulator_can_cross_threads() {
    // The Python binding holds these in a #[pyclass], which needs Send + Sync, and runs
    // rollouts with the GIL released.
    fn assert_send_sync<T: Send + Sync>() {}
    assert_send_sync::<TorsoSim>();
    assert_send_sync::<primimit::sim::RolloutRun>();
    assert_send_sync::<primimit::sim::Rollout>();
}

#[test]
fn recording_is_bounded_and_frame_rate_independent() {
    let mut sim = TorsoSim::new(&TorsoConfig::default()).unwrap();
    let [l, r] = hold(&sim, [0.3, 0.0, -0.2], 2);
    let g = Gains::default();
    // An hour at every step would be 3.6e6 x 20 x 8 bytes per array: allowed; three hours at
    // 1 kHz recorded every step is refused before anything is allocated.
    let too_much = RolloutOptions::default()
        .record(Record::EveryStep)
        .duration_s(3.0 * 3600.0 * 1.0);
    assert!(matches!(
        sim.begin_rollout(l.view(), r.view(), 30.0, &g, 0.001, &too_much),
        Err(Error::InvalidParameter { name: "record", .. })
    ));
    // A huge frame rate records at most one row per step and does not stall.
    let opts = RolloutOptions::default().duration_s(0.05);
    let out = sim
        .rollout(l.view(), r.view(), 1e9, &g, 0.001, &opts)
        .unwrap();
    assert_eq!(out.times_s.len(), 50);
}

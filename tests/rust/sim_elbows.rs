//! Elbow targets: the robot's upper arm follows the performer's elbow while the hand keeps
//! tracking its via-points (`TorsoSim::begin_rollout_with_elbows`).

use ndarray::Array2;
use primimit::sim::{Engine, Gains, Record, RolloutOptions, TorsoConfig, TorsoSim};
use primimit::Error;

/// Hands on a 0.12 m circle 0.3 m ahead of and 0.2 m below each shoulder, 2 s at 30 fps.
fn circle(shoulder: [f64; 3], n: usize) -> Array2<f64> {
    Array2::from_shape_fn((n, 3), |(i, k)| {
        let phase = 2.0 * std::f64::consts::PI * 0.5 * i as f64 / 30.0;
        [
            shoulder[0] + 0.3,
            shoulder[1] + 0.12 * phase.cos(),
            shoulder[2] - 0.2 + 0.12 * phase.sin(),
        ][k]
    })
}

/// Elbow targets hanging 0.25 m below each shoulder, a little ahead: a relaxed arm, where
/// the paper's posture holds the upper arm out to the side.
fn hanging(shoulder: [f64; 3], n: usize) -> Array2<f64> {
    Array2::from_shape_fn((n, 3), |(_, k)| {
        [shoulder[0] + 0.05, shoulder[1], shoulder[2] - 0.25][k]
    })
}

/// Median angle, degrees, between the robot's upper arm and the direction to the target.
fn upper_arm_error(sim: &TorsoSim, angles: &Array2<f64>, side: usize, target: [f64; 3]) -> f64 {
    use primimit::sim::kinematics::Frames;
    use primimit::sim::model::{ARM_BASE, ELBOW_JOINT};
    let base = ARM_BASE[side];
    let shoulder = sim.shoulder_positions()[side];
    let want = nalgebra::Vector3::new(
        target[0] - shoulder[0],
        target[1] - shoulder[1],
        target[2] - shoulder[2],
    )
    .normalize();
    let mut errors: Vec<f64> = angles
        .rows()
        .into_iter()
        .map(|row| {
            let q: [f64; 20] = std::array::from_fn(|j| row[j]);
            let f = Frames::new(sim.model(), &q);
            let upper = (f.pos[base + ELBOW_JOINT] - f.pos[base]).normalize();
            upper.dot(&want).clamp(-1.0, 1.0).acos().to_degrees()
        })
        .collect();
    errors.sort_by(f64::total_cmp);
    errors[errors.len() / 2]
}

#[test]
fn elbow_targets_turn_the_upper_arm_and_the_hand_still_tracks() {
    for engine in [Engine::Rapier, Engine::Articulated] {
        let mut sim = TorsoSim::new(&TorsoConfig::default().engine(engine)).unwrap();
        let [sl, sr] = sim.shoulder_positions();
        let n = 61;
        let (l, r) = (circle(sl, n), circle(sr, n));
        let (el, er) = (hanging(sl, n), hanging(sr, n));
        let opts = RolloutOptions::default().record(Record::EveryFrame);
        let g = Gains::default();
        let paper = sim
            .rollout(l.view(), r.view(), 30.0, &g, 0.001, &opts)
            .unwrap();
        sim.reset();
        let mut run = sim
            .begin_rollout_with_elbows(
                l.view(),
                r.view(),
                Some([el.view(), er.view()]),
                30.0,
                &g,
                0.001,
                &opts,
            )
            .unwrap();
        while !sim.advance(&mut run, usize::MAX).unwrap() {}
        let follow = run.finish();
        for side in 0..2 {
            let row = [&el, &er][side].row(0);
            let target = [row[0], row[1], row[2]];
            let before = upper_arm_error(&sim, &paper.joint_angles, side, target);
            let after = upper_arm_error(&sim, &follow.joint_angles, side, target);
            assert!(
                after < 25.0 && after < before - 20.0,
                "{engine:?} side {side}: upper arm {before:.1} -> {after:.1} deg"
            );
            assert!(
                follow.tracking_rms_m[side] < 0.01,
                "{engine:?} side {side}: hand RMS {}",
                follow.tracking_rms_m[side]
            );
        }
    }
}

#[test]
fn elbow_targets_of_another_shape_are_errors() {
    let mut sim = TorsoSim::new(&TorsoConfig::default()).unwrap();
    let via = Array2::<f64>::zeros((5, 3));
    let short = Array2::<f64>::zeros((4, 3));
    let run = sim.begin_rollout_with_elbows(
        via.view(),
        via.view(),
        Some([via.view(), short.view()]),
        30.0,
        &Gains::default(),
        0.001,
        &RolloutOptions::default(),
    );
    assert!(matches!(
        run,
        Err(Error::Shape {
            name: "elbow_right",
            ..
        })
    ));
}

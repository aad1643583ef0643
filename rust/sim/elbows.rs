//! Elbow targets to per-frame arm postures (see [`super::TorsoSim::begin_rollout_with_elbows`]).
//!
//! At each frame with an elbow target, the shoulder abduction and flexion that point the
//! upper arm at it ([`kinematics::shoulder_towards`]) are the posture that
//! [`kinematics::reach`] resolves the hand's redundancy towards, each frame starting from the
//! frame before: the hand lands exactly on its via-point, the upper arm as near the target's
//! direction as the hand allows. Where the target lies along the forward axis, and through
//! a gap in the targets (as through a gap in the via-points), the last frame's angles stand
//! in; frames before the first target have no posture of their own (the gains' holds).

use super::gains::Gains;
use super::kinematics;
use super::model::{Model, ARM_BASE, ARM_DOF, N_DOF};
use super::targets::ViaPlan;

/// Fills `plan`'s postures from its elbow targets, starting from the joint angles `start`.
pub(crate) fn solve_postures(
    model: &Model,
    plan: &mut ViaPlan,
    start: &[f64; N_DOF],
    gains: &Gains,
) {
    for (side, &base) in ARM_BASE.iter().enumerate() {
        let mut q = *start;
        let mut bias = gains.arm_posture();
        let mut known = false; // a gap after the first target holds its direction
        let shoulder = model.rest_shoulder(side);
        let postures = (0..plan.n_frames())
            .map(|frame| {
                let elbow = plan.elbow(side, frame);
                if elbow.is_none() && !known {
                    return None;
                }
                known = true;
                // the upper arm's direction is asked for; the shoulder's rotation and the
                // elbow stay where the last frame left them, the wrist neutral
                bias[2..4].copy_from_slice(&q[base + 2..base + 4]);
                let near = (q[base], q[base + 1]);
                if let Some((abduction, flexion)) = elbow
                    .and_then(|e| kinematics::shoulder_towards(model, side, &(e - shoulder), near))
                {
                    (bias[0], bias[1]) = (abduction, flexion);
                }
                kinematics::reach(model, &mut q, side, &plan.via_point(side, frame), &bias);
                let mut pose = [0.0; ARM_DOF];
                pose.copy_from_slice(&q[base..base + ARM_DOF]);
                Some(pose)
            })
            .collect();
        plan.set_postures(side, postures);
    }
}

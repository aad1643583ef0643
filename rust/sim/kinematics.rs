//! Forward kinematics, point Jacobians and gravity torques of the torso [`Model`]: pure
//! functions, no physics engine, used by the controller every step.
//!
//! A link's frame sits at its joint's origin. With `R_p`, `p_p` the parent's world rotation
//! and origin: `p_i = p_p + R_p offset_i`, `R_i = R_p Rot(axis_i, q_i)`, and the joint's world
//! axis is `a_i = R_p axis_i`. The Jacobian column of joint j for a world point x on a link
//! that j moves is `a_j x (x - p_j)`; a generalized gravity force is `a_j . ((S_j - M_j p_j)
//! x g)` with `M_j`, `S_j` the mass and mass-weighted COM of everything joint j carries.

use nalgebra::{Matrix3, Rotation3, SMatrix, Unit, Vector3};

#[cfg(test)]
use super::model::ELBOW_JOINT;
use super::model::{Model, ARM_BASE, ARM_DOF, N_DOF};

/// World poses of every link for one configuration.
#[derive(Debug, Clone, PartialEq)]
pub struct Frames {
    /// World rotation of each link.
    pub rot: [Matrix3<f64>; N_DOF],
    /// World position of each joint origin (= link frame origin), metres.
    pub pos: [Vector3<f64>; N_DOF],
    /// World unit axis of each joint.
    pub axis: [Vector3<f64>; N_DOF],
}

impl Default for Frames {
    fn default() -> Self {
        Self {
            rot: [Matrix3::identity(); N_DOF],
            pos: [Vector3::zeros(); N_DOF],
            axis: [Vector3::zeros(); N_DOF],
        }
    }
}

/// The 3 x 20 Jacobian of a point's world velocity with respect to the joint velocities.
pub type PointJacobian = SMatrix<f64, 3, N_DOF>;

impl Frames {
    /// Forward kinematics at joint angles `q` (radians, index order).
    #[must_use]
    pub fn new(model: &Model, q: &[f64; N_DOF]) -> Self {
        let mut f = Self::default();
        f.update(model, q);
        f
    }

    /// Recomputes every frame in place for joint angles `q`.
    pub fn update(&mut self, model: &Model, q: &[f64; N_DOF]) {
        for (i, joint) in model.joints().iter().enumerate() {
            let (rp, pp) = match joint.parent {
                Some(p) => (self.rot[p], self.pos[p]),
                None => (Matrix3::identity(), Vector3::zeros()),
            };
            let axis = Unit::new_unchecked(joint.axis);
            self.pos[i] = pp + rp * joint.offset;
            self.axis[i] = rp * joint.axis;
            self.rot[i] = rp * Rotation3::from_axis_angle(&axis, q[i]).matrix();
        }
    }

    /// World position of a point given in link `link`'s frame.
    #[must_use]
    pub fn point(&self, link: usize, local: &Vector3<f64>) -> Vector3<f64> {
        self.pos[link] + self.rot[link] * local
    }

    /// World position of the hand point of `side` (0 left, 1 right).
    #[must_use]
    pub fn hand(&self, model: &Model, side: usize) -> Vector3<f64> {
        self.point(model.hand_link(side), &model.hand_point(side))
    }

    /// Jacobian of the world point `x` rigidly attached to link `link`.
    #[must_use]
    pub fn point_jacobian(&self, model: &Model, link: usize, x: &Vector3<f64>) -> PointJacobian {
        let mut jac = PointJacobian::zeros();
        let mask = model.ancestors(link);
        for j in 0..N_DOF {
            if mask & (1 << j) != 0 {
                jac.set_column(j, &self.axis[j].cross(&(x - self.pos[j])));
            }
        }
        jac
    }

    /// The hand Jacobian of `side` restricted to that arm's seven joints (3 x 7).
    #[must_use]
    pub fn arm_jacobian(&self, model: &Model, side: usize) -> [[f64; ARM_DOF]; 3] {
        let x = self.hand(model, side);
        let mut jac = [[0.0; ARM_DOF]; 3];
        for k in 0..ARM_DOF {
            let j = ARM_BASE[side] + k;
            let c = self.axis[j].cross(&(x - self.pos[j]));
            for (row, value) in jac.iter_mut().zip(c.iter()) {
                row[k] = *value;
            }
        }
        jac
    }

    /// Generalized gravity forces: `out[j]` is the torque gravity `g` (m/s², world) exerts
    /// about joint j, N·m. The torque that holds the pose is `-out`.
    pub fn gravity_torques(&self, model: &Model, g: &Vector3<f64>, out: &mut [f64; N_DOF]) {
        // Backward pass: subtree mass and mass-weighted centre of mass per joint.
        let mut mass = [0.0_f64; N_DOF];
        let mut moment = [Vector3::zeros(); N_DOF];
        for (i, joint) in model.joints().iter().enumerate().rev() {
            let link = &joint.link;
            mass[i] += link.mass_kg;
            moment[i] += link.mass_kg * self.point(i, &link.com);
            if let Some(p) = joint.parent {
                mass[p] += mass[i];
                let m = moment[i];
                moment[p] += m;
            }
        }
        for j in 0..N_DOF {
            let lever = moment[j] - mass[j] * self.pos[j];
            out[j] = self.axis[j].dot(&lever.cross(g));
        }
    }
}

/// Kinetic energy of the torso at joint velocities `qd` (frames at the same angles), J.
#[must_use]
pub fn kinetic_energy(model: &Model, frames: &Frames, qd: &[f64; N_DOF]) -> f64 {
    let mut energy = 0.0;
    for (i, joint) in model.joints().iter().enumerate() {
        let link = &joint.link;
        let com = frames.point(i, &link.com);
        let mut v = Vector3::zeros();
        let mut w = Vector3::zeros();
        let mask = model.ancestors(i);
        for (j, &rate) in qd.iter().enumerate() {
            if mask & (1 << j) != 0 {
                w += frames.axis[j] * rate;
                v += frames.axis[j].cross(&(com - frames.pos[j])) * rate;
            }
        }
        let inertia = frames.rot[i] * model.inertia_matrix(i) * frames.rot[i].transpose();
        energy += 0.5 * link.mass_kg * v.norm_squared() + 0.5 * w.dot(&(inertia * w));
    }
    energy
}

/// Potential energy in gravity `g` (m/s²), zero at the waist height, J.
#[must_use]
pub fn potential_energy(model: &Model, frames: &Frames, g: &Vector3<f64>) -> f64 {
    model
        .joints()
        .iter()
        .enumerate()
        .map(|(i, j)| -j.link.mass_kg * g.dot(&frames.point(i, &j.link.com)))
        .sum()
}

/// Moves the arm of `side` so its hand reaches `target` (or the nearest point it can), the
/// arm's redundancy resolved towards `posture` (arm joint order): damped least squares on
/// the arm's seven joints, other joints untouched, angles kept within their ranges.
pub fn reach(
    model: &Model,
    q: &mut [f64; N_DOF],
    side: usize,
    target: &Vector3<f64>,
    posture: &[f64; ARM_DOF],
) {
    let base = ARM_BASE[side];
    let lambda2 = 1e-4;
    let mut frames = Frames::new(model, q);
    for _ in 0..200 {
        let e = target - frames.hand(model, side);
        if e.norm() < 1e-9 {
            break;
        }
        let jac = frames.arm_jacobian(model, side);
        let jm = SMatrix::<f64, 3, ARM_DOF>::from_fn(|r, c| jac[r][c]);
        let jjt = jm * jm.transpose() + Matrix3::identity() * lambda2;
        let Some(inv) = jjt.try_inverse() else {
            break;
        };
        let task = jm.transpose() * (inv * e);
        let pull = SMatrix::<f64, ARM_DOF, 1>::from_fn(|k, _| 0.1 * (posture[k] - q[base + k]));
        let null = pull - jm.transpose() * (inv * (jm * pull));
        let dq = task + null;
        let scale = (0.2 / dq.amax()).min(1.0);
        for k in 0..ARM_DOF {
            q[base + k] += scale * dq[k];
        }
        clamp_to_limits(model, q);
        frames.update(model, q);
    }
}

/// Shoulder abduction and flexion (radians) that point the upper arm of `side` along
/// `direction` (robot frame, any length), with the shoulder rotation leaving it unchanged.
///
/// The arm points along `(sin f, cos f sin(s a), -cos f cos(s a))`, `s` = +1 left, -1 right,
/// so `f = asin(d_x)` and `s a = atan2(d_y, -d_z)`, or `f' = pi - f`, `a' = a + pi`; of
/// these (and their turns by 2 pi) the pair within both joints' ranges nearest `near` is
/// returned. `None` for a zero or non-finite direction, one along the forward axis (where
/// the abduction is undefined), or one no pair within the ranges reaches.
#[must_use]
pub fn shoulder_towards(
    model: &Model,
    side: usize,
    direction: &Vector3<f64>,
    near: (f64, f64),
) -> Option<(f64, f64)> {
    use std::f64::consts::{PI, TAU};
    let n = direction.norm();
    if !(n.is_finite() && n > 0.0) {
        return None;
    }
    let d = direction / n;
    let flexion = d.x.clamp(-1.0, 1.0).asin();
    if flexion.cos() < 1e-6 {
        return None;
    }
    let sign = if side == 0 { 1.0 } else { -1.0 };
    let abduction = sign * d.y.atan2(-d.z);
    let joints = model.joints();
    let (ra, rf) = (
        &joints[ARM_BASE[side]].range,
        &joints[ARM_BASE[side] + 1].range,
    );
    let within =
        |v: f64, r: &super::anthropometry::JointRange| (r.lower_rad..=r.upper_rad).contains(&v);
    let mut best: Option<(f64, f64)> = None;
    for (a0, f) in [(abduction, flexion), (abduction + PI, PI - flexion)] {
        for turn in -2..=2 {
            let a = a0 + f64::from(turn) * TAU;
            if !(within(a, ra) && within(f, rf)) {
                continue;
            }
            let cost = (a - near.0).powi(2) + (f - near.1).powi(2);
            if best.is_none_or(|(ba, bf)| cost < (ba - near.0).powi(2) + (bf - near.1).powi(2)) {
                best = Some((a, f));
            }
        }
    }
    best
}

/// Joint angles inside `[lower, upper]` of each joint's range of motion.
pub fn clamp_to_limits(model: &Model, q: &mut [f64; N_DOF]) {
    for (qi, joint) in q.iter_mut().zip(model.joints()) {
        *qi = qi.clamp(joint.range.lower_rad, joint.range.upper_rad);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::anthropometry::Body;
    use crate::sim::model::test_pose;
    use approx::assert_relative_eq;

    #[test]
    fn shoulder_towards_points_the_upper_arm_within_the_ranges() {
        let model = Model::new(&Body::default());
        for side in 0..2 {
            let s = if side == 0 { 1.0 } else { -1.0 };
            for d in [
                Vector3::new(0.0, s, 0.0),
                Vector3::new(0.3, -0.4, -0.8),
                Vector3::new(-0.2, 0.1 * s, 0.9),
                Vector3::new(0.0, 0.0, 1.0),
                Vector3::new(0.5, 0.5, -0.2),
            ] {
                let (a, f) = shoulder_towards(&model, side, &d, (0.0, 0.0)).unwrap();
                let mut q = [0.0; N_DOF];
                q[ARM_BASE[side]] = a;
                q[ARM_BASE[side] + 1] = f;
                let mut clamped = q;
                clamp_to_limits(&model, &mut clamped);
                assert_relative_eq!(clamped[ARM_BASE[side]], a);
                assert_relative_eq!(clamped[ARM_BASE[side] + 1], f);
                let frames = Frames::new(&model, &q);
                let upper = frames.pos[ARM_BASE[side] + ELBOW_JOINT] - frames.pos[ARM_BASE[side]];
                assert_relative_eq!(upper.normalize(), d.normalize(), epsilon = 1e-12);
            }
        }
        // straight up: abduction 180 deg, not the -180 outside its range
        let (a, _) = shoulder_towards(&model, 1, &Vector3::z(), (1.0, 0.0)).unwrap();
        assert_relative_eq!(a, std::f64::consts::PI, epsilon = 1e-12);
        assert!(shoulder_towards(&model, 0, &Vector3::zeros(), (0.0, 0.0)).is_none());
        assert!(shoulder_towards(&model, 1, &Vector3::new(2.0, 0.0, 0.0), (0.0, 0.0)).is_none());
    }

    #[test]
    fn rest_pose_hands_hang_below_the_shoulders() {
        let model = Model::new(&Body::default());
        let f = Frames::new(&model, &[0.0; N_DOF]);
        for side in 0..2 {
            let d = f.hand(&model, side) - model.rest_shoulder(side);
            assert_relative_eq!(
                d,
                Vector3::new(0.0, 0.0, -model.arm_length_m()),
                epsilon = 1e-12
            );
        }
    }

    #[test]
    fn positive_angles_have_anatomical_meaning() {
        let model = Model::new(&Body::default());
        let mut q = [0.0; N_DOF];
        q[ARM_BASE[0]] = 0.5; // left abduction: the hand moves left (+y)
        q[ARM_BASE[1] + 1] = 0.5; // right flexion: the hand moves forward (+x)
        q[1] = 0.3; // waist flexion: the head moves forward
        let f = Frames::new(&model, &q);
        let f0 = Frames::new(&model, &[0.0; N_DOF]);
        assert!(f.hand(&model, 0).y > f0.hand(&model, 0).y + 0.1);
        assert!(f.hand(&model, 1).x > f0.hand(&model, 1).x + 0.1);
        assert!(f.pos[3].x > 0.1);
    }

    #[test]
    #[allow(clippy::float_cmp)] // the arm Jacobian is the same arithmetic, bit for bit
    fn jacobian_matches_finite_differences() {
        let model = Model::new(&Body::default());
        for seed in 0..20 {
            let q = test_pose(&model, seed, 0.0);
            let f = Frames::new(&model, &q);
            for side in 0..2 {
                let x = f.hand(&model, side);
                let jac = f.point_jacobian(&model, model.hand_link(side), &x);
                let arm = f.arm_jacobian(&model, side);
                for j in 0..N_DOF {
                    let h = 1e-6;
                    let (mut qp, mut qm) = (q, q);
                    qp[j] += h;
                    qm[j] -= h;
                    let d = (Frames::new(&model, &qp).hand(&model, side)
                        - Frames::new(&model, &qm).hand(&model, side))
                        / (2.0 * h);
                    assert_relative_eq!(jac.column(j).into_owned(), d, epsilon = 1e-6);
                }
                for k in 0..ARM_DOF {
                    for r in 0..3 {
                        assert_eq!(arm[r][k], jac[(r, ARM_BASE[side] + k)]);
                    }
                }
            }
        }
    }

    #[test]
    fn gravity_torques_are_the_gradient_of_potential_energy() {
        let model = Model::new(&Body::default());
        let g = Vector3::new(0.0, 0.0, -9.81);
        let potential = |q: &[f64; N_DOF]| {
            let f = Frames::new(&model, q);
            model
                .joints()
                .iter()
                .enumerate()
                .map(|(i, j)| -j.link.mass_kg * g.dot(&f.point(i, &j.link.com)))
                .sum::<f64>()
        };
        for seed in 0..10 {
            let q = test_pose(&model, seed, 0.0);
            let mut tau = [0.0; N_DOF];
            Frames::new(&model, &q).gravity_torques(&model, &g, &mut tau);
            for j in 0..N_DOF {
                let h = 1e-6;
                let (mut qp, mut qm) = (q, q);
                qp[j] += h;
                qm[j] -= h;
                let dv = (potential(&qp) - potential(&qm)) / (2.0 * h);
                assert_relative_eq!(tau[j], -dv, epsilon = 1e-6);
            }
        }
    }
}

//! The Rapier engine ([`super::Engine::Rapier`], the default and the reference): Rapier's
//! reduced-coordinate multibody stepping the torso. The only file that touches Rapier.
//!
//! One multibody (reduced coordinates) with a fixed pelvis and the 20 revolute joints of
//! [`Model`]. There are no colliders (so no self-collision and no broad phase work); masses
//! come from `additional_mass_properties`. Bodies never sleep. Joint torques are applied as
//! equal and opposite body torques about the joint's world axis on the child and parent
//! links, which Rapier's body Jacobians map to exactly one generalized force. Joint damping
//! uses Rapier's per-DOF damping, integrated implicitly, so it is stable at any value.

#[cfg(test)]
use nalgebra::Matrix3;
use nalgebra::Vector3;
use rapier3d_f64::prelude::{
    MassProperties, MultibodyIndex, PhysicsWorld, RevoluteJointBuilder, RigidBodyBuilder,
    RigidBodyHandle, Vector,
};

use crate::sim::model::{Model, N_DOF};
use crate::{Error, Result};

fn to_glam(v: &Vector3<f64>) -> Vector {
    Vector::new(v.x, v.y, v.z)
}

fn to_na(v: Vector) -> Vector3<f64> {
    Vector3::new(v.x, v.y, v.z)
}

/// The simulated torso: a Rapier world holding one multibody.
pub(crate) struct Physics {
    world: PhysicsWorld,
    links: [RigidBodyHandle; N_DOF],
    parents: [Option<usize>; N_DOF],
    axes: [Vector3<f64>; N_DOF],
    multibody: MultibodyIndex,
    link_ids: [usize; N_DOF],
    dofs: [usize; N_DOF],
    torque_buf: [Vector3<f64>; N_DOF],
}

impl std::fmt::Debug for Physics {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Physics")
            .field("dt_s", &self.world.integration_parameters.dt)
            .finish_non_exhaustive()
    }
}

fn build_error(detail: &str) -> Error {
    Error::SimulationDiverged {
        time_s: 0.0,
        joint: String::from("(model)"),
        detail: detail.to_owned(),
    }
}

impl Physics {
    /// Builds the multibody for `model`. `gravity` in m/s² (robot frame), `solver_iterations`
    /// for Rapier's constraint solver (joint limits are its only constraints).
    pub(crate) fn new(
        model: &Model,
        gravity: &Vector3<f64>,
        dt_s: f64,
        solver_iterations: usize,
    ) -> Result<Self> {
        let mut world = PhysicsWorld::new();
        world.gravity = to_glam(gravity);
        world.integration_parameters.dt = dt_s;
        world.integration_parameters.num_solver_iterations = solver_iterations.max(1);
        // The pelvis: fixed, massless for our purposes.
        let root = world.insert_body(RigidBodyBuilder::fixed().can_sleep(false));
        let mut links = [root; N_DOF];
        let mut parents = [None; N_DOF];
        let mut axes = [Vector3::zeros(); N_DOF];
        for (i, joint) in model.joints().iter().enumerate() {
            let l = &joint.link;
            let mprops = MassProperties::new(to_glam(&l.com), l.mass_kg, to_glam(&l.inertia));
            links[i] = world.insert_body(
                RigidBodyBuilder::dynamic()
                    .can_sleep(false)
                    .additional_mass_properties(mprops),
            );
            parents[i] = joint.parent;
            axes[i] = joint.axis;
            let parent = joint.parent.map_or(root, |p| links[p]);
            let revolute = RevoluteJointBuilder::new(to_glam(&joint.axis))
                .local_anchor1(to_glam(&joint.offset))
                .local_anchor2(Vector::ZERO)
                .limits([joint.range.lower_rad, joint.range.upper_rad])
                .contacts_enabled(false);
            world
                .insert_multibody_joint(parent, links[i], revolute)
                .ok_or_else(|| build_error("Rapier refused a multibody joint"))?;
        }
        let first = world
            .multibody_joints
            .rigid_body_link(links[0])
            .copied()
            .ok_or_else(|| build_error("link not in a multibody"))?;
        // Rapier derives local mass properties lazily at the first step; do it now so that
        // world centres of mass are right before then (forces at points use them).
        for h in std::iter::once(root).chain(links) {
            if let Some(rb) = world.bodies.get_mut(h) {
                rb.recompute_mass_properties_from_colliders(&world.colliders);
            }
        }
        // Collapse the root's provisional free joint (the pelvis is fixed) before reading
        // the DOF layout.
        if let Some(mb) = world.multibody_joints.get_multibody_mut(first.multibody) {
            mb.forward_kinematics(&world.bodies, true);
            mb.update_rigid_bodies(&mut world.bodies, true);
        }
        let mut link_ids = [0; N_DOF];
        let mut dofs = [0; N_DOF];
        {
            let link_of = |h: RigidBodyHandle| world.multibody_joints.rigid_body_link(h).copied();
            let mb = world
                .multibody_joints
                .get_multibody(first.multibody)
                .ok_or_else(|| build_error("multibody missing"))?;
            for i in 0..N_DOF {
                let id = link_of(links[i]).ok_or_else(|| build_error("link missing"))?;
                let link = mb
                    .link(id.id)
                    .ok_or_else(|| build_error("link id missing"))?;
                link_ids[i] = id.id;
                dofs[i] = link.assembly_id();
            }
            if mb.ndofs() != N_DOF {
                return Err(build_error("the multibody does not have 20 DOF"));
            }
        }
        let mut physics = Self {
            world,
            links,
            parents,
            axes,
            multibody: first.multibody,
            link_ids,
            dofs,
            torque_buf: [Vector3::zeros(); N_DOF],
        };
        // Rapier gives revolute multibody joints no default damping; make it explicit.
        physics.set_damping(&[0.0; N_DOF]);
        physics.set_state(&[0.0; N_DOF], &[0.0; N_DOF]);
        Ok(physics)
    }

    /// Sets the per-joint viscous damping, N·m·s/rad (applied implicitly by Rapier).
    pub(crate) fn set_damping(&mut self, damping: &[f64; N_DOF]) {
        let dofs = self.dofs;
        if let Some(mb) = self
            .world
            .multibody_joints
            .get_multibody_mut(self.multibody)
        {
            let d = mb.damping_mut();
            for (j, &dof) in dofs.iter().enumerate() {
                d[dof] = damping[j];
            }
        }
    }

    /// Sets the time step, seconds.
    pub(crate) fn set_dt(&mut self, dt_s: f64) {
        self.world.integration_parameters.dt = dt_s;
    }

    /// Teleports the torso to joint angles `q` and velocities `qd`.
    pub(crate) fn set_state(&mut self, q: &[f64; N_DOF], qd: &[f64; N_DOF]) {
        let (current, _) = self.state();
        let mut disp = [0.0; N_DOF];
        let mut vel = [0.0; N_DOF];
        for j in 0..N_DOF {
            disp[self.dofs[j]] = q[j] - current[j];
            vel[self.dofs[j]] = qd[j];
        }
        let world = &mut self.world;
        if let Some(mb) = world.multibody_joints.get_multibody_mut(self.multibody) {
            mb.apply_displacements(&disp);
            mb.generalized_velocity_mut().copy_from_slice(&vel);
            mb.forward_kinematics(&world.bodies, false);
            mb.update_rigid_bodies(&mut world.bodies, true);
        }
    }

    /// Joint angles (radians) and velocities (rad/s), index order.
    pub(crate) fn state(&self) -> ([f64; N_DOF], [f64; N_DOF]) {
        let mut q = [0.0; N_DOF];
        let mut qd = [0.0; N_DOF];
        if let Some(mb) = self.world.multibody_joints.get_multibody(self.multibody) {
            let v = mb.generalized_velocity();
            for j in 0..N_DOF {
                if let Some(link) = mb.link(self.link_ids[j]) {
                    // A revolute joint's one free coordinate is its angular x (index 3).
                    q[j] = link.joint().coords()[3];
                }
                qd[j] = v[self.dofs[j]];
            }
        }
        (q, qd)
    }

    #[cfg(test)]
    /// Joint accelerations of the last step before constraints (the free dynamics), rad/s².
    pub(crate) fn accelerations(&self) -> [f64; N_DOF] {
        let mut a = [0.0; N_DOF];
        if let Some(mb) = self.world.multibody_joints.get_multibody(self.multibody) {
            let acc = mb.generalized_acceleration();
            for j in 0..N_DOF {
                a[j] = acc[self.dofs[j]];
            }
        }
        a
    }

    #[cfg(test)]
    /// World pose (rotation, origin) of link `i` as Rapier has it.
    pub(crate) fn link_pose(&self, i: usize) -> (Matrix3<f64>, Vector3<f64>) {
        let pose = self.world.bodies[self.links[i]].position();
        let m = rapier3d_f64::math::Matrix::from_quat(pose.rotation);
        let rot = Matrix3::from_columns(&[to_na(m.x_axis), to_na(m.y_axis), to_na(m.z_axis)]);
        (rot, to_na(pose.translation))
    }

    #[cfg(test)]
    /// Adds a world force (N) at a world point (m) on link `i` for the next step only.
    pub(crate) fn add_force_at_point(
        &mut self,
        i: usize,
        force: &Vector3<f64>,
        point: &Vector3<f64>,
    ) {
        if let Some(rb) = self.world.bodies.get_mut(self.links[i]) {
            rb.add_force_at_point(to_glam(force), to_glam(point), false);
        }
    }

    /// Applies joint torques `tau` (N·m) and advances one time step.
    pub(crate) fn step(&mut self, tau: &[f64; N_DOF]) {
        // Body torque = own joint's torque about its axis minus the children's reactions.
        self.torque_buf = [Vector3::zeros(); N_DOF];
        for (j, &t) in tau.iter().enumerate() {
            let rot = self.world.bodies[self.links[j]].rotation();
            let axis = to_na(*rot * to_glam(&self.axes[j]));
            self.torque_buf[j] += t * axis;
            if let Some(p) = self.parents[j] {
                self.torque_buf[p] -= t * axis;
            }
        }
        for j in 0..N_DOF {
            if let Some(rb) = self.world.bodies.get_mut(self.links[j]) {
                rb.add_torque(to_glam(&self.torque_buf[j]), false);
            }
        }
        self.world.step();
        for j in 0..N_DOF {
            if let Some(rb) = self.world.bodies.get_mut(self.links[j]) {
                rb.reset_torques(false);
                rb.reset_forces(false);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::anthropometry::Body;
    use crate::sim::kinematics::Frames;
    use crate::sim::model::test_pose;
    use approx::assert_relative_eq;

    #[test]
    fn forward_kinematics_agrees_with_rapier_link_poses() {
        let model = Model::new(&Body::default());
        let mut physics = Physics::new(&model, &Vector3::zeros(), 1e-3, 1).unwrap();
        for seed in 0..10 {
            // Well inside the ranges: limits would add constraint forces.
            let q = test_pose(&model, seed, 0.15);
            physics.set_state(&q, &[0.0; N_DOF]);
            let (q_back, _) = physics.state();
            for j in 0..N_DOF {
                assert_relative_eq!(q_back[j], q[j], epsilon = 1e-14);
            }
            let frames = Frames::new(&model, &q);
            for i in 0..N_DOF {
                let (rot, pos) = physics.link_pose(i);
                assert_relative_eq!(rot, frames.rot[i], epsilon = 1e-12);
                assert_relative_eq!(pos, frames.pos[i], epsilon = 1e-12);
            }
        }
    }

    #[test]
    fn force_at_hand_equals_jacobian_transpose_torques() {
        let model = Model::new(&Body::default());
        for seed in 0..5 {
            // Well inside the ranges: limits would add constraint forces.
            let q = test_pose(&model, seed, 0.15);
            let frames = Frames::new(&model, &q);
            for side in 0..2 {
                let link = model.hand_link(side);
                let x = frames.hand(&model, side);
                let force = Vector3::new(3.0, -2.0, 5.0);
                let mut a = Physics::new(&model, &Vector3::zeros(), 1e-3, 1).unwrap();
                a.set_state(&q, &[0.0; N_DOF]);
                a.add_force_at_point(link, &force, &x);
                a.step(&[0.0; N_DOF]);
                let jac = frames.point_jacobian(&model, link, &x);
                let tau_v = jac.transpose() * force;
                let tau: [f64; N_DOF] = std::array::from_fn(|j| tau_v[j]);
                let mut b = Physics::new(&model, &Vector3::zeros(), 1e-3, 1).unwrap();
                b.set_state(&q, &[0.0; N_DOF]);
                b.step(&tau);
                let (acc_a, acc_b) = (a.accelerations(), b.accelerations());
                let scale = acc_a.iter().fold(1.0_f64, |m, v| m.max(v.abs()));
                let mut mass = nalgebra::SMatrix::<f64, N_DOF, N_DOF>::zeros();
                for i in 0..N_DOF {
                    let l = &model.joints()[i].link;
                    let c = frames.point(i, &l.com);
                    let jv = frames.point_jacobian(&model, i, &c);
                    let mut jw = nalgebra::SMatrix::<f64, 3, N_DOF>::zeros();
                    for j in 0..N_DOF {
                        if model.ancestors(i) & (1 << j) != 0 {
                            jw.set_column(j, &frames.axis[j]);
                        }
                    }
                    let inertia =
                        frames.rot[i] * model.inertia_matrix(i) * frames.rot[i].transpose();
                    mass += l.mass_kg * jv.transpose() * jv + jw.transpose() * inertia * jw;
                }
                let expect = mass.lu().solve(&tau_v).unwrap();
                for j in 0..N_DOF {
                    assert_relative_eq!(acc_b[j], expect[j], epsilon = 1e-9 * scale);
                }
                for j in 0..N_DOF {
                    assert_relative_eq!(acc_a[j], acc_b[j], epsilon = 1e-9 * scale);
                }
                assert!(acc_a.iter().any(|v| v.abs() > 1e-3));
            }
        }
    }
}

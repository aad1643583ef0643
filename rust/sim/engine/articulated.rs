//! The torso's own reduced-coordinate dynamics: the articulated engine
//! ([`super::Engine::Articulated`]), an alternative to Rapier's multibody ([`super::rapier`])
//! for long or many rollouts.
//!
//! Same model, same generalized coordinates, same joint damping, different algorithms:
//! Rapier assembles the joint-space mass matrix from every link's full 6 x 20 body Jacobian
//! in dynamically sized matrices (about 90 µs a step here, most of a controlled step); this
//! engine uses the tree structure. Per step:
//!
//! 1. forward kinematics ([`Frames`]);
//! 2. bias forces `h = C(q, qd) qd + G(q)` by the recursive Newton-Euler algorithm with zero
//!    joint accelerations (Featherstone, *Rigid Body Dynamics Algorithms*, 2008, sec. 5.3);
//! 3. the joint-space mass matrix by the composite-rigid-body algorithm (ibid., sec. 6.2);
//! 4. `(M + dt D) qdd = tau - h - D qd` by Cholesky (joint damping implicit, as in Rapier
//!    and `MuJoCo`'s Euler integrator, so any damping is stable);
//! 5. joint limits as one-sided velocity constraints on the (few) joints that would cross
//!    a limit within the step, solved exactly (a complementarity problem on their Delassus
//!    matrix `(M + dt D)^-1`, by an active-set method): a joint stops at its limit instead
//!    of passing it and being pushed back, as Rapier's limit constraints do;
//! 6. semi-implicit Euler: `qd += dt qdd`, then `q += dt qd` (Rapier's scheme).
//!
//! Everything is in world coordinates about the world origin (Plücker coordinates), so
//! spatial inertias of a subtree simply add and no frame transforms are needed: a revolute
//! joint with world axis `a` through world point `p` has motion subspace `S = (a, p x a)`.
//! The Coriolis terms are explicit (Rapier linearizes them implicitly); the two engines
//! agree on accelerations to rounding at zero velocity and to `O(dt)` in motion
//! (`docs/torso.md` has the measured comparison).

use nalgebra::{Cholesky, DMatrix, DVector, Matrix3, SMatrix, SVector, Vector3};

use crate::sim::kinematics::Frames;
use crate::sim::model::{Model, N_DOF};

/// Fraction of a limit violation corrected per step (a joint set beyond its limit).
const LIMIT_RECOVERY: f64 = 0.2;
/// Projected Gauss-Seidel sweeps of the limit solver's fallback.
const LIMIT_SWEEPS: usize = 64;

type JointMatrix = SMatrix<f64, N_DOF, N_DOF>;
type JointVector = SVector<f64, N_DOF>;

/// A spatial motion vector (angular, linear at the world origin).
#[derive(Debug, Clone, Copy, Default)]
struct Motion {
    w: Vector3<f64>,
    v: Vector3<f64>,
}

/// A spatial force vector (moment about the world origin, force).
#[derive(Debug, Clone, Copy, Default)]
struct Force {
    n: Vector3<f64>,
    f: Vector3<f64>,
}

impl Motion {
    fn scaled(self, s: f64) -> Self {
        Self {
            w: self.w * s,
            v: self.v * s,
        }
    }

    fn add(self, o: Self) -> Self {
        Self {
            w: self.w + o.w,
            v: self.v + o.v,
        }
    }

    /// Motion cross motion: the rate of change of `o` carried along by velocity `self`.
    fn cross(self, o: Self) -> Self {
        Self {
            w: self.w.cross(&o.w),
            v: self.w.cross(&o.v) + self.v.cross(&o.w),
        }
    }

    /// Motion cross force.
    fn cross_force(self, o: Force) -> Force {
        Force {
            n: self.w.cross(&o.n) + self.v.cross(&o.f),
            f: self.w.cross(&o.f),
        }
    }

    /// The power of force `f` on this motion.
    fn dot(self, f: Force) -> f64 {
        self.w.dot(&f.n) + self.v.dot(&f.f)
    }
}

/// A spatial inertia about the world origin: mass, first moment `m c`, rotational inertia
/// about the origin.
#[derive(Debug, Clone, Copy)]
struct Inertia {
    mass: f64,
    moment: Vector3<f64>,
    rot: Matrix3<f64>,
}

impl Inertia {
    /// Link `i` of `model` at `frames`.
    fn of_link(model: &Model, frames: &Frames, i: usize) -> Self {
        let link = &model.joints()[i].link;
        let c = frames.point(i, &link.com);
        let r = &frames.rot[i];
        let about_com = r * model.inertia_matrix(i) * r.transpose();
        Self {
            mass: link.mass_kg,
            moment: c * link.mass_kg,
            rot: about_com
                + (Matrix3::identity() * c.norm_squared() - c * c.transpose()) * link.mass_kg,
        }
    }

    fn add_assign(&mut self, o: &Self) {
        self.mass += o.mass;
        self.moment += o.moment;
        self.rot += o.rot;
    }

    /// The momentum of a body moving with `m`.
    fn apply(&self, m: Motion) -> Force {
        Force {
            n: self.rot * m.w + self.moment.cross(&m.v),
            f: m.v * self.mass - self.moment.cross(&m.w),
        }
    }
}

/// The articulated torso's state and per-step work space.
#[derive(Debug, Clone)]
pub(crate) struct Articulated {
    model: Model,
    gravity: Vector3<f64>,
    dt_s: f64,
    damping: [f64; N_DOF],
    q: [f64; N_DOF],
    qd: [f64; N_DOF],
    qdd: [f64; N_DOF],
    frames: Frames,
}

impl Articulated {
    /// The engine for `model` under `gravity` (m/s², robot frame), time step `dt_s`.
    pub(crate) fn new(model: &Model, gravity: &Vector3<f64>, dt_s: f64) -> Self {
        Self {
            model: model.clone(),
            gravity: *gravity,
            dt_s,
            damping: [0.0; N_DOF],
            q: [0.0; N_DOF],
            qd: [0.0; N_DOF],
            qdd: [0.0; N_DOF],
            frames: Frames::new(model, &[0.0; N_DOF]),
        }
    }

    /// Sets the per-joint viscous damping, N·m·s/rad (implicit).
    pub(crate) fn set_damping(&mut self, damping: &[f64; N_DOF]) {
        self.damping = *damping;
    }

    /// Sets the time step, seconds.
    pub(crate) fn set_dt(&mut self, dt_s: f64) {
        self.dt_s = dt_s;
    }

    /// Teleports the torso to joint angles `q` and velocities `qd`.
    pub(crate) fn set_state(&mut self, q: &[f64; N_DOF], qd: &[f64; N_DOF]) {
        self.q = *q;
        self.qd = *qd;
        self.qdd = [0.0; N_DOF];
    }

    /// Joint angles (radians) and velocities (rad/s).
    pub(crate) fn state(&self) -> ([f64; N_DOF], [f64; N_DOF]) {
        (self.q, self.qd)
    }

    /// Joint accelerations of the last step before limits (the free dynamics), rad/s².
    #[cfg(test)]
    pub(crate) fn accelerations(&self) -> [f64; N_DOF] {
        self.qdd
    }

    /// The joint-space mass matrix at the current angles (composite rigid bodies); also
    /// leaves the frames at the current angles.
    #[cfg(test)]
    pub(crate) fn mass_matrix(&mut self) -> JointMatrix {
        self.frames.update(&self.model, &self.q);
        self.composite_mass_matrix(&self.subspaces(), &self.link_inertias())
    }

    /// Each link's spatial inertia at the current frames.
    fn link_inertias(&self) -> [Inertia; N_DOF] {
        std::array::from_fn(|i| Inertia::of_link(&self.model, &self.frames, i))
    }

    /// Each joint's motion subspace `(a, p x a)` at the current frames.
    fn subspaces(&self) -> [Motion; N_DOF] {
        std::array::from_fn(|j| {
            let a = self.frames.axis[j];
            Motion {
                w: a,
                v: self.frames.pos[j].cross(&a),
            }
        })
    }

    fn composite_mass_matrix(&self, s: &[Motion; N_DOF], links: &[Inertia; N_DOF]) -> JointMatrix {
        let joints = self.model.joints();
        let mut composite = *links;
        for i in (0..N_DOF).rev() {
            if let Some(p) = joints[i].parent {
                let child = composite[i];
                composite[p].add_assign(&child);
            }
        }
        let mut m = JointMatrix::zeros();
        for i in 0..N_DOF {
            let force = composite[i].apply(s[i]);
            m[(i, i)] = s[i].dot(force);
            let mut ancestor = joints[i].parent;
            while let Some(j) = ancestor {
                let value = s[j].dot(force);
                m[(i, j)] = value;
                m[(j, i)] = value;
                ancestor = joints[j].parent;
            }
        }
        m
    }

    /// Generalized bias forces `C(q, qd) qd + G(q)` (recursive Newton-Euler, zero qdd).
    fn bias_forces(&self, s: &[Motion; N_DOF], links: &[Inertia; N_DOF]) -> JointVector {
        let joints = self.model.joints();
        let mut vel = [Motion::default(); N_DOF];
        let mut acc = [Motion::default(); N_DOF];
        let mut force = [Force::default(); N_DOF];
        // Gravity as an upward acceleration of the fixed base.
        let base_acc = Motion {
            w: Vector3::zeros(),
            v: -self.gravity,
        };
        for i in 0..N_DOF {
            let (v_parent, a_parent) = match joints[i].parent {
                Some(p) => (vel[p], acc[p]),
                None => (Motion::default(), base_acc),
            };
            vel[i] = v_parent.add(s[i].scaled(self.qd[i]));
            acc[i] = a_parent.add(vel[i].cross(s[i]).scaled(self.qd[i]));
            let momentum = links[i].apply(vel[i]);
            let own = links[i].apply(acc[i]);
            let gyro = vel[i].cross_force(momentum);
            force[i] = Force {
                n: own.n + gyro.n,
                f: own.f + gyro.f,
            };
        }
        let mut h = JointVector::zeros();
        for i in (0..N_DOF).rev() {
            h[i] = s[i].dot(force[i]);
            if let Some(p) = joints[i].parent {
                let f = force[i];
                force[p].n += f.n;
                force[p].f += f.f;
            }
        }
        h
    }

    /// Applies joint torques `tau` (N·m) and advances one time step.
    ///
    /// # Errors
    ///
    /// What went wrong, if the mass matrix stops being positive definite (only a
    /// non-finite state does that).
    pub(crate) fn step(&mut self, tau: &[f64; N_DOF]) -> std::result::Result<(), &'static str> {
        let dt = self.dt_s;
        self.frames.update(&self.model, &self.q);
        let s = self.subspaces();
        let links = self.link_inertias();
        let mut mass = self.composite_mass_matrix(&s, &links);
        let h = self.bias_forces(&s, &links);
        let mut rhs = JointVector::zeros();
        for j in 0..N_DOF {
            mass[(j, j)] += dt * self.damping[j];
            rhs[j] = tau[j] - h[j] - self.damping[j] * self.qd[j];
        }
        let Some(chol) = Cholesky::new(mass) else {
            return Err("the joint-space mass matrix is not positive definite");
        };
        let qdd = chol.solve(&rhs);
        let mut v = JointVector::from_fn(|j, _| self.qd[j] + dt * qdd[j]);
        self.qdd = std::array::from_fn(|j| qdd[j]);
        self.enforce_limits(&chol, &mut v);
        for j in 0..N_DOF {
            self.qd[j] = v[j];
            self.q[j] += dt * v[j];
        }
        Ok(())
    }

    /// Makes `v` respect the joint limits at the end of the step with non-negative limit
    /// impulses: a joint inside its range may reach the limit but not pass it; a joint
    /// already beyond it (placed there) is pushed back by [`LIMIT_RECOVERY`] of the excess.
    fn enforce_limits(&self, chol: &Cholesky<f64, nalgebra::Const<N_DOF>>, v: &mut JointVector) {
        let free = *v;
        // (joint, sign, lowest allowed signed velocity, response column); sign +1 for a
        // lower limit. Impulses at some joints can push others over their limits, so the
        // set grows until no joint would cross (at most every joint once).
        let mut active: Vec<(usize, f64, f64, JointVector)> = Vec::new();
        loop {
            let before = active.len();
            for j in 0..N_DOF {
                if active.iter().all(|a| a.0 != j) {
                    if let Some((sign, need)) = self.limit_need(j, v[j]) {
                        let mut e = JointVector::zeros();
                        e[j] = sign;
                        active.push((j, sign, need, chol.solve(&e)));
                    }
                }
            }
            if active.len() == before {
                return;
            }
            let n = active.len();
            let delassus = DMatrix::from_fn(n, n, |a, b| active[a].1 * active[b].3[active[a].0]);
            let deficit = DVector::from_fn(n, |a, _| active[a].2 - active[a].1 * free[active[a].0]);
            let impulse = solve_lcp(&delassus, &deficit);
            *v = free;
            for (a, &lambda) in active.iter().zip(impulse.iter()) {
                *v += a.3 * lambda;
            }
        }
    }

    /// For joint `j` moving at `velocity` this step: `None` if it stays within its range,
    /// else the constraint `sign * velocity >= need` (sign +1 at the lower limit). A joint
    /// inside its range may reach the limit but not pass it; one already beyond it (placed
    /// there) is pushed back by [`LIMIT_RECOVERY`] of the excess.
    fn limit_need(&self, j: usize, velocity: f64) -> Option<(f64, f64)> {
        let dt = self.dt_s;
        let r = &self.model.joints()[j].range;
        let next = self.q[j] + dt * velocity;
        // `excess` > 0: already beyond the limit; <= 0: minus the distance left to it.
        let (sign, excess) = if next < r.lower_rad {
            (1.0, r.lower_rad - self.q[j])
        } else if next > r.upper_rad {
            (-1.0, self.q[j] - r.upper_rad)
        } else {
            return None;
        };
        let need = if excess > 0.0 {
            LIMIT_RECOVERY * excess / dt
        } else {
            excess / dt
        };
        Some((sign, need))
    }
}

/// The impulses `x >= 0` with `w = A x - b >= 0` and `x . w = 0` for a small symmetric
/// positive definite `A` (the Delassus matrix of the active limits): an active-set method
/// (drop the most negative impulse, add the most violated constraint; each set solved
/// exactly), which is exact after a few passes where projected Gauss-Seidel on the torso's
/// ill-conditioned chains (1 g virtual links) would still be far off; Gauss-Seidel sweeps
/// finish the rare case the set search does not settle within its budget.
fn solve_lcp(a: &DMatrix<f64>, b: &DVector<f64>) -> DVector<f64> {
    let n = b.len();
    let mut in_set: Vec<bool> = (0..n).map(|k| b[k] > 0.0).collect();
    let mut x = DVector::zeros(n);
    for _ in 0..(3 * n + 3) {
        let idx: Vec<usize> = (0..n).filter(|&k| in_set[k]).collect();
        x.fill(0.0);
        if !idx.is_empty() {
            let sub = DMatrix::from_fn(idx.len(), idx.len(), |r, c| a[(idx[r], idx[c])]);
            let rhs = DVector::from_fn(idx.len(), |r, _| b[idx[r]]);
            let Some(sol) = sub.lu().solve(&rhs) else {
                break;
            };
            for (r, &k) in idx.iter().enumerate() {
                x[k] = sol[r];
            }
        }
        // Drop the most negative impulse, if any.
        if let Some((k, _)) = idx
            .iter()
            .map(|&k| (k, x[k]))
            .filter(|&(_, xk)| xk < 0.0)
            .min_by(|p, q| p.1.total_cmp(&q.1))
        {
            in_set[k] = false;
            continue;
        }
        // Add the most violated constraint outside the set, if any.
        let w = a * &x - b;
        let tolerance = 1e-12 * b.amax().max(1e-12);
        match (0..n)
            .filter(|&k| !in_set[k] && w[k] < -tolerance)
            .min_by(|&p, &q| w[p].total_cmp(&w[q]))
        {
            Some(k) => in_set[k] = true,
            None => return x,
        }
    }
    // Fallback: projected Gauss-Seidel from the last iterate.
    for k in 0..n {
        x[k] = x[k].max(0.0);
    }
    for _ in 0..LIMIT_SWEEPS {
        for k in 0..n {
            let w_k = a.row(k).dot(&x.transpose()) - b[k];
            x[k] = (x[k] - w_k / a[(k, k)]).max(0.0);
        }
    }
    x
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::anthropometry::Body;
    use crate::sim::kinematics::kinetic_energy;
    use crate::sim::model::test_pose;
    use approx::assert_relative_eq;

    #[test]
    fn mass_matrix_gives_the_kinetic_energy() {
        let model = Model::new(&Body::default());
        for seed in 0..10 {
            let q = test_pose(&model, seed, 0.0);
            let qd = test_pose(&model, seed + 99, 0.0).map(f64::sin);
            let mut engine = Articulated::new(&model, &Vector3::zeros(), 1e-3);
            engine.set_state(&q, &qd);
            let m = engine.mass_matrix();
            let v = JointVector::from_column_slice(&qd);
            let from_matrix = 0.5 * v.dot(&(m * v));
            let direct = kinetic_energy(&model, &Frames::new(&model, &q), &qd);
            assert_relative_eq!(from_matrix, direct, max_relative = 1e-12);
            assert_relative_eq!(m, m.transpose(), epsilon = 1e-15);
        }
    }

    #[test]
    fn bias_at_rest_is_minus_the_gravity_torques() {
        let model = Model::new(&Body::default());
        let g = Vector3::new(0.0, 0.0, -9.81);
        for seed in 0..10 {
            let q = test_pose(&model, seed, 0.0);
            let mut engine = Articulated::new(&model, &g, 1e-3);
            engine.set_state(&q, &[0.0; N_DOF]);
            engine.frames.update(&model, &q);
            let h = engine.bias_forces(&engine.subspaces(), &engine.link_inertias());
            let mut gravity = [0.0; N_DOF];
            Frames::new(&model, &q).gravity_torques(&model, &g, &mut gravity);
            for j in 0..N_DOF {
                assert_relative_eq!(h[j], -gravity[j], epsilon = 1e-12);
            }
        }
    }

    /// Coriolis and centrifugal forces are the Lagrangian's: `C qd = Mdot qd - dT/dq`,
    /// checked by finite differences of the mass matrix along the motion.
    #[test]
    fn velocity_forces_follow_from_the_mass_matrix() {
        let model = Model::new(&Body::default());
        for seed in 0..6 {
            let q = test_pose(&model, seed, 0.0);
            let qd = test_pose(&model, seed + 7, 0.0).map(|a| 2.0 * a.cos());
            let v = JointVector::from_column_slice(&qd);
            let mass_at = |q: &[f64; N_DOF]| {
                let mut e = Articulated::new(&model, &Vector3::zeros(), 1e-3);
                e.set_state(q, &[0.0; N_DOF]);
                e.mass_matrix()
            };
            let step = 1e-6;
            let shifted = |d: f64| std::array::from_fn(|j| q[j] + d * qd[j]);
            let mdot = (mass_at(&shifted(step)) - mass_at(&shifted(-step))) / (2.0 * step);
            let mut expect = mdot * v;
            for j in 0..N_DOF {
                let (mut qp, mut qm) = (q, q);
                qp[j] += step;
                qm[j] -= step;
                let dt_dq = 0.5 * v.dot(&((mass_at(&qp) - mass_at(&qm)) * v)) / (2.0 * step);
                expect[j] -= dt_dq;
            }
            let mut engine = Articulated::new(&model, &Vector3::zeros(), 1e-3);
            engine.set_state(&q, &qd);
            engine.frames.update(&model, &q);
            let h = engine.bias_forces(&engine.subspaces(), &engine.link_inertias());
            let scale = expect.amax().max(1e-3);
            for j in 0..N_DOF {
                assert_relative_eq!(h[j], expect[j], epsilon = 1e-6 * scale);
            }
        }
    }

    #[test]
    fn a_joint_driven_into_its_limit_stops_there() {
        let model = Model::new(&Body::default());
        let elbow = crate::sim::model::ARM_BASE[0] + 3;
        let upper = model.joints()[elbow].range.upper_rad;
        let mut engine = Articulated::new(&model, &Vector3::zeros(), 1e-3);
        let mut q = [0.0; N_DOF];
        q[elbow] = upper - 0.01;
        engine.set_state(&q, &[0.0; N_DOF]);
        let mut tau = [0.0; N_DOF];
        tau[elbow] = 20.0;
        for _ in 0..500 {
            engine.step(&tau).unwrap();
            let (q, _) = engine.state();
            assert!(q[elbow] <= upper + 1e-12, "{} > {upper}", q[elbow]);
        }
        let (q, qd) = engine.state();
        assert_relative_eq!(q[elbow], upper, epsilon = 1e-9);
        assert!(qd[elbow].abs() < 1e-9);
        // Released, it comes back off the limit.
        tau[elbow] = -5.0;
        for _ in 0..50 {
            engine.step(&tau).unwrap();
        }
        assert!(engine.state().0[elbow] < upper - 1e-3);
    }

    /// Falling onto its limits under gravity with passive damping, the torso's mechanical
    /// energy never rises from one step to the next (measured: not once in these 18 000
    /// steps, with joints resting on limits in most of them): the limits take energy out,
    /// never put it in. (Rapier's limits, which let a joint cross and push it back, add up
    /// to ~1 J in a step; `tests/rust/sim.rs` checks only the bound for both engines.)
    #[test]
    fn falling_onto_the_limits_never_adds_energy() {
        use crate::sim::kinematics::potential_energy;
        let model = Model::new(&Body::default());
        let g = Vector3::new(0.0, 0.0, -9.81);
        let energy = |e: &Articulated| {
            let (q, qd) = e.state();
            let f = Frames::new(&model, &q);
            kinetic_energy(&model, &f, &qd) + potential_energy(&model, &f, &g)
        };
        for seed in 0..6 {
            let mut engine = Articulated::new(&model, &g, 1e-3);
            engine.set_damping(&[0.5; N_DOF]);
            engine.set_state(&test_pose(&model, seed + 100, 0.2), &[0.0; N_DOF]);
            let start = energy(&engine);
            let mut previous = start;
            let mut at_limit = 0;
            for _ in 0..3000 {
                engine.step(&[0.0; N_DOF]).unwrap();
                let now = energy(&engine);
                assert!(
                    now <= previous + 1e-9,
                    "seed {seed}: {previous} J -> {now} J"
                );
                previous = now;
                let (q, _) = engine.state();
                for (qj, joint) in q.iter().zip(model.joints()) {
                    let r = &joint.range;
                    assert!(*qj >= r.lower_rad - 1e-9 && *qj <= r.upper_rad + 1e-9);
                    at_limit += usize::from(*qj <= r.lower_rad + 1e-9 || *qj >= r.upper_rad - 1e-9);
                }
            }
            assert!(previous < start - 1.0, "seed {seed}: the fall dissipates");
            assert!(at_limit > 0, "seed {seed}: some joint rests on a limit");
        }
    }
}

//! The simulated humanoid torso and its controller (DESIGN.md section 6).
//!
//! A 20-DOF torso (waist 3, neck 3, per arm shoulder 3, elbow 1, wrist 3) simulated by
//! Rapier as one reduced-coordinate multibody with a fixed waist, gravity on, no
//! self-collision and no sleeping ([`Engine::Rapier`], the default), or by the tree
//! algorithms of `engine/articulated.rs` on the same model ([`Engine::Articulated`], about 20 times
//! faster, validated against Rapier). Segment sizes and masses follow de Leva (1996), ranges of
//! motion the AAOS tables ([`anthropometry`]). Every physics step the Cartesian impedance law
//! of [`impedance`] drives each hand towards a target interpolated from via-points
//! ([`targets`]). Robot frame: x forward, y left, z up, origin at the waist joint; metres,
//! radians, seconds.
//!
//! [`TorsoSim`] is the facade: build, reset, step, state, and rollouts that run in chunks so
//! a caller can check for interruption between them.
//!
//! # Examples
//!
//! ```
//! use ndarray::Array2;
//! use primimit::sim::{Gains, RolloutOptions, TorsoConfig, TorsoSim};
//!
//! let mut sim = TorsoSim::new(&TorsoConfig::default())?;
//! let [left, right] = sim.shoulder_positions();
//! // Hold each hand 0.3 m in front of its shoulder for a tenth of a second (30 fps).
//! let via = |s: [f64; 3]| Array2::from_shape_fn((4, 3), |(_, k)| s[k] + [0.3, 0.0, -0.2][k]);
//! let out = sim.rollout(
//!     via(left).view(),
//!     via(right).view(),
//!     30.0,
//!     &Gains::default(),
//!     0.001,
//!     &RolloutOptions::default(),
//! )?;
//! assert_eq!(out.joint_angles.ncols(), 20);
//! assert!(out.tracking_rms_m[0] < 0.01);
//! # Ok::<(), primimit::Error>(())
//! ```

pub mod anthropometry;
mod config;
mod elbows;
mod engine;
pub mod gains;
pub mod impedance;
pub mod kinematics;
pub mod mjcf;
pub mod model;
mod rollout;
pub mod targets;

use nalgebra::Vector3;
use ndarray::ArrayView2;

pub use anthropometry::Body;
pub use config::{State, Targets, TorsoConfig};
pub use engine::Engine;
pub use gains::{DampingMode, Gains, GainsBuilder};
pub use model::{JOINT_NAMES, N_DOF};
pub use rollout::{Record, Rollout, RolloutOptions, RolloutRun};

use engine::Stepper;
use impedance::{ControlInput, HandInput};
use kinematics::Frames;
use model::{Model, ARM_BASE, ARM_DOF};
use targets::Workspace;

use crate::{Error, Result};

/// Standard gravity, m/s².
pub const GRAVITY_M_S2: f64 = 9.81;
/// A joint faster than this (rad/s) means the simulation has diverged; human joints peak
/// near 50 rad/s.
pub const MAX_JOINT_SPEED_RAD_S: f64 = 200.0;

/// What one controller evaluation saw and did (used by rollouts).
#[derive(Debug, Clone, Copy)]
pub(crate) struct StepReport {
    pub(crate) hands: [Vector3<f64>; 2],
    pub(crate) clipped: bool,
}

/// The torso simulator.
#[derive(Debug)]
pub struct TorsoSim {
    model: Model,
    physics: Stepper,
    gravity: Vector3<f64>,
    workspace: Workspace,
    torque_limits: [f64; N_DOF],
    gains: Gains,
    dt_s: f64,
    time_s: f64,
    frames: Frames,
    torques: [f64; N_DOF],
}

/// `Ok` for a physics step the torso can take: `0 < dt_s <= 0.01` seconds.
pub(crate) fn check_dt(dt_s: f64) -> Result<()> {
    if dt_s.is_finite() && dt_s > 0.0 && dt_s <= 0.01 {
        Ok(())
    } else {
        Err(Error::InvalidParameter {
            name: "dt_s",
            expected: "a time step in (0, 0.01] s",
            got: dt_s,
        })
    }
}

fn v3(a: [f64; 3]) -> Vector3<f64> {
    Vector3::new(a[0], a[1], a[2])
}

impl TorsoSim {
    /// Builds the torso at its home pose, with the default gains and a 1 ms step.
    ///
    /// # Errors
    ///
    /// [`Error::InvalidParameter`] for a non-finite `min_x_m`;
    /// [`Error::SimulationDiverged`] if Rapier rejects the model (a bug).
    pub fn new(config: &TorsoConfig) -> Result<Self> {
        if !config.min_x_m.is_finite() {
            return Err(Error::InvalidParameter {
                name: "min_x_m",
                expected: "a finite position in metres",
                got: config.min_x_m,
            });
        }
        let model = Model::new(&config.body);
        let gravity = if config.gravity {
            Vector3::new(0.0, 0.0, -GRAVITY_M_S2)
        } else {
            Vector3::zeros()
        };
        let dt_s = 0.001;
        let physics = Stepper::new(
            config.engine,
            &model,
            &gravity,
            dt_s,
            config.solver_iterations,
        )?;
        let workspace = Workspace {
            shoulders: [model.rest_shoulder(0), model.rest_shoulder(1)],
            radius_m: targets::REACH_FRACTION * model.arm_length_m(),
            min_x_m: config.min_x_m,
        };
        let torque_limits = std::array::from_fn(|j| model.joints()[j].range.max_torque_nm);
        let frames = Frames::new(&model, &[0.0; N_DOF]);
        let mut sim = Self {
            model,
            physics,
            gravity,
            workspace,
            torque_limits,
            gains: Gains::default(),
            dt_s,
            time_s: 0.0,
            frames,
            torques: [0.0; N_DOF],
        };
        sim.set_gains(Gains::default());
        sim.reset();
        Ok(sim)
    }

    /// The kinematic tree and mass model (for exports and analysis).
    #[must_use]
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// The physics engine stepping this torso.
    #[must_use]
    pub fn engine(&self) -> Engine {
        self.physics.kind()
    }

    /// The 20 joint names, in the order of every joint array.
    #[must_use]
    pub fn joint_names(&self) -> [&'static str; N_DOF] {
        JOINT_NAMES
    }

    /// Rest positions of the left and right shoulder joint centres (waist upright), metres.
    #[must_use]
    pub fn shoulder_positions(&self) -> [[f64; 3]; 2] {
        self.workspace.shoulders.map(|s| [s.x, s.y, s.z])
    }

    /// Shoulder centre to hand point with the arm straight, metres.
    #[must_use]
    pub fn arm_length(&self) -> f64 {
        self.model.arm_length_m()
    }

    /// Radius of each hand's workspace about its rest shoulder, metres:
    /// [`targets::REACH_FRACTION`] of [`Self::arm_length`]. Via-points beyond it are moved
    /// onto it.
    #[must_use]
    pub fn reach(&self) -> f64 {
        self.workspace.radius_m
    }

    /// Joint ranges of motion, `[lower, upper]` radians, per joint.
    #[must_use]
    pub fn joint_limits(&self) -> [[f64; 2]; N_DOF] {
        std::array::from_fn(|j| {
            let r = &self.model.joints()[j].range;
            [r.lower_rad, r.upper_rad]
        })
    }

    /// Human torque limits, N·m, per joint (before [`Gains::torque_limit_scale`]).
    #[must_use]
    pub fn torque_limits(&self) -> [f64; N_DOF] {
        self.torque_limits
    }

    /// The home pose: upright, arms slightly raised in front, elbows bent.
    #[must_use]
    pub fn home_pose() -> [f64; N_DOF] {
        let mut q = [0.0; N_DOF];
        for base in ARM_BASE {
            q[base] = 0.35;
            q[base + 1] = 0.35;
            q[base + 3] = 1.2;
        }
        q
    }

    /// Puts the torso at its home pose at rest and the clock at zero.
    pub fn reset(&mut self) {
        self.physics.set_state(&Self::home_pose(), &[0.0; N_DOF]);
        self.time_s = 0.0;
        self.torques = [0.0; N_DOF];
    }

    /// Teleports the torso to joint angles `q` (radians) and velocities `qd` (rad/s).
    ///
    /// # Errors
    ///
    /// [`Error::InvalidParameter`] if a value is not finite or an angle is outside its range.
    pub fn set_state(&mut self, q: &[f64; N_DOF], qd: &[f64; N_DOF]) -> Result<()> {
        for (j, joint) in self.model.joints().iter().enumerate() {
            let r = &joint.range;
            if !(q[j].is_finite() && (r.lower_rad..=r.upper_rad).contains(&q[j])) {
                return Err(Error::InvalidParameter {
                    name: "joint_angles",
                    expected: "finite angles within each joint's range",
                    got: q[j],
                });
            }
            if !qd[j].is_finite() {
                return Err(Error::InvalidParameter {
                    name: "joint_velocities",
                    expected: "finite velocities",
                    got: qd[j],
                });
            }
        }
        self.physics.set_state(q, qd);
        Ok(())
    }

    /// The controller gains in use.
    #[must_use]
    pub fn gains(&self) -> &Gains {
        &self.gains
    }

    /// Replaces the controller gains (the passive joint damping takes effect at once).
    pub fn set_gains(&mut self, gains: Gains) {
        self.physics.set_damping(&[gains.joint_damping(); N_DOF]);
        self.gains = gains;
    }

    /// The physics time step, seconds.
    #[must_use]
    pub fn dt_s(&self) -> f64 {
        self.dt_s
    }

    /// Sets the physics time step.
    ///
    /// # Errors
    ///
    /// [`Error::InvalidParameter`] unless `0 < dt_s <= 0.01`.
    pub fn set_dt(&mut self, dt_s: f64) -> Result<()> {
        check_dt(dt_s)?;
        self.dt_s = dt_s;
        self.physics.set_dt(dt_s);
        Ok(())
    }

    /// The current state.
    #[must_use]
    pub fn state(&self) -> State {
        let (q, qd) = self.physics.state();
        let frames = Frames::new(&self.model, &q);
        let mut hand_positions = [[0.0; 3]; 2];
        let mut hand_velocities = [[0.0; 3]; 2];
        for side in 0..2 {
            let x = frames.hand(&self.model, side);
            let jac = frames.point_jacobian(&self.model, self.model.hand_link(side), &x);
            let v = jac * nalgebra::SVector::<f64, N_DOF>::from_column_slice(&qd);
            hand_positions[side] = [x.x, x.y, x.z];
            hand_velocities[side] = [v.x, v.y, v.z];
        }
        State {
            time_s: self.time_s,
            joint_angles: q,
            joint_velocities: qd,
            hand_positions,
            hand_velocities,
            torques: self.torques,
        }
    }

    /// One physics step under the controller towards `targets` (saturated to the workspace).
    ///
    /// # Errors
    ///
    /// [`Error::NonFinite`] for a non-finite target; [`Error::SimulationDiverged`] if the
    /// state becomes non-finite or a joint exceeds [`MAX_JOINT_SPEED_RAD_S`].
    pub fn step(&mut self, targets: &Targets) -> Result<State> {
        let mut goal = [Vector3::zeros(); 2];
        let mut goal_v = [Vector3::zeros(); 2];
        for side in 0..2 {
            for (k, &value) in targets.positions[side]
                .iter()
                .chain(&targets.velocities[side])
                .enumerate()
            {
                if !value.is_finite() {
                    return Err(Error::NonFinite {
                        name: "targets",
                        frame: side * 6 + k,
                        value,
                    });
                }
            }
            goal[side] = v3(targets.positions[side]);
            self.workspace.saturate(side, &mut goal[side]);
            goal_v[side] = v3(targets.velocities[side]);
        }
        self.control_step(&goal, &goal_v, &[None, None])?;
        Ok(self.state())
    }

    /// One physics step with the given joint torques (N·m) and no controller; the passive
    /// joint damping of the current gains still acts.
    ///
    /// # Errors
    ///
    /// [`Error::NonFinite`] for a non-finite torque; [`Error::SimulationDiverged`] as for
    /// [`TorsoSim::step`].
    pub fn step_torques(&mut self, torques: &[f64; N_DOF]) -> Result<()> {
        if let Some(j) = torques.iter().position(|t| !t.is_finite()) {
            return Err(Error::NonFinite {
                name: "torques",
                frame: j,
                value: torques[j],
            });
        }
        self.torques = *torques;
        self.physics_step(torques)
    }

    /// Controller + physics for one step towards hand goals, each arm holding its own posture
    /// where given (else the gains'); returns the hand points the controller saw.
    pub(crate) fn control_step(
        &mut self,
        goal: &[Vector3<f64>; 2],
        goal_v: &[Vector3<f64>; 2],
        postures: &[Option<[f64; ARM_DOF]>; 2],
    ) -> Result<StepReport> {
        let (q, qd) = self.physics.state();
        self.frames.update(&self.model, &q);
        let mut gravity = [0.0; N_DOF];
        if self.gains.gravity_compensation() {
            self.frames
                .gravity_torques(&self.model, &self.gravity, &mut gravity);
        }
        let mut hands = [HandInput::default(); 2];
        let mut positions = [Vector3::zeros(); 2];
        for side in 0..2 {
            let x = self.frames.hand(&self.model, side);
            let jac = self.frames.arm_jacobian(&self.model, side);
            // The hand also moves with the waist: its velocity uses the full Jacobian.
            let mut v = Vector3::zeros();
            for (j, &rate) in qd.iter().enumerate().take(3) {
                v += self.frames.axis[j].cross(&(x - self.frames.pos[j])) * rate;
            }
            for k in 0..ARM_DOF {
                v += Vector3::new(jac[0][k], jac[1][k], jac[2][k]) * qd[ARM_BASE[side] + k];
            }
            positions[side] = x;
            hands[side] = HandInput {
                position: [x.x, x.y, x.z],
                velocity: [v.x, v.y, v.z],
                target: [goal[side].x, goal[side].y, goal[side].z],
                target_velocity: [goal_v[side].x, goal_v[side].y, goal_v[side].z],
                jacobian: jac,
                posture: postures[side],
            };
        }
        let out = impedance::control(
            &self.gains,
            &ControlInput {
                q: &q,
                qd: &qd,
                gravity: &gravity,
                torque_limits: &self.torque_limits,
                hands,
            },
        );
        self.torques = out.torques;
        self.physics_step(&out.torques)?;
        Ok(StepReport {
            hands: positions,
            clipped: out.clipped != 0,
        })
    }

    /// Advances the engine one step and the clock with it, then checks the new state.
    fn physics_step(&mut self, torques: &[f64; N_DOF]) -> Result<()> {
        let stepped = self.physics.step(torques);
        self.time_s += self.dt_s;
        if let Err(detail) = stepped {
            return Err(Error::SimulationDiverged {
                time_s: self.time_s,
                joint: String::from("(all)"),
                detail: detail.to_owned(),
            });
        }
        self.check_health()
    }

    fn check_health(&self) -> Result<()> {
        let (q, qd) = self.physics.state();
        for j in 0..N_DOF {
            let detail = if !q[j].is_finite() {
                format!("angle is {}", q[j])
            } else if !qd[j].is_finite() {
                format!("velocity is {}", qd[j])
            } else if qd[j].abs() > MAX_JOINT_SPEED_RAD_S {
                format!(
                    "speed {:.1} rad/s exceeds {MAX_JOINT_SPEED_RAD_S} rad/s",
                    qd[j].abs()
                )
            } else {
                continue;
            };
            return Err(Error::SimulationDiverged {
                time_s: self.time_s,
                joint: JOINT_NAMES[j].to_owned(),
                detail,
            });
        }
        Ok(())
    }

    /// Runs a whole rollout over via-points (see [`RolloutRun`] for the chunked form).
    ///
    /// `via_left`, `via_right`: `(n_frames, 3)` hand via-points in the robot frame, metres,
    /// one row per frame at `fps`; non-finite rows are gaps. `dt_s`: physics step, seconds.
    ///
    /// # Errors
    ///
    /// As [`TorsoSim::begin_rollout`] and [`TorsoSim::advance`].
    pub fn rollout(
        &mut self,
        via_left: ArrayView2<'_, f64>,
        via_right: ArrayView2<'_, f64>,
        fps: f64,
        gains: &Gains,
        dt_s: f64,
        options: &RolloutOptions,
    ) -> Result<Rollout> {
        let mut run = self.begin_rollout(via_left, via_right, fps, gains, dt_s, options)?;
        while !self.advance(&mut run, usize::MAX)? {}
        Ok(run.finish())
    }

    /// Prepares a rollout: validates and cleans the via-points, sets gains and time step,
    /// resets the clock and, if the options ask (the default), moves each hand to its first
    /// via-point at rest. Then call [`TorsoSim::advance`] until it returns `true`.
    ///
    /// # Errors
    ///
    /// [`Error::Shape`], [`Error::Empty`] or [`Error::InvalidParameter`] for bad via-points,
    /// `fps`, `dt_s` or options.
    pub fn begin_rollout(
        &mut self,
        via_left: ArrayView2<'_, f64>,
        via_right: ArrayView2<'_, f64>,
        fps: f64,
        gains: &Gains,
        dt_s: f64,
        options: &RolloutOptions,
    ) -> Result<RolloutRun> {
        self.begin_rollout_with_elbows(via_left, via_right, None, fps, gains, dt_s, options)
    }

    /// [`TorsoSim::begin_rollout`] with elbow targets, `[left, right]`, `(n_frames, 3)` each
    /// like the via-points (non-finite rows: no target there). At every frame with one, the
    /// arm's posture held in the null space of the hand task ([`impedance`]) is the pose
    /// that puts the hand on its (cleaned) via-point with the upper arm pointing as nearly
    /// as it can at the elbow target ([`kinematics::shoulder_towards`], then
    /// [`kinematics::reach`], each frame starting from the last), instead of the gains'
    /// constant posture (the paper's). `None` is [`TorsoSim::begin_rollout`].
    ///
    /// # Errors
    ///
    /// As [`TorsoSim::begin_rollout`], and [`Error::Shape`] for elbow targets of another
    /// shape than the via-points.
    #[allow(clippy::too_many_arguments)] // begin_rollout's arguments and the elbows
    pub fn begin_rollout_with_elbows(
        &mut self,
        via_left: ArrayView2<'_, f64>,
        via_right: ArrayView2<'_, f64>,
        elbows: Option<[ArrayView2<'_, f64>; 2]>,
        fps: f64,
        gains: &Gains,
        dt_s: f64,
        options: &RolloutOptions,
    ) -> Result<RolloutRun> {
        check_dt(dt_s)?;
        let state = self.state();
        let fallback = state.hand_positions.map(v3);
        let mut plan = targets::ViaPlan::new(
            via_left,
            via_right,
            fps,
            self.workspace,
            fallback,
            gains.max_target_speed(),
        )?;
        if let Some([left, right]) = elbows {
            plan = plan.with_elbows(left, right)?;
            elbows::solve_postures(&self.model, &mut plan, &state.joint_angles, gains);
        }
        let run = RolloutRun::new(plan, dt_s, options)?;
        self.set_dt(dt_s)?;
        self.set_gains(gains.clone());
        let first = options.first_frame();
        let t0_s = first as f64 / fps;
        self.time_s = t0_s;
        self.torques = [0.0; N_DOF];
        if options.start_at_first_target_enabled() {
            let mut q = state.joint_angles;
            for side in 0..2 {
                let target = run.plan().via_point(side, first);
                if let Some(pose) = run.plan().posture(side, t0_s) {
                    q[ARM_BASE[side]..ARM_BASE[side] + ARM_DOF].copy_from_slice(&pose);
                } else {
                    kinematics::reach(&self.model, &mut q, side, &target, &gains.arm_posture());
                }
            }
            self.physics.set_state(&q, &[0.0; N_DOF]);
        }
        Ok(run)
    }

    /// Advances `run` by at most `max_steps` physics steps; returns `true` when it is done.
    ///
    /// # Errors
    ///
    /// [`Error::SimulationDiverged`] with the time and joint if the simulation blows up.
    pub fn advance(&mut self, run: &mut RolloutRun, max_steps: usize) -> Result<bool> {
        run.advance(self, max_steps)
    }
}

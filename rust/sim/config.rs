//! What a [`super::TorsoSim`] is built from and what it exchanges per step: the
//! configuration, one step's hand targets, and a state snapshot.

use super::anthropometry::Body;
use super::engine::Engine;
use super::model::N_DOF;
use super::targets;

/// How to build a [`super::TorsoSim`].
#[derive(Debug, Clone, PartialEq)]
pub struct TorsoConfig {
    pub(super) body: Body,
    pub(super) gravity: bool,
    pub(super) engine: Engine,
    pub(super) solver_iterations: usize,
    pub(super) min_x_m: f64,
}

impl Default for TorsoConfig {
    /// de Leva's reference male, gravity on, Rapier with one solver iteration, targets kept
    /// in front of `x = -0.1 m`.
    fn default() -> Self {
        Self {
            body: Body::default(),
            gravity: true,
            engine: Engine::Rapier,
            solver_iterations: 1,
            min_x_m: targets::DEFAULT_MIN_X_M,
        }
    }
}

impl TorsoConfig {
    /// The body's size.
    #[must_use]
    pub fn body(mut self, body: Body) -> Self {
        self.body = body;
        self
    }

    /// Whether gravity acts (`-9.81 m/s²` along z).
    #[must_use]
    pub fn gravity(mut self, on: bool) -> Self {
        self.gravity = on;
        self
    }

    /// The physics engine ([`Engine::Rapier`] by default).
    #[must_use]
    pub fn engine(mut self, engine: Engine) -> Self {
        self.engine = engine;
        self
    }

    /// Rapier's constraint-solver iterations (joint limits are the only constraints), >= 1.
    #[must_use]
    pub fn solver_iterations(mut self, n: usize) -> Self {
        self.solver_iterations = n.max(1);
        self
    }

    /// Targets behind the plane `x = min_x_m` (metres) are unreachable.
    #[must_use]
    pub fn min_x_m(mut self, x: f64) -> Self {
        self.min_x_m = x;
        self
    }
}

/// Hand targets for one step, robot frame.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Targets {
    /// Left and right target positions, metres.
    pub positions: [[f64; 3]; 2],
    /// Left and right target velocities, m/s.
    pub velocities: [[f64; 3]; 2],
}

/// A snapshot of the torso.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct State {
    /// Simulated time since construction or the last reset, seconds.
    pub time_s: f64,
    /// Joint angles, radians, [`super::JOINT_NAMES`] order.
    pub joint_angles: [f64; N_DOF],
    /// Joint velocities, rad/s.
    pub joint_velocities: [f64; N_DOF],
    /// Left and right hand points, metres.
    pub hand_positions: [[f64; 3]; 2],
    /// Left and right hand velocities, m/s.
    pub hand_velocities: [[f64; 3]; 2],
    /// Active joint torques of the last step, N·m.
    pub torques: [f64; N_DOF],
}

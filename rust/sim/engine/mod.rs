//! The two physics engines that step the torso, and the one type that dispatches to either.
//!
//! - [`Engine::Rapier`] (`rapier.rs`, the default and the reference): Rapier's
//!   reduced-coordinate multibody (`rapier3d-f64`); the only module that touches Rapier.
//! - [`Engine::Articulated`] (`articulated.rs`): primimit's own tree algorithms on the same
//!   model (recursive Newton-Euler bias forces, composite-rigid-body mass matrix, exact
//!   joint-limit impulses), many times faster than Rapier here (`docs/torso.md` has the
//!   measurement), for long or many rollouts.
//!
//! A [`super::TorsoConfig`]'s `engine` chooses one when the torso is built (Python:
//! `Torso(engine="rapier" | "articulated")`). Both take the same model, torques and damping
//! and report the same generalized coordinates; `docs/torso.md` compares them, and the
//! tests below hold their accelerations together.

mod articulated;
mod rapier;

use nalgebra::Vector3;

use crate::sim::model::{Model, N_DOF};
use crate::Result;
use articulated::Articulated;
use rapier::Physics;

/// The physics engine of a [`super::TorsoSim`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Engine {
    /// Rapier's reduced-coordinate multibody (`rapier3d-f64`), the reference.
    #[default]
    Rapier,
    /// primimit's own recursive algorithms on the same model (Newton-Euler bias forces,
    /// composite-rigid-body mass matrix, exact joint-limit impulses): about ten times
    /// faster than Rapier here, validated against it (`docs/torso.md`).
    Articulated,
}

impl Engine {
    /// The engine's name as the Python API spells it.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Rapier => "rapier",
            Self::Articulated => "articulated",
        }
    }

    /// The engine called `name` (`"rapier"` or `"articulated"`).
    #[must_use]
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "rapier" => Some(Self::Rapier),
            "articulated" => Some(Self::Articulated),
            _ => None,
        }
    }
}

/// A built engine holding the torso's state.
#[derive(Debug)]
pub(crate) enum Stepper {
    Rapier(Box<Physics>),
    Articulated(Box<Articulated>),
}

impl Stepper {
    /// The engine `kind` for `model`; `solver_iterations` only matters to Rapier.
    pub(crate) fn new(
        kind: Engine,
        model: &Model,
        gravity: &Vector3<f64>,
        dt_s: f64,
        solver_iterations: usize,
    ) -> Result<Self> {
        Ok(match kind {
            Engine::Rapier => Self::Rapier(Box::new(Physics::new(
                model,
                gravity,
                dt_s,
                solver_iterations,
            )?)),
            Engine::Articulated => {
                Self::Articulated(Box::new(Articulated::new(model, gravity, dt_s)))
            }
        })
    }

    /// Which engine this is.
    pub(crate) fn kind(&self) -> Engine {
        match self {
            Self::Rapier(_) => Engine::Rapier,
            Self::Articulated(_) => Engine::Articulated,
        }
    }

    pub(crate) fn set_damping(&mut self, damping: &[f64; N_DOF]) {
        match self {
            Self::Rapier(p) => p.set_damping(damping),
            Self::Articulated(a) => a.set_damping(damping),
        }
    }

    pub(crate) fn set_dt(&mut self, dt_s: f64) {
        match self {
            Self::Rapier(p) => p.set_dt(dt_s),
            Self::Articulated(a) => a.set_dt(dt_s),
        }
    }

    pub(crate) fn set_state(&mut self, q: &[f64; N_DOF], qd: &[f64; N_DOF]) {
        match self {
            Self::Rapier(p) => p.set_state(q, qd),
            Self::Articulated(a) => a.set_state(q, qd),
        }
    }

    pub(crate) fn state(&self) -> ([f64; N_DOF], [f64; N_DOF]) {
        match self {
            Self::Rapier(p) => p.state(),
            Self::Articulated(a) => a.state(),
        }
    }

    /// One step under joint torques `tau`; `Err` says why the state cannot go on.
    pub(crate) fn step(&mut self, tau: &[f64; N_DOF]) -> std::result::Result<(), &'static str> {
        match self {
            Self::Rapier(p) => {
                p.step(tau);
                Ok(())
            }
            Self::Articulated(a) => a.step(tau),
        }
    }

    /// Joint accelerations of the last step before limits, rad/s².
    #[cfg(test)]
    pub(crate) fn accelerations(&self) -> [f64; N_DOF] {
        match self {
            Self::Rapier(p) => p.accelerations(),
            Self::Articulated(a) => a.accelerations(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::anthropometry::Body;
    use crate::sim::model::test_pose;
    use approx::assert_relative_eq;

    /// Both engines give the same joint accelerations for the same state and torques: to
    /// rounding at rest; in motion with a step so short that Rapier's implicit Coriolis
    /// linearization (an `O(dt)` term) vanishes.
    #[test]
    fn engines_agree_on_accelerations() {
        let model = Model::new(&Body::default());
        let g = Vector3::new(0.0, 0.0, -9.81);
        for seed in 0..8 {
            let q = test_pose(&model, seed, 0.2);
            let tau = test_pose(&model, seed + 50, 0.0).map(|a| 3.0 * a.sin());
            for (speed, dt) in [(0.0_f64, 1e-3), (1.5, 1e-9)] {
                let qd = test_pose(&model, seed + 100, 0.0).map(|a| speed * a.cos());
                let mut accelerations = Vec::new();
                for kind in [Engine::Rapier, Engine::Articulated] {
                    let mut engine = Stepper::new(kind, &model, &g, dt, 1).unwrap();
                    engine.set_damping(&[0.3; N_DOF]);
                    engine.set_state(&q, &qd);
                    engine.step(&tau).unwrap();
                    accelerations.push(engine.accelerations());
                }
                let scale = accelerations[0].iter().fold(1.0_f64, |m, a| m.max(a.abs()));
                // Measured: 1e-13 of the largest at rest, 3e-9 to 3e-8 in motion.
                let tolerance = if speed == 0.0 { 1e-11 } else { 1e-7 };
                for (a, b) in accelerations[0].iter().zip(&accelerations[1]) {
                    assert_relative_eq!(a, b, epsilon = tolerance * scale);
                }
            }
        }
    }
}

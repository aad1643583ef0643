//! Controller gains in SI units, validated by a consuming builder. The law that uses them is
//! [`super::impedance`].

use super::model::ARM_DOF;
use crate::{Error, Result};

/// How the Cartesian damper acts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum DampingMode {
    /// `B (v_d - v)`: damps the velocity error; tracks a moving target without lag.
    #[default]
    TrackVelocity,
    /// `-B v`: the paper's pure spring-damper; lags a moving target by about `B |v| / K`.
    Absolute,
}

/// Controller gains, SI units. Build with [`Gains::builder`]; [`Gains::default`] gives the
/// measured defaults (docs/torso.md says how they were chosen).
#[derive(Debug, Clone, PartialEq)]
pub struct Gains {
    hand_stiffness: f64,
    hand_damping: f64,
    damping_mode: DampingMode,
    shoulder_stiffness: f64,
    shoulder_damping: f64,
    wrist_stiffness: f64,
    wrist_damping: f64,
    waist_stiffness: f64,
    waist_damping: f64,
    neck_stiffness: f64,
    neck_damping: f64,
    joint_damping: f64,
    gravity_compensation: bool,
    torque_limit_scale: f64,
    max_target_speed: f64,
    arm_posture: [f64; ARM_DOF],
}

/// The paper's upper-arm posture (abduction 90 deg, no flexion or rotation), elbow at 90 deg,
/// wrist neutral; radians, in arm joint order.
pub const PAPER_ARM_POSTURE: [f64; ARM_DOF] = [
    std::f64::consts::FRAC_PI_2,
    0.0,
    0.0,
    std::f64::consts::FRAC_PI_2,
    0.0,
    0.0,
    0.0,
];

impl Default for Gains {
    fn default() -> Self {
        Self {
            hand_stiffness: 2000.0,
            hand_damping: 80.0,
            damping_mode: DampingMode::TrackVelocity,
            shoulder_stiffness: 20.0,
            shoulder_damping: 2.0,
            wrist_stiffness: 5.0,
            wrist_damping: 0.2,
            waist_stiffness: 600.0,
            waist_damping: 60.0,
            neck_stiffness: 40.0,
            neck_damping: 2.0,
            joint_damping: 0.5,
            gravity_compensation: true,
            torque_limit_scale: 1.0,
            max_target_speed: 5.0,
            arm_posture: PAPER_ARM_POSTURE,
        }
    }
}

impl Gains {
    /// A builder starting from the defaults.
    #[must_use]
    pub fn builder() -> GainsBuilder {
        GainsBuilder(Self::default())
    }

    /// A builder starting from these gains.
    #[must_use]
    pub fn into_builder(self) -> GainsBuilder {
        GainsBuilder(self)
    }

    /// All gains zero, no gravity compensation: the controller outputs zero torque.
    #[must_use]
    pub fn zero() -> Self {
        Self {
            hand_stiffness: 0.0,
            hand_damping: 0.0,
            shoulder_stiffness: 0.0,
            shoulder_damping: 0.0,
            wrist_stiffness: 0.0,
            wrist_damping: 0.0,
            waist_stiffness: 0.0,
            waist_damping: 0.0,
            neck_stiffness: 0.0,
            neck_damping: 0.0,
            joint_damping: 0.0,
            gravity_compensation: false,
            ..Self::default()
        }
    }

    /// Cartesian hand stiffness K, N/m.
    #[must_use]
    pub fn hand_stiffness(&self) -> f64 {
        self.hand_stiffness
    }
    /// Cartesian hand damping B, N·s/m.
    #[must_use]
    pub fn hand_damping(&self) -> f64 {
        self.hand_damping
    }
    /// How the Cartesian damper acts.
    #[must_use]
    pub fn damping_mode(&self) -> DampingMode {
        self.damping_mode
    }
    /// Null-space posture stiffness of shoulder and elbow, N·m/rad.
    #[must_use]
    pub fn shoulder_stiffness(&self) -> f64 {
        self.shoulder_stiffness
    }
    /// Null-space posture damping of shoulder and elbow, N·m·s/rad.
    #[must_use]
    pub fn shoulder_damping(&self) -> f64 {
        self.shoulder_damping
    }
    /// Null-space posture stiffness of the wrist, N·m/rad.
    #[must_use]
    pub fn wrist_stiffness(&self) -> f64 {
        self.wrist_stiffness
    }
    /// Null-space posture damping of the wrist, N·m·s/rad.
    #[must_use]
    pub fn wrist_damping(&self) -> f64 {
        self.wrist_damping
    }
    /// Waist posture stiffness, N·m/rad.
    #[must_use]
    pub fn waist_stiffness(&self) -> f64 {
        self.waist_stiffness
    }
    /// Waist posture damping, N·m·s/rad.
    #[must_use]
    pub fn waist_damping(&self) -> f64 {
        self.waist_damping
    }
    /// Neck posture stiffness, N·m/rad.
    #[must_use]
    pub fn neck_stiffness(&self) -> f64 {
        self.neck_stiffness
    }
    /// Neck posture damping, N·m·s/rad.
    #[must_use]
    pub fn neck_damping(&self) -> f64 {
        self.neck_damping
    }
    /// Passive viscous damping on every joint, N·m·s/rad, applied implicitly by the simulator
    /// (tissue viscosity, not muscle: it is not clipped by the torque limits).
    #[must_use]
    pub fn joint_damping(&self) -> f64 {
        self.joint_damping
    }
    /// Whether `-G(q)` is added.
    #[must_use]
    pub fn gravity_compensation(&self) -> bool {
        self.gravity_compensation
    }
    /// Multiplier on the human torque limits (1 = human).
    #[must_use]
    pub fn torque_limit_scale(&self) -> f64 {
        self.torque_limit_scale
    }
    /// Target velocities from the spline are clipped to this speed, m/s.
    #[must_use]
    pub fn max_target_speed(&self) -> f64 {
        self.max_target_speed
    }
    /// Arm posture held in the null space, radians, arm joint order.
    #[must_use]
    pub fn arm_posture(&self) -> [f64; ARM_DOF] {
        self.arm_posture
    }
}

/// Consuming builder for [`Gains`]; each method sets the field of the same name.
#[derive(Debug, Clone)]
pub struct GainsBuilder(Gains);

macro_rules! setters {
    ($($(#[$doc:meta])* $name:ident),* $(,)?) => {
        $(
            $(#[$doc])*
            #[must_use]
            pub fn $name(mut self, value: f64) -> Self {
                self.0.$name = value;
                self
            }
        )*
    };
}

impl GainsBuilder {
    setters!(
        /// K, N/m.
        hand_stiffness,
        /// B, N·s/m.
        hand_damping,
        /// N·m/rad.
        shoulder_stiffness,
        /// N·m·s/rad.
        shoulder_damping,
        /// N·m/rad.
        wrist_stiffness,
        /// N·m·s/rad.
        wrist_damping,
        /// N·m/rad.
        waist_stiffness,
        /// N·m·s/rad.
        waist_damping,
        /// N·m/rad.
        neck_stiffness,
        /// N·m·s/rad.
        neck_damping,
        /// N·m·s/rad.
        joint_damping,
        /// Dimensionless, > 0.
        torque_limit_scale,
        /// m/s, > 0.
        max_target_speed,
    );

    /// The Cartesian damper's form.
    #[must_use]
    pub fn damping_mode(mut self, mode: DampingMode) -> Self {
        self.0.damping_mode = mode;
        self
    }

    /// Whether to compensate gravity.
    #[must_use]
    pub fn gravity_compensation(mut self, on: bool) -> Self {
        self.0.gravity_compensation = on;
        self
    }

    /// The arm posture held in the null space, radians, arm joint order.
    #[must_use]
    pub fn arm_posture(mut self, posture: [f64; ARM_DOF]) -> Self {
        self.0.arm_posture = posture;
        self
    }

    /// Validates and returns the gains.
    ///
    /// # Errors
    ///
    /// [`Error::InvalidParameter`] if a gain is negative or not finite, or the torque limit
    /// scale or target speed is not positive.
    pub fn build(self) -> Result<Gains> {
        let g = self.0;
        let nonneg = [
            ("hand_stiffness", g.hand_stiffness),
            ("hand_damping", g.hand_damping),
            ("shoulder_stiffness", g.shoulder_stiffness),
            ("shoulder_damping", g.shoulder_damping),
            ("wrist_stiffness", g.wrist_stiffness),
            ("wrist_damping", g.wrist_damping),
            ("waist_stiffness", g.waist_stiffness),
            ("waist_damping", g.waist_damping),
            ("neck_stiffness", g.neck_stiffness),
            ("neck_damping", g.neck_damping),
            ("joint_damping", g.joint_damping),
        ];
        for (name, value) in nonneg {
            if !(value.is_finite() && value >= 0.0) {
                return Err(Error::InvalidParameter {
                    name,
                    expected: "a finite gain >= 0",
                    got: value,
                });
            }
        }
        for (name, value) in [
            ("torque_limit_scale", g.torque_limit_scale),
            ("max_target_speed", g.max_target_speed),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(Error::InvalidParameter {
                    name,
                    expected: "a finite value > 0",
                    got: value,
                });
            }
        }
        if let Some(&bad) = g.arm_posture.iter().find(|a| !a.is_finite()) {
            return Err(Error::InvalidParameter {
                name: "arm_posture",
                expected: "finite angles in radians",
                got: bad,
            });
        }
        Ok(g)
    }
}

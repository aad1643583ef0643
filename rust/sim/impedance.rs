//! The control law: Cartesian impedance on each hand, a null-space posture that holds the
//! upper arm where the paper holds it, joint-space posture for waist and neck, gravity
//! compensation and human torque limits. Pure: plain arrays in, torques out; no physics
//! engine types.
//!
//! Per hand, with `x` the hand point, `v = J qdot` its velocity, `x_d`, `v_d` the target and
//! its velocity from the via-point spline:
//!
//! ```text
//! F     = K (x_d - x) + B (v_d - v)          (DampingMode::TrackVelocity, the default)
//! F     = K (x_d - x) - B v                  (DampingMode::Absolute, the paper's spring-damper)
//! tau_a = J^T F + N (K_p (q_p - q) - D_p qdot),   N = I - J^T (J J^T + l^2 I)^-1 J
//! ```
//!
//! `J` is the 3 x 7 hand Jacobian over the arm's own joints (shoulder 3, elbow, wrist 3), `N`
//! the static null-space projector of the hand task (damped by `l` = [`NULL_SPACE_DAMPING_M`]
//! so it stays finite at the workspace boundary), and `q_p` the arm posture: upper arm
//! perpendicular to the body and parallel to the shoulder line (abduction 90 deg), as
//! Jenkins, Matarić and Weber (2000, Sec. 5.5) hold it, elbow at 90 deg, wrist neutral. The
//! posture thus resolves the arm's redundancy without pulling the hand off its target.
//! The absolute damping lags the target by about `B |v| / K`.
//!
//! Waist and neck get `K (0 - q) - D qdot` towards upright. Gravity compensation adds
//! `-G(q)`, the negated generalized gravity force, to every joint. The total is clipped to
//! each joint's torque limit times [`Gains::torque_limit_scale`]. Passive joint damping is not
//! part of this law: the simulator applies it implicitly (see [`Gains::joint_damping`]).

use super::model::{ARM_BASE, ARM_DOF, NECK_BASE, N_DOF, WAIST_BASE};
use crate::{Error, Result};

/// Damping of the null-space projector's inverse, metres.
pub const NULL_SPACE_DAMPING_M: f64 = 0.02;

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

/// One hand's state and target, robot frame.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct HandInput {
    /// Hand point, metres.
    pub position: [f64; 3],
    /// Hand point velocity, m/s.
    pub velocity: [f64; 3],
    /// Target, metres.
    pub target: [f64; 3],
    /// Target velocity, m/s.
    pub target_velocity: [f64; 3],
    /// Hand Jacobian over the arm's seven joints, rows x, y, z (m/rad).
    pub jacobian: [[f64; ARM_DOF]; 3],
}

/// Everything the law reads.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControlInput<'a> {
    /// Joint angles, radians.
    pub q: &'a [f64; N_DOF],
    /// Joint velocities, rad/s.
    pub qd: &'a [f64; N_DOF],
    /// Generalized gravity forces `G(q)`, N·m (the law adds `-G`).
    pub gravity: &'a [f64; N_DOF],
    /// Torque limits, N·m (before [`Gains::torque_limit_scale`]).
    pub torque_limits: &'a [f64; N_DOF],
    /// Left and right hands.
    pub hands: [HandInput; 2],
}

/// What the law produced.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControlOutput {
    /// Joint torques after clipping, N·m.
    pub torques: [f64; N_DOF],
    /// The Cartesian force on each hand, N.
    pub hand_forces: [[f64; 3]; 2],
    /// Bit j set when joint j's torque was clipped.
    pub clipped: u32,
}

fn inverse3(a: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let c00 = a[1][1] * a[2][2] - a[1][2] * a[2][1];
    let c01 = a[1][2] * a[2][0] - a[1][0] * a[2][2];
    let c02 = a[1][0] * a[2][1] - a[1][1] * a[2][0];
    let det = a[0][0] * c00 + a[0][1] * c01 + a[0][2] * c02;
    let inv_det = 1.0 / det;
    [
        [
            c00 * inv_det,
            (a[0][2] * a[2][1] - a[0][1] * a[2][2]) * inv_det,
            (a[0][1] * a[1][2] - a[0][2] * a[1][1]) * inv_det,
        ],
        [
            c01 * inv_det,
            (a[0][0] * a[2][2] - a[0][2] * a[2][0]) * inv_det,
            (a[0][2] * a[1][0] - a[0][0] * a[1][2]) * inv_det,
        ],
        [
            c02 * inv_det,
            (a[0][1] * a[2][0] - a[0][0] * a[2][1]) * inv_det,
            (a[0][0] * a[1][1] - a[0][1] * a[1][0]) * inv_det,
        ],
    ]
}

/// `tau - J^T (J J^T + l^2 I)^-1 J tau`: the part of `tau` that does not act on the hand.
fn project_null_space(jac: &[[f64; ARM_DOF]; 3], tau: &mut [f64; ARM_DOF]) {
    let mut jjt = [[0.0; 3]; 3];
    for r in 0..3 {
        for c in 0..3 {
            jjt[r][c] = (0..ARM_DOF).map(|k| jac[r][k] * jac[c][k]).sum();
        }
        jjt[r][r] += NULL_SPACE_DAMPING_M * NULL_SPACE_DAMPING_M;
    }
    let inv = inverse3(&jjt);
    let jt: [f64; 3] = std::array::from_fn(|r| (0..ARM_DOF).map(|k| jac[r][k] * tau[k]).sum());
    let y: [f64; 3] = std::array::from_fn(|r| (0..3).map(|c| inv[r][c] * jt[c]).sum());
    for (k, t) in tau.iter_mut().enumerate() {
        *t -= (0..3).map(|r| jac[r][k] * y[r]).sum::<f64>();
    }
}

/// The control law (see the module docs).
#[must_use]
pub fn control(gains: &Gains, input: &ControlInput<'_>) -> ControlOutput {
    let (q, qd) = (input.q, input.qd);
    let mut tau = [0.0; N_DOF];
    let mut hand_forces = [[0.0; 3]; 2];
    for (side, hand) in input.hands.iter().enumerate() {
        let mut force = [0.0; 3];
        for (r, f) in force.iter_mut().enumerate() {
            let spring = gains.hand_stiffness * (hand.target[r] - hand.position[r]);
            let damper = match gains.damping_mode {
                DampingMode::TrackVelocity => hand.target_velocity[r] - hand.velocity[r],
                DampingMode::Absolute => -hand.velocity[r],
            };
            *f = spring + gains.hand_damping * damper;
        }
        hand_forces[side] = force;
        let base = ARM_BASE[side];
        let mut posture = [0.0; ARM_DOF];
        for (k, p) in posture.iter_mut().enumerate() {
            let (stiff, damp) = if k < 4 {
                (gains.shoulder_stiffness, gains.shoulder_damping)
            } else {
                (gains.wrist_stiffness, gains.wrist_damping)
            };
            *p = stiff * (gains.arm_posture[k] - q[base + k]) - damp * qd[base + k];
        }
        project_null_space(&hand.jacobian, &mut posture);
        for k in 0..ARM_DOF {
            let task: f64 = (0..3).map(|r| hand.jacobian[r][k] * force[r]).sum();
            tau[base + k] = task + posture[k];
        }
    }
    for (base, stiff, damp) in [
        (WAIST_BASE, gains.waist_stiffness, gains.waist_damping),
        (NECK_BASE, gains.neck_stiffness, gains.neck_damping),
    ] {
        for j in base..base + 3 {
            tau[j] = -stiff * q[j] - damp * qd[j];
        }
    }
    if gains.gravity_compensation {
        for (t, g) in tau.iter_mut().zip(input.gravity) {
            *t -= g;
        }
    }
    let mut clipped = 0_u32;
    for (j, t) in tau.iter_mut().enumerate() {
        let limit = input.torque_limits[j] * gains.torque_limit_scale;
        if t.abs() > limit {
            *t = t.clamp(-limit, limit);
            clipped |= 1 << j;
        }
    }
    ControlOutput {
        torques: tau,
        hand_forces,
        clipped,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn jac() -> [[f64; ARM_DOF]; 3] {
        [
            [0.1, -0.3, 0.2, 0.05, 0.0, 0.01, 0.02],
            [0.4, 0.1, -0.2, 0.3, 0.01, 0.0, 0.03],
            [-0.2, 0.25, 0.1, -0.1, 0.0, 0.02, 0.0],
        ]
    }

    fn input<'a>(
        q: &'a [f64; N_DOF],
        qd: &'a [f64; N_DOF],
        g: &'a [f64; N_DOF],
        lim: &'a [f64; N_DOF],
    ) -> ControlInput<'a> {
        let hand = HandInput {
            position: [0.3, 0.2, 0.1],
            velocity: [0.1, -0.2, 0.3],
            target: [0.35, 0.15, 0.12],
            target_velocity: [0.0, 0.1, 0.0],
            jacobian: jac(),
        };
        ControlInput {
            q,
            qd,
            gravity: g,
            torque_limits: lim,
            hands: [hand, hand],
        }
    }

    #[test]
    #[allow(clippy::float_cmp)] // exactly zero is the claim
    fn zero_gains_give_zero_torque() {
        let q = [0.3; N_DOF];
        let qd = [0.5; N_DOF];
        let g = [2.0; N_DOF];
        let lim = [100.0; N_DOF];
        let out = control(&Gains::zero(), &input(&q, &qd, &g, &lim));
        assert_eq!(out.torques, [0.0; N_DOF]);
    }

    #[test]
    fn hand_task_is_jt_f_and_posture_does_not_move_the_hand() {
        let q = [0.1; N_DOF];
        let qd = [0.0; N_DOF];
        let g = [0.0; N_DOF];
        let lim = [1e9; N_DOF];
        let gains = Gains::builder()
            .shoulder_stiffness(0.0)
            .wrist_stiffness(0.0)
            .build()
            .unwrap();
        let inp = input(&q, &qd, &g, &lim);
        let out = control(&gains, &inp);
        let f = out.hand_forces[0];
        for k in 0..ARM_DOF {
            let jtf: f64 = (0..3).map(|r| jac()[r][k] * f[r]).sum();
            assert_relative_eq!(out.torques[ARM_BASE[0] + k], jtf, epsilon = 1e-12);
        }
        // The projected torque does (almost) nothing along the task: J N tau is small
        // next to J tau, the residue coming from the projector's damping.
        let tau0 = [1.0, -2.0, 0.5, 3.0, 0.1, -0.2, 0.3];
        let mut tau = tau0;
        project_null_space(&jac(), &mut tau);
        let along = |t: &[f64; ARM_DOF]| -> f64 {
            (0..3)
                .map(|r| {
                    (0..ARM_DOF)
                        .map(|k| jac()[r][k] * t[k])
                        .sum::<f64>()
                        .powi(2)
                })
                .sum::<f64>()
                .sqrt()
        };
        assert!(
            along(&tau) < 0.05 * along(&tau0),
            "{} vs {}",
            along(&tau),
            along(&tau0)
        );
    }

    #[test]
    fn absolute_damping_ignores_target_velocity() {
        let q = [0.0; N_DOF];
        let qd = [0.0; N_DOF];
        let g = [0.0; N_DOF];
        let lim = [1e9; N_DOF];
        let gains = Gains::builder()
            .damping_mode(DampingMode::Absolute)
            .build()
            .unwrap();
        let out = control(&gains, &input(&q, &qd, &g, &lim));
        let k = gains.hand_stiffness();
        let b = gains.hand_damping();
        assert_relative_eq!(
            out.hand_forces[0][1],
            k * (0.15 - 0.2) - b * (-0.2),
            epsilon = 1e-9
        );
    }

    #[test]
    fn gravity_compensation_and_clipping() {
        let q = [0.0; N_DOF];
        let qd = [0.0; N_DOF];
        let mut g = [0.0; N_DOF];
        g[1] = -30.0;
        g[4] = 50.0;
        let mut lim = [1e9; N_DOF];
        lim[4] = 20.0;
        let gains = Gains::builder()
            .hand_stiffness(0.0)
            .hand_damping(0.0)
            .build()
            .unwrap();
        let out = control(&gains, &input(&q, &qd, &g, &lim));
        assert_relative_eq!(out.torques[1], 30.0, epsilon = 1e-12);
        assert_relative_eq!(out.torques[4], -20.0, epsilon = 1e-12);
        assert_eq!(out.clipped, 1 << 4);
    }

    #[test]
    fn builder_rejects_bad_values() {
        assert!(Gains::builder().hand_stiffness(-1.0).build().is_err());
        assert!(Gains::builder().neck_damping(f64::NAN).build().is_err());
        assert!(Gains::builder().torque_limit_scale(0.0).build().is_err());
        assert!(Gains::builder().build().is_ok());
    }
}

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
//! The absolute damping lags the target by about `B |v| / K`. Where a hand carries its own
//! posture ([`HandInput::posture`]: the performer's arm pose, solved per frame so that the
//! hand is on its target and the upper arm points at the performer's elbow), `q_p` is that
//! instead.
//!
//! Waist and neck get `K (0 - q) - D qdot` towards upright. Gravity compensation adds
//! `-G(q)`, the negated generalized gravity force, to every joint. The total is clipped to
//! each joint's torque limit times [`Gains::torque_limit_scale`]. Passive joint damping is not
//! part of this law: the simulator applies it implicitly (see [`Gains::joint_damping`]).

pub use super::gains::{DampingMode, Gains, GainsBuilder, PAPER_ARM_POSTURE};
use super::model::{ARM_BASE, ARM_DOF, NECK_BASE, N_DOF, WAIST_BASE};

/// Damping of the null-space projector's inverse, metres.
pub const NULL_SPACE_DAMPING_M: f64 = 0.02;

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
    /// The arm posture to hold in the null space at this step, radians, arm joint order;
    /// `None`: [`Gains::arm_posture`].
    pub posture: Option<[f64; ARM_DOF]>,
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
            let spring = gains.hand_stiffness() * (hand.target[r] - hand.position[r]);
            let damper = match gains.damping_mode() {
                DampingMode::TrackVelocity => hand.target_velocity[r] - hand.velocity[r],
                DampingMode::Absolute => -hand.velocity[r],
            };
            *f = spring + gains.hand_damping() * damper;
        }
        hand_forces[side] = force;
        let base = ARM_BASE[side];
        let reference = hand.posture.unwrap_or_else(|| gains.arm_posture());
        let mut posture = [0.0; ARM_DOF];
        for (k, p) in posture.iter_mut().enumerate() {
            let (stiff, damp) = if k < 4 {
                (gains.shoulder_stiffness(), gains.shoulder_damping())
            } else {
                (gains.wrist_stiffness(), gains.wrist_damping())
            };
            *p = stiff * (reference[k] - q[base + k]) - damp * qd[base + k];
        }
        project_null_space(&hand.jacobian, &mut posture);
        for k in 0..ARM_DOF {
            let task: f64 = (0..3).map(|r| hand.jacobian[r][k] * force[r]).sum();
            tau[base + k] = task + posture[k];
        }
    }
    for (base, stiff, damp) in [
        (WAIST_BASE, gains.waist_stiffness(), gains.waist_damping()),
        (NECK_BASE, gains.neck_stiffness(), gains.neck_damping()),
    ] {
        for j in base..base + 3 {
            tau[j] = -stiff * q[j] - damp * qd[j];
        }
    }
    if gains.gravity_compensation() {
        for (t, g) in tau.iter_mut().zip(input.gravity) {
            *t -= g;
        }
    }
    let mut clipped = 0_u32;
    for (j, t) in tau.iter_mut().enumerate() {
        let limit = input.torque_limits[j] * gains.torque_limit_scale();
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
            posture: None,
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
    fn a_hand_posture_replaces_the_gains_posture_for_its_arm_only() {
        let q = [0.1; N_DOF];
        let qd = [0.0; N_DOF];
        let g = [0.0; N_DOF];
        let lim = [1e9; N_DOF];
        let own = [0.4, 0.3, -0.2, 1.0, 0.1, 0.0, -0.1];
        let gains = Gains::default();
        let mut inp = input(&q, &qd, &g, &lim);
        inp.hands[0].posture = Some(own);
        let out = control(&gains, &inp).torques;
        let held = control(
            &gains
                .clone()
                .into_builder()
                .arm_posture(own)
                .build()
                .unwrap(),
            &input(&q, &qd, &g, &lim),
        )
        .torques;
        let paper = control(&gains, &input(&q, &qd, &g, &lim)).torques;
        for k in 0..ARM_DOF {
            assert_relative_eq!(out[ARM_BASE[0] + k], held[ARM_BASE[0] + k], epsilon = 1e-12);
            assert_relative_eq!(
                out[ARM_BASE[1] + k],
                paper[ARM_BASE[1] + k],
                epsilon = 1e-12
            );
        }
        assert!((0..ARM_DOF).any(|k| (out[ARM_BASE[0] + k] - paper[ARM_BASE[0] + k]).abs() > 1e-3));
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

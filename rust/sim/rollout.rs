//! Rollouts: a via-point trajectory run through the controlled torso, in chunks, with the
//! outputs recorded at a chosen decimation.

use nalgebra::Vector3;
use ndarray::{Array1, Array2};

use super::targets::ViaPlan;
use super::{TorsoSim, N_DOF};
use crate::{Error, Result};

/// The most rows a rollout records (about 6 GB of outputs); ask for fewer with [`Record`].
pub const MAX_RECORDED_ROWS: usize = 10_000_000;

/// Which steps a rollout records.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Record {
    /// Every physics step.
    EveryStep,
    /// The first step at or after each via-point frame time (the tracking rate).
    #[default]
    EveryFrame,
    /// Every n-th step (n >= 1).
    EveryNSteps(usize),
    /// Nothing per step; only the summary figures.
    Nothing,
}

/// Options of a rollout. Defaults: record every frame, RMS over the whole run, start with
/// the hands at the first via-points, run until the last frame.
#[derive(Debug, Clone, PartialEq)]
pub struct RolloutOptions {
    record: Record,
    rms_after_s: f64,
    start_at_first_target: bool,
    duration_s: Option<f64>,
    start_frame: usize,
}

impl Default for RolloutOptions {
    fn default() -> Self {
        Self {
            record: Record::EveryFrame,
            rms_after_s: 0.0,
            start_at_first_target: true,
            duration_s: None,
            start_frame: 0,
        }
    }
}

impl RolloutOptions {
    /// What to record.
    #[must_use]
    pub fn record(mut self, record: Record) -> Self {
        self.record = record;
        self
    }

    /// Tracking RMS counts only steps at or after this time, seconds.
    #[must_use]
    pub fn rms_after_s(mut self, t: f64) -> Self {
        self.rms_after_s = t;
        self
    }

    /// Whether to start with each hand at its first via-point (by inverse kinematics).
    #[must_use]
    pub fn start_at_first_target(mut self, on: bool) -> Self {
        self.start_at_first_target = on;
        self
    }

    /// The via-point frame whose time the rollout starts at (default 0). The frames before it
    /// are not simulated; they only shape the spline into it, so that a rollout of the next
    /// frames of a stream goes on from the last one's targets and speeds.
    #[must_use]
    pub fn start_frame(mut self, frame: usize) -> Self {
        self.start_frame = frame;
        self
    }

    /// Simulated duration from the start frame, seconds (default: until the last via-point
    /// frame).
    #[must_use]
    pub fn duration_s(mut self, t: f64) -> Self {
        self.duration_s = Some(t);
        self
    }

    /// `Ok` if a rollout can take these options (the duration is checked against the
    /// via-points when the rollout begins).
    pub(crate) fn check(&self) -> Result<()> {
        if !self.rms_after_s.is_finite() {
            return Err(Error::InvalidParameter {
                name: "rms_after_s",
                expected: "a finite time in seconds",
                got: self.rms_after_s,
            });
        }
        if self.record == Record::EveryNSteps(0) {
            return Err(Error::InvalidParameter {
                name: "record",
                expected: "every n >= 1 steps",
                got: 0.0,
            });
        }
        Ok(())
    }

    pub(crate) fn start_at_first_target_enabled(&self) -> bool {
        self.start_at_first_target
    }

    pub(crate) fn first_frame(&self) -> usize {
        self.start_frame
    }
}

/// The outputs of a rollout. Per-step arrays have one row per recorded step.
#[derive(Debug, Clone, PartialEq)]
pub struct Rollout {
    /// Time of each recorded row, seconds from the rollout's start, `(n,)`.
    pub times_s: Array1<f64>,
    /// Joint angles, radians, `(n, 20)`.
    pub joint_angles: Array2<f64>,
    /// Joint velocities, rad/s, `(n, 20)`.
    pub joint_velocities: Array2<f64>,
    /// Left and right hand points, metres, `(n, 3)` each.
    pub hand_positions: [Array2<f64>; 2],
    /// Left and right targets (spline, saturated), metres, `(n, 3)` each.
    pub targets: [Array2<f64>; 2],
    /// Active joint torques applied from each recorded row's time, N·m, `(n, 20)`.
    pub torques: Array2<f64>,
    /// RMS distance hand to target over every step from `rms_after_s`, metres, per arm.
    pub tracking_rms_m: [f64; 2],
    /// Via-point frames moved to the workspace boundary, per arm.
    pub unreachable_frames: [usize; 2],
    /// The largest distance a via-point was moved to the workspace boundary, metres, per arm.
    pub max_saturation_m: [f64; 2],
    /// Via-point frames that were gaps (non-finite), per arm.
    pub gap_frames: [usize; 2],
    /// Largest |torque| per joint over every step, N·m.
    pub max_abs_torque_nm: [f64; N_DOF],
    /// Steps in which at least one torque was clipped to its limit.
    pub clipped_steps: usize,
    /// Physics steps run.
    pub n_steps: usize,
}

/// A rollout in progress; see [`TorsoSim::begin_rollout`] and [`TorsoSim::advance`].
#[derive(Debug, Clone)]
pub struct RolloutRun {
    plan: ViaPlan,
    dt_s: f64,
    t0_s: f64,
    n_steps: usize,
    step: usize,
    record: Record,
    rms_after_s: f64,
    next_frame: usize,
    times: Vec<f64>,
    q: Vec<f64>,
    qd: Vec<f64>,
    hands: [Vec<f64>; 2],
    goals: [Vec<f64>; 2],
    torques: Vec<f64>,
    sq_err: [f64; 2],
    n_err: usize,
    max_torque: [f64; N_DOF],
    clipped_steps: usize,
}

impl RolloutRun {
    pub(crate) fn new(plan: ViaPlan, dt_s: f64, options: &RolloutOptions) -> Result<Self> {
        if options.start_frame >= plan.n_frames() {
            return Err(Error::InvalidParameter {
                name: "start_frame",
                expected: "a frame of the via-points",
                got: options.start_frame as f64,
            });
        }
        let t0_s = options.start_frame as f64 / plan.fps();
        let duration = options
            .duration_s
            .unwrap_or_else(|| plan.duration_s() - t0_s);
        if !(duration.is_finite() && duration >= 0.0) {
            return Err(Error::InvalidParameter {
                name: "duration_s",
                expected: "a finite duration >= 0 s",
                got: duration,
            });
        }
        options.check()?;
        // Bounded: duration is finite and dt >= 1e-9 would still fit; cap at 2^40 steps.
        let steps = (duration / dt_s - 1e-9).ceil().max(0.0);
        if steps > 2_f64.powi(40) {
            return Err(Error::InvalidParameter {
                name: "duration_s",
                expected: "at most 2^40 physics steps",
                got: duration,
            });
        }
        // The value is a non-negative integer below 2^40.
        #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
        let n_steps = steps as usize;
        let rows = match options.record {
            Record::EveryStep => n_steps,
            Record::EveryNSteps(n) => n_steps / n.max(1) + 1,
            Record::EveryFrame => {
                // Bounded by the steps too: at most one row per step.
                let frames = (duration * plan.fps()).min(2_f64.powi(40));
                #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
                let frames = frames as usize + 1;
                frames.min(n_steps)
            }
            Record::Nothing => 0,
        };
        if rows > MAX_RECORDED_ROWS {
            return Err(Error::InvalidParameter {
                name: "record",
                expected: "at most 10^7 recorded rows (record less often)",
                got: rows as f64,
            });
        }
        Ok(Self {
            plan,
            dt_s,
            t0_s,
            n_steps,
            step: 0,
            record: options.record,
            rms_after_s: options.rms_after_s,
            next_frame: options.start_frame,
            times: Vec::new(),
            q: Vec::new(),
            qd: Vec::new(),
            hands: [Vec::new(), Vec::new()],
            goals: [Vec::new(), Vec::new()],
            torques: Vec::new(),
            sq_err: [0.0; 2],
            n_err: 0,
            max_torque: [0.0; N_DOF],
            clipped_steps: 0,
        })
    }

    /// The cleaned via-points.
    #[must_use]
    pub fn plan(&self) -> &ViaPlan {
        &self.plan
    }

    /// Steps done so far.
    #[must_use]
    pub fn steps_done(&self) -> usize {
        self.step
    }

    /// Steps in the whole rollout.
    #[must_use]
    pub fn n_steps(&self) -> usize {
        self.n_steps
    }

    fn wants_record(&mut self, t: f64) -> bool {
        match self.record {
            Record::EveryStep => true,
            Record::EveryNSteps(n) => self.step % n == 0,
            Record::Nothing => false,
            Record::EveryFrame => {
                // Frame k is due at k / fps; record the first step at or after it.
                let fps = self.plan.fps();
                let now = t + 1e-9 * self.dt_s;
                if now >= self.next_frame as f64 / fps {
                    // The next frame due after this step; t and fps are finite and
                    // positive, and t * fps is far below 2^52 for any accepted rollout.
                    #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
                    let next = (now * fps).floor() as usize + 1;
                    self.next_frame = next.max(self.next_frame + 1);
                    true
                } else {
                    false
                }
            }
        }
    }

    pub(crate) fn advance(&mut self, sim: &mut TorsoSim, max_steps: usize) -> Result<bool> {
        let end = self.n_steps.min(self.step.saturating_add(max_steps));
        while self.step < end {
            let t = self.t0_s + self.step as f64 * self.dt_s;
            let mut goal = [Vector3::zeros(); 2];
            let mut goal_v = [Vector3::zeros(); 2];
            for side in 0..2 {
                (goal[side], goal_v[side]) = self.plan.sample(side, t);
            }
            let record = self.wants_record(t);
            let before = record.then(|| sim.physics.state());
            let postures = [0, 1].map(|side| self.plan.posture(side, t));
            let report = sim.control_step(&goal, &goal_v, &postures)?;
            if t - self.t0_s >= self.rms_after_s {
                for ((sq, hand), g) in self.sq_err.iter_mut().zip(&report.hands).zip(&goal) {
                    *sq += (hand - g).norm_squared();
                }
                self.n_err += 1;
            }
            for (m, t) in self.max_torque.iter_mut().zip(&sim.torques) {
                *m = m.max(t.abs());
            }
            self.clipped_steps += usize::from(report.clipped);
            if let Some((q, qd)) = before {
                self.times.push(t);
                self.q.extend_from_slice(&q);
                self.qd.extend_from_slice(&qd);
                self.torques.extend_from_slice(&sim.torques);
                for ((buf, hand), (goals, g)) in self
                    .hands
                    .iter_mut()
                    .zip(&report.hands)
                    .zip(self.goals.iter_mut().zip(&goal))
                {
                    buf.extend_from_slice(hand.as_slice());
                    goals.extend_from_slice(g.as_slice());
                }
            }
            self.step += 1;
        }
        Ok(self.step >= self.n_steps)
    }

    /// The outputs (complete if [`TorsoSim::advance`] returned `true`, else up to now).
    #[must_use]
    pub fn finish(self) -> Rollout {
        let n = self.times.len();
        let table = |data: Vec<f64>, cols: usize| {
            Array2::from_shape_vec((n, cols), data).unwrap_or_else(|_| Array2::zeros((0, cols)))
        };
        let [hl, hr] = self.hands;
        let [gl, gr] = self.goals;
        let rms = self.sq_err.map(|s| {
            if self.n_err > 0 {
                (s / self.n_err as f64).sqrt()
            } else {
                0.0
            }
        });
        Rollout {
            times_s: Array1::from_vec(self.times),
            joint_angles: table(self.q, N_DOF),
            joint_velocities: table(self.qd, N_DOF),
            hand_positions: [table(hl, 3), table(hr, 3)],
            targets: [table(gl, 3), table(gr, 3)],
            torques: table(self.torques, N_DOF),
            tracking_rms_m: rms,
            unreachable_frames: self.plan.unreachable_frames(),
            max_saturation_m: self.plan.max_saturation_m(),
            gap_frames: self.plan.gap_frames(),
            max_abs_torque_nm: self.max_torque,
            clipped_steps: self.clipped_steps,
            n_steps: self.step,
        }
    }
}

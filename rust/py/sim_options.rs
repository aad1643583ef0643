//! The typed options of the torso's binding: `Gains` (wraps `sim::Gains`) and
//! `RolloutOptions` (a rollout's rates and recording), each validated once, when it is
//! built, with the error naming the parameter. `TorsoSim.set_gains` and `TorsoSim.rollout`
//! take them as they are.

use pyo3::prelude::*;

use super::errors::{to_pyerr, ParameterError};
use crate::sim::{check_dt, targets::check_fps, DampingMode, Gains, Record, RolloutOptions};

/// The measured defaults, the source of every default below.
fn measured() -> Gains {
    Gains::default()
}

/// `Gains(*, hand_stiffness=..., ..., damping_mode="track_velocity",
/// gravity_compensation=True)`: controller gains in SI units, each keyword defaulting to the
/// measured default; read back through the properties of the same names.
#[pyclass(name = "Gains", module = "primimit._core", frozen)]
pub(crate) struct PyGains {
    pub(crate) gains: Gains,
}

#[pymethods]
impl PyGains {
    #[new]
    #[pyo3(signature = (
        *,
        hand_stiffness = measured().hand_stiffness(),
        hand_damping = measured().hand_damping(),
        shoulder_stiffness = measured().shoulder_stiffness(),
        shoulder_damping = measured().shoulder_damping(),
        wrist_stiffness = measured().wrist_stiffness(),
        wrist_damping = measured().wrist_damping(),
        waist_stiffness = measured().waist_stiffness(),
        waist_damping = measured().waist_damping(),
        neck_stiffness = measured().neck_stiffness(),
        neck_damping = measured().neck_damping(),
        joint_damping = measured().joint_damping(),
        torque_limit_scale = measured().torque_limit_scale(),
        max_target_speed = measured().max_target_speed(),
        damping_mode = "track_velocity",
        gravity_compensation = measured().gravity_compensation(),
    ))]
    #[allow(clippy::too_many_arguments)] // one keyword per field of the gains
    fn new(
        hand_stiffness: f64,
        hand_damping: f64,
        shoulder_stiffness: f64,
        shoulder_damping: f64,
        wrist_stiffness: f64,
        wrist_damping: f64,
        waist_stiffness: f64,
        waist_damping: f64,
        neck_stiffness: f64,
        neck_damping: f64,
        joint_damping: f64,
        torque_limit_scale: f64,
        max_target_speed: f64,
        damping_mode: &str,
        gravity_compensation: bool,
    ) -> PyResult<Self> {
        let mode = match damping_mode {
            "track_velocity" => DampingMode::TrackVelocity,
            "absolute" => DampingMode::Absolute,
            other => {
                return Err(ParameterError::new_err(format!(
                    "damping_mode: expected 'track_velocity' or 'absolute', got {other:?}"
                )))
            }
        };
        let gains = Gains::builder()
            .hand_stiffness(hand_stiffness)
            .hand_damping(hand_damping)
            .shoulder_stiffness(shoulder_stiffness)
            .shoulder_damping(shoulder_damping)
            .wrist_stiffness(wrist_stiffness)
            .wrist_damping(wrist_damping)
            .waist_stiffness(waist_stiffness)
            .waist_damping(waist_damping)
            .neck_stiffness(neck_stiffness)
            .neck_damping(neck_damping)
            .joint_damping(joint_damping)
            .torque_limit_scale(torque_limit_scale)
            .max_target_speed(max_target_speed)
            .damping_mode(mode)
            .gravity_compensation(gravity_compensation)
            .build()
            .map_err(to_pyerr)?;
        Ok(Self { gains })
    }

    #[getter]
    fn hand_stiffness(&self) -> f64 {
        self.gains.hand_stiffness()
    }

    #[getter]
    fn hand_damping(&self) -> f64 {
        self.gains.hand_damping()
    }

    #[getter]
    fn shoulder_stiffness(&self) -> f64 {
        self.gains.shoulder_stiffness()
    }

    #[getter]
    fn shoulder_damping(&self) -> f64 {
        self.gains.shoulder_damping()
    }

    #[getter]
    fn wrist_stiffness(&self) -> f64 {
        self.gains.wrist_stiffness()
    }

    #[getter]
    fn wrist_damping(&self) -> f64 {
        self.gains.wrist_damping()
    }

    #[getter]
    fn waist_stiffness(&self) -> f64 {
        self.gains.waist_stiffness()
    }

    #[getter]
    fn waist_damping(&self) -> f64 {
        self.gains.waist_damping()
    }

    #[getter]
    fn neck_stiffness(&self) -> f64 {
        self.gains.neck_stiffness()
    }

    #[getter]
    fn neck_damping(&self) -> f64 {
        self.gains.neck_damping()
    }

    #[getter]
    fn joint_damping(&self) -> f64 {
        self.gains.joint_damping()
    }

    #[getter]
    fn torque_limit_scale(&self) -> f64 {
        self.gains.torque_limit_scale()
    }

    #[getter]
    fn max_target_speed(&self) -> f64 {
        self.gains.max_target_speed()
    }

    #[getter]
    fn damping_mode(&self) -> &'static str {
        match self.gains.damping_mode() {
            DampingMode::TrackVelocity => "track_velocity",
            DampingMode::Absolute => "absolute",
        }
    }

    #[getter]
    fn gravity_compensation(&self) -> bool {
        self.gains.gravity_compensation()
    }
}

/// `RolloutOptions(*, fps, dt_s, record="frame", every=1, rms_after_s=0.0,
/// start_at_first_target=True, start_frame=0, frames=None)`: the via-points'
/// rate (frames per second), the physics step (seconds), which steps to record (`"step"`,
/// `"frame"`, `"none"`, or `"every"` n-th step with `every` = n) and when the tracking RMS
/// starts (seconds). The rollout lasts one frame period per via-point. With
/// `start_at_first_target` (the default) the arms start at the first via-points, at rest;
/// without it they go on from the simulator's current state, at its speed. `start_frame` and
/// `frames` simulate only those frames (default: all); the via-points around them shape the
/// spline, so that a stream's next frames go on from the last rollout's targets.
#[pyclass(name = "RolloutOptions", module = "primimit._core", frozen)]
pub(crate) struct PyRolloutOptions {
    pub(crate) fps: f64,
    pub(crate) dt_s: f64,
    record: &'static str,
    pub(crate) start_frame: usize,
    pub(crate) frames: Option<usize>,
    pub(crate) options: RolloutOptions,
}

#[pymethods]
impl PyRolloutOptions {
    #[new]
    #[pyo3(signature = (
        *,
        fps,
        dt_s,
        record = "frame",
        every = 1,
        rms_after_s = 0.0,
        start_at_first_target = true,
        start_frame = 0,
        frames = None,
    ))]
    #[allow(clippy::too_many_arguments)] // keyword-only, one per option
    fn new(
        fps: f64,
        dt_s: f64,
        record: &str,
        every: usize,
        rms_after_s: f64,
        start_at_first_target: bool,
        start_frame: usize,
        frames: Option<usize>,
    ) -> PyResult<Self> {
        let (name, kind) = match record {
            "step" => ("step", Record::EveryStep),
            "frame" => ("frame", Record::EveryFrame),
            "none" => ("none", Record::Nothing),
            "every" if every >= 1 => ("every", Record::EveryNSteps(every)),
            "every" => {
                return Err(ParameterError::new_err(format!(
                    "every: expected a step count >= 1 with record='every', got {every}"
                )))
            }
            other => {
                return Err(ParameterError::new_err(format!(
                    "record: expected 'step', 'frame', 'none' or 'every', got {other:?}"
                )))
            }
        };
        check_fps(fps).map_err(to_pyerr)?;
        check_dt(dt_s).map_err(to_pyerr)?;
        let options = RolloutOptions::default()
            .record(kind)
            .rms_after_s(rms_after_s)
            .start_at_first_target(start_at_first_target)
            .start_frame(start_frame);
        options.check().map_err(to_pyerr)?;
        Ok(Self {
            fps,
            dt_s,
            record: name,
            start_frame,
            frames,
            options,
        })
    }

    #[getter]
    fn fps(&self) -> f64 {
        self.fps
    }

    #[getter]
    fn dt_s(&self) -> f64 {
        self.dt_s
    }

    #[getter]
    fn record(&self) -> &'static str {
        self.record
    }
}

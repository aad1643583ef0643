//! `TorsoSim`: the binding of `sim::TorsoSim`. State is copied out (never a view of memory
//! the simulator mutates); rollouts run with the GIL released, in chunks, checking for
//! Ctrl-C between chunks. Gains and rollout options arrive as the validated values of
//! `sim_options.rs`.

use numpy::{IntoPyArray, PyArray1, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use super::errors::{to_pyerr, ParameterError};
use super::sim_options::{PyGains, PyRolloutOptions};
use crate::sim::{Body, Engine, Rollout, State, Targets, TorsoConfig, TorsoSim, N_DOF};

/// Physics steps per chunk of a rollout between Ctrl-C checks (~0.1 s of work).
const CHUNK_STEPS: usize = 1000;

#[pyclass(name = "TorsoSim", module = "primimit._core")]
pub(crate) struct PyTorsoSim {
    sim: TorsoSim,
}

fn state_dict<'py>(py: Python<'py>, s: &State) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("time_s", s.time_s)?;
    d.set_item("joint_angles", s.joint_angles.to_vec().into_pyarray(py))?;
    d.set_item(
        "joint_velocities",
        s.joint_velocities.to_vec().into_pyarray(py),
    )?;
    d.set_item("hand_left", s.hand_positions[0].to_vec().into_pyarray(py))?;
    d.set_item("hand_right", s.hand_positions[1].to_vec().into_pyarray(py))?;
    d.set_item(
        "hand_velocity_left",
        s.hand_velocities[0].to_vec().into_pyarray(py),
    )?;
    d.set_item(
        "hand_velocity_right",
        s.hand_velocities[1].to_vec().into_pyarray(py),
    )?;
    d.set_item("torques", s.torques.to_vec().into_pyarray(py))?;
    Ok(d)
}

#[pymethods]
impl PyTorsoSim {
    #[new]
    #[pyo3(signature = (stature_m, mass_kg, gravity, engine))]
    fn new(stature_m: f64, mass_kg: f64, gravity: bool, engine: &str) -> PyResult<Self> {
        let body = Body::new(stature_m, mass_kg).map_err(to_pyerr)?;
        let engine = Engine::from_name(engine).ok_or_else(|| {
            ParameterError::new_err(format!(
                "engine must be 'rapier' or 'articulated', got {engine:?}"
            ))
        })?;
        let config = TorsoConfig::default()
            .body(body)
            .gravity(gravity)
            .engine(engine);
        Ok(Self {
            sim: TorsoSim::new(&config).map_err(to_pyerr)?,
        })
    }

    fn engine(&self) -> &'static str {
        self.sim.engine().name()
    }

    fn joint_names(&self) -> Vec<&'static str> {
        self.sim.joint_names().to_vec()
    }

    fn shoulder_positions(&self) -> Vec<Vec<f64>> {
        self.sim
            .shoulder_positions()
            .iter()
            .map(|p| p.to_vec())
            .collect()
    }

    /// Per joint: name, parent index (-1 for the pelvis), offset in the parent's frame and
    /// rotation axis (metres, unit vector), and the child link's centre of mass; plus the
    /// hand points (in the hand links' frames) for the two arms.
    fn skeleton<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let model = self.sim.model();
        let joints = pyo3::types::PyList::empty(py);
        for joint in model.joints() {
            let d = PyDict::new(py);
            d.set_item("name", joint.name)?;
            d.set_item(
                "parent",
                joint.parent.map_or(-1, |p| i64::try_from(p).unwrap_or(-1)),
            )?;
            d.set_item("offset", joint.offset.as_slice().to_vec())?;
            d.set_item("axis", joint.axis.as_slice().to_vec())?;
            d.set_item("com", joint.link.com.as_slice().to_vec())?;
            joints.append(d)?;
        }
        let out = PyDict::new(py);
        out.set_item("joints", joints)?;
        out.set_item("hand_point_left", model.hand_point(0).as_slice().to_vec())?;
        out.set_item("hand_point_right", model.hand_point(1).as_slice().to_vec())?;
        Ok(out)
    }

    fn arm_length(&self) -> f64 {
        self.sim.arm_length()
    }

    fn reach(&self) -> f64 {
        self.sim.reach()
    }

    fn joint_limits(&self) -> Vec<Vec<f64>> {
        self.sim.joint_limits().iter().map(|p| p.to_vec()).collect()
    }

    fn torque_limits(&self) -> Vec<f64> {
        self.sim.torque_limits().to_vec()
    }

    #[staticmethod]
    fn home_pose() -> Vec<f64> {
        TorsoSim::home_pose().to_vec()
    }

    fn reset(&mut self) {
        self.sim.reset();
    }

    fn set_state(
        &mut self,
        joint_angles: [f64; N_DOF],
        joint_velocities: [f64; N_DOF],
    ) -> PyResult<()> {
        self.sim
            .set_state(&joint_angles, &joint_velocities)
            .map_err(to_pyerr)
    }

    fn set_gains(&mut self, gains: &Bound<'_, PyGains>) {
        self.sim.set_gains(gains.get().gains.clone());
    }

    fn set_dt(&mut self, dt_s: f64) -> PyResult<()> {
        self.sim.set_dt(dt_s).map_err(to_pyerr)
    }

    fn state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        state_dict(py, &self.sim.state())
    }

    /// One physics step towards the given hand targets (left, right), metres and m/s.
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        positions: [[f64; 3]; 2],
        velocities: [[f64; 3]; 2],
    ) -> PyResult<Bound<'py, PyDict>> {
        let state = self
            .sim
            .step(&Targets {
                positions,
                velocities,
            })
            .map_err(to_pyerr)?;
        state_dict(py, &state)
    }

    /// Runs the via-points (left, right; `(n_frames, 3)`, metres) for one frame period
    /// each, with the GIL released, in chunks with a Ctrl-C check between them.
    #[pyo3(signature = (via_left, via_right, gains, options, elbow_left=None, elbow_right=None))]
    #[allow(clippy::too_many_arguments)] // each arm's via-points and elbow targets: four arrays
    fn rollout<'py>(
        &mut self,
        py: Python<'py>,
        via_left: PyReadonlyArray2<'py, f64>,
        via_right: PyReadonlyArray2<'py, f64>,
        gains: &Bound<'py, PyGains>,
        options: &Bound<'py, PyRolloutOptions>,
        elbow_left: Option<PyReadonlyArray2<'py, f64>>,
        elbow_right: Option<PyReadonlyArray2<'py, f64>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let (gains, options) = (&gains.get().gains, options.get());
        let (left, right) = (
            via_left.as_array().to_owned(),
            via_right.as_array().to_owned(),
        );
        let elbows = match (&elbow_left, &elbow_right) {
            (Some(l), Some(r)) => Some([l.as_array(), r.as_array()]),
            (None, None) => None,
            _ => {
                return Err(ParameterError::new_err(
                    "elbows: expected both arms' elbow targets or neither",
                ))
            }
        };
        // Run one frame period past the last via-point so every frame gets its row (or the
        // frames asked for, from the start frame).
        let (fps, dt_s) = (options.fps, options.dt_s);
        let frames = options
            .frames
            .unwrap_or_else(|| left.nrows().saturating_sub(options.start_frame));
        if options.start_frame + frames > left.nrows() {
            return Err(ParameterError::new_err(format!(
                "options: expected start_frame + frames within the {} via-points, got {} + {}",
                left.nrows(),
                options.start_frame,
                frames
            )));
        }
        let run_options = options.options.clone().duration_s(frames as f64 / fps);
        let mut run = self
            .sim
            .begin_rollout_with_elbows(
                left.view(),
                right.view(),
                elbows,
                fps,
                gains,
                dt_s,
                &run_options,
            )
            .map_err(to_pyerr)?;
        loop {
            let sim = &mut self.sim;
            let chunk = &mut run;
            if super::detached(py, move || sim.advance(chunk, CHUNK_STEPS))? {
                break;
            }
            py.check_signals()?;
        }
        rollout_dict(py, run.finish())
    }
}

/// A rollout's outputs by name; arrays move into numpy without a copy.
fn rollout_dict(py: Python<'_>, out: Rollout) -> PyResult<Bound<'_, PyDict>> {
    let d = PyDict::new(py);
    let [hand_left, hand_right] = out.hand_positions;
    let [target_left, target_right] = out.targets;
    d.set_item("times_s", out.times_s.into_pyarray(py))?;
    d.set_item("joint_angles", out.joint_angles.into_pyarray(py))?;
    d.set_item("joint_velocities", out.joint_velocities.into_pyarray(py))?;
    d.set_item("hand_left", hand_left.into_pyarray(py))?;
    d.set_item("hand_right", hand_right.into_pyarray(py))?;
    d.set_item("target_left", target_left.into_pyarray(py))?;
    d.set_item("target_right", target_right.into_pyarray(py))?;
    d.set_item("torques", out.torques.into_pyarray(py))?;
    d.set_item("tracking_rms_m", out.tracking_rms_m.to_vec())?;
    d.set_item("unreachable_frames", out.unreachable_frames.to_vec())?;
    d.set_item("max_saturation_m", out.max_saturation_m.to_vec())?;
    d.set_item("gap_frames", out.gap_frames.to_vec())?;
    let max_torque: Bound<'_, PyArray1<f64>> = out.max_abs_torque_nm.to_vec().into_pyarray(py);
    d.set_item("max_abs_torque_nm", max_torque)?;
    d.set_item("clipped_steps", out.clipped_steps)?;
    d.set_item("n_steps", out.n_steps)?;
    Ok(d)
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyTorsoSim>()?;
    m.add_class::<PyGains>()?;
    m.add_class::<PyRolloutOptions>()
}

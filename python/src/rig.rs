//! `visuomotor.Rig`: the library's `experiment::Session`, the rig step by step, built as a run
//! builds it (kinematic, rapier or hardware). Long steps release the GIL.

use crate::arrays::{floats, to_py3, to_py4};
use crate::errors::{bad_argument, experiment_error, rig_error, session_error};
use crate::scenario::scenario_arg;
use numpy::{PyArray2, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::sync::Mutex;
use visuomotor::experiment::Session;
use visuomotor::robot::Joints;
use visuomotor::scenario::Now;

/// The rig step by step (see the module's documentation and `visuomotor.Rig`'s docstring).
#[pyclass(name = "Rig", module = "visuomotor", frozen)]
pub struct PyRig {
    session: Mutex<Session>,
}

impl PyRig {
    fn with<T: Send>(&self, py: Python<'_>, f: impl FnOnce(&mut Session) -> T + Send) -> T {
        py.detach(|| {
            let mut s = self.session.lock().unwrap_or_else(|p| p.into_inner());
            f(&mut s)
        })
    }
}

#[pymethods]
impl PyRig {
    /// The scenario's rig at its rest pose, its cameras and its target and camera-noise
    /// streams from `seed` (default: the scenario's), built as `visuomotor.run` builds them.
    #[new]
    #[pyo3(signature = (scenario, *, seed = None))]
    fn new(py: Python<'_>, scenario: &Bound<'_, PyAny>, seed: Option<u64>) -> PyResult<Self> {
        let scn = scenario_arg(py, scenario)?.resolve();
        let session = py
            .detach(|| Session::new(&scn, seed))
            .map_err(|e| experiment_error(py, &e))?;
        Ok(PyRig {
            session: Mutex::new(session),
        })
    }

    /// New target and camera-noise streams from `seed` (the arm, the geometry and the events
    /// that fired stay).
    fn reseed(&self, py: Python<'_>, seed: u64) {
        self.with(py, |s| s.reseed(seed));
    }

    /// Set-target mode: the arm to a random safe target pose, the target as the cameras saw
    /// it, u_target (4,) pixels; then back to rest if the scenario says so. Raises
    /// TargetNotSeen when the cameras did not see the lamp there.
    fn set_target<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, numpy::PyArray1<f64>>> {
        let u = self
            .with(py, |s| s.set_target())
            .map_err(|e| session_error(py, &e))?;
        Ok(to_py4(py, &u))
    }

    /// Command the joints `theta` (3,) rad: the whole motion is checked against the safety
    /// zones and the limits first (a refusal raises MotionRefused and nothing moves), then
    /// made. Returns (v, joints): where the cameras see the lamp (4,) pixels, or None when
    /// they do not, and the joint readings after the move (3,), rad, command units.
    #[pyo3(name = "move")]
    fn move_(&self, py: Python<'_>, theta: &Bound<'_, PyAny>) -> PyResult<(Py<PyAny>, Py<PyAny>)> {
        let t = floats(theta, 3).map_err(|why| bad_argument("theta", why))?;
        let q = Joints::new(t[0], t[1], t[2]);
        let moved = self
            .with(py, |s| s.move_to(&q))
            .map_err(|e| session_error(py, &e))?;
        let v = match moved.v {
            Some(v) => to_py4(py, &v).into_any().unbind(),
            None => py.None(),
        };
        Ok((v, to_py3(py, &moved.joints).into_any().unbind()))
    }

    /// Where the cameras see the lamp where the arm is now, without moving: (4,) pixels, or
    /// None when they do not see it.
    fn look(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let seen = self.with(py, |s| s.look()).map_err(|e| rig_error(py, &e))?;
        Ok(match seen {
            Ok(v) => to_py4(py, &v).into_any().unbind(),
            Err(_) => py.None(),
        })
    }

    /// The joint readings (3,), rad, in command units (encoder drift included).
    fn joints<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, numpy::PyArray1<f64>>> {
        let q = self
            .with(py, |s| s.joints())
            .map_err(|e| rig_error(py, &e))?;
        Ok(to_py3(py, &q))
    }

    /// Back to the rest pose, the way a trial goes there.
    fn rest(&self, py: Python<'_>) -> PyResult<()> {
        self.with(py, |s| s.rest()).map_err(|e| rig_error(py, &e))
    }

    /// Both cameras' whole frames where the arm is now: a tuple of two uint8 arrays
    /// (height, width), lamp on, with the disturbances and noise (a noise stream of its own:
    /// looking changes no observation).
    fn images(&self, py: Python<'_>) -> PyResult<(Py<PyAny>, Py<PyAny>)> {
        let frames = self
            .with(py, |s| s.images())
            .map_err(|e| rig_error(py, &e))?;
        let [a, b] = frames.map(|f| {
            let flat = numpy::PyArray1::from_vec(py, f.data);
            flat.reshape([f.height as usize, f.width as usize])
                .map(|a: Bound<'_, PyArray2<u8>>| a.into_any().unbind())
        });
        Ok((a?, b?))
    }

    /// The scenario's events in force before trial `trial` (1-based) with `step` learning
    /// steps done (default `trial - 1`): the segment changes due (each once), the camera and
    /// encoder drift, the noise, reflexes and dimming. Returns the segment changes made now.
    #[pyo3(signature = (trial, step = None))]
    fn apply_events(
        &self,
        py: Python<'_>,
        trial: usize,
        step: Option<usize>,
    ) -> PyResult<Vec<String>> {
        if trial == 0 {
            return Err(bad_argument("trial", "trials count from 1"));
        }
        let now = Now {
            trial,
            step: step.unwrap_or(trial - 1),
        };
        self.with(py, |s| s.apply_events(now))
            .map_err(|e| experiment_error(py, &e))
    }

    /// What a policy must not see, for measurement only: a dict with `lamp` (3,) m, the lamp's
    /// true position now; `target` (3,) m or None, the true lamp position at the last
    /// set-target; `error_mm` (their distance, as trials.csv measures it, or None); `joints`
    /// (3,) rad where the arm truly is (without the encoder offset); `encoder_offset` (3,)
    /// rad. On the simulated rigs it is the simulator's truth; on the hardware rig it is the
    /// arm model's forward kinematics at the encoder readings, not a measurement.
    fn truth(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let t = self
            .with(py, |s| s.truth())
            .map_err(|e| rig_error(py, &e))?;
        let d = PyDict::new(py);
        let p3 = |p: &nalgebra::Point3<f64>| to_py3(py, &p.coords);
        d.set_item("lamp", p3(&t.lamp))?;
        d.set_item("target", t.target.as_ref().map(p3))?;
        d.set_item("error_mm", t.error_mm)?;
        d.set_item("joints", to_py3(py, &t.joints))?;
        d.set_item("encoder_offset", to_py3(py, &t.encoder_offset))?;
        Ok(d.into_any().unbind())
    }

    /// The joint limits (3, 2), rad: the bounds of a command.
    fn joint_limits<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let lim = self.with(py, |s| s.rig().model().joint_limits());
        let rows: Vec<Vec<f64>> = lim.iter().map(|&(lo, hi)| vec![lo, hi]).collect();
        PyArray2::from_vec2(py, &rows).map_err(|e| bad_argument("joint_limits", e))
    }

    /// The image sizes of the two cameras, ((width, height), (width, height)).
    fn image_sizes(&self, py: Python<'_>) -> ((u32, u32), (u32, u32)) {
        self.with(py, |s| {
            let c = &s.cameras().config().cameras;
            ((c[0].width, c[0].height), (c[1].width, c[1].height))
        })
    }

    /// "kinematic", "rapier" or "hardware".
    #[getter]
    fn kind(&self, py: Python<'_>) -> &'static str {
        self.with(py, |s| s.rig().name())
    }

    /// The scenario's fine moves per trial (the Gymnasium environment's default episode).
    #[getter]
    fn fine_moves(&self, py: Python<'_>) -> usize {
        self.with(py, |s| s.scenario().fine_moves)
    }
}

//! `bayesteer.Driver`: the expert PID and the MPC safety driver, or a Python
//! callable standing in for a person or a Python policy, acting on a
//! `World` one tick at a time or for many ticks per call.

use std::sync::{Arc, Mutex};

use bayesteer::lateral::{RunLog, run_driver};
use bayesteer_sim::driver::{
    Action, Driver, LongitudinalParams, MpcDriver, MpcParams, Observation, PidDriver, PidParams,
    SpeedController,
};
use numpy::{IntoPyArray, PyArray1};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyFloat, PyInt};

use crate::arrays::action_arg;
use crate::errors::{OrPyErr, type_error};
use crate::ints;
use crate::json;
use crate::world::PyWorld;

/// Where a Python callable's exception waits until the tick loop sees it.
pub(crate) type ErrorSlot = Arc<Mutex<Option<PyErr>>>;

/// A Python callable as a [`Driver`]: it gets the observation as a dict and
/// returns a steering command (throttle and brake then come from the shared
/// speed controller) or a full action.
struct CallableDriver {
    func: Py<PyAny>,
    name: String,
    speed: SpeedController,
    error: ErrorSlot,
}

/// An observation as the dict Python sees (`time_s`, `s` in m,
/// `lateral_m`, `track_pos`, `angle_rad`, `speed_mps`, `lateral_speed_mps`,
/// `yaw_rate_rad_s`, `steer`, `scan` as float32, m).
pub(crate) fn observation_dict<'py>(
    py: Python<'py>,
    obs: &Observation<'_>,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("time_s", obs.time)?;
    d.set_item("s", obs.s)?;
    d.set_item("lateral_m", obs.lateral)?;
    d.set_item("track_pos", obs.track_pos)?;
    d.set_item("angle_rad", obs.angle)?;
    d.set_item("speed_mps", obs.speed)?;
    d.set_item("lateral_speed_mps", obs.lateral_speed)?;
    d.set_item("yaw_rate_rad_s", obs.yaw_rate)?;
    d.set_item("steer", obs.steer)?;
    d.set_item("scan", PyArray1::from_slice(py, obs.scan))?;
    Ok(d)
}

impl CallableDriver {
    fn call(&mut self, py: Python<'_>, obs: &Observation<'_>) -> PyResult<Action> {
        let d = observation_dict(py, obs)?;
        let out = self.func.bind(py).call1((d,))?;
        if out.is_instance_of::<PyFloat>() || out.is_instance_of::<PyInt>() {
            let (throttle, brake) = self.speed.longitudinal(obs);
            return Ok(Action {
                steer: out.extract()?,
                throttle,
                brake,
            });
        }
        if let Ok(steer) = out.extract::<f64>()
            && !out.hasattr("__len__")?
        {
            let (throttle, brake) = self.speed.longitudinal(obs);
            return Ok(Action {
                steer,
                throttle,
                brake,
            });
        }
        action_arg(&out, 0.0, 0.0).map_err(|e| type_error_from(py, &out, e))
    }
}

fn type_error_from(py: Python<'_>, out: &Bound<'_, PyAny>, e: PyErr) -> PyErr {
    let msg = e.value(py).to_string();
    crate::errors::ArgumentTypeError::new_err(format!(
        "driver callable returned {}: expected a steer float, [steer, throttle, brake] or a \
         dict ({msg})",
        out.get_type()
            .name()
            .map(|n| n.to_string())
            .unwrap_or_default()
    ))
}

impl Driver for CallableDriver {
    fn name(&self) -> &str {
        &self.name
    }
    fn act(&mut self, obs: &Observation<'_>) -> Action {
        if self.error.lock().map(|e| e.is_some()).unwrap_or(true) {
            return Action::default();
        }
        match Python::attach(|py| self.call(py, obs)) {
            Ok(a) => a,
            Err(e) => {
                if let Ok(mut slot) = self.error.lock() {
                    *slot = Some(e);
                }
                Action::default()
            }
        }
    }
    fn reset(&mut self) {
        self.speed.reset();
    }
}

/// A driver: `Driver("pid")`, `Driver("mpc")` or `Driver.from_callable(f)`.
#[pyclass(name = "Driver", module = "bayesteer._core")]
pub struct PyDriver {
    pub(crate) inner: Box<dyn Driver + Send + Sync>,
    pub(crate) error: ErrorSlot,
}

impl PyDriver {
    /// The callable's pending exception, if any (taken).
    pub(crate) fn take_error(&self) -> Option<PyErr> {
        self.error.lock().ok().and_then(|mut e| e.take())
    }
}

/// `LongitudinalParams` with the cruise speed replaced when given.
fn with_speed(mut p: LongitudinalParams, target_speed: Option<f64>) -> LongitudinalParams {
    if let Some(v) = target_speed {
        p.cruise_speed = v;
    }
    p
}

#[pymethods]
impl PyDriver {
    /// The expert PID (`kind="pid"`) or the MPC safety driver
    /// (`kind="mpc"`); `params` is a dict of `PidParams` / `MpcParams`
    /// fields, `target_speed` (m/s) the cruise speed of their speed control.
    #[new]
    #[pyo3(signature = (kind="pid", params=None, *, target_speed=None))]
    fn new(
        kind: &str,
        params: Option<&Bound<'_, PyAny>>,
        target_speed: Option<f64>,
    ) -> PyResult<Self> {
        let inner: Box<dyn Driver + Send + Sync> = match kind {
            "pid" => {
                let mut p: PidParams = json::with_overrides(params, "PidParams")?;
                p.longitudinal = with_speed(p.longitudinal, target_speed);
                Box::new(PidDriver::new(p).py()?)
            }
            "mpc" => {
                let mut p: MpcParams = json::with_overrides(params, "MpcParams")?;
                p.longitudinal = with_speed(p.longitudinal, target_speed);
                Box::new(MpcDriver::new(p).py()?)
            }
            other => {
                return Err(crate::errors::ConfigError::new_err(format!(
                    "kind: unknown driver {other:?}; expected \"pid\" or \"mpc\""
                )));
            }
        };
        Ok(PyDriver {
            inner,
            error: Arc::default(),
        })
    }

    /// A Python callable as a driver. `func(obs)` gets the observation dict
    /// (`time_s`, `s`, `lateral_m`, `track_pos`, `angle_rad`, `speed_mps`,
    /// `lateral_speed_mps`, `yaw_rate_rad_s`, `steer`, `scan`) and returns a steering
    /// command in [-1, 1] (the shared speed controller, at `target_speed`
    /// m/s, adds throttle and brake) or `[steer, throttle, brake]` / a dict.
    #[staticmethod]
    #[pyo3(signature = (func, *, name="python", target_speed=None))]
    pub(crate) fn from_callable(
        func: &Bound<'_, PyAny>,
        name: &str,
        target_speed: Option<f64>,
    ) -> PyResult<Self> {
        if !func.is_callable() {
            return Err(type_error("func", "a callable", func));
        }
        let error: ErrorSlot = Arc::default();
        let speed =
            SpeedController::new(with_speed(LongitudinalParams::default(), target_speed)).py()?;
        Ok(PyDriver {
            inner: Box::new(CallableDriver {
                func: func.clone().unbind(),
                name: name.to_string(),
                speed,
                error: error.clone(),
            }),
            error,
        })
    }

    /// The driver's name (`pid`, `mpc`, or the callable's).
    #[getter]
    fn name(&self) -> String {
        self.inner.name().to_string()
    }

    /// Forgets integrators and warm starts.
    fn reset(&mut self) {
        self.inner.reset();
    }

    /// The action for `world`'s current observation, `(steer, throttle,
    /// brake)`, without stepping it.
    fn act(&mut self, world: &mut PyWorld) -> PyResult<(f64, f64, f64)> {
        let a = self.inner.act(&world.inner.observation());
        if let Some(e) = self.take_error() {
            return Err(e);
        }
        Ok((a.steer, a.throttle, a.brake))
    }

    /// Drives `world` for `steps` ticks (GIL released between the ticks of
    /// a native driver); stops after a crash when `stop_on_crash`. Returns
    /// per-tick arrays `time_s`, `s`, `lateral_m`, `speed_mps`, `steer`,
    /// `throttle`, `brake` (float64) and `crash`, `off_track` (bool).
    #[pyo3(signature = (world, steps, *, stop_on_crash=true))]
    fn run<'py>(
        &mut self,
        py: Python<'py>,
        world: &mut PyWorld,
        #[pyo3(from_py_with = ints::steps)] steps: usize,
        stop_on_crash: bool,
    ) -> PyResult<Bound<'py, PyDict>> {
        let driver = &mut self.inner;
        let error = &self.error;
        let w = &mut world.inner;
        let failed = || error.lock().map(|e| e.is_some()).unwrap_or(true);
        let log = py.detach(|| run_driver(driver.as_mut(), w, steps, stop_on_crash, &failed));
        if let Some(e) = self.take_error() {
            return Err(e);
        }
        run_log_dict(py, log.py()?)
    }
}

/// The record of `run` as a dict of numpy arrays.
fn run_log_dict(py: Python<'_>, log: RunLog) -> PyResult<Bound<'_, PyDict>> {
    let d = PyDict::new(py);
    for (k, v) in [
        ("time_s", log.time),
        ("s", log.s),
        ("lateral_m", log.lateral),
        ("speed_mps", log.speed),
        ("steer", log.steer),
        ("throttle", log.throttle),
        ("brake", log.brake),
    ] {
        d.set_item(k, v.into_pyarray(py))?;
    }
    d.set_item("crash", log.crash.into_pyarray(py))?;
    d.set_item("off_track", log.off_track.into_pyarray(py))?;
    Ok(d)
}

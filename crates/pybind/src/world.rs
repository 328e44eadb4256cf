//! `bayesteer.World`: one car on a track, built from dicts or keyword
//! arguments that map onto `WorldParams` (with its `car` and `lidar`), reset,
//! stepped one action at a time or many steps per call without the GIL,
//! with its scan as float32 numpy and its state as attributes.

use bayesteer::lateral::step_actions;
use bayesteer_sim::world::{StepEvents, World, WorldParams};
use numpy::{IntoPyArray, PyArray1};
use pyo3::exceptions::PyAttributeError;
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict};

use crate::arrays::{action_arg, actions_arg};
use crate::errors::OrPyErr;
use crate::ints;
use crate::json;
use crate::renamed;
use crate::track::{PyTrack, track_arg};

/// A car on a track: rapier2d body, tire forces, walls and LIDAR.
#[pyclass(name = "World", module = "bayesteer._core")]
pub struct PyWorld {
    pub(crate) inner: World,
}

/// `WorldParams` from `params` (a dict of any of its fields), then the
/// keyword arguments, then `car` and `lidar` (dicts merged into those
/// sub-structs); every unknown name is a `ConfigError`.
pub fn world_params(
    params: Option<&Bound<'_, PyAny>>,
    car: Option<&Bound<'_, PyAny>>,
    lidar: Option<&Bound<'_, PyAny>>,
    kwargs: Option<&Bound<'_, PyDict>>,
) -> PyResult<WorldParams> {
    let mut layers = Vec::new();
    if let Some(p) = params.filter(|p| !p.is_none()) {
        layers.push(json::dict_value(p, "WorldParams")?);
    }
    if let Some(k) = kwargs {
        layers.push(json::dict_value(k.as_any(), "WorldParams")?);
    }
    for (key, d) in [("car", car), ("lidar", lidar)] {
        if let Some(d) = d.filter(|d| !d.is_none()) {
            let what = if key == "car" {
                "CarParams"
            } else {
                "LidarParams"
            };
            let mut m = serde_json::Map::new();
            m.insert(
                key.into(),
                serde_json::Value::Object(json::dict_value(d, what)?),
            );
            layers.push(m);
        }
    }
    json::layered(layers, "WorldParams")
}

/// The events of one step as a dict.
pub fn events_dict<'py>(py: Python<'py>, ev: &StepEvents) -> PyResult<Bound<'py, PyAny>> {
    json::to_py(py, ev)
}

/// World properties renamed with their units: (old, new).
const OLD_PROPERTIES: [(&str, &str); 11] = [
    ("time", "time_s"),
    ("lateral", "lateral_m"),
    ("angle", "angle_rad"),
    ("speed", "speed_mps"),
    ("forward_speed", "forward_speed_mps"),
    ("lateral_speed", "lateral_speed_mps"),
    ("yaw_rate", "yaw_rate_rad_s"),
    ("yaw", "yaw_rad"),
    ("last_lap_time", "last_lap_time_s"),
    ("distance", "distance_m"),
    ("time_off_track", "time_off_track_s"),
];

#[pymethods]
impl PyWorld {
    /// A world on `track` (a `Track`, a name or a path). `params` is a dict
    /// of `WorldParams` fields (`dt`, `seed`, `wall_window`, ...); keyword
    /// arguments set the same fields; `car` and `lidar` are dicts of
    /// `CarParams` and `LidarParams` fields. The car starts at rest on the
    /// start line.
    #[new]
    #[pyo3(signature = (track, params=None, *, car=None, lidar=None, **kwargs))]
    fn new(
        py: Python<'_>,
        track: &Bound<'_, PyAny>,
        params: Option<&Bound<'_, PyAny>>,
        car: Option<&Bound<'_, PyAny>>,
        lidar: Option<&Bound<'_, PyAny>>,
        kwargs: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let track = track_arg(track)?;
        let params = world_params(params, car, lidar, kwargs)?;
        let inner = py.detach(move || World::new(track, params)).py()?;
        Ok(PyWorld { inner })
    }

    /// Puts the car at arc length `s` (m), `offset_m` m left of the
    /// centreline, yawed `heading_error` rad left of the tangent, at
    /// `speed_mps` m/s; a `seed` restarts the LIDAR noise. Returns the scan.
    /// `offset=` and `speed=` are the deprecated old keywords.
    #[pyo3(signature = (s=0.0, offset_m=0.0, heading_error=0.0, speed_mps=0.0, seed=None, *,
                        offset=None, speed=None))]
    #[allow(clippy::too_many_arguments)]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        s: f64,
        offset_m: f64,
        heading_error: f64,
        speed_mps: f64,
        #[pyo3(from_py_with = ints::opt_seed)] seed: Option<u64>,
        offset: Option<f64>,
        speed: Option<f64>,
    ) -> PyResult<Bound<'py, PyArray1<f32>>> {
        let (offset, speed) = renamed::reset_offset_speed(
            py,
            "World.reset",
            (offset, offset_m),
            (speed, speed_mps),
            0.0,
        )?;
        self.inner.reset(s, offset, heading_error, speed).py()?;
        if let Some(seed) = seed {
            self.inner.reseed(seed);
        }
        Ok(self.scan(py))
    }

    /// One physics step under `step(steer, throttle, brake)` or
    /// `step([steer, throttle, brake])` / `step({"steer": ..})`. Returns the
    /// events: `crash` (dict or None), `lap` (dict or None), `off_track`,
    /// `left_track`, `touching_wall`, `crossed_line`, `reached_end`.
    #[pyo3(signature = (steer_or_action, throttle=0.0, brake=0.0))]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        steer_or_action: &Bound<'py, PyAny>,
        throttle: f64,
        brake: f64,
    ) -> PyResult<Bound<'py, PyAny>> {
        let a = action_arg(steer_or_action, throttle, brake)?;
        let ev = self.inner.step(a).py()?;
        events_dict(py, &ev)
    }

    /// Many steps in one call with the GIL released: `actions` is `(n, 3)`
    /// (one row per step) or one `(3,)` action repeated `n` times. Stops
    /// after the first crash when `stop_on_crash`. Returns per-step arrays
    /// `s`, `lateral_m`, `speed_mps` (float64) and `crash`, `off_track`, `lap`
    /// (bool), as long as the steps taken.
    #[pyo3(signature = (actions, n=None, *, stop_on_crash=false))]
    fn step_many<'py>(
        &mut self,
        py: Python<'py>,
        actions: &Bound<'py, PyAny>,
        #[pyo3(from_py_with = ints::repeat)] n: Option<usize>,
        stop_on_crash: bool,
    ) -> PyResult<Bound<'py, PyDict>> {
        let (rows, n) = actions_arg(actions, n, "actions")?;
        let world = &mut self.inner;
        let log = py
            .detach(|| step_actions(world, &rows, n, stop_on_crash))
            .py()?;
        let d = PyDict::new(py);
        for (k, v) in [
            ("s", log.s),
            ("lateral_m", log.lateral),
            ("speed_mps", log.speed),
        ] {
            d.set_item(k, v.into_pyarray(py))?;
        }
        for (k, v) in [
            ("crash", log.crash),
            ("off_track", log.off_track),
            ("lap", log.lap),
        ] {
            d.set_item(k, v.into_pyarray(py))?;
        }
        Ok(d)
    }

    /// The LIDAR ranges for the current pose, m (float32; all -1 off track).
    fn scan<'py>(&mut self, py: Python<'py>) -> Bound<'py, PyArray1<f32>> {
        PyArray1::from_slice(py, self.inner.scan())
    }

    /// What a driver sees now, as a dict (`time_s`, `s`, `lateral_m`,
    /// `track_pos`, `angle_rad`, `speed_mps`, `lateral_speed_mps`,
    /// `yaw_rate_rad_s`, `steer`, `scan`).
    fn observation<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        crate::drivers::observation_dict(py, &self.inner.observation())
    }

    /// The track.
    /// The old property names (before the units joined them) still read,
    /// each with a `DeprecationWarning` naming the new one.
    fn __getattr__<'py>(slf: &Bound<'py, Self>, name: &str) -> PyResult<Bound<'py, PyAny>> {
        let Some((_, new)) = OLD_PROPERTIES.iter().find(|(old, _)| *old == name) else {
            return Err(PyAttributeError::new_err(format!(
                "'World' object has no attribute '{name}'"
            )));
        };
        renamed::warn(slf.py(), &format!("`World.{name}`"), new)?;
        slf.getattr(*new)
    }
    #[getter]
    fn track(&self) -> PyTrack {
        PyTrack {
            inner: self.inner.track().clone(),
        }
    }
    /// The resolved configuration (`WorldParams`) as a dict.
    #[getter]
    fn params<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json::to_py(py, self.inner.params())
    }
    /// Simulated time since the reset, s.
    #[getter]
    fn time_s(&self) -> f64 {
        self.inner.time()
    }
    /// Steps since the reset.
    #[getter]
    fn steps(&self) -> u64 {
        self.inner.steps()
    }
    /// Arc length of the car's projection on the centreline, m.
    #[getter]
    fn s(&self) -> f64 {
        self.inner.s()
    }
    /// Lateral offset from the centreline, m (+ left).
    #[getter]
    fn lateral_m(&self) -> f64 {
        self.inner.lateral()
    }
    /// SCR trackPos: 2 * lateral / width (+1 at the left edge).
    #[getter]
    fn track_pos(&self) -> f64 {
        self.inner.track_pos()
    }
    /// SCR angle: track tangent minus car yaw, rad.
    #[getter]
    fn angle_rad(&self) -> f64 {
        self.inner.angle()
    }
    /// Speed over ground, m/s.
    #[getter]
    fn speed_mps(&self) -> f64 {
        self.inner.speed()
    }
    /// Forward speed in the car frame, m/s.
    #[getter]
    fn forward_speed_mps(&self) -> f64 {
        self.inner.velocity().u
    }
    /// Lateral speed in the car frame, m/s (+ left).
    #[getter]
    fn lateral_speed_mps(&self) -> f64 {
        self.inner.velocity().v
    }
    /// Yaw rate, rad/s (+ counter-clockwise).
    #[getter]
    fn yaw_rate_rad_s(&self) -> f64 {
        self.inner.velocity().r
    }
    /// Current (rate-limited) steering in [-1, 1].
    #[getter]
    fn steer(&self) -> f64 {
        self.inner.steer()
    }
    /// x of the centre of gravity, m.
    #[getter]
    fn x(&self) -> f64 {
        self.inner.pose().x
    }
    /// y of the centre of gravity, m.
    #[getter]
    fn y(&self) -> f64 {
        self.inner.pose().y
    }
    /// Yaw, rad, counter-clockwise from +x.
    #[getter]
    fn yaw_rad(&self) -> f64 {
        self.inner.pose().yaw
    }
    /// Completed laps.
    #[getter]
    fn laps(&self) -> u32 {
        self.inner.laps()
    }
    /// Time of the last completed lap, s (None before the first).
    #[getter]
    fn last_lap_time_s(&self) -> Option<f64> {
        self.inner.last_lap_time()
    }
    /// Net arc length travelled forward since the reset, m.
    #[getter]
    fn progress(&self) -> f64 {
        self.inner.progress()
    }
    /// Path length driven since the reset, m.
    #[getter]
    fn distance_m(&self) -> f64 {
        self.inner.distance()
    }
    /// Time spent off the main track since the reset, s.
    #[getter]
    fn time_off_track_s(&self) -> f64 {
        self.inner.time_off_track()
    }
    /// Whether the car is off the main track now.
    #[getter]
    fn off_track(&self) -> bool {
        self.inner.is_off_track()
    }
    /// Whether the car has touched a wall since the reset.
    #[getter]
    fn crashed(&self) -> bool {
        self.inner.crashed()
    }
    /// Separate wall contacts since the reset.
    #[getter]
    fn crash_count(&self) -> u32 {
        self.inner.crash_count()
    }
    /// Whether the car touches a wall now.
    #[getter]
    fn touching_wall(&self) -> bool {
        self.inner.touching_wall()
    }

    /// The dynamic state as bytes, for reproducibility checks.
    fn state_bytes<'py>(&self, py: Python<'py>) -> Bound<'py, PyBytes> {
        PyBytes::new(py, &self.inner.state_bytes())
    }

    fn __repr__(&self) -> String {
        format!(
            "World(track={:?}, time={:.3} s, s={:.2} m, speed={:.2} m/s)",
            self.inner.track().name(),
            self.inner.time(),
            self.inner.s(),
            self.inner.speed()
        )
    }
}

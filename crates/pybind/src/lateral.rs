//! `LateralSim`: the Python face of [`bayesteer::lateral::LateralCore`], the
//! lateral-control task behind `bayesteer.env.LateralEnv` (its reward,
//! episode end and start states live in the core).

use std::sync::Arc;

use bayesteer::lateral::{LateralConfig, LateralCore, speed_params};
use bayesteer_sim::Track;
use bayesteer_sim::driver::LongitudinalParams;
use bayesteer_sim::world::WorldParams;
use numpy::PyArray1;
use pyo3::prelude::*;
use rand::SeedableRng;
use rand::rngs::StdRng;

use crate::errors::OrPyErr;
use crate::ints;
use crate::json;
use crate::renamed;
use crate::track::{PyTrack, track_arg};
use crate::world::world_params;

/// The task's parts from Python arguments (shared by `LateralSim` and
/// `WorldBatch`).
pub fn core_from_args(
    track: &Bound<'_, PyAny>,
    world: Option<&Bound<'_, PyAny>>,
    car: Option<&Bound<'_, PyAny>>,
    lidar: Option<&Bound<'_, PyAny>>,
    speed: Option<&Bound<'_, PyAny>>,
    task: Option<&Bound<'_, PyAny>>,
) -> PyResult<(Arc<Track>, WorldParams, LongitudinalParams, LateralConfig)> {
    let track = track_arg(track)?;
    let params = world_params(world, car, lidar, None)?;
    let overrides = match speed.filter(|s| !s.is_none()) {
        Some(s) => Some(json::dict_value(s, "LongitudinalParams")?),
        None => None,
    };
    let sp = speed_params(overrides, &params.car).py()?;
    let cfg: LateralConfig = json::with_overrides(task, "LateralConfig")?;
    Ok((track, params, sp, cfg))
}

/// Gymnasium's step tuple: observation, reward, terminated, truncated, info.
type GymStep<'py> = (
    Bound<'py, PyArray1<f32>>,
    f64,
    bool,
    bool,
    Bound<'py, PyAny>,
);

/// The lateral task on one world (the engine of `LateralEnv`).
#[pyclass(name = "LateralSim", module = "bayesteer._core")]
pub struct LateralSim {
    core: LateralCore,
}

#[pymethods]
impl LateralSim {
    /// `world`, `car`, `lidar`: dicts of `WorldParams`, `CarParams`,
    /// `LidarParams` fields; `speed`: `LongitudinalParams` fields
    /// (`cruise_speed`, m/s, ...); `task`: `LateralConfig` fields
    /// (`physics_steps`, `off_track_penalty`, `max_time`, `max_laps`,
    /// `start`: `random`, `s`, `offset`, `offset_fraction`).
    #[new]
    #[pyo3(signature = (track, *, world=None, car=None, lidar=None, speed=None, task=None))]
    fn new(
        py: Python<'_>,
        track: &Bound<'_, PyAny>,
        world: Option<&Bound<'_, PyAny>>,
        car: Option<&Bound<'_, PyAny>>,
        lidar: Option<&Bound<'_, PyAny>>,
        speed: Option<&Bound<'_, PyAny>>,
        task: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let (t, p, sp, cfg) = core_from_args(track, world, car, lidar, speed, task)?;
        let core = py.detach(move || LateralCore::new(t, p, sp, cfg)).py()?;
        Ok(LateralSim { core })
    }

    /// The start `(s, offset)` of the next episode as the task's `start`
    /// says, drawn from a generator seeded with `seed` when random.
    fn draw_start(&self, seed: u64) -> (f64, f64) {
        let st = self.core.draw_start(&mut StdRng::seed_from_u64(seed));
        (st.s, st.offset)
    }

    /// Starts an episode (see `LateralEnv.reset`) at arc length `s` (m),
    /// `offset_m` left of the centreline, at `speed_mps` (None: the
    /// cruise speed); returns the scan. `offset=` and `speed=` are the
    /// deprecated old keywords.
    #[pyo3(signature = (s=0.0, offset_m=0.0, heading_error=0.0, speed_mps=None, seed=0, *,
                        offset=None, speed=None))]
    #[allow(clippy::too_many_arguments)]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        s: f64,
        offset_m: f64,
        heading_error: f64,
        speed_mps: Option<f64>,
        #[pyo3(from_py_with = ints::seed)] seed: u64,
        offset: Option<f64>,
        speed: Option<f64>,
    ) -> PyResult<Bound<'py, PyArray1<f32>>> {
        let (offset, speed) = renamed::reset_offset_speed(
            py,
            "LateralSim.reset",
            (offset, offset_m),
            (speed.map(Some), speed_mps),
            None,
        )?;
        self.core
            .reset(s, offset, heading_error, speed, seed)
            .py()?;
        Ok(PyArray1::from_slice(py, self.core.world.scan()))
    }

    /// One env step: `(scan, reward, terminated, truncated, info)` with
    /// info `s`, `speed_mps`, `lateral_m`, `time_s`, `laps`, `off_track`, `crash`.
    fn step<'py>(&mut self, py: Python<'py>, steer: f64) -> PyResult<GymStep<'py>> {
        let out = self.core.step(steer).py()?;
        let info = json::to_py(py, &self.core.info(&out))?;
        let obs = PyArray1::from_slice(py, self.core.world.scan());
        Ok((obs, out.reward, out.terminated, out.truncated, info))
    }

    /// The controller's target speed at `s` from rest, m/s.
    fn start_speed(&self, s: f64) -> f64 {
        self.core.start_speed(s)
    }

    /// Number of LIDAR beams.
    #[getter]
    fn beams(&self) -> usize {
        self.core.world.params().lidar.angles_deg.len()
    }
    /// LIDAR range, m.
    #[getter]
    fn range(&self) -> f64 {
        self.core.world.params().lidar.range
    }
    /// The track.
    #[getter]
    fn track(&self) -> PyTrack {
        PyTrack {
            inner: self.core.world.track().clone(),
        }
    }
    /// The task configuration as a dict.
    #[getter]
    fn task<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json::to_py(py, self.core.config())
    }
    /// Env step length, s (physics steps times dt).
    #[getter]
    fn step_time(&self) -> f64 {
        self.core.step_time()
    }
    /// Arc length of the car, m.
    #[getter]
    fn s(&self) -> f64 {
        self.core.world.s()
    }
    /// The world's dynamic state as bytes (for reproducibility checks).
    fn state_bytes<'py>(&self, py: Python<'py>) -> Bound<'py, pyo3::types::PyBytes> {
        pyo3::types::PyBytes::new(py, &self.core.world.state_bytes())
    }
}

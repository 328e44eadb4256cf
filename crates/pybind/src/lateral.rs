//! The lateral-control task behind `bayesteer.env.LateralEnv` and the
//! vectorised env: the policy steers, the shared longitudinal controller
//! holds the speed, the reward is progress along the track minus a penalty
//! for being off it. [`LateralCore`] is the Rust task (one world);
//! `LateralSim` is its Python face.

use std::sync::Arc;

use bayesteer_sim::driver::{Action, CarDrivers, LongitudinalParams, Observation, SpeedController};
use bayesteer_sim::world::{World, WorldParams};
use bayesteer_sim::{Result, SimError, Track};
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use serde::{Deserialize, Serialize};

use crate::errors::OrPyErr;
use crate::json;
use crate::track::{PyTrack, track_arg};
use crate::world::world_params;

/// Configuration of the lateral task.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LateralConfig {
    /// Physics steps (of `WorldParams::dt`) per env step, at least 1.
    pub physics_steps: u32,
    /// Penalty per second off the main track, in metres of progress.
    pub off_track_penalty: f64,
    /// Episode time limit, s (truncation); 0 for none.
    pub max_time: f64,
    /// Lap limit (truncation when reached); 0 for none.
    pub max_laps: u32,
}

impl Default for LateralConfig {
    fn default() -> Self {
        LateralConfig {
            physics_steps: 1,
            off_track_penalty: 50.0,
            max_time: 120.0,
            max_laps: 1,
        }
    }
}

impl LateralConfig {
    /// Checks every number, naming the first bad one.
    pub fn validate(&self) -> Result<()> {
        if !(1..=10_000).contains(&self.physics_steps) {
            return Err(SimError::param(
                "LateralConfig.physics_steps",
                format!("must be in [1, 10000], got {}", self.physics_steps),
            ));
        }
        for (name, v) in [
            ("off_track_penalty", self.off_track_penalty),
            ("max_time", self.max_time),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(SimError::param(
                    format!("LateralConfig.{name}"),
                    format!("must be a finite number >= 0, got {v}"),
                ));
            }
        }
        Ok(())
    }
}

/// The result of one env step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LateralStep {
    /// Progress along the track (m) minus the off-track penalty.
    pub reward: f64,
    /// The car touched a wall, or reached the end of an open track.
    pub terminated: bool,
    /// The time or lap limit was reached.
    pub truncated: bool,
    /// The car is off the main track at the end of the step.
    pub off_track: bool,
    /// A wall contact began during the step.
    pub crash: bool,
    /// A lap was completed during the step.
    pub lap: bool,
}

/// One world with the speed controller and the task's bookkeeping.
#[derive(Debug)]
pub struct LateralCore {
    /// The world.
    pub world: World,
    speed: SpeedController,
    cfg: LateralConfig,
    last_progress: f64,
}

impl LateralCore {
    /// A task on `track`.
    pub fn new(
        track: Arc<Track>,
        params: WorldParams,
        speed: LongitudinalParams,
        cfg: LateralConfig,
    ) -> Result<Self> {
        cfg.validate()?;
        Ok(LateralCore {
            world: World::new(track, params)?,
            speed: SpeedController::new(speed)?,
            cfg,
            last_progress: 0.0,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &LateralConfig {
        &self.cfg
    }

    /// The speed controller's target at arc length `s` from rest, m/s.
    pub fn start_speed(&self, s: f64) -> f64 {
        let track = self.world.track();
        self.speed.target_speed(track, track.wrap_s(s), 0.0)
    }

    /// Starts an episode: the car at `s`, `offset` m left of the
    /// centreline, `heading_error` rad, at `speed` m/s (the controller's
    /// target speed there when `None`); the LIDAR noise from `seed`.
    pub fn reset(
        &mut self,
        s: f64,
        offset: f64,
        heading_error: f64,
        speed: Option<f64>,
        seed: u64,
    ) -> Result<()> {
        let v = match speed {
            Some(v) => v,
            None if s.is_finite() => self.start_speed(s),
            None => 0.0,
        };
        self.world.reset(s, offset, heading_error, v)?;
        self.world.reseed(seed);
        self.speed.reset();
        self.last_progress = 0.0;
        Ok(())
    }

    /// One env step with steering `steer` (clipped to [-1, 1]; NaN is an
    /// error).
    pub fn step(&mut self, steer: f64) -> Result<LateralStep> {
        if !steer.is_finite() {
            return Err(SimError::InvalidAction(format!(
                "steer is not finite ({steer})"
            )));
        }
        let steer = steer.clamp(-1.0, 1.0);
        let mut out = LateralStep::default();
        let dt = self.world.params().dt;
        let mut off_time = 0.0;
        for _ in 0..self.cfg.physics_steps {
            let (throttle, brake) = self.speed.longitudinal(&privileged(&self.world));
            let ev = self.world.step(Action {
                steer,
                throttle,
                brake,
            })?;
            if ev.off_track {
                off_time += dt;
            }
            out.crash |= ev.crash.is_some();
            out.lap |= ev.lap.is_some();
            if ev.crash.is_some() || ev.reached_end {
                out.terminated = true;
                break;
            }
        }
        let w = &self.world;
        let progress = w.progress();
        out.reward = progress - self.last_progress - self.cfg.off_track_penalty * off_time;
        self.last_progress = progress;
        out.off_track = w.is_off_track();
        let c = &self.cfg;
        out.truncated = !out.terminated
            && ((c.max_time > 0.0 && w.time() >= c.max_time - 1e-9)
                || (c.max_laps > 0 && w.laps() >= c.max_laps));
        Ok(out)
    }
}

/// What the speed controller sees (no scan: it needs none).
fn privileged(w: &World) -> Observation<'_> {
    let v = w.velocity();
    Observation {
        time: w.time(),
        s: w.s(),
        lateral: w.lateral(),
        track_pos: w.track_pos(),
        angle: w.angle(),
        speed: v.u,
        lateral_speed: v.v,
        yaw_rate: v.r,
        steer: w.steer(),
        scan: &[],
        track: w.track(),
    }
}

/// Builds the task from Python arguments (shared by `LateralSim` and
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
    let mut speed_layers = Vec::new();
    if let Some(s) = speed.filter(|s| !s.is_none()) {
        speed_layers.push(json::dict_value(s, "LongitudinalParams")?);
    }
    // The controller plans with the car's own tire friction unless told.
    let mut sp: LongitudinalParams = json::layered(speed_layers.clone(), "LongitudinalParams")?;
    if !speed_layers.iter().any(|m| m.contains_key("tire_friction")) {
        sp.tire_friction = CarDrivers::for_car(&params.car, sp.cruise_speed)
            .longitudinal
            .tire_friction;
    }
    let cfg: LateralConfig = json::with_overrides(task, "LateralConfig")?;
    Ok((track, params, sp, cfg))
}

/// Gymnasium's step tuple: observation, reward, terminated, truncated, info.
type GymStep<'py> = (
    Bound<'py, PyArray1<f32>>,
    f64,
    bool,
    bool,
    Bound<'py, PyDict>,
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
    /// (`cruise_speed`, m/s, ...); `task`: `physics_steps`,
    /// `off_track_penalty`, `max_time`, `max_laps`.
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

    /// Starts an episode (see `LateralEnv.reset`); returns the scan.
    #[pyo3(signature = (s=0.0, offset=0.0, heading_error=0.0, speed=None, seed=0))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        s: f64,
        offset: f64,
        heading_error: f64,
        speed: Option<f64>,
        seed: u64,
    ) -> PyResult<Bound<'py, PyArray1<f32>>> {
        self.core
            .reset(s, offset, heading_error, speed, seed)
            .py()?;
        Ok(PyArray1::from_slice(py, self.core.world.scan()))
    }

    /// One env step: `(scan, reward, terminated, truncated, info)` with
    /// info `s`, `speed`, `lateral`, `time`, `laps`, `off_track`, `crash`.
    fn step<'py>(&mut self, py: Python<'py>, steer: f64) -> PyResult<GymStep<'py>> {
        let out = self.core.step(steer).py()?;
        let obs = PyArray1::from_slice(py, self.core.world.scan());
        let w = &self.core.world;
        let info = PyDict::new(py);
        info.set_item("s", w.s())?;
        info.set_item("speed", w.speed())?;
        info.set_item("lateral", w.lateral())?;
        info.set_item("time", w.time())?;
        info.set_item("laps", w.laps())?;
        info.set_item("off_track", out.off_track)?;
        info.set_item("crash", out.crash)?;
        Ok((obs, out.reward, out.terminated, out.truncated, info))
    }

    /// The controller's target speed at `s` from rest, m/s.
    fn start_speed(&self, s: f64) -> f64 {
        if s.is_finite() {
            self.core.start_speed(s)
        } else {
            0.0
        }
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
        self.core.config().physics_steps as f64 * self.core.world.params().dt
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

//! The `drive` pipeline: the network steers from the LIDAR scan (the MC
//! mean of its samples), the shared longitudinal controller holds the speed,
//! the supervisor watches the spread and hands the wheel to the safety
//! driver when the trigger holds for `on` ticks, and back after `off` clear
//! ticks. Writes `drive.mcap`, `report.json` and `ticks.csv`.

mod records;
mod report;
mod session;
mod tick_inputs;
mod ticks;

pub use records::{
    HANDOVER, HandoverRecord, UNCERTAINTY, UncertaintyRecord, write_handover, write_uncertainty,
};
pub use report::{CrashInfo, DriveReport, HandoverSpan};
pub use session::{DriveSession, TickStatus};
pub use ticks::TickLog;

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use bayesteer_bnn::{Estimator, Model, ModelMetadata};
use bayesteer_sim::lidar::{LidarParams, SensorFault};
use bayesteer_sim::world::WorldParams;
use bayesteer_supervisor::SupervisorConfig;
use serde::{Deserialize, Serialize};

use crate::expert::ExpertKind;
/// What to drive.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DriveJob {
    /// The model file.
    pub model: PathBuf,
    /// Track name or path.
    pub track: String,
    /// Trigger and hysteresis.
    pub supervisor: SupervisorConfig,
    /// MC samples per tick (BNN and dropout with the `mc` estimator; an
    /// ensemble has one per member).
    pub samples: usize,
    /// How the BNN's spread is estimated: `mc` (samples) or `moments`
    /// (propagated in one pass). Left out of job.json when `mc`.
    #[serde(default, skip_serializing_if = "is_mc")]
    pub estimator: Estimator,
    /// Laps to drive.
    pub laps: u32,
    /// Simulated time limit, s (default: long enough for the laps at a
    /// third of the cruise speed, plus a minute).
    pub time_limit_s: Option<f64>,
    /// The safety driver.
    pub safety: ExpertKind,
    /// Takeover mode: at each handover the safety driver owns the speed
    /// until it has recovered the line (on by default; off, it steers only
    /// and the shared speed controller keeps the cruise).
    #[serde(default = "takeover_default")]
    pub takeover: bool,
    /// Cruise speed, mph.
    pub cruise_mph: f64,
    /// Seed of the MC draws and of the world.
    pub seed: u64,
    /// A sensor configuration asked for explicitly; it must equal the
    /// model's. The model's is used when absent.
    pub lidar: Option<LidarParams>,
    /// World and car parameters (the LIDAR comes from the model).
    pub world: WorldParams,
    /// Sensor faults applied to the network's scan, in order (each
    /// `KIND[:VALUE]:BEAMS@T`, see [`SensorFault`]); the safety driver's own
    /// sensing is not affected.
    #[serde(default)]
    pub faults: Vec<SensorFault>,
    /// Output folder (drive.mcap, report.json, ticks.csv, job.json); none
    /// writes nothing.
    pub out: Option<PathBuf>,
    /// Log every this many ticks to drive.mcap (handover events always).
    pub log_every: u32,
    /// Replace existing outputs.
    pub force: bool,
    /// Where the car starts (default: on the start line, centred, aligned,
    /// at 10 m/s or the cruise speed if lower).
    #[serde(default)]
    pub start: Option<StartPose>,
    /// When set, the drive's LIDAR adds multiplicative noise N(1, this)
    /// whatever the model was trained with (a sensor shift, not another
    /// sensor: the rest of the configuration must still be the model's).
    #[serde(default)]
    pub lidar_noise_std: Option<f64>,
    /// The safety driver drives the whole way and the network is never
    /// consulted (the `expert` row of a study: the ceiling).
    #[serde(default)]
    pub safety_only: bool,
}

/// The car's state at the start of a drive, relative to the centreline at
/// s = 0.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StartPose {
    /// Lateral offset from the centreline, m (+ left).
    pub lateral_m: f64,
    /// Car heading minus track heading, rad.
    pub heading_error_rad: f64,
    /// Forward speed, m/s.
    pub speed_mps: f64,
}

fn is_mc(e: &Estimator) -> bool {
    *e == Estimator::Mc
}

impl Default for DriveJob {
    fn default() -> Self {
        DriveJob {
            model: PathBuf::from("models/bnn.safetensors"),
            track: "torcs:e-track-4".into(),
            supervisor: SupervisorConfig::default(),
            samples: 30,
            estimator: Estimator::Mc,
            laps: 1,
            time_limit_s: None,
            safety: ExpertKind::Mpc,
            takeover: true,
            cruise_mph: 60.0,
            seed: 0,
            lidar: None,
            world: WorldParams::default(),
            faults: Vec::new(),
            out: None,
            log_every: 1,
            force: false,
            start: None,
            lidar_noise_std: None,
            safety_only: false,
        }
    }
}

fn takeover_default() -> bool {
    true
}

/// A drive's results.
#[derive(Debug, Clone)]
pub struct DriveOutcome {
    /// The report (also `report.json`).
    pub report: DriveReport,
    /// Per-tick columns (every tick).
    pub ticks: TickLog,
}

/// Where a drive is, for progress bars.
#[derive(Debug, Clone, Copy)]
pub struct DriveProgress {
    /// Fraction of the distance asked for, 0..1.
    pub fraction: f64,
    /// Handovers so far.
    pub handovers: usize,
    /// Whether the safety driver is driving.
    pub manual: bool,
}

/// The output files of a drive into `dir`.
pub fn output_files(dir: &Path) -> [PathBuf; 4] {
    ["drive.mcap", "report.json", "ticks.csv", "job.json"].map(|f| dir.join(f))
}

/// Loads the job's model and drives it.
pub fn drive(job: &DriveJob, on_progress: &mut dyn FnMut(&DriveProgress)) -> Result<DriveOutcome> {
    let (model, meta) = crate::train::load_model(&job.model)?;
    drive_model(job, &model, &meta, on_progress)
}

/// The sensor configuration a model was trained with.
pub fn model_lidar(meta: &ModelMetadata, path: &Path) -> Result<LidarParams> {
    serde_json::from_value(meta.sensor_config.clone()).with_context(|| {
        format!(
            "{}: the model's recorded sensor configuration is not a LIDAR configuration",
            path.display()
        )
    })
}

/// Drives an already loaded model until the laps are done, the car
/// crashes or the time limit passes; writes the outputs when the job has an
/// output folder.
pub fn drive_model(
    job: &DriveJob,
    model: &Model,
    meta: &ModelMetadata,
    on_progress: &mut dyn FnMut(&DriveProgress),
) -> Result<DriveOutcome> {
    let mut session = DriveSession::new(job, model, meta)?;
    loop {
        match session.tick()? {
            TickStatus::Running => {}
            TickStatus::Done => break,
        }
        if session.ticks().is_multiple_of(5000) {
            on_progress(&session.progress());
        }
    }
    session.finish()
}

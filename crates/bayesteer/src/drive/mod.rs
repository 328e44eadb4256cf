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
mod unreadable;

pub use records::{
    HANDOVER, HANDOVER_FIELDS, HandoverRecord, UNCERTAINTY, UNCERTAINTY_FIELDS, UncertaintyRecord,
    write_handover, write_uncertainty,
};
#[cfg(test)]
pub(crate) use report::clean_lap_report;
pub use report::{CrashInfo, DriveReport};
pub use session::{DriveSession, TickStatus};
pub(crate) use tick_inputs::tick_metrics;
pub use ticks::TickLog;
pub use unreadable::UnreadableScan;

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use bayesteer_bnn::{Estimator, Model, ModelMetadata};
use bayesteer_log::LogEncoding;
use bayesteer_sim::driver::mph;
use bayesteer_sim::lidar::{LidarParams, SensorFault};
use bayesteer_sim::world::WorldParams;
use bayesteer_supervisor::SupervisorConfig;
use serde::{Deserialize, Serialize};

use crate::collect::START_SPEED_MPS;
use crate::expert::ExpertKind;

/// MC samples per tick unless asked otherwise (drive, eval, and the
/// calibration `train` stores).
pub const DEFAULT_SAMPLES: usize = 30;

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
    /// third of the cruise speed, plus a minute; see
    /// [`DriveJob::effective_time_limit_s`]).
    pub time_limit_s: Option<f64>,
    /// The safety driver.
    pub safety: ExpertKind,
    /// Takeover mode: at each handover the safety driver owns the speed
    /// until it has recovered the line (on by default; off, it steers only
    /// and the shared speed controller keeps the cruise).
    #[serde(default = "yes")]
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
    /// Write the outputs here instead of `out`, which is still the folder
    /// the logs record: a study runner's scratch folder on a worker, whose
    /// files the runner moves to `out` (never in job.json).
    #[serde(skip)]
    pub write_to: Option<PathBuf>,
    /// Log every this many ticks to drive.mcap (handover events always).
    pub log_every: u32,
    /// How drive.mcap encodes its messages: `protobuf` (compact, the
    /// default) or `json`.
    #[serde(default)]
    pub log_encoding: LogEncoding,
    /// Replace existing outputs.
    pub force: bool,
    /// Where the car starts (default: on the start line, centred, aligned,
    /// at [`START_SPEED_MPS`] or the cruise speed if lower).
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
    /// With no supervisor (trigger `never`), what the network does with an
    /// impossible scan (non-finite, beyond the range, missing): hold its
    /// last command (the default; counted in the report's
    /// `held_command_ticks`) or fail the drive. A supervisor hands over.
    #[serde(default, skip_serializing_if = "UnreadableScan::is_hold")]
    pub unreadable_scan: UnreadableScan,
    /// Keep the per-tick record ([`TickLog`]: ticks.csv, the outcome's
    /// `ticks`, Python's arrays), about 100 bytes a tick. Off for drives of
    /// hours, whose memory then stays flat (drive.mcap still logs every
    /// `log_every`-th tick; no ticks.csv is written).
    #[serde(default = "yes", skip_serializing_if = "is_yes")]
    pub keep_ticks: bool,
    /// ticks.csv keeps every this many ticks, and every tick where the
    /// driver changes (the outcome's and Python's ticks keep all of them).
    #[serde(default = "one", skip_serializing_if = "is_one")]
    pub ticks_csv_every: u32,
    /// Score every scan's input novelty (ticks.csv's
    /// `novelty_mahalanobis` and `novelty_knn`; NaN when off): the model
    /// file must hold novelty statistics (every `train` since they exist
    /// writes them). Off by default: the k-NN distance costs a few
    /// microseconds a tick.
    #[serde(default, skip_serializing_if = "is_no")]
    pub novelty: bool,
}

fn is_no(v: &bool) -> bool {
    !*v
}

fn one() -> u32 {
    1
}

fn is_one(v: &u32) -> bool {
    *v == 1
}

fn is_yes(v: &bool) -> bool {
    *v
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

/// The default time limit allows the laps at this fraction of the cruise
/// speed.
const TIME_LIMIT_SPEED_FRACTION: f64 = 1.0 / 3.0;

/// The default time limit's margin over the laps, s.
const TIME_LIMIT_MARGIN_S: f64 = 60.0;

/// Ticks between progress reports of a drive (10 s of simulated driving at
/// the default 2 ms tick).
const PROGRESS_EVERY_TICKS: u64 = 5000;

impl DriveJob {
    /// The simulated time limit of the drive on a track of `track_length_m`:
    /// the job's, or the laps at a third of the cruise speed plus a minute.
    pub fn effective_time_limit_s(&self, track_length_m: f64) -> f64 {
        self.time_limit_s.unwrap_or_else(|| {
            let slow_mps = mph(self.cruise_mph) * TIME_LIMIT_SPEED_FRACTION;
            f64::from(self.laps) * track_length_m / slow_mps + TIME_LIMIT_MARGIN_S
        })
    }

    /// The folder the outputs are written to: `write_to`, else `out`.
    pub fn write_dir(&self) -> Option<&Path> {
        self.write_to.as_deref().or(self.out.as_deref())
    }

    /// Where the car starts: the job's pose, or centred and aligned on the
    /// start line at [`START_SPEED_MPS`] (the cruise speed if lower).
    pub fn start_pose(&self) -> StartPose {
        self.start.unwrap_or(StartPose {
            lateral_m: 0.0,
            heading_error_rad: 0.0,
            speed_mps: mph(self.cruise_mph).min(START_SPEED_MPS),
        })
    }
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
            samples: DEFAULT_SAMPLES,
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
            write_to: None,
            log_every: 1,
            log_encoding: LogEncoding::default(),
            force: false,
            start: None,
            lidar_noise_std: None,
            safety_only: false,
            unreadable_scan: UnreadableScan::Hold,
            keep_ticks: true,
            ticks_csv_every: 1,
            novelty: false,
        }
    }
}

/// `true`: the serde default of the fields that are on unless said.
fn yes() -> bool {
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

/// The output files of a drive into a folder.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct DriveFiles {
    /// `drive.mcap`: the log (scans, commands, uncertainty, handovers).
    pub mcap: PathBuf,
    /// `report.json`: the [`DriveReport`].
    pub report: PathBuf,
    /// `ticks.csv`: the [`TickLog`].
    pub ticks: PathBuf,
    /// `job.json`: the [`DriveJob`] as run.
    pub job: PathBuf,
}

impl DriveFiles {
    /// The files of a drive into `dir`.
    pub fn in_dir(dir: &Path) -> DriveFiles {
        DriveFiles {
            mcap: dir.join("drive.mcap"),
            report: dir.join("report.json"),
            ticks: dir.join("ticks.csv"),
            job: dir.join("job.json"),
        }
    }

    /// The files written at the end of the drive (the log is opened at its
    /// start and checked then).
    pub fn written_at_finish(&self) -> [&Path; 3] {
        [&self.report, &self.ticks, &self.job]
    }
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
        if session.ticks().is_multiple_of(PROGRESS_EVERY_TICKS) {
            on_progress(&session.progress());
        }
    }
    session.finish()
}

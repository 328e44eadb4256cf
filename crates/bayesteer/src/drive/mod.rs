//! The `drive` pipeline: the network steers from the LIDAR scan (the MC
//! mean of its samples), the shared longitudinal controller holds the speed,
//! the supervisor watches the spread and hands the wheel to the safety
//! driver when the trigger holds for `on` ticks, and back after `off` clear
//! ticks. Writes `drive.mcap`, `report.json` and `ticks.csv`.

mod report;
mod ticks;

pub use report::{CrashInfo, DriveReport, HandoverSpan};
pub use ticks::TickLog;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use bayesteer_bnn::{Kind, Model, ModelMetadata, Prediction};
use bayesteer_sim::driver::{Action, SpeedController, mph};
use bayesteer_sim::lidar::LidarParams;
use bayesteer_sim::log::{
    CarPose, CommandRecord, HandoverRecord, LogKind, LogMetadata, LogParams, LogWriter, TickRecord,
    UncertaintyRecord,
};
use bayesteer_sim::track::catalog::load_track;
use bayesteer_sim::world::{World, WorldParams};
use bayesteer_supervisor::{
    Mode, Supervisor, SupervisorConfig, TickMetrics, Trigger, check_sample_count,
};
use serde::{Deserialize, Serialize};

use crate::expert::{ExpertKind, longitudinal, make_driver};
use crate::outputs::{check_free, write_atomic};
use crate::scene::track_lines;
use crate::train::kind_name;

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
    /// MC samples per tick (BNN).
    pub samples: usize,
    /// Laps to drive.
    pub laps: u32,
    /// Simulated time limit, s (default: long enough for the laps at a
    /// third of the cruise speed, plus a minute).
    pub time_limit_s: Option<f64>,
    /// The safety driver.
    pub safety: ExpertKind,
    /// Cruise speed, mph.
    pub cruise_mph: f64,
    /// Seed of the MC draws and of the world.
    pub seed: u64,
    /// A sensor configuration asked for explicitly; it must equal the
    /// model's. The model's is used when absent.
    pub lidar: Option<LidarParams>,
    /// World and car parameters (the LIDAR comes from the model).
    pub world: WorldParams,
    /// Output folder (drive.mcap, report.json, ticks.csv, job.json); none
    /// writes nothing.
    pub out: Option<PathBuf>,
    /// Log every this many ticks to drive.mcap (handover events always).
    pub log_every: u32,
    /// Replace existing outputs.
    pub force: bool,
}

impl Default for DriveJob {
    fn default() -> Self {
        DriveJob {
            model: PathBuf::from("models/bnn.safetensors"),
            track: "torcs:e-track-4".into(),
            supervisor: SupervisorConfig::default(),
            samples: 30,
            laps: 1,
            time_limit_s: None,
            safety: ExpertKind::Mpc,
            cruise_mph: 60.0,
            seed: 0,
            lidar: None,
            world: WorldParams::default(),
            out: None,
            log_every: 1,
            force: false,
        }
    }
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

/// Drives an already loaded model.
pub fn drive_model(
    job: &DriveJob,
    model: &Model,
    meta: &ModelMetadata,
    on_progress: &mut dyn FnMut(&DriveProgress),
) -> Result<DriveOutcome> {
    job.supervisor.validate()?;
    if job.laps == 0 {
        bail!("laps must be at least 1");
    }
    if !(job.cruise_mph.is_finite()
        && job.cruise_mph > 0.0
        && job.cruise_mph <= crate::collect::MAX_SPEED_MPH)
    {
        bail!(
            "cruise speed {} mph is out of range (0, {}]",
            job.cruise_mph,
            crate::collect::MAX_SPEED_MPH
        );
    }
    if job.log_every == 0 {
        bail!("log_every must be at least 1");
    }
    let bnn = model.kind() == Kind::Bnn;
    if bnn {
        check_sample_count(job.samples)?;
    } else if job.supervisor.trigger != Trigger::Never {
        bail!(
            "a DNN has no uncertainty to watch: drive it with --trigger never (got {})",
            job.supervisor.trigger
        );
    }
    let lidar = model_lidar(meta, &job.model)?;
    if let Some(asked) = &job.lidar
        && asked != &lidar
    {
        {
            bail!(
                "the sensor configuration asked for differs from the one {} was trained with: \
                 model {}, asked {}",
                job.model.display(),
                serde_json::to_string(&lidar)?,
                serde_json::to_string(asked)?
            );
        }
    }
    if lidar.beams() != model.n_inputs() {
        bail!(
            "{}: the model takes {} inputs but its sensor has {} beams",
            job.model.display(),
            model.n_inputs(),
            lidar.beams()
        );
    }
    let track = load_track(&job.track)?;
    let mut params = job.world.clone();
    params.lidar = lidar.clone();
    params.seed = job.seed;
    let mut world = World::new(track, params.clone()).context("building the world")?;
    let track = world.track().clone();
    let cruise = mph(job.cruise_mph);
    let mut speed = SpeedController::new(longitudinal(cruise))?;
    let mut safety = make_driver(job.safety, cruise)?;
    let mut sup = Supervisor::new(job.supervisor)?;
    let mut predictor = model.predictor(job.seed);
    let n = if bnn { job.samples } else { 1 };
    predictor.reserve(1, n);
    let mut pred = Prediction::default();

    let files = job.out.as_ref().map(|d| output_files(d));
    let mut log = match &files {
        Some(f) => {
            check_free(&f[1..], job.force)?;
            if let Some(dir) = &job.out {
                std::fs::create_dir_all(dir)
                    .with_context(|| format!("cannot create {}", dir.display()))?;
            }
            let meta_rec = LogMetadata {
                kind: LogKind::Drive,
                sensor: serde_json::to_value(&lidar)?,
                car: serde_json::to_value(&params.car)?,
                track: track.name().to_string(),
                seed: job.seed,
                program_version: crate::VERSION.to_string(),
                extra: BTreeMap::from([
                    ("model".to_string(), job.model.display().to_string()),
                    ("trigger".to_string(), job.supervisor.trigger.to_string()),
                    ("job".to_string(), serde_json::to_string(job)?),
                ]),
            };
            let mut w = LogWriter::create(&f[0], &meta_rec, job.force, &LogParams::default())?;
            w.write_track(&track_lines(&track))?;
            Some(w)
        }
        None => None,
    };

    world
        .reset(0.0, 0.0, 0.0, cruise.min(10.0))
        .context("placing the car on the start line")?;
    let limit = job
        .time_limit_s
        .unwrap_or(job.laps as f64 * track.length() / (cruise / 3.0) + 60.0);
    let goal = job.laps as f64 * track.length();
    let angles: Vec<f32> = lidar
        .angles_deg
        .iter()
        .map(|a| a.to_radians() as f32)
        .collect();
    let dt_ns = (params.dt * 1e9).round() as u64;
    let mut ticks = TickLog::default();
    let mut scan: Vec<f32> = Vec::with_capacity(lidar.beams());
    let (mut dist_auto, mut dist_total) = (0.0, 0.0);
    let (mut sum_tp, mut max_tp) = (0.0f64, 0.0f64);
    let mut crash = None;
    let mut lap_time = None;
    let mut tick: u64 = 0;
    let mut mode = Mode::Autonomous;
    while world.laps() < job.laps && world.time() < limit {
        let obs = world.observation();
        scan.clear();
        scan.extend_from_slice(obs.scan);
        let (s, tp, t, v) = (obs.s, obs.track_pos, obs.time, obs.speed);
        predictor.predict_into(&scan, n, &mut pred)?;
        let out = if bnn {
            sup.tick(tick, s, &pred.samples)?
        } else {
            let m = TickMetrics {
                mean: pred.mean as f64,
                std: 0.0,
                cov: 0.0,
                cov_saturated: false,
                odd_count: 0,
            };
            sup.tick_metrics(tick, s, m)?
        };
        if out.mode == Mode::Manual && mode == Mode::Autonomous {
            safety.reset();
        }
        mode = out.mode;
        let (throttle, brake) = speed.longitudinal(&obs);
        let steer = match mode {
            Mode::Autonomous => (pred.mean as f64).clamp(-1.0, 1.0),
            Mode::Manual => safety.act(&obs).steer,
        };
        let action = Action {
            steer,
            throttle,
            brake,
        };
        let manual = mode == Mode::Manual;
        ticks.tick.push(tick);
        ticks.time.push(t);
        ticks.s.push(s);
        let pose = world.pose();
        ticks.x.push(pose.x);
        ticks.y.push(pose.y);
        ticks.track_pos.push(tp);
        ticks.speed.push(v);
        ticks.steer.push(steer);
        ticks.mean.push(out.metrics.mean);
        ticks.std.push(out.metrics.std);
        ticks.cov.push(out.metrics.cov);
        ticks.odd_count.push(out.metrics.odd_count);
        ticks.odd_total.push(out.odd_total);
        ticks.triggered.push(out.triggered);
        ticks.manual.push(manual);
        sum_tp += tp.abs();
        max_tp = max_tp.max(tp.abs());
        let time_ns = tick * dt_ns;
        if let Some(w) = log.as_mut() {
            if let Some(e) = &out.event {
                w.write_handover(
                    time_ns,
                    &HandoverRecord {
                        tick: e.tick,
                        s: e.s,
                        from: e.from.to_string(),
                        to: e.to.to_string(),
                        reason: e.to_string(),
                    },
                )?;
            }
            if tick.is_multiple_of(job.log_every as u64) {
                let command = CommandRecord {
                    tick,
                    steer,
                    throttle,
                    brake,
                    speed: v,
                    track_pos: tp,
                    angle: world.angle(),
                    s,
                    target_speed: speed.last_target(),
                    driver: if manual {
                        safety.name().to_string()
                    } else {
                        kind_name(model.kind()).to_string()
                    },
                };
                w.write_tick(&TickRecord {
                    time_ns,
                    pose: CarPose {
                        x: pose.x,
                        y: pose.y,
                        yaw: pose.yaw,
                    },
                    beam_angles: &angles,
                    ranges: &scan,
                    command: &command,
                })?;
                w.write_uncertainty(
                    time_ns,
                    &UncertaintyRecord {
                        tick,
                        mean: out.metrics.mean,
                        std: out.metrics.std,
                        cov: out.metrics.cov,
                        odd_count: out.metrics.odd_count,
                        odd_total: out.odd_total,
                        mode: mode.to_string(),
                    },
                )?;
            }
        }
        let before = world.progress();
        let ev = world.step(action)?;
        let ds = (world.progress() - before).max(0.0);
        dist_total += ds;
        if !manual {
            dist_auto += ds;
        }
        if let Some(l) = ev.lap {
            lap_time.get_or_insert(l.time);
        }
        tick += 1;
        if let Some(c) = ev.crash {
            crash = Some(CrashInfo {
                s: c.s,
                speed: c.speed,
                time: c.time,
            });
            break;
        }
        if tick.is_multiple_of(5000) {
            on_progress(&DriveProgress {
                fraction: (world.progress() / goal).clamp(0.0, 1.0),
                handovers: sup.summary().handover_count,
                manual,
            });
        }
    }
    let summary = sup.finish(tick, world.s())?;
    let timed_out = crash.is_none() && world.laps() < job.laps;
    let report = DriveReport {
        track: track.name().to_string(),
        track_length_m: track.length(),
        model: job.model.display().to_string(),
        model_kind: kind_name(model.kind()).to_string(),
        trigger: job.supervisor.trigger.to_string(),
        on_ticks: job.supervisor.on_ticks,
        off_ticks: job.supervisor.off_ticks,
        samples: n,
        safety_driver: job.safety.to_string(),
        cruise_speed: cruise,
        seed: job.seed,
        laps_requested: job.laps,
        laps_completed: world.laps(),
        completed: world.laps() >= job.laps,
        lap_time,
        crashed: crash.is_some(),
        crash,
        timed_out,
        off_track_time: world.time_off_track(),
        distance: dist_total,
        time: world.time(),
        ticks: tick,
        handover_count: summary.handover_count,
        handovers: summary
            .handovers
            .iter()
            .map(|h| HandoverSpan {
                start_tick: h.start_tick,
                start_s: h.start_s,
                end_tick: h.end_tick,
                end_s: h.end_s,
                ticks: h.ticks,
            })
            .collect(),
        autonomy_share_distance: if dist_total > 0.0 {
            dist_auto / dist_total
        } else {
            1.0
        },
        autonomy_share_time: if summary.ticks > 0 {
            summary.autonomous_ticks as f64 / summary.ticks as f64
        } else {
            1.0
        },
        mean_abs_track_pos: if tick > 0 { sum_tp / tick as f64 } else { 0.0 },
        max_abs_track_pos: max_tp,
        mean_std: summary.mean_std.unwrap_or(0.0),
        max_std: summary.max_std.unwrap_or(0.0),
        odd_total: summary.odd_total,
        safety_fallbacks: 0,
    };
    if let (Some(w), Some(f)) = (log, &files) {
        w.finish()?;
        write_atomic(&f[1], serde_json::to_string_pretty(&report)?.as_bytes())?;
        write_atomic(&f[2], ticks.to_csv().as_bytes())?;
        write_atomic(&f[3], serde_json::to_string_pretty(job)?.as_bytes())?;
    }
    Ok(DriveOutcome { report, ticks })
}

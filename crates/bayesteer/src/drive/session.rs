//! [`DriveSession`]: one supervised drive, advanced a tick at a time (so a
//! bench, a Python loop or a GUI can drive it), then finished into a report.
//!
//! A tick: scan, predict N MC samples of the steering, let the supervisor
//! see them, steer with the MC mean (autonomous) or the safety driver
//! (manual), hold the speed with the shared controller, log, step.

use std::collections::BTreeMap;
use std::path::PathBuf;

use anyhow::{Context, Result, bail};
use bayesteer_bnn::{Kind, Model, ModelMetadata, Prediction, Predictor};
use bayesteer_sim::driver::{Action, Driver, SpeedController, mph};
use bayesteer_sim::log::{
    CarPose, CommandRecord, HandoverRecord, LogKind, LogMetadata, LogParams, LogWriter, TickRecord,
    UncertaintyRecord,
};
use bayesteer_sim::track::catalog::load_track;
use bayesteer_sim::world::World;
use bayesteer_supervisor::{Mode, Supervisor, TickMetrics, Trigger, check_sample_count};

use super::{CrashInfo, DriveJob, DriveOutcome, DriveProgress, DriveReport, TickLog};
use super::{model_lidar, output_files};
use crate::collect::MAX_SPEED_MPH;
use crate::expert::{longitudinal, make_driver};
use crate::outputs::{check_free, write_atomic};
use crate::scene::track_lines;
use crate::train::kind_name;

fn check_cruise(job: &DriveJob) -> Result<()> {
    if !(job.cruise_mph.is_finite() && job.cruise_mph > 0.0 && job.cruise_mph <= MAX_SPEED_MPH) {
        bail!(
            "cruise speed {} mph is out of range (0, {MAX_SPEED_MPH}]",
            job.cruise_mph
        );
    }
    Ok(())
}

/// Whether the drive goes on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TickStatus {
    /// More ticks to go.
    Running,
    /// The laps are done, the car crashed or the time ran out.
    Done,
}

/// One supervised drive in progress.
pub struct DriveSession {
    job: DriveJob,
    model_kind: Kind,
    world: World,
    speed: SpeedController,
    safety: Box<dyn Driver + Send>,
    sup: Supervisor,
    predictor: Predictor,
    pred: Prediction,
    n: usize,
    log: Option<LogWriter>,
    files: Option<[PathBuf; 4]>,
    angles: Vec<f32>,
    scan: Vec<f32>,
    dt_ns: u64,
    limit: f64,
    goal: f64,
    ticks: TickLog,
    dist_auto: f64,
    dist_total: f64,
    sum_tp: f64,
    max_tp: f64,
    crash: Option<CrashInfo>,
    lap_time: Option<f64>,
    tick: u64,
    mode: Mode,
    done: bool,
}

impl DriveSession {
    /// Checks the job against the model, builds the world and the
    /// supervisor, opens the log and puts the car on the start line. The
    /// safety driver is the job's (`pid` or `mpc`).
    pub fn new(job: &DriveJob, model: &Model, meta: &ModelMetadata) -> Result<DriveSession> {
        check_cruise(job)?;
        let safety = make_driver(job.safety, mph(job.cruise_mph))?;
        Self::with_safety(job, model, meta, safety)
    }

    /// As [`DriveSession::new`], with any [`Driver`] as the safety driver
    /// (a Python callable, a person at a joystick); it steers only, the
    /// shared speed controller keeps the throttle and brake. The job's
    /// `safety` field is then unused.
    pub fn with_safety(
        job: &DriveJob,
        model: &Model,
        meta: &ModelMetadata,
        safety: Box<dyn Driver + Send>,
    ) -> Result<DriveSession> {
        job.supervisor.validate()?;
        if job.laps == 0 {
            bail!("laps must be at least 1");
        }
        check_cruise(job)?;
        if job.log_every == 0 {
            bail!("log_every must be at least 1");
        }
        if let Some(t) = job.time_limit_s
            && !(t.is_finite() && t > 0.0)
        {
            bail!("time limit must be a positive number of seconds, got {t}");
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
            bail!(
                "the sensor configuration asked for differs from the one {} was trained with: \
                 model {}, asked {}",
                job.model.display(),
                serde_json::to_string(&lidar)?,
                serde_json::to_string(asked)?
            );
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
        if let Some(sd) = job.lidar_noise_std {
            if !(sd.is_finite() && sd >= 0.0) {
                bail!("lidar_noise_std must be a finite number >= 0, got {sd}");
            }
            params.lidar.noise = sd > 0.0;
            params.lidar.noise_std = sd;
        }
        let mut world = World::new(track, params.clone()).context("building the world")?;
        let track = world.track().clone();
        let cruise = mph(job.cruise_mph);
        let files = job.out.as_ref().map(|d| output_files(d));
        let log = match &files {
            Some(f) => {
                check_free(&f[1..], job.force)?;
                if let Some(dir) = &job.out {
                    std::fs::create_dir_all(dir)
                        .with_context(|| format!("cannot create the folder {}", dir.display()))?;
                }
                let record = LogMetadata {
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
                let mut w = LogWriter::create(&f[0], &record, job.force, &LogParams::default())?;
                w.write_track(&track_lines(&track))?;
                Some(w)
            }
            None => None,
        };
        let start = job.start.unwrap_or(super::StartPose {
            lateral_m: 0.0,
            heading_error_rad: 0.0,
            speed_mps: cruise.min(10.0),
        });
        world
            .reset(
                0.0,
                start.lateral_m,
                start.heading_error_rad,
                start.speed_mps,
            )
            .context("placing the car on the start line")?;
        let n = if bnn { job.samples } else { 1 };
        let mut predictor = model.predictor(job.seed);
        predictor.reserve(1, n);
        Ok(DriveSession {
            model_kind: model.kind(),
            speed: SpeedController::new(longitudinal(cruise))?,
            safety,
            sup: bayesteer_supervisor::Supervisor::new(job.supervisor)?,
            predictor,
            pred: Prediction::default(),
            n,
            log,
            files,
            angles: lidar
                .angles_deg
                .iter()
                .map(|a| a.to_radians() as f32)
                .collect(),
            scan: Vec::with_capacity(lidar.beams()),
            dt_ns: (params.dt * 1e9).round() as u64,
            limit: job
                .time_limit_s
                .unwrap_or(job.laps as f64 * track.length() / (cruise / 3.0) + 60.0),
            goal: job.laps as f64 * track.length(),
            ticks: TickLog::default(),
            dist_auto: 0.0,
            dist_total: 0.0,
            sum_tp: 0.0,
            max_tp: 0.0,
            crash: None,
            lap_time: None,
            tick: 0,
            mode: Mode::Autonomous,
            done: false,
            world,
            job: job.clone(),
        })
    }

    /// Ticks driven so far.
    pub fn ticks(&self) -> u64 {
        self.tick
    }

    /// The world (pose, speed, events so far).
    pub fn world(&self) -> &World {
        &self.world
    }

    /// Who drives now.
    pub fn mode(&self) -> Mode {
        self.mode
    }

    /// The per-tick record so far.
    pub fn tick_log(&self) -> &TickLog {
        &self.ticks
    }

    /// Where the drive is.
    pub fn progress(&self) -> DriveProgress {
        DriveProgress {
            fraction: (self.world.progress() / self.goal).clamp(0.0, 1.0),
            handovers: self.sup.summary().handover_count,
            manual: self.mode == Mode::Manual,
        }
    }

    /// Drives one control tick.
    pub fn tick(&mut self) -> Result<TickStatus> {
        if self.done || self.world.laps() >= self.job.laps || self.world.time() >= self.limit {
            self.done = true;
            return Ok(TickStatus::Done);
        }
        let tick = self.tick;
        let obs = self.world.observation();
        self.scan.clear();
        self.scan.extend_from_slice(obs.scan);
        let (s, tp, t, v) = (obs.s, obs.track_pos, obs.time, obs.speed);
        let out = if self.job.safety_only {
            // The network is not consulted: a zero tick keeps the
            // supervisor's (never triggered) count of ticks.
            let m = TickMetrics {
                mean: 0.0,
                std: 0.0,
                cov: 0.0,
                cov_saturated: false,
                odd_count: 0,
            };
            self.sup.tick_metrics(tick, s, m)?
        } else if self.model_kind == Kind::Bnn {
            self.predictor
                .predict_into(&self.scan, self.n, &mut self.pred)?;
            self.sup.tick(tick, s, &self.pred.samples)?
        } else {
            self.predictor
                .predict_into(&self.scan, self.n, &mut self.pred)?;
            let m = TickMetrics {
                mean: self.pred.mean as f64,
                std: 0.0,
                cov: 0.0,
                cov_saturated: false,
                odd_count: 0,
            };
            self.sup.tick_metrics(tick, s, m)?
        };
        if out.mode == Mode::Manual && self.mode == Mode::Autonomous && !self.job.safety_only {
            self.safety.reset();
        }
        self.mode = if self.job.safety_only {
            Mode::Manual
        } else {
            out.mode
        };
        let manual = self.mode == Mode::Manual;
        let (throttle, brake) = self.speed.longitudinal(&obs);
        let steer = if manual {
            self.safety.act(&obs).steer
        } else {
            (self.pred.mean as f64).clamp(-1.0, 1.0)
        };
        let action = Action {
            steer,
            throttle,
            brake,
        };
        let pose = self.world.pose();
        let tl = &mut self.ticks;
        tl.tick.push(tick);
        tl.time.push(t);
        tl.s.push(s);
        tl.x.push(pose.x);
        tl.y.push(pose.y);
        tl.track_pos.push(tp);
        tl.speed.push(v);
        tl.steer.push(steer);
        tl.mean.push(out.metrics.mean);
        tl.std.push(out.metrics.std);
        tl.cov.push(out.metrics.cov);
        tl.odd_count.push(out.metrics.odd_count);
        tl.odd_total.push(out.odd_total);
        tl.triggered.push(out.triggered);
        tl.manual.push(manual);
        self.sum_tp += tp.abs();
        self.max_tp = self.max_tp.max(tp.abs());
        let time_ns = tick * self.dt_ns;
        if let Some(w) = self.log.as_mut() {
            if let Some(e) = &out.event {
                let record = HandoverRecord {
                    tick: e.tick,
                    s: e.s,
                    from: e.from.to_string(),
                    to: e.to.to_string(),
                    reason: e.to_string(),
                };
                w.write_handover(time_ns, &record)?;
            }
            if tick.is_multiple_of(self.job.log_every as u64) {
                let driver = if manual {
                    self.safety.name()
                } else {
                    kind_name(self.model_kind)
                };
                let command = CommandRecord {
                    tick,
                    steer,
                    throttle,
                    brake,
                    speed: v,
                    track_pos: tp,
                    angle: self.world.angle(),
                    s,
                    target_speed: self.speed.last_target(),
                    driver: driver.to_string(),
                };
                w.write_tick(&TickRecord {
                    time_ns,
                    pose: CarPose {
                        x: pose.x,
                        y: pose.y,
                        yaw: pose.yaw,
                    },
                    beam_angles: &self.angles,
                    ranges: &self.scan,
                    command: &command,
                })?;
                let record = UncertaintyRecord {
                    tick,
                    mean: out.metrics.mean,
                    std: out.metrics.std,
                    cov: out.metrics.cov,
                    odd_count: out.metrics.odd_count,
                    odd_total: out.odd_total,
                    mode: self.mode.to_string(),
                };
                w.write_uncertainty(time_ns, &record)?;
            }
        }
        let before = self.world.progress();
        let ev = self.world.step(action)?;
        let ds = (self.world.progress() - before).max(0.0);
        self.dist_total += ds;
        if !manual {
            self.dist_auto += ds;
        }
        if let Some(l) = ev.lap {
            self.lap_time.get_or_insert(l.time);
        }
        self.tick += 1;
        if let Some(c) = ev.crash {
            self.crash = Some(CrashInfo {
                s: c.s,
                speed: c.speed,
                time: c.time,
            });
            self.done = true;
            return Ok(TickStatus::Done);
        }
        Ok(TickStatus::Running)
    }

    /// Ends the drive: the report, and the output files when the job has a
    /// folder.
    pub fn finish(mut self) -> Result<DriveOutcome> {
        let summary = self.sup.finish(self.tick, self.world.s())?;
        let (w, job, tick) = (&self.world, &self.job, self.tick);
        let report = DriveReport {
            track: w.track().name().to_string(),
            track_length_m: w.track().length(),
            model: if job.safety_only {
                "-".to_string()
            } else {
                job.model.display().to_string()
            },
            model_kind: if job.safety_only {
                "none"
            } else {
                kind_name(self.model_kind)
            }
            .to_string(),
            trigger: job.supervisor.trigger.to_string(),
            on_ticks: job.supervisor.on_ticks,
            off_ticks: job.supervisor.off_ticks,
            samples: self.n,
            safety_driver: self.safety.name().to_string(),
            cruise_speed: mph(job.cruise_mph),
            seed: job.seed,
            laps_requested: job.laps,
            laps_completed: w.laps(),
            completed: w.laps() >= job.laps,
            lap_time: self.lap_time,
            crashed: self.crash.is_some(),
            crash: self.crash,
            timed_out: self.crash.is_none() && w.laps() < job.laps,
            off_track_time: w.time_off_track(),
            distance: self.dist_total,
            time: w.time(),
            ticks: tick,
            handover_count: summary.handover_count,
            handovers: summary.handovers.clone(),
            autonomy_share_distance: if self.dist_total > 0.0 {
                self.dist_auto / self.dist_total
            } else {
                1.0
            },
            autonomy_share_time: if job.safety_only {
                0.0
            } else if summary.ticks > 0 {
                summary.autonomous_ticks as f64 / summary.ticks as f64
            } else {
                1.0
            },
            mean_abs_track_pos: if tick > 0 {
                self.sum_tp / tick as f64
            } else {
                0.0
            },
            max_abs_track_pos: self.max_tp,
            mean_std: summary.mean_std.unwrap_or(0.0),
            max_std: summary.max_std.unwrap_or(0.0),
            odd_total: summary.odd_total,
            safety_fallbacks: 0,
            cov_saturated_ticks: summary.cov_saturated_ticks,
        };
        if let (Some(log), Some(f)) = (self.log.take(), &self.files) {
            log.finish()?;
            write_atomic(&f[1], serde_json::to_string_pretty(&report)?.as_bytes())?;
            write_atomic(&f[2], self.ticks.to_csv().as_bytes())?;
            write_atomic(&f[3], serde_json::to_string_pretty(&self.job)?.as_bytes())?;
        }
        Ok(DriveOutcome {
            report,
            ticks: self.ticks,
        })
    }
}

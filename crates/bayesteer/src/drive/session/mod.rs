//! [`DriveSession`]: one supervised drive, advanced a tick at a time (so a
//! bench, a Python loop or a GUI can drive it), then finished into a report.
//!
//! A tick: scan (with the job's sensor faults applied), check the scan is
//! possible at all (when a supervisor watches: an impossible one hands over
//! at once and the network is not asked), predict N MC samples of the
//! steering, let the supervisor see them, steer with the MC mean
//! (autonomous) or the safety driver (manual), hold the speed with the
//! shared controller, log, step.

use std::collections::BTreeMap;

use anyhow::{Context, Result, bail};
use bayesteer_bnn::{
    Kind, Model, ModelMetadata, Prediction, Predictor, RiskPredictor, RiskScratch,
};
use bayesteer_log::{CommandRecord, LogKind, LogMetadata, LogParams, LogWriter, TickRecord};
use bayesteer_sim::driver::{Action, CarDrivers, Driver, SpeedController, mph};
use bayesteer_sim::lidar::FaultInjector;
use bayesteer_sim::track::catalog::load_track;
use bayesteer_sim::world::World;
use bayesteer_supervisor::{
    HandBack, Mode, SensorHealth, Supervisor, TickContext, TickMetrics, Trigger, check_sample_count,
};

use super::records::{HandoverRecord, UncertaintyRecord, write_handover, write_uncertainty};
use super::tick_inputs::{HAND_BACK_LOOKAHEAD_M, max_curvature_ahead, tick_metrics};
use super::{CrashInfo, DriveJob, DriveProgress, TickLog, UnreadableScan};
use super::{DriveFiles, model_lidar};
use crate::collect::MAX_SPEED_MPH;
use crate::expert::make_driver;
use crate::outputs::check_free;
use crate::scene::track_lines;

mod finish;

/// Mixed into the job's seed for the fault injector's own RNG.
const FAULT_SEED: u64 = 0x5e45_0f4a_u64;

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
    /// The safety driver took the speed at the last handover (takeover mode).
    safety_owns_speed: bool,
    supervisor: Supervisor,
    /// The steering the safety driver applied on the last tick it drove.
    last_safety_steer: Option<f64>,
    predictor: Predictor,
    prediction: Prediction,
    /// The failure predictor, when the trigger reads its probability.
    risk: Option<(RiskPredictor, RiskScratch)>,
    /// Samples asked of the predictor per tick (the ensemble's members, 1
    /// for the DNN).
    samples_per_tick: usize,
    log: Option<LogWriter>,
    files: Option<DriveFiles>,
    beam_angles_rad: Vec<f32>,
    scan: Vec<f32>,
    faults: FaultInjector,
    /// The scan before the faults (kept only when there are faults).
    clean_scan: Vec<f32>,
    /// The scan check (`None` when the network is never consulted).
    health: Option<SensorHealth>,
    /// A supervisor watches (the trigger is not `never`).
    supervised: bool,
    /// The predictor has predicted at least once (there is a command to hold).
    predicted: bool,
    /// Network alone: ticks whose impossible scan made it hold its command.
    held_ticks: u64,
    dt_ns: u64,
    time_limit_s: f64,
    /// The distance of the laps asked for, m.
    goal_distance_m: f64,
    tick_log: TickLog,
    /// Distance driven with the network at the wheel, m.
    autonomous_distance_m: f64,
    /// Distance driven, m.
    distance_m: f64,
    /// Sum over the ticks of |trackPos|.
    abs_track_pos_sum: f64,
    /// Largest |trackPos| so far.
    max_abs_track_pos: f64,
    crash: Option<CrashInfo>,
    lap_time_s: Option<f64>,
    /// Ticks driven so far (the index of the next tick).
    ticks_driven: u64,
    mode: Mode,
    done: bool,
}

impl DriveSession {
    /// Checks the job against the model, builds the world and the
    /// supervisor, opens the log and puts the car on the start line. The
    /// safety driver is the job's (`pid` or `mpc`).
    pub fn new(job: &DriveJob, model: &Model, meta: &ModelMetadata) -> Result<DriveSession> {
        check_cruise(job)?;
        let safety = make_driver(job.safety, &job.world.car, mph(job.cruise_mph))?;
        Self::with_safety(job, model, meta, safety)
    }

    /// As [`DriveSession::new`], with any [`Driver`] as the safety driver
    /// (a Python callable, a person at a joystick); it steers only, the
    /// shared speed controller keeps the throttle and brake, unless its
    /// [`Driver::take_over`] says it takes the speed. The job's `safety`
    /// field is then unused.
    pub fn with_safety(
        job: &DriveJob,
        model: &Model,
        meta: &ModelMetadata,
        safety: Box<dyn Driver + Send>,
    ) -> Result<DriveSession> {
        // `calibrated:ALPHA` becomes `std:T` from the model's stored
        // calibration; the session, its report and job.json hold the
        // resolved trigger, so a rerun from job.json drives the same.
        let mut resolved = job.clone();
        resolved.supervisor.trigger = crate::calibrate::resolve_trigger(
            &job.supervisor.trigger,
            model,
            meta,
            &job.model.display().to_string(),
            job.estimator,
            job.samples,
        )
        .with_context(|| format!("trigger `{}`", job.supervisor.trigger))?;
        let job = &resolved;
        job.supervisor.validate()?;
        let risk = if job.supervisor.trigger.needs_risk() {
            let name = job.model.display().to_string();
            let p = crate::risk::predictor_for(model, meta, &name, job.estimator, job.samples)
                .with_context(|| format!("trigger `{}`", job.supervisor.trigger))?;
            Some((p.clone(), RiskScratch::default()))
        } else {
            None
        };
        if job.laps == 0 {
            bail!("laps must be at least 1");
        }
        check_cruise(job)?;
        if job.log_every == 0 {
            bail!("log_every must be at least 1");
        }
        if job.ticks_csv_every == 0 {
            bail!("ticks_csv_every must be at least 1");
        }
        if let Some(t) = job.time_limit_s
            && !(t.is_finite() && t > 0.0)
        {
            bail!("time limit must be a positive number of seconds, got {t}");
        }
        let samples_per_tick = crate::calibrate::samples_per_tick(model, job.samples);
        let moments = job.estimator == bayesteer_bnn::Estimator::Moments;
        if model.kind() != Kind::Dnn && !moments {
            check_sample_count(samples_per_tick)?;
        } else if model.kind() == Kind::Dnn
            && !job
                .supervisor
                .trigger
                .parts()
                .iter()
                .all(|p| matches!(p, Trigger::Never | Trigger::RiskAbove { .. }))
        {
            // A failure predictor reads the scan, so it can watch a DNN.
            bail!(
                "a DNN has no uncertainty to watch: drive it with --trigger never, or with a \
                 failure predictor's risk:H (bayesteer train-risk) (got {})",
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
        let faults = FaultInjector::new(
            job.faults.clone(),
            lidar.beams(),
            lidar.range,
            lidar.noise_std,
            lidar.noise,
            job.seed ^ FAULT_SEED,
        )?;
        let health = if job.safety_only {
            None
        } else {
            Some(SensorHealth::new(lidar.beams(), lidar.plausible_max())?)
        };
        let supervised = job.supervisor.trigger != Trigger::Never;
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
        let files = job.write_dir().map(DriveFiles::in_dir);
        let log = match &files {
            Some(f) => {
                check_free(&f.written_at_finish(), job.force)?;
                if let Some(dir) = job.write_dir() {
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
                let params = LogParams {
                    encoding: job.log_encoding,
                    ..LogParams::default()
                };
                let mut w = LogWriter::create(&f.mcap, &record, job.force, &params)?;
                w.write_track(&track_lines(&track))?;
                Some(w)
            }
            None => None,
        };
        let start = job.start_pose();
        world
            .reset(
                0.0,
                start.lateral_m,
                start.heading_error_rad,
                start.speed_mps,
            )
            .context("placing the car on the start line")?;
        let mut predictor = model
            .predictor_with(job.seed, job.estimator)
            .with_context(|| format!("{}", job.model.display()))?;
        predictor.reserve(1, samples_per_tick);
        if job.novelty {
            predictor
                .set_novelty(model, true)
                .with_context(|| format!("novelty of {}", job.model.display()))?;
        }
        Ok(DriveSession {
            model_kind: model.kind(),
            speed: CarDrivers::for_car(&params.car, cruise).speed_controller()?,
            safety,
            safety_owns_speed: false,
            supervisor: Supervisor::new(job.supervisor.clone())?,
            last_safety_steer: None,
            predictor,
            prediction: Prediction::default(),
            risk,
            samples_per_tick,
            log,
            files,
            beam_angles_rad: lidar
                .angles_deg
                .iter()
                .map(|a| a.to_radians() as f32)
                .collect(),
            scan: Vec::with_capacity(lidar.beams()),
            faults,
            clean_scan: Vec::new(),
            health,
            supervised,
            predicted: false,
            held_ticks: 0,
            dt_ns: (params.dt * 1e9).round() as u64,
            time_limit_s: job.effective_time_limit_s(track.length()),
            goal_distance_m: f64::from(job.laps) * track.length(),
            tick_log: TickLog::default(),
            autonomous_distance_m: 0.0,
            distance_m: 0.0,
            abs_track_pos_sum: 0.0,
            max_abs_track_pos: 0.0,
            crash: None,
            lap_time_s: None,
            ticks_driven: 0,
            mode: Mode::Autonomous,
            done: false,
            world,
            job: job.clone(),
        })
    }

    /// Ticks driven so far.
    pub fn ticks(&self) -> u64 {
        self.ticks_driven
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
        &self.tick_log
    }

    /// Where the drive is.
    pub fn progress(&self) -> DriveProgress {
        DriveProgress {
            fraction: (self.world.progress() / self.goal_distance_m).clamp(0.0, 1.0),
            handovers: self.supervisor.summary().handover_count,
            manual: self.mode == Mode::Manual,
        }
    }

    /// Drives one control tick.
    pub fn tick(&mut self) -> Result<TickStatus> {
        if self.done || self.world.laps() >= self.job.laps || self.world.time() >= self.time_limit_s
        {
            self.done = true;
            return Ok(TickStatus::Done);
        }
        let tick = self.ticks_driven;
        let obs = self.world.observation();
        let (s, tp, t, v) = (obs.s, obs.track_pos, obs.time, obs.speed);
        self.scan.clear();
        self.scan.extend_from_slice(obs.scan);
        if !self.faults.is_empty() {
            self.clean_scan.clear();
            self.clean_scan.extend_from_slice(obs.scan);
            self.faults.apply(t, &mut self.scan);
        }
        let bad_scan = self.health.and_then(|h| h.check(&self.scan));
        // the network alone, handed an impossible scan: not asked, its last
        // command held (UnreadableScan::Hold)
        let hold = bad_scan.is_some()
            && !self.supervised
            && self.job.unreadable_scan == UnreadableScan::Hold;
        if hold {
            self.held_ticks += 1;
        }
        let mut tick_risk = None;
        let out = if let Some(fault) = bad_scan.filter(|_| self.supervised) {
            self.supervisor.sensor_fault(tick, s, fault)?
        } else {
            let m = if self.job.safety_only || (hold && !self.predicted) {
                // The network is not consulted: a zero tick keeps the
                // supervisor's (never triggered) count of ticks.
                TickMetrics {
                    mean: 0.0,
                    std: 0.0,
                    cov: 0.0,
                    cov_saturated: false,
                    odd_count: 0,
                }
            } else {
                if !hold {
                    self.predictor
                        .predict_into(&self.scan, self.samples_per_tick, &mut self.prediction)
                        .with_context(|| {
                            format!("tick {tick} (t = {t:.3} s): the network cannot read the scan")
                        })?;
                    self.predicted = true;
                }
                // a held tick repeats the held prediction's metrics
                tick_metrics(self.model_kind, &self.prediction)?
            };
            let risk = match &mut self.risk {
                Some((p, scratch)) => Some(p.probability(&self.scan, m.mean, m.std, scratch)?),
                None => None,
            };
            tick_risk = risk;
            let ctx = TickContext {
                risk,
                safety_steer: self.last_safety_steer,
                curvature_ahead: match self.supervisor.config().hand_back {
                    HandBack::Clear => None,
                    HandBack::Agree { .. } => {
                        Some(max_curvature_ahead(obs.track, s, HAND_BACK_LOOKAHEAD_M))
                    }
                },
                // No wheel back while the safety driver still brakes or
                // recovers the line after its takeover.
                safety_busy: self.mode == Mode::Manual && self.safety.recovering(),
            };
            self.supervisor.tick_with(tick, s, m, &ctx)?
        };
        if out.mode == Mode::Manual && self.mode == Mode::Autonomous && !self.job.safety_only {
            // Takeover mode: the safety driver owns the speed until it has
            // recovered the line; off, it steers only.
            self.safety_owns_speed = if self.job.takeover {
                self.safety.take_over()
            } else {
                self.safety.reset();
                false
            };
        }
        self.mode = if self.job.safety_only {
            Mode::Manual
        } else {
            out.mode
        };
        let manual = self.mode == Mode::Manual;
        let (mut throttle, mut brake) = self.speed.longitudinal(&obs);
        let (mut fell_back, mut responding) = (false, false);
        let steer = if manual {
            let a = self.safety.act(&obs);
            (fell_back, responding) = (self.safety.fell_back(), self.safety.responding());
            if self.safety_owns_speed {
                (throttle, brake) = (a.throttle, a.brake);
            }
            self.last_safety_steer = Some(a.steer);
            a.steer
        } else {
            (self.prediction.mean as f64).clamp(-1.0, 1.0)
        };
        let action = Action {
            steer,
            throttle,
            brake,
        };
        let pose = self.world.pose();
        // the per-tick record, unless the job drives too long to keep it
        if self.job.keep_ticks {
            let tl = &mut self.tick_log;
            tl.tick.push(tick);
            tl.time.push(t);
            tl.s.push(s);
            tl.x.push(pose.x);
            tl.y.push(pose.y);
            tl.track_pos.push(tp);
            tl.speed.push(v);
            tl.steer.push(steer);
            // A tick whose scan was impossible measured nothing.
            let unmeasured = |v: f64| {
                if out.sensor.is_some() || hold {
                    f64::NAN
                } else {
                    v
                }
            };
            tl.mean.push(unmeasured(out.metrics.mean));
            tl.std.push(unmeasured(out.metrics.std));
            tl.cov.push(unmeasured(out.metrics.cov));
            tl.risk.push(tick_risk.map_or(f64::NAN, unmeasured));
            tl.odd_count.push(out.metrics.odd_count);
            tl.odd_total.push(out.odd_total);
            tl.triggered.push(out.triggered);
            tl.manual.push(manual);
            tl.safety_fallback.push(fell_back);
            tl.safety_first_response.push(responding);
            // none where the estimator gives none (or the network was not
            // asked: no prediction, no signals)
            let signal = |v: Option<f32>| v.map_or(f64::NAN, |v| unmeasured(f64::from(v)));
            let sig = &self.prediction.signals;
            tl.disagreement.push(signal(sig.disagreement));
            tl.mutual_information.push(signal(sig.mutual_information));
            tl.novelty_mahalanobis
                .push(signal(sig.novelty.map(|n| n.mahalanobis)));
            tl.novelty_knn.push(signal(sig.novelty.map(|n| n.knn)));
        }
        self.abs_track_pos_sum += tp.abs();
        self.max_abs_track_pos = self.max_abs_track_pos.max(tp.abs());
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
                write_handover(w, time_ns, &record)?;
            }
            if tick.is_multiple_of(self.job.log_every as u64) {
                let driver = match (manual, fell_back, responding) {
                    (true, true, _) => format!("{}:pid-fallback", self.safety.name()),
                    (true, false, true) => format!("{}:first-response", self.safety.name()),
                    (true, false, false) => self.safety.name().to_string(),
                    (false, ..) => self.model_kind.as_str().to_string(),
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
                    driver,
                };
                w.write_tick(&TickRecord {
                    time_ns,
                    x: pose.x,
                    y: pose.y,
                    yaw: pose.yaw,
                    beam_angles: &self.beam_angles_rad,
                    // An impossible scan cannot go into a LaserScan: the
                    // undamaged one is logged, the handover names the fault
                    // (the safety driver alone checks no scan: a NaN beam
                    // is impossible whoever drives).
                    ranges: if bad_scan.is_some() || self.scan.iter().any(|r| !r.is_finite()) {
                        &self.clean_scan
                    } else {
                        &self.scan
                    },
                    command: &command,
                })?;
                let record = UncertaintyRecord {
                    tick,
                    mean: out.metrics.mean,
                    std: out.metrics.std,
                    cov: out.metrics.cov,
                    risk: tick_risk,
                    odd_count: out.metrics.odd_count,
                    odd_total: out.odd_total,
                    mode: self.mode.to_string(),
                };
                if out.sensor.is_none() && !hold {
                    write_uncertainty(w, time_ns, &record)?;
                }
            }
        }
        let before = self.world.progress();
        let ev = self.world.step(action)?;
        let ds = (self.world.progress() - before).max(0.0);
        self.distance_m += ds;
        if !manual {
            self.autonomous_distance_m += ds;
        }
        if let Some(l) = ev.lap {
            self.lap_time_s.get_or_insert(l.time);
        }
        self.ticks_driven += 1;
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
}

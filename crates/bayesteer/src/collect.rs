//! The `collect` pipeline: an expert drives a track once per cruise speed
//! (and start offset), and every k-th tick's scan and command go to an MCAP
//! dataset. Optional perturbation runs nudge the car off the racing line
//! and record the expert's recovery, which a clean expert never shows.
//!
//! One dataset may cover several tracks and their variants (the width
//! scaled, the mirror image: [`TrackVariant`]): a run per track, variant,
//! speed and offset, in that order. With a [`Learner`] (DAgger), a network
//! steers on the ticks the mixing gives it while the expert still labels
//! every recorded tick with the steering it would give.

use std::collections::BTreeMap;
use std::path::PathBuf;

use anyhow::{Context, Result, bail};
use bayesteer_log::{
    CommandRecord, LogEncoding, LogKind, LogMetadata, LogParams, LogWriter, TickRecord,
};
use bayesteer_sim::driver::{CarDrivers, mph};
use bayesteer_sim::track::catalog::load_track;
use bayesteer_sim::track::{Track, TrackVariant};
use bayesteer_sim::world::{World, WorldParams};
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};
use serde::{Deserialize, Serialize};

use crate::expert::{ExpertKind, make_driver};
use crate::scene::track_lines;

/// Highest cruise speed accepted, mph.
pub const MAX_SPEED_MPH: f64 = 120.0;

/// The speed a run starts at when no start is asked for, m/s (or the
/// cruise speed if lower): the car is rolling, the first ticks are driving.
pub const START_SPEED_MPS: f64 = 10.0;

/// Ticks between progress reports of a run (4 s of simulated driving).
const PROGRESS_EVERY_TICKS: u64 = 2000;

/// Nudges that push the car off the racing line so the expert's recovery
/// is recorded.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PerturbParams {
    /// Mean distance between nudges, m.
    pub interval_m: f64,
    /// Length of one nudge, s.
    pub duration_s: f64,
    /// Largest steering offset added during a nudge.
    pub max_steer: f64,
    /// Record the ticks of the nudge itself (the perturbed commands are
    /// not expert steering, so off by default).
    pub record_during: bool,
}

impl Default for PerturbParams {
    fn default() -> Self {
        PerturbParams {
            interval_m: 150.0,
            duration_s: 0.4,
            max_steer: 0.25,
            record_during: false,
        }
    }
}

impl PerturbParams {
    /// Checks the numbers: interval and duration positive, the steering
    /// offset in (0, 1].
    pub fn validate(&self) -> Result<()> {
        if !(self.interval_m > 0.0
            && self.duration_s > 0.0
            && self.max_steer > 0.0
            && self.max_steer <= 1.0)
        {
            bail!("perturbation: interval and duration must be positive, max_steer in (0, 1]");
        }
        Ok(())
    }
}

/// What to collect.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CollectJob {
    /// Track name or path, or several separated by commas (one dataset
    /// covers them all).
    pub track: String,
    /// Factors on each track's width, one set of runs each (default `[1]`).
    pub width_scales: Vec<f64>,
    /// Also drive the mirror image of every track (and width scale).
    pub mirror: bool,
    /// Cruise speeds, mph, one run each.
    pub speeds_mph: Vec<f64>,
    /// Laps per run.
    pub laps: u32,
    /// The expert.
    pub driver: ExpertKind,
    /// Seed of the world (LIDAR noise) and of the perturbations.
    pub seed: u64,
    /// Record every this many ticks (1 = every 2 ms tick).
    pub every: u32,
    /// Start offsets from the centreline, m (one run per speed and offset).
    pub start_offsets: Vec<f64>,
    /// Perturbation runs (off, as in the paper, when absent).
    pub perturb: Option<PerturbParams>,
    /// World, car and LIDAR parameters.
    pub world: WorldParams,
    /// A run ends after this many simulated seconds per lap even if the
    /// lap is not done.
    pub time_per_lap_s: f64,
    /// The dataset file.
    pub out: PathBuf,
    /// How the dataset encodes its messages: `protobuf` (compact, the
    /// default) or `json`.
    #[serde(default)]
    pub log_encoding: LogEncoding,
    /// Replace an existing file.
    pub force: bool,
}

impl Default for CollectJob {
    fn default() -> Self {
        CollectJob {
            track: "torcs:forza".into(),
            width_scales: vec![1.0],
            mirror: false,
            speeds_mph: vec![40.0, 50.0, 60.0, 70.0],
            laps: 1,
            driver: ExpertKind::Pid,
            seed: 0,
            every: 1,
            start_offsets: vec![0.0],
            perturb: None,
            world: WorldParams::default(),
            time_per_lap_s: 900.0,
            out: PathBuf::from("data/dataset.mcap"),
            log_encoding: LogEncoding::default(),
            force: false,
        }
    }
}

/// Where a run is, for progress bars.
#[derive(Debug, Clone, Copy)]
pub struct CollectProgress {
    /// Run index (0-based) and count.
    pub run: usize,
    /// Number of runs.
    pub runs: usize,
    /// Cruise speed of the run, mph.
    pub speed_mph: f64,
    /// Laps completed in this run.
    pub lap: u32,
    /// Fraction of the run done, 0..1.
    pub fraction: f64,
    /// Samples written so far (all runs).
    pub samples: u64,
}

/// How one run went.
#[derive(Debug, Clone, Serialize)]
pub struct RunSummary {
    /// The track driven, with its variant in the name.
    pub track: String,
    /// Cruise speed, mph.
    pub speed_mph: f64,
    /// Start offset, m.
    pub start_offset: f64,
    /// Laps completed.
    pub laps: u32,
    /// Samples recorded.
    pub samples: u64,
    /// Where the car crashed, if it did.
    pub crash_s: Option<f64>,
    /// Time spent off the main track, s.
    pub off_track_s: f64,
    /// Mean |trackPos| over the run.
    pub mean_abs_track_pos: f64,
}

/// What `collect` wrote.
#[derive(Debug, Clone, Serialize)]
pub struct CollectSummary {
    /// The dataset file.
    pub out: PathBuf,
    /// Samples in it.
    pub samples: u64,
    /// One entry per run.
    pub runs: Vec<RunSummary>,
}

impl CollectJob {
    /// The track names of the job, in order.
    pub fn tracks(&self) -> Vec<&str> {
        self.track.split(',').map(str::trim).collect()
    }

    /// The variants every track is driven in, in order.
    pub fn variants(&self) -> Vec<TrackVariant> {
        let mirrors: &[bool] = if self.mirror {
            &[false, true]
        } else {
            &[false]
        };
        self.width_scales
            .iter()
            .flat_map(|&width_scale| {
                mirrors.iter().map(move |&mirrored| TrackVariant {
                    width_scale,
                    mirrored,
                })
            })
            .collect()
    }

    /// Loads every track of the job in every variant, naming the first
    /// that fails.
    pub fn load_tracks(&self) -> Result<Vec<Track>> {
        let mut out = Vec::new();
        for name in self.tracks() {
            let base = load_track(name).with_context(|| format!("loading track {name:?}"))?;
            for v in self.variants() {
                if v.is_identity() {
                    out.push(base.clone());
                } else {
                    let spec = v.apply(base.spec())?;
                    out.push(
                        Track::new(spec)
                            .with_context(|| format!("building {name}{}", v.suffix()))?,
                    );
                }
            }
        }
        Ok(out)
    }

    /// Checks the job's numbers, naming the first bad one.
    pub fn validate(&self) -> Result<()> {
        if self.tracks().iter().any(|t| t.is_empty()) {
            bail!("track: an empty track name in {:?}", self.track);
        }
        if self.width_scales.is_empty() {
            bail!("width_scales: give at least one factor (1 keeps the width)");
        }
        for &k in &self.width_scales {
            TrackVariant {
                width_scale: k,
                mirrored: false,
            }
            .validate()?;
        }
        if self.speeds_mph.is_empty() {
            bail!("no speeds given");
        }
        for &v in &self.speeds_mph {
            if !(v.is_finite() && v > 0.0 && v <= MAX_SPEED_MPH) {
                bail!(
                    "speed {v} mph is out of range: expected more than 0 and at most {MAX_SPEED_MPH} mph"
                );
            }
        }
        if self.laps == 0 {
            bail!("laps must be at least 1");
        }
        if self.every == 0 {
            bail!("--every must be at least 1 (record every k-th tick)");
        }
        if self.start_offsets.is_empty() || self.start_offsets.iter().any(|o| !o.is_finite()) {
            bail!("start offsets must be finite numbers of metres");
        }
        if !(self.time_per_lap_s.is_finite() && self.time_per_lap_s > 0.0) {
            bail!("time per lap must be positive");
        }
        if let Some(p) = &self.perturb {
            p.validate()?;
        }
        self.world.validate()?;
        Ok(())
    }
}

/// A network that steers in place of the expert on some ticks (DAgger's
/// mixed policy `beta * expert + (1 - beta) * network`): on each tick the
/// expert drives with probability `beta`, else the network's steering is
/// applied (the expert's throttle and brake are kept). Either way the
/// recorded steering is the expert's, the label of the visited state.
pub struct Learner<'a> {
    /// The network's steering for a scan.
    pub steer: &'a mut dyn FnMut(&[f32]) -> Result<f64>,
    /// Probability that the expert drives a tick, in [0, 1].
    pub beta: f64,
    /// Seed of the mixing draws (its own stream: `beta = 1` drives exactly
    /// as a plain collect).
    pub seed: u64,
}

/// Runs a collection job.
pub fn collect(
    job: &CollectJob,
    on_progress: &mut dyn FnMut(&CollectProgress),
) -> Result<CollectSummary> {
    collect_with(job, None, &BTreeMap::new(), on_progress)
}

/// Runs a collection job, with a learner mixed in if given; `extra` goes
/// into the dataset's metadata (e.g. the DAgger iteration and beta).
pub fn collect_with(
    job: &CollectJob,
    mut learner: Option<Learner<'_>>,
    extra: &BTreeMap<String, String>,
    on_progress: &mut dyn FnMut(&CollectProgress),
) -> Result<CollectSummary> {
    job.validate()?;
    if let Some(l) = &learner
        && !(0.0..=1.0).contains(&l.beta)
    {
        bail!("beta must be in [0, 1], got {}", l.beta);
    }
    let tracks = job.load_tracks()?;
    let names: Vec<&str> = tracks.iter().map(|t| t.name()).collect();
    let mut meta_extra = BTreeMap::from([
        ("driver".to_string(), job.driver.to_string()),
        (
            "speeds_mph".to_string(),
            serde_json::to_string(&job.speeds_mph)?,
        ),
        ("job".to_string(), serde_json::to_string(job)?),
    ]);
    if tracks.len() > 1 {
        meta_extra.insert(
            crate::seen_tracks::TRACKS_KEY.to_string(),
            serde_json::to_string(&names)?,
        );
    }
    meta_extra.extend(extra.clone());
    let meta = LogMetadata {
        kind: LogKind::Dataset,
        sensor: serde_json::to_value(&job.world.lidar)?,
        car: serde_json::to_value(&job.world.car)?,
        track: names.join(", "),
        seed: job.seed,
        program_version: crate::VERSION.to_string(),
        extra: meta_extra,
    };
    let params = LogParams {
        encoding: job.log_encoding,
        ..LogParams::default()
    };
    let mut log = LogWriter::create(&job.out, &meta, job.force, &params)?;
    log.write_track(&track_lines(&tracks[0]))?;
    let angles: Vec<f32> = job
        .world
        .lidar
        .angles_deg
        .iter()
        .map(|a| a.to_radians() as f32)
        .collect();
    let dt_ns = (job.world.dt * 1e9).round() as u64;
    let mut rng = StdRng::seed_from_u64(job.seed ^ 0x5045_5254_5552_4221);
    let mut mix_rng = StdRng::seed_from_u64(learner.as_ref().map_or(0, |l| l.seed));
    let runs: Vec<(usize, f64, f64)> = (0..tracks.len())
        .flat_map(|t| {
            job.speeds_mph
                .iter()
                .flat_map(move |&v| job.start_offsets.iter().map(move |&o| (t, v, o)))
        })
        .collect();
    let mut clock: u64 = 0;
    let mut samples: u64 = 0;
    let mut summaries = Vec::new();
    let mut scan = Vec::new();
    let mut worlds = tracks
        .iter()
        .map(|t| World::new(t.clone(), job.world.clone()).context("building the world"))
        .collect::<Result<Vec<World>>>()?;
    for (run, &(track_index, speed_mph, offset)) in runs.iter().enumerate() {
        let world = &mut worlds[track_index];
        let track = world.track().clone();
        let cruise = mph(speed_mph);
        let mut driver = make_driver(job.driver, &job.world.car, cruise)?;
        let speed_ctl = CarDrivers::for_car(&job.world.car, cruise).speed_controller()?;
        world.reseed(job.seed.wrapping_add(run as u64));
        world
            .reset(0.0, offset, 0.0, cruise.min(START_SPEED_MPS))
            .with_context(|| format!("starting run {} at offset {offset} m", run + 1))?;
        let limit = job.time_per_lap_s * job.laps as f64;
        let goal = job.laps as f64 * track.length();
        let (mut run_samples, mut sum_tp, mut ticks) = (0u64, 0.0, 0u64);
        let mut next_nudge = job
            .perturb
            .map(|p| rng.random_range(0.5..1.5) * p.interval_m);
        let mut nudge: Option<(f64, f64)> = None; // (end time, steer offset)
        let mut crash_s = None;
        while world.laps() < job.laps && world.time() < limit {
            let obs = world.observation();
            let mut action = driver.act(&obs);
            let label = action.steer;
            let target = speed_ctl.target_speed(&track, obs.s, obs.speed);
            let (s, tp, angle, speed, t) = (obs.s, obs.track_pos, obs.angle, obs.speed, obs.time);
            scan.clear();
            scan.extend_from_slice(obs.scan);
            if let Some(l) = learner.as_mut()
                && mix_rng.random::<f64>() >= l.beta
            {
                action.steer = (l.steer)(&scan)?.clamp(-1.0, 1.0);
            }
            if let (Some(p), Some(at)) = (job.perturb, next_nudge)
                && world.progress() >= at
                && nudge.is_none()
            {
                let sign = if rng.random::<bool>() { 1.0 } else { -1.0 };
                nudge = Some((
                    t + p.duration_s,
                    sign * rng.random_range(0.3..1.0) * p.max_steer,
                ));
                next_nudge = Some(at + rng.random_range(0.5..1.5) * p.interval_m);
            }
            let nudging = nudge.is_some_and(|(end, _)| t < end);
            if let Some((end, off)) = nudge {
                if t < end {
                    action.steer = (action.steer + off).clamp(-1.0, 1.0);
                } else {
                    nudge = None;
                }
            }
            let record = ticks.is_multiple_of(job.every as u64)
                && (!nudging || job.perturb.is_some_and(|p| p.record_during));
            if record {
                let pose = world.pose();
                let command = CommandRecord {
                    tick: ticks,
                    // The expert's label; with a learner the applied
                    // steering may differ (it is not a label).
                    steer: if learner.is_some() {
                        label
                    } else {
                        action.steer
                    },
                    throttle: action.throttle,
                    brake: action.brake,
                    speed,
                    track_pos: tp,
                    angle,
                    s,
                    target_speed: target,
                    driver: driver.name().to_string(),
                };
                log.write_tick(&TickRecord {
                    time_ns: clock,
                    x: pose.x,
                    y: pose.y,
                    yaw: pose.yaw,
                    beam_angles: &angles,
                    ranges: &scan,
                    command: &command,
                })?;
                run_samples += 1;
                samples += 1;
            }
            sum_tp += tp.abs();
            ticks += 1;
            clock += dt_ns;
            let ev = world.step(action)?;
            if let Some(c) = ev.crash {
                crash_s = Some(c.s);
                break;
            }
            if ticks.is_multiple_of(PROGRESS_EVERY_TICKS) {
                on_progress(&CollectProgress {
                    run,
                    runs: runs.len(),
                    speed_mph,
                    lap: world.laps(),
                    fraction: (world.progress() / goal).clamp(0.0, 1.0),
                    samples,
                });
            }
        }
        summaries.push(RunSummary {
            track: track.name().to_string(),
            speed_mph,
            start_offset: offset,
            laps: world.laps(),
            samples: run_samples,
            crash_s,
            off_track_s: world.time_off_track(),
            mean_abs_track_pos: if ticks > 0 {
                sum_tp / ticks as f64
            } else {
                0.0
            },
        });
        // Keep a gap between runs on the log clock so runs never touch.
        clock += 1_000_000_000;
    }
    let summary = log.finish()?;
    Ok(CollectSummary {
        out: summary.path,
        samples,
        runs: summaries,
    })
}

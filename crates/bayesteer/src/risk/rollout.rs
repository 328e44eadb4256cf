//! The rollouts a failure predictor learns from: the network drives the
//! training tracks (its MC mean steers, the shared speed controller holds
//! the cruise), from perturbed start states, with random steering nudges
//! and, if asked, the expert steering a share `beta` of the ticks (the
//! DAgger mixing); the expert is asked on every tick what it would steer.
//! A tick is *bad* when the network's steering, averaged over the last
//! `smooth_s` seconds, differs from the expert's by more than the
//! tolerance (a steering that disagrees for a moment is not a failure: the
//! expert's own command is jittery, and any single-tick disagreement
//! within a horizon of hundreds of ticks is near certain), or the car is
//! off the track (|trackPos| > 1) or crashes; a recorded tick is
//! *positive* when a bad tick follows within the horizon (itself
//! included).
//!
//! Every recorded tick also carries its block, 2 s of one run, so that the
//! split into training, validation and test ticks keeps neighbouring
//! (nearly equal) ticks on the same side.

use anyhow::{Context, Result};
use bayesteer_bnn::{Model, ModelMetadata, Prediction, RiskPredictor};
use bayesteer_sim::driver::{Action, CarDrivers, mph};
use bayesteer_sim::track::catalog::load_track;
use bayesteer_sim::world::World;
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};

use super::TrainRiskJob;
use crate::calibrate::samples_per_tick;
use crate::collect::START_SPEED_MPS;
use crate::drive::{model_lidar, tick_metrics};
use crate::expert::make_driver;

/// Simulated seconds per split block.
pub const BLOCK_S: f64 = 2.0;

/// Mixed into the job's seed for the nudges' and the mixing's draws.
const ROLLOUT_SEED: u64 = 0x715c_0000_0000_0001;

/// One run's outcome.
#[derive(Debug, Clone, serde::Serialize)]
pub struct RunInfo {
    /// Track name.
    pub track: String,
    /// Cruise speed, mph.
    pub speed_mph: f64,
    /// Start offset, m, and heading error, rad.
    pub start: (f64, f64),
    /// Ticks driven.
    pub ticks: u64,
    /// Ticks recorded.
    pub rows: usize,
    /// Bad ticks (steering off the expert's, off the track).
    pub bad_ticks: u64,
    /// Mean over the ticks of |network steer - expert steer|.
    pub mean_abs_deviation: f64,
    /// Its 90th percentile.
    pub p90_abs_deviation: f64,
    /// Where the car crashed, m of arc length, if it did.
    pub crash_s: Option<f64>,
}

/// The recorded ticks of every run.
#[derive(Debug, Default)]
pub struct Rollouts {
    /// Inputs of the predictor, `inputs` per row.
    pub features: Vec<f64>,
    /// Inputs per row.
    pub inputs: usize,
    /// Positive rows.
    pub labels: Vec<bool>,
    /// The estimator's std at each row.
    pub spreads: Vec<f64>,
    /// The split block of each row (unique over all runs).
    pub blocks: Vec<u32>,
    /// The runs.
    pub runs: Vec<RunInfo>,
}

/// Drives every run of `job` with `model`; `on_run(i, n)` before run `i`.
pub fn rollouts(
    job: &TrainRiskJob,
    model: &Model,
    meta: &ModelMetadata,
    tracks: &[String],
    on_run: &mut dyn FnMut(usize, usize),
) -> Result<Rollouts> {
    let lidar = model_lidar(meta, &job.model)?;
    let mut params = job.world.clone();
    params.lidar = lidar.clone();
    params.seed = job.seed;
    let samples = samples_per_tick(model, job.samples);
    let mut predictor = model
        .predictor_with(job.seed, job.estimator)
        .with_context(|| format!("{}", job.model.display()))?;
    predictor.reserve(1, samples);
    let mut prediction = Prediction::default();
    let mut rng = StdRng::seed_from_u64(job.seed ^ ROLLOUT_SEED);
    let dt = params.dt;
    let horizon_ticks = (job.horizon_s / dt).round().max(0.0) as usize;
    let block_ticks = (BLOCK_S / dt).round().max(1.0) as u64;
    let mut out = Rollouts {
        inputs: RiskPredictor::inputs_for(lidar.beams()),
        ..Rollouts::default()
    };
    let runs: Vec<(&String, f64, (f64, f64))> = tracks
        .iter()
        .flat_map(|t| {
            job.speeds_mph
                .iter()
                .flat_map(move |&v| job.starts.iter().map(move |&s| (t, v, s)))
        })
        .collect();
    let mut block: u32 = 0;
    let mut row = Vec::new();
    for (run, &(track_name, speed_mph, (offset, heading))) in runs.iter().enumerate() {
        on_run(run, runs.len());
        let track = load_track(track_name)?;
        let mut world = World::new(track, params.clone()).context("building the world")?;
        world.reseed(job.seed.wrapping_add(run as u64));
        let cruise = mph(speed_mph);
        world
            .reset(0.0, offset, heading, cruise.min(START_SPEED_MPS))
            .with_context(|| format!("starting run {} at {offset} m, {heading} rad", run + 1))?;
        let mut expert = make_driver(job.expert, &params.car, cruise)?;
        let mut speed = CarDrivers::for_car(&params.car, cruise).speed_controller()?;
        let limit = job.time_per_lap_s * f64::from(job.laps);
        let mut deviation: Vec<f64> = Vec::new();
        let mut off: Vec<bool> = Vec::new();
        let mut recorded: Vec<usize> = Vec::new(); // tick of each recorded row
        let first_row = out.labels.len();
        let mut next_nudge = job.nudge_interval_m * rng.random_range(0.5..1.5);
        let mut nudge: Option<(f64, f64)> = None; // (end time, steer offset)
        let mut crash_s = None;
        let mut tick: u64 = 0;
        while world.laps() < job.laps && world.time() < limit {
            let obs = world.observation();
            predictor
                .predict_into(obs.scan, samples, &mut prediction)
                .with_context(|| format!("run {}, tick {tick}: predicting", run + 1))?;
            let m = tick_metrics(model.kind(), &prediction)?;
            let net = m.mean.clamp(-1.0, 1.0);
            let expert_action = expert.act(&obs);
            deviation.push((net - expert_action.steer).abs());
            off.push(obs.track_pos.abs() > 1.0);
            if tick.is_multiple_of(u64::from(job.every)) {
                RiskPredictor::features(obs.scan, m.mean, m.std, &mut row);
                out.features.extend_from_slice(&row);
                out.spreads.push(m.std);
                out.blocks.push(block + (tick / block_ticks) as u32);
                recorded.push(tick as usize);
            }
            let t = obs.time;
            let (throttle, brake) = speed.longitudinal(&obs);
            let mut steer = if job.beta > 0.0 && rng.random::<f64>() < job.beta {
                expert_action.steer
            } else {
                net
            };
            if job.nudge_interval_m > 0.0 && nudge.is_none() && world.progress() >= next_nudge {
                let sign = if rng.random::<bool>() { 1.0 } else { -1.0 };
                nudge = Some((
                    t + job.nudge_s,
                    sign * rng.random_range(0.3..1.0) * job.nudge_steer,
                ));
                next_nudge += job.nudge_interval_m * rng.random_range(0.5..1.5);
            }
            if let Some((end, offset)) = nudge {
                if t < end {
                    steer = (steer + offset).clamp(-1.0, 1.0);
                } else {
                    nudge = None;
                }
            }
            tick += 1;
            let ev = world.step(Action {
                steer,
                throttle,
                brake,
            })?;
            if let Some(c) = ev.crash {
                crash_s = Some(c.s);
                if let Some(last) = off.last_mut() {
                    *last = true;
                }
                break;
            }
        }
        let window = ((job.smooth_s / dt).round() as usize).max(1);
        let bad = bad_ticks(&deviation, &off, window, job.tolerance);
        // positive: a bad tick at k .. k + horizon
        let mut next_bad = vec![usize::MAX; bad.len() + 1];
        for k in (0..bad.len()).rev() {
            next_bad[k] = if bad[k] { k } else { next_bad[k + 1] };
        }
        out.labels.extend(
            recorded
                .iter()
                .map(|&k| next_bad[k] != usize::MAX && next_bad[k] - k <= horizon_ticks),
        );
        block += (tick / block_ticks) as u32 + 1;
        out.runs.push(RunInfo {
            track: world.track().name().to_string(),
            speed_mph,
            start: (offset, heading),
            ticks: tick,
            rows: out.labels.len() - first_row,
            bad_ticks: bad.iter().filter(|&&b| b).count() as u64,
            mean_abs_deviation: deviation.iter().sum::<f64>() / deviation.len().max(1) as f64,
            p90_abs_deviation: {
                let mut d = deviation.clone();
                d.sort_by(f64::total_cmp);
                d.get(d.len() * 9 / 10).copied().unwrap_or(0.0)
            },
            crash_s,
        });
    }
    Ok(out)
}

/// Tick `k` is bad when the mean of `deviation` over the `window` ticks
/// ending at `k` (fewer at the start) exceeds `tolerance`, or `off[k]`.
fn bad_ticks(deviation: &[f64], off: &[bool], window: usize, tolerance: f64) -> Vec<bool> {
    let mut sum = 0.0;
    (0..deviation.len())
        .map(|k| {
            sum += deviation[k];
            if k >= window {
                sum -= deviation[k - window];
            }
            let n = (k + 1).min(window) as f64;
            sum / n > tolerance || off[k]
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::bad_ticks;

    #[test]
    fn a_moment_of_disagreement_is_not_bad_a_lasting_one_is() {
        let mut dev = vec![0.0; 20];
        dev[5] = 1.0; // one tick off by 1: mean over 4 ticks 0.25
        for d in &mut dev[12..18] {
            *d = 0.5;
        }
        let mut off = vec![false; 20];
        off[19] = true;
        let bad = bad_ticks(&dev, &off, 4, 0.3);
        let at: Vec<usize> = (0..20).filter(|&k| bad[k]).collect();
        assert_eq!(at, [14, 15, 16, 17, 18, 19]);
    }
}

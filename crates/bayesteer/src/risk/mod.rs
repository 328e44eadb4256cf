//! The `train-risk` pipeline: a learned failure predictor for a trained
//! model, the SafeDAgger / LazyDAgger idea with ThriftyDAgger's threshold
//! rule. The network drives its training tracks (the `rollout` module); every
//! recorded tick is labelled by whether, within the horizon, the network's
//! steering leaves the expert's by more than the tolerance or the car
//! leaves the track; a small classifier ([`bayesteer_bnn::Classifier`])
//! learns that label from the scan and the estimator's signals. The ticks
//! are split by 2 s blocks into training (the weights), validation (the
//! epoch kept, and the sorted probabilities a `risk:H:ALPHA` trigger's
//! threshold is read from) and test (the area under the ROC curve
//! reported, seen by nothing else). The predictor goes into a copy of the
//! model file (`out`), beside it `<out>.risk.json` with the runs and the
//! figures.
//!
//! Only the training tracks: by default the model's own
//! (`train_tracks`, without their width and mirror variants); the tracks
//! used are stored with the predictor, and a study refuses to test on them
//! as it does on the training tracks.

mod resolve;
mod rollout;

pub use resolve::{predictor_for, resolve_risk};
pub use rollout::{BLOCK_S, RunInfo};

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use bayesteer_bnn::{
    Classifier, ClassifierConfig, Estimator, Kind, RISK_FEATURES, RiskPredictor, RiskRows, roc_auc,
};
use bayesteer_sim::world::WorldParams;
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};
use serde::{Deserialize, Serialize};

use crate::expert::ExpertKind;
use crate::outputs::{check_free, sibling, write_atomic};

/// Mixed into the job's seed for the split's draws.
const SPLIT_SEED: u64 = 0x5b11_7000_0000_0001;

/// What to train.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TrainRiskJob {
    /// The trained model.
    pub model: PathBuf,
    /// The model file to write: `model` with the predictor added.
    pub out: PathBuf,
    /// Replace existing outputs.
    pub force: bool,
    /// Tracks of the rollouts (default: the model's training tracks).
    pub tracks: Vec<String>,
    /// Seconds ahead a failure makes a tick positive, > 0.
    pub horizon_s: f64,
    /// Steering difference from the expert that counts as a failure, > 0
    /// (normalised steering, -1..1), averaged over `smooth_s`.
    pub tolerance: f64,
    /// Seconds the steering difference is averaged over, > 0.
    pub smooth_s: f64,
    /// Cruise speeds, mph, one set of runs each.
    pub speeds_mph: Vec<f64>,
    /// Start states `[offset m, heading error rad]`, one run each per
    /// speed and track.
    pub starts: Vec<(f64, f64)>,
    /// Laps per run.
    pub laps: u32,
    /// A run ends after this many simulated seconds per lap.
    pub time_per_lap_s: f64,
    /// Mean distance between steering nudges, m (0: none).
    pub nudge_interval_m: f64,
    /// Length of a nudge, s.
    pub nudge_s: f64,
    /// Largest steering offset of a nudge.
    pub nudge_steer: f64,
    /// Share of the ticks the expert steers (the DAgger mixing), in [0, 1).
    pub beta: f64,
    /// The expert asked on every tick.
    pub expert: ExpertKind,
    /// MC samples per tick (the drives' count: a calibration is only valid
    /// for the count it was measured with).
    pub samples: usize,
    /// The estimator whose signals the predictor reads.
    pub estimator: Estimator,
    /// Record every this many ticks.
    pub every: u32,
    /// Shares of the blocks held out for validation and for test.
    pub val_share: f64,
    /// See `val_share`.
    pub test_share: f64,
    /// The classifier's training.
    pub classifier: ClassifierConfig,
    /// World and car (the LIDAR comes from the model).
    pub world: WorldParams,
    /// Seed of the world, the draws and the training.
    pub seed: u64,
}

impl Default for TrainRiskJob {
    fn default() -> Self {
        TrainRiskJob {
            model: PathBuf::from("models/bnn.safetensors"),
            out: PathBuf::from("models/bnn-risk.safetensors"),
            force: false,
            tracks: Vec::new(),
            horizon_s: 1.0,
            tolerance: 0.25,
            smooth_s: 0.1,
            speeds_mph: vec![60.0, 70.0, 80.0],
            starts: vec![(0.0, 0.0), (1.5, 0.0), (-1.5, 0.0), (0.0, 0.1), (0.0, -0.1)],
            laps: 1,
            time_per_lap_s: 600.0,
            nudge_interval_m: 150.0,
            nudge_s: 0.4,
            nudge_steer: 0.25,
            beta: 0.0,
            expert: ExpertKind::Pid,
            samples: crate::drive::DEFAULT_SAMPLES,
            estimator: Estimator::Mc,
            every: 5,
            val_share: 0.15,
            test_share: 0.15,
            classifier: ClassifierConfig::default(),
            world: WorldParams::default(),
            seed: 0,
        }
    }
}

/// What a run of the pipeline made (also `<out>.risk.json`).
#[derive(Debug, Clone, Serialize)]
pub struct RiskSummary {
    /// The model file written.
    pub out: PathBuf,
    /// The horizon, s.
    pub horizon_s: f64,
    /// Split sizes and the positive share.
    pub rows: RiskRows,
    /// Area under the ROC curve on the test ticks.
    pub auc_test: Option<f64>,
    /// The threshold of `risk:H:0.01`.
    pub threshold_at_0_01: Option<f64>,
    /// The std threshold of `spread:0.01` (the 99 % quantile of the std
    /// where the network drove well on the validation ticks).
    pub spread_at_0_01: Option<f64>,
    /// Validation loss per epoch and the epoch kept.
    pub val_loss: Vec<f64>,
    /// The epoch kept (0-based).
    pub best_epoch: usize,
    /// Every run.
    pub runs: Vec<RunInfo>,
    /// The job as run.
    pub job: TrainRiskJob,
}

impl TrainRiskJob {
    /// Checks every field that the pipeline does not check on use.
    pub fn validate(&self) -> Result<()> {
        let positive = |name: &str, v: f64| -> Result<()> {
            if !(v.is_finite() && v > 0.0) {
                bail!("{name} must be a number > 0, got {v}");
            }
            Ok(())
        };
        positive("horizon_s", self.horizon_s)?;
        positive("tolerance", self.tolerance)?;
        positive("smooth_s", self.smooth_s)?;
        positive("time_per_lap_s", self.time_per_lap_s)?;
        positive("nudge_s", self.nudge_s)?;
        if !(self.nudge_interval_m.is_finite() && self.nudge_interval_m >= 0.0) {
            bail!(
                "nudge_interval_m must be a number >= 0, got {}",
                self.nudge_interval_m
            );
        }
        if !(self.nudge_steer.is_finite() && (0.0..=1.0).contains(&self.nudge_steer)) {
            bail!("nudge_steer must be in [0, 1], got {}", self.nudge_steer);
        }
        if !(self.beta.is_finite() && (0.0..1.0).contains(&self.beta)) {
            bail!("beta must be in [0, 1), got {}", self.beta);
        }
        if self.speeds_mph.is_empty() {
            bail!("speeds_mph: give at least one cruise speed");
        }
        for &v in &self.speeds_mph {
            if !(v.is_finite() && v > 0.0 && v <= crate::collect::MAX_SPEED_MPH) {
                bail!(
                    "speeds_mph: {v} is out of range (0, {}]",
                    crate::collect::MAX_SPEED_MPH
                );
            }
        }
        if self.starts.is_empty() {
            bail!("starts: give at least one start state");
        }
        for &(o, h) in &self.starts {
            if !(o.is_finite() && h.is_finite() && h.abs() < std::f64::consts::FRAC_PI_2) {
                bail!("starts: ({o}, {h}) is not an offset (m) and a heading error below pi/2");
            }
        }
        if self.laps == 0 || self.every == 0 {
            bail!("laps and every must be at least 1");
        }
        let shares = [self.val_share, self.test_share];
        if shares.iter().any(|s| !(s.is_finite() && *s > 0.0)) || shares.iter().sum::<f64>() >= 0.9
        {
            bail!(
                "val_share {} and test_share {} must be > 0 and leave at least 10 % for training",
                self.val_share,
                self.test_share
            );
        }
        self.classifier.validate()?;
        Ok(())
    }
}

/// Runs the pipeline; `say` hears progress lines.
pub fn train_risk(job: &TrainRiskJob, say: &mut dyn FnMut(&str)) -> Result<RiskSummary> {
    job.validate()?;
    let report = report_path(&job.out);
    if job.out == job.model {
        bail!(
            "out {} is the model itself: write the model with its predictor to another file",
            job.out.display()
        );
    }
    check_free(&[&job.out, &report], job.force)?;
    let (model, mut meta) = crate::train::load_model(&job.model)?;
    if model.kind() == Kind::Dnn && job.estimator != Estimator::Mc {
        bail!("a DNN has one estimator, mc; got {}", job.estimator);
    }
    let tracks = if job.tracks.is_empty() {
        if meta.train_tracks.is_empty() {
            bail!(
                "{} does not record its training tracks: name them (tracks / --track)",
                job.model.display()
            );
        }
        crate::seen_tracks::base_tracks(&meta.train_tracks)
    } else {
        job.tracks.clone()
    };
    let data = rollout::rollouts(job, &model, &meta, &tracks, &mut |i, n| {
        say(&format!("rollout [{}/{n}]", i + 1));
    })?;
    let (train, val, test) = split(&data.blocks, job);
    let rows = data.labels.len();
    let positives = data.labels.iter().filter(|&&l| l).count();
    if positives == 0 || positives == rows {
        bail!(
            "all {rows} recorded ticks are {}: with a tolerance of {} and a horizon of {} s \
             there is nothing to tell apart ({})",
            if positives == 0 {
                "negative"
            } else {
                "positive"
            },
            job.tolerance,
            job.horizon_s,
            if positives == 0 {
                "lower the tolerance, lengthen the horizon or perturb more"
            } else {
                "the network leaves the expert nearly everywhere: raise the tolerance or shorten \
                 the horizon"
            }
        );
    }
    say(&format!(
        "{rows} ticks ({positives} positive); training the classifier on {}",
        train.len()
    ));
    let mut cfg = job.classifier;
    cfg.seed ^= job.seed;
    let (classifier, fit) = Classifier::fit(
        &data.features,
        data.inputs,
        &data.labels,
        &train,
        &val,
        &cfg,
    )
    .context("training the failure predictor")?;
    let probs = |set: &[usize]| -> Vec<f64> {
        let mut h = Vec::new();
        set.iter()
            .map(|&r| {
                classifier.probability(
                    &data.features[r * data.inputs..(r + 1) * data.inputs],
                    &mut h,
                )
            })
            .collect()
    };
    let mut sorted_val = probs(&val);
    sorted_val.sort_by(f64::total_cmp);
    let mut sorted_spread: Vec<f64> = val
        .iter()
        .filter(|&&r| !data.labels[r])
        .map(|&r| data.spreads[r])
        .collect();
    sorted_spread.sort_by(f64::total_cmp);
    let test_labels: Vec<bool> = test.iter().map(|&r| data.labels[r]).collect();
    let auc_test = roc_auc(&probs(&test), &test_labels);
    let predictor = RiskPredictor {
        horizon_s: job.horizon_s,
        tolerance: job.tolerance,
        estimator: job.estimator,
        samples: crate::calibrate::recorded_samples(&model, job.estimator, job.samples),
        features: RISK_FEATURES.to_string(),
        classifier,
        sorted_val,
        sorted_spread,
        auc_test,
        rows: RiskRows {
            train: train.len(),
            val: val.len(),
            test: test.len(),
            positive_share: positives as f64 / rows as f64,
        },
        tracks: data.runs.iter().fold(Vec::new(), |mut v, r| {
            if !v.contains(&r.track) {
                v.push(r.track.clone());
            }
            v
        }),
        seed: job.seed,
    };
    predictor
        .validate()
        .map_err(|e| anyhow::anyhow!("the trained predictor is unusable: {e}"))?;
    let summary = RiskSummary {
        out: job.out.clone(),
        horizon_s: job.horizon_s,
        rows: predictor.rows.clone(),
        auc_test,
        threshold_at_0_01: predictor.threshold(0.01).ok(),
        spread_at_0_01: predictor.spread_threshold(0.01).ok(),
        val_loss: fit.val_loss.clone(),
        best_epoch: fit.best_epoch,
        runs: data.runs,
        job: job.clone(),
    };
    meta.risk = Some(predictor);
    model
        .save(&job.out, &meta, job.force)
        .with_context(|| format!("saving the model to {}", job.out.display()))?;
    write_atomic(&report, serde_json::to_string_pretty(&summary)?.as_bytes())?;
    Ok(summary)
}

/// Rows of each split: whole blocks, drawn with the job's seed.
fn split(blocks: &[u32], job: &TrainRiskJob) -> (Vec<usize>, Vec<usize>, Vec<usize>) {
    let n_blocks = blocks.iter().copied().max().map_or(0, |b| b as usize + 1);
    let mut rng = StdRng::seed_from_u64(job.seed ^ SPLIT_SEED);
    let side: Vec<u8> = (0..n_blocks)
        .map(|_| {
            let u: f64 = rng.random();
            if u < job.val_share {
                1
            } else if u < job.val_share + job.test_share {
                2
            } else {
                0
            }
        })
        .collect();
    let (mut train, mut val, mut test) = (Vec::new(), Vec::new(), Vec::new());
    for (r, &b) in blocks.iter().enumerate() {
        match side[b as usize] {
            1 => val.push(r),
            2 => test.push(r),
            _ => train.push(r),
        }
    }
    (train, val, test)
}

/// The report file beside a model file written by the pipeline.
pub fn report_path(out: &Path) -> PathBuf {
    sibling(out, "risk.json")
}

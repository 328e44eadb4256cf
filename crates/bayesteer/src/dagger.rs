//! The `dagger` pipeline (Ross, Gordon and Bagnell 2011): imitation on the
//! states the network itself visits.
//!
//! Iteration 0 is plain imitation: the expert laps the training tracks
//! (a `collect`) and a network is trained on its data. Each later iteration
//! `i` drives the mixed policy: on every tick the expert steers with
//! probability `beta_i`, else the network of iteration `i - 1` does (its MC
//! mean); the expert labels every recorded tick with the steering it would
//! give there, whoever drove. The labelled states join the data of all
//! earlier iterations and the network is trained again on the aggregate.
//! `beta_i` is `beta_decay^i` unless given as a list (`beta = 1` everywhere
//! is plain imitation with more expert laps).
//!
//! After each iteration the network drives every training track alone and
//! the table `dagger.csv` records the validation loss, laps completed, mean
//! |trackPos| and mean MC std of that iteration's network. Everything goes
//! under the output folder: `iter-<i>/data.mcap` (with the iteration and
//! beta in its metadata), `iter-<i>/model.safetensors` with its loss
//! curves, `dagger.csv`, `dagger.json` and the resolved `job.json`. With
//! `warm_start` each retraining begins at the previous iteration's weights. An
//! iteration's files are complete before the next one starts, so a failure
//! later loses none of them.
//!
//! Iteration 0 may instead be an imitation run made before ([`DaggerStart`]:
//! its dataset and the network trained on it alone, e.g. `reproduce`'s BNN):
//! nothing is collected or trained again, the table's first row is that
//! network's, and `iter-0/` is not written.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use bayesteer_bnn::{EpochStats, History, Kind, TrainConfig};
use bayesteer_supervisor::{SupervisorConfig, Trigger};
use serde::{Deserialize, Serialize};

use crate::collect::{CollectJob, Learner, collect_with};
use crate::drive::{DriveJob, drive_model};
use crate::outputs::{check_free, write_atomic};
use crate::tables::{Column, csv};
use crate::train::{TrainJob, load_model, train_warm};

/// What to run.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DaggerJob {
    /// The expert's laps: tracks, variants, speeds, expert, seed, recording
    /// rate. Its `out` and `force` are ignored (each iteration writes its
    /// own dataset).
    pub collect: CollectJob,
    /// Iterations in all, >= 1 (iteration 0 is plain imitation).
    pub iterations: u32,
    /// The expert's share of the ticks at iteration `i >= 1` is
    /// `beta_decay^i`, in [0, 1].
    pub beta_decay: f64,
    /// The expert's share per iteration `1, 2, ...` instead of the decay;
    /// each in [0, 1], one per iteration after the first.
    pub beta: Option<Vec<f64>>,
    /// The network kind.
    pub kind: Kind,
    /// Hidden layer sizes.
    pub hidden: Vec<usize>,
    /// Training settings (the same every iteration, seed included).
    pub train: TrainConfig,
    /// Iteration `i >= 1` starts from iteration `i - 1`'s function instead
    /// of a fresh init: its weights re-expressed on the aggregate's input
    /// standardisation ([`bayesteer_bnn::train_from`]). A start is only as
    /// good as that function on the states the network visited: a weak
    /// iteration 0 starts above a fresh init (measured: a 5-epoch DNN of 16
    /// hidden units on oakfield, iteration 1's first validation loss 1.65
    /// warm against 0.43 fresh; 180.5 warm when the start kept iteration
    /// 0's standardisation).
    pub warm_start: bool,
    /// MC samples of the network's steering per tick (BNN; a DNN takes 1).
    pub samples: usize,
    /// Cruise speed of the evaluation drives, mph.
    pub eval_speed_mph: f64,
    /// Iteration 0 taken from an earlier imitation run instead of collected
    /// and trained here.
    pub start: Option<DaggerStart>,
    /// The output folder.
    pub out: PathBuf,
    /// Replace existing outputs.
    pub force: bool,
}

impl Default for DaggerJob {
    fn default() -> Self {
        DaggerJob {
            collect: CollectJob {
                every: 5,
                ..CollectJob::default()
            },
            iterations: 5,
            beta_decay: 0.5,
            beta: None,
            kind: Kind::Bnn,
            hidden: vec![256, 128, 64, 32, 16],
            train: TrainConfig {
                prior_std: 0.1,
                ..TrainConfig::default()
            },
            warm_start: false,
            samples: 30,
            eval_speed_mph: 60.0,
            start: None,
            out: PathBuf::from("models/dagger"),
            force: false,
        }
    }
}

/// Iteration 0 made before: the expert's dataset and the network trained on
/// it alone, of the job's kind and hidden sizes. Used as they are (the
/// files are read, never copied or changed): they should be what this job's
/// collect and training would make (`reproduce` passes its own), which is
/// not checked beyond the kind, the sizes and the tracks.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DaggerStart {
    /// The expert's dataset (MCAP, as `collect` writes it).
    pub data: PathBuf,
    /// The network trained on `data` alone.
    pub model: PathBuf,
}

/// One row of `dagger.csv`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct IterationRow {
    /// The iteration, 0 = plain imitation.
    pub iteration: u32,
    /// The expert's share of the ticks of this iteration's data.
    pub beta: f64,
    /// Rows this iteration added.
    pub new_rows: u64,
    /// Rows the network was trained on (all iterations so far).
    pub rows: u64,
    /// The best validation loss of its training.
    pub val_loss: f64,
    /// Laps the network completed alone, over the training tracks.
    pub laps_completed: u32,
    /// Laps asked for, over the training tracks.
    pub laps_requested: u32,
    /// Mean |trackPos| of its drives alone, averaged over the tracks.
    pub mean_abs_track_pos: f64,
    /// Mean MC std of its steering on those drives.
    pub mean_std: f64,
    /// The model file.
    pub model: PathBuf,
    /// The dataset file of this iteration.
    pub dataset: PathBuf,
}

/// What `dagger` produced.
#[derive(Debug, Clone, Serialize)]
pub struct DaggerOutcome {
    /// One row per iteration.
    pub rows: Vec<IterationRow>,
    /// `dagger.csv`.
    pub csv: PathBuf,
    /// Each iteration's training history (also in `iter-<i>/model.loss.csv`),
    /// `None` for an iteration 0 given as [`DaggerJob::start`].
    #[serde(skip)]
    pub histories: Vec<Option<History>>,
}

impl DaggerJob {
    /// The expert's share of the ticks at iteration `i`.
    pub fn beta_at(&self, i: u32) -> f64 {
        if i == 0 {
            return 1.0;
        }
        match &self.beta {
            Some(list) => list[(i - 1) as usize],
            None => self.beta_decay.powi(i as i32),
        }
    }

    /// Checks every option before anything runs, naming the bad one.
    pub fn validate(&self) -> Result<()> {
        self.validate_options()?;
        self.collect.load_tracks()?;
        Ok(())
    }

    /// [`DaggerJob::validate`] without reading the track files.
    pub fn validate_options(&self) -> Result<()> {
        if self.iterations == 0 {
            bail!("iterations must be at least 1 (iteration 0 is plain imitation)");
        }
        if !(0.0..=1.0).contains(&self.beta_decay) {
            bail!("beta_decay must be in [0, 1], got {}", self.beta_decay);
        }
        if let Some(list) = &self.beta {
            if list.len() != (self.iterations - 1) as usize {
                bail!(
                    "beta: give one value per iteration after the first ({}), got {}",
                    self.iterations - 1,
                    list.len()
                );
            }
            if let Some(b) = list.iter().find(|b| !(0.0..=1.0).contains(*b)) {
                bail!("beta must be in [0, 1], got {b}");
            }
        }
        if self.samples == 0 || (self.kind == Kind::Bnn && self.samples < 2) {
            bail!("samples must be at least 2 for a BNN (1 for a DNN)");
        }
        if !(self.eval_speed_mph.is_finite()
            && self.eval_speed_mph > 0.0
            && self.eval_speed_mph <= crate::collect::MAX_SPEED_MPH)
        {
            bail!("eval_speed_mph {} is out of range", self.eval_speed_mph);
        }
        self.collect.validate()?;
        self.train.validate_for(self.kind).context("train")?;
        Ok(())
    }

    fn iteration_dir(&self, i: u32) -> PathBuf {
        self.out.join(format!("iter-{i}"))
    }
}

/// Runs DAgger; `say` hears a line per stage.
pub fn dagger(job: &DaggerJob, say: &mut dyn FnMut(&str)) -> Result<DaggerOutcome> {
    job.validate()?;
    let csv = job.out.join("dagger.csv");
    let summary = job.out.join("dagger.json");
    let job_file = job.out.join("job.json");
    let start = job
        .start
        .as_ref()
        .map(|s| check_start(job, s))
        .transpose()?;
    let first = u32::from(start.is_some());
    let mut planned = vec![csv.clone(), summary.clone(), job_file.clone()];
    planned.extend((first..job.iterations).map(|i| job.iteration_dir(i)));
    check_free(&planned, job.force)?;
    std::fs::create_dir_all(&job.out)
        .with_context(|| format!("cannot create {}", job.out.display()))?;
    write_atomic(&job_file, serde_json::to_string_pretty(job)?.as_bytes())?;
    let mut datasets: Vec<PathBuf> = Vec::new();
    let mut rows: Vec<IterationRow> = Vec::new();
    let mut histories: Vec<Option<History>> = Vec::new();
    let mut total_rows = 0u64;
    let mut previous: Option<PathBuf> = None;
    if let (Some(given), Some((rows_given, val_loss))) = (&job.start, start) {
        say(&format!(
            "iteration 0: {rows_given} rows of {} and its network {}",
            given.data.display(),
            given.model.display()
        ));
        total_rows = rows_given;
        datasets.push(given.data.clone());
        let row = evaluate(job, 0, 1.0, &given.model)?;
        rows.push(IterationRow {
            new_rows: rows_given,
            rows: rows_given,
            val_loss,
            dataset: given.data.clone(),
            ..row
        });
        histories.push(None);
        report(&rows, say);
        write_atomic(&csv, table_csv(&rows).as_bytes())?;
        previous = Some(given.model.clone());
    }
    for i in first..job.iterations {
        let dir = job.iteration_dir(i);
        std::fs::create_dir_all(&dir)
            .with_context(|| format!("cannot create {}", dir.display()))?;
        let beta = job.beta_at(i);
        say(&format!("iteration {i}: collect with beta {beta}"));
        let data = dir.join("data.mcap");
        let cj = CollectJob {
            out: data.clone(),
            force: job.force,
            seed: job.collect.seed.wrapping_add(u64::from(i)),
            ..job.collect.clone()
        };
        let extra = BTreeMap::from([
            ("dagger_iteration".to_string(), i.to_string()),
            ("dagger_beta".to_string(), beta.to_string()),
        ]);
        let collected = match &previous {
            None => collect_with(&cj, None, &extra, &mut |_| {})?,
            Some(model_path) => {
                let (model, _) = load_model(model_path)?;
                let n = if job.kind == Kind::Bnn {
                    job.samples
                } else {
                    1
                };
                let mut predictor = model.predictor(job.train.seed ^ u64::from(i));
                let mut steer = |scan: &[f32]| -> Result<f64> {
                    Ok(f64::from(predictor.predict(scan, n)?.mean))
                };
                let learner = Learner {
                    steer: &mut steer,
                    beta,
                    seed: job.collect.seed ^ (0xDA66_E500 + u64::from(i)),
                };
                collect_with(&cj, Some(learner), &extra, &mut |_| {})?
            }
        };
        total_rows += collected.samples;
        datasets.push(data.clone());
        say(&format!(
            "iteration {i}: {} new rows, {total_rows} in all; train",
            collected.samples
        ));
        let model_path = dir.join("model.safetensors");
        let tj = TrainJob {
            datasets: datasets.clone(),
            kind: job.kind,
            hidden: job.hidden.clone(),
            config: job.train.clone(),
            out: model_path.clone(),
            force: job.force,
            calibration_samples: job.samples,
            resume: false,
        };
        let start = match (&previous, job.warm_start) {
            (Some(p), true) => Some(load_model(p)?.0),
            _ => None,
        };
        let trained = train_warm(&tj, start.as_ref(), &mut |_: &EpochStats| true)?;
        let row = evaluate(job, i, beta, &model_path)?;
        rows.push(IterationRow {
            new_rows: collected.samples,
            rows: total_rows,
            val_loss: trained.history.best_val_loss,
            dataset: data,
            ..row
        });
        histories.push(Some(trained.history));
        report(&rows, say);
        write_atomic(&csv, table_csv(&rows).as_bytes())?;
        previous = Some(model_path);
    }
    write_atomic(&summary, serde_json::to_string_pretty(&rows)?.as_bytes())?;
    Ok(DaggerOutcome {
        rows,
        csv,
        histories,
    })
}

/// Says how the last iteration's network drove.
fn report(rows: &[IterationRow], say: &mut dyn FnMut(&str)) {
    if let Some(last) = rows.last() {
        say(&format!(
            "iteration {}: val loss {:.5}, laps {}/{}, mean |trackPos| {:.3}, mean std {:.4}",
            last.iteration,
            last.val_loss,
            last.laps_completed,
            last.laps_requested,
            last.mean_abs_track_pos,
            last.mean_std
        ));
    }
}

/// Checks a given iteration 0 against the job: the model loads, is of the
/// job's kind and hidden sizes and was trained on the dataset's tracks, and
/// the dataset reads. Returns (the dataset's rows, the model's best
/// validation loss).
fn check_start(job: &DaggerJob, start: &DaggerStart) -> Result<(u64, f64)> {
    let (model, meta) = load_model(&start.model).context("start.model")?;
    let sizes = model.layer_sizes();
    if model.kind() != job.kind || sizes[1..sizes.len() - 1] != job.hidden[..] {
        bail!(
            "start.model {} is a {} of hidden sizes {:?}; the job trains a {} of hidden sizes {:?}",
            start.model.display(),
            model.kind(),
            &sizes[1..sizes.len() - 1],
            job.kind,
            job.hidden
        );
    }
    let data = bayesteer_log::read_dataset(std::slice::from_ref(&start.data))
        .with_context(|| format!("start.data {}", start.data.display()))?;
    // named as `train` names a model's tracks
    let mut tracks: Vec<String> = Vec::new();
    for f in &data.rows_per_file {
        crate::seen_tracks::add_dataset_tracks(&mut tracks, &f.metadata);
    }
    if tracks != meta.train_tracks {
        bail!(
            "start.model {} was trained on {:?}, start.data {} holds {:?}: give the network \
             trained on that dataset",
            start.model.display(),
            meta.train_tracks,
            start.data.display(),
            tracks
        );
    }
    Ok((data.rows() as u64, meta.best_val_loss))
}

/// Drives the model of iteration `i` alone on every training track (as
/// named, without the width and mirror variants).
fn evaluate(job: &DaggerJob, i: u32, beta: f64, model_path: &Path) -> Result<IterationRow> {
    let (model, meta) = load_model(model_path)?;
    let tracks = job.collect.tracks();
    let (mut laps, mut asked, mut tp, mut std) = (0, 0, 0.0, 0.0);
    for track in &tracks {
        let dj = DriveJob {
            model: model_path.to_path_buf(),
            track: track.to_string(),
            supervisor: SupervisorConfig {
                trigger: Trigger::Never,
                ..SupervisorConfig::default()
            },
            samples: if job.kind == Kind::Bnn {
                job.samples
            } else {
                1
            },
            cruise_mph: job.eval_speed_mph,
            seed: job.train.seed,
            world: job.collect.world.clone(),
            ..DriveJob::default()
        };
        let report = drive_model(&dj, &model, &meta, &mut |_| {})
            .with_context(|| format!("driving iteration {i}'s network on {track}"))?
            .report;
        laps += report.laps_completed;
        asked += report.laps_requested;
        tp += report.mean_abs_track_pos;
        std += report.mean_std;
    }
    let n = tracks.len() as f64;
    Ok(IterationRow {
        iteration: i,
        beta,
        new_rows: 0,
        rows: 0,
        val_loss: f64::NAN,
        laps_completed: laps,
        laps_requested: asked,
        mean_abs_track_pos: tp / n,
        mean_std: std / n,
        model: model_path.to_path_buf(),
        dataset: PathBuf::new(),
    })
}

/// `dagger.csv`: a header and a line per iteration.
pub fn table_csv(rows: &[IterationRow]) -> String {
    let mut s = String::new();
    csv(&mut s, &CSV_COLUMNS, rows);
    s
}

const CSV_COLUMNS: [Column<IterationRow>; 10] = [
    ("iteration", |r| r.iteration.to_string()),
    ("beta", |r| r.beta.to_string()),
    ("new_rows", |r| r.new_rows.to_string()),
    ("rows", |r| r.rows.to_string()),
    ("val_loss", |r| format!("{:.6}", r.val_loss)),
    ("laps_completed", |r| r.laps_completed.to_string()),
    ("laps_requested", |r| r.laps_requested.to_string()),
    ("mean_abs_track_pos", |r| {
        format!("{:.5}", r.mean_abs_track_pos)
    }),
    ("mean_std", |r| format!("{:.6}", r.mean_std)),
    ("model", |r| r.model.display().to_string()),
];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dagger_csv_has_a_header_and_a_line_per_iteration_at_fixed_digits() {
        let row = IterationRow {
            iteration: 2,
            beta: 0.5,
            new_rows: 100,
            rows: 300,
            val_loss: 0.0123456789,
            laps_completed: 1,
            laps_requested: 2,
            mean_abs_track_pos: 0.25,
            mean_std: 0.001,
            model: PathBuf::from("m/iter2.safetensors"),
            dataset: PathBuf::from("d.mcap"),
        };
        assert_eq!(
            table_csv(&[row]),
            "iteration,beta,new_rows,rows,val_loss,laps_completed,laps_requested,\
             mean_abs_track_pos,mean_std,model\n\
             2,0.5,100,300,0.012346,1,2,0.25000,0.001000,m/iter2.safetensors\n"
        );
    }
}

//! The models of the reproduction, loaded for the drives: the paper's BNN
//! and DNN (pure imitation of the expert) and the DAgger BNN
//! ([`train_dagger`]), and what the results say of each
//! ([`ModelSummary`]: file, kind, training tracks, training).

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use bayesteer_bnn::{History, Kind, Model, ModelMetadata};
use serde::Serialize;

use super::plan::{DAGGER_MODEL, Plan};
use crate::collect::CollectJob;
use crate::dagger::{DaggerJob, DaggerStart, dagger};
use crate::outputs::write_atomic;
use crate::train::load_model;

/// A trained model of the reproduction.
pub struct TrainedModel {
    /// `bnn`, `dnn` or `dagger`: what the controllers' `model` names.
    pub name: &'static str,
    /// Its file.
    pub path: PathBuf,
    /// The model.
    pub model: Model,
    /// Its file's metadata (training tracks, calibration).
    pub meta: ModelMetadata,
    /// Its training history (DAgger: the last iteration's).
    pub history: History,
    /// How it was trained, for the README.
    pub how: String,
}

/// One model as results.json (`models.json`) and the README list it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ModelSummary {
    /// `bnn`, `dnn` or `dagger`.
    pub name: String,
    /// `bnn` or `dnn`.
    pub kind: String,
    /// The file, relative to the results folder.
    pub file: String,
    /// The tracks of its training data (from the model file).
    pub train_tracks: Vec<String>,
    /// How it was trained.
    pub training: String,
    /// Epochs of its (last) training run.
    pub epochs_run: usize,
    /// Best validation loss of its (last) training run.
    pub best_val_loss: f64,
}

impl TrainedModel {
    /// Loads the model file `path` trained by imitation, named `name`.
    pub fn load(name: &'static str, path: PathBuf, history: History) -> Result<TrainedModel> {
        let (model, meta) = load_model(&path)?;
        Ok(TrainedModel {
            name,
            path,
            model,
            meta,
            history,
            how: "pure imitation of the expert's laps".into(),
        })
    }

    /// What the results list of it; `out` is the results folder.
    pub fn summary(&self, out: &Path) -> ModelSummary {
        ModelSummary {
            name: self.name.to_string(),
            kind: self.model.kind().as_str().to_string(),
            file: self
                .path
                .strip_prefix(out)
                .unwrap_or(&self.path)
                .display()
                .to_string(),
            train_tracks: self.meta.train_tracks.clone(),
            training: self.how.clone(),
            epochs_run: self.history.epochs_run(),
            best_val_loss: self.history.best_val_loss,
        }
    }
}

/// Trains the DAgger BNN on the plan's training track, laps and training
/// settings into `<out>/models/dagger/` and copies the last iteration's
/// network to `<out>/models/dagger.safetensors`. Its iteration 0 is the
/// reproduction's own imitation BNN `bnn` and its dataset `data` (the same
/// laps and training a DAgger iteration 0 would make), not made again.
/// Returns the model and the datasets DAgger wrote (iterations 1, 2, ...).
pub fn train_dagger(
    plan: &Plan,
    out: &Path,
    data: &Path,
    bnn: &TrainedModel,
    force: bool,
    say: &mut dyn FnMut(&str),
) -> Result<(TrainedModel, Vec<PathBuf>)> {
    let defaults = DaggerJob::default();
    let d = &plan.dagger;
    let job = DaggerJob {
        collect: CollectJob {
            track: plan.train_track.clone(),
            speeds_mph: plan.speeds_mph.clone(),
            every: plan.every,
            seed: plan.seed,
            ..defaults.collect.clone()
        },
        iterations: d.iterations,
        beta_decay: d.beta_decay,
        beta: None,
        kind: Kind::Bnn,
        hidden: plan.hidden.clone(),
        train: plan.train.clone(),
        warm_start: d.warm_start,
        samples: plan.samples,
        eval_speed_mph: plan.cruise_mph,
        start: Some(DaggerStart {
            data: data.to_path_buf(),
            model: bnn.path.clone(),
        }),
        out: out.join("models").join(DAGGER_MODEL),
        force,
    };
    say(&format!(
        "dagger: {} iteration(s) on {} (beta {}^i, warm start {})",
        d.iterations, plan.train_track, d.beta_decay, d.warm_start
    ));
    let outcome = dagger(&job, &mut |line| say(&format!("dagger: {line}")))?;
    let Some(last) = outcome.rows.last() else {
        anyhow::bail!("dagger ran no iteration");
    };
    // with one iteration the DAgger BNN is the imitation BNN itself
    let history = match outcome.histories.last() {
        Some(Some(h)) => h,
        _ => &bnn.history,
    };
    let path = out
        .join("models")
        .join(format!("{DAGGER_MODEL}.safetensors"));
    let bytes = std::fs::read(&last.model)
        .with_context(|| format!("cannot read {}", last.model.display()))?;
    write_atomic(&path, &bytes)?;
    let (model, meta) = load_model(&path)?;
    let written = outcome.rows[1..]
        .iter()
        .map(|r| r.dataset.clone())
        .collect();
    let trained = TrainedModel {
        name: DAGGER_MODEL,
        path,
        model,
        meta,
        history: history.clone(),
        how: format!(
            "DAgger, {} iteration(s) (beta {}^i, warm start {}), {} rows in all: \
             models/{DAGGER_MODEL}/dagger.csv",
            d.iterations,
            d.beta_decay,
            if d.warm_start { "on" } else { "off" },
            last.rows
        ),
    };
    Ok((trained, written))
}

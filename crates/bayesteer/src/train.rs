//! The `train` pipeline: dataset files to a model file, with the loss
//! history (CSV and PNG) and the resolved configuration beside it. The
//! model file also stores the calibration of the `calibrated` trigger
//! ([`crate::calibrate`]), measured on the validation split. Training
//! checkpoints every epoch into [`checkpoint_dir`], so a killed run resumes
//! (`resume`) to the same model.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use bayesteer_bnn::{Checkpointing, EpochStats, History, Kind, Model, ModelMetadata, TrainConfig};
use bayesteer_log::read_dataset;
use serde::Serialize;

use crate::figures;
use crate::outputs::{check_free, ensure_parent, sibling, write_atomic};

/// What to train.
#[derive(Debug, Clone, Serialize)]
pub struct TrainJob {
    /// Dataset MCAP files (all with the same sensor configuration).
    pub datasets: Vec<PathBuf>,
    /// BNN, its deterministic twin, the twin with dropout or an ensemble of
    /// twins.
    pub kind: Kind,
    /// Hidden layer sizes (the paper's: 256, 128, 64, 32, 16).
    pub hidden: Vec<usize>,
    /// Training hyper-parameters and seed.
    pub config: TrainConfig,
    /// The model file to write (`.safetensors`).
    pub out: PathBuf,
    /// MC samples per tick of the stored calibration (the drives' count,
    /// [`crate::drive::DEFAULT_SAMPLES`], unless they will use another).
    pub calibration_samples: usize,
    /// Replace existing outputs (and start over where an interrupted run
    /// left a checkpoint, unless `resume`).
    pub force: bool,
    /// Continue the interrupted training of this job from the checkpoint
    /// it left ([`checkpoint_dir`]); the same model as an uninterrupted
    /// run. Not recorded in the job file: it does not change the result.
    #[serde(skip_serializing)]
    pub resume: bool,
}

/// What a training run produced.
#[derive(Debug, Clone)]
pub struct TrainOutcome {
    /// The model file.
    pub model: PathBuf,
    /// The loss history as CSV.
    pub csv: PathBuf,
    /// The loss curves as PNG.
    pub png: PathBuf,
    /// The resolved job as JSON.
    pub job: PathBuf,
    /// Rows of training data.
    pub rows: usize,
    /// The per-epoch record.
    pub history: History,
}

/// The files a job writes besides the model: (csv, png, job json).
pub fn side_files(out: &Path) -> (PathBuf, PathBuf, PathBuf) {
    (
        sibling(out, "loss.csv"),
        sibling(out, "loss.png"),
        sibling(out, "train.json"),
    )
}

/// The folder of per-epoch checkpoints beside the model file `out`
/// (`models/bnn.safetensors` -> `models/bnn.checkpoint/`): written during
/// training, removed once every output is in place, so its presence means
/// an interrupted run.
pub fn checkpoint_dir(out: &Path) -> PathBuf {
    sibling(out, "checkpoint")
}

/// Runs a training job; `on_epoch` sees every epoch and may stop training
/// by returning false.
pub fn train(
    job: &TrainJob,
    on_epoch: &mut dyn FnMut(&EpochStats) -> bool,
) -> Result<TrainOutcome> {
    train_warm(job, None, on_epoch)
}

/// Runs a training job like [`train`], starting from `start`'s weights and
/// standardisation when given ([`bayesteer_bnn::train_from`]); `start` must
/// be of the job's kind and hidden sizes.
pub fn train_warm(
    job: &TrainJob,
    start: Option<&Model>,
    on_epoch: &mut dyn FnMut(&EpochStats) -> bool,
) -> Result<TrainOutcome> {
    if let Some(m) = start {
        let sizes = m.layer_sizes();
        if m.kind() != job.kind || sizes[1..sizes.len() - 1] != job.hidden[..] {
            bail!(
                "warm start: the start model is a {} of hidden sizes {:?}, the job trains a {} \
                 of hidden sizes {:?}",
                m.kind(),
                &sizes[1..sizes.len() - 1],
                job.kind,
                job.hidden
            );
        }
    }
    if job.datasets.is_empty() {
        bail!("no dataset files given");
    }
    let (csv, png, job_path) = side_files(&job.out);
    check_free(
        &[job.out.clone(), csv.clone(), png.clone(), job_path.clone()],
        job.force,
    )?;
    ensure_parent(&job.out)?;
    let checkpoint = Checkpointing {
        dir: checkpoint_dir(&job.out),
        resume: job.resume,
    };
    if checkpoint.dir.exists() && !job.resume {
        if !job.force {
            bail!(
                "{} holds the checkpoint of an interrupted training of {}: pass --resume to \
                 continue it, or --force to start over",
                checkpoint.dir.display(),
                job.out.display()
            );
        }
        std::fs::remove_dir_all(&checkpoint.dir)
            .with_context(|| format!("cannot remove {}", checkpoint.dir.display()))?;
    }
    let data = read_dataset(&job.datasets).context("reading the training data")?;
    let mut sizes = vec![data.n_inputs];
    sizes.extend(&job.hidden);
    sizes.push(1);
    let (model, history) = bayesteer_bnn::train_checkpointed(
        &data.inputs,
        data.n_inputs,
        &data.targets,
        job.kind,
        &sizes,
        &job.config,
        start,
        &checkpoint,
        on_epoch,
    )
    .context("training")?;
    let calibration = crate::calibrate::measure_on_validation(
        &model,
        &data.inputs,
        data.n_inputs,
        &job.config,
        job.calibration_samples,
    )
    .context("calibrating the trained model")?;
    let mut meta = ModelMetadata::from_training(&job.config, &history, data.sensor.clone());
    meta.calibration = calibration;
    meta.program_version = crate::VERSION.to_string();
    for f in &data.rows_per_file {
        crate::seen_tracks::add_dataset_tracks(&mut meta.train_tracks, &f.metadata);
    }
    model
        .save(&job.out, &meta, job.force)
        .with_context(|| format!("saving the model to {}", job.out.display()))?;
    write_atomic(&csv, history.to_csv().as_bytes())?;
    figures::loss_curves(&[(job.kind.as_str(), &history)])
        .save_png(&png)
        .with_context(|| format!("writing {}", png.display()))?;
    write_atomic(&job_path, serde_json::to_string_pretty(job)?.as_bytes())?;
    std::fs::remove_dir_all(&checkpoint.dir)
        .with_context(|| format!("cannot remove {}", checkpoint.dir.display()))?;
    Ok(TrainOutcome {
        model: job.out.clone(),
        csv,
        png,
        job: job_path,
        rows: data.rows(),
        history,
    })
}

/// Loads a model file, with the path in the error.
pub fn load_model(path: &Path) -> Result<(Model, ModelMetadata)> {
    Model::load(path).with_context(|| format!("loading the model {}", path.display()))
}

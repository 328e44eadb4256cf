//! `bayesteer train`: a dataset to a model file (BNN, DNN, dropout network
//! or deep ensemble), with the loss history beside it.

use std::path::PathBuf;

use anyhow::Context as _;
use bayesteer::train::{TrainJob, train};
use bayesteer_bnn::{Kind, PAPER_HIDDEN, TrainConfig};
use clap::Args;

use super::{Context, progress, read_toml};

/// Arguments of `bayesteer train`.
#[derive(Debug, Args)]
pub struct TrainArgs {
    /// Dataset files (.mcap from `bayesteer collect`), all with the same
    /// sensor configuration.
    #[arg(required = true)]
    datasets: Vec<PathBuf>,
    /// Which model: `bnn` (the mean-field Gaussian Bayesian network, ELBO),
    /// `dnn` (its deterministic twin, MSE), `dropout` (the twin trained
    /// with dropout, MC dropout at prediction) or `ensemble` (several twins
    /// from different seeds in one file).
    #[arg(long, default_value = "bnn")]
    kind: Kind,
    /// The model file to write (.safetensors); the loss history goes beside
    /// it as NAME.loss.csv and NAME.loss.png, the resolved job as
    /// NAME.train.json.
    #[arg(long)]
    out: PathBuf,
    /// Hidden layer sizes, comma separated (the paper's by default).
    #[arg(long, value_delimiter = ',')]
    hidden: Option<Vec<usize>>,
    /// A TOML file of training settings (keys of TrainConfig); flags below
    /// override it.
    #[arg(long)]
    config: Option<PathBuf>,
    /// Maximum epochs.
    #[arg(long)]
    epochs: Option<usize>,
    /// Stop after this many epochs without a better validation loss (0: never).
    #[arg(long)]
    patience: Option<usize>,
    /// Minibatch size.
    #[arg(long)]
    batch_size: Option<usize>,
    /// Adam learning rate.
    #[arg(long)]
    lr: Option<f64>,
    /// Std of the Gaussian prior on every weight.
    #[arg(long)]
    prior_std: Option<f64>,
    /// Weight of the KL term, a fraction of the full ELBO's (1: the ELBO;
    /// below 1 a tempered posterior with a smaller spread).
    #[arg(long)]
    kl_weight: Option<f64>,
    /// MC weight samples per training step.
    #[arg(long)]
    samples: Option<usize>,
    /// Seed of initialisation, split, shuffling and weight draws.
    #[arg(long)]
    seed: Option<u64>,
    /// Worker threads (results do not depend on it).
    #[arg(long)]
    threads: Option<usize>,
    /// Probability of dropping a hidden unit (`--kind dropout`).
    #[arg(long)]
    dropout_rate: Option<f64>,
    /// Networks in the ensemble (`--kind ensemble`).
    #[arg(long)]
    members: Option<usize>,
    /// Train each ensemble member on a bootstrap resample of the training
    /// split.
    #[arg(long)]
    bootstrap: bool,
    /// MC samples per tick of the calibration stored for `calibrated`
    /// triggers: the count the drives will use (a drive with another count
    /// refuses `calibrated`).
    #[arg(long, default_value_t = bayesteer::drive::DEFAULT_SAMPLES)]
    calibration_samples: usize,
    /// Replace existing outputs.
    #[arg(long)]
    force: bool,
    /// Continue an interrupted training from the checkpoint it left beside
    /// the model (OUT's stem + `.checkpoint/`, written after every epoch):
    /// the same model as a run never stopped.
    #[arg(long)]
    resume: bool,
}

impl TrainArgs {
    /// Runs the command.
    pub fn run(self, ctx: &Context) -> anyhow::Result<()> {
        let mut config: TrainConfig = match &self.config {
            Some(p) => read_toml(p)?,
            None => TrainConfig::default(),
        };
        macro_rules! over {
            ($($f:ident <- $a:ident),*) => { $( if let Some(v) = self.$a { config.$f = v; } )* };
        }
        over!(epochs <- epochs, patience <- patience, batch_size <- batch_size, learning_rate <- lr,
              prior_std <- prior_std, kl_weight <- kl_weight, mc_samples <- samples, seed <- seed, threads <- threads,
              dropout_rate <- dropout_rate, members <- members);
        if self.bootstrap {
            config.bootstrap = true;
        }
        let kind = self.kind;
        let job = TrainJob {
            datasets: self.datasets.clone(),
            kind,
            hidden: self.hidden.clone().unwrap_or_else(|| PAPER_HIDDEN.to_vec()),
            config,
            out: self.out.clone(),
            force: self.force,
            calibration_samples: self.calibration_samples,
            resume: self.resume,
        };
        let pb = progress::bar(
            ctx,
            job.config.epochs as u64,
            "epoch {pos}/{len} [{bar:30}] {msg} ({elapsed})",
        );
        let outcome = train(&job, &mut |e| {
            pb.set_position(e.epoch as u64 + 1);
            pb.set_message(format!("train {:.5} val {:.5}", e.train_loss, e.val_loss));
            true
        })
        .context("training failed")?;
        pb.finish_and_clear();
        let h = &outcome.history;
        println!(
            "trained a {} on {} rows ({} train, {} validation): {} epochs ({:?}), best epoch {} with validation loss {:.6}",
            job.kind.as_str(),
            outcome.rows,
            h.n_train,
            h.n_val,
            h.epochs_run(),
            h.stop,
            h.best_epoch,
            h.best_val_loss
        );
        println!(
            "wrote {}, {}, {}, {}",
            outcome.model.display(),
            outcome.csv.display(),
            outcome.png.display(),
            outcome.job.display()
        );
        Ok(())
    }
}

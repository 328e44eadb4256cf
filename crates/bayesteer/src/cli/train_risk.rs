//! `bayesteer train-risk`: a learned failure predictor for a trained
//! model, written into a copy of its file for `risk:H[:ALPHA]` triggers.

use std::path::PathBuf;

use bayesteer::expert::ExpertKind;
use bayesteer::risk::{TrainRiskJob, train_risk};
use bayesteer_bnn::Estimator;
use clap::Args;

use super::{Context, read_toml};

/// Arguments of `bayesteer train-risk`.
#[derive(Debug, Args)]
pub struct TrainRiskArgs {
    /// The trained model (.safetensors).
    #[arg(long)]
    model: PathBuf,
    /// The model file to write: the model with its failure predictor (the
    /// runs and figures go beside it as NAME.risk.json).
    #[arg(long)]
    out: PathBuf,
    /// A TOML file of settings (keys of TrainRiskJob); flags below
    /// override it.
    #[arg(long)]
    config: Option<PathBuf>,
    /// Tracks of the rollouts, comma separated (default: the model's
    /// training tracks; never a test track).
    #[arg(long, value_delimiter = ',')]
    track: Option<Vec<String>>,
    /// Seconds ahead a failure counts (the H of `risk:H`).
    #[arg(long)]
    horizon: Option<f64>,
    /// Steering difference from the expert that counts as a failure.
    #[arg(long)]
    tolerance: Option<f64>,
    /// Cruise speeds of the rollouts, mph, comma separated.
    #[arg(long, value_delimiter = ',')]
    speeds: Option<Vec<f64>>,
    /// Share of the ticks the expert steers (the DAgger mixing).
    #[arg(long)]
    beta: Option<f64>,
    /// The expert asked on every tick: pid or mpc.
    #[arg(long)]
    expert: Option<ExpertKind>,
    /// MC samples per tick (the drives' count).
    #[arg(long)]
    samples: Option<usize>,
    /// The estimator whose signals the predictor reads: mc or moments.
    #[arg(long)]
    estimator: Option<Estimator>,
    /// Record every this many ticks.
    #[arg(long)]
    every: Option<u32>,
    /// Passes of the classifier over its training ticks.
    #[arg(long)]
    epochs: Option<usize>,
    /// Seed of the rollouts and the training.
    #[arg(long)]
    seed: Option<u64>,
    /// Replace existing outputs.
    #[arg(long)]
    force: bool,
}

impl TrainRiskArgs {
    /// Runs the command.
    pub fn run(self, ctx: &Context) -> anyhow::Result<()> {
        let mut job: TrainRiskJob = match &self.config {
            Some(p) => read_toml(p)?,
            None => TrainRiskJob::default(),
        };
        job.model = self.model;
        job.out = self.out;
        job.force = self.force;
        macro_rules! over {
            ($($f:ident <- $a:ident),*) => { $( if let Some(v) = self.$a { job.$f = v; } )* };
        }
        over!(tracks <- track, horizon_s <- horizon, tolerance <- tolerance, speeds_mph <- speeds,
              beta <- beta, expert <- expert, samples <- samples, estimator <- estimator,
              every <- every, seed <- seed);
        if let Some(e) = self.epochs {
            job.classifier.epochs = e;
        }
        let quiet = ctx.quiet;
        let s = train_risk(&job, &mut |line| {
            if !quiet {
                eprintln!("{line}");
            }
        })?;
        let auc = s
            .auc_test
            .map_or("n/a (one class)".into(), |a| format!("{a:.3}"));
        println!(
            "failure predictor, {} s ahead: {} training / {} validation / {} test ticks, {:.1} % \
             positive; test AUC {auc}",
            s.horizon_s,
            s.rows.train,
            s.rows.val,
            s.rows.test,
            100.0 * s.rows.positive_share
        );
        println!(
            "wrote {} (drive it with --trigger risk:{}) and {}",
            s.out.display(),
            s.horizon_s,
            bayesteer::risk::report_path(&s.out).display()
        );
        Ok(())
    }
}

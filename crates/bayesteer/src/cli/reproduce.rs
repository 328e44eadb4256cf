//! `bayesteer reproduce`: the paper's experiment end to end (collect,
//! train both networks, drive every test track with every controller),
//! with its table and figures, in one results folder.

use std::path::PathBuf;

use anyhow::bail;
use bayesteer::reproduce::{ReproduceJob, SweepConfig, TrackSet, reproduce, sweep};
use clap::Args;

use super::{Context, progress};

/// Arguments of `bayesteer reproduce`.
#[derive(Debug, Args)]
pub struct ReproduceArgs {
    /// The results folder (README.md, results.csv, figures/, runs/, ...).
    #[arg(long, default_value = "results")]
    out: PathBuf,
    /// auto (TORCS's tracks when found, else the project's; the default),
    /// torcs or project.
    #[arg(long)]
    tracks: Option<TrackSet>,
    /// Instead of the experiment, the CoV sweep of this config (e.g.
    /// configs/sweep-cov.toml): train the BNN over its grid, drive under
    /// the paper's CoV trigger, write the answer to OUT/README.md.
    #[arg(long, value_name = "CONFIG")]
    sweep: Option<PathBuf>,
    /// The small variant: little data, a few epochs, short drives (checks
    /// the pipeline in a couple of minutes; its numbers mean little).
    #[arg(long)]
    quick: bool,
    /// Seed of every random draw.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Parallel drives (default: one per core).
    #[arg(long, default_value_t = 0)]
    jobs: usize,
    /// Replace the results in a folder that already holds some.
    #[arg(long)]
    force: bool,
    /// Drive each (track, controller) this many times with different
    /// seeds (training once); more than one adds rates with 95 % intervals.
    #[arg(long, default_value_t = 1)]
    repeats: u32,
    /// Keep the training datasets (data/train.mcap, the DAgger iterations'
    /// data) instead of removing them once every drive has run.
    #[arg(long)]
    keep_datasets: bool,
    /// Add a controller per estimator: the BNN's moments (one pass) under
    /// the calibrated std, and MC dropout and a deep ensemble of five, each
    /// trained on the same data, calibrated and alone.
    #[arg(long)]
    estimators: bool,
}

impl ReproduceArgs {
    /// Runs the command.
    pub fn run(self, ctx: &Context) -> anyhow::Result<()> {
        let stages = progress::Stages::new(ctx, "reproduce");
        let mut say = |line: &str| stages.line(line);
        if let Some(path) = &self.sweep {
            if self.quick || self.tracks.is_some() || self.estimators {
                bail!(
                    "--sweep takes its tracks, data, training and controllers from its config: \
                     drop --quick, --tracks and --estimators"
                );
            }
            let mut config = SweepConfig::load(path)?;
            config.seed = self.seed;
            sweep(&config, path, &self.out, self.force, &mut say)?;
            println!("sweep in {}", self.out.join("README.md").display());
            return Ok(());
        }
        let job = ReproduceJob {
            out: self.out.clone(),
            tracks: self.tracks.unwrap_or(TrackSet::Auto),
            quick: self.quick,
            seed: self.seed,
            jobs: self.jobs,
            force: self.force,
            repeats: self.repeats,
            keep_datasets: self.keep_datasets,
            estimators: self.estimators,
        };
        reproduce(&job, &mut say)?;
        println!("results in {}", self.out.join("README.md").display());
        Ok(())
    }
}

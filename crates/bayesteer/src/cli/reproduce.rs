//! `bayesteer reproduce`: the paper's experiment end to end (collect,
//! train both networks, drive every test track with every controller),
//! with its table and figures, in one results folder.

use std::path::PathBuf;

use bayesteer::reproduce::{ReproduceJob, TrackSet, reproduce};
use clap::Args;

use super::Context;

/// Arguments of `bayesteer reproduce`.
#[derive(Debug, Args)]
pub struct ReproduceArgs {
    /// The results folder (README.md, results.csv, figures/, runs/, ...).
    #[arg(long, default_value = "results")]
    out: PathBuf,
    /// auto (TORCS's tracks when installed, else the project's), torcs or
    /// project.
    #[arg(long, default_value = "auto")]
    tracks: TrackSet,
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
}

impl ReproduceArgs {
    /// Runs the command.
    pub fn run(self, ctx: &Context) -> anyhow::Result<()> {
        let job = ReproduceJob {
            out: self.out.clone(),
            tracks: self.tracks,
            quick: self.quick,
            seed: self.seed,
            jobs: self.jobs,
            force: self.force,
            repeats: self.repeats,
        };
        let start = std::time::Instant::now();
        reproduce(&job, &mut |line| {
            if !ctx.quiet {
                eprintln!("[{:>6.1} s] {line}", start.elapsed().as_secs_f64());
            }
        })?;
        println!("results in {}", self.out.join("README.md").display());
        Ok(())
    }
}

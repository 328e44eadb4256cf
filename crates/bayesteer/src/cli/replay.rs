//! `bayesteer replay`: a drive again, from the job.json it left: the same
//! model, track, supervisor, faults and seed, so the same drive, written to
//! a new folder at another log rate (every tick by default). reproduce and
//! a study log their drives sparsely; this is how one of them is watched
//! closely.

use std::path::PathBuf;

use anyhow::Context as _;
use bayesteer::drive::{DriveJob, drive};
use clap::Args;

use super::{Context, progress};

/// Arguments of `bayesteer replay`.
#[derive(Debug, Args)]
pub struct ReplayArgs {
    /// The job.json of a drive (as drive, eval, reproduce and study write
    /// it beside report.json).
    job: PathBuf,
    /// Output folder for the new drive.mcap, report.json, ticks.csv and
    /// job.json.
    #[arg(long)]
    out: PathBuf,
    /// Write drive.mcap and ticks.csv every k-th tick (handover events and
    /// changes of driver always).
    #[arg(long, default_value_t = 1)]
    log_every: u32,
    /// Replace existing outputs.
    #[arg(long)]
    force: bool,
}

impl ReplayArgs {
    /// Runs the command.
    pub fn run(self, ctx: &Context) -> anyhow::Result<()> {
        let text = std::fs::read_to_string(&self.job)
            .with_context(|| format!("cannot read {}", self.job.display()))?;
        let mut job: DriveJob = serde_json::from_str(&text)
            .with_context(|| format!("{} is not the job.json of a drive", self.job.display()))?;
        if self.out.canonicalize().ok() == job.out.as_ref().and_then(|o| o.canonicalize().ok()) {
            anyhow::bail!(
                "--out {} is the folder of the drive being replayed; give another",
                self.out.display()
            );
        }
        job.out = Some(self.out.clone());
        job.log_every = self.log_every;
        job.ticks_csv_every = self.log_every;
        job.force = self.force;
        progress::stage(ctx, &format!("replay: driving {} again", job.track));
        let outcome = drive(&job, &mut |_| {})
            .with_context(|| format!("replaying {}", self.job.display()))?;
        print!("{}", outcome.report.table());
        println!("wrote {}", self.out.display());
        Ok(())
    }
}

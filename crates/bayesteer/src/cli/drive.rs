//! `bayesteer drive` and `bayesteer eval`: a model steers, the supervisor
//! watches its uncertainty and hands over to the safety driver.

use std::path::PathBuf;

use anyhow::Context as _;
use bayesteer::drive::{DriveJob, drive};
use bayesteer::eval::{EvalJob, eval, table_markdown};
use bayesteer::expert::ExpertKind;
use bayesteer_sim::lidar::LidarParams;
use bayesteer_supervisor::{SupervisorConfig, Trigger};
use clap::Args;

use super::{Context, progress, read_toml};

/// The settings `drive` and `eval` share.
#[derive(Debug, Args)]
pub struct DriveSettings {
    /// The model file (.safetensors from `bayesteer train`).
    #[arg(long)]
    model: PathBuf,
    /// When to hand over: cov:T (|CoV| > T %, the paper's, T = 3),
    /// std:T (std > T), relstd:R:F (std > R * max(|mean|, F), sound near a
    /// zero mean) or never (the network alone).
    #[arg(long, default_value = "cov:3")]
    trigger: Trigger,
    /// Consecutive triggered ticks before the safety driver takes over.
    #[arg(long, default_value_t = 50)]
    on: u32,
    /// Consecutive clear ticks before the network gets the wheel back.
    #[arg(long, default_value_t = 50)]
    off: u32,
    /// Monte Carlo samples of the steering per tick.
    #[arg(long, default_value_t = 30)]
    samples: usize,
    /// Laps to drive.
    #[arg(long, default_value_t = 1)]
    laps: u32,
    /// Simulated time limit in s (default: the laps at a third of the
    /// cruise speed, plus a minute).
    #[arg(long)]
    time_limit: Option<f64>,
    /// The safety driver: mpc or pid.
    #[arg(long, default_value = "mpc")]
    safety: ExpertKind,
    /// Turn the takeover mode off: at a handover the safety driver steers
    /// only and the shared speed controller keeps the cruise (default: it
    /// owns the speed until it has recovered the line).
    #[arg(long)]
    no_takeover: bool,
    /// Cruise speed, mph (capped in curves by the shared speed controller).
    #[arg(long, default_value_t = 60.0)]
    speed: f64,
    /// Seed of the Monte Carlo draws and of the world.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Write drive.mcap every k-th tick (handover events always).
    #[arg(long, default_value_t = 1)]
    log_every: u32,
    /// A sensor configuration (TOML of LidarParams) the drive must use; it
    /// must be the model's (default: the model's).
    #[arg(long)]
    lidar: Option<PathBuf>,
    /// Replace existing outputs.
    #[arg(long)]
    force: bool,
}

impl DriveSettings {
    fn job(&self, track: String, out: Option<PathBuf>) -> anyhow::Result<DriveJob> {
        let supervisor = SupervisorConfig {
            trigger: self.trigger,
            on_ticks: self.on,
            off_ticks: self.off,
        };
        supervisor.validate()?;
        let lidar = match &self.lidar {
            Some(p) => Some(read_toml::<LidarParams>(p)?),
            None => None,
        };
        Ok(DriveJob {
            model: self.model.clone(),
            track,
            supervisor,
            samples: self.samples,
            laps: self.laps,
            time_limit_s: self.time_limit,
            safety: self.safety,
            takeover: !self.no_takeover,
            cruise_mph: self.speed,
            seed: self.seed,
            lidar,
            out,
            log_every: self.log_every,
            force: self.force,
            ..DriveJob::default()
        })
    }
}

/// Arguments of `bayesteer drive`.
#[derive(Debug, Args)]
pub struct DriveArgs {
    #[command(flatten)]
    settings: DriveSettings,
    /// Track to drive: a project track, torcs:NAME, or a track file.
    #[arg(long)]
    track: String,
    /// Output folder for drive.mcap, report.json, ticks.csv and job.json.
    #[arg(long)]
    out: PathBuf,
}

impl DriveArgs {
    /// Runs the command.
    pub fn run(self, ctx: &Context) -> anyhow::Result<()> {
        let job = self
            .settings
            .job(self.track.clone(), Some(self.out.clone()))?;
        let pb = progress::bar(
            ctx,
            1000,
            "{prefix} [{bar:30}] {percent:>3}% {msg} ({elapsed})",
        );
        pb.set_prefix(self.track.clone());
        let outcome = drive(&job, &mut |p| {
            pb.set_position((p.fraction * 1000.0) as u64);
            pb.set_message(format!(
                "{} handovers{}",
                p.handovers,
                if p.manual { ", safety driver" } else { "" }
            ));
        })
        .with_context(|| format!("driving {}", self.track))?;
        pb.finish_and_clear();
        print!("{}", outcome.report.table());
        println!("wrote {}", self.out.display());
        Ok(())
    }
}

/// Arguments of `bayesteer eval`.
#[derive(Debug, Args)]
pub struct EvalArgs {
    #[command(flatten)]
    settings: DriveSettings,
    /// Tracks, comma separated.
    #[arg(long, value_delimiter = ',', required = true)]
    tracks: Vec<String>,
    /// Output folder: a sub-folder per track, eval.md and eval.csv.
    #[arg(long)]
    out: PathBuf,
    /// Parallel drives (default: one per core).
    #[arg(long, default_value_t = 0)]
    jobs: usize,
}

impl EvalArgs {
    /// Runs the command.
    pub fn run(self, _ctx: &Context) -> anyhow::Result<()> {
        let base = self.settings.job(String::new(), None)?;
        let reports = eval(&EvalJob {
            base,
            tracks: self.tracks.clone(),
            out: Some(self.out.clone()),
            jobs: self.jobs,
        })?;
        print!("{}", table_markdown(&reports));
        println!("wrote {}", self.out.display());
        Ok(())
    }
}

//! `bayesteer collect`: an expert laps a track at several cruise speeds and
//! its scans and steering are written to an MCAP dataset.

use std::path::PathBuf;

use anyhow::Context as _;
use bayesteer::collect::{CollectJob, PerturbParams, collect};
use bayesteer::expert::ExpertKind;
use bayesteer_log::LogEncoding;
use clap::Args;

use super::{Context, progress, read_toml};

/// Arguments of `bayesteer collect`.
#[derive(Debug, Args)]
pub struct CollectArgs {
    /// Track to drive: a project track, torcs:NAME, or a track file;
    /// several separated by commas go into one dataset.
    #[arg(long, default_value = "torcs:forza")]
    track: String,
    /// Factors on each track's width, comma separated; one set of runs per
    /// factor (the centreline stays, both edges move).
    #[arg(long, value_delimiter = ',', default_value = "1")]
    width_scale: Vec<f64>,
    /// Also drive the mirror image of every track (left and right swapped;
    /// the scans and the steering mirror with it).
    #[arg(long)]
    mirror: bool,
    /// Cruise speeds in mph, comma separated; one run per speed.
    #[arg(long, value_delimiter = ',', default_value = "40,50,60,70")]
    speeds: Vec<f64>,
    /// Laps per run.
    #[arg(long, default_value_t = 1)]
    laps: u32,
    /// The expert: pid (the paper's) or mpc.
    #[arg(long, default_value = "pid")]
    driver: ExpertKind,
    /// Seed of the LIDAR noise and the perturbations.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Record every k-th 2 ms tick.
    #[arg(long, default_value_t = 1)]
    every: u32,
    /// Multiplicative LIDAR noise N(1, 0.1), as SCR's.
    #[arg(long)]
    noise: bool,
    /// Start offsets from the centreline in m, comma separated; one run per
    /// speed and offset.
    #[arg(
        long,
        value_delimiter = ',',
        allow_hyphen_values = true,
        default_value = "0"
    )]
    start_offsets: Vec<f64>,
    /// Add perturbation runs' nudges off the racing line, recording the
    /// expert's recovery (off in the paper).
    #[arg(long)]
    perturb: bool,
    /// A TOML file with a whole collect job (see configs/); flags given on
    /// the command line are not applied on top of it.
    #[arg(long, conflicts_with_all = ["track", "width_scale", "mirror", "speeds", "laps", "driver", "seed", "every", "noise", "start_offsets", "perturb"])]
    config: Option<PathBuf>,
    /// The dataset file to write (.mcap).
    #[arg(long)]
    out: PathBuf,
    /// The dataset's message encoding: protobuf (compact; Foxglove's
    /// official message types) or json. Applies with --config too.
    #[arg(long, value_name = "protobuf|json")]
    log_encoding: Option<LogEncoding>,
    /// Replace the output file if it exists.
    #[arg(long)]
    force: bool,
}

impl CollectArgs {
    /// Runs the command.
    pub fn run(self, ctx: &Context) -> anyhow::Result<()> {
        let mut job = match &self.config {
            Some(path) => read_toml::<CollectJob>(path)?,
            None => {
                let mut job = CollectJob {
                    track: self.track.clone(),
                    width_scales: self.width_scale.clone(),
                    mirror: self.mirror,
                    speeds_mph: self.speeds.clone(),
                    laps: self.laps,
                    driver: self.driver,
                    seed: self.seed,
                    every: self.every,
                    start_offsets: self.start_offsets.clone(),
                    perturb: self.perturb.then(PerturbParams::default),
                    ..CollectJob::default()
                };
                job.world.lidar.noise = self.noise;
                job.world.seed = self.seed;
                job
            }
        };
        job.out = self.out.clone();
        job.force = self.force;
        if let Some(e) = self.log_encoding {
            job.log_encoding = e;
        }
        let pb = progress::bar(
            ctx,
            1000,
            "{prefix} [{bar:30}] {percent:>3}% {msg} ({elapsed})",
        );
        let summary = collect(&job, &mut |p| {
            pb.set_prefix(format!(
                "{:.0} mph (run {}/{})",
                p.speed_mph,
                p.run + 1,
                p.runs
            ));
            pb.set_position((p.fraction * 1000.0) as u64);
            pb.set_message(format!("lap {} | {} samples", p.lap, p.samples));
        })
        .with_context(|| format!("collecting on {}", job.track))?;
        pb.finish_and_clear();
        for r in &summary.runs {
            let crash = r
                .crash_s
                .map_or("no crash".into(), |s| format!("CRASHED at s = {s:.1} m"));
            println!(
                "{} {:>5.1} mph offset {:+.1} m: {} lap(s), {} samples, {crash}, off track {:.2} s, mean |trackPos| {:.3}",
                r.track,
                r.speed_mph,
                r.start_offset,
                r.laps,
                r.samples,
                r.off_track_s,
                r.mean_abs_track_pos
            );
        }
        println!(
            "wrote {} samples to {}",
            summary.samples,
            summary.out.display()
        );
        Ok(())
    }
}

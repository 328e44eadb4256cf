//! `bayesteer drive` and `bayesteer eval`: a model steers, the supervisor
//! watches its uncertainty and hands over to the safety driver.

use std::path::PathBuf;

use anyhow::Context as _;
use bayesteer::drive::{DriveJob, UnreadableScan, drive};
use bayesteer::eval::{EvalJob, check_tracks, eval_with_progress, table_markdown};
use bayesteer::expert::ExpertKind;
use bayesteer_bnn::Estimator;
use bayesteer_log::LogEncoding;
use bayesteer_sim::lidar::{LidarParams, SensorFault};
use bayesteer_supervisor::{HandBack, SupervisorConfig, Trigger};
use clap::Args;

use super::{Context, progress, read_toml};

/// The settings `drive` and `eval` share.
#[derive(Debug, Args)]
pub struct DriveSettings {
    /// The model file (.safetensors from `bayesteer train`).
    #[arg(long)]
    model: PathBuf,
    /// A named controller instead of the flags below: `recommended` (the
    /// project's recommended estimator, trigger, hysteresis, hand-back
    /// rule, least manual time and safety driver; see
    /// crates/bayesteer/src/recommended.rs).
    #[arg(long, conflicts_with_all = ["trigger", "on", "off", "hand_back", "min_manual", "estimator", "safety"])]
    controller: Option<String>,
    /// When to hand over: cov:T (|CoV| > T %, the paper's, T = 3),
    /// std:T (std > T), relstd:R:F (std > R * max(|mean|, F), sound near a
    /// zero mean), calibrated[:ALPHA] (std above the threshold the model's
    /// stored calibration gives: the std exceeds it on a share ALPHA of the
    /// validation split, default 0.01), risk:H[:ALPHA] (the failure
    /// predictor train-risk stored, for H s ahead), riskp:P,
    /// spread[:ALPHA] (std above the threshold it exceeds on a share ALPHA
    /// of the well-driven ticks of train-risk's rollouts), never (the
    /// network alone), any(A,B,...) (when any of them holds) or
    /// prefer(A,B) (A where the model file holds what A reads, a failure
    /// predictor or a calibration, else B).
    #[arg(long, default_value = "cov:3")]
    trigger: Trigger,
    /// Consecutive triggered ticks before the safety driver takes over.
    #[arg(long, default_value_t = 50)]
    on: u32,
    /// Consecutive ready ticks (see --hand-back) before the network gets
    /// the wheel back.
    #[arg(long, default_value_t = 50)]
    off: u32,
    /// What makes a manual tick ready: clear (the trigger is clear, the
    /// paper's) or agree:TOL[:CURV] (also the network's steering within TOL
    /// of the safety driver's, and the track's |curvature| ahead below CURV
    /// 1/m, default 0.01).
    #[arg(long, default_value = "clear")]
    hand_back: HandBack,
    /// Ticks the safety driver keeps the wheel at least after a takeover.
    #[arg(long, default_value_t = 0)]
    min_manual: u32,
    /// Monte Carlo samples of the steering per tick (a `calibrated`
    /// trigger needs the count the model was calibrated with, 30 unless
    /// trained with another --calibration-samples).
    #[arg(long, default_value_t = bayesteer::drive::DEFAULT_SAMPLES)]
    samples: usize,
    /// How a BNN's spread is estimated: `mc` (the samples) or `moments`
    /// (mean and variance propagated through the layers in one pass).
    #[arg(long, default_value = "mc")]
    estimator: Estimator,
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
    /// drive.mcap's message encoding: protobuf (compact; Foxglove's
    /// official message types) or json.
    #[arg(long, default_value_t = LogEncoding::default(), value_name = "protobuf|json")]
    log_encoding: LogEncoding,
    /// A sensor configuration (TOML of LidarParams) the drive must use; it
    /// must be the model's (default: the model's).
    #[arg(long)]
    lidar: Option<PathBuf>,
    /// A sensor fault on the network's scan, KIND[:VALUE]:BEAMS@T (from T s
    /// on; BEAMS `all` or indices like 0,9,18): dead[:max|-1], stuck,
    /// noise:K (std times K), bias:M (offset, m), dropout:DURATION:all (no
    /// scan for e.g. 200ms), nan, inf. Repeatable, applied in order.
    /// Examples: nan:9@10, dead:0,9,18@20, noise:5:all@0, bias:2.0:9@5,
    /// dropout:200ms:all@10.
    #[arg(long = "fault", value_name = "SPEC")]
    faults: Vec<SensorFault>,
    /// With `--trigger never` (no supervisor), what the network does with a
    /// scan no working sensor gives (NaN, inf, beyond the range, missing):
    /// `hold` its last command (counted in report.json's
    /// `held_command_ticks`) or `error` (the drive fails). A supervisor
    /// always hands over.
    #[arg(long, default_value = "hold", value_name = "hold|error")]
    unreadable_scan: UnreadableScan,
    /// Do not keep the per-tick record (no ticks.csv; drive.mcap still logs
    /// every --log-every-th tick): memory stays flat on drives of hours.
    #[arg(long)]
    no_ticks: bool,
    /// Score each scan's input novelty (ticks.csv's novelty_mahalanobis and
    /// novelty_knn, the distances to the training scans the model file
    /// holds).
    #[arg(long)]
    novelty: bool,
    /// Replace existing outputs.
    #[arg(long)]
    force: bool,
}

impl DriveSettings {
    fn job(&self, track: String, out: Option<PathBuf>) -> anyhow::Result<DriveJob> {
        let supervisor = SupervisorConfig {
            trigger: self.trigger.clone(),
            on_ticks: self.on,
            off_ticks: self.off,
            hand_back: self.hand_back,
            min_manual_ticks: self.min_manual,
        };
        let lidar = match &self.lidar {
            Some(p) => Some(read_toml::<LidarParams>(p)?),
            None => None,
        };
        let mut job = DriveJob {
            model: self.model.clone(),
            track,
            supervisor,
            samples: self.samples,
            estimator: self.estimator,
            laps: self.laps,
            time_limit_s: self.time_limit,
            safety: self.safety,
            takeover: !self.no_takeover,
            cruise_mph: self.speed,
            seed: self.seed,
            lidar,
            faults: self.faults.clone(),
            unreadable_scan: self.unreadable_scan,
            keep_ticks: !self.no_ticks,
            novelty: self.novelty,
            out,
            log_every: self.log_every,
            log_encoding: self.log_encoding,
            force: self.force,
            ..DriveJob::default()
        };
        // A calibrated trigger is resolved, and the rest checked, when the
        // drive loads the model.
        if let Some(name) = &self.controller {
            bayesteer::recommended::named(name)
                .context("--controller")?
                .apply(&mut job);
        }
        Ok(job)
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
        for w in check_tracks(std::slice::from_ref(&self.track))? {
            tracing::warn!("{w}");
        }
        let pb = progress::bar(
            ctx,
            1000,
            "{prefix} [{bar:30}] {percent:>3}% {msg} ({elapsed})",
        );
        pb.set_prefix(self.track.clone());
        progress::stage(ctx, &format!("drive: driving {}", self.track));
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
    pub fn run(self, ctx: &Context) -> anyhow::Result<()> {
        let base = self.settings.job(String::new(), None)?;
        let n = self.tracks.len();
        let pb = progress::bar(
            ctx,
            n as u64,
            "eval [{bar:30}] {pos}/{len} drives, last: {msg} ({elapsed})",
        );
        progress::stage(ctx, &format!("eval: driving {n} tracks"));
        let done = std::sync::atomic::AtomicUsize::new(0);
        let outcome = eval_with_progress(
            &EvalJob {
                base,
                tracks: self.tracks.clone(),
                out: Some(self.out.clone()),
                jobs: self.jobs,
            },
            &|track| {
                let k = done.fetch_add(1, std::sync::atomic::Ordering::SeqCst) + 1;
                pb.set_message(track.to_string());
                pb.inc(1);
                progress::stage(ctx, &format!("eval: drove {track} ({k} of {n})"));
            },
        )?;
        pb.finish_and_clear();
        for w in &outcome.warnings {
            tracing::warn!("{w}");
        }
        print!("{}", table_markdown(&outcome.rows));
        println!("wrote {}", self.out.display());
        // The table holds every row; the exit code still says some failed.
        match outcome.failure() {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }
}

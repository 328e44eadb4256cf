//! `bayesteer reproduce`: the paper's experiment end to end, in one folder.
//!
//! 1. collect: the PID expert laps the training track at several speeds;
//! 2. train: the BNN and its DNN twin on that dataset, and a BNN by DAgger
//!    on the same track ([`crate::dagger`], `models/dagger/`: the expert
//!    labels the states the network visits);
//! 3. calibrate: training stores the BNN's calibration in its model file
//!    (the supervisor's std on the validation split, [`crate::calibrate`]);
//!    `calibrated:0.01` resolves against it, as every drive does;
//! 4. drive every test track with each controller (the paper's CoV
//!    supervisor, our calibrated std supervisor, the project's
//!    `recommended` controller, the BNN alone, the DNN alone, the DAgger
//!    BNN alone and with the `recommended` controller), a worker per core;
//! 5. write README.md (the table beside what the paper reports, matched or
//!    not), results.csv / results.json, figures/, and plan.json with the
//!    resolved configuration and seeds.
//!
//! Every number in the folder comes from this run.

mod claims;
mod models;
mod odd;
mod plan;
mod results;
mod sweep;
mod sweep_drives;
mod sweep_figures;
mod sweep_readme;
mod sweep_report;
mod sweep_stats;

pub use claims::{
    Claim, HAIRPIN_LEAD_M, Verdict, claim_for, drive_matches, hairpin_at, judge, summary,
};
pub use models::ModelSummary;
pub use odd::{gaussian_odd_fraction, odd_fraction};
pub use plan::{
    ControllerPlan, DAGGER_MODEL, DAGGER_RECOMMENDED, DaggerPlan, PAPER_TESTS, PAPER_TRAIN, Plan,
    TrackSet, imitation_kinds, plan,
};
pub use results::{ResultRow, verdicts, write_results};
pub use sweep::{
    ALONE, Design, SWEEP_TRIGGERS, Setting, SweepConfig, SweepDrive, SweepGrid, SweepResult, sweep,
};
pub use sweep_report::{ClaimCount, SettingSummary, claims_matched, summarise};
pub use sweep_stats::{
    COV_LIMIT, COV_LIMIT_NO_100, DriveStats, Part, PartStats, drive_stats, pool,
};

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use bayesteer_bnn::EpochStats;
use bayesteer_sim::track::catalog::load_track;
use bayesteer_supervisor::{SupervisorConfig, Trigger};
use serde::Serialize;

use crate::collect::{CollectJob, collect};
use crate::drive::{DriveJob, DriveReport, drive_model};
use crate::eval::track_folder;
use crate::figures::{MapColouring, drive_map, drive_timeseries, loss_curves};
use crate::outputs::write_atomic;
use crate::parallel::parallel_map;
use crate::train::{TrainJob, train};
use models::{TrainedModel, train_dagger};

/// What to run.
#[derive(Debug, Clone)]
pub struct ReproduceJob {
    /// The results folder.
    pub out: PathBuf,
    /// Which tracks.
    pub tracks: TrackSet,
    /// The small variant (for CI): fewer speeds, less data, a few epochs,
    /// short drives.
    pub quick: bool,
    /// Seed of everything.
    pub seed: u64,
    /// Parallel drives (0: one per core).
    pub jobs: usize,
    /// Reuse a non-empty results folder, replacing its files.
    pub force: bool,
    /// Drives per (track, controller), each with its own seed (the first
    /// with the plan's seed, the others with the study's repeat seeds);
    /// with more than one the README adds rates with intervals.
    pub repeats: u32,
    /// Keep the training datasets (`data/train.mcap` and each DAgger
    /// iteration's `models/dagger/iter-<i>/data.mcap`); by default they are
    /// removed once every drive has run, since the same command regenerates
    /// them byte for byte and they are most of the folder.
    pub keep_datasets: bool,
    /// A controller per estimator besides the paper's ([`Plan::with_estimators`]):
    /// MC dropout and a deep ensemble are trained too.
    pub estimators: bool,
}

/// One finished drive of the comparison.
#[derive(Debug, Clone, Serialize)]
pub struct DriveResult {
    /// Test track.
    pub track: String,
    /// Controller.
    pub controller: ControllerPlan,
    /// The trigger actually used (the calibrated one resolved).
    pub trigger: String,
    /// The model file driven, relative to the results folder.
    pub model_file: String,
    /// Repeat index (0: the plan's seed).
    pub repeat: u32,
    /// The drive's report.
    pub report: DriveReport,
    /// Where it was written, relative to the results folder.
    pub folder: String,
}

/// The rate of each drive's drive.mcap and ticks.csv: every 250th tick
/// (2 Hz), every handover event and (ticks.csv) every change of driver
/// whatever the rate. The figures are drawn from every tick, in memory; a
/// drive's job.json, given to `bayesteer drive` with `--log-every 1`,
/// logs the same drive at every tick. At 20 Hz the demo's 28 drive logs
/// were 96 MB, most of its folder.
pub const DRIVE_LOG_EVERY: u32 = 250;

/// Runs the experiment; `say` gets one line per stage.
pub fn reproduce(
    job: &ReproduceJob,
    say: &mut (dyn FnMut(&str) + Send),
) -> Result<Vec<DriveResult>> {
    if job.repeats == 0 {
        bail!("--repeats must be at least 1");
    }
    let mut plan = plan(job.tracks, job.quick, job.seed)?;
    if job.estimators {
        plan = plan.with_estimators();
    }
    prepare_folder(&job.out, job.force)?;
    if let Some(note) = &plan.note {
        say(note);
    }
    write_atomic(
        &job.out.join("plan.json"),
        serde_json::to_string_pretty(&plan)?.as_bytes(),
    )?;
    let out = &job.out;

    say(&format!(
        "collect: PID on {} at {:?} mph",
        plan.train_track, plan.speeds_mph
    ));
    let data = out.join("data/train.mcap");
    std::fs::create_dir_all(out.join("data"))?;
    let cj = CollectJob {
        track: plan.train_track.clone(),
        speeds_mph: plan.speeds_mph.clone(),
        every: plan.every,
        seed: plan.seed,
        out: data.clone(),
        force: job.force,
        ..CollectJob::default()
    };
    let collected = collect(&cj, &mut |_| {})?;
    if let Some(r) = collected.runs.iter().find(|r| r.crash_s.is_some()) {
        bail!(
            "the expert crashed while collecting at {} mph; the dataset would be unusable",
            r.speed_mph
        );
    }
    say(&format!("collect: {} samples", collected.samples));

    std::fs::create_dir_all(out.join("models"))?;
    let mut models = Vec::new();
    for kind in imitation_kinds(plan.estimators) {
        let name = kind.as_str();
        say(&format!(
            "train: {name} ({:?} hidden, up to {} epochs)",
            plan.hidden, plan.train.epochs
        ));
        let tj = TrainJob {
            datasets: vec![data.clone()],
            kind,
            hidden: plan.hidden.clone(),
            config: plan.train.clone(),
            out: out.join(format!("models/{name}.safetensors")),
            force: job.force,
            calibration_samples: plan.samples,
            resume: false,
        };
        let outcome = train(&tj, &mut |_: &EpochStats| true)?;
        say(&format!(
            "train: {name} best epoch {} of {}, validation loss {:.5}",
            outcome.history.best_epoch,
            outcome.history.epochs_run(),
            outcome.history.best_val_loss
        ));
        models.push(TrainedModel::load(name, tj.out.clone(), outcome.history)?);
    }
    let (dagger, dagger_data) = train_dagger(&plan, out, &data, &models[0], job.force, say)?;
    models.push(dagger);
    std::fs::create_dir_all(out.join("figures"))?;
    let curves: Vec<(&str, &bayesteer_bnn::History)> =
        models.iter().map(|m| (m.name, &m.history)).collect();
    loss_curves(&curves).save_png(&out.join("figures/loss.png"))?;

    let threshold = match crate::calibrate::resolve_trigger(
        &Trigger::Calibrated {
            alpha: plan.calibration_alpha,
        },
        &models[0].model,
        &models[0].meta,
        &models[0].path.display().to_string(),
        bayesteer_bnn::Estimator::Mc,
        plan.samples,
    )? {
        Trigger::Std { threshold } => threshold,
        other => bail!("calibration resolved to {other}, not a std threshold"),
    };
    say(&format!(
        "calibrate: the BNN's std on its validation split has its {:.0} % quantile at {threshold:.5}",
        100.0 * (1.0 - plan.calibration_alpha)
    ));

    let mut tasks = Vec::new();
    for k in 0..job.repeats {
        for track in &plan.test_tracks {
            for c in &plan.controllers {
                tasks.push((track.clone(), c.clone(), k));
            }
        }
    }
    say(&format!(
        "drive: {} tracks x {} controllers x {} repeats",
        plan.test_tracks.len(),
        plan.controllers.len(),
        job.repeats
    ));
    // each drive says how it ended as it finishes, counted
    let told = std::sync::Mutex::new((0usize, &mut *say));
    let results = parallel_map(&tasks, job.jobs, |_, (track, c, k)| {
        let m = models
            .iter()
            .find(|m| m.name == c.model)
            .with_context(|| format!("controller {}: no model `{}`", c.name, c.model))?;
        let r = run_one(&plan, out, track, c, *k, m)
            .with_context(|| format!("driving {track} with {}", c.name));
        let end = match &r {
            Ok(r) if r.report.completed => "completed".to_string(),
            Ok(r) => match r.report.crash {
                Some(cr) => format!("crashed at s = {:.0} m", cr.s),
                None => "time limit".to_string(),
            },
            Err(e) => format!("failed: {e:#}"),
        };
        let handovers = r.as_ref().map_or(0, |r| r.report.handover_count);
        if let Ok(mut t) = told.lock() {
            t.0 += 1;
            let line = format!(
                "[{}/{}] drive: {track} {} (repeat {k}): {end}, {handovers} handovers",
                t.0,
                tasks.len(),
                c.name
            );
            (t.1)(&line);
        }
        r
    });
    let done = results.into_iter().collect::<Result<Vec<_>>>()?;
    let trained: Vec<ModelSummary> = models.iter().map(|m| m.summary(out)).collect();
    let mut datasets = vec![data];
    datasets.extend(dagger_data);
    let datasets = if job.keep_datasets {
        Datasets::Kept(relative_to(out, &datasets))
    } else {
        let bytes = remove_datasets(&datasets)?;
        say(&format!(
            "removed the training datasets ({:.0} MB; --keep-datasets keeps them)",
            bytes as f64 / 1e6
        ));
        Datasets::Removed {
            files: relative_to(out, &datasets),
            bytes,
        }
    };
    write_results(
        out,
        &plan,
        &done,
        &trained,
        threshold,
        collected.samples,
        &datasets,
    )?;
    say(&format!("wrote {}", out.join("README.md").display()));
    Ok(done)
}

/// What became of the training datasets, for the README.
#[derive(Debug, Clone, PartialEq)]
pub enum Datasets {
    /// Kept: these files, relative to the results folder.
    Kept(Vec<String>),
    /// Removed after the drives: these files, of `bytes` in all.
    Removed {
        /// The files, relative to the results folder.
        files: Vec<String>,
        /// Their size in all.
        bytes: u64,
    },
}

fn relative_to(out: &Path, files: &[PathBuf]) -> Vec<String> {
    files
        .iter()
        .map(|f| f.strip_prefix(out).unwrap_or(f).display().to_string())
        .collect()
}

/// Removes the datasets this run wrote; returns their size in all.
fn remove_datasets(files: &[PathBuf]) -> Result<u64> {
    let mut bytes = 0;
    for f in files {
        bytes += std::fs::metadata(f)
            .with_context(|| format!("cannot read {}", f.display()))?
            .len();
        std::fs::remove_file(f).with_context(|| format!("cannot remove {}", f.display()))?;
        // a folder the dataset leaves empty (data/) goes too; one that
        // holds anything else stays
        if let Some(dir) = f.parent() {
            let _ = std::fs::remove_dir(dir);
        }
    }
    Ok(bytes)
}

fn prepare_folder(out: &Path, force: bool) -> Result<()> {
    if out.is_file() {
        bail!("{} is a file, not a results folder", out.display());
    }
    if out.is_dir() && std::fs::read_dir(out)?.next().is_some() && !force {
        bail!(
            "{} already holds results; refusing to overwrite them (pass --force, or choose another --out)",
            out.display()
        );
    }
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))
}

fn run_one(
    plan: &Plan,
    out: &Path,
    track: &str,
    c: &ControllerPlan,
    repeat: u32,
    trained: &TrainedModel,
) -> Result<DriveResult> {
    let (model_path, model, meta) = (&trained.path, &trained.model, &trained.meta);
    let planned: Trigger = c.trigger.parse()?;
    let (seed, folder) = if repeat == 0 {
        (
            plan.seed,
            format!("runs/{}/{}", track_folder(track), c.name),
        )
    } else {
        (
            crate::study::runner::repeat_seed(plan.seed, repeat),
            format!("runs/{}/{}-r{repeat}", track_folder(track), c.name),
        )
    };
    let mut dj = DriveJob {
        model: model_path.to_path_buf(),
        track: track.to_string(),
        supervisor: SupervisorConfig {
            trigger: planned,
            on_ticks: plan.hysteresis,
            off_ticks: plan.hysteresis,
            ..SupervisorConfig::default()
        },
        samples: plan.samples,
        estimator: c.estimator,
        cruise_mph: plan.cruise_mph,
        time_limit_s: plan.time_limit_s,
        seed,
        out: Some(out.join(&folder)),
        log_every: DRIVE_LOG_EVERY,
        ticks_csv_every: DRIVE_LOG_EVERY,
        force: true,
        ..DriveJob::default()
    };
    if let Some(settings) = &c.settings {
        settings.apply(&mut dj);
    }
    let outcome = drive_model(&dj, model, meta, &mut |_| {})?;
    // The drive resolved a calibrated trigger; its report says to what.
    let trigger: Trigger = outcome.report.trigger.parse()?;
    let result = DriveResult {
        track: track.to_string(),
        controller: c.clone(),
        trigger: trigger.to_string(),
        model_file: model_path
            .strip_prefix(out)
            .unwrap_or(model_path)
            .display()
            .to_string(),
        repeat,
        report: outcome.report,
        folder,
    };
    if repeat > 0 {
        return Ok(result);
    }
    let t = load_track(track)?;
    let name = track_folder(track);
    let title = format!("{} - {}", t.name(), c.label);
    if trigger != Trigger::Never {
        drive_map(&t, &outcome.ticks, MapColouring::Driver, &title, 900)
            .save_png(&out.join(format!("figures/map_{name}_{}.png", c.name)))?;
        let thr = match trigger {
            Trigger::Cov { threshold } => Some(threshold),
            _ => None,
        };
        drive_timeseries(&outcome.ticks, &title, thr)
            .save_png(&out.join(format!("figures/timeseries_{name}_{}.png", c.name)))?;
    } else if c.model == "bnn" {
        drive_map(
            &t,
            &outcome.ticks,
            MapColouring::Std,
            &format!("{} - std of the BNN driving alone", t.name()),
            900,
        )
        .save_png(&out.join(format!("figures/std_{name}.png")))?;
    }
    Ok(result)
}

//! The drives of one setting of the CoV sweep: every (track, trigger) of
//! [`SweepConfig::drives`] with the setting's model, on `jobs` workers,
//! each from its own seeded world and predictor, the results kept in the
//! drives' order (so the worker count changes no byte).

use std::path::Path;
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

use anyhow::{Context, Result};
use bayesteer_bnn::{Model, ModelMetadata};
use bayesteer_supervisor::{SupervisorConfig, Trigger};

use super::sweep::{SweepConfig, SweepDrive};
use super::sweep_stats::drive_stats;
use crate::drive::{DriveJob, drive_model};

/// Drives every (track, trigger) of [`SweepConfig::drives`] with one
/// setting's model, on `config.jobs` workers; the results keep the drives'
/// order.
pub(super) fn drive_all(
    config: &SweepConfig,
    name: &str,
    model_path: &Path,
    model: &Model,
    meta: &ModelMetadata,
    say: &mut dyn FnMut(&str),
) -> Result<Vec<SweepDrive>> {
    let tasks = config.drives();
    let next = AtomicUsize::new(0);
    let slots: Mutex<Vec<Option<Result<SweepDrive>>>> =
        Mutex::new(tasks.iter().map(|_| None).collect());
    let workers = if config.jobs == 0 {
        std::thread::available_parallelism().map_or(1, |n| n.get())
    } else {
        config.jobs
    };
    std::thread::scope(|scope| {
        for _ in 0..workers.min(tasks.len()).max(1) {
            scope.spawn(|| {
                loop {
                    let i = next.fetch_add(1, Ordering::SeqCst);
                    let Some((track, trigger)) = tasks.get(i) else {
                        break;
                    };
                    let d = drive_one(config, name, model_path, model, meta, track, trigger)
                        .with_context(|| format!("{name}: driving {track} with {trigger}"));
                    if let Ok(mut v) = slots.lock() {
                        v[i] = Some(d);
                    }
                }
            });
        }
    });
    let mut drives = Vec::new();
    for d in slots
        .into_inner()
        .map_err(|_| anyhow::anyhow!("a drive worker panicked"))?
    {
        let d = d.context("a drive did not run")??;
        say(&format!(
            "drive: {name} {} {}: autonomy {:.3}, {} handovers",
            d.track, d.trigger, d.report.autonomy_share_distance, d.report.handover_count
        ));
        drives.push(d);
    }
    Ok(drives)
}

fn drive_one(
    config: &SweepConfig,
    name: &str,
    model_path: &Path,
    model: &Model,
    meta: &ModelMetadata,
    track: &str,
    trigger: &str,
) -> Result<SweepDrive> {
    let job = DriveJob {
        model: model_path.to_path_buf(),
        track: track.to_string(),
        supervisor: SupervisorConfig {
            trigger: trigger.parse::<Trigger>()?,
            on_ticks: config.hysteresis,
            off_ticks: config.hysteresis,
            ..SupervisorConfig::default()
        },
        samples: config.samples,
        cruise_mph: config.cruise_mph,
        time_limit_s: config.time_limit_s,
        seed: config.seed,
        out: None,
        ..DriveJob::default()
    };
    let d = drive_model(&job, model, meta, &mut |_| {})?;
    let stats = drive_stats(track, &d.ticks)?;
    let mut report = d.report;
    // The models are not kept: name the setting, not a path.
    report.model = format!("{name} (not kept)");
    Ok(SweepDrive {
        track: track.to_string(),
        trigger: trigger.to_string(),
        report,
        stats,
        ticks: d.ticks,
    })
}

//! The drives of one setting of the CoV sweep: every (track, trigger) of
//! [`SweepConfig::drives`] with the setting's model, on `jobs` workers,
//! each from its own seeded world and predictor, the results kept in the
//! drives' order (so the worker count changes no byte).

use std::path::Path;

use anyhow::{Context, Result};
use bayesteer_bnn::{Model, ModelMetadata};
use bayesteer_supervisor::{SupervisorConfig, Trigger};

use super::sweep::{SweepConfig, SweepDrive};
use super::sweep_stats::drive_stats;
use crate::drive::{DriveJob, drive_model};
use crate::parallel::parallel_map;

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
    let results = parallel_map(&tasks, config.jobs, |_, (track, trigger)| {
        drive_one(config, name, model_path, model, meta, track, trigger)
            .with_context(|| format!("{name}: driving {track} with {trigger}"))
    });
    let mut drives = Vec::new();
    for d in results {
        let d = d?;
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

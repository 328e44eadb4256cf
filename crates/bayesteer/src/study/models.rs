//! The models a study trains itself, into `<out>/models/`: from the
//! expert's laps (`[models.NAME.train]`: `NAME.data.mcap`, then
//! `NAME.safetensors`) or with DAgger (`[models.NAME.dagger]`: every
//! iteration under `NAME.dagger/`, the last one's network copied to
//! `NAME.safetensors`). Both use the study's seed, sensor and MC sample
//! count, and both are reused when resuming a study that holds them.

use std::path::PathBuf;

use anyhow::{Context, Result, bail};
use bayesteer_bnn::EpochStats;
use bayesteer_sim::world::WorldParams;

use super::config::{DaggerSource, ModelSource, TrainSource};
use super::runner::StudyJob;
use crate::collect::{CollectJob, collect};
use crate::dagger::dagger;
use crate::outputs::write_atomic;
use crate::train::{TrainJob, train};

/// The model file of `[models.NAME]`: the given file, or the one the study
/// trains (now, or before when resuming).
pub fn model_file(
    job: &StudyJob,
    name: &str,
    src: &ModelSource,
    say: &mut dyn FnMut(&str),
) -> Result<PathBuf> {
    match (&src.train, &src.dagger) {
        (Some(t), _) => train_model(job, name, t, say),
        (None, Some(d)) => dagger_model(job, name, d, say),
        (None, None) => Ok(src.file.clone().unwrap_or_default()),
    }
}

/// The world of the study's drives and laps (its sensor, when it names
/// one).
fn world(job: &StudyJob) -> WorldParams {
    let mut world = WorldParams::default();
    if let Some(s) = &job.config.sensor {
        world.lidar = s.clone();
    }
    world
}

fn train_model(
    job: &StudyJob,
    name: &str,
    t: &TrainSource,
    say: &mut dyn FnMut(&str),
) -> Result<PathBuf> {
    let dir = job.out.join("models");
    let file = dir.join(format!("{name}.safetensors"));
    let data = dir.join(format!("{name}.data.mcap"));
    if job.resume && file.is_file() && data.is_file() {
        return Ok(file);
    }
    std::fs::create_dir_all(&dir)?;
    let seed = job.config.seed;
    say(&format!(
        "models.{name}: PID on {} at {:?} mph",
        t.track, t.speeds_mph
    ));
    let collected = collect(
        &CollectJob {
            track: t.track.clone(),
            speeds_mph: t.speeds_mph.clone(),
            every: t.every,
            seed,
            world: world(job),
            out: data.clone(),
            force: true,
            ..CollectJob::default()
        },
        &mut |_| {},
    )
    .with_context(|| format!("models.{name}: collecting"))?;
    if let Some(r) = collected.runs.iter().find(|r| r.crash_s.is_some()) {
        bail!(
            "models.{name}: the expert crashed on {} at {} mph; the data would be unusable",
            t.track,
            r.speed_mph
        );
    }
    say(&format!(
        "models.{name}: training a {} on {} rows",
        t.kind.as_str(),
        collected.samples
    ));
    train(
        &TrainJob {
            datasets: vec![data.clone()],
            kind: t.kind,
            hidden: t.hidden.clone(),
            config: t.train_config(seed),
            out: file.clone(),
            force: true,
            calibration_samples: job.config.samples,
            resume: false,
        },
        &mut |_: &EpochStats| true,
    )
    .with_context(|| format!("models.{name}: training"))?;
    Ok(file)
}

fn dagger_model(
    job: &StudyJob,
    name: &str,
    d: &DaggerSource,
    say: &mut dyn FnMut(&str),
) -> Result<PathBuf> {
    let dir = job.out.join("models");
    let file = dir.join(format!("{name}.safetensors"));
    let folder = dir.join(format!("{name}.dagger"));
    if job.resume && file.is_file() && folder.join("dagger.json").is_file() {
        return Ok(file);
    }
    std::fs::create_dir_all(&dir)?;
    say(&format!(
        "models.{name}: DAgger, {} iteration(s) on {} at {:?} mph",
        d.iterations, d.track, d.speeds_mph
    ));
    let dj = d.job(job.config.seed, world(job), job.config.samples, folder);
    let outcome = dagger(&dj, &mut |line| say(&format!("models.{name}: {line}")))
        .with_context(|| format!("models.{name}: DAgger"))?;
    let Some(last) = outcome.rows.last() else {
        bail!("models.{name}: DAgger ran no iteration");
    };
    let bytes = std::fs::read(&last.model)
        .with_context(|| format!("models.{name}: cannot read {}", last.model.display()))?;
    write_atomic(&file, &bytes)?;
    Ok(file)
}

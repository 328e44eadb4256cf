//! The models a study trains itself, into `<out>/models/`: from the
//! expert's laps (`[models.NAME.train]`: `NAME.data.mcap`, then
//! `NAME.safetensors`), with DAgger (`[models.NAME.dagger]`: every
//! iteration under `NAME.dagger/`, the last one's network copied to
//! `NAME.safetensors`), or as another model with a failure predictor
//! (`[models.NAME.risk]`: `NAME.safetensors` and `NAME.risk.json`). All use
//! the study's seed, sensor and MC sample count, and all are reused when
//! resuming a study that holds them.

use std::collections::BTreeMap;
use std::path::PathBuf;

use anyhow::{Context, Result, bail};
use bayesteer_bnn::EpochStats;
use bayesteer_sim::world::WorldParams;

use super::config::{DaggerSource, RiskSource, TrainSource};
use super::runner::StudyJob;
use crate::collect::collect;
use crate::dagger::dagger;
use crate::outputs::write_atomic;
use crate::risk::{report_path, train_risk};
use crate::train::{TrainJob, train};

/// The model files of `[models.NAME]`, keyed by name: the given file, or
/// the one the study trains (now, or before when resuming). A `risk`
/// model's own model is resolved first, once, however many models name it.
#[derive(Debug, Default)]
pub struct ModelFiles {
    files: BTreeMap<String, PathBuf>,
}

impl ModelFiles {
    /// The file of `name`, trained on first use.
    pub fn get(
        &mut self,
        job: &StudyJob,
        name: &str,
        say: &mut dyn FnMut(&str),
    ) -> Result<PathBuf> {
        if let Some(f) = self.files.get(name) {
            return Ok(f.clone());
        }
        let Some(src) = job.config.models.get(name) else {
            bail!("models: `{name}` is not a model of this study");
        };
        let file = match (&src.train, &src.dagger, &src.risk) {
            (Some(t), _, _) => train_model(job, name, t, say)?,
            (None, Some(d), _) => dagger_model(job, name, d, say)?,
            (None, None, Some(r)) => {
                if job
                    .config
                    .models
                    .get(&r.model)
                    .is_some_and(|m| m.risk.is_some())
                {
                    bail!(
                        "models.{name}.risk.model: `{}` is itself a `risk` model",
                        r.model
                    );
                }
                let base = self.get(job, &r.model, say)?;
                risk_model(job, name, r, base, say)?
            }
            (None, None, None) => src.file.clone().unwrap_or_default(),
        };
        self.files.insert(name.to_string(), file.clone());
        Ok(file)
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
        "models.{name}: PID on {} (width x {:?}{}{}) at {:?} mph",
        t.track,
        t.width_scales,
        if t.mirror { ", and mirrored" } else { "" },
        if t.perturb.is_some() {
            ", nudged off the line"
        } else {
            ""
        },
        t.speeds_mph
    ));
    let collected = collect(&t.collect_job(seed, world(job), data.clone()), &mut |_| {})
        .with_context(|| format!("models.{name}: collecting"))?;
    if let Some(r) = collected.runs.iter().find(|r| r.crash_s.is_some()) {
        bail!(
            "models.{name}: the expert crashed on {} at {} mph; the data would be unusable",
            r.track,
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

fn risk_model(
    job: &StudyJob,
    name: &str,
    r: &RiskSource,
    base: PathBuf,
    say: &mut dyn FnMut(&str),
) -> Result<PathBuf> {
    let dir = job.out.join("models");
    let file = dir.join(format!("{name}.safetensors"));
    if job.resume && file.is_file() && report_path(&file).is_file() {
        return Ok(file);
    }
    std::fs::create_dir_all(&dir)?;
    say(&format!(
        "models.{name}: a failure predictor for models.{} from rollouts on {}",
        r.model,
        if r.tracks.is_empty() {
            "its training tracks".to_string()
        } else {
            r.tracks.join(", ")
        }
    ));
    let rj = r.job(
        base,
        file.clone(),
        job.config.seed,
        world(job),
        job.config.samples,
    );
    train_risk(&rj, &mut |line| say(&format!("models.{name}: {line}")))
        .with_context(|| format!("models.{name}: training the failure predictor"))?;
    Ok(file)
}

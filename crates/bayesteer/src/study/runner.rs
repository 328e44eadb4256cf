//! What every runner does before the first cell: checks the whole study,
//! prepares its folder, trains the models it must train
//! ([`super::models`]) and expands the grid into [`CellSpec`]s
//! ([`prepare`]). The local threads are in [`super::local`], the finished
//! cells and the report in [`super::store`].

use std::collections::BTreeMap;
use std::path::PathBuf;

use anyhow::{Context, Result, bail};
use bayesteer_bnn::{Estimator, ModelMetadata};
use bayesteer_sim::lidar::LidarParams;
use bayesteer_sim::track::catalog::load_track;
use bayesteer_supervisor::Trigger;
use serde::{Deserialize, Serialize};

use super::cell::{CellResult, CellSpec, digest};
use super::config::StudyConfig;
use super::controller::{self, Controller};
use super::grid::Grid;
use super::models;
use super::scenario::{self, Scenario};
use super::table::StudyTable;
use crate::outputs::write_atomic;

/// The alone trace keeps every this many ticks (20 ms).
const TRACE_EVERY: u32 = 10;

/// What to run.
#[derive(Debug, Clone)]
pub struct StudyJob {
    /// The study.
    pub config: StudyConfig,
    /// The study folder.
    pub out: PathBuf,
    /// Worker threads (0: one per core).
    pub jobs: usize,
    /// Replace the results of a folder that holds some.
    pub force: bool,
    /// Keep finished cells of a folder that holds some, run the rest.
    pub resume: bool,
}

/// A model of the study, ready for the cells.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModelInfo {
    /// Its name in `[models]`.
    pub name: String,
    /// The file.
    pub file: PathBuf,
    /// FNV-1a 64 of the file, hex.
    pub digest: String,
    /// `bnn` or `dnn`.
    pub kind: String,
    /// Tracks of its training data.
    pub train_tracks: Vec<String>,
    /// The std thresholds its `calibrated` controllers resolved to, from
    /// the file's stored calibration, by `ESTIMATOR:ALPHA` (e.g.
    /// `mc:0.01`).
    pub std_thresholds: BTreeMap<String, f64>,
}

/// The study, resolved and checked: what results.json records.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StudyPlan {
    /// The configuration as run.
    pub config: StudyConfig,
    /// The scenarios.
    pub scenarios: Vec<Scenario>,
    /// The controllers, triggers resolved.
    pub controllers: Vec<Controller>,
    /// The models.
    pub models: Vec<ModelInfo>,
    /// The sensor of every model.
    pub sensor: LidarParams,
    /// The cells, in grid order.
    pub cells: Vec<CellSpec>,
}

/// A finished study.
#[derive(Debug, Clone)]
pub struct StudyOutcome {
    /// The plan.
    pub plan: StudyPlan,
    /// Every cell, in grid order.
    pub cells: Vec<CellResult>,
    /// The merged tables.
    pub table: StudyTable,
    /// Cells run now (the others were finished before).
    pub ran: usize,
}

/// The seed of repeat `k`: the same for every track and controller, so a
/// supervised drive and its network-alone twin see the same draws at
/// first (splitmix64 of the study seed and k).
pub fn repeat_seed(seed: u64, k: u32) -> u64 {
    let mut z = seed ^ (u64::from(k) + 1).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

fn prepare_folder(job: &StudyJob) -> Result<()> {
    let out = &job.out;
    if out.is_file() {
        bail!("{} is a file, not a study folder", out.display());
    }
    let busy = out.is_dir() && std::fs::read_dir(out)?.next().is_some();
    if busy && !job.force && !job.resume {
        bail!(
            "{} already holds a study; refusing to overwrite it (pass --resume to finish it, \
             --force to replace it, or choose another --out)",
            out.display()
        );
    }
    if busy && job.force && !job.resume {
        let cells = out.join("cells");
        if cells.is_dir() {
            std::fs::remove_dir_all(&cells)
                .with_context(|| format!("cannot clear {}", cells.display()))?;
        }
    }
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))
}

/// [`crate::calibrate::resolve_trigger`] for models.NAME, its file named
/// in the error.
fn resolve_calibrated(
    t: &Trigger,
    model: &bayesteer_bnn::Model,
    meta: &ModelMetadata,
    name: &str,
    estimator: Estimator,
    samples: usize,
) -> Result<Trigger> {
    Ok(crate::calibrate::resolve_trigger(
        t,
        model,
        meta,
        &format!("models.{name}"),
        estimator,
        samples,
    )?)
}

fn sensor_of(meta: &ModelMetadata, name: &str) -> Result<LidarParams> {
    serde_json::from_value(meta.sensor_config.clone())
        .with_context(|| format!("models.{name}: its sensor configuration is not a LIDAR's"))
}

/// Resolves and checks the study: every bad input is refused here, naming
/// the field, before any cell runs. Trains the models it must train.
pub fn plan(job: &StudyJob, say: &mut dyn FnMut(&str)) -> Result<StudyPlan> {
    let c = &job.config.with_expert();
    c.validate()?;
    let scenario_defs: Vec<_> = c
        .scenario_defs
        .iter()
        .map(|(k, v)| (k.clone(), v.clone()))
        .collect();
    let scenarios = c
        .scenarios
        .iter()
        .map(|s| scenario::resolve(s, &scenario_defs).context("scenarios"))
        .collect::<Result<Vec<_>>>()?;
    // every track loaded before any cell, each one that does not named
    let mut tracks = Vec::new();
    let mut unloadable = Vec::new();
    for t in &c.tracks {
        match load_track(t) {
            Ok(track) => tracks.push((t.clone(), track.name().to_string())),
            Err(e) => unloadable.push(format!("`{t}`: {e}")),
        }
    }
    if !unloadable.is_empty() {
        anyhow::bail!(
            "tracks: {} of {} do not load, nothing was driven:\n  {}",
            unloadable.len(),
            c.tracks.len(),
            unloadable.join("\n  ")
        );
    }
    let controller_defs: Vec<_> = c
        .controller_defs
        .iter()
        .map(|(k, v)| (k.clone(), v.clone()))
        .collect();
    // Which models the controllers use, before training any.
    let mut used: Vec<String> = Vec::new();
    for name in &c.controllers {
        let def = controller_defs
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, d)| d.clone())
            .or_else(|| {
                controller::builtin()
                    .into_iter()
                    .find(|(n, _)| n == name)
                    .map(|(_, d)| d)
            });
        let Some(def) = def else {
            // resolve() gives the error naming the known ones.
            controller::resolve(name, &controller_defs, c.hysteresis, &|_, t, _| {
                Ok(t.clone())
            })
            .context("controllers")?;
            continue;
        };
        if let Some(m) = def.model {
            if !c.models.contains_key(&m) {
                bail!("controllers: `{name}` uses the model `{m}`, which [models] does not define");
            }
            if !used.contains(&m) {
                used.push(m);
            }
        }
    }
    if used.is_empty() {
        let Some(first) = c.models.keys().next() else {
            bail!("models: the study needs at least one model (its sensor configuration)");
        };
        used.push(first.clone());
    }
    for (name, src) in &c.models {
        let Some(t) = src.trained() else { continue };
        let own = t.tracks();
        if let Some((test, _)) = tracks.iter().find(|(spec, _)| own.contains(&spec.as_str())) {
            bail!(
                "models.{name}.{}.track: `{test}` is also a test track of this study",
                src.trained_field()
            );
        }
    }
    let mut models = Vec::new();
    let mut sensor: Option<LidarParams> = c.sensor.clone();
    let mut loaded = Vec::new();
    let mut files = models::ModelFiles::default();
    for name in &used {
        let file = files.get(job, name, say)?;
        let bytes = std::fs::read(&file)
            .with_context(|| format!("models.{name}: cannot read {}", file.display()))?;
        let (model, meta) = bayesteer_bnn::Model::from_bytes(&bytes, &file)
            .with_context(|| format!("models.{name}: loading {}", file.display()))?;
        let s = sensor_of(&meta, name)?;
        match &sensor {
            Some(want) if want != &s => bail!(
                "models.{name}: its sensor configuration differs from the study's{}: model {}, \
                 study {}",
                if c.sensor.is_some() {
                    ""
                } else {
                    " (the first model's)"
                },
                serde_json::to_string(&s)?,
                serde_json::to_string(want)?
            ),
            Some(_) => {}
            None => sensor = Some(s),
        }
        if meta.train_tracks.is_empty() {
            bail!(
                "models.{name}: {} records no training tracks, so the study cannot check that it \
                 is not tested on them; retrain it with this version of bayesteer",
                file.display()
            );
        }
        let seen = crate::seen_tracks::base_tracks(&meta.train_tracks);
        for (spec, display) in &tracks {
            if seen.contains(display) {
                bail!(
                    "tracks: `{spec}` is in the training data of models.{name} ({}); a study must \
                     not test on its training tracks",
                    file.display()
                );
            }
            // The failure predictor's rollouts are training data too.
            if let Some(r) = &meta.risk
                && r.tracks.contains(display)
            {
                bail!(
                    "tracks: `{spec}` is in the rollouts models.{name}'s failure predictor was \
                     trained on ({}); a study must not test on its training tracks",
                    file.display()
                );
            }
        }
        // The thresholds the `calibrated` controllers resolve to, for the
        // report (the controllers resolve through the same function below).
        let mut std_thresholds = BTreeMap::new();
        for n in &c.controllers {
            let def = controller::definition(n, &controller_defs).context("controllers")?;
            let Ok(t) = def.trigger.parse::<Trigger>() else {
                continue; // resolve() below names the error
            };
            if def.model.as_deref() != Some(name.as_str()) {
                continue;
            }
            for part in t.parts() {
                if let Trigger::Calibrated { alpha } = part
                    && let Ok(Trigger::Std { threshold }) =
                        resolve_calibrated(part, &model, &meta, name, def.estimator, c.samples)
                {
                    std_thresholds.insert(format!("{}:{alpha}", def.estimator), threshold);
                }
            }
        }
        models.push(ModelInfo {
            name: name.clone(),
            file,
            digest: digest(&bytes),
            kind: model.kind().as_str().to_string(),
            train_tracks: meta.train_tracks.clone(),
            std_thresholds,
        });
        loaded.push((model, meta));
    }
    let calibrated = |m: &str, t: &Trigger, e: Estimator| -> Result<Trigger> {
        let i = models
            .iter()
            .position(|i| i.name == m)
            .ok_or_else(|| anyhow::anyhow!("models.{m} is not loaded"))?;
        let (model, meta) = &loaded[i];
        resolve_calibrated(t, model, meta, m, e, c.samples)
    };
    let controllers = c
        .controllers
        .iter()
        .map(|n| {
            controller::resolve(n, &controller_defs, c.hysteresis, &calibrated)
                .context("controllers")
        })
        .collect::<Result<Vec<_>>>()?;
    for k in &controllers {
        let Some(m) = &k.model else { continue };
        let Some(i) = models.iter().position(|i| &i.name == m) else {
            continue;
        };
        if models[i].kind == "dnn" && k.trigger != Trigger::Never {
            bail!(
                "controllers: `{}` watches the uncertainty of models.{m}, a DNN, which has none",
                k.name
            );
        }
        loaded[i]
            .0
            .predictor_with(0, k.estimator)
            .with_context(|| {
                format!(
                    "controllers: `{}` asks for the `{}` estimator on models.{m}",
                    k.name, k.estimator
                )
            })?;
    }
    let sensor = sensor.unwrap_or_default();
    for sc in &scenarios {
        sc.check_beams(sensor.beams()).context("scenarios")?;
    }
    let mut cells = Vec::new();
    for sc in &scenarios {
        for (track, _) in &tracks {
            for k in &controllers {
                let m = match &k.model {
                    Some(m) => models.iter().find(|i| &i.name == m),
                    None => models.first(),
                };
                let Some(m) = m else {
                    bail!("controllers: `{}` has no model", k.name);
                };
                for r in 0..c.repeats {
                    cells.push(CellSpec {
                        track: track.clone(),
                        grid: Grid::of(track),
                        scenario: sc.clone(),
                        controller: k.clone(),
                        model_file: m.file.clone(),
                        model_digest: m.digest.clone(),
                        repeat: r,
                        seed: repeat_seed(c.seed, r),
                        laps: c.laps,
                        time_limit_s: c.time_limit_s,
                        samples: c.samples,
                        log_every: c.log_every,
                        log_encoding: c.log_encoding,
                        sensor: sensor.clone(),
                        sweep: c.sweep.clone(),
                        hysteresis: c.hysteresis,
                        trace_every: TRACE_EVERY,
                    });
                }
            }
        }
    }
    Ok(StudyPlan {
        config: c.clone(),
        scenarios,
        controllers,
        models,
        sensor,
        cells,
    })
}

/// Checks the study, prepares its folder, trains the models it must and
/// writes `study.toml`: everything before the first cell, for every runner.
pub fn prepare(job: &StudyJob, say: &mut dyn FnMut(&str)) -> Result<StudyPlan> {
    job.config.validate()?;
    prepare_folder(job)?;
    let plan = plan(job, say)?;
    write_atomic(
        &job.out.join("study.toml"),
        toml::to_string(&plan.config)?.as_bytes(),
    )?;
    Ok(plan)
}

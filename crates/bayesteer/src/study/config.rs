//! The study's TOML configuration (`configs/study-*.toml`), field by field;
//! unknown fields are refused. [`StudyConfig::validate`] checks what can be
//! checked without files; the runner's plan checks the rest (tracks,
//! models, sensors) before any cell runs.

use std::collections::BTreeMap;
use std::path::PathBuf;

use anyhow::{Context, Result, bail};
use bayesteer_bnn::{ClassifierConfig, Kind, TrainConfig};
use bayesteer_log::LogEncoding;
use bayesteer_sim::lidar::LidarParams;
use bayesteer_sim::world::WorldParams;
use bayesteer_supervisor::COV_CAP;
use serde::{Deserialize, Serialize};

use super::controller::ControllerDef;
use super::scenario::Shift;
use crate::collect::CollectJob;
use crate::dagger::DaggerJob;
use crate::risk::TrainRiskJob;

/// The built-in default study (`configs/study-default.toml`).
pub const DEFAULT_TOML: &str = include_str!("../../../../configs/study-default.toml");
/// The built-in quick study (`configs/study-quick.toml`), run by `--quick`.
pub const QUICK_TOML: &str = include_str!("../../../../configs/study-quick.toml");

/// A study: scenarios x tracks x controllers x repeats.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct StudyConfig {
    /// Test tracks: project names (`longmere`), `torcs:NAME`, or paths.
    pub tracks: Vec<String>,
    /// Scenario names: built-in, `[scenario_defs]`, or joined by `+`.
    pub scenarios: Vec<String>,
    /// Controller names: built-in or `[controller_defs]`.
    pub controllers: Vec<String>,
    /// Drives per (scenario, track, controller), each with its own seed
    /// (MC draws and LIDAR noise); at least 1.
    pub repeats: u32,
    /// The seed every cell's seed derives from.
    pub seed: u64,
    /// Laps per drive.
    pub laps: u32,
    /// Simulated time limit per drive, s (none: long enough for the laps
    /// at a third of the cruise speed, plus a minute).
    pub time_limit_s: Option<f64>,
    /// MC samples per tick of a BNN.
    pub samples: usize,
    /// Consecutive ticks of the hand-over and hand-back hysteresis.
    pub hysteresis: u32,
    /// Log every this many ticks to each drive.mcap.
    pub log_every: u32,
    /// How each drive.mcap encodes its messages (`protobuf`, the default,
    /// or `json`).
    pub log_encoding: LogEncoding,
    /// The sensor every model must have been trained with (none: the
    /// models must agree with each other).
    pub sensor: Option<LidarParams>,
    /// The models, by name (`bnn`, `dnn` for the built-in controllers).
    pub models: BTreeMap<String, ModelSource>,
    /// Scenarios of this study beyond the built-ins: name = `[shifts]`.
    pub scenario_defs: BTreeMap<String, Vec<Shift>>,
    /// Controllers of this study beyond the built-ins.
    pub controller_defs: BTreeMap<String, ControllerDef>,
    /// Thresholds of the offline trigger sweep (trade-off curves).
    pub sweep: SweepConfig,
    /// Horizons of the failure prediction, s.
    pub horizons_s: Vec<f64>,
    /// How the Ray runner (`python -m bayesteer.study --ray`) reaches its
    /// workers; the local runner ignores it. None: the defaults.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ray: Option<RayConfig>,
}

/// The `[ray]` table: what the Ray runner ships to its workers.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RayConfig {
    /// How the workers get the model files.
    pub models: ModelShipping,
}

/// How the Ray runner's workers get the model files.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ModelShipping {
    /// `object-store`: the driver puts each model file's bytes into Ray's
    /// object store once; the workers need no file of the study.
    #[default]
    ObjectStore,
    /// `shared`: every worker reads the model files itself, at the
    /// absolute path the driver sees them at (a shared file system).
    Shared,
}

impl Default for StudyConfig {
    fn default() -> Self {
        StudyConfig {
            tracks: vec![],
            scenarios: vec!["nominal".into()],
            controllers: vec![],
            repeats: 5,
            seed: 0,
            laps: 1,
            time_limit_s: None,
            samples: 30,
            hysteresis: 50,
            log_every: 10,
            log_encoding: LogEncoding::default(),
            sensor: None,
            models: BTreeMap::new(),
            scenario_defs: BTreeMap::new(),
            controller_defs: BTreeMap::new(),
            sweep: SweepConfig::default(),
            horizons_s: vec![1.0, 2.0, 3.0],
            ray: None,
        }
    }
}

/// Where a model comes from: a file, trained by the study on the expert's
/// laps, trained by the study with DAgger, or another of the study's
/// models with a failure predictor trained for it. Exactly one of the four.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelSource {
    /// An existing model file (relative to the working folder).
    pub file: Option<PathBuf>,
    /// Train it before the cells run (into `<out>/models/NAME.safetensors`,
    /// its data beside it as `NAME.data.mcap`).
    pub train: Option<TrainSource>,
    /// Train it with DAgger ([`crate::dagger`]) before the cells run: the
    /// last iteration's network becomes `<out>/models/NAME.safetensors`,
    /// every iteration's data, model and `dagger.csv` stay in
    /// `<out>/models/NAME.dagger/`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dagger: Option<DaggerSource>,
    /// Another `[models]` entry with a failure predictor trained for it
    /// ([`crate::risk`], `bayesteer train-risk`) before the cells run:
    /// `<out>/models/NAME.safetensors`, its report beside it as
    /// `NAME.risk.json`. The network and its calibration are the other
    /// model's; `risk`, `spread` and `recommended` triggers read the
    /// predictor.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub risk: Option<RiskSource>,
}

/// A model the study makes by training a failure predictor for another of
/// its models. The rollouts' tracks are training data: none may be a track
/// of the study (refused before anything runs).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RiskSource {
    /// The `[models]` entry whose network the predictor is for (a `file`,
    /// `train` or `dagger` model, not another `risk` one).
    pub model: String,
    /// Tracks of the rollouts (default: that model's training tracks).
    #[serde(default)]
    pub tracks: Vec<String>,
    /// Cruise speeds of the rollouts, mph (default: train-risk's).
    #[serde(default)]
    pub speeds_mph: Option<Vec<f64>>,
    /// Start states `[offset m, heading error rad]` (default:
    /// train-risk's).
    #[serde(default)]
    pub starts: Option<Vec<(f64, f64)>>,
    /// Seconds ahead a failure makes a tick positive (default: train-risk's,
    /// 1 s; a `risk:H` trigger must name the same H).
    #[serde(default)]
    pub horizon_s: Option<f64>,
    /// Steering difference from the expert that counts as a failure
    /// (default: train-risk's).
    #[serde(default)]
    pub tolerance: Option<f64>,
    /// Record every this many ticks of the rollouts (default: train-risk's).
    #[serde(default)]
    pub every: Option<u32>,
    /// The classifier's training (default: train-risk's).
    #[serde(default)]
    pub classifier: Option<ClassifierConfig>,
}

impl RiskSource {
    /// The train-risk job of the study: the other model's file `model`,
    /// into `out`, with the study's seed, world (sensor) and MC samples.
    pub fn job(
        &self,
        model: PathBuf,
        out: PathBuf,
        seed: u64,
        world: WorldParams,
        samples: usize,
    ) -> TrainRiskJob {
        let d = TrainRiskJob::default();
        TrainRiskJob {
            model,
            out,
            force: true,
            tracks: self.tracks.clone(),
            speeds_mph: self.speeds_mph.clone().unwrap_or(d.speeds_mph.clone()),
            starts: self.starts.clone().unwrap_or(d.starts.clone()),
            horizon_s: self.horizon_s.unwrap_or(d.horizon_s),
            tolerance: self.tolerance.unwrap_or(d.tolerance),
            every: self.every.unwrap_or(d.every),
            classifier: self.classifier.unwrap_or(d.classifier),
            samples,
            world,
            seed,
            ..d
        }
    }
}

/// A model the study trains with DAgger: the fields of [`TrainSource`]
/// (the training settings, the same every iteration), then the DAgger
/// schedule. `track` may list several tracks, comma separated, none of
/// them a test track of the study. (The training fields are repeated, not
/// a flattened `TrainSource`: serde cannot refuse unknown fields of a
/// flattened struct.)
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DaggerSource {
    /// `bnn`, `dnn`, `dropout` or `ensemble`.
    pub kind: Kind,
    /// Networks of an ensemble (default: the library's, 5).
    pub members: Option<usize>,
    /// Dropout rate of a `dropout` model (default: the library's, 0.1).
    pub dropout_rate: Option<f64>,
    /// Training track(s), comma separated (never a study's test track).
    pub track: String,
    /// Expert cruise speeds, mph, one lap each per track and iteration.
    pub speeds_mph: Vec<f64>,
    /// Record every this many ticks.
    pub every: u32,
    /// Hidden layer sizes.
    pub hidden: Vec<usize>,
    /// Epochs at most, per iteration.
    pub epochs: usize,
    /// Early-stopping patience, epochs (0: none).
    pub patience: usize,
    /// Iterations in all, at least 1 (iteration 0 is plain imitation).
    pub iterations: u32,
    /// The expert's share of the ticks at iteration `i >= 1` is
    /// `beta_decay^i`, in [0, 1].
    pub beta_decay: f64,
    /// The expert's share per iteration after the first instead of the
    /// decay, one value in [0, 1] each.
    pub beta: Option<Vec<f64>>,
    /// Iteration `i >= 1` starts from iteration `i - 1`'s weights instead
    /// of a fresh init.
    pub warm_start: bool,
}

impl Default for DaggerSource {
    fn default() -> Self {
        let t = TrainSource::default();
        let d = DaggerJob::default();
        DaggerSource {
            kind: t.kind,
            members: t.members,
            dropout_rate: t.dropout_rate,
            track: t.track,
            speeds_mph: t.speeds_mph,
            every: t.every,
            hidden: t.hidden,
            epochs: t.epochs,
            patience: t.patience,
            iterations: d.iterations,
            beta_decay: d.beta_decay,
            beta: d.beta,
            warm_start: d.warm_start,
        }
    }
}

impl DaggerSource {
    /// Its training fields as a [`TrainSource`].
    pub fn train_source(&self) -> TrainSource {
        TrainSource {
            kind: self.kind,
            members: self.members,
            dropout_rate: self.dropout_rate,
            track: self.track.clone(),
            speeds_mph: self.speeds_mph.clone(),
            every: self.every,
            hidden: self.hidden.clone(),
            epochs: self.epochs,
            patience: self.patience,
        }
    }

    /// The DAgger job of the study: `seed` for the laps, the mixing and the
    /// training, the study's `world` (sensor), its MC `samples` (also the
    /// stored calibration's), into the folder `out`.
    pub fn job(&self, seed: u64, world: WorldParams, samples: usize, out: PathBuf) -> DaggerJob {
        let defaults = DaggerJob::default();
        DaggerJob {
            collect: CollectJob {
                track: self.track.clone(),
                speeds_mph: self.speeds_mph.clone(),
                every: self.every,
                seed,
                world,
                ..defaults.collect.clone()
            },
            iterations: self.iterations,
            beta_decay: self.beta_decay,
            beta: self.beta.clone(),
            kind: self.kind,
            hidden: self.hidden.clone(),
            train: self.train_source().train_config(seed),
            warm_start: self.warm_start,
            samples,
            out,
            force: true,
            ..defaults
        }
    }
}

/// A model the study trains: an expert's laps on one track, then training.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TrainSource {
    /// `bnn`, `dnn`, `dropout` or `ensemble`.
    pub kind: Kind,
    /// Networks of an ensemble (default: the library's, 5).
    pub members: Option<usize>,
    /// Dropout rate of a `dropout` model (default: the library's, 0.1).
    pub dropout_rate: Option<f64>,
    /// Training track (never one of the study's test tracks).
    pub track: String,
    /// Expert cruise speeds, mph, one run each.
    pub speeds_mph: Vec<f64>,
    /// Record every this many ticks.
    pub every: u32,
    /// Hidden layer sizes.
    pub hidden: Vec<usize>,
    /// Epochs at most.
    pub epochs: usize,
    /// Early-stopping patience, epochs (0: none).
    pub patience: usize,
}

impl Default for TrainSource {
    fn default() -> Self {
        TrainSource {
            kind: Kind::Bnn,
            members: None,
            dropout_rate: None,
            track: "torcs:forza".into(),
            speeds_mph: vec![40.0, 50.0, 60.0, 70.0],
            every: 5,
            hidden: bayesteer_bnn::PAPER_HIDDEN.to_vec(),
            epochs: 150,
            patience: 15,
        }
    }
}

impl TrainSource {
    /// The training tracks: `track` split at commas.
    pub fn tracks(&self) -> Vec<&str> {
        self.track.split(',').map(str::trim).collect()
    }

    /// The training settings of a study's model from `seed` (the paper's
    /// prior std 0.1, two threads; results do not depend on them).
    pub fn train_config(&self, seed: u64) -> TrainConfig {
        let defaults = TrainConfig::default();
        TrainConfig {
            epochs: self.epochs,
            patience: self.patience,
            prior_std: 0.1,
            seed,
            members: self.members.unwrap_or(defaults.members),
            dropout_rate: self.dropout_rate.unwrap_or(defaults.dropout_rate),
            threads: 2,
            ..defaults
        }
    }

    /// Checks the fields, naming them under `field` (`models.NAME.train`).
    fn check(&self, field: &str) -> Result<()> {
        if self.speeds_mph.is_empty() {
            bail!("{field}.speeds_mph: no speed");
        }
        for &v in &self.speeds_mph {
            finite(&format!("{field}.speeds_mph"), v)?;
        }
        if self.every == 0 || self.epochs == 0 {
            bail!("{field}: every and epochs must be at least 1");
        }
        if self.members == Some(0) {
            bail!("{field}.members: must be at least 1");
        }
        if let Some(r) = self.dropout_rate
            && !(0.0..1.0).contains(&r)
        {
            bail!("{field}.dropout_rate: {r} is outside [0, 1)");
        }
        Ok(())
    }
}

impl ModelSource {
    /// The training fields of a model the study trains (`train` or
    /// `dagger`), none for a file.
    pub fn trained(&self) -> Option<TrainSource> {
        match (&self.train, &self.dagger) {
            (Some(t), _) => Some(t.clone()),
            (None, Some(d)) => Some(d.train_source()),
            (None, None) => None,
        }
    }

    /// `train` or `dagger`: the table name of its training fields.
    pub fn trained_field(&self) -> &'static str {
        if self.dagger.is_some() {
            "dagger"
        } else {
            "train"
        }
    }
}

/// The offline sweep of each trigger family over its threshold.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SweepConfig {
    /// `cov:T` thresholds, percent.
    pub cov: Vec<f64>,
    /// `std:T` thresholds, steering units.
    pub std: Vec<f64>,
}

impl Default for SweepConfig {
    fn default() -> Self {
        SweepConfig {
            cov: vec![1.0, 2.0, 3.0, 5.0, 8.0, 13.0, 20.0, 40.0, 100.0],
            std: vec![0.002, 0.005, 0.01, 0.02, 0.03, 0.05, 0.08, 0.13, 0.2],
        }
    }
}

fn finite(field: &str, v: f64) -> Result<()> {
    if !v.is_finite() {
        bail!("{field}: {v} is not a finite number");
    }
    Ok(())
}

impl StudyConfig {
    /// Reads a config from TOML text; `origin` names it in errors.
    pub fn from_toml(text: &str, origin: &str) -> Result<StudyConfig> {
        let c: StudyConfig = toml::from_str(text)
            .map_err(|e| anyhow::anyhow!("{origin} is not a valid study configuration: {e}"))?;
        Ok(c)
    }

    /// Checks everything that needs no file, naming the field.
    pub fn validate(&self) -> Result<()> {
        if self.tracks.is_empty() {
            bail!("tracks: the study names no track");
        }
        if self.scenarios.is_empty() {
            bail!("scenarios: the study names no scenario");
        }
        if self.controllers.is_empty() {
            bail!("controllers: the study names no controller");
        }
        for (field, list) in [
            ("tracks", &self.tracks),
            ("scenarios", &self.scenarios),
            ("controllers", &self.controllers),
        ] {
            for (i, x) in list.iter().enumerate() {
                if list[..i].contains(x) {
                    bail!("{field}: `{x}` is named twice");
                }
            }
        }
        for name in self.controllers.iter().chain(self.controller_defs.keys()) {
            super::controller::check_name(name).context("controllers")?;
        }
        if self.repeats == 0 {
            bail!("repeats: must be at least 1");
        }
        if self.laps == 0 {
            bail!("laps: must be at least 1");
        }
        if let Some(t) = self.time_limit_s
            && !(t.is_finite() && t > 0.0)
        {
            bail!("time_limit_s: must be a positive number of seconds, got {t}");
        }
        bayesteer_supervisor::check_sample_count(self.samples)
            .map_err(|e| anyhow::anyhow!("samples: {e}"))?;
        if self.hysteresis == 0 {
            bail!("hysteresis: must be at least 1 tick");
        }
        if self.log_every == 0 {
            bail!("log_every: must be at least 1");
        }
        for (name, m) in &self.models {
            let given = [
                m.file.is_some(),
                m.train.is_some(),
                m.dagger.is_some(),
                m.risk.is_some(),
            ];
            match given.iter().filter(|g| **g).count() {
                1 => {}
                0 => bail!("models.{name}: give `file`, `train`, `dagger` or `risk`"),
                _ => bail!("models.{name}: give only one of `file`, `train`, `dagger` and `risk`"),
            }
            if let Some(r) = &m.risk {
                match self.models.get(&r.model) {
                    None => bail!(
                        "models.{name}.risk.model: `{}` is not a model of this study (known: {})",
                        r.model,
                        self.models.keys().cloned().collect::<Vec<_>>().join(", ")
                    ),
                    Some(base) if base.risk.is_some() => bail!(
                        "models.{name}.risk.model: `{}` is itself a `risk` model; name the model \
                         whose network the predictor is for",
                        r.model
                    ),
                    Some(_) => {}
                }
                if let Some(t) = r.tracks.iter().find(|t| self.tracks.contains(t)) {
                    bail!(
                        "models.{name}.risk.tracks: `{t}` is also a track of this study; the \
                         rollouts are training data"
                    );
                }
                r.job(
                    PathBuf::new(),
                    PathBuf::from("-"),
                    0,
                    WorldParams::default(),
                    self.samples,
                )
                .validate()
                .with_context(|| format!("models.{name}.risk"))?;
            }
            if let Some(t) = m.trained() {
                t.check(&format!("models.{name}.{}", m.trained_field()))?;
            }
            if let Some(d) = &m.dagger {
                d.job(0, WorldParams::default(), self.samples, PathBuf::new())
                    .validate_options()
                    .with_context(|| format!("models.{name}.dagger"))?;
            }
        }
        for &t in &self.sweep.cov {
            finite("sweep.cov", t)?;
            if !(0.0..COV_CAP).contains(&t) {
                bail!("sweep.cov: {t} is outside [0, {COV_CAP})");
            }
        }
        for &t in &self.sweep.std {
            finite("sweep.std", t)?;
            if t < 0.0 {
                bail!("sweep.std: {t} is negative");
            }
        }
        if self.horizons_s.is_empty() {
            bail!("horizons_s: at least one horizon");
        }
        for &h in &self.horizons_s {
            finite("horizons_s", h)?;
            if h <= 0.0 {
                bail!("horizons_s: {h} is not positive");
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_shipped_configs_are_valid() {
        for (t, o) in [(DEFAULT_TOML, "default"), (QUICK_TOML, "quick")] {
            StudyConfig::from_toml(t, o).unwrap().validate().unwrap();
        }
    }

    #[test]
    fn unknown_fields_and_bad_values_name_the_field() {
        let e = StudyConfig::from_toml("trakcs = []", "x").unwrap_err();
        assert!(e.to_string().contains("trakcs"), "{e}");
        let e = StudyConfig::from_toml("[ray]\nmodels = 'ftp'", "x").unwrap_err();
        assert!(e.to_string().contains("ftp"), "{e}");
        let c = StudyConfig::from_toml("[ray]\nmodels = 'shared'", "x").unwrap();
        assert_eq!(c.ray.unwrap().models, ModelShipping::Shared);
        let base = "tracks = ['longmere']\ncontrollers = ['expert']\n";
        for (extra, field) in [
            ("repeats = 0", "repeats"),
            ("[sweep]\ncov = [nan]", "sweep.cov"),
            ("horizons_s = [-1.0]", "horizons_s"),
        ] {
            let c = StudyConfig::from_toml(&format!("{base}{extra}"), "x").unwrap();
            let e = c.validate().unwrap_err().to_string();
            assert!(e.contains(field), "{extra}: {e}");
        }
        // A controller name that cannot be a folder is refused before any
        // model is trained.
        let toml = "tracks = ['longmere']\ncontrollers = ['bnn-a0.01']\n\
                    [controller_defs.'bnn-a0.01']\nmodel = 'bnn'\ntrigger = 'std:0.1'\n";
        let e = StudyConfig::from_toml(toml, "x")
            .unwrap()
            .validate()
            .unwrap_err();
        assert!(format!("{e:#}").contains("`bnn-a0.01`"), "{e:#}");
    }
}

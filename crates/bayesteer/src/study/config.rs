//! The study's TOML configuration (`configs/study-*.toml`), field by field;
//! unknown fields are refused. [`StudyConfig::validate`] checks what can be
//! checked without files; the runner's plan checks the rest (tracks,
//! models, sensors) before any cell runs.

use std::collections::BTreeMap;
use std::path::PathBuf;

use anyhow::{Context, Result, bail};
use bayesteer_log::LogEncoding;
use bayesteer_sim::lidar::LidarParams;
use bayesteer_sim::world::WorldParams;
use bayesteer_supervisor::COV_CAP;
use serde::{Deserialize, Serialize};

pub use super::model_source::{DaggerSource, ModelSource, RiskSource, TrainSource};

use super::controller::ControllerDef;
use super::scenario::Shift;

/// The built-in default study (`configs/study-default.toml`).
pub const DEFAULT_TOML: &str = include_str!("../../../../configs/study-default.toml");
/// The built-in quick study (`configs/study-quick.toml`), run by `--quick`.
pub const QUICK_TOML: &str = include_str!("../../../../configs/study-quick.toml");

/// The controller every study drives: the safety driver alone.
pub const EXPERT: &str = "expert";

/// A study: scenarios x tracks x controllers x repeats.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct StudyConfig {
    /// Test tracks: project names (`longmere`), `torcs:NAME`, or paths.
    pub tracks: Vec<String>,
    /// Scenario names: built-in, `[scenario_defs]`, or joined by `+`.
    pub scenarios: Vec<String>,
    /// Controller names: built-in or `[controller_defs]`. `expert` is
    /// added last when not named ([`StudyConfig::with_expert`]).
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

pub(super) fn finite(field: &str, v: f64) -> Result<()> {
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

    /// The config with [`EXPERT`] as its last controller if it does not
    /// list it: every study drives the safety driver alone, the ceiling
    /// the other rows are measured against.
    pub fn with_expert(&self) -> StudyConfig {
        let mut c = self.clone();
        if !c.controllers.iter().any(|n| n == EXPERT) {
            c.controllers.push(EXPERT.into());
        }
        c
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

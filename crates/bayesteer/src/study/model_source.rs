//! Where a study's models come from (`[models.NAME]`): a file, trained by
//! the study on the expert's laps (`train`), with DAgger (`dagger`), or
//! another of its models with a failure predictor (`risk`). The sources
//! are checked by `StudyConfig::validate` and made by `models.rs`.

use std::path::PathBuf;

use anyhow::{Result, bail};
use bayesteer_bnn::{ClassifierConfig, Kind, TrainConfig};
use bayesteer_sim::world::WorldParams;
use serde::{Deserialize, Serialize};

use super::config::finite;
use crate::collect::{CollectJob, PerturbParams};
use crate::dagger::DaggerJob;
use crate::risk::TrainRiskJob;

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
    /// Factors on each training track's width, one set of laps each
    /// (default `[1]`, the track as it is).
    pub width_scales: Vec<f64>,
    /// Also lap the mirror image of every training track and width.
    pub mirror: bool,
    /// Expert cruise speeds, mph, one lap each per track and iteration.
    pub speeds_mph: Vec<f64>,
    /// Record every this many ticks.
    pub every: u32,
    /// Nudges off the line in every iteration's laps, the expert's
    /// recovery recorded (`collect --perturb`; none by default).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub perturb: Option<PerturbParams>,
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
            width_scales: t.width_scales,
            mirror: t.mirror,
            speeds_mph: t.speeds_mph,
            every: t.every,
            perturb: t.perturb,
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
            width_scales: self.width_scales.clone(),
            mirror: self.mirror,
            speeds_mph: self.speeds_mph.clone(),
            every: self.every,
            perturb: self.perturb,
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
            // The laps of its training fields (DAgger ignores their `out`
            // and `force`: each iteration writes its own dataset).
            collect: CollectJob {
                force: defaults.collect.force,
                ..self
                    .train_source()
                    .collect_job(seed, world, defaults.collect.out.clone())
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
    /// Training track(s), comma separated (never a study's test track).
    pub track: String,
    /// Factors on each training track's width, one set of runs each
    /// (default `[1]`, the track as it is).
    pub width_scales: Vec<f64>,
    /// Also drive the mirror image of every training track and width
    /// (the scans and the steering mirrored with it).
    pub mirror: bool,
    /// Expert cruise speeds, mph, one run each.
    pub speeds_mph: Vec<f64>,
    /// Record every this many ticks.
    pub every: u32,
    /// Nudges off the line in every run, the expert's recovery recorded
    /// (`collect --perturb`; none by default, as in the paper).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub perturb: Option<PerturbParams>,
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
            width_scales: vec![1.0],
            mirror: false,
            speeds_mph: vec![40.0, 50.0, 60.0, 70.0],
            every: 5,
            perturb: None,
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

    /// The training tracks as a table names them: `a, b`, then the width
    /// factors and the mirror image when the laps are not only of the
    /// tracks as they are, e.g. `a, b (width x0.8, x1.4; mirrored)`.
    pub fn tracks_label(&self) -> String {
        let mut variants = Vec::new();
        if self.width_scales != [1.0] {
            let scales: Vec<String> = self.width_scales.iter().map(|k| format!("x{k}")).collect();
            variants.push(format!("width {}", scales.join(", ")));
        }
        if self.mirror {
            variants.push("mirrored".to_string());
        }
        if self.perturb.is_some() {
            variants.push("perturbed".to_string());
        }
        let tracks = self.tracks().join(", ");
        if variants.is_empty() {
            tracks
        } else {
            format!("{tracks} ({})", variants.join("; "))
        }
    }

    /// The expert's laps of a study's model: `seed` for the LIDAR noise
    /// and the nudges, the study's `world` (sensor), into the dataset `out`.
    pub fn collect_job(&self, seed: u64, world: WorldParams, out: PathBuf) -> CollectJob {
        CollectJob {
            track: self.track.clone(),
            width_scales: self.width_scales.clone(),
            mirror: self.mirror,
            speeds_mph: self.speeds_mph.clone(),
            every: self.every,
            perturb: self.perturb,
            seed,
            world,
            out,
            force: true,
            ..CollectJob::default()
        }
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
    pub(super) fn check(&self, field: &str) -> Result<()> {
        if self.speeds_mph.is_empty() {
            bail!("{field}.speeds_mph: no speed");
        }
        for &v in &self.speeds_mph {
            finite(&format!("{field}.speeds_mph"), v)?;
        }
        if self.width_scales.is_empty() {
            bail!("{field}.width_scales: give at least one factor (1 keeps the width)");
        }
        for &k in &self.width_scales {
            if !(k.is_finite() && k > 0.0) {
                bail!("{field}.width_scales: {k} is not a positive factor");
            }
        }
        if self.every == 0 || self.epochs == 0 {
            bail!("{field}: every and epochs must be at least 1");
        }
        if let Some(p) = &self.perturb {
            p.validate()
                .map_err(|e| anyhow::anyhow!("{field}.perturb: {e}"))?;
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn width_variants_are_checked_and_named() {
        let plain = TrainSource::default();
        assert_eq!(plain.tracks_label(), "torcs:forza");
        let wide = TrainSource {
            track: "torcs:forza, oakfield".into(),
            width_scales: vec![1.0, 1.6],
            mirror: true,
            ..TrainSource::default()
        };
        wide.check("models.w.train").unwrap();
        assert_eq!(
            wide.tracks_label(),
            "torcs:forza, oakfield (width x1, x1.6; mirrored)"
        );
        for bad in [vec![], vec![1.0, 0.0], vec![f64::NAN]] {
            let t = TrainSource {
                width_scales: bad.clone(),
                ..TrainSource::default()
            };
            let e = t.check("models.w.train").unwrap_err().to_string();
            assert!(e.contains("models.w.train.width_scales"), "{bad:?}: {e}");
        }
        // DAgger's sections carry the variants into its laps.
        let d = DaggerSource {
            width_scales: vec![1.4],
            mirror: true,
            ..DaggerSource::default()
        };
        assert_eq!(d.train_source().width_scales, [1.4]);
        let job = d.job(0, WorldParams::default(), 10, PathBuf::from("x"));
        assert_eq!(
            (job.collect.width_scales, job.collect.mirror),
            (vec![1.4], true)
        );
    }

    #[test]
    fn perturbed_laps_are_checked_named_and_collected() {
        let text = "track = \"torcs:forza\"\nevery = 15\n[perturb]\nmax_steer = 0.2\n";
        let t: TrainSource = toml::from_str(text).unwrap();
        let p = t.perturb.expect("a [perturb] table turns the nudges on");
        assert_eq!(p.max_steer, 0.2);
        assert_eq!(p.interval_m, PerturbParams::default().interval_m);
        t.check("models.p.train").unwrap();
        assert_eq!(t.tracks_label(), "torcs:forza (perturbed)");
        let job = t.collect_job(3, WorldParams::default(), PathBuf::from("d.mcap"));
        assert_eq!((job.perturb, job.every, job.seed), (Some(p), 15, 3));
        assert_eq!(
            TrainSource::default()
                .collect_job(0, WorldParams::default(), "d".into())
                .perturb,
            None
        );
        let bad = TrainSource {
            perturb: Some(PerturbParams {
                max_steer: 2.0,
                ..PerturbParams::default()
            }),
            ..TrainSource::default()
        };
        let e = bad.check("models.p.train").unwrap_err().to_string();
        assert!(
            e.contains("models.p.train.perturb") && e.contains("max_steer"),
            "{e}"
        );
        let unknown = toml::from_str::<TrainSource>("[perturb]\nmax_stear = 0.2\n");
        assert!(unknown.unwrap_err().to_string().contains("max_stear"));
        // DAgger's section nudges every iteration's laps (the mixed
        // policy's too: they are its collect's), named and checked alike.
        let d: DaggerSource = toml::from_str(text).unwrap();
        let job = d.job(5, WorldParams::default(), 10, PathBuf::from("x"));
        assert_eq!((job.collect.perturb, job.collect.every), (Some(p), 15));
        assert_eq!(d.train_source().tracks_label(), "torcs:forza (perturbed)");
        let bad = DaggerSource {
            perturb: bad.perturb,
            ..DaggerSource::default()
        };
        let e = bad.train_source().check("models.d.dagger").unwrap_err();
        assert!(e.to_string().contains("models.d.dagger.perturb"), "{e}");
        assert_eq!(
            DaggerSource::default()
                .job(0, WorldParams::default(), 10, "x".into())
                .collect
                .perturb,
            None
        );
    }
}

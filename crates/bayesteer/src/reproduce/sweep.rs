//! `bayesteer reproduce --sweep CONFIG`: is there a BNN for which the
//! paper's CoV trigger behaves as the paper says? The BNN is trained on the
//! training track over a grid of the choices the paper does not state (KL
//! weight, prior std, initial posterior std, data every k-th tick, epochs),
//! and each one drives the training track and the test tracks under the
//! paper's trigger (`cov:3`, |100 std / mean| > 3) and under the reading
//! without the factor 100 (`cov:300`, |std / mean| > 3). What is measured
//! per drive is in [`super::sweep_stats`], per setting in
//! [`super::sweep_report`]; the drives themselves in [`super::sweep_drives`].
//!
//! A test track whose claim is about the network alone (E-Track 4: a
//! clean lap with no intervention) is also driven by the BNN alone
//! (`never`), so that every claim of the four test tracks is judged.
//!
//! The grid is a full factorial or, to keep it small, one factor at a time
//! around a baseline ([`Design`]). Settings are trained one after another;
//! a setting's drives run on `jobs` workers, each from its own seeded world
//! and predictor, and are kept in their fixed order, so the same config
//! and seed give the same bytes for any worker count.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use bayesteer_bnn::{EpochStats, History, Kind, PAPER_HIDDEN, TrainConfig};
use serde::{Deserialize, Serialize};

use super::claims::{Claim, claim_for};
use super::plan::{PAPER_TESTS, PAPER_TRAIN};
use super::sweep_drives::drive_all;
use super::sweep_report::write_sweep;
use super::sweep_stats::DriveStats;
use crate::collect::{CollectJob, collect};
use crate::drive::{DriveReport, TickLog};
use crate::train::{TrainJob, load_model, train};

/// How the grid's values make settings.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Design {
    /// Every combination of the values.
    #[default]
    Factorial,
    /// The first value of every list is the baseline; each other value is
    /// tried alone, the other choices at the baseline (the baseline first,
    /// then the lists in the grid's order).
    OneAtATime,
}

/// The grid: the values of each choice ([`Design`] says how they combine).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SweepGrid {
    /// KL weights, fractions of the full ELBO's.
    pub kl_weight: Vec<f64>,
    /// Prior stds.
    pub prior_std: Vec<f64>,
    /// Posterior stds at initialisation.
    pub posterior_std_init: Vec<f64>,
    /// Record every k-th tick of the expert's laps.
    pub every: Vec<u32>,
    /// Training epochs (early stopping off: every setting trains as long).
    pub epochs: Vec<usize>,
}

impl Default for SweepGrid {
    /// Today's setting of `bayesteer reproduce` alone.
    fn default() -> Self {
        SweepGrid {
            kl_weight: vec![1.0],
            prior_std: vec![0.1],
            posterior_std_init: vec![TrainConfig::default().posterior_std_init],
            every: vec![5],
            epochs: vec![60],
        }
    }
}

/// The sweep's configuration (`configs/sweep-cov.toml`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SweepConfig {
    /// The grid.
    pub grid: SweepGrid,
    /// How its values combine.
    pub design: Design,
    /// Parallel drives of a setting (0: one per core).
    pub jobs: usize,
    /// Training track.
    pub train_track: String,
    /// Test tracks.
    pub test_tracks: Vec<String>,
    /// Collection speeds, mph.
    pub speeds_mph: Vec<f64>,
    /// Hidden layers.
    pub hidden: Vec<usize>,
    /// MC samples per tick.
    pub samples: usize,
    /// Hysteresis, ticks on and off (the paper's 50).
    pub hysteresis: u32,
    /// Cruise speed, mph.
    pub cruise_mph: f64,
    /// Simulated time limit per drive, s (none: a lap).
    pub time_limit_s: Option<f64>,
    /// Simulated time limit of each collection lap, s.
    pub collect_time_s: f64,
    /// Seed of everything: `--seed`, not read from the file.
    #[serde(skip)]
    pub seed: u64,
}

impl Default for SweepConfig {
    fn default() -> Self {
        SweepConfig {
            grid: SweepGrid::default(),
            design: Design::Factorial,
            jobs: 0,
            train_track: PAPER_TRAIN.to_string(),
            test_tracks: PAPER_TESTS.iter().map(|s| s.to_string()).collect(),
            speeds_mph: vec![40.0, 50.0, 60.0, 70.0],
            hidden: PAPER_HIDDEN.to_vec(),
            samples: 30,
            hysteresis: 50,
            cruise_mph: 60.0,
            time_limit_s: None,
            collect_time_s: CollectJob::default().time_per_lap_s,
            seed: 0,
        }
    }
}

impl SweepConfig {
    /// Reads and checks a TOML file.
    pub fn load(path: &Path) -> Result<SweepConfig> {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("cannot read the sweep config {}", path.display()))?;
        let c: SweepConfig = toml::from_str(&text)
            .with_context(|| format!("bad sweep config {}", path.display()))?;
        let g = &c.grid;
        for (name, empty) in [
            ("kl_weight", g.kl_weight.is_empty()),
            ("prior_std", g.prior_std.is_empty()),
            ("posterior_std_init", g.posterior_std_init.is_empty()),
            ("every", g.every.is_empty()),
            ("epochs", g.epochs.is_empty()),
        ] {
            if empty {
                bail!(
                    "{}: grid.{name} is empty; give at least one value",
                    path.display()
                );
            }
        }
        if g.every.contains(&0) {
            bail!("{}: grid.every must be at least 1", path.display());
        }
        for s in c.settings() {
            s.train_config(&c)
                .validate()
                .with_context(|| format!("{}: setting {}", path.display(), s.name()))?;
        }
        if !(c.collect_time_s.is_finite() && c.collect_time_s > 0.0) {
            bail!("{}: collect_time_s must be positive", path.display());
        }
        if c.samples < 2 {
            bail!(
                "{}: samples must be at least 2 (the CoV needs a spread)",
                path.display()
            );
        }
        Ok(c)
    }

    /// The settings of the grid, in order: every combination (KL weight
    /// slowest) or the baseline and then one change at a time.
    pub fn settings(&self) -> Vec<Setting> {
        let g = &self.grid;
        let mut out = Vec::new();
        if self.design == Design::OneAtATime {
            let base = Setting {
                kl_weight: g.kl_weight[0],
                prior_std: g.prior_std[0],
                posterior_std_init: g.posterior_std_init[0],
                every: g.every[0],
                epochs: g.epochs[0],
            };
            out.push(base);
            let mut vary = |values: Vec<Setting>| {
                for v in values {
                    if !out.contains(&v) {
                        out.push(v);
                    }
                }
            };
            vary(
                g.kl_weight
                    .iter()
                    .map(|&kl_weight| Setting { kl_weight, ..base })
                    .collect(),
            );
            vary(
                g.prior_std
                    .iter()
                    .map(|&prior_std| Setting { prior_std, ..base })
                    .collect(),
            );
            vary(
                g.posterior_std_init
                    .iter()
                    .map(|&posterior_std_init| Setting {
                        posterior_std_init,
                        ..base
                    })
                    .collect(),
            );
            vary(
                g.every
                    .iter()
                    .map(|&every| Setting { every, ..base })
                    .collect(),
            );
            vary(
                g.epochs
                    .iter()
                    .map(|&epochs| Setting { epochs, ..base })
                    .collect(),
            );
            return out;
        }
        for &kl_weight in &g.kl_weight {
            for &prior_std in &g.prior_std {
                for &posterior_std_init in &g.posterior_std_init {
                    for &every in &g.every {
                        for &epochs in &g.epochs {
                            out.push(Setting {
                                kl_weight,
                                prior_std,
                                posterior_std_init,
                                every,
                                epochs,
                            });
                        }
                    }
                }
            }
        }
        out
    }

    /// The drives of each setting: (track, trigger), training track first,
    /// each track under [`SWEEP_TRIGGERS`], and a test track whose claim is
    /// about the network alone also under [`ALONE`].
    pub fn drives(&self) -> Vec<(String, String)> {
        let mut out = Vec::new();
        for (k, t) in std::iter::once(&self.train_track)
            .chain(&self.test_tracks)
            .enumerate()
        {
            for g in SWEEP_TRIGGERS {
                out.push((t.clone(), g.to_string()));
            }
            if k > 0 && claim_for(t, None) == Claim::CleanLapAlone {
                out.push((t.clone(), ALONE.to_string()));
            }
        }
        out
    }
}

/// The trigger of a drive by the network alone.
pub const ALONE: &str = "never";

/// The triggers each setting drives under: the paper's, and the paper's
/// threshold read without the factor 100.
pub const SWEEP_TRIGGERS: [&str; 2] = ["cov:3", "cov:300"];

/// One point of the grid.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Setting {
    /// KL weight.
    pub kl_weight: f64,
    /// Prior std.
    pub prior_std: f64,
    /// Posterior std at initialisation.
    pub posterior_std_init: f64,
    /// Every k-th tick.
    pub every: u32,
    /// Epochs.
    pub epochs: usize,
}

impl Setting {
    /// Whether this is today's setting of `bayesteer reproduce` (KL weight
    /// 1, prior std 0.1, the default initial posterior std, every 5th
    /// tick), whatever its epochs.
    pub fn is_today(&self) -> bool {
        let g = SweepGrid::default();
        self.kl_weight == g.kl_weight[0]
            && self.prior_std == g.prior_std[0]
            && self.posterior_std_init == g.posterior_std_init[0]
            && self.every == g.every[0]
    }

    /// A short name, used for folders and table rows.
    pub fn name(&self) -> String {
        format!(
            "kl{}-prior{}-init{}-every{}-ep{}",
            self.kl_weight, self.prior_std, self.posterior_std_init, self.every, self.epochs
        )
    }

    /// The training configuration.
    pub fn train_config(&self, c: &SweepConfig) -> TrainConfig {
        TrainConfig {
            epochs: self.epochs,
            patience: 0,
            prior_std: self.prior_std,
            kl_weight: self.kl_weight,
            posterior_std_init: self.posterior_std_init,
            seed: c.seed,
            ..TrainConfig::default()
        }
    }
}

/// One drive of a setting.
#[derive(Debug, Clone, Serialize)]
pub struct SweepDrive {
    /// Track.
    pub track: String,
    /// Trigger.
    pub trigger: String,
    /// Its report.
    pub report: DriveReport,
    /// What the sweep measures on it.
    pub stats: DriveStats,
    /// Per-tick columns (not serialised).
    #[serde(skip)]
    pub ticks: TickLog,
}

/// One trained setting and its drives.
#[derive(Debug, Clone, Serialize)]
pub struct SweepResult {
    /// The setting.
    pub setting: Setting,
    /// Its name.
    pub name: String,
    /// Rows of training data.
    pub rows: usize,
    /// The training history.
    pub history: History,
    /// Its drives, in [`SweepConfig::drives`] order.
    pub drives: Vec<SweepDrive>,
}

/// Runs the sweep into `out` (which must be empty or absent unless
/// `force`); `say` gets one line per stage.
pub fn sweep(
    config: &SweepConfig,
    config_path: &Path,
    out: &Path,
    force: bool,
    say: &mut dyn FnMut(&str),
) -> Result<Vec<SweepResult>> {
    super::prepare_folder(out, force)?;
    let work = out.join("work");
    std::fs::create_dir_all(&work)?;
    let mut datasets: Vec<(u32, PathBuf, usize)> = Vec::new();
    let mut results = Vec::new();
    for setting in config.settings() {
        let name = setting.name();
        if !datasets.iter().any(|d| d.0 == setting.every) {
            let path = work.join(format!("train-every{}.mcap", setting.every));
            say(&format!(
                "collect: PID on {} at {:?} mph, every {}th tick",
                config.train_track, config.speeds_mph, setting.every
            ));
            let c = collect(
                &CollectJob {
                    track: config.train_track.clone(),
                    speeds_mph: config.speeds_mph.clone(),
                    every: setting.every,
                    seed: config.seed,
                    time_per_lap_s: config.collect_time_s,
                    out: path.clone(),
                    force,
                    ..CollectJob::default()
                },
                &mut |_| {},
            )?;
            if c.runs.iter().any(|r| r.crash_s.is_some()) {
                bail!(
                    "the expert crashed while collecting on {}",
                    config.train_track
                );
            }
            datasets.push((setting.every, path, c.samples as usize));
        }
        let (_, data, rows) = datasets
            .iter()
            .find(|d| d.0 == setting.every)
            .cloned()
            .context("dataset collected above")?;
        say(&format!("train: {name} ({rows} rows)"));
        let model_path = work.join(format!("{name}.safetensors"));
        let outcome = train(
            &TrainJob {
                datasets: vec![data],
                kind: Kind::Bnn,
                hidden: config.hidden.clone(),
                config: setting.train_config(config),
                out: model_path.clone(),
                force,
                calibration_samples: config.samples,
                resume: false,
            },
            &mut |_: &EpochStats| true,
        )?;
        let (model, meta) = load_model(&model_path)?;
        let drives = drive_all(config, &name, &model_path, &model, &meta, say)?;
        results.push(SweepResult {
            setting,
            name,
            rows,
            history: outcome.history,
            drives,
        });
    }
    write_sweep(out, config, config_path, &results)?;
    std::fs::remove_dir_all(&work).with_context(|| format!("cannot remove {}", work.display()))?;
    say(&format!("wrote {}", out.join("README.md").display()));
    Ok(results)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid() -> SweepGrid {
        SweepGrid {
            kl_weight: vec![1.0, 0.1],
            prior_std: vec![0.1, 0.01, 1.0],
            posterior_std_init: vec![0.05],
            every: vec![5, 5, 20],
            epochs: vec![30],
        }
    }

    #[test]
    fn one_at_a_time_is_the_baseline_then_each_other_value_alone() {
        let c = SweepConfig {
            grid: grid(),
            design: Design::OneAtATime,
            ..SweepConfig::default()
        };
        let base = Setting {
            kl_weight: 1.0,
            prior_std: 0.1,
            posterior_std_init: 0.05,
            every: 5,
            epochs: 30,
        };
        assert_eq!(
            c.settings(),
            [
                base,
                Setting {
                    kl_weight: 0.1,
                    ..base
                },
                Setting {
                    prior_std: 0.01,
                    ..base
                },
                Setting {
                    prior_std: 1.0,
                    ..base
                },
                Setting { every: 20, ..base },
            ],
            "a repeated value is not trained twice"
        );
        assert!(c.settings()[0].is_today());
        assert!(!c.settings()[4].is_today());
    }

    #[test]
    fn factorial_is_every_combination() {
        let c = SweepConfig {
            grid: grid(),
            ..SweepConfig::default()
        };
        let s = c.settings();
        assert_eq!(s.len(), 2 * 3 * 3);
        assert_eq!(s[0].kl_weight, 1.0);
        assert_eq!(s[9].kl_weight, 0.1, "KL weight slowest");
    }

    #[test]
    fn the_network_alone_drives_only_where_the_claim_is_about_it() {
        let c = SweepConfig::default();
        let d = c.drives();
        let alone: Vec<&str> = d
            .iter()
            .filter(|(_, g)| g == ALONE)
            .map(|(t, _)| t.as_str())
            .collect();
        assert_eq!(alone, ["torcs:e-track-4"]);
        assert_eq!(d.len(), 5 * 2 + 1);
        assert_eq!(d[0], ("torcs:forza".to_string(), "cov:3".to_string()));
    }
}

//! The experiment's plan: which tracks (TORCS's, as in the paper, or the
//! project's own), which speeds, how much data and training, which
//! controllers, resolved from the command line and saved beside the results.

use anyhow::{Result, bail};
use bayesteer_bnn::{Estimator, Kind, PAPER_HIDDEN, TrainConfig};
use bayesteer_sim::track::{builtin, torcs};
use serde::{Deserialize, Serialize};

use crate::recommended::ControllerSettings;

/// Where the tracks come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum TrackSet {
    /// TORCS's when installed, else the project's.
    Auto,
    /// The paper's: train on Forza, test on E-Track 4, E-Track 6, Wheel 2, Spring.
    Torcs,
    /// The project's: train on the training track, test on the others.
    Project,
}

impl std::str::FromStr for TrackSet {
    type Err = anyhow::Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "auto" => Ok(TrackSet::Auto),
            "torcs" => Ok(TrackSet::Torcs),
            "project" => Ok(TrackSet::Project),
            other => bail!("unknown track set '{other}': expected auto, torcs or project"),
        }
    }
}

/// The alpha of `bnn-std`'s calibrated trigger: 1 % of in-distribution
/// ticks beyond the threshold.
pub const CALIBRATION_ALPHA: f64 = bayesteer_supervisor::DEFAULT_ALPHA;

/// The paper's tracks.
pub const PAPER_TRAIN: &str = "torcs:forza";
/// The paper's test tracks.
pub const PAPER_TESTS: [&str; 4] = [
    "torcs:e-track-4",
    "torcs:e-track-6",
    "torcs:wheel-2",
    "torcs:spring",
];

/// The DAgger BNN's name: its controllers' `model`, its file
/// `models/dagger.safetensors`.
pub const DAGGER_MODEL: &str = "dagger";
/// The recommended controller on the DAgger BNN.
pub const DAGGER_RECOMMENDED: &str = "dagger-recommended";

/// One controller of the comparison.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ControllerPlan {
    /// Short name used for folders and table rows.
    pub name: String,
    /// What it is, for the table.
    pub label: String,
    /// `bnn`, `dnn` or `dagger` (the DAgger BNN).
    pub model: String,
    /// The trigger (`never`: the network alone). `calibrated:ALPHA` is
    /// resolved against the model file's stored calibration when the drive
    /// starts.
    pub trigger: String,
    /// How the model's spread is estimated (`moments`: the BNN's moments
    /// propagated in one pass).
    #[serde(default, skip_serializing_if = "is_mc")]
    pub estimator: Estimator,
    /// A named controller's settings ([`crate::recommended`]): its
    /// estimator, hysteresis, hand-back rule, least manual time and safety
    /// driver replace the plan's defaults.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub settings: Option<ControllerSettings>,
}

fn is_mc(e: &Estimator) -> bool {
    *e == Estimator::Mc
}

fn is_false(v: &bool) -> bool {
    !*v
}

/// The models `reproduce` trains by imitation: the paper's BNN and DNN,
/// and with `--estimators` MC dropout and a deep ensemble too.
pub fn imitation_kinds(estimators: bool) -> Vec<Kind> {
    if estimators {
        vec![Kind::Bnn, Kind::Dnn, Kind::Dropout, Kind::Ensemble]
    } else {
        vec![Kind::Bnn, Kind::Dnn]
    }
}

/// How `reproduce` trains its DAgger BNN ([`crate::dagger`]): on the
/// training track, from the plan's laps and training settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DaggerPlan {
    /// Iterations in all (iteration 0 is the pure imitation).
    pub iterations: u32,
    /// The expert's share of the ticks at iteration `i >= 1`:
    /// `beta_decay^i`.
    pub beta_decay: f64,
    /// Each iteration starts from the previous one's weights.
    pub warm_start: bool,
}

/// The resolved experiment.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Plan {
    /// Which set was used, and why.
    pub track_set: TrackSet,
    /// Said to the user when the TORCS tracks were not found.
    pub note: Option<String>,
    /// Training track.
    pub train_track: String,
    /// Test tracks.
    pub test_tracks: Vec<String>,
    /// Collection speeds, mph.
    pub speeds_mph: Vec<f64>,
    /// Record every k-th tick.
    pub every: u32,
    /// Hidden layers of both networks.
    pub hidden: Vec<usize>,
    /// Training settings of both networks (and of every DAgger
    /// iteration).
    pub train: TrainConfig,
    /// The DAgger BNN's schedule.
    pub dagger: DaggerPlan,
    /// Controllers driven on every test track.
    pub controllers: Vec<ControllerPlan>,
    /// MC samples per tick.
    pub samples: usize,
    /// Consecutive ticks of the hysteresis (the paper's 50).
    pub hysteresis: u32,
    /// Cruise speed of the drives, mph (the paper's 60).
    pub cruise_mph: f64,
    /// Simulated time limit per drive, s (none: the default).
    pub time_limit_s: Option<f64>,
    /// The alpha of `bnn-std`'s `calibrated:ALPHA` trigger: the std
    /// threshold the BNN exceeds on this share of its validation split.
    pub calibration_alpha: f64,
    /// The seed of everything.
    pub seed: u64,
    /// Whether this is the quick variant.
    pub quick: bool,
    /// With a controller per estimator (`--estimators`): the BNN's moments,
    /// MC dropout and the deep ensemble, calibrated and alone.
    #[serde(default, skip_serializing_if = "is_false")]
    pub estimators: bool,
}

impl Plan {
    /// The plan with a controller per estimator besides the paper's: the
    /// BNN's moments under its calibrated std, MC dropout and a deep
    /// ensemble of five each calibrated and alone (their models trained
    /// like the others, on the same data).
    pub fn with_estimators(mut self) -> Plan {
        if self.estimators {
            return self;
        }
        self.estimators = true;
        let calibrated = format!("calibrated:{}", self.calibration_alpha);
        let c = |name: &str, label: &str, model: &str, trigger: &str, estimator| ControllerPlan {
            name: name.into(),
            label: label.into(),
            model: model.into(),
            trigger: trigger.into(),
            estimator,
            settings: None,
        };
        self.controllers.extend([
            c(
                "bnn-moments-std",
                "BNN + calibrated std supervisor, moments in one pass",
                "bnn",
                &calibrated,
                Estimator::Moments,
            ),
            c(
                "dropout-std",
                "MC dropout + calibrated std supervisor",
                "dropout",
                &calibrated,
                Estimator::Mc,
            ),
            c(
                "dropout-alone",
                "MC dropout alone",
                "dropout",
                "never",
                Estimator::Mc,
            ),
            c(
                "ensemble-std",
                "Deep ensemble + calibrated std supervisor",
                "ensemble",
                &calibrated,
                Estimator::Mc,
            ),
            c(
                "ensemble-alone",
                "Deep ensemble alone",
                "ensemble",
                "never",
                Estimator::Mc,
            ),
        ]);
        self
    }
}

fn torcs_available() -> bool {
    std::iter::once(PAPER_TRAIN)
        .chain(PAPER_TESTS)
        .all(|t| torcs::resolve(t.trim_start_matches("torcs:")).is_ok())
}

/// Resolves the plan.
pub fn plan(set: TrackSet, quick: bool, seed: u64) -> Result<Plan> {
    let (track_set, note) = match set {
        TrackSet::Torcs if !torcs_available() => bail!(
            "the TORCS tracks (forza, e-track-4, e-track-6, wheel-2, spring) were not found: \
             set BAYESTEER_TORCS_DIR or install Debian's torcs-data, or use --tracks project"
        ),
        TrackSet::Auto if !torcs_available() => (
            TrackSet::Project,
            Some(
                "The TORCS tracks are not installed (BAYESTEER_TORCS_DIR, /usr/share/games/torcs): \
                 the experiment ran on the project's own tracks instead, training on the training \
                 track and testing on the others."
                    .to_string(),
            ),
        ),
        TrackSet::Auto => (TrackSet::Torcs, None),
        s => (s, None),
    };
    let (train_track, test_tracks) = match track_set {
        TrackSet::Torcs => (
            PAPER_TRAIN.to_string(),
            PAPER_TESTS.iter().map(|s| s.to_string()).collect(),
        ),
        _ => {
            let names = builtin::names();
            let Some((first, rest)) = names.split_first() else {
                bail!("the project has no tracks");
            };
            (
                first.to_string(),
                rest.iter().map(|s| s.to_string()).collect::<Vec<_>>(),
            )
        }
    };
    let c = |name: &str, label: &str, model: &str, trigger: &str| ControllerPlan {
        name: name.into(),
        label: label.into(),
        model: model.into(),
        trigger: trigger.into(),
        estimator: Estimator::Mc,
        settings: None,
    };
    let recommended = crate::recommended::recommended();
    let controllers = vec![
        c(
            "bnn-cov",
            "BNN + supervisor (paper: CoV 3, 50 on / 50 off)",
            "bnn",
            "cov:3",
        ),
        c(
            "bnn-std",
            "BNN + calibrated std supervisor (ours)",
            "bnn",
            &format!("calibrated:{CALIBRATION_ALPHA}"),
        ),
        ControllerPlan {
            trigger: recommended.trigger.to_string(),
            settings: Some(recommended.clone()),
            ..c(
                crate::recommended::NAME,
                "BNN + the project's recommended controller",
                "bnn",
                "",
            )
        },
        c("bnn-alone", "BNN alone", "bnn", "never"),
        c("dnn-alone", "DNN alone", "dnn", "never"),
        ControllerPlan {
            trigger: recommended.trigger.to_string(),
            settings: Some(recommended.clone()),
            ..c(
                DAGGER_RECOMMENDED,
                "DAgger BNN + the project's recommended controller",
                DAGGER_MODEL,
                "",
            )
        },
        c("dagger-alone", "DAgger BNN alone", DAGGER_MODEL, "never"),
    ];
    // A prior std of 0.1 fits these small steering targets far better than
    // 1.0 (measured: validation loss -3.1 against -0.8 per row after 80
    // epochs on the project's training track), and keeps the posterior
    // spread of unimportant weights from swamping the output.
    let train = if quick {
        TrainConfig {
            epochs: 6,
            patience: 0,
            prior_std: 0.1,
            seed,
            ..TrainConfig::default()
        }
    } else {
        TrainConfig {
            epochs: 150,
            patience: 15,
            prior_std: 0.1,
            seed,
            ..TrainConfig::default()
        }
    };
    Ok(Plan {
        track_set,
        note,
        train_track,
        test_tracks,
        speeds_mph: if quick {
            vec![40.0, 60.0]
        } else {
            vec![40.0, 50.0, 60.0, 70.0]
        },
        every: if quick { 20 } else { 5 },
        hidden: PAPER_HIDDEN.to_vec(),
        train,
        dagger: DaggerPlan {
            iterations: if quick { 1 } else { 5 },
            beta_decay: 0.5,
            warm_start: true,
        },
        controllers,
        samples: if quick { 10 } else { 30 },
        hysteresis: 50,
        cruise_mph: 60.0,
        time_limit_s: if quick { Some(30.0) } else { None },
        calibration_alpha: CALIBRATION_ALPHA,
        seed,
        quick,
        estimators: false,
    })
}

//! A model's stored failure predictor (the `risk` metadata entry): a
//! [`Classifier`] that reads one tick's scan and the estimator's signals
//! and gives the probability that within `horizon_s` seconds the network
//! steers away from the expert by more than `tolerance`, or the car leaves
//! the track (SafeDAgger's and LazyDAgger's learned switch, with
//! ThriftyDAgger's threshold rule). `bayesteer train-risk` makes it from
//! rollouts on the training tracks; a `risk:H[:ALPHA]` trigger reads it.
//!
//! # Inputs
//!
//! In order ([`FEATURES`]): the scan as the network reads it (one value per
//! beam, m), the MC mean steer, its magnitude, and `ln(std + 1e-4)` (the
//! spread spans orders of magnitude; the log keeps its small values apart).
//! [`RiskPredictor::features`] builds the row, so the drive and the
//! training rollouts cannot disagree on it.
//!
//! # Thresholds
//!
//! As [`crate::Calibration`]: the predictor's probability on every
//! validation tick of its training rollouts, sorted, answers every `alpha`
//! with the order statistic a fraction `alpha` of those ticks exceed. The
//! estimator's std on the validation ticks where the network drove well
//! (no failure within the horizon), sorted, answers `spread:ALPHA` the
//! same way: a spread calibrated on the states the network itself visits.

use serde::{Deserialize, Serialize};

use crate::calibration::upper_quantile;
use crate::classifier::Classifier;
use crate::error::{BnnError, Result};
use crate::prediction::Estimator;

/// The inputs of a failure predictor, in words.
pub const FEATURES: &str = "scan (m, one per beam), MC mean steer, |mean steer|, ln(std + 1e-4)";

/// Inputs besides the scan.
pub const SIGNAL_FEATURES: usize = 3;

/// Added to the std before its log.
const STD_FLOOR: f64 = 1e-4;

/// How many ticks of each split the predictor was trained and judged on.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RiskRows {
    /// Training rows.
    pub train: usize,
    /// Validation rows (the epoch choice and the threshold).
    pub val: usize,
    /// Test rows (the AUC reported, seen by nothing else).
    pub test: usize,
    /// Share of positive rows over all three.
    pub positive_share: f64,
}

/// The `risk` metadata entry.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RiskPredictor {
    /// Seconds ahead a failure counts, > 0.
    pub horizon_s: f64,
    /// Steering deviation from the expert that counts as a failure.
    pub tolerance: f64,
    /// The estimator whose signals it reads.
    pub estimator: Estimator,
    /// MC samples per tick the signals were measured with (0 for
    /// `moments`).
    pub samples: usize,
    /// [`FEATURES`], as trained.
    pub features: String,
    /// The classifier.
    pub classifier: Classifier,
    /// Its probability on every validation tick, ascending.
    pub sorted_val: Vec<f64>,
    /// The estimator's std on every validation tick with no failure
    /// within the horizon (where the network drove well), ascending: what
    /// a `spread:ALPHA` trigger's threshold is the quantile of. Empty in
    /// files written before it was stored.
    #[serde(default)]
    pub sorted_spread: Vec<f64>,
    /// Area under the ROC curve on the test ticks (`None` if they held one
    /// class only).
    pub auc_test: Option<f64>,
    /// Split sizes.
    pub rows: RiskRows,
    /// The tracks of the rollouts.
    pub tracks: Vec<String>,
    /// Seed of the rollouts and of the training.
    pub seed: u64,
}

/// Scratch space of [`RiskPredictor::probability`] (reused across ticks:
/// no allocation once warm).
#[derive(Clone, Debug, Default)]
pub struct RiskScratch {
    features: Vec<f64>,
    hidden: Vec<f64>,
}

impl RiskPredictor {
    /// Writes the input row of one tick into `out` (cleared first).
    pub fn features(scan: &[f32], mean: f64, std: f64, out: &mut Vec<f64>) {
        out.clear();
        out.extend(scan.iter().map(|&v| f64::from(v)));
        out.extend([mean, mean.abs(), (std.max(0.0) + STD_FLOOR).ln()]);
    }

    /// The number of inputs for a scan of `beams`.
    pub fn inputs_for(beams: usize) -> usize {
        beams + SIGNAL_FEATURES
    }

    /// The failure probability of one tick, in [0, 1]. Errors when the
    /// scan does not have the beams the predictor was trained on.
    pub fn probability(
        &self,
        scan: &[f32],
        mean: f64,
        std: f64,
        scratch: &mut RiskScratch,
    ) -> Result<f64> {
        if Self::inputs_for(scan.len()) != self.classifier.inputs() {
            return Err(BnnError::Risk {
                reason: format!(
                    "the predictor reads {} inputs, a scan of {} beams gives {}",
                    self.classifier.inputs(),
                    scan.len(),
                    Self::inputs_for(scan.len())
                ),
            });
        }
        Self::features(scan, mean, std, &mut scratch.features);
        Ok(self
            .classifier
            .probability(&scratch.features, &mut scratch.hidden))
    }

    /// The probability a fraction `alpha` of the validation ticks exceeds.
    pub fn threshold(&self, alpha: f64) -> Result<f64> {
        upper_quantile(&self.sorted_val, alpha).map_err(|reason| BnnError::Risk { reason })
    }

    /// The std a fraction `alpha` of the well-driven validation ticks
    /// exceeds (the `spread:ALPHA` threshold).
    pub fn spread_threshold(&self, alpha: f64) -> Result<f64> {
        if self.sorted_spread.is_empty() {
            return Err(BnnError::Risk {
                reason: "the predictor stores no spreads of its rollouts (it was trained by an \
                         older bayesteer): run train-risk again"
                    .into(),
            });
        }
        upper_quantile(&self.sorted_spread, alpha).map_err(|reason| BnnError::Risk { reason })
    }

    /// Checks what a file may hold.
    pub fn validate(&self) -> std::result::Result<(), String> {
        if !(self.horizon_s.is_finite() && self.horizon_s > 0.0) {
            return Err(format!("horizon_s {} is not a number > 0", self.horizon_s));
        }
        if !(self.tolerance.is_finite() && self.tolerance > 0.0) {
            return Err(format!("tolerance {} is not a number > 0", self.tolerance));
        }
        self.classifier.validate()?;
        if self.classifier.inputs() <= SIGNAL_FEATURES {
            return Err(format!(
                "the classifier reads {} inputs, fewer than a scan and the {SIGNAL_FEATURES} \
                 signals",
                self.classifier.inputs()
            ));
        }
        if self.sorted_val.is_empty() {
            return Err("no validation probabilities".into());
        }
        if self
            .sorted_val
            .iter()
            .any(|p| !(p.is_finite() && (0.0..=1.0).contains(p)))
        {
            return Err("a validation probability is not in [0, 1]".into());
        }
        if self.sorted_val.windows(2).any(|w| w[0] > w[1]) {
            return Err("the validation probabilities are not sorted".into());
        }
        if self
            .sorted_spread
            .iter()
            .any(|v| !(v.is_finite() && *v >= 0.0))
        {
            return Err("a rollout spread is not a number >= 0".into());
        }
        if self.sorted_spread.windows(2).any(|w| w[0] > w[1]) {
            return Err("the rollout spreads are not sorted".into());
        }
        Ok(())
    }
}

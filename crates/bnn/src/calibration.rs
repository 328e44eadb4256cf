//! A model's stored calibration: the distribution, on the validation split
//! of its training data, of the spread signal the supervisor compares, one
//! per estimator the model has, so that a `calibrated:ALPHA` trigger can be
//! resolved to the threshold that signal exceeds on a fraction ALPHA of
//! in-distribution ticks (ThriftyDAgger's "(1 - alpha) quantile of held-out
//! data").
//!
//! # What is stored, and why a sorted sample
//!
//! For each estimator: the signal of every calibration row, **sorted**
//! (f64, in the model file's `calibration` metadata entry as JSON), with
//! the samples per tick and the seed of the draws that produced it. The
//! calibration rows are the validation split itself, or an evenly spaced
//! subset of it when it is larger than the cap the trainer uses.
//!
//! A sorted sample answers every alpha exactly as the data does: the
//! threshold of alpha is the order statistic below which a fraction
//! `1 - alpha` of the rows lie, and exactly `floor(alpha * rows)` rows (up
//! to ties) exceed it. A grid of quantile levels would answer only the
//! levels on the grid exactly and interpolate between them, and the grid
//! fine enough for tail levels (alpha 0.001) would hold as many numbers as
//! the rows anyway. The resolution of any quantile estimate is one row, so
//! an alpha below `1 / rows` cannot be told from the data and is refused.
//!
//! The signal itself (what the supervisor compares with the threshold) is
//! computed by the caller, not here: this crate knows no supervisor.
//! [`Calibration::signal`] names it.

use serde::{Deserialize, Serialize};

use crate::error::{BnnError, Result};
use crate::prediction::Estimator;

/// The signal of one estimator over the calibration rows.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EstimatorCalibration {
    /// The estimator (`mc` or `moments`).
    pub estimator: Estimator,
    /// Samples per tick the signal was measured with (the MC count of a
    /// BNN or dropout network, the ensemble's members; 0 for `moments`).
    pub samples: usize,
    /// The signal of every calibration row, ascending; finite, at least
    /// one value.
    pub sorted: Vec<f64>,
}

/// A model's stored calibration (the `calibration` metadata entry).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Calibration {
    /// What the values are, in words (the supervisor's statistic).
    pub signal: String,
    /// Rows of the validation split the calibration rows were taken from.
    pub val_rows: usize,
    /// Seed of the estimators' draws.
    pub seed: u64,
    /// One entry per estimator of the model.
    pub estimators: Vec<EstimatorCalibration>,
}

impl Calibration {
    /// The entry of `estimator`, if the model was calibrated for it.
    pub fn get(&self, estimator: Estimator) -> Option<&EstimatorCalibration> {
        self.estimators.iter().find(|e| e.estimator == estimator)
    }

    /// Checks what a file may hold: every entry non-empty, finite, sorted,
    /// each estimator once.
    pub fn validate(&self) -> std::result::Result<(), String> {
        if self.estimators.is_empty() {
            return Err("no estimator entries".into());
        }
        for (i, e) in self.estimators.iter().enumerate() {
            if self.estimators[..i]
                .iter()
                .any(|o| o.estimator == e.estimator)
            {
                return Err(format!("estimator `{}` listed twice", e.estimator));
            }
            if e.sorted.is_empty() {
                return Err(format!("`{}` holds no values", e.estimator));
            }
            if let Some(v) = e.sorted.iter().find(|v| !v.is_finite() || **v < 0.0) {
                return Err(format!("`{}` holds {v}, not a finite spread", e.estimator));
            }
            if e.sorted.windows(2).any(|w| w[0] > w[1]) {
                return Err(format!("`{}` values are not sorted", e.estimator));
            }
        }
        Ok(())
    }
}

impl EstimatorCalibration {
    /// Sorts `values` (finite) into an entry.
    pub fn from_values(estimator: Estimator, samples: usize, mut values: Vec<f64>) -> Self {
        values.sort_by(f64::total_cmp);
        EstimatorCalibration {
            estimator,
            samples,
            sorted: values,
        }
    }

    /// The threshold the signal exceeds on a fraction `alpha` of the
    /// calibration rows: the order statistic `v[k]`, `k = n - 1 -
    /// floor(alpha n)`, so that `floor(alpha n)` rows lie above it (up to
    /// ties). `alpha` must be in `(0, 1)` and at least `1 / n`.
    pub fn threshold(&self, alpha: f64) -> Result<f64> {
        upper_quantile(&self.sorted, alpha).map_err(|reason| BnnError::Calibration {
            estimator: self.estimator.to_string(),
            reason,
        })
    }
}

/// The value of ascending `sorted` that a fraction `alpha` of it exceeds:
/// the order statistic `v[k]`, `k = n - 1 - floor(alpha n)`, so that
/// `floor(alpha n)` values lie above it (up to ties). `alpha` must be in
/// `(0, 1)` and at least `1 / n` (the resolution of `n` values); the error
/// says which.
pub(crate) fn upper_quantile(sorted: &[f64], alpha: f64) -> std::result::Result<f64, String> {
    let n = sorted.len();
    if !(alpha.is_finite() && alpha > 0.0 && alpha < 1.0) {
        return Err(format!("alpha must be in (0, 1), got {alpha}"));
    }
    if alpha * (n as f64) < 1.0 {
        return Err(format!(
            "alpha {alpha} is below 1 / {n}: the {n} rows it was calibrated on cannot tell that \
             quantile (choose alpha >= {})",
            1.0 / n as f64
        ));
    }
    let above = ((alpha * n as f64).floor() as usize).min(n - 1);
    Ok(sorted[n - 1 - above])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn threshold_leaves_floor_alpha_n_rows_above() {
        let e = EstimatorCalibration::from_values(
            Estimator::Mc,
            30,
            (0..1000).rev().map(f64::from).collect(),
        );
        for alpha in [0.001, 0.01, 0.05, 0.5, 0.9] {
            let t = e.threshold(alpha).unwrap();
            let above = e.sorted.iter().filter(|&&v| v > t).count();
            assert_eq!(above, (alpha * 1000.0).floor() as usize, "alpha {alpha}");
        }
    }

    #[test]
    fn bad_alphas_are_named() {
        let e = EstimatorCalibration::from_values(Estimator::Mc, 30, vec![0.1; 100]);
        for a in [0.0, 1.0, f64::NAN, -0.5, 0.001] {
            let msg = e.threshold(a).unwrap_err().to_string();
            assert!(msg.contains("alpha"), "{a}: {msg}");
        }
    }
}

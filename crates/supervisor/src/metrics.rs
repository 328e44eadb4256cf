//! Per-tick uncertainty metrics of the Monte Carlo steering samples: mean,
//! standard deviation, the paper's coefficient of variation and the odd count.
//!
//! # Definitions
//!
//! For the N samples `x_i` of one tick (N >= [`MIN_SAMPLES`]):
//!
//! - `mean = sum(x_i) / N`.
//! - `std = sqrt(sum((x_i - mean)^2) / N)`: the **population** standard
//!   deviation (divide by N, numpy's `np.std` default, `ddof = 0`). The paper
//!   does not say which it used; it defines CoV with "sigma, the standard
//!   deviation of the data set", and the N predictions of one tick *are* that
//!   data set, not a sample from which a wider population is estimated; a
//!   Python implementation calling `np.std` gets this one by default. At the
//!   usual N = 30 the sample std (divide by N - 1) is larger by sqrt(30/29),
//!   1.7 %: a sample-std CoV beyond 3 is a population CoV beyond 2.95.
//! - `cov = 100 * std / mean`, in percent and **signed**: negative when the
//!   mean steer is negative (steering right). The paper's trigger compares
//!   `|cov|` with 3, i.e. "CoV beyond +-3".
//! - `odd_count`: the number of samples with `|x_i - mean| > 2 * std`
//!   (strictly). With the population std no sample can be farther than
//!   `sqrt(N - 1) * std` from the mean, so for N <= 5 the odd count is always 0.
//!
//! # CoV near a zero mean
//!
//! `100 * std / mean` is unbounded as the mean steer crosses zero, which it
//! does on every straight. It is never NaN or infinite here:
//!
//! - `std == 0` (all samples equal, whatever the mean): `cov = 0`, no spread.
//! - otherwise `cov` is clamped to `[-COV_CAP, COV_CAP]` ([`COV_CAP`] =
//!   1e6 %); `mean == 0` gives `+COV_CAP`. `cov_saturated` is true exactly when
//!   the clamp was applied. A saturated CoV exceeds every accepted `cov`
//!   threshold (they must be below the cap), so the paper's trigger fires
//!   near a zero mean, as it would with the true value.
//!
//! Every field is a finite number, so a `TickMetrics` goes into JSON as is
//! (JSON has no infinity): a saturated CoV is written as `1000000.0` or
//! `-1000000.0` with `"cov_saturated": true`.
//!
//! Samples are `f32` or `f64` (anything implementing [`Sample`]); all
//! arithmetic is in `f64`.

use serde::{Deserialize, Serialize};

use crate::error::{Result, SupervisorError};

/// The least number of MC samples per tick: a spread needs two.
pub const MIN_SAMPLES: usize = 2;

/// The magnitude CoV is clamped to, in percent (see the module doc).
pub const COV_CAP: f64 = 1.0e6;

/// A Monte Carlo sample value the metrics accept: `f32` or `f64`.
pub trait Sample: Copy {
    /// The value as `f64`, exactly.
    fn to_f64(self) -> f64;
}

impl Sample for f32 {
    fn to_f64(self) -> f64 {
        f64::from(self)
    }
}

impl Sample for f64 {
    fn to_f64(self) -> f64 {
        self
    }
}

/// Checks a configured MC sample count: at least [`MIN_SAMPLES`].
pub fn check_sample_count(n: usize) -> Result<()> {
    if n < MIN_SAMPLES {
        return Err(SupervisorError::TooFewSamples {
            got: n,
            min: MIN_SAMPLES,
        });
    }
    Ok(())
}

/// The uncertainty metrics of one tick's MC steering samples.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TickMetrics {
    /// Mean of the samples (the steer the network gives), in the samples' unit
    /// (normalised steering, -1..1 with left positive).
    pub mean: f64,
    /// Population standard deviation of the samples, same unit as `mean`,
    /// never negative.
    pub std: f64,
    /// Signed coefficient of variation `100 * std / mean`, percent, clamped to
    /// `[-COV_CAP, COV_CAP]`; 0 when `std` is 0.
    pub cov: f64,
    /// True when `cov` was clamped (the mean is zero or tiny next to `std`).
    pub cov_saturated: bool,
    /// Number of samples farther than 2 `std` from `mean`.
    pub odd_count: u32,
}

impl TickMetrics {
    /// Computes the metrics of one tick's samples.
    ///
    /// Errors: fewer than [`MIN_SAMPLES`] samples, or a sample that is NaN or
    /// infinite (naming its index). Allocates nothing.
    pub fn from_samples<S: Sample>(samples: &[S]) -> Result<Self> {
        check_sample_count(samples.len())?;
        let mut sum = 0.0;
        for (index, x) in samples.iter().enumerate() {
            let value = x.to_f64();
            if !value.is_finite() {
                return Err(SupervisorError::NonFiniteSample { index, value });
            }
            sum += value;
        }
        let n = samples.len() as f64;
        let mean = sum / n;
        // Two passes: the deviations from the mean, not sum(x^2) - n mean^2,
        // which cancels catastrophically when std << |mean|.
        let sq: f64 = samples
            .iter()
            .map(|x| {
                let d = x.to_f64() - mean;
                d * d
            })
            .sum();
        let std = (sq / n).sqrt();
        let limit = 2.0 * std;
        let odd_count = samples
            .iter()
            .filter(|x| (x.to_f64() - mean).abs() > limit)
            .count() as u32;
        let (cov, cov_saturated) = coefficient_of_variation(mean, std);
        Ok(Self {
            mean,
            std,
            cov,
            cov_saturated,
            odd_count,
        })
    }

    /// The metrics of a spread known only by its mean and std (moment
    /// propagation, a point prediction with std 0): the CoV from them as
    /// above, no odd count. Not validated (see [`TickMetrics::validate`]).
    pub fn from_mean_std(mean: f64, std: f64) -> Self {
        let (cov, cov_saturated) = coefficient_of_variation(mean, std);
        Self {
            mean,
            std,
            cov,
            cov_saturated,
            odd_count: 0,
        }
    }

    /// Checks a hand-made value: every number finite, `std >= 0`, `|cov| <=
    /// COV_CAP`. Values from [`TickMetrics::from_samples`] always pass.
    pub fn validate(&self) -> Result<()> {
        let bad = |field, value, expected| {
            Err(SupervisorError::InvalidMetric {
                field,
                value,
                expected,
            })
        };
        if !self.mean.is_finite() {
            return bad("mean", self.mean, "a finite number");
        }
        if !(self.std.is_finite() && self.std >= 0.0) {
            return bad("std", self.std, "a finite number >= 0");
        }
        if !(self.cov.is_finite() && self.cov.abs() <= COV_CAP) {
            return bad("cov", self.cov, "a finite number within +-COV_CAP (1e6)");
        }
        Ok(())
    }
}

/// `100 * std / mean`, clamped as the module doc says; returns the value and
/// whether it was clamped.
pub fn coefficient_of_variation(mean: f64, std: f64) -> (f64, bool) {
    if std == 0.0 {
        return (0.0, false);
    }
    let sign = if mean < 0.0 { -1.0 } else { 1.0 };
    // |100 std / mean| > COV_CAP  <=>  100 std > COV_CAP |mean|; this form
    // never divides by zero and never overflows for finite inputs.
    if 100.0 * std > COV_CAP * mean.abs() {
        return (sign * COV_CAP, true);
    }
    (100.0 * std / mean, false)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cov_of_zero_spread_is_zero_even_at_zero_mean() {
        assert_eq!(coefficient_of_variation(0.0, 0.0), (0.0, false));
        assert_eq!(coefficient_of_variation(-0.4, 0.0), (0.0, false));
    }

    #[test]
    fn cov_saturates_with_the_sign_of_the_mean() {
        assert_eq!(coefficient_of_variation(0.0, 0.1), (COV_CAP, true));
        assert_eq!(coefficient_of_variation(-1e-12, 0.1), (-COV_CAP, true));
        assert_eq!(coefficient_of_variation(1e-12, 0.1), (COV_CAP, true));
        let (c, sat) = coefficient_of_variation(-0.5, 0.01);
        assert!(!sat);
        assert!((c + 2.0).abs() < 1e-12);
    }

    #[test]
    fn validate_rejects_nan_and_negative_std() {
        let good = TickMetrics::from_samples(&[0.1_f64, 0.2]).unwrap();
        assert!(good.validate().is_ok());
        let nan = TickMetrics {
            mean: f64::NAN,
            ..good
        };
        assert!(matches!(
            nan.validate(),
            Err(SupervisorError::InvalidMetric { field: "mean", .. })
        ));
        let neg = TickMetrics { std: -0.1, ..good };
        assert!(matches!(
            neg.validate(),
            Err(SupervisorError::InvalidMetric { field: "std", .. })
        ));
        let inf = TickMetrics {
            cov: f64::INFINITY,
            ..good
        };
        assert!(matches!(
            inf.validate(),
            Err(SupervisorError::InvalidMetric { field: "cov", .. })
        ));
    }
}

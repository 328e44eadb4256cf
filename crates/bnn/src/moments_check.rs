//! How well the BNN's moment propagation agrees with Monte Carlo on a
//! model's own training scans: the per-scan error of the propagated mean
//! (in units of the MC std) and the ratio of the propagated std to the MC
//! one, with many samples so that the MC side's own noise is small. The
//! propagation assumes the units of a layer independent and each ReLU's
//! input Gaussian, so it is not exact; this says by how much, on real
//! inputs (`cargo run --release -p bayesteer-bnn --example
//! moments_agreement -- MODEL`).

use serde::Serialize;

use crate::error::{BnnError, Result};
use crate::{Estimator, Kind, Model, Prediction};

/// Agreement of moments with MC over a set of scans.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MomentsAgreement {
    /// Scans compared (the first rows of the model's novelty subsample).
    pub scans: usize,
    /// MC samples per scan.
    pub samples: usize,
    /// |mean_moments - mean_mc| / std_mc: median, 90th percentile, largest.
    pub mean_error_in_std: [f64; 3],
    /// std_moments / std_mc: 10th percentile, median, 90th percentile.
    pub std_ratio: [f64; 3],
    /// Pearson correlation of the two stds across the scans: whether the
    /// propagated std ranks the scans as MC does (what a threshold sees).
    pub std_correlation: f64,
}

/// Compares the two estimators of the BNN `model` on the first `scans`
/// rows of its novelty subsample (its own training scans), with `samples`
/// MC samples per scan drawn from `seed`.
pub fn moments_agreement(
    model: &Model,
    scans: usize,
    samples: usize,
    seed: u64,
) -> Result<MomentsAgreement> {
    if model.kind() != Kind::Bnn {
        return Err(BnnError::PredictInput(format!(
            "moments are the BNN's; this model is a {}",
            model.kind()
        )));
    }
    if samples < 2 || scans == 0 {
        return Err(BnnError::PredictInput(format!(
            "need at least one scan and two samples (got {scans} scans, {samples} samples)"
        )));
    }
    let nv = model.novelty_stats().ok_or_else(|| {
        BnnError::PredictInput("the model holds no training scans (novelty statistics)".into())
    })?;
    let scans = scans.min(nv.subsample_rows());
    let s = model.standardiser();
    let mut mc = model.predictor_with(seed, Estimator::Mc)?;
    mc.reserve(1, samples);
    let mut mom = model.predictor_with(seed, Estimator::Moments)?;
    let (mut a, mut b) = (Prediction::default(), Prediction::default());
    let (mut mean_err, mut ratio) = (Vec::new(), Vec::new());
    let (mut s_mc, mut s_mom) = (Vec::new(), Vec::new());
    for i in 0..scans {
        let z = nv.subsample_row(i).expect("a row below subsample_rows");
        let x: Vec<f32> = z
            .iter()
            .zip(s.mean.iter().zip(&s.std))
            .map(|(z, (mu, sd))| z * sd + mu)
            .collect();
        mc.predict_into(&x, samples, &mut a)?;
        mom.predict_into(&x, 1, &mut b)?;
        let (sm, so) = (f64::from(a.std), f64::from(b.std));
        if sm > 0.0 {
            mean_err.push((f64::from(b.mean) - f64::from(a.mean)).abs() / sm);
            ratio.push(so / sm);
        }
        s_mc.push(sm);
        s_mom.push(so);
    }
    Ok(MomentsAgreement {
        scans,
        samples,
        mean_error_in_std: [
            quantile(&mean_err, 0.5),
            quantile(&mean_err, 0.9),
            mean_err.iter().copied().fold(0.0, f64::max),
        ],
        std_ratio: [
            quantile(&ratio, 0.1),
            quantile(&ratio, 0.5),
            quantile(&ratio, 0.9),
        ],
        std_correlation: pearson(&s_mc, &s_mom),
    })
}

/// The `q` quantile (nearest rank) of `v`; NaN when empty.
fn quantile(v: &[f64], q: f64) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    s[((q * (s.len() - 1) as f64).round() as usize).min(s.len() - 1)]
}

/// Pearson correlation; NaN when either side is constant.
fn pearson(x: &[f64], y: &[f64]) -> f64 {
    let n = x.len() as f64;
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
    for (a, b) in x.iter().zip(y) {
        sxy += (a - mx) * (b - my);
        sxx += (a - mx).powi(2);
        syy += (b - my).powi(2);
    }
    sxy / (sxx * syy).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_and_correlation_of_known_values() {
        let v = [4.0, 1.0, 3.0, 2.0, 5.0];
        assert_eq!(quantile(&v, 0.5), 3.0);
        assert_eq!(quantile(&v, 0.0), 1.0);
        assert_eq!(quantile(&v, 1.0), 5.0);
        assert!(quantile(&[], 0.5).is_nan());
        assert!((pearson(&[1.0, 2.0, 3.0], &[2.0, 4.0, 6.0]) - 1.0).abs() < 1e-12);
        assert!((pearson(&[1.0, 2.0, 3.0], &[3.0, 2.0, 1.0]) + 1.0).abs() < 1e-12);
    }
}

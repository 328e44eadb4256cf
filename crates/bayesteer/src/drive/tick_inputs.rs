//! What the supervisor is given at a tick besides the samples: the metrics
//! of a prediction whatever the estimator, and the curvature of the road
//! ahead that the `agree` hand-back rule looks at.

use anyhow::Result;
use bayesteer_bnn::{Kind, Prediction};
use bayesteer_supervisor::{MIN_SAMPLES, TickMetrics};

/// How far ahead of the car the `agree` hand-back rule looks for a curve,
/// m (about 2 s at the paper's 60 mph).
pub const HAND_BACK_LOOKAHEAD_M: f64 = 50.0;

/// Spacing of the curvature samples over the look-ahead, m.
const LOOKAHEAD_STEP_M: f64 = 2.0;

/// The largest |curvature| of the track over `[s, s + ahead]`, 1/m.
pub(crate) fn max_curvature_ahead(track: &bayesteer_sim::Track, s: f64, ahead: f64) -> f64 {
    let steps = (ahead / LOOKAHEAD_STEP_M).ceil() as usize;
    (0..=steps)
        .map(|i| track.curvature_at(s + i as f64 * LOOKAHEAD_STEP_M).abs())
        .fold(0.0, f64::max)
}

/// The metrics the supervisor sees for one prediction: from the MC samples
/// where there are enough, else (the DNN: std 0; moment propagation: no
/// samples) from the mean and the std.
pub(crate) fn tick_metrics(kind: Kind, pred: &Prediction) -> Result<TickMetrics> {
    if kind != Kind::Dnn && pred.samples.len() >= MIN_SAMPLES {
        return Ok(TickMetrics::from_samples(&pred.samples)?);
    }
    Ok(TickMetrics::from_mean_std(
        f64::from(pred.mean),
        f64::from(pred.std),
    ))
}

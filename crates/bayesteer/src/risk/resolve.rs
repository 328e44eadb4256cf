//! From a trigger string to a drive's failure predictor: `risk:H:ALPHA`
//! becomes `riskp:P` and `spread:ALPHA` becomes `std:T` from the model's
//! stored predictor
//! ([`resolve_risk`], which [`crate::calibrate::resolve_trigger`] calls,
//! so every pipeline resolves through it), and a drive whose trigger reads
//! the probability takes the predictor ([`predictor_for`]). A model
//! without a predictor, another horizon, another estimator or another MC
//! sample count than the predictor's are errors naming the problem.

use bayesteer_bnn::{BnnError, Estimator, Model, ModelMetadata, RiskPredictor};
use bayesteer_supervisor::Trigger;

/// The model's predictor, checked against the drive's estimator and sample
/// count (a predictor reads the signals it was trained on).
pub fn predictor_for<'m>(
    model: &Model,
    meta: &'m ModelMetadata,
    model_name: &str,
    estimator: Estimator,
    samples: usize,
) -> Result<&'m RiskPredictor, BnnError> {
    let bad = |reason: String| BnnError::Risk { reason };
    let Some(p) = &meta.risk else {
        return Err(bad(format!(
            "{model_name} holds no failure predictor: make one with `bayesteer train-risk \
             --model {model_name} --out FILE` and drive FILE"
        )));
    };
    if p.estimator != estimator {
        return Err(bad(format!(
            "{model_name}'s predictor reads the `{}` estimator's signals, this drive uses `{estimator}`",
            p.estimator
        )));
    }
    let wanted = crate::calibrate::recorded_samples(model, estimator, samples);
    if p.samples != wanted {
        return Err(bad(format!(
            "{model_name}'s predictor was trained on signals of {} samples per tick, this drive \
             uses {wanted} (drive with samples {})",
            p.samples, p.samples
        )));
    }
    Ok(p)
}

/// `trigger` with every `risk:H:ALPHA` replaced by `riskp:P`, P the
/// probability a fraction ALPHA of the predictor's validation ticks
/// exceeds (H must be the predictor's horizon), and every `spread:ALPHA`
/// by `std:T`, T the std a fraction ALPHA of its well-driven validation
/// ticks exceeds. Unchanged without such a part.
pub fn resolve_risk(
    trigger: &Trigger,
    model: &Model,
    meta: &ModelMetadata,
    model_name: &str,
    estimator: Estimator,
    samples: usize,
) -> Result<Trigger, BnnError> {
    if !trigger.is_risk() {
        return Ok(trigger.clone());
    }
    let p = predictor_for(model, meta, model_name, estimator, samples)?;
    let trigger = trigger.resolve_spread(&mut |alpha| p.spread_threshold(alpha))?;
    trigger.resolve_risk(&mut |horizon, alpha| {
        if (horizon - p.horizon_s).abs() > 1e-9 * p.horizon_s.max(1.0) {
            return Err(BnnError::Risk {
                reason: format!(
                    "{model_name}'s predictor looks {} s ahead, the trigger asks for {horizon} s \
                     (use risk:{}, or train a predictor for {horizon} s)",
                    p.horizon_s, p.horizon_s
                ),
            });
        }
        p.threshold(alpha)
    })
}

//! The `calibrated[:ALPHA]` trigger's data and its one resolution path.
//!
//! - [`measure`]: after training, `train` predicts every calibration row
//!   of the validation split (the split [`bayesteer_bnn::train`] made, from
//!   the same seed) with each estimator the model kind has and records the
//!   signal the supervisor compares, `std` of the
//!   [`bayesteer_supervisor::TickMetrics`] the drive computes
//!   ([`crate::drive`]'s `tick_metrics`, the same function):
//!   the **population** std of the MC samples (BNN and dropout with `mc`,
//!   the ensemble's members), the propagated std for `moments`. The model
//!   file keeps it sorted ([`bayesteer_bnn::Calibration`] says why a sorted
//!   sample), with the samples per tick and the seed.
//! - [`resolve_trigger`]: turns `calibrated:ALPHA` into `std:T`, `T` the
//!   value the stored signal exceeds on a fraction ALPHA of the rows. Every
//!   pipeline (drive, eval, study, reproduce, Python) resolves through it;
//!   a DNN, a model file without a calibration, an estimator it was not
//!   calibrated for, or an MC sample count other than the calibration's are
//!   errors naming the problem.
//!
//! At most [`MAX_ROWS`] rows are used (evenly spaced in the split's own
//! shuffled order when it is larger): the tail a quantile at alpha 0.01
//! rests on is then 40 rows, and the BNN's 30 samples per row stay a few
//! seconds of a training run that takes minutes.

use anyhow::{Context, Result};
use bayesteer_bnn::{
    BnnError, Calibration, Estimator, EstimatorCalibration, Kind, Model, ModelMetadata, Prediction,
    TrainConfig,
};
use bayesteer_supervisor::Trigger;

use crate::drive::tick_metrics;

/// The most validation rows a calibration predicts.
pub const MAX_ROWS: usize = 4000;

/// Mixed into the training seed for the calibration's draws.
const SEED_MIX: u64 = 0xCA11_B8A7_E000_0001;

/// What the stored values are ([`Calibration::signal`]).
pub const SIGNAL: &str = "TickMetrics.std: population std of the MC samples (mc), propagated std \
                          (moments); the statistic the supervisor compares with std:T";

/// The estimators a model kind has a spread for (none for a DNN).
pub fn estimators(kind: Kind) -> &'static [Estimator] {
    match kind {
        Kind::Bnn => &[Estimator::Mc, Estimator::Moments],
        Kind::Dropout | Kind::Ensemble => &[Estimator::Mc],
        Kind::Dnn => &[],
    }
}

/// Samples asked of the predictor per tick for `samples` requested: the
/// ensemble's are its members, a DNN has one, moments draw none (the count
/// then only sizes the predictor).
pub fn samples_per_tick(model: &Model, samples: usize) -> usize {
    match model.kind() {
        Kind::Dnn => 1,
        Kind::Ensemble => model.members(),
        Kind::Bnn | Kind::Dropout => samples,
    }
}

/// The sample count a calibration records for `estimator` (0 for
/// moments, which draws none).
pub fn recorded_samples(model: &Model, estimator: Estimator, samples: usize) -> usize {
    match estimator {
        Estimator::Moments => 0,
        Estimator::Mc => samples_per_tick(model, samples),
    }
}

/// The seed of a calibration's draws for a training seed.
pub fn calibration_seed(train_seed: u64) -> u64 {
    train_seed ^ SEED_MIX
}

/// Measures the calibration of `model` on the rows `val_rows` of
/// `inputs[rows, n_inputs]` (raw scans, as the drive sees them) with
/// `samples` MC samples per tick and draws from `seed`; `None` for a DNN.
pub fn measure(
    model: &Model,
    inputs: &[f32],
    n_inputs: usize,
    val_rows: &[usize],
    samples: usize,
    seed: u64,
) -> Result<Option<Calibration>> {
    let kinds = estimators(model.kind());
    if kinds.is_empty() {
        return Ok(None);
    }
    if val_rows.is_empty() {
        anyhow::bail!("calibration: the validation split is empty");
    }
    let step = val_rows.len().div_ceil(MAX_ROWS).max(1);
    let rows: Vec<usize> = val_rows.iter().step_by(step).copied().collect();
    let n = samples_per_tick(model, samples);
    let mut entries = Vec::new();
    for &estimator in kinds {
        if estimator == Estimator::Mc && model.kind() != Kind::Ensemble {
            bayesteer_supervisor::check_sample_count(n)
                .context("calibration: MC samples per tick")?;
        }
        let mut p = model
            .predictor_with(seed, estimator)
            .with_context(|| format!("calibration: the `{estimator}` estimator"))?;
        p.reserve(1, n);
        let mut pred = Prediction::default();
        let mut values = Vec::with_capacity(rows.len());
        for &r in &rows {
            let x = inputs
                .get(r * n_inputs..(r + 1) * n_inputs)
                .with_context(|| format!("calibration: row {r} is outside the dataset"))?;
            p.predict_into(x, n, &mut pred)
                .with_context(|| format!("calibration: predicting row {r}"))?;
            values.push(tick_metrics(model.kind(), &pred)?.std);
        }
        entries.push(EstimatorCalibration::from_values(
            estimator,
            recorded_samples(model, estimator, samples),
            values,
        ));
    }
    Ok(Some(Calibration {
        signal: SIGNAL.to_string(),
        val_rows: val_rows.len(),
        seed,
        estimators: entries,
    }))
}

/// [`measure`] on the validation split `bayesteer_bnn::train` made under
/// `config` of `inputs[rows, n_inputs]`, with the draws of
/// [`calibration_seed`]: what a freshly trained model stores.
pub fn measure_on_validation(
    model: &Model,
    inputs: &[f32],
    n_inputs: usize,
    config: &TrainConfig,
    samples: usize,
) -> Result<Option<Calibration>> {
    let rows = inputs.len() / n_inputs.max(1);
    let val_rows = bayesteer_bnn::validation_rows(rows, config)?;
    measure(
        model,
        inputs,
        n_inputs,
        &val_rows,
        samples,
        calibration_seed(config.seed),
    )
}

/// `trigger` with every `calibrated:ALPHA` replaced by `std:T` from the
/// model's stored calibration for `estimator`, driven with `samples` MC
/// samples per tick, and every `risk:H:ALPHA` by `riskp:P` from its stored
/// failure predictor ([`crate::risk::resolve_risk`]), after a `prefer(A,B)`
/// has become A where the file holds what A reads (a predictor for its
/// `risk` and `spread` parts, a calibration for its `calibrated` ones) and
/// B elsewhere; `model_name` names the model in errors. A trigger without
/// such parts comes back unchanged (whatever the model).
pub fn resolve_trigger(
    trigger: &Trigger,
    model: &Model,
    meta: &ModelMetadata,
    model_name: &str,
    estimator: Estimator,
    samples: usize,
) -> std::result::Result<Trigger, BnnError> {
    // `prefer(A,B)`: A where the file holds what A reads
    let chosen = trigger.resolve_prefer(&|a| {
        (!a.is_risk() || meta.risk.is_some()) && (!a.is_calibrated() || meta.calibration.is_some())
    });
    let resolved = crate::risk::resolve_risk(&chosen, model, meta, model_name, estimator, samples)?;
    let trigger = &resolved;
    if !trigger.is_calibrated() {
        return Ok(trigger.clone());
    }
    let none = |reason: String| BnnError::NoCalibration {
        model: model_name.to_string(),
        estimator: estimator.to_string(),
        reason,
    };
    if model.kind() == Kind::Dnn {
        return Err(none(format!(
            "a DNN has no spread, so `{trigger}` has nothing to compare; drive it with the \
             trigger `never`"
        )));
    }
    let Some(cal) = &meta.calibration else {
        return Err(none(format!(
            "the file holds no calibration (written before `bayesteer train` stored one), so \
             `{trigger}` has no threshold; retrain the model with this version, or give a \
             threshold yourself (std:T)"
        )));
    };
    let Some(entry) = cal.get(estimator) else {
        let have: Vec<&str> = cal
            .estimators
            .iter()
            .map(|e| e.estimator.as_str())
            .collect();
        return Err(none(format!(
            "the file's calibration covers {}",
            have.join(", ")
        )));
    };
    let wanted = recorded_samples(model, estimator, samples);
    if entry.samples != wanted {
        return Err(BnnError::Calibration {
            estimator: estimator.to_string(),
            reason: format!(
                "{model_name} was calibrated with {} samples per tick, this drive uses {wanted}: \
                 the spread of another sample count has another distribution (drive with \
                 samples {}, or retrain with that calibration sample count)",
                entry.samples, entry.samples
            ),
        });
    }
    trigger.resolve_calibrated(&mut |alpha| entry.threshold(alpha))
}

//! The training loop: checks, seeded split, standardisation, minibatch Adam
//! on the objective of `elbo.rs`, validation each epoch, early stopping
//! with the best epoch's weights restored.
//!
//! Random streams (all `Xoshiro256PlusPlus` from the config seed, one per
//! purpose so changing one use does not shift the others): split, init,
//! shuffling, training weight noise, validation weight noise (re-seeded each
//! epoch: the same draws every epoch).

use rand::SeedableRng;
use rand::rngs::Xoshiro256PlusPlus;
use rand::seq::SliceRandom;

use crate::adam::{Adam, AdamParams};
use crate::config::TrainConfig;
use crate::dataset::{check_dataset, split};
use crate::elbo::{Engine, Objective};
use crate::error::{BnnError, Result};
use crate::history::{EpochStats, History, StopReason};
use crate::layout::{Kind, ParamLayout};
use crate::model::Model;
use crate::standardise::Standardiser;

const STREAM_SPLIT: u64 = 1;
const STREAM_INIT: u64 = 2;
const STREAM_SHUFFLE: u64 = 3;
const STREAM_NOISE: u64 = 4;
const STREAM_VAL: u64 = 5;

/// The RNG of one purpose, derived from the seed.
fn stream(seed: u64, id: u64) -> Xoshiro256PlusPlus {
    Xoshiro256PlusPlus::seed_from_u64(seed ^ id.wrapping_mul(0x9E37_79B9_7F4A_7C15))
}

/// Standardised copy of the given rows: `(x[rows, n_in], y[rows])`.
fn gather(
    inputs: &[f32],
    n_in: usize,
    targets: &[f32],
    rows: &[usize],
    s: &Standardiser,
) -> (Vec<f32>, Vec<f32>) {
    let mut x = vec![0.0f32; rows.len() * n_in];
    for (o, &r) in x.chunks_exact_mut(n_in).zip(rows) {
        s.apply(&inputs[r * n_in..(r + 1) * n_in], o);
    }
    (x, rows.iter().map(|&r| targets[r]).collect())
}

fn finite(epoch: usize, what: &'static str, v: f64) -> Result<f64> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(BnnError::Diverged {
            epoch,
            what,
            value: v,
        })
    }
}

/// Trains a `kind` network of `layer_sizes` (inputs first, 1 output last;
/// e.g. [`paper_layer_sizes`](crate::paper_layer_sizes)) on
/// `inputs[rows, n_inputs]` (row-major) and `targets[rows]`.
///
/// `on_epoch` sees every epoch's statistics and returns `false` to stop
/// (the best weights so far are kept). Returns the model with the best
/// validation epoch's weights and the loss history.
pub fn train(
    inputs: &[f32],
    n_inputs: usize,
    targets: &[f32],
    kind: Kind,
    layer_sizes: &[usize],
    config: &TrainConfig,
    on_epoch: &mut dyn FnMut(&EpochStats) -> bool,
) -> Result<(Model, History)> {
    config.validate()?;
    let layout = ParamLayout::new(kind, layer_sizes, config.learn_noise)?;
    if layer_sizes[0] != n_inputs {
        return Err(BnnError::LayerSizes {
            sizes: layer_sizes.to_vec(),
            reason: format!("the first size must be the number of inputs, {n_inputs}"),
        });
    }
    let rows = check_dataset(inputs, n_inputs, targets)?;
    let sp = split(
        rows,
        config.val_fraction,
        &mut stream(config.seed, STREAM_SPLIT),
    )?;
    let standardiser = Standardiser::fit(inputs, n_inputs, &sp.train);
    let (x_tr, y_tr) = gather(inputs, n_inputs, targets, &sp.train, &standardiser);
    let (x_va, y_va) = gather(inputs, n_inputs, targets, &sp.val, &standardiser);
    let (n_train, n_val) = (sp.train.len(), sp.val.len());

    let mut params: Vec<f32> = layout.init(
        &mut stream(config.seed, STREAM_INIT),
        config.posterior_std_init,
        config.noise_std,
    );
    let batch = config.batch_size.min(n_train);
    let mut engine = Engine::<f32>::new(layout.clone(), batch, config.threads);
    let mut adam = Adam::new(
        AdamParams {
            lr: config.learning_rate,
            ..Default::default()
        },
        layout.len,
    );
    let mut grad = vec![0.0f32; layout.len];
    let obj = Objective {
        prior_std: config.prior_std,
        noise_std: config.noise_std,
        mc_samples: if kind == Kind::Bnn {
            config.mc_samples
        } else {
            1
        },
        n_train,
        kl_weight: config.kl_weight,
    };
    let mut shuffle_rng = stream(config.seed, STREAM_SHUFFLE);
    let mut noise_rng = stream(config.seed, STREAM_NOISE);
    let mut order: Vec<usize> = (0..n_train).collect();
    let mut xb = vec![0.0f32; batch * n_inputs];
    let mut yb = vec![0.0f32; batch];

    let mut best = (f64::INFINITY, 0usize, params.clone());
    let mut epochs = Vec::new();
    let mut since_best = 0;
    let mut stop = StopReason::MaxEpochs;
    for epoch in 0..config.epochs {
        order.shuffle(&mut shuffle_rng);
        let (mut loss_acc, mut data_acc) = (0.0, 0.0);
        for ids in order.chunks(batch) {
            let rb = ids.len();
            for (i, &r) in ids.iter().enumerate() {
                xb[i * n_inputs..(i + 1) * n_inputs]
                    .copy_from_slice(&x_tr[r * n_inputs..(r + 1) * n_inputs]);
                yb[i] = y_tr[r];
            }
            let l = engine.loss_and_grad(&params, &xb, &yb, rb, &obj, &mut noise_rng, &mut grad);
            finite(epoch, "training loss", l.loss)?;
            // each minibatch's objective already carries rb / n_train of the KL
            let w = rb as f64 / n_train as f64;
            loss_acc += w * l.loss;
            data_acc += w * l.data;
            adam.step(&mut params, &grad);
        }
        let mut val_rng = stream(config.seed, STREAM_VAL);
        let v = engine.evaluate(
            &params,
            &x_va,
            &y_va,
            n_val,
            &obj,
            &mut val_rng,
            config.val_mc_samples,
        );
        finite(epoch, "validation loss", v.loss)?;
        let improved = v.loss < best.0;
        if improved {
            best.0 = v.loss;
            best.1 = epoch;
            best.2.copy_from_slice(&params);
            since_best = 0;
        } else {
            since_best += 1;
        }
        let noise_std = match (kind, layout.noise) {
            (Kind::Dnn, _) => 0.0,
            (Kind::Bnn, Some(i)) => (params[i] as f64).exp(),
            (Kind::Bnn, None) => config.noise_std,
        };
        let stats = EpochStats {
            epoch,
            train_loss: loss_acc,
            val_loss: v.loss,
            train_data_loss: data_acc,
            kl: v.kl,
            elbo: -(data_acc + v.kl / n_train as f64),
            noise_std,
            improved,
        };
        epochs.push(stats);
        if !on_epoch(&stats) {
            stop = StopReason::Callback;
            break;
        }
        if config.patience > 0 && since_best >= config.patience {
            stop = StopReason::EarlyStopping;
            break;
        }
    }
    let (best_val_loss, best_epoch, mut best_params) = best;
    let noise_std = match (kind, layout.noise) {
        (Kind::Dnn, _) => 0.0,
        (Kind::Bnn, Some(i)) => best_params[i].exp(),
        (Kind::Bnn, None) => config.noise_std as f32,
    };
    best_params.truncate(match kind {
        Kind::Bnn => 2 * layout.dense_len,
        Kind::Dnn => layout.dense_len,
    });
    let model = Model::from_parts(
        kind,
        layer_sizes,
        best_params,
        standardiser,
        config.prior_std as f32,
        noise_std,
    )?;
    let history = History {
        epochs,
        best_epoch,
        best_val_loss,
        stop,
        n_train,
        n_val,
    };
    Ok((model, history))
}

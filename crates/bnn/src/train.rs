//! The training loop: checks, seeded split, standardisation, the novelty
//! statistics of the training scans, minibatch Adam on the objective of
//! `elbo.rs`, validation each epoch, early stopping with the best epoch's
//! weights restored. A deep ensemble trains each member that way from its
//! own seed (and optionally its own bootstrap resample), on one split and
//! one standardisation, members in parallel.
//!
//! Random streams (all `Xoshiro256PlusPlus` from the config seed, one per
//! purpose so changing one use does not shift the others): split, init,
//! shuffling, training weight noise (and dropout masks), validation weight
//! noise (re-seeded each epoch: the same draws every epoch), the novelty
//! subsample; per ensemble member init, shuffling, noise and bootstrap come
//! from the member's seed ([`member_seed`]).
//!
//! A warm start ([`train_from`]) begins at a trained model's parameters
//! instead of the init stream, and keeps that model's standardisation so
//! the network it starts from computes the same function as the model did;
//! everything else (split, shuffling, noise, Adam from zero) is as above.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;

use rand::rngs::Xoshiro256PlusPlus;
use rand::seq::SliceRandom;
use rand::{RngExt, SeedableRng};

use crate::adam::{Adam, AdamParams};
use crate::config::TrainConfig;
use crate::dataset::{check_dataset, split};
use crate::dropout::Dropout;
use crate::elbo::{Engine, Objective};
use crate::error::{BnnError, Result};
use crate::history::{EpochStats, History, StopReason};
use crate::layout::{Kind, ParamLayout};
use crate::model::Model;
use crate::novelty::Novelty;
use crate::standardise::Standardiser;

const STREAM_SPLIT: u64 = 1;
const STREAM_INIT: u64 = 2;
const STREAM_SHUFFLE: u64 = 3;
const STREAM_NOISE: u64 = 4;
const STREAM_VAL: u64 = 5;
const STREAM_NOVELTY: u64 = 6;
const STREAM_BOOTSTRAP: u64 = 7;

/// The seed of ensemble member `m`: the config seed for member 0, a mix of
/// it and `m` for the others.
pub(crate) fn member_seed(seed: u64, m: usize) -> u64 {
    if m == 0 {
        seed
    } else {
        seed ^ (m as u64).wrapping_mul(0xD1B5_4A32_D192_ED03)
    }
}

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

/// The standardised splits one or more networks train on.
struct Prepared {
    n_in: usize,
    x_tr: Vec<f32>,
    y_tr: Vec<f32>,
    x_va: Vec<f32>,
    y_va: Vec<f32>,
}

/// One trained network: its best parameters (noise parameter removed),
/// history and noise std.
struct Fitted {
    params: Vec<f32>,
    history: History,
    noise_std: f32,
}

/// The rows of the validation split [`train`] makes of `rows` rows under
/// `config` (same seed, same rows), in the split's order: what a
/// calibration measured after training reads.
pub fn validation_rows(rows: usize, config: &TrainConfig) -> Result<Vec<usize>> {
    Ok(split(
        rows,
        config.val_fraction,
        &mut stream(config.seed, STREAM_SPLIT),
    )?
    .val)
}

/// Trains a `kind` network of `layer_sizes` (inputs first, 1 output last;
/// e.g. [`paper_layer_sizes`](crate::paper_layer_sizes)) on
/// `inputs[rows, n_inputs]` (row-major) and `targets[rows]`.
///
/// `on_epoch` sees every epoch's statistics and returns `false` to stop
/// (the best weights so far are kept). Returns the model with the best
/// validation epoch's weights and the loss history. For an ensemble,
/// `on_epoch` sees every member's epochs as they finish (members train
/// concurrently, so epochs of different members interleave) and the
/// history is member 0's with every member's in [`History::members`].
pub fn train(
    inputs: &[f32],
    n_inputs: usize,
    targets: &[f32],
    kind: Kind,
    layer_sizes: &[usize],
    config: &TrainConfig,
    on_epoch: &mut dyn FnMut(&EpochStats) -> bool,
) -> Result<(Model, History)> {
    train_impl(
        inputs,
        n_inputs,
        targets,
        kind,
        layer_sizes,
        config,
        None,
        on_epoch,
    )
}

/// Trains on `inputs[rows, n_inputs]` and `targets[rows]` like [`train`],
/// starting from `start`'s parameters (a warm start) instead of a fresh
/// init: the kind and the layer sizes are `start`'s, and so is the input
/// standardisation (refitting it would change the function the start
/// weights compute). A BNN starts from its means and posterior stds (and
/// its noise std when `config.learn_noise`), an ensemble's member `m` from
/// member `m` (so `config.members` must equal `start.members()`).
///
/// Errors: `start` has another number of inputs than `n_inputs`, or
/// another member count; every error of [`train`].
pub fn train_from(
    inputs: &[f32],
    n_inputs: usize,
    targets: &[f32],
    start: &Model,
    config: &TrainConfig,
    on_epoch: &mut dyn FnMut(&EpochStats) -> bool,
) -> Result<(Model, History)> {
    if start.n_inputs() != n_inputs {
        return Err(BnnError::WarmStart(format!(
            "the model takes {} inputs, the data have {n_inputs}",
            start.n_inputs()
        )));
    }
    if start.kind() == Kind::Ensemble && start.members() != config.members {
        return Err(BnnError::WarmStart(format!(
            "the model has {} ensemble members, the configuration asks for {} (`members`)",
            start.members(),
            config.members
        )));
    }
    let sizes = start.layer_sizes().to_vec();
    train_impl(
        inputs,
        n_inputs,
        targets,
        start.kind(),
        &sizes,
        config,
        Some(start),
        on_epoch,
    )
}

/// [`train`] and [`train_from`]: a fresh init when `start` is `None`.
#[allow(clippy::too_many_arguments)]
fn train_impl(
    inputs: &[f32],
    n_inputs: usize,
    targets: &[f32],
    kind: Kind,
    layer_sizes: &[usize],
    config: &TrainConfig,
    start: Option<&Model>,
    on_epoch: &mut dyn FnMut(&EpochStats) -> bool,
) -> Result<(Model, History)> {
    config.validate_for(kind)?;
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
    let standardiser = match start {
        Some(m) => m.standardiser.clone(),
        None => Standardiser::fit(inputs, n_inputs, &sp.train),
    };
    let (x_tr, y_tr) = gather(inputs, n_inputs, targets, &sp.train, &standardiser);
    let (x_va, y_va) = gather(inputs, n_inputs, targets, &sp.val, &standardiser);
    let novelty = Novelty::fit(
        &x_tr,
        n_inputs,
        config.novelty(),
        &mut stream(config.seed, STREAM_NOVELTY),
    );
    let data = Prepared {
        n_in: n_inputs,
        x_tr,
        y_tr,
        x_va,
        y_va,
    };
    let (members, dropout_rate) = match kind {
        Kind::Ensemble => (config.members, 0.0),
        Kind::Dropout => (1, Dropout::new(config.dropout_rate).rate() as f32),
        Kind::Bnn | Kind::Dnn => (1, 0.0),
    };
    // the start parameters of member m, in `layout` (noise parameter included)
    let start_params = |m: usize| -> Option<Vec<f32>> {
        start.map(|model| {
            let len = model.layout.len;
            let mut p = model.params[m * len..(m + 1) * len].to_vec();
            if layout.noise.is_some() {
                p.push(model.noise_std.max(f32::MIN_POSITIVE).ln());
            }
            p
        })
    };
    let (params, history, noise_std) = if kind == Kind::Ensemble {
        let starts: Vec<Option<Vec<f32>>> = (0..members).map(start_params).collect();
        let fitted = train_members(&layout, &data, config, &starts, on_epoch)?;
        let params: Vec<f32> = fitted.iter().flat_map(|f| f.params.clone()).collect();
        let mut history = fitted[0].history.clone();
        history.members = fitted.into_iter().map(|f| f.history).collect();
        (params, history, 0.0)
    } else {
        let f = fit(
            &layout,
            &data,
            config,
            config.seed,
            false,
            start_params(0).as_deref(),
            on_epoch,
        )?;
        (f.params, f.history, f.noise_std)
    };
    let mut model = Model::from_parts(
        kind,
        layer_sizes,
        params,
        members,
        dropout_rate,
        standardiser,
        config.prior_std as f32,
        noise_std,
    )?;
    model.novelty = Some(novelty);
    Ok((model, history))
}

/// Trains the ensemble's members, `workers` at a time (each single
/// threaded), relaying their epochs to `on_epoch` on this thread; member
/// `m` starts from `starts[m]` when given.
fn train_members(
    layout: &ParamLayout,
    data: &Prepared,
    config: &TrainConfig,
    starts: &[Option<Vec<f32>>],
    on_epoch: &mut dyn FnMut(&EpochStats) -> bool,
) -> Result<Vec<Fitted>> {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let workers = config.threads.max(cores.min(config.members)).max(1);
    let member_config = TrainConfig {
        threads: 1,
        ..config.clone()
    };
    let stop = AtomicBool::new(false);
    let (tx, rx) = mpsc::channel::<EpochStats>();
    let mut results: Vec<(usize, Result<Fitted>)> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..workers)
            .map(|w| {
                let (tx, stop, cfg) = (tx.clone(), &stop, &member_config);
                s.spawn(move || {
                    (w..cfg.members)
                        .step_by(workers)
                        .map(|m| {
                            let seed = member_seed(cfg.seed, m);
                            let mut relay = |e: &EpochStats| {
                                // the receiver outlives every sender
                                let _ = tx.send(*e);
                                !stop.load(Ordering::Relaxed)
                            };
                            let from = starts[m].as_deref();
                            let fitted =
                                fit(layout, data, cfg, seed, cfg.bootstrap, from, &mut relay);
                            (m, fitted)
                        })
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        drop(tx);
        for e in rx {
            if !on_epoch(&e) {
                stop.store(true, Ordering::Relaxed);
            }
        }
        handles
            .into_iter()
            .flat_map(|h| h.join().unwrap_or_else(|p| std::panic::resume_unwind(p)))
            .collect()
    });
    results.sort_by_key(|(m, _)| *m);
    results.into_iter().map(|(_, r)| r).collect()
}

/// Trains one network from `seed` (init, shuffling, noise; the bootstrap
/// resample of the training split when `bootstrap`), starting from `start`
/// (in `layout`) instead of the init stream when given.
#[allow(clippy::too_many_arguments)]
fn fit(
    layout: &ParamLayout,
    data: &Prepared,
    config: &TrainConfig,
    seed: u64,
    bootstrap: bool,
    start: Option<&[f32]>,
    on_epoch: &mut dyn FnMut(&EpochStats) -> bool,
) -> Result<Fitted> {
    let kind = layout.kind;
    let n_inputs = data.n_in;
    let (x_va, y_va) = (&data.x_va, &data.y_va);
    let resampled;
    let (x_tr, y_tr) = if bootstrap {
        let n = data.y_tr.len();
        let mut rng = stream(seed, STREAM_BOOTSTRAP);
        let rows: Vec<usize> = (0..n).map(|_| rng.random_range(0..n)).collect();
        resampled = (
            rows.iter()
                .flat_map(|&r| data.x_tr[r * n_inputs..(r + 1) * n_inputs].iter().copied())
                .collect::<Vec<f32>>(),
            rows.iter().map(|&r| data.y_tr[r]).collect::<Vec<f32>>(),
        );
        (&resampled.0, &resampled.1)
    } else {
        (&data.x_tr, &data.y_tr)
    };
    let (n_train, n_val) = (y_tr.len(), y_va.len());

    let mut params: Vec<f32> = match start {
        Some(p) => p.to_vec(),
        None => layout.init(
            &mut stream(seed, STREAM_INIT),
            config.posterior_std_init,
            config.noise_std,
        ),
    };
    debug_assert_eq!(params.len(), layout.len);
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
        mc_samples: if kind.is_bayesian() {
            config.mc_samples
        } else {
            1
        },
        n_train,
        kl_weight: config.kl_weight,
        dropout: (kind == Kind::Dropout).then(|| Dropout::new(config.dropout_rate)),
    };
    let mut shuffle_rng = stream(seed, STREAM_SHUFFLE);
    let mut noise_rng = stream(seed, STREAM_NOISE);
    let mut order: Vec<usize> = (0..n_train).collect();
    let mut xb = vec![0.0f32; batch * n_inputs];
    let mut yb = vec![0.0f32; batch];

    let mut best = (f64::INFINITY, 0usize, params.clone());
    let mut epochs = Vec::new();
    let mut since_best = 0;
    let mut stop = StopReason::MaxEpochs;
    let noise_of = |p: &[f32]| -> f64 {
        match (kind.is_bayesian(), layout.noise) {
            (false, _) => 0.0,
            (true, Some(i)) => (p[i] as f64).exp(),
            (true, None) => config.noise_std,
        }
    };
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
        let mut val_rng = stream(seed, STREAM_VAL);
        let v = engine.evaluate(
            &params,
            x_va,
            y_va,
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
        let stats = EpochStats {
            epoch,
            train_loss: loss_acc,
            val_loss: v.loss,
            train_data_loss: data_acc,
            kl: v.kl,
            elbo: -(data_acc + v.kl / n_train as f64),
            noise_std: noise_of(&params),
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
    let noise_std = match (kind.is_bayesian(), layout.noise) {
        (false, _) => 0.0,
        (true, Some(i)) => best_params[i].exp(),
        (true, None) => config.noise_std as f32,
    };
    best_params.truncate(if kind.is_bayesian() {
        2 * layout.dense_len
    } else {
        layout.dense_len
    });
    let history = History {
        epochs,
        best_epoch,
        best_val_loss,
        stop,
        n_train,
        n_val,
        members: Vec::new(),
    };
    Ok(Fitted {
        params: best_params,
        history,
        noise_std,
    })
}

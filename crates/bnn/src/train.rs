//! Training: checks, seeded split, standardisation, the novelty
//! statistics of the training scans, then one fit per network (`fit.rs`:
//! minibatch Adam on the objective of `elbo.rs`, validation each epoch,
//! early stopping with the best epoch's weights restored, checkpoints). A deep ensemble trains each member that way from its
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
//! instead of the init stream. The inputs are standardised on the data
//! being trained on, as for a fresh start, and the start network's first
//! layer absorbs the change ([`Model::restandardised`]) so it computes the
//! same function as the model did; everything else (split, shuffling,
//! noise, Adam from zero) is as above.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;

use rand::SeedableRng;
use rand::rngs::Xoshiro256PlusPlus;

use crate::checkpoint::Checkpointing;
use crate::config::TrainConfig;
use crate::dataset::{check_dataset, split};
use crate::dropout::Dropout;
use crate::error::{BnnError, Result};
use crate::fit::{Fitted, Prepared, fit};
use crate::history::{EpochStats, History};
use crate::layout::{Kind, ParamLayout};
use crate::model::Model;
use crate::novelty::Novelty;
use crate::standardise::Standardiser;

pub(crate) const STREAM_SPLIT: u64 = 1;
pub(crate) const STREAM_INIT: u64 = 2;
pub(crate) const STREAM_SHUFFLE: u64 = 3;
pub(crate) const STREAM_NOISE: u64 = 4;
pub(crate) const STREAM_VAL: u64 = 5;
pub(crate) const STREAM_NOVELTY: u64 = 6;
pub(crate) const STREAM_BOOTSTRAP: u64 = 7;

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
pub(crate) fn stream(seed: u64, id: u64) -> Xoshiro256PlusPlus {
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
        None,
        on_epoch,
    )
}

/// Trains on `inputs[rows, n_inputs]` and `targets[rows]` like [`train`],
/// starting from `start`'s parameters (a warm start) instead of a fresh
/// init: the kind and the layer sizes are `start`'s. The input
/// standardisation is fitted on this data's training split, as [`train`]
/// does, and the start network is re-expressed on it
/// ([`Model::restandardised`]: the same function of the raw inputs), so a
/// DAgger aggregate whose scans differ from the first round's is trained
/// on well-scaled inputs from the start model's function. A BNN starts from its means and posterior stds (and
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
    check_start(start, n_inputs, config)?;
    let sizes = start.layer_sizes().to_vec();
    train_impl(
        inputs,
        n_inputs,
        targets,
        start.kind(),
        &sizes,
        config,
        Some(start),
        None,
        on_epoch,
    )
}

/// Trains like [`train`] (or like [`train_from`] when `start` is given,
/// which must then be of `kind` and `layer_sizes`), saving every network's
/// state after each epoch under `checkpoint.dir` and, with
/// `checkpoint.resume`, continuing from the states found there: a run
/// killed after any epoch and resumed gives the same model and history
/// bytes as one never stopped (its `on_epoch` sees only the epochs it
/// runs). The caller removes the folder once the model is saved.
///
/// Errors: a checkpoint written by a run on other data or settings, or
/// damaged ([`BnnError::Checkpoint`]); a folder that cannot be written;
/// every error of [`train`] and [`train_from`].
#[allow(clippy::too_many_arguments)]
pub fn train_checkpointed(
    inputs: &[f32],
    n_inputs: usize,
    targets: &[f32],
    kind: Kind,
    layer_sizes: &[usize],
    config: &TrainConfig,
    start: Option<&Model>,
    checkpoint: &Checkpointing,
    on_epoch: &mut dyn FnMut(&EpochStats) -> bool,
) -> Result<(Model, History)> {
    if let Some(m) = start {
        check_start(m, n_inputs, config)?;
        if m.kind() != kind || m.layer_sizes() != layer_sizes {
            return Err(BnnError::WarmStart(format!(
                "the model is a {} of layer sizes {:?}, the run trains a {kind} of {layer_sizes:?}",
                m.kind(),
                m.layer_sizes()
            )));
        }
    }
    train_impl(
        inputs,
        n_inputs,
        targets,
        kind,
        layer_sizes,
        config,
        start,
        Some(checkpoint),
        on_epoch,
    )
}

/// A warm start's model fits `n_inputs` inputs and `config`'s member count.
fn check_start(start: &Model, n_inputs: usize, config: &TrainConfig) -> Result<()> {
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
    Ok(())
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
    checkpoint: Option<&Checkpointing>,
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
    let standardiser = Standardiser::fit(inputs, n_inputs, &sp.train);
    // a warm start's network re-expressed on this data's standardisation
    let start = start.map(|m| m.restandardised(&standardiser)).transpose()?;
    let start = start.as_ref();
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
        let fitted = train_members(&layout, &data, config, &starts, checkpoint, on_epoch)?;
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
            checkpoint,
            0,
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
    checkpoint: Option<&Checkpointing>,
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
                            let fitted = fit(
                                layout,
                                data,
                                cfg,
                                seed,
                                cfg.bootstrap,
                                from,
                                checkpoint,
                                m,
                                &mut relay,
                            );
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

//! One network's training loop: minibatch Adam on the objective of
//! `elbo.rs` over the shuffled training rows, validation each epoch, early
//! stopping with the best epoch's weights kept, and, when asked, a
//! checkpoint of the loop's whole state after every epoch (`checkpoint.rs`)
//! to resume from. `train.rs` prepares the data and runs one fit per
//! network.

use rand::RngExt;
use rand::seq::SliceRandom;

use crate::adam::{Adam, AdamParams};
use crate::checkpoint::{Checkpointing, FitState, Fnv};
use crate::config::TrainConfig;
use crate::dropout::Dropout;
use crate::elbo::{Engine, Objective};
use crate::error::{BnnError, Result};
use crate::history::{EpochStats, History, StopReason};
use crate::layout::{Kind, ParamLayout};
use crate::train::{
    STREAM_BOOTSTRAP, STREAM_INIT, STREAM_NOISE, STREAM_SHUFFLE, STREAM_VAL, stream,
};

/// The standardised splits one or more networks train on.
pub(crate) struct Prepared {
    pub n_in: usize,
    pub x_tr: Vec<f32>,
    pub y_tr: Vec<f32>,
    pub x_va: Vec<f32>,
    pub y_va: Vec<f32>,
}

/// One trained network: its best parameters (noise parameter removed),
/// history and noise std.
pub(crate) struct Fitted {
    pub params: Vec<f32>,
    pub history: History,
    pub noise_std: f32,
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

/// The fingerprint of one network's training run (see `checkpoint.rs`).
#[allow(clippy::too_many_arguments)]
fn run_fingerprint(
    layout: &ParamLayout,
    config: &TrainConfig,
    seed: u64,
    bootstrap: bool,
    start: Option<&[f32]>,
    data: &Prepared,
    x_tr: &[f32],
    y_tr: &[f32],
) -> String {
    // the thread count does not change the result
    let settings = serde_json::to_string(&TrainConfig {
        threads: 0,
        ..config.clone()
    })
    .unwrap_or_default();
    Fnv::new()
        .bytes(layout.kind.as_str().as_bytes())
        .bytes(format!("{:?}", layout.sizes).as_bytes())
        .bytes(settings.as_bytes())
        .bytes(&seed.to_le_bytes())
        .bytes(&[bootstrap as u8])
        .floats(x_tr)
        .floats(y_tr)
        .floats(&data.x_va)
        .floats(&data.y_va)
        .floats(start.unwrap_or(&[]))
        .hex()
}

/// Trains one network from `seed` (init, shuffling, noise; the bootstrap
/// resample of the training split when `bootstrap`), starting from `start`
/// (in `layout`) instead of the init stream when given; with `checkpoint`,
/// saves its state after every epoch to network `member`'s file and, when
/// resuming, continues from the state found there.
#[allow(clippy::too_many_arguments)]
pub(crate) fn fit(
    layout: &ParamLayout,
    data: &Prepared,
    config: &TrainConfig,
    seed: u64,
    bootstrap: bool,
    start: Option<&[f32]>,
    checkpoint: Option<&Checkpointing>,
    member: usize,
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

    let params: Vec<f32> = match start {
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
    let adam_params = AdamParams {
        lr: config.learning_rate,
        ..Default::default()
    };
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
    let ckpt = checkpoint.map(|c| {
        let fingerprint = run_fingerprint(layout, config, seed, bootstrap, start, data, x_tr, y_tr);
        (c.file(member), fingerprint)
    });
    let resumed = match (&ckpt, checkpoint) {
        (Some((path, fp)), Some(c)) if c.resume => {
            crate::checkpoint::load(path, fp, layout.len, n_train)?
        }
        _ => None,
    };
    let mut st = resumed.unwrap_or_else(|| FitState {
        next_epoch: 0,
        adam_m: vec![0.0; layout.len],
        adam_v: vec![0.0; layout.len],
        adam_t: 0,
        shuffle_rng: stream(seed, STREAM_SHUFFLE),
        noise_rng: stream(seed, STREAM_NOISE),
        order: (0..n_train).collect(),
        best_loss: f64::INFINITY,
        best_epoch: 0,
        best_params: params.clone(),
        since_best: 0,
        epochs: Vec::new(),
        stop: None,
        params,
    });
    let mut adam = Adam::resume(
        adam_params,
        std::mem::take(&mut st.adam_m),
        std::mem::take(&mut st.adam_v),
        st.adam_t,
    );
    let mut xb = vec![0.0f32; batch * n_inputs];
    let mut yb = vec![0.0f32; batch];
    let noise_of = |p: &[f32]| -> f64 {
        match (kind.is_bayesian(), layout.noise) {
            (false, _) => 0.0,
            (true, Some(i)) => (p[i] as f64).exp(),
            (true, None) => config.noise_std,
        }
    };
    let start_epoch = if st.stop.is_some() {
        config.epochs
    } else {
        st.next_epoch
    };
    for epoch in start_epoch..config.epochs {
        st.order.shuffle(&mut st.shuffle_rng);
        let (mut loss_acc, mut data_acc) = (0.0, 0.0);
        for ids in st.order.chunks(batch) {
            let rb = ids.len();
            for (i, &r) in ids.iter().enumerate() {
                xb[i * n_inputs..(i + 1) * n_inputs]
                    .copy_from_slice(&x_tr[r * n_inputs..(r + 1) * n_inputs]);
                yb[i] = y_tr[r];
            }
            let l =
                engine.loss_and_grad(&st.params, &xb, &yb, rb, &obj, &mut st.noise_rng, &mut grad);
            finite(epoch, "training loss", l.loss)?;
            // each minibatch's objective already carries rb / n_train of the KL
            let w = rb as f64 / n_train as f64;
            loss_acc += w * l.loss;
            data_acc += w * l.data;
            adam.step(&mut st.params, &grad);
        }
        let mut val_rng = stream(seed, STREAM_VAL);
        let v = engine.evaluate(
            &st.params,
            x_va,
            y_va,
            n_val,
            &obj,
            &mut val_rng,
            config.val_mc_samples,
        );
        finite(epoch, "validation loss", v.loss)?;
        let improved = v.loss < st.best_loss;
        if improved {
            st.best_loss = v.loss;
            st.best_epoch = epoch;
            st.best_params.copy_from_slice(&st.params);
            st.since_best = 0;
        } else {
            st.since_best += 1;
        }
        let stats = EpochStats {
            epoch,
            train_loss: loss_acc,
            val_loss: v.loss,
            train_data_loss: data_acc,
            kl: v.kl,
            elbo: -(data_acc + v.kl / n_train as f64),
            noise_std: noise_of(&st.params),
            improved,
        };
        st.epochs.push(stats);
        st.next_epoch = epoch + 1;
        let go_on = on_epoch(&stats);
        if !go_on {
            st.stop = Some(StopReason::Callback);
        } else if config.patience > 0 && st.since_best >= config.patience {
            st.stop = Some(StopReason::EarlyStopping);
        } else if st.next_epoch == config.epochs {
            st.stop = Some(StopReason::MaxEpochs);
        }
        if let Some((path, fp)) = &ckpt {
            (st.adam_m, st.adam_v, st.adam_t) = adam.moments();
            crate::checkpoint::save(path, fp, &st)?;
        }
        if st.stop.is_some() {
            break;
        }
    }
    let stop = st.stop.unwrap_or(StopReason::MaxEpochs);
    let epochs = st.epochs;
    let best = (st.best_loss, st.best_epoch, st.best_params);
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

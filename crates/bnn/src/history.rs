//! What training reports: one [`EpochStats`] per epoch, and the
//! [`History`] of a whole run.

use serde::{Deserialize, Serialize};

/// Losses of one epoch. For the BNN the losses are the negative ELBO per
/// training row (`nll + kl / n_train`); for the DNN the mean squared error.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct EpochStats {
    /// Epoch index, 0-based.
    pub epoch: usize,
    /// Training loss, averaged over the epoch's minibatches weighted by size.
    pub train_loss: f64,
    /// Validation loss (same definition, on the validation split).
    pub val_loss: f64,
    /// BNN: mean expected negative log-likelihood per training row (nats);
    /// DNN: the training MSE.
    pub train_data_loss: f64,
    /// BNN: KL of the posterior from the prior at the end of the epoch
    /// (nats, summed over all weights); DNN: 0.
    pub kl: f64,
    /// BNN: ELBO per training row, `-(train_data_loss + kl / n_train)`
    /// (nats); DNN: `-train_loss`.
    pub elbo: f64,
    /// Observation noise std at the end of the epoch (target units; DNN: 0).
    pub noise_std: f64,
    /// Whether this epoch set a new best validation loss.
    pub improved: bool,
}

/// Why training ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StopReason {
    /// All configured epochs ran.
    MaxEpochs,
    /// `patience` epochs without improvement.
    EarlyStopping,
    /// The `on_epoch` callback returned `false`.
    Callback,
}

/// The record of one training run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct History {
    /// Per-epoch statistics, in order.
    pub epochs: Vec<EpochStats>,
    /// Epoch whose weights the model holds (best validation loss).
    pub best_epoch: usize,
    /// Its validation loss.
    pub best_val_loss: f64,
    /// Why training ended.
    pub stop: StopReason,
    /// Rows in the training split.
    pub n_train: usize,
    /// Rows in the validation split.
    pub n_val: usize,
    /// An ensemble's per-member histories (member 0 first; the fields above
    /// are member 0's). Empty for a single network.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub members: Vec<History>,
}

impl History {
    /// Number of epochs that ran.
    pub fn epochs_run(&self) -> usize {
        self.epochs.len()
    }

    /// The history as CSV: a header line, then one line per epoch.
    pub fn to_csv(&self) -> String {
        let mut s =
            String::from("epoch,train_loss,val_loss,train_data_loss,kl,elbo,noise_std,improved\n");
        for e in &self.epochs {
            s.push_str(&format!(
                "{},{},{},{},{},{},{},{}\n",
                e.epoch,
                e.train_loss,
                e.val_loss,
                e.train_data_loss,
                e.kl,
                e.elbo,
                e.noise_std,
                e.improved
            ));
        }
        s
    }
}

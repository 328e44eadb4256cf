//! The training configuration: a typed serde struct (unknown fields are an
//! error) whose `Default` is the paper-like setting.

use serde::{Deserialize, Serialize};

use crate::error::{BnnError, Result};
use crate::layout::Kind;
use crate::novelty::NoveltyParams;

/// How a model is trained. Every field has a default, so a TOML table may
/// name only what it changes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TrainConfig {
    /// Maximum number of epochs (passes over the training split).
    pub epochs: usize,
    /// Early stopping: stop after this many epochs without a new best
    /// validation loss (0 = never stop early). The best epoch's weights are
    /// restored either way.
    pub patience: usize,
    /// Minibatch size (rows).
    pub batch_size: usize,
    /// Adam step size.
    pub learning_rate: f64,
    /// Std of the N(0, prior_std^2) prior on every weight and bias (BNN).
    pub prior_std: f64,
    /// Weight of the KL term in the ELBO, a fraction of the full ELBO's
    /// (1: the ELBO; below 1 a "tempered" posterior, closer to the data).
    pub kl_weight: f64,
    /// Initial posterior std softplus(rho) of every weight and bias (BNN).
    /// Not too small, or the predictive spread never grows off the data.
    pub posterior_std_init: f64,
    /// Monte Carlo weight draws per step, L (BNN).
    pub mc_samples: usize,
    /// Weight draws for the validation loss each epoch (BNN; the same
    /// draws every epoch, so epochs compare fairly).
    pub val_mc_samples: usize,
    /// Observation noise std of the Gaussian likelihood (target units,
    /// steering command in [-1, 1]): fixed, or the initial value if learned.
    pub noise_std: f64,
    /// Learn the observation noise (as ln std) instead of keeping it fixed.
    pub learn_noise: bool,
    /// Fraction of the rows held out for validation (the rest trains).
    pub val_fraction: f64,
    /// Seed of every random draw (split, init, shuffling, weight noise).
    pub seed: u64,
    /// Worker threads per step; results are identical for any count. An
    /// ensemble trains its members concurrently instead, on
    /// `max(threads, min(cores, members))` threads, one member each.
    pub threads: usize,
    /// Probability of dropping a hidden unit (kind `dropout`: in training
    /// and at prediction, where each MC sample draws its own masks).
    pub dropout_rate: f64,
    /// Networks of a deep ensemble (kind `ensemble`), each from its own
    /// seed.
    pub members: usize,
    /// Train each ensemble member on a bootstrap resample of the training
    /// split (rows drawn with replacement) rather than on the split itself.
    pub bootstrap: bool,
    /// Training rows kept in the model file for the k-NN novelty distance.
    pub novelty_subsample: usize,
    /// Neighbours the k-NN novelty distance averages (1: exactly 0 on a
    /// kept training scan).
    pub novelty_k: usize,
}

impl Default for TrainConfig {
    fn default() -> Self {
        TrainConfig {
            epochs: 500,
            patience: 20,
            batch_size: 256,
            learning_rate: 1e-3,
            prior_std: 1.0,
            kl_weight: 1.0,
            posterior_std_init: 0.05,
            mc_samples: 1,
            val_mc_samples: 4,
            noise_std: 0.1,
            learn_noise: true,
            val_fraction: 0.1,
            seed: 0,
            threads: 1,
            dropout_rate: 0.1,
            members: 5,
            bootstrap: false,
            novelty_subsample: 1000,
            novelty_k: 1,
        }
    }
}

fn bad<T>(field: &'static str, value: impl ToString, reason: &'static str) -> Result<T> {
    Err(BnnError::Config {
        field,
        value: value.to_string(),
        reason,
    })
}

fn positive(field: &'static str, v: f64) -> Result<()> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        bad(field, v, "must be finite and > 0")
    }
}

impl TrainConfig {
    /// Checks every value's range.
    pub fn validate(&self) -> Result<()> {
        if self.epochs == 0 {
            return bad("epochs", self.epochs, "must be at least 1");
        }
        if self.batch_size == 0 {
            return bad("batch_size", self.batch_size, "must be at least 1");
        }
        if self.mc_samples == 0 {
            return bad("mc_samples", self.mc_samples, "must be at least 1");
        }
        if self.val_mc_samples == 0 {
            return bad("val_mc_samples", self.val_mc_samples, "must be at least 1");
        }
        if self.threads == 0 {
            return bad("threads", self.threads, "must be at least 1");
        }
        if !(self.dropout_rate >= 0.0 && self.dropout_rate < 1.0) {
            return bad(
                "dropout_rate",
                self.dropout_rate,
                "must be in [0, 1): the probability of dropping a unit",
            );
        }
        if self.members == 0 {
            return bad("members", self.members, "must be at least 1");
        }
        if self.novelty_subsample == 0 {
            return bad(
                "novelty_subsample",
                self.novelty_subsample,
                "must be at least 1",
            );
        }
        if self.novelty_k == 0 || self.novelty_k > self.novelty_subsample {
            return bad(
                "novelty_k",
                self.novelty_k,
                "must be between 1 and novelty_subsample",
            );
        }
        positive("learning_rate", self.learning_rate)?;
        positive("prior_std", self.prior_std)?;
        positive("posterior_std_init", self.posterior_std_init)?;
        positive("kl_weight", self.kl_weight)?;
        positive("noise_std", self.noise_std)?;
        if !(self.val_fraction > 0.0 && self.val_fraction < 1.0) {
            return bad(
                "val_fraction",
                self.val_fraction,
                "must be strictly between 0 and 1",
            );
        }
        Ok(())
    }

    /// [`TrainConfig::validate`] plus what `kind` needs: a dropout network
    /// drops something, an ensemble has two members or more.
    pub fn validate_for(&self, kind: Kind) -> Result<()> {
        self.validate()?;
        if kind == Kind::Dropout && self.dropout_rate <= 0.0 {
            return bad(
                "dropout_rate",
                self.dropout_rate,
                "must be > 0 for a dropout network (0 is a plain DNN)",
            );
        }
        if kind == Kind::Ensemble && self.members < 2 {
            return bad(
                "members",
                self.members,
                "an ensemble needs at least 2 members to disagree",
            );
        }
        Ok(())
    }

    /// The novelty fit's parameters.
    pub(crate) fn novelty(&self) -> NoveltyParams {
        NoveltyParams {
            subsample: self.novelty_subsample,
            k: self.novelty_k,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid_and_bad_values_name_the_field() {
        TrainConfig::default().validate().unwrap();
        let c = TrainConfig {
            learning_rate: f64::NAN,
            ..Default::default()
        };
        let e = c.validate().unwrap_err().to_string();
        assert!(e.contains("learning_rate"), "{e}");
        let c = TrainConfig {
            val_fraction: 1.0,
            ..Default::default()
        };
        assert!(
            c.validate()
                .unwrap_err()
                .to_string()
                .contains("val_fraction")
        );
        let c = TrainConfig {
            batch_size: 0,
            ..Default::default()
        };
        assert!(c.validate().unwrap_err().to_string().contains("batch_size"));
        let c = TrainConfig {
            dropout_rate: 0.0,
            ..Default::default()
        };
        c.validate_for(Kind::Dnn).unwrap();
        let e = c.validate_for(Kind::Dropout).unwrap_err().to_string();
        assert!(e.contains("dropout_rate"), "{e}");
        let c = TrainConfig {
            members: 1,
            ..Default::default()
        };
        let e = c.validate_for(Kind::Ensemble).unwrap_err().to_string();
        assert!(e.contains("members"), "{e}");
    }

    #[test]
    fn unknown_fields_are_rejected_and_partial_json_fills_defaults() {
        let c: TrainConfig = serde_json::from_str(r#"{"epochs": 3}"#).unwrap();
        assert_eq!(c.epochs, 3);
        assert_eq!(c.batch_size, 256);
        assert!(serde_json::from_str::<TrainConfig>(r#"{"epoch": 3}"#).is_err());
    }
}

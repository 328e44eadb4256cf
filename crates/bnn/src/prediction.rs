//! The estimator interface: what every model predicts for one scan, the
//! same type whatever the estimator, so every trigger of the supervisor
//! works with every estimator.
//!
//! | model, estimator | `mean`, `std` | `samples` | signals |
//! |---|---|---|---|
//! | BNN, `mc` | of n MC samples of the output | the n samples | mutual information |
//! | BNN, `moments` | propagated analytically, one pass | none | mutual information |
//! | dropout, `mc` | of n MC-dropout samples | the n samples | |
//! | ensemble, `mc` | of the M members' outputs | the M outputs | disagreement |
//! | DNN, `mc` | the output, std 0 | n copies | |
//!
//! plus, for any model whose file holds novelty statistics and a
//! predictor asked for them, the input-novelty score.

use serde::{Deserialize, Serialize};

use crate::error::{BnnError, Result};
use crate::novelty::NoveltyScore;

/// How a predictor estimates the spread of a model's output.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Estimator {
    /// Monte Carlo: the BNN's weight samples, dropout's masks, the
    /// ensemble's members (the DNN's one output).
    #[default]
    Mc,
    /// The BNN's mean and variance propagated through the layers in one
    /// deterministic pass (Gaussian moments of the ReLU), no samples.
    Moments,
}

impl Estimator {
    /// Every estimator.
    pub const ALL: [Estimator; 2] = [Estimator::Mc, Estimator::Moments];

    /// `"mc"` or `"moments"`.
    pub fn as_str(self) -> &'static str {
        match self {
            Estimator::Mc => "mc",
            Estimator::Moments => "moments",
        }
    }
}

impl std::fmt::Display for Estimator {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

impl std::str::FromStr for Estimator {
    type Err = BnnError;

    fn from_str(s: &str) -> Result<Estimator> {
        Estimator::ALL
            .into_iter()
            .find(|e| e.as_str() == s)
            .ok_or_else(|| {
                BnnError::PredictInput(format!(
                    "unknown estimator `{s}`; expected `mc` or `moments`"
                ))
            })
    }
}

/// The signals an estimator gives beyond mean and std (`None` where it
/// does not apply).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Signals {
    /// Ensemble: the population std of the members' outputs (the spread of
    /// M point predictions, the "disagreement" of EnsembleDAgger).
    pub disagreement: Option<f32>,
    /// BNN: the mutual information between the output and the weights
    /// under a Gaussian predictive, `0.5 ln(1 + std^2 / noise_std^2)`
    /// (nats): the epistemic share of the predictive entropy.
    pub mutual_information: Option<f32>,
    /// The input novelty of the scan (when asked for and stored).
    pub novelty: Option<NoveltyScore>,
}

/// The prediction for one input.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Prediction {
    /// Mean of the output (target units: steering command).
    pub mean: f32,
    /// Standard deviation of the output: of the samples (n - 1
    /// denominator; 0 for n = 1 and for the DNN), or the propagated one.
    pub std: f32,
    /// The samples of the network output (DNN: n copies of the output;
    /// ensemble: one per member; moments: none).
    pub samples: Vec<f32>,
    /// The estimator's other signals.
    pub signals: Signals,
}

impl Prediction {
    /// Fills `mean` and `std` from `samples`.
    pub(crate) fn summarise(&mut self) {
        let n = self.samples.len();
        let mean = self.samples.iter().map(|&v| v as f64).sum::<f64>() / n.max(1) as f64;
        let var = if n > 1 {
            self.samples
                .iter()
                .map(|&v| (v as f64 - mean).powi(2))
                .sum::<f64>()
                / (n - 1) as f64
        } else {
            0.0
        };
        self.mean = mean as f32;
        self.std = var.sqrt() as f32;
    }

    /// Population std of the samples (the ensemble's disagreement).
    pub(crate) fn population_std(&self) -> f32 {
        let n = self.samples.len().max(1) as f64;
        let m = self.mean as f64;
        (self
            .samples
            .iter()
            .map(|&v| (v as f64 - m).powi(2))
            .sum::<f64>()
            / n)
            .sqrt() as f32
    }
}

/// `0.5 ln(1 + std^2 / noise^2)`, or `None` without observation noise.
pub(crate) fn mutual_information(std: f32, noise_std: f32) -> Option<f32> {
    (noise_std > 0.0).then(|| {
        let r = (std as f64 / noise_std as f64).powi(2);
        (0.5 * r.ln_1p()) as f32
    })
}

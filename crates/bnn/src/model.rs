//! A trained model: kind, shape, parameters (f32), input standardisation,
//! prior, observation noise, the ensemble's member count, the dropout rate
//! and the input-novelty statistics. Prediction lives in `predict.rs`,
//! files in `model_file.rs`.

use crate::error::Result;
use crate::layout::{Kind, ParamLayout};
use crate::novelty::Novelty;
use crate::standardise::Standardiser;

/// A trained BNN, DNN, dropout network or deep ensemble.
#[derive(Clone, Debug, PartialEq)]
pub struct Model {
    /// One network's layout, without a noise parameter (the noise std is a
    /// field).
    pub(crate) layout: ParamLayout,
    /// BNN: `[mu | rho]` in the dense layout; DNN and dropout: the dense
    /// layout; ensemble: `members` dense layouts, member after member.
    pub(crate) params: Vec<f32>,
    /// Networks in the model (1 unless an ensemble).
    pub(crate) members: usize,
    /// Probability of dropping a hidden unit (dropout kind; 0 otherwise).
    pub(crate) dropout_rate: f32,
    pub(crate) standardiser: Standardiser,
    pub(crate) prior_std: f32,
    pub(crate) noise_std: f32,
    /// Statistics of the training scans for the novelty score.
    pub(crate) novelty: Option<Novelty>,
}

impl Model {
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn from_parts(
        kind: Kind,
        sizes: &[usize],
        params: Vec<f32>,
        members: usize,
        dropout_rate: f32,
        standardiser: Standardiser,
        prior_std: f32,
        noise_std: f32,
    ) -> Result<Self> {
        let layout = ParamLayout::new(kind, sizes, false)?;
        debug_assert_eq!(params.len(), members * layout.len);
        Ok(Model {
            layout,
            params,
            members,
            dropout_rate,
            standardiser,
            prior_std,
            noise_std,
            novelty: None,
        })
    }

    /// BNN, DNN, dropout or ensemble.
    pub fn kind(&self) -> Kind {
        self.layout.kind
    }

    /// Layer sizes, inputs first, output (1) last (of every member).
    pub fn layer_sizes(&self) -> &[usize] {
        &self.layout.sizes
    }

    /// Number of inputs per row.
    pub fn n_inputs(&self) -> usize {
        self.layout.sizes[0]
    }

    /// Networks in the model: the ensemble's members, 1 for the others.
    pub fn members(&self) -> usize {
        self.members
    }

    /// Probability of dropping a hidden unit in training and in MC dropout
    /// (dropout kind; 0 for the others).
    pub fn dropout_rate(&self) -> f32 {
        self.dropout_rate
    }

    /// The input standardisation (training-split statistics).
    pub fn standardiser(&self) -> &Standardiser {
        &self.standardiser
    }

    /// The statistics of the training scans behind [`Model::novelty`]
    /// (absent in files written before they existed).
    pub fn novelty_stats(&self) -> Option<&Novelty> {
        self.novelty.as_ref()
    }

    /// Prior std of every weight (BNN; the other kinds keep the configured
    /// value for the record).
    pub fn prior_std(&self) -> f32 {
        self.prior_std
    }

    /// Observation noise std of the likelihood (target units; 0 for the
    /// kinds trained on MSE).
    pub fn noise_std(&self) -> f32 {
        self.noise_std
    }

    /// Number of trainable parameters (BNN: means and rhos; ensemble: all
    /// members').
    pub fn parameter_count(&self) -> usize {
        self.params.len()
    }

    /// Ensemble member `m` as a DNN of its own (same standardisation and
    /// novelty statistics); `None` for another kind or `m >= members`.
    pub fn member(&self, m: usize) -> Option<Model> {
        if self.kind() != Kind::Ensemble || m >= self.members {
            return None;
        }
        let len = self.layout.len;
        let mut member = Model::from_parts(
            Kind::Dnn,
            &self.layout.sizes,
            self.params[m * len..(m + 1) * len].to_vec(),
            1,
            0.0,
            self.standardiser.clone(),
            self.prior_std,
            0.0,
        )
        .ok()?;
        member.novelty = self.novelty.clone();
        Some(member)
    }
}

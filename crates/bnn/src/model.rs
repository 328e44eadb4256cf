//! A trained network: kind, shape, parameters (f32), input standardisation,
//! prior and observation noise. Prediction lives in `predict.rs`, files in
//! `model_file.rs`.

use crate::error::Result;
use crate::layout::{Kind, ParamLayout};
use crate::standardise::Standardiser;

/// A trained BNN or DNN.
#[derive(Clone, Debug, PartialEq)]
pub struct Model {
    /// Layout without a noise parameter (the noise std is a field).
    pub(crate) layout: ParamLayout,
    /// BNN: `[mu | rho]` in the dense layout; DNN: the dense layout.
    pub(crate) params: Vec<f32>,
    pub(crate) standardiser: Standardiser,
    pub(crate) prior_std: f32,
    pub(crate) noise_std: f32,
}

impl Model {
    pub(crate) fn from_parts(
        kind: Kind,
        sizes: &[usize],
        params: Vec<f32>,
        standardiser: Standardiser,
        prior_std: f32,
        noise_std: f32,
    ) -> Result<Self> {
        let layout = ParamLayout::new(kind, sizes, false)?;
        debug_assert_eq!(params.len(), layout.len);
        Ok(Model {
            layout,
            params,
            standardiser,
            prior_std,
            noise_std,
        })
    }

    /// BNN or DNN.
    pub fn kind(&self) -> Kind {
        self.layout.kind
    }

    /// Layer sizes, inputs first, output (1) last.
    pub fn layer_sizes(&self) -> &[usize] {
        &self.layout.sizes
    }

    /// Number of inputs per row.
    pub fn n_inputs(&self) -> usize {
        self.layout.sizes[0]
    }

    /// The input standardisation (training-split statistics).
    pub fn standardiser(&self) -> &Standardiser {
        &self.standardiser
    }

    /// Prior std of every weight (BNN; the DNN keeps the configured value
    /// for the record).
    pub fn prior_std(&self) -> f32 {
        self.prior_std
    }

    /// Observation noise std of the likelihood (target units; DNN: 0).
    pub fn noise_std(&self) -> f32 {
        self.noise_std
    }

    /// Number of trainable parameters (BNN: means and rhos).
    pub fn parameter_count(&self) -> usize {
        self.params.len()
    }
}

//! Network shape and the flat parameter layout (llm.c style: one parameter
//! buffer, one gradient buffer of the same layout), plus initialisation.
//!
//! The *dense layout* of a network is, per layer `l` in order, the weight
//! matrix `[n_in, n_out]` (row-major, `y = x W + b`) followed by the bias
//! `[n_out]`; `D` is its length. A DNN's parameters are exactly that. A
//! BNN's are `[mu (D) | rho (D)]` in the same order, so `w = mu + sigma eps`
//! is one contiguous pass, followed by `ln(noise std)` when the observation
//! noise is learned.

use rand::Rng;
use serde::{Deserialize, Serialize};

use crate::activation::inverse_softplus;
use crate::error::{BnnError, Result};
use crate::real::Real;

/// Which network: the mean-field Gaussian BNN, its deterministic twin, the
/// twin trained with dropout (MC dropout at prediction) or a deep ensemble
/// of twins. The one mapping between kinds and their names (`as_str`,
/// `FromStr`), used by the model files, the CLI and Python.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Kind {
    /// Bayesian: every weight and bias is N(mu, softplus(rho)^2); trained on the ELBO.
    Bnn,
    /// Deterministic dense network of the same shape; trained on MSE.
    Dnn,
    /// The deterministic network with dropout after every hidden ReLU
    /// (trained on MSE with dropout; MC dropout at prediction).
    Dropout,
    /// Several deterministic networks from different seeds (and optionally
    /// bootstrap resamples) in one model; prediction runs every member.
    Ensemble,
}

impl Kind {
    /// Every kind, in the order of their names in messages.
    pub const ALL: [Kind; 4] = [Kind::Bnn, Kind::Dnn, Kind::Dropout, Kind::Ensemble];

    /// `"bnn"`, `"dnn"`, `"dropout"` or `"ensemble"`.
    pub fn as_str(self) -> &'static str {
        match self {
            Kind::Bnn => "bnn",
            Kind::Dnn => "dnn",
            Kind::Dropout => "dropout",
            Kind::Ensemble => "ensemble",
        }
    }

    /// Whether the parameters are `[mu | rho]` (the BNN) rather than one
    /// dense set of weights per network.
    pub fn is_bayesian(self) -> bool {
        self == Kind::Bnn
    }
}

impl std::fmt::Display for Kind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

impl std::str::FromStr for Kind {
    type Err = BnnError;

    /// The kind named `s` (exactly as [`Kind::as_str`] writes it).
    fn from_str(s: &str) -> Result<Kind> {
        Kind::ALL
            .into_iter()
            .find(|k| k.as_str() == s)
            .ok_or_else(|| BnnError::UnknownKind(s.to_string()))
    }
}

/// The paper's hidden layers (ReLU), between the inputs and one linear output.
pub const PAPER_HIDDEN: [usize; 5] = [256, 128, 64, 32, 16];

/// The paper's full layer list for `n_inputs` inputs: `[n_inputs, 256, 128, 64, 32, 16, 1]`.
pub fn paper_layer_sizes(n_inputs: usize) -> Vec<usize> {
    let mut v = vec![n_inputs];
    v.extend_from_slice(&PAPER_HIDDEN);
    v.push(1);
    v
}

/// Checks a layer list: at least input and output, no zero width, one output.
pub fn validate_layer_sizes(sizes: &[usize]) -> Result<()> {
    let bad = |reason: &str| {
        Err(BnnError::LayerSizes {
            sizes: sizes.to_vec(),
            reason: reason.to_string(),
        })
    };
    if sizes.len() < 2 {
        return bad("need at least an input and an output size");
    }
    if sizes.contains(&0) {
        return bad("a layer of width 0");
    }
    if *sizes.last().unwrap_or(&0) != 1 {
        return bad("the output layer must have exactly one unit (the steering command)");
    }
    Ok(())
}

/// Where one layer's weight and bias sit in the dense layout.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct LayerSlot {
    pub n_in: usize,
    pub n_out: usize,
    /// Offset of the `[n_in, n_out]` weight.
    pub w: usize,
    /// Offset of the `[n_out]` bias.
    pub b: usize,
}

impl LayerSlot {
    pub fn w_range(&self) -> std::ops::Range<usize> {
        self.w..self.w + self.n_in * self.n_out
    }
    pub fn b_range(&self) -> std::ops::Range<usize> {
        self.b..self.b + self.n_out
    }
}

/// The flat parameter layout of one network.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct ParamLayout {
    pub kind: Kind,
    pub sizes: Vec<usize>,
    pub slots: Vec<LayerSlot>,
    /// Length of the dense layout.
    pub dense_len: usize,
    /// Index of `ln(noise std)` when learned.
    pub noise: Option<usize>,
    /// Total parameter count.
    pub len: usize,
}

impl ParamLayout {
    pub fn new(kind: Kind, sizes: &[usize], learn_noise: bool) -> Result<Self> {
        validate_layer_sizes(sizes)?;
        let mut slots = Vec::with_capacity(sizes.len() - 1);
        let mut off = 0;
        for win in sizes.windows(2) {
            let (n_in, n_out) = (win[0], win[1]);
            let w = off;
            let b = w + n_in * n_out;
            off = b + n_out;
            slots.push(LayerSlot { n_in, n_out, w, b });
        }
        let dense_len = off;
        // one network's parameters (an ensemble holds one such set per member)
        let mut len = if kind.is_bayesian() {
            2 * dense_len
        } else {
            dense_len
        };
        let noise = (kind == Kind::Bnn && learn_noise).then(|| {
            len += 1;
            len - 1
        });
        Ok(ParamLayout {
            kind,
            sizes: sizes.to_vec(),
            slots,
            dense_len,
            noise,
            len,
        })
    }

    /// Widest layer (input included).
    pub fn max_width(&self) -> usize {
        self.sizes.iter().copied().max().unwrap_or(1)
    }

    /// Fresh parameters: weight means He-normal N(0, 2 / n_in), bias means
    /// 0; for a BNN every `rho = softplus^-1(posterior_std_init)`, and
    /// `ln(noise_std_init)` when the noise is learned.
    pub fn init<T: Real, R: Rng + ?Sized>(
        &self,
        rng: &mut R,
        posterior_std_init: f64,
        noise_std_init: f64,
    ) -> Vec<T> {
        let mut p = vec![T::ZERO; self.len];
        for s in &self.slots {
            let scale = T::from_f64((2.0 / s.n_in as f64).sqrt());
            for v in &mut p[s.w_range()] {
                *v = scale * T::standard_normal(rng);
            }
        }
        if self.kind.is_bayesian() {
            let rho = T::from_f64(inverse_softplus(posterior_std_init));
            p[self.dense_len..2 * self.dense_len].fill(rho);
        }
        if let Some(i) = self.noise {
            p[i] = T::from_f64(noise_std_init.ln());
        }
        p
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_shape_has_the_expected_parameter_count() {
        let l = ParamLayout::new(Kind::Bnn, &paper_layer_sizes(19), true).unwrap();
        let d =
            19 * 256 + 256 + 256 * 128 + 128 + 128 * 64 + 64 + 64 * 32 + 32 + 32 * 16 + 16 + 16 + 1;
        assert_eq!(l.dense_len, d);
        assert_eq!(l.len, 2 * d + 1);
        assert_eq!(l.slots[5].b_range().end, d);
        let dnn = ParamLayout::new(Kind::Dnn, &paper_layer_sizes(19), true).unwrap();
        assert_eq!(dnn.len, d);
        assert_eq!(dnn.noise, None);
    }

    #[test]
    fn every_kind_round_trips_through_its_name() {
        for k in Kind::ALL {
            assert_eq!(k.as_str().parse::<Kind>().unwrap(), k);
            assert_eq!(serde_json::to_string(&k).unwrap(), format!("\"{k}\""));
        }
        let e = "mlp".parse::<Kind>().unwrap_err().to_string();
        assert!(e.contains("mlp") && e.contains("ensemble"), "{e}");
    }

    #[test]
    fn bad_sizes_are_rejected() {
        assert!(validate_layer_sizes(&[3]).is_err());
        assert!(validate_layer_sizes(&[3, 0, 1]).is_err());
        assert!(validate_layer_sizes(&[3, 4, 2]).is_err());
        assert!(validate_layer_sizes(&[3, 4, 1]).is_ok());
    }
}

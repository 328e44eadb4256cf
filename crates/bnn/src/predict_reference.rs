//! The reference MC path: every sample draws all weights and biases from
//! the posterior and runs a plain forward pass. Far slower than the local
//! reparameterisation of `predict.rs`; kept so tests can check that both
//! give the same predictive distribution.

use rand::Rng;

use crate::activation::{relu_forward, softplus};
use crate::error::{BnnError, Result};
use crate::layer_bayes::sample_weights;
use crate::layer_dense::dense_forward;
use crate::layout::Kind;
use crate::model::Model;
use crate::prediction::Prediction;
use crate::real::Real;

impl Model {
    /// `n` samples for one input `x[n_in]`, each from its own full weight
    /// draw (`rng` supplies `D` normals per sample, dense-layout order).
    /// For the DNN, the deterministic output n times.
    pub fn predict_weight_sampling<R: Rng + ?Sized>(
        &self,
        x: &[f32],
        n: usize,
        rng: &mut R,
    ) -> Result<Prediction> {
        let sizes = &self.layout.sizes;
        if x.len() != sizes[0] || n == 0 {
            return Err(BnnError::PredictInput(format!(
                "expected {} values and n >= 1, got {} values and n = {n}",
                sizes[0],
                x.len()
            )));
        }
        let d = self.layout.dense_len;
        let mu = &self.params[..d];
        if matches!(self.kind(), Kind::Dropout | Kind::Ensemble) {
            return Err(BnnError::Estimator {
                estimator: "weight sampling".into(),
                kind: self.kind().to_string(),
                reason: "it samples a BNN's weights; use a Predictor",
            });
        }
        let sigma: Vec<f32> = match self.kind() {
            Kind::Bnn => self.params[d..2 * d].iter().map(|&r| softplus(r)).collect(),
            _ => vec![0.0; d],
        };
        let width = self.layout.max_width();
        let (mut w, mut eps) = (vec![0.0f32; d], vec![0.0f32; d]);
        let (mut a, mut b) = (vec![0.0f32; width], vec![0.0f32; width]);
        let mut out = Prediction::default();
        for _ in 0..n {
            if self.kind() == Kind::Bnn {
                for e in &mut eps {
                    *e = f32::standard_normal(rng);
                }
            }
            sample_weights(mu, &sigma, &eps, &mut w);
            self.standardiser.apply(x, &mut a[..sizes[0]]);
            let last = self.layout.slots.len() - 1;
            for (l, s) in self.layout.slots.iter().enumerate() {
                dense_forward(
                    &a,
                    1,
                    s.n_in,
                    s.n_out,
                    &w[s.w_range()],
                    &w[s.b_range()],
                    &mut b,
                );
                if l < last {
                    relu_forward(&mut b[..s.n_out]);
                }
                std::mem::swap(&mut a, &mut b);
            }
            out.samples.push(a[0]);
        }
        out.summarise();
        Ok(out)
    }
}

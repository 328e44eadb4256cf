//! Re-expressing a model on another input standardisation: the first
//! layer absorbs the change so the network computes the same function of
//! the raw scan. What a warm start ([`train_from`](crate::train_from)) does
//! before it trains on a new aggregate: the inputs are standardised on the
//! data being trained on, and the start model's function is kept.
//!
//! With the old standardisation `z = (x - m) / s` and the new one
//! `z' = (x - m') / s'`, `z = r z' + d` with `r = s' / s` and
//! `d = (m' - m) / s` per input, so a first layer `x W + b` becomes
//! `z' W' + b'` with `W'[j, i] = r_j W[j, i]` and `b'_i = b_i + sum_j d_j W[j, i]`:
//! exact (up to rounding) for deterministic weights (DNN, dropout, every
//! ensemble member; dropout acts on hidden units only).
//!
//! A BNN's weights are independent Gaussians: `r_j w` is again Gaussian
//! (mean and std scaled by `r_j`), but `b + sum_j d_j w_j` is correlated with
//! the weights, which a mean-field posterior cannot hold. The bias keeps its
//! marginal: mean `mu_b + sum_j d_j mu_j`, variance `sigma_b^2 + sum_j d_j^2 sigma_j^2`.
//! The pre-activation's mean is then exact for every input and its variance
//! differs by the dropped cross term `2 sum_j r_j d_j z'_j sigma_j^2`, which is
//! zero on average over the inputs the new standardisation was fitted on
//! (their `z'` has mean 0).

use crate::activation::{inverse_softplus, softplus};
use crate::error::{BnnError, Result};
use crate::layout::Kind;
use crate::model::Model;
use crate::standardise::Standardiser;

impl Model {
    /// This model on the input standardisation `to`: the same function of
    /// the raw inputs (exactly for deterministic weights; for a BNN the
    /// same mean pre-activations, see the module docs), with the first
    /// layer rewritten. Its novelty statistics, measured in the old
    /// standardised space, are dropped (training refits them); onto its
    /// own standardisation it is the model itself, novelty included.
    ///
    /// Errors: `to` has another number of columns than the model has
    /// inputs, or a column std that is not finite and positive.
    pub fn restandardised(&self, to: &Standardiser) -> Result<Model> {
        let from = &self.standardiser;
        if to.len() != from.len() {
            return Err(BnnError::WarmStart(format!(
                "the new standardisation has {} columns, the model takes {} inputs",
                to.len(),
                from.len()
            )));
        }
        if let Some(j) = (0..to.len())
            .find(|&j| !(to.std[j].is_finite() && to.std[j] > 0.0 && to.mean[j].is_finite()))
        {
            return Err(BnnError::WarmStart(format!(
                "the new standardisation's column {j} has mean {} and std {}",
                to.mean[j], to.std[j]
            )));
        }
        if to == from {
            return Ok(self.clone());
        }
        // z = r z' + d, per input
        let r: Vec<f64> = (0..to.len())
            .map(|j| to.std[j] as f64 / from.std[j] as f64)
            .collect();
        let d: Vec<f64> = (0..to.len())
            .map(|j| (to.mean[j] as f64 - from.mean[j] as f64) / from.std[j] as f64)
            .collect();
        let mut out = self.clone();
        out.standardiser = to.clone();
        out.novelty = None;
        let len = out.layout.len;
        let (slot, dense) = (out.layout.slots[0], out.layout.dense_len);
        let bayes = out.layout.kind == Kind::Bnn;
        for net in out.params.chunks_exact_mut(len) {
            let (mu, rho) = net.split_at_mut(if bayes { dense } else { len });
            for i in 0..slot.n_out {
                let w = |j: usize| slot.w + j * slot.n_out + i;
                let b = slot.b + i;
                let shift: f64 = (0..slot.n_in).map(|j| d[j] * mu[w(j)] as f64).sum();
                mu[b] = (mu[b] as f64 + shift) as f32;
                if bayes {
                    let sigma = |p: f32| softplus(p as f64);
                    let var: f64 = (0..slot.n_in)
                        .map(|j| (d[j] * sigma(rho[w(j)])).powi(2))
                        .sum();
                    let sb = (sigma(rho[b]).powi(2) + var).sqrt();
                    rho[b] = inverse_softplus(sb) as f32;
                    for j in 0..slot.n_in {
                        rho[w(j)] = inverse_softplus(sigma(rho[w(j)]) * r[j]) as f32;
                    }
                }
                for j in 0..slot.n_in {
                    mu[w(j)] = (mu[w(j)] as f64 * r[j]) as f32;
                }
            }
        }
        Ok(out)
    }
}

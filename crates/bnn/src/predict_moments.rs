//! Moment propagation for the mean-field BNN: the predictive mean and
//! variance of the output in one deterministic pass, no sampling.
//!
//! Each layer's pre-activations are taken as independent Gaussians. A
//! dense layer maps input means `m` and variances `v` to
//! `mo = b_mu + m W_mu` and `vo = b_var + v W_mu^2 + (m^2 + v) W_var`
//! (`rowvec.rs`), exact for independent inputs. A ReLU of `z ~ N(m, v)`,
//! with `s = sqrt(v)`, `a = m / s`, `Phi` and `phi` the standard normal
//! CDF and density, has
//!
//! ```text
//! E[relu z]   = m Phi(a) + s phi(a)
//! E[relu z^2] = (m^2 + v) Phi(a) + m s phi(a)
//! ```
//!
//! and its output is passed on as a Gaussian of that mean and variance.
//! Two approximations, both exact in the limits tested: the ReLU output is
//! not Gaussian, and units of a layer share their inputs, so from the
//! second hidden layer on they are correlated (the propagation ignores the
//! covariance). With one hidden layer whose ReLUs are all surely on (or
//! none), mean and variance are exact.

use crate::activation::softplus;
use crate::model::Model;
use crate::relu_moments::relu_layer;
use crate::rowvec::{GaussLayer, layer_moments};
use crate::simd::{Isa, detect};

/// One layer's posterior means and variances, dense layout.
#[derive(Clone, Debug)]
struct MomentLayer {
    /// `[n_in, n_out]` each.
    mu: Vec<f32>,
    s2: Vec<f32>,
    /// `[n_out]` each.
    mu_b: Vec<f32>,
    s2_b: Vec<f32>,
}

/// The BNN's layers ready for moment propagation, with scratch.
#[derive(Clone, Debug)]
pub(crate) struct MomentsNet {
    isa: Isa,
    layers: Vec<MomentLayer>,
    /// `[max_width]` each: input means and variances, output ones.
    m: Vec<f32>,
    v: Vec<f32>,
    mo: Vec<f32>,
    vo: Vec<f32>,
}

impl MomentsNet {
    /// The layers of a BNN `model`.
    pub fn new(model: &Model) -> MomentsNet {
        let d = model.layout.dense_len;
        let (mu, rho) = (&model.params[..d], &model.params[d..2 * d]);
        let var = |r: &[f32]| -> Vec<f32> {
            r.iter()
                .map(|&r| {
                    let s = softplus(r);
                    s * s
                })
                .collect()
        };
        let layers = model
            .layout
            .slots
            .iter()
            .map(|s| MomentLayer {
                mu: mu[s.w_range()].to_vec(),
                s2: var(&rho[s.w_range()]),
                mu_b: mu[s.b_range()].to_vec(),
                s2_b: var(&rho[s.b_range()]),
            })
            .collect();
        let w = model.layout.max_width();
        MomentsNet {
            isa: detect(),
            layers,
            m: vec![0.0; w],
            v: vec![0.0; w],
            mo: vec![0.0; w],
            vo: vec![0.0; w],
        }
    }

    /// Mean and variance of the output for one standardised input `xs`.
    pub fn run(&mut self, xs: &[f32]) -> (f32, f32) {
        let n_in = xs.len();
        self.m[..n_in].copy_from_slice(xs);
        self.v[..n_in].fill(0.0);
        let mut width = n_in;
        let last = self.layers.len() - 1;
        for (l, layer) in self.layers.iter().enumerate() {
            let n_out = layer.mu_b.len();
            layer_moments(
                self.isa,
                &self.m[..width],
                &self.v[..width],
                GaussLayer {
                    mu: &layer.mu,
                    s2: &layer.s2,
                    mu_b: &layer.mu_b,
                    s2_b: &layer.s2_b,
                },
                &mut self.mo,
                &mut self.vo,
            );
            if l < last {
                relu_layer(
                    self.isa,
                    &self.mo[..n_out],
                    &self.vo[..n_out],
                    &mut self.m[..n_out],
                    &mut self.v[..n_out],
                );
            }
            width = n_out;
        }
        (self.mo[0], self.vo[0].max(0.0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One hidden layer whose ReLUs are surely on (biases far above the
    /// spread): moments are exact, checked against the closed form
    /// `Var(h w) = E[h^2] E[w^2] - E[h]^2 E[w]^2` in f64 and against
    /// 400 000 full weight draws.
    #[test]
    fn moments_are_exact_without_an_active_relu_nonlinearity() {
        use crate::activation::inverse_softplus;
        use crate::layout::{Kind, ParamLayout};
        use crate::standardise::Standardiser;
        use rand::SeedableRng;
        let sizes = [3, 5, 1];
        let layout = ParamLayout::new(Kind::Bnn, &sizes, false).unwrap();
        let d = layout.dense_len;
        let mut p = vec![0.0f32; 2 * d];
        for (i, v) in p[..d].iter_mut().enumerate() {
            *v = ((i as f32) * 0.77).sin();
        }
        let s0 = layout.slots[0];
        p[s0.b_range()].fill(20.0); // pre-activations ~ N(20 +- 2, < 0.5^2)
        for (i, v) in p[d..].iter_mut().enumerate() {
            *v = inverse_softplus(0.05 + 0.1 * ((i * 7 % 5) as f64) / 4.0) as f32;
        }
        let st = Standardiser {
            mean: vec![0.0; 3],
            std: vec![1.0; 3],
        };
        let model = Model::from_parts(Kind::Bnn, &sizes, p.clone(), 1, 0.0, st, 1.0, 0.1).unwrap();
        let x = [0.6f32, -0.4, 1.1];
        let (m, v) = MomentsNet::new(&model).run(&x);
        // closed form in f64
        let sp = |r: f32| softplus(r as f64);
        let s1 = layout.slots[1];
        let (mut em, mut ev) = (p[s1.b] as f64, sp(p[d + s1.b]).powi(2));
        for j in 0..5 {
            let mut eh = p[s0.b + j] as f64;
            let mut vh = sp(p[d + s0.b + j]).powi(2);
            for (i, &xi) in x.iter().enumerate() {
                let k = s0.w + i * 5 + j;
                eh += xi as f64 * p[k] as f64;
                vh += (xi as f64).powi(2) * sp(p[d + k]).powi(2);
            }
            let (uw, vw) = (p[s1.w + j] as f64, sp(p[d + s1.w + j]).powi(2));
            em += eh * uw;
            ev += (vh + eh * eh) * (vw + uw * uw) - eh * eh * uw * uw;
        }
        assert!(
            (m as f64 - em).abs() < 1e-5 * (1.0 + em.abs()),
            "{m} vs {em}"
        );
        assert!((v as f64 - ev).abs() < 1e-5 * ev, "{v} vs {ev}");
        let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(3);
        let n = 400_000;
        let mc = model.predict_weight_sampling(&x, n, &mut rng).unwrap();
        let sd = ev.sqrt();
        let se_mean = sd / (n as f64).sqrt();
        assert!(
            (mc.mean as f64 - em).abs() < 5.0 * se_mean,
            "MC mean {}",
            mc.mean
        );
        // the std's standard error is about sd / sqrt(2 n) (plus a kurtosis term)
        assert!(
            (mc.std as f64 / sd - 1.0).abs() < 5.0 * (2.0 / n as f64).sqrt() + 2e-3,
            "MC std {}",
            mc.std
        );
    }
}

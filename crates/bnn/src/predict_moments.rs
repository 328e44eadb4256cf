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
use crate::rowvec::layer_moments;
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
                &layer.mu,
                &layer.s2,
                &layer.mu_b,
                &layer.s2_b,
                &mut self.mo,
                &mut self.vo,
            );
            if l < last {
                for j in 0..n_out {
                    let (e, var) = relu_moments(self.mo[j] as f64, self.vo[j] as f64);
                    self.m[j] = e as f32;
                    self.v[j] = var as f32;
                }
            }
            width = n_out;
        }
        (self.mo[0], self.vo[0].max(0.0))
    }
}

/// `1 / sqrt(2 pi)`.
const INV_SQRT_2PI: f64 = 0.398_942_280_401_432_7;

/// Mean and variance of `max(z, 0)` for `z ~ N(m, v)` (module doc).
pub(crate) fn relu_moments(m: f64, v: f64) -> (f64, f64) {
    if v <= 0.0 {
        return (m.max(0.0), 0.0);
    }
    let s = v.sqrt();
    let a = m / s;
    let pdf = INV_SQRT_2PI * (-0.5 * a * a).exp();
    let cdf = 0.5 * erfc(-a * std::f64::consts::FRAC_1_SQRT_2);
    let e = (m * cdf + s * pdf).max(0.0);
    let e2 = (m * m + v) * cdf + m * s * pdf;
    (e, (e2 - e * e).max(0.0))
}

/// The complementary error function, fractional error below 1.2e-7
/// everywhere (the Chebyshev fit of Numerical Recipes' `erfcc`).
fn erfc(x: f64) -> f64 {
    let z = x.abs();
    let t = 1.0 / (1.0 + 0.5 * z);
    let p = -z * z - 1.265_512_23
        + t * (1.000_023_68
            + t * (0.374_091_96
                + t * (0.096_784_18
                    + t * (-0.186_288_06
                        + t * (0.278_868_07
                            + t * (-1.135_203_98
                                + t * (1.488_515_87 + t * (-0.822_152_23 + t * 0.170_872_77))))))));
    let r = t * p.exp();
    if x >= 0.0 { r } else { 2.0 - r }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// E[f(z)] for z ~ N(m, v) by Simpson's rule over m +- 12 s.
    fn expect(m: f64, v: f64, f: impl Fn(f64) -> f64) -> f64 {
        let s = v.sqrt();
        let (lo, hi, n) = (m - 12.0 * s, m + 12.0 * s, 20_000);
        let h = (hi - lo) / n as f64;
        let g = |z: f64| {
            f(z) * (-(z - m).powi(2) / (2.0 * v)).exp() / (s * (2.0 * std::f64::consts::PI).sqrt())
        };
        let mut sum = g(lo) + g(hi);
        for i in 1..n {
            sum += g(lo + i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
        }
        sum * h / 3.0
    }

    #[test]
    fn relu_moments_match_numerical_integration() {
        for (m, v) in [
            (0.0, 1.0),
            (1.3, 0.2),
            (-0.7, 0.5),
            (-4.0, 0.3),
            (6.0, 0.01),
            (0.2, 9.0),
        ] {
            let (e, var) = relu_moments(m, v);
            let e_ref = expect(m, v, |z| z.max(0.0));
            let e2_ref = expect(m, v, |z| z.max(0.0).powi(2));
            let var_ref = e2_ref - e_ref * e_ref;
            assert!(
                (e - e_ref).abs() < 5e-7 * (1.0 + e_ref),
                "mean at ({m}, {v}): {e} vs {e_ref}"
            );
            assert!(
                (var - var_ref).abs() < 5e-7 * (1.0 + var_ref),
                "variance at ({m}, {v}): {var} vs {var_ref}"
            );
        }
        assert_eq!(relu_moments(-1.0, 0.0), (0.0, 0.0));
        assert_eq!(relu_moments(2.5, 0.0), (2.5, 0.0));
    }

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

    #[test]
    fn erfc_matches_known_values() {
        // erfc(0) = 1, erfc(1) = 0.157299207050285, erfc(3) = 2.20904969985854e-5
        for (x, want) in [
            (0.0, 1.0),
            (1.0, 0.157_299_207_050_285),
            (3.0, 2.209_049_699_858_54e-5),
            (-1.0, 1.842_700_792_949_715),
        ] {
            assert!(((erfc(x) - want) / want).abs() < 1.2e-7, "erfc({x})");
        }
    }
}

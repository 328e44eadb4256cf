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

/// Beyond this many standard deviations from 0 a ReLU's input is surely on
/// or surely off: `Phi(-7) = 1.3e-12`, so the moments are then `(m, v)` or
/// `(0, 0)` to within that share of the spread, far below `f32`'s
/// resolution. In a trained network with the BNN's small posterior spread
/// most units are one or the other; an exact 0 also lets the next layer
/// skip the unit's weight row (`rowvec.rs`).
const SURE_SIGMAS: f64 = 7.0;

/// Mean and variance of `max(z, 0)` for `z ~ N(m, v)` (module doc).
pub(crate) fn relu_moments(m: f64, v: f64) -> (f64, f64) {
    if v <= 0.0 {
        return (m.max(0.0), 0.0);
    }
    let s = v.sqrt();
    let a = m / s;
    if a >= SURE_SIGMAS {
        return (m, v);
    }
    if a <= -SURE_SIGMAS {
        return (0.0, 0.0);
    }
    let pdf = INV_SQRT_2PI * (-0.5 * a * a).exp();
    let cdf = normal_cdf(a, pdf);
    let e = (m * cdf + s * pdf).max(0.0);
    let e2 = (m * m + v) * cdf + m * s * pdf;
    (e, (e2 - e * e).max(0.0))
}

/// The standard normal CDF at `a` from its density `pdf = phi(a)`
/// (Abramowitz & Stegun 26.2.17: absolute error below 7.5e-8, and since
/// the tail is `phi` times a polynomial, small relative error in the tail
/// too); sharing the density saves the second `exp` of an `erfc`.
fn normal_cdf(a: f64, pdf: f64) -> f64 {
    let t = 1.0 / (1.0 + 0.231_641_9 * a.abs());
    let poly = t
        * (0.319_381_530
            + t * (-0.356_563_782
                + t * (1.781_477_937 + t * (-1.821_255_978 + t * 1.330_274_429))));
    let tail = pdf * poly;
    if a >= 0.0 { 1.0 - tail } else { tail }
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
    fn normal_cdf_matches_known_values() {
        // Phi at 0, +-1, +-3 and -6 (from erfc in f64 to 16 digits)
        for (a, want) in [
            (0.0f64, 0.5f64),
            (1.0, 0.841_344_746_068_542_9),
            (-1.0, 0.158_655_253_931_457_07),
            (3.0, 0.998_650_101_968_369_9),
            (-3.0, 0.001_349_898_031_630_095_7),
            (-6.0, 9.865_876_450_377_012e-10),
        ] {
            let pdf = INV_SQRT_2PI * (-0.5 * a * a).exp();
            let got = normal_cdf(a, pdf);
            assert!((got - want).abs() < 7.5e-8, "Phi({a}) = {got}, want {want}");
            // In the tail the error is relative too (phi times a polynomial).
            assert!(
                ((got - want) / want).abs() < 0.01,
                "Phi({a}) = {got}, want {want}"
            );
        }
    }

    #[test]
    fn surely_on_and_off_units_pass_their_moments_exactly() {
        assert_eq!(relu_moments(7.0, 1.0), (7.0, 1.0));
        assert_eq!(relu_moments(-7.0, 1.0), (0.0, 0.0));
        // Just inside the bound the formula runs, and agrees to f32.
        let (e, v) = relu_moments(6.99, 1.0);
        assert!(
            (e - 6.99).abs() < 1e-9 && (v - 1.0).abs() < 1e-8,
            "({e}, {v})"
        );
    }
}

//! Inverted dropout after a hidden ReLU, forward and backward side by side,
//! shared by training and MC-dropout prediction.
//!
//! A unit is dropped when a 16-bit uniform draw is below
//! `threshold = round(rate * 65536)`, so the rate actually used is
//! `threshold / 65536` (within 1 / 131072 of the configured one); kept
//! units are scaled by `1 / (1 - threshold / 65536)` so the expected
//! activation is unchanged. Four draws per `u64` of the RNG, in order.
//!
//! Backward needs no stored mask: after the forward pass a unit is 0
//! exactly when it was dropped or its ReLU was off, and in both cases its
//! gradient is 0; every other unit's gradient is scaled like its value.

use rand::Rng;

use crate::real::Real;

/// The dropout of one model: threshold and scale (see the module doc).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Dropout {
    threshold: u32,
    /// `1 / (1 - threshold / 65536)`.
    pub scale: f64,
}

impl Dropout {
    /// Dropout with probability `rate` in `[0, 1)`.
    pub fn new(rate: f64) -> Dropout {
        let threshold = ((rate * 65536.0).round() as u32).min(65535);
        Dropout {
            threshold,
            scale: 1.0 / (1.0 - threshold as f64 / 65536.0),
        }
    }

    /// The rate actually used.
    pub fn rate(&self) -> f64 {
        self.threshold as f64 / 65536.0
    }

    /// Forward in place on ReLU outputs `a` (any shape): `a <- a * mask *
    /// scale`, the mask drawn from `rng`.
    pub fn forward<T: Real, R: Rng + ?Sized>(&self, a: &mut [T], rng: &mut R) {
        let scale = T::from_f64(self.scale);
        for four in a.chunks_mut(4) {
            let bits = rng.next_u64();
            for (j, v) in four.iter_mut().enumerate() {
                let u = ((bits >> (16 * j)) & 0xFFFF) as u32;
                *v = if u < self.threshold {
                    T::ZERO
                } else {
                    *v * scale
                };
            }
        }
    }
}

/// Backward of ReLU then dropout, in place: `d <- d * scale * [a > 0]`,
/// `a` the layer's output after both. `d` and `a` same shape.
pub(crate) fn relu_dropout_backward<T: Real>(a: &[T], d: &mut [T], scale: f64) {
    let scale = T::from_f64(scale);
    for (dv, &av) in d.iter_mut().zip(a) {
        *dv = if av > T::ZERO { *dv * scale } else { T::ZERO };
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::activation::relu_forward;
    use rand::SeedableRng;
    use rand::rngs::Xoshiro256PlusPlus;

    #[test]
    fn the_drop_rate_and_the_expected_value_are_kept() {
        let d = Dropout::new(0.3);
        assert!((d.rate() - 0.3).abs() < 1e-5);
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(4);
        let mut a = vec![1.0f64; 200_000];
        d.forward(&mut a, &mut rng);
        let dropped = a.iter().filter(|&&v| v == 0.0).count() as f64 / a.len() as f64;
        let mean = a.iter().sum::<f64>() / a.len() as f64;
        // binomial standard error sqrt(0.21 / 2e5) = 0.001
        assert!((dropped - 0.3).abs() < 0.005, "{dropped}");
        assert!((mean - 1.0).abs() < 0.01, "{mean}");
        assert_eq!(Dropout::new(0.0).scale, 1.0);
    }

    /// L = sum(c .* dropout(relu(z))) with a fixed mask against central
    /// differences.
    #[test]
    fn relu_dropout_gradient_matches_finite_differences() {
        let z: Vec<f64> = (0..40).map(|i| ((i as f64) * 0.77).sin()).collect();
        let c: Vec<f64> = (0..40).map(|i| ((i as f64) * 1.3).cos()).collect();
        let d = Dropout::new(0.4);
        let f = |z: &[f64]| {
            let mut a = z.to_vec();
            relu_forward(&mut a);
            d.forward(&mut a, &mut Xoshiro256PlusPlus::seed_from_u64(8));
            a
        };
        let a = f(&z);
        assert!(
            a.iter().zip(&z).any(|(a, z)| *a == 0.0 && *z > 0.0),
            "some dropped"
        );
        let mut g = c.clone();
        relu_dropout_backward(&a, &mut g, d.scale);
        let loss = |z: &[f64]| f(z).iter().zip(&c).map(|(a, c)| a * c).sum::<f64>();
        let h = 1e-6;
        for i in 0..z.len() {
            let (mut zp, mut zm) = (z.clone(), z.clone());
            zp[i] += h;
            zm[i] -= h;
            let fd = (loss(&zp) - loss(&zm)) / (2.0 * h);
            assert!((fd - g[i]).abs() < 1e-7, "unit {i}: {fd} vs {}", g[i]);
        }
    }
}

//! The mean-field Gaussian dense layer: every weight and bias is
//! N(mu, softplus(rho)^2). Holds the reparameterised weight draw
//! `w = mu + sigma eps` and its backward pass to (mu, rho), the closed-form
//! KL to a N(0, prior_std^2) prior (a **sum** over every weight, never a
//! mean per tensor) with its gradient. The local reparameterisation used
//! for prediction lives in `packed_moments.rs`.

use crate::real::Real;

/// Reparameterised draw: `w[i] = mu[i] + sigma[i] * eps[i]`.
pub fn sample_weights<T: Real>(mu: &[T], sigma: &[T], eps: &[T], w: &mut [T]) {
    for (((w, &m), &s), &e) in w.iter_mut().zip(mu).zip(sigma).zip(eps) {
        *w = m + s * e;
    }
}

/// Backward of [`sample_weights`] with `sigma = softplus(rho)`: given
/// `g = dL/dw` and `dsigma = sigmoid(rho)`, **adds** `g` to `dmu` and
/// `g * eps * dsigma` to `drho`.
pub fn posterior_backward<T: Real>(
    g: &[T],
    eps: &[T],
    dsigma: &[T],
    dmu: &mut [T],
    drho: &mut [T],
) {
    for i in 0..g.len() {
        dmu[i] += g[i];
        drho[i] += g[i] * eps[i] * dsigma[i];
    }
}

/// KL(N(mu, sigma^2) || N(0, p^2)) summed over every element:
/// `sum ln(p / sigma) + (sigma^2 + mu^2) / (2 p^2) - 1/2`.
pub fn kl_gaussian<T: Real>(mu: &[T], sigma: &[T], prior_std: T) -> T {
    let inv2p2 = T::ONE / (T::from_f64(2.0) * prior_std * prior_std);
    let half = T::from_f64(0.5);
    let ln_p = prior_std.ln();
    let mut acc = T::ZERO;
    for (&m, &s) in mu.iter().zip(sigma) {
        acc += ln_p - s.ln() + (s * s + m * m) * inv2p2 - half;
    }
    acc
}

/// Gradient of `scale * kl_gaussian` **added** to `dmu`, `drho`, with
/// `dsigma = sigmoid(rho)`: dKL/dmu = mu / p^2, dKL/dsigma = sigma / p^2 - 1/sigma.
#[allow(clippy::too_many_arguments)]
pub fn kl_backward<T: Real>(
    mu: &[T],
    sigma: &[T],
    dsigma: &[T],
    prior_std: T,
    scale: T,
    dmu: &mut [T],
    drho: &mut [T],
) {
    let inv_p2 = T::ONE / (prior_std * prior_std);
    for i in 0..mu.len() {
        dmu[i] += scale * mu[i] * inv_p2;
        drho[i] += scale * (sigma[i] * inv_p2 - T::ONE / sigma[i]) * dsigma[i];
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::activation::{softplus, softplus_and_sigmoid};
    use crate::layer_dense::{dense_backward, dense_forward};

    fn vals(n: usize, seed: f64, scale: f64, shift: f64) -> Vec<f64> {
        (0..n)
            .map(|i| ((i as f64 + 1.0) * seed).sin() * scale + shift)
            .collect()
    }

    /// L(mu, rho) = sum(c .* (x W(mu, rho, eps) + b(mu, rho, eps))) + 0.3 KL,
    /// eps fixed: the Bayesian layer's full backward against central differences.
    #[test]
    fn bayes_layer_gradients_match_finite_differences() {
        let (rows, n_in, n_out) = (3, 4, 2);
        let nw = n_in * n_out;
        let x = vals(rows * n_in, 0.9, 1.0, 0.0);
        let c = vals(rows * n_out, 0.5, 1.0, 0.0);
        let eps = vals(nw + n_out, 1.7, 1.5, 0.0);
        let mu0 = vals(nw + n_out, 1.1, 0.5, 0.0);
        let rho0 = vals(nw + n_out, 2.3, 1.0, -2.0);
        let prior = 0.8;
        let scale = 0.3;
        let loss = |mu: &[f64], rho: &[f64]| {
            let sigma: Vec<f64> = rho.iter().map(|&r| softplus(r)).collect();
            let mut w = vec![0.0; nw + n_out];
            sample_weights(mu, &sigma, &eps, &mut w);
            let mut y = vec![0.0; rows * n_out];
            dense_forward(&x, rows, n_in, n_out, &w[..nw], &w[nw..], &mut y);
            y.iter().zip(&c).map(|(y, c)| y * c).sum::<f64>()
                + scale * kl_gaussian(mu, &sigma, prior)
        };
        let (sigma, dsig): (Vec<f64>, Vec<f64>) =
            rho0.iter().map(|&r| softplus_and_sigmoid(r)).unzip();
        let mut w = vec![0.0; nw + n_out];
        sample_weights(&mu0, &sigma, &eps, &mut w);
        let mut g = vec![0.0; nw + n_out];
        let (gw, gb) = g.split_at_mut(nw);
        dense_backward(&x, rows, n_in, n_out, &w[..nw], &c, gw, gb, None);
        let mut dmu = vec![0.0; nw + n_out];
        let mut drho = vec![0.0; nw + n_out];
        posterior_backward(&g, &eps, &dsig, &mut dmu, &mut drho);
        kl_backward(&mu0, &sigma, &dsig, prior, scale, &mut dmu, &mut drho);
        let h = 1e-6;
        for i in 0..mu0.len() {
            let (mut p, mut m) = (mu0.clone(), mu0.clone());
            p[i] += h;
            m[i] -= h;
            let fd = (loss(&p, &rho0) - loss(&m, &rho0)) / (2.0 * h);
            assert!((fd - dmu[i]).abs() < 1e-7, "dmu[{i}]: {fd} vs {}", dmu[i]);
            let (mut p, mut m) = (rho0.clone(), rho0.clone());
            p[i] += h;
            m[i] -= h;
            let fd = (loss(&mu0, &p) - loss(&mu0, &m)) / (2.0 * h);
            assert!(
                (fd - drho[i]).abs() < 1e-7,
                "drho[{i}]: {fd} vs {}",
                drho[i]
            );
        }
    }

    /// Regression test for the "KL as a mean over each tensor" bug: the KL
    /// of a tensor twice as large (same values) is twice as large.
    #[test]
    fn kl_is_a_sum_not_a_mean() {
        let mu = vec![0.3f64, -0.2, 0.1];
        let sigma = vec![0.05f64, 0.1, 0.2];
        let k1 = kl_gaussian(&mu, &sigma, 1.0);
        let mu2: Vec<f64> = mu.iter().chain(&mu).copied().collect();
        let s2: Vec<f64> = sigma.iter().chain(&sigma).copied().collect();
        assert!((kl_gaussian(&mu2, &s2, 1.0) - 2.0 * k1).abs() < 1e-12);
        // and matches the textbook value for one element
        let one = kl_gaussian(&[0.5f64], &[0.3], 2.0);
        let want = (2.0f64 / 0.3).ln() + (0.09 + 0.25) / 8.0 - 0.5;
        assert!((one - want).abs() < 1e-12);
        assert!(kl_gaussian(&[0.0f64], &[1.0], 1.0).abs() < 1e-15);
    }
}

//! Adam (Kingma & Ba, 2015) over one flat parameter buffer, with bias
//! correction.

use crate::real::Real;

/// Adam hyper-parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct AdamParams {
    /// Step size.
    pub lr: f64,
    /// First-moment decay.
    pub beta1: f64,
    /// Second-moment decay.
    pub beta2: f64,
    /// Denominator guard.
    pub eps: f64,
}

impl Default for AdamParams {
    fn default() -> Self {
        AdamParams {
            lr: 1e-3,
            beta1: 0.9,
            beta2: 0.999,
            eps: 1e-8,
        }
    }
}

/// Adam state: first and second moments, step count.
pub(crate) struct Adam<T> {
    p: AdamParams,
    m: Vec<T>,
    v: Vec<T>,
    t: i32,
}

impl<T: Real> Adam<T> {
    /// Fresh Adam over `n` parameters.
    pub fn new(p: AdamParams, n: usize) -> Self {
        Adam {
            p,
            m: vec![T::ZERO; n],
            v: vec![T::ZERO; n],
            t: 0,
        }
    }

    /// Adam continuing from saved moments `m`, `v` after `t` steps (of
    /// [`Adam::moments`]).
    pub fn resume(p: AdamParams, m: Vec<T>, v: Vec<T>, t: i32) -> Self {
        Adam { p, m, v, t }
    }

    /// Copies of the moments and the step count, to resume from.
    pub fn moments(&self) -> (Vec<T>, Vec<T>, i32) {
        (self.m.clone(), self.v.clone(), self.t)
    }

    /// One step: `params -= lr * m_hat / (sqrt(v_hat) + eps)`.
    pub fn step(&mut self, params: &mut [T], grad: &[T]) {
        self.t += 1;
        let b1 = T::from_f64(self.p.beta1);
        let b2 = T::from_f64(self.p.beta2);
        let c1 = T::from_f64(1.0 - self.p.beta1);
        let c2 = T::from_f64(1.0 - self.p.beta2);
        // fold both bias corrections into the step size
        let bc1 = 1.0 - self.p.beta1.powi(self.t);
        let bc2 = 1.0 - self.p.beta2.powi(self.t);
        let lr = T::from_f64(self.p.lr * bc2.sqrt() / bc1);
        let eps = T::from_f64(self.p.eps * bc2.sqrt());
        for (((p, &g), m), v) in params
            .iter_mut()
            .zip(grad)
            .zip(&mut self.m)
            .zip(&mut self.v)
        {
            *m = b1 * *m + c1 * g;
            *v = b2 * *v + c2 * g * g;
            *p -= lr * *m / (v.sqrt() + eps);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn first_step_moves_by_lr_against_the_gradient_sign() {
        let mut a = Adam::<f64>::new(
            AdamParams {
                lr: 0.1,
                ..Default::default()
            },
            2,
        );
        let mut p = vec![1.0, -1.0];
        a.step(&mut p, &[3.0, -0.5]);
        assert!((p[0] - 0.9).abs() < 1e-6 && (p[1] + 0.9).abs() < 1e-6);
    }

    #[test]
    fn minimises_a_quadratic() {
        let mut a = Adam::<f64>::new(
            AdamParams {
                lr: 0.05,
                ..Default::default()
            },
            2,
        );
        let mut p = vec![3.0, -2.0];
        for _ in 0..2000 {
            let g = [2.0 * (p[0] - 1.0), 8.0 * (p[1] + 0.5)];
            a.step(&mut p, &g);
        }
        assert!(
            (p[0] - 1.0).abs() < 1e-3 && (p[1] + 0.5).abs() < 1e-3,
            "{p:?}"
        );
    }
}

//! Element-wise functions with their derivatives side by side: ReLU (hidden
//! layers), softplus (posterior std from rho) and the logistic sigmoid
//! (softplus' derivative).

use crate::real::Real;

/// ReLU in place: `z <- max(z, 0)`. Shape: any.
pub fn relu_forward<T: Real>(z: &mut [T]) {
    for v in z.iter_mut() {
        if *v < T::ZERO {
            *v = T::ZERO;
        }
    }
}

/// ReLU backward in place: `d <- d * [a > 0]`, where `a` is the ReLU output
/// (`a > 0` exactly where the input was positive). `d` and `a` same shape.
pub fn relu_backward<T: Real>(a: &[T], d: &mut [T]) {
    debug_assert_eq!(a.len(), d.len());
    for (dv, &av) in d.iter_mut().zip(a) {
        if av <= T::ZERO {
            *dv = T::ZERO;
        }
    }
}

/// softplus(x) = ln(1 + e^x), computed without overflow.
#[inline]
pub fn softplus<T: Real>(x: T) -> T {
    softplus_and_sigmoid(x).0
}

/// The logistic sigmoid 1 / (1 + e^-x) = d softplus / dx.
#[cfg(test)]
#[inline]
pub fn sigmoid<T: Real>(x: T) -> T {
    softplus_and_sigmoid(x).1
}

/// `(softplus(x), sigmoid(x))` from one exponential.
#[inline]
pub fn softplus_and_sigmoid<T: Real>(x: T) -> (T, T) {
    let neg = x < T::ZERO;
    let e = (if neg { x } else { -x }).exp(); // e^-|x| in (0, 1]
    let sp = if neg { e.ln_1p() } else { x + e.ln_1p() };
    let sg = if neg {
        e / (T::ONE + e)
    } else {
        T::ONE / (T::ONE + e)
    };
    (sp, sg)
}

/// The rho whose softplus is `sigma` (> 0): ln(e^sigma - 1).
pub fn inverse_softplus(sigma: f64) -> f64 {
    if sigma > 30.0 {
        sigma
    } else {
        sigma.exp_m1().ln()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn softplus_is_stable_and_inverts() {
        assert!((softplus(0.0f64) - 2f64.ln()).abs() < 1e-15);
        assert!((softplus(100.0f64) - 100.0).abs() < 1e-12);
        assert!(softplus(-100.0f64) > 0.0);
        for s in [1e-4, 0.01, 0.5, 3.0] {
            assert!((softplus(inverse_softplus(s)) - s).abs() < 1e-12 * s.max(1.0));
        }
    }

    #[test]
    fn sigmoid_is_softplus_derivative() {
        for x in [-30.0f64, -3.0, -0.2, 0.0, 0.7, 4.0, 25.0] {
            let h = 1e-6;
            let fd = (softplus(x + h) - softplus(x - h)) / (2.0 * h);
            assert!((fd - sigmoid(x)).abs() < 1e-8, "x = {x}");
        }
    }

    #[test]
    fn relu_gradient_matches_finite_differences() {
        let z: Vec<f64> = vec![-1.3, -0.2, 0.4, 2.0, -0.05, 0.9];
        let c: Vec<f64> = vec![0.3, -1.0, 0.8, 0.5, 2.0, -0.7];
        let f = |z: &[f64]| {
            let mut a = z.to_vec();
            relu_forward(&mut a);
            a.iter().zip(&c).map(|(a, c)| a * c).sum::<f64>()
        };
        let mut a = z.clone();
        relu_forward(&mut a);
        let mut d = c.clone();
        relu_backward(&a, &mut d);
        for i in 0..z.len() {
            let h = 1e-6;
            let mut zp = z.clone();
            zp[i] += h;
            let mut zm = z.clone();
            zm[i] -= h;
            let fd = (f(&zp) - f(&zm)) / (2.0 * h);
            assert!((fd - d[i]).abs() < 1e-8, "element {i}");
        }
    }
}

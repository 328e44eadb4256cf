//! The deterministic dense layer `y = x W + b`, forward and backward side
//! by side. Weights are stored row-major as `[n_in, n_out]`.

use crate::gemm::matmul;
use crate::real::Real;

/// Forward: `y[rows, n_out] = x[rows, n_in] * w[n_in, n_out] + b[n_out]`.
pub fn dense_forward<T: Real>(
    x: &[T],
    rows: usize,
    n_in: usize,
    n_out: usize,
    w: &[T],
    b: &[T],
    y: &mut [T],
) {
    let y = &mut y[..rows * n_out];
    for row in y.chunks_exact_mut(n_out) {
        row.copy_from_slice(&b[..n_out]);
    }
    matmul(
        rows,
        n_in,
        n_out,
        T::ONE,
        &x[..rows * n_in],
        false,
        w,
        false,
        T::ONE,
        y,
    );
}

/// Backward: given `dy[rows, n_out]` = dL/dy, **adds** dL/dW to
/// `dw[n_in, n_out]` (= x^T dy) and dL/db to `db[n_out]` (column sums), and
/// when `dx` is given writes dL/dx into `dx[rows, n_in]` (= dy W^T).
#[allow(clippy::too_many_arguments)]
pub fn dense_backward<T: Real>(
    x: &[T],
    rows: usize,
    n_in: usize,
    n_out: usize,
    w: &[T],
    dy: &[T],
    dw: &mut [T],
    db: &mut [T],
    dx: Option<&mut [T]>,
) {
    let dy = &dy[..rows * n_out];
    matmul(
        n_in,
        rows,
        n_out,
        T::ONE,
        &x[..rows * n_in],
        true,
        dy,
        false,
        T::ONE,
        dw,
    );
    for row in dy.chunks_exact(n_out) {
        for (g, &d) in db[..n_out].iter_mut().zip(row) {
            *g += d;
        }
    }
    if let Some(dx) = dx {
        matmul(
            rows,
            n_out,
            n_in,
            T::ONE,
            dy,
            false,
            w,
            true,
            T::ZERO,
            &mut dx[..rows * n_in],
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn vals(n: usize, seed: f64) -> Vec<f64> {
        (0..n).map(|i| ((i as f64 + 1.0) * seed).sin()).collect()
    }

    /// L = sum(c .* y): checks dW, db and dx against central differences.
    #[test]
    fn dense_gradients_match_finite_differences() {
        let (rows, n_in, n_out) = (4, 3, 5);
        let x = vals(rows * n_in, 0.7);
        let w = vals(n_in * n_out, 1.3);
        let b = vals(n_out, 2.1);
        let c = vals(rows * n_out, 0.4);
        let loss = |x: &[f64], w: &[f64], b: &[f64]| {
            let mut y = vec![0.0; rows * n_out];
            dense_forward(x, rows, n_in, n_out, w, b, &mut y);
            y.iter().zip(&c).map(|(y, c)| y * c).sum::<f64>()
        };
        let mut dw = vec![0.0; n_in * n_out];
        let mut db = vec![0.0; n_out];
        let mut dx = vec![0.0; rows * n_in];
        dense_backward(
            &x,
            rows,
            n_in,
            n_out,
            &w,
            &c,
            &mut dw,
            &mut db,
            Some(&mut dx),
        );
        let h = 1e-6;
        let fd = |f: &dyn Fn(f64) -> f64| (f(h) - f(-h)) / (2.0 * h);
        for i in 0..w.len() {
            let g = fd(&|e| {
                let mut w2 = w.clone();
                w2[i] += e;
                loss(&x, &w2, &b)
            });
            assert!((g - dw[i]).abs() < 1e-8, "dw[{i}]");
        }
        for i in 0..b.len() {
            let g = fd(&|e| {
                let mut b2 = b.clone();
                b2[i] += e;
                loss(&x, &w, &b2)
            });
            assert!((g - db[i]).abs() < 1e-8, "db[{i}]");
        }
        for i in 0..x.len() {
            let g = fd(&|e| {
                let mut x2 = x.clone();
                x2[i] += e;
                loss(&x2, &w, &b)
            });
            assert!((g - dx[i]).abs() < 1e-8, "dx[{i}]");
        }
    }
}

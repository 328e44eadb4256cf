//! Matrix products for training and the DNN: a bounds-checked, safe front
//! to `matrixmultiply`'s `sgemm` / `dgemm` and the row-major `matmul` the
//! layers call. (The only other `unsafe` of the crate is the SIMD of
//! prediction, on the instruction set `simd.rs` finds: `packed_kernels.rs`
//! and `packed_moments.rs`, `normal_stream.rs` and `rowvec.rs`.)

#![allow(unsafe_code)]

use crate::real::Real;

/// The kernel behind [`Real::gemm_strided`]: one of `sgemm`, `dgemm`.
pub(crate) trait GemmKernel: Copy {
    /// # Safety
    /// The stride patterns must stay inside the pointed-to buffers.
    #[allow(clippy::too_many_arguments)]
    unsafe fn kernel(
        m: usize,
        k: usize,
        n: usize,
        alpha: Self,
        a: *const Self,
        rsa: isize,
        csa: isize,
        b: *const Self,
        rsb: isize,
        csb: isize,
        beta: Self,
        c: *mut Self,
        rsc: isize,
        csc: isize,
    );
}

impl GemmKernel for f32 {
    unsafe fn kernel(
        m: usize,
        k: usize,
        n: usize,
        alpha: f32,
        a: *const f32,
        rsa: isize,
        csa: isize,
        b: *const f32,
        rsb: isize,
        csb: isize,
        beta: f32,
        c: *mut f32,
        rsc: isize,
        csc: isize,
    ) {
        // SAFETY: forwarded from the caller, checked in `gemm_checked`.
        unsafe {
            matrixmultiply::sgemm(m, k, n, alpha, a, rsa, csa, b, rsb, csb, beta, c, rsc, csc)
        }
    }
}

impl GemmKernel for f64 {
    unsafe fn kernel(
        m: usize,
        k: usize,
        n: usize,
        alpha: f64,
        a: *const f64,
        rsa: isize,
        csa: isize,
        b: *const f64,
        rsb: isize,
        csb: isize,
        beta: f64,
        c: *mut f64,
        rsc: isize,
        csc: isize,
    ) {
        // SAFETY: forwarded from the caller, checked in `gemm_checked`.
        unsafe {
            matrixmultiply::dgemm(m, k, n, alpha, a, rsa, csa, b, rsb, csb, beta, c, rsc, csc)
        }
    }
}

/// Largest element index a (rows x cols) stride pattern touches, plus one.
fn extent(rows: usize, cols: usize, (rs, cs): (usize, usize)) -> usize {
    if rows == 0 || cols == 0 {
        0
    } else {
        (rows - 1) * rs + (cols - 1) * cs + 1
    }
}

/// Safe strided GEMM: checks every stride pattern against its slice, then
/// calls the kernel. `C = alpha A B + beta C`.
#[allow(clippy::too_many_arguments)]
pub(crate) fn gemm_checked<T: GemmKernel>(
    m: usize,
    k: usize,
    n: usize,
    alpha: T,
    a: &[T],
    a_strides: (usize, usize),
    b: &[T],
    b_strides: (usize, usize),
    beta: T,
    c: &mut [T],
    c_strides: (usize, usize),
) {
    assert!(extent(m, k, a_strides) <= a.len(), "gemm: A out of bounds");
    assert!(extent(k, n, b_strides) <= b.len(), "gemm: B out of bounds");
    assert!(extent(m, n, c_strides) <= c.len(), "gemm: C out of bounds");
    // C must not alias itself: row-major or column-major with full strides.
    assert!(
        (c_strides.1 == 1 && c_strides.0 >= n) || (c_strides.0 == 1 && c_strides.1 >= m),
        "gemm: C strides alias"
    );
    if m == 0 || n == 0 {
        return;
    }
    // SAFETY: all index patterns were checked against the slice lengths
    // above; `c` is uniquely borrowed and its pattern does not alias.
    unsafe {
        T::kernel(
            m,
            k,
            n,
            alpha,
            a.as_ptr(),
            a_strides.0 as isize,
            a_strides.1 as isize,
            b.as_ptr(),
            b_strides.0 as isize,
            b_strides.1 as isize,
            beta,
            c.as_mut_ptr(),
            c_strides.0 as isize,
            c_strides.1 as isize,
        )
    }
}

/// Row-major product `C[m x n] = alpha op(A) op(B) + beta C`, where
/// `op(A)` is m x k (A is stored k x m when `trans_a`) and `op(B)` is k x n
/// (B stored n x k when `trans_b`). All buffers contiguous, row-major.
#[allow(clippy::too_many_arguments)]
pub(crate) fn matmul<T: Real>(
    m: usize,
    k: usize,
    n: usize,
    alpha: T,
    a: &[T],
    trans_a: bool,
    b: &[T],
    trans_b: bool,
    beta: T,
    c: &mut [T],
) {
    if m == 1 && !trans_b {
        // one row (a single input): a plain vectorisable axpy per row of B
        // beats packing B for the blocked kernel
        gemv_row(k, n, alpha, a, b, beta, c);
        return;
    }
    let a_strides = if trans_a { (1, m) } else { (k, 1) };
    let b_strides = if trans_b { (1, k) } else { (n, 1) };
    T::gemm_strided(m, k, n, alpha, a, a_strides, b, b_strides, beta, c, (n, 1));
}

/// `c[n] = alpha a[k] B[k, n] + beta c` (B row-major, contiguous).
fn gemv_row<T: Real>(k: usize, n: usize, alpha: T, a: &[T], b: &[T], beta: T, c: &mut [T]) {
    let c = &mut c[..n];
    if beta == T::ZERO {
        c.fill(T::ZERO);
    } else if beta != T::ONE {
        for v in c.iter_mut() {
            *v *= beta;
        }
    }
    for (&ap, row) in a[..k].iter().zip(b[..k * n].chunks_exact(n)) {
        let s = alpha * ap;
        for (cv, &bv) in c.iter_mut().zip(row) {
            *cv += s * bv;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn naive(m: usize, k: usize, n: usize, a: &[f64], ta: bool, b: &[f64], tb: bool) -> Vec<f64> {
        let mut c = vec![0.0; m * n];
        for i in 0..m {
            for j in 0..n {
                for p in 0..k {
                    let av = if ta { a[p * m + i] } else { a[i * k + p] };
                    let bv = if tb { b[j * k + p] } else { b[p * n + j] };
                    c[i * n + j] += av * bv;
                }
            }
        }
        c
    }

    #[test]
    fn matmul_matches_naive_for_all_transposes() {
        for (m, k, n) in [(5, 7, 3), (1, 6, 4)] {
            let a: Vec<f64> = (0..m * k).map(|i| (i as f64 * 0.37).sin()).collect();
            let b: Vec<f64> = (0..k * n).map(|i| (i as f64 * 0.91).cos()).collect();
            for ta in [false, true] {
                for tb in [false, true] {
                    let mut c = vec![1.0; m * n];
                    matmul(m, k, n, 2.0, &a, ta, &b, tb, 0.5, &mut c);
                    let r = naive(m, k, n, &a, ta, &b, tb);
                    for (x, y) in c.iter().zip(&r) {
                        assert!((x - (2.0 * y + 0.5)).abs() < 1e-12);
                    }
                }
            }
        }
    }

    #[test]
    #[should_panic(expected = "out of bounds")]
    fn short_buffer_is_caught() {
        let a = vec![0.0f32; 5];
        let b = vec![0.0f32; 6];
        let mut c = vec![0.0f32; 4];
        matmul(2, 3, 2, 1.0, &a, false, &b, false, 0.0, &mut c);
    }
}

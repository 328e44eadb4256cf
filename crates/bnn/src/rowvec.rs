//! One input row through one dense layer, the hot path of the ensemble,
//! MC dropout's shared first layer and moment propagation: `y = b + x W`
//! with `W` row-major `[n_in, n_out]`, as row-wise `axpy`s over contiguous
//! weight rows (no packing: a GEMM library packs `W` on every call, which
//! for one row costs more than the product).
//!
//! The loops are plain Rust compiled twice, once for AVX2 + FMA (chosen at
//! run time, `simd.rs`) and once portable; inputs that are exactly 0 (a
//! ReLU switched them off) are skipped, which is exact (`0 * w` adds 0).

#![allow(unsafe_code)]

use crate::simd::Isa;

/// `y[n_out] = b[n_out] + x[n_in] W[n_in, n_out]`.
#[inline(always)]
fn vecmat_body(x: &[f32], w: &[f32], b: &[f32], y: &mut [f32]) {
    let n_out = b.len();
    y[..n_out].copy_from_slice(b);
    let y = &mut y[..n_out];
    for (&xi, row) in x.iter().zip(w.chunks_exact(n_out)) {
        if xi == 0.0 {
            continue;
        }
        for (yj, &wj) in y.iter_mut().zip(row) {
            *yj += xi * wj;
        }
    }
}

/// One mean-field Gaussian layer: the posterior means and variances of its
/// weights (`[n_in, n_out]`, row-major) and biases (`[n_out]`).
#[derive(Clone, Copy, Debug)]
pub(crate) struct GaussLayer<'a> {
    /// Weight means.
    pub mu: &'a [f32],
    /// Weight variances.
    pub s2: &'a [f32],
    /// Bias means.
    pub mu_b: &'a [f32],
    /// Bias variances.
    pub s2_b: &'a [f32],
}

/// The moments of one mean-field Gaussian layer whose inputs are
/// independent with means `m[n_in]` and variances `v[n_in]`:
///
/// ```text
/// mo_j = mu_b_j + sum_i m_i mu_ij
/// vo_j = s2_b_j + sum_i v_i mu_ij^2 + (m_i^2 + v_i) s2_ij
/// ```
///
/// (`Var(h w) = Var(h) E[w]^2 + E[h^2] Var(w)` for independent `h`, `w`).
/// The outputs are taken in tiles of 32, then 8, then one at a time, each
/// tile's sums kept in registers over every input, each term added by a
/// fused multiply-add (the sums' order is the inputs', whatever the tile,
/// and a fused multiply-add rounds once on every ISA, so every tiling and
/// ISA gives the same bits; without hardware FMA, as on the portable
/// path, the library's `fma` is slow but exact).
#[inline(always)]
fn moments_body(m: &[f32], v: &[f32], w: GaussLayer<'_>, mo: &mut [f32], vo: &mut [f32]) {
    let n_out = w.mu_b.len();
    let mut j = 0;
    while j + 32 <= n_out {
        moments_tile::<32>(j, m, v, w, mo, vo);
        j += 32;
    }
    while j + 8 <= n_out {
        moments_tile::<8>(j, m, v, w, mo, vo);
        j += 8;
    }
    while j < n_out {
        moments_tile::<1>(j, m, v, w, mo, vo);
        j += 1;
    }
}

/// Outputs `j0..j0 + T` of [`moments_body`].
#[inline(always)]
fn moments_tile<const T: usize>(
    j0: usize,
    m: &[f32],
    v: &[f32],
    w: GaussLayer<'_>,
    mo: &mut [f32],
    vo: &mut [f32],
) {
    let n_out = w.mu_b.len();
    let first = |b: &[f32]| -> [f32; T] { *b[j0..].first_chunk::<T>().expect("a tile of T") };
    let mut a = first(w.mu_b);
    let mut c = first(w.s2_b);
    // Row i of W's tile starts at i * n_out + j0: the chunks of n_out from j0.
    let rows = w.mu[j0..].chunks(n_out).zip(w.s2[j0..].chunks(n_out));
    for ((&mi, &vi), (wm, ws)) in m.iter().zip(v).zip(rows) {
        if mi == 0.0 && vi == 0.0 {
            continue;
        }
        let (Some(wm), Some(ws)) = (wm.first_chunk::<T>(), ws.first_chunk::<T>()) else {
            unreachable!("a row holds the tile: j0 + T <= n_out");
        };
        let qi = mi * mi + vi;
        for k in 0..T {
            a[k] = mi.mul_add(wm[k], a[k]);
            c[k] = vi.mul_add(wm[k] * wm[k], qi.mul_add(ws[k], c[k]));
        }
    }
    mo[j0..][..T].copy_from_slice(&a);
    vo[j0..][..T].copy_from_slice(&c);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn vecmat_avx2(x: &[f32], w: &[f32], b: &[f32], y: &mut [f32]) {
    vecmat_body(x, w, b, y)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn moments_avx2(m: &[f32], v: &[f32], w: GaussLayer<'_>, mo: &mut [f32], vo: &mut [f32]) {
    moments_body(m, v, w, mo, vo)
}

/// `y = b + x W` (see the module doc); `w.len() = x.len() * b.len()`.
pub(crate) fn vecmat(isa: Isa, x: &[f32], w: &[f32], b: &[f32], y: &mut [f32]) {
    assert_eq!(w.len(), x.len() * b.len(), "weight shape");
    match isa {
        #[cfg(target_arch = "x86_64")]
        // SAFETY: `isa` comes from `simd::detect`: AVX2 and FMA are present
        Isa::Avx512 | Isa::Avx2 => unsafe { vecmat_avx2(x, w, b, y) },
        Isa::Portable => vecmat_body(x, w, b, y),
    }
}

/// The layer moments of `moments_body`.
pub(crate) fn layer_moments(
    isa: Isa,
    m: &[f32],
    v: &[f32],
    w: GaussLayer<'_>,
    mo: &mut [f32],
    vo: &mut [f32],
) {
    assert!(
        w.mu.len() == m.len() * w.mu_b.len()
            && w.s2.len() == w.mu.len()
            && w.s2_b.len() == w.mu_b.len()
            && v.len() == m.len(),
        "moment shapes"
    );
    match isa {
        #[cfg(target_arch = "x86_64")]
        // SAFETY: `isa` comes from `simd::detect`: AVX2 and FMA are present
        Isa::Avx512 | Isa::Avx2 => unsafe { moments_avx2(m, v, w, mo, vo) },
        Isa::Portable => moments_body(m, v, w, mo, vo),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::layer_dense::dense_forward;
    use crate::simd::available;

    #[test]
    fn vecmat_matches_the_gemm_layer_on_every_isa() {
        let (n_in, n_out) = (7, 21);
        let x: Vec<f32> = (0..n_in)
            .map(|i| if i == 3 { 0.0 } else { (i as f32 * 0.9).sin() })
            .collect();
        let w: Vec<f32> = (0..n_in * n_out).map(|i| (i as f32 * 0.31).cos()).collect();
        let b: Vec<f32> = (0..n_out).map(|i| i as f32 * 0.01).collect();
        let mut want = vec![0.0; n_out];
        dense_forward(&x, 1, n_in, n_out, &w, &b, &mut want);
        for isa in available() {
            let mut y = vec![0.0; n_out];
            vecmat(isa, &x, &w, &b, &mut y);
            for (a, b) in y.iter().zip(&want) {
                assert!((a - b).abs() < 1e-5, "{isa:?}: {a} vs {b}");
            }
        }
    }

    #[test]
    fn layer_moments_match_the_formula_in_f64() {
        let (n_in, n_out) = (5, 18);
        let m: Vec<f32> = (0..n_in).map(|i| (i as f32 * 0.7).sin()).collect();
        let v: Vec<f32> = (0..n_in).map(|i| 0.1 + i as f32 * 0.05).collect();
        let mu: Vec<f32> = (0..n_in * n_out).map(|i| (i as f32 * 0.13).cos()).collect();
        let s2: Vec<f32> = (0..n_in * n_out)
            .map(|i| 0.01 + (i % 7) as f32 * 0.003)
            .collect();
        let mu_b: Vec<f32> = (0..n_out).map(|j| j as f32 * 0.02).collect();
        let s2_b: Vec<f32> = (0..n_out).map(|j| 0.001 * j as f32).collect();
        for isa in available() {
            let (mut mo, mut vo) = (vec![0.0; n_out], vec![0.0; n_out]);
            let w = GaussLayer {
                mu: &mu,
                s2: &s2,
                mu_b: &mu_b,
                s2_b: &s2_b,
            };
            layer_moments(isa, &m, &v, w, &mut mo, &mut vo);
            for j in 0..n_out {
                let (mut em, mut ev) = (mu_b[j] as f64, s2_b[j] as f64);
                for i in 0..n_in {
                    let (a, s, u, q) = (
                        m[i] as f64,
                        v[i] as f64,
                        mu[i * n_out + j] as f64,
                        s2[i * n_out + j] as f64,
                    );
                    em += a * u;
                    ev += s * u * u + (a * a + s) * q;
                }
                assert!((mo[j] as f64 - em).abs() < 1e-5, "{isa:?} mean {j}");
                assert!((vo[j] as f64 - ev).abs() < 1e-5, "{isa:?} var {j}");
            }
        }
    }
}

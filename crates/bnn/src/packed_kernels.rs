//! The instruction-set-specific inner loops of `packed_moments.rs`: the
//! multiply-adds of one panel over one row block, and the store of a
//! block's sampled activations in the blocked layout the next layer reads.
//! A portable build serves every CPU; AVX2 + FMA and AVX-512F builds hold
//! the accumulators in vector registers.

#![allow(unsafe_code)]

/// Output units per panel.
pub(crate) const NR: usize = 16;

/// One panel's accumulators: `[row][unit of the panel]`.
pub(crate) type Acc<const M: usize> = [[f32; NR]; M];

/// The inner loops of one instruction set.
pub(crate) trait PanelKernel {
    /// Adds, for every live unit `k` in `ks` (the block's `M` values of `x`
    /// and then of `x^2` at `xs[2 M k..]`), `x W_mu[k]` to `am` and
    /// `x^2 W_var[k]` to `av`, `W` being one panel `wp` (`[k][mu 16 | var 16]`).
    ///
    /// # Safety
    /// The CPU has the kernel's instruction set.
    unsafe fn panel<const M: usize>(
        xs: &[f32],
        ks: &[u32],
        wp: &[f32],
        am: &mut Acc<M>,
        av: &mut Acc<M>,
    );

    /// Writes units `j0 .. j0 + width` of the block's activations `z` into
    /// `out`, the block's share of the blocked layout: per unit its `M`
    /// values, then their `M` squares.
    ///
    /// # Safety
    /// The CPU has the kernel's instruction set.
    #[inline(always)]
    unsafe fn store_blocked<const M: usize>(z: &Acc<M>, j0: usize, width: usize, out: &mut [f32]) {
        store_blocked_scalar(z, j0, width, out)
    }
}

/// [`PanelKernel::store_blocked`] in plain Rust.
#[inline(always)]
fn store_blocked_scalar<const M: usize>(z: &Acc<M>, j0: usize, width: usize, out: &mut [f32]) {
    for j in 0..width {
        let o = &mut out[(j0 + j) * 2 * M..(j0 + j + 1) * 2 * M];
        for r in 0..M {
            let v = z[r][j];
            o[r] = v;
            o[M + r] = v * v;
        }
    }
}

/// Plain Rust, unfused multiply-adds: for CPUs without the kernels below.
pub(crate) struct Portable;

impl PanelKernel for Portable {
    unsafe fn panel<const M: usize>(
        xs: &[f32],
        ks: &[u32],
        wp: &[f32],
        am: &mut Acc<M>,
        av: &mut Acc<M>,
    ) {
        for &k in ks {
            let k = k as usize;
            let x = &xs[k * 2 * M..(k + 1) * 2 * M];
            let (wm, wv) = wp[k * 2 * NR..(k + 1) * 2 * NR].split_at(NR);
            for r in 0..M {
                let (a, a2) = (x[r], x[M + r]);
                for j in 0..NR {
                    am[r][j] += a * wm[j];
                    av[r][j] += a2 * wv[j];
                }
            }
        }
    }
}

#[cfg(target_arch = "x86_64")]
pub(crate) mod x86 {
    //! The x86-64 kernels. Every raw load and store below reads or writes
    //! 16 (or 8) `f32` of an array or of a slice bounds-checked to that
    //! length just before.

    use super::{Acc, NR, PanelKernel, store_blocked_scalar};
    use std::arch::x86_64::*;

    /// AVX-512F: a panel row is one 16-lane register; up to 8 rows, so 16
    /// accumulators.
    pub(crate) struct Avx512;

    impl PanelKernel for Avx512 {
        #[target_feature(enable = "avx512f")]
        unsafe fn panel<const M: usize>(
            xs: &[f32],
            ks: &[u32],
            wp: &[f32],
            am: &mut Acc<M>,
            av: &mut Acc<M>,
        ) {
            // SAFETY: see the module doc.
            let mut m: [__m512; M] =
                std::array::from_fn(|r| unsafe { _mm512_loadu_ps(am[r].as_ptr()) });
            let mut v: [__m512; M] =
                std::array::from_fn(|r| unsafe { _mm512_loadu_ps(av[r].as_ptr()) });
            for &k in ks {
                let k = k as usize;
                let x = &xs[k * 2 * M..(k + 1) * 2 * M];
                let w = &wp[k * 2 * NR..(k + 1) * 2 * NR];
                // SAFETY: see the module doc.
                let (wm, wv) = unsafe {
                    (
                        _mm512_loadu_ps(w.as_ptr()),
                        _mm512_loadu_ps(w[NR..].as_ptr()),
                    )
                };
                for r in 0..M {
                    m[r] = _mm512_fmadd_ps(_mm512_set1_ps(x[r]), wm, m[r]);
                    v[r] = _mm512_fmadd_ps(_mm512_set1_ps(x[M + r]), wv, v[r]);
                }
            }
            for r in 0..M {
                // SAFETY: see the module doc.
                unsafe {
                    _mm512_storeu_ps(am[r].as_mut_ptr(), m[r]);
                    _mm512_storeu_ps(av[r].as_mut_ptr(), v[r]);
                }
            }
        }

        /// Full 8-row blocks of a full panel: an 8 x 16 transpose in three
        /// rounds of two-source permutes (rows paired, then 64-bit pairs,
        /// then 128-bit quads), so each unit's 8 rows land in one half of
        /// a register; the squares are taken after the transpose.
        #[target_feature(enable = "avx512f")]
        unsafe fn store_blocked<const M: usize>(
            z: &Acc<M>,
            j0: usize,
            width: usize,
            out: &mut [f32],
        ) {
            if M != 8 || width != NR {
                return store_blocked_scalar(z, j0, width, out);
            }
            let out = &mut out[j0 * 16..(j0 + NR) * 16];
            // SAFETY: see the module doc (M == 8 rows of 16).
            let r: [__m512; 8] = std::array::from_fn(|i| unsafe { _mm512_loadu_ps(z[i].as_ptr()) });
            let idx = |v: [i32; 16]| unsafe { _mm512_loadu_si512(v.as_ptr().cast()) };
            // round 1: rows (2i, 2i+1) interleaved, units 0-7 and 8-15
            let lo = idx([0, 16, 1, 17, 2, 18, 3, 19, 4, 20, 5, 21, 6, 22, 7, 23]);
            let hi = idx([8, 24, 9, 25, 10, 26, 11, 27, 12, 28, 13, 29, 14, 30, 15, 31]);
            let a: [__m512; 8] = std::array::from_fn(|i| {
                let (p, q) = (r[2 * (i / 2)], r[2 * (i / 2) + 1]);
                _mm512_permutex2var_ps(p, if i % 2 == 0 { lo } else { hi }, q)
            });
            // a[0] = rows 0,1 units 0-7; a[1] = rows 0,1 units 8-15; a[2],
            // a[3] rows 2,3; ... round 2: 64-bit pairs of rows (0,1)+(2,3)
            let lo = idx([0, 1, 16, 17, 2, 3, 18, 19, 4, 5, 20, 21, 6, 7, 22, 23]);
            let hi = idx([8, 9, 24, 25, 10, 11, 26, 27, 12, 13, 28, 29, 14, 15, 30, 31]);
            let b: [__m512; 8] = std::array::from_fn(|i| {
                // i: bit 2 = rows 4-7, bit 1 = units 8-15, bit 0 = upper 4 units
                let (base, half) = (4 * (i / 4), (i / 2) % 2);
                let (p, q) = (a[base + half], a[base + 2 + half]);
                _mm512_permutex2var_ps(p, if i % 2 == 0 { lo } else { hi }, q)
            });
            // b[i]: 4 units x rows (0-3 or 4-7); round 3: 128-bit quads of
            // rows 0-3 and 4-7 side by side, two units per register
            let lo = idx([0, 1, 2, 3, 16, 17, 18, 19, 4, 5, 6, 7, 20, 21, 22, 23]);
            let hi = idx([8, 9, 10, 11, 24, 25, 26, 27, 12, 13, 14, 15, 28, 29, 30, 31]);
            for i in 0..8 {
                // output i holds units 2i, 2i+1: from b[(2i / 4)] and b[4 + 2i / 4]
                let g = i / 2;
                let c = _mm512_permutex2var_ps(b[g], if i % 2 == 0 { lo } else { hi }, b[4 + g]);
                let sq = _mm512_mul_ps(c, c);
                // unit 2i: values then squares; unit 2i+1 likewise
                let o = &mut out[i * 32..(i + 1) * 32];
                // SAFETY: see the module doc (o is 32 long).
                unsafe {
                    _mm256_storeu_ps(o.as_mut_ptr(), _mm512_castps512_ps256(c));
                    _mm256_storeu_ps(o[8..].as_mut_ptr(), _mm512_castps512_ps256(sq));
                    _mm256_storeu_ps(o[16..].as_mut_ptr(), upper(c));
                    _mm256_storeu_ps(o[24..].as_mut_ptr(), upper(sq));
                }
            }
        }
    }

    /// The upper 8 lanes of `v`.
    #[target_feature(enable = "avx512f")]
    #[inline]
    fn upper(v: __m512) -> __m256 {
        _mm256_castpd_ps(_mm512_extractf64x4_pd::<1>(_mm512_castps_pd(v)))
    }

    /// AVX2 + FMA: a panel row is two 8-lane registers; up to 3 rows, so
    /// 12 accumulators.
    pub(crate) struct Avx2;

    impl PanelKernel for Avx2 {
        #[target_feature(enable = "avx2,fma")]
        unsafe fn panel<const M: usize>(
            xs: &[f32],
            ks: &[u32],
            wp: &[f32],
            am: &mut Acc<M>,
            av: &mut Acc<M>,
        ) {
            // SAFETY: see the module doc.
            let load2 = |a: &[f32]| {
                let a = &a[..NR];
                unsafe {
                    [
                        _mm256_loadu_ps(a.as_ptr()),
                        _mm256_loadu_ps(a[8..].as_ptr()),
                    ]
                }
            };
            let mut m: [[__m256; 2]; M] = std::array::from_fn(|r| load2(&am[r]));
            let mut v: [[__m256; 2]; M] = std::array::from_fn(|r| load2(&av[r]));
            for &k in ks {
                let k = k as usize;
                let x = &xs[k * 2 * M..(k + 1) * 2 * M];
                let w = &wp[k * 2 * NR..(k + 1) * 2 * NR];
                let (wm, wv) = (load2(w), load2(&w[NR..]));
                for r in 0..M {
                    let (a, a2) = (_mm256_set1_ps(x[r]), _mm256_set1_ps(x[M + r]));
                    for h in 0..2 {
                        m[r][h] = _mm256_fmadd_ps(a, wm[h], m[r][h]);
                        v[r][h] = _mm256_fmadd_ps(a2, wv[h], v[r][h]);
                    }
                }
            }
            for r in 0..M {
                // SAFETY: see the module doc.
                unsafe {
                    _mm256_storeu_ps(am[r].as_mut_ptr(), m[r][0]);
                    _mm256_storeu_ps(am[r][8..].as_mut_ptr(), m[r][1]);
                    _mm256_storeu_ps(av[r].as_mut_ptr(), v[r][0]);
                    _mm256_storeu_ps(av[r][8..].as_mut_ptr(), v[r][1]);
                }
            }
        }
    }
}

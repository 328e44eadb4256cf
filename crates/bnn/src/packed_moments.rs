//! The prediction hot path: the local-reparameterisation moments
//! `m = h W_mu + b_mu` and `v = h^2 W_var + b_var` of one mean-field
//! Gaussian layer, computed in one pass over the activations on weights
//! packed once per [`Predictor`](crate::Predictor), then either stored or
//! turned straight into the sampled activations `z = m + sqrt(v) eps`.
//!
//! Packing: the output units are cut into panels of [`NR`] = 16; per panel
//! and input unit `k` the 16 means of row `k` of `W_mu` and then the 16
//! variances of `W_var` are stored side by side (zero-padded past
//! `n_out`), so one input unit's share of a panel is one contiguous
//! 128-byte read and no per-call packing of the weights is needed.
//!
//! Rows (MC samples) are taken in blocks of `MR` (8 with AVX-512: 16
//! accumulators of 16 lanes), then 4, 2, 1 for the rest. Between hidden
//! layers the activations stay in the **blocked layout** the kernel reads:
//! the block of `M` rows starting at row `r0` holds, from offset
//! `2 r0 width`, per unit its `M` values and then their `M` squares. Units
//! that are 0 in every row of a block (switched off by the ReLU in every
//! sample) are skipped. That is exact, not an approximation: a dropped
//! term is `0 * w = 0` and adding 0 leaves an accumulator unchanged
//! (weights are finite), so the result is the same bytes with or without
//! the skip.
//!
//! The inner loops live in `packed_kernels.rs`, one per instruction set
//! (AVX-512F, AVX2 + FMA, portable), chosen once at run time (`simd.rs`). The x86
//! builds fuse each multiply-add (one rounding); the portable one does
//! not, so the last bits of a prediction may differ between machines,
//! never between runs on one.

#![allow(unsafe_code)]

use crate::packed_kernels::{Acc, NR, PanelKernel, Portable};
use crate::simd::{Isa, detect};

/// One mean-field Gaussian layer's means and variances, packed.
#[derive(Clone, Debug)]
pub(crate) struct PackedLayer {
    n_in: usize,
    n_out: usize,
    /// `[panel][k][mu 16 | var 16]`.
    w: Vec<f32>,
    /// `[panel][mu 16 | var 16]`.
    b: Vec<f32>,
    isa: Isa,
}

/// Reusable buffers: a row-major input block in the blocked layout, and
/// the live units of a block.
#[derive(Clone, Debug, Default)]
pub(crate) struct Scratch {
    x: Vec<f32>,
    k: Vec<u32>,
}

/// Where a layer's pre-activation moments come from.
#[derive(Clone, Copy)]
pub(crate) enum Source<'a> {
    /// Products with the activations `h`, row-major `[rows, n_in]`.
    RowMajor(&'a [f32]),
    /// Products with activations in the blocked layout.
    Blocked(&'a [f32]),
    /// No products: the moments are given, `m` and `v` `[inputs, n_out]`,
    /// row `r` taking those of input `r / n`.
    Shared {
        m: &'a [f32],
        v: &'a [f32],
        n: usize,
    },
}

/// What becomes of a row's moments.
pub(crate) enum Epilogue<'a> {
    /// Store them: `m`, `v` row-major `[rows, n_out]`.
    Moments { m: &'a mut [f32], v: &'a mut [f32] },
    /// Store `z = m + sqrt(v) eps` (ReLU'd when `relu`), `eps` row-major
    /// `[rows, n_out]`, into `out`: in the blocked layout (`2 rows n_out`
    /// values) when `blocked`, else row-major.
    Sample {
        eps: &'a [f32],
        relu: bool,
        blocked: bool,
        out: &'a mut [f32],
    },
}

impl PackedLayer {
    /// Packs `w_mu`, `w_var` (row-major `[n_in, n_out]`) and the biases.
    pub(crate) fn new(
        n_in: usize,
        n_out: usize,
        w_mu: &[f32],
        w_var: &[f32],
        b_mu: &[f32],
        b_var: &[f32],
    ) -> Self {
        let panels = n_out.div_ceil(NR);
        let mut w = vec![0.0; panels * n_in * 2 * NR];
        let mut b = vec![0.0; panels * 2 * NR];
        for p in 0..panels {
            let cols = (p * NR)..(n_out.min((p + 1) * NR));
            let width = cols.len();
            for k in 0..n_in {
                let at = (p * n_in + k) * 2 * NR;
                let row = k * n_out + cols.start;
                w[at..at + width].copy_from_slice(&w_mu[row..row + width]);
                w[at + NR..at + NR + width].copy_from_slice(&w_var[row..row + width]);
            }
            b[p * 2 * NR..p * 2 * NR + width].copy_from_slice(&b_mu[cols.clone()]);
            b[p * 2 * NR + NR..p * 2 * NR + NR + width].copy_from_slice(&b_var[cols]);
        }
        PackedLayer {
            n_in,
            n_out,
            w,
            b,
            isa: detect(),
        }
    }

    /// Runs the layer on `rows` rows of `src`; see [`Source`], [`Epilogue`].
    ///
    /// # Panics
    /// When a buffer is shorter than `rows` rows (a bug in the caller).
    pub(crate) fn apply(
        &self,
        src: Source<'_>,
        rows: usize,
        scratch: &mut Scratch,
        ep: Epilogue<'_>,
    ) {
        let (i, o) = (self.n_in, self.n_out);
        let ok = match src {
            Source::RowMajor(h) => h.len() >= rows * i,
            Source::Blocked(h) => h.len() >= 2 * rows * i,
            Source::Shared { m, v, n } => {
                n > 0 && m.len() >= rows.div_ceil(n) * o && v.len() >= rows.div_ceil(n) * o
            }
        };
        assert!(ok, "packed layer: input too short");
        let ok = match &ep {
            Epilogue::Moments { m, v } => m.len() >= rows * o && v.len() >= rows * o,
            Epilogue::Sample {
                eps, blocked, out, ..
            } => eps.len() >= rows * o && out.len() >= rows * o * if *blocked { 2 } else { 1 },
        };
        assert!(ok, "packed layer: output too short");
        let want = i * 2 * MR_MAX;
        if scratch.x.len() < want {
            scratch.x.resize(want, 0.0);
        }
        if scratch.k.len() < i {
            scratch.k.resize(i, 0);
        }
        let mut ep = ep;
        match self.isa {
            #[cfg(target_arch = "x86_64")]
            // SAFETY: `detect` found AVX-512F on this CPU.
            Isa::Avx512 => unsafe { self.run_avx512(src, rows, scratch, &mut ep) },
            #[cfg(target_arch = "x86_64")]
            // SAFETY: `detect` found AVX2 and FMA on this CPU.
            Isa::Avx2 => unsafe { self.run_avx2(src, rows, scratch, &mut ep) },
            Isa::Portable => self.run::<Portable, 4>(src, rows, scratch, &mut ep),
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f,avx2,fma")]
    fn run_avx512(&self, src: Source<'_>, rows: usize, s: &mut Scratch, ep: &mut Epilogue<'_>) {
        self.run::<crate::packed_kernels::x86::Avx512, 8>(src, rows, s, ep)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    fn run_avx2(&self, src: Source<'_>, rows: usize, s: &mut Scratch, ep: &mut Epilogue<'_>) {
        self.run::<crate::packed_kernels::x86::Avx2, 3>(src, rows, s, ep)
    }

    /// All row blocks: `MR` rows at a time, then blocks of 4, 2, 1.
    #[inline(always)]
    fn run<K: PanelKernel, const MR: usize>(
        &self,
        src: Source<'_>,
        rows: usize,
        s: &mut Scratch,
        ep: &mut Epilogue<'_>,
    ) {
        let mut r0 = 0;
        while r0 < rows {
            let left = rows - r0;
            r0 += if left >= MR {
                self.block::<K, MR>(src, r0, s, ep)
            } else if MR > 4 && left >= 4 {
                self.block::<K, 4>(src, r0, s, ep)
            } else if MR > 2 && left >= 2 {
                self.block::<K, 2>(src, r0, s, ep)
            } else {
                self.block::<K, 1>(src, r0, s, ep)
            };
        }
    }

    /// Rows `r0 .. r0 + M`; returns `M`.
    #[inline(always)]
    fn block<K: PanelKernel, const M: usize>(
        &self,
        src: Source<'_>,
        r0: usize,
        s: &mut Scratch,
        ep: &mut Epilogue<'_>,
    ) -> usize {
        let (n_in, n_out) = (self.n_in, self.n_out);
        let xs: &[f32] = match src {
            Source::RowMajor(h) => {
                // into the blocked layout
                let xs = &mut s.x[..n_in * 2 * M];
                for r in 0..M {
                    for (k, &x) in h[(r0 + r) * n_in..(r0 + r + 1) * n_in].iter().enumerate() {
                        xs[k * 2 * M + r] = x;
                        xs[k * 2 * M + M + r] = x * x;
                    }
                }
                &s.x[..n_in * 2 * M]
            }
            Source::Blocked(h) => &h[2 * r0 * n_in..2 * (r0 + M) * n_in],
            Source::Shared { .. } => &[],
        };
        // the units live in some row of the block (-0.0 counts as 0)
        let mut kept = 0;
        for (k, x) in xs.chunks_exact(2 * M).enumerate() {
            let bits = x[..M].iter().fold(0u32, |a, v| a | v.to_bits()) & 0x7fff_ffff;
            s.k[kept] = k as u32;
            kept += (bits != 0) as usize;
        }
        let ks = &s.k[..kept];
        let panel_len = n_in * 2 * NR;
        for (p, (wp, bp)) in self
            .w
            .chunks_exact(panel_len)
            .zip(self.b.chunks_exact(2 * NR))
            .enumerate()
        {
            let j0 = p * NR;
            let width = NR.min(n_out - j0);
            let mut am: Acc<M> = [[0.0; NR]; M];
            let mut av: Acc<M> = [[0.0; NR]; M];
            if let Source::Shared { m, v, n } = src {
                for r in 0..M {
                    let at = (r0 + r) / n * n_out + j0;
                    am[r][..width].copy_from_slice(&m[at..at + width]);
                    av[r][..width].copy_from_slice(&v[at..at + width]);
                }
            } else {
                for r in 0..M {
                    am[r].copy_from_slice(&bp[..NR]);
                    av[r].copy_from_slice(&bp[NR..]);
                }
                // SAFETY: `apply` dispatched to `K` only after checking that
                // this CPU has `K`'s instruction set.
                unsafe { K::panel::<M>(xs, ks, wp, &mut am, &mut av) };
            }
            match ep {
                Epilogue::Moments { m, v } => {
                    for r in 0..M {
                        let at = (r0 + r) * n_out + j0;
                        m[at..at + width].copy_from_slice(&am[r][..width]);
                        v[at..at + width].copy_from_slice(&av[r][..width]);
                    }
                }
                Epilogue::Sample {
                    eps,
                    relu,
                    blocked,
                    out,
                } => {
                    for r in 0..M {
                        let at = (r0 + r) * n_out + j0;
                        let e = &eps[at..at + width];
                        for j in 0..width {
                            let z = am[r][j] + av[r][j].sqrt() * e[j];
                            am[r][j] = if *relu && z < 0.0 { 0.0 } else { z };
                        }
                    }
                    if *blocked {
                        let o = &mut out[2 * r0 * n_out..2 * (r0 + M) * n_out];
                        // SAFETY: as for `panel` above.
                        unsafe { K::store_blocked::<M>(&am, j0, width, o) };
                    } else {
                        for (r, z) in am.iter().enumerate() {
                            let at = (r0 + r) * n_out + j0;
                            out[at..at + width].copy_from_slice(&z[..width]);
                        }
                    }
                }
            }
        }
        M
    }
}

/// Most rows a block takes (the AVX-512 kernel's).
const MR_MAX: usize = 8;

#[cfg(test)]
mod tests {
    use super::*;

    fn vals(n: usize, f: f32, off: f32) -> Vec<f32> {
        (0..n).map(|i| ((i as f32 + off) * f).sin()).collect()
    }

    /// A layer's `[w_mu, w_var, b_mu, b_var]` (variances positive).
    fn layer(n_in: usize, n_out: usize, off: f32) -> [Vec<f32>; 4] {
        [
            vals(n_in * n_out, 0.7, off),
            vals(n_in * n_out, 0.3, off + 1.0)
                .iter()
                .map(|w| w * w)
                .collect(),
            vals(n_out, 1.3, off + 2.0),
            vals(n_out, 0.9, off + 3.0).iter().map(|w| w * w).collect(),
        ]
    }

    fn pack(l: &[Vec<f32>; 4], n_in: usize, n_out: usize, isa: Isa) -> PackedLayer {
        let mut p = PackedLayer::new(n_in, n_out, &l[0], &l[1], &l[2], &l[3]);
        p.isa = isa;
        p
    }

    /// Moments by the direct formula in f64.
    fn direct(
        h: &[f32],
        rows: usize,
        n_in: usize,
        n_out: usize,
        l: &[Vec<f32>; 4],
    ) -> [Vec<f64>; 2] {
        let (mut m, mut v) = (vec![0.0; rows * n_out], vec![0.0; rows * n_out]);
        for r in 0..rows {
            for j in 0..n_out {
                m[r * n_out + j] = l[2][j] as f64;
                v[r * n_out + j] = l[3][j] as f64;
                for k in 0..n_in {
                    let x = h[r * n_in + k] as f64;
                    m[r * n_out + j] += x * l[0][k * n_out + j] as f64;
                    v[r * n_out + j] += x * x * l[1][k * n_out + j] as f64;
                }
            }
        }
        [m, v]
    }

    /// A ReLU'd input: about half the entries 0, unit 1 dead in every row.
    fn relu_input(rows: usize, n_in: usize) -> Vec<f32> {
        vals(rows * n_in, 0.41, 0.5)
            .iter()
            .enumerate()
            .map(|(i, &x)| if x < 0.0 || i % n_in == 1 { 0.0 } else { x })
            .collect()
    }

    fn moments(p: &PackedLayer, src: Source<'_>, rows: usize) -> [Vec<f32>; 2] {
        let (mut m, mut v) = (vec![0.0; rows * p.n_out], vec![0.0; rows * p.n_out]);
        let ep = Epilogue::Moments {
            m: &mut m,
            v: &mut v,
        };
        p.apply(src, rows, &mut Scratch::default(), ep);
        [m, v]
    }

    fn sample(
        p: &PackedLayer,
        src: Source<'_>,
        rows: usize,
        eps: &[f32],
        relu: bool,
        blocked: bool,
    ) -> Vec<f32> {
        let mut out = vec![f32::NAN; rows * p.n_out * if blocked { 2 } else { 1 }];
        let ep = Epilogue::Sample {
            eps,
            relu,
            blocked,
            out: &mut out,
        };
        p.apply(src, rows, &mut Scratch::default(), ep);
        out
    }

    /// Ragged sizes (panel and row-block remainders), every instruction
    /// set: the moments against f64, the samples against `m + sqrt(v) eps`.
    #[test]
    fn moments_and_samples_match_the_direct_formula() {
        for (rows, n_in, n_out) in [(1, 19, 256), (30, 37, 33), (15, 16, 1), (7, 5, 16)] {
            let l = layer(n_in, n_out, 0.0);
            let h = relu_input(rows, n_in);
            let [dm, dv] = direct(&h, rows, n_in, n_out, &l);
            let eps = vals(rows * n_out, 0.57, 4.0);
            for isa in crate::simd::available() {
                let p = pack(&l, n_in, n_out, isa);
                let [m, v] = moments(&p, Source::RowMajor(&h), rows);
                for i in 0..rows * n_out {
                    assert!((m[i] as f64 - dm[i]).abs() < 1e-4, "{isa:?} m[{i}]");
                    assert!((v[i] as f64 - dv[i]).abs() < 1e-4, "{isa:?} v[{i}]");
                }
                for relu in [false, true] {
                    let z = sample(&p, Source::RowMajor(&h), rows, &eps, relu, false);
                    for i in 0..rows * n_out {
                        let want = m[i] + v[i].sqrt() * eps[i];
                        let want = if relu { want.max(0.0) } else { want };
                        assert_eq!(z[i], want, "{isa:?} z[{i}]");
                    }
                }
            }
        }
    }

    /// A layer writing the blocked layout feeds the next layer exactly as
    /// its row-major output does (full 8 x 16 transposes and ragged tails).
    #[test]
    fn blocked_layout_round_trips_into_the_next_layer() {
        for (rows, n_in, mid, n_out) in [(30, 19, 128, 20), (13, 7, 33, 5), (1, 3, 16, 1)] {
            let (la, lb) = (layer(n_in, mid, 0.0), layer(mid, n_out, 5.0));
            let x = vals(rows * n_in, 0.83, 0.1);
            let (ea, eb) = (vals(rows * mid, 0.57, 4.0), vals(rows * n_out, 0.61, 9.0));
            for isa in crate::simd::available() {
                let (a, b) = (pack(&la, n_in, mid, isa), pack(&lb, mid, n_out, isa));
                let flat = sample(&a, Source::RowMajor(&x), rows, &ea, true, false);
                let blocked = sample(&a, Source::RowMajor(&x), rows, &ea, true, true);
                assert!(flat.contains(&0.0), "the ReLU switched units off");
                let want = sample(&b, Source::RowMajor(&flat), rows, &eb, false, false);
                let got = sample(&b, Source::Blocked(&blocked), rows, &eb, false, false);
                assert_eq!(got, want, "{isa:?} rows {rows}");
            }
        }
    }

    /// Shared moments: every row of input `i` samples around input `i`'s
    /// moments.
    #[test]
    fn shared_moments_sample_per_input() {
        let (inputs, n, n_out) = (3, 5, 20);
        let l = layer(4, n_out, 0.0);
        let m = vals(inputs * n_out, 0.3, 0.0);
        let v: Vec<f32> = vals(inputs * n_out, 0.7, 1.0)
            .iter()
            .map(|x| x * x)
            .collect();
        let eps = vals(inputs * n * n_out, 0.57, 4.0);
        for isa in crate::simd::available() {
            let p = pack(&l, 4, n_out, isa);
            let src = Source::Shared { m: &m, v: &v, n };
            let z = sample(&p, src, inputs * n, &eps, false, false);
            for r in 0..inputs * n {
                for j in 0..n_out {
                    let (i, at) = (r / n * n_out + j, r * n_out + j);
                    assert_eq!(z[at], m[i] + v[i].sqrt() * eps[at], "{isa:?}");
                }
            }
        }
    }

    /// Skipping dead units changes no bit: the same layer with the dead
    /// units' inputs and weight rows removed by hand gives the same bytes.
    #[test]
    fn skipping_dead_units_is_exact() {
        let (rows, n_in, n_out) = (8, 24, 16);
        let l = layer(n_in, n_out, 0.0);
        let mut h = vals(rows * n_in, 0.41, 0.5);
        for r in 0..rows {
            for k in (0..n_in).step_by(3) {
                h[r * n_in + k] = if r % 2 == 0 { 0.0 } else { -0.0 };
            }
        }
        let live: Vec<usize> = (0..n_in).filter(|k| k % 3 != 0).collect();
        let hl: Vec<f32> = (0..rows)
            .flat_map(|r| live.iter().map(move |&k| (r, k)))
            .map(|(r, k)| h[r * n_in + k])
            .collect();
        let pick = |w: &[f32]| -> Vec<f32> {
            live.iter()
                .flat_map(|&k| w[k * n_out..(k + 1) * n_out].to_vec())
                .collect()
        };
        let cut = [pick(&l[0]), pick(&l[1]), l[2].clone(), l[3].clone()];
        for isa in crate::simd::available() {
            let full = pack(&l, n_in, n_out, isa);
            let cut = pack(&cut, live.len(), n_out, isa);
            assert_eq!(
                moments(&full, Source::RowMajor(&h), rows),
                moments(&cut, Source::RowMajor(&hl), rows),
                "{isa:?}"
            );
        }
    }
}

//! The prediction path's source of standard normals, 16 at a time.
//!
//! Eight xoshiro256++ generators run side by side: lane 0 is seeded from
//! the seed by SplitMix64 (as `rand`'s `seed_from_u64` does), lane `l` is
//! lane 0 jumped `l` times by 2^128 steps, so the lanes never overlap. Each
//! step gives eight 64-bit outputs, that is sixteen 32-bit candidates of
//! the exact ziggurat of `normal.rs` (low half first). The fast path takes
//! all sixteen at once (AVX-512: one register, the layer edges looked up
//! by in-register permutes; AVX2: two registers and gathers); the about 1 % it refuses are resolved one by one, in lane
//! order, by the ziggurat's slow path with bits from a ninth xoshiro256++
//! stream the generator owns. The portable, AVX2 and AVX-512 builds do the
//! same integer and IEEE operations, so they give the same bytes (a test
//! holds them to it).
//!
//! Same seed and same sequence of fill lengths, same values: a fill of
//! `len` normals takes `ceil(len / 16)` steps, dropping the unused
//! candidates of the last.

#![allow(unsafe_code)]

use rand::SeedableRng;
use rand::rngs::Xoshiro256PlusPlus;

use crate::normal::{candidate, fast, slow, tables};
use crate::simd::{Isa, detect};

/// Generators run side by side.
const LANES: usize = 8;
/// Normals per step.
const STEP: usize = 2 * LANES;
/// The xoshiro256 jump polynomial (2^128 steps), from Blackman and Vigna.
const JUMP: [u64; 4] = [
    0x180e_c6d3_3cfd_0aba,
    0xd5a6_1266_f0c9_392c,
    0xa958_2618_e03f_c9aa,
    0x39ab_dc45_29b1_661c,
];

/// SplitMix64, the seed expander of `rand`'s `seed_from_u64`.
fn splitmix64(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// One xoshiro256++ step of one generator.
fn next(s: &mut [u64; 4]) -> u64 {
    let out = s[0].wrapping_add(s[3]).rotate_left(23).wrapping_add(s[0]);
    let t = s[1] << 17;
    s[2] ^= s[0];
    s[3] ^= s[1];
    s[1] ^= s[2];
    s[0] ^= s[3];
    s[2] ^= t;
    s[3] = s[3].rotate_left(45);
    out
}

/// Advances one generator by 2^128 steps.
fn jump(s: &mut [u64; 4]) {
    let mut acc = [0u64; 4];
    for word in JUMP {
        for b in 0..64 {
            if word & (1 << b) != 0 {
                for (a, v) in acc.iter_mut().zip(s.iter()) {
                    *a ^= v;
                }
            }
            next(s);
        }
    }
    *s = acc;
}

/// A seeded stream of standard normals (see the module doc).
#[derive(Clone, Debug)]
pub(crate) struct NormalStream {
    /// `s[word][lane]`.
    s: [[u64; LANES]; 4],
    /// Bits for the candidates the fast path refuses.
    side: Xoshiro256PlusPlus,
    isa: Isa,
}

impl NormalStream {
    pub(crate) fn new(seed: u64) -> Self {
        let mut sm = seed;
        let mut g = [0u64; 4];
        for w in &mut g {
            *w = splitmix64(&mut sm);
        }
        // lane-major first, then transposed to word-major
        let lanes: [[u64; 4]; LANES] = std::array::from_fn(|_| {
            let lane = g;
            jump(&mut g);
            lane
        });
        let s: [[u64; LANES]; 4] = std::array::from_fn(|w| std::array::from_fn(|l| lanes[l][w]));
        NormalStream {
            s,
            side: Xoshiro256PlusPlus::seed_from_u64(splitmix64(&mut sm)),
            isa: detect(),
        }
    }

    /// Fills `out` with independent standard normal draws.
    pub(crate) fn fill(&mut self, out: &mut [f32]) {
        match self.isa {
            #[cfg(target_arch = "x86_64")]
            // SAFETY: `detect` found AVX-512F on this CPU.
            Isa::Avx512 => unsafe { self.fill_avx512(out) },
            #[cfg(target_arch = "x86_64")]
            // SAFETY: `detect` found AVX2 (and FMA) on this CPU.
            Isa::Avx2 => unsafe { self.fill_avx2(out) },
            Isa::Portable => self.fill_portable(out),
        }
    }

    /// One step of the eight lanes: sixteen candidates.
    fn step(&mut self) -> [u32; STEP] {
        let mut bits = [0u32; STEP];
        for l in 0..LANES {
            let mut g = [self.s[0][l], self.s[1][l], self.s[2][l], self.s[3][l]];
            let r = next(&mut g);
            for (w, v) in g.into_iter().enumerate() {
                self.s[w][l] = v;
            }
            bits[2 * l] = r as u32;
            bits[2 * l + 1] = (r >> 32) as u32;
        }
        bits
    }

    fn fill_portable(&mut self, out: &mut [f32]) {
        let t = tables();
        for chunk in out.chunks_mut(STEP) {
            let bits = self.step();
            for (o, &b) in chunk.iter_mut().zip(&bits) {
                *o = match fast(t, b) {
                    Ok(x) => x,
                    Err(c) => slow(t, &mut self.side, c),
                };
            }
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f")]
    fn fill_avx512(&mut self, out: &mut [f32]) {
        use std::arch::x86_64::*;
        let t = tables();
        // SAFETY (state loads and stores): each `s[w]` is 8 u64 = 64 bytes.
        let [mut s0, mut s1, mut s2, mut s3] =
            std::array::from_fn(|w| unsafe { _mm512_loadu_si512(self.s[w].as_ptr().cast()) });
        let low8 = _mm512_set1_epi32(0xff);
        // the layer edges x[i] and x[i + 1], i < 256, sixteen to a register
        // SAFETY: 16 loads of 16 f32 from 257, starting at most at 241.
        let lo: [__m512; 16] =
            std::array::from_fn(|g| unsafe { _mm512_loadu_ps(t.x32[16 * g..].as_ptr()) });
        let hi: [__m512; 16] =
            std::array::from_fn(|g| unsafe { _mm512_loadu_ps(t.x32[16 * g + 1..].as_ptr()) });
        let scale = _mm512_set1_ps(1.0 / 8_388_608.0);
        for chunk in out.chunks_mut(STEP) {
            let r = _mm512_add_epi64(_mm512_rol_epi64::<23>(_mm512_add_epi64(s0, s3)), s0);
            let t17 = _mm512_slli_epi64::<17>(s1);
            s2 = _mm512_xor_si512(s2, s0);
            s3 = _mm512_xor_si512(s3, s1);
            s1 = _mm512_xor_si512(s1, s2);
            s0 = _mm512_xor_si512(s0, s3);
            s2 = _mm512_xor_si512(s2, t17);
            s3 = _mm512_rol_epi64::<45>(s3);
            // the fast path of `normal::fast`, sixteen lanes
            let i = _mm512_and_si512(r, low8);
            let u = _mm512_mul_ps(_mm512_cvtepi32_ps(_mm512_srai_epi32::<8>(r)), scale);
            let (xi, edge) = (lookup(&lo, i), lookup(&hi, i));
            let x = _mm512_mul_ps(u, xi);
            let inside = _mm512_cmp_ps_mask::<_CMP_LT_OQ>(_mm512_abs_ps(x), edge);
            let n = chunk.len();
            let used = if n == STEP { u16::MAX } else { (1u16 << n) - 1 };
            // SAFETY: the mask writes the first `n` lanes, inside `chunk`.
            unsafe { _mm512_mask_storeu_ps(chunk.as_mut_ptr(), used, x) };
            let mut refused = !inside & used;
            if refused != 0 {
                let mut bits = [0u32; STEP];
                // SAFETY: `bits` is 16 u32.
                unsafe { _mm512_storeu_si512(bits.as_mut_ptr().cast(), r) };
                while refused != 0 {
                    let l = refused.trailing_zeros() as usize;
                    refused &= refused - 1;
                    chunk[l] = slow(t, &mut self.side, candidate(bits[l]));
                }
            }
        }
        for (w, v) in [s0, s1, s2, s3].into_iter().enumerate() {
            // SAFETY: as for the loads.
            unsafe { _mm512_storeu_si512(self.s[w].as_mut_ptr().cast(), v) };
        }
    }
}

#[cfg(target_arch = "x86_64")]
impl NormalStream {
    /// The AVX2 build: the eight lanes in two registers per state word,
    /// the fast path eight candidates at a time with gathers.
    #[target_feature(enable = "avx2")]
    fn fill_avx2(&mut self, out: &mut [f32]) {
        use std::arch::x86_64::*;
        let t = tables();
        // SAFETY (state loads and stores): each half of `s[w]` is 4 u64.
        let mut st: [[__m256i; 2]; 4] = std::array::from_fn(|w| {
            std::array::from_fn(|h| unsafe {
                _mm256_loadu_si256(self.s[w][4 * h..].as_ptr().cast())
            })
        });
        let rotl = |x: __m256i, k: i32| -> __m256i {
            // k is 23 or 45: shifts by a register count
            let (l, r) = (_mm_cvtsi32_si128(k), _mm_cvtsi32_si128(64 - k));
            _mm256_or_si256(_mm256_sll_epi64(x, l), _mm256_srl_epi64(x, r))
        };
        let low8 = _mm256_set1_epi32(0xff);
        let one = _mm256_set1_epi32(1);
        let scale = _mm256_set1_ps(1.0 / 8_388_608.0);
        let abs_mask = _mm256_castsi256_ps(_mm256_set1_epi32(0x7fff_ffff));
        for chunk in out.chunks_mut(STEP) {
            let mut bits = [0u32; STEP];
            let mut x = [0f32; STEP];
            let mut inside = 0u32;
            for h in 0..2 {
                let [s0, s1, s2, s3] = [st[0][h], st[1][h], st[2][h], st[3][h]];
                let r = _mm256_add_epi64(rotl(_mm256_add_epi64(s0, s3), 23), s0);
                let t17 = _mm256_slli_epi64::<17>(s1);
                let s2 = _mm256_xor_si256(s2, s0);
                let s3 = _mm256_xor_si256(s3, s1);
                let s1 = _mm256_xor_si256(s1, s2);
                let s0 = _mm256_xor_si256(s0, s3);
                let s2 = _mm256_xor_si256(s2, t17);
                let s3 = rotl(s3, 45);
                [st[0][h], st[1][h], st[2][h], st[3][h]] = [s0, s1, s2, s3];
                let i = _mm256_and_si256(r, low8);
                let u = _mm256_mul_ps(_mm256_cvtepi32_ps(_mm256_srai_epi32::<8>(r)), scale);
                // SAFETY: every index is at most 255 (+ 1), inside the 257
                // layer edges.
                let (xi, edge) = unsafe {
                    (
                        _mm256_i32gather_ps::<4>(t.x32.as_ptr(), i),
                        _mm256_i32gather_ps::<4>(t.x32.as_ptr(), _mm256_add_epi32(i, one)),
                    )
                };
                let v = _mm256_mul_ps(u, xi);
                let ok = _mm256_cmp_ps::<_CMP_LT_OQ>(_mm256_and_ps(v, abs_mask), edge);
                inside |= (_mm256_movemask_ps(ok) as u32) << (8 * h);
                // SAFETY: halves of 16-element arrays.
                unsafe {
                    _mm256_storeu_ps(x[8 * h..].as_mut_ptr(), v);
                    _mm256_storeu_si256(bits[8 * h..].as_mut_ptr().cast(), r);
                }
            }
            let n = chunk.len();
            chunk.copy_from_slice(&x[..n]);
            let used = if n == STEP { 0xffff } else { (1u32 << n) - 1 };
            let mut refused = !inside & used;
            while refused != 0 {
                let l = refused.trailing_zeros() as usize;
                refused &= refused - 1;
                chunk[l] = slow(t, &mut self.side, candidate(bits[l]));
            }
        }
        for (w, halves) in st.iter().enumerate() {
            for (h, v) in halves.iter().enumerate() {
                // SAFETY: as for the loads.
                unsafe { _mm256_storeu_si256(self.s[w][4 * h..].as_mut_ptr().cast(), *v) };
            }
        }
    }
}

/// `tab[i]` for the sixteen indices `i < 256` of `i`: two-source permutes
/// on the low five bits pick within each of eight 32-entry groups, then
/// bits 5, 6, 7 choose the group. (Zen 4 gathers are several times
/// slower.)
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
fn lookup(
    tab: &[std::arch::x86_64::__m512; 16],
    i: std::arch::x86_64::__m512i,
) -> std::arch::x86_64::__m512 {
    use std::arch::x86_64::*;
    let t: [__m512; 8] =
        std::array::from_fn(|g| _mm512_permutex2var_ps(tab[2 * g], i, tab[2 * g + 1]));
    let bit = |b: i32| _mm512_test_epi32_mask(i, _mm512_set1_epi32(b));
    let (b5, b6, b7) = (bit(32), bit(64), bit(128));
    let u: [__m512; 4] = std::array::from_fn(|p| _mm512_mask_blend_ps(b5, t[2 * p], t[2 * p + 1]));
    let v0 = _mm512_mask_blend_ps(b6, u[0], u[1]);
    let v1 = _mm512_mask_blend_ps(b6, u[2], u[3]);
    _mm512_mask_blend_ps(b7, v0, v1)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::Rng;

    /// Lane 0 is `rand`'s xoshiro256++ from the SplitMix64 seed, and lane 1
    /// is not lane 0 shifted by a few steps (the jump moved it).
    #[test]
    fn lanes_are_xoshiro256plusplus_streams() {
        let st = NormalStream::new(42);
        let mut bytes = [0u8; 32];
        for w in 0..4 {
            bytes[8 * w..8 * w + 8].copy_from_slice(&st.s[w][0].to_le_bytes());
        }
        let mut reference = Xoshiro256PlusPlus::from_seed(bytes);
        let mut lane0 = [st.s[0][0], st.s[1][0], st.s[2][0], st.s[3][0]];
        for _ in 0..100 {
            assert_eq!(next(&mut lane0), reference.next_u64());
        }
        assert_eq!(
            Xoshiro256PlusPlus::seed_from_u64(42).next_u64(),
            Xoshiro256PlusPlus::from_seed(bytes).next_u64(),
            "lane 0 is seeded as seed_from_u64 seeds"
        );
        let mut a = [st.s[0][0], st.s[1][0], st.s[2][0], st.s[3][0]];
        let first1 = {
            let mut b = [st.s[0][1], st.s[1][1], st.s[2][1], st.s[3][1]];
            next(&mut b)
        };
        assert!((0..10_000).all(|_| next(&mut a) != first1));
    }

    #[test]
    fn draws_are_standard_normal() {
        let mut v = vec![0.0f32; 400_001];
        // ragged fill lengths: partial steps and the remainder path run
        let mut st = NormalStream::new(7);
        for chunk in v.chunks_mut(1003) {
            st.fill(chunk);
        }
        crate::normal::tests::assert_standard_normal(&mut v);
    }

    #[test]
    fn every_build_gives_the_same_bytes() {
        let fill = |isa: Isa| {
            let mut st = NormalStream::new(11);
            st.isa = isa;
            let mut v = vec![f32::NAN; 20_000];
            let mut at = 0;
            for len in [1, 7, 16, 33, 500].into_iter().cycle() {
                let end = (at + len).min(v.len());
                st.fill(&mut v[at..end]);
                at = end;
                if at == v.len() {
                    break;
                }
            }
            v
        };
        let portable = fill(Isa::Portable);
        assert!(portable.iter().all(|x| x.is_finite()));
        for isa in crate::simd::available() {
            assert_eq!(fill(isa), portable, "{isa:?}");
        }
    }

    #[test]
    fn same_seed_same_draws() {
        let mut a = vec![0.0f32; 1001];
        let mut b = vec![0.0f32; 1001];
        NormalStream::new(3).fill(&mut a);
        NormalStream::new(3).fill(&mut b);
        assert_eq!(a, b);
        NormalStream::new(4).fill(&mut b);
        assert_ne!(a, b);
    }
}

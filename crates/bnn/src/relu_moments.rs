//! The moments of a ReLU of a Gaussian, the nonlinearity of moment
//! propagation (`predict_moments.rs`). For `z ~ N(m, v)`, `s = sqrt(v)`,
//! `a = m / s`, `Phi` and `phi` the standard normal CDF and density:
//!
//! ```text
//! E[relu z]   = m Phi(a) + s phi(a)
//! E[relu z^2] = (m^2 + v) Phi(a) + m s phi(a)
//! ```
//!
//! in `f64` (the variance is a difference of two near-equal terms when the
//! unit is nearly surely on). One `exp` per unit (`Phi` from `phi`), and
//! the `exp` our own, so that a layer's units are computed in SIMD lanes:
//! the body is branch-free and compiled twice, for AVX2 + FMA (chosen at
//! run time, `simd.rs`) and portable; both give the same bits.

#![allow(unsafe_code)]

use crate::simd::Isa;

/// `1 / sqrt(2 pi)`.
const INV_SQRT_2PI: f64 = 0.398_942_280_401_432_7;

/// Beyond this many standard deviations from 0 a ReLU's input is surely on
/// or surely off: `Phi(-7) = 1.3e-12`, so the moments are then `(m, v)` or
/// `(0, 0)` to within that share of the spread, far below `f32`'s
/// resolution; an exact 0 also lets the next layer skip the unit's weight
/// row (`rowvec.rs`).
const SURE_SIGMAS: f64 = 7.0;

/// `exp(x)` for `x` in `[-SURE_SIGMAS^2 / 2, 0]`, relative error below
/// 1e-14: `x = n ln 2 + r` with `|r| <= ln 2 / 2`, `exp(r)` by its Taylor
/// series to degree 11, `2^n` built in the exponent bits. Plain arithmetic,
/// so a loop of it vectorises.
#[inline(always)]
fn exp_neg(x: f64) -> f64 {
    const LOG2_E: f64 = std::f64::consts::LOG2_E;
    // ln 2 split so that n * LN2_HI is exact for the n used here.
    const LN2_HI: f64 = 6.931_471_803_691_238e-1;
    const LN2_LO: f64 = 1.908_214_929_270_587_7e-10;
    // 1.5 * 2^52: adding it leaves an integer-valued n in the low bits.
    const SHIFT: f64 = 6_755_399_441_055_744.0;
    let n = (x * LOG2_E).round_ties_even();
    let r = x - n * LN2_HI - n * LN2_LO;
    // sum_{k <= 11} r^k / k! = 1 + r (1 + r/2 (1 + r/3 (... (1 + r/11))))
    let mut p = 1.0;
    for inv_k in INV_K.iter().rev() {
        p = 1.0 + p * r * inv_k;
    }
    let bits = (n + SHIFT).to_bits().wrapping_sub(SHIFT.to_bits());
    let scale = f64::from_bits(bits.wrapping_add(1023) << 52);
    p * scale
}

/// `1/k` for `k = 1..=11`, the factors of `exp_neg`'s Horner form.
const INV_K: [f64; 11] = [
    1.0,
    1.0 / 2.0,
    1.0 / 3.0,
    1.0 / 4.0,
    1.0 / 5.0,
    1.0 / 6.0,
    1.0 / 7.0,
    1.0 / 8.0,
    1.0 / 9.0,
    1.0 / 10.0,
    1.0 / 11.0,
];

/// The standard normal CDF at `a` from its density `pdf = phi(a)`
/// (Abramowitz & Stegun 26.2.17: absolute error below 7.5e-8, and since
/// the tail is `phi` times a polynomial, small relative error in the tail
/// too); sharing the density saves the second `exp` of an `erfc`.
#[inline(always)]
fn normal_cdf(a: f64, pdf: f64) -> f64 {
    let t = 1.0 / (1.0 + 0.231_641_9 * a.abs());
    let poly = t
        * (0.319_381_530
            + t * (-0.356_563_782
                + t * (1.781_477_937 + t * (-1.821_255_978 + t * 1.330_274_429))));
    let tail = pdf * poly;
    if a >= 0.0 { 1.0 - tail } else { tail }
}

/// Mean and variance of `max(z, 0)` for `z ~ N(m, v)` (module doc),
/// written without branches: every case is computed and the right one
/// selected.
#[inline(always)]
pub(crate) fn relu_moments(m: f64, v: f64) -> (f64, f64) {
    let s = v.max(f64::MIN_POSITIVE).sqrt();
    let a = (m / s).clamp(-SURE_SIGMAS, SURE_SIGMAS);
    let pdf = INV_SQRT_2PI * exp_neg(-0.5 * a * a);
    let cdf = normal_cdf(a, pdf);
    let e = (m * cdf + s * pdf).max(0.0);
    let e2 = (m * m + v) * cdf + m * s * pdf;
    let var = (e2 - e * e).max(0.0);
    let sure_on = m >= SURE_SIGMAS * s;
    let sure_off = m <= -SURE_SIGMAS * s;
    if v <= 0.0 {
        (m.max(0.0), 0.0)
    } else if sure_on {
        (m, v)
    } else if sure_off {
        (0.0, 0.0)
    } else {
        (e, var)
    }
}

#[inline(always)]
fn relu_layer_body(mo: &[f32], vo: &[f32], m: &mut [f32], v: &mut [f32]) {
    for (((&a, &b), mj), vj) in mo.iter().zip(vo).zip(m.iter_mut()).zip(v.iter_mut()) {
        let (e, var) = relu_moments(a as f64, b as f64);
        *mj = e as f32;
        *vj = var as f32;
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn relu_layer_avx2(mo: &[f32], vo: &[f32], m: &mut [f32], v: &mut [f32]) {
    relu_layer_body(mo, vo, m, v)
}

/// The ReLU moments of a layer's pre-activations `(mo, vo)` into `(m, v)`,
/// all of one length.
pub(crate) fn relu_layer(isa: Isa, mo: &[f32], vo: &[f32], m: &mut [f32], v: &mut [f32]) {
    assert!(
        vo.len() == mo.len() && m.len() == mo.len() && v.len() == mo.len(),
        "relu layer shapes"
    );
    match isa {
        #[cfg(target_arch = "x86_64")]
        // SAFETY: `isa` comes from `simd::detect`: AVX2 and FMA are present
        Isa::Avx512 | Isa::Avx2 => unsafe { relu_layer_avx2(mo, vo, m, v) },
        Isa::Portable => relu_layer_body(mo, vo, m, v),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::simd::available;

    /// E[f(z)] for z ~ N(m, v) by Simpson's rule over m +- 12 s.
    fn expect(m: f64, v: f64, f: impl Fn(f64) -> f64) -> f64 {
        let s = v.sqrt();
        let (lo, hi, n) = (m - 12.0 * s, m + 12.0 * s, 20_000);
        let h = (hi - lo) / n as f64;
        let g = |z: f64| {
            f(z) * (-(z - m).powi(2) / (2.0 * v)).exp() / (s * (2.0 * std::f64::consts::PI).sqrt())
        };
        let mut sum = g(lo) + g(hi);
        for i in 1..n {
            sum += g(lo + i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
        }
        sum * h / 3.0
    }

    #[test]
    fn relu_moments_match_numerical_integration() {
        for (m, v) in [
            (0.0, 1.0),
            (1.3, 0.2),
            (-0.7, 0.5),
            (-4.0, 0.3),
            (6.0, 0.01),
            (0.2, 9.0),
        ] {
            let (e, var) = relu_moments(m, v);
            let e_ref = expect(m, v, |z| z.max(0.0));
            let e2_ref = expect(m, v, |z| z.max(0.0).powi(2));
            let var_ref = e2_ref - e_ref * e_ref;
            assert!(
                (e - e_ref).abs() < 5e-7 * (1.0 + e_ref),
                "mean at ({m}, {v}): {e} vs {e_ref}"
            );
            assert!(
                (var - var_ref).abs() < 5e-7 * (1.0 + var_ref),
                "variance at ({m}, {v}): {var} vs {var_ref}"
            );
        }
        assert_eq!(relu_moments(-1.0, 0.0), (0.0, 0.0));
        assert_eq!(relu_moments(2.5, 0.0), (2.5, 0.0));
    }

    #[test]
    fn exp_neg_matches_the_library_exp() {
        for i in 0..=2450 {
            let x = -(i as f64) * 0.01;
            let (got, want) = (exp_neg(x), x.exp());
            assert!(
                ((got - want) / want).abs() < 1e-14,
                "exp({x}) = {got}, want {want}"
            );
        }
    }

    #[test]
    fn every_isa_gives_the_same_bits() {
        let mo: Vec<f32> = (0..37).map(|i| ((i as f32) * 0.77).sin() * 3.0).collect();
        let vo: Vec<f32> = (0..37)
            .map(|i| {
                if i % 9 == 0 {
                    0.0
                } else {
                    0.01 + (i as f32 * 0.3).cos().abs()
                }
            })
            .collect();
        let run = |isa| {
            let (mut m, mut v) = (vec![0.0; 37], vec![0.0; 37]);
            relu_layer(isa, &mo, &vo, &mut m, &mut v);
            (m, v)
        };
        let want = run(Isa::Portable);
        for (j, (&a, &b)) in mo.iter().zip(&vo).enumerate() {
            let (e, var) = relu_moments(a as f64, b as f64);
            assert_eq!((want.0[j], want.1[j]), (e as f32, var as f32), "unit {j}");
        }
        for isa in available() {
            assert_eq!(run(isa), want, "{isa:?}");
        }
    }

    #[test]
    fn normal_cdf_matches_known_values() {
        // Phi at 0, +-1, +-3 and -6 (from erfc in f64 to 16 digits)
        for (a, want) in [
            (0.0f64, 0.5f64),
            (1.0, 0.841_344_746_068_542_9),
            (-1.0, 0.158_655_253_931_457_07),
            (3.0, 0.998_650_101_968_369_9),
            (-3.0, 0.001_349_898_031_630_095_7),
            (-6.0, 9.865_876_450_377_012e-10),
        ] {
            let pdf = INV_SQRT_2PI * (-0.5 * a * a).exp();
            let got = normal_cdf(a, pdf);
            assert!((got - want).abs() < 7.5e-8, "Phi({a}) = {got}, want {want}");
            // In the tail the error is relative too (phi times a polynomial).
            assert!(
                ((got - want) / want).abs() < 0.01,
                "Phi({a}) = {got}, want {want}"
            );
        }
    }

    #[test]
    fn surely_on_and_off_units_pass_their_moments_exactly() {
        assert_eq!(relu_moments(7.0, 1.0), (7.0, 1.0));
        assert_eq!(relu_moments(-7.0, 1.0), (0.0, 0.0));
        // Just inside the bound the formula runs, and agrees to f32.
        let (e, v) = relu_moments(6.99, 1.0);
        assert!(
            (e - 6.99).abs() < 1e-9 && (v - 1.0).abs() < 1e-8,
            "({e}, {v})"
        );
    }
}

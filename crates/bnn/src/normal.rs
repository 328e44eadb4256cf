//! Batched standard normal draws for `f32` buffers: the Marsaglia–Tsang
//! ziggurat (256 layers, "The Ziggurat Method for Generating Random
//! Variables", J. Stat. Softw. 5(8), 2000) drawing 32 bits per normal.
//!
//! This is an exact rejection sampler, not an approximation: every draw
//! either lands inside a layer's rectangle under the density (about 99 %
//! of draws, one table lookup and one compare), or is resolved by the
//! wedge test against `exp(-x^2 / 2)` or by Marsaglia's exact tail method
//! beyond `R`, both in `f64`. The only departures from N(0, 1) are the
//! rounding of the layer edges to `f32` (relative 6e-8, at points where
//! the density is continuous, so of second order) and the 2^-23 grid of
//! the uniform `u` in `[-1, 1)`, finer than the f32 spacing of the outputs
//! above about 4 e-7 absolute (`x = u * x_i`, `x_i <= 3.72`).
//!
//! Per normal: 32 random bits; the low 8 choose the layer, the high 24 are
//! the signed uniform. Draws fill the buffer in order, rejected candidates
//! drawing their extra bits from the same stream right away, so the same
//! RNG state gives the same bytes. `rand_distr::StandardNormal` (f64
//! ziggurat cast to f32) stays the generator of the reference paths.

use std::sync::OnceLock;

use rand::{Rng, RngExt};

/// Layers of the ziggurat.
const LAYERS: usize = 256;
/// Right edge of the base layer's rectangle under the curve (256 layers).
const R: f64 = 3.654_152_885_361_009;
/// Area of every layer (and of the base strip with its tail).
const V: f64 = 0.004_928_673_233_99;

/// Unnormalised density `exp(-x^2 / 2)`.
fn pdf(x: f64) -> f64 {
    (-0.5 * x * x).exp()
}

/// The layer edges `x[0] = V / f(R) > x[1] = R > ... > x[256] = 0` and
/// `f[i] = pdf(x[i])`, in `f64` (slow paths) and `x` in `f32` (fast path).
pub(crate) struct Tables {
    x: [f64; LAYERS + 1],
    f: [f64; LAYERS + 1],
    pub(crate) x32: [f32; LAYERS + 1],
}

pub(crate) fn tables() -> &'static Tables {
    static T: OnceLock<Tables> = OnceLock::new();
    T.get_or_init(|| {
        let mut x = [0.0f64; LAYERS + 1];
        x[0] = V / pdf(R);
        x[1] = R;
        for i in 2..LAYERS {
            x[i] = (-2.0 * (V / x[i - 1] + pdf(x[i - 1])).ln()).sqrt();
        }
        x[LAYERS] = 0.0;
        let mut f = [0.0f64; LAYERS + 1];
        let mut x32 = [0.0f32; LAYERS + 1];
        for i in 0..=LAYERS {
            f[i] = pdf(x[i]);
            x32[i] = x[i] as f32;
        }
        Tables { x, f, x32 }
    })
}

/// The candidate of 32 random bits: `(layer, u in [-1, 1))`.
#[inline(always)]
pub(crate) fn candidate(bits: u32) -> (usize, f32) {
    let i = (bits & 0xff) as usize;
    let u = ((bits as i32) >> 8) as f32 * (1.0 / 8_388_608.0);
    (i, u)
}

/// Fast path: `Some(x)` when the candidate lies inside its layer's
/// rectangle under the curve.
#[inline(always)]
pub(crate) fn fast(t: &Tables, bits: u32) -> Result<f32, (usize, f32)> {
    let (i, u) = candidate(bits);
    let x = u * t.x32[i];
    if x.abs() < t.x32[i + 1] {
        Ok(x)
    } else {
        Err((i, u))
    }
}

/// Resolves a candidate the fast path refused, then keeps drawing full
/// candidates until one is accepted (the rest of the ziggurat loop).
#[cold]
#[inline(never)]
pub(crate) fn slow<R: Rng + ?Sized>(t: &Tables, rng: &mut R, mut cand: (usize, f32)) -> f32 {
    loop {
        let (i, u) = cand;
        let x = u as f64 * t.x[i];
        if x.abs() < t.x[i + 1] {
            return x as f32;
        }
        if i == 0 {
            // Marsaglia's tail beyond R
            loop {
                let a: f64 = 1.0 - rng.random::<f64>(); // (0, 1]
                let b: f64 = 1.0 - rng.random::<f64>();
                let tx = -a.ln() / R;
                let ty = -b.ln();
                if 2.0 * ty >= tx * tx {
                    let v = R + tx;
                    return if u < 0.0 { -v as f32 } else { v as f32 };
                }
            }
        }
        if t.f[i + 1] + (t.f[i] - t.f[i + 1]) * rng.random::<f64>() < pdf(x) {
            return x as f32;
        }
        match fast(t, rng.next_u32()) {
            Ok(x) => return x,
            Err(c) => cand = c,
        }
    }
}

/// Fills `out` with independent standard normal draws, in order.
pub(crate) fn fill_standard_normal<R: Rng + ?Sized>(rng: &mut R, out: &mut [f32]) {
    let t = tables();
    let mut pairs = out.chunks_exact_mut(2);
    for p in &mut pairs {
        let bits = rng.next_u64();
        p[0] = match fast(t, bits as u32) {
            Ok(x) => x,
            Err(c) => slow(t, rng, c),
        };
        p[1] = match fast(t, (bits >> 32) as u32) {
            Ok(x) => x,
            Err(c) => slow(t, rng, c),
        };
    }
    if let [last] = pairs.into_remainder() {
        *last = match fast(t, rng.next_u32()) {
            Ok(x) => x,
            Err(c) => slow(t, rng, c),
        };
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand::rngs::Xoshiro256PlusPlus;

    /// Standard normal CDF by Simpson's rule on [0, |x|] (2000 panels:
    /// error far below the tolerances used here).
    fn phi(x: f64) -> f64 {
        let n = 2000;
        let h = x.abs() / n as f64;
        let mut s = pdf(0.0) + pdf(x.abs());
        for k in 1..n {
            s += pdf(k as f64 * h) * if k % 2 == 1 { 4.0 } else { 2.0 };
        }
        let half = s * h / 3.0 / (2.0 * std::f64::consts::PI).sqrt();
        if x < 0.0 { 0.5 - half } else { 0.5 + half }
    }

    #[test]
    fn tables_close_the_ziggurat() {
        let t = tables();
        // the recursion ends at the top: the last layer's area is V too
        let top = t.x[LAYERS - 1] * (1.0 - t.f[LAYERS - 1]);
        assert!((top - V).abs() < 1e-9, "top layer area {top} vs {V}");
        assert!(t.x.windows(2).all(|w| w[0] > w[1]));
    }

    /// Kolmogorov–Smirnov against Phi on `v` (sorted in place), plus
    /// moments and the tail mass beyond 3 (the wedge and tail paths run).
    pub(crate) fn assert_standard_normal(v: &mut [f32]) {
        let n = v.len();
        assert!(v.iter().all(|x| x.is_finite()));
        let mean = v.iter().map(|&x| x as f64).sum::<f64>() / n as f64;
        let var = v.iter().map(|&x| (x as f64 - mean).powi(2)).sum::<f64>() / n as f64;
        let kurt = v.iter().map(|&x| (x as f64 - mean).powi(4)).sum::<f64>() / n as f64;
        assert!(mean.abs() < 5.0 / (n as f64).sqrt(), "mean {mean}");
        assert!(
            (var - 1.0).abs() < 5.0 * (2.0 / n as f64).sqrt(),
            "var {var}"
        );
        assert!(
            (kurt - 3.0).abs() < 5.0 * (96.0 / n as f64).sqrt(),
            "kurtosis {kurt}"
        );
        let tail = v.iter().filter(|x| x.abs() > 3.0).count() as f64 / n as f64;
        let want = 2.0 * (1.0 - phi(3.0));
        let se = (want / n as f64).sqrt();
        assert!(
            (tail - want).abs() < 5.0 * se,
            "P(|x| > 3) {tail} vs {want}"
        );
        assert!(
            v.iter().any(|x| x.abs() > R as f32),
            "the tail beyond R is reached"
        );
        // Kolmogorov-Smirnov distance on a grid of 801 points in [-4, 4]
        // (at most the full KS statistic, so the critical value holds)
        v.sort_by(f32::total_cmp);
        let d = (0..=800)
            .map(|g| {
                let x = -4.0 + g as f64 * 0.01;
                let below = v.partition_point(|&s| (s as f64) <= x) as f64 / n as f64;
                (below - phi(x)).abs()
            })
            .fold(0.0, f64::max);
        assert!(d < 1.95 / (n as f64).sqrt(), "KS distance {d}");
    }

    #[test]
    fn draws_are_standard_normal() {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(7);
        let mut v = vec![0.0f32; 400_001]; // odd: the remainder path runs too
        fill_standard_normal(&mut rng, &mut v);
        assert_standard_normal(&mut v);
    }

    #[test]
    fn same_state_same_draws() {
        let mut a = vec![0.0f32; 1001];
        let mut b = vec![0.0f32; 1001];
        fill_standard_normal(&mut Xoshiro256PlusPlus::seed_from_u64(3), &mut a);
        fill_standard_normal(&mut Xoshiro256PlusPlus::seed_from_u64(3), &mut b);
        assert_eq!(a, b);
        fill_standard_normal(&mut Xoshiro256PlusPlus::seed_from_u64(4), &mut b);
        assert_ne!(a, b);
    }
}

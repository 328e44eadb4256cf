//! The scalar type the network math is generic over: `f32` trains and
//! predicts, `f64` runs the very same code in the gradient checks.

use std::fmt::Debug;
use std::ops::{Add, AddAssign, Div, Mul, MulAssign, Neg, Sub, SubAssign};

use rand::Rng;
use rand_distr::{Distribution, StandardNormal};

/// A floating-point scalar (`f32` or `f64`) with the few operations and the
/// GEMM kernel the layers need.
pub trait Real:
    Copy
    + Send
    + Sync
    + 'static
    + Debug
    + Default
    + PartialOrd
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
    + MulAssign
{
    /// 0.
    const ZERO: Self;
    /// 1.
    const ONE: Self;
    /// Conversion from `f64` (rounding for `f32`).
    fn from_f64(v: f64) -> Self;
    /// Conversion to `f64` (exact).
    fn to_f64(self) -> f64;
    /// e^self.
    fn exp(self) -> Self;
    /// Natural logarithm.
    fn ln(self) -> Self;
    /// ln(1 + self), accurate near 0.
    fn ln_1p(self) -> Self;
    /// Square root.
    fn sqrt(self) -> Self;
    /// Absolute value.
    fn abs(self) -> Self;
    /// Whether the value is neither NaN nor infinite.
    fn is_finite(self) -> bool;
    /// One standard normal draw (ziggurat, `rand_distr::StandardNormal`).
    fn standard_normal<R: Rng + ?Sized>(rng: &mut R) -> Self;
    /// Fills `out` with standard normal draws in order: `f32` uses the
    /// batched exact ziggurat of `normal.rs`, `f64` calls
    /// [`Real::standard_normal`] per element.
    fn fill_standard_normal<R: Rng + ?Sized>(rng: &mut R, out: &mut [Self]);
    /// `C = alpha * A * B + beta * C` with explicit row and column strides
    /// (in elements); A is m x k, B is k x n, C is m x n. Panics if a stride
    /// pattern reaches outside a slice (an internal invariant, never user
    /// input). Implemented in `gemm.rs` over `matrixmultiply`.
    #[allow(clippy::too_many_arguments)]
    fn gemm_strided(
        m: usize,
        k: usize,
        n: usize,
        alpha: Self,
        a: &[Self],
        a_strides: (usize, usize),
        b: &[Self],
        b_strides: (usize, usize),
        beta: Self,
        c: &mut [Self],
        c_strides: (usize, usize),
    );
}

/// The methods of [`Real`] that are the float type's own methods of the
/// same name, written once.
macro_rules! forward_to_inherent {
    ($t:ty: $($f:ident),* -> Self; $($g:ident),* -> bool) => {
        $(
            #[inline]
            fn $f(self) -> Self {
                <$t>::$f(self)
            }
        )*
        $(
            #[inline]
            fn $g(self) -> bool {
                <$t>::$g(self)
            }
        )*
    };
}

macro_rules! impl_real {
    ($t:ty, $fill:expr) => {
        impl Real for $t {
            const ZERO: Self = 0.0;
            const ONE: Self = 1.0;
            #[inline]
            fn from_f64(v: f64) -> Self {
                v as $t
            }
            #[inline]
            fn to_f64(self) -> f64 {
                self as f64
            }
            forward_to_inherent!($t: exp, ln, ln_1p, sqrt, abs -> Self; is_finite -> bool);
            #[inline]
            fn standard_normal<R: Rng + ?Sized>(rng: &mut R) -> Self {
                StandardNormal.sample(rng)
            }
            #[inline]
            fn fill_standard_normal<R: Rng + ?Sized>(rng: &mut R, out: &mut [Self]) {
                $fill(rng, out)
            }
            fn gemm_strided(
                m: usize,
                k: usize,
                n: usize,
                alpha: Self,
                a: &[Self],
                a_strides: (usize, usize),
                b: &[Self],
                b_strides: (usize, usize),
                beta: Self,
                c: &mut [Self],
                c_strides: (usize, usize),
            ) {
                crate::gemm::gemm_checked(
                    m, k, n, alpha, a, a_strides, b, b_strides, beta, c, c_strides,
                )
            }
        }
    };
}

impl_real!(f32, crate::normal::fill_standard_normal);
impl_real!(f64, |rng: &mut R, out: &mut [f64]| {
    for v in out {
        *v = StandardNormal.sample(rng);
    }
});

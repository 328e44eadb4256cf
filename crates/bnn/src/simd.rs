//! The instruction set the prediction hot path (the moments kernel and the
//! normal stream) runs with, found once at run time.

/// An instruction set of this CPU.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Isa {
    /// AVX-512F (with AVX2 and FMA).
    #[cfg(target_arch = "x86_64")]
    Avx512,
    /// AVX2 and FMA.
    #[cfg(target_arch = "x86_64")]
    Avx2,
    /// No SIMD of ours: plain Rust.
    Portable,
}

/// The widest instruction set this CPU has.
pub(crate) fn detect() -> Isa {
    available()[0]
}

/// Every instruction set this CPU has, widest first (tests run each).
pub(crate) fn available() -> Vec<Isa> {
    let mut isas = Vec::new();
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::is_x86_feature_detected as has;
        if has!("avx512f") && has!("avx2") && has!("fma") {
            isas.push(Isa::Avx512);
        }
        if has!("avx2") && has!("fma") {
            isas.push(Isa::Avx2);
        }
    }
    isas.push(Isa::Portable);
    isas
}

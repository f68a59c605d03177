//! Run-time CPU dispatch: one portable build (no `target-cpu`) runs the hot loops
//! compiled for AVX2 and FMA where the CPU has them.
//!
//! The hot functions (the Monte Carlo block kernel, the road fills) have a twin
//! compiled with `#[target_feature(enable = "avx2,fma")]` that calls the same
//! `#[inline(always)]` body, so the body is compiled again for AVX2 inside it. Rust
//! never contracts `a·b + c` into a fused multiply-add by itself, so compiling a body
//! for AVX2 and FMA changes only its speed (wider vectors), not its bits; the only
//! fused multiply-adds are the explicit ones of the block kernel (`mul_add`, chosen
//! once per process by [`crate::analysis::monte_carlo::fma_kernel`]).

/// Whether this CPU has AVX2 and FMA (x86-64, detected at run time, cached by std).
#[inline]
pub(crate) fn avx2_fma() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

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
//!
//! The block kernel and the ChaCha8 refill ([`crate::road::chacha`]) have a second
//! twin for AVX-512 (F and VL), chosen first where the CPU has it: the same bits again.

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

/// Whether this CPU has AVX2, FMA, AVX-512F and AVX-512VL (x86-64, detected at run
/// time, cached by std): the ChaCha8 refill's second twin ([`crate::road::chacha`]).
#[inline]
pub(crate) fn avx512_vl() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        avx2_fma() && std::arch::is_x86_feature_detected!("avx512f") && std::arch::is_x86_feature_detected!("avx512vl")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// A road fill whose body (`fill_block_with`, `#[inline(always)]`) [`fill_block`]
/// runs compiled for AVX2 and FMA where the CPU has them.
pub(crate) trait BlockFill {
    /// [`crate::road::PreparedInputs::fill_block`]'s body.
    fn fill_block_with(
        &self,
        first: u64,
        count: usize,
        elevation: &mut [f64],
        rate: &mut [f64],
        stride: usize,
    ) -> Result<(), crate::VbiError>;
}

/// `fill.fill_block_with(..)`, through its AVX2 and FMA twin on a CPU that has them.
pub(crate) fn fill_block<F: BlockFill>(
    fill: &F,
    first: u64,
    count: usize,
    elevation: &mut [f64],
    rate: &mut [f64],
    stride: usize,
) -> Result<(), crate::VbiError> {
    #[cfg(target_arch = "x86_64")]
    if avx2_fma() {
        // SAFETY: the CPU has AVX2 and FMA (checked just above).
        return unsafe { fill_block_avx2_fma(fill, first, count, elevation, rate, stride) };
    }
    fill.fill_block_with(first, count, elevation, rate, stride)
}

/// [`BlockFill::fill_block_with`] compiled for AVX2 and FMA (the same bits).
///
/// # Safety
/// The CPU must have AVX2 and FMA.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn fill_block_avx2_fma<F: BlockFill>(
    fill: &F,
    first: u64,
    count: usize,
    elevation: &mut [f64],
    rate: &mut [f64],
    stride: usize,
) -> Result<(), crate::VbiError> {
    fill.fill_block_with(first, count, elevation, rate, stride)
}

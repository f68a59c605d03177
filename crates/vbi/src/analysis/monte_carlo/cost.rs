//! What a Monte Carlo run costs, counted from the engine's own layout: floating-point
//! operations per sample-step (for `vbi bench`'s fraction of peak) and the memory each
//! sample's record holds (for the size checks before a run).

/// Floating-point operations of one sample-step of the block engine, counted from the
/// loops of the kernel in this module (an FMA counts as 2): the affine step update
/// (three `dofs × dofs` maps and the wheel inputs, twice with tyre damping), the
/// Newmark bookkeeping, and the probe and contact observations.
pub fn flops_per_sample_step(dofs: usize, modes: usize, wheels: usize, probes: usize, damped_tyres: bool) -> f64 {
    let (nd, nm, nw, np) = (dofs as f64, modes as f64, wheels as f64, probes as f64);
    let update = 2.0 * 3.0 * nd * nd + 2.0 * nw * nd * if damped_tyres { 2.0 } else { 1.0 };
    let newmark = 8.0 * nd;
    let observe = np * (4.0 * nm + 3.0 + 4.0) + nw * (6.0 * nm + 6.0);
    update + newmark + observe
}

/// Bytes a Monte Carlo run holds per sample until its statistics are computed: the
/// per-sample record (three vectors of one value per probe, with their headers) and
/// the copies the statistics sort. Measured on Example 1 (1 probe): 231 B per sample.
pub fn sample_record_bytes(probes: usize) -> f64 {
    let np = probes as f64;
    96.0 + 3.0 * (8.0 * np + 32.0) + 16.0 * np
}

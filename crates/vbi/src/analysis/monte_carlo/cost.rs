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

/// [`flops_per_sample_step`] of the kernel `plan` uses: for the modal kernel, its
/// step's own count averaged over the steps ([`crate::solve::ModalSteps::flops_per_step`])
/// plus the same Newmark bookkeeping and observations.
pub fn plan_flops_per_sample_step(plan: &crate::solve::StepPlan, probes: usize) -> f64 {
    let damped = plan.tyre_damping.iter().any(|&c| c != 0.0);
    let dense = flops_per_sample_step(plan.dofs(), plan.modes, plan.wheels(), probes, damped);
    let Some(modal) = plan.modal_steps() else { return dense };
    let (nd, nw) = (plan.dofs() as f64, plan.wheels() as f64);
    let update = 2.0 * 3.0 * nd * nd + 2.0 * nw * nd * if damped { 2.0 } else { 1.0 };
    dense - update + modal.mean_flops_per_step(plan)
}

/// Bytes a Monte Carlo run holds per sample until its statistics are computed: the
/// per-sample record (three vectors of one value per probe, with their headers) and
/// the copies the statistics sort. Measured on Example 1 (1 probe): 231 B per sample.
pub fn sample_record_bytes(probes: usize) -> f64 {
    let np = probes as f64;
    96.0 + 3.0 * (8.0 * np + 32.0) + 16.0 * np
}

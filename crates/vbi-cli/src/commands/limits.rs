//! Size limits checked before any large allocation (docs/robustness.md, "Size limits").
//!
//! A step plan ([`vbi::solve::StepPlan`]) stores one step operator per time step, so
//! its memory grows with `steps × dofs²`. A scenario with a tiny `solver.time_step` or
//! a long `motion.duration` could otherwise ask for far more memory than the machine
//! has, and the process would be killed by the system instead of refusing the input.

use vbi::model::Model;

use crate::error::CliError;

/// Default cap on the estimated memory of a step plan, bytes (4 GB); the environment
/// variable `VBI_MAX_PLAN_BYTES` replaces it.
pub const DEFAULT_MAX_PLAN_BYTES: f64 = 4.0e9;

/// Estimated memory of the step plan of `model`, bytes, and its number of steps.
///
/// Per step: the three `dofs × dofs` maps, the load and the two `dofs × wheels` maps
/// of a `StepOperator`, six vector headers, and per wheel its contact (mode values and
/// slopes). Measured on Example 1 (8 DOFs, 2 wheels): 2.6 kB per step against 2.2 kB
/// estimated; the estimate is scaled by 1.25 to cover that.
pub fn plan_estimate(model: &Model) -> Result<(f64, f64), CliError> {
    let duration =
        vbi::motion::run_duration(&model.motion, model.bridge.length(), model.vehicle.wheelbase(), &model.run_length)?;
    let steps = (duration / model.solver.time_step).ceil();
    let nd = (model.vehicle.dof_count() + model.bridge.mode_count()) as f64;
    let nw = model.vehicle.wheels.len() as f64;
    let nm = model.bridge.mode_count() as f64;
    let per_step = 8.0 * (3.0 * nd * nd + nd + 2.0 * nd * nw + 2.0 * nw * nm) + 6.0 * 24.0 + nw * 72.0;
    Ok((1.25 * per_step * steps, steps))
}

/// Refuse (bad input, exit code 2) a scenario whose step plan would need more memory
/// than the cap, before building it.
pub fn check_plan_size(model: &Model) -> Result<(), CliError> {
    let cap =
        std::env::var("VBI_MAX_PLAN_BYTES").ok().and_then(|v| v.parse::<f64>().ok()).unwrap_or(DEFAULT_MAX_PLAN_BYTES);
    let (bytes, steps) = plan_estimate(model)?;
    if bytes.is_nan() || cap.is_nan() || bytes > cap {
        return Err(CliError::input(format!(
            "the run has {steps:.0} time steps and its step plan would need about {:.1} GB of memory, above the \
             cap of {:.1} GB; raise `solver.time_step` or shorten the run (`motion.duration`), or set \
             VBI_MAX_PLAN_BYTES",
            bytes / 1e9,
            cap / 1e9
        )));
    }
    Ok(())
}

/// Most cells of a sweep (the product of its axes' lengths).
pub const MAX_SWEEP_CELLS: usize = 10_000;

/// Refuse a sweep grid with more than [`MAX_SWEEP_CELLS`] cells, before listing them.
pub fn check_sweep_cells(axes: &[vbi_scenario::SweepAxis]) -> Result<(), CliError> {
    let cells = axes.iter().map(|a| a.values.len() as f64).product::<f64>();
    if cells > MAX_SWEEP_CELLS as f64 {
        return Err(CliError::input(format!(
            "[sweep] has {cells:.0} cells ({}), above the limit of {MAX_SWEEP_CELLS}; sweep fewer values",
            axes.iter().map(|a| format!("{} × `{}`", a.values.len(), a.path)).collect::<Vec<_>>().join(", ")
        )));
    }
    Ok(())
}

/// Refuse a sweep whose step plans, all held before the runs, would together need more
/// memory than the cap of [`check_plan_size`] (`total` bytes so far, over `cells` cells).
pub fn check_sweep_plan_bytes(total: f64, cells: usize) -> Result<(), CliError> {
    let cap =
        std::env::var("VBI_MAX_PLAN_BYTES").ok().and_then(|v| v.parse::<f64>().ok()).unwrap_or(DEFAULT_MAX_PLAN_BYTES);
    if total.is_nan() || cap.is_nan() || total > cap {
        return Err(CliError::input(format!(
            "the step plans of the {cells} sweep cells would need more than {:.1} GB of memory together, above the \
             cap of {:.1} GB; sweep fewer values, raise `solver.time_step`, or set VBI_MAX_PLAN_BYTES",
            total / 1e9,
            cap / 1e9
        )));
    }
    Ok(())
}

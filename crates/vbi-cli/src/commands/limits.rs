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

/// Estimated memory of the step plan of `model`, bytes, and its number of steps
/// ([`vbi::solve::StepPlan::estimate_for`]).
pub fn plan_estimate(model: &Model) -> Result<(f64, f64), CliError> {
    Ok(vbi::solve::StepPlan::estimate_for(model)?)
}

/// Refuse (bad input, exit code 2) a scenario whose step plan would need more memory
/// than the cap, before building it. The diagnostic points at `solver.time_step` (or
/// the [solver] table), with the step count in exponent form: `time_step = 1e-300`
/// once printed a 300-digit count, and `inf` without a key.
pub fn check_plan_size(loaded: &crate::load::Loaded) -> Result<(), CliError> {
    let cap =
        std::env::var("VBI_MAX_PLAN_BYTES").ok().and_then(|v| v.parse::<f64>().ok()).unwrap_or(DEFAULT_MAX_PLAN_BYTES);
    let (bytes, steps) = plan_estimate(&loaded.model)?;
    if bytes.is_nan() || cap.is_nan() || bytes > cap {
        let spec = &loaded.spec;
        let span = spec
            .key_span("solver", "time_step")
            .or_else(|| spec.table_span("solver"))
            .or_else(|| spec.table_span("motion"));
        return Err(CliError::Input(miette::Report::new(
            spec.error_at(
                vbi_scenario::ErrorKind::InvalidValue,
                "solver.time_step",
                span,
                format!(
                    "`solver.time_step` = {} s gives {} time steps; the run's step plan would need about {} of \
                 memory, above the cap of {}",
                    number(loaded.model.solver.time_step),
                    count(steps),
                    gb(bytes),
                    gb(cap)
                ),
                Some(
                    "raise `solver.time_step` or shorten the run (`motion.duration`, `motion.free_vibration`), or set \
                 VBI_MAX_PLAN_BYTES (bytes)"
                        .into(),
                ),
            ),
        )));
    }
    Ok(())
}

/// A number for messages: exponent form when very small or large.
pub fn number(x: f64) -> String {
    if x != 0.0 && !(1e-3..1e6).contains(&x.abs()) { format!("{x:e}") } else { format!("{x}") }
}

/// A count for messages: plain below a million, else in exponent form ("1.200e7").
pub fn count(n: f64) -> String {
    if n.is_finite() && n < 1e6 {
        format!("{n:.0}")
    } else if n.is_finite() {
        format!("{n:.3e}")
    } else {
        "too many".into()
    }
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

/// Memory the machine can give to this process, bytes: `VBI_MEMORY_AVAILABLE` if set
/// (tests use it to stand for a small machine), else `MemAvailable` of /proc/meminfo.
/// `None` when neither is known (then no memory check is made).
pub fn available_memory() -> Option<f64> {
    if let Some(v) = std::env::var("VBI_MEMORY_AVAILABLE").ok().and_then(|v| v.trim().parse::<f64>().ok()) {
        return Some(v);
    }
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024.0)
}

/// Memory a Monte Carlo run holds per sample, bytes: the engine's per-sample record
/// ([`vbi::analysis::monte_carlo::sample_record_bytes`]) and, when results are written,
/// the sample's samples.csv line ([`vbi_output::summary::samples_csv_line_bytes`]).
pub fn sample_bytes(probes: usize, with_output: bool) -> f64 {
    let csv = if with_output { vbi_output::summary::samples_csv_line_bytes(probes) } else { 0.0 };
    vbi::analysis::monte_carlo::sample_record_bytes(probes) + csv
}

/// Refuse (exit code 2) work whose estimated memory, the sum of `parts` (what, bytes),
/// exceeds the memory available, with the figures in the message.
pub fn check_memory(parts: &[(&str, f64)], advice: &str) -> Result<(), CliError> {
    let Some(available) = available_memory() else { return Ok(()) };
    let total: f64 = parts.iter().map(|(_, b)| b).sum();
    if total.is_nan() || total > available {
        let detail = parts
            .iter()
            .filter(|(_, b)| *b > 0.0)
            .map(|(w, b)| format!("{w} {}", gb(*b)))
            .collect::<Vec<_>>()
            .join(", ");
        return Err(CliError::input(format!(
            "the run would need about {} of memory ({detail}), but only {} is available (MemAvailable, \
             /proc/meminfo); {advice}",
            gb(total),
            gb(available)
        )));
    }
    Ok(())
}

/// Bytes as "3.52 GB" (or MB below 1 GB).
pub fn gb(bytes: f64) -> String {
    if !bytes.is_finite() {
        "more than can be counted".to_string()
    } else if bytes >= 1e12 {
        format!("{bytes:.2e} bytes")
    } else if bytes >= 1e9 {
        format!("{:.2} GB", bytes / 1e9)
    } else {
        format!("{:.1} MB", bytes / 1e6)
    }
}

/// Refuse (exit code 2) a run whose impact factor I = R_dm/R_sm − 1 cannot mean
/// anything ([`vbi_output::checks::static_reference_problem`]).
pub fn check_references(model: &Model, references: &[vbi::analysis::StaticReference]) -> Result<(), CliError> {
    match vbi_output::checks::static_reference_problem(model, references) {
        Some(message) => Err(CliError::input(message)),
        None => Ok(()),
    }
}

/// Refuse (exit code 1) results that are not finite, naming the likely keys.
pub fn check_results(
    first: &vbi::analysis::RunReport,
    mc: Option<&vbi::analysis::MonteCarloResult>,
) -> Result<(), CliError> {
    match vbi_output::checks::non_finite_problem(first, mc) {
        Some(message) => Err(CliError::runtime(message)),
        None => Ok(()),
    }
}

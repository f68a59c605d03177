//! Size limits checked before any large allocation (docs/robustness.md, "Size limits").
//!
//! The checks themselves are [`vbi_scenario::limits`]'s, shared with the Python
//! package; here they take the CLI's arguments and give [`CliError`]s (bad input, exit
//! code 2).

use vbi::model::Model;
pub use vbi_scenario::limits::gb;
use vbi_scenario::limits::{self, LimitError};

use crate::error::CliError;

impl From<LimitError> for CliError {
    fn from(e: LimitError) -> Self {
        match e {
            LimitError::Scenario(e) => CliError::Input(miette::Report::new(*e)),
            LimitError::Refused(message) => CliError::input(message),
            LimitError::Numerics(e) => CliError::from(e),
        }
    }
}

/// Estimated memory of the step plan of `model`, bytes, and its number of steps
/// ([`vbi::solve::StepPlan::estimate_for`]).
pub fn plan_estimate(model: &Model) -> Result<(f64, f64), CliError> {
    Ok(limits::plan_estimate(model)?)
}

/// Refuse (bad input, exit code 2) a scenario whose step plan would need more memory
/// than the cap, before building it ([`limits::check_plan_size`]).
pub fn check_plan_size(loaded: &crate::load::Loaded) -> Result<(), CliError> {
    Ok(limits::check_plan_size(&loaded.spec, &loaded.model)?)
}

/// Refuse a sweep grid with more than [`limits::MAX_SWEEP_CELLS`] cells, before listing them.
pub fn check_sweep_cells(axes: &[vbi_scenario::SweepAxis]) -> Result<(), CliError> {
    Ok(limits::check_sweep_cells(axes)?)
}

/// Refuse a sweep whose step plans, all held before the runs, would together need more
/// memory than the cap of [`check_plan_size`] (`total` bytes so far, over `cells` cells).
pub fn check_sweep_plan_bytes(total: f64, cells: usize) -> Result<(), CliError> {
    Ok(limits::check_sweep_plan_bytes(total, cells)?)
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
    Ok(limits::check_memory(parts, advice)?)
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

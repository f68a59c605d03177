//! Size limits checked before any large allocation or long computation
//! (docs/robustness.md, "Size limits"), shared by the CLI and the Python package so that
//! both refuse the same inputs with the same messages.
//!
//! A step plan ([`vbi::solve::StepPlan`]) stores one step operator per time step, so
//! its memory grows with `steps × dofs²`. A scenario with a tiny `solver.time_step` or
//! a long `motion.duration` could otherwise ask for far more memory than the machine
//! has, and the process would be killed by the system instead of refusing the input.
//!
//! The numerics crate `vbi` gives the estimates ([`vbi::solve::StepPlan::estimate_for`],
//! [`vbi::bridge::BridgeSpec::estimated_build_bytes`],
//! [`vbi::analysis::monte_carlo::sample_record_bytes`]); this module compares them with
//! the caps (`VBI_MAX_PLAN_BYTES`, `VBI_MAX_SAMPLE_STEPS`) and with the memory the
//! machine has (`VBI_MEMORY_AVAILABLE`, else `MemAvailable` of /proc/meminfo). The caps
//! on the files read are [`crate::fsread`]'s ([`crate::fsread::SCENARIO_LIMIT`],
//! [`crate::fsread::PROFILE_LIMIT`]).

use std::fmt;

use vbi::VbiError;
use vbi::model::Model;
use vbi::road::inputs::InputModel;

use crate::road::RoadSettings;
use crate::{ErrorKind, ScenarioError, ScenarioSpec, SweepAxis};

/// Why an input was refused before the work: bad input (the CLI's exit code 2), except
/// [`LimitError::Numerics`], a failure of the estimate itself.
#[derive(Debug)]
pub enum LimitError {
    /// Tied to one key of the scenario (`solver.time_step`, `road.grid_step`): the
    /// diagnostic names the key, the value and what is allowed, and points at the value.
    Scenario(Box<ScenarioError>),
    /// Not tied to one key (a sweep's size, the machine's memory): the message names the
    /// figures and the keys to change.
    Refused(String),
    /// The estimate could not be made (the model's schedule failed).
    Numerics(VbiError),
}

impl fmt::Display for LimitError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Scenario(e) => write!(f, "{e}"),
            Self::Refused(m) => f.write_str(m),
            Self::Numerics(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for LimitError {}

impl From<VbiError> for LimitError {
    fn from(e: VbiError) -> Self {
        Self::Numerics(e)
    }
}

impl From<ScenarioError> for LimitError {
    fn from(e: ScenarioError) -> Self {
        Self::Scenario(Box::new(e))
    }
}

/// Default cap on the estimated memory of a step plan, bytes (4 GB); the environment
/// variable `VBI_MAX_PLAN_BYTES` replaces it.
pub const DEFAULT_MAX_PLAN_BYTES: f64 = 4.0e9;

/// The cap on a step plan's memory, bytes: `VBI_MAX_PLAN_BYTES` if it is a number, else
/// [`DEFAULT_MAX_PLAN_BYTES`].
pub fn max_plan_bytes() -> f64 {
    std::env::var("VBI_MAX_PLAN_BYTES").ok().and_then(|v| v.parse::<f64>().ok()).unwrap_or(DEFAULT_MAX_PLAN_BYTES)
}

/// Estimated memory of the step plan of `model`, bytes, and its number of steps
/// ([`vbi::solve::StepPlan::estimate_for`]).
pub fn plan_estimate(model: &Model) -> Result<(f64, f64), VbiError> {
    vbi::solve::StepPlan::estimate_for(model)
}

/// Refuse a scenario whose step plan would need more memory than the cap
/// ([`max_plan_bytes`]), before building it. The diagnostic points at
/// `solver.time_step` (or the [solver] table), with the step count in exponent form:
/// `time_step = 1e-300` once printed a 300-digit count, and `inf` without a key.
pub fn check_plan_size(spec: &ScenarioSpec, model: &Model) -> Result<(), LimitError> {
    let cap = max_plan_bytes();
    let (bytes, steps) = plan_estimate(model)?;
    if bytes.is_nan() || cap.is_nan() || bytes > cap {
        let span = spec
            .key_span("solver", "time_step")
            .or_else(|| spec.table_span("solver"))
            .or_else(|| spec.table_span("motion"));
        return Err(spec
            .error_at(
                ErrorKind::InvalidValue,
                "solver.time_step",
                span,
                format!(
                    "`solver.time_step` = {} s gives {} time steps; the run's step plan would need about {} of \
                     memory, above the cap of {}",
                    number(model.solver.time_step),
                    count(steps),
                    gb(bytes),
                    gb(cap)
                ),
                Some(
                    "raise `solver.time_step` or shorten the run (`motion.duration`, `motion.free_vibration`), or set \
                     VBI_MAX_PLAN_BYTES (bytes)"
                        .into(),
                ),
            )
            .into());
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

pub use crate::MAX_SWEEP_CELLS;

/// Refuse a sweep grid with more than [`MAX_SWEEP_CELLS`] cells, before listing them
/// (the parse refuses such a `[sweep]` table already, at its span: this guards the
/// axes of any other origin).
pub fn check_sweep_cells(axes: &[SweepAxis]) -> Result<(), LimitError> {
    let cells = axes.iter().map(|a| a.values.len() as f64).product::<f64>();
    if cells > MAX_SWEEP_CELLS as f64 {
        return Err(LimitError::Refused(format!(
            "[sweep] has {cells:.0} cells ({}), above the limit of {MAX_SWEEP_CELLS}; sweep fewer values",
            axes.iter().map(|a| format!("{} × `{}`", a.values.len(), a.path)).collect::<Vec<_>>().join(", ")
        )));
    }
    Ok(())
}

/// Refuse a sweep whose step plans, all held before the runs, would together need more
/// memory than the cap of [`check_plan_size`] (`total` bytes so far, over `cells` cells).
pub fn check_sweep_plan_bytes(total: f64, cells: usize) -> Result<(), LimitError> {
    let cap = max_plan_bytes();
    if total.is_nan() || cap.is_nan() || total > cap {
        return Err(LimitError::Refused(format!(
            "the step plans of the {cells} sweep cells would need more than {:.1} GB of memory together, above the \
             cap of {:.1} GB; sweep fewer values, raise `solver.time_step`, or set VBI_MAX_PLAN_BYTES",
            total / 1e9,
            cap / 1e9
        )));
    }
    Ok(())
}

/// Default cap on the work of a Monte Carlo study, samples × steps; the environment
/// variable `VBI_MAX_SAMPLE_STEPS` replaces it.
pub const DEFAULT_MAX_SAMPLE_STEPS: f64 = 2.0e10;

/// Refuse a Monte Carlo study of more than `VBI_MAX_SAMPLE_STEPS` (default
/// [`DEFAULT_MAX_SAMPLE_STEPS`]) sample-steps, with an estimate of its time (`dofs`:
/// the vehicle's DOFs and the bridge's modes).
pub fn check_sample_steps(samples: usize, steps: usize, dofs: usize) -> Result<(), LimitError> {
    let cap = std::env::var("VBI_MAX_SAMPLE_STEPS")
        .ok()
        .and_then(|v| v.parse::<f64>().ok())
        .unwrap_or(DEFAULT_MAX_SAMPLE_STEPS);
    let work = samples as f64 * steps as f64;
    if work > cap {
        // ~3e7 sample-steps/s on two cores for the 8-DOF truck model; scale by DOFs².
        let rate = 3.0e7 * (64.0 / (dofs * dofs).max(1) as f64);
        return Err(LimitError::Refused(format!(
            "the request is {samples} samples × {steps} steps = {work:.3e} sample-steps, above the cap of {cap:.1e} \
             (estimated {:.0} s); lower `road.samples` / raise `solver.time_step`, or set VBI_MAX_SAMPLE_STEPS",
            work / rate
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

/// Refuse work whose estimated memory, the sum of `parts` (what, bytes), exceeds the
/// memory available ([`available_memory`]), with the figures and `advice` in the message.
pub fn check_memory(parts: &[(&str, f64)], advice: &str) -> Result<(), LimitError> {
    let Some(available) = available_memory() else { return Ok(()) };
    let total: f64 = parts.iter().map(|(_, b)| b).sum();
    if total.is_nan() || total > available {
        let detail = parts
            .iter()
            .filter(|(_, b)| *b > 0.0)
            .map(|(w, b)| format!("{w} {}", gb(*b)))
            .collect::<Vec<_>>()
            .join(", ");
        return Err(LimitError::Refused(format!(
            "the run would need about {} of memory ({detail}), but only {} is available (MemAvailable, \
             /proc/meminfo); {advice}",
            gb(total),
            gb(available)
        )));
    }
    Ok(())
}

/// The memory check before building the bridge model of `spec` (its eigen-solve).
pub fn check_bridge_memory(spec: &ScenarioSpec) -> Result<(), LimitError> {
    let dofs = spec.bridge.estimated_fe_dofs();
    check_memory(
        &[(&format!("bridge model of about {dofs:.0} FE DOFs"), spec.bridge.estimated_build_bytes())],
        "lower `bridge.elements_per_span`",
    )
}

/// The memory of a Monte Carlo study (or one run) of `samples` samples: the step plan
/// (`plan_bytes`), `per_sample` bytes per sample, and the envelope and history of a run
/// of `steps` steps at `probes` probes on `threads` threads. A Monte Carlo study (more
/// than one sample) also holds the engine's copy of the step operators (counted as the
/// whole plan, an upper bound) and, on each thread, the road inputs of a block of
/// [`vbi::analysis::monte_carlo::BLOCK`] samples: elevation and rate at every time
/// point of each of `wheels` wheels (issue 29: Example 1 starting 100 km up the road
/// peaked at 2.3× the estimate, which counted neither).
#[allow(clippy::too_many_arguments)]
pub fn check_study_memory(
    plan_bytes: f64,
    steps: f64,
    samples: usize,
    per_sample: f64,
    probes: usize,
    wheels: usize,
    threads: usize,
    advice: &str,
) -> Result<(), LimitError> {
    let envelope = 4.0 * 8.0 * steps * probes as f64 * (threads as f64 + 2.0);
    let monte_carlo = samples > 1;
    let block = vbi::analysis::monte_carlo::BLOCK as f64;
    let inputs = if monte_carlo { threads as f64 * 2.0 * 8.0 * (steps + 1.0) * wheels as f64 * block } else { 0.0 };
    check_memory(
        &[
            ("step plan", plan_bytes),
            ("the engine's step operators", if monte_carlo { plan_bytes } else { 0.0 }),
            (&format!("{samples} samples at {per_sample:.0} B"), samples as f64 * per_sample),
            ("envelope and history", envelope),
            (&format!("road inputs of {threads} block(s) in flight"), inputs),
        ],
        advice,
    )
}

/// The memory of a covariance propagation: its step plan (`plan_bytes`).
pub fn check_covariance_memory(plan_bytes: f64) -> Result<(), LimitError> {
    check_memory(&[("step plan", plan_bytes)], "raise `solver.time_step`")
}

/// Most points of one sampled road profile (`road.grid_step` over the wheels' path):
/// 2^24, 134 MB of elevations, held once per sample being computed.
pub const MAX_SAMPLED_PROFILE_POINTS: f64 = (1u64 << 24) as f64;

/// Refuse (at `road.grid_step`) a spatial random road whose profile would have more
/// than [`MAX_SAMPLED_PROFILE_POINTS`] points, and bound the memory of the `threads`
/// profiles computed at once: `grid_step = 1e-9`, or `grid_step = 1e-4` with
/// `free_vibration = 100` (2.2e8 points), once failed at run time with a non-finite
/// state instead. Any other road passes.
pub fn check_road_profile(spec: &ScenarioSpec, model: &Model, threads: usize) -> Result<(), LimitError> {
    let RoadSettings::Random(settings) = &spec.road else { return Ok(()) };
    let road = settings.to_numerics();
    if road.model != InputModel::Spatial {
        return Ok(());
    }
    let (grid_step, patch) = (road.grid_step, road.patch_length.unwrap_or(0.0));
    let (lo, hi) = model.wheel_path_extent()?;
    let length = hi - lo + 4.0 * grid_step + patch;
    let points = length / grid_step + 1.0;
    if points.is_finite() && points <= MAX_SAMPLED_PROFILE_POINTS {
        let threads = threads as f64;
        return check_memory(
            &[(&format!("{threads} road profiles of {points:.3e} points"), 8.0 * points * threads)],
            "raise `road.grid_step`",
        );
    }
    Err(spec
        .error_at(
            ErrorKind::InvalidValue,
            "road.grid_step",
            spec.key_span("road", "grid_step").or_else(|| spec.table_span("road")),
            format!(
                "`road.grid_step` = {grid_step} m gives a road profile of {points:.3e} points over the wheels' path \
                 of {length:.1} m, above the limit of {MAX_SAMPLED_PROFILE_POINTS:.3e} points"
            ),
            Some(format!(
                "raise `road.grid_step` to at least {:.2e} m, or shorten the run (`motion.free_vibration`, \
                 `motion.duration`)",
                length / (MAX_SAMPLED_PROFILE_POINTS - 1.0)
            )),
        )
        .into())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The sweep cell limit counts the product of the axes' lengths, and says which.
    #[test]
    fn sweep_cells_over_the_limit_are_refused() {
        let axis = |path: &str, n: usize| SweepAxis {
            path: path.into(),
            values: (0..n).map(|i| toml::Value::Integer(i as i64)).collect(),
        };
        assert!(check_sweep_cells(&[axis("a", 100), axis("b", 100)]).is_ok());
        let e = check_sweep_cells(&[axis("a", 100), axis("b", 101)]).unwrap_err();
        assert!(e.to_string().contains("10100 cells (100 × `a`, 101 × `b`), above the limit of 10000"), "{e}");
    }

    /// Figures in messages stay short for any value.
    #[test]
    fn message_figures() {
        assert_eq!(count(f64::INFINITY), "too many");
        assert_eq!(count(1.2e7), "1.200e7");
        assert_eq!(number(1e-300), "1e-300");
        assert_eq!(gb(3.52e9), "3.52 GB");
        assert_eq!(gb(5e8), "500.0 MB");
    }
}

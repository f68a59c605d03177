//! What one fuzz input exercises: scenario parsing and validation
//! ([`vbi_scenario::parse_scenario`]), model building ([`vbi_scenario::ScenarioSpec::build`])
//! and the step plan ([`vbi::solve::StepPlan::new`]), i.e. everything `vbi check` does
//! before it prints.
//!
//! A panic anywhere is a finding. So is a diagnostic that breaks the promises of
//! docs/robustness.md: every error other than a TOML syntax error names a key path,
//! its span lies inside the text, and it renders.
//!
//! Inputs whose model would be expensive to build (many FE elements, many time steps)
//! are parsed and validated but not built, so that the fuzzer keeps its speed; the
//! CLI refuses such sizes up front anyway (docs/robustness.md, "Size limits").

use vbi::solve::StepPlan;
use vbi_scenario::{ErrorKind, ScenarioError, parse_scenario};

/// Largest bridge FE model built by the fuzz target (elements over all spans).
pub const MAX_FUZZ_ELEMENTS: usize = 200;
/// Largest number of kept modes built by the fuzz target.
pub const MAX_FUZZ_MODES: usize = 40;
/// Largest number of time steps of a step plan built by the fuzz target.
pub const MAX_FUZZ_STEPS: f64 = 20_000.0;

/// How far an input got.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Outcome {
    /// Not valid UTF-8 (the CLI reads scenarios as text and refuses these first).
    NotText,
    /// Rejected by the parser/validator.
    Rejected,
    /// Valid, but too large to build quickly here.
    SkippedLarge,
    /// Valid; `build()` refused it.
    BuildRefused,
    /// Built; the step plan refused it.
    PlanRefused,
    /// Built and planned.
    Planned,
}

/// Check the promises every scenario diagnostic keeps; panic (a finding) if one is broken.
fn check_diagnostic(text: &str, e: &ScenarioError) {
    let rendered = e.render_plain();
    assert!(!rendered.trim().is_empty(), "empty rendering of {e:?}");
    assert!(!e.message().trim().is_empty(), "empty message: {e:?}");
    if let Some(span) = e.span() {
        assert!(
            span.start <= span.end && span.end <= text.len(),
            "span {span:?} outside the text of {} bytes: {e:?}",
            text.len()
        );
    }
    if e.kind() != ErrorKind::Syntax {
        let key = e.key_path().unwrap_or_else(|| panic!("a {:?} error without a key path: {e:?}", e.kind()));
        assert!(!key.is_empty(), "empty key path: {e:?}");
    }
}

/// Exercise one input (bytes from the fuzzer).
pub fn exercise_bytes(data: &[u8]) -> Outcome {
    match std::str::from_utf8(data) {
        Ok(text) => exercise(text),
        Err(_) => Outcome::NotText,
    }
}

/// Exercise one scenario text.
pub fn exercise(text: &str) -> Outcome {
    let spec = match parse_scenario(text, "fuzz.toml") {
        Ok(spec) => spec,
        Err(e) => {
            check_diagnostic(text, &e);
            return Outcome::Rejected;
        }
    };
    for w in &spec.warnings {
        assert!(!w.render_plain().trim().is_empty(), "empty warning rendering");
    }
    let elements = spec.bridge.spans.len().saturating_mul(spec.bridge.elements_per_span);
    if elements > MAX_FUZZ_ELEMENTS || spec.bridge.modes > MAX_FUZZ_MODES {
        return Outcome::SkippedLarge;
    }
    let model = match spec.build() {
        Ok(model) => model,
        Err(e) => {
            check_diagnostic(text, &e);
            return Outcome::BuildRefused;
        }
    };
    let duration = match vbi::motion::run_duration(
        &model.motion,
        model.bridge.length(),
        model.vehicle.wheelbase(),
        &model.run_length,
    ) {
        Ok(d) => d,
        Err(_) => return Outcome::PlanRefused,
    };
    let steps = duration / model.solver.time_step;
    if steps.is_nan() || steps > MAX_FUZZ_STEPS {
        return Outcome::SkippedLarge;
    }
    match StepPlan::new(&model) {
        Ok(plan) => {
            assert!(plan.steps() >= 1, "a plan without steps");
            assert_eq!(plan.schedule.point_count(), plan.steps() + 1, "schedule and operators disagree");
            Outcome::Planned
        }
        Err(_) => Outcome::PlanRefused,
    }
}

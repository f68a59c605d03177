//! What one fuzz input exercises: scenario parsing and validation
//! ([`vbi_scenario::parse_scenario`]), model building ([`vbi_scenario::ScenarioSpec::build`])
//! ([`vbi_scenario::ScenarioSpec::build_model`]) and the step plan ([`vbi::solve::StepPlan::new`]), i.e. everything `vbi check` does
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
    let model = match spec.build_model() {
        Ok(model) => model,
        Err(e) => {
            check_diagnostic(text, &e);
            return Outcome::BuildRefused;
        }
    };
    let duration = match model.run_duration() {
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

/// How far a profile CSV input got.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum ProfileOutcome {
    /// Not valid UTF-8 (the CLI refuses these before parsing).
    NotText,
    /// Refused by the reader, with a message.
    Rejected,
    /// Read; interpolated at its ends and in between.
    Read,
}

/// Exercise the measured-profile reader (`road.profile_file`,
/// [`vbi::road::profile::MeasuredProfile::parse_csv`]) on one input. A panic is a
/// finding; so is an empty error message, a profile whose extent is not finite and
/// ordered, or an elevation that is not finite inside it.
pub fn exercise_profile(data: &[u8]) -> ProfileOutcome {
    use vbi::road::RoadProfile;
    let Ok(text) = std::str::from_utf8(data) else { return ProfileOutcome::NotText };
    match vbi::road::profile::MeasuredProfile::parse_csv(text) {
        Err(e) => {
            assert!(!e.to_string().trim().is_empty(), "empty profile error for {text:?}");
            ProfileOutcome::Rejected
        }
        Ok(p) => {
            let (lo, hi) = p.extent();
            assert!(lo.is_finite() && hi.is_finite() && lo <= hi, "extent {lo} … {hi}");
            assert!(p.covers(lo, hi), "a profile does not cover its own extent");
            for x in [lo, hi, 0.5 * (lo + hi), lo + 0.25 * (hi - lo), lo - 1.0, hi + 1.0] {
                let z = p.elevation(x);
                assert!(z.is_finite(), "elevation {z} at x = {x}");
            }
            ProfileOutcome::Read
        }
    }
}

/// How far a plot input got.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum PlotOutcome {
    /// Refused by every reader, with a message naming the file.
    Rejected,
    /// At least one chart was built (and drawn as SVG when small).
    Drawn,
}

/// Exercise the readers of `vbi plot` ([`vbi_plot::csvplot::charts_from_sources`]) on
/// one input, read as each of history.csv, envelope.csv and sweep.csv, and draw the
/// charts (SVG) of inputs of at most 4 kB. A panic is a finding; so is an error that
/// does not name the file.
pub fn exercise_plot(data: &[u8]) -> PlotOutcome {
    let mut outcome = PlotOutcome::Rejected;
    for name in ["history.csv", "envelope.csv", "sweep.csv"] {
        let sources = [(std::path::PathBuf::from(name), data.to_vec())];
        match vbi_plot::csvplot::charts_from_sources(&sources) {
            Err(e) => {
                let m = e.to_string();
                assert!(m.contains(name), "an error that does not name {name}: {m}");
            }
            Ok(charts) => {
                if data.len() <= 4096 {
                    for (_, chart) in &charts {
                        let _ = vbi_plot::render_svg(chart);
                    }
                }
                if !charts.is_empty() {
                    outcome = PlotOutcome::Drawn;
                }
            }
        }
    }
    outcome
}

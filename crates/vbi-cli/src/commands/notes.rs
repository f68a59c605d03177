//! What `check`, `run` and `sweep` print beside the results (issue 15): plausibility
//! warnings, the result's validity, the design codes' allowances, where outputs may go,
//! the bridge's supports and sections.

use std::path::Path;

use vbi::analysis::Validity;
use vbi::simulation::Simulation;
use vbi_scenario::ScenarioSpec;

use crate::console::say;
use crate::error::CliError;

/// Hz of an angular frequency, rad/s.
pub fn hz(omega: f64) -> f64 {
    omega / (2.0 * std::f64::consts::PI)
}

/// The plausibility warnings of a built scenario, printed on stderr ("warning: …"),
/// followed by the scenario's own warnings (already printed when it was read): all of
/// them, one line each, for summary.json `warnings`.
pub fn warnings(spec: &ScenarioSpec, simulation: &Simulation) -> Vec<String> {
    let plausibility = spec.plausibility_warnings(&simulation.plausibility());
    for w in &plausibility {
        eprintln!("warning: {w}");
    }
    spec.warnings.iter().map(|w| w.message().to_string()).chain(plausibility).collect()
}

/// The line printed next to an impact factor outside the model's validity.
pub fn print_validity(validity: &Validity) -> Result<(), CliError> {
    if let Some(reason) = &validity.reason {
        say!("OUTSIDE THE MODEL'S VALIDITY: {reason}");
    }
    Ok(())
}

/// The mark after an impact factor that is outside the model's validity.
pub fn mark(validity: &Validity) -> &'static str {
    if validity.valid { "" } else { " [outside the model's validity: lift-off]" }
}

/// The design codes' dynamic allowances beside the computed impact factor.
pub fn print_codes(simulation: &Simulation) -> Result<(), CliError> {
    let c = vbi_output::summary::code_impact_factors(simulation);
    let f1 = simulation.model().bridge.angular_frequencies().first().copied().map(hz).unwrap_or(f64::NAN);
    let axles = simulation.model().vehicle.wheels.len();
    say!(
        "design codes (f1 = {f1:.3} Hz, {axles} axle(s)): AASHTO LRFD IM = {:.2} ({:.2} fatigue); JTG D60-2015 μ = {:.4}; \
         CSA S6 (CHBDC) DLA = {:.2}",
        c.aashto_lrfd,
        c.aashto_lrfd_fatigue,
        c.jtg_d60_2015,
        c.chbdc
    );
    say!("  note: {}", vbi::design_codes::CODE_NOTE);
    Ok(())
}

/// `--out` must be a directory, or a path that can become one: an existing regular
/// file (or one among its parents) is bad input (exit 2), named, before any work. Other
/// kinds (a device, a dangling link, a link loop) are left to `OutputDir`'s own check
/// (exit 1, naming what the path is).
pub fn check_out_dir(dir: &Path) -> Result<(), CliError> {
    for p in dir.ancestors().filter(|p| !p.as_os_str().is_empty()) {
        if let Ok(m) = std::fs::symlink_metadata(p) {
            if !m.is_file() {
                return Ok(());
            }
            let what = if p == dir {
                "it is an existing file (a regular file), not a directory".to_string()
            } else {
                format!("`{}` is an existing file (a regular file), not a directory", p.display())
            };
            return Err(CliError::input(format!(
                "--out `{}`: {what}; --out takes a directory (created if missing), e.g. --out results/",
                dir.display()
            )));
        }
    }
    Ok(())
}

/// Supports and sections of the bridge, as `vbi check` prints them.
pub fn bridge_lines(spec: &ScenarioSpec, simulation: &Simulation) -> Vec<String> {
    let bridge = &simulation.model().bridge;
    let positions = bridge.support_positions();
    let mut lines = Vec::new();
    let supports: Vec<String> = positions
        .iter()
        .zip(&spec.bridge.supports)
        .map(|(x, s)| {
            let vertical = match s.vertical_stiffness {
                Some(k) => format!("spring {k:.3e} N/m"),
                None => "rigid".to_string(),
            };
            let rotation = match s.rotational_stiffness {
                Some(k) => format!(", rotational spring {k:.3e} N·m/rad"),
                None => String::new(),
            };
            format!("x = {x:.3} m {vertical}{rotation}")
        })
        .collect();
    lines.push(format!("supports: {}", supports.join("; ")));
    for segment in &spec.bridge.segments {
        let (a, b) = (segment.from, segment.to);
        let at = |x: f64| segment.section.at(if b > a { (x - a) / (b - a) } else { 0.0 }, x);
        let law = match &segment.section {
            vbi::bridge::SectionVariation::Uniform(p) => {
                format!("uniform EI = {:.4e} N·m², m = {:.4e} kg/m", p.flexural_rigidity, p.mass_per_length)
            }
            _ => {
                let xs: Vec<f64> = (0..=4).map(|i| a + (b - a) * i as f64 / 4.0).collect();
                format!(
                    "EI(x) at x = [{}] m: [{}] N·m²; m(x): [{}] kg/m",
                    xs.iter().map(|x| format!("{x:.2}")).collect::<Vec<_>>().join(", "),
                    xs.iter().map(|&x| format!("{:.4e}", at(x).flexural_rigidity)).collect::<Vec<_>>().join(", "),
                    xs.iter().map(|&x| format!("{:.4e}", at(x).mass_per_length)).collect::<Vec<_>>().join(", ")
                )
            }
        };
        lines.push(format!("section:  [{a:.3}, {b:.3}] m: {law}"));
    }
    lines
}

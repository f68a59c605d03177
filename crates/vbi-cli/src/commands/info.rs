//! `vbi modes`, `vbi check`, `vbi examples`.

use serde_json::json;

use crate::console::{say, say_raw};
use crate::embedded;
use crate::error::CliError;
use crate::load::load;

/// `vbi modes SCENARIO [--json]`.
pub fn modes(arg: &str, as_json: bool) -> Result<(), CliError> {
    let loaded = load(arg, &[])?;
    let omega = loaded.model.bridge.angular_frequencies();
    let hz: Vec<f64> = omega.iter().map(|w| w / (2.0 * std::f64::consts::PI)).collect();
    if as_json {
        let v = json!({"angular_frequency": omega, "frequency_hz": hz});
        say!("{v}");
        return Ok(());
    }
    say!("{}: {} modes", loaded.spec.name, omega.len());
    say!("{:>5}  {:>14}  {:>12}  {:>8}", "mode", "ω (rad/s)", "f (Hz)", "ζ");
    for (i, (w, f)) in omega.iter().zip(&hz).enumerate() {
        say!("{:>5}  {:>14.4}  {:>12.5}  {:>8.5}", i + 1, w, f, loaded.model.bridge.damping_ratios()[i]);
    }
    Ok(())
}

/// `vbi check SCENARIO`.
pub fn check(arg: &str) -> Result<(), CliError> {
    let loaded = load(arg, &[])?;
    crate::commands::limits::check_plan_size(&loaded)?;
    let loaded = loaded.simulation(true)?;
    let simulation = &loaded.simulation;
    crate::commands::run::time_step_warnings(simulation.model(), simulation.plan().coefficients.dt);
    say!("ok: the scenario is valid");
    for line in crate::commands::run::describe(&loaded) {
        say!("{line}");
    }
    say!(
        "probes:   [{}] m",
        simulation.model().probes.iter().map(|p| format!("{p:.3}")).collect::<Vec<_>>().join(", ")
    );
    say!("samples:  {}", loaded.spec.samples);
    Ok(())
}

/// `vbi examples [NAME]`.
pub fn examples(name: Option<&str>) -> Result<(), CliError> {
    match name {
        None => {
            for (n, text) in embedded::EXAMPLES {
                let first = text.lines().find(|l| l.starts_with('#')).unwrap_or("").trim_start_matches('#').trim();
                say!("{n:<18} {first}");
            }
            Ok(())
        }
        Some(n) => match embedded::example(n) {
            Some(text) => {
                say_raw!("{text}");
                Ok(())
            }
            None => Err(CliError::input(format!("no built-in example `{n}`"))),
        },
    }
}

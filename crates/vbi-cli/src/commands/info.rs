//! `vbi modes`, `vbi check`, `vbi examples`.

use serde_json::json;

use crate::console::{say, say_raw};
use crate::embedded;
use crate::error::CliError;
use crate::load::load;

/// `vbi modes SCENARIO [--json]`.
pub fn modes(arg: &str, as_json: bool, shapes: Option<&std::path::Path>) -> Result<(), CliError> {
    if let Some(path) = shapes {
        let parent = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(std::path::Path::new("."));
        if path.is_dir() || !parent.is_dir() {
            return Err(CliError::input(format!(
                "--shapes `{}`: give the path of a CSV file in an existing directory (it is a directory, or its \
                 directory does not exist)",
                path.display()
            )));
        }
    }
    let loaded = load(arg, &[])?;
    let omega = loaded.model.bridge.angular_frequencies();
    let hz: Vec<f64> = omega.iter().map(|w| w / (2.0 * std::f64::consts::PI)).collect();
    if let Some(path) = shapes {
        let text = vbi_output::road::mode_shapes_csv(&loaded.model.bridge, SHAPE_POINTS);
        vbi_output::transaction::write_atomic(path, text.as_bytes())
            .map_err(|e| CliError::runtime(format!("--shapes `{}`: cannot write ({e})", path.display())))?;
        if !as_json {
            say!("wrote the shapes of {} modes at {SHAPE_POINTS} points to {}", omega.len(), path.display());
        }
    }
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

/// Points of `vbi modes --shapes`, evenly spaced over the deck (ends included).
const SHAPE_POINTS: usize = 801;

/// `vbi check SCENARIO`.
pub fn check(arg: &str) -> Result<(), CliError> {
    let loaded = load(arg, &[])?;
    crate::commands::limits::check_plan_size(&loaded)?;
    let loaded = loaded.simulation(true)?;
    let simulation = &loaded.simulation;
    crate::commands::run::time_step_warnings(simulation.model(), simulation.plan().coefficients.dt);
    crate::commands::notes::warnings(&loaded.spec, simulation);
    say!("ok: the scenario is valid");
    for line in crate::commands::run::describe(&loaded) {
        say!("{line}");
    }
    for line in crate::commands::notes::bridge_lines(&loaded.spec, simulation) {
        say!("{line}");
    }
    say!(
        "probes:   [{}] m",
        simulation.model().probes.iter().map(|p| format!("{p:.3}")).collect::<Vec<_>>().join(", ")
    );
    say!("samples:  {}", loaded.spec.samples);
    let plan = simulation.plan();
    let (dense, modal) = plan.kernel_costs();
    let dense_bytes = plan.dense_plan_bytes();
    say!(
        "kernel:   {} (solver.kernel = {}; multiply-adds per sample-step: dense {:.0}, modal {:.0}; a dense plan \
         holds about {:.0} MB; docs/solver.md)",
        plan.kernel().name(),
        simulation.model().solver.kernel.name(),
        dense,
        modal,
        dense_bytes / 1e6
    );
    // A measured road: its grid, RMS and estimated ISO class (a note if it is too short).
    if let Some(path) = loaded.spec.profile_path() {
        let analysis = vbi_scenario::fsread::read_text_bounded(&path, vbi_scenario::fsread::PROFILE_LIMIT)
            .ok()
            .and_then(|text| vbi::road::profile::MeasuredProfile::parse_csv(&text).ok())
            .map(|p| vbi::road::classify::analyze_profile(&p));
        match analysis {
            Some(Ok(a)) => {
                for line in crate::commands::road::analysis_lines(&a) {
                    say!("{line}");
                }
            }
            Some(Err(e)) => say!("profile:  no ISO class estimate: {e}"),
            None => {}
        }
    }
    Ok(())
}

/// `vbi examples [NAME]`.
pub fn examples(name: Option<&str>) -> Result<(), CliError> {
    match name {
        None => {
            for (n, text) in embedded::EXAMPLES {
                let mut lines = wrap(&first_sentence(text), EXAMPLES_WIDTH - 19).into_iter();
                say!("{n:<18} {}", lines.next().unwrap_or_default());
                for line in lines {
                    say!("{:<18} {line}", "");
                }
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

/// Width of `vbi examples`' list, columns.
const EXAMPLES_WIDTH: usize = 100;

/// The first sentence of a scenario's leading comment (its first paragraph when no
/// sentence ends in it): the lines that start with `#`, joined, up to the first ". "
/// followed by a capital letter, or a final ".".
pub fn first_sentence(text: &str) -> String {
    let paragraph: Vec<&str> = text
        .lines()
        .skip_while(|l| !l.starts_with('#'))
        .take_while(|l| l.starts_with('#') && !l.trim_start_matches('#').trim().is_empty())
        .map(|l| l.trim_start_matches('#').trim())
        .collect();
    let joined = paragraph.join(" ");
    let chars: Vec<(usize, char)> = joined.char_indices().collect();
    for (k, &(i, c)) in chars.iter().enumerate() {
        if c == '.' {
            match (chars.get(k + 1), chars.get(k + 2)) {
                (None, _) => return joined,
                (Some(&(_, ' ')), Some(&(_, next))) if next.is_uppercase() => return joined[..=i].to_string(),
                _ => {}
            }
        }
    }
    joined
}

/// `text` wrapped at word boundaries into lines of at most `width` characters (a word
/// longer than `width` stands alone).
pub fn wrap(text: &str, width: usize) -> Vec<String> {
    let mut lines = Vec::new();
    let mut line = String::new();
    for word in text.split_whitespace() {
        if !line.is_empty() && line.chars().count() + 1 + word.chars().count() > width {
            lines.push(std::mem::take(&mut line));
        }
        if !line.is_empty() {
            line.push(' ');
        }
        line.push_str(word);
    }
    if !line.is_empty() {
        lines.push(line);
    }
    lines
}

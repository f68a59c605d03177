//! Reading a scenario (a file or a built-in example) into a ready model.

use std::path::{Path, PathBuf};

use vbi::model::Model;
use vbi::road::WheelInputGenerator;
use vbi_scenario::ScenarioSpec;

use crate::embedded;
use crate::error::CliError;
use crate::summary::RoadFacts;

/// A scenario text and where it came from.
#[derive(Debug, Clone)]
pub struct Source {
    /// Name for diagnostics (the path, or `example1 (built-in)`).
    pub origin: String,
    /// The TOML text.
    pub text: String,
    /// Directory relative paths in the scenario are resolved against.
    pub base_dir: PathBuf,
}

/// Read `arg`: a path to a TOML file, or the name of a built-in example.
pub fn read_source(arg: &str) -> Result<Source, CliError> {
    let path = Path::new(arg);
    if path.exists() {
        let text = std::fs::read_to_string(path)
            .map_err(|e| CliError::input(format!("cannot read scenario file `{arg}`: {e}")))?;
        let base_dir = path.parent().map(Path::to_path_buf).unwrap_or_else(|| PathBuf::from("."));
        return Ok(Source { origin: arg.to_string(), text, base_dir });
    }
    if let Some(text) = embedded::example(arg) {
        return Ok(Source { origin: format!("{arg} (built-in)"), text: text.to_string(), base_dir: PathBuf::from(".") });
    }
    let names: Vec<&str> = embedded::EXAMPLES.iter().map(|(n, _)| *n).collect();
    Err(CliError::input(format!(
        "scenario `{arg}` is neither a file nor a built-in example (built-in: {})",
        names.join(", ")
    )))
}

/// A parsed, validated and built scenario.
pub struct Loaded {
    /// Where it came from.
    pub source: Source,
    /// The validated specification.
    pub spec: ScenarioSpec,
    /// The built model.
    pub model: Model,
    /// The road, as a wheel-input generator.
    pub generator: Box<dyn WheelInputGenerator>,
    /// Facts about the road for reports.
    pub road: RoadFacts,
}

/// Command-line overrides of scenario keys.
pub fn overrides(samples: Option<u64>, seed: Option<u64>) -> Vec<(String, toml::Value)> {
    let mut v = Vec::new();
    if let Some(n) = samples {
        v.push(("road.samples".to_string(), toml::Value::Integer(n.min(i64::MAX as u64) as i64)));
    }
    if let Some(s) = seed {
        v.push(("road.seed".to_string(), toml::Value::Integer(s.min(i64::MAX as u64) as i64)));
    }
    v
}

/// Parse, validate and build `source` with `overrides` applied.
pub fn load_source(source: Source, overrides: &[(String, toml::Value)]) -> Result<Loaded, CliError> {
    let spec = vbi_scenario::parse_scenario_with_overrides(&source.text, &source.origin, overrides)
        .map_err(|e| CliError::Input(miette::Report::new(e)))?;
    let model = spec.build().map_err(|e| CliError::Input(miette::Report::new(e)))?;
    let (generator, road) = crate::load::road_generator(&spec, &source.base_dir, &model)?;
    Ok(Loaded { source, spec, model, generator, road })
}

/// Read and load `arg`.
pub fn load(arg: &str, overrides: &[(String, toml::Value)]) -> Result<Loaded, CliError> {
    load_source(read_source(arg)?, overrides)
}

/// The road generator of a scenario.
pub fn road_generator(
    spec: &ScenarioSpec,
    base_dir: &Path,
    model: &Model,
) -> Result<(Box<dyn WheelInputGenerator>, RoadFacts), CliError> {
    let _ = (spec, base_dir, model);
    // INTEGRATION: replaced when the road module lands.
    Ok((
        Box::new(vbi::road::ProfileInputs { profile: vbi::road::SmoothRoad, label: "smooth road".into() }),
        RoadFacts { description: "smooth road".into(), input: "smooth".into(), rms: None, rms_other_convention: None, seed: None },
    ))
}

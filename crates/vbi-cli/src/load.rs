//! Reading a scenario (a file or a built-in example) into a ready model.

use std::path::{Path, PathBuf};

use vbi::model::Model;
use vbi::road::inputs::InputModel;
use vbi::road::{ProfileInputs, SmoothRoad, WheelInputGenerator};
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
    if path.exists() || std::fs::symlink_metadata(path).is_ok() {
        let text = crate::fsread::read_text_bounded(path, crate::fsread::SCENARIO_LIMIT)
            .map_err(|e| CliError::input(format!("cannot read scenario file `{arg}`: {e}")))?;
        let base_dir = path.parent().map(Path::to_path_buf).unwrap_or_else(|| PathBuf::from("."));
        return Ok(Source { origin: arg.to_string(), text, base_dir });
    }
    if let Some(text) = embedded::example(arg) {
        return Ok(Source {
            origin: format!("{arg} (built-in)"),
            text: text.to_string(),
            base_dir: PathBuf::from("."),
        });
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
    /// The random road and its analysis settings, when the road is random.
    pub random: Option<(vbi::road::inputs::RandomRoad, vbi_scenario::road::RandomRoadSettings)>,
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
    load_spec(source, spec)
}

/// [`load_source`] for one cell of a sweep (its [sweep] values are not validated again:
/// see [`vbi_scenario::parse_sweep_cell`]).
pub fn load_cell(source: Source, overrides: &[(String, toml::Value)]) -> Result<Loaded, CliError> {
    let spec = vbi_scenario::parse_sweep_cell(&source.text, &source.origin, overrides)
        .map_err(|e| CliError::Input(miette::Report::new(e)))?;
    load_spec(source, spec)
}

fn load_spec(source: Source, spec: ScenarioSpec) -> Result<Loaded, CliError> {
    let b = &spec.bridge;
    // Nodes: every element end, plus one per section boundary inside a span; 2 DOFs
    // (w, θ) each. The build holds about eight dense n × n matrices (K, M, the Cholesky
    // factor, the reduced matrix, eigenvectors, the static flexibility, workspace):
    // 576 MB estimated for 3002 DOFs, 568 MB peak measured (`vbi check`, 1499 elements).
    let dofs = 2.0 * ((b.spans.len() * b.elements_per_span) as f64 + 1.0 + b.segments.len() as f64);
    crate::commands::limits::check_memory(
        &[(&format!("bridge model of about {dofs:.0} FE DOFs"), 8.0 * 8.0 * dofs * dofs)],
        "lower `bridge.elements_per_span`",
    )?;
    let model = crate::progress::spinner_while(false, "building the bridge model (eigen-solve)", || spec.build())
        .map_err(|e| CliError::Input(miette::Report::new(e)))?;
    let (generator, road) = crate::load::road_generator(&spec, &source.base_dir, &model)?;
    let random = match &spec.road {
        vbi_scenario::road::RoadSettings::Random(settings) => Some((settings.to_numerics(), settings.clone())),
        _ => None,
    };
    Ok(Loaded { source, spec, model, generator, road, random })
}

/// Read and load `arg`; print the scenario's warnings on stderr.
pub fn load(arg: &str, overrides: &[(String, toml::Value)]) -> Result<Loaded, CliError> {
    let loaded = load_source(read_source(arg)?, overrides)?;
    loaded.spec.warnings.iter().for_each(|w| eprint!("{}", w.render_plain()));
    Ok(loaded)
}

/// The road generator of a scenario, and the facts about it reports print.
pub fn road_generator(
    spec: &ScenarioSpec,
    base_dir: &Path,
    model: &Model,
) -> Result<(Box<dyn WheelInputGenerator>, RoadFacts), CliError> {
    use vbi::road::spectrum::Convention;
    use vbi_scenario::road::RoadSettings;
    match &spec.road {
        RoadSettings::Smooth => Ok((
            Box::new(ProfileInputs { profile: SmoothRoad, label: "smooth road".into() }),
            RoadFacts {
                description: "smooth road".into(),
                input: "smooth".into(),
                rms: None,
                rms_other_convention: None,
                seed: None,
                trailing: None,
            },
        )),
        RoadSettings::Random(settings) => {
            let road = settings.to_numerics();
            if road.model == InputModel::Spatial {
                check_profile_points(spec, model, road.grid_step, road.patch_length.unwrap_or(0.0))?;
            }
            road.validate().map_err(|e| {
                CliError::Input(miette::Report::new(spec.error_at(
                    vbi_scenario::ErrorKind::InvalidValue,
                    "road",
                    spec.table_span("road"),
                    format!("[road]: {e}"),
                    None,
                )))
            })?;
            let sp = road.spectrum;
            let other = match sp.convention {
                Convention::Iso => Convention::Paper,
                Convention::Paper => Convention::Iso,
            };
            let class =
                settings.spectrum.class.clone().unwrap_or_else(|| format!("Gd(n0) = {:.3e} m³", sp.coefficient));
            let description = format!(
                "random road, class {class}, {} convention, {} spectrum, input `{}`, initial `{}`",
                sp.convention.name(),
                match sp.shape {
                    vbi::road::spectrum::SpectrumShape::Shaped { cutoff } =>
                        format!("shaped (n_c = {cutoff} cycles/m)"),
                    vbi::road::spectrum::SpectrumShape::PowerLaw { n_min, n_max, waviness } =>
                        format!("ISO power law (w = {waviness}, {n_min}–{n_max} cycles/m)"),
                },
                road.model.name(),
                road.initial.name(),
            ) + &match road.model {
                InputModel::Nonstationary | InputModel::Stationary => {
                    format!(", trailing wheels `{}`", road.trailing.name())
                }
                _ => String::new(),
            };
            let facts = RoadFacts {
                description,
                input: road.model.name().to_string(),
                rms: Some(sp.rms()),
                rms_other_convention: Some((other.name().to_string(), sp.with_convention(other).rms())),
                seed: Some(road.seed),
                trailing: matches!(road.model, InputModel::Nonstationary | InputModel::Stationary)
                    .then(|| road.trailing.name().to_string()),
            };
            Ok((Box::new(road), facts))
        }
        RoadSettings::Measured { path, span } => {
            let full = if path.is_absolute() { path.clone() } else { base_dir.join(path) };
            let bad = |message: String| {
                CliError::Input(miette::Report::new(spec.error_at(
                    vbi_scenario::ErrorKind::InvalidValue,
                    "road.profile_file",
                    Some(span.clone()),
                    format!("`road.profile_file` = \"{}\": {message}", path.display()),
                    Some("a CSV file with the header `x,elevation` (m, m, elevation positive up), sorted by x".into()),
                )))
            };
            let text = crate::fsread::read_text_bounded(&full, crate::fsread::PROFILE_LIMIT)
                .map_err(|e| bad(format!("cannot read `{}`: {e}", full.display())))?;
            let profile = vbi::road::profile::MeasuredProfile::parse_csv(&text)
                .map_err(|e| bad(format!("`{}`: {e}", full.display())))?;
            let plan_extent = path_extent(model)?;
            if !profile.covers(plan_extent.0, plan_extent.1) {
                let (lo, hi) = profile.extent();
                return Err(bad(format!(
                    "`{}` covers x = {lo} … {hi} m, but the wheels travel over x = {:.3} … {:.3} m",
                    full.display(),
                    plan_extent.0,
                    plan_extent.1
                )));
            }
            let label = format!("measured profile {}", full.display());
            let facts = RoadFacts {
                description: label.clone(),
                input: "measured".into(),
                rms: None,
                rms_other_convention: None,
                seed: None,
                trailing: None,
            };
            Ok((Box::new(ProfileInputs { profile, label }), facts))
        }
    }
}

/// The x range the wheels cover over the run.
fn path_extent(model: &Model) -> Result<(f64, f64), CliError> {
    let duration =
        vbi::motion::run_duration(&model.motion, model.bridge.length(), model.vehicle.wheelbase(), &model.run_length)?;
    let start = model.motion.at(0.0).position;
    let end = model.motion.at(duration).position;
    Ok((start - model.vehicle.wheelbase(), end))
}

/// The scenario text with `overrides` applied (dotted paths; missing tables created,
/// except that `road.samples`, `road.seed` and `road.analysis` need a `[road]` table, as
/// in [`vbi_scenario::parse_scenario_with_overrides`]): what was actually run, for the
/// manifest. Comments are not kept. The text itself when it cannot be re-written.
pub fn effective_text(text: &str, overrides: &[(String, toml::Value)]) -> String {
    if overrides.is_empty() {
        return text.to_string();
    }
    let Ok(mut doc) = text.parse::<toml::Table>() else { return text.to_string() };
    for (path, value) in overrides {
        let parts: Vec<&str> = path.split('.').collect();
        if parts.first() == Some(&"road") && !doc.contains_key("road") {
            continue;
        }
        set_dotted(&mut doc, &parts, value.clone());
    }
    toml::to_string(&doc).unwrap_or_else(|_| text.to_string())
}

/// Set `parts` (a dotted path) in `table`, creating tables; nothing when a part on the
/// way is not a table.
fn set_dotted(table: &mut toml::Table, parts: &[&str], value: toml::Value) {
    match parts {
        [] => {}
        [last] => {
            table.insert(last.to_string(), value);
        }
        [first, rest @ ..] => {
            let entry = table.entry(first.to_string()).or_insert_with(|| toml::Value::Table(toml::Table::new()));
            if let toml::Value::Table(t) = entry {
                set_dotted(t, rest, value);
            }
        }
    }
}

/// Most points of one sampled road profile (`road.grid_step` over the wheels' path):
/// 2^24, 134 MB of elevations, held once per sample being computed.
pub const MAX_SAMPLED_PROFILE_POINTS: f64 = (1u64 << 24) as f64;

/// Refuse (exit code 2, at `road.grid_step`) a spatial random road whose profile would
/// have more than [`MAX_SAMPLED_PROFILE_POINTS`] points: `grid_step = 1e-9`, or
/// `grid_step = 1e-4` with `free_vibration = 100` (2.2e8 points), once failed at run
/// time with a non-finite state instead.
fn check_profile_points(spec: &ScenarioSpec, model: &Model, grid_step: f64, patch: f64) -> Result<(), CliError> {
    let (lo, hi) = path_extent(model)?;
    let length = hi - lo + 4.0 * grid_step + patch;
    let points = length / grid_step + 1.0;
    if points.is_finite() && points <= MAX_SAMPLED_PROFILE_POINTS {
        let threads = rayon::current_num_threads() as f64;
        return crate::commands::limits::check_memory(
            &[(&format!("{threads} road profiles of {points:.3e} points"), 8.0 * points * threads)],
            "raise `road.grid_step`",
        );
    }
    Err(CliError::Input(miette::Report::new(spec.error_at(
        vbi_scenario::ErrorKind::InvalidValue,
        "road.grid_step",
        key_span(spec, "road", "grid_step").or_else(|| spec.table_span("road")),
        format!(
            "`road.grid_step` = {grid_step} m gives a road profile of {points:.3e} points over the wheels' path of \
             {length:.1} m, above the limit of {MAX_SAMPLED_PROFILE_POINTS:.3e} points"
        ),
        Some(format!(
            "raise `road.grid_step` to at least {:.2e} m, or shorten the run (`motion.free_vibration`, \
             `motion.duration`)",
            length / (MAX_SAMPLED_PROFILE_POINTS - 1.0)
        )),
    ))))
}

/// The span of `key = value` inside the top-level `table` of the scenario text, found
/// by its text (for diagnostics after validation; `None` when it is not written there).
pub fn key_span(spec: &ScenarioSpec, table: &str, key: &str) -> Option<std::ops::Range<usize>> {
    let header = format!("[{table}]");
    let span = spec.table_span(table).or_else(|| {
        let mut offset = 0;
        for line in spec.source.split_inclusive('\n') {
            if line.trim() == header || line.trim_start().starts_with(&format!("{header} ")) {
                return Some(offset..offset + line.trim_end().len());
            }
            offset += line.len();
        }
        None
    })?;
    let text = spec.source.get(span.start..)?;
    let mut offset = 0;
    for (n, line) in text.split_inclusive('\n').enumerate() {
        let trimmed = line.trim_start();
        if n > 0 && trimmed.starts_with('[') {
            break;
        }
        if let Some(rest) = trimmed.strip_prefix(key)
            && rest.trim_start().starts_with('=')
        {
            let start = span.start + offset + (line.len() - trimmed.len());
            let written = trimmed.split(" #").next().unwrap_or(trimmed).trim_end();
            return Some(start..start + written.len());
        }
        offset += line.len();
    }
    None
}

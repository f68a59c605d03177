//! Reading a scenario (a file or a built-in example) into a ready model.

use vbi::model::Model;
use vbi::road::inputs::InputModel;
use vbi::simulation::{Road, Simulation};
use vbi_output::RoadFacts;
use vbi_scenario::ScenarioSpec;

use crate::error::CliError;

pub use vbi_scenario::Source;

/// Read `arg`: a path to a TOML file, or the name of a built-in example.
pub fn read_source(arg: &str) -> Result<Source, CliError> {
    vbi_scenario::read_source(arg).map_err(|e| CliError::input(e.0))
}

/// A parsed, validated scenario with its model and road built, not yet its step plan:
/// the size checks run between the two ([`Loaded::simulation`] builds the plan).
pub struct Loaded {
    /// Where it came from.
    pub source: Source,
    /// The validated specification.
    pub spec: ScenarioSpec,
    /// The built model.
    pub model: Model,
    /// The road.
    pub road: Road,
    /// Facts about the road for reports.
    pub facts: RoadFacts,
}

/// A scenario ready to run, and what the reports say about it.
pub struct Ready {
    /// Where it came from.
    pub source: Source,
    /// The validated specification.
    pub spec: ScenarioSpec,
    /// The simulation: model, step plan, references, road.
    pub simulation: Simulation,
    /// Facts about the road for reports.
    pub facts: RoadFacts,
}

impl Loaded {
    /// Build the step plan (with a spinner unless `quiet`): the scenario ready to run.
    pub fn simulation(self, quiet: bool) -> Result<Ready, CliError> {
        let Loaded { source, spec, model, road, facts } = self;
        let simulation =
            crate::progress::spinner_while(quiet, "building the step plan", || Simulation::new(model, road))?;
        Ok(Ready { source, spec, simulation, facts })
    }

    /// The analysis the scenario asks for, when its road is random.
    pub fn analysis(&self) -> Option<vbi_scenario::road::AnalysisMethod> {
        match &self.spec.road {
            vbi_scenario::road::RoadSettings::Random(settings) => Some(settings.analysis),
            _ => None,
        }
    }
}

/// Command-line overrides of scenario keys.
pub fn overrides(samples: Option<u64>, seed: Option<u64>) -> Vec<(String, toml::Value)> {
    vbi_scenario::study_overrides(samples, seed)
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

fn load_spec(source: Source, mut spec: ScenarioSpec) -> Result<Loaded, CliError> {
    spec.base_dir = source.base_dir.clone();
    let dofs = spec.bridge.estimated_fe_dofs();
    crate::commands::limits::check_memory(
        &[(&format!("bridge model of about {dofs:.0} FE DOFs"), spec.bridge.estimated_build_bytes())],
        "lower `bridge.elements_per_span`",
    )?;
    let model = crate::progress::spinner_while(false, "building the bridge model (eigen-solve)", || spec.build_model())
        .map_err(|e| CliError::Input(miette::Report::new(e)))?;
    use vbi_scenario::road::RoadSettings;
    if let RoadSettings::Random(settings) = &spec.road {
        let road = settings.to_numerics();
        if road.model == InputModel::Spatial {
            check_profile_points(&spec, &model, road.grid_step, road.patch_length.unwrap_or(0.0))?;
        }
    }
    let road = spec.build_road(&model).map_err(|e| CliError::Input(miette::Report::new(e)))?;
    let facts = RoadFacts::of_spec(&spec);
    Ok(Loaded { source, spec, model, road, facts })
}

/// Read and load `arg`; print the scenario's warnings on stderr.
pub fn load(arg: &str, overrides: &[(String, toml::Value)]) -> Result<Loaded, CliError> {
    let loaded = load_source(read_source(arg)?, overrides)?;
    loaded.spec.warnings.iter().for_each(|w| eprint!("{}", w.render_plain()));
    Ok(loaded)
}

/// Most points of one sampled road profile (`road.grid_step` over the wheels' path):
/// 2^24, 134 MB of elevations, held once per sample being computed.
pub const MAX_SAMPLED_PROFILE_POINTS: f64 = (1u64 << 24) as f64;

/// Refuse (exit code 2, at `road.grid_step`) a spatial random road whose profile would
/// have more than [`MAX_SAMPLED_PROFILE_POINTS`] points: `grid_step = 1e-9`, or
/// `grid_step = 1e-4` with `free_vibration = 100` (2.2e8 points), once failed at run
/// time with a non-finite state instead.
fn check_profile_points(spec: &ScenarioSpec, model: &Model, grid_step: f64, patch: f64) -> Result<(), CliError> {
    let (lo, hi) = model.wheel_path_extent()?;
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
        spec.key_span("road", "grid_step").or_else(|| spec.table_span("road")),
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

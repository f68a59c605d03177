//! Reading a scenario (a file or a built-in example) into a ready model.

use vbi::model::Model;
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

/// Command-line overrides of scenario keys; a value a scenario cannot hold (above
/// 2⁶³ − 1) is bad input.
pub fn overrides(samples: Option<u64>, seed: Option<u64>) -> Result<Vec<(String, toml::Value)>, CliError> {
    vbi_scenario::study_overrides(samples, seed).map_err(|e| CliError::input(e.to_string()))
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
    vbi_scenario::limits::check_bridge_memory(&spec)?;
    let model = crate::progress::spinner_while(false, "building the bridge model (eigen-solve)", || spec.build_model())
        .map_err(|e| CliError::Input(miette::Report::new(e)))?;
    vbi_scenario::limits::check_road_profile(&spec, &model, rayon::current_num_threads())?;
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

//! Scenario files (TOML) → validated domain types → [`vbi::model::Model`].
//!
//! Reading is done in two stages (house style, habit 2):
//! 1. the TOML text is parsed into spanned raw structs that deny unknown keys;
//! 2. the validation turns them into domain types that cannot hold an invalid value
//!    ([`ScenarioSpec`]); [`parse_scenario`] does both.
//!
//! Every failure is a [`ScenarioError`], a [`miette::Diagnostic`] that names the key
//! path (e.g. `bridge.spans[1]`), the value and what is allowed, and underlines the
//! value in the file. Building the numerical model is a separate step,
//! [`ScenarioSpec::build`]. Nothing here panics on any input.
//!
//! The keys, units and defaults are documented in `docs/scenario.md`.
#![warn(missing_docs)]

mod document;
mod error;
pub mod fsread;
pub mod limits;
mod plausibility;
mod raw;
pub mod road;
mod schema;
mod simulation;
pub mod source;
mod text;
mod validate;
mod vehicle_table;

use std::collections::BTreeMap;
use std::ops::Range;
use std::path::Path;

use vbi::VbiError;
use vbi::bridge::{Bridge, BridgeSpec};
use vbi::model::{Model, SolverSettings};
use vbi::motion::{Motion, RunLength};
use vbi::vehicle::VehicleSpec;

pub use error::{ErrorKind, ScenarioError, ScenarioWarning, render_plain, shortened};
pub use road::RoadSettings;
pub use schema::SWEEP_PATHS;
pub use simulation::BuildError;
pub use source::{MAX_STUDY_OPTION, Source, SourceError, StudyOptionError, read_source, study_overrides};
pub use text::effective_text;
pub use validate::traffic::TrafficEntrySpec;

use document::Ctx;

/// A validated scenario: every value is in range and consistent.
#[derive(Debug, Clone)]
pub struct ScenarioSpec {
    /// Scenario name (`name`; default: the file stem of the origin, or "scenario").
    pub name: String,
    /// The scenario's TOML text, for later diagnostics.
    pub source: String,
    /// The bridge (`[bridge]`).
    pub bridge: BridgeSpec,
    /// The vehicle (`[vehicle]`, default model "truck-5dof") with its parameter
    /// overrides applied.
    pub vehicle: VehicleSpec,
    /// Gravity for the static axle loads, m/s² (`vehicle.gravity`, default 9.81).
    pub gravity: f64,
    /// The speed law (`[motion]`).
    pub motion: Motion,
    /// End-of-run rules (`motion.free_vibration`, `hold_after_stop`, `duration`); an
    /// absent `hold_after_stop` is `None`, the default rule that the model resolves
    /// ([`vbi::model::Model::hold_after_stop`]).
    pub run_length: RunLength,
    /// Newmark settings (`[solver]`).
    pub solver: SolverSettings,
    /// Probe positions along the deck, m (`output.probes`; default mid-span of each span).
    pub probes: Vec<f64>,
    /// The road (`[road]`; none: smooth).
    pub road: RoadSettings,
    /// Directory that relative paths in the scenario (`road.profile_file`) are
    /// resolved against (default "."; the parse functions cannot know it: set it to
    /// the scenario file's directory).
    pub base_dir: std::path::PathBuf,
    /// Monte Carlo samples (`road.samples`, default 1; always 1 for a deterministic road).
    pub samples: usize,
    /// Seed of the random road (`road.seed`, default 1).
    pub seed: u64,
    /// Sweep axes (`[sweep]`), in file order.
    pub sweep: Vec<SweepAxis>,
    /// The origin (file name) given to the parser.
    pub origin: String,
    /// The vehicle model's scenario name (e.g. "truck-5dof").
    pub vehicle_model: String,
    /// The `[vehicle.parameters]` overrides (name, value), sorted by name.
    pub vehicle_parameters: Vec<(String, f64)>,
    /// Load transfer, slope terms, brake split (`[vehicle]`) and the deck's surface
    /// offset (`bridge.surface_offset`).
    pub longitudinal: vbi::model::LongitudinalForces,
    /// The vehicle's state at t = 0 (`vehicle.entry_state`). Default
    /// ([`default_entry`]): stationary for one vehicle with DOFs moving onto a random
    /// road that starts stationary; equilibrium otherwise (a smooth road, a measured
    /// profile, `road.initial = "zero"`, a moving force, a vehicle at rest,
    /// `[[vehicles]]`). [`Self::build_model`] also falls back to equilibrium when the
    /// default stationary state does not exist (an undamped vehicle).
    pub entry: vbi::model::EntryState,
    /// `vehicle.entry_state` was given (not the default): a stationary request that
    /// cannot be met is then an error, not a fall-back.
    pub entry_explicit: bool,
    /// Span of the given `vehicle.entry_state` in the source (`None` when not given).
    pub entry_span: Option<Range<usize>>,
    /// Tyre contact (`vehicle.contact`, default linear).
    pub contact: vbi::model::ContactModel,
    /// Several vehicles (`[[vehicles]]`, convoys expanded), vehicle 1 first; empty for
    /// the single `[vehicle]` + `[motion]` form. With several, `vehicle`, `motion`,
    /// `vehicle_model`, `vehicle_parameters` and `longitudinal` describe vehicle 1, and
    /// `run_length` comes from `[run]`.
    pub traffic: Vec<TrafficEntrySpec>,
    /// Doubtful but legal settings (render them before running).
    pub warnings: Vec<ScenarioWarning>,
    /// Spans of the top-level tables, for build-time diagnostics.
    table_spans: BTreeMap<&'static str, Range<usize>>,
}

/// One axis of a parameter sweep: a dotted path (one of [`SWEEP_PATHS`]) and its values.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepAxis {
    /// Dotted path, e.g. "motion.initial_speed".
    pub path: String,
    /// The values, in file order (each was checked to give a valid scenario when
    /// applied alone with [`parse_scenario_with_overrides`]).
    pub values: Vec<toml::Value>,
}

impl SweepAxis {
    /// The override that sets this axis to its `index`-th value.
    pub fn override_at(&self, index: usize) -> Option<(String, toml::Value)> {
        self.values.get(index).map(|v| (self.path.clone(), v.clone()))
    }
}

/// The cells of a sweep grid, each the overrides that set every axis to one of its
/// values, in `vbi sweep`'s order: the first axis varies slowest. One cell with no
/// overrides for no axes.
pub fn sweep_cells(axes: &[SweepAxis]) -> Vec<Vec<(String, toml::Value)>> {
    let mut cells: Vec<Vec<(String, toml::Value)>> = vec![Vec::new()];
    for axis in axes {
        let mut next = Vec::with_capacity(cells.len() * axis.values.len());
        for cell in &cells {
            for value in &axis.values {
                let mut c = cell.clone();
                c.push((axis.path.clone(), value.clone()));
                next.push(c);
            }
        }
        cells = next;
    }
    cells
}

/// Parse and validate a scenario. `origin` is the file name shown in diagnostics
/// (its stem is the default scenario name).
pub fn parse_scenario(text: &str, origin: &str) -> Result<ScenarioSpec, ScenarioError> {
    parse_inner(text, origin, &[], true)
}

/// Parse and validate a scenario after applying `overrides` to the parsed document.
///
/// Each override is a dotted path — any key of the schema, e.g. "motion.initial_speed",
/// "road.class", "road.samples", "road.seed", "bridge.bearing_stiffness",
/// "vehicle.parameters.kf" — and a value (a number, string, boolean or array). Missing
/// tables are created, except that `road.seed` and `road.samples` alone do not create a
/// `[road]` table (a scenario without one is a smooth road with nothing to seed or
/// sample). An unknown path is an error ([`ErrorKind::BadOverride`]). Diagnostics about
/// an overridden value say so.
pub fn parse_scenario_with_overrides(
    text: &str,
    origin: &str,
    overrides: &[(String, toml::Value)],
) -> Result<ScenarioSpec, ScenarioError> {
    parse_inner(text, origin, overrides, true)
}

/// [`parse_scenario_with_overrides`] for one cell of a sweep: the `[sweep]` table is
/// read but its values are not validated again (the whole scenario was parsed once with
/// them), and the result has no sweep axes. Parsing every cell of an `n`-cell grid this
/// way costs `n` parses, not `n` × the number of sweep values.
pub fn parse_sweep_cell(
    text: &str,
    origin: &str,
    overrides: &[(String, toml::Value)],
) -> Result<ScenarioSpec, ScenarioError> {
    parse_inner(text, origin, overrides, false)
}

/// Whether `name` may name a scenario (`name`, and a part's `scenario_name`): 1 to 200
/// characters, not all blank, none a control character.
pub fn is_scenario_name(name: &str) -> bool {
    !name.trim().is_empty() && name.chars().count() <= 200 && !name.chars().any(char::is_control)
}

fn default_name(origin: &str) -> String {
    Path::new(origin)
        .file_stem()
        .and_then(|s| s.to_str())
        .filter(|s| !s.trim().is_empty())
        .unwrap_or("scenario")
        .to_string()
}

fn parse_inner(
    text: &str,
    origin: &str,
    overrides: &[(String, toml::Value)],
    check_sweep: bool,
) -> Result<ScenarioSpec, ScenarioError> {
    let mut ctx = Ctx::new(origin, text);
    let rendered = document::render_overrides(&ctx, overrides)?;
    let mut root = document::parse_text(&ctx, text)?;
    document::apply_overrides(&mut ctx, root.get_mut(), overrides, &rendered)?;
    if !check_sweep {
        // A cell has no sweep axes: its `[sweep]` table is neither indexed nor read again
        // (issue 29: with 10 000 values, each cell re-read them all, and a grid took 33 s
        // to be refused).
        root.get_mut().remove("sweep");
    }
    let index = document::SpanIndex::build(root.get_ref());
    let (sweep_span, raw_sweep) = document::read_sweep(root.get_ref());
    let raw = document::deserialize_raw(&ctx, root, &index)?;

    let mut table_spans = BTreeMap::new();
    for (name, span) in [
        ("bridge", raw.bridge.as_ref().map(|t| t.span())),
        ("vehicle", raw.vehicle.as_ref().map(|t| t.span())),
        ("motion", raw.motion.as_ref().map(|t| t.span())),
        ("road", raw.road.as_ref().map(|t| t.span())),
        ("vehicles", raw.vehicles.as_ref().map(|t| t.span())),
        ("run", raw.run.as_ref().map(|t| t.span())),
    ] {
        if let Some(span) = span.filter(|s| s.end <= text.len()) {
            table_spans.insert(name, span);
        }
    }

    let name = match &raw.name {
        Some(n) => {
            let v = n.get_ref();
            if !is_scenario_name(v) {
                return Err(ctx.error(
                    ErrorKind::InvalidValue,
                    "name",
                    Some(n.span()),
                    format!("`name` = {v:?} is not allowed: a name has 1 to 200 printable characters"),
                    "invalid name",
                    Some("the name labels reports and output files, e.g. `name = \"example1\"`".into()),
                ));
            }
            v.clone()
        }
        None => default_name(origin),
    };

    let mut warnings = validate::Warnings::default();
    let bridge = validate::bridge::validate(&ctx, raw.bridge)?;
    check_vehicle_forms(&ctx, raw.vehicles.as_ref().map(|v| v.span()), &raw.vehicle, &raw.motion, &raw.run)?;
    let (vehicle, motion, run_length, traffic) = match raw.vehicles {
        None => {
            let vehicle = validate::vehicle::validate(&ctx, raw.vehicle, &mut warnings)?;
            let (motion, run_length) = validate::motion::motion(&ctx, raw.motion)?;
            (vehicle, motion, run_length, Vec::new())
        }
        Some(list) => {
            let out = validate::traffic::validate(&ctx, list, raw.run, bridge.length, &mut warnings)?;
            let first = &out.vehicles[0];
            let vehicle = validate::vehicle::VehicleOut {
                spec: first.spec.clone(),
                model: vehicle_table::model_of(&first.model).map_or("truck-5dof", |k| k.name()),
                gravity: out.gravity,
                parameters: first.parameters.clone(),
                longitudinal: first.longitudinal,
                entry: vbi::model::EntryState::Equilibrium,
                entry_span: None,
                contact: out.contact,
                contact_span: out.contact_span.clone(),
            };
            (vehicle, first.motion, out.run_length, out.vehicles)
        }
    };
    let solver = validate::motion::solver(&ctx, raw.solver, &mut warnings)?;
    let probes = validate::motion::probes(&ctx, raw.output, &bridge.spec.spans, bridge.length)?;
    let analysis_span = raw.road.as_ref().and_then(|r| r.get_ref().analysis.as_ref().map(|a| a.span()));
    let road = validate::road::validate(&ctx, raw.road, &mut warnings)?;
    check_lanes_for_covariance(&ctx, &traffic, &road.road, analysis_span)?;
    let entry_explicit = vehicle.entry_span.is_some();
    let entry = if entry_explicit {
        validate::vehicle::check_entry(&ctx, vehicle.entry, vehicle.entry_span.clone(), &road.road)?;
        vehicle.entry
    } else {
        default_entry(&vehicle.spec, &motion, &road.road, !traffic.is_empty())
    };
    validate::vehicle::check_contact(&ctx, vehicle.contact, vehicle.contact_span.clone(), &road.road)?;
    let longitudinal = vbi::model::LongitudinalForces { surface_offset: bridge.surface_offset, ..vehicle.longitudinal };

    let sweep =
        if check_sweep { validate_sweep(&ctx, text, origin, overrides, sweep_span, raw_sweep)? } else { Vec::new() };

    Ok(ScenarioSpec {
        name,
        source: text.to_string(),
        bridge: bridge.spec,
        vehicle: vehicle.spec,
        gravity: vehicle.gravity,
        motion,
        run_length,
        solver,
        probes,
        road: road.road,
        base_dir: std::path::PathBuf::from("."),
        samples: road.samples,
        seed: road.seed,
        sweep,
        origin: origin.to_string(),
        vehicle_model: vehicle.model.to_string(),
        vehicle_parameters: vehicle.parameters,
        longitudinal,
        entry,
        entry_explicit,
        entry_span: vehicle.entry_span.clone(),
        contact: vehicle.contact,
        traffic,
        warnings: warnings.0,
        table_spans,
    })
}

/// The entry state when `vehicle.entry_state` is not given (model notes §5b): a vehicle
/// that reaches the bridge over a random road arrives in its stationary random state, so
/// "stationary" for one vehicle with DOFs (not a moving force), moving at t = 0, on a
/// random road whose initial state is stationary. Otherwise "equilibrium": a smooth road
/// (its stationary state is rest), a measured profile (it contains its own approach: no
/// stationary law), `road.initial = "zero"` (the road itself starts at rest), a moving
/// force or a vehicle at rest (nothing to set), and `[[vehicles]]` (not available).
pub fn default_entry(
    vehicle: &VehicleSpec,
    motion: &Motion,
    road: &RoadSettings,
    several_vehicles: bool,
) -> vbi::model::EntryState {
    use vbi::model::EntryState;
    let stationary_road = matches!(road, RoadSettings::Random(r) if r.road.initial != road::InitialState::Zero);
    let has_dofs = vehicle.kind() != vbi::vehicle::VehicleKind::MovingForce;
    if stationary_road && has_dofs && !several_vehicles && motion.initial_speed > 0.0 {
        EntryState::Stationary
    } else {
        EntryState::Equilibrium
    }
}

/// The single-vehicle form (`[vehicle]` + `[motion]`) and `[[vehicles]]` (+ `[run]`)
/// exclude each other.
fn check_vehicle_forms(
    ctx: &Ctx,
    vehicles: Option<Range<usize>>,
    vehicle: &Option<raw::S<raw::RawVehicle>>,
    motion: &Option<raw::S<raw::RawMotion>>,
    run: &Option<raw::S<raw::RawRun>>,
) -> Result<(), ScenarioError> {
    match vehicles {
        Some(list) => {
            for (table, span) in
                [("vehicle", vehicle.as_ref().map(|v| v.span())), ("motion", motion.as_ref().map(|m| m.span()))]
            {
                if let Some(span) = span {
                    return Err(ctx.conflict(
                        table,
                        Some(span),
                        format!(
                            "[{table}] and [[vehicles]] (line {}) cannot both be given: [vehicle] with [motion] is one \
                             vehicle, [[vehicles]] lists several",
                            ctx.line_of(list.start)
                        ),
                        "conflicts with [[vehicles]]",
                        format!(
                            "move the {table} keys into a [[vehicles]] entry{}, and the run keys (duration, \
                             free_vibration, hold_after_stop) into [run]",
                            if table == "motion" { " as `motion = { … }`" } else { "" }
                        ),
                    ));
                }
            }
            Ok(())
        }
        None => match run {
            Some(r) => Err(ctx.conflict(
                "run",
                Some(r.span()),
                "[run] goes with [[vehicles]]; with [vehicle] and [motion], the run keys are in [motion]".to_string(),
                "without [[vehicles]]",
                "move `duration`, `free_vibration` and `hold_after_stop` into [motion]".into(),
            )),
            None => Ok(()),
        },
    }
}

/// Covariance propagation refuses several vehicles in one lane on the spatial road
/// (docs/traffic.md §3): say so before any work, pointing at `road.analysis`.
fn check_lanes_for_covariance(
    ctx: &Ctx,
    traffic: &[TrafficEntrySpec],
    road: &RoadSettings,
    analysis_span: Option<Range<usize>>,
) -> Result<(), ScenarioError> {
    let RoadSettings::Random(settings) = road else { return Ok(()) };
    if settings.analysis != road::AnalysisMethod::Covariance
        || settings.road.model != vbi::road::inputs::InputModel::Spatial
    {
        return Ok(());
    }
    let Some(lane) = traffic.iter().map(|v| v.lane).find(|&l| traffic.iter().filter(|v| v.lane == l).count() > 1)
    else {
        return Ok(());
    };
    Err(ctx.conflict(
        "road.analysis",
        analysis_span,
        format!(
            "`road.analysis` = \"covariance\" cannot follow several vehicles in one lane (lane {lane}) on the spatial \
             road: the road between them would be a Padé delay, whose measured error is 8.7 % to 44 % of the std \
             (docs/traffic.md §3)"
        ),
        "several vehicles in one lane",
        "use `analysis = \"monte-carlo\"` (exact for a convoy), or put the vehicles in different lanes".into(),
    ))
}

/// Most values on one sweep axis.
const MAX_SWEEP_VALUES: usize = 10_000;

/// Most cells of a sweep (the product of its axes' lengths).
pub const MAX_SWEEP_CELLS: usize = 10_000;

/// `text` without its `[sweep]` table (the text itself if it has none or cannot be
/// re-written; the caller has parsed it already).
fn sweepless_text(text: &str) -> String {
    let Ok(mut t) = text.parse::<toml::Table>() else { return text.to_string() };
    if t.remove("sweep").is_none() {
        return text.to_string();
    }
    toml::to_string(&t).unwrap_or_else(|_| text.to_string())
}

fn validate_sweep(
    ctx: &Ctx,
    text: &str,
    origin: &str,
    overrides: &[(String, toml::Value)],
    sweep_span: Option<Range<usize>>,
    raw: Vec<document::RawSweepAxis>,
) -> Result<Vec<SweepAxis>, ScenarioError> {
    if let Some(span) = &sweep_span
        && raw.is_empty()
    {
        return Err(ctx.error(
            ErrorKind::InvalidValue,
            "sweep",
            Some(span.clone()),
            "[sweep] is empty: give at least one path with an array of values".to_string(),
            "empty sweep",
            Some(format!(
                "e.g. `motion.initial_speed = [5.0, 10.0, 15.0]`; paths: {}",
                error::quoted_list(SWEEP_PATHS)
            )),
        ));
    }
    // Structure first (paths, types, lengths), then the number of cells, and only then
    // the values one by one: a grid far too large is refused before any value is
    // checked (two axes of 10 000 values were once validated for minutes, issue 17).
    let mut checked: Vec<document::RawSweepAxis> = Vec::new();
    for axis in raw {
        let path = format!("sweep.{}", axis.path);
        if let Some(found) = axis.not_array {
            return Err(ctx.error(
                ErrorKind::WrongType,
                &path,
                Some(axis.array_span.clone()),
                format!("`{path}` has the wrong type: expected an array of values, found {found}"),
                "expected an array",
                Some(if axis.path.is_empty() {
                    "[sweep] holds dotted paths with arrays, e.g. `motion.initial_speed = [5.0, 10.0, 15.0]`"
                        .to_string()
                } else {
                    format!("write `{} = [ … ]` with one value per run", axis.path)
                }),
            ));
        }
        if !schema::is_sweep_path(&axis.path) {
            let suggestion = error::suggest(&axis.path, SWEEP_PATHS.iter().copied());
            let mut help = match suggestion {
                Some(s) => format!("did you mean `{s}`? "),
                None => String::new(),
            };
            help.push_str(&format!("sweepable paths: {}", error::quoted_list(SWEEP_PATHS)));
            return Err(ctx.error(
                ErrorKind::UnknownKey,
                &path,
                Some(axis.key_span.clone()),
                format!("`{path}`: `{}` cannot be swept", axis.path),
                match suggestion {
                    Some(s) => format!("not a sweepable path; did you mean `{s}`?"),
                    None => "not a sweepable path".to_string(),
                },
                Some(help),
            ));
        }
        if checked.iter().any(|a| a.path == axis.path) {
            return Err(ctx.conflict(
                &path,
                Some(axis.key_span.clone()),
                format!("`{path}` is swept twice"),
                "second sweep of this path",
                "a path may appear once in [sweep] (as a nested key or a quoted dotted key, not both)".into(),
            ));
        }
        if axis.values.is_empty() || axis.values.len() > MAX_SWEEP_VALUES {
            return Err(ctx.error(
                ErrorKind::InvalidValue,
                &path,
                Some(axis.array_span.clone()),
                format!(
                    "`{path}` has {} values: a sweep axis takes from 1 to {MAX_SWEEP_VALUES} values",
                    axis.values.len()
                ),
                if axis.values.is_empty() { "empty array" } else { "too many values" },
                Some(format!("e.g. `{} = [...]` with the values to run", axis.path)),
            ));
        }
        checked.push(axis);
    }
    let cells = checked.iter().map(|a| a.values.len() as f64).product::<f64>();
    if cells > MAX_SWEEP_CELLS as f64 {
        return Err(ctx.error(
            ErrorKind::InvalidValue,
            "sweep",
            sweep_span.clone(),
            format!(
                "[sweep] has {cells:.0} cells ({}), above the limit of {MAX_SWEEP_CELLS}",
                checked.iter().map(|a| format!("{} × `{}`", a.values.len(), a.path)).collect::<Vec<_>>().join(", ")
            ),
            "too many cells",
            Some("a sweep runs every combination of its axes' values: sweep fewer values".into()),
        ));
    }
    // Each value is checked against the scenario without its [sweep] table, so the cost
    // of one check does not grow with the number of values (linear, not quadratic).
    let sweepless = sweepless_text(text);
    let mut axes: Vec<SweepAxis> = Vec::new();
    for axis in checked {
        let path = format!("sweep.{}", axis.path);
        let mut values = Vec::with_capacity(axis.values.len());
        for (k, (value, span)) in axis.values.into_iter().enumerate() {
            let item_path = format!("{path}[{k}]");
            let Some(value) = value else {
                return Err(ctx.error(
                    ErrorKind::WrongType,
                    &item_path,
                    Some(span),
                    format!("`{item_path}` is not a usable TOML value"),
                    "unusable value",
                    None,
                ));
            };
            let mut with_value = overrides.to_vec();
            with_value.push((axis.path.clone(), value.clone()));
            if let Err(inner) = parse_inner(&sweepless, origin, &with_value, false) {
                let inner_message =
                    inner.message().replace(&format!(" (set by the override `{} = {}`)", axis.path, value), "");
                return Err(ctx.error(
                    inner.kind(),
                    &item_path,
                    Some(span),
                    format!("sweep value `{item_path}` = {value} gives an invalid scenario: {inner_message}"),
                    "invalid for this path",
                    inner.help_text().map(str::to_string),
                ));
            }
            values.push(value);
        }
        axes.push(SweepAxis { path: axis.path, values });
    }
    Ok(axes)
}

impl ScenarioSpec {
    /// Build the numerical model: the bridge's FE model and modes
    /// ([`Bridge::build`]), the vehicle from the library's defaults of
    /// [`ScenarioSpec::vehicle_model`] with the scenario's parameter overrides
    /// ([`vbi::vehicle::VehicleKind::defaults`], [`vbi::vehicle::ParameterInfo::set`],
    /// [`VehicleSpec::build`]), and a check that the run ends
    /// ([`vbi::motion::run_duration`]). A [`VbiError`] becomes a diagnostic pointing at
    /// the table it concerns.
    pub fn build_model(&self) -> Result<Model, ScenarioError> {
        let bridge = Bridge::build(&self.bridge).map_err(|e| self.numerics_error("bridge", e))?;
        let kind = vehicle_table::model_of(&self.vehicle_model).ok_or_else(|| {
            self.numerics_error(
                "vehicle",
                VbiError::Vehicle(format!("the library has no vehicle model \"{}\"", self.vehicle_model)),
            )
        })?;
        let mut vehicle_spec = kind.defaults();
        for (name, value) in &self.vehicle_parameters {
            let info = kind.parameters().iter().find(|p| p.name == name).ok_or_else(|| {
                let allowed: Vec<&str> = kind.parameters().iter().map(|p| p.name).collect();
                self.numerics_error(
                    "vehicle",
                    VbiError::Vehicle(format!(
                        "{}: unknown parameter `{name}`; allowed: {}",
                        kind.name(),
                        allowed.join(", ")
                    )),
                )
            })?;
            info.set(&mut vehicle_spec, *value);
        }
        let vehicle = vehicle_spec.build().map_err(|e| self.numerics_error("vehicle", e))?;
        if !self.traffic.is_empty() {
            return self.build_traffic_model(bridge);
        }
        let model = Model {
            bridge,
            vehicle,
            motion: self.motion,
            run_length: self.run_length,
            solver: self.solver,
            probes: self.probes.clone(),
            gravity: self.gravity,
            longitudinal: self.longitudinal,
            entry: self.entry,
            contact: self.contact,
            traffic: None,
        };
        model.run_duration().map_err(|e| self.numerics_error("motion", e))?;
        // The stationary entry needs a vehicle whose response decays on a rigid road;
        // without one (an undamped vehicle) the default is equilibrium, and a given
        // "stationary" is bad input naming the key, before any work (issue 29: it failed
        // at run time with exit 1 and no key).
        let mut model = model;
        if model.entry == vbi::model::EntryState::Stationary
            && let Err(e) = vbi::analysis::entry::slowest_decay_rate(&model)
        {
            if self.entry_explicit {
                let span = self.entry_span.clone().or_else(|| self.table_span("vehicle"));
                return Err(self.error_at(
                    ErrorKind::Build,
                    "vehicle.entry_state",
                    span,
                    format!("`vehicle.entry_state` = \"stationary\" cannot be met: {e}"),
                    Some(
                        "give the suspension or the tyres some damping in [vehicle.parameters], or use \
                         `entry_state = \"equilibrium\"`"
                            .to_string(),
                    ),
                ));
            }
            model.entry = vbi::model::EntryState::Equilibrium;
        }
        Ok(model)
    }

    /// [`Self::build_model`] for `[[vehicles]]`: every vehicle built from its model
    /// and parameters, [`Model::with_traffic`], and a check that the run ends and that
    /// no two vehicles of a lane collide.
    fn build_traffic_model(&self, bridge: Bridge) -> Result<Model, ScenarioError> {
        let mut vehicles = Vec::with_capacity(self.traffic.len());
        for entry in &self.traffic {
            let vehicle = entry.spec.build().map_err(|e| {
                self.numerics_error("vehicles", VbiError::Vehicle(format!("vehicle `{}`: {e}", entry.name)))
            })?;
            vehicles.push(vbi::traffic::TrafficVehicle {
                name: entry.name.clone(),
                vehicle,
                motion: entry.motion,
                lane: entry.lane,
                direction: entry.direction,
                longitudinal: entry.longitudinal,
            });
        }
        let probes = self.probes.clone();
        let mut model = Model::with_traffic(bridge, vbi::traffic::Traffic { vehicles }, probes)
            .map_err(|e| self.numerics_error("vehicles", e))?;
        model.run_length = self.run_length;
        model.solver = self.solver;
        model.gravity = self.gravity;
        model.longitudinal =
            vbi::model::LongitudinalForces { surface_offset: self.longitudinal.surface_offset, ..Default::default() };
        model.contact = self.contact;
        // The schedule checks that the run ends (its step count needs the run's length)
        // and that no two vehicles of a lane collide.
        model.schedule().map_err(|e| self.numerics_error("vehicles", e))?;
        Ok(model)
    }

    /// A diagnostic about this scenario at `span` (a byte range of [`Self::source`],
    /// e.g. the `span` of [`RoadSettings::Measured`]), for errors found after parsing
    /// (a profile file that cannot be read …). `key_path` names the key.
    pub fn error_at(
        &self,
        kind: ErrorKind,
        key_path: &str,
        span: Option<Range<usize>>,
        message: impl Into<String>,
        help: Option<String>,
    ) -> ScenarioError {
        let ctx = Ctx::new(&self.origin, &self.source);
        ctx.error(kind, key_path, span, message, "here", help)
    }

    /// Span of a top-level table ("bridge", "vehicle", "motion", "road", "vehicles",
    /// "run") in the source.
    pub fn table_span(&self, table: &str) -> Option<Range<usize>> {
        self.table_spans.get(table).cloned()
    }

    pub(crate) fn numerics_error(&self, table: &'static str, e: VbiError) -> ScenarioError {
        let kind = match e {
            VbiError::NotPositiveDefinite { .. }
            | VbiError::TooLarge(_)
            | VbiError::Samples(_)
            | VbiError::TooManySteps { .. } => ErrorKind::Build,
            _ if e.subsystem().is_some() => ErrorKind::Build,
            _ => ErrorKind::Numerics,
        };
        let ill_conditioned = e.to_string().contains("eigen-solution");
        let help = match table {
            "bridge" if ill_conditioned => {
                "the eigenproblem is ill-conditioned: the section's stiffness (`E` × `I`, or `flexural_rigidity`) \
                 is extreme for its `mass_per_length` and the supports (`bearing_stiffness`); check their values \
                 and units (SI: N/m², m⁴, kg/m, N/m)"
            }
            "bridge" => "check the spans, sections and supports in [bridge]",
            "vehicle" => "check the model and [vehicle.parameters]",
            "vehicles" => {
                "check the [[vehicles]] entries: their models and parameters, their starts and speed laws (every \
                 vehicle must leave the deck or stop, and followers in a lane must stay behind their leader), and [run]"
            }
            _ => "check [motion]: the run must end (the vehicle leaves the deck, stops, or `duration` is set)",
        };
        self.error_at(
            kind,
            table,
            self.table_span(table),
            format!("[{table}] cannot be built: {e}"),
            Some(help.to_string()),
        )
    }
}

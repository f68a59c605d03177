//! The native part of the Python package `vbi` (`vbi._vbi`): scenarios read and
//! validated by vbi-scenario, runs by [`vbi::simulation::Simulation`], and the results
//! as vbi-output builds them for `vbi run --out` (the same summary.json, the columns of
//! the CSV tables as NumPy arrays of the engine's own f64). The Python layer
//! (`python/vbi/__init__.py`) wraps these functions into `vbi.run`, `vbi.Result`, ….
//!
//! Every computation runs with the GIL released. A Monte Carlo run runs on a worker
//! thread while the calling thread checks for signals every 50 ms: Ctrl-C
//! (KeyboardInterrupt) sets the engine's cancellation flag through its progress
//! callback, and the run stops after the blocks in flight.

use std::ops::ControlFlow;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Condvar, Mutex};
use std::time::Duration;

use numpy::PyArray1;
use pyo3::create_exception;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};

use vbi::VbiError;
use vbi::analysis::{CovarianceResult, CovarianceSettings, MonteCarloResult, RunReport};
use vbi::model::Model;
use vbi::simulation::{MonteCarloOptions, Road, Simulation};
use vbi_output::{RoadFacts, summary};
use vbi_scenario::limits::{self, LimitError};
use vbi_scenario::road::{AnalysisMethod, RoadSettings};
use vbi_scenario::{ScenarioError as SpecError, ScenarioSpec, Source};

create_exception!(
    _vbi,
    ScenarioError,
    PyValueError,
    "A scenario the CLI would refuse with exit code 2: `.key` (dotted key path or None), `.line`, `.column` (1-based, \
     None for a value set by an override), `.message` (the CLI's one-line message), `.help`, `.kind`; str() is the \
     CLI's diagnostic."
);
create_exception!(
    _vbi,
    PhysicalError,
    PyValueError,
    "A valid scenario whose model fails a physical check (a static deflection too small to divide by, a run that \
     never ends, a matrix that is not positive definite, …)."
);
create_exception!(
    _vbi,
    SimulationError,
    PyRuntimeError,
    "A failure at run time (a non-finite state, results that are not finite): the CLI's exit code 1."
);

/// 1-based (line, column) of byte `offset` in `text` (column in characters).
fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let mut offset = offset.min(text.len());
    while !text.is_char_boundary(offset) {
        offset -= 1;
    }
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}

fn scenario_error(py: Python<'_>, e: &SpecError, text: &str) -> PyErr {
    let err = ScenarioError::new_err(e.render_plain());
    let value = err.value(py);
    let (line, column) = match e.span() {
        Some(span) => {
            let (l, c) = line_column(text, span.start);
            (Some(l), Some(c))
        }
        None => (None, None),
    };
    let set = || -> PyResult<()> {
        value.setattr("key", e.key_path())?;
        value.setattr("line", line)?;
        value.setattr("column", column)?;
        value.setattr("message", e.message())?;
        value.setattr("help", e.help_text())?;
        value.setattr("kind", e.kind().code())?;
        value.setattr("origin", e.origin())?;
        Ok(())
    };
    match set() {
        Ok(()) => err,
        Err(other) => other,
    }
}

/// The overrides of `samples` and `seed`; a value a scenario cannot hold (above 2⁶³ − 1)
/// raises ScenarioError naming its key, as the CLI refuses it (never clamped).
fn study_options(py: Python<'_>, samples: Option<u64>, seed: Option<u64>) -> PyResult<Vec<(String, toml::Value)>> {
    vbi_scenario::study_overrides(samples, seed).map_err(|e| {
        let err = plain_scenario_error(py, e.to_string());
        let _ = err.value(py).setattr("key", e.key);
        err
    })
}

fn plain_scenario_error(py: Python<'_>, message: String) -> PyErr {
    let err = ScenarioError::new_err(message.clone());
    let value = err.value(py);
    for (k, v) in [("key", None), ("line", None), ("column", None), ("help", None), ("kind", None)] {
        let _ = value.setattr(k, v as Option<&str>);
    }
    let _ = value.setattr("message", message);
    err
}

/// A failure of the numerics: a physical check (ValueError) unless it happened at run
/// time (a non-finite state).
fn numerics_error(e: VbiError) -> PyErr {
    match e {
        VbiError::NonFinite { .. } => SimulationError::new_err(e.to_string()),
        _ => PhysicalError::new_err(e.to_string()),
    }
}

/// A refusal of [`vbi_scenario::limits`] (the CLI's exit code 2): ScenarioError, with
/// the key, line and column when it is tied to one key (`solver.time_step`,
/// `road.grid_step`); PhysicalError when the estimate itself failed.
fn limit_error(py: Python<'_>, e: LimitError, text: &str) -> PyErr {
    match e {
        LimitError::Scenario(e) => scenario_error(py, &e, text),
        LimitError::Refused(message) => plain_scenario_error(py, message),
        LimitError::Numerics(e) => numerics_error(e),
    }
}

/// `text` as a message shows it ([`vbi_scenario::shortened`]: a 100 000-character key is
/// not printed whole).
fn shown(text: &str) -> String {
    vbi_scenario::shortened(text).into_owned()
}

/// A value's repr for a message, cut as [`shown`] cuts; its type's name when the repr
/// itself fails (a structure too deep to repr).
fn short_repr(value: &Bound<'_, PyAny>) -> String {
    match value.repr() {
        Ok(r) => shown(&r.to_string_lossy()),
        Err(_) => format!("a {} too deep to show", value.get_type().name().map(|n| n.to_string()).unwrap_or_default()),
    }
}

/// A Python str as Rust text, or ScenarioError naming `key` (a lone surrogate cannot be
/// written in a scenario).
fn text_of(value: &Bound<'_, PyAny>, key: &str, what: &str) -> PyResult<String> {
    if !value.is_instance_of::<PyString>() {
        return Err(override_error(
            value.py(),
            key,
            format!("override `{}`: {what} must be a str, got {}", shown(key), short_repr(value)),
        ));
    }
    value.extract::<String>().map_err(|_| {
        override_error(
            value.py(),
            key,
            format!(
                "override `{}`: {what} {} is not valid Unicode text (a lone surrogate?)",
                shown(key),
                short_repr(value)
            ),
        )
    })
}

/// ScenarioError for an override's value, with `.key` set to the override's key.
fn override_error(py: Python<'_>, key: &str, message: String) -> PyErr {
    let err = plain_scenario_error(py, message);
    let _ = err.value(py).setattr("key", key);
    err
}

/// Deepest nesting of lists and dicts an override value may have (a scenario's deepest
/// value, a list of tables of lists, is 3 deep).
const MAX_OVERRIDE_DEPTH: usize = 32;

/// Most items (scalars, lists and dicts, counted together) in all of one call's
/// override values.
const MAX_OVERRIDE_ITEMS: usize = 1_000_000;

/// Python value → TOML value (bool, int, float, str, list/tuple, dict), as deep as
/// [`MAX_OVERRIDE_DEPTH`] and with at most [`MAX_OVERRIDE_ITEMS`] items in all, and with
/// strings no longer than the CLI's scenario file limit; anything else raises ScenarioError
/// naming the key (issue 29: a self-referential
/// list, or one 8 000 deep, crashed the interpreter; a 300 MB string took 5 GB).
fn to_toml(value: &Bound<'_, PyAny>, key: &str) -> PyResult<toml::Value> {
    let mut items = 0usize;
    to_toml_within(value, key, 0, &mut items)
}

fn to_toml_within(value: &Bound<'_, PyAny>, key: &str, depth: usize, items: &mut usize) -> PyResult<toml::Value> {
    *items += 1;
    if *items > MAX_OVERRIDE_ITEMS {
        return Err(override_error(
            value.py(),
            key,
            format!("override `{}`: more than {MAX_OVERRIDE_ITEMS} items in the values of one call", shown(key)),
        ));
    }
    if depth > MAX_OVERRIDE_DEPTH {
        return Err(override_error(
            value.py(),
            key,
            format!(
                "override `{}`: lists or dicts nested deeper than {MAX_OVERRIDE_DEPTH} (a scenario value is at most 3 deep; \
             is the value self-referential?)",
                shown(key)
            ),
        ));
    }
    if value.is_instance_of::<PyBool>() {
        return Ok(toml::Value::Boolean(value.extract()?));
    }
    if value.is_instance_of::<PyInt>() {
        return value.extract::<i64>().map(toml::Value::Integer).map_err(|_| {
            override_error(
                value.py(),
                key,
                format!(
                    "override `{}`: the integer {} is outside the range a scenario holds (−2^63 … 2^63 − 1)",
                    shown(key),
                    short_repr(value)
                ),
            )
        });
    }
    if value.is_instance_of::<PyFloat>() {
        return Ok(toml::Value::Float(value.extract()?));
    }
    if value.is_instance_of::<PyString>() {
        let text = text_of(value, key, "a string")?;
        if text.len() as u64 > vbi_scenario::fsread::SCENARIO_LIMIT {
            return Err(override_error(
                value.py(),
                key,
                format!(
                    "override `{}`: a string of {} bytes, above the scenario limit of {} bytes",
                    shown(key),
                    text.len(),
                    vbi_scenario::fsread::SCENARIO_LIMIT
                ),
            ));
        }
        return Ok(toml::Value::String(text));
    }
    if value.is_instance_of::<PyList>() || value.is_instance_of::<PyTuple>() {
        let items: Vec<toml::Value> =
            value.try_iter()?.map(|v| to_toml_within(&v?, key, depth + 1, items)).collect::<PyResult<_>>()?;
        return Ok(toml::Value::Array(items));
    }
    if let Ok(dict) = value.cast::<PyDict>() {
        let mut table = toml::map::Map::new();
        for (k, v) in dict.iter() {
            table.insert(text_of(&k, key, "a table's key")?, to_toml_within(&v, key, depth + 1, items)?);
        }
        return Ok(toml::Value::Table(table));
    }
    // NumPy scalars and anything else that is a number.
    if let Ok(x) = value.extract::<f64>() {
        return Ok(toml::Value::Float(x));
    }
    Err(override_error(
        value.py(),
        key,
        format!(
            "override `{}`: the value {} is not a bool, int, float, str, list or dict",
            shown(key),
            short_repr(value)
        ),
    ))
}

/// A validated scenario: its text, where it came from, and the overrides applied to it.
#[pyclass(module = "vbi._vbi")]
#[derive(Clone)]
pub struct Scenario {
    source: Source,
    overrides: Vec<(String, toml::Value)>,
    name: String,
}

impl Scenario {
    fn parse(&self, py: Python<'_>, extra: &[(String, toml::Value)]) -> PyResult<ScenarioSpec> {
        let mut all = self.overrides.clone();
        all.extend_from_slice(extra);
        let mut spec = vbi_scenario::parse_scenario_with_overrides(&self.source.text, &self.source.origin, &all)
            .map_err(|e| scenario_error(py, &e, &self.source.text))?;
        spec.base_dir = self.source.base_dir.clone();
        Ok(spec)
    }

    fn checked(py: Python<'_>, source: Source, overrides: Vec<(String, toml::Value)>) -> PyResult<Scenario> {
        let mut s = Scenario { source, overrides, name: String::new() };
        s.name = s.parse(py, &[])?.name;
        Ok(s)
    }
}

#[pymethods]
impl Scenario {
    /// Read and validate a scenario file (TOML). Relative paths in it
    /// (`road.profile_file`) resolve against its directory. Raises ScenarioError.
    #[staticmethod]
    fn from_file(py: Python<'_>, path: PathBuf) -> PyResult<Scenario> {
        let source = Source::file(&path).map_err(|e| plain_scenario_error(py, e.0))?;
        Scenario::checked(py, source, Vec::new())
    }

    /// Validate a scenario given as TOML text; `origin` names it in diagnostics, and
    /// relative paths resolve against `base_dir` (default ".").
    #[staticmethod]
    #[pyo3(signature = (text, origin = "scenario.toml", base_dir = None))]
    fn from_toml(py: Python<'_>, text: String, origin: &str, base_dir: Option<PathBuf>) -> PyResult<Scenario> {
        // The CLI's limit on scenario files (issue 29: a 300 MB text took 5 GB).
        if text.len() as u64 > vbi_scenario::fsread::SCENARIO_LIMIT {
            return Err(plain_scenario_error(
                py,
                format!(
                    "{origin}: the scenario text is {} bytes, above the limit of {} bytes for a scenario",
                    text.len(),
                    vbi_scenario::fsread::SCENARIO_LIMIT
                ),
            ));
        }
        let source =
            Source { origin: origin.to_string(), text, base_dir: base_dir.unwrap_or_else(|| PathBuf::from(".")) };
        Scenario::checked(py, source, Vec::new())
    }

    /// A built-in example: one of `vbi.examples()` ("example1", "example1_smooth",
    /// "example2", "example3").
    #[staticmethod]
    fn example(py: Python<'_>, name: &str) -> PyResult<Scenario> {
        let source = Source::example(name).map_err(|e| plain_scenario_error(py, e.0))?;
        Scenario::checked(py, source, Vec::new())
    }

    /// A new scenario with `overrides` applied: dotted keys as the CLI's sweep axes take
    /// them ("motion.initial_speed", "road.class", "vehicle.parameters.kf", …), values
    /// in the scenario's units. Later overrides of the same key win. Raises
    /// ScenarioError for an unknown key or an invalid value.
    fn with_overrides(&self, py: Python<'_>, overrides: &Bound<'_, PyDict>) -> PyResult<Scenario> {
        let mut all = self.overrides.clone();
        for (k, v) in overrides.iter() {
            let key =
                text_of(&k, &shown(&k.str().map(|t| t.to_string_lossy().into_owned()).unwrap_or_default()), "a key")?;
            let value = to_toml(&v, &key)?;
            all.push((key, value));
        }
        Scenario::checked(py, self.source.clone(), all)
    }

    /// The scenario's name (`name`, or the file stem).
    #[getter]
    fn name(&self) -> &str {
        &self.name
    }

    /// Where the scenario came from (a path, `NAME (built-in)`, or the `origin` given).
    #[getter]
    fn origin(&self) -> &str {
        &self.source.origin
    }

    /// The scenario's TOML text as given (without the overrides).
    #[getter]
    fn text(&self) -> &str {
        &self.source.text
    }

    /// The scenario as it will run: the text with the overrides written in (what
    /// manifest.json calls `effective_scenario`).
    #[getter]
    fn effective_text(&self) -> String {
        vbi_scenario::effective_text(&self.source.text, &self.overrides)
    }

    /// The cells of the scenario's `[sweep]` grid, in `vbi sweep`'s order (the first axis
    /// varies slowest): a list of dicts {dotted path: value}. Empty without a sweep.
    fn sweep_cells<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        let spec = self.parse(py, &[])?;
        if spec.sweep.is_empty() {
            return Ok(Vec::new());
        }
        // As `vbi sweep`: a grid over the cell limit is refused before it is listed.
        if let Err(e) = limits::check_sweep_cells(&spec.sweep) {
            let err = limit_error(py, e, &self.source.text);
            let value = err.value(py);
            value.setattr("key", "sweep")?;
            if let Some(span) = spec.table_span("sweep") {
                let (line, column) = line_column(&self.source.text, span.start);
                value.setattr("line", line)?;
                value.setattr("column", column)?;
            }
            return Err(err);
        }
        vbi_scenario::sweep_cells(&spec.sweep)
            .iter()
            .map(|cell| {
                let d = PyDict::new(py);
                for (path, value) in cell {
                    let json = serde_json::to_value(value).unwrap_or(serde_json::Value::Null);
                    d.set_item(path, json_to_py(py, &json)?)?;
                }
                Ok(d)
            })
            .collect()
    }

    /// The overrides applied, as (key, TOML value text) pairs.
    #[getter]
    fn overrides(&self) -> Vec<(String, String)> {
        self.overrides.iter().map(|(k, v)| (k.clone(), v.to_string())).collect()
    }

    fn __repr__(&self) -> String {
        format!("Scenario(name={:?}, origin={:?}, overrides={})", self.name, self.source.origin, self.overrides.len())
    }
}

/// The built-in examples' names.
#[pyfunction]
fn examples() -> Vec<&'static str> {
    vbi_scenario::source::EXAMPLES.iter().map(|(n, _)| *n).collect()
}

/// The work a scenario is prepared for, which decides the checks made before it (the
/// CLI's, [`vbi_scenario::limits`]).
#[derive(Clone, Copy)]
enum Work {
    /// Only the step plan (wheel inputs): the plan's size, as `vbi road --wheel-inputs`.
    Plan,
    /// A run or a Monte Carlo study of the scenario's `road.samples`, or with
    /// `covariance` (or the scenario's `road.analysis = "covariance"`) a covariance
    /// propagation: the plan's size, the samples × steps cap and the memory, as `vbi run`.
    Study {
        /// `vbi run --covariance`.
        covariance: bool,
    },
}

/// A scenario's spec, model and road, with every check the CLI makes before `work`
/// passed: the memory of the bridge model and of the road profiles, the step plan's
/// size, the static references, and for a study the samples × steps cap and the memory
/// of the plan and the samples. Nothing large is allocated before the checks.
fn checked_inputs(
    py: Python<'_>,
    scenario: &Scenario,
    extra: &[(String, toml::Value)],
    work: Work,
) -> PyResult<(ScenarioSpec, Model, Road)> {
    let text = &scenario.source.text;
    let spec = scenario.parse(py, extra)?;
    let threads = rayon::current_num_threads();
    limits::check_bridge_memory(&spec).map_err(|e| limit_error(py, e, text))?;
    let model = py.detach(|| spec.build_model()).map_err(|e| scenario_error(py, &e, text))?;
    limits::check_road_profile(&spec, &model, threads).map_err(|e| limit_error(py, e, text))?;
    let road = py.detach(|| spec.build_road(&model)).map_err(|e| scenario_error(py, &e, text))?;
    limits::check_plan_size(&spec, &model).map_err(|e| limit_error(py, e, text))?;
    let (plan_bytes, steps) = limits::plan_estimate(&model).map_err(numerics_error)?;
    // The CLI's check before any work: I = R_dm/R_sm − 1 must mean something.
    if let Some(message) =
        vbi_output::checks::static_reference_problem(&model, &vbi::analysis::probe_references(&model))
    {
        return Err(PhysicalError::new_err(message));
    }
    if let Work::Study { covariance } = work {
        let wants_covariance =
            covariance || matches!(&spec.road, RoadSettings::Random(s) if s.analysis == AnalysisMethod::Covariance);
        let checked = if wants_covariance {
            limits::check_covariance_memory(plan_bytes)
        } else {
            let dofs = model.vehicle.dof_count() + model.bridge.mode_count();
            let probes = model.probes.len().max(1);
            limits::check_sample_steps(spec.samples, steps as usize, dofs).and_then(|()| {
                limits::check_study_memory(
                    plan_bytes,
                    steps,
                    spec.samples,
                    vbi::analysis::monte_carlo::sample_record_bytes(probes),
                    probes,
                    model.wheel_count(),
                    threads,
                    "lower `road.samples` (or samples=), or raise `solver.time_step`",
                )
            })
        };
        checked.map_err(|e| limit_error(py, e, text))?;
    }
    Ok((spec, model, road))
}

/// A scenario's spec, its simulation (step plan built with the GIL released) and its
/// road facts, after the checks of [`checked_inputs`] for `work`.
fn prepare(
    py: Python<'_>,
    scenario: &Scenario,
    extra: &[(String, toml::Value)],
    work: Work,
) -> PyResult<(ScenarioSpec, Simulation, RoadFacts)> {
    let (spec, model, road) = checked_inputs(py, scenario, extra, work)?;
    let simulation = py.detach(|| Simulation::new(model, road)).map_err(numerics_error)?;
    let facts = RoadFacts::of_spec(&spec);
    Ok((spec, simulation, facts))
}

/// Make the checks `vbi.run(scenario, samples, seed)` (or with `covariance`,
/// `vbi.covariance`) makes before any work, without building the step plan or running:
/// what `vbi.distributed` calls before it submits tasks. Raises as `vbi.run` does.
#[pyfunction]
#[pyo3(signature = (scenario, samples = None, seed = None, covariance = false))]
fn _check(
    py: Python<'_>,
    scenario: &Scenario,
    samples: Option<u64>,
    seed: Option<u64>,
    covariance: bool,
) -> PyResult<()> {
    checked_inputs(py, scenario, &study_options(py, samples, seed)?, Work::Study { covariance })?;
    Ok(())
}

fn array<'py>(py: Python<'py>, v: &[f64]) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, v)
}

/// history.csv's columns (sample 0), the engine's f64.
fn history_dict<'py>(py: Python<'py>, simulation: &Simulation, report: &RunReport) -> PyResult<Bound<'py, PyDict>> {
    let (model, plan) = (simulation.model(), simulation.plan());
    let h = &report.history;
    let d = PyDict::new(py);
    d.set_item("time", array(py, &h.time))?;
    d.set_item("front_axle_position", array(py, &h.front_position))?;
    d.set_item("speed", array(py, &h.speed))?;
    for k in 0..model.probes.len() {
        d.set_item(format!("deflection_{}", k + 1), array(py, &h.deflection[k]))?;
    }
    for k in 0..model.probes.len() {
        d.set_item(format!("moment_{}", k + 1), array(py, &h.moment[k]))?;
    }
    for j in 0..plan.wheels() {
        d.set_item(format!("contact_force_{}", j + 1), array(py, &h.contact_force[j]))?;
    }
    for j in 0..plan.wheels() {
        d.set_item(format!("elevation_{}", j + 1), array(py, &h.wheel_elevation[j]))?;
    }
    for (name, values) in plan.dof_names.iter().zip(&h.dofs) {
        d.set_item(name, array(py, values))?;
    }
    for k in 0..model.probes.len() {
        d.set_item(format!("acceleration_{}", k + 1), array(py, &h.acceleration[k]))?;
    }
    for (k, v) in h.shear.iter().enumerate() {
        d.set_item(format!("shear_{}", k + 1), array(py, v))?;
    }
    for (s, v) in h.reaction.iter().enumerate() {
        d.set_item(format!("reaction_{}", s + 1), array(py, v))?;
    }
    for (k, v) in h.static_deflection.iter().enumerate() {
        d.set_item(format!("static_deflection_{}", k + 1), array(py, v))?;
    }
    for (name, values) in vbi_output::summary::vehicle_history_columns(plan) {
        d.set_item(name, array(py, &values))?;
    }
    Ok(d)
}

/// samples.csv's columns.
fn samples_dict<'py>(py: Python<'py>, mc: &MonteCarloResult) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let index: Vec<u64> = mc.per_sample.iter().map(|s| s.index).collect();
    d.set_item("sample", PyArray1::from_vec(py, index))?;
    for p in 0..mc.probes.len() {
        let col = |f: &dyn Fn(&vbi::analysis::monte_carlo::SampleResult) -> f64| -> Vec<f64> {
            mc.per_sample.iter().map(f).collect()
        };
        d.set_item(
            format!("max_dynamic_deflection_{}", p + 1),
            PyArray1::from_vec(py, col(&|s| s.max_dynamic_deflection[p])),
        )?;
        d.set_item(format!("impact_factor_{}", p + 1), PyArray1::from_vec(py, col(&|s| s.impact_factor[p])))?;
        d.set_item(
            format!("moment_impact_factor_{}", p + 1),
            PyArray1::from_vec(py, col(&|s| s.moment_impact_factor[p])),
        )?;
    }
    let lifted: Vec<bool> = mc.per_sample.iter().map(|s| s.lifted_off).collect();
    d.set_item("lifted_off", PyArray1::from_vec(py, lifted))?;
    Ok(d)
}

/// envelope.csv's columns.
fn envelope_dict<'py>(
    py: Python<'py>,
    time: &[f64],
    front: &[f64],
    mean: &[Vec<f64>],
    std: &[Vec<f64>],
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("time", array(py, time))?;
    for p in 0..mean.len() {
        d.set_item(format!("mean_{}", p + 1), array(py, &mean[p]))?;
        d.set_item(format!("std_{}", p + 1), array(py, &std[p]))?;
    }
    d.set_item("front_axle_position", array(py, front))?;
    Ok(d)
}

/// covariance.csv's columns.
fn covariance_dict<'py>(py: Python<'py>, cov: &CovarianceResult) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("time", array(py, &cov.time))?;
    d.set_item("front_axle_position", array(py, &cov.front_position))?;
    for p in 0..cov.mean_moment.len() {
        d.set_item(format!("mean_moment_{}", p + 1), array(py, &cov.mean_moment[p]))?;
        d.set_item(format!("std_moment_{}", p + 1), array(py, &cov.std_moment[p]))?;
    }
    for j in 0..cov.mean_contact_force.len() {
        d.set_item(format!("mean_contact_force_{}", j + 1), array(py, &cov.mean_contact_force[j]))?;
        d.set_item(format!("std_contact_force_{}", j + 1), array(py, &cov.std_contact_force[j]))?;
    }
    Ok(d)
}

/// maximum.csv's columns (a covariance run): one row per probe, quantity and level —
/// `probe` (1-based), `position` (m), `quantity` ("deflection", m, or "moment", N·m,
/// each in the sense of its static extreme), `method` ("rice-markov" or
/// "rice-poisson"), `level` (m or N·m), `probability` (P(max over the run ≤ level)),
/// `impact_factor` (I at that level). `quantity` and `method` are lists of str (made
/// NumPy string arrays by the Python layer), the rest the engine's values.
fn maximum_dict<'py>(py: Python<'py>, simulation: &Simulation, cov: &CovarianceResult) -> PyResult<Bound<'py, PyDict>> {
    let (mut probe, mut position, mut quantity, mut method) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let (mut level, mut probability, mut impact_factor) = (Vec::new(), Vec::new(), Vec::new());
    for (p, r) in simulation.references().iter().enumerate() {
        for (name, d) in
            [("deflection", &cov.impact_factor_distribution[p]), ("moment", &cov.moment_impact_factor_distribution[p])]
        {
            for (&b, &probability_b) in d.maximum.levels.iter().zip(&d.maximum.probability) {
                probe.push(p as u64 + 1);
                position.push(r.probe);
                quantity.push(name);
                method.push(d.maximum.method.name());
                level.push(b);
                probability.push(probability_b);
                impact_factor.push(d.impact_factor(b));
            }
        }
    }
    let d = PyDict::new(py);
    d.set_item("probe", PyArray1::from_vec(py, probe))?;
    d.set_item("position", PyArray1::from_vec(py, position))?;
    d.set_item("quantity", quantity)?;
    d.set_item("method", method)?;
    d.set_item("level", PyArray1::from_vec(py, level))?;
    d.set_item("probability", PyArray1::from_vec(py, probability))?;
    d.set_item("impact_factor", PyArray1::from_vec(py, impact_factor))?;
    Ok(d)
}

/// The warnings summary.json lists: the scenario's, then its plausibility findings (as
/// the CLI's `notes::warnings` collects them; the CLI also prints the latter, Python
/// does not).
fn study_warnings(spec: &ScenarioSpec, simulation: &Simulation) -> Vec<String> {
    let plausibility = spec.plausibility_warnings(&simulation.plausibility());
    spec.warnings.iter().map(|w| w.message().to_string()).chain(plausibility).collect()
}

/// summary.json's value as a Python object (through its JSON text, so that every
/// number is the one the file holds).
fn json_to_py<'py>(py: Python<'py>, value: &serde_json::Value) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(value).map_err(|e| SimulationError::new_err(e.to_string()))?;
    py.import("json")?.call_method1("loads", (text,))
}

/// What the progress argument asks for: nothing, a line on stderr, or a callable
/// called with (done, total) on the calling thread.
enum Progress<'py> {
    Off,
    Stderr,
    Callback(Bound<'py, PyAny>),
}

impl<'py> Progress<'py> {
    fn from_arg(progress: Option<Bound<'py, PyAny>>) -> PyResult<Self> {
        Ok(match progress {
            None => Progress::Off,
            Some(p) if p.is_callable() => Progress::Callback(p),
            Some(p) if p.is_truthy()? => Progress::Stderr,
            Some(_) => Progress::Off,
        })
    }

    fn report(&self, py: Python<'py>, done: usize, total: usize) -> PyResult<()> {
        match self {
            Progress::Off => Ok(()),
            Progress::Stderr => {
                let line = format!("\rsamples: {done}/{total}");
                let stderr = py.import("sys")?.getattr("stderr")?;
                stderr.call_method1("write", (line,))?;
                stderr.call_method0("flush")?;
                Ok(())
            }
            Progress::Callback(f) => f.call1((done, total)).map(|_| ()),
        }
    }

    fn finish(&self, py: Python<'py>) -> PyResult<()> {
        if let Progress::Stderr = self {
            py.import("sys")?.getattr("stderr")?.call_method1("write", ("\n",))?;
        }
        Ok(())
    }
}

/// Most time between two checks for signals (Ctrl-C) during a Monte Carlo run.
const SIGNAL_POLL: Duration = Duration::from_millis(50);

/// [`Simulation::monte_carlo`] on a worker thread, the GIL released; the calling thread
/// wakes at least every [`SIGNAL_POLL`] to check for signals and report progress. A
/// signal handler's exception (KeyboardInterrupt) cancels the run through the engine's
/// progress callback and is raised once the worker has stopped.
fn monte_carlo_interruptible(
    py: Python<'_>,
    simulation: &Simulation,
    samples: usize,
    progress: &Progress<'_>,
) -> PyResult<MonteCarloResult> {
    let cancel = AtomicBool::new(false);
    let done = AtomicUsize::new(0);
    let finished = (Mutex::new(false), Condvar::new());
    std::thread::scope(|scope| {
        let worker = scope.spawn(|| {
            let tick = |n: usize| {
                done.fetch_add(n, Ordering::Relaxed);
                if cancel.load(Ordering::Relaxed) { ControlFlow::Break(()) } else { ControlFlow::Continue(()) }
            };
            let result = simulation.monte_carlo(samples, &MonteCarloOptions { progress: Some(&tick) });
            let (lock, cvar) = &finished;
            *lock.lock().unwrap_or_else(|e| e.into_inner()) = true;
            cvar.notify_all();
            result
        });
        let mut pending: Option<PyErr> = None;
        let mut reported = usize::MAX;
        loop {
            let over = py.detach(|| {
                let (lock, cvar) = &finished;
                let guard = lock.lock().unwrap_or_else(|e| e.into_inner());
                let (guard, _) =
                    cvar.wait_timeout_while(guard, SIGNAL_POLL, |f| !*f).unwrap_or_else(|e| e.into_inner());
                *guard
            });
            if pending.is_none() {
                let now = done.load(Ordering::Relaxed);
                let step = if now != reported { progress.report(py, now, samples) } else { Ok(()) };
                reported = now;
                if let Err(e) = step.and_then(|_| py.check_signals()) {
                    cancel.store(true, Ordering::Relaxed);
                    pending = Some(e);
                }
            }
            if over {
                break;
            }
        }
        let result = py.detach(|| worker.join());
        progress.finish(py)?;
        if let Some(e) = pending {
            return Err(e);
        }
        match result {
            Ok(r) => r.map_err(numerics_error),
            Err(_) => Err(SimulationError::new_err("the Monte Carlo worker panicked")),
        }
    })
}

/// The engine behind `vbi.run` and `vbi.covariance`: returns a dict with `summary`
/// (summary.json as Python objects), `history`, `samples`, `envelope`, `covariance`,
/// `maximum` (dicts of NumPy arrays named as the CSV columns, or None) and `analysis`.
#[pyfunction]
#[pyo3(signature = (scenario, samples = None, seed = None, progress = None, covariance = false))]
fn _run<'py>(
    py: Python<'py>,
    scenario: &Scenario,
    samples: Option<u64>,
    seed: Option<u64>,
    progress: Option<Bound<'py, PyAny>>,
    covariance: bool,
) -> PyResult<Bound<'py, PyDict>> {
    // As `vbi run --covariance`: the flag chooses the analysis; it is not an override of
    // the scenario (whose warnings stay those of the file).
    let extra = study_options(py, samples, seed)?;
    let progress = Progress::from_arg(progress)?;
    let (spec, simulation, facts) = prepare(py, scenario, &extra, Work::Study { covariance })?;
    let out = PyDict::new(py);
    let random = match &spec.road {
        RoadSettings::Random(settings) => Some(settings),
        _ => None,
    };
    let wants_covariance = covariance || random.is_some_and(|s| s.analysis == AnalysisMethod::Covariance);
    if wants_covariance {
        let (Some(settings), Road::Random(_)) = (random, simulation.road()) else {
            return Err(plain_scenario_error(
                py,
                "covariance analysis needs a random road: add a [road] table with a class or coefficient".into(),
            ));
        };
        let cov_settings = CovarianceSettings {
            characteristic_k: settings.characteristic_k,
            pade_order: settings.pade_order,
            maximum_method: settings.maximum_method,
            ..Default::default()
        };
        let cov = py
            .detach(|| simulation.covariance(&cov_settings))
            .map_err(|e| plain_scenario_error(py, format!("road.analysis = \"covariance\": {e}")))?;
        let first = py.detach(|| simulation.run(0)).map_err(numerics_error)?;
        let mut value = summary::covariance_summary(&spec.name, &simulation, &facts, &cov, &first);
        let validity = vbi::analysis::covariance_validity(&cov.min_contact_reliability_index);
        summary::add_study_notes(
            &mut value,
            &simulation,
            &facts,
            &summary::StudyNotes { lift_off: None, validity: &validity, warnings: &study_warnings(&spec, &simulation) },
        );
        out.set_item("analysis", "covariance")?;
        out.set_item("summary", json_to_py(py, &value)?)?;
        out.set_item("history", history_dict(py, &simulation, &first)?)?;
        out.set_item("samples", py.None())?;
        out.set_item(
            "envelope",
            envelope_dict(py, &cov.time, &cov.front_position, &cov.mean_deflection, &cov.std_deflection)?,
        )?;
        out.set_item("covariance", covariance_dict(py, &cov)?)?;
        out.set_item("maximum", maximum_dict(py, &simulation, &cov)?)?;
        return Ok(out);
    }
    let first = py.detach(|| simulation.run(0)).map_err(numerics_error)?;
    let n = spec.samples;
    let mc = if n > 1 { Some(monte_carlo_interruptible(py, &simulation, n, &progress)?) } else { None };
    study_dict(py, &spec, &simulation, &facts, &first, mc.as_ref(), out)
}

/// The dict of a single run or a Monte Carlo study (as `vbi run` writes it): what
/// `_run` and `_merge` return.
fn study_dict<'py>(
    py: Python<'py>,
    spec: &ScenarioSpec,
    simulation: &Simulation,
    facts: &RoadFacts,
    first: &RunReport,
    mc: Option<&MonteCarloResult>,
    out: Bound<'py, PyDict>,
) -> PyResult<Bound<'py, PyDict>> {
    if let Some(message) = vbi_output::checks::non_finite_problem(first, mc) {
        return Err(SimulationError::new_err(message));
    }
    let mut value = match mc {
        None => summary::single_summary(&spec.name, simulation, facts, first),
        Some(mc) => summary::monte_carlo_summary(&spec.name, simulation, facts, mc, first),
    };
    let dt = simulation.plan().coefficients.dt;
    let lift = match mc {
        None => vbi::analysis::LiftOffSummary::of_run(first, 0, dt),
        Some(mc) => vbi::analysis::LiftOffSummary::of_monte_carlo(mc, dt),
    };
    summary::add_study_notes(
        &mut value,
        simulation,
        facts,
        &summary::StudyNotes {
            lift_off: Some(&lift),
            validity: &lift.validity(),
            warnings: &study_warnings(spec, simulation),
        },
    );
    out.set_item("analysis", if mc.is_some() { "monte_carlo" } else { "single" })?;
    out.set_item("summary", json_to_py(py, &value)?)?;
    out.set_item("history", history_dict(py, simulation, first)?)?;
    match mc {
        Some(mc) => {
            out.set_item("samples", samples_dict(py, mc)?)?;
            out.set_item(
                "envelope",
                envelope_dict(py, &mc.time, &mc.front_position, &mc.envelope_mean, &mc.envelope_std)?,
            )?;
        }
        None => {
            out.set_item("samples", py.None())?;
            out.set_item("envelope", py.None())?;
        }
    }
    out.set_item("covariance", py.None())?;
    out.set_item("maximum", py.None())?;
    Ok(out)
}

/// Samples `start..end` of the `samples`-sample Monte Carlo study of `scenario` (with
/// `seed` as `--seed` gives it): one part for [`_merge`], as `vbi run --sample-range`
/// computes it. Returns `{"samples": N, "start": A, "end": B, "samples_csv": str,
/// "envelope": bytes}` (vbi_output::part's formats; picklable, for Dask).
#[pyfunction]
#[pyo3(signature = (scenario, samples, start, end, seed = None))]
fn _run_part<'py>(
    py: Python<'py>,
    scenario: &Scenario,
    samples: u64,
    start: usize,
    end: usize,
    seed: Option<u64>,
) -> PyResult<Bound<'py, PyDict>> {
    let extra = study_options(py, Some(samples), seed)?;
    let (_, simulation, _) = prepare(py, scenario, &extra, Work::Study { covariance: false })?;
    let n = samples as usize;
    let part = py
        .detach(|| simulation.monte_carlo_part(n, start..end, &MonteCarloOptions::default()))
        .map_err(|e| pyo3::exceptions::PyValueError::new_err(format!("sample range {start}..{end}: {e}")))?;
    let probes = simulation.model().probes.len();
    let out = PyDict::new(py);
    out.set_item("samples", n)?;
    out.set_item("start", start)?;
    out.set_item("end", end)?;
    out.set_item("samples_csv", vbi_output::part::part_samples_csv(&part, probes))?;
    out.set_item("envelope", pyo3::types::PyBytes::new(py, &vbi_output::part::part_envelope_bytes(&part)))?;
    Ok(out)
}

/// Merge parts from [`_run_part`] (any order, covering 0..N once) into the study's
/// result dict, bit for bit what `_run` gives for the whole study.
#[pyfunction]
#[pyo3(signature = (scenario, samples, parts, seed = None))]
fn _merge<'py>(
    py: Python<'py>,
    scenario: &Scenario,
    samples: u64,
    parts: Vec<Bound<'py, PyDict>>,
    seed: Option<u64>,
) -> PyResult<Bound<'py, PyDict>> {
    let extra = study_options(py, Some(samples), seed)?;
    let (spec, simulation, facts) = prepare(py, scenario, &extra, Work::Study { covariance: false })?;
    let n = samples as usize;
    let probes = simulation.model().probes.len();
    let points = simulation.plan().schedule.point_count();
    let mut read = Vec::with_capacity(parts.len());
    for part in &parts {
        let get = |key: &str| {
            part.get_item(key)?.ok_or_else(|| pyo3::exceptions::PyValueError::new_err(format!("a part has no `{key}`")))
        };
        let (n_part, start, end): (usize, usize, usize) =
            (get("samples")?.extract()?, get("start")?.extract()?, get("end")?.extract()?);
        if n_part != n {
            return Err(pyo3::exceptions::PyValueError::new_err(format!(
                "part {start}..{end} is of a {n_part}-sample study, not of {n}"
            )));
        }
        let csv: String = get("samples_csv")?.extract()?;
        let envelope: Vec<u8> = get("envelope")?.extract()?;
        let one = vbi_output::part::read_part(n, start..end, probes, points, &csv, &envelope)
            .map_err(|e| pyo3::exceptions::PyValueError::new_err(format!("part {start}..{end}: {e}")))?;
        read.push(one);
    }
    let mc = py
        .detach(|| simulation.merge_parts(read))
        .map_err(|e| pyo3::exceptions::PyValueError::new_err(format!("merge: {e}")))?;
    let first = py.detach(|| simulation.run(0)).map_err(numerics_error)?;
    study_dict(py, &spec, &simulation, &facts, &first, Some(&mc), PyDict::new(py))
}

/// The bridge's natural frequencies, as `vbi modes --json` prints them:
/// `{"angular_frequency": rad/s, "frequency_hz": Hz}` (NumPy arrays).
#[pyfunction]
fn modes<'py>(py: Python<'py>, scenario: &Scenario) -> PyResult<Bound<'py, PyDict>> {
    let spec = scenario.parse(py, &[])?;
    limits::check_bridge_memory(&spec).map_err(|e| limit_error(py, e, &scenario.source.text))?;
    let model = py.detach(|| spec.build_model()).map_err(|e| scenario_error(py, &e, &scenario.source.text))?;
    let omega = model.bridge.angular_frequencies();
    let hz: Vec<f64> = omega.iter().map(|w| w / (2.0 * std::f64::consts::PI)).collect();
    let d = PyDict::new(py);
    d.set_item("angular_frequency", array(py, omega))?;
    d.set_item("frequency_hz", PyArray1::from_vec(py, hz))?;
    Ok(d)
}

/// What each wheel sees over the scenario's run, sample 0 with `seed` (default the
/// scenario's): `{"time": s, "wheel_1": m, …}` (wheel 1 = front axle, elevation positive
/// up), as `vbi road --wheel-inputs SCENARIO --seed S` writes it.
#[pyfunction]
#[pyo3(signature = (scenario, seed = None))]
fn wheel_inputs<'py>(py: Python<'py>, scenario: &Scenario, seed: Option<u64>) -> PyResult<Bound<'py, PyDict>> {
    let (_, simulation, _) = prepare(py, scenario, &study_options(py, None, seed)?, Work::Plan)?;
    let plan = simulation.plan();
    let nw = plan.wheels();
    let points = plan.schedule.point_count();
    let (e, _, _) = py
        .detach(|| vbi::analysis::wheel_inputs(simulation.model(), plan, simulation.generator(), 0))
        .map_err(numerics_error)?;
    let d = PyDict::new(py);
    d.set_item("time", array(py, &plan.schedule.times[..points]))?;
    for j in 0..nw {
        let column: Vec<f64> = (0..points).map(|n| e[n * nw + j]).collect();
        d.set_item(format!("wheel_{}", j + 1), PyArray1::from_vec(py, column))?;
    }
    Ok(d)
}

/// A random road profile, as `vbi road --class C --length L --dx DX --seed S` writes it:
/// `{"x": m, "elevation": m (positive up)}`, plus its `rms` (sample, about the mean, m)
/// and `theoretical_rms` (m).
#[pyfunction]
#[pyo3(signature = (road_class = None, length = 1000.0, dx = 0.05, seed = 1, coefficient = None, convention = "iso", spectrum = "shaped"))]
#[allow(clippy::too_many_arguments)]
fn road_profile<'py>(
    py: Python<'py>,
    road_class: Option<&str>,
    length: f64,
    dx: f64,
    seed: u64,
    coefficient: Option<f64>,
    convention: &str,
    spectrum: &str,
) -> PyResult<Bound<'py, PyDict>> {
    use vbi::road::inputs::InitialState;
    use vbi::road::profile::{MAX_PROFILE_POINTS, generate_profile};
    use vbi::road::spectrum::{Convention, RoadSpectrum, SpectrumShape};
    let coefficient = match (road_class, coefficient) {
        (Some(_), Some(_)) => return Err(PyValueError::new_err("give road_class or coefficient, not both")),
        (None, None) => {
            return Err(PyValueError::new_err(
                "give road_class (A–H, good, average, poor, very-poor) or coefficient (m³)",
            ));
        }
        (Some(c), None) => vbi_scenario::road::class_coefficient(c).ok_or_else(|| {
            let names: Vec<&str> = vbi_scenario::road::ROAD_CLASSES.iter().map(|(name, _)| *name).collect();
            PyValueError::new_err(format!("road class `{c}` is not a road class; allowed: {}", names.join(", ")))
        })?,
        (None, Some(v)) => v,
    };
    let convention = match convention.trim().to_ascii_lowercase().as_str() {
        "iso" => Convention::Iso,
        "paper" => Convention::Paper,
        _ => {
            return Err(PyValueError::new_err(format!(
                "convention `{convention}` is not allowed; use `iso` or `paper`"
            )));
        }
    };
    let shape = match spectrum {
        "shaped" => SpectrumShape::default(),
        "iso" => SpectrumShape::default_power_law(),
        other => {
            return Err(PyValueError::new_err(format!("spectrum `{other}` is not allowed; use `shaped` or `iso`")));
        }
    };
    let spectrum = RoadSpectrum { coefficient, convention, shape };
    spectrum.validate().map_err(|e| PyValueError::new_err(format!("coefficient: {e}")))?;
    if !(length.is_finite() && length > 0.0) {
        return Err(PyValueError::new_err(format!("length must be a positive length in m, got {length}")));
    }
    if !(dx.is_finite() && dx > 0.0 && dx <= length) {
        return Err(PyValueError::new_err(format!("dx must be a positive step in m, at most length, got {dx}")));
    }
    if length / dx > MAX_PROFILE_POINTS as f64 {
        return Err(PyValueError::new_err(format!(
            "length / dx = {:.3e} points, above the limit of {MAX_PROFILE_POINTS}",
            length / dx
        )));
    }
    // As `vbi road`, the memory before generating: the elevations and their positions
    // (8 B a point each).
    let points = length / dx + 1.0;
    limits::check_memory(&[("elevations", 8.0 * points), ("positions", 8.0 * points)], "lower length or raise dx")
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    let profile = py
        .detach(|| {
            let mut rng = vbi::road::sample_rng(seed, 0);
            generate_profile(&spectrum, 0.0, length, dx, InitialState::Stationary, &mut rng)
        })
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    let x: Vec<f64> = (0..profile.elevation.len()).map(|k| profile.start + k as f64 * profile.step).collect();
    let d = PyDict::new(py);
    d.set_item("x", PyArray1::from_vec(py, x))?;
    d.set_item("elevation", array(py, &profile.elevation))?;
    d.set_item("rms", profile.rms_about_mean())?;
    d.set_item("theoretical_rms", spectrum.rms())?;
    Ok(d)
}

/// The native module `vbi._vbi`.
#[pymodule]
fn _vbi(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add_class::<Scenario>()?;
    m.add("ScenarioError", py.get_type::<ScenarioError>())?;
    m.add("PhysicalError", py.get_type::<PhysicalError>())?;
    m.add("SimulationError", py.get_type::<SimulationError>())?;
    m.add_function(wrap_pyfunction!(examples, m)?)?;
    m.add_function(wrap_pyfunction!(_run, m)?)?;
    m.add_function(wrap_pyfunction!(_check, m)?)?;
    m.add_function(wrap_pyfunction!(_run_part, m)?)?;
    m.add_function(wrap_pyfunction!(_merge, m)?)?;
    m.add_function(wrap_pyfunction!(modes, m)?)?;
    m.add_function(wrap_pyfunction!(wheel_inputs, m)?)?;
    m.add_function(wrap_pyfunction!(road_profile, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}

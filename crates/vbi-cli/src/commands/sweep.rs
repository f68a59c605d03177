//! `vbi sweep`: a Monte Carlo run (or covariance propagation) in every cell of a grid,
//! or, with `--cells A..B`, in cells A..B−1 only, written as a part for `vbi merge`.

use std::path::{Path, PathBuf};

use std::ops::{ControlFlow, Range};

use vbi::analysis::probe_references;
use vbi::simulation::MonteCarloOptions;
use vbi_output::OutputDir;
use vbi_output::sweep::SweepTable;
use vbi_output::sweep_part::{self, SWEEP_PART_CSV, SWEEP_PART_MD, SWEEP_PART_META};

use vbi_scenario::road::{AnalysisMethod, RoadSettings};

use crate::console::{say, say_raw};
use crate::error::CliError;
use crate::load::{Loaded, Ready, load_cell, load_source, overrides, read_source};
use crate::progress;

/// One cell of a sweep grid: the overrides that set every axis to one of its values.
type Cell = Vec<(String, toml::Value)>;

fn value_text(v: &toml::Value) -> String {
    match v {
        toml::Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

fn cell_text(cell: &Cell) -> String {
    cell.iter().map(|(k, v)| format!("{k} = {}", value_text(v))).collect::<Vec<_>>().join(", ")
}

/// What `vbi sweep` was asked for.
pub struct SweepRequest<'a> {
    /// SCENARIO: a TOML file or a built-in example's name.
    pub scenario: &'a str,
    /// --out DIR (default ./sweep-<scenario name>; required with `cells`).
    pub out: Option<&'a Path>,
    /// --samples N: Monte Carlo samples in every cell.
    pub samples: Option<u64>,
    /// --seed S: the road's seed in every cell.
    pub seed: Option<u64>,
    /// --quiet: no progress bars.
    pub quiet: bool,
    /// --cells A..B: only cells A..B−1 (half-open, in the grid's order), written as a
    /// part for `vbi merge`.
    pub cells: Option<Range<usize>>,
}

/// Refuse a `--cells` range that does not lie in the grid's `count` cells (bad input).
fn check_cell_range(range: &Range<usize>, count: usize, axes: &[vbi_scenario::SweepAxis]) -> Result<(), CliError> {
    if range.start < range.end && range.end <= count {
        return Ok(());
    }
    Err(CliError::input(format!(
        "--cells {}..{}: the sweep has {count} cells ({}), so a range A..B must have 0 ≤ A < B ≤ {count} \
         (cells A to B−1, in `vbi sweep`'s order, the first axis varying slowest)",
        range.start,
        range.end,
        axes.iter().map(|a| format!("{} × `{}`", a.values.len(), a.path)).collect::<Vec<_>>().join(", ")
    )))
}

/// `vbi sweep SCENARIO [--out DIR] [--samples N] [--seed S] [--cells A..B] [--quiet]`.
///
/// Order: the output path, the scenario and its grid, the cell range (exit 2), every
/// cell of the range validated and its memory bounded (exit 2), the output directory
/// created, and only then the step plans and the runs. A part checks and builds only
/// its own cells: a cell the whole sweep would refuse is refused by the part that holds
/// it.
pub fn sweep(request: &SweepRequest<'_>) -> Result<(), CliError> {
    let SweepRequest { scenario: arg, out, samples, seed, quiet, .. } = *request;
    if let Some(dir) = out {
        crate::commands::notes::check_out_dir(dir)?;
    }
    if request.cells.is_some() && out.is_none() {
        return Err(CliError::input("--cells writes one part of a sweep for `vbi merge`: give --out DIR"));
    }
    let source = read_source(arg)?;
    let base = overrides(samples, seed)?;
    let first = load_source(source.clone(), &base)?;
    first.spec.warnings.iter().for_each(|w| eprint!("{}", w.render_plain()));
    let axes = first.spec.sweep.clone();
    if axes.is_empty() {
        return Err(CliError::input(format!("`{arg}` has no [sweep] table: nothing to sweep")));
    }
    crate::commands::limits::check_sweep_cells(&axes)?;
    let all_cells = vbi_scenario::sweep_cells(&axes);
    let range = match &request.cells {
        Some(range) => {
            check_cell_range(range, all_cells.len(), &axes)?;
            range.clone()
        }
        None => 0..all_cells.len(),
    };
    let cells = &all_cells[range.clone()];
    // The output directory is checked, and its staging directory made, before the
    // cells are built or run.
    let dir: PathBuf =
        out.map(Path::to_path_buf).unwrap_or_else(|| PathBuf::from(format!("sweep-{}", sanitize(&first.spec.name))));
    // Covariance propagation (`road.analysis = "covariance"`) in every cell, or Monte
    // Carlo in every cell: a grid that mixes them has no one table.
    let covariance = first.analysis() == Some(AnalysisMethod::Covariance);
    // Validate every cell, and bound the memory of all of them, before building any plan.
    let mut loaded_cells = Vec::with_capacity(cells.len());
    let mut plan_bytes = 0.0;
    let mut sample_bytes = 0.0;
    for cell in cells {
        let mut ov = base.clone();
        ov.extend(cell.iter().cloned());
        let loaded = load_cell(source.clone(), &ov)?;
        if (loaded.analysis() == Some(AnalysisMethod::Covariance)) != covariance {
            return Err(CliError::input(format!(
                "the sweep cell {} uses {} but the scenario uses {}: `road.analysis` must be the same in every \
                 cell (sweep it in two scenarios)",
                cell_text(cell),
                if covariance { "Monte Carlo" } else { "covariance propagation" },
                if covariance { "covariance propagation" } else { "Monte Carlo" },
            )));
        }
        crate::commands::limits::check_references(&loaded.model, &probe_references(&loaded.model))?;
        crate::commands::limits::check_plan_size(&loaded)?;
        // Every cell's plan is held until the runs: bound their sum too.
        let (bytes, steps) = crate::commands::limits::plan_estimate(&loaded.model)?;
        plan_bytes += bytes;
        crate::commands::limits::check_sweep_plan_bytes(plan_bytes, cells.len())?;
        if !covariance {
            let dofs = loaded.model.vehicle.dof_count() + loaded.model.bridge.mode_count();
            crate::commands::run::check_size(loaded.spec.samples, steps as usize, dofs)?;
            let per = crate::commands::limits::sample_bytes(loaded.model.probes.len().max(1), false);
            sample_bytes = f64::max(sample_bytes, per * loaded.spec.samples as f64);
        }
        loaded_cells.push(loaded);
    }
    crate::commands::limits::check_memory(
        &[(&format!("step plans of {} cells", cells.len()), plan_bytes), ("samples of the largest cell", sample_bytes)],
        "sweep fewer values, lower `road.samples`, or raise `solver.time_step`",
    )?;
    let mut output = OutputDir::create(&dir)?;
    let mut given = serde_json::Map::new();
    if let Some(n) = samples {
        given.insert("samples".into(), n.into());
    }
    if let Some(s) = seed {
        given.insert("seed".into(), s.into());
    }
    if request.cells.is_some() {
        given.insert("cells".into(), format!("{}..{}", range.start, range.end).into());
    }
    output.set_provenance(serde_json::Value::Object(given), Some(vbi_scenario::effective_text(&source.text, &base)));
    let plan_bar = progress::bar(loaded_cells.len() as u64, quiet, "step plans");
    let mut ready_cells = Vec::with_capacity(loaded_cells.len());
    for loaded in loaded_cells {
        ready_cells.push(loaded.simulation(true)?);
        plan_bar.inc(1);
    }
    plan_bar.finish_and_clear();
    let mut table = empty_table(&first, &axes, covariance);
    if covariance {
        covariance_rows(&mut table, cells, &ready_cells)?;
    } else {
        monte_carlo_rows(&mut table, cells, &ready_cells, quiet)?;
    }
    say_raw!("{}", table.markdown());
    if request.cells.is_some() {
        let axis_paths: Vec<&str> = axes.iter().map(|a| a.path.as_str()).collect();
        let effective = output.effective_scenario().unwrap_or_default();
        let scenario_sha256 = vbi_output::transaction::sha256_hex(&effective);
        let meta = sweep_part::sweep_part_meta(&sweep_part::SweepPartMeta {
            cells: all_cells.len(),
            range: range.clone(),
            seed: first.facts.seed,
            scenario_sha256: &scenario_sha256,
            scenario_name: &first.spec.name,
            covariance,
            axes: &axis_paths,
            probes: &first.model.probes,
        });
        output.write(SWEEP_PART_CSV, table.csv().as_bytes())?;
        output.write(SWEEP_PART_MD, table.markdown().as_bytes())?;
        let text = serde_json::to_string_pretty(&meta).map_err(|e| CliError::runtime(e.to_string()))?;
        output.write(SWEEP_PART_META, text.as_bytes())?;
        output.publish(Some(&source.text), first.facts.seed)?;
        say!(
            "wrote cells {}..{} of the {}-cell sweep to {} (merge the parts with `vbi merge`)",
            range.start,
            range.end,
            all_cells.len(),
            dir.display()
        );
        return Ok(());
    }
    publish_tables(output, &table, &source.text, first.facts.seed)
}

/// The empty sweep.csv and sweep.md of the scenario `first` (its name, axes and probes):
/// a Monte Carlo table, or a covariance table with the characteristic k of its road.
pub fn empty_table(first: &Loaded, axes: &[vbi_scenario::SweepAxis], covariance: bool) -> SweepTable {
    empty_table_of(&first.spec, &first.model.probes, axes, covariance)
}

/// [`empty_table`] from a scenario's validated spec and its probes (m).
pub fn empty_table_of(
    spec: &vbi_scenario::ScenarioSpec,
    probes: &[f64],
    axes: &[vbi_scenario::SweepAxis],
    covariance: bool,
) -> SweepTable {
    let axis_paths: Vec<&str> = axes.iter().map(|a| a.path.as_str()).collect();
    if !covariance {
        return SweepTable::new(&spec.name, &axis_paths, probes);
    }
    let k = match &spec.road {
        RoadSettings::Random(settings) => settings.characteristic_k,
        _ => f64::NAN,
    };
    SweepTable::covariance(&spec.name, &axis_paths, probes, k)
}

/// Write sweep.csv and sweep.md and publish them: what `vbi sweep` and `vbi merge` of
/// sweep parts share, so that a merged sweep writes exactly what one sweep writes.
pub fn publish_tables(
    mut output: OutputDir,
    table: &SweepTable,
    scenario_text: &str,
    seed: Option<u64>,
) -> Result<(), CliError> {
    let dir = output.target().to_path_buf();
    output.write("sweep.csv", table.csv().as_bytes())?;
    output.write("sweep.md", table.markdown().as_bytes())?;
    output.publish(Some(scenario_text), seed)?;
    say!("wrote {}", dir.display());
    Ok(())
}

/// A Monte Carlo run in each of `cells`, its row added to `table`.
fn monte_carlo_rows(
    table: &mut SweepTable,
    cells: &[Cell],
    ready_cells: &[Ready],
    quiet: bool,
) -> Result<(), CliError> {
    let total: u64 = ready_cells.iter().map(|l| l.spec.samples as u64).sum();
    let bar = progress::bar(total, quiet, "sweep");
    let tick = |n: usize| {
        bar.inc(n as u64);
        ControlFlow::Continue(())
    };
    for (cell, ready) in cells.iter().zip(ready_cells) {
        let mc = ready.simulation.monte_carlo(ready.spec.samples, &MonteCarloOptions { progress: Some(&tick) })?;
        // A cell whose statistics are not finite fails the sweep (exit 1), naming the cell,
        // instead of writing NaN into sweep.csv.
        if let Some(p) =
            mc.probes.iter().find(|p| !(p.impact_factor.mean.is_finite() && p.impact_factor.std.is_finite()))
        {
            return Err(CliError::runtime(format!(
                "the sweep cell {} gave a non-finite impact factor at the probe x = {:.3} m (mean {}, std {}); \
                 likely causes: `solver.time_step` too coarse for the kept modes (`bridge.modes`), extreme values \
                 in [vehicle.parameters], or a road far too rough",
                cell_text(cell),
                p.position,
                p.impact_factor.mean,
                p.impact_factor.std
            )));
        }
        let values: Vec<String> = cell.iter().map(|(_, v)| value_text(v)).collect();
        table.push(&values, &mc);
    }
    bar.finish_and_clear();
    Ok(())
}

fn sanitize(name: &str) -> String {
    name.chars().map(|c| if c.is_ascii_alphanumeric() || c == '-' || c == '_' { c } else { '_' }).collect()
}

/// Covariance propagation in each of `cells` (exact mean and covariance, no samples), its
/// row added to `table`: the characteristic and mean-response impact factors and the
/// reliability index against lift-off.
fn covariance_rows(table: &mut SweepTable, cells: &[Cell], ready_cells: &[Ready]) -> Result<(), CliError> {
    for (cell, ready) in cells.iter().zip(ready_cells) {
        let RoadSettings::Random(settings) = &ready.spec.road else {
            return Err(CliError::input("covariance analysis needs a random road: add a [road] table with a class"));
        };
        let cov_settings = vbi::analysis::CovarianceSettings {
            characteristic_k: settings.characteristic_k,
            pade_order: settings.pade_order,
            maximum_method: settings.maximum_method,
            ..Default::default()
        };
        let cov = ready.simulation.covariance(&cov_settings).map_err(|e| {
            CliError::input(format!("the sweep cell {}: road.analysis = \"covariance\": {e}", cell_text(cell)))
        })?;
        let valid = vbi::analysis::covariance_validity(&cov.min_contact_reliability_index).valid;
        let values: Vec<String> = cell.iter().map(|(_, v)| value_text(v)).collect();
        table.push_covariance(&values, &cov, ready.simulation.references(), valid);
    }
    Ok(())
}

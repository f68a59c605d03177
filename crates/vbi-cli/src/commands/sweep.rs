//! `vbi sweep`: a Monte Carlo run in every cell of a grid.

use std::path::{Path, PathBuf};

use std::ops::ControlFlow;

use vbi::analysis::probe_references;
use vbi::simulation::MonteCarloOptions;
use vbi_output::OutputDir;
use vbi_output::sweep::SweepTable;

use vbi_scenario::road::{AnalysisMethod, RoadSettings};

use crate::console::{say, say_raw};
use crate::error::CliError;
use crate::load::{load_cell, load_source, overrides, read_source};
use crate::progress;

fn value_text(v: &toml::Value) -> String {
    match v {
        toml::Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

/// `vbi sweep SCENARIO [--out DIR] [--samples N] [--seed S] [--quiet]`.
pub fn sweep(
    arg: &str,
    out: Option<&Path>,
    samples: Option<u64>,
    seed: Option<u64>,
    quiet: bool,
) -> Result<(), CliError> {
    if let Some(dir) = out {
        crate::commands::notes::check_out_dir(dir)?;
    }
    let source = read_source(arg)?;
    let base = overrides(samples, seed);
    let first = load_source(source.clone(), &base)?;
    first.spec.warnings.iter().for_each(|w| eprint!("{}", w.render_plain()));
    let axes = first.spec.sweep.clone();
    if axes.is_empty() {
        return Err(CliError::input(format!("`{arg}` has no [sweep] table: nothing to sweep")));
    }
    crate::commands::limits::check_sweep_cells(&axes)?;
    let cells = vbi_scenario::sweep_cells(&axes);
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
    for cell in &cells {
        let mut ov = base.clone();
        ov.extend(cell.iter().cloned());
        let loaded = load_cell(source.clone(), &ov)?;
        if (loaded.analysis() == Some(AnalysisMethod::Covariance)) != covariance {
            return Err(CliError::input(format!(
                "the sweep cell {} uses {} but the scenario uses {}: `road.analysis` must be the same in every \
                 cell (sweep it in two scenarios)",
                cell.iter().map(|(k, v)| format!("{k} = {}", value_text(v))).collect::<Vec<_>>().join(", "),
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
    output.set_provenance(serde_json::Value::Object(given), Some(vbi_scenario::effective_text(&source.text, &base)));
    let plan_bar = progress::bar(loaded_cells.len() as u64, quiet, "step plans");
    let mut built = Vec::with_capacity(loaded_cells.len());
    for loaded in loaded_cells {
        built.push(loaded.simulation(true)?);
        plan_bar.inc(1);
    }
    plan_bar.finish_and_clear();
    let ready_cells = built;
    if covariance {
        return sweep_covariance(&first, &axes, &cells, &ready_cells, output, &source.text);
    }
    let total: u64 = ready_cells.iter().map(|l| l.spec.samples as u64).sum();
    let bar = progress::bar(total, quiet, "sweep");
    let axis_paths: Vec<&str> = axes.iter().map(|a| a.path.as_str()).collect();
    let mut table = SweepTable::new(&first.spec.name, &axis_paths, &first.model.probes);
    let tick = |n: usize| {
        bar.inc(n as u64);
        ControlFlow::Continue(())
    };
    for (cell, ready) in cells.iter().zip(&ready_cells) {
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
                cell.iter().map(|(k, v)| format!("{k} = {}", value_text(v))).collect::<Vec<_>>().join(", "),
                p.position,
                p.impact_factor.mean,
                p.impact_factor.std
            )));
        }
        let values: Vec<String> = cell.iter().map(|(_, v)| value_text(v)).collect();
        table.push(&values, &mc);
    }
    bar.finish_and_clear();
    say_raw!("{}", table.markdown());
    output.write("sweep.csv", table.csv().as_bytes())?;
    output.write("sweep.md", table.markdown().as_bytes())?;
    output.publish(Some(&source.text), first.facts.seed)?;
    say!("wrote {}", dir.display());
    Ok(())
}

fn sanitize(name: &str) -> String {
    name.chars().map(|c| if c.is_ascii_alphanumeric() || c == '-' || c == '_' { c } else { '_' }).collect()
}

/// The cells of a covariance sweep: each one's exact mean and covariance (no samples),
/// the characteristic and mean-response impact factors and the reliability index
/// against lift-off in sweep.csv and sweep.md.
fn sweep_covariance(
    first: &crate::load::Loaded,
    axes: &[vbi_scenario::SweepAxis],
    cells: &[Vec<(String, toml::Value)>],
    ready_cells: &[crate::load::Ready],
    mut output: OutputDir,
    source_text: &str,
) -> Result<(), CliError> {
    let axis_paths: Vec<&str> = axes.iter().map(|a| a.path.as_str()).collect();
    let k = match &first.spec.road {
        RoadSettings::Random(settings) => settings.characteristic_k,
        _ => f64::NAN,
    };
    let mut table = SweepTable::covariance(&first.spec.name, &axis_paths, &first.model.probes, k);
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
            CliError::input(format!(
                "the sweep cell {}: road.analysis = \"covariance\": {e}",
                cell.iter().map(|(k, v)| format!("{k} = {}", value_text(v))).collect::<Vec<_>>().join(", ")
            ))
        })?;
        let valid = vbi::analysis::covariance_validity(&cov.min_contact_reliability_index).valid;
        let values: Vec<String> = cell.iter().map(|(_, v)| value_text(v)).collect();
        table.push_covariance(&values, &cov, ready.simulation.references(), valid);
    }
    say_raw!("{}", table.markdown());
    let dir = output.target().to_path_buf();
    output.write("sweep.csv", table.csv().as_bytes())?;
    output.write("sweep.md", table.markdown().as_bytes())?;
    output.publish(Some(source_text), first.facts.seed)?;
    say!("wrote {}", dir.display());
    Ok(())
}

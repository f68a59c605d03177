//! `vbi reproduce`: the paper's studies from the built-in examples, as one
//! self-contained HTML report with PNG and CSV copies.

use std::path::Path;
use std::time::Instant;

use indicatif::ProgressBar;
use vbi::analysis::{MonteCarloResult, RunReport, SummaryStats};
use vbi::motion::{Motion, SpeedLaw};
use vbi::road::WheelSchedule;
use vbi::road::inputs::{InitialState, InputModel, RandomRoad};
use vbi::road::spectrum::RoadSpectrum;
use vbi::simulation::MonteCarloOptions;

use vbi_plot::{Band, Chart, Figure, LineStyle, Report, Section, Series, Table};

use crate::console::say;
use crate::error::CliError;
use crate::load::{Ready, load_source, read_source};
use crate::progress;
use vbi_output::OutputDir;

mod contact;
mod entry;
mod example1;
mod example2;
mod example3;
mod maximum;
mod overview;
mod rear_wheel;
mod tables;
mod traffic;
mod verdict;
mod wheel_inputs;

use verdict::{Finding, Verdict};

/// Default Monte Carlo samples per table cell.
pub const DEFAULT_SAMPLES: usize = 400;

/// The paper's Tables 2–4 (stationary, non-stationary), ordered v0 = 5, 10, 15 m/s ×
/// a = 2, 4, 6 m/s².
const PAPER_TABLES: [(&str, &str, [f64; 9], [f64; 9]); 3] = [
    (
        "Table 2",
        "good",
        [0.053, 0.084, 0.173, 0.086, 0.104, 0.213, 0.107, 0.227, 0.257],
        [0.067, 0.105, 0.188, 0.109, 0.123, 0.243, 0.225, 0.248, 0.336],
    ),
    (
        "Table 3",
        "average",
        [0.061, 0.102, 0.165, 0.105, 0.127, 0.195, 0.138, 0.233, 0.274],
        [0.072, 0.123, 0.184, 0.127, 0.212, 0.246, 0.231, 0.266, 0.349],
    ),
    (
        "Table 4",
        "poor",
        [0.079, 0.113, 0.187, 0.145, 0.177, 0.215, 0.228, 0.245, 0.303],
        [0.086, 0.134, 0.215, 0.163, 0.234, 0.287, 0.243, 0.290, 0.398],
    ),
];

/// The paper's Table 5: for v0 = 5, 10, 15 m/s, (non-stationary, stationary) for
/// Good, Average, Poor, Very Poor.
const PAPER_TABLE5: [(f64, [f64; 4], [f64; 4]); 3] = [
    (5.0, [0.068, 0.187, 0.356, 0.558], [0.073, 0.189, 0.412, 0.601]),
    (10.0, [0.158, 0.267, 0.518, 0.684], [0.167, 0.286, 0.547, 0.723]),
    (15.0, [0.298, 0.397, 0.656, 0.989], [0.330, 0.441, 0.766, 1.219]),
];

/// The range of the paper's printed Example 1 deflections, mm.
const PAPER_DEFLECTION: (f64, f64) = (1.53, 1.73);

/// The paper's Example 2 angular frequencies, rad/s.
const PAPER_EXAMPLE2_OMEGA: [f64; 4] = [38.9, 47.6, 75.3, 152.1];

const SPEEDS: [f64; 3] = [5.0, 10.0, 15.0];
const ACCELERATIONS: [f64; 3] = [2.0, 4.0, 6.0];

type Overrides = Vec<(String, toml::Value)>;

fn ov(pairs: &[(&str, toml::Value)]) -> Overrides {
    pairs.iter().map(|(k, v)| (k.to_string(), v.clone())).collect()
}

fn f(x: f64) -> toml::Value {
    toml::Value::Float(x)
}

fn s(x: &str) -> toml::Value {
    toml::Value::String(x.to_string())
}

/// One Monte Carlo cell: results plus sample 0's history.
struct Cell {
    loaded: Ready,
    mc: MonteCarloResult,
    first: RunReport,
}

struct Study {
    samples: usize,
    bar: ProgressBar,
    cells_run: usize,
    sample_steps: f64,
    /// Every computed comparison with the paper, for the overview.
    findings: Vec<Finding>,
    /// The linear-contact cells in which a wheel lifted off (for the unilateral section).
    lift_cells: Vec<LiftCell>,
}

/// A cell with lift-off, as it was run.
#[derive(Clone)]
struct LiftCell {
    example: String,
    overrides: Overrides,
    /// Share of samples with lift-off.
    share: f64,
    /// "example1: road.class = poor, …".
    label: String,
    /// Its impact factor statistics at the first probe.
    impact_factor: SummaryStats,
}

impl Study {
    /// Records a computed comparison with the paper.
    fn find(&mut self, verdict: Verdict, text: String) {
        self.findings.push(Finding { verdict, text });
    }

    fn cell(&mut self, example: &str, overrides: Overrides) -> Result<Cell, CliError> {
        let mut all = overrides;
        all.push(("road.samples".into(), toml::Value::Integer(self.samples as i64)));
        let loaded = load_source(read_source(example)?, &all)?.simulation(true)?;
        let first = loaded.simulation.run(0)?;
        let mc = loaded.simulation.monte_carlo(self.samples, &MonteCarloOptions::default())?;
        self.cells_run += 1;
        self.sample_steps += (self.samples * loaded.simulation.plan().steps()) as f64;
        self.bar.inc(1);
        if mc.lift_off_samples > 0 && loaded.simulation.model().contact == vbi::model::ContactModel::Linear {
            let shown: Vec<String> = all[..all.len() - 1].iter().map(|(k, v)| format!("{k} = {v}")).collect();
            self.lift_cells.push(LiftCell {
                example: example.to_string(),
                overrides: all[..all.len() - 1].to_vec(),
                share: mc.lift_off_samples as f64 / mc.samples as f64,
                label: format!("{example}: {}", shown.join(", ")),
                impact_factor: mc.probes[0].impact_factor,
            });
        }
        Ok(Cell { loaded, mc, first })
    }

    fn deterministic(&mut self, example: &str, overrides: Overrides) -> Result<(Ready, RunReport), CliError> {
        let loaded = load_source(read_source(example)?, &overrides)?.simulation(true)?;
        let report = loaded.simulation.run(0)?;
        self.bar.inc(1);
        Ok((loaded, report))
    }
}

/// "0.305 ± 0.031": the mean with the half-width of its 95 % interval (1.96 SE).
fn ci(st: &SummaryStats) -> String {
    format!("{:.3} ± {:.3}", st.mean, 1.96 * st.sem)
}

/// Share of a cell's samples above which lift-off puts the cell outside the model's validity.
const LIFT_OFF_LIMIT: f64 = 0.05;

/// Whether more than [`LIFT_OFF_LIMIT`] of a Monte Carlo run's samples lift a wheel off
/// the deck under the always-in-contact model (with unilateral contact a flight is
/// modelled, not an error).
fn outside_validity(lifted: usize, samples: usize, contact: vbi::model::ContactModel) -> bool {
    contact == vbi::model::ContactModel::Linear && samples > 0 && lifted as f64 > LIFT_OFF_LIMIT * samples as f64
}

/// A table cell's text with the report's mark (†, [`vbi_plot::INVALID_MARK`]) when the cell
/// is outside the model's validity (see [`outside_validity`]).
fn marked(text: String, invalid: bool) -> String {
    if invalid { format!("{text} {}", vbi_plot::INVALID_MARK) } else { text }
}

impl Cell {
    /// Whether this cell is outside the model's validity (lift-off in more than 5 % of its samples).
    fn invalid(&self) -> bool {
        outside_validity(self.mc.lift_off_samples, self.mc.samples, self.loaded.simulation.model().contact)
    }

    /// [`ci`] of the impact factor at `probe`, marked when the cell is outside the model's validity.
    fn ci(&self, probe: usize) -> String {
        marked(ci(&self.mc.probes[probe].impact_factor), self.invalid())
    }
}

/// Our interval, the paper's value, and whether it falls inside the p05–p95 of our single
/// samples (the paper's values are single realizations): three table cells.
fn against_paper(cell: &Cell, paper: f64) -> [String; 3] {
    let st = &cell.mc.probes[0].impact_factor;
    [cell.ci(0), format!("{paper:.3}"), verdict::value_cell(st, paper)]
}

fn mm(v: &[f64]) -> Vec<f64> {
    v.iter().map(|x| x * 1e3).collect()
}

fn figure(out: &mut OutputDir, id: &str, caption: &str, chart: &Chart) -> Result<Figure, CliError> {
    let svg = vbi_plot::render_svg(chart).map_err(|e| CliError::runtime(format!("figure {id}: {e}")))?;
    let png = vbi_plot::render_png(chart).map_err(|e| CliError::runtime(format!("figure {id}: {e}")))?;
    let png_file = format!("{id}.png");
    out.write(&png_file, &png)?;
    out.write(&format!("{id}.svg"), svg.as_bytes())?;
    Ok(Figure { id: id.to_string(), caption: caption.to_string(), svg, png_file })
}

fn table(out: &mut OutputDir, t: Table) -> Result<Table, CliError> {
    out.write(&format!("{}.csv", t.id), t.to_csv().as_bytes())?;
    Ok(t)
}

/// Deflection vs front-axle position: sample 0 and the ensemble mean ± std, with the
/// static deflection under the axle loads at the same positions (the crawl response
/// behind R_sm; the cells share the vehicle and the bridge, so it is drawn once).
fn deflection_chart(title: &str, cells: &[(&str, &Cell)], probe: usize) -> Chart {
    let mut chart = Chart::new(title, "front-axle position (m)", "mid-span deflection, down (mm)");
    if let Some((_, cell)) = cells.first()
        && let Some(crawl) = cell.first.history.static_deflection.get(probe)
    {
        chart.series.push(Series {
            label: "static (crawl), the axle loads at the same positions".to_string(),
            x: cell.first.history.front_position.clone(),
            y: mm(crawl),
            style: LineStyle::Dotted,
            color: Some(6),
        });
    }
    for (k, (label, cell)) in cells.iter().enumerate() {
        let h = &cell.first.history;
        let env_mean = mm(&cell.mc.envelope_mean[probe]);
        let env_std = mm(&cell.mc.envelope_std[probe]);
        // The band has no entry of its own: it shows as the swatch behind its mean's key.
        chart.bands.push(Band {
            label: String::new(),
            x: cell.mc.front_position.clone(),
            lower: env_mean.iter().zip(&env_std).map(|(m, s)| m - s).collect(),
            upper: env_mean.iter().zip(&env_std).map(|(m, s)| m + s).collect(),
            color: Some(k),
        });
        chart.series.push(Series {
            label: format!("{label}: mean ± std, {} samples", cell.mc.samples),
            x: cell.mc.front_position.clone(),
            y: env_mean,
            style: LineStyle::Dashed,
            color: Some(k),
        });
        chart.series.push(Series {
            label: format!("{label}: one sample"),
            x: h.front_position.clone(),
            y: mm(&h.deflection[probe]),
            style: LineStyle::Solid,
            color: Some(k),
        });
    }
    chart
}

/// Linear interpolation of (xs, ys) at x; `None` outside the table.
fn interpolate(xs: &[f64], ys: &[f64], x: f64) -> Option<f64> {
    let n = xs.len().min(ys.len());
    if n == 0 || x < xs[0] || x > xs[n - 1] {
        return None;
    }
    let j = xs[..n].partition_point(|&v| v < x);
    if j == 0 {
        return Some(ys[0]);
    }
    let (x0, x1) = (xs[j - 1], xs[j.min(n - 1)]);
    let t = if x1 > x0 { (x - x0) / (x1 - x0) } else { 0.0 };
    Some(ys[j - 1] + t * (ys[j.min(n - 1)] - ys[j - 1]))
}

/// The exact mean and covariance of a cell's model and road.
fn covariance_of(cell: &Cell) -> Result<vbi::analysis::CovarianceResult, CliError> {
    let vbi_scenario::RoadSettings::Random(settings) = &cell.loaded.spec.road else {
        return Err(CliError::runtime("covariance needs a random road"));
    };
    let cs = vbi::analysis::CovarianceSettings {
        characteristic_k: settings.characteristic_k,
        pade_order: 1,
        ..Default::default()
    };
    Ok(cell.loaded.simulation.covariance(&cs)?)
}

/// Counts the samples in which a wheel lifted off, over the cells of a table.
#[derive(Default)]
struct LiftOffTally {
    samples: usize,
    lifted: usize,
    worst: (f64, String),
}

impl LiftOffTally {
    fn add(&mut self, mc: &MonteCarloResult, cell: &str) {
        self.samples += mc.samples;
        self.lifted += mc.lift_off_samples;
        let share = mc.lift_off_samples as f64 / mc.samples as f64;
        if share > self.worst.0 {
            self.worst = (share, cell.to_string());
        }
    }

    /// One sentence for the report.
    fn sentence(&self) -> String {
        if self.lifted == 0 {
            return "No wheel lifted off in any sample: the linear contact model holds throughout.".into();
        }
        format!(
            "<b>Lift-off:</b> a wheel's contact force went negative in {} of {} samples ({:.1} %; worst cell: {:.0} % at {}). The linear, always-in-contact model is invalid in those samples (model notes §4); their impact factors are kept in the statistics, as the paper's model would give them, but should be read with that caveat. A cell in which more than 5 % of the samples lift off is marked † in the tables: outside the model's validity.",
            self.lifted,
            self.samples,
            100.0 * self.lifted as f64 / self.samples as f64,
            100.0 * self.worst.0,
            self.worst.1
        )
    }
}

/// Run every study and write the report.
pub fn reproduce(out_dir: &Path, samples: Option<usize>, quiet: bool) -> Result<(), CliError> {
    let started = Instant::now();
    let samples = samples.unwrap_or(DEFAULT_SAMPLES);
    if samples < 2 {
        return Err(CliError::input(format!("--samples must be at least 2 (got {samples})")));
    }
    let mut out = OutputDir::create(out_dir)?;
    let bar = progress::bar(317 + traffic::CELLS, quiet, "reproduce");
    let mut study =
        Study { samples, bar, cells_run: 0, sample_steps: 0.0, findings: Vec::new(), lift_cells: Vec::new() };
    let mut sections = Vec::new();
    sections.push(wheel_inputs::wheel_input_section(&mut out, &mut study)?);
    sections.push(example1::fig5_section(&mut out, &mut study)?);
    let (fig67, _) = example1::fig67_section(&mut out, &mut study)?;
    sections.push(fig67);
    let (tables, table3_cells) = tables::tables_2_4_section(&mut out, &mut study)?;
    sections.push(tables);
    sections.push(tables::scaling_section(&mut out, &mut study, &table3_cells)?);
    sections.push(rear_wheel::rear_wheel_section(&mut out, &mut study)?);
    sections.push(example2::example2_section(&mut out, &mut study)?);
    sections.push(example3::section(&mut out, &mut study)?);
    sections.push(entry::section(&mut out, &mut study)?);
    sections.push(maximum::section(&mut out, &mut study)?);
    sections.push(contact::section(&mut out, &mut study)?);
    sections.push(traffic::section(&mut out, &mut study)?);
    study.bar.finish_and_clear();
    let elapsed = started.elapsed().as_secs_f64();
    sections.insert(0, overview::overview_section(&mut out, &study, elapsed)?);
    let report = Report {
        title: "vbi — reproducing Yin, Fang, Cai & Deng (2010)".into(),
        subtitle: format!(
            "Non-stationary random vibration of bridges under vehicles with variable speed (Eng. Struct. 32, 2166–2174). vbi {}; {} Monte Carlo cells of {} samples; {:.1} s.",
            env!("CARGO_PKG_VERSION"),
            study.cells_run,
            samples,
            elapsed
        ),
        sections,
    };
    out.write("index.html", vbi_plot::render_html(&report).as_bytes())?;
    out.publish(None, Some(1))?;
    say!(
        "wrote {}/index.html ({} Monte Carlo cells × {} samples, {:.2e} sample-steps, {:.1} s)",
        out_dir.display(),
        study.cells_run,
        samples,
        study.sample_steps,
        elapsed
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use vbi::model::ContactModel;

    /// Issue 15: a report cell had 100 % lift-off and was not flagged. More than 5 % of the
    /// samples lifting off, under the always-in-contact model, marks a cell.
    #[test]
    fn issue_15_cells_with_more_than_5_percent_lift_off_are_marked() {
        assert!(!outside_validity(0, 400, ContactModel::Linear));
        assert!(!outside_validity(20, 400, ContactModel::Linear), "exactly 5 % is not more than 5 %");
        assert!(outside_validity(21, 400, ContactModel::Linear));
        assert!(outside_validity(400, 400, ContactModel::Linear));
        // With unilateral tyres a flight is modelled, not a breach of the model.
        assert!(!outside_validity(400, 400, ContactModel::Unilateral));
        assert_eq!(marked("0.305 ± 0.031".into(), true), format!("0.305 ± 0.031 {}", vbi_plot::INVALID_MARK));
        assert_eq!(marked("0.305 ± 0.031".into(), false), "0.305 ± 0.031");
    }
}

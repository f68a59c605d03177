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

mod conclusions;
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
mod words;

use verdict::{Class, Finding};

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
///
/// On a random road the cell's primary result is the one with **unilateral tyres**
/// (`vehicle.contact = "unilateral"`): a wheel whose contact force would go negative
/// leaves the deck and flies until it lands, so the result is valid whatever the
/// roughness. Unilateral contact equals linear contact in every sample in which no wheel
/// lifts off (the two models differ only through the separation), so the cell first runs
/// the linear, always-in-contact model, the paper's, and reruns with unilateral tyres
/// only when some sample lifted a wheel (same seed, same road samples). The linear result
/// is then kept beside it for the comparison with the paper.
struct Cell {
    loaded: Ready,
    /// The primary result: unilateral contact where a wheel lifts off, else the linear
    /// result (which then equals it).
    mc: MonteCarloResult,
    /// Sample 0's run with its history, of the primary model (only for the cells whose
    /// figures draw it: [`Study::cell_with_history`]).
    first: Option<RunReport>,
    /// The linear-contact (the paper's model) result, when some of its samples lifted a
    /// wheel off the deck and so differ from the primary ones.
    linear: Option<MonteCarloResult>,
    /// The linear-contact scenario of such a cell (for the exact covariance, which is linear).
    linear_ready: Option<Ready>,
}

struct Study {
    samples: usize,
    bar: ProgressBar,
    cells_run: usize,
    sample_steps: f64,
    /// Every computed comparison with the paper, for the overview and comparisons.csv.
    findings: Vec<Finding>,
    /// The cells in which a wheel lifted off under linear contact (for the contact section).
    lift_cells: Vec<LiftCell>,
    /// Random-road cells run, and how many of them had lift-off under linear contact.
    random_cells: usize,
    /// The computed conclusions, keyed by topic, for the section at the top.
    conclusions: Vec<(conclusions::Topic, String)>,
    /// Tables 2–4's speed trends (non-stationary inputs) from each entry state.
    speed_trends: Vec<SpeedTrend>,
    /// Each section's heading and the time from the start when it was done, s.
    section_times: Vec<(String, f64)>,
}

/// The slope of mean I against v0 of one of Tables 2–4 (non-stationary inputs, pooled
/// over a), from the steady-state entry and from an equilibrium start, each against the
/// paper's.
struct SpeedTrend {
    table: String,
    steady: verdict::TrendComparison,
    equilibrium: verdict::TrendComparison,
}

/// Where a braking cell's maximum deflection occurs: during braking (up to the stop) or
/// after the stop, over its samples.
#[derive(Debug, Clone)]
struct PhaseSplit {
    /// Samples whose maximum comes after the stop.
    after_stop: usize,
    samples: usize,
    /// I of the samples whose maximum comes during braking, and after the stop.
    during: Option<SummaryStats>,
    after: Option<SummaryStats>,
    /// I over the braking phase alone (every sample's maximum up to the stop).
    braking_only: SummaryStats,
    /// Sample-steps of the run to the stop.
    sample_steps: f64,
}

/// Where the maximum of a braking cell occurs: the cell is rerun to the stop only
/// (`motion.duration` = the stop time, with the cell's contact model, same seed and
/// samples, so each sample's run to the stop is the first part of its whole run), and
/// a sample whose whole-run R_dm exceeds its R_dm up to the stop peaks after the stop.
/// `None` when the vehicle does not stop during the run.
fn phase_split(
    samples: usize,
    example: &str,
    overrides: &Overrides,
    cell: &Cell,
) -> Result<Option<PhaseSplit>, CliError> {
    let model = cell.loaded.simulation.model();
    let Some(stop) = model.motion.stop_time() else { return Ok(None) };
    let dt = cell.loaded.simulation.plan().coefficients.dt;
    let mut truncated = overrides.clone();
    truncated.push(("road.samples".into(), toml::Value::Integer(samples as i64)));
    truncated.push(("motion.duration".into(), toml::Value::Float(stop + dt)));
    if cell.linear.is_some() {
        truncated.push(("vehicle.contact".into(), s("unilateral")));
    }
    let loaded = load_source(read_source(example)?, &truncated)?.simulation(true)?;
    let braking = loaded.simulation.monte_carlo(samples, &MonteCarloOptions::default())?;
    let (mut during, mut after) = (Vec::new(), Vec::new());
    for (whole, part) in cell.mc.per_sample.iter().zip(&braking.per_sample) {
        let (r_whole, r_part) = (whole.max_dynamic_deflection[0], part.max_dynamic_deflection[0]);
        // The run to the stop is a prefix of the whole run: its maximum cannot be larger.
        if r_part > r_whole * (1.0 + 1e-12) + 1e-15 {
            return Err(CliError::runtime(format!(
                "phase split of {example}: sample {} peaks higher up to the stop ({r_part:e} m) than over the whole run ({r_whole:e} m)",
                whole.index
            )));
        }
        if r_whole > r_part * (1.0 + 1e-12) {
            after.push(whole.impact_factor[0]);
        } else {
            during.push(whole.impact_factor[0]);
        }
    }
    let of = |v: &[f64]| (v.len() >= 2).then(|| SummaryStats::of(v));
    Ok(Some(PhaseSplit {
        after_stop: after.len(),
        samples: cell.mc.per_sample.len(),
        during: of(&during),
        after: of(&after),
        braking_only: braking.probes[0].impact_factor,
        sample_steps: (samples * loaded.simulation.plan().steps()) as f64,
    }))
}

/// A cell as computed, before the study counts it.
struct ComputedCell {
    cell: Cell,
    /// Monte Carlo runs it took (2 when it was rerun with unilateral tyres).
    runs: usize,
    sample_steps: f64,
    /// The overrides it was run with (for its label).
    overrides: Overrides,
}

/// One random-road cell of `example` with `overrides` and `samples` samples: the linear
/// model, then unilateral tyres when a sample lifted a wheel (see [`Cell`]). Pure: the
/// study counts it ([`Study::record`]).
fn compute_cell(samples: usize, example: &str, overrides: Overrides, history: bool) -> Result<ComputedCell, CliError> {
    let mut all = overrides.clone();
    all.push(("road.samples".into(), toml::Value::Integer(samples as i64)));
    let explicit_contact = all.iter().any(|(k, _)| k == "vehicle.contact");
    let loaded = load_source(read_source(example)?, &all)?.simulation(true)?;
    let first = if history { Some(loaded.simulation.run(0)?) } else { None };
    let mc = loaded.simulation.monte_carlo(samples, &MonteCarloOptions::default())?;
    let mut sample_steps = (samples * loaded.simulation.plan().steps()) as f64;
    let linear_contact = loaded.simulation.model().contact == vbi::model::ContactModel::Linear;
    if !(mc.lift_off_samples > 0 && linear_contact && !explicit_contact) {
        let cell = Cell { loaded, mc, first, linear: None, linear_ready: None };
        return Ok(ComputedCell { cell, runs: 1, sample_steps, overrides });
    }
    let mut unilateral = all;
    unilateral.push(("vehicle.contact".into(), s("unilateral")));
    let uni = load_source(read_source(example)?, &unilateral)?.simulation(true)?;
    let first = if history { Some(uni.simulation.run(0)?) } else { None };
    let uni_mc = uni.simulation.monte_carlo(samples, &MonteCarloOptions::default())?;
    sample_steps += (samples * uni.simulation.plan().steps()) as f64;
    let cell = Cell { loaded: uni, mc: uni_mc, first, linear: Some(mc), linear_ready: Some(loaded) };
    Ok(ComputedCell { cell, runs: 2, sample_steps, overrides })
}

/// A cell with lift-off under linear contact, as it was run.
#[derive(Clone)]
struct LiftCell {
    /// Share of samples with lift-off (linear contact).
    share: f64,
    /// The cell in words: "Example 1, Poor road, v0 = 10 m/s, a = 4 m/s², non-stationary inputs".
    label: String,
    /// Its impact factor statistics at the first probe: linear contact, then unilateral.
    linear: SummaryStats,
    unilateral: SummaryStats,
    /// Mean time in flight of the wheel that flies longest, s (unilateral contact).
    flight: f64,
}

impl Study {
    /// Records a computed comparison with the paper.
    fn find(&mut self, comparison: &str, class: Class, ours: String, paper: String, rule: &str) {
        self.findings.push(Finding { comparison: comparison.to_string(), class, ours, paper, rule: rule.to_string() });
    }

    /// Records one computed conclusion for the section at the top.
    fn conclude(&mut self, topic: conclusions::Topic, sentence: String) {
        self.conclusions.push((topic, sentence));
    }

    fn cell(&mut self, example: &str, overrides: Overrides) -> Result<Cell, CliError> {
        self.cells(example, vec![overrides]).map(|mut v| v.remove(0))
    }

    /// [`Self::cell`] with sample 0's history, for a figure that draws it.
    fn cell_with_history(&mut self, example: &str, overrides: Overrides) -> Result<Cell, CliError> {
        let computed = compute_cell(self.samples, example, overrides, true)?;
        Ok(self.record(example, computed))
    }

    /// Several cells of one example, computed two at a time: each cell's serial set-up
    /// (the scenario, the modes, the step plan, the static reference) overlaps the other's
    /// Monte Carlo, on a 2-core machine. Every cell's numbers are those of [`Self::cell`]
    /// (a Monte Carlo result does not depend on the threads); the cells come back, and are
    /// counted, in the order given.
    fn cells(&mut self, example: &str, overrides: Vec<Overrides>) -> Result<Vec<Cell>, CliError> {
        use rayon::prelude::*;
        let samples = self.samples;
        let computed: Vec<ComputedCell> = overrides
            .into_par_iter()
            .with_max_len(1)
            .map(|o| compute_cell(samples, example, o, false))
            .collect::<Result<_, _>>()?;
        Ok(computed.into_iter().map(|c| self.record(example, c)).collect())
    }

    /// Counts a computed cell and notes its lift-off.
    fn record(&mut self, example: &str, computed: ComputedCell) -> Cell {
        let ComputedCell { cell, runs, sample_steps, overrides } = computed;
        self.cells_run += runs;
        self.random_cells += 1;
        self.sample_steps += sample_steps;
        self.bar.inc(1);
        if let Some(linear) = &cell.linear {
            let separations = vbi_output::summary::separation_summary(&cell.mc);
            self.lift_cells.push(LiftCell {
                share: linear.lift_off_samples as f64 / linear.samples as f64,
                label: words::cell_label(example, &overrides),
                linear: linear.probes[0].impact_factor,
                unilateral: cell.mc.probes[0].impact_factor,
                flight: separations.wheels.iter().map(|w| w.mean_time_off).fold(0.0, f64::max),
            });
        }
        cell
    }

    /// [`phase_split`] of each braking cell, two at a time (each one Monte Carlo run).
    fn phase_splits(
        &mut self,
        example: &str,
        jobs: &[(Overrides, &Cell)],
    ) -> Result<Vec<Option<PhaseSplit>>, CliError> {
        use rayon::prelude::*;
        let samples = self.samples;
        let splits: Vec<Option<PhaseSplit>> = jobs
            .par_iter()
            .with_max_len(1)
            .map(|(o, c)| phase_split(samples, example, o, c))
            .collect::<Result<_, _>>()?;
        for split in splits.iter().flatten() {
            self.cells_run += 1;
            self.sample_steps += split.sample_steps;
        }
        Ok(splits)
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
    /// Whether the cell's linear-contact result (the paper's model) is outside its validity:
    /// lift-off in more than 5 % of its samples. The primary result never is.
    fn linear_invalid(&self) -> bool {
        self.linear
            .as_ref()
            .is_some_and(|l| outside_validity(l.lift_off_samples, l.samples, vbi::model::ContactModel::Linear))
    }

    /// The linear-contact result: the kept one where it differs, else the primary (equal).
    fn linear_result(&self) -> &MonteCarloResult {
        self.linear.as_ref().unwrap_or(&self.mc)
    }

    /// [`ci`] of the primary impact factor at `probe`; where the linear-contact mean
    /// differs, it follows, marked † when the linear model is outside its validity:
    /// "0.305 ± 0.031 (linear 0.290 †)".
    fn ci(&self, probe: usize) -> String {
        let primary = ci(&self.mc.probes[probe].impact_factor);
        match &self.linear {
            Some(l) => format!(
                "{primary} (linear {})",
                marked(format!("{:.3}", l.probes[probe].impact_factor.mean), self.linear_invalid())
            ),
            None => primary,
        }
    }
}

/// The class of the paper's value `paper` against a cell's primary result, with the
/// linear-contact result (the paper's model) as the alternative where it differs:
/// (class, our numbers, rule).
fn classify_cell_value(cell: &Cell, probe: usize, paper: f64) -> (Class, String, String) {
    let primary = &cell.mc.probes[probe].impact_factor;
    match &cell.linear {
        Some(linear) => verdict::classify_value(
            primary,
            paper,
            &[verdict::Alternative {
                choice: "linear contact (the paper's model)",
                result: &linear.probes[probe].impact_factor,
            }],
            None,
        ),
        None => verdict::classify_value(primary, paper, &[], None),
    }
}

/// The linear-contact means of a curve's cells where the paper's linear model is
/// outside its validity, as hollow markers named so in the legend (NaN elsewhere); `None`
/// when every point is valid. `points` holds (x, linear mean, linear invalid).
fn invalid_linear_points(name: &str, points: &[(f64, f64, bool)], color: usize) -> Option<Series> {
    if !points.iter().any(|p| p.2) {
        return None;
    }
    Some(Series {
        label: format!("{name}: linear contact, > 5 % of samples lift off (invalid)"),
        x: points.iter().map(|p| p.0).collect(),
        y: points.iter().map(|p| if p.2 { p.1 } else { f64::NAN }).collect(),
        style: LineStyle::HollowMarkers,
        color: Some(color),
    })
}

/// (x, the cell's linear-contact mean I at `probe`, whether that is invalid).
fn linear_point(x: f64, cell: &Cell, probe: usize) -> (f64, f64, bool) {
    (x, cell.linear_result().probes[probe].impact_factor.mean, cell.linear_invalid())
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
    out.write(&format!("{id}.csv"), chart.to_csv().as_bytes())?;
    Ok(Figure { id: id.to_string(), caption: caption.to_string(), svg, png_file })
}

fn table(out: &mut OutputDir, t: Table) -> Result<Table, CliError> {
    out.write(&format!("{}.csv", t.id), t.to_csv().as_bytes())?;
    Ok(t)
}

/// Deflection vs front-axle position: sample 0 and the ensemble mean ± std, with the
/// static deflection under the axle loads at the same positions (the crawl response
/// behind R_sm; the cells share the vehicle and the bridge, so it is drawn once).
///
/// So that two models' spreads never mix into a colour the legend does not have, the
/// first cell's mean ± std is drawn as two dashed edge lines without a fill, and the
/// last cell's as a shaded band with its mean dashed, on top.
fn deflection_chart(title: &str, cells: &[(&str, &Cell)], probe: usize) -> Chart {
    let mut chart = Chart::new(title, "front-axle position (m)", "mid-span deflection, down (mm)");
    if let Some((_, cell)) = cells.first()
        && let Some(first) = &cell.first
        && let Some(crawl) = first.history.static_deflection.get(probe)
    {
        chart.series.push(Series {
            label: "static (crawl), the axle loads at the same positions".to_string(),
            x: first.history.front_position.clone(),
            y: mm(crawl),
            style: LineStyle::Dotted,
            color: Some(6),
        });
    }
    let last = cells.len().saturating_sub(1);
    for (k, (label, cell)) in cells.iter().enumerate() {
        let Some(first) = &cell.first else { continue };
        let h = &first.history;
        let env_mean = mm(&cell.mc.envelope_mean[probe]);
        let env_std = mm(&cell.mc.envelope_std[probe]);
        let lower: Vec<f64> = env_mean.iter().zip(&env_std).map(|(m, s)| m - s).collect();
        let upper: Vec<f64> = env_mean.iter().zip(&env_std).map(|(m, s)| m + s).collect();
        if k == last {
            // The band has no entry of its own: it shows as the swatch behind its mean's key.
            chart.bands.push(Band {
                label: String::new(),
                x: cell.mc.front_position.clone(),
                lower,
                upper,
                color: Some(k),
            });
            chart.series.push(Series {
                label: format!("{label}: mean (dashed) ± std (shaded), {} samples", cell.mc.samples),
                x: cell.mc.front_position.clone(),
                y: env_mean,
                style: LineStyle::Dashed,
                color: Some(k),
            });
        } else {
            for (edge, y) in [(true, upper), (false, lower)] {
                chart.series.push(Series {
                    label: if edge {
                        format!("{label}: mean ± std (dashed edges), {} samples", cell.mc.samples)
                    } else {
                        String::new()
                    },
                    x: cell.mc.front_position.clone(),
                    y,
                    style: LineStyle::Dashed,
                    color: Some(k),
                });
            }
        }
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

/// The exact mean and covariance of a cell's model and road (linear contact: compare with
/// [`Cell::linear_result`]).
fn covariance_of(cell: &Cell) -> Result<vbi::analysis::CovarianceResult, CliError> {
    let ready = cell.linear_ready.as_ref().unwrap_or(&cell.loaded);
    let vbi_scenario::RoadSettings::Random(settings) = &ready.spec.road else {
        return Err(CliError::runtime("covariance needs a random road"));
    };
    let cs = vbi::analysis::CovarianceSettings {
        characteristic_k: settings.characteristic_k,
        pade_order: 1,
        ..Default::default()
    };
    Ok(ready.simulation.covariance(&cs)?)
}

/// Counts the samples in which a wheel lifted off, over the cells of a table.
#[derive(Default)]
struct LiftOffTally {
    samples: usize,
    lifted: usize,
    worst: (f64, String),
}

impl LiftOffTally {
    /// Adds a cell's linear-contact lift-off count.
    fn add(&mut self, cell: &Cell, label: &str) {
        let linear = cell.linear_result();
        self.samples += linear.samples;
        self.lifted += linear.lift_off_samples;
        let share = linear.lift_off_samples as f64 / linear.samples as f64;
        if share > self.worst.0 {
            self.worst = (share, label.to_string());
        }
    }

    /// One sentence for the report.
    fn sentence(&self) -> String {
        if self.lifted == 0 {
            return "No wheel lifted off in any sample: linear and unilateral contact give the same values here."
                .into();
        }
        format!(
            "<b>Lift-off:</b> under the paper's always-in-contact model a wheel's contact force went negative in {} of {} samples ({:.1} %; worst cell: {:.0} % at {}). Those cells are run with unilateral tyres (a wheel that would pull the deck leaves it and flies), which is the value shown first; the paper's linear-contact mean follows in brackets, marked † where more than 5 % of its samples lift off, outside that model's validity.",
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
    let mut study = Study {
        samples,
        bar,
        cells_run: 0,
        sample_steps: 0.0,
        findings: Vec::new(),
        lift_cells: Vec::new(),
        random_cells: 0,
        conclusions: Vec::new(),
        speed_trends: Vec::new(),
        section_times: Vec::new(),
    };
    let mut sections = Vec::new();
    sections.push(wheel_inputs::wheel_input_section(&mut out, &mut study)?);
    study
        .section_times
        .push((sections.last().map(|s| s.heading.clone()).unwrap_or_default(), started.elapsed().as_secs_f64()));
    sections.push(example1::fig5_section(&mut out, &mut study)?);
    study
        .section_times
        .push((sections.last().map(|s| s.heading.clone()).unwrap_or_default(), started.elapsed().as_secs_f64()));
    let (fig67, _) = example1::fig67_section(&mut out, &mut study)?;
    sections.push(fig67);
    study
        .section_times
        .push((sections.last().map(|s| s.heading.clone()).unwrap_or_default(), started.elapsed().as_secs_f64()));
    let (tables, table3_cells) = tables::tables_2_4_section(&mut out, &mut study)?;
    sections.push(tables);
    study
        .section_times
        .push((sections.last().map(|s| s.heading.clone()).unwrap_or_default(), started.elapsed().as_secs_f64()));
    sections.push(tables::scaling_section(&mut out, &mut study, &table3_cells)?);
    study
        .section_times
        .push((sections.last().map(|s| s.heading.clone()).unwrap_or_default(), started.elapsed().as_secs_f64()));
    sections.push(rear_wheel::rear_wheel_section(&mut out, &mut study)?);
    study
        .section_times
        .push((sections.last().map(|s| s.heading.clone()).unwrap_or_default(), started.elapsed().as_secs_f64()));
    sections.push(example2::example2_section(&mut out, &mut study)?);
    study
        .section_times
        .push((sections.last().map(|s| s.heading.clone()).unwrap_or_default(), started.elapsed().as_secs_f64()));
    sections.push(example3::section(&mut out, &mut study)?);
    study
        .section_times
        .push((sections.last().map(|s| s.heading.clone()).unwrap_or_default(), started.elapsed().as_secs_f64()));
    sections.push(entry::section(&mut out, &mut study)?);
    study
        .section_times
        .push((sections.last().map(|s| s.heading.clone()).unwrap_or_default(), started.elapsed().as_secs_f64()));
    sections.push(maximum::section(&mut out, &mut study)?);
    study
        .section_times
        .push((sections.last().map(|s| s.heading.clone()).unwrap_or_default(), started.elapsed().as_secs_f64()));
    sections.push(contact::section(&mut out, &mut study)?);
    study
        .section_times
        .push((sections.last().map(|s| s.heading.clone()).unwrap_or_default(), started.elapsed().as_secs_f64()));
    sections.push(traffic::section(&mut out, &mut study)?);
    study
        .section_times
        .push((sections.last().map(|s| s.heading.clone()).unwrap_or_default(), started.elapsed().as_secs_f64()));
    study.bar.finish_and_clear();
    sections.push(overview::comparisons_section(&mut out, &study)?);
    let elapsed = started.elapsed().as_secs_f64();
    sections.insert(0, overview::overview_section(&study, elapsed));
    sections.insert(0, conclusions::section(&study.conclusions, samples));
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

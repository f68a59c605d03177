//! `vbi reproduce`: the paper's studies from the built-in examples, as one
//! self-contained HTML report with PNG and CSV copies.

use std::path::Path;
use std::time::Instant;

use indicatif::ProgressBar;
use vbi::analysis::{MonteCarloResult, RunReport, SummaryStats, probe_references, run_monte_carlo, run_once};
use vbi::motion::{Motion, SpeedLaw};
use vbi::road::WheelSchedule;
use vbi::road::inputs::{InitialState, InputModel, RandomRoad};
use vbi::road::spectrum::RoadSpectrum;
use vbi::solve::StepPlan;
use vbi_plot::{Band, Chart, Figure, LineStyle, Report, Section, Series, Table};

use crate::error::CliError;
use crate::load::{Loaded, load_source, read_source};
use crate::output::OutputDir;
use crate::progress;

mod contact;
mod entry;
mod example3;
mod verdict;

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
    loaded: Loaded,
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
        let loaded = load_source(read_source(example)?, &all)?;
        let plan = StepPlan::new(&loaded.model)?;
        let references = probe_references(&loaded.model);
        let first = run_once(&loaded.model, &plan, &references, loaded.generator.as_ref(), 0, true)?;
        let mc = run_monte_carlo(&loaded.model, &plan, &references, loaded.generator.as_ref(), self.samples, &|_| {})?;
        self.cells_run += 1;
        self.sample_steps += (self.samples * plan.steps()) as f64;
        self.bar.inc(1);
        if mc.lift_off_samples > 0 && loaded.model.contact == vbi::model::ContactModel::Linear {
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

    fn deterministic(&mut self, example: &str, overrides: Overrides) -> Result<(Loaded, RunReport), CliError> {
        let loaded = load_source(read_source(example)?, &overrides)?;
        let plan = StepPlan::new(&loaded.model)?;
        let references = probe_references(&loaded.model);
        let report = run_once(&loaded.model, &plan, &references, loaded.generator.as_ref(), 0, true)?;
        self.bar.inc(1);
        Ok((loaded, report))
    }
}

/// "0.305 ± 0.031": the mean with the half-width of its 95 % interval (1.96 SE).
fn ci(st: &SummaryStats) -> String {
    format!("{:.3} ± {:.3}", st.mean, 1.96 * st.sem)
}

/// Our interval, the paper's value, and whether it falls inside the p05–p95 of our single
/// samples (the paper's values are single realizations): three table cells.
fn against_paper(st: &SummaryStats, paper: f64) -> [String; 3] {
    [ci(st), format!("{paper:.3}"), verdict::value_cell(st, paper)]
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

/// Deflection vs front-axle position: sample 0 and the ensemble mean ± std.
fn deflection_chart(title: &str, cells: &[(&str, &Cell)], probe: usize) -> Chart {
    let mut chart = Chart::new(title, "front-axle position (m)", "mid-span deflection, down (mm)");
    for (k, (label, cell)) in cells.iter().enumerate() {
        let h = &cell.first.history;
        let env_mean = mm(&cell.mc.envelope_mean[probe]);
        let env_std = mm(&cell.mc.envelope_std[probe]);
        chart.bands.push(Band {
            label: format!("{label}: Monte Carlo mean ± std ({} samples)", cell.mc.samples),
            x: cell.mc.front_position.clone(),
            lower: env_mean.iter().zip(&env_std).map(|(m, s)| m - s).collect(),
            upper: env_mean.iter().zip(&env_std).map(|(m, s)| m + s).collect(),
            color: Some(k),
        });
        chart.series.push(Series {
            label: format!("{label}: mean"),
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
    let (road, settings) =
        cell.loaded.random.as_ref().ok_or_else(|| CliError::runtime("covariance needs a random road"))?;
    let plan = StepPlan::new(&cell.loaded.model)?;
    let references = probe_references(&cell.loaded.model);
    let cs = vbi::analysis::CovarianceSettings { characteristic_k: settings.characteristic_k, pade_order: 1 };
    Ok(vbi::analysis::propagate_covariance(&cell.loaded.model, &plan, &references, road, &cs)?)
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
            "<b>Lift-off:</b> a wheel's contact force went negative in {} of {} samples ({:.1} %; worst cell: {:.0} % at {}). The linear, always-in-contact model is invalid in those samples (model notes §4); their impact factors are kept in the statistics, as the paper's model would give them, but should be read with that caveat.",
            self.lifted,
            self.samples,
            100.0 * self.lifted as f64 / self.samples as f64,
            100.0 * self.worst.0,
            self.worst.1
        )
    }
}

/// A schedule for wheel-input figures: the truck's two axles (4.2 m apart).
fn wheel_schedule(motion: Motion, duration: f64, dt: f64) -> WheelSchedule {
    WheelSchedule::from_motion(&motion, vec![0.0, 4.2], dt, (duration / dt).round() as usize)
}

/// Figs. 2 and 3: wheel inputs over time, one sample with the theoretical ±σ(t).
fn wheel_input_section(out: &mut OutputDir, study: &mut Study) -> Result<Section, CliError> {
    let spectrum = RoadSpectrum::from_class("average").map_err(|e| CliError::runtime(e.to_string()))?;
    let cases: [(&str, &str, InputModel, InitialState, Motion, f64); 4] = [
        (
            "fig2ab",
            "Fig. 2(a, b): non-stationary inputs, accelerating from rest at 2 m/s² (zero initial state, as in the paper)",
            InputModel::Nonstationary,
            InitialState::Zero,
            Motion { start: 0.0, initial_speed: 0.0, law: SpeedLaw::Uniform { acceleration: 2.0, max_speed: None } },
            10.0,
        ),
        (
            "fig2cd",
            "Fig. 2(c, d): non-stationary inputs, decelerating from 20 m/s at −4 m/s² (stops at 5 s; zero initial state)",
            InputModel::Nonstationary,
            InitialState::Zero,
            Motion { start: 0.0, initial_speed: 20.0, law: SpeedLaw::Uniform { acceleration: -4.0, max_speed: None } },
            7.0,
        ),
        (
            "fig3a",
            "Fig. 3(a): stationary inputs at 5 m/s",
            InputModel::Stationary,
            InitialState::Stationary,
            Motion { start: 0.0, initial_speed: 5.0, law: SpeedLaw::Constant },
            10.0,
        ),
        (
            "fig3b",
            "Fig. 3(b): stationary inputs at 10 m/s",
            InputModel::Stationary,
            InitialState::Stationary,
            Motion { start: 0.0, initial_speed: 10.0, law: SpeedLaw::Constant },
            10.0,
        ),
    ];
    let mut figures = Vec::new();
    let mut envelopes = Vec::new();
    for (id, caption, model, initial, motion, duration) in cases {
        let sch = wheel_schedule(motion, duration, 0.005);
        let mut road = RandomRoad::new(spectrum, model, 7);
        road.initial = initial;
        let points = sch.point_count();
        let (mut e, mut r) = (vec![0.0; points * 2], vec![0.0; points * 2]);
        vbi::road::WheelInputGenerator::generate(&road, &sch, 0, &mut e, &mut r)?;
        let sigma = theoretical_sigma(&road, &sch)?;
        let title = match id {
            "fig2ab" => "Fig. 2(a, b): from rest at 2 m/s², non-stationary",
            "fig2cd" => "Fig. 2(c, d): from 20 m/s at −4 m/s², non-stationary",
            "fig3a" => "Fig. 3(a): 5 m/s, stationary",
            _ => "Fig. 3(b): 10 m/s, stationary",
        };
        let mut chart = Chart::new(title, "time (s)", "wheel input q (mm)");
        for (w, name) in [(0usize, "front wheel"), (1, "rear wheel")] {
            let y: Vec<f64> = (0..points).map(|n| e[n * 2 + w] * 1e3).collect();
            chart.series.push(Series {
                label: format!("{name}, one sample"),
                x: sch.times.clone(),
                y,
                style: LineStyle::Solid,
                color: Some(w),
            });
            let sg: Vec<f64> = sigma[w].iter().map(|v| v * 1e3).collect();
            chart.bands.push(Band {
                label: format!("{name}, theoretical ±σ(t)"),
                x: sch.times.clone(),
                lower: sg.iter().map(|v| -v).collect(),
                upper: sg.clone(),
                color: Some(w),
            });
        }
        figures.push(figure(out, id, caption, &chart)?);
        study.bar.inc(1);
        envelopes.push((id, sch.times.clone(), sigma));
    }
    // What the exact envelopes show, measured.
    let mut measured = Vec::new();
    let flat = envelopes
        .iter()
        .filter(|(id, ..)| id.starts_with("fig3"))
        .flat_map(|(_, _, sigma)| sigma.iter())
        .map(|sg| {
            let (lo, hi) = sg.iter().fold((f64::INFINITY, 0.0f64), |(l, h), &v| (l.min(v), h.max(v)));
            (hi - lo) / hi
        })
        .fold(0.0, f64::max);
    let verdict = if flat < 0.01 { Verdict::Matches } else { Verdict::Fails };
    measured.push(format!(
        "Stationary model (Fig. 3): σ(t) of both wheels varies by at most {:.2} % of its largest value over the run, so the envelope is constant as in the paper's Fig. 3 (criterion: under 1 %): <b>{}</b>.",
        100.0 * flat,
        verdict.word()
    ));
    study.find(verdict, format!("Fig. 3, stationary inputs: constant envelope (σ(t) varies by {:.2} %)", 100.0 * flat));
    if let Some((_, times, sigma)) = envelopes.iter().find(|(id, ..)| *id == "fig2cd") {
        // Decelerating from 20 m/s at −4 m/s²: stops at 5 s.
        let front = &sigma[0];
        let stop = times.iter().position(|&t| t >= 5.0).unwrap_or(times.len() - 1);
        let largest_drop = front[..=stop].windows(2).map(|w| w[0] - w[1]).fold(0.0, f64::max);
        let after = front[stop..].iter().fold((f64::INFINITY, 0.0f64), |(l, h), &v| (l.min(v), h.max(v)));
        let frozen = (after.1 - after.0) / after.1;
        let verdict = if largest_drop <= 1e-6 * front[stop] { Verdict::Fails } else { Verdict::Matches };
        measured.push(format!(
            "Non-stationary model, Fig. 2(c, d): the paper reads the amplitude as shrinking with the speed. The exact front-wheel σ(t) grows from {:.2} mm at t = 0 to {:.2} mm at the stop while the speed falls from 20 m/s to 0; its largest decrease between two steps is {:.1e} mm. After the stop σ stays within {:.2} % of {:.2} mm: it freezes. The paper's reading: <b>{}</b>. In distance travelled, the front-wheel variance obeys dV/ds = −4π n<sub>c</sub> V + b² whatever the speed (model notes §6): it depends on how far the wheel has gone, not on how fast; what changes with speed is how quickly the input varies in time. The front-wheel model is therefore exactly the spatial road sampled at s(t); only the rear wheel's first-order Padé delay differs.",
            1e3 * front[0],
            1e3 * front[stop],
            1e3 * largest_drop,
            100.0 * frozen,
            1e3 * front[stop],
            verdict.word()
        ));
        study.find(
            verdict,
            format!(
                "Fig. 2(c, d): the paper's amplitude shrinking with speed (the exact front-wheel σ never decreases while braking: largest step decrease {:.1e} mm)",
                1e3 * largest_drop
            ),
        );
    }
    let mut paragraphs = vec![
        "Road class Average (ISO B, G<sub>d</sub>(n<sub>0</sub>) = 64·10⁻⁶ m³), ISO convention, shaped spectrum with n<sub>c</sub> = 0.011 cycles/m. The shaded bands are the exact ±σ(t) of each model, propagated step by step with the same exact discretization the samples use. The non-stationary cases start from the paper's zero initial state.".into(),
    ];
    paragraphs.extend(measured);
    Ok(Section { heading: "Figs. 2 and 3 — wheel inputs over time".into(), paragraphs, figures, tables: Vec::new() })
}

/// ±σ(t) of each wheel input for `road` over `sch`, from the road's own state-space
/// discretization (P₊ = Φ P Φᵀ + Q per step).
fn theoretical_sigma(road: &RandomRoad, sch: &WheelSchedule) -> Result<Vec<Vec<f64>>, CliError> {
    let (space, index) = road.state_space(sch).map_err(|e| CliError::runtime(e.to_string()))?;
    let d = space.dimension();
    let mut p = match road.initial {
        InitialState::Stationary => space.stationary_covariance(),
        InitialState::Zero => vec![0.0; d * d],
    };
    let (mut phi, mut q) = (vec![0.0; d * d], vec![0.0; d * d]);
    let mut sigma = vec![Vec::with_capacity(sch.point_count()); index.len()];
    let wheel_variance = |p: &[f64], k: usize| {
        if k == 0 { p[0] } else { p[k * d + k] - 2.0 * p[k * d] + p[0] }
    };
    for n in 0..sch.point_count() {
        if n > 0 {
            let ds = match road.model {
                InputModel::Stationary => sch.speed[0] * sch.time_step,
                _ => sch.front_position[n] - sch.front_position[n - 1],
            };
            space.transition(ds, &mut phi, &mut q);
            // P ← Φ P Φᵀ + Q
            let mut next = q.clone();
            for r in 0..d {
                for c in 0..d {
                    let mut acc = 0.0;
                    for i in 0..d {
                        for j in 0..d {
                            acc += phi[r * d + i] * p[i * d + j] * phi[c * d + j];
                        }
                    }
                    next[r * d + c] += acc;
                }
            }
            p = next;
        }
        for (w, &k) in index.iter().enumerate() {
            sigma[w].push(wheel_variance(&p, k).max(0.0).sqrt());
        }
    }
    Ok(sigma)
}

/// Run every study and write the report.
pub fn reproduce(out_dir: &Path, samples: Option<usize>, quiet: bool) -> Result<(), CliError> {
    let started = Instant::now();
    let samples = samples.unwrap_or(DEFAULT_SAMPLES);
    if samples < 2 {
        return Err(CliError::input(format!("--samples must be at least 2 (got {samples})")));
    }
    let mut out = OutputDir::create(out_dir)?;
    let bar = progress::bar(311, quiet, "reproduce");
    let mut study =
        Study { samples, bar, cells_run: 0, sample_steps: 0.0, findings: Vec::new(), lift_cells: Vec::new() };
    let mut sections = Vec::new();
    sections.push(wheel_input_section(&mut out, &mut study)?);
    sections.push(fig5_section(&mut out, &mut study)?);
    let (fig67, _) = fig67_section(&mut out, &mut study)?;
    sections.push(fig67);
    let (tables, table3_cells) = tables_2_4_section(&mut out, &mut study)?;
    sections.push(tables);
    sections.push(scaling_section(&mut out, &mut study, &table3_cells)?);
    sections.push(rear_wheel_section(&mut out, &mut study)?);
    sections.push(example2_section(&mut out, &mut study)?);
    sections.push(example3::section(&mut out, &mut study)?);
    sections.push(entry::section(&mut out, &mut study)?);
    sections.push(contact::section(&mut out, &mut study)?);
    study.bar.finish_and_clear();
    let elapsed = started.elapsed().as_secs_f64();
    sections.insert(0, overview_section(&mut out, &study, elapsed)?);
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
    println!(
        "wrote {}/index.html ({} Monte Carlo cells × {} samples, {:.2e} sample-steps, {:.1} s)",
        out_dir.display(),
        study.cells_run,
        samples,
        study.sample_steps,
        elapsed
    );
    Ok(())
}

fn overview_section(out: &mut OutputDir, study: &Study, elapsed: f64) -> Result<Section, CliError> {
    let of = |v: Verdict| study.findings.iter().filter(|f| f.verdict == v).collect::<Vec<_>>();
    let (yes, no, open) = (of(Verdict::Matches), of(Verdict::Fails), of(Verdict::Unresolved));
    // "topic: numbers"
    let split = |f: &Finding| match f.text.split_once(": ") {
        Some((topic, numbers)) => (topic.to_string(), numbers.to_string()),
        None => (f.text.clone(), String::new()),
    };
    let names = |list: &[&Finding]| list.iter().map(|f| split(f).0).collect::<Vec<_>>().join("; ");
    let mut rows = Vec::new();
    for v in [Verdict::Fails, Verdict::Unresolved, Verdict::Matches] {
        for f in study.findings.iter().filter(|f| f.verdict == v) {
            let (topic, numbers) = split(f);
            rows.push(vec![topic, numbers, v.word().to_string()]);
        }
    }
    let t = table(
        out,
        Table {
            id: "findings".into(),
            caption: format!(
                "Every comparison with the paper in this report, computed from {} samples per cell: failures first",
                study.samples
            ),
            header: vec!["comparison".into(), "our numbers against the paper's".into(), "verdict".into()],
            rows,
        },
    )?;
    let mut paragraphs = vec![
        "Each study below stands beside the paper's figure or table number. Every random result is a Monte Carlo mean over independent road samples, with a 95 % confidence interval, shown as mean ± its half-width 1.96 SE (SE: the standard error of the mean). <b>How we compare with the paper:</b> its numbers are single, unstated realizations, so a value of the paper is reproduced when it lies inside the p05–p95 spread of our single samples (not inside the interval of the mean). A trend is reproduced when the least-squares slope of our cell means against the parameter has a 95 % interval (from the cells' standard errors) that excludes 0 and has the sign of the same slope through the paper's values; an interval containing 0 is \"not resolved\".".into(),
        "<b>Three wheel-input models share one road PSD</b> (model notes §6): <i>stationary</i> (the paper's baseline: the speed in the input filter frozen at v<sub>0</sub>), <i>non-stationary</i> (the paper's covariance-equivalent Eq. 20 with the rear wheel through the Padé form of Eq. 24, with the corrected scaling), and <i>spatial</i> (our exact model: one road profile in space, sampled under every wheel). The truck carries load transfer (the inertial forces at each mass's height pitch the body: braking moves load to the front axle), on by default.".into(),
        format!(
            "<b>Computed against the paper</b> ({} comparisons, listed in the table below): {} match, {} fail, {} not resolved at {} samples per cell.",
            study.findings.len(),
            yes.len(),
            no.len(),
            open.len(),
            study.samples
        ),
    ];
    if !yes.is_empty() {
        paragraphs.push(format!("<b>What matches the paper:</b> {}.", names(&yes)));
    }
    if !no.is_empty() {
        paragraphs.push(format!("<b>What does not:</b> {}.", names(&no)));
    }
    if !open.is_empty() {
        paragraphs.push(format!("<b>Not resolved at {} samples:</b> {}.", study.samples, names(&open)));
    }
    paragraphs.push("Example 3's geometry is a documented stand-in (the paper's Fig. 11 is not available), so its numbers are comparable in trend only. Absolute deflections are compared through impact factors, which are dimensionless (model notes §7).".into());
    paragraphs.push(format!(
        "Run time {elapsed:.1} s, {} Monte Carlo cells of {} samples, {:.2e} sample-steps in all.",
        study.cells_run, study.samples, study.sample_steps
    ));
    Ok(Section { heading: "What this report shows".into(), paragraphs, figures: Vec::new(), tables: vec![t] })
}

/// Fig. 5: Example 1 at constant speed for the two bearing stiffnesses.
fn fig5_section(out: &mut OutputDir, study: &mut Study) -> Result<Section, CliError> {
    let mut chart = Chart::new(
        "Fig. 5: Example 1, constant speed, smooth road",
        "front-axle position (m)",
        "mid-span deflection, down (mm)",
    );
    let mut rows = Vec::new();
    let mut k = 0;
    let (mut omega, mut r_dm) = (Vec::new(), Vec::new());
    for speed in [10.0, 20.0] {
        for (bearing, label) in [(1e9, "k = 1e9 N/m"), (1e8, "k = 1e8 N/m")] {
            let (loaded, report) = study.deterministic(
                "example1_smooth",
                ov(&[
                    ("motion.initial_speed", f(speed)),
                    ("motion.acceleration", f(0.0)),
                    ("bridge.bearing_stiffness", f(bearing)),
                ]),
            )?;
            let h = &report.history;
            chart.series.push(Series {
                label: format!("{label}, {speed} m/s"),
                x: h.front_position.clone(),
                y: mm(&h.deflection[0]),
                style: if speed < 15.0 { LineStyle::Solid } else { LineStyle::Dashed },
                color: Some(k % 2),
            });
            k += 1;
            let p = &report.probes[0];
            omega.push((bearing, loaded.model.bridge.angular_frequencies()[0]));
            r_dm.push(p.max_dynamic_deflection * 1e3);
            rows.push(vec![
                format!("{bearing:.0e}"),
                format!("{speed}"),
                format!("{:.3}", loaded.model.bridge.angular_frequencies()[0]),
                format!("{:.3}", p.reference.max_deflection * 1e3),
                format!("{:.3}", p.max_dynamic_deflection * 1e3),
                format!("{:.4}", p.impact_factor),
            ]);
        }
    }
    let pick = |b: f64| omega.iter().find(|(k, _)| *k == b).map(|(_, w)| *w).unwrap_or(f64::NAN);
    let (w_stiff, w_soft) = (pick(1e9), pick(1e8));
    let (lo, hi) = r_dm.iter().fold((f64::INFINITY, 0.0f64), |(l, h), &v| (l.min(v), h.max(v)));
    // Criterion: the mid-ranges agree within 25 %.
    let ratio = (lo + hi) / (PAPER_DEFLECTION.0 + PAPER_DEFLECTION.1);
    let deflection_verdict = if (0.8..=1.25).contains(&ratio) { Verdict::Matches } else { Verdict::Fails };
    study.find(
        deflection_verdict,
        format!(
            "Example 1 deflections: ours {lo:.2}–{hi:.2} mm on the smooth road, {:.1}–{:.1}× the paper's printed {:.2}–{:.2} mm",
            lo / PAPER_DEFLECTION.1,
            hi / PAPER_DEFLECTION.0,
            PAPER_DEFLECTION.0,
            PAPER_DEFLECTION.1
        ),
    );
    let fig = figure(
        out,
        "fig5",
        "Fig. 5: Example 1 mid-span deflection at constant speed, two bearing stiffnesses",
        &chart,
    )?;
    let t = table(
        out,
        Table {
            id: "fig5_table".into(),
            caption: "Example 1, smooth road, constant speed: R_sm, R_dm and I".into(),
            header: vec![
                "bearing k (N/m)".into(),
                "speed (m/s)".into(),
                "ω1 (rad/s)".into(),
                "R_sm (mm)".into(),
                "R_dm (mm)".into(),
                "I".into(),
            ],
            rows,
        },
    )?;
    Ok(Section {
        heading: "Fig. 5 — Example 1, elastomeric bearings".into(),
        paragraphs: vec![format!(
            "Smooth road, the 5-DOF truck at constant speed. The soft bearings (1e8 N/m) lower ω1 from {w_stiff:.2} to {w_soft:.2} rad/s. The paper compares with Chen et al. (2002) but gives no bearing stiffness; 1e9 N/m is the model notes' default and 1e8 N/m the soft case. <b>Deflections:</b> our maximum dynamic deflections are {lo:.2}–{hi:.2} mm, {:.1}–{:.1}× the paper's printed 1.53–1.73 mm for Example 1; its static W·L³/48EI for its own bridge and truck is about 15.4 mm (model notes §7), so we compare impact factors. The paper's printed deflections against ours (criterion: mid-ranges within 25 %): <b>{}</b>.",
            lo / PAPER_DEFLECTION.1,
            hi / PAPER_DEFLECTION.0,
            deflection_verdict.word()
        )],
        figures: vec![fig],
        tables: vec![t],
    })
}

/// Figs. 6 and 7: stationary against non-stationary, Example 1 accelerating.
fn fig67_section(out: &mut OutputDir, study: &mut Study) -> Result<(Section, ()), CliError> {
    let mut figures = Vec::new();
    let mut rows = Vec::new();
    // Largest |Monte Carlo − exact| of the mean and of the std (mm), and the largest exact std.
    let (mut dev_mean, mut dev_std, mut peak_std) = (0.0f64, 0.0f64, 0.0f64);
    let mut values = Vec::new();
    for (id, caption, a, class, paper) in [
        ("fig6a", "Fig. 6(a): Example 1, 10 m/s at 4 m/s², Average road", 4.0, "average", [0.127, 0.212]),
        ("fig6b", "Fig. 6(b): Example 1, 10 m/s at 4 m/s², Poor road", 4.0, "poor", [0.213, 0.323]),
        (
            "fig7",
            "Fig. 7: Example 1, 10 m/s at 6 m/s², Average road (paper values from Table 3)",
            6.0,
            "average",
            [0.195, 0.246],
        ),
    ] {
        let mut cells = Vec::new();
        for input in ["stationary", "nonstationary"] {
            cells.push(study.cell(
                "example1",
                ov(&[
                    ("motion.initial_speed", f(10.0)),
                    ("motion.acceleration", f(a)),
                    ("road.class", s(class)),
                    ("road.input", s(input)),
                ]),
            )?);
        }
        let mut chart = deflection_chart(caption, &[("stationary", &cells[0]), ("non-stationary", &cells[1])], 0);
        // The exact covariance envelope beside the Monte Carlo one (mean ± std).
        for (k, (label, cell)) in [("stationary", &cells[0]), ("non-stationary", &cells[1])].iter().enumerate() {
            let cov = covariance_of(cell)?;
            let (m, sd) = (mm(&cov.mean_deflection[0]), mm(&cov.std_deflection[0]));
            let (mc_m, mc_sd) = (mm(&cell.mc.envelope_mean[0]), mm(&cell.mc.envelope_std[0]));
            for (j, &x) in cell.mc.front_position.iter().enumerate() {
                let exact_m = interpolate(&cov.front_position, &m, x);
                let exact_sd = interpolate(&cov.front_position, &sd, x);
                if let (Some(em), Some(es)) = (exact_m, exact_sd) {
                    dev_mean = dev_mean.max((mc_m[j] - em).abs());
                    dev_std = dev_std.max((mc_sd[j] - es).abs());
                    peak_std = peak_std.max(es);
                }
            }
            for (sign, which) in [(1.0, "+"), (-1.0, "−")] {
                chart.series.push(Series {
                    label: if sign > 0.0 { format!("{label}: exact covariance mean ± std") } else { String::new() },
                    x: cov.front_position.clone(),
                    y: m.iter().zip(&sd).map(|(a, b)| a + sign * b).collect(),
                    style: LineStyle::Dotted,
                    color: Some(k),
                });
                let _ = which;
            }
        }
        figures.push(figure(out, id, caption, &chart)?);
        let (st, non) = (&cells[0].mc.probes[0].impact_factor, &cells[1].mc.probes[0].impact_factor);
        for (label, stats, p) in [("stationary", st, paper[0]), ("non-stationary", non, paper[1])] {
            let v = verdict::value(stats, p);
            values.push(v);
            study.find(
                v,
                format!(
                    "{id}, {label}: the paper's I = {p:.3} against our single samples' p05–p95 {:.3}–{:.3}",
                    stats.p05, stats.p95
                ),
            );
        }
        rows.push(vec![
            id.to_string(),
            format!("{a}"),
            class.to_string(),
            ci(st),
            format!("{:.3}", paper[0]),
            verdict::value_cell(st, paper[0]),
            ci(non),
            format!("{:.3}", paper[1]),
            verdict::value_cell(non, paper[1]),
            format!("{:.3}", cells[0].first.probes[0].impact_factor),
            format!("{:.3}", cells[1].first.probes[0].impact_factor),
        ]);
    }
    let std_error = 1.0 / (2.0 * study.samples as f64).sqrt();
    let t = table(
        out,
        Table {
            id: "fig67_table".into(),
            caption: "Impact factors of Figs. 6–7: Monte Carlo mean ± 95 % half-width and the single sample drawn"
                .into(),
            header: vec![
                "figure".into(),
                "a (m/s²)".into(),
                "road".into(),
                "stationary I".into(),
                "paper".into(),
                "paper inside p05–p95?".into(),
                "non-stationary I".into(),
                "paper".into(),
                "paper inside p05–p95?".into(),
                "stationary, sample 0".into(),
                "non-stationary, sample 0".into(),
            ],
            rows,
        },
    )?;
    Ok((
        Section {
            heading: "Figs. 6 and 7 — stationary against non-stationary inputs".into(),
            paragraphs: vec![
                "The paper's Fig. 6 reports I = 0.127 (stationary) and 0.212 (non-stationary) on the Average road and 0.213 and 0.323 on the Poor road, from one realization each. The solid lines are one sample of each model; the shaded bands are the Monte Carlo mean ± one standard deviation over the samples, pointwise in time; the dotted lines are the same mean ± std computed exactly, without sampling, by propagating the covariance of the coupled system and its input filters (docs/covariance.md).".into(),
                format!(
                    "<b>Monte Carlo against exact, measured:</b> over the six curves the largest deviation of the Monte Carlo mean from the exact mean is {dev_mean:.3} mm and of the Monte Carlo std from the exact std {dev_std:.3} mm, that is {:.1} % and {:.1} % of the largest exact std ({peak_std:.2} mm). A std estimated from {} samples has a relative standard error of about 1/√(2n) = {:.1} %.",
                    100.0 * dev_mean / peak_std,
                    100.0 * dev_std / peak_std,
                    study.samples,
                    100.0 * std_error
                ),
                format!(
                    "<b>The paper's values:</b> {} of {} lie inside the p05–p95 of our single samples (table below).",
                    verdict::count(&values, Verdict::Matches),
                    values.len()
                ),
            ],
            figures,
            tables: vec![t],
        },
        (),
    ))
}

/// One cell of Tables 2–4: (class index, v0, a, stationary, non-stationary), with the
/// paper's (stationary, non-stationary) values.
struct TableCell {
    class: usize,
    v0: f64,
    a: f64,
    ours: [SummaryStats; 2],
    paper: [f64; 2],
}

/// A trend of Tables 2–4 or 5 for the two time-domain models: the table row, and the
/// findings it records.
///
/// `levels` names the levels of the other parameters and lists each level's cells; the
/// last column gives the sign of the slope within each level (+ or − when its interval
/// excludes 0, 0 when not): ours, then the paper's.
#[allow(clippy::too_many_arguments)]
fn trend_row(
    study: &mut Study,
    what: &str,
    road: &str,
    unit: &str,
    x: &[f64],
    ours: [Vec<&SummaryStats>; 2],
    paper: [Vec<f64>; 2],
    levels: (&str, &[(String, Vec<usize>)]),
) -> Vec<Vec<String>> {
    let mut rows = Vec::new();
    for (m, model) in ["stationary", "non-stationary"].iter().enumerate() {
        let slope = verdict::slope_of(x, &ours[m]);
        let p = verdict::paper_slope(x, &paper[m]);
        let v = verdict::trend(&slope, p);
        study.find(v, format!("{what}, {road}, {model}: slope {} {unit} (paper {p:+.3})", slope.show()));
        let (mut signs, mut paper_signs) = (String::new(), String::new());
        for (_, cells) in levels.1 {
            let xs: Vec<f64> = cells.iter().map(|&i| x[i]).collect();
            let st: Vec<&SummaryStats> = cells.iter().map(|&i| ours[m][i]).collect();
            signs.push(match verdict::slope_of(&xs, &st).significant_sign() {
                Some(s) if s > 0.0 => '+',
                Some(_) => '−',
                None => '0',
            });
            let ps = verdict::paper_slope(&xs, &cells.iter().map(|&i| paper[m][i]).collect::<Vec<_>>());
            paper_signs.push(if ps > 0.0 {
                '+'
            } else if ps < 0.0 {
                '−'
            } else {
                '0'
            });
        }
        rows.push(vec![
            format!("{what} ({unit})"),
            road.to_string(),
            model.to_string(),
            slope.show(),
            format!("{p:+.3}"),
            v.word().to_string(),
            format!("{}: {signs} (paper {paper_signs})", levels.0),
        ]);
    }
    rows
}

fn trend_header(first: &str) -> Vec<String> {
    vec![
        first.into(),
        "road".into(),
        "model".into(),
        "our slope [95 %]".into(),
        "paper".into(),
        "verdict".into(),
        "sign at each level (+, −; 0: not resolved)".into(),
    ]
}

/// The cells of `items` grouped by `key`, in order of first appearance.
fn levels_of<T>(items: &[T], key: &dyn Fn(&T) -> f64) -> Vec<(String, Vec<usize>)> {
    let mut out: Vec<(f64, Vec<usize>)> = Vec::new();
    for (i, item) in items.iter().enumerate() {
        let k = key(item);
        match out.iter_mut().find(|(v, _)| *v == k) {
            Some((_, list)) => list.push(i),
            None => out.push((k, vec![i])),
        }
    }
    out.into_iter().map(|(k, list)| (format!("{k}"), list)).collect()
}

/// Tables 2–4: 27 cells × 3 models with the paper's values beside them.
fn tables_2_4_section(out: &mut OutputDir, study: &mut Study) -> Result<(Section, Vec<[Cell; 2]>), CliError> {
    let mut tables = Vec::new();
    let mut table3 = Vec::new();
    let mut summary_rows = Vec::new();
    let mut lift = LiftOffTally::default();
    let mut all: Vec<TableCell> = Vec::new();
    for (class_index, (name, class, paper_stat, paper_non)) in PAPER_TABLES.into_iter().enumerate() {
        let mut rows = Vec::new();
        let mut outside = [Vec::new(), Vec::new()];
        for (vi, v0) in SPEEDS.iter().enumerate() {
            for (ai, a) in ACCELERATIONS.iter().enumerate() {
                let k = vi * 3 + ai;
                let base = [("motion.initial_speed", f(*v0)), ("motion.acceleration", f(*a)), ("road.class", s(class))];
                let run = |study: &mut Study, input: &str| {
                    let mut o = ov(&base);
                    o.push(("road.input".into(), s(input)));
                    study.cell("example1", o)
                };
                let stat = run(study, "stationary")?;
                let non = run(study, "nonstationary")?;
                let spat = run(study, "spatial")?;
                for c in [&stat, &non, &spat] {
                    lift.add(&c.mc, &format!("{class}, v0 = {v0} m/s, a = {a} m/s², {}", c.loaded.road.input));
                }
                let (ss, sn, sp) = (
                    &stat.mc.probes[0].impact_factor,
                    &non.mc.probes[0].impact_factor,
                    &spat.mc.probes[0].impact_factor,
                );
                for (m, (st, p)) in [(ss, paper_stat[k]), (sn, paper_non[k])].into_iter().enumerate() {
                    if verdict::value(st, p) != Verdict::Matches {
                        outside[m].push(format!("{v0}/{a}"));
                    }
                }
                all.push(TableCell {
                    class: class_index,
                    v0: *v0,
                    a: *a,
                    ours: [*ss, *sn],
                    paper: [paper_stat[k], paper_non[k]],
                });
                let mut row = vec![format!("{v0}"), format!("{a}")];
                row.extend(against_paper(ss, paper_stat[k]));
                row.extend(against_paper(sn, paper_non[k]));
                row.push(ci(sp));
                rows.push(row);
                if class == "average" {
                    table3.push([stat, non]);
                }
            }
        }
        for (m, model) in ["stationary", "non-stationary"].iter().enumerate() {
            let v = if outside[m].is_empty() { Verdict::Matches } else { Verdict::Fails };
            let list = if outside[m].is_empty() {
                String::new()
            } else {
                format!("; outside at v0/a = {}", outside[m].join(", "))
            };
            study.find(v, format!("{name} {model} values: {} of 9 inside our p05–p95{list}", 9 - outside[m].len()));
        }
        summary_rows.push(vec![
            name.to_string(),
            class.to_string(),
            format!("{}/9", 9 - outside[0].len()),
            format!("{}/9", 9 - outside[1].len()),
        ]);
        tables.push(table(
            out,
            Table {
                id: name.to_lowercase().replace(' ', ""),
                caption: format!("{name}: impact factor at mid-span, Example 1, {class} road (ISO convention), Monte Carlo mean ± 95 % half-width, {} samples per cell; the paper's single-realization value, and whether it lies inside the p05–p95 of our single samples (shown in brackets)", study.samples),
                header: vec![
                    "v0 (m/s)".into(),
                    "a (m/s²)".into(),
                    "stationary".into(),
                    "paper stationary".into(),
                    "paper inside p05–p95?".into(),
                    "non-stationary".into(),
                    "paper non-stationary".into(),
                    "paper inside p05–p95?".into(),
                    "spatial (exact)".into(),
                ],
                rows,
            },
        )?);
    }
    tables.push(table(
        out,
        Table {
            id: "tables24_agreement".into(),
            caption: "How many of the paper's values lie inside the p05–p95 of our single samples".into(),
            header: vec!["table".into(), "road".into(), "stationary".into(), "non-stationary".into()],
            rows: summary_rows,
        },
    )?);

    // Trends: the grid is balanced, so the pooled slope against one parameter is the
    // average of the slopes at each level of the others.
    let mut trend_rows = Vec::new();
    fn pick<'a>(
        cells: &[&'a TableCell],
        x: &dyn Fn(&TableCell) -> f64,
    ) -> (Vec<f64>, [Vec<&'a SummaryStats>; 2], [Vec<f64>; 2]) {
        let xs: Vec<f64> = cells.iter().map(|c| x(c)).collect();
        let ours = [cells.iter().map(|c| &c.ours[0]).collect(), cells.iter().map(|c| &c.ours[1]).collect()];
        let paper = [cells.iter().map(|c| c.paper[0]).collect(), cells.iter().map(|c| c.paper[1]).collect()];
        (xs, ours, paper)
    }
    for (ci_, (name, class, ..)) in PAPER_TABLES.iter().enumerate() {
        let cells: Vec<&TableCell> = all.iter().filter(|c| c.class == ci_).collect();
        let road = format!("{name} ({class})");
        let by_v0 = levels_of(&cells, &|c| c.v0);
        let by_a = levels_of(&cells, &|c| c.a);
        let (x, o, p) = pick(&cells, &|c| c.a);
        trend_rows.extend(trend_row(study, "I against a", &road, "per m/s²", &x, o, p, ("at v0 = 5, 10, 15", &by_v0)));
        let (x, o, p) = pick(&cells, &|c| c.v0);
        trend_rows.extend(trend_row(study, "I against v0", &road, "per m/s", &x, o, p, ("at a = 2, 4, 6", &by_a)));
    }
    let cells: Vec<&TableCell> = all.iter().collect();
    let by_cell = levels_of(&cells, &|c| c.v0 * 100.0 + c.a);
    let (x, o, p) = pick(&cells, &|c| c.class as f64);
    trend_rows.extend(trend_row(
        study,
        "I against road class",
        "Tables 2–4",
        "per class",
        &x,
        o,
        p,
        ("at the 9 (v0, a)", &by_cell),
    ));
    tables.push(table(
        out,
        Table {
            id: "tables24_trends".into(),
            caption: "Trends of Tables 2–4: least-squares slope of the cell means against a (m/s²), v0 (m/s) or the road class (Good = 0, Average = 1, Poor = 2), pooled over the other parameters, with its 95 % interval from the cells' SEs; the same slope through the paper's values; \"matches\" when our interval excludes 0 with the paper's sign".into(),
            header: trend_header("trend"),
            rows: trend_rows,
        },
    )?);

    // Non-stationary − stationary, cell by cell, beside the paper's difference.
    let mut contrast_rows = Vec::new();
    for v0 in SPEEDS {
        for a in ACCELERATIONS {
            let mut row = vec![format!("{v0}"), format!("{a}")];
            for class in 0..PAPER_TABLES.len() {
                if let Some(c) = all.iter().find(|c| c.class == class && c.v0 == v0 && c.a == a) {
                    let (d, se) = verdict::difference(&c.ours[1], &c.ours[0]);
                    row.push(format!("{d:+.3} ± {:.3}", 1.96 * se));
                    row.push(format!("{:+.3}", c.paper[1] - c.paper[0]));
                }
            }
            contrast_rows.push(row);
        }
    }
    let mut contrast_header = vec!["v0 (m/s)".to_string(), "a (m/s²)".to_string()];
    for (name, class, ..) in PAPER_TABLES {
        contrast_header.push(format!("{name} ({class}): ours (95 %)"));
        contrast_header.push("paper".into());
    }
    tables.push(table(
        out,
        Table {
            id: "tables24_contrast".into(),
            caption: "Non-stationary − stationary mean impact factor in each cell of Tables 2–4 (± 95 % half-width, the two estimates treated as independent), beside the paper's difference".into(),
            header: contrast_header,
            rows: contrast_rows,
        },
    )?);

    // Non-stationary above stationary, cell by cell.
    let paper_above = all.iter().filter(|c| c.paper[1] > c.paper[0]).count();
    let (mut above, mut below) = (0, 0);
    for c in &all {
        let (d, se) = verdict::difference(&c.ours[1], &c.ours[0]);
        if d > 1.96 * se {
            above += 1;
        } else if d < -1.96 * se {
            below += 1;
        }
    }
    // Against the paper's ordering: any cell significantly the other way fails it.
    let v = if below > 0 {
        Verdict::Fails
    } else if above == paper_above {
        Verdict::Matches
    } else {
        Verdict::Unresolved
    };
    let contrast = format!(
        "non-stationary above stationary: the paper in {paper_above} of {n} cells, ours significantly above in {above}, significantly below in {below}, not resolved in {}",
        all.len() - above - below,
        n = all.len()
    );
    study.find(v, format!("Tables 2–4, {contrast}"));

    // The spread of single realizations on the Poor road.
    let mut half: Vec<f64> =
        all.iter().filter(|c| c.class == 2).flat_map(|c| c.ours.iter().map(|s| (s.p95 - s.p05) / 2.0)).collect();
    half.sort_by(f64::total_cmp);
    let median_half = half.get(half.len() / 2).copied().unwrap_or(f64::NAN);
    let count_trends =
        |v: Verdict| study.findings.iter().filter(|f| f.text.starts_with("I against") && f.verdict == v).count();
    let trend_counts =
        (count_trends(Verdict::Matches), count_trends(Verdict::Fails), count_trends(Verdict::Unresolved));
    let fails: Vec<String> = study
        .findings
        .iter()
        .filter(|f| f.text.starts_with("I against") && f.verdict == Verdict::Fails)
        .map(|f| f.text.clone())
        .collect();
    Ok((
        Section {
            heading: "Tables 2–4 — Example 1, acceleration".into(),
            paragraphs: vec![
                "Initial speeds 5, 10 and 15 m/s; accelerations 2, 4 and 6 m/s²; Good, Average and Poor roads (ISO A, B, C). Each cell is a Monte Carlo mean with its 95 % confidence interval, for the three input models; the paper's single-realization values sit beside ours, with whether they lie inside the p05–p95 of our single samples. The measured non-stationary − stationary differences are in a table of their own, after the trends.".into(),
                "The spatial model is exact; the non-stationary model has the same front-wheel law (model notes §6) and differs only through the rear wheel's Padé delay. The stationary model freezes the input filter at v0: for an accelerating vehicle it sees the road as if the vehicle kept its initial speed.".into(),
                format!(
                    "<b>Single realizations scatter widely:</b> on the Poor road the median half-width of our p05–p95 is ±{median_half:.3} in the impact factor, so a single realization, like each of the paper's values, locates the mean only to about that."
                ),
                format!(
                    "<b>Trends, computed</b> (last table of this section): of {} trends, {} match the paper's sign, {} have the opposite sign, {} are not resolved at {} samples.{} <b>Stationary against non-stationary:</b> {contrast}.",
                    trend_counts.0 + trend_counts.1 + trend_counts.2,
                    trend_counts.0,
                    trend_counts.1,
                    trend_counts.2,
                    study.samples,
                    if fails.is_empty() { String::new() } else { format!(" Opposite: {}.", fails.join("; ")) }
                ),
                lift.sentence(),
            ],
            figures: Vec::new(),
            tables,
        },
        table3,
    ))
}

/// The scaling question: Table 3 under both conventions.
fn scaling_section(out: &mut OutputDir, study: &mut Study, iso: &[[Cell; 2]]) -> Result<Section, CliError> {
    let mut rows = Vec::new();
    let mut k = 0;
    let iso_rms = iso.first().and_then(|c| c[0].loaded.road.rms).unwrap_or(f64::NAN);
    let mut paper_rms = f64::NAN;
    let mut grid: Vec<(f64, f64, [SummaryStats; 2], [SummaryStats; 2])> = Vec::new();
    for v0 in SPEEDS {
        for a in ACCELERATIONS {
            let mut paper = Vec::new();
            for input in ["stationary", "nonstationary"] {
                let cell = study.cell(
                    "example1",
                    ov(&[
                        ("motion.initial_speed", f(v0)),
                        ("motion.acceleration", f(a)),
                        ("road.class", s("average")),
                        ("road.input", s(input)),
                        ("road.convention", s("paper")),
                    ]),
                )?;
                paper_rms = cell.loaded.road.rms.unwrap_or(f64::NAN);
                paper.push(cell);
            }
            let (pt_stat, pt_non) = (PAPER_TABLES[1].2[k], PAPER_TABLES[1].3[k]);
            grid.push((
                v0,
                a,
                [iso[k][0].mc.probes[0].impact_factor, iso[k][1].mc.probes[0].impact_factor],
                [paper[0].mc.probes[0].impact_factor, paper[1].mc.probes[0].impact_factor],
            ));
            rows.push(vec![
                format!("{v0}"),
                format!("{a}"),
                ci(&iso[k][0].mc.probes[0].impact_factor),
                ci(&paper[0].mc.probes[0].impact_factor),
                format!("{pt_stat:.3}"),
                ci(&iso[k][1].mc.probes[0].impact_factor),
                ci(&paper[1].mc.probes[0].impact_factor),
                format!("{pt_non:.3}"),
            ]);
            k += 1;
        }
    }
    let t = table(
        out,
        Table {
            id: "scaling_table3".into(),
            caption: "Table 3 (Average road) under the ISO 8608 and the paper's roughness scaling".into(),
            header: vec![
                "v0 (m/s)".into(),
                "a (m/s²)".into(),
                "stationary, ISO".into(),
                "stationary, paper scaling".into(),
                "paper stationary".into(),
                "non-stationary, ISO".into(),
                "non-stationary, paper scaling".into(),
                "paper non-stationary".into(),
            ],
            rows,
        },
    )?;
    // Measured: how the scaling moves the means, and whether the trends keep their sign.
    let mut ratios = [Vec::new(), Vec::new()];
    for (_, _, iso_st, paper_st) in &grid {
        for m in 0..2 {
            ratios[m].push(paper_st[m].mean / iso_st[m].mean);
        }
    }
    let range = |v: &[f64]| v.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &x| (l.min(x), h.max(x)));
    let mut kept = Vec::new();
    for (m, model) in ["stationary", "non-stationary"].iter().enumerate() {
        for (name, x) in [("a", 1usize), ("v0", 0)] {
            let xs: Vec<f64> = grid.iter().map(|g| if x == 1 { g.1 } else { g.0 }).collect();
            let iso_slope = verdict::slope_of(&xs, &grid.iter().map(|g| &g.2[m]).collect::<Vec<_>>());
            let paper_slope = verdict::slope_of(&xs, &grid.iter().map(|g| &g.3[m]).collect::<Vec<_>>());
            let same = match (iso_slope.significant_sign(), paper_slope.significant_sign()) {
                (Some(a), Some(b)) if a == b => "same sign",
                (Some(_), Some(_)) => "opposite sign",
                _ => "sign not resolved",
            };
            kept.push(format!(
                "{model} against {name}: ISO {}, paper scaling {} ({same})",
                iso_slope.show(),
                paper_slope.show()
            ));
        }
    }
    let (s_lo, s_hi) = range(&ratios[0]);
    let (n_lo, n_hi) = range(&ratios[1]);
    let scaling_effect = format!(
        "<b>What the factor does, measured on Table 3:</b> under the paper's scaling the mean impact factors are {s_lo:.2}–{s_hi:.2}× their ISO values (stationary) and {n_lo:.2}–{n_hi:.2}× (non-stationary). The slopes of Table 3 under both scalings: {}. The absolute values — and the size of the stationary/non-stationary contrast — are those of a smoother road than the class named.",
        kept.join("; ")
    );
    let variance_ratio = (paper_rms / iso_rms).powi(2);
    study.find(
        if (0.9..=1.1).contains(&variance_ratio) { Verdict::Matches } else { Verdict::Fails },
        format!(
            "roughness scaling: the paper's Eqs. 15 and 20 give {variance_ratio:.3}× the ISO 8608 variance of the class it names (criterion: within 10 %)"
        ),
    );
    Ok(Section {
        heading: "The scaling question — ISO 8608 against the paper's convention".into(),
        paragraphs: vec![
            format!(
                "The paper writes the filter gain as n<sub>0</sub>·√G<sub>d</sub> with n<sub>0</sub> = 1/(2π) (its Eqs. 15 and 20). For the same class this gives {:.3}× the ISO 8608 variance: an Average road has RMS {:.2} mm under ISO but {:.2} mm under the paper's scaling ({:.2}× the RMS).",
                (paper_rms / iso_rms).powi(2),
                iso_rms * 1e3,
                paper_rms * 1e3,
                paper_rms / iso_rms
            ),
            scaling_effect,
            "Our default is ISO; `convention = \"paper\"` reproduces the paper's scaling.".into(),
        ],
        figures: Vec::new(),
        tables: vec![t],
    })
}

/// Beyond the paper: how much the paper's Padé rear wheel (Eq. 24) moves the impact
/// factor, against the exact delay (`road.trailing = "exact"`) and the spatial road.
fn rear_wheel_section(out: &mut OutputDir, study: &mut Study) -> Result<Section, CliError> {
    let mut rows = Vec::new();
    let mut biases = Vec::new();
    for v0 in SPEEDS {
        for a in [0.0, 4.0] {
            let base = [("motion.initial_speed", f(v0)), ("motion.acceleration", f(a)), ("road.class", s("average"))];
            let run = |study: &mut Study, extra: &[(&str, toml::Value)]| {
                let mut pairs = base.to_vec();
                pairs.extend_from_slice(extra);
                study.cell("example1", ov(&pairs))
            };
            let spatial = run(study, &[("road.input", s("spatial"))])?;
            let mut time_domain = Vec::new();
            for input in ["nonstationary", "stationary"] {
                for trailing in ["pade", "exact"] {
                    time_domain.push(run(study, &[("road.input", s(input)), ("road.trailing", s(trailing))])?);
                }
            }
            let stat = |c: &Cell| c.mc.probes[0].impact_factor;
            let (pade, exact, exact_road) = (stat(&time_domain[0]), stat(&time_domain[1]), stat(&spatial));
            let difference = |x: &SummaryStats, y: &SummaryStats| {
                let d = x.mean - y.mean;
                (d, d / x.sem.hypot(y.sem))
            };
            let (bias, bias_z) = difference(&pade, &exact);
            let (gap, gap_z) = difference(&exact_road, &exact);
            biases.push((bias / exact.mean, bias_z, gap_z));
            rows.push(vec![
                format!("{v0}"),
                format!("{a}"),
                ci(&exact_road),
                ci(&pade),
                ci(&exact),
                ci(&stat(&time_domain[2])),
                ci(&stat(&time_domain[3])),
                format!("{bias:+.3} ({bias_z:+.1} SE)"),
                format!("{gap:+.3} ({gap_z:+.1} SE)"),
            ]);
        }
    }
    let t = table(
        out,
        Table {
            id: "rear_wheel".into(),
            caption: "Example 1, truck, Average road (ISO): mid-span impact factor with the paper's Padé rear wheel \
                      and with the exact delay"
                .into(),
            header: vec![
                "v0 (m/s)".into(),
                "a (m/s²)".into(),
                "spatial".into(),
                "non-stationary, Padé (paper)".into(),
                "non-stationary, exact delay".into(),
                "stationary, Padé (paper)".into(),
                "stationary, exact delay".into(),
                "Padé − exact, non-stationary".into(),
                "spatial − exact, non-stationary".into(),
            ],
            rows,
        },
    )?;
    let fold = |pick: &dyn Fn(&(f64, f64, f64)) -> f64| {
        biases.iter().map(pick).fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), b| (l.min(b), h.max(b)))
    };
    let (lo, hi) = fold(&|b| b.0);
    let (z_lo, z_hi) = fold(&|b| b.1);
    let gap_worst = biases.iter().map(|b| b.2.abs()).fold(0.0, f64::max);
    Ok(Section {
        heading: "Beyond the paper — the rear wheel's Padé delay against the exact delay".into(),
        paragraphs: vec![
            "The paper gives the truck's rear wheel the front wheel's input through a first-order Padé approximation of the delay τ = l/v (its Eq. 24). The three input models share one PSD per wheel, but a two-axle vehicle also feels the cross-correlation of its two wheel inputs, which the Padé delay gets wrong: its correlation with the exact delay is 0.92 at the truck's 4.2 m wheelbase (docs/road.md §3). With <code>road.trailing = \"exact\"</code> each trailing wheel sees the road the front wheel saw at the same point, as on the spatial road.".into(),
            format!("<b>Measured here:</b> the Padé delay moves the non-stationary mean impact factor by {:+.1} % to {:+.1} % of its exact-delay value ({z_lo:+.1} to {z_hi:+.1} combined SE){}. The non-stationary model with the exact delay and the spatial road differ by at most {gap_worst:.1} combined SE. Longer runs settle both questions (docs/monte-carlo.md §4: 10 000 samples per model on the Poor road at a constant 10 m/s put the Padé model +0.030 (+15 SE) above the spatial road, while the exact delay is within 1 SE of it, at constant speed and while accelerating at 4 m/s²). Intervals are 95 % (mean ± 1.96 SE); the SE columns treat the two estimates as independent, although every cell uses the same seed.", 100.0 * lo, 100.0 * hi, if lo < 0.0 && hi > 0.0 { ", in both directions: its sign depends on the case" } else { "" }),
        ],
        figures: Vec::new(),
        tables: vec![t],
    })
}

/// Figs. 9 and 10: Example 2.
fn example2_section(out: &mut OutputDir, study: &mut Study) -> Result<Section, CliError> {
    let mut cells = Vec::new();
    for input in ["stationary", "nonstationary"] {
        cells.push(study.cell("example2", ov(&[("road.input", s(input))]))?);
    }
    let fig9a = figure(
        out,
        "fig9a",
        "Fig. 9(a): Example 2, deflection at mid first span (x = 10 m), 10 m/s at 4 m/s², Poor road",
        &deflection_chart(
            "Fig. 9(a): Example 2, mid first span (x = 10 m)",
            &[("stationary", &cells[0]), ("non-stationary", &cells[1])],
            0,
        ),
    )?;
    let fig9b = figure(
        out,
        "fig9b",
        "Fig. 9(b): Example 2, deflection at mid central span (x = 30 m)",
        &deflection_chart(
            "Fig. 9(b): Example 2, mid central span (x = 30 m)",
            &[("stationary", &cells[0]), ("non-stationary", &cells[1])],
            1,
        ),
    )?;
    let speeds = [2.5, 5.0, 7.5, 10.0, 12.5, 15.0, 17.5, 20.0];
    let mut chart = Chart::new(
        "Fig. 10: Example 2, central span, a = 4 m/s², Poor",
        "initial speed (m/s)",
        "impact factor I at x = 30 m",
    );
    let mut rows = Vec::new();
    let mut series = Vec::new();
    for (k, input) in ["stationary", "nonstationary", "spatial"].iter().enumerate() {
        let mut means = Vec::new();
        let mut lo = Vec::new();
        let mut hi = Vec::new();
        for (i, v) in speeds.iter().enumerate() {
            let c = study.cell("example2", ov(&[("road.input", s(input)), ("motion.initial_speed", f(*v))]))?;
            let st = c.mc.probes[1].impact_factor;
            means.push(st.mean);
            lo.push(st.mean - 1.96 * st.sem);
            hi.push(st.mean + 1.96 * st.sem);
            if k == 0 {
                rows.push(vec![format!("{v}"), ci(&st)]);
            } else {
                rows[i].push(ci(&st));
            }
        }
        chart.bands.push(Band {
            label: format!("{input}: 95 % CI"),
            x: speeds.to_vec(),
            lower: lo,
            upper: hi,
            color: Some(k),
        });
        series.push(Series {
            label: format!("{input}: Monte Carlo mean"),
            x: speeds.to_vec(),
            y: means,
            style: LineStyle::Solid,
            color: Some(k),
        });
    }
    chart.series = series;
    let fig10 = figure(out, "fig10", "Fig. 10: Example 2, impact factor of the central span against speed", &chart)?;
    let t = table(
        out,
        Table {
            id: "fig10_table".into(),
            caption: "Fig. 10 data: impact factor at mid central span, mean ± 95 % half-width".into(),
            header: vec!["v0 (m/s)".into(), "stationary".into(), "non-stationary".into(), "spatial".into()],
            rows,
        },
    )?;
    let omega = cells[0].loaded.model.bridge.angular_frequencies();
    let worst = omega.iter().zip(PAPER_EXAMPLE2_OMEGA).map(|(w, p)| ((w - p) / p).abs()).fold(0.0, f64::max);
    let shown = omega.iter().map(|w| format!("{w:.2}")).collect::<Vec<_>>().join(", ");
    // The paper prints one decimal: within 0.5 % is agreement to its precision.
    let v = if worst <= 0.005 { Verdict::Matches } else { Verdict::Fails };
    study.find(
        v,
        format!(
            "Example 2 frequencies: ours {shown} rad/s against the paper's 38.9, 47.6, 75.3, 152.1 (largest difference {:.2} %, criterion 0.5 %)",
            100.0 * worst
        ),
    );
    // The paper's single-realization maximum deflections of the first span (x = 10 m).
    let mut said = Vec::new();
    for (cell, label, paper) in [(&cells[0], "stationary", 0.96), (&cells[1], "non-stationary", 1.25)] {
        let st = &cell.mc.probes[0].max_dynamic_deflection;
        let (lo, hi) = (st.p05 * 1e3, st.p95 * 1e3);
        let v = if lo <= paper && paper <= hi { Verdict::Matches } else { Verdict::Fails };
        study.find(
            v,
            format!(
                "Fig. 9(a), {label}, maximum deflection at x = 10 m: the paper's {paper:.2} mm against our p05–p95 {lo:.2}–{hi:.2} mm"
            ),
        );
        said.push(format!(
            "{label}: the paper's {paper:.2} mm against our p05–p95 {lo:.2}–{hi:.2} mm, <b>{}</b>",
            v.word()
        ));
    }
    let deflection_text = format!(
        "The paper reports maximum deflections at mid first span of 0.96 mm (stationary) and 1.25 mm (non-stationary) from one realization each; {}.",
        said.join("; ")
    );
    Ok(Section {
        heading: "Figs. 9 and 10 — Example 2, three-span stepped beam".into(),
        paragraphs: vec![
            format!(
                "Three 20 m spans, EI = 1.96e9 N·m² (side) and 3.92e9 (centre), ρA = 1000 kg/m, 4 modes: ω = [{shown}] rad/s against the paper's 38.9, 47.6, 75.3, 152.1: largest difference {:.2} % (criterion 0.5 %, the paper's precision): <b>{}</b>. ",
                100.0 * worst,
                v.word()
            ),
            deflection_text,
        ],
        figures: vec![fig9a, fig9b, fig10],
        tables: vec![t],
    })
}

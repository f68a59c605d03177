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
}

impl Study {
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

fn ci(st: &SummaryStats) -> String {
    format!("{:.3} [{:.3}, {:.3}]", st.mean, st.mean - 1.96 * st.sem, st.mean + 1.96 * st.sem)
}

/// Our interval, the paper's value, and whether it falls inside: three table cells.
fn against_paper(st: &SummaryStats, paper: f64) -> [String; 3] {
    [ci(st), format!("{paper:.3}"), inside(st, paper).to_string()]
}

fn inside(st: &SummaryStats, value: f64) -> &'static str {
    if (value - st.mean).abs() <= 1.96 * st.sem { "yes" } else { "no" }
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
    for (id, caption, model, initial, motion, duration) in cases {
        let sch = wheel_schedule(motion, duration, 0.005);
        let mut road = RandomRoad::new(spectrum, model, 7);
        road.initial = initial;
        let points = sch.point_count();
        let (mut e, mut r) = (vec![0.0; points * 2], vec![0.0; points * 2]);
        vbi::road::WheelInputGenerator::generate(&road, &sch, 0, &mut e, &mut r);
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
    }
    Ok(Section {
        heading: "Figs. 2 and 3 — wheel inputs over time".into(),
        paragraphs: vec![
            "Road class Average (ISO B, G<sub>d</sub>(n<sub>0</sub>) = 64·10⁻⁶ m³), ISO convention, shaped spectrum with n<sub>c</sub> = 0.011 cycles/m. The shaded bands are the exact ±σ(t) of each model, propagated step by step with the same exact discretization the samples use.".into(),
            "<b>What matches the paper:</b> under the stationary model the envelope is constant (Fig. 3); under the non-stationary model it starts from the paper's zero initial state and freezes when the vehicle stops. <b>What does not:</b> the paper reads Fig. 2(c, d) as an amplitude that shrinks with speed. In distance travelled, the front-wheel variance obeys dV/ds = −4π n<sub>c</sub> V + b² whatever the speed (model notes §6): the variance depends on how far the wheel has gone, not on how fast. What changes with speed is how quickly the input varies in time. The front-wheel model is therefore exactly the spatial road sampled at s(t); only the rear wheel's first-order Padé delay differs.".into(),
        ],
        figures,
        tables: Vec::new(),
    })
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
    let bar = progress::bar(290, quiet, "reproduce");
    let mut study = Study { samples, bar, cells_run: 0, sample_steps: 0.0 };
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
    sections.push(example3_section(&mut out, &mut study)?);
    study.bar.finish_and_clear();
    let elapsed = started.elapsed().as_secs_f64();
    sections.insert(0, overview_section(&study, elapsed));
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

fn overview_section(study: &Study, elapsed: f64) -> Section {
    Section {
        heading: "What this report shows".into(),
        paragraphs: vec![
            "Each study below stands beside the paper's figure or table number. Every random result is a Monte Carlo mean over independent road samples, with a 95 % confidence interval (mean ± 1.96 standard errors); the paper's numbers are single, unstated realizations, so they are shown in the adjacent columns and tested for falling inside our interval.".into(),
            "<b>Three wheel-input models share one road PSD</b> (model notes §6): <i>stationary</i> (the paper's baseline: the speed in the input filter frozen at v<sub>0</sub>), <i>non-stationary</i> (the paper's covariance-equivalent Eq. 20 with the rear wheel through the Padé form of Eq. 24, with the corrected scaling), and <i>spatial</i> (our exact model: one road profile in space, sampled under every wheel).".into(),
            "<b>What matches the paper:</b> the stepped-beam frequencies (38.98, 47.63, 75.24, 152.10 rad/s against 38.9, 47.6, 75.3, 152.1); the trends of the impact factor with road class, speed and acceleration; the greater sensitivity to sharp braking. <b>What does not:</b> (1) absolute deflections: the paper's Example 1 deflections (1.53–1.73 mm) are about 10× smaller than its own bridge and truck imply (static W·L³/48EI ≈ 15.4 mm; model notes §7), so we compare impact factors, which are dimensionless; (2) the paper's roughness scaling (its Eqs. 15 and 20) gives 0.128× the ISO 8608 variance for the same class — its 'Poor' road is, in variance, between ISO A and B; (3) single realizations scatter by about ±0.2 in the impact factor on a class C road, so many of the paper's stationary/non-stationary differences are within that scatter. Example 3's geometry is a documented stand-in (the paper's Fig. 11 is not available), so its numbers are comparable in trend only.".into(),
            format!("Run time {elapsed:.1} s, {} Monte Carlo cells of {} samples, {:.2e} sample-steps in all.", study.cells_run, study.samples, study.sample_steps),
        ],
        figures: Vec::new(),
        tables: Vec::new(),
    }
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
        paragraphs: vec!["Smooth road, the 5-DOF truck at constant speed. The soft bearings (1e8 N/m) lower ω1 from 8.71 to 8.20 rad/s and raise the deflection. The paper compares with Chen et al. (2002) but gives no bearing stiffness; 1e9 N/m is the model notes' default and 1e8 N/m the soft case. Absolute deflections are about 10× the paper's printed ones (model notes §7).".into()],
        figures: vec![fig],
        tables: vec![t],
    })
}

/// Figs. 6 and 7: stationary against non-stationary, Example 1 accelerating.
fn fig67_section(out: &mut OutputDir, study: &mut Study) -> Result<(Section, ()), CliError> {
    let mut figures = Vec::new();
    let mut rows = Vec::new();
    for (id, caption, a, class) in [
        ("fig6a", "Fig. 6(a): Example 1, 10 m/s at 4 m/s², Average road", 4.0, "average"),
        ("fig6b", "Fig. 6(b): Example 1, 10 m/s at 4 m/s², Poor road", 4.0, "poor"),
        ("fig7", "Fig. 7: Example 1, 10 m/s at 6 m/s², Average road", 6.0, "average"),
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
        rows.push(vec![
            id.to_string(),
            format!("{a}"),
            class.to_string(),
            ci(&cells[0].mc.probes[0].impact_factor),
            ci(&cells[1].mc.probes[0].impact_factor),
            format!("{:.3}", cells[0].first.probes[0].impact_factor),
            format!("{:.3}", cells[1].first.probes[0].impact_factor),
        ]);
    }
    let t = table(
        out,
        Table {
            id: "fig67_table".into(),
            caption: "Impact factors of Figs. 6–7: Monte Carlo mean [95 % CI] and the single sample drawn".into(),
            header: vec![
                "figure".into(),
                "a (m/s²)".into(),
                "road".into(),
                "stationary I".into(),
                "non-stationary I".into(),
                "stationary, sample 0".into(),
                "non-stationary, sample 0".into(),
            ],
            rows,
        },
    )?;
    Ok((
        Section {
            heading: "Figs. 6 and 7 — stationary against non-stationary inputs".into(),
            paragraphs: vec!["The paper's Fig. 6 reports I = 0.127 (stationary) and 0.212 (non-stationary) on the Average road and 0.213 and 0.323 on the Poor road, from one realization each. The solid lines are one sample of each model; the shaded bands are the Monte Carlo mean ± one standard deviation over the samples, pointwise in time; the dotted lines are the same mean ± std computed exactly, without sampling, by propagating the covariance of the coupled system and its input filters (docs/covariance.md). The dotted lines lie on the band edges: the two methods agree.".into()],
            figures,
            tables: vec![t],
        },
        (),
    ))
}

/// Tables 2–4: 27 cells × 3 models with the paper's values beside them.
fn tables_2_4_section(out: &mut OutputDir, study: &mut Study) -> Result<(Section, Vec<[Cell; 2]>), CliError> {
    let mut tables = Vec::new();
    let mut table3 = Vec::new();
    let mut summary_rows = Vec::new();
    let mut lift = LiftOffTally::default();
    for (name, class, paper_stat, paper_non) in PAPER_TABLES {
        let mut rows = Vec::new();
        let (mut in_stat, mut in_non) = (0, 0);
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
                in_stat += usize::from(inside(ss, paper_stat[k]) == "yes");
                in_non += usize::from(inside(sn, paper_non[k]) == "yes");
                let mut row = vec![format!("{v0}"), format!("{a}")];
                row.extend(against_paper(ss, paper_stat[k]));
                row.extend(against_paper(sn, paper_non[k]));
                row.push(ci(sp));
                row.push(format!(
                    "{:+.3} ± {:.3}",
                    sn.mean - ss.mean,
                    1.96 * (sn.sem * sn.sem + ss.sem * ss.sem).sqrt()
                ));
                rows.push(row);
                if class == "average" {
                    table3.push([stat, non]);
                }
            }
        }
        summary_rows.push(vec![name.to_string(), class.to_string(), format!("{in_stat}/9"), format!("{in_non}/9")]);
        tables.push(table(
            out,
            Table {
                id: name.to_lowercase().replace(' ', ""),
                caption: format!("{name}: impact factor at mid-span, Example 1, {class} road (ISO convention), Monte Carlo mean [95 % CI], {} samples per cell", study.samples),
                header: vec![
                    "v0 (m/s)".into(),
                    "a (m/s²)".into(),
                    "stationary".into(),
                    "paper stationary".into(),
                    "paper inside CI?".into(),
                    "non-stationary".into(),
                    "paper non-stationary".into(),
                    "paper inside CI?".into(),
                    "spatial (exact)".into(),
                    "non-stat. − stat. (95 %)".into(),
                ],
                rows,
            },
        )?);
    }
    tables.push(table(
        out,
        Table {
            id: "tables24_agreement".into(),
            caption: "How many of the paper's values fall inside our 95 % intervals".into(),
            header: vec!["table".into(), "road".into(), "stationary".into(), "non-stationary".into()],
            rows: summary_rows,
        },
    )?);
    Ok((
        Section {
            heading: "Tables 2–4 — Example 1, acceleration".into(),
            paragraphs: vec![
                "Initial speeds 5, 10 and 15 m/s; accelerations 2, 4 and 6 m/s²; Good, Average and Poor roads (ISO A, B, C). Each cell is a Monte Carlo mean with its 95 % confidence interval, for the three input models; the paper's single-realization values sit beside ours, with whether they fall inside our interval. The last column is the measured non-stationary − stationary difference with its 95 % half-width.".into(),
                "The spatial model is exact; the non-stationary model has the same front-wheel law (model notes §6) and differs only through the rear wheel's Padé delay. The stationary model freezes the input filter at v0: for an accelerating vehicle it sees the road as if the vehicle kept its initial speed.".into(),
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
    Ok(Section {
        heading: "The scaling question — ISO 8608 against the paper's convention".into(),
        paragraphs: vec![
            format!("The paper writes the filter gain as n<sub>0</sub>·√G<sub>d</sub> with n<sub>0</sub> = 1/(2π) (its Eqs. 15 and 20). For the same class this gives 0.128× the ISO 8608 variance: an Average road has RMS {:.2} mm under ISO but {:.2} mm under the paper's scaling (0.36× the RMS).", iso_rms * 1e3, paper_rms * 1e3),
            "<b>What the factor does to the conclusions:</b> the roughness part of the impact factor scales with the RMS of the road, so under the paper's scaling every random contribution shrinks by about a third, and the impact factors move towards their smooth-road value. The ordering of the classes, speeds and accelerations is unchanged, but the absolute values — and the size of the stationary/non-stationary contrast — are those of a much smoother road than the class named. Our default is ISO; `convention = \"paper\"` reproduces the paper's scaling.".into(),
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
            format!("<b>Measured here:</b> the Padé delay moves the non-stationary mean impact factor by {:+.1} % to {:+.1} % of its exact-delay value ({z_lo:+.1} to {z_hi:+.1} combined SE){}. The non-stationary model with the exact delay and the spatial road differ by at most {gap_worst:.1} combined SE. Longer runs settle both questions (docs/monte-carlo.md §4: 10 000 samples per model on the Poor road at a constant 10 m/s put the Padé model +0.030 (+15 SE) above the spatial road, while the exact delay agrees with it within 1 SE, at constant speed and while accelerating at 4 m/s²). Intervals are 95 % (mean ± 1.96 SE); the SE columns treat the two estimates as independent, although every cell uses the same seed.", 100.0 * lo, 100.0 * hi, if lo < 0.0 && hi > 0.0 { ", in both directions: its sign depends on the case" } else { "" }),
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
            caption: "Fig. 10 data: impact factor at mid central span, mean [95 % CI]".into(),
            header: vec!["v0 (m/s)".into(), "stationary".into(), "non-stationary".into(), "spatial".into()],
            rows,
        },
    )?;
    Ok(Section {
        heading: "Figs. 9 and 10 — Example 2, three-span stepped beam".into(),
        paragraphs: vec![format!(
            "Three 20 m spans, EI = 1.96e9 N·m² (side) and 3.92e9 (centre), ρA = 1000 kg/m, 4 modes: ω = [{}] rad/s against the paper's 38.9, 47.6, 75.3, 152.1. The paper reports maximum mid-span deflections of 0.96 mm (stationary) and 1.25 mm (non-stationary) for the first span from one realization.",
            cells[0]
                .loaded
                .model
                .bridge
                .angular_frequencies()
                .iter()
                .map(|w| format!("{w:.2}"))
                .collect::<Vec<_>>()
                .join(", ")
        )],
        figures: vec![fig9a, fig9b, fig10],
        tables: vec![t],
    })
}

/// Fig. 12 and Table 5: Example 3 braking.
fn example3_section(out: &mut OutputDir, study: &mut Study) -> Result<Section, CliError> {
    let fractions: Vec<f64> = (0..=10).map(|i| i as f64 / 10.0).collect();
    let mut chart = Chart::new(
        "Fig. 12: Example 3 braking, 10 m/s, Poor road",
        "braking position (fraction of the central span)",
        "impact factor I at x = 40 m",
    );
    let mut k = 0;
    let mut rows: Vec<Vec<String>> = fractions.iter().map(|fr| vec![format!("{fr:.1}")]).collect();
    let mut header = vec!["braking position (/L)".to_string()];
    for rise in [0.6, 0.3, 0.0] {
        for input in ["stationary", "nonstationary"] {
            let mut means = Vec::new();
            let mut lo = Vec::new();
            let mut hi = Vec::new();
            for (i, fr) in fractions.iter().enumerate() {
                let c = study.cell(
                    "example3",
                    ov(&[
                        ("road.input", s(input)),
                        ("motion.braking.position", f(24.0 + fr * 32.0)),
                        ("motion.braking.rise_time", f(rise)),
                    ]),
                )?;
                let st = c.mc.probes[0].impact_factor;
                means.push(st.mean);
                lo.push(st.mean - 1.96 * st.sem);
                hi.push(st.mean + 1.96 * st.sem);
                rows[i].push(ci(&st));
            }
            header.push(format!("{input}, rise {rise} s"));
            chart.bands.push(Band {
                label: format!("{input}, rise {rise} s: 95 % CI"),
                x: fractions.clone(),
                lower: lo,
                upper: hi,
                color: Some(k / 2),
            });
            chart.series.push(Series {
                label: format!("{input}, rise {rise} s"),
                x: fractions.clone(),
                y: means,
                style: if input == "stationary" { LineStyle::Dashed } else { LineStyle::Solid },
                color: Some(k / 2),
            });
            k += 1;
        }
    }
    let fig12 = figure(out, "fig12", "Fig. 12: Example 3, impact factor against braking position", &chart)?;
    let t12 = table(
        out,
        Table {
            id: "fig12_table".into(),
            caption: "Fig. 12 data: impact factor at mid central span, mean [95 % CI]".into(),
            header,
            rows,
        },
    )?;

    let classes = ["good", "average", "poor", "very-poor"];
    let mut rows5 = Vec::new();
    let mut lift = LiftOffTally::default();
    for (v0, paper_non, paper_stat) in PAPER_TABLE5 {
        for (ci_idx, class) in classes.iter().enumerate() {
            let mut cells = Vec::new();
            for input in ["stationary", "nonstationary", "spatial"] {
                cells.push(study.cell(
                    "example3",
                    ov(&[("road.input", s(input)), ("road.class", s(class)), ("motion.initial_speed", f(v0))]),
                )?);
            }
            for c in &cells {
                lift.add(&c.mc, &format!("{class}, v0 = {v0} m/s, {}", c.loaded.road.input));
            }
            let (st, nn, sp) = (
                &cells[0].mc.probes[0].impact_factor,
                &cells[1].mc.probes[0].impact_factor,
                &cells[2].mc.probes[0].impact_factor,
            );
            let mut row = vec![format!("{v0}"), class.to_string()];
            row.extend(against_paper(st, paper_stat[ci_idx]));
            row.extend(against_paper(nn, paper_non[ci_idx]));
            row.push(ci(sp));
            rows5.push(row);
        }
    }
    let t5 = table(
        out,
        Table {
            id: "table5".into(),
            caption: format!(
                "Table 5: Example 3, braking at 2/5 of the central span, rise time 0.3 s; impact factor at mid central span, mean [95 % CI], {} samples",
                study.samples
            ),
            header: vec![
                "v0 (m/s)".into(),
                "road".into(),
                "stationary".into(),
                "paper stationary".into(),
                "paper inside CI?".into(),
                "non-stationary".into(),
                "paper non-stationary".into(),
                "paper inside CI?".into(),
                "spatial (exact)".into(),
            ],
            rows: rows5,
        },
    )?;
    Ok(Section {
        heading: "Fig. 12 and Table 5 — Example 3, braking".into(),
        paragraphs: vec![
            "Three-span continuous non-uniform deck (24 + 32 + 24 m, parabolic haunches at the interior supports). <b>The geometry is a documented stand-in</b> (model notes §2): the paper's Fig. 11 is not available, so compare trends, not numbers. Braking after Law & Zhu (2005): the deceleration rises linearly to 5 m/s² (not stated in the paper) over the rise time and holds to rest; the run ends 2 s after the stop.".into(),
            "The paper reports I ≈ 0.347 for a 0.6 s rise and ≈ 0.668 for sharp braking at 2/5 L (non-stationary inputs).".into(),
            format!("Table 5: {}", lift.sentence()),
        ],
        figures: vec![fig12],
        tables: vec![t12, t5],
    })
}

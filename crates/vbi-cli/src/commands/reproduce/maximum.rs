//! Beyond the paper: the distribution of the impact factor without Monte Carlo, from the
//! exact moments (Rice's up-crossing rate), against Monte Carlo with its intervals.

use std::time::Instant;

use vbi::analysis::CovarianceSettings;
use vbi::analysis::monte_carlo::QuantileInterval;
use vbi::simulation::MonteCarloOptions;
use vbi_plot::{Band, Chart, LineStyle, Section, Series, Table};

use super::{Study, f, figure, ov, s, table};
use crate::error::CliError;
use crate::load::{load_source, read_source};
use vbi_output::OutputDir;

/// Monte Carlo samples per cell of this section: enough for a p99 with an interval of a
/// few per cent, independent of `--samples` (it is the reference the covariance law is
/// checked against).
const SAMPLES: usize = 20_000;

/// The Padé order of the spatial road's trailing wheel in the covariance (order 1 is
/// 11 % off at constant speed; docs/covariance.md).
const SPATIAL_PADE_ORDER: usize = 3;

/// The three input models, as the scenario names them and as the report labels them.
const INPUTS: [(&str, &str); 3] =
    [("nonstationary", "non-stationary"), ("stationary", "stationary"), ("spatial", "spatial")];

/// One cell: Monte Carlo and covariance fractiles of I at mid-span.
struct Compared {
    motion: &'static str,
    input: &'static str,
    mc: vbi::analysis::SummaryStats,
    sorted: Vec<f64>,
    cov: vbi::analysis::ImpactFactorDistribution,
    mc_seconds: f64,
    cov_seconds: f64,
}

/// "0.479 [0.471, 0.488]": a fractile with its 95 % order-statistic interval.
fn with_interval(value: f64, i: &QuantileInterval) -> String {
    let side = |b: Option<f64>| b.map_or("∞".to_string(), |v| format!("{v:.3}"));
    format!("{value:.3} [{}, {}]", side(i.lower), side(i.upper))
}

fn inside(value: f64, i: &QuantileInterval) -> bool {
    i.lower.is_none_or(|l| l <= value) && i.upper.is_none_or(|u| value <= u)
}

/// The Wilson score interval of a binomial proportion at 95 % (Wilson 1927), for the
/// empirical distribution function.
fn wilson(share: f64, n: f64) -> (f64, f64) {
    let z = 1.959_963_984_540_054;
    let centre = (share + z * z / (2.0 * n)) / (1.0 + z * z / n);
    let half = z / (1.0 + z * z / n) * (share * (1.0 - share) / n + z * z / (4.0 * n * n)).sqrt();
    ((centre - half).max(0.0), (centre + half).min(1.0))
}

pub(super) fn section(out: &mut OutputDir, study: &mut Study) -> Result<Section, CliError> {
    let mut cells = Vec::new();
    for (motion, acceleration) in [("constant 10 m/s", 0.0), ("accelerating 4 m/s²", 4.0)] {
        for (input, label) in INPUTS {
            let loaded = load_source(
                read_source("example1")?,
                &ov(&[("motion.acceleration", f(acceleration)), ("road.input", s(input))]),
            )?
            .simulation(true)?;
            let started = Instant::now();
            let mc = loaded.simulation.monte_carlo(SAMPLES, &MonteCarloOptions::default())?;
            let mc_seconds = started.elapsed().as_secs_f64();
            let settings = CovarianceSettings {
                pade_order: if input == "spatial" { SPATIAL_PADE_ORDER } else { 1 },
                ..CovarianceSettings::default()
            };
            let started = Instant::now();
            let cov = loaded.simulation.covariance(&settings)?;
            let cov_seconds = started.elapsed().as_secs_f64();
            study.sample_steps += (SAMPLES * loaded.simulation.plan().steps()) as f64;
            study.bar.inc(1);
            let mut sorted: Vec<f64> = mc.per_sample.iter().map(|r| r.impact_factor[0]).collect();
            sorted.sort_by(f64::total_cmp);
            cells.push(Compared {
                motion,
                input: label,
                mc: mc.probes[0].impact_factor,
                sorted,
                cov: cov.impact_factor_distribution[0].clone(),
                mc_seconds,
                cov_seconds,
            });
        }
    }

    let mut figures = Vec::new();
    for (k, motion) in ["constant 10 m/s", "accelerating 4 m/s²"].into_iter().enumerate() {
        let here: Vec<&Compared> = cells.iter().filter(|c| c.motion == motion).collect();
        let quantile = |c: &Compared, p: f64| c.sorted[((c.sorted.len() - 1) as f64 * p).round() as usize];
        let low = here.iter().map(|c| c.sorted[0]).fold(f64::INFINITY, f64::min);
        let high = here.iter().map(|c| quantile(c, 0.9995)).fold(f64::NEG_INFINITY, f64::max);
        let tail_low = here.iter().map(|c| quantile(c, 0.85)).fold(f64::INFINITY, f64::min);
        let slug = if k == 0 { "constant" } else { "accelerating" };
        for (tail, id, what, x_range, y_range) in [
            (false, format!("maximum_cdf_{slug}"), "the whole distribution", (low, high), (0.0, 1.0)),
            (true, format!("maximum_tail_{slug}"), "its upper tail", (tail_low, high), (0.9, 1.0)),
        ] {
            let mut chart = Chart::new(
                format!("Example 1, {motion}: P(I ≤ x), {what}"),
                "impact factor I at mid-span (–)",
                "P(I ≤ x)",
            );
            for (c, cell) in here.iter().enumerate() {
                // The empirical distribution at 400 evenly spaced order statistics (in
                // the tail, at every one from the 85 % point on).
                let n = cell.sorted.len();
                let picks: Vec<usize> =
                    if tail { ((n * 85) / 100..n).collect() } else { (0..400).map(|i| (i * (n - 1)) / 399).collect() };
                let x: Vec<f64> = picks.iter().map(|&i| cell.sorted[i]).collect();
                let share: Vec<f64> = picks.iter().map(|&i| (i + 1) as f64 / n as f64).collect();
                let (lower, upper): (Vec<f64>, Vec<f64>) = share.iter().map(|&p| wilson(p, n as f64)).unzip();
                chart.bands.push(Band {
                    label: format!("{}: Monte Carlo 95 % interval", cell.input),
                    x: x.clone(),
                    lower,
                    upper,
                    color: Some(c),
                });
                chart.series.push(Series {
                    label: format!("{}: Monte Carlo ({n} samples)", cell.input),
                    x,
                    y: share,
                    style: LineStyle::Solid,
                    color: Some(c),
                });
                let law = &cell.cov.maximum;
                let (x, y): (Vec<f64>, Vec<f64>) = law
                    .levels
                    .iter()
                    .zip(&law.probability)
                    .map(|(&b, &p)| (cell.cov.impact_factor(b), p))
                    .filter(|(i, _)| *i <= x_range.1)
                    .unzip();
                chart.series.push(Series {
                    label: format!("{}: covariance ({})", cell.input, law.method.name()),
                    x,
                    y,
                    style: LineStyle::Dashed,
                    color: Some(c),
                });
            }
            chart.x_range = Some(x_range);
            chart.y_range = Some(y_range);
            figures.push(figure(
                out,
                &id,
                &format!(
                    "Example 1 ({motion}, Average road), {what}: the distribution function of the mid-span impact factor from {SAMPLES} Monte Carlo samples (solid, with the 95 % Wilson interval of each point, shaded) and from the exact moments by Rice's up-crossing rate (dashed)"
                ),
                &chart,
            )?);
        }
    }

    let mut rows = Vec::new();
    let (mut p95_inside, mut p99_inside) = (0, 0);
    let mut worst: [(f64, String); 4] = Default::default();
    for cell in &cells {
        let (m, c) = (&cell.mc, &cell.cov);
        let rel = |a: f64, b: f64| (a - b) / b;
        p95_inside += usize::from(inside(c.p95, &m.intervals.p95));
        p99_inside += usize::from(inside(c.p99, &m.intervals.p99));
        let name = format!("{}, {}", cell.motion, cell.input);
        for (w, e) in worst.iter_mut().zip([rel(c.p50, m.p50), rel(c.p95, m.p95), rel(c.p99, m.p99), c.p05 - m.p05]) {
            if e.abs() > w.0.abs() {
                *w = (e, name.clone());
            }
        }
        rows.push(vec![
            cell.motion.to_string(),
            cell.input.to_string(),
            with_interval(m.p50, &m.intervals.p50),
            format!("{:.3}", c.p50),
            with_interval(m.p95, &m.intervals.p95),
            format!("{:.3}", c.p95),
            format!("{:+.1} %", 100.0 * rel(c.p95, m.p95)),
            with_interval(m.p99, &m.intervals.p99),
            format!("{:.3}", c.p99),
        ]);
    }
    let t = table(
        out,
        Table {
            id: "maximum_fractiles".into(),
            caption: format!(
                "Example 1, Average road, mid-span: fractiles of I from {SAMPLES} Monte Carlo samples with their 95 % distribution-free intervals (order statistics), against the covariance-derived law (rice-markov; Padé order {SPATIAL_PADE_ORDER} for the spatial road's rear wheel; the wall times are in the text, since they change from run to run)"
            ),
            header: vec![
                "motion".into(),
                "input".into(),
                "p50, Monte Carlo".into(),
                "p50, covariance".into(),
                "p95, Monte Carlo".into(),
                "p95, covariance".into(),
                "p95 difference".into(),
                "p99, Monte Carlo".into(),
                "p99, covariance".into(),
            ],
            rows,
        },
    )?;
    let n = cells.len();
    let mc_time: f64 = cells.iter().map(|c| c.mc_seconds).sum::<f64>() / n as f64;
    let cov_time: f64 = cells.iter().map(|c| c.cov_seconds).sum::<f64>() / n as f64;
    let pct = |w: &(f64, String)| format!("{:+.1} % ({})", 100.0 * w.0, w.1);
    // At constant speed the stationary and non-stationary inputs are the same model;
    // say so where their samples coincide, since their curves then overlap.
    let same = |motion: &str| {
        let of = |input: &str| cells.iter().find(|c| c.motion == motion && c.input == input).map(|c| &c.sorted);
        of("stationary").is_some() && of("stationary") == of("non-stationary")
    };
    let overlap = if same("constant 10 m/s") {
        " At constant speed the stationary and non-stationary inputs gave identical samples (the two models coincide when the speed does not change), so their curves lie on top of each other."
    } else {
        ""
    };
    Ok(Section {
        heading: "Beyond the paper — the distribution of the impact factor without Monte Carlo".into(),
        paragraphs: vec![
            "The covariance propagation gives the exact mean and covariance of the response and of its rate at every step. Rice's formula turns them into the rate at which the mid-span deflection up-crosses a level, and the two-state Markov hazard (Vanmarcke 1975) into P(max ≤ level) over the crossing: a distribution of the impact factor from one deterministic run (docs/covariance.md). Monte Carlo gives the same distribution with sampling error, shown here with 95 % intervals.".into(),
            format!(
                "<b>Measured:</b> the covariance p95 lies inside the Monte Carlo 95 % interval in {p95_inside} of {n} cells, and p99 in {p99_inside} of {n}. The largest differences from Monte Carlo are {} at p95, {} at p99 and {} at the median; at p05 the covariance value is off by up to {:+.3} in I ({}). The covariance law took {:.1} ms per cell on average against {:.2} s for {SAMPLES} Monte Carlo samples ({:.0}× faster).{overlap}",
                pct(&worst[1]),
                pct(&worst[2]),
                pct(&worst[0]),
                worst[3].0,
                worst[3].1,
                cov_time * 1e3,
                mc_time,
                mc_time / cov_time
            ),
            "This section checks a method, not the physics: the covariance propagation is linear, so both it and its Monte Carlo reference run the linear, always-in-contact model.".into(),
            "Why p05 is poorer: a low level is exceeded unless the process stays below it across the whole peak of the mean, which needs the correlation of the process over that window; a hazard built from one instant's moments does not hold it. Narrow-band responses whose crossings come in clumps are the other known weakness (docs/covariance.md).".into(),
        ],
        figures,
        tables: vec![t],
    })
}

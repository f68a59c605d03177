//! Fig. 12 and Table 5: Example 3 braking, with load transfer (the truck's default),
//! the rise-time effect and load transfer on against off.

use vbi::analysis::SummaryStats;
use vbi::motion::SpeedLaw;

use vbi_plot::{Band, Chart, LineStyle, Section, Series, Table};

use super::conclusions::Topic;
use super::verdict::{self, Class};
use super::{
    LiftOffTally, PAPER_TABLE5, PhaseSplit, Study, ci, f, figure, invalid_linear_points, linear_point, ov, s, table,
    words,
};
use crate::error::CliError;
use crate::load::{Source, load_source, read_source};
use vbi_output::OutputDir;

/// Rise times of the deceleration, s (the paper's three).
const RISES: [f64; 3] = [0.6, 0.3, 0.0];

/// The paper's non-stationary I at braking position 2/5 L, by rise time (it gives none
/// for 0.3 s).
const PAPER_FIG12: [(f64, f64); 2] = [(0.6, 0.347), (0.0, 0.668)];

/// One cell of Table 5: (road class index, v0, ours [stationary, non-stationary], the
/// paper's [stationary, non-stationary]).
type Table5Cell = (usize, f64, [SummaryStats; 2], [f64; 2]);

/// Index of the braking position 2/5 L among the fractions 0, 0.1, …, 1.
const TWO_FIFTHS: usize = 4;

/// Example 3 with its `[road]` table removed: the smooth road.
fn smooth_example3() -> Result<Source, CliError> {
    let mut source = read_source("example3")?;
    let mut text = String::new();
    let mut in_road = false;
    for line in source.text.lines() {
        let t = line.trim_start();
        if t.starts_with('[') {
            in_road = t.starts_with("[road]") || t.starts_with("[road.");
        }
        if !in_road {
            text.push_str(line);
            text.push('\n');
        }
    }
    source.text = text;
    source.origin = "example3 without [road] (built-in)".into();
    Ok(source)
}

/// Example 3 on the smooth road, braking at 2/5 L: the impact factor over the whole run
/// and up to the stop, the time from the stop to the peak (s), and where the truck stops
/// (front axle, m).
struct SmoothBraking {
    whole: f64,
    before_stop: f64,
    peak_after_stop: f64,
    stop_position: f64,
}

/// The smooth-road run of Example 3 at 2/5 L for one rise time.
fn smooth_braking(study: &mut Study, rise: f64, load_transfer: bool) -> Result<SmoothBraking, CliError> {
    let overrides =
        ov(&[("motion.braking.rise_time", f(rise)), ("vehicle.load_transfer", toml::Value::Boolean(load_transfer))]);
    let loaded = load_source(smooth_example3()?, &overrides)?.simulation(true)?;
    let report = loaded.simulation.run(0)?;
    study.bar.inc(1);
    let motion = &loaded.simulation.model().motion;
    let stop = motion.stop_time().unwrap_or(f64::INFINITY);
    let h = &report.history;
    let r_sm = report.probes[0].reference.max_deflection;
    let (mut before, mut peak, mut peak_time) = (f64::NEG_INFINITY, f64::NEG_INFINITY, f64::NAN);
    for (t, d) in h.time.iter().zip(&h.deflection[0]) {
        if *t <= stop {
            before = before.max(*d);
        }
        if *d > peak {
            peak = *d;
            peak_time = *t;
        }
    }
    Ok(SmoothBraking {
        whole: report.probes[0].impact_factor,
        before_stop: before / r_sm - 1.0,
        peak_after_stop: peak_time - stop,
        stop_position: if stop.is_finite() { motion.at(stop).position } else { f64::NAN },
    })
}

fn braking(input: &str, fraction: f64, rise: f64) -> Vec<(String, toml::Value)> {
    ov(&[
        ("road.input", s(input)),
        ("motion.braking.position", f(24.0 + fraction * 32.0)),
        ("motion.braking.rise_time", f(rise)),
    ])
}

/// Full decelerations of the deceleration study, m/s² (the model notes' default is 5).
const DECELERATIONS: [f64; 3] = [2.5, 5.0, 7.5];

/// Beyond the paper: Example 3 braking at 2/5 L with a 0.3 s rise time at three full
/// decelerations (non-stationary inputs, Poor road), its table and its conclusion.
fn deceleration_study(out: &mut OutputDir, study: &mut Study) -> Result<Table, CliError> {
    let mut stats = Vec::new();
    let mut rows = Vec::new();
    for deceleration in DECELERATIONS {
        let mut overrides = braking("nonstationary", TWO_FIFTHS as f64 / 10.0, 0.3);
        overrides.push(("motion.braking.deceleration".into(), f(deceleration)));
        let c = study.cell("example3", overrides)?;
        let stop = c.loaded.simulation.model().motion.stop_time();
        let stop_at = stop.map(|t| c.loaded.simulation.model().motion.at(t).position);
        rows.push(vec![
            format!("{deceleration}"),
            stop_at.map(|x| format!("{x:.1}")).unwrap_or_else(|| "does not stop".into()),
            c.ci(0),
        ]);
        stats.push(c.mc.probes[0].impact_factor);
    }
    let slope = verdict::slope_of(&DECELERATIONS, &stats.iter().collect::<Vec<_>>());
    let (lo, hi) = slope.interval();
    let direction = match slope.significant_sign() {
        Some(s) if s > 0.0 => "raises",
        Some(_) => "lowers",
        None => "does not change measurably",
    };
    study.conclude(
        Topic::Deceleration,
        format!(
            "<b>Deceleration:</b> braking harder {direction} I: {:+.3} [{lo:+.3}, {hi:+.3}] per m/s² over full decelerations of {} m/s² (Example 3, braking at 2/5 L, rise time 0.3 s, Poor road, non-stationary inputs; table “deceleration”).",
            slope.value,
            DECELERATIONS.iter().map(|d| format!("{d}")).collect::<Vec<_>>().join(", ")
        ),
    );
    table(
        out,
        Table {
            id: "deceleration".into(),
            caption: format!(
                "Beyond the paper: Example 3, braking from 10 m/s at 2/5 of the central span with a 0.3 s rise time, at three full decelerations; Poor road, non-stationary inputs, {} samples; mid central span impact factor, mean ± 95 % half-width; slope {} per m/s²",
                study.samples,
                slope.show()
            ),
            header: vec!["full deceleration (m/s²)".into(), "where the front axle stops (m)".into(), "I".into()],
            rows,
        },
    )
}

/// Fig. 12 and Table 5: Example 3 braking.
pub(super) fn section(out: &mut OutputDir, study: &mut Study) -> Result<Section, CliError> {
    let fractions: Vec<f64> = (0..=10).map(|i| i as f64 / 10.0).collect();
    let mut chart = Chart::new(
        "Fig. 12: Example 3 braking, 10 m/s, Poor road",
        "braking position (fraction of the central span)",
        "impact factor I at x = 40 m",
    );
    let mut k = 0;
    let mut rows: Vec<Vec<String>> = fractions.iter().map(|fr| vec![format!("{fr:.1}")]).collect();
    let mut header = vec!["braking position (/L)".to_string()];
    // stats[input][rise][fraction]; input 0 stationary, 1 non-stationary.
    let mut stats: [Vec<Vec<SummaryStats>>; 2] = [Vec::new(), Vec::new()];
    // invalid[input][rise][fraction]: more than 5 % of the cell's samples lift off.
    let mut invalid: [Vec<Vec<bool>>; 2] = [Vec::new(), Vec::new()];
    // phases[input][rise][fraction]: where the maximum occurs.
    let mut phases: [Vec<Vec<Option<PhaseSplit>>>; 2] = [Vec::new(), Vec::new()];
    let (mut with_transfer, mut cells_total) = (0usize, 0usize);
    let mut transfer_moment = f64::NAN;
    let mut front_gain = (f64::NAN, f64::NAN);
    let mut deceleration_shown = f64::NAN;
    for rise in RISES {
        for (m, input) in ["stationary", "nonstationary"].iter().enumerate() {
            let mut means = Vec::new();
            let mut lo = Vec::new();
            let mut hi = Vec::new();
            let mut column = Vec::new();
            let mut column_invalid = Vec::new();
            let mut linear = Vec::new();
            let column_phases: Vec<Option<PhaseSplit>>;
            let overrides: Vec<_> = fractions.iter().map(|fr| braking(input, *fr, rise)).collect();
            let column_cells = study.cells("example3", overrides.clone())?;
            // The phase table shows the non-stationary inputs only.
            if *input == "nonstationary" {
                let jobs: Vec<_> = overrides.iter().cloned().zip(&column_cells).collect();
                column_phases = study.phase_splits("example3", &jobs)?;
            } else {
                column_phases = vec![None; fractions.len()];
            }
            for ((i, fr), c) in fractions.iter().enumerate().zip(column_cells) {
                linear.push(linear_point(*fr, &c, 0));
                cells_total += 1;
                if c.loaded.simulation.model().longitudinal.load_transfer {
                    with_transfer += 1;
                }
                if transfer_moment.is_nan() {
                    let vehicle = &c.loaded.simulation.model().vehicle;
                    let pitch = vehicle.load_transfer_force();
                    transfer_moment = pitch.iter().fold(0.0f64, |acc, &x| acc + x.abs());
                    let deceleration = match c.loaded.simulation.model().motion.law {
                        SpeedLaw::Braking { deceleration, .. } => deceleration,
                        _ => f64::NAN,
                    };
                    deceleration_shown = deceleration;
                    if let Some(gain) = vehicle.steady_load_transfer(-deceleration) {
                        let static_front = vehicle.static_axle_loads(c.loaded.simulation.model().gravity)[0];
                        front_gain = (gain[0], gain[0] / static_front);
                    }
                }
                let st = c.mc.probes[0].impact_factor;
                means.push(st.mean);
                lo.push(st.mean - 1.96 * st.sem);
                hi.push(st.mean + 1.96 * st.sem);
                rows[i].push(c.ci(0));
                column_invalid.push(c.linear_invalid());
                column.push(st);
            }
            stats[m].push(column);
            invalid[m].push(column_invalid);
            phases[m].push(column_phases);
            let label = if *input == "stationary" { "stationary" } else { "non-stationary" };
            header.push(format!("{label}, rise {rise:.1} s"));
            if *input == "nonstationary" {
                // Unlabelled: the legend names the curves; the caption says what the shading
                // is. Only the non-stationary means are shaded, so that fewer bands overlap.
                chart.bands.push(Band {
                    label: String::new(),
                    x: fractions.clone(),
                    lower: lo,
                    upper: hi,
                    color: Some(k / 2),
                });
            }
            chart.series.push(Series {
                label: format!("{label}, rise {rise:.1} s"),
                x: fractions.clone(),
                y: means,
                style: if *input == "stationary" { LineStyle::Dashed } else { LineStyle::Solid },
                color: Some(k / 2),
            });
            if *input == "nonstationary" {
                chart.series.extend(invalid_linear_points(&format!("{label}, rise {rise:.1} s"), &linear, k / 2));
            }
            k += 1;
        }
    }
    // The legend puts a band's swatch behind the first curve of its colour: the
    // non-stationary curve of each rise time, whose interval is shaded, comes first.
    chart.series.sort_by_key(|series| (series.color, !series.label.starts_with("non-stationary")));
    // From which braking position on the three rise times give identical samples (the
    // maximum at mid-span then comes before the braking starts).
    let identical = |i: usize| (0..2).all(|m| (1..RISES.len()).all(|r| stats[m][r][i].mean == stats[m][0][i].mean));
    let identical_from = (0..fractions.len()).rev().take_while(|&i| identical(i)).last().map(|i| fractions[i]);
    let covered = identical_from
        .map(|f| {
            format!(
                "; from {f:.1} L on the three rise times give the same samples, so the curves drawn last (rise {:.1} s) cover the others",
                RISES[RISES.len() - 1]
            )
        })
        .unwrap_or_default();
    let fig12 = figure(
        out,
        "fig12",
        &format!(
            "Fig. 12: Example 3, impact factor against braking position, load transfer on, unilateral tyres; lines: Monte Carlo means (dashed: stationary inputs), shaded: the 95 % intervals of the non-stationary means; hollow markers: the paper's linear-contact model where more than 5 % of its samples lift a wheel off (outside its validity){covered}"
        ),
        &chart,
    )?;
    let t12 = table(
        out,
        Table {
            id: "fig12_table".into(),
            caption: "Fig. 12 data (load transfer on): impact factor at mid central span, mean ± 95 % half-width"
                .into(),
            header,
            rows,
        },
    )?;

    // The rise-time effect at every braking position.

    let mut rise_rows = Vec::new();
    let mut negative = [0usize; 2];
    let mut at_two_fifths = Vec::new();
    for (i, fr) in fractions.iter().enumerate() {
        let mut row = vec![format!("{fr:.1}")];
        for m in [1usize, 0] {
            let cells: Vec<&SummaryStats> = (0..RISES.len()).map(|r| &stats[m][r][i]).collect();
            let slope = verdict::slope_of(&RISES, &cells);
            if slope.significant_sign() == Some(-1.0) {
                negative[m] += 1;
            }
            // 0.0 s − 0.6 s
            let sharp = &stats[m][2][i];
            let gentle = &stats[m][0][i];
            let (d, se) = verdict::difference(sharp, gentle);
            row.push(slope.show());
            row.push(format!("{d:+.3} ± {:.3}", 1.96 * se));
            row.push(format!("{:+.1}", d / se));
            if i == TWO_FIFTHS {
                at_two_fifths.push((m, slope, verdict::difference(sharp, gentle)));
            }
        }
        rise_rows.push(row);
    }
    let t_rise = table(
        out,
        Table {
            id: "fig12_rise_time".into(),
            caption: "Fig. 12, the rise-time effect (load transfer on): least-squares slope of the mean I against the rise time \
                      (0.6, 0.3, 0.0 s; per s, 95 % interval from the cells' SEs), and sharp − gentle braking \
                      I(0.0 s) − I(0.6 s) ± 95 % half-width, and in combined SE"
                .into(),
            header: vec![
                "braking position (/L)".into(),
                "non-stationary: dI/d(rise) (1/s) [95 %]".into(),
                "non-stationary: I(0.0 s) − I(0.6 s)".into(),
                "(SE)".into(),
                "stationary: dI/d(rise) (1/s) [95 %]".into(),
                "stationary: I(0.0 s) − I(0.6 s)".into(),
                "(SE)".into(),
            ],
            rows: rise_rows,
        },
    )?;
    // Where the maximum occurs: during braking or after the stop (non-stationary inputs).
    let mut phase_rows = Vec::new();
    for (i, fr) in fractions.iter().enumerate() {
        for (r, rise) in RISES.iter().enumerate() {
            let whole = ci(&stats[1][r][i]);
            match &phases[1][r][i] {
                Some(p) => {
                    let mean =
                        |st: &Option<SummaryStats>| st.map(|s| format!("{:.3}", s.mean)).unwrap_or_else(|| "—".into());
                    phase_rows.push(vec![
                        format!("{fr:.1}"),
                        format!("{rise:.1}"),
                        format!("{:.0} %", 100.0 * p.after_stop as f64 / p.samples as f64),
                        mean(&p.during),
                        mean(&p.after),
                        ci(&p.braking_only),
                        whole,
                    ]);
                }
                None => phase_rows.push(vec![
                    format!("{fr:.1}"),
                    format!("{rise:.1}"),
                    "the truck does not stop".into(),
                    "—".into(),
                    "—".into(),
                    "—".into(),
                    whole,
                ]),
            }
        }
    }
    let t_phase = table(
        out,
        Table {
            id: "fig12_phase".into(),
            caption: format!(
                "Fig. 12, where the maximum occurs (non-stationary inputs, load transfer on, {} samples per cell): the share of samples whose maximum deflection at mid central span comes after the truck stops, the mean I of the samples that peak during braking and of those that peak after the stop, I over the braking phase alone (each sample's maximum up to the stop) and over the whole run (mean ± 95 % half-width)",
                study.samples
            ),
            header: vec![
                "braking position (/L)".into(),
                "rise time (s)".into(),
                "peak after the stop (share of samples)".into(),
                "mean I, peak during braking".into(),
                "mean I, peak after the stop".into(),
                "I up to the stop".into(),
                "I, whole run".into(),
            ],
            rows: phase_rows,
        },
    )?;
    let phase_at = |r: usize| phases[1][r][TWO_FIFTHS].clone();

    let mut rise_text = Vec::new();
    for (m, slope, (d, se)) in &at_two_fifths {
        let model = if *m == 1 { "non-stationary" } else { "stationary" };
        // The paper gives I at rise times 0.6 and 0.0 s only: our cells at those two.
        let ours: Vec<&SummaryStats> = PAPER_FIG12
            .iter()
            .map(|p| {
                let r = RISES.iter().position(|x| *x == p.0).unwrap_or(0);
                &stats[*m][r][TWO_FIFTHS]
            })
            .collect();
        let rises: Vec<f64> = PAPER_FIG12.iter().map(|p| p.0).collect();
        let paper: Vec<f64> = PAPER_FIG12.iter().map(|p| p.1).collect();
        let trend = verdict::TrendComparison::of(&rises, &ours, &paper);
        let (class, ours_text, rule) = verdict::classify_trend(&trend, &[], None);
        study.find(
            &format!("Fig. 12 at 2/5 L, {model} inputs: I against the rise time (per s)"),
            class,
            ours_text,
            format!("{:+.3} (0.347 at 0.6 s, 0.668 at 0.0 s)", trend.paper),
            &rule,
        );
        rise_text.push(format!(
            "{model}: slope {} per s over 0.6, 0.3, 0.0 s, sharp − gentle {d:+.3} ± {:.3} ({:+.1} SE); against the paper's two values: <b>{}</b>",
            slope.show(),
            1.96 * se,
            d / se,
            class.word()
        ));
    }

    // The conclusions on the rise time and the braking position (non-stationary inputs).
    if let Some((_, _, (d, se))) = at_two_fifths.iter().find(|(m, ..)| *m == 1) {
        let share = |r: usize| phase_at(r).map(|p| 100.0 * p.after_stop as f64 / p.samples as f64);
        let shares: Vec<String> = (0..RISES.len()).filter_map(|r| share(r).map(|v| format!("{v:.0} %"))).collect();
        study.conclude(
            Topic::RiseTime,
            format!(
                "<b>Rise time:</b> braking that sets in at once (rise time 0 s) rather than over 0.6 s changes I by {d:+.3} ± {:.3} when the truck brakes at 2/5 of the central span (Fig. 12, Poor road); the maximum comes after the truck has stopped, when the braking moment is released, in {} of the samples for rise times {} s (table “where the maximum occurs”).",
                1.96 * se,
                shares.join(" / "),
                RISES.iter().map(|r| format!("{r:.1}")).collect::<Vec<_>>().join(" / ")
            ),
        );
    }
    {
        let r = 1; // rise time 0.3 s
        let column = &stats[1][r];
        let (hi_i, lo_i) = column.iter().enumerate().fold((0, 0), |(h, l), (i, st)| {
            (if st.mean > column[h].mean { i } else { h }, if st.mean < column[l].mean { i } else { l })
        });
        let (hi, lo) = (&column[hi_i], &column[lo_i]);
        let (d, se) = verdict::difference(hi, lo);
        study.conclude(
            Topic::BrakingPosition,
            format!(
                "<b>Braking position:</b> with a 0.3 s rise time, I is largest, {:.3} ± {:.3}, when the braking starts at {:.1} of the central span and smallest, {:.3} ± {:.3}, at {:.1}: a difference of {d:.3} ± {:.3} (Fig. 12, non-stationary inputs).",
                hi.mean,
                1.96 * hi.sem,
                fractions[hi_i],
                lo.mean,
                1.96 * lo.sem,
                fractions[lo_i],
                1.96 * se
            ),
        );
    }
    let t_deceleration = deceleration_study(out, study)?;

    // Load transfer on against off, non-stationary, at 2/5 L, for the three rise times.
    let mut lt_rows = Vec::new();
    let mut lt_text = Vec::new();
    let mut smooth = Vec::new();
    let mut smooth_runs: Vec<(f64, SmoothBraking)> = Vec::new();
    let mut lt_effect = Vec::new();
    for (r, rise) in RISES.iter().enumerate() {
        let on = stats[1][r][TWO_FIFTHS];
        let off_cell = {
            let mut o = braking("nonstationary", fractions[TWO_FIFTHS], *rise);
            o.push(("vehicle.load_transfer".into(), toml::Value::Boolean(false)));
            study.cell("example3", o)?
        };
        let off = off_cell.mc.probes[0].impact_factor;
        let off_text = off_cell.ci(0);
        let smooth_run = smooth_braking(study, *rise, true)?;
        let smooth_on = smooth_run.whole;
        let smooth_off = smooth_braking(study, *rise, false)?.whole;
        smooth_runs.push((*rise, smooth_run));
        let (d, se) = verdict::difference(&on, &off);
        smooth.push((*rise, smooth_on, smooth_off));
        lt_effect.push(format!("{d:+.3} ± {:.3} ({:+.1} SE) at {rise:.1} s", 1.96 * se, d / se));
        let paper = PAPER_FIG12.iter().find(|p| p.0 == *rise).map(|p| p.1);
        let (paper_cell, on_cell, off_cell_text) = match paper {
            Some(p) => {
                let (class, ours, rule) = verdict::classify_value(
                    &on,
                    p,
                    &[verdict::Alternative { choice: "load transfer off (the paper's Eq. 3)", result: &off }],
                    None,
                );
                study.find(
                    &format!("Fig. 12 at 2/5 L, rise time {rise:.1} s, non-stationary inputs: I at mid central span"),
                    class,
                    ours,
                    format!("{p:.3}"),
                    &rule,
                );
                lt_text.push(format!(
                    "at {rise:.1} s the paper's {p:.3} is {} our p05–p95 with load transfer and {} it without",
                    if verdict::inside(&on, p) { "inside" } else { "outside" },
                    if verdict::inside(&off, p) { "inside" } else { "outside" }
                ));
                (format!("{p:.3}"), verdict::value_cell(&on, p), verdict::value_cell(&off, p))
            }
            None => ("—".into(), "—".into(), "—".into()),
        };
        lt_rows.push(vec![
            format!("{rise:.1}"),
            format!("{smooth_on:.3}"),
            format!("{smooth_off:.4}"),
            ci(&on),
            off_text,
            format!("{d:+.3} ± {:.3}", 1.96 * se),
            format!("{:+.1}", d / se),
            paper_cell,
            on_cell,
            off_cell_text,
        ]);
    }
    let t_lt = table(
        out,
        Table {
            id: "load_transfer".into(),
            caption: format!(
                "Load transfer on against off: Example 3, braking at 2/5 L from 10 m/s, I at mid central span; smooth road (one deterministic run) and Poor road, non-stationary inputs (mean ± 95 % half-width, {} samples); the paper's single-realization value and whether it lies inside our p05–p95 (in brackets)",
                study.samples
            ),
            header: vec![
                "rise time (s)".into(),
                "smooth, on".into(),
                "smooth, off".into(),
                "Poor, on".into(),
                "Poor, off".into(),
                "on − off (95 %)".into(),
                "on − off (SE)".into(),
                "paper".into(),
                "paper in p05–p95, on?".into(),
                "paper in p05–p95, off?".into(),
            ],
            rows: lt_rows,
        },
    )?;

    // Table 5.
    let classes = ["good", "average", "poor", "very-poor"];
    let mut rows5 = Vec::new();
    let mut lift = LiftOffTally::default();
    // (class index, v0, [stationary, non-stationary], paper [stationary, non-stationary])
    let mut grid5: Vec<Table5Cell> = Vec::new();
    for (v0, paper_non, paper_stat) in PAPER_TABLE5 {
        for (ci_idx, class) in classes.iter().enumerate() {
            let mut jobs: Vec<_> = ["stationary", "nonstationary", "spatial"]
                .iter()
                .map(|input| ov(&[("road.input", s(input)), ("road.class", s(class)), ("motion.initial_speed", f(v0))]))
                .collect();
            // The paper's own model: its zero (equilibrium) start, no load transfer (its
            // printed Eq. 3), linear contact.
            for input in ["stationary", "nonstationary"] {
                jobs.push(ov(&[
                    ("road.input", s(input)),
                    ("road.class", s(class)),
                    ("motion.initial_speed", f(v0)),
                    ("vehicle.entry_state", s("equilibrium")),
                    ("vehicle.load_transfer", toml::Value::Boolean(false)),
                    ("vehicle.contact", s("linear")),
                ]));
            }
            let mut cells = study.cells("example3", jobs)?;
            let paper_model = cells.split_off(3);
            for c in &cells {
                cells_total += 1;
                if c.loaded.simulation.model().longitudinal.load_transfer {
                    with_transfer += 1;
                }
                lift.add(
                    c,
                    &format!(
                        "{} road, v0 = {v0} m/s, {}",
                        words::road_class(class),
                        words::input_model(&c.loaded.facts.input)
                    ),
                );
            }
            let (st, nn) = (&cells[0].mc.probes[0].impact_factor, &cells[1].mc.probes[0].impact_factor);
            grid5.push((ci_idx, v0, [*st, *nn], [paper_stat[ci_idx], paper_non[ci_idx]]));
            let mut row = vec![format!("{v0}"), words::road_class(class)];
            for (m, p) in [(0, paper_stat[ci_idx]), (1, paper_non[ci_idx])] {
                let primary = &cells[m].mc.probes[0].impact_factor;
                let mut alternatives = vec![verdict::Alternative {
                    choice: "paper's model (equilibrium entry, no load transfer, linear contact)",
                    result: &paper_model[m].mc.probes[0].impact_factor,
                }];
                if let Some(l) = &cells[m].linear {
                    alternatives.push(verdict::Alternative {
                        choice: "linear contact (the paper's model)",
                        result: &l.probes[0].impact_factor,
                    });
                }
                let (class_found, ours, rule) = verdict::classify_value(primary, p, &alternatives, None);
                let model = if m == 0 { "stationary" } else { "non-stationary" };
                study.find(
                    &format!(
                        "Table 5, {} road, v0 = {v0} m/s, {model} inputs: I at mid central span",
                        words::road_class(class)
                    ),
                    class_found,
                    ours,
                    format!("{p:.3}"),
                    &rule,
                );
                row.extend([
                    cells[m].ci(0),
                    format!("{p:.3}"),
                    format!("{} ({:.3}–{:.3})", class_found.word(), primary.p05, primary.p95),
                ]);
            }
            row.push(cells[2].ci(0));
            rows5.push(row);
        }
    }
    let t5 = table(
        out,
        Table {
            id: "table5".into(),
            caption: format!(
                "Table 5: Example 3 with load transfer, braking at 2/5 of the central span, rise time 0.3 s; impact factor at mid central span, mean ± 95 % half-width, {} samples; the paper's value and the comparison's class (reproduced when it lies inside the p05–p95 of our single samples, in brackets; modelling-choice when it does in the paper's own model: equilibrium entry, no load transfer, linear contact)",
                study.samples
            ),
            header: vec![
                "v0 (m/s)".into(),
                "road".into(),
                "stationary".into(),
                "paper stationary".into(),
                "class (our p05–p95)".into(),
                "non-stationary".into(),
                "paper non-stationary".into(),
                "class (our p05–p95)".into(),
                "spatial (exact)".into(),
            ],
            rows: rows5,
        },
    )?;
    let mut inside5 = [0usize; 2];
    for (_, _, ours, paper) in &grid5 {
        for m in 0..2 {
            if verdict::inside(&ours[m], paper[m]) {
                inside5[m] += 1;
            }
        }
    }
    let pick = |x: &dyn Fn(&Table5Cell) -> f64| {
        let xs: Vec<f64> = grid5.iter().map(x).collect();
        let ours = [grid5.iter().map(|g| &g.2[0]).collect(), grid5.iter().map(|g| &g.2[1]).collect()];
        let paper = [grid5.iter().map(|g| g.3[0]).collect(), grid5.iter().map(|g| g.3[1]).collect()];
        (xs, super::tables::TrendCells { ours, paper, alternatives: Vec::new() })
    };
    let mut trend_rows = Vec::new();
    let by_v0 = super::tables::levels_of(&grid5, &|g| g.1, &|k| format!("v0 = {k} m/s"));
    let by_class = super::tables::levels_of(&grid5, &|g| g.0 as f64, &|k| format!("the {} road", classes[k as usize]));
    let (x, t) = pick(&|g| g.0 as f64);
    trend_rows.extend(super::tables::trend_row(
        study,
        "Table 5, I against road class",
        "Example 3",
        "per class",
        &x,
        t,
        ("at v0 = 5, 10, 15", &by_v0),
    ));
    let (x, t) = pick(&|g| g.1);
    trend_rows.extend(super::tables::trend_row(
        study,
        "Table 5, I against v0",
        "Example 3",
        "per m/s",
        &x,
        t,
        ("on Good … Very Poor", &by_class),
    ));
    let t5_findings: Vec<&super::verdict::Finding> =
        study.findings.iter().filter(|f| f.comparison.starts_with("Table 5, I against")).collect();
    let t5_counts: Vec<String> = Class::ALL
        .iter()
        .map(|c| (c, t5_findings.iter().filter(|f| f.class == *c).count()))
        .filter(|(_, n)| *n > 0)
        .map(|(c, n)| format!("{n} {}", c.word()))
        .collect();
    let t5_trends = table(
        out,
        Table {
            id: "table5_trends".into(),
            caption: "Trends of Table 5: least-squares slope of the cell means against the road class (Good = 0 … Very Poor = 3) or v0 (m/s), pooled over the other, with its 95 % interval; the same slope through the paper's values".into(),
            header: super::tables::trend_header("trend"),
            rows: trend_rows,
        },
    )?;

    let coincide = match identical_from {
        Some(f) => format!(
            " From {f:.1} L on the three rise times give identical samples: the maximum at mid-span comes before the braking."
        ),
        None => String::new(),
    };
    let sharp = at_two_fifths.iter().find(|(m, ..)| *m == 1);
    let sharp_text =
        sharp.map(|(_, _, (d, se))| format!("{d:+.3} ± {:.3} ({:+.1} SE)", 1.96 * se, d / se)).unwrap_or_default();
    Ok(Section {
        heading: "Fig. 12 and Table 5 — Example 3, braking".into(),
        paragraphs: vec![
            "Three-span continuous non-uniform deck (24 + 32 + 24 m, parabolic haunches at the interior supports). <b>The geometry is a documented stand-in</b> (model notes §2): the paper's Fig. 11 is not available, so compare trends, not numbers. Braking after Law & Zhu (2005): the deceleration rises linearly to 5 m/s² (not stated in the paper) over the rise time and holds to rest; the run goes on after the stop until the response is captured (<code>motion.hold_after_stop</code>, by default the longer of 5 periods of the first bridge mode and 3 of the vehicle's slowest mode).".into(),
            format!(
                "<b>Load transfer:</b> {with_transfer} of {cells_total} cells of Fig. 12 and Table 5 run with <code>vehicle.load_transfer = true</code>, the truck's default: the inertial forces −m<sub>i</sub>·s̈ at each mass's height pitch the body with the moment s̈·Σ m<sub>i</sub> h<sub>i</sub> (Σ m<sub>i</sub> h<sub>i</sub> = {transfer_moment:.0} kg·m), which in steady braking at {deceleration_shown} m/s² moves {:.1} kN ({:.1} % of its static load) onto the front axle. On the smooth road (one run each) I at 2/5 L is {} with load transfer and {} without, for rise times {}.",
                front_gain.0 / 1e3,
                100.0 * front_gain.1,
                smooth.iter().map(|x| format!("{:.3}", x.1)).collect::<Vec<_>>().join(" / "),
                smooth.iter().map(|x| format!("{:.4}", x.2)).collect::<Vec<_>>().join(" / "),
                smooth.iter().map(|x| format!("{:.1}", x.0)).collect::<Vec<_>>().join(" / ") + " s"
            ),
            format!(
                "<b>Where the braking peak comes from, computed.</b> On the smooth road the deflection peak comes {} s after the truck stops, for rise times {} s: when the vehicle comes to rest the braking moment is released at once and the body rebounds (the stop rebound). Up to the stop, I is {}, against {} over the whole run; the truck stops with its front axle at {} m. On the Poor road at 2/5 L (non-stationary inputs), the maximum comes after the stop in {} of the samples for rise times {} s; the samples that peak during braking have mean I {}, those that peak after the stop {} (table “where the maximum occurs”). A sharper onset raises I mainly through this rebound and through where the truck stops, not through a kick at the onset.",
                smooth_runs.iter().map(|(_, b)| format!("{:.2}", b.peak_after_stop)).collect::<Vec<_>>().join(" / "),
                smooth_runs.iter().map(|(r, _)| format!("{r:.1}")).collect::<Vec<_>>().join(" / "),
                smooth_runs.iter().map(|(_, b)| format!("{:.3}", b.before_stop)).collect::<Vec<_>>().join(" / "),
                smooth_runs.iter().map(|(_, b)| format!("{:.3}", b.whole)).collect::<Vec<_>>().join(" / "),
                smooth_runs.iter().map(|(_, b)| format!("{:.1}", b.stop_position)).collect::<Vec<_>>().join(" / "),
                (0..RISES.len()).map(|r| phase_at(r).map(|p| format!("{:.0} %", 100.0 * p.after_stop as f64 / p.samples as f64)).unwrap_or_else(|| "—".into())).collect::<Vec<_>>().join(" / "),
                RISES.iter().map(|r| format!("{r:.1}")).collect::<Vec<_>>().join(" / "),
                (0..RISES.len()).map(|r| phase_at(r).and_then(|p| p.during).map(|s| format!("{:.3}", s.mean)).unwrap_or_else(|| "—".into())).collect::<Vec<_>>().join(" / "),
                (0..RISES.len()).map(|r| phase_at(r).and_then(|p| p.after).map(|s| format!("{:.3}", s.mean)).unwrap_or_else(|| "—".into())).collect::<Vec<_>>().join(" / "),
            ),
            format!(
                "<b>The rise-time effect, computed</b> (table “the rise-time effect”): at 2/5 L, {}. The slope of I against the rise time is significantly negative (sharper braking, larger I) at {} of {} braking positions for the non-stationary inputs and {} of {} for the stationary ones. Sharp − gentle braking at 2/5 L, non-stationary: {sharp_text}. The intervals treat the cells as independent although they share the seed, so they are conservative for these differences.{coincide}",
                rise_text.join("; "),
                negative[1],
                fractions.len(),
                negative[0],
                fractions.len()
            ),
            format!(
                "<b>Load transfer on against off</b> (non-stationary, 2/5 L, Poor road): load transfer moves the mean I by {}; {}. The paper reports I ≈ 0.347 for a 0.6 s rise and ≈ 0.668 for sharp braking at 2/5 L (non-stationary inputs, one realization).",
                lt_effect.join(", "),
                lt_text.join("; ")
            ),
            format!(
                "<b>Table 5, computed:</b> {} of {n} stationary and {} of {n} non-stationary values of the paper lie inside our p05–p95. Of its {} trends with road class and speed (last table), compared by value: {}.",
                inside5[0],
                inside5[1],
                t5_findings.len(),
                t5_counts.join(", "),
                n = grid5.len()
            ),
            format!("Table 5: {}", lift.sentence()),
        ],
        figures: vec![fig12],
        tables: vec![t12, t_rise, t_phase, t_deceleration, t_lt, t5, t5_trends],
    })
}

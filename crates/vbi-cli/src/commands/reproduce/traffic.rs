//! Beyond the paper: several vehicles on the deck. Two trucks in one lane against their
//! spacing, beside the single truck, and the effect of the leader braking
//! (docs/traffic.md).
//!
//! Every cell is the Example 1 bridge (single span of 30 m on bearings, mid-span probe)
//! with its `[vehicle]` and `[motion]` replaced by `[[vehicles]]` entries, on the Poor
//! road with the spatial input: the one input that gives the follower exactly the
//! leader's road. All cells share the seed, so sample k of every cell drives over the
//! same road realization of lane 1, and differences between cells are taken sample by
//! sample (paired), which is valid whatever the correlation between the cells.

use std::time::Instant;

use vbi::analysis::{MonteCarloResult, SummaryStats};
use vbi::simulation::MonteCarloOptions;
use vbi_plot::{Band, Chart, LineStyle, Section, Series, Table};

use super::{Study, figure, marked, mm, outside_validity, s, table};
use crate::error::CliError;
use crate::load::{Source, load_source, read_source};
use vbi_output::OutputDir;

/// Front axle to front axle distances of the two trucks, m.
const SPACINGS: [f64; 6] = [6.0, 10.0, 15.0, 20.0, 30.0, 45.0];

/// The constant speed of every truck, m/s.
const SPEED: f64 = 10.0;

/// The spacing of the braking comparison, m.
const BRAKING_SPACING: f64 = 15.0;

/// How far up the approach the leader's (and the single truck's) front axle starts, m:
/// every truck drives at least this much of the rough road before the deck, so that
/// the follower, which drives `spacing` m more, does not differ from the leader by how
/// settled its vibration is when it enters (a truck entering at rest in static
/// equilibrium has a much smaller I: the report's entry-state section).
const RUN_UP: f64 = 60.0;

/// Where the leader's front axle is when its braking starts, x in m (a third of the span).
const BRAKING_POSITION: f64 = 10.0;

/// Deceleration after the rise, m/s² (as in the report's Example 3 braking).
const DECELERATION: f64 = 5.0;

/// Time over which the deceleration rises linearly to [`DECELERATION`], s.
const RISE_TIME: f64 = 0.3;

/// Monte Carlo samples of this section per `--samples` of the report: the differences
/// between spacings are a few hundredths of I, so the cells need more samples than the
/// paper's tables (1600 at the default 400).
const SAMPLES_PER_REPORT_SAMPLE: usize = 4;

/// Monte Carlo cells this section runs (for the progress bar): the spacings, the single
/// truck, and the single truck and the pair braking.
pub(super) const CELLS: u64 = SPACINGS.len() as u64 + 3;

/// One Monte Carlo cell of this section.
struct TrafficCell {
    mc: MonteCarloResult,
    /// More than 5 % of the samples lift a wheel off under linear contact (never with
    /// the unilateral contact this section uses).
    invalid: bool,
    /// summary.json's `static_reference` of the cell.
    static_reference: &'static str,
}

impl TrafficCell {
    /// The mid-span impact factor's statistics.
    fn impact(&self) -> &SummaryStats {
        &self.mc.probes[0].impact_factor
    }

    /// R_sm at mid-span, m.
    fn static_deflection(&self) -> f64 {
        self.mc.probes[0].reference.max_deflection
    }

    /// Mean R_dm at mid-span over the samples, m.
    fn dynamic_deflection(&self) -> f64 {
        self.mc.probes[0].max_dynamic_deflection.mean
    }

    /// Each sample's mid-span impact factor, in sample order.
    fn per_sample(&self) -> Vec<f64> {
        self.mc.per_sample.iter().map(|r| r.impact_factor[0]).collect()
    }

    /// "0.305 ± 0.031" (mean ± 1.96 SE), marked when outside the model's validity.
    fn ci(&self) -> String {
        marked(super::ci(self.impact()), self.invalid)
    }
}

/// Example 1 with its `[vehicle]` and `[motion]` tables replaced by `vehicles` (TOML
/// `[[vehicles]]` entries).
fn example1_with(vehicles: &str, origin: &str) -> Result<Source, CliError> {
    let mut source = read_source("example1")?;
    let mut text = String::new();
    let mut dropped = false;
    for line in source.text.lines() {
        let t = line.trim_start();
        if t.starts_with('[') {
            dropped = t.starts_with("[vehicle]") || t.starts_with("[vehicle.") || t.starts_with("[motion");
        }
        if !dropped {
            text.push_str(line);
            text.push('\n');
        }
    }
    text.push('\n');
    text.push_str(vehicles);
    source.text = text;
    source.origin = format!("example1 with {origin} (built-in)");
    Ok(source)
}

/// A `[[vehicles]]` entry in lane 1: a truck-5dof with unilateral tyres (or a convoy of
/// `count`, `spacing` m apart) whose front axle starts at x = `start` m at [`SPEED`];
/// braking at [`DECELERATION`] when its front axle reaches x = `braking_at` m.
fn entry(name: &str, count: usize, spacing: f64, start: f64, braking_at: Option<f64>) -> String {
    let convoy =
        if count > 1 { format!("convoy = {{ count = {count}, spacing = {spacing:?} }}\n") } else { String::new() };
    let braking = braking_at.map_or(String::new(), |p| {
        format!(", braking = {{ position = {p:?}, deceleration = {DECELERATION:?}, rise_time = {RISE_TIME:?} }}")
    });
    format!(
        "[[vehicles]]\nname = \"{name}\"\nmodel = \"truck-5dof\"\ncontact = \"unilateral\"\nlane = 1\n{convoy}motion = {{ start = {start:?}, initial_speed = {SPEED:?}{braking} }}\n\n"
    )
}

/// One cell: Example 1's bridge under `vehicles`, Poor road, spatial input, `samples` samples.
fn run(study: &mut Study, vehicles: &str, origin: &str, samples: usize) -> Result<TrafficCell, CliError> {
    let overrides = vec![
        ("road.class".to_string(), s("poor")),
        ("road.input".to_string(), s("spatial")),
        ("road.samples".to_string(), toml::Value::Integer(samples as i64)),
    ];
    let loaded = load_source(example1_with(vehicles, origin)?, &overrides)?.simulation(true)?;
    let mc = loaded.simulation.monte_carlo(samples, &MonteCarloOptions::default())?;
    study.sample_steps += (samples * loaded.simulation.plan().steps()) as f64;
    study.bar.inc(1);
    let model = loaded.simulation.model();
    let invalid = outside_validity(mc.lift_off_samples, mc.samples, model.contact);
    let static_reference = if model.traffic.is_some() {
        vbi_output::summary::STATIC_REFERENCE_TRAFFIC
    } else {
        vbi_output::summary::STATIC_REFERENCE_SINGLE
    };
    Ok(TrafficCell { mc, invalid, static_reference })
}

/// The paired difference of two cells' per-sample impact factors, `a − b`: (mean, SE).
fn paired(a: &TrafficCell, b: &TrafficCell) -> (f64, f64) {
    let d: Vec<f64> = a.per_sample().iter().zip(b.per_sample()).map(|(x, y)| x - y).collect();
    let st = SummaryStats::of(&d);
    (st.mean, st.sem)
}

/// What a difference with its SE shows at 95 %: "higher", "lower" or "no difference
/// within the intervals".
fn direction(d: f64, se: f64, higher: &'static str, lower: &'static str) -> &'static str {
    if d - 1.96 * se > 0.0 {
        higher
    } else if d + 1.96 * se < 0.0 {
        lower
    } else {
        "no difference within the intervals"
    }
}

/// "+0.021 ± 0.006".
fn shown(d: f64, se: f64) -> String {
    format!("{d:+.3} ± {:.3}", 1.96 * se)
}

/// "a, b and c".
fn joined(parts: &[String]) -> String {
    match parts.len() {
        0 => String::new(),
        1 => parts[0].clone(),
        n => format!("{} and {}", parts[..n - 1].join(", "), parts[n - 1]),
    }
}

/// "6, 10 and 15 m".
fn listed(xs: &[f64]) -> String {
    let v: Vec<String> = xs.iter().map(|x| format!("{x}")).collect();
    if v.is_empty() { "none".into() } else { format!("{} m", joined(&v)) }
}

pub(super) fn section(out: &mut OutputDir, study: &mut Study) -> Result<Section, CliError> {
    let started = Instant::now();
    let samples = SAMPLES_PER_REPORT_SAMPLE * study.samples;
    let single = run(study, &entry("truck", 1, 0.0, -RUN_UP, None), "one truck", samples)?;
    let mut pairs = Vec::new();
    for spacing in SPACINGS {
        pairs.push(run(
            study,
            &entry("truck", 2, spacing, -RUN_UP, None),
            &format!("two trucks {spacing} m apart"),
            samples,
        )?);
    }
    let follower_braking_at = BRAKING_POSITION - BRAKING_SPACING;
    let braking_pair = run(
        study,
        &(entry("leader", 1, 0.0, -RUN_UP, Some(BRAKING_POSITION))
            + &entry("follower", 1, 0.0, -RUN_UP - BRAKING_SPACING, Some(follower_braking_at))),
        "two trucks braking",
        samples,
    )?;
    let braking_single =
        run(study, &entry("truck", 1, 0.0, -RUN_UP, Some(BRAKING_POSITION)), "one truck braking", samples)?;
    let constant_pair = &pairs[SPACINGS.iter().position(|&x| x == BRAKING_SPACING).unwrap_or(0)];

    // Against the spacing: each spacing against the single truck, and against the spacing before it.
    let mut rows = Vec::new();
    let (mut higher, mut lower, mut same) = (Vec::new(), Vec::new(), Vec::new());
    let mut steps = Vec::new();
    for (k, (spacing, cell)) in SPACINGS.iter().zip(&pairs).enumerate() {
        let (d, se) = paired(cell, &single);
        match direction(d, se, "higher", "lower") {
            "higher" => higher.push(*spacing),
            "lower" => lower.push(*spacing),
            _ => same.push(*spacing),
        }
        let step = if k == 0 {
            "—".to_string()
        } else {
            let (ds, ses) = paired(cell, &pairs[k - 1]);
            let word = direction(ds, ses, "rises", "falls");
            steps.push((SPACINGS[k - 1], *spacing, word, ds, ses));
            format!("{} ({})", shown(ds, ses), if word.starts_with("no difference") { "no difference" } else { word })
        };
        rows.push(vec![
            format!("{spacing}"),
            cell.ci(),
            format!("{:.3}", cell.static_deflection() * 1e3),
            format!("{:.3}", cell.dynamic_deflection() * 1e3),
            shown(d, se),
            direction(d, se, "higher", "lower").to_string(),
            step,
            format!("{:.1} %", 100.0 * cell.mc.lift_off_samples as f64 / cell.mc.samples as f64),
        ]);
    }
    rows.push(vec![
        "single truck".into(),
        single.ci(),
        format!("{:.3}", single.static_deflection() * 1e3),
        format!("{:.3}", single.dynamic_deflection() * 1e3),
        "—".into(),
        "—".into(),
        "—".into(),
        format!("{:.1} %", 100.0 * single.mc.lift_off_samples as f64 / single.mc.samples as f64),
    ]);
    let t_spacing = table(
        out,
        Table {
            id: "traffic_spacing".into(),
            caption: format!(
                "Two trucks in one lane against their spacing (front axle to front axle), Example 1 bridge, {SPEED} m/s, Poor road, spatial input, {samples} samples: mid-span impact factor I (mean ± 95 % half-width), R_sm (the largest static deflection under both trucks' axle loads at every step), the mean R_dm, the pair − single truck difference of I, and the change of I from the spacing before (both paired by road sample, mean ± 95 % half-width)"
            ),
            header: vec![
                "spacing (m)".into(),
                "I".into(),
                "R_sm (mm)".into(),
                "mean R_dm (mm)".into(),
                "pair − single (95 %)".into(),
                "pair against single".into(),
                "I from the spacing before (95 %)".into(),
                "samples with a wheel in flight".into(),
            ],
            rows,
        },
    )?;

    // Figure: mean I with interval bars against the spacing, the single truck as a band.
    let (x_lo, x_hi) = (0.0, SPACINGS[SPACINGS.len() - 1] + 5.0);
    let mut chart = Chart::new(
        format!("Two trucks in one lane, Example 1 bridge, {SPEED} m/s, Poor road"),
        "spacing, front axle to front axle (m)",
        "mean impact factor I at mid-span (–)",
    );
    let one = single.impact();
    chart.bands.push(Band {
        label: String::new(),
        x: vec![x_lo, x_hi],
        lower: vec![one.mean - 1.96 * one.sem; 2],
        upper: vec![one.mean + 1.96 * one.sem; 2],
        color: Some(1),
    });
    chart.series.push(Series {
        label: "single truck: mean, shaded 95 % interval".into(),
        x: vec![x_lo, x_hi],
        y: vec![one.mean; 2],
        style: LineStyle::Dashed,
        color: Some(1),
    });
    chart.series.push(Series {
        label: "two trucks: mean, bars 95 % interval".into(),
        x: SPACINGS.to_vec(),
        y: pairs.iter().map(|c| c.impact().mean).collect(),
        style: LineStyle::LineMarkers,
        color: Some(0),
    });
    for (spacing, cell) in SPACINGS.iter().zip(&pairs) {
        let st = cell.impact();
        // An unlabelled vertical segment: the interval bar of one spacing.
        chart.series.push(Series {
            label: String::new(),
            x: vec![*spacing, *spacing],
            y: vec![st.mean - 1.96 * st.sem, st.mean + 1.96 * st.sem],
            style: LineStyle::Solid,
            color: Some(0),
        });
    }
    chart.x_range = Some((x_lo, x_hi));
    let fig_i = figure(
        out,
        "traffic_impact_against_spacing",
        &format!(
            "Two trucks in one lane on the Example 1 bridge at {SPEED} m/s, Poor road, spatial input: the mean mid-span impact factor against the spacing, each relative to its own R_sm (both trucks' loads), with 95 % interval bars, {samples} samples per point; dashed with shading: the single truck and its 95 % interval"
        ),
        &chart,
    )?;

    // Figure: R_sm and R_dm against the spacing.
    let mut chart = Chart::new(
        "Static and dynamic mid-span deflection against the spacing",
        "spacing, front axle to front axle (m)",
        "mid-span deflection, down (mm)",
    );
    for (k, (label, y, one)) in [
        ("R_sm", pairs.iter().map(|c| c.static_deflection()).collect::<Vec<_>>(), single.static_deflection()),
        ("mean R_dm", pairs.iter().map(|c| c.dynamic_deflection()).collect(), single.dynamic_deflection()),
    ]
    .into_iter()
    .enumerate()
    {
        chart.series.push(Series {
            label: format!("two trucks: {label}"),
            x: SPACINGS.to_vec(),
            y: mm(&y),
            style: LineStyle::LineMarkers,
            color: Some(k),
        });
        chart.series.push(Series {
            label: format!("single truck: {label}"),
            x: vec![x_lo, x_hi],
            y: vec![one * 1e3; 2],
            style: LineStyle::Dashed,
            color: Some(k),
        });
    }
    chart.x_range = Some((x_lo, x_hi));
    // From zero, so that the heights of the static and dynamic deflections compare.
    let top = pairs.iter().chain([&single]).map(|c| c.dynamic_deflection() * 1e3).fold(0.0, f64::max);
    chart.y_range = Some((0.0, 1.1 * top));
    let fig_r = figure(
        out,
        "traffic_deflection_against_spacing",
        &format!(
            "The two quantities behind the impact factor of the previous figure: R_sm, the largest static mid-span deflection under both trucks' axle loads at every step, and the mean over {samples} samples of R_dm, the largest dynamic one; dashed: the single truck"
        ),
        &chart,
    )?;

    // Braking.
    let (d_single, se_single) = paired(&braking_single, &single);
    let (d_pair, se_pair) = paired(&braking_pair, constant_pair);
    let dd: Vec<f64> = braking_pair
        .per_sample()
        .iter()
        .zip(constant_pair.per_sample())
        .zip(braking_single.per_sample().iter().zip(single.per_sample()))
        .map(|((pb, pc), (sb, sc))| (pb - pc) - (sb - sc))
        .collect();
    let dd = SummaryStats::of(&dd);
    let stop = |c: &TrafficCell| c.mc.front_position.last().copied().unwrap_or(f64::NAN);
    let leader_stop = stop(&braking_pair);
    let single_stop = stop(&braking_single);
    let mut brake_rows = Vec::new();
    for (who, constant, braking, (d, se)) in [
        ("single truck".to_string(), &single, &braking_single, (d_single, se_single)),
        (format!("two trucks, {BRAKING_SPACING} m apart"), constant_pair, &braking_pair, (d_pair, se_pair)),
    ] {
        brake_rows.push(vec![
            who,
            constant.ci(),
            braking.ci(),
            format!("{:.3} / {:.3}", constant.static_deflection() * 1e3, braking.static_deflection() * 1e3),
            format!("{:.3} / {:.3}", constant.dynamic_deflection() * 1e3, braking.dynamic_deflection() * 1e3),
            shown(d, se),
            direction(d, se, "raises I", "lowers I").to_string(),
        ]);
    }
    // Figure: the ensemble mean deflection against time, the pair at constant speed and braking.
    let mut chart = Chart::new(
        format!("Two trucks {BRAKING_SPACING} m apart: constant speed against braking"),
        "time (s)",
        "mid-span deflection, down (mm)",
    );
    for (k, (label, cell)) in [("constant speed", constant_pair), ("braking", &braking_pair)].into_iter().enumerate() {
        let mean = mm(&cell.mc.envelope_mean[0]);
        let std = mm(&cell.mc.envelope_std[0]);
        chart.bands.push(Band {
            label: String::new(),
            x: cell.mc.time.clone(),
            lower: mean.iter().zip(&std).map(|(m, s)| m - s).collect(),
            upper: mean.iter().zip(&std).map(|(m, s)| m + s).collect(),
            color: Some(k),
        });
        chart.series.push(Series {
            label: format!("{label}: mean, shaded ± 1 std"),
            x: cell.mc.time.clone(),
            y: mean,
            style: if k == 0 { LineStyle::Dashed } else { LineStyle::Solid },
            color: Some(k),
        });
    }
    let end = [constant_pair, &braking_pair].iter().filter_map(|c| c.mc.time.last().copied()).fold(0.0, f64::max);
    // From just before the leader reaches the deck (the trucks are on the approach before).
    chart.x_range = Some(((RUN_UP / SPEED - 0.5).max(0.0), end));
    let fig_b = figure(
        out,
        "traffic_braking_deflection",
        &format!(
            "Two trucks {BRAKING_SPACING} m apart on the Example 1 bridge, Poor road: the mean mid-span deflection over {samples} samples (shaded: ± one standard deviation of the samples) against time, at constant {SPEED} m/s and with both trucks braking from the moment the leader is at x = {BRAKING_POSITION} m; the leader reaches the deck at t = {:.1} s",
            RUN_UP / SPEED
        ),
        &chart,
    )?;

    let t_braking = table(
        out,
        Table {
            id: "traffic_braking".into(),
            caption: format!(
                "The leader braking: from {SPEED} m/s, the deceleration rising to {DECELERATION} m/s² over {RISE_TIME} s from the moment the leader's front axle is at x = {BRAKING_POSITION} m, to rest; the follower brakes at the same moment with the same deceleration (when its front axle is at x = {follower_braking_at} m) and keeps its distance. Example 1 bridge, Poor road, spatial input, load transfer on, {samples} samples: mid-span I (mean ± 95 % half-width), R_sm and mean R_dm at constant speed / braking, and braking − constant (paired by road sample)"
            ),
            header: vec![
                "vehicles".into(),
                "I, constant speed".into(),
                "I, braking".into(),
                "R_sm (mm), constant / braking".into(),
                "mean R_dm (mm), constant / braking".into(),
                "braking − constant (95 %)".into(),
                "effect".into(),
            ],
            rows: brake_rows,
        },
    )?;
    let elapsed = started.elapsed().as_secs_f64();

    // Sentences, from the numbers above.
    let word_of =
        |w: &'static str| if w.starts_with("no difference") { "does not change within the intervals" } else { w };
    let shape: Vec<String> = steps
        .iter()
        .map(|(from, to, w, d, se)| format!("{} from {from} to {to} m ({})", word_of(w), shown(*d, *se)))
        .collect();
    let r_sm: Vec<String> = pairs.iter().map(|c| format!("{:.3}", c.static_deflection() * 1e3)).collect();
    let r_dm: Vec<String> = pairs.iter().map(|c| format!("{:.3}", c.dynamic_deflection() * 1e3)).collect();
    let against_single = {
        let mut parts = Vec::new();
        if !higher.is_empty() {
            parts.push(format!("higher than the single truck's at {}", listed(&higher)));
        }
        if !lower.is_empty() {
            parts.push(format!("lower at {}", listed(&lower)));
        }
        if !same.is_empty() {
            parts.push(format!("no different within the intervals at {}", listed(&same)));
        }
        parts.join(", ")
    };
    // Spacings at which the pair's R_sm is the single truck's (to 1e-6): the trucks never
    // load the probe together, so any difference in I is in R_dm.
    let alone: Vec<usize> = (0..SPACINGS.len())
        .filter(|&k| {
            (pairs[k].static_deflection() - single.static_deflection()).abs() <= 1e-6 * single.static_deflection()
        })
        .collect();
    let alone_text = if alone.is_empty() {
        String::new()
    } else {
        let xs: Vec<f64> = alone.iter().map(|&k| SPACINGS[k]).collect();
        let dm: Vec<String> = alone.iter().map(|&k| r_dm[k].clone()).collect();
        format!(
            " At {} the pair's R_sm equals the single truck's (the second truck adds nothing to the largest static deflection at mid-span), so there the difference in I is all in R_dm: {} mm against the single truck's {:.3} mm.",
            listed(&xs),
            dm.join(" / "),
            single.dynamic_deflection() * 1e3
        )
    };
    let all = || pairs.iter().chain([&single, &braking_pair, &braking_single]);
    let lifted: usize = all().map(|c| c.mc.lift_off_samples).sum();
    let total: usize = all().map(|c| c.mc.samples).sum();
    let marked_cells = all().filter(|c| c.invalid).count();
    let share = lifted as f64 / total as f64;
    let mut lift = if lifted == 0 {
        "No wheel left the road or the deck in any sample of this section.".to_string()
    } else {
        format!(
            "With unilateral tyres a wheel whose contact force would go negative flies until it lands (docs/contact.md): a wheel flew in {lifted} of {total} samples of this section ({:.1} %; last column of the spacing table){}.",
            100.0 * share,
            if share > super::LIFT_OFF_LIMIT {
                ", more than the 5 % beyond which the always-in-contact model is marked outside its validity"
            } else {
                ""
            }
        )
    };
    if marked_cells > 0 {
        lift.push_str(&format!(" {marked_cells} cells are marked {}.", vbi_plot::INVALID_MARK));
    }
    let effect = |whose: &str, d: f64, se: f64| match direction(d, se, "raises", "lowers") {
        w if w.starts_with("no difference") => {
            format!("leaves {whose} mean I unchanged within the intervals ({})", shown(d, se))
        }
        w => format!("{w} {whose} mean I by {}", shown(d, se)),
    };
    let contrast = match direction(dd.mean, dd.sem, "larger", "smaller") {
        w if w.starts_with("no difference") => "no difference within the intervals".to_string(),
        w => format!("{w} for the pair"),
    };
    let follower_stop = leader_stop - BRAKING_SPACING;
    let stops = if follower_stop > 0.0 { "both stop on the deck" } else { "the follower stops on the approach" };
    Ok(Section {
        heading: "Beyond the paper — several vehicles".into(),
        paragraphs: vec![
            format!(
                "The paper has one vehicle on the deck. vbi runs several (<code>[[vehicles]]</code>, docs/traffic.md): here two 5-DOF trucks in one lane, one behind the other, on the <b>Example 1 bridge</b> (a single span of 30 m on bearings, three modes, probe at mid-span), at a constant {SPEED} m/s on the Poor road (ISO C). The leader's front axle (and the single truck's) starts {RUN_UP} m up the approach and the follower's the spacing behind it, every truck at rest in static equilibrium: each has driven at least {RUN_UP} m of the rough road when it reaches the deck, so that the follower does not stand out merely by arriving more settled into its vibration (the section on the vehicle's state at entry shows how much that state moves I). Tyres are unilateral. The road is the <i>spatial</i> input, one profile in space under every wheel, so the follower drives over exactly the road the leader drove over (the time-domain inputs with Padé trailing wheels would give it an independent road). Each cell has {samples} samples ({SAMPLES_PER_REPORT_SAMPLE} × <code>--samples</code>); every cell uses the same seed, so sample k of every cell has the same road, and the differences below are taken sample by sample. Intervals are mean ± 1.96 SE; a difference is called a rise, a fall, higher or lower only when its interval excludes 0."
            ),
            format!(
                "<b>Against the spacing:</b> for two vehicles the static reference R_sm is the largest static deflection under both trucks' axle loads at their positions at every step (summary.json <code>static_reference</code> = \"{}\"), so the pair's I is relative to the pair's own R_sm. R_sm is {} mm for spacings {} m ({:.3} mm for the single truck) and the mean R_dm {} mm ({:.3} mm). The pair's mean I is {against_single}. Between neighbouring spacings it {}.{alone_text}",
                constant_pair.static_reference,
                r_sm.join(" / "),
                SPACINGS.map(|x| format!("{x}")).join(" / "),
                single.static_deflection() * 1e3,
                r_dm.join(" / "),
                single.dynamic_deflection() * 1e3,
                joined(&shape)
            ),
            format!(
                "<b>The leader braking</b> ({BRAKING_SPACING} m apart; the braking table and the last figure below): the leader's deceleration rises to {DECELERATION} m/s² over {RISE_TIME} s from x = {BRAKING_POSITION} m, and it stops with its front axle at x = {leader_stop:.1} m; the follower brakes at the same moment with the same deceleration, so the two stay {BRAKING_SPACING} m apart and {stops}. Load transfer is on (the truck's default). Braking {} ({} at constant speed, {} braking), and {} (it stops at x = {single_stop:.1} m). Braking's effect on the pair minus its effect on the single truck, per road sample: {} ({contrast}).",
                effect("the pair's", d_pair, se_pair),
                constant_pair.ci(),
                braking_pair.ci(),
                effect("the single truck's", d_single, se_single),
                shown(dd.mean, dd.sem),
            ),
            format!(
                "{lift} This section ran {} Monte Carlo cells of {samples} samples in {elapsed:.1} s.",
                SPACINGS.len() + 3
            ),
        ],
        figures: vec![fig_i, fig_r, fig_b],
        tables: vec![t_spacing, t_braking],
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A difference is a rise or a fall only when its 95 % interval excludes 0.
    #[test]
    fn a_difference_is_named_only_outside_its_interval() {
        assert_eq!(direction(0.020, 0.010, "rises", "falls"), "rises");
        assert_eq!(direction(-0.020, 0.010, "rises", "falls"), "falls");
        assert_eq!(direction(0.019, 0.010, "rises", "falls"), "no difference within the intervals");
        assert_eq!(direction(0.0, 0.0, "rises", "falls"), "no difference within the intervals");
        assert_eq!(listed(&[6.0, 10.0, 15.0]), "6, 10 and 15 m");
        assert_eq!(listed(&[45.0]), "45 m");
        assert_eq!(listed(&[]), "none");
    }

    /// The follower of the braking comparison brakes when the leader does, so the two keep
    /// their spacing: its braking position is the spacing behind the leader's, and it is
    /// not behind its own start.
    #[test]
    fn the_follower_brakes_with_the_leader() {
        let leader = entry("leader", 1, 0.0, -RUN_UP, Some(BRAKING_POSITION));
        let follower = entry("follower", 1, 0.0, -RUN_UP - BRAKING_SPACING, Some(BRAKING_POSITION - BRAKING_SPACING));
        assert!(leader.contains("start = -60.0") && leader.contains("position = 10.0"), "{leader}");
        assert!(follower.contains("start = -75.0") && follower.contains("position = -5.0"), "{follower}");
        assert!(BRAKING_POSITION - BRAKING_SPACING >= -RUN_UP - BRAKING_SPACING);
    }
}

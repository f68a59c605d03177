//! `vbi run`.

use std::path::Path;

use std::ops::ControlFlow;

use vbi::analysis::{MonteCarloResult, RunReport, probe_references};
use vbi::simulation::{MonteCarloOptions, Road};
use vbi::solve::StepPlan;
use vbi_output::{OutputDir, summary};

use vbi::analysis::{LiftOffSummary, Validity};

use crate::commands::notes;
use crate::console::say;
use crate::error::CliError;
use crate::load::{Ready, load, overrides};
use crate::progress;

/// Check the size of a Monte Carlo request before running it
/// ([`vbi_scenario::limits::check_sample_steps`], `VBI_MAX_SAMPLE_STEPS`).
pub fn check_size(samples: usize, steps: usize, dofs: usize) -> Result<(), CliError> {
    Ok(vbi_scenario::limits::check_sample_steps(samples, steps, dofs)?)
}

/// Human-readable lines describing a scenario and its plan.
/// The vehicle's heights, the load transfer at the run's largest deceleration (or
/// acceleration), the slope terms, the deck couple and the entry state.
fn longitudinal_lines(model: &vbi::model::Model, plan: &StepPlan) -> Vec<String> {
    let settings = model.longitudinal;
    let vehicle = &model.vehicle;
    let mut lines = Vec::new();
    let heights: Vec<String> = vehicle
        .masses
        .iter()
        .filter(|m| !m.height_name.is_empty())
        .map(|m| format!("{} = {} m", m.height_name, m.height))
        .collect();
    if !heights.is_empty() {
        lines.push(format!("heights:  {} (of each mass's centre above the road)", heights.join(", ")));
    }
    let peak = plan.schedule.acceleration.iter().copied().fold(0.0f64, |m, a| if a.abs() > m.abs() { a } else { m });
    let transfer = |a: f64| vehicle.steady_load_transfer(a);
    match (settings.load_transfer, transfer(if peak != 0.0 { peak } else { -1.0 })) {
        (true, Some(change)) => {
            let loads = vehicle.static_axle_loads(model.gravity);
            let what = if peak < 0.0 {
                format!("at the full deceleration {} m/s²", -peak)
            } else if peak > 0.0 {
                format!("at the full acceleration {peak} m/s²")
            } else {
                "per 1 m/s² of deceleration (this run has none)".to_string()
            };
            lines.push(format!(
                "load transfer: on; {what}, steady state: front {:+.2} kN ({:+.1} % of G1), rear {:+.2} kN",
                change[0] / 1e3,
                100.0 * change[0] / loads[0],
                change[1] / 1e3
            ));
        }
        (true, None) => lines.push(format!("load transfer: on, but {} has no pitch DOF: no load moves", vehicle.name)),
        (false, _) => lines.push("load transfer: off".to_string()),
    }
    if settings.slope_inertia {
        lines.push("slope terms: on (the paper's m·s̈·y′ on the vehicle equations)".to_string());
    }
    if settings.surface_offset > 0.0 {
        let split = match settings.brake_front_share {
            Some(f) => format!("front axle {:.0} %", 100.0 * f),
            None => "in proportion to the static axle loads".to_string(),
        };
        lines.push(format!(
            "deck couple: surface {} m above the neutral axis; longitudinal force split {split}",
            settings.surface_offset
        ));
    }
    lines.push(format!(
        "entry:    {}",
        match model.entry {
            vbi::model::EntryState::Equilibrium =>
                "equilibrium (at rest in static equilibrium on the road under the wheels)",
            vbi::model::EntryState::Stationary =>
                "stationary (the random steady state of driving at the initial speed on the rough road)",
        }
    ));
    lines
}

pub fn describe(loaded: &Ready) -> Vec<String> {
    let (model, plan) = (loaded.simulation.model(), loaded.simulation.plan());
    let omega = model.bridge.angular_frequencies();
    let loads = model.vehicle.static_axle_loads(model.gravity);
    let mut lines = vec![
        format!("scenario: {} ({})", loaded.spec.name, loaded.source.origin),
        format!(
            "bridge:   {} span(s), total length {:.3} m, {} modes: ω = [{}] rad/s (f = [{}] Hz)",
            model.bridge.support_positions().len().saturating_sub(1),
            model.bridge.length(),
            omega.len(),
            omega.iter().map(|w| format!("{w:.3}")).collect::<Vec<_>>().join(", "),
            omega.iter().map(|w| format!("{:.3}", crate::commands::notes::hz(*w))).collect::<Vec<_>>().join(", ")
        ),
        format!(
            "vehicle:  {}, static axle loads [{}] kN (total {:.2} kN)",
            model.vehicle.name,
            loads.iter().map(|g| format!("{:.2}", g / 1e3)).collect::<Vec<_>>().join(", "),
            loads.iter().sum::<f64>() / 1e3
        ),
        format!(
            "run:      {} steps of {} s, {:.3} s simulated; {}front axle from {:.3} m to {:.3} m",
            plan.steps(),
            plan.coefficients.dt,
            plan.schedule.times.last().copied().unwrap_or(0.0),
            if model.traffic.is_some() { "vehicle 1's " } else { "" },
            plan.schedule.front_position.first().copied().unwrap_or(0.0),
            plan.schedule.front_position.last().copied().unwrap_or(0.0)
        ),
        format!("road:     {}", loaded.facts.description),
    ];
    if let Some(line) = hold_line(model) {
        lines.insert(lines.len() - 1, line);
    }
    if let Some(rms) = loaded.facts.rms {
        let mut line = format!("          RMS roughness {:.3} mm of the spectrum named", rms * 1e3);
        if let Some((c, other)) = &loaded.facts.rms_other_convention {
            line.push_str(&format!(" ({c} convention: {:.3} mm)", other * 1e3));
        }
        let realized = loaded.facts.rms_realized.unwrap_or(rms);
        let differs = (realized - rms).abs() > 1e-9 * rms;
        if !differs {
            line.push_str(", as realized by the inputs");
        }
        if let Some(seed) = loaded.facts.seed {
            line.push_str(&format!(", seed {seed}"));
        }
        lines.push(line);
        if differs {
            lines.push(format!(
                "          RMS roughness realized by the wheel inputs {:.3} mm: {}",
                realized * 1e3,
                loaded.facts.realized_spectrum.as_deref().unwrap_or("")
            ));
        }
    }
    match &model.traffic {
        None => {
            let start = lines.len();
            lines.extend(longitudinal_lines(model, plan));
            if !loaded.spec.entry_explicit
                && let Some(line) = lines[start..].iter_mut().find(|l| l.starts_with("entry:"))
            {
                line.push_str("; the default for this road and vehicle (vehicle.entry_state not given)");
            }
        }
        Some(traffic) => lines.extend(traffic_lines(model, traffic, plan)),
    }
    lines
}

/// The hold after a stop on the deck and how it was chosen, when the run ends by it
/// (`hold:` line of `vbi check` and `vbi run`); `None` when no vehicle stops on the deck
/// or `duration` is set.
fn hold_line(model: &vbi::model::Model) -> Option<String> {
    if !model.ends_after_stop() {
        return None;
    }
    let hold = model.hold_after_stop().ok()?;
    let why = match hold.source {
        vbi::motion::HoldSource::Given => "given (hold_after_stop)".to_string(),
        source => format!(
            "default: the longer of {} periods of bridge mode 1 ({:.3} s each) and {} of the vehicle's slowest mode \
             on a rigid road ({}); set by the {}",
            vbi::motion::HOLD_BRIDGE_PERIODS,
            hold.bridge_period.unwrap_or(f64::NAN),
            vbi::motion::HOLD_VEHICLE_PERIODS,
            hold.vehicle_period.map_or("none: no vehicle DOFs".to_string(), |t| format!("{t:.3} s each")),
            source.name()
        ),
    };
    Some(format!("hold:     the run ends {:.3} s after the stop on the deck; {why}", hold.seconds))
}

/// Every vehicle of a `[[vehicles]]` scenario: its model, lane, direction, axle loads,
/// start and when it is on the deck; and how many are on the deck at most.
fn traffic_lines(model: &vbi::model::Model, traffic: &vbi::traffic::Traffic, plan: &StepPlan) -> Vec<String> {
    let length = model.bridge.length();
    let occupancy = vbi::traffic::occupancy(&plan.schedule, length);
    let lanes: std::collections::BTreeSet<u32> = traffic.vehicles.iter().map(|v| v.lane).collect();
    let mut lines = vec![format!(
        "vehicles: {} in {} lane(s); at most {} on the deck at once (first at t = {:.3} s)",
        traffic.vehicles.len(),
        lanes.len(),
        occupancy.most_on_deck,
        occupancy.most_on_deck_time
    )];
    for (k, v) in traffic.vehicles.iter().enumerate() {
        let loads = v.vehicle.static_axle_loads(model.gravity);
        let window = match occupancy.on_deck[k] {
            Some((a, b)) => format!("on the deck t = {a:.3}–{b:.3} s"),
            None => "never on the deck".to_string(),
        };
        let transfer = if v.longitudinal.load_transfer && v.vehicle.pitch_dof.is_some() { "on" } else { "off" };
        lines.push(format!(
            "  {}: {}, lane {}, {}, start x = {:.3} m, {} m/s, axle loads [{}] kN, load transfer {transfer}; {window}",
            v.name,
            v.vehicle.name,
            v.lane,
            v.direction.name(),
            v.deck_position(v.motion.start, length),
            v.motion.initial_speed,
            loads.iter().map(|g| format!("{:.2}", g / 1e3)).collect::<Vec<_>>().join(", ")
        ));
    }
    lines
        .push("entry:    equilibrium (each vehicle at rest in static equilibrium on the road under its wheels)".into());
    lines
}

/// Warn (stderr) when the time step is coarse for the kept modes or the vehicle.
pub fn time_step_warnings(model: &vbi::model::Model, dt: f64) {
    let highest_bridge = model.bridge.angular_frequencies().iter().copied().fold(0.0, f64::max);
    let highest_vehicle = model.vehicle.natural_frequencies_on_rigid_road().iter().copied().fold(0.0, f64::max);
    for (what, omega) in
        [("the highest kept bridge mode", highest_bridge), ("the vehicle's highest mode", highest_vehicle)]
    {
        if omega > 0.0 {
            let period = 2.0 * std::f64::consts::PI / omega;
            if dt > period / 10.0 {
                eprintln!(
                    "warning: solver.time_step = {dt} s is coarser than 1/10 of the period of {what} ({period:.5} s); \
                     results may be inaccurate"
                );
            }
        }
    }
}

fn print_single(report: &RunReport, validity: &Validity) -> Result<(), CliError> {
    for p in &report.probes {
        say!(
            "probe x = {:.3} m: R_sm = {:.4} mm (FE {:.4} mm), R_dm = {:.4} mm, I = {:.4}; moment I = {:.4}{}",
            p.position,
            p.reference.max_deflection * 1e3,
            p.reference.max_deflection_fe * 1e3,
            p.max_dynamic_deflection * 1e3,
            p.impact_factor,
            p.moment_impact_factor,
            notes::mark(validity)
        );
    }
    print_lift_off(report)?;
    notes::print_validity(validity)
}

fn print_lift_off(report: &RunReport) -> Result<(), CliError> {
    print_lift_off_of(report, "")
}

/// Sample 0's lift-off events after a Monte Carlo summary (when it has any), labelled
/// as sample 0's (its history is history.csv) so that they do not read as the whole
/// study's.
fn print_sample_lift_off(report: &RunReport) -> Result<(), CliError> {
    if report.contact.is_none() && !report.lift_off.is_empty() {
        print_lift_off_of(report, "sample 0 (history.csv): ")?;
    }
    Ok(())
}

/// Lift-off over the samples of a Monte Carlo study (linear contact).
fn print_study_lift_off(lift: &LiftOffSummary) -> Result<(), CliError> {
    if lift.samples_with_lift_off == 0 {
        say!("lift-off: none in {} samples (every contact force stayed positive)", lift.samples);
        return Ok(());
    }
    say!(
        "samples with lift-off: {} of {} ({:.2} %); first at t = {:.4} s",
        lift.samples_with_lift_off,
        lift.samples,
        100.0 * lift.share,
        lift.first_time.unwrap_or(f64::NAN)
    );
    if let Some(w) = &lift.most_negative {
        say!(
            "  most negative contact force: {:.2} kN in sample {} (first lift-off at t = {:.4} s, {:.4} s with negative force)",
            w.min_contact_force / 1e3,
            w.sample,
            w.first_time,
            w.time
        );
    }
    if let Some(w) = &lift.longest {
        say!(
            "  longest lift-off: {:.4} s ({} time points) in sample {} (min force {:.2} kN)",
            w.time,
            w.points,
            w.sample,
            w.min_contact_force / 1e3
        );
    }
    Ok(())
}

fn print_lift_off_of(report: &RunReport, prefix: &str) -> Result<(), CliError> {
    if let Some(contact) = &report.contact {
        return print_separations(contact);
    }
    if report.lift_off.is_empty() {
        say!("{prefix}lift-off: none (every contact force stayed positive)");
    }
    for e in &report.lift_off {
        say!(
            "{prefix}lift-off: wheel {} ({}) first at t = {:.4} s, {} steps with negative contact force (min {:.1} N) — the linear contact model is invalid there",
            e.wheel + 1,
            e.wheel_name,
            e.first_time,
            e.steps,
            e.min_force
        );
    }
    Ok(())
}

/// "p05 0.0927 [0.0813, 0.1061], p50 …": the four fractiles with their intervals ("–∞"
/// or "∞" for a side the sample count cannot bound).
fn fractiles(s: &vbi::analysis::SummaryStats) -> String {
    let side = |b: Option<f64>, open: &str| b.map_or(open.to_string(), |v| format!("{v:.4}"));
    let i = &s.intervals;
    [("p05", s.p05, &i.p05), ("p50", s.p50, &i.p50), ("p95", s.p95, &i.p95), ("p99", s.p99, &i.p99)]
        .iter()
        .map(|(name, v, q)| format!("{name} {v:.4} [{}, {}]", side(q.lower, "−∞"), side(q.upper, "∞")))
        .collect::<Vec<_>>()
        .join(", ")
}

fn print_monte_carlo(mc: &MonteCarloResult, lift: &LiftOffSummary, validity: &Validity) -> Result<(), CliError> {
    say!("Monte Carlo: {} samples (mean ± SE: the standard error of the mean, std/√n)", mc.samples);
    for p in &mc.probes {
        let s = &p.impact_factor;
        let r = &p.max_dynamic_deflection;
        say!(
            "probe x = {:.3} m: R_sm = {:.4} mm, R_dm = {:.4} ± {:.4} mm; I = {:.4} ± {:.4}{}, std {:.4}, p05–p95 [{:.4}, {:.4}] of the samples; moment I = {:.4} ± {:.4}",
            p.position,
            p.reference.max_deflection * 1e3,
            r.mean * 1e3,
            r.sem * 1e3,
            s.mean,
            s.sem,
            notes::mark(validity),
            s.std,
            s.p05,
            s.p95,
            p.moment_impact_factor.mean,
            p.moment_impact_factor.sem
        );
        say!("probe x = {:.3} m: fractiles of I with 95 % order-statistic intervals: {}", p.position, fractiles(s));
    }
    if mc.per_sample.first().is_some_and(|s| s.contact.is_some()) {
        let summary = summary::separation_summary(mc);
        for w in &summary.wheels {
            say!(
                "separations (unilateral contact): wheel {} in {} of {} samples ({:.1} %), mean time in flight {:.4} s, largest landing force {:.2} kN",
                w.wheel,
                w.samples_with_separation,
                mc.samples,
                100.0 * w.samples_with_separation as f64 / mc.samples as f64,
                w.mean_time_off,
                w.max_landing_force / 1e3
            );
        }
        say!(
            "contact iterations: {} re-solves, {} steps unresolved after {} iterations, {} contact-pattern maps built",
            summary.iterations,
            summary.unresolved_steps,
            vbi::solve::contact::MAX_CONTACT_ITERATIONS,
            mc.contact_maps
        );
        return Ok(());
    }
    print_study_lift_off(lift)
}

fn print_separations(contact: &vbi::solve::contact::ContactRecord) -> Result<(), CliError> {
    if contact.separations.iter().all(|&n| n == 0) {
        say!("separations: none (unilateral contact; every wheel stayed on the road)");
    }
    for (j, &count) in contact.separations.iter().enumerate() {
        if count > 0 {
            say!(
                "separations: wheel {} left the road {count} time(s), {:.4} s in flight, largest landing force {:.2} kN (unilateral contact)",
                j + 1,
                contact.time_off[j],
                contact.landing_force[j] / 1e3
            );
        }
    }
    Ok(())
}

/// `vbi run SCENARIO [--out DIR] [--samples N] [--seed S] [--quiet]`.
///
/// Order: read and validate (exit 2), size and memory checks (exit 2), the output
/// directory checked and its staging directory created (exit 1 if it cannot be), and
/// only then the step plan and the samples.
pub fn run(
    arg: &str,
    out: Option<&Path>,
    samples: Option<u64>,
    seed: Option<u64>,
    quiet: bool,
    covariance: bool,
    sample_range: Option<std::ops::Range<usize>>,
) -> Result<(), CliError> {
    let ov = overrides(samples, seed)?;
    if let Some(dir) = out {
        notes::check_out_dir(dir)?;
    }
    if sample_range.is_some() && out.is_none() {
        return Err(CliError::input("--sample-range writes one part of a study for `vbi merge`: give --out DIR"));
    }
    let loaded = load(arg, &ov)?;
    if !loaded.spec.sweep.is_empty() {
        eprintln!(
            "notice: `{arg}` has a [sweep] table ({}): `vbi run` ignores it and runs the base case only; \
             `vbi sweep {arg}` runs the grid",
            loaded.spec.sweep.iter().map(|a| a.path.as_str()).collect::<Vec<_>>().join(", ")
        );
    }
    let model = &loaded.model;
    crate::commands::limits::check_plan_size(&loaded)?;
    let (plan_bytes, steps) = crate::commands::limits::plan_estimate(model)?;
    let wants_covariance = covariance || loaded.analysis() == Some(vbi_scenario::road::AnalysisMethod::Covariance);
    let samples_n = loaded.spec.samples;
    if let Some(range) = &sample_range {
        check_part_request(&loaded, range, samples_n, wants_covariance)?;
    }
    // The impact factor divides by the static deflection: refuse a run where it cannot
    // mean anything before any work.
    crate::commands::limits::check_references(model, &probe_references(model))?;
    if !wants_covariance {
        // A part (--sample-range) is checked against its own work: its samples, not the
        // whole study's (issue 29: a 64-sample part of a 4e7-sample study was refused for
        // memory, and every part of a 1e8-sample study by the work cap). `vbi merge`
        // checks the whole study's memory.
        let samples_n = sample_range.as_ref().map_or(samples_n, |r| r.len());
        let dofs = model.vehicle.dof_count() + model.bridge.mode_count();
        check_size(samples_n, steps as usize, dofs)?;
        let np = model.probes.len().max(1);
        let per_sample = crate::commands::limits::sample_bytes(np, out.is_some());
        vbi_scenario::limits::check_study_memory(
            plan_bytes,
            steps,
            samples_n,
            per_sample,
            np,
            model.wheel_count(),
            rayon::current_num_threads(),
            "lower `road.samples` (or --samples), or raise `solver.time_step`",
        )?;
    } else {
        vbi_scenario::limits::check_covariance_memory(plan_bytes)?;
    }
    let mut output = match out {
        Some(dir) => {
            let mut o = OutputDir::create(dir)?;
            let mut given = serde_json::Map::new();
            if let Some(n) = samples {
                given.insert("samples".into(), n.into());
            }
            if let Some(s) = seed {
                given.insert("seed".into(), s.into());
            }
            if let Some(r) = &sample_range {
                given.insert("sample_range".into(), format!("{}..{}", r.start, r.end).into());
            }
            let mut effective_ov = ov.clone();
            if covariance {
                given.insert("analysis".into(), "covariance".into());
                effective_ov.push(("road.analysis".into(), toml::Value::String("covariance".into())));
            }
            o.set_provenance(
                serde_json::Value::Object(given),
                Some(vbi_scenario::effective_text(&loaded.source.text, &effective_ov)),
            );
            Some(o)
        }
        None => None,
    };
    let loaded = loaded.simulation(quiet)?;
    let simulation = &loaded.simulation;
    if wants_covariance {
        return run_covariance(&loaded, output);
    }
    let samples = samples_n;
    time_step_warnings(simulation.model(), simulation.plan().coefficients.dt);
    let warnings = notes::warnings(&loaded.spec, simulation);
    for line in describe(&loaded) {
        say!("{line}");
    }
    if let Some(range) = sample_range {
        let output = output.take().ok_or_else(|| CliError::input("--sample-range needs --out DIR"))?;
        return run_part(&loaded, samples, range, quiet, output);
    }
    let first = progress::spinner_while(quiet, "running sample 0", || simulation.run(0))?;
    let mc = if samples > 1 {
        let bar = progress::bar(samples as u64, quiet, "samples");
        let tick = |n: usize| {
            bar.inc(n as u64);
            ControlFlow::Continue(())
        };
        let result = simulation.monte_carlo(samples, &MonteCarloOptions { progress: Some(&tick) });
        bar.finish_and_clear();
        Some(result?)
    } else {
        None
    };
    report_study(&loaded, &first, mc.as_ref(), &warnings, output)
}

/// Print a study's results and, with an output directory, write and publish its files:
/// what `vbi run` and `vbi merge` share, so that a merged study writes exactly what one
/// run writes.
pub fn report_study(
    loaded: &Ready,
    first: &RunReport,
    mc: Option<&MonteCarloResult>,
    warnings: &[String],
    output: Option<OutputDir>,
) -> Result<(), CliError> {
    let simulation = &loaded.simulation;
    let mut output = output;
    crate::commands::limits::check_results(first, mc)?;
    let dt = simulation.plan().coefficients.dt;
    let lift = match mc {
        None => LiftOffSummary::of_run(first, 0, dt),
        Some(mc) => LiftOffSummary::of_monte_carlo(mc, dt),
    };
    let validity = lift.validity();
    match mc {
        None => print_single(first, &validity)?,
        Some(mc) => {
            print_monte_carlo(mc, &lift, &validity)?;
            print_sample_lift_off(first)?;
            notes::print_validity(&validity)?;
        }
    }
    notes::print_codes(simulation)?;
    if let Some(mut output) = output.take() {
        let mut summary = match mc {
            None => summary::single_summary(&loaded.spec.name, simulation, &loaded.facts, first),
            Some(mc) => summary::monte_carlo_summary(&loaded.spec.name, simulation, &loaded.facts, mc, first),
        };
        summary::add_study_notes(
            &mut summary,
            simulation,
            &loaded.facts,
            &summary::StudyNotes { lift_off: Some(&lift), validity: &validity, warnings },
        );
        output.write("history.csv", summary::history_csv(simulation, first).as_bytes())?;
        if let Some(mc) = mc {
            output.write("samples.csv", summary::samples_csv(mc).as_bytes())?;
            output.write(
                "envelope.csv",
                summary::envelope_csv(&mc.time, &mc.front_position, &mc.envelope_mean, &mc.envelope_std).as_bytes(),
            )?;
        }
        let text = serde_json::to_string_pretty(&summary).map_err(|e| CliError::runtime(e.to_string()))?;
        output.write("summary.json", text.as_bytes())?;
        let dir = output.target().to_path_buf();
        output.publish(Some(&loaded.source.text), loaded.facts.seed)?;
        say!("wrote {}", dir.display());
    }
    Ok(())
}

/// `vbi run` with `analysis = "covariance"` (or `--covariance`).
fn run_covariance(loaded: &Ready, out: Option<OutputDir>) -> Result<(), CliError> {
    use vbi::analysis::CovarianceSettings;
    let simulation = &loaded.simulation;
    let (vbi_scenario::RoadSettings::Random(settings), Road::Random(_)) = (&loaded.spec.road, simulation.road()) else {
        return Err(CliError::input(
            "covariance analysis needs a random road: add a [road] table with a class or coefficient",
        ));
    };
    let plan = simulation.plan();
    time_step_warnings(simulation.model(), plan.coefficients.dt);
    let warnings = notes::warnings(&loaded.spec, simulation);
    for line in describe(loaded) {
        say!("{line}");
    }
    let references = simulation.references();
    let cov_settings = CovarianceSettings {
        characteristic_k: settings.characteristic_k,
        pade_order: settings.pade_order,
        maximum_method: settings.maximum_method,
        ..Default::default()
    };
    let started = std::time::Instant::now();
    let cov = progress::spinner_while(false, "propagating the covariance", || simulation.covariance(&cov_settings))
        .map_err(|e| CliError::input(format!("road.analysis = \"covariance\": {e}")))?;
    let elapsed = started.elapsed().as_secs_f64();
    say!(
        "covariance propagation: {} states ({} road-filter states), {} steps in {:.2} ms",
        cov.state_dimension,
        cov.filter_dimension,
        plan.steps(),
        elapsed * 1e3
    );
    let validity = vbi::analysis::covariance_validity(&cov.min_contact_reliability_index);
    for (p, r) in references.iter().enumerate() {
        let max_std = cov.std_deflection[p].iter().copied().fold(0.0, f64::max);
        say!(
            "probe x = {:.3} m: R_sm = {:.4} mm, max std of deflection {:.4} mm; characteristic I (k = {}) = {:.4}{}; moment {:.4}",
            r.probe,
            r.max_deflection * 1e3,
            max_std * 1e3,
            cov.characteristic_k,
            cov.characteristic_impact_factor[p],
            notes::mark(&validity),
            cov.characteristic_moment_impact_factor[p]
        );
    }
    say!("note: {}", summary::CHARACTERISTIC_NOTE);
    for (p, r) in references.iter().enumerate() {
        for (what, d) in
            [("I", &cov.impact_factor_distribution[p]), ("moment I", &cov.moment_impact_factor_distribution[p])]
        {
            say!(
                "probe x = {:.3} m: distribution of the maximum ({}), {what}: p05 {:.4}, p50 {:.4}, p95 {:.4}, p99 {:.4}, mean {:.4}",
                r.probe,
                d.maximum.method.name(),
                d.p05,
                d.p50,
                d.p95,
                d.p99,
                d.mean
            );
        }
    }
    say!("note: {}", summary::MAXIMUM_NOTE);
    notes::print_validity(&validity)?;
    notes::print_codes(simulation)?;
    let first = progress::spinner_while(false, "running sample 0", || simulation.run(0))?;
    if let Some(mut output) = out {
        output.write("history.csv", summary::history_csv(simulation, &first).as_bytes())?;
        output.write(
            "envelope.csv",
            summary::envelope_csv(&cov.time, &cov.front_position, &cov.mean_deflection, &cov.std_deflection).as_bytes(),
        )?;
        output.write("covariance.csv", summary::covariance_csv(&cov).as_bytes())?;
        output.write("maximum.csv", summary::maximum_csv(simulation, &cov).as_bytes())?;
        let mut summary = summary::covariance_summary(&loaded.spec.name, simulation, &loaded.facts, &cov, &first);
        summary::add_study_notes(
            &mut summary,
            simulation,
            &loaded.facts,
            &summary::StudyNotes { lift_off: None, validity: &validity, warnings: &warnings },
        );
        let text = serde_json::to_string_pretty(&summary).map_err(|e| CliError::runtime(e.to_string()))?;
        output.write("summary.json", text.as_bytes())?;
        let dir = output.target().to_path_buf();
        output.publish(Some(&loaded.source.text), loaded.facts.seed)?;
        say!("wrote {}", dir.display());
    }
    Ok(())
}

/// Refuse a `--sample-range` that cannot give a part (before any work): covariance, a
/// single run, a range outside 0..N or off the reduction blocks, unilateral contact.
fn check_part_request(
    loaded: &crate::load::Loaded,
    range: &std::ops::Range<usize>,
    samples: usize,
    covariance: bool,
) -> Result<(), CliError> {
    if covariance {
        return Err(CliError::input(
            "--sample-range splits a Monte Carlo study; a covariance run has no samples to split",
        ));
    }
    if samples < 2 {
        return Err(CliError::input(format!(
            "--sample-range splits a Monte Carlo study, but the scenario runs {samples} sample(s): give --samples N"
        )));
    }
    vbi::analysis::monte_carlo::check_sample_range(samples, range)
        .map_err(|e| CliError::input(format!("--sample-range {}..{}: {e}", range.start, range.end)))?;
    if loaded.model.contact == vbi::model::ContactModel::Unilateral {
        return Err(CliError::input(
            "--sample-range cannot split a study with vehicle.contact = \"unilateral\" (the count of contact \
             maps it reports belongs to the whole run): run it whole",
        ));
    }
    Ok(())
}

/// `vbi run --sample-range A..B --out DIR`: samples A..B of the N-sample study, written
/// as a part (part.json, part_samples.csv, part_envelope.bin; vbi_output::part).
fn run_part(
    loaded: &Ready,
    samples: usize,
    range: std::ops::Range<usize>,
    quiet: bool,
    mut output: OutputDir,
) -> Result<(), CliError> {
    use vbi_output::part;
    let simulation = &loaded.simulation;
    let bar = progress::bar(range.len() as u64, quiet, "samples");
    let tick = |n: usize| {
        bar.inc(n as u64);
        ControlFlow::Continue(())
    };
    let result = simulation.monte_carlo_part(samples, range.clone(), &MonteCarloOptions { progress: Some(&tick) });
    bar.finish_and_clear();
    let part_result = result?;
    let probes = simulation.model().probes.len();
    let points = simulation.plan().schedule.point_count();
    let effective = output.effective_scenario().unwrap_or_default();
    let meta = part::part_meta(
        &part_result,
        loaded.facts.seed,
        &vbi_output::transaction::sha256_hex(&effective),
        &loaded.spec.name,
        probes,
        points,
    );
    output.write(part::PART_SAMPLES, part::part_samples_csv(&part_result, probes).as_bytes())?;
    output.write(part::PART_ENVELOPE, &part::part_envelope_bytes(&part_result))?;
    let text = serde_json::to_string_pretty(&meta).map_err(|e| CliError::runtime(e.to_string()))?;
    output.write(part::PART_META, text.as_bytes())?;
    let dir = output.target().to_path_buf();
    output.publish(Some(&loaded.source.text), loaded.facts.seed)?;
    say!(
        "wrote part {}..{} of {samples} samples to {} (merge the parts with `vbi merge`)",
        range.start,
        range.end,
        dir.display()
    );
    Ok(())
}

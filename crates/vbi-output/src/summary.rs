//! summary.json, history.csv, samples.csv, envelope.csv and covariance.csv.

use serde_json::{Value, json};
use vbi::analysis::{CovarianceResult, MonteCarloResult, ProbeResult, RunReport, SummaryStats};
use vbi::simulation::Simulation;

pub use crate::road_facts::RoadFacts;

fn stats_json(s: &SummaryStats) -> Value {
    let interval = |i: &vbi::analysis::monte_carlo::QuantileInterval| json!([i.lower, i.upper]);
    json!({"mean": s.mean, "std": s.std, "sem": s.sem, "p05": s.p05, "p50": s.p50,
           "p95": s.p95, "min": s.min, "max": s.max,
           "p99": s.p99,
           "p05_interval": interval(&s.intervals.p05),
           "p50_interval": interval(&s.intervals.p50),
           "p95_interval": interval(&s.intervals.p95),
           "p99_interval": interval(&s.intervals.p99),
           "interval_confidence": vbi::analysis::monte_carlo::FRACTILE_CONFIDENCE})
}

fn probe_json(p: &ProbeResult) -> Value {
    json!({
        "position": p.position,
        "max_static_deflection": p.reference.max_deflection,
        "max_static_deflection_fe": p.reference.max_deflection_fe,
        "max_static_deflection_vehicle_position": p.reference.max_deflection_position,
        "max_dynamic_deflection": p.max_dynamic_deflection,
        "impact_factor": p.impact_factor,
        "static_moment": p.reference.extreme_moment,
        "static_moment_fe": p.reference.extreme_moment_fe,
        "max_dynamic_moment": p.extreme_dynamic_moment,
        "moment_impact_factor": p.moment_impact_factor,
        "max_deck_acceleration": p.max_deck_acceleration,
        "max_shear": p.max_shear,
    })
}

/// The common header of every summary.
fn header(name: &str, simulation: &Simulation, road: &RoadFacts) -> serde_json::Map<String, Value> {
    let (model, plan) = (simulation.model(), simulation.plan());
    let omega = model.bridge.angular_frequencies();
    let loads = model.vehicle.static_axle_loads(model.gravity);
    let mut m = serde_json::Map::new();
    m.insert("scenario".into(), json!(name));
    m.insert("vbi_version".into(), json!(env!("CARGO_PKG_VERSION")));
    m.insert("units".into(), json!("SI: m, kg, N, s; deflection positive down; moment sagging positive"));
    m.insert("angular_frequency".into(), json!(omega));
    m.insert("frequency_hz".into(), json!(omega.iter().map(|w| w / (2.0 * std::f64::consts::PI)).collect::<Vec<_>>()));
    m.insert("damping_ratio".into(), json!(model.bridge.damping_ratios()));
    // `vehicle` is vehicle 1 (the only one without [[vehicles]]).
    let first = model.traffic.as_ref().map(|t| &t.vehicles[0]);
    let vehicle = first.map_or(&model.vehicle, |v| &v.vehicle);
    let longitudinal = first.map_or(model.longitudinal, |v| v.longitudinal);
    let loads_1 = if first.is_some() { vehicle.static_axle_loads(model.gravity) } else { loads.clone() };
    m.insert(
        "vehicle".into(),
        json!({
            "model": vehicle.name,
            "static_axle_loads": loads_1,
            "total_weight": loads_1.iter().sum::<f64>(),
            "wheel_offsets": vehicle.wheels.iter().map(|w| w.offset).collect::<Vec<_>>(),
            "load_transfer": longitudinal.load_transfer,
            "heights": vehicle.masses.iter().filter(|m| !m.height_name.is_empty())
                .map(|m| (m.height_name.to_string(), json!(m.height))).collect::<serde_json::Map<_, _>>(),
            "load_transfer_moment_per_acceleration": vehicle.pitch_dof.map(|p| vehicle.load_transfer_force()[p]),
            "slope_inertia": longitudinal.slope_inertia,
            "brake_front_share": longitudinal.brake_front_share,
            "entry_state": model.entry.name(),
            "contact": model.contact.name(),
        }),
    );
    m.insert("vehicles".into(), vehicles_json(model, plan));
    m.insert(
        "static_reference".into(),
        json!(if model.traffic.is_some() { STATIC_REFERENCE_TRAFFIC } else { STATIC_REFERENCE_SINGLE }),
    );
    m.insert("bridge".into(), json!({ "surface_offset": model.longitudinal.surface_offset }));
    m.insert(
        "run".into(),
        json!({
            "time_step": plan.coefficients.dt,
            "steps": plan.steps(),
            "duration": plan.schedule.times.last(),
            "hold_after_stop": hold_json(model),
            "beta": plan.coefficients.beta,
            "gamma": plan.coefficients.gamma,
        }),
    );
    m.insert(
        "road".into(),
        json!({
            "description": road.description,
            "input": road.input,
            "rms_roughness": road.rms,
            "rms_roughness_other_convention": road.rms_other_convention.as_ref().map(|(c, v)| json!({"convention": c, "rms": v})),
            "seed": road.seed,
            "trailing": road.trailing,
        }),
    );
    m.insert("seed".into(), json!(road.seed));
    m
}

/// summary.json `run.hold_after_stop`: the hold after a stop on the deck, s
/// (`seconds`), what chose it (`source`: "given", or the default rule's "bridge mode 1"
/// or "vehicle's slowest mode"), the periods the rule compared (s; null for a given
/// hold) and whether this run ended by it (`ends_run`: a vehicle stopped on the deck
/// and no `duration` was set). Null if the hold cannot be resolved.
fn hold_json(model: &vbi::model::Model) -> Value {
    match model.hold_after_stop() {
        Ok(hold) => json!({
            "seconds": hold.seconds,
            "source": hold.source.name(),
            "bridge_period": hold.bridge_period,
            "vehicle_period": hold.vehicle_period,
            "ends_run": model.ends_after_stop(),
        }),
        Err(_) => Value::Null,
    }
}

/// summary.json `static_reference` of one vehicle: R_sm is the largest static response
/// over a crawl scan of the vehicle's axle loads across the deck (at most 1 cm apart).
pub const STATIC_REFERENCE_SINGLE: &str = "single vehicle, crawl scan";

/// summary.json `static_reference` of several vehicles: R_sm is the largest static
/// response under every vehicle's static axle loads at their positions, at every step.
pub const STATIC_REFERENCE_TRAFFIC: &str = "all vehicles, every step";

/// summary.json `vehicles`: every vehicle with its name, model, lane, direction,
/// static axle loads (N) and wheel indices (1-based, as in the history's
/// `contact_force_j`); one entry without [[vehicles]].
fn vehicles_json(model: &vbi::model::Model, plan: &vbi::solve::StepPlan) -> Value {
    let length = model.bridge.length();
    let occupancy = vbi::traffic::occupancy(&plan.schedule, length);
    let window = |k: usize| occupancy.on_deck.get(k).copied().flatten().map(|(a, b)| json!([a, b]));
    match &model.traffic {
        None => {
            let loads = model.vehicle.static_axle_loads(model.gravity);
            json!([{
                "name": "vehicle 1",
                "model": model.vehicle.name,
                "lane": 1,
                "direction": "forward",
                "start": model.motion.start,
                "static_axle_loads": loads,
                "wheels": (1..=loads.len()).collect::<Vec<_>>(),
                "on_deck": window(0),
            }])
        }
        Some(traffic) => Value::Array(
            traffic
                .vehicles
                .iter()
                .zip(traffic.placements())
                .enumerate()
                .map(|(k, (v, p))| {
                    json!({
                        "name": v.name,
                        "model": v.vehicle.name,
                        "lane": v.lane,
                        "direction": v.direction.name(),
                        "start": v.deck_position(v.motion.start, length),
                        "static_axle_loads": v.vehicle.static_axle_loads(model.gravity),
                        "wheels": (p.wheels.start + 1..=p.wheels.end).collect::<Vec<_>>(),
                        "on_deck": window(k),
                    })
                })
                .collect(),
        ),
    }
}

/// The history columns of every vehicle of a [[vehicles]] run, after all others:
/// `position_k` (front axle x, m) and `speed_k` (m/s along its direction of travel)
/// for vehicles k = 1, 2, …; none for one vehicle (whose columns are
/// `front_axle_position` and `speed`).
pub fn vehicle_history_columns(plan: &vbi::solve::StepPlan) -> Vec<(String, Vec<f64>)> {
    let mut columns = Vec::new();
    for (k, track) in plan.schedule.vehicles.iter().enumerate() {
        columns.push((format!("position_{}", k + 1), track.front_position.clone()));
        columns.push((format!("speed_{}", k + 1), track.speed.clone()));
    }
    columns
}

/// Unilateral contact over a Monte Carlo run, per wheel.
pub struct SeparationSummary {
    /// Per wheel.
    pub wheels: Vec<WheelSeparation>,
    /// Re-solves beyond the first over all samples and steps.
    pub iterations: usize,
    /// Steps whose pattern did not settle.
    pub unresolved_steps: usize,
}

/// One wheel's separations over the samples.
pub struct WheelSeparation {
    /// Wheel number (1 = front).
    pub wheel: usize,
    /// Samples in which it left the road at least once.
    pub samples_with_separation: usize,
    /// Mean over samples of its time in flight, s.
    pub mean_time_off: f64,
    /// Mean over samples of its number of separations.
    pub mean_separations: f64,
    /// Largest contact force after a landing over all samples, N.
    pub max_landing_force: f64,
}

/// The separation statistics of a unilateral-contact Monte Carlo run.
pub fn separation_summary(mc: &MonteCarloResult) -> SeparationSummary {
    let records: Vec<_> = mc.per_sample.iter().filter_map(|s| s.contact.as_ref()).collect();
    let wheels = records.first().map(|r| r.separations.len()).unwrap_or(0);
    let n = records.len().max(1) as f64;
    SeparationSummary {
        wheels: (0..wheels)
            .map(|j| WheelSeparation {
                wheel: j + 1,
                samples_with_separation: records.iter().filter(|r| r.separations[j] > 0).count(),
                mean_time_off: records.iter().map(|r| r.time_off[j]).sum::<f64>() / n,
                mean_separations: records.iter().map(|r| r.separations[j] as f64).sum::<f64>() / n,
                max_landing_force: records.iter().map(|r| r.landing_force[j]).fold(0.0, f64::max),
            })
            .collect(),
        iterations: records.iter().map(|r| r.iterations).sum(),
        unresolved_steps: records.iter().map(|r| r.unresolved_steps).sum(),
    }
}

fn separation_json(mc: &MonteCarloResult) -> Value {
    let s = separation_summary(mc);
    json!({
        "wheels": s.wheels.iter().map(|w| json!({
            "wheel": w.wheel,
            "samples_with_separation": w.samples_with_separation,
            "share_of_samples": w.samples_with_separation as f64 / mc.samples.max(1) as f64,
            "mean_time_off": w.mean_time_off,
            "mean_separations": w.mean_separations,
            "max_landing_force": w.max_landing_force,
        })).collect::<Vec<_>>(),
        "iterations": s.iterations,
        "unresolved_steps": s.unresolved_steps,
        "contact_maps": mc.contact_maps,
    })
}

fn single_separation_json(contact: &vbi::solve::contact::ContactRecord) -> Value {
    json!({
        "wheels": (0..contact.separations.len()).map(|j| json!({
            "wheel": j + 1,
            "separations": contact.separations[j],
            "time_off": contact.time_off[j],
            "landing_force": contact.landing_force[j],
        })).collect::<Vec<_>>(),
        "iterations": contact.iterations,
        "unresolved_steps": contact.unresolved_steps,
    })
}

/// summary.json of a single run.
pub fn single_summary(name: &str, simulation: &Simulation, road: &RoadFacts, report: &RunReport) -> Value {
    let mut m = header(name, simulation, road);
    m.insert("samples".into(), json!(1));
    m.insert("probes".into(), Value::Array(report.probes.iter().map(probe_json).collect()));
    m.insert("max_support_reactions".into(), json!(report.max_support_reactions));
    m.insert(
        "lift_off".into(),
        json!({
            "occurred": !report.lift_off.is_empty(),
            "events": report.lift_off.iter().map(|e| json!({
                "wheel": e.wheel + 1, "wheel_name": e.wheel_name, "first_time": e.first_time,
                "steps": e.steps, "min_contact_force": e.min_force})).collect::<Vec<_>>(),
            "samples_with_lift_off": usize::from(!report.lift_off.is_empty()),
        }),
    );
    if let Some(contact) = &report.contact {
        m.insert("separation".into(), single_separation_json(contact));
    }
    Value::Object(m)
}

/// summary.json of a Monte Carlo run. The plain fields of each probe
/// (`max_dynamic_deflection`, `impact_factor`, ...) hold the Monte Carlo means; the
/// `*_stats` objects hold the full statistics. `first_sample` is the report of
/// sample 0 (its lift-off events are listed).
pub fn monte_carlo_summary(
    name: &str,
    simulation: &Simulation,
    road: &RoadFacts,
    mc: &MonteCarloResult,
    first_sample: &RunReport,
) -> Value {
    let mut m = header(name, simulation, road);
    m.insert("samples".into(), json!(mc.samples));
    let probes = mc
        .probes
        .iter()
        .enumerate()
        .map(|(k, p)| {
            json!({
                "position": p.position,
                "max_static_deflection": p.reference.max_deflection,
                "max_static_deflection_fe": p.reference.max_deflection_fe,
                "max_static_deflection_vehicle_position": p.reference.max_deflection_position,
                "max_dynamic_deflection": p.max_dynamic_deflection.mean,
                "impact_factor": p.impact_factor.mean,
                "static_moment": p.reference.extreme_moment,
                "static_moment_fe": p.reference.extreme_moment_fe,
                "moment_impact_factor": p.moment_impact_factor.mean,
                "impact_factor_stats": stats_json(&p.impact_factor),
                "moment_impact_factor_stats": stats_json(&p.moment_impact_factor),
                "max_dynamic_deflection_stats": stats_json(&p.max_dynamic_deflection),
                "max_deck_acceleration_sample_0": first_sample.probes.get(k).map(|r| r.max_deck_acceleration),
                "max_shear_sample_0": first_sample.probes.get(k).map(|r| r.max_shear),
            })
        })
        .collect();
    m.insert("probes".into(), Value::Array(probes));
    m.insert("max_support_reactions_sample_0".into(), json!(first_sample.max_support_reactions));
    m.insert(
        "lift_off".into(),
        json!({
            "occurred": mc.lift_off_samples > 0,
            "samples_with_lift_off": mc.lift_off_samples,
            "events": first_sample.lift_off.iter().map(|e| json!({
                "sample": 0, "wheel": e.wheel + 1, "wheel_name": e.wheel_name, "first_time": e.first_time,
                "steps": e.steps, "min_contact_force": e.min_force})).collect::<Vec<_>>(),
        }),
    );
    if mc.per_sample.first().is_some_and(|s| s.contact.is_some()) {
        m.insert("separation".into(), separation_json(mc));
    }
    Value::Object(m)
}

/// One CSV field as RFC 4180 writes it: quoted when it holds a comma, a quote or a line
/// break, its quotes doubled. A vehicle named `truck, lane 1` names DOF columns with a
/// comma in them (issue 29, item 13: the header had 29 fields against 24 in the rows).
pub fn csv_field(text: &str) -> String {
    if text.contains([',', '"', '\n', '\r']) { format!("\"{}\"", text.replace('"', "\"\"")) } else { text.to_string() }
}

fn csv_number(x: f64) -> String {
    if x == 0.0 { "0".into() } else { format!("{x:.9e}") }
}

/// history.csv: time, front_axle_position, speed, deflection_k (m, down) per probe,
/// moment_k (N·m) per probe, contact_force_j (N) and elevation_j (m) per wheel, then
/// every DOF, then acceleration_k (m/s², down) per probe, shear_k (N) per probe,
/// reaction_s (N, up) per support and static_deflection_k (m, down) per probe.
pub fn history_csv(simulation: &Simulation, report: &RunReport) -> String {
    let (model, plan) = (simulation.model(), simulation.plan());
    let h = &report.history;
    let mut out = String::new();
    let mut cols = vec!["time".to_string(), "front_axle_position".into(), "speed".into()];
    for k in 1..=model.probes.len() {
        cols.push(format!("deflection_{k}"));
    }
    for k in 1..=model.probes.len() {
        cols.push(format!("moment_{k}"));
    }
    for j in 1..=plan.wheels() {
        cols.push(format!("contact_force_{j}"));
    }
    for j in 1..=plan.wheels() {
        cols.push(format!("elevation_{j}"));
    }
    cols.extend(plan.dof_names.iter().cloned());
    // Added after the DOFs, so that every earlier column keeps its position.
    for k in 1..=model.probes.len() {
        cols.push(format!("acceleration_{k}"));
    }
    // Also at the end, for the same reason.
    for k in 1..=h.shear.len() {
        cols.push(format!("shear_{k}"));
    }
    for s in 1..=h.reaction.len() {
        cols.push(format!("reaction_{s}"));
    }
    for k in 1..=h.static_deflection.len() {
        cols.push(format!("static_deflection_{k}"));
    }
    let tracks = vehicle_history_columns(plan);
    cols.extend(tracks.iter().map(|(name, _)| name.clone()));
    let header: Vec<String> = cols.iter().map(|c| csv_field(c)).collect();
    out.push_str(&header.join(","));
    out.push('\n');
    for n in 0..h.time.len() {
        let mut row =
            vec![format!("{:.6}", h.time[n]), format!("{:.6}", h.front_position[n]), format!("{:.6}", h.speed[n])];
        row.extend(h.deflection.iter().map(|d| csv_number(d[n])));
        row.extend(h.moment.iter().map(|d| csv_number(d[n])));
        row.extend(h.contact_force.iter().map(|d| csv_number(d[n])));
        row.extend(h.wheel_elevation.iter().map(|d| csv_number(d[n])));
        row.extend(h.dofs.iter().map(|d| csv_number(d[n])));
        row.extend(h.acceleration.iter().map(|d| csv_number(d[n])));
        row.extend(h.shear.iter().chain(&h.reaction).chain(&h.static_deflection).map(|d| csv_number(d[n])));
        row.extend(tracks.iter().map(|(_, values)| format!("{:.6}", values.get(n).copied().unwrap_or(f64::NAN))));
        out.push_str(&row.join(","));
        out.push('\n');
    }
    out
}

/// Length of one line of samples.csv, bytes (about 24 characters per number: the
/// sample index and the lift-off flag, then three numbers per probe).
pub fn samples_csv_line_bytes(probes: usize) -> f64 {
    24.0 + 72.0 * probes as f64
}

/// samples.csv: sample, then max_dynamic_deflection_k, impact_factor_k,
/// moment_impact_factor_k per probe, then lifted_off.
pub fn samples_csv(mc: &MonteCarloResult) -> String {
    let np = mc.probes.len();
    let mut cols = vec!["sample".to_string()];
    for k in 1..=np {
        cols.push(format!("max_dynamic_deflection_{k}"));
        cols.push(format!("impact_factor_{k}"));
        cols.push(format!("moment_impact_factor_{k}"));
    }
    cols.push("lifted_off".into());
    let mut out = cols.join(",");
    out.push('\n');
    for s in &mc.per_sample {
        let mut row = vec![s.index.to_string()];
        for p in 0..np {
            row.push(csv_number(s.max_dynamic_deflection[p]));
            row.push(csv_number(s.impact_factor[p]));
            row.push(csv_number(s.moment_impact_factor[p]));
        }
        row.push(u8::from(s.lifted_off).to_string());
        out.push_str(&row.join(","));
        out.push('\n');
    }
    out
}

/// envelope.csv: time, then mean_k, std_k per probe (deflection, m, down), then
/// front_axle_position.
pub fn envelope_csv(time: &[f64], front_position: &[f64], mean: &[Vec<f64>], std: &[Vec<f64>]) -> String {
    let np = mean.len();
    let mut cols = vec!["time".to_string()];
    for k in 1..=np {
        cols.push(format!("mean_{k}"));
        cols.push(format!("std_{k}"));
    }
    cols.push("front_axle_position".into());
    let mut out = cols.join(",");
    out.push('\n');
    for n in 0..time.len() {
        let mut row = vec![format!("{:.6}", time[n])];
        for p in 0..np {
            row.push(csv_number(mean[p][n]));
            row.push(csv_number(std[p][n]));
        }
        row.push(format!("{:.6}", front_position[n]));
        out.push_str(&row.join(","));
        out.push('\n');
    }
    out
}

/// covariance.csv: time, front_axle_position, then mean/std of the moment (N·m) per
/// probe and of the contact force (N) per wheel.
pub fn covariance_csv(cov: &CovarianceResult) -> String {
    let np = cov.mean_moment.len();
    let nw = cov.mean_contact_force.len();
    let mut cols = vec!["time".to_string(), "front_axle_position".to_string()];
    for k in 1..=np {
        cols.push(format!("mean_moment_{k}"));
        cols.push(format!("std_moment_{k}"));
    }
    for j in 1..=nw {
        cols.push(format!("mean_contact_force_{j}"));
        cols.push(format!("std_contact_force_{j}"));
    }
    let mut out = cols.join(",");
    out.push('\n');
    for n in 0..cov.time.len() {
        let mut row = vec![format!("{:.6}", cov.time[n]), format!("{:.6}", cov.front_position[n])];
        for p in 0..np {
            row.push(csv_number(cov.mean_moment[p][n]));
            row.push(csv_number(cov.std_moment[p][n]));
        }
        for j in 0..nw {
            row.push(csv_number(cov.mean_contact_force[j][n]));
            row.push(csv_number(cov.std_contact_force[j][n]));
        }
        out.push_str(&row.join(","));
        out.push('\n');
    }
    out
}

/// The label every report of the characteristic impact factor carries.
pub const CHARACTERISTIC_NOTE: &str = "characteristic impact factor = max_t(mean(t) + k·std(t))/R_sm − 1: a pointwise envelope of the exact time-varying statistics, not the distribution of the maximum over the run";

/// The label every report of the covariance-derived distribution of the maximum carries.
pub const MAXIMUM_NOTE: &str = "distribution of the maximum over the run from Rice's up-crossing rate of the exact moments of the response and its rate (rice-markov: two-state Markov hazard; rice-poisson: independent crossings); on Example 1 its p95 and p99 were within 1.6 % of 20 000 Monte Carlo samples, its median within 9.2 %, and p05 is poor (docs/covariance.md §4a)";

/// `impact_factor_distribution` of summary.json: fractiles and mean of I from the law of
/// the maximum, and the method that gave it.
fn distribution_json(d: &vbi::analysis::ImpactFactorDistribution) -> Value {
    json!({
        "method": d.maximum.method.name(),
        "p05": d.p05,
        "p50": d.p50,
        "p95": d.p95,
        "p99": d.p99,
        "mean": d.mean,
        "maximum": {
            "p05": d.maximum.p05,
            "p50": d.maximum.p50,
            "p95": d.maximum.p95,
            "p99": d.maximum.p99,
            "mean": d.maximum.mean,
        },
        "reference": d.reference,
    })
}

/// maximum.csv of a covariance run: for every probe and quantity (deflection in m,
/// moment in N·m in the sense of the static extreme), the level, P(max ≤ level) and I
/// at that level, on the law's 101-level grid.
pub fn maximum_csv(simulation: &Simulation, cov: &CovarianceResult) -> String {
    let mut s = String::from("probe,position,quantity,method,level,probability,impact_factor\n");
    for (p, r) in simulation.references().iter().enumerate() {
        for (quantity, d) in
            [("deflection", &cov.impact_factor_distribution[p]), ("moment", &cov.moment_impact_factor_distribution[p])]
        {
            for (level, probability) in d.maximum.levels.iter().zip(&d.maximum.probability) {
                s.push_str(&format!(
                    "{},{},{quantity},{},{},{},{}\n",
                    p + 1,
                    csv_number(r.probe),
                    d.maximum.method.name(),
                    csv_number(*level),
                    csv_number(*probability),
                    csv_number(d.impact_factor(*level))
                ));
            }
        }
    }
    s
}

/// summary.json of a covariance run.
pub fn covariance_summary(
    name: &str,
    simulation: &Simulation,
    road: &RoadFacts,
    cov: &CovarianceResult,
    first_sample: &RunReport,
) -> Value {
    let mut m = header(name, simulation, road);
    let references = simulation.references();
    m.insert("analysis".into(), json!("covariance"));
    m.insert("samples".into(), json!(0));
    m.insert("characteristic_k".into(), json!(cov.characteristic_k));
    m.insert("pade_order".into(), json!(cov.pade_order));
    m.insert("characteristic_note".into(), json!(CHARACTERISTIC_NOTE));
    let probes = references
        .iter()
        .enumerate()
        .map(|(p, r)| {
            let max_mean = cov.mean_deflection[p].iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let max_std = cov.std_deflection[p].iter().copied().fold(0.0, f64::max);
            json!({
                "position": r.probe,
                "max_static_deflection": r.max_deflection,
                "max_static_deflection_fe": r.max_deflection_fe,
                "static_moment": r.extreme_moment,
                "max_mean_deflection": max_mean,
                "max_std_deflection": max_std,
                "max_std_moment": cov.std_moment[p].iter().copied().fold(0.0, f64::max),
                "characteristic_impact_factor": cov.characteristic_impact_factor[p],
                "characteristic_moment_impact_factor": cov.characteristic_moment_impact_factor[p],
                "mean_impact_factor": vbi::analysis::impact_factor(max_mean, r.max_deflection),
                "impact_factor_distribution": distribution_json(&cov.impact_factor_distribution[p]),
                "moment_impact_factor_distribution": distribution_json(&cov.moment_impact_factor_distribution[p]),
            })
        })
        .collect();
    m.insert("probes".into(), Value::Array(probes));
    m.insert(
        "contact_force".into(),
        json!({
            "max_std": cov.std_contact_force.iter().map(|s| s.iter().copied().fold(0.0, f64::max)).collect::<Vec<_>>(),
            "min_reliability_index": cov.min_contact_reliability_index,
        }),
    );
    m.insert(
        "lift_off".into(),
        json!({
            "occurred": !first_sample.lift_off.is_empty(),
            "events": first_sample.lift_off.iter().map(|e| json!({
                "sample": 0, "wheel": e.wheel + 1, "wheel_name": e.wheel_name, "first_time": e.first_time,
                "steps": e.steps, "min_contact_force": e.min_force})).collect::<Vec<_>>(),
            "note": "events of one sample (sample 0); see contact_force.min_reliability_index (min over time of mean/std) for the covariance view",
        }),
    );
    Value::Object(m)
}

/// What a study adds to every summary.json (issue 15: "What a bridge engineer sees"):
/// the lift-off over the samples, whether the result is within the model's validity,
/// the plausibility warnings, the RMS roughness realized and the design codes' dynamic
/// allowances.
pub struct StudyNotes<'a> {
    /// Lift-off over the samples (`None` for covariance propagation).
    pub lift_off: Option<&'a vbi::analysis::LiftOffSummary>,
    /// Whether the impact factors are within the model's validity.
    pub validity: &'a vbi::analysis::Validity,
    /// Warnings of the scenario and its plausibility, one line each.
    pub warnings: &'a [String],
}

fn sample_lift_off_json(s: &vbi::analysis::SampleLiftOff) -> Value {
    json!({
        "sample": s.sample,
        "min_contact_force": s.min_contact_force,
        "time_points": s.points,
        "time_with_negative_force": s.time,
        "first_time": s.first_time,
    })
}

/// The design codes' allowances for `simulation`'s first frequency and axles.
pub fn code_impact_factors(simulation: &Simulation) -> vbi::design_codes::CodeImpactFactors {
    let model = simulation.model();
    let f1 = model.bridge.angular_frequencies().first().map(|w| w / (2.0 * std::f64::consts::PI)).unwrap_or(f64::NAN);
    vbi::design_codes::CodeImpactFactors::new(f1, model.vehicle.wheels.len())
}

/// Add the fields of [`StudyNotes`] to a summary made by [`single_summary`],
/// [`monte_carlo_summary`] or [`covariance_summary`]: `valid`, `validity_reason`,
/// `warnings`, `code_impact_factors`, `road.rms_roughness_realized` (with
/// `road.rms_roughness_realized_of` and `road.rms_roughness_of`), `valid` in every
/// probe, and in `lift_off`: `share_of_samples`, `first_time`, `most_negative_sample`,
/// `longest_sample`, `validity_share`.
pub fn add_study_notes(summary: &mut Value, simulation: &Simulation, road: &RoadFacts, notes: &StudyNotes<'_>) {
    let Value::Object(m) = summary else { return };
    m.insert("valid".into(), json!(notes.validity.valid));
    m.insert("validity_reason".into(), json!(notes.validity.reason));
    m.insert("warnings".into(), json!(notes.warnings));
    let codes = code_impact_factors(simulation);
    let model = simulation.model();
    m.insert(
        "code_impact_factors".into(),
        json!({
            "aashto_lrfd": codes.aashto_lrfd,
            "aashto_lrfd_fatigue": codes.aashto_lrfd_fatigue,
            "jtg_d60_2015": codes.jtg_d60_2015,
            "chbdc": codes.chbdc,
            "first_frequency_hz": model.bridge.angular_frequencies().first().map(|w| w / (2.0 * std::f64::consts::PI)),
            "axles": model.vehicle.wheels.len(),
            "note": vbi::design_codes::CODE_NOTE,
        }),
    );
    if let Some(Value::Object(r)) = m.get_mut("road") {
        r.insert("rms_roughness_of".into(), json!(road.rms.map(|_| "the spectrum the scenario names")));
        r.insert("rms_roughness_realized".into(), json!(road.rms_realized));
        r.insert("rms_roughness_realized_of".into(), json!(road.realized_spectrum));
    }
    if let Some(Value::Array(probes)) = m.get_mut("probes") {
        for p in probes.iter_mut().filter_map(Value::as_object_mut) {
            p.insert("valid".into(), json!(notes.validity.valid));
        }
    }
    if let (Some(lift), Some(Value::Object(l))) = (notes.lift_off, m.get_mut("lift_off")) {
        l.insert("share_of_samples".into(), json!(lift.share));
        l.insert("first_time".into(), json!(lift.first_time));
        l.insert("most_negative_sample".into(), json!(lift.most_negative.as_ref().map(sample_lift_off_json)));
        l.insert("longest_sample".into(), json!(lift.longest.as_ref().map(sample_lift_off_json)));
        l.insert("validity_share".into(), json!(vbi::analysis::VALIDITY_SHARE));
    }
}

//! One run: simulate a sample and reduce it to impact factors.

use super::entry::Entry;
use super::history::{DeckForceGeometry, HistoryRecorder, LiftOffEvent, ProbeGeometry, RunHistory};
use super::reference::{StaticReference, static_reference};
use crate::error::VbiError;
use crate::model::Model;
use crate::road::WheelInputGenerator;
use crate::solve::{StepPlan, simulate_sample};

/// Results at one probe.
#[derive(Debug, Clone, PartialEq)]
pub struct ProbeResult {
    /// Probe position, m.
    pub position: f64,
    /// Static reference (R_sm from the modal basis, FE beside it).
    pub reference: StaticReference,
    /// R_dm: largest downward dynamic deflection over the run, m.
    pub max_dynamic_deflection: f64,
    /// I = R_dm/R_sm − 1 on deflection.
    pub impact_factor: f64,
    /// Largest dynamic moment in the sense of the static extreme, N·m (signed like it).
    pub extreme_dynamic_moment: f64,
    /// Impact factor on bending moment.
    pub moment_impact_factor: f64,
    /// Largest |deck acceleration| at the probe over the run, m/s² (comfort and
    /// monitoring studies).
    pub max_deck_acceleration: f64,
    /// Largest |shear force| just left of the probe over the run, N (from the deck's
    /// equilibrium: docs/shear-and-reactions.md).
    pub max_shear: f64,
}

/// Everything one run produced.
#[derive(Debug, Clone, PartialEq)]
pub struct RunReport {
    /// One entry per probe.
    pub probes: Vec<ProbeResult>,
    /// Largest (most upward) vertical reaction of each support over the run, N, the
    /// supports in the order of the bridge spec.
    pub max_support_reactions: Vec<f64>,
    /// Lift-off events (empty if every wheel stayed in contact).
    pub lift_off: Vec<LiftOffEvent>,
    /// Histories (empty unless asked for).
    pub history: RunHistory,
    /// Number of time steps.
    pub steps: usize,
    /// Simulated time, s.
    pub duration: f64,
    /// What the unilateral contact did (`None` with linear contact).
    pub contact: Option<crate::solve::contact::ContactRecord>,
}

/// The static references of every probe of `model`: for one vehicle the crawl scan of
/// [`static_reference`]; for several, [`super::reference::traffic_static_reference`]
/// at every time point of the run (none if the run has no schedule).
pub fn probe_references(model: &Model) -> Vec<StaticReference> {
    let loads = model.vehicle.static_axle_loads(model.gravity);
    if model.traffic.is_some() {
        let Ok(schedule) = model.schedule() else { return Vec::new() };
        return model
            .probes
            .iter()
            .map(|&p| super::reference::traffic_static_reference(&model.bridge, &loads, &schedule, p))
            .collect();
    }
    let offsets: Vec<f64> = model.vehicle.wheels.iter().map(|w| w.offset).collect();
    model.probes.iter().map(|&p| static_reference(&model.bridge, &loads, &offsets, p)).collect()
}

/// Impact factor R/R_s − 1, or NaN when the static reference is zero.
pub fn impact_factor(dynamic: f64, reference: f64) -> f64 {
    if reference.abs() > 0.0 { dynamic / reference - 1.0 } else { f64::NAN }
}

/// What a run's extremes at one probe give against its static reference.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProbeImpact {
    /// R_dm: largest downward dynamic deflection, m.
    pub max_dynamic_deflection: f64,
    /// I = R_dm/R_sm − 1 on deflection.
    pub impact_factor: f64,
    /// The dynamic moment in the sense of the static extreme (the largest if the
    /// static extreme moment is ≥ 0, else the smallest), N·m.
    pub extreme_dynamic_moment: f64,
    /// Impact factor on bending moment.
    pub moment_impact_factor: f64,
}

/// Reduce a probe's extremes over a run (largest downward deflection m, largest and
/// smallest moment N·m) to impact factors against `reference`: the one reduction of a
/// single run, of every Monte Carlo sample and of a sweep cell.
pub fn probe_impact(reference: &StaticReference, max_deflection: f64, max_moment: f64, min_moment: f64) -> ProbeImpact {
    let m_s = reference.extreme_moment;
    let m_d = if m_s >= 0.0 { max_moment } else { min_moment };
    ProbeImpact {
        max_dynamic_deflection: max_deflection,
        impact_factor: impact_factor(max_deflection, reference.max_deflection),
        extreme_dynamic_moment: m_d,
        moment_impact_factor: impact_factor(m_d, m_s),
    }
}

/// Simulate sample `sample` of `generator` over `plan` and reduce it. The vehicle
/// starts as `model.entry` says ([`Entry`]); its wheel inputs are those of
/// [`wheel_inputs`].
pub fn run_once(
    model: &Model,
    plan: &StepPlan,
    references: &[StaticReference],
    generator: &dyn WheelInputGenerator,
    sample: u64,
    keep_history: bool,
) -> Result<RunReport, VbiError> {
    plan.check_model(model)?;
    let entry = Entry::new(model, plan, generator)?;
    let prepared = generator.prepare(entry.input_schedule(plan))?;
    let (elevation, rate, departure) = entry.sample(plan, prepared.as_ref(), sample)?;
    let geometry = ProbeGeometry::new(&model.bridge, &model.probes);
    let names = model.vehicle.wheels.iter().map(|w| w.name.clone()).collect();
    let deck = DeckForceGeometry::new(&model.bridge, &model.probes);
    let mut recorder = HistoryRecorder::new(geometry, names, keep_history).with_deck_forces(deck);
    let contact = simulate_sample(plan, &elevation, &rate, departure.as_ref(), None, &mut recorder)?;
    let probes = references
        .iter()
        .enumerate()
        .map(|(p, reference)| {
            let impact =
                probe_impact(reference, recorder.max_deflection[p], recorder.max_moment[p], recorder.min_moment[p]);
            ProbeResult {
                position: reference.probe,
                reference: *reference,
                max_dynamic_deflection: impact.max_dynamic_deflection,
                impact_factor: impact.impact_factor,
                extreme_dynamic_moment: impact.extreme_dynamic_moment,
                moment_impact_factor: impact.moment_impact_factor,
                max_deck_acceleration: recorder.max_acceleration[p],
                max_shear: recorder.max_shear[p],
            }
        })
        .collect();
    Ok(RunReport {
        probes,
        max_support_reactions: recorder.max_reaction.clone(),
        lift_off: recorder.lift_off_events(),
        history: recorder.history,
        steps: plan.steps(),
        duration: plan.schedule.times.last().copied().unwrap_or(0.0),
        contact: plan.unilateral.then_some(contact),
    })
}

/// The wheel inputs (elevation m, rate m/s; `[point][wheel]` over `plan`'s points) of
/// sample `sample`, and its entry departure: what [`run_once`] and the Monte Carlo
/// engine integrate. With a run-up entry the inputs are the tail of the run-up's.
pub fn wheel_inputs(
    model: &Model,
    plan: &StepPlan,
    generator: &dyn WheelInputGenerator,
    sample: u64,
) -> Result<super::entry::SampleInputs, VbiError> {
    plan.check_model(model)?;
    let entry = Entry::new(model, plan, generator)?;
    let prepared = generator.prepare(entry.input_schedule(plan))?;
    entry.sample(plan, prepared.as_ref(), sample)
}

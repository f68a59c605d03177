//! The checks every front end makes of a scenario's references before a run and of its
//! results after it, with the messages they report (the CLI and the Python package say
//! the same).

use vbi::analysis::{MonteCarloResult, RunReport, StaticReference};
use vbi::model::Model;

/// Smallest static deflection R_sm an impact factor is divided by, m (a nanometre; a
/// real deck under a vehicle deflects by millimetres).
pub const MIN_STATIC_DEFLECTION: f64 = 1e-9;

/// Why a run's impact factor I = R_dm/R_sm − 1 cannot mean anything: the static
/// deflection R_sm at a probe is not positive (the static loads do not push the deck
/// down there, e.g. a moving force with `load` < 0) or is too small to divide by (all
/// masses at 1e-300 kg once gave I = 3.5e287). `None`: every probe is fine.
pub fn static_reference_problem(model: &Model, references: &[StaticReference]) -> Option<String> {
    for r in references {
        let rsm = r.max_deflection;
        if !(rsm.is_finite() && rsm >= MIN_STATIC_DEFLECTION) {
            let loads = model.vehicle.static_axle_loads(model.gravity);
            return Some(format!(
                "the largest static deflection at the probe x = {:.3} m is R_sm = {rsm:.3e} m: the impact factor \
                 I = R_dm/R_sm − 1 has no meaning unless R_sm is at least {MIN_STATIC_DEFLECTION:e} m (the static \
                 loads must push the deck down; here the static axle loads are [{}] N); check the vehicle's masses \
                 or `load` ([vehicle.parameters]), `vehicle.gravity`, and `output.probes`",
                r.probe,
                loads.iter().map(|g| format!("{g:.3e}")).collect::<Vec<_>>().join(", ")
            ));
        }
    }
    None
}

/// Which results are not finite, naming the likely keys; `None`: all are finite.
pub fn non_finite_problem(first: &RunReport, mc: Option<&MonteCarloResult>) -> Option<String> {
    let mut bad: Vec<String> = Vec::new();
    for (k, p) in first.probes.iter().enumerate() {
        for (what, v) in [("R_dm", p.max_dynamic_deflection), ("I", p.impact_factor)] {
            if !v.is_finite() {
                bad.push(format!("probe {}: {what} = {v}", k + 1));
            }
        }
    }
    if let Some(mc) = mc {
        for (k, p) in mc.probes.iter().enumerate() {
            for (what, v) in [("mean I", p.impact_factor.mean), ("std of I", p.impact_factor.std)] {
                if !v.is_finite() {
                    bad.push(format!("probe {}: {what} = {v}", k + 1));
                }
            }
        }
    }
    if bad.is_empty() {
        return None;
    }
    Some(format!(
        "the run gave results that are not finite ({}); likely causes: `solver.time_step` too coarse for the \
         kept modes (`bridge.modes`), extreme values in [vehicle.parameters], or a road too rough \
         (`road.class`, `road.coefficient`)",
        bad.join("; ")
    ))
}

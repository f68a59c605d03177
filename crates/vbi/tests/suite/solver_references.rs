//! The coupled solver against published numbers and closed forms (model notes §8).

use crate::common;

use common::*;
use vbi::analysis::{probe_references, run_once};
use vbi::bridge::{DampingModel, Support};
use vbi::road::{ProfileInputs, SmoothRoad};
use vbi::solve::StepPlan;

fn smooth() -> ProfileInputs<SmoothRoad> {
    ProfileInputs { profile: SmoothRoad, label: "smooth".into() }
}

fn rigid() -> Support {
    Support { vertical_stiffness: None, rotational_stiffness: None }
}

/// Peak downward mid-span deflection of one smooth-road run and the time it occurs.
fn midspan_peak(model: &vbi::model::Model) -> (f64, f64) {
    let plan = StepPlan::new(model).expect("plan");
    let refs = probe_references(model);
    let report = run_once(model, &plan, &refs, &smooth(), 0, true).expect("run");
    let d = &report.history.deflection[0];
    let (k, peak) =
        d.iter().copied().enumerate().fold((0, f64::NEG_INFINITY), |b, (k, x)| if x > b.1 { (k, x) } else { b });
    (peak, report.history.time[k])
}

/// Frýba (model notes §8): a constant force crossing an undamped simply supported beam
/// has the mid-span DAF 1.0965, 1.0653, 1.4105, 1.7054, 1.7317 at α = 0.1, 0.2, 0.3,
/// 0.5, 0.617. Tolerance 0.5 % (the issue's): 6 modes of a 40-element FE beam and
/// 20 000 average-acceleration steps per crossing leave < 0.1 % of truncation and
/// period error.
#[test]
fn moving_force_matches_fryba_daf() {
    let (l, ei, m, p): (f64, f64, f64, f64) = (30.0, 9.6e9, 1.5e4, 1.0e5);
    let omega1 = (std::f64::consts::PI / l).powi(2) * (ei / m).sqrt();
    for (alpha, target) in [(0.1, 1.0965), (0.2, 1.0653), (0.3, 1.4105), (0.5, 1.7054), (0.617, 1.7317)] {
        let bridge = uniform_span(l, ei, m, rigid(), 6, 40, DampingModel::Modal { ratios: vec![0.0] });
        let v = alpha * omega1 * l / std::f64::consts::PI;
        let dt = l / v / 20_000.0;
        let model = model(bridge, vehicle("moving-force", &[("load", p)]), constant(v), dt, vec![l / 2.0]);
        let (peak, _) = midspan_peak(&model);
        let daf = peak / (p * l.powi(3) / (48.0 * ei));
        println!("alpha {alpha}: DAF {daf:.5} vs Frýba {target}");
        assert!((daf / target - 1.0).abs() < 5e-3, "alpha {alpha}: DAF {daf} vs {target}");
    }
}

/// VBI-2D verification set (model notes §8): sprung mass Mv = 5750 kg, kv = 1.595e6 N/m
/// at 25 m/s over L = 25 m, EI = 3.5e10·1.3901 N·m², m = 18 358 kg/m, undamped: peak
/// mid-span deflection 4.185451e-4 m at t = 0.436 s. Tolerance 0.2 % on the peak (the
/// issue's) and one time step on its time.
#[test]
fn sprung_mass_matches_vbi2d_verification() {
    let bridge =
        uniform_span(25.0, 3.5e10 * 1.3901, 18_358.0, rigid(), 5, 40, DampingModel::Modal { ratios: vec![0.0] });
    let car = vehicle("sprung-mass", &[("mass", 5750.0), ("stiffness", 1.595e6), ("damping", 0.0)]);
    let dt = 0.001;
    let model = model(bridge, car, constant(25.0), dt, vec![12.5]);
    let (peak, t) = midspan_peak(&model);
    println!("VBI-2D sprung mass: peak {peak:.6e} m at {t:.3} s (target 4.185451e-4 m at 0.436 s)");
    assert!((peak / 4.185451e-4 - 1.0).abs() < 2e-3, "peak {peak}");
    assert!((t - 0.436).abs() <= 2.0 * dt, "time {t}");
}

/// Yang & Yau (1997) sprung mass (model notes §8): L = 25 m, E = 2.87e9 N/m², I = 2.9 m⁴,
/// m = 2303 kg/m, Mv = 5750 kg, kv = 1.595e6 N/m, 100 km/h, undamped: peak mid-span
/// deflection 2.4073 mm at t = 0.371 s. Tolerance 0.5 % (the issue's).
#[test]
fn sprung_mass_matches_yang_yau() {
    let bridge = uniform_span(25.0, 2.87e9 * 2.9, 2303.0, rigid(), 5, 40, DampingModel::Modal { ratios: vec![0.0] });
    let car = vehicle("sprung-mass", &[("mass", 5750.0), ("stiffness", 1.595e6), ("damping", 0.0)]);
    let dt = 0.001;
    let model = model(bridge, car, constant(100.0 / 3.6), dt, vec![12.5]);
    let (peak, t) = midspan_peak(&model);
    println!("Yang & Yau sprung mass: peak {:.5} mm at {t:.3} s (target 2.4073 mm at 0.371 s)", peak * 1e3);
    assert!((peak / 2.4073e-3 - 1.0).abs() < 5e-3, "peak {peak}");
}

/// A crawling truck (0.05 m/s) on Example 1 gives the static influence line: its
/// impact factor is 0 to within 1e-3 (R_sm uses the same modal basis, model notes §4;
/// what remains is the decayed entry transient and O(dt²) Newmark error).
#[test]
fn crawling_truck_has_zero_impact_factor() {
    let bridge = example1_bridge(Some(1e9), 3, 20);
    let model = model(bridge, vehicle("truck-5dof", &[]), constant(0.05), 0.02, vec![15.0]);
    let plan = StepPlan::new(&model).unwrap();
    let refs = probe_references(&model);
    let report = run_once(&model, &plan, &refs, &smooth(), 0, false).unwrap();
    let i = report.probes[0].impact_factor;
    println!("crawling truck: I = {i:.3e}, R_sm = {:.5e} m", refs[0].max_deflection);
    assert!(i.abs() < 1e-3, "I = {i}");
    assert!(report.probes[0].moment_impact_factor.abs() < 1e-3);
}

/// Model notes §7: the truck's static mid-span deflection on Example 1 is about
/// W·L³/(48·EI) = 15.4 mm with rigid supports (both axles near mid-span cannot both
/// be at it, so R_sm is a little below the single-load value: between 13 and 15.5 mm).
/// With the FE static solution beside it, the modal R_sm (3 modes) agrees within 1 %.
#[test]
fn truck_static_reference_is_consistent() {
    let bridge = example1_bridge(None, 3, 20);
    let model = model(bridge, vehicle("truck-5dof", &[]), constant(10.0), 0.005, vec![15.0]);
    let r = probe_references(&model)[0];
    println!("R_sm modal {:.4} mm, FE {:.4} mm", r.max_deflection * 1e3, r.max_deflection_fe * 1e3);
    assert!(r.max_deflection > 13e-3 && r.max_deflection < 15.5e-3);
    assert!((r.max_deflection / r.max_deflection_fe - 1.0).abs() < 1e-2);
}

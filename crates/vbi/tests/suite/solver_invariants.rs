//! Conservation laws, convergence and structural invariants of the coupled solver.

use crate::common;

use common::*;
use nalgebra::{DMatrix, DVector};
use vbi::analysis::{probe_references, run_once};
use vbi::bridge::{DampingModel, Support};
use vbi::model::Model;
use vbi::motion::{Motion, RunLength};
use vbi::road::{CosineBump, ProfileInputs, SmoothRoad};
use vbi::solve::{StepPlan, simulate};

fn smooth() -> ProfileInputs<SmoothRoad> {
    ProfileInputs { profile: SmoothRoad, label: "smooth".into() }
}

fn inputs(plan: &StepPlan) -> (Vec<f64>, Vec<f64>) {
    let n = plan.schedule.point_count() * plan.wheels();
    let (mut e, mut r) = (vec![0.0; n], vec![0.0; n]);
    vbi::road::WheelInputGenerator::generate(&smooth(), &plan.schedule, 0, &mut e, &mut r).unwrap();
    (e, r)
}

fn quad(m: &DMatrix<f64>, x: &DVector<f64>) -> f64 {
    (x.transpose() * m * x)[(0, 0)]
}

/// Conservation law: a truck parked on the undamped Example 1 bridge with every damper
/// removed, released from rest, oscillates about its static equilibrium. The
/// average-acceleration Newmark scheme conserves the quadratic energy
/// ½u̇ᵀMu̇ + ½(u − u_s)ᵀK(u − u_s) of a constant linear system exactly, so it must stay
/// constant to round-off (1e-9 relative over 2000 steps).
#[test]
fn parked_undamped_truck_conserves_energy() {
    let bridge = uniform_span(
        30.0,
        9.6e9,
        1.5e4,
        Support { vertical_stiffness: Some(1e9), rotational_stiffness: None },
        3,
        20,
        DampingModel::Modal { ratios: vec![0.0] },
    );
    let truck = vehicle("truck-5dof", &[("cp", 0.0), ("cf", 0.0), ("cr", 0.0)]);
    // Parked: the run only ends because its duration is set.
    let m = vbi::builder::ModelBuilder::new(bridge)
        .vehicle(truck)
        .motion(Motion::constant(17.0, 0.0))
        .run_length(RunLength { duration: Some(10.0), ..RunLength::default() })
        .probes(vec![15.0])
        .longitudinal(Default::default())
        .build()
        .unwrap();
    let plan = StepPlan::new(&m).unwrap();
    let (e, r) = inputs(&plan);
    let mut keep = Keep::default();
    simulate(&plan, &e, &r, &mut keep).unwrap();
    let (mass, damping, stiffness) = plan.matrices_at(&m, 0);
    assert_eq!(damping.norm(), 0.0);
    let nw = plan.wheels();
    let load = plan.load_at(&m, 0, &vec![0.0; nw], &vec![0.0; nw]);
    let u_static = stiffness.clone().lu().solve(&load).unwrap();
    let energy = |n: usize| {
        let u = DVector::from_column_slice(&keep.u[n]) - &u_static;
        let v = DVector::from_column_slice(&keep.v[n]);
        0.5 * quad(&mass, &v) + 0.5 * quad(&stiffness, &u)
    };
    let e0 = energy(0);
    assert!(e0 > 0.0);
    let worst = (0..keep.u.len()).map(|n| (energy(n) / e0 - 1.0).abs()).fold(0.0, f64::max);
    println!("parked truck: energy drift {worst:.2e} over {} steps", keep.u.len() - 1);
    assert!(worst < 1e-9, "energy drift {worst}");
}

/// Work–energy balance for a moving force (constant K, time-varying load): the
/// trapezoidal rule gives exactly E_{n+1} − E_n = ½(u_{n+1} − u_n)ᵀ(F_n + F_{n+1}) on an
/// undamped system (tolerance 1e-9 of the total work).
#[test]
fn moving_force_energy_balances_work() {
    let bridge = uniform_span(30.0, 9.6e9, 1.5e4, Support::default(), 4, 20, DampingModel::Modal { ratios: vec![0.0] });
    let m = model(bridge, vehicle("moving-force", &[("load", 1e5)]), constant(20.0), 0.002, vec![15.0]);
    let plan = StepPlan::new(&m).unwrap();
    let (e, r) = inputs(&plan);
    let mut keep = Keep::default();
    simulate(&plan, &e, &r, &mut keep).unwrap();
    let (mass, _, stiffness) = plan.matrices_at(&m, 0);
    let nw = plan.wheels();
    let energy = |n: usize| {
        let u = DVector::from_column_slice(&keep.u[n]);
        let v = DVector::from_column_slice(&keep.v[n]);
        0.5 * quad(&mass, &v) + 0.5 * quad(&stiffness, &u)
    };
    let mut work = 0.0;
    let mut worst: f64 = 0.0;
    for n in 0..keep.u.len() - 1 {
        let f0 = plan.load_at(&m, n, &vec![0.0; nw], &vec![0.0; nw]);
        let f1 = plan.load_at(&m, n + 1, &vec![0.0; nw], &vec![0.0; nw]);
        let du = DVector::from_column_slice(&keep.u[n + 1]) - DVector::from_column_slice(&keep.u[n]);
        work += 0.5 * du.dot(&(f0 + f1));
        worst = worst.max((energy(n + 1) - energy(0) - work).abs());
    }
    println!("moving force: total work {work:.4e} J, worst imbalance {worst:.2e} J");
    assert!(work.abs() > 0.0);
    assert!(worst < 1e-9 * work.abs(), "imbalance {worst} vs work {work}");
}

/// The coupled M is symmetric positive definite; with no tyre damping, the coupled K
/// is symmetric and positive definite at every step (it is the stiffness of a
/// connected spring system), checked by Cholesky.
#[test]
fn coupled_matrices_are_symmetric_positive_definite() {
    let m = model(
        example1_bridge(Some(1e9), 3, 20),
        vehicle("truck-5dof", &[]),
        accelerating(10.0, 4.0),
        0.005,
        vec![15.0],
    );
    let plan = StepPlan::new(&m).unwrap();
    for n in (0..plan.schedule.point_count()).step_by(7) {
        let (mass, _, k) = plan.matrices_at(&m, n);
        assert!((&k - k.transpose()).norm() <= 1e-12 * k.norm(), "K not symmetric at {n}");
        assert!(k.clone().cholesky().is_some(), "K not PD at {n}");
        assert!(mass.clone().cholesky().is_some());
    }
}

fn peak_deflection(m: &Model) -> f64 {
    let plan = StepPlan::new(m).unwrap();
    let refs = probe_references(m);
    run_once(m, &plan, &refs, &smooth(), 0, false).unwrap().probes[0].max_dynamic_deflection
}

/// Convergence: for Example 1 (truck, 10 m/s at 4 m/s², smooth road), halving the
/// time step from 0.005 s moves the peak mid-span deflection by < 1e-4 relative, and
/// doubling the elements from 20 to 40 per span by < 1e-4 (measured: 8.7e-7 and 1.7e-6;
/// Newmark's error is O(dt²), the Hermite FE modes converge as h⁴).
#[test]
fn peak_converges_in_time_step_and_elements() {
    let base = |dt: f64, elements: usize| {
        model(
            example1_bridge(Some(1e9), 3, elements),
            vehicle("truck-5dof", &[]),
            accelerating(10.0, 4.0),
            dt,
            vec![15.0],
        )
    };
    let p_ref = peak_deflection(&base(0.005, 20));
    let p_dt = peak_deflection(&base(0.0025, 20));
    let p_el = peak_deflection(&base(0.005, 40));
    println!("peak: {p_ref:.6e}; dt/2: {:.3e} rel; 2× elements: {:.3e} rel", p_dt / p_ref - 1.0, p_el / p_ref - 1.0);
    assert!((p_dt / p_ref - 1.0).abs() < 1e-4);
    assert!((p_el / p_ref - 1.0).abs() < 1e-4);
}

/// Lift-off is reported, never hidden: a light sprung mass (500 kg on 2e6 N/m) crossing
/// a 4 cm, 0.4 m cosine bump at 20 m/s loses contact (its bounce exceeds the static
/// spring deflection of 2.5 mm), while a 0.5 mm bump does not.
#[test]
fn light_vehicle_over_bump_reports_lift_off() {
    let run = |height: f64| {
        let bridge = example1_bridge(Some(1e9), 3, 20);
        let car = vehicle("sprung-mass", &[("mass", 500.0), ("stiffness", 2e6), ("damping", 500.0)]);
        let m = model(bridge, car, constant(20.0), 0.0005, vec![15.0]);
        let plan = StepPlan::new(&m).unwrap();
        let refs = probe_references(&m);
        let bump = ProfileInputs { profile: CosineBump { center: 10.0, length: 0.4, height }, label: "bump".into() };
        run_once(&m, &plan, &refs, &bump, 0, false).unwrap()
    };
    let high = run(0.04);
    assert_eq!(high.lift_off.len(), 1, "{:?}", high.lift_off);
    let e = &high.lift_off[0];
    println!(
        "lift-off: wheel {} first at {:.4} s for {} steps, min force {:.1} N",
        e.wheel, e.first_time, e.steps, e.min_force
    );
    // The bump starts at x = 9.8 m, reached at t = 0.49 s.
    assert!(e.first_time > 0.49 && e.first_time < 0.6, "first {}", e.first_time);
    assert!(e.steps > 0 && e.min_force < 0.0);
    let low = run(0.0005);
    assert!(low.lift_off.is_empty(), "{:?}", low.lift_off);
}

/// The deck acceleration recorded at a probe is the Newmark acceleration of the
/// deflection: with the average-acceleration rule (β = 1/4, γ = 1/2; Newmark 1959,
/// J. Eng. Mech. Div. 85, Eqs. 5–6) the displacements obey exactly
/// (u₊ − 2u + u₋)/dt² = (a₊ + 2a + a₋)/4, so the recorded acceleration and the second
/// difference of the recorded deflection agree to rounding: 1e-9 of the peak
/// acceleration, Example 1 on a smooth road. The largest |acceleration| is the
/// report's `max_deck_acceleration`.
#[test]
fn deck_acceleration_is_the_newmark_acceleration_of_the_deflection() {
    use vbi::road::{ProfileInputs, SmoothRoad};
    let bridge = vbi::bridge::Bridge::build(&vbi::bridge::paper::example1_spec(Some(1e9))).unwrap();
    let m = model(bridge, vehicle("truck-5dof", &[]), accelerating(10.0, 4.0), 0.005, vec![15.0, 7.5]);
    let plan = vbi::solve::StepPlan::new(&m).unwrap();
    assert_eq!((plan.coefficients.beta, plan.coefficients.gamma), (0.25, 0.5));
    let smooth = ProfileInputs { profile: SmoothRoad, label: "smooth".into() };
    let report = vbi::analysis::run_once(&m, &plan, &vbi::analysis::probe_references(&m), &smooth, 0, true).unwrap();
    let dt = plan.coefficients.dt;
    for (p, probe) in report.probes.iter().enumerate() {
        let (d, a) = (&report.history.deflection[p], &report.history.acceleration[p]);
        let peak = a.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(peak > 0.0 && (peak - probe.max_deck_acceleration).abs() <= 1e-15 * peak);
        for n in 1..d.len() - 1 {
            let second_difference = (d[n + 1] - 2.0 * d[n] + d[n - 1]) / (dt * dt);
            let newmark = (a[n + 1] + 2.0 * a[n] + a[n - 1]) / 4.0;
            assert!(
                (second_difference - newmark).abs() <= 1e-9 * peak,
                "probe {p}, point {n}: {second_difference} against {newmark} (peak {peak})"
            );
        }
    }
}

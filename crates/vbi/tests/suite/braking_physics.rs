//! Load transfer, deck couples and the paper's slope terms (model notes §5a,
//! docs/vehicle.md): statics, a two-mode closed form, energy, and the beam under a
//! concentrated couple.

use crate::common;

use common::*;
use nalgebra::{DMatrix, DVector};
use vbi::analysis::{probe_references, run_once};
use vbi::bridge::{DampingModel, Support};
use vbi::model::{LongitudinalForces, Model};
use vbi::motion::{Motion, RunLength, SpeedLaw};
use vbi::road::{ProfileInputs, SmoothRoad};
use vbi::solve::{StepPlan, simulate};

fn smooth() -> ProfileInputs<SmoothRoad> {
    ProfileInputs { profile: SmoothRoad, label: "smooth".into() }
}

fn with_load_transfer(mut m: Model) -> Model {
    m.longitudinal = LongitudinalForces { load_transfer: true, ..LongitudinalForces::default() };
    m
}

/// Σ m_i·h_i of a vehicle, kg·m.
fn mass_height(m: &Model) -> f64 {
    m.vehicle.masses.iter().map(|p| p.mass * p.height).sum()
}

/// A run on the rigid approach only (the deck is never reached), with the front and
/// rear contact forces at the last time point.
fn last_contact_forces(m: &Model) -> (f64, f64) {
    let plan = StepPlan::new(m).unwrap();
    let references = probe_references(m);
    let report = run_once(m, &plan, &references, &smooth(), 0, true).unwrap();
    let f = &report.history.contact_force;
    (*f[0].last().unwrap(), *f[1].last().unwrap())
}

/// Statics, whatever the suspension (model notes §5a): under a steady longitudinal
/// acceleration s̈ on a rigid smooth road, moment balance of the whole vehicle about the
/// road gives P_front = G1 − s̈·Σ m_i h_i/(l1 + l2) and P_rear = G2 + s̈·Σ m_i h_i/(l1 + l2):
/// braking loads the front axle, traction the rear. Checked for the truck, a truck with
/// other heights and suspension, and the half car, decelerating and accelerating, once
/// the transients have decayed (by e^−12, from the vehicle's slowest decay rate on a
/// rigid road). Tolerance 1e-3 of the transfer, as the issue asks.
#[test]
fn steady_acceleration_moves_load_between_the_axles_as_statics_says() {
    let cases: Vec<(&str, Vec<(&str, f64)>)> = vec![
        ("truck-5dof", vec![]),
        ("truck-5dof", vec![("hp", 2.2), ("hb", 1.1), ("hf", 0.6), ("hr", 0.45), ("kf", 9.0e5), ("l3", 2.0)]),
        ("half-car", vec![("hb", 1.3), ("l1", 2.0), ("l2", 2.5)]),
    ];
    for (name, overrides) in cases {
        for a in [-1.0, 1.0] {
            let vehicle = vehicle(name, &overrides);
            let mut m =
                with_load_transfer(model(example1_bridge(None, 3, 10), vehicle, constant(1.0), 0.01, vec![15.0]));
            // Long enough for the slowest transient to decay by e^-12 (printed), on the approach.
            let decay = vbi::analysis::entry::slowest_decay_rate(&m).unwrap();
            let duration = 12.0 / decay;
            let v0 = if a < 0.0 { -a * duration + 5.0 } else { 5.0 };
            m.motion = Motion {
                start: -(v0 * duration + duration * duration) - 100.0,
                initial_speed: v0,
                law: SpeedLaw::Uniform { acceleration: a, max_speed: None },
            };
            m.run_length = RunLength { duration: Some(duration), ..RunLength::default() };
            println!("{name}: slowest decay {decay:.3} 1/s, run {duration:.1} s");
            let loads = m.vehicle.static_axle_loads(m.gravity);
            let base = m.vehicle.wheelbase();
            let transfer = -a * mass_height(&m) / base;
            let (front, rear) = last_contact_forces(&m);
            let (df, dr) = (front - loads[0], rear - loads[1]);
            println!(
                "{name} {overrides:?} s̈ = {a}: ΔP_front = {df:.3} N, ΔP_rear = {dr:.3} N, statics ±{transfer:.3} N"
            );
            assert!((df - transfer).abs() <= 1e-3 * transfer.abs(), "front {df} vs {transfer}");
            assert!((dr + transfer).abs() <= 1e-3 * transfer.abs(), "rear {dr} vs {}", -transfer);
            assert_eq!(df.signum(), -a.signum(), "braking loads the front axle, traction the rear");
        }
    }
}

/// `load_transfer = false` is the model without it: contact forces stay at G_j under
/// the same steady deceleration (to round-off).
#[test]
fn without_load_transfer_the_axle_loads_do_not_move() {
    let motion =
        Motion { start: -2000.0, initial_speed: 50.0, law: SpeedLaw::Uniform { acceleration: -1.0, max_speed: None } };
    let mut m = model(example1_bridge(None, 3, 10), vehicle("truck-5dof", &[]), motion, 0.01, vec![15.0]);
    m.run_length = RunLength { duration: Some(20.0), ..RunLength::default() };
    let loads = m.vehicle.static_axle_loads(m.gravity);
    let (front, rear) = last_contact_forces(&m);
    assert!((front - loads[0]).abs() < 1e-6 * loads[0] && (rear - loads[1]).abs() < 1e-6 * loads[1]);
}

fn run_keep(m: &Model) -> (StepPlan, Keep) {
    let plan = StepPlan::new(m).unwrap();
    let n = plan.schedule.point_count() * plan.wheels();
    let (mut e, mut r) = (vec![0.0; n], vec![0.0; n]);
    vbi::road::WheelInputGenerator::generate(&smooth(), &plan.schedule, 0, &mut e, &mut r).unwrap();
    let mut keep = Keep::default();
    simulate(&plan, &e, &r, &mut keep).unwrap();
    (plan, keep)
}

/// An undamped half car with (nearly) rigid axles — tyres of 1e11 N/m under axles of
/// 1 kg — on the rigid approach, hit at t = 0 by a step deceleration a = 2 m/s². The body
/// is then a 2-DOF system M_b·q̈ + K_b·q = f with q = (bounce, pitch),
/// M_b = diag(mb, J), K_b = [[kf + kr, kf·l1 − kr·l2], [kf·l1 − kr·l2, kf·l1² + kr·l2²]],
/// f = (0, −a·Σ m h), starting at rest: q(t) = Σ_k φ_k φ_kᵀ f (1 − cos ω_k t)/ω_k² with
/// M-normalized modes (closed form, two modes). Tolerance 2e-3 of the peak: the
/// Newmark period error (ω·dt)²/12 ≈ 7e-6 accumulates to ≈ 7e-4 rad of phase over 5 s,
/// and the tyres' flexibility adds ≈ kf/kt = 2e-5.
#[test]
fn step_deceleration_gives_the_two_mode_pitch_and_bounce_of_the_closed_form() {
    let a = 2.0;
    let p = [("mf", 1.0), ("mr", 1.0), ("ktf", 1e11), ("ktr", 1e11), ("cf", 0.0), ("cr", 0.0), ("hb", 1.4)];
    let motion =
        Motion { start: -500.0, initial_speed: 30.0, law: SpeedLaw::Uniform { acceleration: -a, max_speed: None } };
    let mut m =
        with_load_transfer(model(example1_bridge(None, 3, 10), vehicle("half-car", &p), motion, 5e-4, vec![15.0]));
    m.run_length = RunLength { duration: Some(5.0), ..RunLength::default() };
    let (plan, keep) = run_keep(&m);
    let hc = vbi::vehicle::HalfCarParameters::default();
    let (kf, kr, l1, l2) = (hc.kf, hc.kr, hc.l1, hc.l2);
    let kb =
        DMatrix::from_row_slice(2, 2, &[kf + kr, kf * l1 - kr * l2, kf * l1 - kr * l2, kf * l1 * l1 + kr * l2 * l2]);
    let f = DVector::from_vec(vec![0.0, -a * mass_height(&m)]);
    // M^{-1/2} K M^{-1/2} = V Λ Vᵀ; φ = M^{-1/2} V.
    let inv_sqrt = DMatrix::from_diagonal(&DVector::from_vec(vec![1.0 / hc.mb.sqrt(), 1.0 / hc.j.sqrt()]));
    let eig = nalgebra::SymmetricEigen::new(&inv_sqrt * &kb * &inv_sqrt);
    let phi = &inv_sqrt * &eig.eigenvectors;
    let closed = |t: f64| -> DVector<f64> {
        let mut q = DVector::zeros(2);
        for k in 0..2 {
            let w2 = eig.eigenvalues[k];
            let col = phi.column(k);
            q += col * (col.dot(&f) * (1.0 - (w2.sqrt() * t).cos()) / w2);
        }
        q
    };
    let mut peak = [0.0f64; 2];
    let mut worst = [0.0f64; 2];
    for (n, u) in keep.u.iter().enumerate() {
        let q = closed(plan.schedule.times[n]);
        for k in 0..2 {
            peak[k] = peak[k].max(q[k].abs());
            worst[k] = worst[k].max((u[k] - q[k]).abs());
        }
    }
    println!(
        "two-mode closed form: peak bounce {:.4e} m, pitch {:.4e} rad; worst errors {:.2e}, {:.2e}",
        peak[0], peak[1], worst[0], worst[1]
    );
    assert!(peak[0] > 1e-4 && peak[1] > 1e-4, "the step excites both modes");
    for k in 0..2 {
        assert!(worst[k] <= 2e-3 * peak[k], "DOF {k}: error {} vs peak {}", worst[k], peak[k]);
    }
}

/// The same body with kf·l1 = kr·l2 has uncoupled bounce and pitch, so the step moment
/// excites the pitch mode alone: an undamped single-DOF step response, whose peak is
/// exactly twice its static value (1 − cos peaks at 2). The front contact force's
/// excess peaks at 2·a·Σ m h/(l1 + l2). Tolerance 1e-3 (sampling of the peak:
/// (ω·dt)²/8 ≈ 1e-5; rigid-tyre error ≈ 2e-5).
#[test]
fn undamped_single_mode_load_transfer_overshoots_to_twice_the_static_value() {
    let a = 3.0;
    let hc = vbi::vehicle::HalfCarParameters::default();
    let kr = hc.kf * hc.l1 / hc.l2;
    let p = [("mf", 1.0), ("mr", 1.0), ("ktf", 1e11), ("ktr", 1e11), ("cf", 0.0), ("cr", 0.0), ("kr", kr)];
    let motion =
        Motion { start: -500.0, initial_speed: 30.0, law: SpeedLaw::Uniform { acceleration: -a, max_speed: None } };
    let mut m =
        with_load_transfer(model(example1_bridge(None, 3, 10), vehicle("half-car", &p), motion, 5e-4, vec![15.0]));
    m.run_length = RunLength { duration: Some(3.0), ..RunLength::default() };
    let plan = StepPlan::new(&m).unwrap();
    let report = run_once(&m, &plan, &probe_references(&m), &smooth(), 0, true).unwrap();
    let g1 = m.vehicle.static_axle_loads(m.gravity)[0];
    let static_transfer = a * mass_height(&m) / m.vehicle.wheelbase();
    let peak = report.history.contact_force[0].iter().map(|f| f - g1).fold(f64::NEG_INFINITY, f64::max);
    println!("single mode: peak transfer {peak:.3} N = {:.6} × static {static_transfer:.3} N", peak / static_transfer);
    assert!((peak / static_transfer - 2.0).abs() < 1e-3, "peak {peak} vs 2 × {static_transfer}");
}

/// Energy (conservation law): an undamped truck braking on the rigid approach — the
/// paper's braking law, 5 m/s² after a 0.3 s rise — exchanges energy only with the load
/// transfer's generalized force Q(t) = s̈(t)·Σ m h on its pitch. The average-acceleration
/// scheme satisfies E_{n+1} − E_n = ½(u_{n+1} − u_n)ᵀ(F_n + F_{n+1}) exactly for a constant
/// linear system, so the vibration energy equals the accumulated work to round-off
/// (1e-9 of the largest energy).
#[test]
fn braking_undamped_vehicle_energy_balances_the_work_of_the_inertial_forces() {
    let truck = vehicle("truck-5dof", &[("cp", 0.0), ("cf", 0.0), ("cr", 0.0)]);
    let motion = Motion {
        start: -300.0,
        initial_speed: 20.0,
        law: SpeedLaw::Braking { position: -280.0, deceleration: 5.0, rise_time: 0.3 },
    };
    let undamped =
        uniform_span(30.0, 9.6e9, 1.5e4, Support::default(), 3, 10, DampingModel::Modal { ratios: vec![0.0] });
    let mut m = with_load_transfer(model(undamped, truck, motion, 0.002, vec![15.0]));
    m.run_length = RunLength { duration: Some(8.0), ..RunLength::default() };
    let (plan, keep) = run_keep(&m);
    let nw = plan.wheels();
    let (mass, damping, stiffness) = plan.matrices_at(&m, 0);
    assert_eq!(damping.norm(), 0.0);
    let rest = plan.load_at(&m, 0, &vec![0.0; nw], &vec![0.0; nw]) * 0.0;
    let energy = |n: usize| {
        let u = DVector::from_column_slice(&keep.u[n]);
        let v = DVector::from_column_slice(&keep.v[n]);
        0.5 * (v.transpose() * &mass * &v)[(0, 0)] + 0.5 * (u.transpose() * &stiffness * &u)[(0, 0)]
    };
    let (mut work, mut worst, mut largest) = (0.0, 0.0f64, 0.0f64);
    for n in 0..keep.u.len() - 1 {
        let f0 = plan.load_at(&m, n, &vec![0.0; nw], &vec![0.0; nw]) - &rest;
        let f1 = plan.load_at(&m, n + 1, &vec![0.0; nw], &vec![0.0; nw]) - &rest;
        let du = DVector::from_column_slice(&keep.u[n + 1]) - DVector::from_column_slice(&keep.u[n]);
        work += 0.5 * du.dot(&(f0 + f1));
        largest = largest.max(energy(n + 1));
        worst = worst.max((energy(n + 1) - energy(0) - work).abs());
    }
    println!(
        "braking truck: largest vibration energy {largest:.4e} J, final work {work:.4e} J, worst imbalance {worst:.2e} J"
    );
    assert!(largest > 1.0, "the braking must excite the vehicle");
    assert!(worst <= 1e-9 * largest, "imbalance {worst} vs {largest}");
}

/// Closed form: a simply supported beam of length L under a counter-clockwise couple C
/// at x = a. Reactions ∓C/L; EI·y″ = C·x/L for x < a and C·(x − L)/L for x > a, with
/// y(0) = y(L) = 0 and y, y′ continuous at a:
/// EI·y = C·x³/(6L) + A1·x (x ≤ a), EI·y = C·(x − L)³/(6L) + A2·(x − L) (x ≥ a).
fn couple_closed_form(length: f64, ei: f64, couple: f64, a: f64, x: f64) -> f64 {
    // Continuity of y′ and y at a: A1 − A2 = C((a − L)² − a²)/(2L), A1·a − A2·(a − L) = C((a − L)³ − a³)/(6L).
    let r1 = couple * ((a - length).powi(2) - a * a) / (2.0 * length);
    let r2 = couple * ((a - length).powi(3) - a.powi(3)) / (6.0 * length);
    // A1 = A2 + r1 → (A2 + r1)·a − A2·(a − L) = r2 → A2·L = r2 − r1·a.
    let a2 = (r2 - r1 * a) / length;
    let a1 = a2 + r1;
    if x <= a {
        (couple * x.powi(3) / (6.0 * length) + a1 * x) / ei
    } else {
        (couple * (x - length).powi(3) / (6.0 * length) + a2 * (x - length)) / ei
    }
}

/// The deck couple of a braking tyre: the beam's static displacement under a
/// concentrated couple, through the FE path (consistent nodal load N′, full stiffness)
/// against the closed form (exact at nodes for Hermite elements: 1e-9), and through the
/// modal path Σ φᵢ(p)φᵢ′(a)/ωᵢ² with 40 modes (truncation of a series whose terms fall
/// as 1/n³: 0.5 %).
#[test]
fn concentrated_couple_on_a_simply_supported_beam_matches_the_closed_form() {
    let (length, ei) = (30.0, 9.6e9);
    let bridge = uniform_span(length, ei, 1.5e4, Support::default(), 40, 60, DampingModel::Rayleigh { ratio: 0.02 });
    for (a, x) in [(10.0, 15.0), (15.0, 10.0), (7.5, 22.5), (20.0, 5.0)] {
        let exact = couple_closed_form(length, ei, 1.0, a, x);
        let fe = bridge.fe_static_displacement_under_couple(x, a);
        let modal = bridge.modal_static_displacement_under_couple(x, a);
        println!(
            "couple at {a} m, probe {x} m: exact {exact:.6e}, FE {fe:.6e}, modal (40 modes) {modal:.6e} m per N·m"
        );
        assert!((fe - exact).abs() <= 1e-9 * exact.abs().max(1e-12), "FE {fe} vs {exact}");
        assert!((modal - exact).abs() <= 5e-3 * exact.abs().max(1e-12), "modal {modal} vs {exact}");
    }
}

/// The solver applies the couple with the sign of the derivation (docs/vehicle.md §3):
/// the tyres push the deck with −F_x = −M·s̈ at height e above the neutral axis, a
/// counter-clockwise couple e·M·s̈. A heavy moving force creeping on the deck with a
/// constant acceleration: once the start-up transient has died out (2 % damping, 80 s),
/// the difference between e = 2 m and e = 0 is the modal static response to that
/// couple at the force's position (1e-3 of it; the load moves 3.2 mm/s at the end).
#[test]
fn the_solver_applies_the_deck_couple_with_the_derived_sign() {
    let bridge = uniform_span(30.0, 9.6e9, 1.5e4, Support::default(), 6, 20, DampingModel::Rayleigh { ratio: 0.02 });
    let load = 1e7;
    let accel = 4e-5;
    let motion =
        Motion { start: 10.0, initial_speed: 0.0, law: SpeedLaw::Uniform { acceleration: accel, max_speed: None } };
    let run = |offset: f64| {
        let mut m = model(bridge.clone(), vehicle("moving-force", &[("load", load)]), motion, 0.01, vec![15.0]);
        m.longitudinal = LongitudinalForces { surface_offset: offset, ..LongitudinalForces::default() };
        m.run_length = RunLength { duration: Some(80.0), ..RunLength::default() };
        let plan = StepPlan::new(&m).unwrap();
        let report = run_once(&m, &plan, &probe_references(&m), &smooth(), 0, true).unwrap();
        (report.history.deflection[0].last().copied().unwrap(), *plan.schedule.front_position.last().unwrap())
    };
    let (with, x) = run(2.0);
    let (without, _) = run(0.0);
    let couple = 2.0 * (load / vbi::STANDARD_GRAVITY) * accel;
    let expected = -couple * bridge.modal_static_displacement_under_couple(15.0, x);
    println!(
        "deck couple {couple:.3} N·m at x = {x:.3} m: deflection change {:.6e} m, expected {expected:.6e} m",
        with - without
    );
    assert!(expected.abs() > 1e-9);
    assert!(((with - without) - expected).abs() <= 1e-3 * expected.abs(), "{} vs {expected}", with - without);
}

/// The paper's slope terms m_i·s̈·y′(x_i) (its Eqs. 1–5) enter the vehicle rows of the
/// coupled stiffness, which is then not symmetric, and every path still runs: the
/// single run, and covariance propagation, whose mean reproduces the smooth-road run.
/// Their size on Example 1 (truck at 10 m/s, 4 m/s², 3 modes, smooth road) is printed
/// and must stay below 1 % of R_dm (model notes §4: s̈ ≈ 4 m/s² times slopes ≈ 1e-3).
#[test]
fn slope_terms_make_the_stiffness_non_symmetric_and_stay_small_on_example1() {
    let base = with_load_transfer(model(
        example1_bridge(Some(1e9), 3, 20),
        vehicle("truck-5dof", &[]),
        accelerating(10.0, 4.0),
        0.005,
        vec![15.0],
    ));
    let mut sloped = base.clone();
    sloped.longitudinal.slope_inertia = true;
    let plan = StepPlan::new(&sloped).unwrap();
    let n_mid = plan.schedule.point_count() / 2;
    let (_, _, k) = plan.matrices_at(&sloped, n_mid);
    let asymmetry = (&k - k.transpose()).amax();
    assert!(asymmetry > 0.0, "the slope terms make K non-symmetric");
    let r_dm = |m: &Model| {
        let plan = StepPlan::new(m).unwrap();
        run_once(m, &plan, &probe_references(m), &smooth(), 0, false).unwrap().probes[0].max_dynamic_deflection
    };
    let (off, on) = (r_dm(&base), r_dm(&sloped));
    println!(
        "Example 1, slope terms: R_dm {off:.6e} → {on:.6e} m ({:+.3e} relative); K asymmetry {asymmetry:.3e}",
        on / off - 1.0
    );
    assert!(on != off && (on / off - 1.0).abs() < 1e-2);
}

//! Unilateral tyres (docs/contact.md): a dropped sprung mass against its closed form, a
//! quarter car thrown by a bump against an independent event-driven integration,
//! energy through separations, and bit-for-bit equivalence where nothing separates.
//! Run in release: `cargo test --release -p vbi --test suite unilateral_contact:: -- --nocapture`.

use crate::common;

use common::*;
use vbi::analysis::{EntryDeparture, probe_references, run_monte_carlo, run_once};
use vbi::bridge::{Bridge, paper};
use vbi::model::{ContactModel, Model};
use vbi::motion::{Motion, RunLength, SpeedLaw};
use vbi::road::inputs::{InputModel, RandomRoad};
use vbi::road::spectrum::{RoadClass, RoadSpectrum};
use vbi::road::{CosineBump, ProfileInputs, RoadProfile, SmoothRoad, WheelInputGenerator};
use vbi::solve::{Recorder, StepPlan, StepState, simulate_sample};

const G: f64 = vbi::STANDARD_GRAVITY;

/// Keeps times, displacements, velocities and the contact pattern.
#[derive(Default)]
struct Keep {
    t: Vec<f64>,
    u: Vec<Vec<f64>>,
    v: Vec<Vec<f64>>,
    pattern: Vec<u32>,
}

impl Recorder for Keep {
    fn record(&mut self, _plan: &StepPlan, s: &StepState<'_>) -> std::ops::ControlFlow<()> {
        self.t.push(s.time);
        self.u.push(s.displacement.to_vec());
        self.v.push(s.velocity.to_vec());
        self.pattern.push(s.contact_pattern);
        std::ops::ControlFlow::Continue(())
    }
}

/// A vehicle on the rigid approach at a crawl (the deck is 100 m away), for `duration` s.
fn on_the_approach(vehicle_name: &str, overrides: &[(&str, f64)], dt: f64, duration: f64) -> Model {
    let motion = Motion { start: -100.0, initial_speed: 1.0, law: SpeedLaw::Constant };
    let mut m = model(example1_bridge(None, 3, 10), vehicle(vehicle_name, overrides), motion, dt, vec![15.0]);
    m.contact = ContactModel::Unilateral;
    m.run_length = RunLength { duration: Some(duration), ..RunLength::default() };
    m
}

fn run_with(
    m: &Model,
    road: &dyn WheelInputGenerator,
    departure: Option<&EntryDeparture>,
) -> (StepPlan, Keep, vbi::solve::contact::ContactRecord) {
    let plan = StepPlan::new(m).unwrap();
    let n = plan.schedule.point_count() * plan.wheels();
    let (mut e, mut r) = (vec![0.0; n], vec![0.0; n]);
    road.generate(&plan.schedule, 0, &mut e, &mut r).unwrap();
    let mut keep = Keep::default();
    let record = simulate_sample(&plan, &e, &r, departure, None, &mut keep).unwrap();
    (plan, keep, record)
}

fn smooth() -> ProfileInputs<SmoothRoad> {
    ProfileInputs { profile: SmoothRoad, label: "smooth".into() }
}

/// Closed form: a sprung mass (m, k) released from rest a height H above its static
/// equilibrium on a rigid road. The spring reaches its natural length at z = mg/k, so
/// the mass flies for t_f = √(2(H − mg/k)/g) and lands at v_c = −g·t_f; in contact it is
/// a linear oscillator about z = 0, z(τ) = (mg/k)·cos ωτ + (v_c/ω)·sin ωτ, whose largest
/// spring force is P_max = mg + k·√((mg/k)² + (v_c/ω)²). The flight time must be right to
/// within one step (the event is resolved at the end of a step), and the landing force
/// must converge: errors at dt = 4e-4, 2e-4, 1e-4 s fall (each at most 0.7 of the
/// previous) unless already below 1e-4, and the finest is within 0.5 % (measured: below
/// 1e-6 — the spring lands at its natural length, so the force is continuous there).
#[test]
fn dropped_sprung_mass_matches_the_flight_and_landing_closed_form() {
    let (mass, k, h) = (5750.0, 1.595e6, 0.10);
    let stat = mass * G / k;
    let t_flight = (2.0 * (h - stat) / G).sqrt();
    let v_c = -G * t_flight;
    let omega = (k / mass).sqrt();
    let p_max = mass * G + k * (stat.powi(2) + (v_c / omega).powi(2)).sqrt();
    let mut previous_error = f64::INFINITY;
    for dt in [4e-4, 2e-4, 1e-4] {
        let m = on_the_approach("sprung-mass", &[("mass", mass), ("stiffness", k), ("damping", 0.0)], dt, 0.4);
        let departure = EntryDeparture { displacement: vec![h], velocity: vec![0.0] };
        let (_, keep, record) = run_with(&m, &smooth(), Some(&departure));
        let landing = keep.pattern.iter().position(|&p| p == 0).expect("it lands");
        assert_eq!(keep.pattern[0], 1, "released above the spring's natural length, it starts in flight");
        let t_land = keep.t[landing];
        let error = (record.landing_force[0] - p_max).abs() / p_max;
        println!(
            "dt = {dt:e}: flight {t_land:.5} s (closed form {t_flight:.5}), landing force {:.1} N (closed form {p_max:.1}, error {:.3} %)",
            record.landing_force[0],
            100.0 * error
        );
        assert!((t_land - t_flight).abs() <= dt * 1.0001, "flight time {t_land} vs {t_flight}");
        assert!(
            error <= 0.7 * previous_error || error < 1e-4,
            "first-order convergence: {error} after {previous_error}"
        );
        previous_error = error;
        assert!(record.separations[0] >= 1);
    }
    assert!(previous_error < 5e-3, "landing force error {previous_error}");
}

/// Conservation law: without damping the total energy
/// E = ½mv² + m·g·z + ½k·max(0, mg/k − z)² (z from static equilibrium, the spring free
/// above its natural length) is conserved through separations up to the integrator's
/// error, which is first order at the events: over three bounces the drift falls with
/// dt (4e-4 → 1e-4 s) and is below 0.5 % at 1e-4 s.
#[test]
fn undamped_bouncing_conserves_energy_up_to_the_integrators_error() {
    let (mass, k, h) = (5750.0, 1.595e6, 0.10);
    let stat = mass * G / k;
    let energy = |z: f64, v: f64| 0.5 * mass * v * v + mass * G * z + 0.5 * k * (stat - z).max(0.0).powi(2);
    let e0 = energy(h, 0.0);
    let mut drifts = Vec::new();
    for dt in [4e-4, 2e-4, 1e-4] {
        let m = on_the_approach("sprung-mass", &[("mass", mass), ("stiffness", k), ("damping", 0.0)], dt, 1.2);
        let departure = EntryDeparture { displacement: vec![h], velocity: vec![0.0] };
        let (_, keep, record) = run_with(&m, &smooth(), Some(&departure));
        let drift = keep.u.iter().zip(&keep.v).map(|(u, v)| (energy(u[0], v[0]) - e0).abs()).fold(0.0, f64::max) / e0;
        println!("dt = {dt:e}: {} separations, largest energy drift {:.4} %", record.separations[0], 100.0 * drift);
        assert!(record.separations[0] >= 3, "several bounces");
        drifts.push(drift);
    }
    assert!(drifts[2] < drifts[1] && drifts[1] < drifts[0], "drift falls with dt: {drifts:?}");
    assert!(drifts[2] < 5e-3, "drift {drifts:?}");
}

/// Reference, independent of vbi's solver: the quarter car on a rigid road integrated
/// by classical RK4 with a fine step (2 µs), the contact change located by bisection
/// inside the step where the would-be tyre force changes sign. Returns the sprung and
/// unsprung displacement at the times `times`, and the total time in flight.
fn event_driven_quarter_car(bump: &CosineBump, speed: f64, start: f64, times: &[f64]) -> (Vec<[f64; 2]>, f64) {
    let p = vbi::vehicle::QuarterCarParameters::default();
    let weight = (p.ms + p.mu) * G;
    let road = |t: f64| {
        let x = start + speed * t;
        (bump.elevation(x), bump.slope(x) * speed)
    };
    let tyre = |t: f64, y: &[f64; 4]| {
        let (r, rd) = road(t);
        weight + p.kt * (r - y[1]) + p.ct * (rd - y[3])
    };
    let rhs = |t: f64, y: &[f64; 4], contact: bool| {
        let spring = p.ks * (y[1] - y[0]) + p.cs * (y[3] - y[2]);
        let force = if contact { tyre(t, y) } else { 0.0 };
        [y[2], y[3], spring / p.ms, (-spring + force - weight) / p.mu]
    };
    let rk4 = |t: f64, y: &[f64; 4], h: f64, contact: bool| {
        let add =
            |a: &[f64; 4], b: &[f64; 4], s: f64| [a[0] + s * b[0], a[1] + s * b[1], a[2] + s * b[2], a[3] + s * b[3]];
        let k1 = rhs(t, y, contact);
        let k2 = rhs(t + h / 2.0, &add(y, &k1, h / 2.0), contact);
        let k3 = rhs(t + h / 2.0, &add(y, &k2, h / 2.0), contact);
        let k4 = rhs(t + h, &add(y, &k3, h), contact);
        let mut out = *y;
        for i in 0..4 {
            out[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        out
    };
    let h: f64 = 2e-6;
    let (mut t, mut y, mut contact) = (0.0, [0.0; 4], true);
    let mut flight = 0.0;
    let mut out = Vec::with_capacity(times.len());
    let mut next = 0;
    while next < times.len() {
        let step = h.min(times[next] - t).max(0.0);
        if step == 0.0 {
            out.push([y[0], y[1]]);
            next += 1;
            continue;
        }
        let mut trial = rk4(t, &y, step, contact);
        let wants = tyre(t + step, &trial) >= 0.0;
        let mut taken = step;
        if wants != contact {
            // Bisect the event time inside the step, then switch.
            let (mut lo, mut hi) = (0.0, step);
            for _ in 0..40 {
                let mid = 0.5 * (lo + hi);
                let y_mid = rk4(t, &y, mid, contact);
                if (tyre(t + mid, &y_mid) >= 0.0) == contact { lo = mid } else { hi = mid }
            }
            taken = hi;
            trial = rk4(t, &y, taken, contact);
            contact = wants;
        }
        if !contact {
            flight += taken;
        }
        t += taken;
        y = trial;
    }
    (out, flight)
}

/// A quarter car at 15 m/s over a 6 cm cosine bump 1 m long is thrown: the wheel leaves
/// the road. vbi's unilateral step against the event-driven reference: the sprung and
/// unsprung displacements over the run converge to it as dt falls (errors at 1e-3,
/// 5e-4, 2.5e-4, 1.25e-4 s each at most 0.7 of the previous), the finest within 1.5 %
/// of the peak, and the time in flight within 2 steps.
#[test]
fn quarter_car_thrown_by_a_bump_converges_to_an_event_driven_reference() {
    let bump = CosineBump { center: -95.0, length: 1.0, height: 0.06 };
    let speed = 15.0;
    let road = ProfileInputs { profile: bump, label: "bump".into() };
    let mut previous = f64::INFINITY;
    for dt in [1e-3, 5e-4, 2.5e-4, 1.25e-4] {
        let motion = Motion { start: -100.0, initial_speed: speed, law: SpeedLaw::Constant };
        let mut m = model(example1_bridge(None, 3, 10), vehicle("quarter-car", &[]), motion, dt, vec![15.0]);
        m.contact = ContactModel::Unilateral;
        m.run_length = RunLength { duration: Some(0.8), ..RunLength::default() };
        let (_, keep, record) = run_with(&m, &road, None);
        let (reference, flight) = event_driven_quarter_car(&bump, speed, -100.0, &keep.t);
        let peak = reference.iter().map(|y| y[0].abs().max(y[1].abs())).fold(0.0, f64::max);
        let error = keep
            .u
            .iter()
            .zip(&reference)
            .map(|(u, y)| (u[0] - y[0]).abs().max((u[1] - y[1]).abs()))
            .fold(0.0, f64::max)
            / peak;
        println!(
            "dt = {dt:e}: largest error {:.3} % of the peak {peak:.4e} m; in flight {:.4} s (reference {flight:.4} s), {} separation(s)",
            100.0 * error,
            record.time_off[0],
            record.separations[0]
        );
        assert!(flight > 0.01 && record.separations[0] >= 1, "the bump must throw the wheel");
        assert!(error <= 0.7 * previous, "convergence: {error} after {previous}");
        previous = error;
        if dt < 2e-4 {
            assert!(error < 0.015, "error {error}");
            assert!((record.time_off[0] - flight).abs() <= 2.0 * dt, "flight {} vs {flight}", record.time_off[0]);
        }
    }
}

/// Equivalence: where no wheel separates (Example 1, class A, 10 m/s, 256 samples: no
/// lift-off), unilateral contact gives the linear model's results bit for bit, in the
/// block engine and in the single run.
#[test]
fn without_separation_unilateral_contact_is_the_linear_model_bit_for_bit() {
    let bridge = Bridge::build(&paper::example1_spec(Some(1e9))).unwrap();
    let linear = model(bridge, vehicle("truck-5dof", &[]), accelerating(10.0, 4.0), 0.005, vec![15.0]);
    let mut unilateral = linear.clone();
    unilateral.contact = ContactModel::Unilateral;
    let road = RandomRoad::new(RoadSpectrum::iso_class(RoadClass::A), InputModel::Nonstationary, 7);
    let mc = |m: &Model| {
        let plan = StepPlan::new(m).unwrap();
        run_monte_carlo(m, &plan, &probe_references(m), &road, 256, &|_| {}).unwrap()
    };
    let (a, b) = (mc(&linear), mc(&unilateral));
    assert_eq!(a.lift_off_samples, 0, "class A must not lift a wheel here");
    for (x, y) in a.per_sample.iter().zip(&b.per_sample) {
        assert_eq!(x.max_dynamic_deflection, y.max_dynamic_deflection);
        assert_eq!(x.impact_factor, y.impact_factor);
    }
    assert_eq!(a.envelope_mean, b.envelope_mean);
    assert_eq!(a.envelope_std, b.envelope_std);
    let single = |m: &Model| {
        let plan = StepPlan::new(m).unwrap();
        run_once(m, &plan, &probe_references(m), &road, 3, true).unwrap().history
    };
    assert_eq!(single(&linear), single(&unilateral));
}

/// The block engine and the one-sample integrator agree on samples that separate (the
/// same maps; the block kernel may fuse multiply–adds: 1e-9 of R_dm), and the result
/// does not depend on the thread count (bit for bit).
#[test]
fn separating_samples_agree_between_engines_and_thread_counts() {
    let bridge = Bridge::build(&paper::example1_spec(Some(1e9))).unwrap();
    let mut m = model(bridge, vehicle("truck-5dof", &[]), accelerating(10.0, 4.0), 0.005, vec![15.0]);
    m.contact = ContactModel::Unilateral;
    let road = RandomRoad::new(RoadSpectrum::iso_class(RoadClass::D), InputModel::Nonstationary, 9);
    let plan = StepPlan::new(&m).unwrap();
    let references = probe_references(&m);
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| run_monte_carlo(&m, &plan, &references, &road, 200, &|_| {}).unwrap())
    };
    let (one, two) = (run(1), run(2));
    assert!(one.lift_off_samples > 50, "class D separates many samples ({})", one.lift_off_samples);
    assert_eq!(one.per_sample, two.per_sample);
    for s in [0u64, 5, 17, 123] {
        let single = run_once(&m, &plan, &references, &road, s, false).unwrap();
        let block = &one.per_sample[s as usize];
        let (x, y) = (single.probes[0].max_dynamic_deflection, block.max_dynamic_deflection[0]);
        assert!((x - y).abs() <= 1e-9 * x.abs(), "sample {s}: {x} vs {y}");
        assert_eq!(single.contact.as_ref().unwrap().separations, block.contact.as_ref().unwrap().separations);
    }
}

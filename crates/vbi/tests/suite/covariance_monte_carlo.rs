//! Covariance propagation against Monte Carlo of the same model (run in release:
//! `cargo test --release -p vbi --test suite covariance_monte_carlo:: -- --nocapture`).
//!
//! Tolerance. The response is Gaussian (a linear system driven by Gaussian inputs), so
//! the relative standard error of a sample std from N = 20 000 independent samples is
//! 1/√(2(N − 1)) = 0.50 %. The check is pointwise over every time point where the std
//! exceeds 10 % of its peak (≈ 400–900 points per probe, two probes), and the largest of
//! that many (correlated) deviations is expected near 3–3.5 SE; 3 % is 6 SE, so a
//! failure means a real discrepancy, not bad luck. The mean is checked the same way
//! against its SE std/√N with 5 SE.
//!
//! Every run uses the fixed seed of the road; sample i has its own stream.

use crate::common;

use std::ops::ControlFlow;
use std::time::Instant;

use common::*;
use rayon::prelude::*;
use vbi::analysis::covariance::{CovarianceResult, CovarianceSettings, propagate_covariance};
use vbi::analysis::{probe_references, run_monte_carlo};
use vbi::bridge::{Bridge, paper};
use vbi::model::Model;
use vbi::motion::{Motion, SpeedLaw};
use vbi::road::WheelInputGenerator;
use vbi::road::inputs::{InputModel, RandomRoad};
use vbi::road::spectrum::{RoadClass, RoadSpectrum};
use vbi::solve::{Recorder, StepPlan, StepState, simulate};

const SAMPLES: usize = 20_000;

fn example1(motion: Motion) -> Model {
    let bridge = Bridge::build(&paper::example1_spec(Some(1e9))).unwrap();
    model(bridge, vehicle("truck-5dof", &[]), motion, 0.005, vec![7.5, 15.0])
}

fn braking() -> Motion {
    Motion {
        start: 0.0,
        initial_speed: 10.0,
        law: SpeedLaw::Braking { position: 10.0, deceleration: 5.0, rise_time: 0.3 },
    }
}

/// The paper's "average" road (ISO B), shaped spectrum, stationary initial state.
fn road(model: InputModel, seed: u64) -> RandomRoad {
    RandomRoad::new(RoadSpectrum::iso_class(RoadClass::B), model, seed)
}

/// Largest and RMS relative deviation of `sample` from `exact` over the points where
/// `exact` exceeds 10 % of its peak, and the number of those points.
fn relative_error(sample: &[f64], exact: &[f64]) -> (f64, f64, usize) {
    let peak = exact.iter().fold(0.0f64, |m, v| m.max(*v));
    let mut worst = 0.0f64;
    let mut sum = 0.0;
    let mut count = 0;
    for (s, e) in sample.iter().zip(exact) {
        if *e > 0.1 * peak {
            let r = (s - e) / e;
            worst = worst.max(r.abs());
            sum += r * r;
            count += 1;
        }
    }
    (worst, (sum / count as f64).sqrt(), count)
}

/// Largest |mean_mc − mean| in units of the SE std/√N over the same points.
fn mean_z(sample_mean: &[f64], mean: &[f64], std: &[f64], samples: usize) -> f64 {
    let peak = std.iter().fold(0.0f64, |m, v| m.max(*v));
    sample_mean
        .iter()
        .zip(mean)
        .zip(std)
        .filter(|(_, s)| **s > 0.1 * peak)
        .map(|((a, b), s)| (a - b).abs() / (s / (samples as f64).sqrt()))
        .fold(0.0, f64::max)
}

fn covariance(m: &Model, plan: &StepPlan, road: &RandomRoad, pade_order: usize) -> CovarianceResult {
    let settings = CovarianceSettings { pade_order, ..CovarianceSettings::default() };
    propagate_covariance(m, plan, &probe_references(m), road, &settings).unwrap()
}

/// Run Monte Carlo and compare the deflection envelope of every probe. Returns the
/// worst relative std error.
fn compare(name: &str, m: &Model, road: &RandomRoad) -> f64 {
    compare_with(name, m, road, 1, 0.03)
}

/// [`compare`] with the Padé order of the road filter and the tolerance on the std.
fn compare_with(name: &str, m: &Model, road: &RandomRoad, pade_order: usize, tolerance: f64) -> f64 {
    let plan = StepPlan::new(m).unwrap();
    let references = probe_references(m);
    let t0 = Instant::now();
    let mc = run_monte_carlo(m, &plan, &references, road, SAMPLES, &|_| {}).unwrap();
    let t_mc = t0.elapsed().as_secs_f64();
    let t1 = Instant::now();
    let cov = covariance(m, &plan, road, pade_order);
    let t_cov = t1.elapsed().as_secs_f64();
    let mut worst = 0.0f64;
    for p in 0..m.probes.len() {
        let (max, rms, count) = relative_error(&mc.envelope_std[p], &cov.std_deflection[p]);
        let z = mean_z(&mc.envelope_mean[p], &cov.mean_deflection[p], &cov.std_deflection[p], SAMPLES);
        println!(
            "{name}, probe {} m: std max rel error {:.2} %, rms {:.2} % over {count} points; mean max |z| {z:.2}",
            m.probes[p],
            100.0 * max,
            100.0 * rms
        );
        assert!(max < tolerance, "{name}: std differs from Monte Carlo by {:.2} %", 100.0 * max);
        assert!(z < 5.0, "{name}: mean differs from Monte Carlo by {z:.2} SE");
        worst = worst.max(max);
    }
    println!(
        "{name}: {} steps; Monte Carlo {SAMPLES} samples {t_mc:.3} s, covariance {:.2} ms",
        plan.steps(),
        1e3 * t_cov
    );
    worst
}

/// Example 1 accelerating (10 m/s, 4 m/s²) over the average road, nonstationary inputs
/// (the paper's Eq. 20 and Eq. 24): std(t) from the covariance matches 20 000 samples.
#[test]
fn accelerating_nonstationary_matches_monte_carlo() {
    compare("accelerating, nonstationary", &example1(accelerating(10.0, 4.0)), &road(InputModel::Nonstationary, 11));
}

/// Example 1 braking (constant 10 m/s to x = 10 m, then 5 m/s² reached over 0.3 s, to
/// rest on the deck; held 2 s): the inputs freeze at the stop, and the std decays with
/// the bridge's free vibration.
#[test]
fn braking_nonstationary_matches_monte_carlo() {
    compare("braking, nonstationary", &example1(braking()), &road(InputModel::Nonstationary, 12));
}

/// The paper's "stationary random inputs" (v frozen at v0) on the accelerating case.
#[test]
fn stationary_model_matches_monte_carlo() {
    compare("accelerating, stationary", &example1(accelerating(10.0, 4.0)), &road(InputModel::Stationary, 13));
}

/// The spatial model with a single wheel (quarter car) involves no delay: its input is
/// the OU profile sampled at s(t), which the filter reproduces exactly in distance
/// (the profile's linear interpolation between 0.05 m grid points lowers the variance
/// by at most Ω_c·Δx/2 = 0.17 %, road docs §2, well inside the tolerance).
#[test]
fn spatial_single_wheel_matches_monte_carlo() {
    let bridge = Bridge::build(&paper::example1_spec(Some(1e9))).unwrap();
    let m = model(bridge, vehicle("quarter-car", &[]), accelerating(10.0, 4.0), 0.005, vec![7.5, 15.0]);
    compare("quarter car, spatial", &m, &road(InputModel::Spatial, 16));
}

/// Two trucks in two lanes (docs/traffic.md §3): one forward from x = 0 at 10 m/s
/// accelerating at 2 m/s², one backward from x = 30 m at 12 m/s, nonstationary inputs
/// (one filter per vehicle, independent): the stacked filter's std matches 20 000
/// samples within 3 % (6 SE, as above).
#[test]
fn two_vehicles_in_two_lanes_match_monte_carlo() {
    use vbi::traffic::{Direction, Traffic, TrafficVehicle};
    let bridge = Bridge::build(&paper::example1_spec(Some(1e9))).unwrap();
    let truck = |name: &str, motion: Motion, lane: u32, direction: Direction| TrafficVehicle {
        name: name.into(),
        vehicle: vehicle("truck-5dof", &[]),
        motion,
        lane,
        direction,
        longitudinal: vbi::model::LongitudinalForces::default(),
    };
    let vehicles = vec![
        truck("a", accelerating(10.0, 2.0), 1, Direction::Forward),
        truck("b", Motion::constant(0.0, 12.0), 2, Direction::Backward),
    ];
    let mut m = Model::with_traffic(bridge, Traffic { vehicles }, vec![7.5, 15.0]).unwrap();
    m.solver.time_step = 0.005;
    compare("two lanes, nonstationary", &m, &road(InputModel::Nonstationary, 21));
}

/// Two trucks in one lane on the spatial road (docs/traffic.md §3). The covariance
/// propagation refuses them, because a Padé delay cannot stand in for the road between
/// vehicles: measured here (with `lane_delays` forced on) against 4 000 samples
/// (relative SE of a std 1.1 %), order 3, follower 5.5 m behind, the std at mid-span is
/// off by more than 5 % (8.7 % measured when written). The refusal is the default.
#[test]
fn a_convoy_in_one_lane_is_refused_because_pade_delays_between_vehicles_are_off() {
    use vbi::traffic::{Direction, Traffic, TrafficVehicle};
    let bridge = Bridge::build(&paper::example1_spec(Some(1e9))).unwrap();
    let truck = |name: &str, start: f64| TrafficVehicle {
        name: name.into(),
        vehicle: vehicle("truck-5dof", &[]),
        motion: Motion::constant(start, 10.0),
        lane: 1,
        direction: Direction::Forward,
        longitudinal: vbi::model::LongitudinalForces::default(),
    };
    let mut m = Model::with_traffic(
        bridge,
        Traffic { vehicles: vec![truck("leader", 0.0), truck("follower", -5.5)] },
        vec![7.5, 15.0],
    )
    .unwrap();
    m.solver.time_step = 0.005;
    let plan = StepPlan::new(&m).unwrap();
    let references = probe_references(&m);
    let r = road(InputModel::Spatial, 22);
    let refused = propagate_covariance(
        &m,
        &plan,
        &references,
        &r,
        &CovarianceSettings { pade_order: 3, ..CovarianceSettings::default() },
    );
    let message = refused.expect_err("one lane with two vehicles must be refused").to_string();
    assert!(message.contains("one lane") && message.contains("Monte Carlo"), "{message}");
    let mc = run_monte_carlo(&m, &plan, &references, &r, 4000, &|_| {}).unwrap();
    let settings = CovarianceSettings { pade_order: 3, lane_delays: true, ..CovarianceSettings::default() };
    let cov = propagate_covariance(&m, &plan, &references, &r, &settings).unwrap();
    let (max, rms, _) = relative_error(&mc.envelope_std[1], &cov.std_deflection[1]);
    println!("one lane, follower 5.5 m behind, Padé 3: std max error {:.2} %, rms {:.2} %", 100.0 * max, 100.0 * rms);
    assert!(max > 0.05, "the Padé stand-in is better than documented ({:.2} %): revisit the refusal", 100.0 * max);
}

/// Per-time-point ensemble mean and variance of the contact forces and deflections of
/// `samples` runs of `simulate` (Welford within a chunk, Chan across chunks).
struct Moments {
    count: f64,
    mean: Vec<f64>,
    m2: Vec<f64>,
}

/// Records `[point][wheel force..., probe deflection...]` into Welford sums.
struct Accumulate<'a> {
    rows: &'a [Vec<f64>],
    nw: usize,
    values: Vec<f64>,
}

impl Recorder for Accumulate<'_> {
    fn record(&mut self, plan: &StepPlan, s: &StepState<'_>) -> ControlFlow<()> {
        let nv = plan.vehicle_dofs;
        let width = self.nw + self.rows.len();
        let base = s.point * width;
        for j in 0..self.nw {
            // Contact force P = G + kt (h − z) (these runs have no tyre damper).
            let contact = &plan.contacts[s.point][j];
            let mut h = s.elevation[j];
            if contact.on_deck {
                h += contact.mode_values.iter().zip(&s.displacement[nv..]).map(|(a, b)| a * b).sum::<f64>();
            }
            let dof = plan.wheel_dof[j].unwrap();
            self.values[base + j] = plan.static_loads[j] + plan.tyre_stiffness[j] * (h - s.displacement[dof]);
        }
        for (p, row) in self.rows.iter().enumerate() {
            self.values[base + self.nw + p] = row.iter().zip(&s.displacement[nv..]).map(|(a, b)| a * b).sum();
        }
        ControlFlow::Continue(())
    }
}

fn ensemble(m: &Model, plan: &StepPlan, road: &RandomRoad, samples: usize) -> (Moments, usize) {
    let geometry = vbi::analysis::ProbeGeometry::new(&m.bridge, &m.probes);
    let nw = plan.wheels();
    let width = nw + m.probes.len();
    let size = plan.schedule.point_count() * width;
    let chunk = 250;
    let parts: Vec<Moments> = (0..samples.div_ceil(chunk))
        .into_par_iter()
        .map(|c| {
            let inputs = plan.schedule.point_count() * nw;
            let (mut e, mut r) = (vec![0.0; inputs], vec![0.0; inputs]);
            let mut acc = Accumulate { rows: &geometry.deflection_rows, nw, values: vec![0.0; size] };
            let mut out = Moments { count: 0.0, mean: vec![0.0; size], m2: vec![0.0; size] };
            for s in c * chunk..((c + 1) * chunk).min(samples) {
                road.generate(&plan.schedule, s as u64, &mut e, &mut r).unwrap();
                simulate(plan, &e, &r, &mut acc).unwrap();
                out.count += 1.0;
                for k in 0..size {
                    let delta = acc.values[k] - out.mean[k];
                    out.mean[k] += delta / out.count;
                    out.m2[k] += delta * (acc.values[k] - out.mean[k]);
                }
            }
            out
        })
        .collect();
    let mut total = Moments { count: 0.0, mean: vec![0.0; size], m2: vec![0.0; size] };
    for p in parts {
        let n = total.count + p.count;
        for k in 0..size {
            let delta = p.mean[k] - total.mean[k];
            total.mean[k] += delta * p.count / n;
            total.m2[k] += p.m2[k] + delta * delta * total.count * p.count / n;
        }
        total.count = n;
    }
    (total, width)
}

/// Column `col` of the ensemble std, `[point]`.
fn ensemble_std(moments: &Moments, width: usize, col: usize) -> Vec<f64> {
    (0..moments.mean.len() / width).map(|n| (moments.m2[n * width + col] / (moments.count - 1.0)).sqrt()).collect()
}

/// The contact forces of the accelerating nonstationary case against an independent
/// ensemble of `simulate` runs (20 000 samples; same tolerance argument as above).
#[test]
fn contact_force_std_matches_monte_carlo() {
    let m = example1(accelerating(10.0, 4.0));
    let plan = StepPlan::new(&m).unwrap();
    let road = road(InputModel::Nonstationary, 14);
    let cov = covariance(&m, &plan, &road, 1);
    let (moments, width) = ensemble(&m, &plan, &road, SAMPLES);
    for (j, name) in ["front", "rear"].iter().enumerate() {
        let (max, rms, count) = relative_error(&ensemble_std(&moments, width, j), &cov.std_contact_force[j]);
        println!(
            "contact force {name}: std max rel error {:.2} %, rms {:.2} % over {count} points",
            100.0 * max,
            100.0 * rms
        );
        assert!(max < 0.03, "{name} contact force std differs by {:.2} %", 100.0 * max);
    }
}

/// Padé orders 1–3 for the spatial model, against Monte Carlo of the spatial model
/// (whose trailing wheel sees the exact delay: the same profile, 4.2 m later). The
/// front wheel is exact in both; the error is the Padé delay's. Reported for the
/// mid-span deflection and the rear contact force, for constant speed and the
/// accelerating case.
#[test]
fn pade_orders_against_spatial_monte_carlo() {
    let mut table = Vec::new();
    for (name, motion) in [("constant 10 m/s", constant(10.0)), ("accelerating", accelerating(10.0, 4.0))] {
        let m = example1(motion);
        let plan = StepPlan::new(&m).unwrap();
        let road = road(InputModel::Spatial, 15);
        let (moments, width) = ensemble(&m, &plan, &road, SAMPLES);
        let mc_rear = ensemble_std(&moments, width, 1);
        let mc_front = ensemble_std(&moments, width, 0);
        let mc_mid = ensemble_std(&moments, width, 2 + 1);
        let mut errors = Vec::new();
        for order in 1..=3 {
            let cov = covariance(&m, &plan, &road, order);
            let front = relative_error(&mc_front, &cov.std_contact_force[0]);
            let rear = relative_error(&mc_rear, &cov.std_contact_force[1]);
            let mid = relative_error(&mc_mid, &cov.std_deflection[1]);
            println!(
                "spatial, {name}, Padé order {order}: mid-span deflection std max {:.2} % / rms {:.2} %; \
                 rear force max {:.2} % / rms {:.2} %; front force max {:.2} % ({} points)",
                100.0 * mid.0,
                100.0 * mid.1,
                100.0 * rear.0,
                100.0 * rear.1,
                100.0 * front.0,
                mid.2
            );
            errors.push((mid, rear, front));
        }
        table.push((name, errors));
    }
    // The front wheel's input is exact at every order (road tests), but its contact
    // force is not: the body pitches under the rear input. The claims checked are the
    // ones the measurements support: the rms error (over the points where std > 10 %
    // of its peak) falls with the order, for the deflection and for the rear force,
    // and order 3 at least halves order 1's. The Monte Carlo ensemble is shared by the
    // three orders, so its sampling error (rms 0.45 %, see above) is common to all
    // three and does not decide a comparison; the smallest measured step between
    // orders is 1.1 percentage points.
    for (name, errors) in &table {
        for (what, pick) in [("mid-span deflection", 0usize), ("rear contact force", 1)] {
            let rms: Vec<f64> = errors.iter().map(|e| if pick == 0 { e.0.1 } else { e.1.1 }).collect();
            assert!(rms[1] < rms[0] && rms[2] < rms[1], "{name}, {what}: rms error by order {rms:?}");
            assert!(rms[2] < 0.5 * rms[0], "{name}, {what}: order 3 does not halve order 1's error: {rms:?}");
        }
    }
}

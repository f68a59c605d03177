//! The vehicle's state at t = 0 (model notes §5b, docs/vehicle.md §4): the stationary
//! entry law against its Lyapunov solution, against a long approach, and covariance
//! propagation against Monte Carlo from the same law. Run in release:
//! `cargo test --release -p vbi --test suite entry_state:: -- --nocapture`.

use crate::common;

use common::*;
use vbi::analysis::covariance::{CovarianceSettings, propagate_covariance};
use vbi::analysis::{Entry, probe_references, run_monte_carlo, wheel_inputs};
use vbi::bridge::{Bridge, paper};
use vbi::model::{EntryState, LongitudinalForces, Model};
use vbi::motion::{Motion, RunLength, SpeedLaw};
use vbi::road::WheelInputGenerator;
use vbi::road::inputs::{InputModel, RandomRoad};
use vbi::road::spectrum::{RoadClass, RoadSpectrum};
use vbi::solve::StepPlan;

fn example1(vehicle_name: &str, motion: Motion, entry: EntryState) -> Model {
    let bridge = Bridge::build(&paper::example1_spec(Some(1e9))).unwrap();
    let mut m = model(bridge, vehicle(vehicle_name, &[]), motion, 0.005, vec![15.0]);
    m.entry = entry;
    m.longitudinal = LongitudinalForces { load_transfer: true, ..LongitudinalForces::default() };
    m
}

fn poor(model: InputModel, seed: u64) -> RandomRoad {
    RandomRoad::new(RoadSpectrum::iso_class(RoadClass::C), model, seed)
}

/// The vehicle's (u, u̇) at t = 0 of `samples` samples.
fn initial_states(m: &Model, road: &RandomRoad, samples: usize) -> Vec<Vec<f64>> {
    let plan = StepPlan::new(m).unwrap();
    let nv = plan.vehicle_dofs;
    let nw = plan.wheels();
    (0..samples as u64)
        .map(|i| {
            let (e, _, departure) = wheel_inputs(m, &plan, road, i).unwrap();
            let d = departure.expect("a stationary entry departs from equilibrium");
            let mut y = vec![0.0; 2 * nv];
            for k in 0..nv {
                let equilibrium: f64 = (0..nw).map(|j| plan.initial_from_elevation[k * nw + j] * e[j]).sum();
                y[k] = equilibrium + d.displacement[k];
                y[nv + k] = d.velocity[k];
            }
            y
        })
        .collect()
}

/// Largest |ĉ_ij − Σ_ij| over SE(ĉ_ij) = √((Σ_ii Σ_jj + Σ_ij²)/N), the standard error
/// of a Gaussian sample covariance, and how many entries (i ≥ j) exceed 3 SE.
fn worst_covariance_z(states: &[Vec<f64>], sigma: &[f64]) -> (f64, usize) {
    let n = states.len() as f64;
    let dim = states[0].len();
    let mean: Vec<f64> = (0..dim).map(|k| states.iter().map(|s| s[k]).sum::<f64>() / n).collect();
    let (mut worst, mut beyond) = (0.0f64, 0);
    for i in 0..dim {
        for j in 0..=i {
            let c = states.iter().map(|s| (s[i] - mean[i]) * (s[j] - mean[j])).sum::<f64>() / (n - 1.0);
            let exact = sigma[i * dim + j];
            let se = ((sigma[i * dim + i] * sigma[j * dim + j] + exact * exact) / n).sqrt();
            if se > 0.0 {
                let z = (c - exact).abs() / se;
                worst = worst.max(z);
                beyond += usize::from(z > 3.0);
            }
        }
    }
    (worst, beyond)
}

/// Reference: the discrete Lyapunov solution of the Newmark step on a rigid road with
/// the Padé road filter (the law the draws are conditioned from). The sample
/// covariance of the vehicle's (u, u̇) at t = 0 of 4000 stationary entries — road from
/// the road's stream, vehicle conditioned on it from the entry stream — matches it
/// within 3 SE per entry (the truck's 10 × 10 covariance, 55 distinct entries,
/// nonstationary and stationary inputs). Of 55 entries at 3 SE, 0.15 are expected
/// beyond by chance: at most 2 may be, and none beyond 4 SE (a real error, e.g. a
/// missing conditional term, gives tens of SE).
#[test]
fn stationary_entry_draws_follow_the_lyapunov_law() {
    for input in [InputModel::Nonstationary, InputModel::Stationary] {
        let m = example1("truck-5dof", constant(10.0), EntryState::Stationary);
        let road = poor(input, 11);
        let plan = StepPlan::new(&m).unwrap();
        let entry = Entry::new(&m, &plan, &road).unwrap();
        let sigma = entry.stationary_covariance().expect("a conditional-law entry").to_vec();
        let states = initial_states(&m, &road, 4000);
        let (z, beyond) = worst_covariance_z(&states, &sigma);
        println!(
            "{input:?}: stationary entry, 4000 draws: worst covariance deviation {z:.2} SE, {beyond} of 55 entries beyond 3 SE"
        );
        assert!(z < 4.0 && beyond <= 2, "{input:?}: worst {z} SE, {beyond} beyond 3 SE");
    }
}

/// The run-up (spatial input) against the same reference for a quarter car, whose one
/// wheel makes the spatial road an exact OU process in the distance travelled — the
/// law the time-domain filter discretizes exactly over v0·dt = 0.05 m, which is the
/// profile's grid step here, so the two laws coincide. 4000 run-ups: within 3 SE per
/// entry. This checks the run-up's length and integration.
#[test]
fn spatial_run_up_reaches_the_stationary_law() {
    let m = example1("quarter-car", constant(10.0), EntryState::Stationary);
    let reference_road = poor(InputModel::Nonstationary, 5);
    let plan = StepPlan::new(&m).unwrap();
    let sigma = Entry::new(&m, &plan, &reference_road).unwrap().stationary_covariance().unwrap().to_vec();
    let spatial = poor(InputModel::Spatial, 5);
    let entry = Entry::new(&m, &plan, &spatial).unwrap();
    println!("quarter car: run-up of {} steps ({:.1} m)", entry.run_up_steps(), entry.run_up_length());
    assert!(entry.run_up_steps() > 0);
    let states = initial_states(&m, &spatial, 4000);
    let (z, beyond) = worst_covariance_z(&states, &sigma);
    println!("spatial run-up, 4000 samples: worst covariance deviation {z:.2} SE over 10 entries");
    assert!(z < 3.0 && beyond == 0, "{z} SE");
}

/// Mean and SE of the impact factor at the probe.
fn mean_impact(m: &Model, road: &RandomRoad, samples: usize) -> (f64, f64) {
    let plan = StepPlan::new(m).unwrap();
    let mc = run_monte_carlo(m, &plan, &probe_references(m), road, samples, &|_| {}).unwrap();
    (mc.probes[0].impact_factor.mean, mc.probes[0].impact_factor.sem)
}

/// Reference: a vehicle that starts in equilibrium 300 m up the approach has arrived in
/// its stationary state when it reaches the bridge (30 s at 10 m/s, against a slowest
/// decay of ≈ 0.4 1/s). The mean impact factor at constant speed from a stationary
/// entry at the bridge equals it within 3 combined SE (2000 samples each), for the
/// time-domain inputs (Lyapunov draws) and for spatial (run-up); an equilibrium start
/// at the entry differs by many SE, which shows the test can fail.
#[test]
fn stationary_entry_equals_an_equilibrium_start_far_up_the_approach() {
    const N: usize = 2000;
    for input in [InputModel::Nonstationary, InputModel::Spatial] {
        let road = poor(input, 3);
        let stationary = mean_impact(&example1("truck-5dof", constant(10.0), EntryState::Stationary), &road, N);
        let far = Motion { start: -300.0, initial_speed: 10.0, law: SpeedLaw::Constant };
        let approach = mean_impact(&example1("truck-5dof", far, EntryState::Equilibrium), &road, N);
        let at_entry = mean_impact(&example1("truck-5dof", constant(10.0), EntryState::Equilibrium), &road, N);
        let se = (stationary.1.powi(2) + approach.1.powi(2)).sqrt();
        let z = (stationary.0 - approach.0) / se;
        let z_entry = (at_entry.0 - approach.0) / (at_entry.1.powi(2) + approach.1.powi(2)).sqrt();
        println!(
            "{input:?}: mean I stationary entry {:.4} ± {:.4}, equilibrium at −300 m {:.4} ± {:.4} ({z:+.2} SE); \
             equilibrium at the entry {:.4} ({z_entry:+.1} SE)",
            stationary.0, stationary.1, approach.0, approach.1, at_entry.0
        );
        assert!(z.abs() < 3.0, "{input:?}: {z} SE");
        assert!(z_entry.abs() > 5.0, "{input:?}: the entry state should matter ({z_entry} SE)");
    }
}

/// Covariance propagation starts from the same law (the Lyapunov solution with the
/// road filter): its std(t) of the deflection against 10 000 Monte Carlo samples with
/// a stationary entry, nonstationary inputs, constant speed and accelerating. The
/// relative SE of a sample std is 1/√(2N) = 0.71 %; 3 % (the tolerance) is
/// 4.2 SE for the worst of ≈ 400 correlated points.
#[test]
fn covariance_from_a_stationary_entry_matches_monte_carlo() {
    const N: usize = 10_000;
    for motion in [constant(10.0), accelerating(10.0, 4.0)] {
        let m = example1("truck-5dof", motion, EntryState::Stationary);
        let road = poor(InputModel::Nonstationary, 21);
        let plan = StepPlan::new(&m).unwrap();
        let references = probe_references(&m);
        let mc = run_monte_carlo(&m, &plan, &references, &road, N, &|_| {}).unwrap();
        let cov = propagate_covariance(&m, &plan, &references, &road, &CovarianceSettings::default()).unwrap();
        let exact = &cov.std_deflection[0];
        let sample = &mc.envelope_std[0];
        let peak = exact.iter().fold(0.0f64, |a, b| a.max(*b));
        let worst = sample
            .iter()
            .zip(exact)
            .filter(|(_, e)| **e > 0.1 * peak)
            .map(|(s, e)| ((s - e) / e).abs())
            .fold(0.0f64, f64::max);
        // The same comparison from an equilibrium start shows the entry matters here.
        let mut eq = m.clone();
        eq.entry = EntryState::Equilibrium;
        let cov_eq =
            propagate_covariance(&eq, &StepPlan::new(&eq).unwrap(), &references, &road, &CovarianceSettings::default())
                .unwrap();
        let peak_eq = cov_eq.std_deflection[0].iter().fold(0.0f64, |a, b| a.max(*b));
        println!(
            "{:?}: stationary entry, std(t) covariance vs {N} samples: worst {:.2} %; peak std {peak:.4e} m (equilibrium entry: {peak_eq:.4e} m)",
            m.motion.law,
            100.0 * worst
        );
        assert!(worst < 0.03, "worst relative deviation {worst}");
        assert!(peak > 1.05 * peak_eq, "a stationary entry raises the response");
    }
}

/// With `entry_state = "stationary"` on a smooth road the start is the equilibrium
/// one (the stationary law of a vehicle on a smooth road is rest): bit for bit.
#[test]
fn stationary_entry_on_a_smooth_road_is_the_equilibrium_start() {
    let smooth = RandomRoad::new(RoadSpectrum::iso_class(RoadClass::C), InputModel::Smooth, 1);
    let m = example1("truck-5dof", accelerating(10.0, 4.0), EntryState::Stationary);
    let mut eq = m.clone();
    eq.entry = EntryState::Equilibrium;
    let run = |m: &Model| {
        let plan = StepPlan::new(m).unwrap();
        vbi::analysis::run_once(m, &plan, &probe_references(m), &smooth, 0, false).unwrap().probes[0]
            .max_dynamic_deflection
    };
    assert_eq!(run(&m).to_bits(), run(&eq).to_bits());
    let _ = (RunLength::default(), smooth.is_random());
}

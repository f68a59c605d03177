//! The vehicle's state at t = 0 (model notes §5b, docs/vehicle.md §4): the stationary
//! entry law against its Lyapunov solution, against a long approach, and covariance
//! propagation against Monte Carlo from the same law. Run in release:
//! `cargo test --release -p vbi --test suite entry_state:: -- --nocapture`.

use crate::common;

use common::*;
use vbi::VbiError;
use vbi::analysis::covariance::{CovarianceSettings, propagate_covariance};
use vbi::analysis::{Entry, MonteCarloResult, probe_references, run_monte_carlo};
use vbi::bridge::{Bridge, paper};
use vbi::model::{EntryState, LongitudinalForces, Model};
use vbi::motion::{Motion, RunLength, SpeedLaw};
use vbi::road::inputs::{InputModel, RandomRoad, TrailingWheels};
use vbi::road::spectrum::{RoadClass, RoadSpectrum};
use vbi::road::{EntryRoad, PreparedInputs, WheelInputGenerator, WheelSchedule};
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

/// The spatial road with exact trailing wheels, and the time-domain road with
/// `trailing = "exact"`: the two roads whose stationary entry makes a run-up.
fn run_up_roads(seed: u64) -> [(&'static str, RandomRoad); 2] {
    let mut exact = poor(InputModel::Nonstationary, seed);
    exact.trailing = TrailingWheels::Exact;
    [("spatial", poor(InputModel::Spatial, seed)), ("nonstationary, trailing exact", exact)]
}

/// The road of `.0` whose stationary entry is the long run-up from equilibrium
/// (T = ln(1000)/(2·decay), 36 s for the truck): the method before the delay-line start,
/// kept as its fallback, and the reference of the delay-line start.
struct LongRunUp<'a>(&'a RandomRoad);

impl WheelInputGenerator for LongRunUp<'_> {
    fn generate(&self, schedule: &WheelSchedule, sample: u64, e: &mut [f64], r: &mut [f64]) -> Result<(), VbiError> {
        self.0.generate(schedule, sample, e, r)
    }
    fn is_random(&self) -> bool {
        self.0.is_random()
    }
    fn prepare<'a>(&'a self, schedule: &'a WheelSchedule) -> Result<Box<dyn PreparedInputs + 'a>, VbiError> {
        self.0.prepare(schedule)
    }
    fn description(&self) -> String {
        self.0.description()
    }
    fn stationary_entry(&self, _: &WheelSchedule) -> Result<EntryRoad, VbiError> {
        Ok(EntryRoad::RunUp { delay_line: None })
    }
}

/// The vehicle's (u, u̇) at t = 0 of `samples` samples (the equilibrium state on the
/// road for an equilibrium start).
fn initial_states(m: &Model, road: &dyn WheelInputGenerator, samples: usize) -> Vec<Vec<f64>> {
    let plan = StepPlan::new(m).unwrap();
    let nv = plan.vehicle_dofs;
    let nw = plan.wheels();
    let entry = Entry::new(m, &plan, road).unwrap();
    let prepared = road.prepare(entry.input_schedule(&plan)).unwrap();
    (0..samples as u64)
        .map(|i| {
            let (e, _, departure) = entry.sample(&plan, prepared.as_ref(), i).unwrap();
            let d = departure.unwrap_or(vbi::analysis::entry::EntryDeparture {
                displacement: vec![0.0; nv],
                velocity: vec![0.0; nv],
            });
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

/// Largest two-sample z of the covariance entries of `a` against `b`:
/// |ĉ_a − ĉ_b| / √(SE_a² + SE_b²), SE² = (ĉ_ii ĉ_jj + ĉ_ij²)/N (a Gaussian sample
/// covariance), and how many entries (i ≥ j) exceed 3.
fn two_sample_covariance_z(a: &[Vec<f64>], b: &[Vec<f64>]) -> (f64, usize) {
    let covariance = |states: &[Vec<f64>]| {
        let n = states.len() as f64;
        let dim = states[0].len();
        let mean: Vec<f64> = (0..dim).map(|k| states.iter().map(|s| s[k]).sum::<f64>() / n).collect();
        let mut c = vec![0.0; dim * dim];
        for i in 0..dim {
            for j in 0..dim {
                c[i * dim + j] = states.iter().map(|s| (s[i] - mean[i]) * (s[j] - mean[j])).sum::<f64>() / (n - 1.0);
            }
        }
        c
    };
    let dim = a[0].len();
    let (ca, cb) = (covariance(a), covariance(b));
    let se2 =
        |c: &[f64], n: usize, i: usize, j: usize| (c[i * dim + i] * c[j * dim + j] + c[i * dim + j].powi(2)) / n as f64;
    let (mut worst, mut beyond) = (0.0f64, 0);
    for i in 0..dim {
        for j in 0..=i {
            let se = (se2(&ca, a.len(), i, j) + se2(&cb, b.len(), i, j)).sqrt();
            if se > 0.0 {
                let z = (ca[i * dim + j] - cb[i * dim + j]).abs() / se;
                worst = worst.max(z);
                beyond += usize::from(z > 3.0);
            }
        }
    }
    (worst, beyond)
}

/// Reference: the long run-up from equilibrium (36 s, 360 m at 10 m/s for the truck,
/// [`LongRunUp`]), which leaves 1e-3 of the equilibrium start in the covariance. The
/// delay-line start (its law conditioned on the road between the axles, then one
/// wheelbase of run-up) gives the same covariance of the truck's (u, u̇) at t = 0:
/// 4000 samples of each, two-sample z per entry of the 10 × 10 covariance (55
/// entries), spatial and exact-trailing time-domain roads. Tolerance as in
/// `stationary_entry_draws_follow_the_lyapunov_law`: at most 2 entries beyond 3 SE, none
/// beyond 4 SE. The equilibrium start fails the same check by far (its velocities are
/// zero), which shows the check can fail.
#[test]
fn delay_line_start_gives_the_entry_covariance_of_the_long_run_up() {
    const N: usize = 4000;
    let m = example1("truck-5dof", constant(10.0), EntryState::Stationary);
    let mut at_equilibrium = m.clone();
    at_equilibrium.entry = EntryState::Equilibrium;
    for (name, road) in run_up_roads(17) {
        let plan = StepPlan::new(&m).unwrap();
        let entry = Entry::new(&m, &plan, &road).unwrap();
        assert!(entry.run_up_length() < 5.0, "{name}: a run-up of one wheelbase, not {} m", entry.run_up_length());
        let delay_line = initial_states(&m, &road, N);
        let long = initial_states(&m, &LongRunUp(&road), N);
        let equilibrium = initial_states(&at_equilibrium, &road, N);
        let (z, beyond) = two_sample_covariance_z(&delay_line, &long);
        let (z_equilibrium, _) = two_sample_covariance_z(&equilibrium, &long);
        println!(
            "{name}: entry covariance, delay-line start ({:.2} m run-up) vs 36 s run-up, {N} samples each: worst \
             {z:.2} SE, {beyond} of 55 beyond 3 SE; equilibrium start: worst {z_equilibrium:.1} SE",
            entry.run_up_length()
        );
        assert!(z < 4.0 && beyond <= 2, "{name}: worst {z} SE, {beyond} beyond 3 SE");
        assert!(z_equilibrium > 10.0, "{name}: the equilibrium start should fail ({z_equilibrium} SE)");
    }
}

/// Reference: the long run-up from equilibrium ([`LongRunUp`], the method the delay-line
/// start replaces). Mean I (deflection at mid-span) at constant 10 m/s, class C, 20 000
/// samples each: the delay-line start within 1 combined SE of it (the issue's
/// tolerance), on the spatial road and with exact trailing wheels (measured: −0.03 and
/// −0.08 SE; the two studies' samples are independent: the profile is generated from
/// the far end of the run-up). The equilibrium start
/// at the entry is tens of SE away, which shows the check can fail. About 20 s in
/// release.
#[test]
fn delay_line_start_gives_the_mean_impact_of_the_long_run_up() {
    const N: usize = 20_000;
    let m = example1("truck-5dof", constant(10.0), EntryState::Stationary);
    let mut at_equilibrium = m.clone();
    at_equilibrium.entry = EntryState::Equilibrium;
    for (name, road) in run_up_roads(29) {
        let delay_line = mean_impact(&m, &road, N);
        let long = mean_impact(&m, &LongRunUp(&road), N);
        let equilibrium = mean_impact(&at_equilibrium, &road, N);
        let se = (delay_line.1.powi(2) + long.1.powi(2)).sqrt();
        let z = (delay_line.0 - long.0) / se;
        let z_equilibrium = (equilibrium.0 - long.0) / (equilibrium.1.powi(2) + long.1.powi(2)).sqrt();
        println!(
            "{name}: mean I, {N} samples: delay-line start {:.4} ± {:.4}, 36 s run-up {:.4} ± {:.4} ({z:+.2} combined \
             SE); equilibrium start {:.4} \
             ({z_equilibrium:+.1} SE)",
            delay_line.0, delay_line.1, long.0, long.1, equilibrium.0
        );
        assert!(z.abs() < 1.0, "{name}: {z} SE");
        assert!(z_equilibrium.abs() > 5.0, "{name}: the entry state should matter ({z_equilibrium} SE)");
    }
}

/// The Monte Carlo study of `m` on `road`.
fn study(m: &Model, road: &dyn WheelInputGenerator, samples: usize) -> MonteCarloResult {
    let plan = StepPlan::new(m).unwrap();
    run_monte_carlo(m, &plan, &probe_references(m), road, samples, &|_| {}).unwrap()
}

/// Mean and SE of the impact factor at the probe.
fn mean_impact(m: &Model, road: &dyn WheelInputGenerator, samples: usize) -> (f64, f64) {
    let mc = study(m, road, samples);
    (mc.probes[0].impact_factor.mean, mc.probes[0].impact_factor.sem)
}

/// Reference: a vehicle that starts in equilibrium 300 m up the approach has arrived in
/// its stationary state when it reaches the bridge (30 s at 10 m/s, against a slowest
/// decay of ≈ 0.4 1/s). The mean impact factor at constant speed from a stationary
/// entry at the bridge equals it within 3 combined SE (2000 samples each), for the
/// time-domain inputs (Lyapunov draws), for spatial and for the time-domain inputs with
/// `trailing = "exact"` (delay-line start and run-up); an equilibrium start
/// at the entry differs by many SE, which shows the test can fail.
#[test]
fn stationary_entry_equals_an_equilibrium_start_far_up_the_approach() {
    const N: usize = 2000;
    let mut exact = poor(InputModel::Nonstationary, 3);
    exact.trailing = TrailingWheels::Exact;
    for road in [poor(InputModel::Nonstationary, 3), poor(InputModel::Spatial, 3), exact] {
        let input = format!("{:?}, trailing {:?}", road.model, road.trailing);
        let stationary = mean_impact(&example1("truck-5dof", constant(10.0), EntryState::Stationary), &road, N);
        let far = Motion { start: -300.0, initial_speed: 10.0, law: SpeedLaw::Constant };
        let approach = mean_impact(&example1("truck-5dof", far, EntryState::Equilibrium), &road, N);
        let at_entry = mean_impact(&example1("truck-5dof", constant(10.0), EntryState::Equilibrium), &road, N);
        let se = (stationary.1.powi(2) + approach.1.powi(2)).sqrt();
        let z = (stationary.0 - approach.0) / se;
        let z_entry = (at_entry.0 - approach.0) / (at_entry.1.powi(2) + approach.1.powi(2)).sqrt();
        println!(
            "{input}: mean I stationary entry {:.4} ± {:.4}, equilibrium at −300 m {:.4} ± {:.4} ({z:+.2} SE); \
             equilibrium at the entry {:.4} ({z_entry:+.1} SE)",
            stationary.0, stationary.1, approach.0, approach.1, at_entry.0
        );
        assert!(z.abs() < 3.0, "{input}: {z} SE");
        assert!(z_entry.abs() > 5.0, "{input}: the entry state should matter ({z_entry} SE)");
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

//! Statistical properties of the Monte Carlo engine (issue 4): the standard error falls
//! as 1/√N; the three input models agree at constant speed where they must (and where
//! the rear wheel's Padé delay makes them differ, the difference is measured); for an
//! accelerating vehicle the difference between the models is measured and reported.
//! With exact trailing wheels (`trailing = "exact"`) the three models agree for the
//! two-axle truck too, and `nonstationary` agrees with `spatial` while accelerating.
//!
//! CI runs these in release (`cargo test --release -p vbi --test suite monte_carlo_statistics:: -- --nocapture` prints every figure; docs/monte-carlo.md quotes them). Every run uses
//! fixed seeds; sample i of a seed draws only from its own stream (seed, i), so two
//! seeds give independent estimates.

use crate::common;

use common::*;
use vbi::analysis::{MonteCarloResult, SummaryStats, probe_references, run_monte_carlo};
use vbi::bridge::{Bridge, paper};
use vbi::model::Model;
use vbi::motion::Motion;
use vbi::road::inputs::{InputModel, RandomRoad, TrailingWheels};
use vbi::road::spectrum::{RoadClass, RoadSpectrum};
use vbi::solve::StepPlan;
use vbi::vehicle::VehicleModel;

/// The paper's Example 1 (30 m span on 1e9 N/m bearings, 3 modes, Rayleigh 2 %,
/// dt = 0.005 s), probe at mid-span.
fn example1(vehicle: VehicleModel, motion: Motion) -> Model {
    let bridge = Bridge::build(&paper::example1_spec(Some(1e9))).expect("Example 1 builds");
    model(bridge, vehicle, motion, 0.005, vec![15.0])
}

/// The paper's "poor" road (ISO 8608 class C), shaped spectrum, stationary initial state.
fn poor_road(model: InputModel, seed: u64) -> RandomRoad {
    RandomRoad::new(RoadSpectrum::iso_class(RoadClass::C), model, seed)
}

fn monte_carlo(m: &Model, plan: &StepPlan, road: &RandomRoad, samples: usize) -> MonteCarloResult {
    run_monte_carlo(m, plan, &probe_references(m), road, samples, &|_| {}).expect("Monte Carlo runs")
}

/// Difference of two independent means in units of their combined standard error
/// √(sem_a² + sem_b²).
fn z_score(a: &SummaryStats, b: &SummaryStats) -> f64 {
    (a.mean - b.mean) / a.sem.hypot(b.sem)
}

/// Sample kurtosis m4/m2² (3 for a Gaussian).
fn kurtosis(values: &[f64]) -> f64 {
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    let m2 = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n;
    let m4 = values.iter().map(|v| (v - mean).powi(4)).sum::<f64>() / n;
    m4 / (m2 * m2)
}

/// Convergence: the standard error of the mean falls as 1/√N.
///
/// Example 1, truck accelerating from 10 m/s at 4 m/s², nonstationary inputs, poor road.
/// N1 = 400 samples of seed 101 and N2 = 1600 samples of seed 202 (independent streams).
/// Then sem1/sem2 = 2·std1/std2, and the claim is that this ratio is 2 up to the
/// sampling error of the two sample standard deviations. For independent samples the
/// relative standard error of a sample std is √((κ − 1)/(4N)) (κ the kurtosis; 1/√(2N)
/// for a Gaussian), so that of the ratio is s = √((κ − 1)/4·(1/N1 + 1/N2)), with κ
/// estimated from the pooled 2000 samples (the impact factor is a maximum, so it is
/// skewed and κ > 3). s ≈ 4–5 %; the tolerance is 3·s: a ratio of √2 or 4 (a wrong
/// power of N) is > 6 s away. The two means must also agree within 3 combined SE.
#[test]
fn standard_error_falls_as_one_over_root_n() {
    let m = example1(vehicle("truck-5dof", &[]), accelerating(10.0, 4.0));
    let plan = StepPlan::new(&m).unwrap();
    let (n1, n2) = (400usize, 1600usize);
    let small = monte_carlo(&m, &plan, &poor_road(InputModel::Nonstationary, 101), n1);
    let large = monte_carlo(&m, &plan, &poor_road(InputModel::Nonstationary, 202), n2);
    for (name, pick) in [
        ("I", (|r: &MonteCarloResult| r.probes[0].impact_factor) as fn(&MonteCarloResult) -> SummaryStats),
        ("I_M", |r| r.probes[0].moment_impact_factor),
    ] {
        let (a, b) = (pick(&small), pick(&large));
        let column = |r: &MonteCarloResult| -> Vec<f64> {
            r.per_sample
                .iter()
                .map(|s| if name == "I" { s.impact_factor[0] } else { s.moment_impact_factor[0] })
                .collect()
        };
        let pooled: Vec<f64> = column(&small).into_iter().chain(column(&large)).collect();
        let k = kurtosis(&pooled);
        let s = ((k - 1.0) / 4.0 * (1.0 / n1 as f64 + 1.0 / n2 as f64)).sqrt();
        let ratio = a.sem / b.sem;
        let z = z_score(&a, &b);
        println!(
            "{name}: N = {n1}: mean {:.5} sem {:.5}; N = {n2}: mean {:.5} sem {:.5}; sem ratio {ratio:.4} \
             (expected 2, ±{:.4} = 1 SE from kurtosis {k:.2}); means differ by {z:.2} SE",
            a.mean,
            a.sem,
            b.mean,
            b.sem,
            2.0 * s
        );
        assert_eq!(a.sem, a.std / (n1 as f64).sqrt());
        assert!((ratio / 2.0 - 1.0).abs() <= 3.0 * s, "{name}: sem ratio {ratio} is not 2 within 3·{s}");
        assert!(z.abs() <= 3.0, "{name}: means differ by {z} SE");
    }
}

/// Pairs (name, statistics) of I and I_M at mid-span.
fn impact_stats(r: &MonteCarloResult) -> [(&'static str, SummaryStats); 2] {
    [("I", r.probes[0].impact_factor), ("I_M", r.probes[0].moment_impact_factor)]
}

/// Largest relative per-sample difference of I and I_M between two runs of the same seed
/// (relative to max(|I|, 1e-3)).
fn largest_sample_difference(a: &MonteCarloResult, b: &MonteCarloResult) -> f64 {
    a.per_sample
        .iter()
        .zip(&b.per_sample)
        .flat_map(|(x, y)| {
            [(x.impact_factor[0], y.impact_factor[0]), (x.moment_impact_factor[0], y.moment_impact_factor[0])]
        })
        .map(|(x, y)| (x - y).abs() / y.abs().max(1e-3))
        .fold(0.0, f64::max)
}

/// The three models agree at constant speed for a single-axle vehicle.
///
/// Why it must hold: with one wheel there is no delay to approximate. In the distance
/// travelled, the front-wheel process of `nonstationary` and `stationary` is exactly the
/// spatial OU process (model notes §6), both start from its stationary law
/// (`initial = stationary`), and at constant speed `stationary`'s Δs = v0·dt is the
/// travelled Δs. At 10 m/s and dt = 0.005 s the wheel moves 0.05 m per step, one grid
/// step of the spatial profile, so it sees the profile at its nodes (the linear
/// interpolation between nodes plays no part).
///
/// Vehicle: the quarter car (ms = 4500 kg, mu = 500 kg; no tyre damper, so the models'
/// different rate conventions do not enter). Example 1, 10 m/s, poor road.
///
/// 1. Independent estimates: N = 4000 samples per model from seeds 1, 2, 3. SE of a
///    mean I ≈ std/√N ≈ 0.145/63 ≈ 0.0023; pairwise differences must lie within 3
///    combined SE (√2·SE ≈ 0.0032), the usual 99.7 % band of a difference of two
///    independent, nearly Gaussian means (the CLT applies at N = 4000).
/// 2. Common random numbers: with the same seed the three generators consume the same
///    standard normals in the same order (one for the initial state, one per 0.05 m), so
///    each sample must agree across models to rounding: 1e-9 relative (the OU constants
///    are computed by different but equivalent formulas, ≈ 1e-16 relative each, and the
///    spatial profile is interpolated at positions within 1e-15 m of its nodes;
///    measured: printed). This part depends on that draw order; if a generator changes
///    it, part 1 still tests the law.
#[test]
fn models_agree_at_constant_speed_for_a_single_axle() {
    let m = example1(vehicle("quarter-car", &[]), constant(10.0));
    let plan = StepPlan::new(&m).unwrap();
    const SAMPLES: usize = 4000;
    let models = [InputModel::Spatial, InputModel::Nonstationary, InputModel::Stationary];
    let runs: Vec<MonteCarloResult> = models
        .iter()
        .enumerate()
        .map(|(k, &im)| monte_carlo(&m, &plan, &poor_road(im, 1 + k as u64), SAMPLES))
        .collect();
    for (k, r) in runs.iter().enumerate() {
        let [(_, i), (_, im)] = impact_stats(r);
        println!(
            "quarter car, 10 m/s, {} (seed {}), N = {SAMPLES}: I = {:.5} ± {:.5}, I_M = {:.5} ± {:.5}, lift-off in {}",
            models[k].name(),
            1 + k,
            i.mean,
            i.sem,
            im.mean,
            im.sem,
            r.lift_off_samples
        );
    }
    for a in 0..3 {
        for b in a + 1..3 {
            for ((name, sa), (_, sb)) in impact_stats(&runs[a]).into_iter().zip(impact_stats(&runs[b])) {
                let z = z_score(&sa, &sb);
                println!(
                    "  {name}: {} − {} = {:+.5} ({z:+.2} SE)",
                    models[a].name(),
                    models[b].name(),
                    sa.mean - sb.mean
                );
                assert!(z.abs() <= 3.0, "{name}: {} and {} differ by {z} SE", models[a].name(), models[b].name());
            }
        }
    }
    // Common random numbers: the same seed in every model.
    let same: Vec<MonteCarloResult> = models.iter().map(|&im| monte_carlo(&m, &plan, &poor_road(im, 1), 500)).collect();
    for k in 1..3 {
        let worst = largest_sample_difference(&same[k], &same[0]);
        println!(
            "  same seed, 500 samples: {} vs spatial, largest per-sample difference {worst:.1e}",
            models[k].name()
        );
        assert!(worst <= 1e-9, "{} differs from spatial per sample by {worst:e}", models[k].name());
        let lifted = |r: &MonteCarloResult| r.per_sample.iter().map(|s| s.lifted_off).collect::<Vec<_>>();
        assert_eq!(lifted(&same[k]), lifted(&same[0]));
    }
}

/// The truck at constant speed: `stationary` is `nonstationary`, and `spatial` differs
/// from both by the rear wheel's Padé delay.
///
/// Example 1 with the 5-DOF truck (wheelbase 4.2 m), 10 m/s, poor road.
///
/// 1. At constant speed `stationary` (Δs = v0·dt) and `nonstationary` (Δs = s₊ − s) run
///    the same exact transition over the same distance; with the same seed every sample
///    must agree to rounding, 1e-9 relative (measured: printed).
/// 2. `spatial` gives the rear wheel the exact delay (what the front wheel saw 4.2 m
///    earlier); the time-domain models give it the paper's first-order Padé delay
///    (Eq. 24), whose stationary error E[(q_r − q_f(s − l))²]/σ² is 0.156 at l = 4.2 m
///    (docs/covariance.md §3). Measured with N = 20 000 per model (seeds 11 and 12):
///    I = 0.2556 ± 0.0009 (spatial) against 0.2875 ± 0.0010 (nonstationary), a bias of
///    −0.032 ± 0.0014, 23 SE: the means genuinely differ beyond 3 SE. With N = 10 000
///    per model here (combined SE ≈ 0.002), the test asserts what is true:
///    - the bias is real: |Δ| > 3 combined SE (a spatial model that silently used the
///      Padé filter, or a time-domain model with the exact delay, would fail this);
///    - it is the Padé bias and no more: |Δ| ≤ 0.045 + 3 SE for I and I_M, where 0.045
///      bounds the measured bias (0.032 for I, 0.023 for I_M) with a margin of ≈ 9
///      of its own SE. If the rear-wheel model improves, the first check tells.
#[test]
fn truck_models_at_constant_speed_differ_by_the_pade_delay_only() {
    let m = example1(vehicle("truck-5dof", &[]), constant(10.0));
    let plan = StepPlan::new(&m).unwrap();
    const SAMPLES: usize = 10_000;
    let spatial = monte_carlo(&m, &plan, &poor_road(InputModel::Spatial, 11), SAMPLES);
    let nonstationary = monte_carlo(&m, &plan, &poor_road(InputModel::Nonstationary, 12), SAMPLES);
    let stationary = monte_carlo(&m, &plan, &poor_road(InputModel::Stationary, 12), SAMPLES);
    for (name, r) in [("spatial", &spatial), ("nonstationary", &nonstationary), ("stationary", &stationary)] {
        let [(_, i), (_, im)] = impact_stats(r);
        println!(
            "truck, 10 m/s, {name}, N = {SAMPLES}: I = {:.5} ± {:.5} (std {:.4}), I_M = {:.5} ± {:.5}, lift-off in {} samples",
            i.mean, i.sem, i.std, im.mean, im.sem, r.lift_off_samples
        );
    }
    let worst = largest_sample_difference(&stationary, &nonstationary);
    println!("  stationary vs nonstationary, same seed: largest per-sample difference {worst:.1e}");
    assert!(worst <= 1e-9, "stationary differs from nonstationary at constant speed by {worst:e}");
    for ((name, s), (_, n)) in impact_stats(&spatial).into_iter().zip(impact_stats(&nonstationary)) {
        let diff = s.mean - n.mean;
        let se = s.sem.hypot(n.sem);
        println!(
            "  {name}: spatial − nonstationary = {diff:+.5} ± {se:.5} ({:+.1} SE, {:+.1} %)",
            diff / se,
            100.0 * diff / n.mean
        );
        assert!(diff.abs() > 3.0 * se, "{name}: the Padé bias vanished ({diff} vs SE {se})");
        assert!(
            diff.abs() <= 0.045 + 3.0 * se,
            "{name}: spatial and nonstationary differ by {diff}, beyond the Padé bias"
        );
    }
}

/// An accelerating vehicle (10 m/s at 4 m/s², Example 1, truck, poor road): the models
/// differ, and the difference is measured and reported (docs/monte-carlo.md §5).
///
/// N = 10 000 per model, independent seeds 21, 22, 23; SE of a mean ≈ 0.0013. Nothing is
/// asserted about the size of the differences (the issue asks to measure them); the
/// checks are sanity: every statistic is finite, and `stationary`, which freezes the
/// speed at v0 and so feeds the vehicle the wrong stretch of road, is not
/// `nonstationary` (their means differ by more than 3 combined SE: measured ≈ 20 SE).
#[test]
fn accelerating_vehicle_difference_between_models_is_measured() {
    let m = example1(vehicle("truck-5dof", &[]), accelerating(10.0, 4.0));
    let plan = StepPlan::new(&m).unwrap();
    const SAMPLES: usize = 10_000;
    let models = [InputModel::Spatial, InputModel::Nonstationary, InputModel::Stationary];
    let runs: Vec<MonteCarloResult> = models
        .iter()
        .enumerate()
        .map(|(k, &im)| monte_carlo(&m, &plan, &poor_road(im, 21 + k as u64), SAMPLES))
        .collect();
    println!("truck accelerating 10 m/s at 4 m/s², poor road, {} steps, N = {SAMPLES} per model:", plan.steps());
    for (k, r) in runs.iter().enumerate() {
        let p = &r.probes[0];
        for s in [&p.impact_factor, &p.moment_impact_factor, &p.max_dynamic_deflection] {
            for v in [s.mean, s.std, s.sem, s.p05, s.p50, s.p95, s.min, s.max] {
                assert!(v.is_finite(), "{}: a statistic is not finite", models[k].name());
            }
        }
        println!(
            "  {:<13} I = {:.5} ± {:.5} (std {:.4}, p05 {:.4}, p50 {:.4}, p95 {:.4}), I_M = {:.5} ± {:.5}, \
             R_dm = {:.3} mm, lift-off in {} samples",
            models[k].name(),
            p.impact_factor.mean,
            p.impact_factor.sem,
            p.impact_factor.std,
            p.impact_factor.p05,
            p.impact_factor.p50,
            p.impact_factor.p95,
            p.moment_impact_factor.mean,
            p.moment_impact_factor.sem,
            1e3 * p.max_dynamic_deflection.mean,
            r.lift_off_samples
        );
    }
    for (a, b) in [(1, 2), (0, 1), (0, 2)] {
        for ((name, sa), (_, sb)) in impact_stats(&runs[a]).into_iter().zip(impact_stats(&runs[b])) {
            println!(
                "  {name}: {} − {} = {:+.5} ± {:.5} ({:+.1} SE)",
                models[a].name(),
                models[b].name(),
                sa.mean - sb.mean,
                sa.sem.hypot(sb.sem),
                z_score(&sa, &sb)
            );
        }
    }
    let z = z_score(&runs[1].probes[0].impact_factor, &runs[2].probes[0].impact_factor);
    assert!(z.abs() > 3.0, "stationary and nonstationary agree ({z} SE) for an accelerating vehicle");
}

/// `poor_road` with the exact trailing-wheel delay.
fn poor_road_exact(model: InputModel, seed: u64) -> RandomRoad {
    RandomRoad { trailing: TrailingWheels::Exact, ..poor_road(model, seed) }
}

/// With exact trailing wheels the three models agree at constant speed for the truck.
///
/// Why it must hold: at constant speed every model's front process is the spatial OU
/// process at the front axle (model notes §6), and with `trailing = "exact"` the rear
/// wheel sees the road the front wheel saw 4.2 m earlier, which is what `spatial` gives
/// it; behind the start the road is the OU process continued backwards from the
/// stationary law, which is the stationary spatial law again (the OU process is
/// reversible). So the joint law of the two wheel inputs, not only their common PSD, is
/// the same, and so is the law of every response.
///
/// Example 1, truck, 10 m/s, poor road. N = 10 000 per model with independent seeds 31,
/// 32, 33; the SE of a mean I is ≈ 0.0013 and the pairwise differences must lie within
/// 3 combined SE (≈ 0.0055), the 99.7 % band of a difference of two independent, nearly
/// Gaussian means. The Padé run of the test above differs from `spatial` by ≈ 0.032,
/// about 17 combined SE, so this test separates the two rear-wheel models.
#[test]
fn truck_models_agree_at_constant_speed_with_exact_trailing_wheels() {
    let m = example1(vehicle("truck-5dof", &[]), constant(10.0));
    let plan = StepPlan::new(&m).unwrap();
    const SAMPLES: usize = 10_000;
    let runs = [
        ("spatial", monte_carlo(&m, &plan, &poor_road(InputModel::Spatial, 31), SAMPLES)),
        ("nonstationary exact", monte_carlo(&m, &plan, &poor_road_exact(InputModel::Nonstationary, 32), SAMPLES)),
        ("stationary exact", monte_carlo(&m, &plan, &poor_road_exact(InputModel::Stationary, 33), SAMPLES)),
    ];
    for (name, r) in &runs {
        let [(_, i), (_, im)] = impact_stats(r);
        println!(
            "truck, 10 m/s, {name}, N = {SAMPLES}: I = {:.5} ± {:.5}, I_M = {:.5} ± {:.5}",
            i.mean, i.sem, im.mean, im.sem
        );
    }
    for (a, b) in [(0, 1), (0, 2), (1, 2)] {
        for ((quantity, sa), (_, sb)) in impact_stats(&runs[a].1).into_iter().zip(impact_stats(&runs[b].1)) {
            let z = z_score(&sa, &sb);
            println!("  {quantity}: {} − {} = {:+.5} ({z:+.2} SE)", runs[a].0, runs[b].0, sa.mean - sb.mean);
            assert!(z.abs() <= 3.0, "{quantity}: {} and {} differ by {z} SE", runs[a].0, runs[b].0);
        }
    }
}

/// While accelerating, `nonstationary` with exact trailing wheels agrees with `spatial`:
/// covariance equivalence is exact for the whole vehicle, not only for the front wheel.
///
/// Why it must hold: in the distance travelled the front-wheel process of
/// `nonstationary` has exactly the law of the spatial process at s(t), whatever the
/// speed (model notes §6, the fact tested in `road_inputs`), and the exact delay reads
/// the rear wheel off that same road. `stationary` (v frozen at v0) does not share that
/// law and must differ.
///
/// Example 1, truck, 10 m/s at 4 m/s² (467 steps), poor road, N = 10 000 per model,
/// independent seeds 41, 42, 43; tolerance 3 combined SE (≈ 0.0055 on I), as above. For
/// `stationary` the test asserts a difference beyond 3 SE (measured ≈ 20 SE).
#[test]
fn nonstationary_with_exact_trailing_wheels_agrees_with_spatial_while_accelerating() {
    let m = example1(vehicle("truck-5dof", &[]), accelerating(10.0, 4.0));
    let plan = StepPlan::new(&m).unwrap();
    const SAMPLES: usize = 10_000;
    let spatial = monte_carlo(&m, &plan, &poor_road(InputModel::Spatial, 41), SAMPLES);
    let nonstationary = monte_carlo(&m, &plan, &poor_road_exact(InputModel::Nonstationary, 42), SAMPLES);
    let stationary = monte_carlo(&m, &plan, &poor_road_exact(InputModel::Stationary, 43), SAMPLES);
    for (name, r) in [("spatial", &spatial), ("nonstationary exact", &nonstationary), ("stationary exact", &stationary)]
    {
        let [(_, i), (_, im)] = impact_stats(r);
        println!(
            "truck accelerating, {name}, N = {SAMPLES}: I = {:.5} ± {:.5}, I_M = {:.5} ± {:.5}",
            i.mean, i.sem, im.mean, im.sem
        );
    }
    for ((quantity, s), ((_, n), (_, st))) in
        impact_stats(&spatial).into_iter().zip(impact_stats(&nonstationary).into_iter().zip(impact_stats(&stationary)))
    {
        let z = z_score(&s, &n);
        let z_stationary = z_score(&s, &st);
        println!(
            "  {quantity}: spatial − nonstationary exact {z:+.2} SE, spatial − stationary exact {z_stationary:+.1} SE"
        );
        assert!(z.abs() <= 3.0, "{quantity}: spatial and nonstationary (exact) differ by {z} SE");
        assert!(z_stationary.abs() > 3.0, "{quantity}: stationary agrees with spatial ({z_stationary} SE)");
    }
}

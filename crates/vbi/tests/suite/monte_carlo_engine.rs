//! The Monte Carlo engine (issue 4): results do not depend on the thread count, every
//! sample equals the single-sample integrator, the envelopes are the ensemble moments of
//! the per-sample histories, the lift-off count is the count of samples that lifted off,
//! and `SummaryStats` computes what it says.
//!
//! CI runs these in release (`cargo test --release -p vbi --test suite monte_carlo_engine:: --
//! --nocapture` prints the measured figures). Every run uses a fixed seed; sample i
//! draws only from its own stream (seed, i).

use crate::common;

use common::*;
use vbi::analysis::{
    MonteCarloResult, SampleResult, SummaryStats, impact_factor, probe_references, run_monte_carlo, run_once,
};
use vbi::bridge::{Bridge, paper};
use vbi::model::Model;
use vbi::motion::Motion;
use vbi::road::WheelInputGenerator;
use vbi::road::inputs::{InputModel, RandomRoad, TrailingWheels};
use vbi::road::spectrum::{RoadClass, RoadSpectrum};
use vbi::solve::StepPlan;
use vbi::vehicle::VehicleModel;

/// The paper's Example 1 (30 m span on 1e9 N/m bearings, 3 modes, dt = 0.005 s), probes
/// at the quarter point and mid-span.
fn example1(vehicle: VehicleModel, motion: Motion) -> Model {
    let bridge = Bridge::build(&paper::example1_spec(Some(1e9))).expect("Example 1 builds");
    model(bridge, vehicle, motion, 0.005, vec![7.5, 15.0])
}

fn road(model: InputModel, class: &str, seed: u64) -> RandomRoad {
    RandomRoad::new(crate::common::spectrum_of(class), model, seed)
}

const MODELS: [InputModel; 3] = [InputModel::Spatial, InputModel::Nonstationary, InputModel::Stationary];

fn monte_carlo(m: &Model, plan: &StepPlan, generator: &dyn WheelInputGenerator, samples: usize) -> MonteCarloResult {
    run_monte_carlo(m, plan, &probe_references(m), generator, samples, &|_| {}).expect("Monte Carlo runs")
}

/// Run `f` on a rayon pool of `threads` threads.
fn on_threads<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("thread pool").install(f)
}

/// Every number of a result as bits (so NaN compares equal to itself and −0 ≠ +0).
fn fingerprint(r: &MonteCarloResult) -> Vec<u64> {
    let mut bits = vec![r.samples as u64, r.lift_off_samples as u64];
    for s in &r.per_sample {
        bits.push(s.index);
        bits.push(s.lifted_off as u64);
        for v in s.max_dynamic_deflection.iter().chain(&s.impact_factor).chain(&s.moment_impact_factor) {
            bits.push(v.to_bits());
        }
    }
    for p in &r.probes {
        bits.push(p.position.to_bits());
        for s in [&p.max_dynamic_deflection, &p.impact_factor, &p.moment_impact_factor] {
            bits.extend([s.mean, s.std, s.sem, s.p05, s.p50, s.p95, s.min, s.max].map(f64::to_bits));
        }
    }
    for row in r.envelope_mean.iter().chain(&r.envelope_std) {
        bits.extend(row.iter().map(|v| v.to_bits()));
    }
    bits.extend(r.time.iter().chain(&r.front_position).map(|v| v.to_bits()));
    bits
}

/// Relative difference of `a` from `b`.
fn relative(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// Determinism: 200 samples (three full blocks of 64 and a partial one of 8, so the
/// reduction crosses unequal blocks) of each road model, accelerating truck, poor road,
/// give bit-for-bit the same per-sample results, statistics and envelopes on 1, 2 and 3
/// threads. Exact equality is the claim of the issue ("identical for any thread count"):
/// each sample draws from its own stream and blocks are reduced in index order.
#[test]
fn results_do_not_depend_on_thread_count() {
    let m = example1(vehicle("truck-5dof", &[]), accelerating(10.0, 4.0));
    let plan = StepPlan::new(&m).unwrap();
    for model in MODELS {
        let generator = road(model, "poor", 7);
        let one = on_threads(1, || monte_carlo(&m, &plan, &generator, 200));
        let two = on_threads(2, || monte_carlo(&m, &plan, &generator, 200));
        let three = on_threads(3, || monte_carlo(&m, &plan, &generator, 200));
        assert_eq!(one.per_sample.len(), 200);
        let reference = fingerprint(&one);
        assert!(fingerprint(&two) == reference, "{}: 1 and 2 threads differ", model.name());
        assert!(fingerprint(&three) == reference, "{}: 1 and 3 threads differ", model.name());
        // And not because nothing varies: the samples differ from each other.
        let stats = &one.probes[1].impact_factor;
        assert!(stats.std > 0.0 && stats.min < stats.max, "{}: samples do not vary", model.name());
        println!(
            "{}: 200 samples bitwise identical on 1, 2, 3 threads (mid-span I = {:.4} ± {:.4})",
            model.name(),
            stats.mean,
            stats.sem
        );
    }
}

/// Sample i of the block engine equals `run_once` of sample i (the scalar integrator
/// `simulate` with the generator's unprepared `generate`), for 130 samples of each model
/// and of the two time-domain models with exact trailing wheels (indices 0–129: two full
/// blocks and a partial one), at both probes.
///
/// Both integrators apply the same per-step affine maps of the plan, but the block kernel
/// sums each row of the map in one pass (with fused multiply-adds when the build targets
/// a CPU with FMA) while `simulate` sums its five blocks (P_u·u, P_v·u̇, P_a·ü, W_r·r,
/// W_ṙ·ṙ) separately with separate multiplies and adds, so the two differ by rounding,
/// accumulated over ≈ 470 steps of a lightly damped recursion whose rows mix terms of
/// different sizes. Measured over 1000 samples × 2 probes × 3 models without FMA:
/// ≤ 5.6e-13 relative on R_dm and on the extreme moment; with FMA, for these 130
/// samples: ≤ 3.6e-13 (the figure is printed). Tolerance
/// 2e-12 relative on R_dm, and 2e-12 absolute on I and I_M (I = R_dm/R_sm − 1, so its
/// absolute error is (1 + I) times the relative error of R_dm): ≈ 4× the worst
/// measured, and 9 orders of magnitude below any modelling effect. The lift-off flag
/// must agree exactly.
#[test]
fn every_sample_equals_the_single_sample_integrator() {
    let m = example1(vehicle("truck-5dof", &[]), accelerating(10.0, 4.0));
    let plan = StepPlan::new(&m).unwrap();
    let references = probe_references(&m);
    const SAMPLES: usize = 130;
    let exact = |model| RandomRoad { trailing: TrailingWheels::Exact, ..road(model, "poor", 3) };
    let cases = MODELS.map(|model| (model.name().to_string(), road(model, "poor", 3))).into_iter().chain(
        [InputModel::Nonstationary, InputModel::Stationary]
            .map(|model| (format!("{} exact", model.name()), exact(model))),
    );
    for (name, generator) in cases {
        let mc = monte_carlo(&m, &plan, &generator, SAMPLES);
        let (mut worst_rdm, mut worst_if, mut worst_mif) = (0.0f64, 0.0f64, 0.0f64);
        for (i, sample) in mc.per_sample.iter().enumerate() {
            assert_eq!(sample.index, i as u64, "per-sample results are in index order");
            let once = run_once(&m, &plan, &references, &generator, i as u64, false).unwrap();
            for (p, probe) in once.probes.iter().enumerate() {
                worst_rdm = worst_rdm.max(relative(sample.max_dynamic_deflection[p], probe.max_dynamic_deflection));
                worst_if = worst_if.max((sample.impact_factor[p] - probe.impact_factor).abs());
                worst_mif = worst_mif.max((sample.moment_impact_factor[p] - probe.moment_impact_factor).abs());
            }
            assert_eq!(sample.lifted_off, !once.lift_off.is_empty(), "{name} sample {i}: lift-off flag");
        }
        println!(
            "{}: {SAMPLES} samples vs run_once: max diff R_dm {worst_rdm:.2e} relative, I {worst_if:.2e}, I_M {worst_mif:.2e} absolute",
            name
        );
        assert!(worst_rdm <= 2e-12, "{}: R_dm differs by {worst_rdm:e}", name);
        assert!(worst_if <= 2e-12, "{}: I differs by {worst_if:e}", name);
        assert!(worst_mif <= 2e-12, "{}: I_M differs by {worst_mif:e}", name);
    }
}

/// The envelopes are the ensemble mean and standard deviation (n − 1) of the per-sample
/// deflection histories. Independent computation: 150 `run_once` histories (scalar
/// integrator), averaged in index order with a two-pass variance, against the engine's
/// block means combined pairwise (Chan et al.) over blocks of 64, 64 and 22.
///
/// Tolerance: 1e-12 of the envelope's peak at every time point (measured ≤ 1.2e-13,
/// printed). The per-sample deflections themselves differ by rounding (≤ 6e-13
/// relative, see above; their mean error is smaller, the errors being of both signs) and the two
/// reductions differ in summation order (≈ 1e-16 relative per operation); the pointwise
/// error relative to the local value is printed too (it is larger only where the value
/// passes through zero, which is why the peak is the scale).
#[test]
fn envelopes_are_the_ensemble_moments_of_the_histories() {
    let m = example1(vehicle("truck-5dof", &[]), accelerating(10.0, 4.0));
    let plan = StepPlan::new(&m).unwrap();
    let references = probe_references(&m);
    const SAMPLES: usize = 150;
    for model in [InputModel::Spatial, InputModel::Nonstationary] {
        let generator = road(model, "poor", 5);
        let mc = monte_carlo(&m, &plan, &generator, SAMPLES);
        let histories: Vec<Vec<Vec<f64>>> = (0..SAMPLES as u64)
            .map(|i| run_once(&m, &plan, &references, &generator, i, true).unwrap().history.deflection)
            .collect();
        let points = plan.schedule.point_count();
        assert_eq!(mc.time, plan.schedule.times);
        for p in 0..m.probes.len() {
            assert_eq!(mc.envelope_mean[p].len(), points);
            assert_eq!(mc.envelope_std[p].len(), points);
            let mean: Vec<f64> =
                (0..points).map(|n| histories.iter().map(|h| h[p][n]).sum::<f64>() / SAMPLES as f64).collect();
            let std: Vec<f64> = (0..points)
                .map(|n| {
                    let ss: f64 = histories.iter().map(|h| (h[p][n] - mean[n]).powi(2)).sum();
                    (ss / (SAMPLES - 1) as f64).sqrt()
                })
                .collect();
            let peak_mean = mean.iter().fold(0.0f64, |a, v| a.max(v.abs()));
            let peak_std = std.iter().fold(0.0f64, |a, v| a.max(*v));
            assert!(peak_std > 0.0);
            let worst = |engine: &[f64], direct: &[f64], peak: f64| {
                let scaled = engine.iter().zip(direct).map(|(a, b)| (a - b).abs() / peak).fold(0.0, f64::max);
                let local = engine
                    .iter()
                    .zip(direct)
                    .filter(|(_, b)| b.abs() > 0.01 * peak)
                    .map(|(a, b)| (a - b).abs() / b.abs())
                    .fold(0.0, f64::max);
                (scaled, local)
            };
            let (mean_scaled, mean_local) = worst(&mc.envelope_mean[p], &mean, peak_mean);
            let (std_scaled, std_local) = worst(&mc.envelope_std[p], &std, peak_std);
            println!(
                "{} probe {} m, {SAMPLES} samples: mean envelope max err {mean_scaled:.1e} of peak \
                 ({mean_local:.1e} local), std envelope {std_scaled:.1e} of peak ({std_local:.1e} local)",
                model.name(),
                m.probes[p]
            );
            assert!(mean_scaled <= 1e-12, "mean envelope differs by {mean_scaled:e} of its peak");
            assert!(std_scaled <= 1e-12, "std envelope differs by {std_scaled:e} of its peak");
        }
    }
}

/// Number of samples whose `run_once` reports a lift-off event (the scalar recorder).
fn lift_offs_by_run_once(m: &Model, plan: &StepPlan, generator: &dyn WheelInputGenerator, samples: usize) -> usize {
    let references = probe_references(m);
    (0..samples as u64)
        .filter(|&i| !run_once(m, plan, &references, generator, i, false).unwrap().lift_off.is_empty())
        .count()
}

/// Lift-off count. A light quarter car (ms = 1000 kg, mu = 150 kg, the default springs
/// ks = 1e6 N/m, kt = 3.5e6 N/m) at 10 m/s over Example 1. Over an ISO class A road
/// ("very good", Gd = 16e-6 m³) no sample may lift off, nor over a smooth road; over a
/// class G road (Gd = 16e-6·4⁶ m³, "very rough") it lifts off in every sample, and over
/// class B in some but not all (measured: 659 of 1000 with seed 9), so that the count
/// really is per sample. In every case the count must equal the number of per-sample
/// flags and the number of samples for which the scalar recorder (`run_once`) reports a
/// lift-off event. 100 samples (blocks of 64 and 36).
#[test]
fn lift_off_is_counted_per_sample() {
    let light = vehicle("quarter-car", &[("ms", 1000.0), ("mu", 150.0)]);
    let m = example1(light, constant(10.0));
    let plan = StepPlan::new(&m).unwrap();
    const SAMPLES: usize = 100;
    let mut counts = Vec::new();
    for class in ["A", "B", "G"] {
        let generator = road(InputModel::Spatial, class, 9);
        let mc = monte_carlo(&m, &plan, &generator, SAMPLES);
        let flagged = mc.per_sample.iter().filter(|s| s.lifted_off).count();
        let direct = lift_offs_by_run_once(&m, &plan, &generator, SAMPLES);
        println!("class {class}: {} of {SAMPLES} samples lifted off (run_once: {direct})", mc.lift_off_samples);
        assert_eq!(mc.lift_off_samples, flagged);
        assert_eq!(mc.lift_off_samples, direct, "class {class}: engine and scalar recorder disagree");
        counts.push(mc.lift_off_samples);
    }
    assert_eq!(counts[0], 0, "a class A road must not lift the light car off");
    assert!(counts[1] > 0 && counts[1] < SAMPLES, "class B: {} of {SAMPLES} lifted off", counts[1]);
    assert_eq!(counts[2], SAMPLES, "a class G road must lift the light car off in every sample");
    let smooth = RandomRoad::new(RoadSpectrum::iso_class(RoadClass::A), InputModel::Smooth, 9);
    assert_eq!(monte_carlo(&m, &plan, &smooth, 10).lift_off_samples, 0, "smooth road");
}

/// The statistics of a result are `SummaryStats` of its per-sample columns, and each
/// per-sample impact factor is R_dm/R_sm − 1 with the probe's static reference.
#[test]
fn result_statistics_are_those_of_the_per_sample_columns() {
    let m = example1(vehicle("truck-5dof", &[]), accelerating(10.0, 4.0));
    let plan = StepPlan::new(&m).unwrap();
    let mc = monte_carlo(&m, &plan, &road(InputModel::Nonstationary, "poor", 1), 100);
    for (p, probe) in mc.probes.iter().enumerate() {
        assert_eq!(probe.position, m.probes[p]);
        let column = |f: &dyn Fn(&SampleResult) -> f64| mc.per_sample.iter().map(f).collect::<Vec<_>>();
        let rdm = column(&|s| s.max_dynamic_deflection[p]);
        let ifs = column(&|s| s.impact_factor[p]);
        let mifs = column(&|s| s.moment_impact_factor[p]);
        assert_eq!(probe.max_dynamic_deflection, SummaryStats::of(&rdm));
        assert_eq!(probe.impact_factor, SummaryStats::of(&ifs));
        assert_eq!(probe.moment_impact_factor, SummaryStats::of(&mifs));
        for (d, i) in rdm.iter().zip(&ifs) {
            assert_eq!(*i, impact_factor(*d, probe.reference.max_deflection));
            assert_eq!(*i, d / probe.reference.max_deflection - 1.0);
        }
    }
}

/// 1, 2, …, 10 in shuffled order. Closed forms: mean = (n + 1)/2 = 5.5; sample variance
/// n(n + 1)/12 = 55/6; sem = std/√10. Percentiles by linear interpolation between order
/// statistics at h = p·(n − 1) (Hyndman & Fan type 7, numpy's default): p05 at h = 0.45
/// is 1 + 0.45 = 1.45, p50 at h = 4.5 is 5.5, p95 at h = 8.55 is 9.55. Tolerance 1e-15
/// relative (a few roundings; the sums of integers are exact).
#[test]
fn summary_stats_of_one_to_ten() {
    let s = SummaryStats::of(&[7.0, 3.0, 10.0, 1.0, 5.0, 9.0, 2.0, 8.0, 4.0, 6.0]);
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-15 * b.abs();
    assert_eq!(s.mean, 5.5);
    assert!(close(s.std, (55.0f64 / 6.0).sqrt()), "std {}", s.std);
    assert!(close(s.sem, (55.0f64 / 6.0).sqrt() / 10f64.sqrt()), "sem {}", s.sem);
    assert!(close(s.p05, 1.45), "p05 {}", s.p05);
    assert!(close(s.p50, 5.5), "p50 {}", s.p50);
    assert!(close(s.p95, 9.55), "p95 {}", s.p95);
    assert_eq!((s.min, s.max), (1.0, 10.0));
}

/// Eleven values worked by hand. Sorted: −2.5, −1, 0, 0.25, 0.5, 1, 2, 3.5, 4, 8, 100.
/// Sum 115.75, mean 115.75/11 = 10.522727…; p05 at h = 0.5: (−2.5 − 1)/2 = −1.75;
/// p50 at h = 5: 1; p95 at h = 9.5: (8 + 100)/2 = 54. The variance is checked against
/// Σx²/(n − 1) − n·mean²/(n − 1) evaluated in a different order (tolerance 1e-13
/// relative: the one-pass form loses ≈ log10(Σx²/Σ(x − mean)²) ≈ 0.3 digits).
#[test]
fn summary_stats_of_a_skewed_list() {
    let values = [4.0, -1.0, 100.0, 0.25, 2.0, -2.5, 8.0, 0.5, 3.5, 0.0, 1.0];
    let s = SummaryStats::of(&values);
    let n = values.len() as f64;
    let mean = 115.75 / 11.0;
    assert!((s.mean - mean).abs() <= 1e-15 * mean);
    let sum_sq: f64 = values.iter().map(|v| v * v).sum();
    let var = (sum_sq - n * mean * mean) / (n - 1.0);
    assert!((s.std - var.sqrt()).abs() <= 1e-13 * var.sqrt(), "std {} vs {}", s.std, var.sqrt());
    assert!((s.sem - var.sqrt() / n.sqrt()).abs() <= 1e-13 * s.sem);
    assert_eq!((s.p05, s.p50, s.p95), (-1.75, 1.0, 54.0));
    assert_eq!((s.min, s.max), (-2.5, 100.0));
}

/// 1001 standard normal values from a fixed seed: h = p·1000 is an integer for p = 0.05,
/// 0.5 and 0.95, so the percentiles are exactly the order statistics 50, 500 and 950 of
/// the sorted list. Mean and std against Welford's one-pass recurrence (an independent
/// algorithm), to 1e-13 relative (both are stable; they differ by rounding only).
#[test]
fn summary_stats_of_many_values() {
    use rand::RngExt;
    let mut rng = vbi::road::sample_rng(42, 0);
    let values: Vec<f64> = (0..1001).map(|_| rng.sample::<f64, _>(rand_distr::StandardNormal)).collect();
    let s = SummaryStats::of(&values);
    let (mut mean, mut m2) = (0.0, 0.0);
    for (k, &x) in values.iter().enumerate() {
        let delta = x - mean;
        mean += delta / (k + 1) as f64;
        m2 += delta * (x - mean);
    }
    let std = (m2 / 1000.0).sqrt();
    assert!((s.mean - mean).abs() <= 1e-13 * std, "mean {} vs {mean}", s.mean);
    assert!((s.std - std).abs() <= 1e-13 * std, "std {} vs {std}", s.std);
    assert_eq!(s.sem, s.std / 1001f64.sqrt());
    let mut sorted = values.clone();
    sorted.sort_by(f64::total_cmp);
    assert_eq!((s.p05, s.p50, s.p95), (sorted[50], sorted[500], sorted[950]));
    assert_eq!((s.min, s.max), (sorted[0], sorted[1000]));
}

/// One value: std and sem are 0 by the documented convention and every percentile is the
/// value; no values: every statistic is NaN.
#[test]
fn summary_stats_of_one_and_of_none() {
    let s = SummaryStats::of(&[0.125]);
    assert_eq!((s.mean, s.std, s.sem), (0.125, 0.0, 0.0));
    assert_eq!((s.p05, s.p50, s.p95, s.min, s.max), (0.125, 0.125, 0.125, 0.125, 0.125));
    let e = SummaryStats::of(&[]);
    for v in [e.mean, e.std, e.sem, e.p05, e.p50, e.p95, e.min, e.max] {
        assert!(v.is_nan());
    }
}

/// The progress callback receives every block's sample count exactly once: one call per
/// block of `BLOCK` samples, adding up to the number of samples (130 = 64 + 64 + 2 with
/// `BLOCK` = 64). Zero samples is an error, not an empty result.
#[test]
fn progress_adds_up_and_zero_samples_is_an_error() {
    use std::sync::atomic::{AtomicUsize, Ordering};
    let m = example1(vehicle("quarter-car", &[]), constant(10.0));
    let plan = StepPlan::new(&m).unwrap();
    let references = probe_references(&m);
    let generator = road(InputModel::Spatial, "poor", 1);
    let (total, calls) = (AtomicUsize::new(0), AtomicUsize::new(0));
    let progress = |n: usize| {
        total.fetch_add(n, Ordering::Relaxed);
        calls.fetch_add(1, Ordering::Relaxed);
    };
    run_monte_carlo(&m, &plan, &references, &generator, 130, &progress).unwrap();
    assert_eq!(total.load(Ordering::Relaxed), 130);
    assert_eq!(calls.load(Ordering::Relaxed), 130usize.div_ceil(vbi::analysis::monte_carlo::BLOCK));
    assert!(run_monte_carlo(&m, &plan, &references, &generator, 0, &|_| {}).is_err());
}

/// Regression: a road that cannot be built (here a grid step above 0.05 m) used to be
/// filled with NaN and reported as `non-finite state at t = NaN s (step 0) in DOF
/// `unknown``; `prepare` now refuses it and the error names the road's fault.
#[test]
fn bad_road_is_reported_with_its_cause_not_as_a_non_finite_state() {
    let m = example1(vehicle("quarter-car", &[]), constant(20.0));
    let plan = StepPlan::new(&m).unwrap();
    let references = probe_references(&m);
    for model in MODELS {
        let mut bad = road(model, "C", 3);
        bad.grid_step = 0.1;
        let error = run_monte_carlo(&m, &plan, &references, &bad, 10, &|_| {}).unwrap_err();
        assert!(error.to_string().starts_with("road: grid_step"), "{model:?}: {error}");
        let error = run_once(&m, &plan, &references, &bad, 0, false).unwrap_err();
        assert!(error.to_string().starts_with("road: grid_step"), "{model:?}: {error}");
    }
}

/// A study split into sample ranges on the reduction blocks and merged gives the
/// N-sample run's result exactly (every field, bit for bit: `PartialEq` on f64), for
/// parts given in any order; a gap, an overlap and a range off the blocks are refused.
#[test]
fn parts_merge_into_the_whole_run_exactly() {
    use std::sync::atomic::AtomicBool;
    use vbi::analysis::monte_carlo::{check_sample_range, merge_monte_carlo_parts, run_monte_carlo_part};
    let m = example1(vehicle("truck-5dof", &[]), accelerating(10.0, 4.0));
    let plan = StepPlan::new(&m).unwrap();
    let references = probe_references(&m);
    let road = RandomRoad::new(RoadSpectrum::iso_class(RoadClass::C), InputModel::Spatial, 3);
    let n = 700;
    let whole = run_monte_carlo(&m, &plan, &references, &road, n, &|_| {}).unwrap();
    let never = AtomicBool::new(false);
    let part =
        |r: std::ops::Range<usize>| run_monte_carlo_part(&m, &plan, &references, &road, n, r, &|_| {}, &never).unwrap();
    let parts = vec![part(448..700), part(0..64), part(64..448)];
    let merged = merge_monte_carlo_parts(&plan, &references, parts.clone()).unwrap();
    assert!(merged == whole, "the merged result differs from the whole run");
    assert!(merge_monte_carlo_parts(&plan, &references, vec![parts[0].clone(), parts[1].clone()]).is_err());
    assert!(
        merge_monte_carlo_parts(&plan, &references, vec![parts[1].clone(), part(0..448), parts[0].clone()]).is_err()
    );
    assert!(check_sample_range(n, &(10..64)).is_err() && check_sample_range(n, &(0..100)).is_err());
    assert!(check_sample_range(n, &(640..700)).is_ok() && check_sample_range(n, &(0..701)).is_err());
}

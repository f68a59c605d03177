//! Benchmark, not a test: one covariance run of Example 1 against the Monte Carlo run it
//! replaces. Prints timings and asserts nothing about them. Run with
//! `cargo test --release -p vbi --test suite covariance_bench:: -- --ignored --nocapture`.

use crate::common;

use std::time::Instant;

use common::*;
use vbi::analysis::covariance::{
    CovarianceSettings, MaximumLaw, MaximumMethod, ProcessMoments, maximum_distribution, propagate_covariance,
};
use vbi::analysis::{probe_references, run_monte_carlo};
use vbi::bridge::{Bridge, paper};
use vbi::motion::{Motion, SpeedLaw};
use vbi::road::inputs::{InputModel, RandomRoad};
use vbi::road::spectrum::{RoadClass, RoadSpectrum};
use vbi::solve::StepPlan;

fn best_of(repeat: usize, mut f: impl FnMut()) -> f64 {
    (0..repeat)
        .map(|_| {
            let t = Instant::now();
            f();
            t.elapsed().as_secs_f64()
        })
        .fold(f64::INFINITY, f64::min)
}

#[test]
#[ignore = "benchmark; run with --ignored --nocapture in release"]
fn covariance_versus_monte_carlo_timing() {
    let braking = Motion {
        start: 0.0,
        initial_speed: 10.0,
        law: SpeedLaw::Braking { position: 10.0, deceleration: 5.0, rise_time: 0.3 },
    };
    for (name, motion, input, order) in [
        ("Example 1 accelerating, nonstationary", accelerating(10.0, 4.0), InputModel::Nonstationary, 1),
        ("Example 1 braking, nonstationary", braking, InputModel::Nonstationary, 1),
        ("Example 1 accelerating, spatial, Padé 1", accelerating(10.0, 4.0), InputModel::Spatial, 1),
        ("Example 1 accelerating, spatial, Padé 3", accelerating(10.0, 4.0), InputModel::Spatial, 3),
    ] {
        let bridge = Bridge::build(&paper::example1_spec(Some(1e9))).unwrap();
        let m = model(bridge, vehicle("truck-5dof", &[]), motion, 0.005, vec![15.0]);
        let plan = StepPlan::new(&m).unwrap();
        let references = probe_references(&m);
        let road = RandomRoad::new(RoadSpectrum::iso_class(RoadClass::B), input, 1);
        let settings = CovarianceSettings { pade_order: order, ..CovarianceSettings::default() };
        let t_cov = best_of(20, || {
            propagate_covariance(&m, &plan, &references, &road, &settings).unwrap();
        });
        // The distribution of the maximum alone (it is part of every covariance run):
        // deflection and moment of the probe, one after the other on one thread.
        let cov = propagate_covariance(&m, &plan, &references, &road, &settings).unwrap();
        let t_max = best_of(20, || {
            for (mean, std, mean_rate, std_rate, covariance_rate) in [
                (
                    &cov.mean_deflection[0],
                    &cov.std_deflection[0],
                    &cov.mean_deflection_rate[0],
                    &cov.std_deflection_rate[0],
                    &cov.deflection_rate_covariance[0],
                ),
                (
                    &cov.mean_moment[0],
                    &cov.std_moment[0],
                    &cov.mean_moment_rate[0],
                    &cov.std_moment_rate[0],
                    &cov.moment_rate_covariance[0],
                ),
            ] {
                let moments = ProcessMoments { time: &cov.time, mean, std, mean_rate, std_rate, covariance_rate };
                let law = MaximumLaw::new(&moments, MaximumMethod::Markov).unwrap();
                std::hint::black_box(maximum_distribution(&law));
            }
        });
        let moments_only = CovarianceSettings { distribution_of_maximum: false, ..settings };
        let t_moments = best_of(20, || {
            propagate_covariance(&m, &plan, &references, &road, &moments_only).unwrap();
        });
        println!(
            "{name}: covariance run {:.2} ms with the distribution of the maximum, {:.2} ms without ({:.2}×); \
             the two laws alone {:.2} ms on one thread",
            1e3 * t_cov,
            1e3 * t_moments,
            t_cov / t_moments,
            1e3 * t_max
        );
        let samples = 20_000;
        let t_mc = best_of(3, || {
            run_monte_carlo(&m, &plan, &references, &road, samples, &|_| {}).unwrap();
        });
        let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
        let t_mc1 = pool.install(|| {
            best_of(2, || {
                run_monte_carlo(&m, &plan, &references, &road, samples, &|_| {}).unwrap();
            })
        });
        println!(
            "{name}: {} steps, {} DOFs; covariance {:.2} ms ({:.1} µs/step); Monte Carlo {samples} samples \
             {:.3} s on {} threads ({:.0}×), {:.3} s on 1 thread ({:.0}×)",
            plan.steps(),
            plan.dofs(),
            1e3 * t_cov,
            1e6 * t_cov / plan.steps() as f64,
            t_mc,
            rayon::current_num_threads(),
            t_mc / t_cov,
            t_mc1,
            t_mc1 / t_cov
        );
    }
}

//! Lift-off over the samples of a study (issue 15): the Monte Carlo engine's per-sample
//! lift-off (most negative contact force, time points with a negative force, first time)
//! equals what the single-sample integrator's recorder reports, and `LiftOffSummary`
//! picks the worst samples and marks a study outside the model's validity when more
//! than 5 % of its samples lift off.
//!
//! Regression: `vbi run --samples N` printed "samples with lift-off: 8" and then
//! "lift-off: none (every contact force stayed positive)" (sample 0's), and summary.json
//! had `"occurred": true, "events": []`, because only sample 0's events were kept.

use crate::common::*;
use vbi::analysis::{LiftOffSummary, VALIDITY_SHARE, probe_references, run_monte_carlo, run_once};
use vbi::bridge::{Bridge, paper};
use vbi::road::inputs::{InputModel, RandomRoad};
use vbi::solve::StepPlan;

/// The light quarter car of `monte_carlo_engine::lift_off_is_counted_per_sample`
/// (ms = 1000 kg, mu = 150 kg) at 10 m/s over Example 1: over class B it lifts off in
/// some samples but not all, over class A in none. 100 samples (blocks of 64 and 36).
/// Tolerance: the block kernel and the single-sample integrator agree to 1e-9 relative
/// on the state (monte_carlo_engine), so the forces agree to 1e-6 N on forces of 1e4 N.
#[test]
fn per_sample_lift_off_matches_the_single_sample_recorder() {
    let light = vehicle("quarter-car", &[("ms", 1000.0), ("mu", 150.0)]);
    let bridge = Bridge::build(&paper::example1_spec(Some(1e9))).unwrap();
    let m = model(bridge, light, constant(10.0), 0.005, vec![15.0]);
    let plan = StepPlan::new(&m).unwrap();
    let references = probe_references(&m);
    let generator = RandomRoad::new(spectrum_of("B"), InputModel::Spatial, 9);
    let mc = run_monte_carlo(&m, &plan, &references, &generator, 100, &|_| {}).unwrap();
    let mut lifted = 0;
    for s in &mc.per_sample {
        let once = run_once(&m, &plan, &references, &generator, s.index, false).unwrap();
        assert_eq!(s.first_lift_off_time.is_some(), !once.lift_off.is_empty(), "sample {}", s.index);
        if let Some(e) = once.lift_off.first() {
            lifted += 1;
            assert!(
                (s.min_contact_force - e.min_force).abs() < 1e-6 * e.min_force.abs().max(1.0),
                "sample {}",
                s.index
            );
            assert_eq!(s.first_lift_off_time, Some(e.first_time), "sample {}", s.index);
            assert_eq!(s.lift_off_points, e.steps, "sample {}", s.index);
        } else {
            assert!(s.min_contact_force >= 0.0 && s.lift_off_points == 0);
        }
    }
    assert!(lifted > 0 && lifted < 100, "class B: {lifted} of 100 lifted off");
    let summary = LiftOffSummary::of_monte_carlo(&mc, 0.005);
    println!("class B: {lifted} of 100 samples lift off; {summary:?}");
    assert_eq!(summary.samples_with_lift_off, lifted);
    let worst = summary.most_negative.unwrap();
    let min = mc.per_sample.iter().map(|s| s.min_contact_force).fold(f64::INFINITY, f64::min);
    assert_eq!(worst.min_contact_force, min);
    assert_eq!(mc.per_sample[worst.sample as usize].min_contact_force, min);
    let longest = summary.longest.unwrap();
    assert_eq!(longest.points, mc.per_sample.iter().map(|s| s.lift_off_points).max().unwrap());
    assert!((longest.time - longest.points as f64 * 0.005).abs() < 1e-12);
    let first = mc.per_sample.iter().filter_map(|s| s.first_lift_off_time).fold(f64::INFINITY, f64::min);
    assert_eq!(summary.first_time, Some(first));
    // More than 5 % of the samples: outside the model's validity, with the reason.
    assert!(summary.share > VALIDITY_SHARE);
    let validity = summary.validity();
    assert!(!validity.valid);
    assert!(validity.reason.unwrap().contains(&format!("lift-off in {lifted} of 100 samples")));

    let smooth = RandomRoad::new(spectrum_of("A"), InputModel::Spatial, 9);
    let mc = run_monte_carlo(&m, &plan, &references, &smooth, 100, &|_| {}).unwrap();
    let summary = LiftOffSummary::of_monte_carlo(&mc, 0.005);
    assert_eq!((summary.samples_with_lift_off, summary.most_negative, summary.first_time), (0, None, None));
    assert!(summary.validity().valid && summary.validity().reason.is_none());
}

/// One run that lifts off is outside the model's validity; one that does not is valid.
/// A study in which at most 5 % of the samples lift off stays valid (the threshold is
/// strict: 5 of 100 is valid, 6 of 100 is not).
#[test]
fn validity_threshold_and_single_runs() {
    let light = vehicle("quarter-car", &[("ms", 1000.0), ("mu", 150.0)]);
    let bridge = Bridge::build(&paper::example1_spec(Some(1e9))).unwrap();
    let m = model(bridge, light, constant(10.0), 0.005, vec![15.0]);
    let plan = StepPlan::new(&m).unwrap();
    let references = probe_references(&m);
    let rough = RandomRoad::new(spectrum_of("G"), InputModel::Spatial, 9);
    let once = run_once(&m, &plan, &references, &rough, 0, false).unwrap();
    let single = LiftOffSummary::of_run(&once, 0, 0.005);
    assert_eq!((single.samples, single.samples_with_lift_off), (1, 1));
    assert!(!single.validity().valid);
    let calm = RandomRoad::new(spectrum_of("A"), InputModel::Spatial, 9);
    let once = run_once(&m, &plan, &references, &calm, 0, false).unwrap();
    assert!(LiftOffSummary::of_run(&once, 0, 0.005).validity().valid);

    let mut s = single.clone();
    s.samples = 100;
    s.samples_with_lift_off = 5;
    s.share = 0.05;
    assert!(s.validity().valid, "5 % is within");
    s.samples_with_lift_off = 6;
    s.share = 0.06;
    assert!(!s.validity().valid, "6 % is outside");
    s.unilateral = true;
    assert!(s.validity().valid, "unilateral contact models the separations");
}

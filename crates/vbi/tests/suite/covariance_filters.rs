//! The road filters of the covariance propagation: the Padé delays, their exact
//! discretization and stationary law, and the configurations that are refused.

use crate::common;

use common::*;
use nalgebra::Complex;
use vbi::analysis::covariance::{CovarianceSettings, PadeDelay, RoadFilter, propagate_covariance};
use vbi::analysis::{probe_references, run_once};
use vbi::bridge::{Bridge, paper};
use vbi::model::Model;
use vbi::road::inputs::{InitialState, InputModel, RandomRoad};
use vbi::road::spectrum::{RoadClass, RoadSpectrum, SpectrumShape};
use vbi::road::{ProfileInputs, SmoothRoad};
use vbi::solve::StepPlan;
use vbi::{Subsystem, VbiError};

/// The textbook diagonal Padé approximants of e^{−x} (e.g. Baker & Graves-Morris,
/// *Padé Approximants*, or any table of delay approximations):
/// [1/1] = (1 − x/2)/(1 + x/2), [2/2] = (1 − x/2 + x²/12)/(1 + x/2 + x²/12),
/// [3/3] = (1 − x/2 + x²/10 − x³/120)/(1 + x/2 + x²/10 + x³/120).
fn textbook(order: usize, x: Complex<f64>) -> Complex<f64> {
    let coefficients: &[f64] = match order {
        1 => &[1.0, 0.5],
        2 => &[1.0, 0.5, 1.0 / 12.0],
        3 => &[1.0, 0.5, 0.1, 1.0 / 120.0],
        _ => unreachable!(),
    };
    let poly = |sign: f64| {
        coefficients
            .iter()
            .enumerate()
            .fold(Complex::new(0.0, 0.0), |s, (i, c)| s + x.powu(i as u32) * (c * sign.powi(i as i32)))
    };
    poly(-1.0) / poly(1.0)
}

/// The state-space realization reproduces the textbook approximant at x = iΩl for
/// Ωl from 0.01 to 30 (to 1e-12: a 3×3 complex solve), and is all-pass.
#[test]
fn pade_realizations_match_textbook_approximants() {
    for order in 1..=3 {
        for &l in &[0.5, 4.2, 11.0] {
            let delay = PadeDelay::new(order, l).unwrap();
            for &omega_l in &[0.01, 0.3, 1.0, 2.5, 4.2, 10.0, 30.0] {
                let (re, im) = delay.frequency_response(omega_l / l);
                let want = textbook(order, Complex::new(0.0, omega_l));
                let err = ((re - want.re).powi(2) + (im - want.im).powi(2)).sqrt();
                assert!(err < 1e-12, "order {order}, l {l}, Ωl {omega_l}: {err:e}");
                assert!(((re * re + im * im).sqrt() - 1.0).abs() < 1e-12, "not all-pass");
            }
        }
    }
}

fn schedule_for(m: &Model) -> vbi::road::WheelSchedule {
    StepPlan::new(m).unwrap().schedule
}

fn truck_model() -> Model {
    let bridge = Bridge::build(&paper::example1_spec(Some(1e9))).unwrap();
    model(bridge, vehicle("truck-5dof", &[]), accelerating(10.0, 4.0), 0.005, vec![15.0])
}

fn spatial(initial: InitialState) -> RandomRoad {
    let mut r = RandomRoad::new(RoadSpectrum::iso_class(RoadClass::C), InputModel::Spatial, 3);
    r.initial = initial;
    r
}

/// The stationary law of every filter: each wheel input has the road variance σ²
/// (the Padé delay is all-pass, so the trailing input keeps the variance of the front
/// process; to 1e-10 relative, the Kronecker solve), and the exact discretization keeps
/// it: Φ·P·Φᵀ + Q = P (1e-12 of σ²). Q also composes as the exact transition must:
/// Φ(2Δs) = Φ(Δs)², Q(2Δs) = Φ(Δs)·Q(Δs)·Φ(Δs)ᵀ + Q(Δs) (1e-12).
#[test]
fn filter_stationary_law_and_exact_steps() {
    let m = truck_model();
    let schedule = schedule_for(&m);
    let road = spatial(InitialState::Stationary);
    let sigma2 = road.spectrum.variance();
    for order in 1..=3 {
        let f = RoadFilter::new(&road, &schedule, order).unwrap();
        let d = f.dimension;
        assert_eq!(d, 1 + order);
        let p = &f.stationary_covariance;
        for j in 0..2 {
            let h = &f.output[j * d..(j + 1) * d];
            let var: f64 = (0..d).map(|a| (0..d).map(|b| h[a] * p[a * d + b] * h[b]).sum::<f64>()).sum();
            assert!((var / sigma2 - 1.0).abs() < 1e-10, "order {order}, wheel {j}: {var} vs {sigma2}");
        }
        let mut work = vec![0.0; 3 * d * d];
        for &ds in &[0.01, 0.05, 0.4, 3.0] {
            let (mut phi, mut q) = (vec![0.0; d * d], vec![0.0; d * d]);
            f.transition(ds, &mut phi, &mut q, &mut work).unwrap();
            let mul = |a: &[f64], b: &[f64], bt: bool| {
                let mut c = vec![0.0; d * d];
                for i in 0..d {
                    for k in 0..d {
                        c[i * d + k] =
                            (0..d).map(|m| a[i * d + m] * if bt { b[k * d + m] } else { b[m * d + k] }).sum();
                    }
                }
                c
            };
            let kept = mul(&mul(&phi, p, false), &phi, true);
            let worst = (0..d * d).map(|i| (kept[i] + q[i] - p[i]).abs()).fold(0.0, f64::max) / sigma2;
            assert!(worst < 1e-12, "order {order}, ds {ds}: stationarity off by {worst:e}");
            let (mut phi2, mut q2) = (vec![0.0; d * d], vec![0.0; d * d]);
            f.transition(2.0 * ds, &mut phi2, &mut q2, &mut work).unwrap();
            let square = mul(&phi, &phi, false);
            let composed = mul(&mul(&phi, &q, false), &phi, true);
            let e_phi = (0..d * d).map(|i| (square[i] - phi2[i]).abs()).fold(0.0, f64::max);
            let e_q = (0..d * d).map(|i| (composed[i] + q[i] - q2[i]).abs()).fold(0.0, f64::max) / sigma2;
            assert!(e_phi < 1e-12 && e_q < 1e-12, "order {order}, ds {ds}: semigroup {e_phi:e} {e_q:e}");
        }
        let (mut phi, mut q) = (vec![0.0; d * d], vec![1.0; d * d]);
        f.transition(0.0, &mut phi, &mut q, &mut work).unwrap();
        assert!(q.iter().all(|v| *v == 0.0), "Δs = 0 must add no noise");
    }
}

/// The delay error of each order: E[(q_r(s) − q_f(s − l))²]/σ² = 2 − 2·Cov(q_r(s),
/// q_f(s − l))/σ², with Cov(x(s), q_f(s − l)) = Φ(l)·P·e_0 (the filter run forward
/// over l from the stationary law). Order 1 must give the closed form of docs/road.md
/// §3 (2 − 2·C(l), C(x) = −e^{−Ω_c x} + 2α[(e^{−Ω_c x} − e^{−αx})/(α − Ω_c) +
/// e^{−αx}/(α + Ω_c)], α = 2/l; 0.156 for l = 4.2 m at n_c = 0.011) to 1e-10; the
/// higher orders must do better.
#[test]
fn pade_delay_error_falls_with_the_order() {
    let m = truck_model();
    let schedule = schedule_for(&m);
    let road = spatial(InitialState::Stationary);
    let l = 4.2;
    let omega = road.spectrum.filter_rate();
    let alpha = 2.0 / l;
    let c = -(-omega * l).exp()
        + 2.0
            * alpha
            * (((-omega * l).exp() - (-alpha * l).exp()) / (alpha - omega) + (-alpha * l).exp() / (alpha + omega));
    let closed_form = 2.0 - 2.0 * c;
    let mut errors = Vec::new();
    for order in 1..=3 {
        let f = RoadFilter::new(&road, &schedule, order).unwrap();
        let d = f.dimension;
        let (mut phi, mut q, mut work) = (vec![0.0; d * d], vec![0.0; d * d], vec![0.0; 3 * d * d]);
        f.transition(l, &mut phi, &mut q, &mut work).unwrap();
        let p = &f.stationary_covariance;
        let h = &f.output[d..2 * d];
        let cross: f64 = (0..d).map(|i| h[i] * (0..d).map(|k| phi[i * d + k] * p[k * d]).sum::<f64>()).sum();
        let e2 = 2.0 - 2.0 * cross / p[0];
        println!("Padé order {order}: E[e²]/σ² = {e2:.5} (order 1 closed form {closed_form:.5})");
        errors.push(e2);
    }
    assert!((errors[0] - closed_form).abs() < 1e-10, "{} vs {closed_form}", errors[0]);
    assert!(errors[1] < errors[0] && errors[2] < errors[1], "{errors:?}");
}

/// `spatial` with `initial = zero` pins the profile at the front axle's start: the
/// front state is exactly 0 and the trailing states have the stationary law given
/// q_f = 0 (so the trailing input still varies, as the backward profile does).
#[test]
fn spatial_zero_start_conditions_on_the_front_value() {
    let m = truck_model();
    let schedule = schedule_for(&m);
    for order in 1..=3 {
        let f = RoadFilter::new(&spatial(InitialState::Zero), &schedule, order).unwrap();
        let d = f.dimension;
        assert!((0..d).all(|i| f.initial_covariance[i].abs() < 1e-20 && f.initial_covariance[i * d].abs() < 1e-20));
        let h = &f.output[d..2 * d];
        let var: f64 = (0..d).map(|a| (0..d).map(|b| h[a] * f.initial_covariance[a * d + b] * h[b]).sum::<f64>()).sum();
        assert!(var > 0.0);
    }
}

/// A smooth road: zero std everywhere, the mean is the deterministic run.
#[test]
fn smooth_road_has_zero_covariance() {
    let m = truck_model();
    let plan = StepPlan::new(&m).unwrap();
    let references = probe_references(&m);
    let road = RandomRoad::new(RoadSpectrum::iso_class(RoadClass::B), InputModel::Smooth, 1);
    let cov = propagate_covariance(&m, &plan, &references, &road, &CovarianceSettings::default()).unwrap();
    assert!(cov.std_deflection.iter().chain(&cov.std_contact_force).flatten().all(|s| *s == 0.0));
    let smooth = ProfileInputs { profile: SmoothRoad, label: "smooth".into() };
    let run = run_once(&m, &plan, &references, &smooth, 0, false).unwrap();
    // With zero std the characteristic impact factor is the deterministic one.
    assert!((cov.characteristic_impact_factor[0] - run.probes[0].impact_factor).abs() < 1e-12);
    assert!((cov.characteristic_moment_impact_factor[0] - run.probes[0].moment_impact_factor).abs() < 1e-12);
}

/// The characteristic factor is max_t(mean + k·std)/R_sm − 1, recomputed here from the
/// returned envelope for k = 0, 1.645 and 3; it grows with k.
#[test]
fn characteristic_impact_factor_is_the_pointwise_envelope() {
    let m = truck_model();
    let plan = StepPlan::new(&m).unwrap();
    let references = probe_references(&m);
    let road = RandomRoad::new(RoadSpectrum::iso_class(RoadClass::B), InputModel::Nonstationary, 1);
    let mut last = f64::NEG_INFINITY;
    for k in [0.0, 1.645, 3.0] {
        let settings = CovarianceSettings { characteristic_k: k, ..CovarianceSettings::default() };
        let cov = propagate_covariance(&m, &plan, &references, &road, &settings).unwrap();
        let envelope = cov.mean_deflection[0]
            .iter()
            .zip(&cov.std_deflection[0])
            .map(|(a, s)| a + k * s)
            .fold(f64::NEG_INFINITY, f64::max);
        let want = envelope / references[0].max_deflection - 1.0;
        assert!((cov.characteristic_impact_factor[0] - want).abs() < 1e-14);
        assert!(cov.characteristic_impact_factor[0] > last);
        last = cov.characteristic_impact_factor[0];
        println!(
            "k = {k}: characteristic impact factor {last:.4}, moment {:.4}",
            cov.characteristic_moment_impact_factor[0]
        );
    }
}

fn refused(m: &Model, road: &RandomRoad, settings: CovarianceSettings) -> String {
    let plan = StepPlan::new(m).unwrap();
    let references = probe_references(m);
    match propagate_covariance(m, &plan, &references, road, &settings) {
        Err(e) if e.subsystem() == Some(Subsystem::Road) => e.to_string(),
        other => panic!("expected a road error, got {other:?}"),
    }
}

/// Configurations without a finite filter, and bad settings, are errors that say why.
#[test]
fn unsupported_configurations_are_clear_errors() {
    let m = truck_model();
    let ok = CovarianceSettings::default();
    let damped = {
        let bridge = Bridge::build(&paper::example1_spec(Some(1e9))).unwrap();
        model(bridge, vehicle("truck-5dof", &[("ctr", 1e3)]), accelerating(10.0, 4.0), 0.005, vec![15.0])
    };
    let message = refused(&damped, &spatial(InitialState::Stationary), ok);
    assert!(message.contains("tyre damping"), "{message}");

    let nonstationary = RandomRoad::new(RoadSpectrum::iso_class(RoadClass::C), InputModel::Nonstationary, 1);
    let message = refused(&m, &nonstationary, CovarianceSettings { pade_order: 2, ..ok });
    assert!(message.contains("spatial model only"), "{message}");

    let mut power = spatial(InitialState::Stationary);
    power.spectrum.shape = SpectrumShape::default_power_law();
    assert!(refused(&m, &power, ok).contains("power law"));

    let mut patch = spatial(InitialState::Stationary);
    patch.patch_length = Some(0.3);
    assert!(refused(&m, &patch, ok).contains("patch"));

    for order in [0, 4] {
        let message = refused(&m, &spatial(InitialState::Stationary), CovarianceSettings { pade_order: order, ..ok });
        assert!(message.contains("1 to 3"), "{message}");
    }
    for k in [f64::NAN, -1.0, f64::INFINITY] {
        let message = refused(&m, &nonstationary, CovarianceSettings { characteristic_k: k, ..ok });
        assert!(message.contains("characteristic_k"), "{message}");
    }
    let plan = StepPlan::new(&m).unwrap();
    assert!(matches!(
        propagate_covariance(&m, &plan, &[], &nonstationary, &ok),
        Err(VbiError::ReferenceCount { references: 0, .. })
    ));
    // The power law is fine for the time-domain models: they use the filter with n_c = n_min.
    let mut power_nonstationary = nonstationary.clone();
    power_nonstationary.spectrum.shape = SpectrumShape::default_power_law();
    assert!(propagate_covariance(&m, &plan, &probe_references(&m), &power_nonstationary, &ok).is_ok());
}

//! Wheel-input models: `spatial`, `nonstationary`, `stationary` (model notes §6).
//!
//! The statistical checks use fixed seeds and ensembles of independent samples (each
//! sample has its own stream), so every standard error (SE) comes from the spread of
//! independent values and needs no correlation-length correction.

use crate::road_common;

use std::f64::consts::PI;

use nalgebra::DMatrix;
use road_common::{distance, mean_and_se, uniform_schedule};
use vbi::road::inputs::{
    InitialState, InputModel, RandomRoad, RoadStateSpace, TrailingWheels, pade_stationary_covariance, pade_transition,
};
use vbi::road::spectrum::{Convention, RoadClass, RoadSpectrum, SpectrumShape};
use vbi::road::{WheelInputGenerator, WheelSchedule};

/// Elevations of `count` samples: result[sample][n * wheels + j].
fn ensemble(road: &RandomRoad, schedule: &WheelSchedule, count: u64) -> Vec<Vec<f64>> {
    let size = schedule.point_count() * schedule.wheel_count();
    (0..count)
        .map(|i| {
            let mut e = vec![0.0; size];
            let mut r = vec![0.0; size];
            road.generate(schedule, i, &mut e, &mut r).unwrap();
            e
        })
        .collect()
}

/// Ensemble mean of x·y over samples, with its SE (independent samples).
fn ensemble_moment(samples: &[Vec<f64>], a: usize, b: usize) -> (f64, f64) {
    let products: Vec<f64> = samples.iter().map(|s| s[a] * s[b]).collect();
    mean_and_se(&products)
}

fn road(class: &str, convention: Convention, model: InputModel, initial: InitialState, seed: u64) -> RandomRoad {
    let spectrum = crate::common::spectrum_of(class).with_convention(convention);
    RandomRoad { initial, ..RandomRoad::new(spectrum, model, seed) }
}

/// Closed form of dV/ds = −4π·n_c·V + b² from V(0) = 0: V(s) = σ²·(1 − e^{−2Ω_c s}).
fn zero_start_variance(spectrum: &RoadSpectrum, s: f64) -> f64 {
    let omega = 2.0 * PI * 0.011;
    let b = spectrum.filter_gain();
    b * b / (2.0 * omega) * (-(-2.0 * omega * s).exp_m1())
}

/// 4000 samples: the SE of an ensemble variance is V·√(2/4000) ≈ 2.2 % of V. Each check
/// allows 3.5 SE: with about ten comparisons per test the family-wise false-alarm rate
/// of a correct model is ≈ 0.5 %, while a scaling error of 2 (or the paper's 0.128)
/// is tens of SE away.
const SAMPLES: u64 = 4000;
const Z_MAX: f64 = 3.5;

fn check_front_variance(label: &str, road: &RandomRoad, v0: f64, a: f64, dt: f64, steps: usize, times: &[f64]) {
    let schedule = uniform_schedule(0.0, v0, a, dt, steps, &[0.0, 4.2]);
    let samples = ensemble(road, &schedule, SAMPLES);
    let wheels = 2;
    for &t in times {
        let n = (t / dt).round() as usize;
        let (v, se) = ensemble_moment(&samples, n * wheels, n * wheels);
        let s = distance(v0, a, t);
        let target = zero_start_variance(&road.spectrum, s);
        let z = (v - target) / se;
        println!(
            "{label}: t = {t} s, s = {s:.3} m: Var q_f = {v:.4e} vs {target:.4e} ({:+.2} %, z = {z:+.2})",
            (v / target - 1.0) * 100.0
        );
        assert!(z.abs() < Z_MAX, "{label}: t = {t}: z = {z}");
    }
}

#[test]
fn front_wheel_nonstationary_variance_accelerating_from_rest() {
    // Model notes §6: in terms of distance, Var q_f obeys dV/ds = −4π·n_c·V + b²
    // whatever the speed; zero initial state (the paper's Fig. 2(a): v0 = 0, a = 2 m/s²).
    for convention in [Convention::Iso, Convention::Paper] {
        let r = road("B", convention, InputModel::Nonstationary, InitialState::Zero, 101);
        check_front_variance(
            &format!("accelerate {convention:?}"),
            &r,
            0.0,
            2.0,
            0.01,
            500,
            &[0.5, 1.0, 2.0, 3.0, 5.0],
        );
    }
}

#[test]
fn front_wheel_nonstationary_variance_braking_to_rest_then_frozen() {
    // v0 = 10 m/s, −4 m/s²: rest at t = 2.5 s after 12.5 m; the variance then stays at
    // V(12.5 m), and each sample's input is frozen (exactly: Δs = 0 is the identity).
    let r = road("C", Convention::Iso, InputModel::Nonstationary, InitialState::Zero, 102);
    check_front_variance("brake", &r, 10.0, -4.0, 0.01, 350, &[0.25, 0.5, 1.0, 2.0, 2.5, 3.5]);
    let schedule = uniform_schedule(0.0, 10.0, -4.0, 0.01, 350, &[0.0, 4.2]);
    for sample in ensemble(&r, &schedule, 20) {
        for n in 251..=350 {
            assert_eq!(sample[n * 2], sample[250 * 2]);
            assert_eq!(sample[n * 2 + 1], sample[250 * 2 + 1]);
        }
    }
}

#[test]
fn front_wheel_nonstationary_agrees_in_law_with_spatial_at_s_of_t() {
    // Covariance equivalence is exact for the front wheel (model notes §6): for both
    // initial states the nonstationary front input and the spatial profile sampled at
    // s(t) are zero-mean Gaussian with the covariance of the OU process in s:
    // Cov(q(s1), q(s2)) = e^{−Ω_c |s2 − s1|}·V(min(s1, s2)), V = σ² (stationary) or
    // σ²(1 − e^{−2Ω_c s}) (zero at s0; the spatial profile is pinned at the start).
    // Both models are checked against this closed form at pairs of times of an
    // accelerating vehicle (v0 = 2 m/s, a = 3 m/s²); tolerance 3.5 SE as above.
    let (v0, a, dt, steps) = (2.0, 3.0, 0.01, 400);
    let schedule = uniform_schedule(5.0, v0, a, dt, steps, &[0.0, 4.2]);
    let times = [0.5, 1.5, 2.5, 4.0];
    let omega = 2.0 * PI * 0.011;
    for initial in [InitialState::Stationary, InitialState::Zero] {
        for model in [InputModel::Nonstationary, InputModel::Spatial] {
            let r = road("B", Convention::Iso, model, initial, 103);
            let sigma2 = r.spectrum.variance();
            let samples = ensemble(&r, &schedule, SAMPLES);
            for (i, &t1) in times.iter().enumerate() {
                for &t2 in &times[i..] {
                    let (n1, n2) = ((t1 / dt).round() as usize, (t2 / dt).round() as usize);
                    let (c, se) = ensemble_moment(&samples, 2 * n1, 2 * n2);
                    let (s1, s2) = (distance(v0, a, t1), distance(v0, a, t2));
                    let v1 = match initial {
                        InitialState::Stationary => sigma2,
                        InitialState::Zero => zero_start_variance(&r.spectrum, s1),
                    };
                    let target = (-omega * (s2 - s1)).exp() * v1;
                    let z = (c - target) / se;
                    println!(
                        "{model:?}/{initial:?}: Cov(q_f({t1}), q_f({t2})) = {c:.4e} vs {target:.4e} (z = {z:+.2})"
                    );
                    assert!(z.abs() < Z_MAX, "{model:?} {initial:?} t = {t1}, {t2}: z = {z}");
                }
            }
        }
    }
}

#[test]
fn rear_wheel_spatial_is_the_front_wheel_delayed_exactly() {
    // Constant speed 10.5 m/s, wheelbase 4.2 m: τ = 0.4 s = 40 steps of 0.01 s. The
    // trailing wheel reads the same profile at the same x: equal to rounding of x
    // (tolerance 1e-12·σ).
    let r = road("D", Convention::Iso, InputModel::Spatial, InitialState::Stationary, 104);
    let schedule = uniform_schedule(-10.0, 10.5, 0.0, 0.01, 300, &[0.0, 4.2]);
    let sigma = r.spectrum.rms();
    for sample in ensemble(&r, &schedule, 5) {
        for n in 40..=300 {
            let (rear, front) = (sample[2 * n + 1], sample[2 * (n - 40)]);
            assert!((rear - front).abs() < 1e-12 * sigma, "n = {n}: {rear} vs {front}");
        }
    }
}

fn exact_trailing(model: InputModel, initial: InitialState, seed: u64) -> RandomRoad {
    RandomRoad { trailing: TrailingWheels::Exact, ..road("D", Convention::Iso, model, initial, seed) }
}

#[test]
fn rear_wheel_exact_is_the_front_wheel_delayed_exactly() {
    // `trailing = "exact"`, constant 10.5 m/s, wheelbase 4.2 m: τ = 40 steps of 0.01 s,
    // so from n = 40 on the rear wheel reads the front wheel's own value at n − 40
    // (the interpolation weight is 0 or 1 up to the rounding of the positions;
    // tolerance 1e-12·σ). `stationary` at constant speed has the same positions.
    let schedule = uniform_schedule(-10.0, 10.5, 0.0, 0.01, 300, &[0.0, 4.2]);
    for model in [InputModel::Nonstationary, InputModel::Stationary] {
        let r = exact_trailing(model, InitialState::Stationary, 105);
        let sigma = r.spectrum.rms();
        for sample in ensemble(&r, &schedule, 5) {
            for n in 40..=300 {
                let (rear, front) = (sample[2 * n + 1], sample[2 * (n - 40)]);
                assert!((rear - front).abs() < 1e-12 * sigma, "{model:?} n = {n}: {rear} vs {front}");
            }
        }
    }
}

#[test]
fn rear_wheel_exact_reads_the_road_where_the_front_wheel_was_while_accelerating() {
    // Accelerating from 3 m/s at 2.5 m/s², dt = 0.01 s. Once the rear wheel (4.2 m
    // behind) has passed the front's start, its input at time n must be the front
    // wheel's input at the time the front was at the same point: found here by solving
    // s(t) = s(t_n) − 4.2 in closed form for the bracketing time points, and
    // interpolating the front input linearly in position between them (the road is a
    // function of position, as in the spatial model). Independent of the
    // implementation's table lookup; equal to rounding (tolerance 1e-9·σ: the
    // closed-form positions and the tabulated ones differ by ≈ 1e-15 m).
    let (v0, a, dt, l) = (3.0, 2.5, 0.01, 4.2);
    let schedule = uniform_schedule(0.0, v0, a, dt, 300, &[0.0, l]);
    let r = exact_trailing(InputModel::Nonstationary, InitialState::Stationary, 106);
    let sigma = r.spectrum.rms();
    let mut checked = 0;
    for sample in ensemble(&r, &schedule, 3) {
        for n in 0..=300 {
            let x = schedule.front_position[n] - l;
            if x < 0.0 {
                continue;
            }
            // v0·t + a·t²/2 = x
            let t = (-v0 + (v0 * v0 + 2.0 * a * x).sqrt()) / a;
            let m = ((t / dt).floor() as usize).min(299);
            let s_at = |k: usize| distance(v0, a, k as f64 * dt);
            let w = (x - s_at(m)) / (s_at(m + 1) - s_at(m));
            let expected = sample[2 * m] + w * (sample[2 * (m + 1)] - sample[2 * m]);
            let rear = sample[2 * n + 1];
            assert!((rear - expected).abs() < 1e-9 * sigma, "n = {n}: {rear} vs {expected}");
            checked += 1;
        }
    }
    assert!(checked > 600, "only {checked} points behind the front's start");
}

#[test]
fn rear_wheel_exact_behind_the_start_has_the_spatial_law() {
    // Before the rear wheel reaches the front's start it reads the road continued
    // backwards from the front's initial value. With a stationary initial state the
    // pair (front at s0, rear at s0 − l) must have the spatial law: both variances σ²
    // and correlation exp(−Ω_c·l) (the OU correlation, Ω_c = 2π·0.011 rad/m), here
    // e^{−0.2903} = 0.748 at l = 4.2 m. 4000 samples: SE of a variance ≈ 2.2 %, of the
    // correlation ≈ (1 − ρ²)/√N ≈ 0.007; tolerance Z_MAX SE. With a zero initial state
    // the road is flat behind the start: the rear input is exactly 0 there.
    let l = 4.2;
    let schedule = uniform_schedule(0.0, 10.0, 0.0, 0.01, 20, &[0.0, l]);
    let r = exact_trailing(InputModel::Nonstationary, InitialState::Stationary, 107);
    let var = r.spectrum.rms().powi(2);
    let samples = ensemble(&r, &schedule, SAMPLES);
    let (front, front_se) = ensemble_moment(&samples, 0, 0);
    let (rear, rear_se) = ensemble_moment(&samples, 1, 1);
    let (cross, _) = ensemble_moment(&samples, 0, 1);
    let rho = cross / (front * rear).sqrt();
    let rho_expected = (-2.0 * PI * 0.011 * l).exp();
    let rho_se = (1.0 - rho_expected * rho_expected) / (SAMPLES as f64).sqrt();
    println!(
        "behind the start: front var/σ² = {:.4}, rear var/σ² = {:.4}, correlation {rho:.4} (OU {rho_expected:.4})",
        front / var,
        rear / var
    );
    assert!(((front - var) / front_se).abs() < Z_MAX, "front variance {front} vs {var}");
    assert!(((rear - var) / rear_se).abs() < Z_MAX, "rear variance {rear} vs {var}");
    assert!(((rho - rho_expected) / rho_se).abs() < Z_MAX, "correlation {rho} vs {rho_expected}");

    let zero = exact_trailing(InputModel::Nonstationary, InitialState::Zero, 108);
    for sample in ensemble(&zero, &schedule, 3) {
        for n in 0..=20 {
            assert_eq!(sample[2 * n + 1], 0.0, "zero initial state: rear input at n = {n} behind the start");
        }
    }
}

/// ∫ G(n)·|H(n) − e^{−2πinl}|² dn / σ² for the Padé delay H = (1 − iθ/2)/(1 + iθ/2),
/// θ = 2πnl, which is all-pass: |H − e^{−iθ}|² = 2 − 2·cos(θ − 2·atan(θ/2)). Simpson
/// on [0, 200] cycles/m with 4e5 intervals (≈ 40 points per oscillation) plus the tail
/// above 200, where the cosine averages out: ∫ 2·G = 2·K/200.
fn pade_error_reference(spectrum: &RoadSpectrum, l: f64) -> f64 {
    let f = |n: f64| {
        let theta = 2.0 * PI * n * l;
        spectrum.psd(n) * (2.0 - 2.0 * (theta - 2.0 * (0.5 * theta).atan()).cos())
    };
    let (hi, m) = (200.0, 400_000);
    let h = hi / m as f64;
    let mut s = f(0.0) + f(hi);
    for i in 1..m {
        s += if i % 2 == 1 { 4.0 } else { 2.0 } * f(i as f64 * h);
    }
    let k = spectrum.coefficient * 0.01;
    (s * h / 3.0 + 2.0 * k / hi) / spectrum.variance()
}

/// Closed-form cross-correlation of the Padé rear input with the front input shifted by
/// x ≥ 0 m, E[q_r(s)·q_f(s − x)]/σ², for the OU road (R(y) = σ²·e^{−Ω_c|y|}): the
/// Padé filter's impulse response is −δ(u) + α·2·e^{−αu}, α = 2/l, so
/// C(x) = −e^{−Ω_c x} + 2α·[(e^{−Ω_c x} − e^{−αx})/(α − Ω_c) + e^{−αx}/(α + Ω_c)].
/// The exact delay would give e^{−Ω_c|x − l|}, with its peak 1 at x = l.
fn pade_cross_correlation(omega: f64, l: f64, x: f64) -> f64 {
    let alpha = 2.0 / l;
    -(-omega * x).exp()
        + 2.0
            * alpha
            * (((-omega * x).exp() - (-alpha * x).exp()) / (alpha - omega) + (-alpha * x).exp() / (alpha + omega))
}

#[test]
fn rear_wheel_pade_error_against_the_exact_delay() {
    // At constant speed, stationary start: e = q_r(t) − q_f(t − τ), τ = l/v. In the
    // distance domain the Padé model is exact-discretized and time-invariant, so
    // E[e²]/σ² equals the frequency-domain integral `pade_error_reference` at every
    // speed, and the cross-correlation E[q_r(t)·q_f(t − k·dt)]/σ² equals the closed form
    // `pade_cross_correlation(k·v·dt)`. 400 samples × 560 lagged points per speed; the SE
    // comes from the spread of the per-sample time averages; tolerance 3.5 SE. The rear
    // input keeps the variance σ² (the Padé filter is all-pass).
    let l = 4.2;
    let spectrum = RoadSpectrum::iso_class(RoadClass::B);
    let omega = spectrum.filter_rate();
    let reference = pade_error_reference(&spectrum, l);
    let sigma2 = spectrum.variance();
    // Two independent derivations of the same number: E[e²]/σ² = 2 − 2·C(l) (both
    // inputs have variance σ²); agreement to 1e-6 (quadrature error).
    assert!((reference - (2.0 - 2.0 * pade_cross_correlation(omega, l, l))).abs() < 1e-6);
    println!(
        "Padé delay, l = {l} m: reference E[e²]/σ² = {reference:.4}, correlation with the exact delay {:.4} \
         (closed form {:.4})",
        1.0 - reference / 2.0,
        pade_cross_correlation(omega, l, l)
    );
    for v in [5.25, 10.5, 21.0] {
        let dt = 0.01;
        let lag = (l / v / dt).round() as usize;
        let steps = 560 + 2 * lag;
        let first = 2 * lag;
        let count = (steps - first + 1) as f64;
        let r = RandomRoad::new(spectrum, InputModel::Nonstationary, 105);
        let schedule = uniform_schedule(0.0, v, 0.0, dt, steps, &[0.0, l]);
        let samples = ensemble(&r, &schedule, 400);
        let average = |f: &dyn Fn(&[f64], usize) -> f64| -> (f64, f64) {
            let per_sample: Vec<f64> =
                samples.iter().map(|s| (first..=steps).map(|n| f(s, n)).sum::<f64>() / (count * sigma2)).collect();
            mean_and_se(&per_sample)
        };
        let (mse, se) = average(&|s, n| (s[2 * n + 1] - s[2 * (n - lag)]).powi(2));
        let z = (mse - reference) / se;
        let (rv, rv_se) = average(&|s, n| s[2 * n + 1].powi(2));
        println!(
            "v = {v} m/s (τ = {:.3} s): E[e²]/σ² = {mse:.4} ± {se:.4} (z = {z:+.2}), correlation with the \
             exact delay {:.4}; rear variance/σ² = {rv:.4} ± {rv_se:.4}",
            lag as f64 * dt,
            1.0 - mse / 2.0
        );
        assert!(z.abs() < Z_MAX, "v = {v}: z = {z}");
        assert!(((rv - 1.0) / rv_se).abs() < Z_MAX, "rear variance {rv} ± {rv_se}");
        let peak = (0.652 * lag as f64).round() as usize;
        for k in [0, peak, lag, 3 * lag / 2, 2 * lag] {
            let (c, c_se) = average(&|s, n| s[2 * n + 1] * s[2 * (n - k)]);
            let x = k as f64 * v * dt;
            let target = pade_cross_correlation(omega, l, x);
            let zc = (c - target) / c_se;
            println!(
                "    lag {:.3} s (x = {x:.3} m): cross-correlation {c:.4} ± {c_se:.4} vs {target:.4} (z = {zc:+.2}); \
                 exact delay: {:.4}",
                k as f64 * dt,
                (-omega * (x - l).abs()).exp()
            );
            assert!(zc.abs() < Z_MAX, "v = {v}, lag {k}: z = {zc}");
        }
    }
}

#[test]
fn stationary_model_variance_is_constant_whatever_the_acceleration() {
    // v frozen at v0 = 10 m/s while the vehicle accelerates at 4 m/s²; stationary
    // start: Var q_f = Var q_r = σ² at every time (3.5 SE, 4000 samples).
    let r = road("C", Convention::Iso, InputModel::Stationary, InitialState::Stationary, 106);
    let sigma2 = r.spectrum.variance();
    let schedule = uniform_schedule(0.0, 10.0, 4.0, 0.01, 400, &[0.0, 4.2]);
    let samples = ensemble(&r, &schedule, SAMPLES);
    for t in [0.0, 1.0, 2.0, 3.0, 4.0] {
        let n = (t / 0.01_f64).round() as usize;
        for wheel in 0..2 {
            let (v, se) = ensemble_moment(&samples, 2 * n + wheel, 2 * n + wheel);
            let z = (v - sigma2) / se;
            println!("stationary model: t = {t} s, wheel {wheel}: Var = {v:.4e} vs σ² = {sigma2:.4e} (z = {z:+.2})");
            assert!(z.abs() < Z_MAX, "t = {t}, wheel {wheel}: z = {z}");
        }
    }
}

#[test]
fn stationary_model_equals_nonstationary_model_at_constant_initial_speed() {
    // With v frozen at v0 the stationary model is the nonstationary model on a
    // constant-speed schedule: same seed, same draws, equal to rounding of Δs (1e-9 σ).
    for initial in [InitialState::Zero, InitialState::Stationary] {
        let frozen = road("B", Convention::Iso, InputModel::Stationary, initial, 7);
        let constant = road("B", Convention::Iso, InputModel::Nonstationary, initial, 7);
        let accelerating = uniform_schedule(0.0, 10.0, 4.0, 0.01, 300, &[0.0, 4.2]);
        let cruising = uniform_schedule(0.0, 10.0, 0.0, 0.01, 300, &[0.0, 4.2]);
        let sigma = frozen.spectrum.rms();
        let a = ensemble(&frozen, &accelerating, 3);
        let b = ensemble(&constant, &cruising, 3);
        for (x, y) in a.iter().flatten().zip(b.iter().flatten()) {
            assert!((x - y).abs() < 1e-9 * sigma);
        }
    }
}

#[test]
fn zero_speed_freezes_time_domain_inputs() {
    // A vehicle at rest (v = 0 throughout): Δs = 0 at every step, so the input keeps
    // its initial value exactly and the rate is zero; nothing is NaN.
    for model in [InputModel::Nonstationary, InputModel::Stationary] {
        let r = road("D", Convention::Iso, model, InitialState::Stationary, 8);
        let schedule = uniform_schedule(3.0, 0.0, 0.0, 0.005, 200, &[0.0, 4.2]);
        let size = schedule.point_count() * 2;
        let (mut e, mut rate) = (vec![0.0; size], vec![0.0; size]);
        r.generate(&schedule, 0, &mut e, &mut rate).unwrap();
        assert!(e[0] != 0.0 && e[1] != 0.0);
        for n in 0..schedule.point_count() {
            assert_eq!(e[2 * n], e[0]);
            assert_eq!(e[2 * n + 1], e[1]);
            assert_eq!(rate[2 * n], 0.0);
        }
    }
}

#[test]
fn time_domain_rate_is_the_backward_difference() {
    let r = road("B", Convention::Iso, InputModel::Nonstationary, InitialState::Stationary, 9);
    let schedule = uniform_schedule(0.0, 12.0, 1.0, 0.005, 100, &[0.0, 3.0, 4.2]);
    let size = schedule.point_count() * 3;
    let (mut e, mut rate) = (vec![0.0; size], vec![0.0; size]);
    r.generate(&schedule, 3, &mut e, &mut rate).unwrap();
    assert_eq!(&rate[..3], &[0.0; 3]);
    for i in 3..size {
        assert_eq!(rate[i], (e[i] - e[i - 3]) / 0.005);
    }
}

#[test]
fn spatial_rate_is_slope_times_speed() {
    let r = road("B", Convention::Iso, InputModel::Spatial, InitialState::Stationary, 10);
    let schedule = uniform_schedule(-2.0, 8.0, 2.0, 0.005, 200, &[0.0, 4.2]);
    let profile = r.spatial_profile(&schedule, 4).unwrap();
    let size = schedule.point_count() * 2;
    let (mut e, mut rate) = (vec![0.0; size], vec![0.0; size]);
    r.generate(&schedule, 4, &mut e, &mut rate).unwrap();
    use vbi::road::RoadProfile;
    for n in 0..schedule.point_count() {
        for j in 0..2 {
            let x = schedule.wheel_position(n, j);
            assert_eq!(e[2 * n + j], profile.elevation(x));
            assert_eq!(rate[2 * n + j], profile.slope(x) * schedule.speed[n]);
        }
    }
    let (lo, hi) = schedule.path_extent();
    assert!(profile.start <= lo && profile.end() >= hi);
}

fn bits(road: &RandomRoad, schedule: &WheelSchedule, order: &[u64]) -> Vec<(u64, Vec<u64>)> {
    let mut out: Vec<(u64, Vec<u64>)> = order
        .iter()
        .map(|&i| {
            let size = schedule.point_count() * schedule.wheel_count();
            let (mut e, mut r) = (vec![0.0; size], vec![0.0; size]);
            road.generate(schedule, i, &mut e, &mut r).unwrap();
            (i, e.iter().chain(&r).map(|x| x.to_bits()).collect())
        })
        .collect();
    out.sort_by_key(|(i, _)| *i);
    out
}

#[test]
fn same_seed_gives_identical_inputs_in_any_order_and_thread_count() {
    // Sample i uses only sample_rng(seed, i): forward, reverse and parallel evaluation
    // (rayon pools of 1 and 2 threads) give bit-identical inputs.
    use rayon::prelude::*;
    let schedule = uniform_schedule(-5.0, 15.0, -3.0, 0.005, 600, &[0.0, 4.2]);
    let forward: Vec<u64> = (0..24).collect();
    let reverse: Vec<u64> = (0..24).rev().collect();
    let power_law = RoadSpectrum { shape: SpectrumShape::default_power_law(), ..RoadSpectrum::iso_class(RoadClass::C) };
    for model in [InputModel::Spatial, InputModel::Nonstationary, InputModel::Stationary] {
        for spectrum in [RoadSpectrum::iso_class(RoadClass::C), power_law] {
            let r = RandomRoad {
                patch_length: (model == InputModel::Spatial).then_some(0.2),
                ..RandomRoad::new(spectrum, model, 77)
            };
            let a = bits(&r, &schedule, &forward);
            assert_eq!(a, bits(&r, &schedule, &reverse));
            for threads in [1, 2] {
                let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
                let mut b: Vec<(u64, Vec<u64>)> =
                    pool.install(|| forward.par_iter().map(|&i| bits(&r, &schedule, &[i]).remove(0)).collect());
                b.sort_by_key(|(i, _)| *i);
                assert_eq!(a, b, "{model:?}, {threads} threads");
            }
            // A different seed changes the inputs.
            let other = RandomRoad { seed: 78, ..r.clone() };
            assert_ne!(a[0], bits(&other, &schedule, &[0])[0]);
        }
    }
}

#[test]
fn different_sample_indices_give_uncorrelated_inputs() {
    // Pearson correlation between samples i and i + 1 at the same times, over 2000
    // pairs: |r| < 3/√2000 = 0.067 (3 SE of a zero correlation).
    let schedule = uniform_schedule(0.0, 10.0, 0.0, 0.01, 100, &[0.0, 4.2]);
    for model in [InputModel::Spatial, InputModel::Nonstationary] {
        let r = road("A", Convention::Iso, model, InitialState::Stationary, 12);
        let samples = ensemble(&r, &schedule, 4001);
        for index in [0, 2 * 50, 2 * 100 + 1] {
            let xs: Vec<f64> = samples.iter().step_by(2).map(|s| s[index]).collect();
            let ys: Vec<f64> = samples.iter().skip(1).step_by(2).map(|s| s[index]).collect();
            let n = xs.len().min(ys.len());
            let (mx, my) = (xs[..n].iter().sum::<f64>() / n as f64, ys[..n].iter().sum::<f64>() / n as f64);
            let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
            for k in 0..n {
                sxy += (xs[k] - mx) * (ys[k] - my);
                sxx += (xs[k] - mx).powi(2);
                syy += (ys[k] - my).powi(2);
            }
            let rho = sxy / (sxx * syy).sqrt();
            println!("{model:?}: correlation between neighbouring samples at index {index}: {rho:+.4}");
            assert!(rho.abs() < 3.0 / (n as f64).sqrt(), "{model:?}: {rho}");
        }
    }
}

#[test]
fn smooth_model_and_invalid_roads() {
    let r = RandomRoad::new(RoadSpectrum::iso_class(RoadClass::A), InputModel::Smooth, 1);
    assert!(!r.is_random());
    let schedule = uniform_schedule(0.0, 10.0, 0.0, 0.01, 10, &[0.0, 4.2]);
    let (mut e, mut rate) = (vec![1.0; 22], vec![1.0; 22]);
    r.generate(&schedule, 0, &mut e, &mut rate).unwrap();
    assert!(e.iter().chain(&rate).all(|&x| x == 0.0));

    let mut bad = RandomRoad::new(RoadSpectrum::iso_class(RoadClass::A), InputModel::Spatial, 1);
    assert!(bad.is_random() && bad.description().contains("spatial"));
    bad.grid_step = 0.1;
    assert!(bad.validate().unwrap_err().to_string().contains("grid_step"));
    // A bad road is refused with its cause (it once filled NaN, reported as a non-finite
    // state at t = NaN in DOF `unknown`).
    let refused = bad.generate(&schedule, 0, &mut e, &mut rate).unwrap_err();
    assert!(refused.to_string().contains("grid_step"), "{refused}");
    assert!(bad.prepare(&schedule).err().unwrap().to_string().contains("grid_step"));
    bad.grid_step = 0.05;
    bad.model = InputModel::Nonstationary;
    bad.patch_length = Some(0.2);
    assert!(bad.validate().unwrap_err().to_string().contains("patch_length"));
    let names: Vec<&str> = [InputModel::Spatial, InputModel::Nonstationary, InputModel::Stationary, InputModel::Smooth]
        .map(InputModel::name)
        .to_vec();
    assert_eq!(names, ["spatial", "nonstationary", "stationary", "smooth"]);
    assert_eq!(InitialState::Zero.name(), "zero");
    assert_eq!(InitialState::default(), InitialState::Stationary);
}

fn to_matrix(values: &[f64], d: usize) -> DMatrix<f64> {
    DMatrix::from_row_slice(d, d, values)
}

#[test]
fn exact_discretization_matches_van_loan_matrix_exponential() {
    // Independent reference: Van Loan (1978): exp([[−A, BBᵀ], [0, Aᵀ]]·ds) = [[·, Φ⁻¹Q],
    // [0, Φᵀ]], computed with nalgebra's Padé matrix exponential. Checked for three
    // trailing wheels: l = 4.2 m, l = 2/Ω_c (α = Ω_c, the degenerate case of the closed
    // form) and α = 1.001·Ω_c (both sides of the series/direct switch at |α − Ω_c|·ds =
    // 1e-3), at small and large steps. Tolerance 1e-9 relative to σ²: the
    // reference itself loses a few digits.
    let spectrum = RoadSpectrum::iso_class(RoadClass::B);
    let omega = spectrum.filter_rate();
    let space =
        RoadStateSpace::new(omega, spectrum.filter_gain(), vec![4.2, 2.0 / omega, 2.0 / (1.001 * omega)]).unwrap();
    let d = space.dimension();
    let a = to_matrix(&space.drift(), d);
    let b = DMatrix::from_column_slice(d, 1, &space.noise_input());
    let sigma2 = spectrum.variance();
    for ds in [1e-4, 0.05, 0.7, 6.0, 40.0] {
        let mut block = DMatrix::zeros(2 * d, 2 * d);
        block.view_mut((0, 0), (d, d)).copy_from(&(-&a * ds));
        block.view_mut((0, d), (d, d)).copy_from(&(&b * b.transpose() * ds));
        block.view_mut((d, d), (d, d)).copy_from(&(a.transpose() * ds));
        let e = block.exp();
        let phi_ref = e.view((d, d), (d, d)).transpose();
        let q_ref = &phi_ref * e.view((0, d), (d, d));
        let (mut phi, mut q) = (vec![0.0; d * d], vec![0.0; d * d]);
        space.transition(ds, &mut phi, &mut q);
        let phi = to_matrix(&phi, d);
        let q = to_matrix(&q, d);
        assert!((&phi - &phi_ref).amax() < 1e-10, "ds = {ds}: Φ\n{phi}\n{phi_ref}");
        assert!((&q - &q_ref).amax() < 1e-9 * sigma2, "ds = {ds}: Q\n{q}\n{q_ref}");
    }
    // ds = 0: identity and no noise, exactly.
    let (mut phi, mut q) = (vec![0.0; d * d], vec![0.0; d * d]);
    space.transition(0.0, &mut phi, &mut q);
    assert_eq!(to_matrix(&phi, d), DMatrix::identity(d, d));
    assert!(q.iter().all(|&x| x == 0.0));
}

#[test]
fn stationary_covariance_solves_the_lyapunov_equation() {
    // A·P + P·Aᵀ + B·Bᵀ = 0 (residual < 1e-12·b²); every wheel input has variance σ²
    // (the Padé delay is all-pass); the 2×2 helpers agree with the general system.
    let spectrum = RoadSpectrum::iso_class(RoadClass::A);
    let (omega, b) = (spectrum.filter_rate(), spectrum.filter_gain());
    let space = RoadStateSpace::new(omega, b, vec![1.3, 4.2, 11.0]).unwrap();
    let d = space.dimension();
    let a = to_matrix(&space.drift(), d);
    let p = to_matrix(&space.stationary_covariance(), d);
    let bb = DMatrix::from_column_slice(d, 1, &space.noise_input());
    let residual = &a * &p + &p * a.transpose() + &bb * bb.transpose();
    assert!(residual.amax() < 1e-12 * b * b, "{residual}");
    for k in 1..d {
        let var = p[(k, k)] - 2.0 * p[(0, k)] + p[(0, 0)];
        assert!((var - spectrum.variance()).abs() < 1e-12 * spectrum.variance());
    }
    let p2 = pade_stationary_covariance(4.2, omega, b);
    let (phi2, q2) = pade_transition(4.2, omega, b, 0.3);
    let two = RoadStateSpace::new(omega, b, vec![4.2]).unwrap();
    let (mut phi, mut q) = ([0.0; 4], [0.0; 4]);
    two.transition(0.3, &mut phi, &mut q);
    assert_eq!([p2[0][0], p2[0][1], p2[1][0], p2[1][1]].to_vec(), two.stationary_covariance());
    assert_eq!([phi2[0][0], phi2[0][1], phi2[1][0], phi2[1][1]], phi);
    assert_eq!([q2[0][0], q2[0][1], q2[1][0], q2[1][1]], q);
    // Semigroup: Q(s1 + s2) = Φ(s2)·Q(s1)·Φ(s2)ᵀ + Q(s2).
    let (mut pa, mut qa, mut pb, mut qb, mut pc, mut qc) =
        (vec![0.0; 16], vec![0.0; 16], vec![0.0; 16], vec![0.0; 16], vec![0.0; 16], vec![0.0; 16]);
    space.transition(0.4, &mut pa, &mut qa);
    space.transition(1.1, &mut pb, &mut qb);
    space.transition(1.5, &mut pc, &mut qc);
    let (pa, qa, pb, qb, pc, qc) = (
        to_matrix(&pa, d),
        to_matrix(&qa, d),
        to_matrix(&pb, d),
        to_matrix(&qb, d),
        to_matrix(&pc, d),
        to_matrix(&qc, d),
    );
    assert!((&pb * &pa - &pc).amax() < 1e-13);
    assert!((&pb * &qa * pb.transpose() + &qb - &qc).amax() < 1e-13 * spectrum.variance());
}

#[test]
fn block_fill_equals_one_sample_fill_bit_for_bit() {
    // The Monte Carlo engine fills a block of samples at once (`fill_block`, lanes of a
    // structure-of-arrays block); it must give exactly the values of the one-sample
    // `fill` and of `generate`. Cases: every random model, both trailing-wheel models,
    // both initial states, an accelerating schedule, and five trailing offsets (state
    // dimension 6, beyond the specialized 1–4). Exact: the same arithmetic in the same
    // order per sample.
    let offsets = [0.0, 1.3, 4.2, 5.5, 7.0, 9.1];
    let schedule = uniform_schedule(0.0, 8.0, 1.5, 0.01, 120, &offsets);
    let (first, count, stride) = (3u64, 5usize, 8usize);
    for model in [InputModel::Spatial, InputModel::Nonstationary, InputModel::Stationary] {
        for trailing in [TrailingWheels::Pade, TrailingWheels::Exact] {
            for initial in [InitialState::Stationary, InitialState::Zero] {
                for wheels in [2usize, offsets.len()] {
                    let schedule = WheelSchedule { wheel_offsets: offsets[..wheels].to_vec(), ..schedule.clone() };
                    let size = schedule.point_count() * wheels;
                    let r = RandomRoad { trailing, ..road("C", Convention::Iso, model, initial, 109) };
                    let prepared = r.prepare(&schedule).unwrap();
                    let (mut block_e, mut block_r) = (vec![0.0; size * stride], vec![0.0; size * stride]);
                    prepared.fill_block(first, count, &mut block_e, &mut block_r, stride).unwrap();
                    for lane in 0..count {
                        let (mut e, mut rt) = (vec![0.0; size], vec![0.0; size]);
                        prepared.fill(first + lane as u64, &mut e, &mut rt).unwrap();
                        let (mut ge, mut gr) = (vec![0.0; size], vec![0.0; size]);
                        r.generate(&schedule, first + lane as u64, &mut ge, &mut gr).unwrap();
                        for k in 0..size {
                            let label =
                                format!("{model:?} {trailing:?} {initial:?} {wheels} wheels, lane {lane}, value {k}");
                            assert_eq!(block_e[k * stride + lane].to_bits(), e[k].to_bits(), "{label}: elevation");
                            assert_eq!(block_r[k * stride + lane].to_bits(), rt[k].to_bits(), "{label}: rate");
                            assert_eq!(e[k].to_bits(), ge[k].to_bits(), "{label}: fill vs generate");
                        }
                    }
                }
            }
        }
    }
}

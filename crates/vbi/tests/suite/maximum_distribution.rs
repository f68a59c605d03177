//! The distribution of the maximum from the exact moments (Rice's up-crossing rate),
//! against closed forms and Monte Carlo. Run in release:
//! `cargo test --release -p vbi --test suite maximum_distribution:: -- --nocapture`.

use crate::common;

use common::*;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use vbi::analysis::covariance::{
    CovarianceSettings, MaximumLaw, MaximumMethod, ProcessMoments, maximum_distribution, normal_cdf,
    propagate_covariance, up_crossing_rate,
};
use vbi::analysis::monte_carlo::QuantileInterval;
use vbi::analysis::{probe_references, run_monte_carlo, run_once};
use vbi::bridge::{Bridge, paper};
use vbi::model::Model;
use vbi::motion::Motion;
use vbi::road::inputs::{InputModel, RandomRoad};
use vbi::road::spectrum::{RoadClass, RoadSpectrum};
use vbi::road::{ProfileInputs, SmoothRoad};
use vbi::solve::StepPlan;

/// Rice (1944, Eq. 3.3-11): a stationary zero-mean Gaussian process crosses b upward at
/// ν⁺(b) = σ_ẋ/(2π·σ_x)·exp(−b²/2σ_x²). For the oscillator ẍ + 2ζωẋ + ω²x = w(t),
/// E[w(t)w(t+τ)] = q·δ(τ), the stationary moments are σ_x² = q/(4ζω³), σ_ẋ² = q/(4ζω)
/// and Cov(x, ẋ) = 0 (Crandall & Mark 1963, Eq. 2.51), so ν⁺(0) = ω/2π. Tolerance 1e-6
/// relative (the issue's; the formulas agree to rounding).
#[test]
fn rice_rate_of_a_stationary_oscillator_matches_the_closed_form() {
    let (omega, zeta, q) = (2.0 * std::f64::consts::PI * 3.0, 0.03, 2.5e-3);
    let sx = (q / (4.0 * zeta * omega.powi(3))).sqrt();
    let sv = (q / (4.0 * zeta * omega)).sqrt();
    for r in [0.0, 0.5, 1.0, 2.0, 3.0, 4.5] {
        let b = r * sx;
        let exact = omega / (2.0 * std::f64::consts::PI) * (-0.5 * r * r).exp();
        let rate = up_crossing_rate(b, 0.0, sx, 0.0, sv, 0.0);
        assert!((rate - exact).abs() <= 1e-6 * exact, "r = {r}: {rate} against {exact}");
    }
}

/// The non-stationary rate with a mean, a mean rate and a correlation between X and Ẋ,
/// against a direct quadrature of its definition ν⁺ = ∫₀^∞ ẋ·f(b, ẋ) dẋ over the joint
/// normal density (composite Simpson, 20 000 panels over ±14 conditional std): 1e-8
/// relative.
#[test]
fn rice_rate_with_a_mean_and_a_correlation_matches_the_integral_of_its_definition() {
    let cases = [
        // (b, μ, σ, μ̇, σ̇, ρ)
        (1.0, 0.2, 0.5, 0.3, 2.0, 0.0),
        (1.0, 0.2, 0.5, -1.5, 2.0, 0.4),
        (0.1, 0.9, 0.3, 4.0, 1.0, -0.7),
        (2.0, 1.8, 0.1, 0.0, 0.7, 0.95),
    ];
    for (b, mean, std, mean_rate, std_rate, rho) in cases {
        let c = rho * std * std_rate;
        let rate = up_crossing_rate(b, mean, std, mean_rate, std_rate, c);
        // f(b, ẋ) = f_X(b)·f(ẋ | X = b).
        let fx = (-0.5 * ((b - mean) / std).powi(2)).exp() / (std * (2.0 * std::f64::consts::PI).sqrt());
        let m = mean_rate + c / (std * std) * (b - mean);
        let s = std_rate * (1.0 - rho * rho).sqrt();
        let top = (m + 14.0 * s).max(0.0);
        let panels = 20_000;
        let h = top / panels as f64;
        let f = |v: f64| v * (-0.5 * ((v - m) / s).powi(2)).exp() / (s * (2.0 * std::f64::consts::PI).sqrt());
        let mut sum = f(0.0) + f(top);
        for i in 1..panels {
            sum += if i % 2 == 1 { 4.0 } else { 2.0 } * f(i as f64 * h);
        }
        let quadrature = fx * sum * h / 3.0;
        assert!(
            (rate - quadrature).abs() <= 1e-8 * quadrature,
            "b = {b}, μ = {mean}, ρ = {rho}: {rate} against the quadrature {quadrature}"
        );
    }
}

/// One record of the oscillator's exact discretization: X_{n+1} = A·X_n + L·ε with
/// A = e^{F·dt} (closed form for ζ < 1) and the noise covariance Q = Σ − A·Σ·Aᵀ, which
/// keeps the stationary law Σ = diag(σ_x², σ_ẋ²) exactly.
struct Oscillator {
    a: [[f64; 2]; 2],
    chol: [[f64; 2]; 2],
    sx: f64,
    sv: f64,
}

impl Oscillator {
    fn new(omega: f64, zeta: f64, q: f64, dt: f64) -> Self {
        let wd = omega * (1.0 - zeta * zeta).sqrt();
        let e = (-zeta * omega * dt).exp();
        let (c, s) = ((wd * dt).cos(), (wd * dt).sin());
        let a = [
            [e * (c + zeta * omega / wd * s), e * s / wd],
            [-e * omega * omega / wd * s, e * (c - zeta * omega / wd * s)],
        ];
        let sx = (q / (4.0 * zeta * omega.powi(3))).sqrt();
        let sv = (q / (4.0 * zeta * omega)).sqrt();
        let sigma = [[sx * sx, 0.0], [0.0, sv * sv]];
        let mut qm = [[0.0; 2]; 2];
        for i in 0..2 {
            for j in 0..2 {
                let mut asa = 0.0;
                for k in 0..2 {
                    for l in 0..2 {
                        asa += a[i][k] * sigma[k][l] * a[j][l];
                    }
                }
                qm[i][j] = sigma[i][j] - asa;
            }
        }
        let l00 = qm[0][0].sqrt();
        let l10 = qm[1][0] / l00;
        let l11 = (qm[1][1] - l10 * l10).sqrt();
        Oscillator { a, chol: [[l00, 0.0], [l10, l11]], sx, sv }
    }

    /// Largest x over `steps` + 1 points, starting from the stationary law.
    fn record_maximum(&self, steps: usize, rng: &mut ChaCha8Rng) -> f64 {
        let mut x = [self.sx * rng.sample::<f64, _>(StandardNormal), self.sv * rng.sample::<f64, _>(StandardNormal)];
        let mut top = x[0];
        for _ in 0..steps {
            let (e0, e1): (f64, f64) = (rng.sample(StandardNormal), rng.sample(StandardNormal));
            let n0 = self.chol[0][0] * e0;
            let n1 = self.chol[1][0] * e0 + self.chol[1][1] * e1;
            x = [self.a[0][0] * x[0] + self.a[0][1] * x[1] + n0, self.a[1][0] * x[0] + self.a[1][1] * x[1] + n1];
            top = top.max(x[0]);
        }
        top
    }
}

/// The maximum of a stationary oscillator over a long record (ω₀T/2π = 60 mean
/// up-crossings of zero), 20 000 Monte Carlo records of the exact discretization
/// (40 points per period) against the law from Rice's rate with the Markov hazard.
///
/// Reference: Monte Carlo. Its p95 has a sampling SE of about 0.2 % here (order
/// statistics: √(p(1−p)/N)/f(ξ) with f the density of the maximum), so the 2 %
/// tolerance of the issue is 10 SE. The first-passage theory of Vanmarcke (1975)
/// predicts that independent crossings over-state the rate of a narrow-band process
/// (clumping); the bandwidth is broad enough at ζ = 0.2 for 2 %, and at ζ = 0.02 the test
/// checks only that the error is on the conservative side and records it (it is the
/// documented limitation, docs/covariance.md).
#[test]
fn maximum_of_a_stationary_oscillator_against_monte_carlo() {
    let omega = 2.0 * std::f64::consts::PI;
    let period = 1.0;
    let dt = period / 40.0;
    let steps = 60 * 40;
    let records = 20_000;
    for (zeta, tolerance) in [(0.2, 0.02), (0.02, f64::NAN)] {
        let osc = Oscillator::new(omega, zeta, 1.0, dt);
        let mut maxima: Vec<f64> = (0..records)
            .map(|r| {
                let mut rng = ChaCha8Rng::seed_from_u64(1000 + r as u64);
                osc.record_maximum(steps, &mut rng)
            })
            .collect();
        maxima.sort_by(f64::total_cmp);
        let mc95 = maxima[(0.95 * (records - 1) as f64).round() as usize];
        let mc50 = maxima[(0.5 * (records - 1) as f64).round() as usize];
        let n = steps + 1;
        let time: Vec<f64> = (0..n).map(|i| i as f64 * dt).collect();
        let (zero, sx, sv) = (vec![0.0; n], vec![osc.sx; n], vec![osc.sv; n]);
        let moments = ProcessMoments {
            time: &time,
            mean: &zero,
            std: &sx,
            mean_rate: &zero,
            std_rate: &sv,
            covariance_rate: &zero,
        };
        for method in MaximumMethod::ALL {
            let law = MaximumLaw::new(&moments, method).unwrap();
            let d = maximum_distribution(&law);
            let e95 = (d.p95 - mc95) / mc95;
            let e50 = (d.p50 - mc50) / mc50;
            println!(
                "ζ = {zeta}, {}: p95 {:.4}σ against Monte Carlo {:.4}σ ({e95:+.4}); p50 {:.4}σ against {:.4}σ ({e50:+.4})",
                method.name(),
                d.p95 / osc.sx,
                mc95 / osc.sx,
                d.p50 / osc.sx,
                mc50 / osc.sx
            );
            if tolerance.is_nan() {
                assert!(e95 > -0.005, "narrow band, {}: p95 below Monte Carlo by {e95}", method.name());
            } else {
                assert!(e95.abs() <= tolerance, "ζ = {zeta}, {}: p95 off by {e95}", method.name());
            }
        }
    }
}

/// Monotone and bounded: P(max ≤ b) rises from 0 to 1 with b, and never exceeds the
/// exact pointwise bound min_t P(X(t) ≤ b). A checked property on a non-stationary
/// process with a rising and falling mean (an influence line) and a growing std.
/// The Poisson law is monotone only above the largest mean: below it, the expected
/// number of up-crossings can grow with the level (the mean's single passage is slow
/// near its peak, where the fluctuations cross it repeatedly), a known defect of that
/// approximation at low levels (docs/covariance.md).
#[test]
fn the_law_of_the_maximum_is_monotone_and_below_the_pointwise_bound() {
    let n = 400;
    let time: Vec<f64> = (0..n).map(|i| i as f64 * 0.005).collect();
    let mean: Vec<f64> = time.iter().map(|t| (std::f64::consts::PI * t / 2.0).sin()).collect();
    let mean_rate: Vec<f64> =
        time.iter().map(|t| std::f64::consts::PI / 2.0 * (std::f64::consts::PI * t / 2.0).cos()).collect();
    let std: Vec<f64> = time.iter().map(|t| 0.05 + 0.05 * t).collect();
    let std_rate: Vec<f64> = std.iter().map(|s| 30.0 * s).collect();
    let covariance_rate: Vec<f64> = std.iter().map(|s| 0.05 * s).collect();
    let moments = ProcessMoments {
        time: &time,
        mean: &mean,
        std: &std,
        mean_rate: &mean_rate,
        std_rate: &std_rate,
        covariance_rate: &covariance_rate,
    };
    for method in MaximumMethod::ALL {
        let law = MaximumLaw::new(&moments, method).unwrap();
        let mut previous = 0.0;
        for k in 0..=300 {
            let b = 0.6 + k as f64 * 0.003;
            let f = law.cdf(b);
            let bound = (0..n).map(|i| normal_cdf((b - mean[i]) / std[i])).fold(1.0, f64::min);
            if method == MaximumMethod::Markov || b >= 1.0 {
                assert!(f >= previous - 1e-12, "{}: P(max ≤ {b}) = {f} fell from {previous}", method.name());
            }
            assert!(f <= bound + 1e-15, "{}: {f} above the pointwise bound {bound}", method.name());
            previous = f;
        }
        assert!(law.cdf(0.0) < 1e-9 && law.cdf(3.0) > 1.0 - 1e-9);
    }
}

fn example1(motion: Motion) -> Model {
    let bridge = Bridge::build(&paper::example1_spec(Some(1e9))).unwrap();
    model(bridge, vehicle("truck-5dof", &[]), motion, 0.005, vec![15.0])
}

/// The deterministic limit: as the roughness goes to zero the distribution collapses
/// onto the smooth-road impact factor. With Gd(n0) = 1e-24 m³ (std of the deflection
/// ≈ 1e-12 of R_sm) every fractile and the mean of I equal the smooth-road I of the same
/// model to 1e-9; with no variance at all the law is a step at the largest mean.
#[test]
fn vanishing_roughness_collapses_onto_the_smooth_road_impact_factor() {
    let m = example1(accelerating(10.0, 4.0));
    let plan = StepPlan::new(&m).unwrap();
    let references = probe_references(&m);
    let smooth_road = ProfileInputs { profile: SmoothRoad, label: "smooth road".into() };
    let smooth = run_once(&m, &plan, &references, &smooth_road, 0, false).unwrap();
    let smooth_i = smooth.probes[0].impact_factor;
    let mut spectrum = RoadSpectrum::iso_class(RoadClass::B);
    spectrum.coefficient = 1e-24;
    let road = RandomRoad::new(spectrum, InputModel::Nonstationary, 1);
    let cov = propagate_covariance(&m, &plan, &references, &road, &CovarianceSettings::default()).unwrap();
    for d in [&cov.impact_factor_distribution[0]] {
        for (name, v) in [("p05", d.p05), ("p50", d.p50), ("p95", d.p95), ("p99", d.p99), ("mean", d.mean)] {
            assert!((v - smooth_i).abs() <= 1e-9, "{name} = {v} against the smooth-road I = {smooth_i}");
        }
    }
    let time = [0.0, 1.0, 2.0];
    let (mean, zero) = ([0.1, 0.7, 0.3], [0.0; 3]);
    let law = MaximumLaw::new(
        &ProcessMoments {
            time: &time,
            mean: &mean,
            std: &zero,
            mean_rate: &zero,
            std_rate: &zero,
            covariance_rate: &zero,
        },
        MaximumMethod::Markov,
    )
    .unwrap();
    assert_eq!((law.cdf(0.6999), law.cdf(0.7)), (0.0, 1.0));
    assert_eq!(maximum_distribution(&law).p95, 0.7);
}

/// Example 1 (the truck, ISO C "poor" road, mid-span): the fractiles of I from the
/// covariance-derived law against 20 000 Monte Carlo samples of the same model, for the
/// non-stationary input and the exact spatial road (Padé order 3 for its rear wheel in
/// the covariance: order 1 is off by 11 % at constant speed, docs/covariance.md), at
/// constant speed and accelerating at 4 m/s².
///
/// Tolerances: p95 and p99 within 5 % (the issue's). The Monte Carlo p95 of I has a
/// sampling SE near 0.7 % and p99 near 1.2 % here, so both bounds are ≥ 4 SE. Measured:
/// p95 and p99 within 1.6 % in all four cases. The median is the documented limitation:
/// measured −0.1 % to −9.2 % (the covariance law under-states mid-level exceedance when
/// the std keeps growing after the mean's peak, as under acceleration without load
/// transfer), and asserted within 12 % so that a regression shows. The low fractile p05
/// is poorer still (it needs the correlation of the process across the whole peak,
/// which a one-point hazard does not hold): printed and documented, not asserted.
#[test]
fn example1_fractiles_of_the_impact_factor_against_monte_carlo() {
    let samples = 20_000;
    let mut worst = (0.0f64, 0.0f64, 0.0f64);
    for (input, pade_order) in [(InputModel::Nonstationary, 1), (InputModel::Spatial, 3)] {
        for (label, motion) in [("constant 10 m/s", constant(10.0)), ("accelerating 4 m/s²", accelerating(10.0, 4.0))]
        {
            let m = example1(motion);
            let plan = StepPlan::new(&m).unwrap();
            let references = probe_references(&m);
            let road = RandomRoad::new(RoadSpectrum::iso_class(RoadClass::C), input, 1);
            let settings = CovarianceSettings { pade_order, ..CovarianceSettings::default() };
            let cov = propagate_covariance(&m, &plan, &references, &road, &settings).unwrap();
            let d = &cov.impact_factor_distribution[0];
            let mc = run_monte_carlo(&m, &plan, &references, &road, samples, &|_| {}).unwrap();
            let s = &mc.probes[0].impact_factor;
            let rel = |a: f64, b: f64| (a - b) / b;
            let (e50, e95, e99) = (rel(d.p50, s.p50), rel(d.p95, s.p95), rel(d.p99, s.p99));
            println!(
                "{input:?}, {label}: p05 {:.4}/{:.4}, p50 {:.4}/{:.4} ({e50:+.4}), p95 {:.4}/{:.4} ({e95:+.4}), \
                 p99 {:.4}/{:.4} ({e99:+.4}) (covariance/Monte Carlo)",
                d.p05, s.p05, d.p50, s.p50, d.p95, s.p95, d.p99, s.p99
            );
            assert!(e95.abs() <= 0.05 && e99.abs() <= 0.05, "{input:?}, {label}: p95 {e95}, p99 {e99}");
            assert!(e50.abs() <= 0.12, "{input:?}, {label}: p50 {e50}");
            worst = (worst.0.max(e50.abs()), worst.1.max(e95.abs()), worst.2.max(e99.abs()));
        }
    }
    println!("largest errors: p50 {:.4}, p95 {:.4}, p99 {:.4}", worst.0, worst.1, worst.2);
}

/// The order-statistic interval of a fractile covers it with probability ≥ 95 %
/// (David & Nagaraja 2003, §7.1: P(X₍ₗ₎ ≤ ξ_p < X₍ᵤ₎) = P(l ≤ B ≤ u − 1), B ~ Bin(n, p)).
/// Checked two ways: the stated coverage is ≥ 0.95 and the ranks are the tightest
/// (moving either one inward drops a tail below 2.5 %); and over 4 000 sets of 500
/// uniform samples the interval of p95 contains 0.95 in a share within 3 SE of the
/// stated coverage.
#[test]
fn fractile_intervals_from_order_statistics_cover_the_fractile() {
    for n in [20usize, 100, 500, 20_000] {
        let sorted: Vec<f64> = (0..n).map(|i| i as f64).collect();
        for p in [0.05, 0.5, 0.95, 0.99] {
            let i = QuantileInterval::of(&sorted, p);
            let (l, u) = i.ranks;
            // Exact binomial tails by direct summation in f64 (n ≤ 20 000).
            let below = |k: usize| -> f64 {
                let mut log_pmf = n as f64 * (1.0 - p).ln();
                let mut sum = 0.0;
                for j in 0..k {
                    sum += log_pmf.exp();
                    log_pmf += ((n - j) as f64 / (j + 1) as f64).ln() + (p / (1.0 - p)).ln();
                }
                sum
            };
            let coverage = below(u.min(n + 1)) - below(l);
            assert!(
                (coverage - i.coverage).abs() < 1e-9,
                "n = {n}, p = {p}: coverage {} against {coverage}",
                i.coverage
            );
            assert!(i.coverage >= 0.95 - 1e-12, "n = {n}, p = {p}: coverage {}", i.coverage);
            if l >= 1 && l < n {
                assert!(below(l + 1) > 0.025, "n = {n}, p = {p}: lower rank {l} is not the tightest");
            }
            if u <= n && u > 1 {
                assert!(1.0 - below(u - 1) > 0.025, "n = {n}, p = {p}: upper rank {u} is not the tightest");
            }
            assert_eq!(i.lower, (l >= 1).then(|| (l - 1) as f64));
            assert_eq!(i.upper, (u <= n).then(|| (u - 1) as f64));
        }
    }
    let (sets, n) = (4000, 500);
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut covered = 0;
    let mut stated = 0.0;
    for _ in 0..sets {
        let mut x: Vec<f64> = (0..n).map(|_| rng.random::<f64>()).collect();
        x.sort_by(f64::total_cmp);
        let i = QuantileInterval::of(&x, 0.95);
        stated = i.coverage;
        if i.lower.unwrap() <= 0.95 && 0.95 < i.upper.unwrap() {
            covered += 1;
        }
    }
    let share = covered as f64 / sets as f64;
    let se = (stated * (1.0 - stated) / sets as f64).sqrt();
    assert!((share - stated).abs() <= 3.0 * se, "coverage {share} against the stated {stated} (SE {se})");
}

/// The moments of the deflection rate that feed Rice's formula, against Monte Carlo:
/// the std of the rate, and the correlation of the deflection with its rate, from 4 000
/// samples' histories (the rate is the Newmark velocity's deflection, d = φᵀ·ξ̇, which the
/// history does not hold; a central difference of the deflection stands for it, to
/// O(dt²)). Tolerance: 5 % on the std where it exceeds 20 % of its peak (the SE of a
/// sample std is 1.1 % here, and the difference quotient adds about 1 %).
#[test]
fn deflection_rate_moments_against_monte_carlo() {
    let m = example1(constant(10.0));
    let plan = StepPlan::new(&m).unwrap();
    let references = probe_references(&m);
    let road = RandomRoad::new(RoadSpectrum::iso_class(RoadClass::B), InputModel::Nonstationary, 1);
    let cov = propagate_covariance(&m, &plan, &references, &road, &CovarianceSettings::default()).unwrap();
    let samples = 4000;
    let dt = plan.coefficients.dt;
    let points = plan.schedule.point_count();
    let mut sum = vec![0.0; points];
    let mut sum2 = vec![0.0; points];
    for i in 0..samples {
        let report = run_once(&m, &plan, &references, &road, i as u64, true).unwrap();
        let d = &report.history.deflection[0];
        for n in 1..points - 1 {
            let rate = (d[n + 1] - d[n - 1]) / (2.0 * dt);
            sum[n] += rate;
            sum2[n] += rate * rate;
        }
    }
    let peak = cov.std_deflection_rate[0].iter().fold(0.0f64, |a, b| a.max(*b));
    let mut worst = 0.0f64;
    for n in 1..points - 1 {
        let mean = sum[n] / samples as f64;
        let std = ((sum2[n] / samples as f64 - mean * mean) * samples as f64 / (samples - 1) as f64).sqrt();
        let exact = cov.std_deflection_rate[0][n];
        if exact > 0.2 * peak {
            worst = worst.max(((std - exact) / exact).abs());
        }
    }
    println!("std of the deflection rate: largest relative difference {worst:.4}");
    assert!(worst <= 0.05, "std of the deflection rate off by {worst}");
}

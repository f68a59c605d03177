//! Spatial road profiles: PSD and variance of the generators, tyre patch, gridded and
//! measured profiles (model notes §6).

use crate::road_common;

use std::f64::consts::PI;

use road_common::mean_and_se;
use vbi::road::RoadProfile;
use vbi::road::inputs::InitialState;
use vbi::road::profile::{GriddedProfile, MeasuredProfile, harmonic_profile, moving_average, ou_profile};
use vbi::road::sample_rng;
use vbi::road::spectral::welch_psd;
use vbi::road::spectrum::{Convention, RoadClass, RoadSpectrum, SpectrumShape};

const STEP: f64 = 0.05;
/// Octave bands from 0.02 to 2 cycles/m (the last one is shortened to end at 2).
const BANDS: [f64; 8] = [0.02, 0.04, 0.08, 0.16, 0.32, 0.64, 1.28, 2.0];
/// Welch segment: 16384 points = 819 m, bin width 1.2e-3 cycles/m (16 bins in the
/// lowest band, so the window's smoothing of the n^−2 slope stays below 1 %).
const SEGMENT: usize = 16384;
/// Independent profiles per PSD check, each of 2^17 points (6.5 km, 15 segments).
const REPLICATES: u64 = 16;
const POINTS: usize = 1 << 17;

fn sinc(x: f64) -> f64 {
    if x == 0.0 { 1.0 } else { x.sin() / x }
}

/// For each band: the mean over replicates of (band-mean Welch PSD / band-mean target),
/// and its standard error from the replicate spread.
fn band_ratios(make: impl Fn(u64) -> Vec<f64>, target: impl Fn(f64) -> f64) -> Vec<(f64, f64, f64, f64)> {
    let mut per_band: Vec<Vec<f64>> = vec![Vec::new(); BANDS.len() - 1];
    for r in 0..REPLICATES {
        let profile = make(r);
        let est = welch_psd(&profile, STEP, SEGMENT).unwrap();
        for (b, ratios) in per_band.iter_mut().enumerate() {
            let (lo, hi) = (BANDS[b], BANDS[b + 1]);
            let (mut got, mut want, mut count) = (0.0, 0.0, 0);
            for (f, d) in est.frequency.iter().zip(&est.density) {
                if *f >= lo && *f < hi {
                    got += d;
                    want += target(*f);
                    count += 1;
                }
            }
            assert!(count >= 16, "band {lo}–{hi} has {count} bins");
            ratios.push(got / want);
        }
    }
    per_band
        .iter()
        .enumerate()
        .map(|(b, ratios)| {
            let (mean, se) = mean_and_se(ratios);
            (BANDS[b], BANDS[b + 1], mean, se)
        })
        .collect()
}

/// ±10 % on every band. With 16 replicates the measured SE of a band ratio is
/// 0.3–2.6 % (printed), so 10 % is 4–30 SE: the check fails on a real bias (a factor 2
/// or 2π in the gain, a wrong bin weight), not on noise. The OU grid samples alias the
/// n^−2 tail by about +3 % at 2 cycles/m (Σ_{k≠0} n²/(n + 20k)²), included in the
/// budget.
fn check_bands(label: &str, bands: &[(f64, f64, f64, f64)]) {
    for &(lo, hi, ratio, se) in bands {
        println!(
            "{label}: band {lo:.2}–{hi:.2} cycles/m: PSD ratio {ratio:.4} ± {se:.4} (error {:+.2} %)",
            (ratio - 1.0) * 100.0
        );
        assert!((ratio - 1.0).abs() < 0.10, "{label}: band {lo}–{hi}: ratio {ratio} (SE {se})");
    }
}

#[test]
fn ou_profile_psd_matches_target_for_classes_a_and_d() {
    // Different seeds per class, so the two classes are independent evidence.
    for (seed, class) in [(11, "A"), (111, "D")] {
        let s = crate::common::spectrum_of(class);
        let bands = band_ratios(
            |r| {
                let mut rng = sample_rng(seed, r);
                let length = (POINTS - 1) as f64 * STEP;
                let p = ou_profile(&s, 0.0, length, STEP, InitialState::Stationary, &mut rng).unwrap();
                assert_eq!(p.elevation.len(), POINTS);
                p.elevation
            },
            |n| s.psd(n),
        );
        check_bands(&format!("OU class {class}"), &bands);
    }
}

#[test]
fn harmonic_profile_psd_matches_target_for_classes_a_and_d() {
    for (seed, class) in [(12, "A"), (112, "D")] {
        for shape in [SpectrumShape::default_power_law(), SpectrumShape::default()] {
            let s = RoadSpectrum { shape, ..crate::common::spectrum_of(class) };
            let bands = band_ratios(
                |r| {
                    let mut rng = sample_rng(seed, r);
                    let length = (POINTS - 1) as f64 * STEP;
                    harmonic_profile(&s, 0.0, length, STEP, &mut rng).unwrap().elevation
                },
                |n| s.psd(n),
            );
            check_bands(&format!("harmonic class {class} {shape:?}"), &bands);
        }
    }
}

/// Mean over replicates of the mean square of each profile (the mean is known to be 0,
/// so this is unbiased for σ²; subtracting each profile's sample mean would bias it by
/// −Var(mean) ≈ −2σ²/(Ω_c·L), −1.4 % for 2 km). Replicates are independent, so the SE
/// comes from their spread and needs no correlation-length correction.
fn replicate_variance(count: u64, make: impl Fn(u64) -> Vec<f64>) -> (f64, f64) {
    let values: Vec<f64> = (0..count)
        .map(|r| {
            let p = make(r);
            p.iter().map(|q| q * q).sum::<f64>() / p.len() as f64
        })
        .collect();
    mean_and_se(&values)
}

#[test]
fn ou_profile_variance_matches_closed_form_within_three_se() {
    // σ² = π·n0²·Gd/(2·n_c) (model notes §6). 200 independent 2 km profiles with a
    // stationary start (each ≈ 140 correlation lengths 1/Ω_c = 14.5 m): measured SE ≈
    // 0.8 % of σ²; tolerance 3 SE.
    for (seed, class, convention) in
        [(21, "A", Convention::Iso), (121, "D", Convention::Iso), (221, "C", Convention::Paper)]
    {
        let s = crate::common::spectrum_of(class).with_convention(convention);
        let (mean, se) = replicate_variance(200, |r| {
            let mut rng = sample_rng(seed, r);
            ou_profile(&s, 0.0, 2000.0, STEP, InitialState::Stationary, &mut rng).unwrap().elevation
        });
        let target = match convention {
            Convention::Iso => PI * 0.01 * s.coefficient / (2.0 * 0.011),
            // Model notes §6: n0²·Gd/(2Ω_c) with n0 = 1/(2π).
            Convention::Paper => s.coefficient / (4.0 * PI * PI) / (2.0 * 2.0 * PI * 0.011),
        };
        let z = (mean - target) / se;
        println!(
            "OU variance class {class} {convention:?}: {mean:.4e} vs {target:.4e} (z = {z:+.2}, SE {:.2} %)",
            se / target * 100.0
        );
        assert!(z.abs() < 3.0, "class {class}: z = {z}");
    }
}

#[test]
fn harmonic_profile_variance_matches_closed_form_within_three_se() {
    // Power law: σ² = ∫ Gd (n/n0)^−2 dn over [0.011, 2.83] = Gd·n0²·(1/n_min − 1/n_max);
    // shaped: π·n0²·Gd/(2·n_c). 200 replicates over one full period (the mean square
    // over a period is Σ (a_k² + b_k²)/2); SE ≈ 3–5 % (few low-frequency bins carry most
    // of the variance); tolerance 3 SE.
    for shape in [SpectrumShape::default_power_law(), SpectrumShape::default()] {
        let s = RoadSpectrum { shape, ..RoadSpectrum::iso_class(RoadClass::B) };
        let target = match shape {
            SpectrumShape::PowerLaw { n_min, n_max, .. } => s.coefficient * 0.01 * (1.0 / n_min - 1.0 / n_max),
            SpectrumShape::Shaped { cutoff } => PI * 0.01 * s.coefficient / (2.0 * cutoff),
        };
        let (mean, se) = replicate_variance(200, |r| {
            let mut rng = sample_rng(22, r);
            let period = 16384.0 * STEP;
            harmonic_profile(&s, 0.0, period - STEP, STEP, &mut rng).unwrap().elevation
        });
        let z = (mean - target) / se;
        println!(
            "harmonic variance {shape:?}: {mean:.4e} vs {target:.4e} (z = {z:+.2}, SE {:.2} %)",
            se / target * 100.0
        );
        assert!(z.abs() < 3.0, "{shape:?}: z = {z}");
    }
}

#[test]
fn paper_convention_profile_is_the_iso_profile_scaled_by_sqrt_0_128() {
    // Same seed, same normals: the paper convention changes only the gain, so the
    // variance ratio of the two profiles is κ = 12.5/π⁴ = 0.12833 exactly (model notes
    // §6: "about 0.128×"); tolerance 1e-10 (rounding).
    let iso = RoadSpectrum::iso_class(RoadClass::B);
    let paper = iso.with_convention(Convention::Paper);
    let generate = |s: &RoadSpectrum| {
        let mut rng = sample_rng(5, 0);
        ou_profile(s, 0.0, 5000.0, STEP, InitialState::Stationary, &mut rng).unwrap().elevation
    };
    let (a, b) = (generate(&iso), generate(&paper));
    let ms = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>();
    let ratio = ms(&b) / ms(&a);
    println!("paper/iso variance ratio {ratio:.6}");
    assert!((ratio - 12.5 / PI.powi(4)).abs() < 1e-10 && (ratio - 0.128).abs() < 0.001);
}

#[test]
fn tyre_patch_filters_the_psd_by_sinc_squared() {
    // Moving average over a = 0.3 m: the PSD of the averaged grid values is the OU grid
    // PSD times sinc²(π·n·a) (the box filter) times sinc⁴(π·n·Δx) (the average is of
    // the linear interpolant). At 2 cycles/m the box factor is 0.25, so a wrong patch
    // length or a missing factor 1/a is far outside ±10 %; sample as in the PSD test.
    let s = RoadSpectrum::iso_class(RoadClass::C);
    let a = 0.3;
    let bands = band_ratios(
        |r| {
            let mut rng = sample_rng(31, r);
            let p = ou_profile(&s, 0.0, (POINTS - 1) as f64 * STEP, STEP, InitialState::Stationary, &mut rng).unwrap();
            moving_average(&p, a).elevation
        },
        |n| s.psd(n) * sinc(PI * n * a).powi(2) * sinc(PI * n * STEP).powi(4),
    );
    check_bands("tyre patch 0.3 m", &bands);
    // No patch: unchanged.
    let p = GriddedProfile { start: 0.0, step: 0.1, elevation: vec![1.0, 2.0, 0.0] };
    assert_eq!(moving_average(&p, 0.0), p);
}

#[test]
fn moving_average_is_exact_on_a_linear_profile() {
    // The mean of a linear function over a centred window is its value at the centre;
    // away from the clamped ends the result equals the input to rounding (1e-12).
    let p = GriddedProfile { start: -1.0, step: 0.05, elevation: (0..200).map(|k| 0.01 * k as f64 - 0.3).collect() };
    let m = moving_average(&p, 0.27);
    for k in 10..190 {
        assert!((m.elevation[k] - p.elevation[k]).abs() < 1e-12, "k = {k}");
    }
}

#[test]
fn gridded_profile_interpolates_linearly_and_clamps_outside() {
    let p = GriddedProfile { start: 2.0, step: 0.5, elevation: vec![0.0, 1.0, -1.0, 3.0] };
    assert_eq!(p.end(), 3.5);
    assert_eq!(p.elevation(2.0), 0.0);
    assert_eq!(p.elevation(2.25), 0.5);
    assert_eq!(p.elevation(2.75), 0.0);
    assert_eq!(p.elevation(3.5), 3.0);
    assert_eq!(p.elevation(1.0), 0.0);
    assert_eq!(p.elevation(10.0), 3.0);
    assert_eq!(p.slope(2.1), 2.0);
    assert_eq!(p.slope(2.9), -4.0);
    assert_eq!(p.slope(3.4), 8.0);
    assert_eq!(p.slope(1.9), 0.0);
    assert_eq!(p.slope(3.6), 0.0);
}

#[test]
fn ou_profile_with_zero_initial_state_starts_at_zero_and_covers_the_length() {
    let s = RoadSpectrum::iso_class(RoadClass::A);
    let mut rng = sample_rng(1, 0);
    let p = ou_profile(&s, 3.0, 10.02, 0.05, InitialState::Zero, &mut rng).unwrap();
    assert_eq!(p.elevation[0], 0.0);
    assert!(p.end() >= 13.02 - 1e-9 && p.end() < 13.02 + 0.05);
    assert!(ou_profile(&s, 0.0, 10.0, 0.0, InitialState::Zero, &mut rng).is_err());
    assert!(ou_profile(&s, 0.0, f64::INFINITY, 0.05, InitialState::Zero, &mut rng).is_err());
}

#[test]
fn measured_profile_reads_csv_and_interpolates() {
    let text = "# surveyed 2024\nx,elevation\n0.0, 0.001\n\n1.0,0.003\n2.5,-0.002\n";
    let p = MeasuredProfile::parse_csv(text).unwrap();
    assert_eq!(p.x, vec![0.0, 1.0, 2.5]);
    assert!((p.elevation(0.5) - 0.002).abs() < 1e-15);
    assert!((p.slope(2.0) - (-0.005 / 1.5)).abs() < 1e-15);
    assert_eq!(p.elevation(-3.0), 0.001);
    assert_eq!(p.elevation(9.0), -0.002);
    assert_eq!(p.slope(9.0), 0.0);
    assert!(p.covers(0.0, 2.5) && p.covers(0.2, 2.0));
    assert!(!p.covers(-0.1, 2.0) && !p.covers(0.0, 2.6));
}

#[test]
fn measured_profile_errors_name_the_line() {
    let cases = [
        ("x,elevation\n0,0\n1,0\n1,0.1\n", "line 4"),
        ("x,elevation\n0,0\n2,0\n1,0.1\n", "line 4"),
        ("x,elevation\n0,0\n1,nan\n", "line 3"),
        ("x,elevation\n0,0\n1,abc\n", "line 3"),
        ("x,elevation\n0,0\n1,2,3\n", "line 3"),
        ("x;elevation\n0;0\n", "line 1"),
        ("\n\nposition,z\n", "line 3"),
        ("x,elevation\n0,0\n", "at least 2"),
        ("", "empty"),
    ];
    for (text, needle) in cases {
        let err = MeasuredProfile::parse_csv(text).unwrap_err().to_string();
        assert!(err.contains(needle), "{text:?}: {err}");
    }
    assert!(MeasuredProfile::new(vec![0.0, 1.0], vec![0.0]).is_err());
    assert!(MeasuredProfile::new(vec![0.0, f64::INFINITY], vec![0.0, 0.0]).is_err());
    assert!(MeasuredProfile::new(vec![1.0, 0.0], vec![0.0, 0.0]).is_err());
}

//! Road spectra: classes, conventions, closed forms (model notes §6).

use std::f64::consts::PI;

use vbi::road::spectrum::{Convention, DEFAULT_CUTOFF, RoadClass, RoadSpectrum, SpectrumShape};

/// Composite Simpson on a log grid of `n` (even) intervals over [lo, hi].
fn integrate_log(f: impl Fn(f64) -> f64, lo: f64, hi: f64, n: usize) -> f64 {
    let (a, b) = (lo.ln(), hi.ln());
    let h = (b - a) / n as f64;
    let g = |u: f64| {
        let x = u.exp();
        f(x) * x
    };
    let mut s = g(a) + g(b);
    for i in 1..n {
        s += if i % 2 == 1 { 4.0 } else { 2.0 } * g(a + i as f64 * h);
    }
    s * h / 3.0
}

#[test]
fn iso_classes_are_geometric_means_and_paper_names_map_to_a_to_d() {
    // ISO 8608 (model notes §6): Gd(n0) = 16e-6·4^k m³ for classes A..H; the paper's
    // Table 1 gives 16, 64, 256 and 1024e-6 for good … very poor.
    // (The file's class names are parsed in vbi-scenario and tested there.)
    for (k, class) in RoadClass::ALL.iter().enumerate() {
        let expected = 16e-6 * 4f64.powi(k as i32);
        let got = class.coefficient();
        assert!((got - expected).abs() <= 1e-15 * expected, "{class:?}");
    }
    let table1 = [(RoadClass::A, 16e-6), (RoadClass::B, 64e-6), (RoadClass::C, 256e-6), (RoadClass::D, 1024e-6)];
    for (class, value) in table1 {
        let got = RoadSpectrum::iso_class(class).coefficient;
        assert!((got - value).abs() <= 1e-15 * value, "{class:?}");
    }
}

#[test]
fn shaped_variance_matches_numeric_integral_of_the_psd() {
    // σ² = π·n0²·Gd/(2·n_c) (model notes §6) against Simpson's rule over
    // [1e-7, 1e5] cycles/m plus the analytic tails (K·1e-7/n_c² below, K/1e5 above).
    // Simpson with 20000 log intervals is accurate to < 1e-9 here; tolerance 1e-7.
    for class in ["A", "D"] {
        let s = crate::common::spectrum_of(class);
        let closed = PI * 0.01 * s.coefficient / (2.0 * DEFAULT_CUTOFF);
        assert!((s.variance() - closed).abs() <= 1e-12 * closed);
        let k = s.coefficient * 0.01;
        let numeric =
            integrate_log(|n| s.psd(n), 1e-7, 1e5, 20_000) + k * 1e-7 / (DEFAULT_CUTOFF * DEFAULT_CUTOFF) + k / 1e5;
        assert!((numeric - closed).abs() <= 1e-7 * closed, "{numeric} vs {closed}");
        // The filter's own variance b²/(2Ω_c) is the same number.
        assert!((s.filter_variance() - closed).abs() <= 1e-12 * closed);
    }
    // Class A: σ = 4.78 mm (hand calculation: √(π·0.01·16e-6/0.022) = 4.780e-3 m).
    let a = RoadSpectrum::iso_class(RoadClass::A);
    assert!((a.rms() - 4.780e-3).abs() < 1e-6, "{}", a.rms());
}

#[test]
fn filter_gain_reproduces_the_target_psd() {
    // For dq/dx = −Ω_c q + b w the one-sided PSD in cycles/m is b²/(2π²)/(n² + n_c²)
    // (derivation in docs/road.md); it must equal Gd·n0²/(n² + n_c²) with n0 = 0.1
    // (ISO). Exact identity up to rounding: tolerance 1e-12.
    let s = RoadSpectrum::iso_class(RoadClass::C);
    let b = s.filter_gain();
    assert!((b - PI * 0.1 * (2.0 * s.coefficient).sqrt()).abs() < 1e-15);
    for n in [0.0, 0.005, 0.011, 0.1, 1.0, 10.0] {
        let filter = b * b / (2.0 * PI * PI) / (n * n + DEFAULT_CUTOFF * DEFAULT_CUTOFF);
        let target = s.coefficient * 0.01 / (n * n + DEFAULT_CUTOFF * DEFAULT_CUTOFF);
        assert!((filter - target).abs() <= 1e-12 * target, "n = {n}");
        assert!((s.psd(n) - target).abs() <= 1e-12 * target);
    }
    assert!((s.psd(0.1) - s.coefficient * 0.01 / (0.01 + 0.011f64.powi(2))).abs() < 1e-18);
    assert!((s.filter_rate() - 2.0 * PI * 0.011).abs() < 1e-15);
}

#[test]
fn paper_convention_scales_variance_by_0_128() {
    // Model notes §6: n0 = 1/(2π), b = n0·√Gd gives variance n0²·Gd/(2Ω_c), about 0.128×
    // ISO (0.36× the RMS). Exact value 12.5/π⁴ = 0.128330; tolerance 1e-12 on the
    // identity, and 0.5 % against the rounded figure 0.128 of the notes.
    for class in ["A", "B", "C", "D"] {
        let iso = crate::common::spectrum_of(class);
        let paper = iso.with_convention(Convention::Paper);
        let n0 = 1.0 / (2.0 * PI);
        let omega_c = 2.0 * PI * DEFAULT_CUTOFF;
        let notes = n0 * n0 * iso.coefficient / (2.0 * omega_c);
        assert!((paper.variance() - notes).abs() <= 1e-12 * notes);
        assert!((paper.filter_gain() - n0 * iso.coefficient.sqrt()).abs() < 1e-15);
        assert!((paper.reference_frequency() - n0).abs() < 1e-15);
        let ratio = paper.variance() / iso.variance();
        assert!((ratio - 12.5 / PI.powi(4)).abs() < 1e-12, "{ratio}");
        assert!((ratio - 0.128).abs() < 0.005 * 0.128);
        assert!((paper.rms() / iso.rms() - 0.36).abs() < 0.01);
        // The PSD ratio is the same at every frequency.
        for n in [0.01, 0.1, 1.0] {
            assert!((paper.psd(n) / iso.psd(n) - ratio).abs() < 1e-12);
        }
    }
}

#[test]
fn power_law_variance_and_band_integrals_match_numeric_integration() {
    // ∫ Gd·(n/n0)^−w dn over [n_min, n_max] in closed form vs Simpson (4000 log
    // intervals, error < 1e-10); tolerance 1e-8.
    for w in [1.0, 1.5, 2.0, 3.0] {
        let s = RoadSpectrum {
            coefficient: 64e-6,
            convention: Convention::Iso,
            shape: SpectrumShape::PowerLaw { n_min: 0.011, n_max: 2.83, waviness: w },
        };
        s.validate().unwrap();
        let numeric = integrate_log(|n| s.coefficient * (n / 0.1).powf(-w), 0.011, 2.83, 4000);
        assert!((s.variance() - numeric).abs() <= 1e-8 * numeric, "w = {w}");
        let band = integrate_log(|n| s.coefficient * (n / 0.1).powf(-w), 0.2, 0.3, 400);
        assert!((s.psd_integral(0.2, 0.3) - band).abs() <= 1e-8 * band);
        assert_eq!(s.psd(0.005), 0.0);
        assert_eq!(s.psd(3.0), 0.0);
    }
}

#[test]
fn invalid_spectra_are_rejected_with_a_message() {
    let mut s = RoadSpectrum::iso(0.0);
    assert!(s.validate().unwrap_err().to_string().contains("coefficient"));
    s.coefficient = 16e-6;
    s.shape = SpectrumShape::Shaped { cutoff: f64::NAN };
    assert!(s.validate().is_err());
    s.shape = SpectrumShape::PowerLaw { n_min: 1.0, n_max: 0.5, waviness: 2.0 };
    assert!(s.validate().unwrap_err().to_string().contains("n_max"));
}

#[test]
fn summary_prints_both_rms_values() {
    let s = RoadSpectrum::iso_class(RoadClass::B);
    let text = s.summary();
    let iso_mm = format!("{:.3} mm (iso)", s.rms() * 1e3);
    let paper_mm = format!("{:.3} mm (paper)", s.with_convention(Convention::Paper).rms() * 1e3);
    assert!(text.contains(&iso_mm) && text.contains(&paper_mm) && text.contains("class B"), "{text}");
}

//! Spec validation (every inconsistent input is a `VbiError::Bridge` with a clear
//! message) and the damping laws.

use std::sync::Arc;

use vbi::Subsystem;
use vbi::bridge::{Bridge, BridgeSpec, DampingModel, SectionProperties, SectionVariation, Segment, Support, paper};

fn rejected(spec: &BridgeSpec, needle: &str) {
    match Bridge::build(spec) {
        Err(e) if e.subsystem() == Some(Subsystem::Bridge) => {
            let msg = e.to_string();
            assert!(msg.contains(needle), "message {msg:?} lacks {needle:?}");
        }
        other => panic!("expected VbiError::Bridge containing {needle:?}, got {other:?}"),
    }
}

fn uniform(from: f64, to: f64) -> Segment {
    Segment {
        from,
        to,
        section: SectionVariation::Uniform(SectionProperties { flexural_rigidity: 9.6e9, mass_per_length: 1.5e4 }),
    }
}

#[test]
fn invalid_geometry_is_rejected() {
    let base = paper::example1_spec(None);
    for bad in [0.0, -3.0, f64::NAN, f64::INFINITY] {
        let mut s = base.clone();
        s.spans = vec![bad];
        rejected(&s, "span 1");
    }
    let mut s = base.clone();
    s.spans.clear();
    s.supports = vec![Support::default()];
    rejected(&s, "at least one span");

    let mut s = base.clone();
    s.supports = vec![Support::default(); 3];
    rejected(&s, "need 2 supports, 3 given");

    let mut s = base.clone();
    s.elements_per_span = 0;
    rejected(&s, "elements_per_span");

    // Segments: gap, overlap, short of either end, empty, none.
    let mut s = base.clone();
    s.segments = vec![uniform(0.0, 10.0), uniform(10.5, 30.0)];
    rejected(&s, "gap");
    s.segments = vec![uniform(0.0, 10.0), uniform(9.0, 30.0)];
    rejected(&s, "overlap");
    s.segments = vec![uniform(0.1, 30.0)];
    rejected(&s, "x = 0");
    s.segments = vec![uniform(0.0, 29.9)];
    rejected(&s, "right end");
    s.segments = vec![uniform(0.0, 10.0), uniform(10.0, 10.0), uniform(10.0, 30.0)];
    rejected(&s, "empty");
    s.segments.clear();
    rejected(&s, "no section segments");
    // Within the 1e-9·L tolerance, and given out of order: accepted.
    s.segments = vec![uniform(10.0 + 1e-9, 30.0), uniform(0.0, 10.0)];
    assert!(Bridge::build(&s).is_ok());
}

#[test]
fn invalid_sections_and_supports_are_rejected() {
    let base = paper::example1_spec(None);
    let with = |ei: f64, m: f64| {
        let mut s = base.clone();
        s.segments = vec![Segment {
            from: 0.0,
            to: 30.0,
            section: SectionVariation::Uniform(SectionProperties { flexural_rigidity: ei, mass_per_length: m }),
        }];
        s
    };
    rejected(&with(0.0, 1.5e4), "EI = 0");
    rejected(&with(9.6e9, -1.0), "m = -1");
    rejected(&with(f64::NAN, 1.5e4), "positive and finite");
    // A linear taper reaching zero at its end, and a function going negative mid-span.
    let mut s = base.clone();
    let p = SectionProperties { flexural_rigidity: 9.6e9, mass_per_length: 1.5e4 };
    s.segments = vec![Segment {
        from: 0.0,
        to: 30.0,
        section: SectionVariation::Linear { start: p, end: SectionProperties { flexural_rigidity: 0.0, ..p } },
    }];
    rejected(&s, "x = 30");
    s.segments[0].section = SectionVariation::Function(Arc::new(move |x| SectionProperties {
        mass_per_length: if (14.0..16.0).contains(&x) { -1.0 } else { 1.5e4 },
        ..p
    }));
    rejected(&s, "must be positive");

    let mut s = base.clone();
    s.supports[1].vertical_stiffness = Some(-1.0);
    rejected(&s, "support 2 has vertical stiffness");
    s.supports[1].vertical_stiffness = Some(f64::INFINITY);
    rejected(&s, "support 2 has vertical stiffness");
    let mut s = base.clone();
    s.supports[0].rotational_stiffness = Some(f64::NAN);
    rejected(&s, "support 1 has rotational stiffness");
}

#[test]
fn invalid_modes_and_damping_are_rejected() {
    let base = paper::example1_spec(None);
    let mut s = base.clone();
    s.modes = 0;
    rejected(&s, "modes = 0");
    // 21 nodes × 2 DOFs − 2 rigid w = 40 free DOFs.
    s.modes = 41;
    rejected(&s, "only 40 free DOFs");
    s.modes = 40;
    assert_eq!(Bridge::build(&s).unwrap().fe_dof_count(), 40);

    for ratio in [-0.01, 1.0, f64::NAN] {
        let mut s = base.clone();
        s.damping = DampingModel::Rayleigh { ratio };
        rejected(&s, "must lie in [0, 1)");
        s.damping = DampingModel::Modal { ratios: vec![0.02, ratio, 0.02] };
        rejected(&s, "mode 2 damping ratio");
    }
    let mut s = base.clone();
    s.damping = DampingModel::Modal { ratios: vec![0.02, 0.03] };
    rejected(&s, "2 modal damping ratios given for 3 modes");
    s.damping = DampingModel::Modal { ratios: vec![] };
    rejected(&s, "0 modal damping ratios");
}

/// Rayleigh damping fitted at modes 1 and 2: α = 2ζω₁ω₂/(ω₁+ω₂), β = 2ζ/(ω₁+ω₂), so
/// ζᵢ = α/(2ωᵢ) + βωᵢ/2 equals ζ at modes 1 and 2 (to round-off, 1e-14 relative) and
/// exceeds it above (Chopra, *Dynamics of Structures*, §11.4). With one mode, ζ₁ = ζ.
#[test]
fn rayleigh_damping_fits_modes_one_and_two() {
    let bridge = Bridge::build(&paper::example2_spec()).unwrap();
    let z = bridge.damping_ratios();
    println!("Example 2 Rayleigh ζ = {z:?}");
    assert!((z[0] / 0.02 - 1.0).abs() < 1e-14 && (z[1] / 0.02 - 1.0).abs() < 1e-14);
    assert!(z[2] > 0.02 && z[3] > z[2]);
    let (alpha, beta) = bridge.rayleigh_coefficients().unwrap();
    let w = bridge.angular_frequencies();
    for i in 0..4 {
        assert!((z[i] - (alpha / (2.0 * w[i]) + beta * w[i] / 2.0)).abs() < 1e-15);
    }
    let mut one = paper::example1_spec(Some(1e9));
    one.modes = 1;
    one.damping = DampingModel::Rayleigh { ratio: 0.05 };
    assert_eq!(Bridge::build(&one).unwrap().damping_ratios(), &[0.05]);
}

#[test]
fn modal_damping_ratios_are_applied() {
    let mut s = paper::example2_spec();
    s.damping = DampingModel::Modal { ratios: vec![0.03] };
    let bridge = Bridge::build(&s).unwrap();
    assert_eq!(bridge.damping_ratios(), &[0.03; 4]);
    assert!(bridge.rayleigh_coefficients().is_none());
    s.damping = DampingModel::Modal { ratios: vec![0.01, 0.02, 0.0, 0.04] };
    assert_eq!(Bridge::build(&s).unwrap().damping_ratios(), &[0.01, 0.02, 0.0, 0.04]);
}

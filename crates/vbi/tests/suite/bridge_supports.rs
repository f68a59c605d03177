//! Supports: elastic bearings tend to rigid ones, rotational springs tend to clamps,
//! and mechanisms are rejected.

use vbi::VbiError;
use vbi::bridge::{Bridge, BridgeSpec, Support, paper};
use vbi::reference::beams::spring_supported_beam_frequencies;

fn with_supports(mut spec: BridgeSpec, supports: Vec<Support>) -> BridgeSpec {
    spec.supports = supports;
    spec
}

fn spring(k: f64) -> Support {
    Support { vertical_stiffness: Some(k), rotational_stiffness: None }
}

/// Example 1 on bearings k = 1e8 … 1e14 N/m tends monotonically to the rigid case on the
/// same mesh (a spring in series lowers every frequency; Rayleigh's principle makes the
/// convergence monotone). The shift falls as 1/k (measured 6.3e-5 for mode 3 at 1e12,
/// 6.3e-7 at 1e14), so the brief's bound 1e-4 at 1e14 is met with a wide margin and would
/// catch a spring assembled on the wrong DOF. The FE frequencies also track the exact
/// spring-beam equation at every k (1e-3, the brief's 0.1 %).
#[test]
fn bearings_tend_to_rigid_supports() {
    let rigid = Bridge::build(&paper::example1_spec(None)).unwrap();
    let rigid_w = rigid.angular_frequencies();
    let mut previous = [f64::INFINITY; 3];
    for k in [1e8, 1e10, 1e12, 1e14] {
        let bridge = Bridge::build(&paper::example1_spec(Some(k))).unwrap();
        let exact = spring_supported_beam_frequencies(30.0, 9.6e9, 1.5e4, k, k, 3);
        for i in 0..3 {
            let w = bridge.angular_frequencies()[i];
            let error = (rigid_w[i] - w) / rigid_w[i];
            println!("k = {k:e}: mode {} ω = {w:.6}, rigid {:.6}, error {error:.2e}", i + 1, rigid_w[i]);
            assert!(error >= -1e-12, "a spring cannot stiffen the bridge");
            assert!(error < previous[i], "convergence must be monotone");
            assert!(((w - exact[i]) / exact[i]).abs() < 1e-3);
            previous[i] = error;
        }
    }
    assert!(previous.iter().all(|&e| e < 1e-4));
}

/// A huge rotational spring on both rigid supports gives a clamped–clamped beam:
/// λ₁ = 4.730040745, λ₂ = 7.853204624 with ω = (λ/L)²√(EI/m) (Blevins, *Formulas for
/// Natural Frequency and Mode Shape*, Table 8-1). Tolerance 1e-4 (h⁴ mesh error with 20
/// elements ≈ 1e-5, spring shift EI/(k_θ L) ≈ 3e-5 with k_θ = 1e16 N·m/rad).
#[test]
fn rotational_springs_tend_to_clamped() {
    let clamp = Support { vertical_stiffness: None, rotational_stiffness: Some(1e16) };
    let spec = with_supports(paper::example1_spec(None), vec![clamp; 2]);
    let bridge = Bridge::build(&spec).unwrap();
    let scale = (9.6e9f64 / 1.5e4).sqrt() / (30.0 * 30.0);
    for (i, lambda) in [4.730_040_745, 7.853_204_624].iter().enumerate() {
        let exact = lambda * lambda * scale;
        let w = bridge.angular_frequencies()[i];
        assert!(((w - exact) / exact).abs() < 1e-4, "mode {}: {w} vs {exact}", i + 1);
    }
}

fn assert_mechanism(spec: &BridgeSpec) {
    match Bridge::build(spec) {
        Err(VbiError::Bridge(msg)) => {
            assert!(msg.contains("mechanism"), "unexpected message: {msg}");
        }
        other => panic!("expected a mechanism error, got {other:?}"),
    }
}

/// Supports that leave a rigid-body motion make K singular: the build must fail with a
/// message naming the mechanism (brief; no reference value needed).
#[test]
fn mechanisms_are_rejected() {
    // A single spring support only (the other end free: k = 0).
    assert_mechanism(&with_supports(paper::example1_spec(None), vec![spring(1e9), spring(0.0)]));
    // A single rigid support (rotation about it).
    assert_mechanism(&with_supports(paper::example1_spec(None), vec![Support::default(), spring(0.0)]));
    // Both ends free.
    assert_mechanism(&with_supports(paper::example1_spec(None), vec![spring(0.0); 2]));
    // Three spans held only at one interior support.
    let mut supports = vec![spring(0.0); 4];
    supports[1] = Support::default();
    assert_mechanism(&with_supports(paper::example2_spec(), supports));
    // A rigid support with a clamp and a free far end is a cantilever: not a mechanism.
    let clamp = Support { vertical_stiffness: None, rotational_stiffness: Some(1e14) };
    let cantilever = with_supports(paper::example1_spec(None), vec![clamp, spring(0.0)]);
    let bridge = Bridge::build(&cantilever).unwrap();
    // Cantilever: λ₁ = 1.875104069 (Blevins Table 8-1), within 1e-4.
    let exact = 1.875_104_069f64.powi(2) * (9.6e9f64 / 1.5e4).sqrt() / 900.0;
    let w = bridge.angular_frequencies()[0];
    assert!(((w - exact) / exact).abs() < 1e-4, "{w} vs {exact}");
}

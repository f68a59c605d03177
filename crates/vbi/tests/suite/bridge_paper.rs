//! The paper's three bridges (Yin et al. 2010, §4; model notes §2 and §8): frequencies
//! against the published values, independent closed forms and mesh convergence.

use vbi::bridge::{Bridge, paper};
use vbi::reference::beams::{simply_supported_frequency, spring_supported_beam_frequencies};

fn frequencies(spec: &vbi::bridge::BridgeSpec) -> Vec<f64> {
    Bridge::build(spec).expect("paper bridge builds").angular_frequencies().to_vec()
}

/// Example 2, three-span stepped beam. Source: the paper (§4.2) gives ω = 38.9, 47.6,
/// 75.3, 152.1 rad/s (model notes §8); tolerance 1 % as the brief asks (the paper's
/// values come from an analytical method and are printed to 3–4 digits). The model
/// notes' independent FE gives 38.98, 47.63, 75.24, 152.10 rad/s, printed to 0.01 rad/s:
/// we must agree to within that rounding (0.005) plus a margin for its mesh (0.01 rad/s).
#[test]
fn example2_matches_published_frequencies() {
    let w = frequencies(&paper::example2_spec());
    println!("Example 2 ω = {w:?}");
    let paper_values = [38.9, 47.6, 75.3, 152.1];
    let independent_fe = [38.98, 47.63, 75.24, 152.10];
    assert_eq!(w.len(), 4);
    for i in 0..4 {
        let rel = (w[i] - paper_values[i]).abs() / paper_values[i];
        println!("  mode {}: {:.3} rad/s vs paper {} ({:.2} %)", i + 1, w[i], paper_values[i], 100.0 * rel);
        assert!(rel < 0.01, "mode {}: {} vs paper {}", i + 1, w[i], paper_values[i]);
        assert!((w[i] - independent_fe[i]).abs() < 0.015, "mode {}: {} vs FE {}", i + 1, w[i], independent_fe[i]);
    }
}

/// Example 1 with rigid supports is a simply supported uniform beam: ωₙ = (nπ/L)²√(EI/m)
/// (Clough & Penzien Eq. 18-21). Tolerance 1e-4: Hermite elements with consistent mass
/// converge as h⁴; with 20 elements the third mode is 3.4e-5 high.
#[test]
fn example1_rigid_matches_simply_supported_closed_form() {
    let w = frequencies(&paper::example1_spec(None));
    println!("Example 1 rigid ω = {w:?}");
    for (n, &wn) in w.iter().enumerate() {
        let exact = simply_supported_frequency(n + 1, 30.0, 9.6e9, 1.5e4);
        let rel = (wn - exact) / exact;
        println!("  mode {}: {wn:.5} vs {exact:.5} ({rel:.2e})", n + 1);
        assert!(rel.abs() < 1e-4, "mode {}: {wn} vs {exact}", n + 1);
    }
}

/// Example 1 on elastomeric bearings k = 1e9 (model notes' default) and 1e8 N/m (soft
/// case of the paper's Fig. 5): the first three frequencies match the exact frequency
/// equation of a uniform beam on two end springs (independent 4×4 determinant,
/// `reference::beams`) within 0.1 %, the brief's bound; the FE discretization error
/// with 20 elements is ≈ 1e-4 on mode 3, so 0.1 % would reveal any modelling error
/// in the spring terms.
#[test]
fn example1_on_bearings_matches_exact_spring_beam() {
    for k in [1e9, 1e8] {
        let w = frequencies(&paper::example1_spec(Some(k)));
        let exact = spring_supported_beam_frequencies(30.0, 9.6e9, 1.5e4, k, k, 3);
        println!("Example 1, k = {k:e} N/m: ω = {w:?}, exact {exact:?}");
        assert_eq!(exact.len(), 3);
        for i in 0..3 {
            let rel = (w[i] - exact[i]) / exact[i];
            println!("  mode {}: {:.5} vs {:.5} ({rel:.2e})", i + 1, w[i], exact[i]);
            assert!(rel.abs() < 1e-3, "k = {k}: mode {} {} vs {}", i + 1, w[i], exact[i]);
        }
    }
}

/// Example 3 stand-in (model notes §2: haunched three-span deck as a `Function`
/// section). No published numbers exist for the stand-in, so this is a convergence
/// check: 20 and 40 elements per span agree within 0.1 % (the brief's bound; Hermite
/// elements converge as h⁴, and the haunch is resolved by 6 Gauss points per element).
#[test]
fn example3_stand_in_converges() {
    let spec = paper::example3_spec();
    let coarse = frequencies(&spec);
    let mut fine_spec = spec.clone();
    fine_spec.elements_per_span = 40;
    let fine = frequencies(&fine_spec);
    println!("Example 3 stand-in ω (20/span) = {coarse:?}\n  (40/span) = {fine:?}");
    for i in 0..4 {
        let rel = (coarse[i] - fine[i]) / fine[i];
        println!("  mode {}: {:.4} vs {:.4} ({rel:.2e})", i + 1, coarse[i], fine[i]);
        assert!(rel.abs() < 1e-3);
    }
    // Frequencies ascend and are distinct (no spurious or duplicated mode).
    assert!(coarse.windows(2).all(|p| p[1] > p[0] * 1.01));
}

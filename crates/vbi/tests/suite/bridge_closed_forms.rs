//! Simply supported uniform beam: frequencies, mode shapes, static deflection and
//! moment against closed forms; modal vs full FE flexibility.

use std::f64::consts::PI;

use vbi::bridge::{Bridge, BridgeSpec, DampingModel, SectionProperties, SectionVariation, Segment, Support, paper};
use vbi::reference::beams::{simply_supported_deflection, simply_supported_frequency, simply_supported_moment};

const L: f64 = 30.0;
const EI: f64 = 9.6e9;
const M: f64 = 1.5e4;

fn simply_supported(elements: usize, modes: usize) -> Bridge {
    Bridge::build(&BridgeSpec {
        spans: vec![L],
        segments: vec![Segment {
            from: 0.0,
            to: L,
            section: SectionVariation::Uniform(SectionProperties { flexural_rigidity: EI, mass_per_length: M }),
        }],
        supports: vec![Support::default(); 2],
        elements_per_span: elements,
        modes,
        damping: DampingModel::default(),
    })
    .expect("simply supported beam builds")
}

/// ωₙ = (nπ/L)²√(EI/m), n = 1..4 (Clough & Penzien, *Dynamics of Structures*, Eq. 18-21).
/// Tolerances 2e-4 relative with 20 elements and 2e-5 with 40: Hermite elements with
/// consistent mass converge as h⁴ (the measured error of mode 4 is 1.07e-4 with 20
/// elements and 16 times less with 40); a wrong element matrix errs by percents.
#[test]
fn frequencies_match_closed_form() {
    for (elements, tol) in [(20, 2e-4), (40, 2e-5)] {
        let bridge = simply_supported(elements, 4);
        for (n, &w) in bridge.angular_frequencies().iter().enumerate() {
            let exact = simply_supported_frequency(n + 1, L, EI, M);
            let rel = (w - exact) / exact;
            println!("{elements} elements, mode {}: {w:.6} vs {exact:.6} ({rel:.2e})", n + 1);
            // The FE model is stiffer than the continuum (Rayleigh–Ritz upper bound).
            assert!(rel > 0.0 && rel < tol, "mode {}: {w} vs {exact}", n + 1);
        }
    }
}

/// Mass-normalized shapes φₙ = ±√(2/(mL))·sin(nπx/L) (closed form). The sign follows the
/// documented rule (largest nodal w positive) and is checked separately. Tolerances with
/// 40 elements, relative to the amplitude of each quantity: values 1e-4 (eigenvector
/// error O(h⁴)), slopes 1e-3 and curvatures 1e-2: Hermite interpolation of a smooth
/// function errs by f⁗·x²(x−h)²/24, i.e. ≤ (kh)³/125 in slope and (kh)²/12 in
/// curvature (0.8 % for mode 4, kh = 0.31).
#[test]
fn mode_shapes_match_closed_form() {
    let bridge = simply_supported(40, 4);
    let amplitude = (2.0 / (M * L)).sqrt();
    let mut values = [0.0; 4];
    let mut slopes = [0.0; 4];
    let mut curvatures = [0.0; 4];
    // Documented convention: the largest nodal deflection is positive (up); among
    // peaks equal to within 1e-6 (symmetric beams), the leftmost.
    let nodal: Vec<[f64; 4]> = bridge
        .node_positions()
        .iter()
        .map(|&x| {
            let mut v = [0.0; 4];
            bridge.mode_values(x, &mut v);
            v
        })
        .collect();
    for n in 0..4 {
        let peak = nodal.iter().map(|v| v[n].abs()).fold(0.0, f64::max);
        let leading = nodal.iter().find(|v| v[n].abs() >= (1.0 - 1e-6) * peak).unwrap();
        assert!(leading[n] > 0.0, "mode {}: leading peak must be positive", n + 1);
    }
    for k in 0..=97 {
        let x = L * k as f64 / 97.0;
        bridge.mode_values(x, &mut values);
        bridge.mode_slopes(x, &mut slopes);
        bridge.mode_curvatures(x, &mut curvatures);
        for n in 0..4 {
            let kn = (n + 1) as f64 * PI / L;
            let (s, c) = (kn * x).sin_cos();
            // The FE mode is ±sin: take the sign from the mid-point of its first lobe.
            let lobe = PI / (2.0 * kn);
            let mut at_lobe = [0.0; 4];
            bridge.mode_values(lobe, &mut at_lobe);
            let sg = at_lobe[n].signum();
            assert!((sg * values[n] - amplitude * s).abs() < 1e-4 * amplitude, "φ{} at {x}", n + 1);
            assert!((sg * slopes[n] - amplitude * kn * c).abs() < 1e-3 * amplitude * kn, "φ{}' at {x}", n + 1);
            assert!(
                (sg * curvatures[n] + amplitude * kn * kn * s).abs() < 1e-2 * amplitude * kn * kn,
                "φ{}'' at {x}",
                n + 1
            );
        }
    }
}

/// Static mid-span deflection P·L³/(48·EI) and moment P·L/4 (model notes §8; Roark
/// Table 8.1). Hermite elements reproduce the exact cubic between point loads applied at
/// nodes, so the tolerance is round-off: 1e-10 relative. Off-node loads and probes use
/// the influence line of `reference::beams`, within 1e-3 (interpolation of the FE
/// solution inside an element) and the moment within 2 % of its peak value (linear w''
/// per element).
#[test]
fn fe_static_matches_closed_form() {
    let bridge = simply_supported(20, 4);
    let exact = L * L * L / (48.0 * EI);
    let fe = bridge.fe_static_deflection(15.0, 15.0);
    println!("FE mid-span deflection {fe:.9e} vs PL³/48EI = {exact:.9e}");
    assert!((fe / exact - 1.0).abs() < 1e-10);
    let moment = bridge.fe_static_moment(15.0, 15.0);
    assert!((moment / (L / 4.0) - 1.0).abs() < 1e-10, "moment {moment}");
    for &(a, p) in &[(4.4, 20.3), (21.1, 7.77), (9.0, 9.0), (0.3, 29.0)] {
        let d = bridge.fe_static_deflection(p, a);
        let d_exact = simply_supported_deflection(L, EI, a, p);
        assert!((d - d_exact).abs() < 1e-3 * exact, "δ({p}; {a}) = {d} vs {d_exact}");
        // Maxwell–Betti reciprocity holds to round-off for the symmetric K⁻¹.
        assert!((d - bridge.fe_static_deflection(a, p)).abs() < 1e-12 * exact);
        let m = bridge.fe_static_moment(p, a);
        let m_exact = simply_supported_moment(L, a, p);
        assert!((m - m_exact).abs() < 0.02 * L / 4.0, "M({p}; {a}) = {m} vs {m_exact}");
    }
    // Off the deck: zero.
    assert_eq!(bridge.fe_static_deflection(15.0, -1.0), 0.0);
    assert_eq!(bridge.fe_static_deflection(30.5, 15.0), 0.0);
}

/// With every FE mode kept, the modal flexibility Σφφᵀ/ω² is exactly K⁻¹ (spectral
/// theorem), so it equals the FE static solution to round-off (1e-8 relative: the sum
/// of 2N terms whose eigenvectors carry the ≈1e-10 solve error).
#[test]
fn modal_flexibility_with_all_modes_equals_fe() {
    let probe = simply_supported(8, 1);
    let all = probe.fe_dof_count();
    let bridge = simply_supported(8, all);
    let exact = L * L * L / (48.0 * EI);
    for &(a, p) in &[(15.0, 15.0), (3.3, 26.0), (11.25, 11.25)] {
        let modal = bridge.modal_static_deflection(p, a);
        let fe = bridge.fe_static_deflection(p, a);
        assert!((modal - fe).abs() < 1e-8 * exact, "{modal} vs {fe}");
        let (mm, mf) = (bridge.modal_static_moment(p, a), bridge.fe_static_moment(p, a));
        assert!((mm - mf).abs() < 1e-8 * L / 4.0, "{mm} vs {mf}");
    }
}

/// Truncated modal flexibility of Example 1 (rigid supports, 3 modes, the paper's
/// choice). Reference: the exact modal series of a simply supported beam,
/// δ(L/2) = (2L³/(π⁴EI))·Σ_{n odd} 1/n⁴ and M(L/2) = (2L/π²)·Σ_{n odd} 1/n², truncated
/// after n = 3 (mode 2 has a node at mid-span). The truncation error itself is 0.23 %
/// for the deflection and 9.9 % for the moment. Tolerances: deflection 1e-4 (FE modes,
/// h⁴); moment 5e-3, because FE curvature at a node is the Hermite interpolant's, which
/// overestimates |φ''| by (kh)²/12 (0.2 % for mode 1 and 1.9 % for mode 3 with h = 1.5 m;
/// weighted, 0.37 %), shrinking fourfold when the mesh is halved (checked).
#[test]
fn modal_truncation_matches_series() {
    let bridge = Bridge::build(&paper::example1_spec(None)).unwrap();
    let exact = L * L * L / (48.0 * EI);
    let series = 2.0 * L * L * L / (PI.powi(4) * EI) * (1.0 + 1.0 / 81.0);
    let modal = bridge.modal_static_deflection(15.0, 15.0);
    println!(
        "3-mode mid-span deflection {modal:.6e} (series {series:.6e}); truncation error {:.3} %",
        100.0 * (1.0 - modal / exact)
    );
    assert!((modal / series - 1.0).abs() < 1e-4);
    let truncation = 1.0 - modal / exact;
    assert!(truncation > 0.0022 && truncation < 0.0024, "truncation {truncation}");

    let moment_series = 2.0 * L / (PI * PI) * (1.0 + 1.0 / 9.0);
    let moment = bridge.modal_static_moment(15.0, 15.0);
    let error = moment / moment_series - 1.0;
    println!(
        "3-mode mid-span moment {moment:.5} (series {moment_series:.5}, exact {}); \
         truncation {:.2} %, FE curvature error {:.3} %",
        L / 4.0,
        100.0 * (1.0 - moment / (L / 4.0)),
        100.0 * error
    );
    assert!(error.abs() < 5e-3);
    let mut fine = paper::example1_spec(None);
    fine.elements_per_span = 40;
    let fine = Bridge::build(&fine).unwrap();
    let fine_error = fine.modal_static_moment(15.0, 15.0) / moment_series - 1.0;
    println!("  with 40 elements: {:.3} %", 100.0 * fine_error);
    assert!((fine_error / error - 0.25).abs() < 0.02, "h² convergence: {fine_error} vs {error}");
}

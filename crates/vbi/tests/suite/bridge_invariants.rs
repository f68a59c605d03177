//! Structural invariants of the FE model and its modal basis (style.md habit 8):
//! M and K symmetric positive definite, modes M-orthonormal and K-orthogonal with
//! ΦᵀKΦ = diag ω², on the paper's bridges and on random bridges (proptest).

use nalgebra::{Cholesky, DMatrix};
use proptest::prelude::*;
use vbi::bridge::{Bridge, BridgeSpec, DampingModel, SectionProperties, SectionVariation, Segment, Support, paper};

/// Checks the invariants. Tolerances: symmetry exact to round-off (1e-14 of the largest
/// entry: both triangles are assembled from the same element terms); |ΦᵀMΦ − I| < 1e-10
/// (brief); ΦᵀKΦ off-diagonal < 1e-10·ω_max² and diagonal = ω² to 1e-10 relative (the
/// Rayleigh quotient defines ω², so only round-off of the modal projection remains).
fn check_invariants(bridge: &Bridge, name: &str) {
    let (k, m) = (bridge.stiffness_matrix(), bridge.mass_matrix());
    for (what, a) in [("K", k), ("M", m)] {
        let scale = a.amax();
        assert!((a - a.transpose()).amax() <= 1e-14 * scale, "{name}: {what} not symmetric");
        assert!(Cholesky::new(a.clone()).is_some(), "{name}: {what} not positive definite");
    }
    let phi = bridge.fe_mode_shapes();
    let n = bridge.mode_count();
    assert_eq!(phi.ncols(), n);
    assert_eq!(phi.nrows(), bridge.fe_dof_count());
    let orth_m = phi.transpose() * m * phi - DMatrix::identity(n, n);
    assert!(orth_m.amax() < 1e-10, "{name}: |ΦᵀMΦ − I| = {:e}", orth_m.amax());
    let kk = phi.transpose() * k * phi;
    let w = bridge.angular_frequencies();
    let w2_max = w[n - 1] * w[n - 1];
    for i in 0..n {
        for j in 0..n {
            if i == j {
                assert!((kk[(i, i)] / (w[i] * w[i]) - 1.0).abs() < 1e-10, "{name}: ΦᵀKΦ diag {i}");
            } else {
                assert!(kk[(i, j)].abs() < 1e-10 * w2_max, "{name}: ΦᵀKΦ[{i},{j}] = {}", kk[(i, j)]);
            }
        }
    }
    assert!(w.windows(2).all(|p| p[1] >= p[0]), "{name}: frequencies not ascending");
}

#[test]
fn paper_bridges_satisfy_invariants() {
    for (name, spec) in [
        ("Example 1 (k = 1e9)", paper::example1_spec(Some(1e9))),
        ("Example 1 (k = 1e8)", paper::example1_spec(Some(1e8))),
        ("Example 1 (rigid)", paper::example1_spec(None)),
        ("Example 2", paper::example2_spec()),
        ("Example 3 stand-in", paper::example3_spec()),
    ] {
        let bridge = Bridge::build(&spec).unwrap();
        check_invariants(&bridge, name);
    }
}

fn props(ei: f64, m: f64) -> SectionProperties {
    SectionProperties { flexural_rigidity: ei, mass_per_length: m }
}

prop_compose! {
    /// 1–3 spans of 5–40 m; one segment per span, uniform or linearly tapered
    /// (EI 1e8–1e10 N·m², m 500–2e4 kg/m); each support rigid or a 1e7–1e11 N/m spring
    /// with an optional rotational spring; 2–8 elements per span; 1–4 modes. The first
    /// span's segment is split at a random point (extra or moved mesh node).
    fn arbitrary_spec()(
        spans in prop::collection::vec(5.0..40.0f64, 1..=3),
        seed_sections in prop::collection::vec((1e8..1e10f64, 500.0..2e4f64, 1e8..1e10f64, 500.0..2e4f64, any::<bool>()), 3),
        seed_supports in prop::collection::vec((any::<bool>(), 1e7..1e11f64, prop::option::of(1e6..1e10f64)), 4),
        elements in 2usize..=8,
        modes in 1usize..=4,
        split in 0.05..0.95f64,
    ) -> BridgeSpec {
        let mut segments = Vec::new();
        let mut x = 0.0;
        for (i, &span) in spans.iter().enumerate() {
            let (ei0, m0, ei1, m1, tapered) = seed_sections[i];
            let section = if tapered {
                SectionVariation::Linear { start: props(ei0, m0), end: props(ei1, m1) }
            } else {
                SectionVariation::Uniform(props(ei0, m0))
            };
            if i == 0 {
                let cut = split * span;
                let left = SectionVariation::Uniform(props(ei1, m1));
                segments.push(Segment { from: 0.0, to: cut, section: left });
                segments.push(Segment { from: cut, to: span, section });
            } else {
                segments.push(Segment { from: x, to: x + span, section });
            }
            x += span;
        }
        let supports = (0..=spans.len())
            .map(|i| {
                let (rigid, k, k_rot) = seed_supports[i];
                Support { vertical_stiffness: (!rigid).then_some(k), rotational_stiffness: k_rot }
            })
            .collect();
        BridgeSpec {
            spans,
            segments,
            supports,
            elements_per_span: elements,
            modes,
            damping: DampingModel::default(),
        }
    }
}

proptest! {
    // Few cases: each builds a dense FE model; 24 random bridges cover rigid/spring,
    // uniform/tapered and 1–3 spans without slowing the suite.
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]
    #[test]
    fn random_bridges_satisfy_invariants(spec in arbitrary_spec()) {
        let bridge = Bridge::build(&spec).expect("a valid random bridge builds");
        check_invariants(&bridge, "random bridge");
    }
}

//! Section laws (uniform, linear taper, arbitrary function) and the mesh around segment
//! boundaries.

use std::sync::Arc;

use vbi::bridge::{Bridge, BridgeSpec, DampingModel, SectionProperties, SectionVariation, Segment, Support, paper};
use vbi::reference::beams::simply_supported_frequency;

const L: f64 = 30.0;
const EI: f64 = 9.6e9;
const M: f64 = 1.5e4;

fn props(ei: f64, m: f64) -> SectionProperties {
    SectionProperties { flexural_rigidity: ei, mass_per_length: m }
}

fn single_span(segments: Vec<Segment>, supports: Vec<Support>) -> BridgeSpec {
    BridgeSpec { spans: vec![L], segments, supports, elements_per_span: 20, modes: 4, damping: DampingModel::default() }
}

fn whole(section: SectionVariation) -> Vec<Segment> {
    vec![Segment { from: 0.0, to: L, section }]
}

fn max_relative_difference(a: &Bridge, b: &Bridge) -> f64 {
    let mut worst: f64 = 0.0;
    for (x, y) in a.angular_frequencies().iter().zip(b.angular_frequencies()) {
        worst = worst.max((x - y).abs() / x);
    }
    for (ma, mb) in [(a.stiffness_matrix(), b.stiffness_matrix()), (a.mass_matrix(), b.mass_matrix())] {
        worst = worst.max((ma - mb).amax() / ma.amax());
    }
    worst
}

/// A `Linear` segment with equal ends and a `Function` returning constants are the
/// `Uniform` section (definition of the laws); a `Function` reproducing a linear taper
/// is the `Linear` law. Tolerance 1e-12 relative on ω and on K, M entries: only the
/// round-off of t = (x − from)/(to − from) versus x differs.
#[test]
fn equivalent_section_laws_agree() {
    let supports = vec![Support::default(); 2];
    let uniform =
        Bridge::build(&single_span(whole(SectionVariation::Uniform(props(EI, M))), supports.clone())).unwrap();
    let linear_flat = Bridge::build(&single_span(
        whole(SectionVariation::Linear { start: props(EI, M), end: props(EI, M) }),
        supports.clone(),
    ))
    .unwrap();
    let function_flat =
        Bridge::build(&single_span(whole(SectionVariation::Function(Arc::new(|_| props(EI, M)))), supports.clone()))
            .unwrap();
    assert!(max_relative_difference(&uniform, &linear_flat) < 1e-12);
    assert!(max_relative_difference(&uniform, &function_flat) < 1e-12);

    let (start, end) = (props(EI, M), props(2.5 * EI, 0.6 * M));
    let linear = Bridge::build(&single_span(whole(SectionVariation::Linear { start, end }), supports.clone())).unwrap();
    let function = Bridge::build(&single_span(
        whole(SectionVariation::Function(Arc::new(move |x| {
            let t = x / L;
            props(
                start.flexural_rigidity + t * (end.flexural_rigidity - start.flexural_rigidity),
                start.mass_per_length + t * (end.mass_per_length - start.mass_per_length),
            )
        }))),
        supports,
    ))
    .unwrap();
    assert!(max_relative_difference(&linear, &function) < 1e-12);
    // And the taper does change the answer (the comparison above is not vacuous).
    assert!(max_relative_difference(&uniform, &linear) > 1e-2);
}

/// Mass conservation: for the rigid translation u = (w = 1, θ = 0 at every node),
/// uᵀMu = ∫m dx because the Hermite functions N₁ + N₃ = 1. Spring supports keep every w
/// DOF. A linear taper is integrated exactly by the 6-point rule (1e-12); the Example 3
/// stand-in haunch, ∫ρb·d dx = 9600·(80 + 4·6.4·0.8/3) kg, has second-derivative kinks
/// 6.4 m from the supports that fall inside elements, so the quadrature is not exact
/// there (measured 1.5e-7) — tolerance 1e-6.
#[test]
fn consistent_mass_conserves_total_mass() {
    let total_mass = |bridge: &Bridge| {
        let m = bridge.mass_matrix();
        let n = m.nrows();
        assert_eq!(n, 2 * bridge.node_positions().len(), "all w DOFs must be free");
        let u = nalgebra::DVector::from_fn(n, |i, _| if i % 2 == 0 { 1.0 } else { 0.0 });
        u.dot(&(m * &u))
    };
    let springs = vec![Support { vertical_stiffness: Some(1e9), rotational_stiffness: None }; 2];
    let taper =
        single_span(whole(SectionVariation::Linear { start: props(EI, M), end: props(EI, 0.3 * M) }), springs.clone());
    let exact = 0.5 * (M + 0.3 * M) * L;
    let got = total_mass(&Bridge::build(&taper).unwrap());
    assert!((got / exact - 1.0).abs() < 1e-12, "{got} vs {exact}");

    let mut ex3 = paper::example3_spec();
    ex3.supports = vec![Support { vertical_stiffness: Some(1e10), rotational_stiffness: None }; 4];
    let exact = 2400.0 * 4.0 * (80.0 + 4.0 * 6.4 * 0.8 / 3.0);
    let got = total_mass(&Bridge::build(&ex3).unwrap());
    println!("Example 3 stand-in mass {got:.3} kg vs {exact:.3} kg");
    assert!((got / exact - 1.0).abs() < 1e-6, "{got} vs {exact}");
}

/// Segment boundaries inside a span become mesh nodes (inserted, or the nearest regular
/// node moved when closer than a quarter element). A uniform beam cut into segments of
/// identical properties still matches the simply supported closed form (Clough &
/// Penzien Eq. 18-21) within 2e-4, the 20-element tolerance of the uniform mesh.
#[test]
fn segment_boundaries_become_nodes() {
    let uniform = SectionVariation::Uniform(props(EI, M));
    let cuts = [0.0, 7.3, 7.55, 16.0, 22.2, L];
    let segments = cuts.windows(2).map(|c| Segment { from: c[0], to: c[1], section: uniform.clone() }).collect();
    let bridge = Bridge::build(&single_span(segments, vec![Support::default(); 2])).unwrap();
    let nodes = bridge.node_positions();
    for &c in &cuts {
        assert!(nodes.iter().any(|&x| (x - c).abs() < 1e-9), "no node at {c}");
    }
    // h = 1.5 m. 7.3 is 0.2 m (< h/4) from the regular node 7.5, which moves to 7.3;
    // 7.55 is then inserted (its nearest node is taken); 16.0 is 0.5 m (> h/4) from 16.5:
    // inserted; 22.2 is 0.3 m from 22.5: moved. 21 regular nodes + 2 inserted.
    assert_eq!(nodes.len(), 23, "nodes {nodes:?}");
    let shortest = nodes.windows(2).map(|p| p[1] - p[0]).fold(f64::INFINITY, f64::min);
    assert!((shortest - 0.25).abs() < 1e-9, "shortest element {shortest}");
    assert!(nodes.windows(2).all(|p| p[1] > p[0]));
    for (n, &w) in bridge.angular_frequencies().iter().enumerate() {
        let exact = simply_supported_frequency(n + 1, L, EI, M);
        assert!(((w - exact) / exact).abs() < 2e-4, "mode {}: {w} vs {exact}", n + 1);
    }
}

/// `section_at` reads the section law (the `Function` of Example 3 and the segments of
/// Example 2, right-hand segment at a boundary); it is clamped to the deck.
#[test]
fn section_at_reads_the_law() {
    let ex3 = Bridge::build(&paper::example3_spec()).unwrap();
    for &x in &[0.0, 17.6, 20.0, 24.0, 27.1, 40.0, 56.0, 80.0] {
        assert_eq!(ex3.section_at(x), paper::example3_section(x));
    }
    assert!((paper::example3_depth(24.0) - 1.8).abs() < 1e-15);
    assert!((paper::example3_depth(17.6) - 1.0).abs() < 1e-15);
    let ex2 = Bridge::build(&paper::example2_spec()).unwrap();
    assert_eq!(ex2.section_at(10.0).flexural_rigidity, 1.96e9);
    assert_eq!(ex2.section_at(20.0).flexural_rigidity, 3.92e9);
    assert_eq!(ex2.section_at(60.0).flexural_rigidity, 1.96e9);
    assert_eq!(ex2.section_at(-5.0).flexural_rigidity, 1.96e9);
}

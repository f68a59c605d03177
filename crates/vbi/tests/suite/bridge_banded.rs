//! The banded FE path: the banded Cholesky against nalgebra's dense one, and the banded
//! eigensolver (shift-invert Lanczos, subspace iteration as its fallback) against the dense solver (`EigenSolver::Dense`) on the
//! paper's bridges and on 10-, 20- and 100-span viaducts, plus the closed form of the
//! first mode group of a continuous beam over equal spans.

use nalgebra::{Cholesky, DMatrix, DVector};
use vbi::bridge::banded::SymBanded;
use vbi::bridge::{
    Bridge, BridgeSpec, DampingModel, EigenSolver, SectionProperties, SectionVariation, Segment, Support, paper,
};

/// The viaduct: `spans` × 30 m, 20 elements per span, EI = 9.6e9 N·m²,
/// m = 1.5e4 kg/m, rigid supports, `modes` modes.
fn viaduct(spans: usize, modes: usize) -> BridgeSpec {
    let length = 30.0 * spans as f64;
    BridgeSpec {
        spans: vec![30.0; spans],
        segments: vec![Segment {
            from: 0.0,
            to: length,
            section: SectionVariation::Uniform(SectionProperties { flexural_rigidity: 9.6e9, mass_per_length: 1.5e4 }),
        }],
        supports: vec![Support::default(); spans + 1],
        elements_per_span: 20,
        modes,
        damping: DampingModel::default(),
    }
}

/// ‖ΦᵀMΦ − I‖_max from the banded M.
fn m_orthonormality_error(bridge: &Bridge) -> f64 {
    let (m, phi) = (bridge.banded_mass(), bridge.fe_mode_shapes());
    let m_phi = m.mul_mat(phi);
    (phi.tr_mul(&m_phi) - DMatrix::identity(phi.ncols(), phi.ncols())).amax()
}

/// Largest ‖Kφ − ω²Mφ‖/‖Kφ‖ over the kept modes, from the banded K and M.
fn worst_residual(bridge: &Bridge) -> f64 {
    let (k, m, phi) = (bridge.banded_stiffness(), bridge.banded_mass(), bridge.fe_mode_shapes());
    let (k_phi, m_phi) = (k.mul_mat(phi), m.mul_mat(phi));
    let w = bridge.angular_frequencies();
    (0..phi.ncols())
        .map(|c| (k_phi.column(c) - m_phi.column(c) * (w[c] * w[c])).norm() / k_phi.column(c).norm())
        .fold(0.0, f64::max)
}

/// Compares the banded and the dense solves of `spec`. Tolerances (issue 18's):
/// frequencies 1e-10 relative; M-normalized shapes 1e-10 of their largest entry (both
/// paths fix the sign the same way, so no sign flip is allowed; measured at most 1.9e-11,
/// on soft bearings); ‖ΦᵀMΦ − I‖ < 1e-9. Both solvers reach the discrete modes to ≈1e-11: the
/// remaining differences are the rounding of two different orders of summation.
fn check_against_dense(name: &str, spec: &BridgeSpec) {
    check_against_dense_within(name, spec, 1e-10, 1e-10);
}

/// [`check_against_dense`] with explicit tolerances on frequencies (relative) and shapes
/// (of their peak).
fn check_against_dense_within(name: &str, spec: &BridgeSpec, frequency_tolerance: f64, shape_tolerance: f64) {
    let banded = Bridge::build_with_solver(spec, EigenSolver::Banded).expect("banded build");
    let dense = Bridge::build_with_solver(spec, EigenSolver::Dense).expect("dense build");
    let (wb, wd) = (banded.angular_frequencies(), dense.angular_frequencies());
    assert_eq!(wb.len(), wd.len());
    for (i, (b, d)) in wb.iter().zip(wd).enumerate() {
        let rel = (b - d).abs() / d;
        assert!(rel < frequency_tolerance, "{name}: mode {}: banded ω = {b}, dense {d} (rel {rel:e})", i + 1);
    }
    let (pb, pd) = (banded.fe_mode_shapes(), dense.fe_mode_shapes());
    for c in 0..pb.ncols() {
        let scale = pd.column(c).amax();
        let diff = (pb.column(c) - pd.column(c)).amax() / scale;
        assert!(diff < shape_tolerance, "{name}: mode {} shape differs by {diff:e} of its peak", c + 1);
    }
    for bridge in [&banded, &dense] {
        let e = m_orthonormality_error(bridge);
        assert!(e < 1e-9, "{name}: ‖ΦᵀMΦ − I‖ = {e:e}");
    }
    let worst_w = wb.iter().zip(wd).map(|(b, d)| (b - d).abs() / d).fold(0.0, f64::max);
    let worst_shape =
        (0..pb.ncols()).map(|c| (pb.column(c) - pd.column(c)).amax() / pd.column(c).amax()).fold(0.0, f64::max);
    println!(
        "{name}: {} modes agree; ω₁ = {:.6} rad/s; worst ω {worst_w:.1e}, shape {worst_shape:.1e}",
        wb.len(),
        wb[0]
    );
}

/// Banded Cholesky against nalgebra's dense Cholesky on a random SPD banded matrix
/// (n = 60, b = 5, diagonally dominant). Tolerance 1e-12 relative: both are the same
/// algorithm on a well-conditioned matrix (condition < 10), so only rounding differs.
#[test]
fn banded_cholesky_matches_dense() {
    let (n, b) = (60, 5);
    let mut state = 12345u64;
    let mut rand = move || {
        state = state.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
        ((state >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    };
    let mut dense = DMatrix::zeros(n, n);
    for i in 0..n {
        for j in i.saturating_sub(b)..i {
            let v = rand();
            dense[(i, j)] = v;
            dense[(j, i)] = v;
        }
        dense[(i, i)] = 2.0 * b as f64 + 1.0 + rand().abs();
    }
    let banded = SymBanded::from_dense_lower(&dense, b);
    assert_eq!(banded.to_dense(), dense);
    let factor = banded.cholesky().expect("SPD");
    let l = Cholesky::new(dense.clone()).expect("SPD").l();
    for i in 0..n {
        for j in 0..n {
            assert!((factor.l_entry(i, j) - l[(i, j)]).abs() < 1e-12 * l[(j.min(i), j.min(i))], "L[{i},{j}]");
        }
    }
    let rhs = DMatrix::from_fn(n, 3, |_, _| rand());
    let x = factor.solve_mat(&rhs);
    let x_dense = Cholesky::new(dense.clone()).unwrap().solve(&rhs);
    assert!((&x - &x_dense).amax() < 1e-12 * x_dense.amax(), "solve differs");
    let product = banded.mul_mat(&x);
    assert!((&product - &rhs).amax() < 1e-12 * rhs.amax(), "A·x ≠ b");
    // A matrix that is not positive definite is refused.
    let mut indefinite = dense.clone();
    indefinite[(7, 7)] = -1.0;
    assert!(SymBanded::from_dense_lower(&indefinite, b).cholesky().is_none());
}

/// The paper's three bridges (Examples 1 on bearings and rigid, 2 and 3): banded and
/// dense solves agree (tolerances in `check_against_dense`), and `Bridge::build`
/// keeps the dense path for them, so their outputs are those of the dense solver.
#[test]
fn banded_matches_dense_on_paper_examples() {
    let specs = [
        ("example 1 (bearings 1e9)", paper::example1_spec(Some(1e9))),
        ("example 1 (bearings 1e8)", paper::example1_spec(Some(1e8))),
        ("example 1 (rigid)", paper::example1_spec(None)),
        ("example 2", paper::example2_spec()),
        ("example 3", paper::example3_spec()),
    ];
    for (name, spec) in &specs {
        check_against_dense(name, spec);
        let auto = Bridge::build(spec).unwrap();
        let dense = Bridge::build_with_solver(spec, EigenSolver::Dense).unwrap();
        assert_eq!(auto.angular_frequencies(), dense.angular_frequencies(), "{name}: Auto is not dense");
        assert_eq!(auto.fe_mode_shapes(), dense.fe_mode_shapes(), "{name}: Auto is not dense");
    }
}

/// 10-span viaduct, 30 modes (n = 391; the first mode group holds 10 close frequencies,
/// then the second group): banded vs dense (tolerances in `check_against_dense`).
#[test]
fn banded_matches_dense_on_ten_span_viaduct() {
    check_against_dense("10-span viaduct", &viaduct(10, 30));
}

/// 20-span viaduct, 30 modes (n = 781): the 20 frequencies of the first group span
/// 8.77–19.8 rad/s, the nearest pair 0.7 % apart (closed form below); banded vs dense
/// (tolerances in `check_against_dense`).
#[test]
fn banded_matches_dense_on_twenty_span_viaduct() {
    check_against_dense("20-span viaduct", &viaduct(20, 30));
}

/// Frequency λ = βL of mode i (1-based) of the first group of a uniform continuous beam
/// over N equal pinned spans: with the dynamic slope-deflection stiffnesses of a span
/// (Clough & Penzien, *Dynamics of Structures*, 1993, §19-4) s_aa/s_ab =
/// (cosh λ sin λ − sinh λ cos λ)/(sinh λ − sin λ), moment equilibrium at the supports
/// gives θ_s = cos(sμ) with cos μ = −s_aa/s_ab and sin(Nμ) = 0 (Miles 1956, J. Appl.
/// Mech.); mode i has s_aa/s_ab = cos((i − 1)π/N), λ ∈ [π, 4.7300…] (pinned–pinned
/// to clamped–clamped). Solved by bisection.
fn first_group_lambda(i: usize, spans: usize) -> f64 {
    let target = ((i - 1) as f64 * std::f64::consts::PI / spans as f64).cos();
    let ratio = |l: f64| (l.cosh() * l.sin() - l.sinh() * l.cos()) / (l.sinh() - l.sin());
    let (mut lo, mut hi) = (std::f64::consts::PI, 4.730_040_744_862_704);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if ratio(mid) > target { lo = mid } else { hi = mid }
    }
    0.5 * (lo + hi)
}

/// The 100-span viaduct, 50 modes (n = 3901), banded only (its dense solve
/// takes minutes). References: (1) the closed form of the first mode group
/// (`first_group_lambda`), tolerance 2e-6 relative: the FE error of Hermite elements
/// with consistent mass, 20 per span, on a half-wave per span is ≈ 4e-7 (h⁴), and the
/// 50 kept modes are all in the first group; (2) the residuals ‖Kφ − ω²Mφ‖/‖Kφ‖ < 1e-9
/// and ‖ΦᵀMΦ − I‖ < 1e-9 (brief): the 50 frequencies span 8.77–13.55 rad/s with
/// neighbours as close as 0.03 %, so any mixing of modes would show in either.
#[test]
fn hundred_span_viaduct_matches_closed_form() {
    let spans = 100;
    let bridge = Bridge::build(&viaduct(spans, 50)).expect("viaduct builds");
    assert_eq!(bridge.fe_dof_count(), 3901);
    let w = bridge.angular_frequencies();
    let scale = (9.6e9f64 / 1.5e4).sqrt() / (30.0 * 30.0);
    for (i, &wi) in w.iter().enumerate() {
        let lambda = first_group_lambda(i + 1, spans);
        let exact = lambda * lambda * scale;
        let rel = (wi - exact) / exact;
        assert!(rel.abs() < 2e-6, "mode {}: ω = {wi}, closed form {exact} ({rel:e})", i + 1);
    }
    let e = m_orthonormality_error(&bridge);
    assert!(e < 1e-9, "‖ΦᵀMΦ − I‖ = {e:e}");
    let r = worst_residual(&bridge);
    assert!(r < 1e-9, "worst residual {r:e}");
    assert!(bridge.eigen_residuals().iter().all(|&r| r < 1e-9));
    println!("100 spans: ω₁ = {:.6}, ω₅₀ = {:.6} rad/s, ‖ΦᵀMΦ − I‖ = {e:.1e}, residual {r:.1e}", w[0], w[49]);
}

/// The 100-span viaduct, 50 modes (n = 3901): the banded solve against the dense
/// one (`EigenSolver::Dense`), frequencies and M-normalized shapes to 1e-10 (the issue's
/// tolerance; measured: frequencies 6.1e-14, shapes 4.7e-11, while residuals evaluated in extended precision
/// put the banded shapes within 1.4e-11 and the dense ones within 2.8e-11 of the exact
/// modes of the assembled K and M). The dense solve of 3901 DOFs is the slowest test of
/// the suite: 106 s and about 1 GB on this machine, on one core while the others run.
#[test]
fn hundred_span_viaduct_matches_dense() {
    check_against_dense_within("100-span viaduct", &viaduct(100, 50), 1e-10, 1e-10);
}

/// The FE static references of a banded bridge (columns of K⁻¹ from the banded factor)
/// equal those of the dense K⁻¹ on a 10-span viaduct; tolerance 1e-10 of the largest
/// value (two factorizations of a matrix with condition ≈ 1e7 differ by ≈ 1e-9 at
/// worst in single entries, far less in these smooth combinations).
#[test]
fn banded_static_flexibility_matches_dense() {
    let spec = viaduct(10, 4);
    let banded = Bridge::build_with_solver(&spec, EigenSolver::Banded).unwrap();
    let dense = Bridge::build_with_solver(&spec, EigenSolver::Dense).unwrap();
    let peak = dense.fe_static_deflection(15.0, 15.0);
    let peak_moment = dense.fe_static_moment(15.0, 15.0);
    for &p in &[0.0, 15.0, 30.0, 47.3, 150.0, 299.9] {
        for &a in &[3.0, 15.0, 30.0, 91.0, 151.5, 300.0] {
            let (db, dd) = (banded.fe_static_deflection(p, a), dense.fe_static_deflection(p, a));
            assert!((db - dd).abs() < 1e-10 * peak, "deflection ({p}, {a}): {db} vs {dd}");
            let (mb, md) = (banded.fe_static_moment(p, a), dense.fe_static_moment(p, a));
            assert!((mb - md).abs() < 1e-10 * peak_moment.abs(), "moment ({p}, {a}): {mb} vs {md}");
            let (cb, cd) =
                (banded.fe_static_displacement_under_couple(p, a), dense.fe_static_displacement_under_couple(p, a));
            assert!((cb - cd).abs() < 1e-10 * peak, "couple ({p}, {a}): {cb} vs {cd}");
        }
    }
    // The banded bridge still gives the dense matrices on request, identical to the dense ones.
    assert_eq!(banded.stiffness_matrix(), dense.stiffness_matrix());
    assert_eq!(banded.mass_matrix(), dense.mass_matrix());
    let x = DVector::from_fn(banded.fe_dof_count(), |i, _| (i as f64).sin());
    let mut y = vec![0.0; x.len()];
    banded.banded_stiffness().mul_vec(x.as_slice(), &mut y);
    let y_dense = dense.stiffness_matrix() * &x;
    assert!((DVector::from_vec(y) - &y_dense).amax() < 1e-12 * y_dense.amax());
}

/// Soft bearings (K nearly singular: 1e7 N/m springs under a 5-span deck, whose first
/// modes are then dominated by the bearings; tolerances of `check_against_dense`) and
/// fine single-span meshes (100 and 300 elements, 20 modes: λ_max/λ₁ ≈ 7·N⁴ up to 6e10,
/// the graded case where unscaled subspace vectors would lose the high modes). On the
/// fine meshes each solver's Rayleigh quotient carries its own rounding of Kφ,
/// ≈ ε·λ_max/λ₁ (the note on the residual in bridge/fe.rs), so frequencies are compared
/// to 1e-10 + ε·7N⁴ (measured: 8.5e-9 at N = 300, where the bound is 1.3e-5); the
/// shapes still to 1e-8 (measured 3.6e-10).
#[test]
fn banded_matches_dense_on_soft_bearings_and_fine_mesh() {
    let mut soft = viaduct(5, 12);
    soft.supports = vec![Support { vertical_stiffness: Some(1e7), rotational_stiffness: None }; 6];
    check_against_dense("5 spans on 1e7 N/m bearings", &soft);
    for elements in [100, 300] {
        let mut fine = paper::example1_spec(None);
        fine.elements_per_span = elements;
        fine.modes = 20;
        let rounding = f64::EPSILON * 7.0 * (elements as f64).powi(4);
        check_against_dense_within(&format!("example 1 rigid, {elements} elements"), &fine, 1e-10 + rounding, 1e-8);
    }
}

/// The finest mesh the scenario allows (2 × 15 m spans, 1499 elements each, 5996 free
/// DOFs, rigid supports): K⁻¹M is so ill-conditioned (λ_max/λ₁ ≈ 7·N⁴) that the
/// subspace iteration's change stalls near 2.5e-6 instead of reaching 1e-9; it must stop
/// there rather than fail (a `vbi run` of such a mesh once ended "did not converge in
/// 2000 steps"). Reference: the two-span continuous beam's first mode is the simply
/// supported span's, ω₁ = (π/L)²√(EI/m), and its second the propped cantilever's,
/// ω₂ = (3.926602/L)²√(EI/m) (Blevins, Formulas for Natural Frequency and Mode Shape,
/// table 8-1). Hermite elements of h = 1 cm are exact to far below it; what limits the
/// agreement is the rounding of Kφ at this conditioning (ε·λ_max/λ₁ ≈ 1e-16 · 6e14):
/// measured 2.2e-6 relative on ω₁, tolerance 1e-5.
#[test]
fn the_finest_allowed_mesh_converges_to_the_closed_form() {
    let mut spec = viaduct(2, 3);
    spec.spans = vec![15.0, 15.0];
    spec.segments[0].to = 30.0;
    spec.elements_per_span = 1499;
    let bridge = Bridge::build_with_solver(&spec, EigenSolver::Banded).expect("the fine mesh builds");
    let scale = (9.6e9f64 / 1.5e4).sqrt();
    let expected = [(std::f64::consts::PI / 15.0).powi(2) * scale, (3.926602 / 15.0f64).powi(2) * scale];
    for (k, want) in expected.iter().enumerate() {
        let got = bridge.angular_frequencies()[k];
        assert!((got - want).abs() <= 1e-5 * want, "mode {}: {got} vs {want}", k + 1);
    }
    assert!(m_orthonormality_error(&bridge) < 1e-9);
}

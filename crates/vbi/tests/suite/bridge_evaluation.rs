//! Evaluation of φ, φ', φ'' along the deck: off-deck zeros, the right end, continuity
//! at nodes, and consistency of the derivatives.

use vbi::bridge::{Bridge, paper};

/// φ and φ' are continuous at nodes (C¹ Hermite interpolation): the values 1e-9 m either
/// side of every interior node agree to 1e-7 of the mode's peak, and slopes to 1e-6 of
/// peak/(L/10) (the O(δ) change over δ = 1e-9 m plus round-off is far smaller; a missing
/// θ DOF would break this at O(1)). Slopes and curvatures are the derivatives of the
/// values: central differences with δ = 1e-4 m inside elements match to the same scales
/// (exact for cubics and quadratics up to round-off ε/δ).
#[test]
fn interpolation_is_smooth_and_consistent() {
    for spec in [paper::example1_spec(Some(1e8)), paper::example2_spec(), paper::example3_spec()] {
        let bridge = Bridge::build(&spec).unwrap();
        let n = bridge.mode_count();
        let peak: Vec<f64> = (0..n)
            .map(|i| {
                bridge
                    .node_positions()
                    .iter()
                    .map(|&x| {
                        let mut v = vec![0.0; n];
                        bridge.mode_values(x, &mut v);
                        v[i].abs()
                    })
                    .fold(0.0, f64::max)
            })
            .collect();
        let (mut a, mut b) = (vec![0.0; n], vec![0.0; n]);
        let nodes = bridge.node_positions().to_vec();
        let span_scale = bridge.length() / 10.0;
        for &x in &nodes[1..nodes.len() - 1] {
            let d = 1e-9;
            bridge.mode_values(x - d, &mut a);
            bridge.mode_values(x + d, &mut b);
            for i in 0..n {
                assert!((a[i] - b[i]).abs() < 1e-7 * peak[i], "φ jump at {x}");
            }
            bridge.mode_slopes(x - d, &mut a);
            bridge.mode_slopes(x + d, &mut b);
            for i in 0..n {
                assert!((a[i] - b[i]).abs() < 1e-6 * peak[i] / span_scale, "φ' jump at {x}");
            }
        }
        // Derivatives at interior points of elements.
        let (mut lo, mut hi, mut mid) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        for pair in nodes.windows(2).step_by(3) {
            let x = pair[0] + 0.37 * (pair[1] - pair[0]);
            let d = 1e-4;
            bridge.mode_values(x - d, &mut lo);
            bridge.mode_values(x + d, &mut hi);
            bridge.mode_slopes(x, &mut mid);
            for i in 0..n {
                let fd = (hi[i] - lo[i]) / (2.0 * d);
                assert!((fd - mid[i]).abs() < 1e-6 * peak[i] / span_scale, "φ' at {x}");
            }
            bridge.mode_slopes(x - d, &mut lo);
            bridge.mode_slopes(x + d, &mut hi);
            bridge.mode_curvatures(x, &mut mid);
            for i in 0..n {
                let fd = (hi[i] - lo[i]) / (2.0 * d);
                assert!((fd - mid[i]).abs() < 1e-6 * peak[i] / (span_scale * span_scale), "φ'' at {x}");
            }
        }
    }
}

/// Off the deck every quantity is zero; x = L belongs to the last element (a spring
/// support moves, so φ(L) ≠ 0 with bearings; a rigid end gives φ(L) = 0 exactly).
#[test]
fn off_deck_and_ends() {
    let bridge = Bridge::build(&paper::example1_spec(Some(1e8))).unwrap();
    let n = bridge.mode_count();
    let mut out = vec![1.0; n];
    for x in [-1e-12, -5.0, 30.0 + 1e-9, 100.0, f64::NAN, f64::INFINITY] {
        for f in [Bridge::mode_values, Bridge::mode_slopes, Bridge::mode_curvatures] {
            out.fill(1.0);
            f(&bridge, x, &mut out);
            assert!(out.iter().all(|&v| v == 0.0), "x = {x}: {out:?}");
        }
        assert_eq!(bridge.modal_static_deflection(15.0, x), 0.0);
        assert_eq!(bridge.modal_static_moment(x, 15.0), 0.0);
    }
    bridge.mode_values(30.0, &mut out);
    assert!(out.iter().all(|&v| v.abs() > 0.0), "bearing end moves: {out:?}");
    // Symmetric beam: |φ(0)| = |φ(L)| to round-off.
    let mut left = vec![0.0; n];
    bridge.mode_values(0.0, &mut left);
    for i in 0..n {
        assert!((left[i].abs() - out[i].abs()).abs() < 1e-10 * left[i].abs());
    }
    let rigid = Bridge::build(&paper::example1_spec(None)).unwrap();
    rigid.mode_values(30.0, &mut out);
    assert!(out.iter().all(|&v| v == 0.0));
    assert_eq!(rigid.support_positions(), vec![0.0, 30.0]);
    let ex3 = Bridge::build(&paper::example3_spec()).unwrap();
    assert_eq!(ex3.support_positions(), vec![0.0, 24.0, 56.0, 80.0]);
    assert_eq!(ex3.length(), 80.0);
}

/// Stepped Example 2 under a unit load at the centre of the middle span. Reference:
/// Clapeyron's three-moment equation with flexibilities L/EI (20/EI side, 10/EI centre)
/// and the mid-span point-load term (3/8)·P·L²/(EI_centre) gives the support moments
/// M_B = M_C = −75/70 = −15/14 N·m per N (hogging) and, under the load, P·L/4 + M_B =
/// 5 − 15/14. Hermite elements are exact for loads at nodes (the moment diagram is
/// piecewise linear), so the tolerance is round-off, 1e-9 relative. At the support EI
/// doubles, w'' jumps, and the node value (mean of the sides) equals both one-sided
/// values because EI·w'' is continuous.
#[test]
fn moments_of_the_stepped_beam_match_three_moment_equation() {
    let bridge = Bridge::build(&paper::example2_spec()).unwrap();
    let load = 30.0;
    let support = -15.0 / 14.0;
    let under_load = 5.0 + support;
    let at = bridge.fe_static_moment(20.0, load);
    let left = bridge.fe_static_moment(20.0 - 1e-9, load);
    let right = bridge.fe_static_moment(20.0 + 1e-9, load);
    let peak = bridge.fe_static_moment(load, load);
    println!(
        "support moment: left {left:.6}, node {at:.6}, right {right:.6} (exact {support:.6}); under load {peak:.6} (exact {under_load:.6})"
    );
    for m in [at, left, right, bridge.fe_static_moment(40.0, load)] {
        assert!((m / support - 1.0).abs() < 1e-6, "{m} vs {support}");
    }
    assert!((at / support - 1.0).abs() < 1e-9);
    assert!((peak / under_load - 1.0).abs() < 1e-9);
    // The modal moment with the 4 kept modes is still hogging over the support.
    assert!(bridge.modal_static_moment(20.0, load) < 0.0);
}

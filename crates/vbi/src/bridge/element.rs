//! Hermite cubic beam element: shape functions, Gauss–Legendre quadrature and the
//! consistent element matrices with EI(x) and m(x) sampled at the Gauss points.
//!
//! Element DOFs, in order: `[w₁, θ₁, w₂, θ₂]` (w up, θ = dw/dx counter-clockwise),
//! on an element of length `h` with local coordinate ξ = (x − x₁)/h ∈ [0, 1].

/// Six-point Gauss–Legendre rule on [−1, 1]: (abscissa, weight). Exact for polynomials
/// up to degree 11: the consistent mass of a linearly varying m(x) has degree 7 and the
/// haunch of Example 3 (EI ∝ d³ with d quadratic) gives integrands of degree ≤ 8.
const GAUSS_LEGENDRE_6: [(f64, f64); 6] = [
    (-0.932_469_514_203_152, 0.171_324_492_379_170_3),
    (-0.661_209_386_466_264_5, 0.360_761_573_048_138_6),
    (-0.238_619_186_083_196_9, 0.467_913_934_572_691),
    (0.238_619_186_083_196_9, 0.467_913_934_572_691),
    (0.661_209_386_466_264_5, 0.360_761_573_048_138_6),
    (0.932_469_514_203_152, 0.171_324_492_379_170_3),
];

/// Gauss points mapped to ξ ∈ [0, 1] with their weights (summing to 1).
pub(crate) fn gauss_points_unit() -> impl Iterator<Item = (f64, f64)> {
    GAUSS_LEGENDRE_6.iter().map(|&(s, w)| (0.5 * (1.0 + s), 0.5 * w))
}

/// Hermite shape functions N(ξ) for an element of length `h`, m.
#[inline]
pub(crate) fn shape_values(xi: f64, h: f64) -> [f64; 4] {
    let xi2 = xi * xi;
    let xi3 = xi2 * xi;
    [1.0 - 3.0 * xi2 + 2.0 * xi3, h * (xi - 2.0 * xi2 + xi3), 3.0 * xi2 - 2.0 * xi3, h * (xi3 - xi2)]
}

/// dN/dx, 1/m (for the w entries) and dimensionless (θ entries).
#[inline]
pub(crate) fn shape_slopes(xi: f64, h: f64) -> [f64; 4] {
    let xi2 = xi * xi;
    [(6.0 * xi2 - 6.0 * xi) / h, 1.0 - 4.0 * xi + 3.0 * xi2, (6.0 * xi - 6.0 * xi2) / h, 3.0 * xi2 - 2.0 * xi]
}

/// d²N/dx², 1/m² (w entries) and 1/m (θ entries).
#[inline]
pub(crate) fn shape_curvatures(xi: f64, h: f64) -> [f64; 4] {
    [(12.0 * xi - 6.0) / (h * h), (6.0 * xi - 4.0) / h, (6.0 - 12.0 * xi) / (h * h), (6.0 * xi - 2.0) / h]
}

/// Consistent element stiffness and mass, 4×4 each, by Gauss quadrature.
///
/// `section(ξ)` returns `(EI, m)` at local coordinate ξ (N·m², kg/m).
pub(crate) fn element_matrices(h: f64, mut section: impl FnMut(f64) -> (f64, f64)) -> ([[f64; 4]; 4], [[f64; 4]; 4]) {
    let mut stiffness = [[0.0; 4]; 4];
    let mut mass = [[0.0; 4]; 4];
    for (xi, weight) in gauss_points_unit() {
        let (ei, m) = section(xi);
        let n = shape_values(xi, h);
        let b = shape_curvatures(xi, h);
        let dx = weight * h;
        for i in 0..4 {
            for j in 0..4 {
                stiffness[i][j] += ei * b[i] * b[j] * dx;
                mass[i][j] += m * n[i] * n[j] * dx;
            }
        }
    }
    (stiffness, mass)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Closed-form uniform Hermite element matrices (Przemieniecki, *Theory of Matrix
    /// Structural Analysis*, 1968, §11.7: k = EI/h³·[12, 6h, −12, 6h; …], consistent
    /// m = mh/420·[156, 22h, 54, −13h; …]). Tolerance 1e-12 relative: the 6-point rule is
    /// exact for these degree-2 and degree-6 integrands, leaving only round-off.
    #[test]
    fn uniform_element_matches_closed_form() {
        let (h, ei, m) = (1.7, 3.2e9, 1234.0);
        let (k, mm) = element_matrices(h, |_| (ei, m));
        let kc = [
            [12.0, 6.0 * h, -12.0, 6.0 * h],
            [6.0 * h, 4.0 * h * h, -6.0 * h, 2.0 * h * h],
            [-12.0, -6.0 * h, 12.0, -6.0 * h],
            [6.0 * h, 2.0 * h * h, -6.0 * h, 4.0 * h * h],
        ];
        let mc = [
            [156.0, 22.0 * h, 54.0, -13.0 * h],
            [22.0 * h, 4.0 * h * h, 13.0 * h, -3.0 * h * h],
            [54.0, 13.0 * h, 156.0, -22.0 * h],
            [-13.0 * h, -3.0 * h * h, -22.0 * h, 4.0 * h * h],
        ];
        for i in 0..4 {
            for j in 0..4 {
                let k_ref = ei / (h * h * h) * kc[i][j];
                let m_ref = m * h / 420.0 * mc[i][j];
                assert!((k[i][j] - k_ref).abs() <= 1e-12 * (ei / h), "k[{i}][{j}]");
                assert!((mm[i][j] - m_ref).abs() <= 1e-12 * m * h, "m[{i}][{j}]");
            }
        }
    }

    /// The 6-point rule integrates ξᵏ over [0, 1] exactly for k ≤ 11 (Gauss–Legendre:
    /// degree 2n − 1); round-off tolerance 1e-15.
    #[test]
    fn gauss_rule_is_exact_to_degree_eleven() {
        for k in 0..=11 {
            let sum: f64 = gauss_points_unit().map(|(xi, w)| w * xi.powi(k)).sum();
            assert!((sum - 1.0 / (k as f64 + 1.0)).abs() < 1e-15, "degree {k}: {sum}");
        }
        let sum12: f64 = gauss_points_unit().map(|(xi, w)| w * xi.powi(12)).sum();
        assert!((sum12 - 1.0 / 13.0).abs() > 1e-9, "degree 12 cannot be exact");
    }

    /// The shape functions interpolate nodal values and slopes (definition of the
    /// Hermite basis); derivatives checked against central differences (tolerance 1e-6,
    /// the O(δ²) truncation of a δ = 1e-4 difference on O(1) cubics).
    #[test]
    fn shape_functions_interpolate_and_differentiate() {
        let h = 2.5;
        let n0 = shape_values(0.0, h);
        let n1 = shape_values(1.0, h);
        assert_eq!(n0, [1.0, 0.0, 0.0, 0.0]);
        assert!((n1[2] - 1.0).abs() < 1e-15 && n1[0].abs() < 1e-15);
        assert!(n1[1].abs() < 1e-15 && n1[3].abs() < 1e-15);
        let s0 = shape_slopes(0.0, h);
        let s1 = shape_slopes(1.0, h);
        assert!((s0[1] - 1.0).abs() < 1e-15 && (s1[3] - 1.0).abs() < 1e-15);
        let d = 1e-4;
        for &xi in &[0.1, 0.37, 0.8] {
            let (a, b) = (shape_values(xi - d, h), shape_values(xi + d, h));
            let (sa, sb) = (shape_slopes(xi - d, h), shape_slopes(xi + d, h));
            let s = shape_slopes(xi, h);
            let c = shape_curvatures(xi, h);
            for k in 0..4 {
                assert!(((b[k] - a[k]) / (2.0 * d * h) - s[k]).abs() < 1e-6);
                assert!(((sb[k] - sa[k]) / (2.0 * d * h) - c[k]).abs() < 1e-6);
            }
        }
    }
}

//! Assembly of the free-DOF stiffness and consistent mass (banded), and the dense generalized
//! eigenproblem K φ = ω² M φ.

use nalgebra::{Cholesky, DMatrix, DVector, Dyn, SymmetricEigen};

use super::banded::{BandedCholesky, SymBanded};
use super::element::element_matrices;
use super::mesh::Mesh;
use super::{SectionProperties, Support};
use crate::error::VbiError;

/// Relative eigen-residual ‖Kφ − ω²Mφ‖ / (ω²‖Mφ‖) always accepted for a kept mode.
pub(crate) const MAX_EIGEN_RESIDUAL: f64 = 1e-6;

/// The residual is also accepted up to this multiple of its own rounding level,
/// ε·‖(|K| + ω²|M|)·|φ|‖/(ω²‖Mφ‖). Kφ of a smooth low mode is a fourth difference:
/// evaluating it loses ≈ ε·λ_max/λ₁ (1e-6 for 300 elements per span) however exact φ
/// is. A wrong or mixed mode (style.md's warning about eigen solvers on beam spectra)
/// gives residuals of order (λ_j − λ_i)/λ_i times the mixing, far above either bound.
pub(crate) const RESIDUAL_ROUNDING_FACTOR: f64 = 100.0;

/// Accept mode `c` (0-based) of the dense or the banded solver: `phi` M-normalized,
/// with `k_phi` = Kφ, `m_phi` = Mφ and `lambda` = φᵀKφ. Refuses ω² ≤ 0 (a mechanism)
/// and a relative residual ‖Kφ − ω²Mφ‖/(ω²‖Mφ‖) above [`MAX_EIGEN_RESIDUAL`] plus
/// [`RESIDUAL_ROUNDING_FACTOR`] times the rounding bound ε·‖|K||φ| + ω²|M||φ|‖/(ω²‖Mφ‖),
/// whose norm `abs_norm(phi, lambda)` gives; then turns φ so that its largest nodal w
/// (the leftmost of near-equal peaks among `w_dofs`) is positive. Returns the residual.
pub(crate) fn accept_mode(
    c: usize,
    phi: &mut DVector<f64>,
    k_phi: &DVector<f64>,
    m_phi: &DVector<f64>,
    lambda: f64,
    w_dofs: &[usize],
    abs_norm: impl FnOnce(&DVector<f64>, f64) -> f64,
) -> Result<f64, VbiError> {
    if !(lambda.is_finite() && lambda > 0.0) {
        return Err(VbiError::Bridge(format!("mode {} has ω² = {lambda:e}: the structure is a mechanism", c + 1)));
    }
    let scale = lambda * m_phi.norm();
    let residual = (k_phi - m_phi * lambda).norm() / scale;
    let rounding = f64::EPSILON * abs_norm(phi, lambda) / scale;
    let tolerance = MAX_EIGEN_RESIDUAL + RESIDUAL_ROUNDING_FACTOR * rounding;
    if residual.is_nan() || residual > tolerance {
        return Err(VbiError::Bridge(format!(
            "eigen-solution of mode {} is inaccurate: relative residual \
             ‖Kφ − ω²Mφ‖/(ω²‖Mφ‖) = {residual:.3e} exceeds {tolerance:.3e}",
            c + 1
        )));
    }
    let peak = w_dofs.iter().map(|&d| phi[d].abs()).fold(0.0, f64::max);
    let leading = w_dofs.iter().find(|&&d| phi[d].abs() >= (1.0 - 1e-6) * peak);
    if leading.is_some_and(|&d| phi[d] < 0.0) {
        phi.neg_mut();
    }
    Ok(residual)
}

/// Smallest Cholesky pivot of K relative to its diagonal entry (L_ii²/K_ii) that is not
/// taken as a mechanism. A rigid-body motion leaves a pivot of order machine epsilon; a
/// genuine soft bearing on a beam mesh leaves pivots many orders of magnitude above this.
const MECHANISM_PIVOT_RATIO: f64 = 1e-12;

/// Free-DOF FE matrices and DOF numbering.
#[derive(Debug, Clone)]
pub(crate) struct Assembly {
    /// Global DOF (2·node + {0: w, 1: θ}) → free index, `None` where a rigid support removes w.
    pub dof_map: Vec<Option<usize>>,
    /// Free stiffness, N/m, N, N·m (banded: half-bandwidth 3 on a Hermite mesh).
    pub stiffness: SymBanded,
    /// Free consistent mass, kg, kg·m, kg·m².
    pub mass: SymBanded,
}

fn section_ok(p: SectionProperties) -> bool {
    p.flexural_rigidity.is_finite()
        && p.flexural_rigidity > 0.0
        && p.mass_per_length.is_finite()
        && p.mass_per_length > 0.0
}

/// Both triangles of a band during assembly: row i holds (i, j) for |i − j| ≤ b at
/// offset j + b − i.
struct BandAccumulator {
    bandwidth: usize,
    data: Vec<f64>,
}

impl BandAccumulator {
    fn new(n: usize, bandwidth: usize) -> Self {
        Self { bandwidth, data: vec![0.0; n * (2 * bandwidth + 1)] }
    }

    #[inline]
    fn at(&mut self, i: usize, j: usize) -> &mut f64 {
        let b = self.bandwidth;
        &mut self.data[i * (2 * b + 1) + j + b - i]
    }

    /// The symmetric part (A + Aᵀ)/2, entry by entry as `(a_ij + a_ji)·0.5`: the same
    /// rounding as the dense `(&a + a.transpose()) * 0.5` the assembly used before.
    fn symmetrized(mut self, n: usize) -> SymBanded {
        let b = self.bandwidth;
        let mut out = SymBanded::zeros(n, b);
        for i in 0..n {
            for j in i.saturating_sub(b)..=i {
                let v = (*self.at(i, j) + *self.at(j, i)) * 0.5;
                *out.entry_mut(i, j) = v;
            }
        }
        out
    }
}

/// Assembles K and M over the free DOFs. Sections are checked at every Gauss point and
/// at both ends of every element.
pub(crate) fn assemble(mesh: &Mesh, supports: &[Support]) -> Result<Assembly, VbiError> {
    let node_count = mesh.nodes.len();
    let mut dof_map: Vec<Option<usize>> = vec![Some(0); 2 * node_count];
    for (support, &node) in supports.iter().zip(&mesh.support_nodes) {
        if support.vertical_stiffness.is_none() {
            dof_map[2 * node] = None;
        }
    }
    let mut free = 0;
    for slot in dof_map.iter_mut() {
        if slot.is_some() {
            *slot = Some(free);
            free += 1;
        }
    }
    // Half-bandwidth: the widest spread of free indices within one element (springs
    // only add to the diagonal).
    let bandwidth = (0..node_count.saturating_sub(1))
        .map(|e| {
            let dofs = (2 * e..2 * e + 4).filter_map(|g| dof_map[g]);
            let (lo, hi) = dofs.fold((usize::MAX, 0), |(lo, hi), d| (lo.min(d), hi.max(d)));
            hi.saturating_sub(lo)
        })
        .max()
        .unwrap_or(0);
    let mut stiffness = BandAccumulator::new(free, bandwidth);
    let mut mass = BandAccumulator::new(free, bandwidth);

    for (e, pair) in mesh.nodes.windows(2).enumerate() {
        let (x0, h) = (pair[0], pair[1] - pair[0]);
        let segment = &mesh.segments[mesh.element_segment[e]];
        let seg_len = segment.to - segment.from;
        let props = |xi: f64| {
            let x = x0 + xi * h;
            let t = ((x - segment.from) / seg_len).clamp(0.0, 1.0);
            (x, segment.section.at(t, x))
        };
        for xi in [0.0, 1.0] {
            let (x, p) = props(xi);
            if !section_ok(p) {
                return Err(bad_section(x, p));
            }
        }
        let mut bad = None;
        let (ke, me) = element_matrices(h, |xi| {
            let (x, p) = props(xi);
            if !section_ok(p) && bad.is_none() {
                bad = Some((x, p));
            }
            (p.flexural_rigidity, p.mass_per_length)
        });
        if let Some((x, p)) = bad {
            return Err(bad_section(x, p));
        }
        let dofs = [2 * e, 2 * e + 1, 2 * e + 2, 2 * e + 3].map(|g| dof_map[g]);
        for (i, di) in dofs.iter().enumerate() {
            let Some(di) = *di else { continue };
            for (j, dj) in dofs.iter().enumerate() {
                let Some(dj) = *dj else { continue };
                *stiffness.at(di, dj) += ke[i][j];
                *mass.at(di, dj) += me[i][j];
            }
        }
    }
    for (support, &node) in supports.iter().zip(&mesh.support_nodes) {
        if let (Some(k), Some(d)) = (support.vertical_stiffness, dof_map[2 * node]) {
            *stiffness.at(d, d) += k;
        }
        if let (Some(k), Some(d)) = (support.rotational_stiffness, dof_map[2 * node + 1]) {
            *stiffness.at(d, d) += k;
        }
    }
    // Exact symmetry (the element loops add identical terms, but keep it explicit).
    Ok(Assembly { dof_map, stiffness: stiffness.symmetrized(free), mass: mass.symmetrized(free) })
}

fn bad_section(x: f64, p: SectionProperties) -> VbiError {
    VbiError::Bridge(format!(
        "section at x = {x:.6} m has EI = {} N·m² and m = {} kg/m; both must be positive and \
         finite",
        p.flexural_rigidity, p.mass_per_length
    ))
}

fn mechanism(detail: String) -> VbiError {
    VbiError::Bridge(format!(
        "the stiffness matrix is singular: the supports allow a rigid-body motion \
         (mechanism; e.g. fewer than two vertical restraints); {detail}"
    ))
}

/// The smallest pivot ratio L_ii²/K_ii rejects a mechanism.
fn check_pivots(n: usize, pivot: impl Fn(usize) -> f64, diagonal: impl Fn(usize) -> f64) -> Result<(), VbiError> {
    let mut worst = (f64::INFINITY, 0);
    for i in 0..n {
        let l = pivot(i);
        let ratio = l * l / diagonal(i);
        if ratio.is_nan() || ratio < worst.0 {
            worst = (ratio, i);
        }
    }
    if worst.0.is_nan() || worst.0 < MECHANISM_PIVOT_RATIO {
        return Err(mechanism(format!("pivot ratio {:.3e} at free DOF {}", worst.0, worst.1)));
    }
    Ok(())
}

/// Factors K, rejecting mechanisms (singular or numerically singular K).
pub(crate) fn factor_stiffness(stiffness: &DMatrix<f64>) -> Result<Cholesky<f64, Dyn>, VbiError> {
    let chol = Cholesky::new(stiffness.clone()).ok_or_else(|| mechanism("Cholesky factorization failed".into()))?;
    let l = chol.l_dirty();
    check_pivots(stiffness.nrows(), |i| l[(i, i)], |i| stiffness[(i, i)])?;
    Ok(chol)
}

/// The banded counterpart of [`factor_stiffness`], with the same mechanism check.
pub(crate) fn factor_banded_stiffness(stiffness: &SymBanded) -> Result<BandedCholesky, VbiError> {
    let chol = stiffness.cholesky().ok_or_else(|| mechanism("Cholesky factorization failed".into()))?;
    check_pivots(stiffness.dim(), |i| chol.l_entry(i, i), |i| stiffness.diagonal(i))?;
    Ok(chol)
}

/// Dense free-DOF matrices with their DOF numbering, for [`solve_modes`].
pub(crate) struct DenseMatrices<'a> {
    /// Global DOF → free index.
    pub dof_map: &'a [Option<usize>],
    /// Free stiffness.
    pub stiffness: &'a DMatrix<f64>,
    /// Free consistent mass.
    pub mass: &'a DMatrix<f64>,
}

/// Kept modes of K φ = ω² M φ.
#[derive(Debug, Clone)]
pub(crate) struct Modes {
    /// ωᵢ², rad²/s², ascending.
    pub omega_squared: Vec<f64>,
    /// Mass-normalized shapes, one column per kept mode (free DOFs).
    pub shapes: DMatrix<f64>,
    /// Relative residual of each kept mode.
    pub residuals: Vec<f64>,
}

/// Dense generalized symmetric eigen-solve K v = λ M v: M = LLᵀ, A = L⁻¹KL⁻ᵀ,
/// symmetric QR (nalgebra), v = L⁻ᵀu. Returns the `count` lowest (λ, v), ascending.
pub(crate) fn dense_generalized_eigen(
    stiffness: &DMatrix<f64>,
    mass: &DMatrix<f64>,
    count: usize,
    what: &str,
) -> Result<(Vec<f64>, DMatrix<f64>), VbiError> {
    let n = mass.nrows();
    let not_pd = || VbiError::NotPositiveDefinite { what: what.into() };
    let l = Cholesky::new(mass.clone()).ok_or_else(not_pd)?.l();
    let x = l.solve_lower_triangular(stiffness).ok_or_else(not_pd)?;
    let a = l.solve_lower_triangular(&x.transpose()).ok_or_else(not_pd)?;
    let a = (&a + a.transpose()) * 0.5;
    let eigen = SymmetricEigen::try_new(a, f64::EPSILON, 1000 + 100 * n)
        .ok_or_else(|| VbiError::Bridge(format!("the {n}×{n} symmetric eigensolver did not converge")))?;
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&i, &j| eigen.eigenvalues[i].total_cmp(&eigen.eigenvalues[j]));
    let values = order[..count].iter().map(|&i| eigen.eigenvalues[i]).collect();
    let u = DMatrix::from_fn(n, count, |r, c| eigen.eigenvectors[(r, order[c])]);
    let vectors = l.tr_solve_lower_triangular(&u).ok_or_else(not_pd)?;
    Ok((values, vectors))
}

/// Kept modes: the dense solve of [`dense_generalized_eigen`] on the full FE matrices,
/// polished by one step of shifted subspace iteration with Rayleigh–Ritz
/// (X = (K + σM)⁻¹MΦ on a few more vectors than kept, then the small projected problem).
///
/// Why the polish: the dense solve determines eigenvalues to ≈ ε·λ_max absolutely, so
/// the low modes of a fine beam mesh (λ_max/λ₁ ≈ 7·N⁴ for N elements per span) carry
/// relative errors ≈ ε·λ_max/λ₁ (residual 2e-7 at N = 100). One shifted inverse-iteration step
/// damps every high-mode component by (λᵢ + σ)/(λⱼ + σ) and brings the residuals down to the
/// rounding level of their own evaluation.
///
/// Then φᵀMφ = 1, ω² is the Rayleigh quotient, and the largest nodal w (leftmost of
/// near-equal peaks) is made positive.
pub(crate) fn solve_modes(asm: &DenseMatrices<'_>, node_count: usize, count: usize) -> Result<Modes, VbiError> {
    let n = asm.mass.nrows();
    let subspace = n.min((2 * count).max(count + 8));
    let (rough_values, rough) = dense_generalized_eigen(asm.stiffness, asm.mass, subspace, "bridge mass matrix")?;
    // Shifted operator (K + σM)⁻¹M with σ = the largest kept ω²: it damps mode j
    // relative to mode i ≤ count by (λᵢ + σ)/(λⱼ + σ), and K + σM stays well conditioned
    // even when soft bearings make K nearly singular.
    let sigma = rough_values[count - 1].abs();
    let shifted = Cholesky::new(asm.stiffness + asm.mass * sigma)
        .ok_or_else(|| VbiError::NotPositiveDefinite { what: "shifted bridge stiffness K + σM".into() })?;
    let mut x = shifted.solve(&(asm.mass * &rough));
    // Unit M-norm columns keep the projected matrices well scaled.
    for mut col in x.column_iter_mut() {
        let norm = col.dot(&(asm.mass * &col)).sqrt();
        if norm > 0.0 && norm.is_finite() {
            col /= norm;
        }
    }
    let m_x = asm.mass * &x;
    let k_x = asm.stiffness * &x;
    let reduced_m = x.transpose() * &m_x;
    let reduced_k = x.transpose() * &k_x;
    let reduced_m = (&reduced_m + reduced_m.transpose()) * 0.5;
    let reduced_k = (&reduced_k + reduced_k.transpose()) * 0.5;
    let (_, q) =
        dense_generalized_eigen(&reduced_k, &reduced_m, count, "projected bridge mass matrix (subspace iteration)")?;
    let mut shapes = x * q;

    // Free indices of the w DOFs, left to right, for the sign convention.
    let (abs_k, abs_m) = (asm.stiffness.abs(), asm.mass.abs());
    let w_dofs: Vec<usize> = (0..node_count).filter_map(|j| asm.dof_map[2 * j]).collect();

    let mut omega_squared = Vec::with_capacity(count);
    let mut residuals = Vec::with_capacity(count);
    for c in 0..count {
        let mut phi: DVector<f64> = shapes.column(c).into_owned();
        let m_phi = asm.mass * &phi;
        let norm2 = phi.dot(&m_phi);
        if !(norm2.is_finite() && norm2 > 0.0) {
            return Err(VbiError::Bridge(format!("mode {} has a non-positive modal mass", c + 1)));
        }
        let scale = 1.0 / norm2.sqrt();
        phi *= scale;
        let m_phi = m_phi * scale;
        let k_phi = asm.stiffness * &phi;
        let lambda = phi.dot(&k_phi);
        let residual = accept_mode(c, &mut phi, &k_phi, &m_phi, lambda, &w_dofs, |phi, lambda| {
            let abs_phi = phi.abs();
            (&abs_k * &abs_phi + &abs_m * &abs_phi * lambda).norm()
        })?;
        shapes.set_column(c, &phi);
        omega_squared.push(lambda);
        residuals.push(residual);
    }
    Ok(Modes { omega_squared, shapes, residuals })
}

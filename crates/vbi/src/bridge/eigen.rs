//! The first eigenpairs of the banded FE problem K φ = ω² M φ, for decks too long for
//! the dense solve of [`super::fe`]: shift-invert Lanczos (σ = 0) on the banded factor
//! of K, made once at build, with inverse subspace iteration as its fallback.
//!
//! Lanczos on K⁻¹M in the M-inner product with full reorthogonalization (Ericsson &
//! Ruhe 1980; Parlett, *The Symmetric Eigenvalue Problem*, 1998, ch. 13) builds an
//! M-orthonormal Krylov basis Q and the tridiagonal T = QᵀMK⁻¹MQ one vector at a time;
//! every [`LANCZOS_CHECK_EVERY`] vectors the eigenvalues of T and the last row of its
//! eigenvectors (one O(size²) QL sweep) give the residual estimates of the Ritz pairs,
//! and the basis stops growing once the k wanted ones are below [`LANCZOS_TOLERANCE`].
//! Each vector costs one banded solve and O(n·size) for the reorthogonalization. A
//! Rayleigh–Ritz step with K and M on the k converged Ritz vectors Q s then gives the
//! modes: it separates close frequencies from K itself, where T carries the rounding of
//! the solves. The 100-span viaduct's 50 modes (n = 3901, frequencies as close as
//! 0.03 %) take 128 vectors and 0.07 s for the whole `vbi modes` process, where the
//! dense solve takes minutes. Like ARPACK's, single-vector Lanczos finds one vector of
//! an exactly repeated eigenvalue (a second copy only late, through rounding); the
//! modes of a beam over point supports are simple but for special span ratios.
//!
//! If the basis reaches max(4k, k + 100) vectors first, its p = max(2k, k + 8) leading
//! Ritz vectors start inverse subspace iteration with Rayleigh–Ritz (Bathe, *Finite
//! Element Procedures*, 2nd ed. 2014, §11.6): X̄ = K⁻¹MX, the projected problem
//! (X̄ᵀKX̄) q = λ (X̄ᵀMX̄) q solved densely, X = X̄Q, until the shapes stop changing.
//! Either way the kept vectors get the dense solver's finish: φᵀMφ = 1, ω² the Rayleigh
//! quotient, the residual check and the sign convention.

use nalgebra::{DMatrix, DVector};

use super::banded::{BandedCholesky, SymBanded};
use super::fe::{Assembly, Modes, accept_mode, dense_generalized_eigen};
use crate::error::VbiError;

/// Convergence: the largest change of a kept (unit-norm, sign-aligned) Ritz vector
/// between two steps, in the 2-norm. Mode i's error after the step is about its change
/// times λᵢ/λ_{p+1}/(1 − λᵢ/λ_{p+1}); 1e-12 leaves the shapes within ≈1e-11 of the
/// exact discrete modes unless λ_k/λ_{p+1} > 0.99.
const VECTOR_TOLERANCE: f64 = 1e-12;

/// Steps after which the iteration gives up.
const MAX_STEPS: usize = 2000;

/// Accepted change of a stagnating iteration: one whose change no longer halves from
/// step to step has reached its rounding floor (≈5e-11 on the 100-span viaduct, whose
/// 50 kept frequencies have neighbours as close as 0.03 %) and stops there.
const STAGNATION_TOLERANCE: f64 = 1e-9;

/// Steps without progress after which the iteration stops at its rounding floor
/// whatever the change: the smallest change seen has not fallen by 10 % in this many
/// steps. A fine mesh's floor is far above [`STAGNATION_TOLERANCE`] (2 spans × 1499
/// elements, 6000 DOFs: ≈2.5e-6, from ε·λ_max/λ₁ of K⁻¹M), while a slow geometric
/// convergence (λ_k/λ_{p+1} = 0.99) still gains 18 % in 20 steps. The residual check
/// of the result decides whether the floor is good enough.
const STALL_STEPS: usize = 20;

/// A reproducible start block: xorshift64* values in [−1, 1) (no global RNG; a fixed
/// seed keeps every build of the same bridge bit-identical).
fn start_block(n: usize, p: usize) -> DMatrix<f64> {
    let mut state: u64 = 0x9E37_79B9_7F4A_7C15;
    DMatrix::from_fn(n, p, |_, _| {
        state ^= state >> 12;
        state ^= state << 25;
        state ^= state >> 27;
        let bits = state.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11;
        bits as f64 / (1u64 << 52) as f64 - 1.0
    })
}

/// Lanczos vectors between two convergence checks of the Ritz values (each check is
/// one O(size²) QL sweep of the tridiagonal T, values and last eigenvector row only).
const LANCZOS_CHECK_EVERY: usize = 4;

/// Accepted residual estimate |β·s_last,i| of a kept Ritz pair of K⁻¹M, relative to its
/// value θᵢ = 1/λᵢ. The error of the Ritz vector is about this over the relative gap
/// to the neighbouring θ: 1e-14 leaves the 100-span viaduct's shapes (neighbours
/// 6e-4 apart in λ) within ≈2e-11 of the exact discrete modes, and its frequencies
/// (errors quadratic in the vector's) at rounding level.
const LANCZOS_TOLERANCE: f64 = 1e-14;

/// Shift-invert Lanczos on K⁻¹M (σ = 0) in the M-inner product with full
/// reorthogonalization by two classical Gram–Schmidt passes (Ericsson & Ruhe 1980;
/// Parlett, *The Symmetric Eigenvalue Problem*, 1998, ch. 13): the M-orthonormal basis
/// Q = [q₀ … q_{size−1}] of the Krylov space and the tridiagonal T = QᵀM K⁻¹M Q
/// (diagonal `alpha`, off-diagonal `beta`), whose eigenpairs (θ, s) give the Ritz pairs
/// (1/θ, Q s) of K φ = λ M φ.
struct Lanczos {
    /// Order of K and M.
    n: usize,
    /// The basis, column-major, n values per vector, `size` vectors.
    basis: Vec<f64>,
    /// Diagonal of T, `size` values.
    alpha: Vec<f64>,
    /// Off-diagonal of T: `beta[j]` couples q_j and q_{j+1}; `beta[size − 1]` is the
    /// M-norm of the remainder after the last vector (the residual scale of every Ritz
    /// pair), `size` values.
    beta: Vec<f64>,
    /// Whether the `count` wanted Ritz pairs passed [`LANCZOS_TOLERANCE`] (or the Krylov
    /// space became invariant with at least `count` vectors, so they are exact).
    converged: bool,
}

impl Lanczos {
    /// Runs until the `count` largest Ritz values θ have residual estimates
    /// |β·s_last,i| ≤ [`LANCZOS_TOLERANCE`]·θᵢ, the Krylov space is invariant, or the
    /// basis holds `limit` vectors.
    fn run(m: &SymBanded, factor: &BandedCholesky, count: usize, limit: usize) -> Self {
        let n = m.dim();
        let mut basis = Vec::with_capacity(n * limit);
        let (mut alpha, mut beta) = (Vec::with_capacity(limit), Vec::with_capacity(limit));
        let mut w = start_block(n, 1).as_slice().to_vec();
        let mut m_w = vec![0.0; n];
        let mut coefficients = vec![0.0; limit];
        let mut norm = m_norm(m, &w, &mut m_w);
        let mut converged = false;
        for j in 0..limit {
            // q_j = w/β and M q_j, then w = K⁻¹ M q_j.
            basis.extend(w.iter().map(|v| v / norm));
            for (mw, v) in m_w.iter_mut().zip(&mut w) {
                *v = *mw / norm;
            }
            factor.solve_in_place(&mut w);
            // Two passes of w −= Q (QᵀM w); the first gives α_j (and β_{j−1}, ignored
            // as T is symmetric), the second only corrects rounding.
            let c = &mut coefficients[..=j];
            let mut a = 0.0;
            for _ in 0..2 {
                m.mul_vec(&w, &mut m_w);
                gram_schmidt_pass(&basis, n, &m_w, c, &mut w);
                a += c[j];
            }
            alpha.push(a);
            norm = m_norm(m, &w, &mut m_w);
            beta.push(norm);
            let size = j + 1;
            let scale = alpha.iter().fold(0.0_f64, |s, a| s.max(a.abs()));
            let invariant = norm.is_nan() || norm <= f64::EPSILON * scale;
            if invariant {
                // An invariant Krylov space: its Ritz pairs are exact.
                converged = size >= count && norm.is_finite();
                break;
            }
            let check = size >= count && (size % LANCZOS_CHECK_EVERY == 0 || size == limit);
            if check && ritz_converged(&alpha, &beta, count) {
                converged = true;
                break;
            }
        }
        Self { n, basis, alpha, beta, converged }
    }

    /// Vectors in the basis.
    fn size(&self) -> usize {
        self.alpha.len()
    }

    /// The Ritz vectors Q s of the `wanted` largest θ (the lowest λ), largest θ first,
    /// n × min(wanted, size).
    fn ritz_vectors(&self, wanted: usize) -> Result<DMatrix<f64>, VbiError> {
        let size = self.size();
        let (values, vectors) = tridiagonal_eigen(&self.alpha, &self.beta[..size - 1], size)
            .ok_or_else(|| VbiError::Bridge(format!("the {size}×{size} Lanczos eigenproblem did not converge")))?;
        let order = descending(&values);
        let keep = wanted.min(size);
        let s = DMatrix::from_fn(size, keep, |r, c| vectors[r * size + order[c]]);
        let q = nalgebra::DMatrixView::from_slice(&self.basis, self.n, size);
        Ok(q * s)
    }
}

/// √(vᵀMv), with `m_v` = M v on return.
fn m_norm(m: &SymBanded, v: &[f64], m_v: &mut [f64]) -> f64 {
    m.mul_vec(v, m_v);
    dot(v, m_v).sqrt()
}

/// One classical Gram–Schmidt pass w −= Q c with c = Qᵀz (z = M w: the M-inner
/// product), Q the column-major block `q` of n rows and `c.len()` columns. (An AVX2
/// build of these loops was no faster: they stream Q from the cache.)
fn gram_schmidt_pass(q: &[f64], n: usize, z: &[f64], c: &mut [f64], w: &mut [f64]) {
    project(q, n, z, c);
    subtract(q, n, c, w);
}

/// aᵀb, summed in eight interleaved partial sums (a fixed order: the same bits every run).
#[inline]
fn dot(a: &[f64], b: &[f64]) -> f64 {
    let mut acc = [0.0; 8];
    let (chunks_a, chunks_b) = (a.chunks_exact(8), b.chunks_exact(8));
    let mut tail = 0.0;
    for (x, y) in chunks_a.remainder().iter().zip(chunks_b.remainder()) {
        tail += x * y;
    }
    for (x, y) in chunks_a.zip(chunks_b) {
        for l in 0..8 {
            acc[l] += x[l] * y[l];
        }
    }
    ((acc[0] + acc[4]) + (acc[1] + acc[5])) + ((acc[2] + acc[6]) + (acc[3] + acc[7])) + tail
}

/// c_j = q_jᵀ z for the columns q_j of the column-major block `q` (n rows, `c.len()`
/// columns).
fn project(q: &[f64], n: usize, z: &[f64], c: &mut [f64]) {
    for (cj, column) in c.iter_mut().zip(q.chunks_exact(n)) {
        *cj = dot(column, z);
    }
}

/// w −= Q c for the column-major block `q` (n rows, `c.len()` columns), four columns
/// per sweep over w.
fn subtract(q: &[f64], n: usize, c: &[f64], w: &mut [f64]) {
    let mut columns = q.chunks_exact(n).zip(c);
    loop {
        match (columns.next(), columns.next(), columns.next(), columns.next()) {
            (Some((q0, &c0)), Some((q1, &c1)), Some((q2, &c2)), Some((q3, &c3))) => {
                for i in 0..n {
                    w[i] -= (q0[i] * c0 + q1[i] * c1) + (q2[i] * c2 + q3[i] * c3);
                }
            }
            rest => {
                for (qj, &cj) in [rest.0, rest.1, rest.2].into_iter().flatten() {
                    for (wi, qi) in w.iter_mut().zip(qj) {
                        *wi -= qi * cj;
                    }
                }
                break;
            }
        }
    }
}

/// Indices of `values`, largest first.
fn descending(values: &[f64]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..values.len()).collect();
    order.sort_by(|&a, &b| values[b].total_cmp(&values[a]));
    order
}

/// Whether the `count` largest eigenvalues θ of the tridiagonal T (diagonal `alpha`,
/// off-diagonal `beta[..size − 1]`, residual scale `beta[size − 1]`) have residual
/// estimates |β·s_last| ≤ [`LANCZOS_TOLERANCE`]·θ.
fn ritz_converged(alpha: &[f64], beta: &[f64], count: usize) -> bool {
    let size = alpha.len();
    let Some((values, last_row)) = tridiagonal_eigen(alpha, &beta[..size - 1], 1) else {
        return false;
    };
    let residual_scale = beta[size - 1];
    descending(&values)
        .into_iter()
        .take(count)
        .all(|i| (residual_scale * last_row[i]).abs() <= LANCZOS_TOLERANCE * values[i].abs())
}

/// Eigenvalues of the symmetric tridiagonal matrix with diagonal `diagonal` (order n)
/// and off-diagonal `off` (n − 1 values), and the last `rows` rows of its orthogonal
/// eigenvector matrix (row-major, `rows` × n; column i belongs to eigenvalue i). Implicit
/// QL with Wilkinson shifts (EISPACK `tql2`, as in JAMA), on the matrix scaled by a power
/// of two to a largest diagonal entry in [1, 2) (exact, and `√(a² + b²)` then needs no
/// `hypot`); `None` if an eigenvalue takes more than 30 sweeps. Cost O(n²) for the
/// values plus O(rows·n²) for the rows.
fn tridiagonal_eigen(diagonal: &[f64], off: &[f64], rows: usize) -> Option<(Vec<f64>, Vec<f64>)> {
    let n = diagonal.len();
    let rows = rows.min(n);
    let largest = diagonal.iter().chain(off).fold(0.0_f64, |s, v| s.max(v.abs()));
    if !(largest > 0.0 && largest.is_finite()) {
        return None;
    }
    let exponent = largest.log2().floor() as i32;
    let (scale, unscale) = (2f64.powi(-exponent), 2f64.powi(exponent));
    let mut d: Vec<f64> = diagonal.iter().map(|v| v * scale).collect();
    let mut e: Vec<f64> = off.iter().map(|v| v * scale).chain(std::iter::once(0.0)).collect();
    let mut z = vec![0.0; rows * n];
    for r in 0..rows {
        z[r * n + n - rows + r] = 1.0;
    }
    let (mut f, mut tst1) = (0.0_f64, 0.0_f64);
    for l in 0..n {
        tst1 = tst1.max(d[l].abs() + e[l].abs());
        let mut m = l;
        while m < n && e[m].abs() > f64::EPSILON * tst1 {
            m += 1;
        }
        if m > l {
            let mut sweeps = 0;
            loop {
                sweeps += 1;
                if sweeps > 30 {
                    return None;
                }
                // The Wilkinson shift from the leading 2 × 2 block.
                let mut g = d[l];
                let mut p = (d[l + 1] - g) / (2.0 * e[l]);
                let mut r = (p * p + 1.0).sqrt();
                if p < 0.0 {
                    r = -r;
                }
                d[l] = e[l] / (p + r);
                d[l + 1] = e[l] * (p + r);
                let dl1 = d[l + 1];
                let mut h = g - d[l];
                for di in &mut d[l + 2..] {
                    *di -= h;
                }
                f += h;
                // One implicit QL sweep from m up to l.
                p = d[m];
                let (mut c, mut c2, mut c3) = (1.0, 1.0, 1.0);
                let el1 = e[l + 1];
                let (mut s, mut s2) = (0.0, 0.0);
                for i in (l..m).rev() {
                    c3 = c2;
                    c2 = c;
                    s2 = s;
                    g = c * e[i];
                    h = c * p;
                    r = (p * p + e[i] * e[i]).sqrt();
                    e[i + 1] = s * r;
                    s = e[i] / r;
                    c = p / r;
                    p = c * d[i] - s * g;
                    d[i + 1] = h + s * (c * g + s * d[i]);
                    for row in z.chunks_exact_mut(n) {
                        let h = row[i + 1];
                        row[i + 1] = s * row[i] + c * h;
                        row[i] = c * row[i] - s * h;
                    }
                }
                p = -s * s2 * c3 * el1 * e[l] / dl1;
                e[l] = s * p;
                d[l] = c * p;
                if e[l].abs() <= f64::EPSILON * tst1 {
                    break;
                }
            }
        }
        d[l] += f;
        e[l] = 0.0;
    }
    for v in &mut d {
        *v *= unscale;
    }
    Some((d, z))
}

/// The `keep` lowest Ritz vectors X q of K φ = λ M φ on the span of the columns of `x`
/// (n × p): the projected problem (XᵀKX) q = λ (XᵀMX) q, symmetrized and solved densely.
fn rayleigh_ritz(asm: &Assembly, x: DMatrix<f64>, keep: usize) -> Result<DMatrix<f64>, VbiError> {
    let x_t = x.transpose();
    let reduced_k = &x_t * asm.stiffness.mul_mat(&x);
    let reduced_m = &x_t * asm.mass.mul_mat(&x);
    let reduced_k = (&reduced_k + reduced_k.transpose()) * 0.5;
    let reduced_m = (&reduced_m + reduced_m.transpose()) * 0.5;
    let (_, q) = dense_generalized_eigen(&reduced_k, &reduced_m, keep, "projected bridge mass matrix (Rayleigh–Ritz)")?;
    Ok(x * q)
}

/// Scales every column of `x` to unit M-norm.
fn m_normalize(mass: &SymBanded, x: &mut DMatrix<f64>) {
    let mx = mass.mul_mat(x);
    for c in 0..x.ncols() {
        let norm = x.column(c).dot(&mx.column(c)).sqrt();
        if norm > 0.0 && norm.is_finite() {
            x.column_mut(c).unscale_mut(norm);
        }
    }
}

/// Kept modes from the banded matrices, with the factor of K (σ = 0: K is positive
/// definite once the mechanism check has passed). The kept vectors are finished as in
/// the dense solve: φᵀMφ = 1, ω² the Rayleigh quotient, the residual check, and the
/// largest nodal w (leftmost of near-equal peaks) positive.
pub(crate) fn solve_modes_banded(
    asm: &Assembly,
    factor: &BandedCholesky,
    node_count: usize,
    count: usize,
) -> Result<Modes, VbiError> {
    let n = asm.stiffness.dim();
    let p = n.min((2 * count).max(count + 8));
    solve_modes_banded_with_limit(asm, factor, node_count, count, n.min((4 * count).max(count + 100)).max(p))
}

/// [`solve_modes_banded`] with at most `lanczos_limit` Lanczos vectors (at least p =
/// min(n, max(2k, k + 8)), the subspace iteration's block) before the fallback.
fn solve_modes_banded_with_limit(
    asm: &Assembly,
    factor: &BandedCholesky,
    node_count: usize,
    count: usize,
    lanczos_limit: usize,
) -> Result<Modes, VbiError> {
    let m = &asm.mass;
    let n = m.dim();
    let p = n.min((2 * count).max(count + 8));
    let lanczos_limit = lanczos_limit.min(n).max(p);
    let lanczos = Lanczos::run(m, factor, count, lanczos_limit);
    if lanczos.converged {
        // Rayleigh–Ritz with K and M on the converged Ritz vectors, as the dense solve
        // ends: it separates the clustered modes within their (accurate) subspace from K
        // itself, where T carries the rounding of the solves. On the 100-span viaduct
        // this takes the largest error of a shape along a neighbouring mode (from
        // residuals in extended precision) from 1.3e-10 to 1.4e-11.
        let ritz = lanczos.ritz_vectors(count)?;
        return finish(asm, node_count, rayleigh_ritz(asm, ritz, count)?);
    }
    // The Lanczos basis reached its limit first: its p leading Ritz vectors start the
    // subspace iteration.
    let mut x = lanczos.ritz_vectors(p)?;
    let keep = x.ncols();
    if keep < p {
        // An invariant subspace smaller than p (tiny models): fill with random vectors
        // (not the first one of the start block: that one started the Lanczos basis).
        x = x.resize_horizontally(p, 0.0);
        let extra = start_block(n, p - keep + 1);
        x.columns_mut(keep, p - keep).copy_from(&extra.columns(1, p - keep));
    }
    m_normalize(m, &mut x);
    subspace_iteration(asm, factor, node_count, count, x)
}

/// Inverse subspace iteration with Rayleigh–Ritz from the M-normalized start block `x`
/// (n × p), until the kept shapes stop changing, then [`finish`].
fn subspace_iteration(
    asm: &Assembly,
    factor: &BandedCholesky,
    node_count: usize,
    count: usize,
    mut x: DMatrix<f64>,
) -> Result<Modes, VbiError> {
    let m = &asm.mass;
    let p = x.ncols();
    let mut previous: Option<DMatrix<f64>> = Some(x.clone());
    let mut last_change = f64::INFINITY;
    let (mut best_change, mut best_step) = (f64::INFINITY, 0);
    for step in 0.. {
        let mut xb = factor.solve_mat(&m.mul_mat(&x));
        // Unit M-norm columns keep the projected matrices well scaled (the raw columns
        // of K⁻¹MX shrink as 1/λᵢ).
        m_normalize(m, &mut xb);
        x = rayleigh_ritz(asm, xb, p)?;
        let change = previous.as_ref().map_or(f64::INFINITY, |old| {
            (0..count)
                .map(|c| {
                    let (a, b) = (x.column(c), old.column(c));
                    let scale = a.norm().max(f64::MIN_POSITIVE);
                    (a - b).norm().min((a + b).norm()) / scale
                })
                .fold(0.0, f64::max)
        });
        if change <= VECTOR_TOLERANCE || (change <= STAGNATION_TOLERANCE && change >= 0.5 * last_change) {
            break;
        }
        if change < 0.9 * best_change {
            (best_change, best_step) = (change, step);
        } else if step - best_step >= STALL_STEPS {
            break;
        }
        if step >= MAX_STEPS {
            return Err(VbiError::Bridge(format!(
                "the banded subspace iteration for {count} modes did not converge in {MAX_STEPS} steps \
                 (last change of a mode shape {change:.3e})"
            )));
        }
        last_change = change;
        previous = Some(x.clone());
    }
    finish(asm, node_count, x.columns(0, count).into_owned())
}

/// Normalization, Rayleigh quotients, residual check and sign convention of the kept
/// vectors (the banded counterpart of the dense finish in [`super::fe::solve_modes`]).
fn finish(asm: &Assembly, node_count: usize, mut shapes: DMatrix<f64>) -> Result<Modes, VbiError> {
    let (k, m) = (&asm.stiffness, &asm.mass);
    let n = k.dim();
    let count = shapes.ncols();
    let w_dofs: Vec<usize> = (0..node_count).filter_map(|j| asm.dof_map[2 * j]).collect();
    let mut omega_squared = Vec::with_capacity(count);
    let mut residuals = Vec::with_capacity(count);
    let (mut m_phi, mut k_phi) = (DVector::zeros(n), DVector::zeros(n));
    let (mut abs_k_phi, mut abs_m_phi) = (DVector::zeros(n), DVector::zeros(n));
    for c in 0..count {
        let mut phi: DVector<f64> = shapes.column(c).into_owned();
        m.mul_vec(phi.as_slice(), m_phi.as_mut_slice());
        let norm2 = phi.dot(&m_phi);
        if !(norm2.is_finite() && norm2 > 0.0) {
            return Err(VbiError::Bridge(format!("mode {} has a non-positive modal mass", c + 1)));
        }
        let scale = 1.0 / norm2.sqrt();
        phi *= scale;
        m_phi *= scale;
        k.mul_vec(phi.as_slice(), k_phi.as_mut_slice());
        let lambda = phi.dot(&k_phi);
        let residual = accept_mode(c, &mut phi, &k_phi, &m_phi, lambda, &w_dofs, |phi, lambda| {
            let abs_phi = phi.abs();
            k.abs_mul_vec(abs_phi.as_slice(), abs_k_phi.as_mut_slice());
            m.abs_mul_vec(abs_phi.as_slice(), abs_m_phi.as_mut_slice());
            (&abs_k_phi + &abs_m_phi * lambda).norm()
        })?;
        shapes.set_column(c, &phi);
        omega_squared.push(lambda);
        residuals.push(residual);
    }
    Ok(Modes { omega_squared, shapes, residuals })
}

#[cfg(test)]
mod tests {
    use super::super::{BridgeSpec, DampingModel, SectionProperties, SectionVariation, Segment, Support, fe, mesh};
    use super::*;

    /// `spans` × 30 m, 20 elements per span, EI = 9.6e9 N·m², m = 1.5e4 kg/m, rigid
    /// supports (the suite's viaduct).
    fn viaduct(spans: usize, modes: usize) -> BridgeSpec {
        BridgeSpec {
            spans: vec![30.0; spans],
            segments: vec![Segment {
                from: 0.0,
                to: 30.0 * spans as f64,
                section: SectionVariation::Uniform(SectionProperties {
                    flexural_rigidity: 9.6e9,
                    mass_per_length: 1.5e4,
                }),
            }],
            supports: vec![Support::default(); spans + 1],
            elements_per_span: 20,
            modes,
            damping: DampingModel::default(),
        }
    }

    /// The QL solver of T against nalgebra's dense symmetric eigensolver on a 40 × 40
    /// tridiagonal matrix with entries of order 1e-3 (a Lanczos T's scale): eigenvalues
    /// to 1e-13 of the largest, and each returned row the matching row of an
    /// orthonormal eigenvector matrix (T Z = Z Λ and ZᵀZ = I to 1e-13).
    #[test]
    fn tridiagonal_eigen_matches_dense() {
        let n = 40;
        let diagonal: Vec<f64> = (0..n).map(|i| 1e-3 * (1.0 + (i as f64 * 0.7).sin().abs())).collect();
        let off: Vec<f64> = (0..n - 1).map(|i| 3e-4 * (i as f64 * 1.3).cos()).collect();
        let t = DMatrix::from_fn(n, n, |r, c| match r.abs_diff(c) {
            0 => diagonal[r],
            1 => off[r.min(c)],
            _ => 0.0,
        });
        let (values, z) = tridiagonal_eigen(&diagonal, &off, n).expect("converges");
        let mut expected: Vec<f64> = nalgebra::SymmetricEigen::new(t.clone()).eigenvalues.iter().copied().collect();
        expected.sort_by(f64::total_cmp);
        let mut got = values.clone();
        got.sort_by(f64::total_cmp);
        let scale = expected.iter().fold(0.0_f64, |s, v| s.max(v.abs()));
        for (g, e) in got.iter().zip(&expected) {
            assert!((g - e).abs() < 1e-13 * scale, "eigenvalue {g} vs {e}");
        }
        let z = DMatrix::from_row_slice(n, n, &z);
        let lambda = DMatrix::from_diagonal(&DVector::from_vec(values.clone()));
        assert!((&t * &z - &z * lambda).amax() < 1e-13 * scale, "T Z ≠ Z Λ");
        assert!((z.transpose() * &z - DMatrix::identity(n, n)).amax() < 1e-13, "Z not orthonormal");
        // The last row alone is the last row of the full solve.
        let (values_1, last_row) = tridiagonal_eigen(&diagonal, &off, 1).expect("converges");
        assert_eq!(values_1, values);
        assert_eq!(last_row.as_slice(), z.row(n - 1).iter().copied().collect::<Vec<_>>().as_slice());
    }

    /// The subspace-iteration fallback (the Lanczos basis capped at p = 40 vectors,
    /// too few to converge 20 modes of a 10-span viaduct to 1e-14) gives the modes of
    /// the converged Lanczos path: frequencies to 1e-10 relative and shapes to 1e-8 of
    /// their peak (the fallback stops when a shape changes by less than 1e-12 between
    /// steps, ≈1e-11 from the exact discrete mode, or at its rounding floor).
    #[test]
    fn subspace_fallback_matches_lanczos() {
        let spec = viaduct(10, 20);
        let mesh = mesh::validate_and_mesh(&spec).unwrap();
        let asm = fe::assemble(&mesh, &spec.supports).unwrap();
        let factor = fe::factor_banded_stiffness(&asm.stiffness).unwrap();
        let nodes = mesh.nodes.len();
        let converged = solve_modes_banded(&asm, &factor, nodes, 20).unwrap();
        let limited = Lanczos::run(&asm.mass, &factor, 20, 40);
        assert!(!limited.converged, "40 vectors should not converge 20 modes here");
        let fallback = solve_modes_banded_with_limit(&asm, &factor, nodes, 20, 40).unwrap();
        for (i, (a, b)) in converged.omega_squared.iter().zip(&fallback.omega_squared).enumerate() {
            assert!((a - b).abs() < 1e-10 * a, "mode {}: ω² {a} vs {b}", i + 1);
        }
        for c in 0..20 {
            let (a, b) = (converged.shapes.column(c), fallback.shapes.column(c));
            assert!((a - b).amax() < 1e-8 * a.amax(), "mode {} shape", c + 1);
        }
    }
}

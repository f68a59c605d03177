//! The first eigenpairs of the banded FE problem K φ = ω² M φ by inverse subspace
//! iteration with Rayleigh–Ritz (Bathe, *Finite Element Procedures*, 2nd ed. 2014,
//! §11.6), for decks too long for the dense solve of [`super::fe`].
//!
//! Each step is X̄ = K⁻¹MX (one banded factor of K, made once at build), then the
//! projected problem (X̄ᵀKX̄) q = λ (X̄ᵀMX̄) q on the p-vector subspace, solved densely,
//! and X = X̄Q. Mode i converges as (λᵢ/λ_{p+1})ʲ after j steps; p = max(2k, k + 8)
//! for k kept modes. Cost per step O(n·b·p + n·p² + p³). The start block comes from
//! shift-invert Lanczos on the same factor (`lanczos_start`), so that a few steps
//! suffice even when λ_k/λ_{p+1} is close to 1: the 100-span viaduct's 50 modes
//! (n = 3901, p = 100) take a fraction of a second where the dense solve takes
//! minutes. Clustered frequencies (the first mode group of a many-span deck) are no
//! difficulty for the Rayleigh–Ritz step: it separates them exactly within the
//! subspace, and the vectors come out M-orthonormal.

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

/// Ritz vector count check interval and accepted relative residual estimate of the
/// Lanczos start (the subspace iteration that follows does the final convergence).
const LANCZOS_CHECK_EVERY: usize = 10;
const LANCZOS_TOLERANCE: f64 = 1e-10;

/// A start block for the subspace iteration: the `p` leading Ritz vectors of
/// shift-invert Lanczos on K⁻¹M (M-inner product, full reorthogonalization by two
/// classical Gram–Schmidt passes; Ericsson & Ruhe 1980). The Krylov basis grows until
/// the `count` wanted Ritz values have residual estimates |β_j s_ji| below
/// [`LANCZOS_TOLERANCE`] of their value, or to max(4·count, count + 100) vectors. This
/// brings the subspace iteration's start within a few steps of convergence, which
/// matters for clustered spectra where λ_k/λ_{p+1} is close to 1.
fn lanczos_start(
    k: &SymBanded,
    m: &SymBanded,
    factor: &BandedCholesky,
    count: usize,
    p: usize,
) -> Result<DMatrix<f64>, VbiError> {
    let n = k.dim();
    let limit = n.min((4 * count).max(count + 100)).max(p);
    let mut q = DMatrix::<f64>::zeros(n, limit);
    let mut mq = DMatrix::<f64>::zeros(n, limit);
    let mut h = DMatrix::<f64>::zeros(limit, limit);
    let v = start_block(n, 1).column(0).into_owned();
    let mut mv = DVector::zeros(n);
    let m_norm = |v: &DVector<f64>, mv: &mut DVector<f64>| {
        m.mul_vec(v.as_slice(), mv.as_mut_slice());
        v.dot(mv).sqrt()
    };
    let norm = m_norm(&v, &mut mv);
    q.set_column(0, &(&v / norm));
    mq.set_column(0, &(&mv / norm));
    let mut size = limit;
    for j in 0..limit {
        // w = K⁻¹ M q_j, then two passes of w −= Q (MQ)ᵀ w.
        let mut w = mq.column(j).into_owned();
        factor.solve_in_place(w.as_mut_slice());
        for _ in 0..2 {
            let c = mq.columns(0, j + 1).tr_mul(&w);
            w -= q.columns(0, j + 1) * &c;
            for (i, ci) in c.iter().enumerate() {
                h[(i, j)] += ci;
            }
        }
        let beta = m_norm(&w, &mut mv);
        let done = j + 1 == limit || beta.is_nan() || beta <= f64::EPSILON * h[(0, 0)].abs().max(h[(j, j)].abs()) || {
            (j + 1 >= p && (j + 1) % LANCZOS_CHECK_EVERY == 0) && ritz_converged(&h, j + 1, beta, count)
        };
        if done {
            size = j + 1;
            break;
        }
        h[(j + 1, j)] = beta;
        q.set_column(j + 1, &(&w / beta));
        mq.set_column(j + 1, &(&mv / beta));
    }
    let t = h.view((0, 0), (size, size));
    let t = (t + t.transpose()) * 0.5;
    let eigen = nalgebra::SymmetricEigen::try_new(t, f64::EPSILON, 1000 + 100 * size)
        .ok_or_else(|| VbiError::Bridge(format!("the {size}×{size} Lanczos eigenproblem did not converge")))?;
    // The largest θ = 1/λ first.
    let mut order: Vec<usize> = (0..size).collect();
    order.sort_by(|&a, &b| eigen.eigenvalues[b].total_cmp(&eigen.eigenvalues[a]));
    let keep = p.min(size);
    let s = DMatrix::from_fn(size, keep, |r, c| eigen.eigenvectors[(r, order[c])]);
    let mut x = q.columns(0, size) * s;
    if keep < p {
        // An invariant subspace smaller than p (tiny models): fill with random vectors.
        x = x.resize_horizontally(p, 0.0);
        let extra = start_block(n, p - keep);
        x.columns_mut(keep, p - keep).copy_from(&extra);
    }
    m_normalize(m, &mut x);
    Ok(x)
}

/// Whether the `count` largest Ritz values θ of the leading `size`×`size` block of `h`
/// have residual estimates |β·s_last| ≤ [`LANCZOS_TOLERANCE`]·θ.
fn ritz_converged(h: &DMatrix<f64>, size: usize, beta: f64, count: usize) -> bool {
    let t = h.view((0, 0), (size, size));
    let t = (t + t.transpose()) * 0.5;
    let Some(eigen) = nalgebra::SymmetricEigen::try_new(t, f64::EPSILON, 1000 + 100 * size) else {
        return false;
    };
    let mut order: Vec<usize> = (0..size).collect();
    order.sort_by(|&a, &b| eigen.eigenvalues[b].total_cmp(&eigen.eigenvalues[a]));
    order.iter().take(count).all(|&i| {
        let theta = eigen.eigenvalues[i];
        (beta * eigen.eigenvectors[(size - 1, i)]).abs() <= LANCZOS_TOLERANCE * theta.abs()
    })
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
    let (k, m) = (&asm.stiffness, &asm.mass);
    let n = k.dim();
    let p = n.min((2 * count).max(count + 8));
    let mut x = lanczos_start(k, m, factor, count, p)?;
    let mut previous: Option<DMatrix<f64>> = Some(x.clone());
    let mut last_change = f64::INFINITY;
    let (mut best_change, mut best_step) = (f64::INFINITY, 0);
    for step in 0.. {
        let mut xb = factor.solve_mat(&m.mul_mat(&x));
        // Unit M-norm columns keep the projected matrices well scaled (the raw columns
        // of K⁻¹MX shrink as 1/λᵢ).
        m_normalize(m, &mut xb);
        let reduced_k = xb.tr_mul(&k.mul_mat(&xb));
        let reduced_m = xb.tr_mul(&m.mul_mat(&xb));
        let reduced_k = (&reduced_k + reduced_k.transpose()) * 0.5;
        let reduced_m = (&reduced_m + reduced_m.transpose()) * 0.5;
        let (_, q) =
            dense_generalized_eigen(&reduced_k, &reduced_m, p, "projected bridge mass matrix (subspace iteration)")?;
        x = xb * q;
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

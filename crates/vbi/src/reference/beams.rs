//! Closed forms for uniform Euler–Bernoulli beams, independent of the FE code in
//! [`crate::bridge`]: simply supported frequencies and static influence lines, and the
//! exact frequency equation of a beam on two vertical end springs.
//!
//! Units: SI; `ei` in N·m², `m` in kg/m, spring stiffnesses in N/m, frequencies in rad/s.

use std::f64::consts::PI;

/// n-th natural angular frequency of a simply supported uniform beam, rad/s:
/// ωₙ = (nπ/L)²·√(EI/m) (e.g. Clough & Penzien, *Dynamics of Structures*, Eq. 18-21).
pub fn simply_supported_frequency(n: usize, l: f64, ei: f64, m: f64) -> f64 {
    let k = n as f64 * PI / l;
    k * k * (ei / m).sqrt()
}

/// Downward static deflection (m) at `probe` of a simply supported beam of length `l`
/// (m) under a unit downward point load at `load_at` (m), per N. Textbook influence
/// line (e.g. Roark's *Formulas for Stress and Strain*, Table 8.1 case 1e):
/// δ = P·b·x·(L² − b² − x²)/(6·L·EI) for x ≤ a, with b = L − a, mirrored for x > a.
pub fn simply_supported_deflection(l: f64, ei: f64, load_at: f64, probe: f64) -> f64 {
    let (a, x) = if probe <= load_at { (load_at, probe) } else { (l - load_at, l - probe) };
    let b = l - a;
    b * x * (l * l - b * b - x * x) / (6.0 * l * ei)
}

/// Sagging static moment (N·m per N) at `probe` of a simply supported beam under a unit
/// downward point load at `load_at`: a·(L − x)/L for x ≥ a, x·(L − a)/L for x ≤ a.
pub fn simply_supported_moment(l: f64, load_at: f64, probe: f64) -> f64 {
    if probe <= load_at { probe * (l - load_at) / l } else { load_at * (l - probe) / l }
}

/// Exact natural angular frequencies (rad/s, ascending, `count` of them) of a uniform
/// Euler–Bernoulli beam of length `l` whose ends rest on vertical springs `k_left`,
/// `k_right` (N/m; `f64::INFINITY` for a rigid support) with free rotation.
///
/// With w(x) = A cos βx + B sin βx + C e^(−βx) + D e^(β(x−L)), λ = βL, κ = kL³/EI, the
/// boundary conditions w''(0) = w''(L) = 0, EI·w'''(0) = −k_left·w(0) and
/// EI·w'''(L) = k_right·w(L) give a 4×4 homogeneous system; its determinant vanishes at
/// λ⁴ = m·ω²·L⁴/EI. (The decaying exponentials replace cosh/sinh so that every entry is
/// bounded by 1.) Roots are bracketed on a fine grid in λ and refined by bisection to
/// machine precision. Returns an empty vector for non-positive or non-finite inputs.
/// Meant for springs with k·L³/EI ≳ 1e-6 (softer pairs put the first root where the
/// basis is numerically degenerate).
pub fn spring_supported_beam_frequencies(l: f64, ei: f64, m: f64, k_left: f64, k_right: f64, count: usize) -> Vec<f64> {
    let valid = |v: f64| v.is_finite() && v > 0.0;
    let spring_ok = |k: f64| k > 0.0; // +∞ (rigid) allowed, NaN rejected
    if !(valid(l) && valid(ei) && valid(m) && spring_ok(k_left) && spring_ok(k_right)) {
        return Vec::new();
    }
    let kappa_left = k_left * l * l * l / ei;
    let kappa_right = k_right * l * l * l / ei;
    let det = |lambda: f64| spring_beam_determinant(lambda, kappa_left, kappa_right);

    let mut roots = Vec::with_capacity(count);
    // Lower bound of the first root (Dunkerley): 1/λ₁⁴ ≤ 1/(2κ_min) + 1/π⁴, where 2κ_min
    // bounds the rigid bar on its softer spring (mass matrix eigenvalues ≤ mL/2) and π⁴
    // is the simply supported beam. Start at half of it: below, the four basis functions
    // become nearly dependent and round-off could fake sign changes. The grid is
    // geometric below λ = 1 and uniform (Δλ = 2e-3) above; every root of a beam on
    // springs lies below the simply supported one, nπ.
    let kappa_min = kappa_left.min(kappa_right);
    let lambda_low = (1.0 / (0.5 / kappa_min + 1.0 / PI.powi(4))).powf(0.25);
    let lambda_max = count as f64 * PI + 1.0;
    let mut lo = (0.5 * lambda_low).min(1.0);
    let mut f_lo = det(lo);
    while roots.len() < count && lo < lambda_max {
        let hi = if lo < 1.0 { (lo * 1.01).min(1.0) } else { lo + 2e-3 };
        let f_hi = det(hi);
        if f_lo == 0.0 {
            roots.push(lo);
        } else if f_lo.signum() != f_hi.signum() {
            roots.push(bisect(&det, lo, hi, f_lo));
        }
        lo = hi;
        f_lo = f_hi;
    }
    let scale = (ei / m).sqrt() / (l * l);
    roots.iter().map(|&lambda| lambda * lambda * scale).collect()
}

fn bisect(f: &impl Fn(f64) -> f64, mut lo: f64, mut hi: f64, mut f_lo: f64) -> f64 {
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        let f_mid = f(mid);
        if f_mid == 0.0 {
            return mid;
        }
        if f_mid.signum() == f_lo.signum() {
            lo = mid;
            f_lo = f_mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// Boundary-condition determinant (rows scaled by positive factors, so its sign
/// changes exactly at the roots).
fn spring_beam_determinant(lambda: f64, kappa_left: f64, kappa_right: f64) -> f64 {
    let (s, c) = lambda.sin_cos();
    let e = (-lambda).exp();
    let l3 = lambda * lambda * lambda;
    // Moment-free ends.
    let r1 = [-1.0, 0.0, 1.0, e];
    let r3 = [-c, -s, e, 1.0];
    // Shear balanced by the springs: λ³·w''' ± κ·w = 0 (in units of βx).
    let r2 = if kappa_left.is_infinite() {
        [1.0, 0.0, 1.0, e]
    } else {
        let d = l3 + kappa_left;
        [kappa_left / d, -l3 / d, (kappa_left - l3) / d, (l3 + kappa_left) * e / d]
    };
    let r4 = if kappa_right.is_infinite() {
        [c, s, e, 1.0]
    } else {
        let d = l3 + kappa_right;
        [
            (l3 * s - kappa_right * c) / d,
            (-l3 * c - kappa_right * s) / d,
            (-l3 - kappa_right) * e / d,
            (l3 - kappa_right) / d,
        ]
    };
    determinant4([r1, r2, r3, r4])
}

/// Determinant of a 4×4 matrix by Gaussian elimination with partial pivoting.
fn determinant4(mut a: [[f64; 4]; 4]) -> f64 {
    let mut det = 1.0;
    for col in 0..4 {
        let pivot = (col..4).max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs())).unwrap_or(col);
        if a[pivot][col] == 0.0 {
            return 0.0;
        }
        if pivot != col {
            a.swap(pivot, col);
            det = -det;
        }
        det *= a[col][col];
        let pivot_row = a[col];
        for row in a.iter_mut().skip(col + 1) {
            let factor = row[col] / pivot_row[col];
            for (entry, &p) in row.iter_mut().zip(&pivot_row).skip(col) {
                *entry -= factor * p;
            }
        }
    }
    det
}

#[cfg(test)]
mod tests {
    use super::*;

    /// With rigid ends the frequency equation reduces to sin λ = 0 (simply supported,
    /// λₙ = nπ): the root finder must reproduce the closed form to bisection precision
    /// (1e-12 relative, far above the 1e-16 bracket width, far below any modelling error).
    #[test]
    fn rigid_springs_give_simply_supported_frequencies() {
        let (l, ei, m) = (30.0, 9.6e9, 1.5e4);
        let w = spring_supported_beam_frequencies(l, ei, m, f64::INFINITY, f64::INFINITY, 4);
        assert_eq!(w.len(), 4);
        for (n, &wn) in w.iter().enumerate() {
            let exact = simply_supported_frequency(n + 1, l, ei, m);
            assert!(((wn - exact) / exact).abs() < 1e-12, "mode {}: {wn} vs {exact}", n + 1);
        }
    }

    /// Very stiff springs approach the rigid case, and a very soft pair gives a rigid
    /// bounce mode ω² ≈ 2k/(mL) (the beam moves as a rigid body on two springs, mass mL;
    /// Blevins, *Formulas for Natural Frequency and Mode Shape*, Table 8-1 limiting
    /// case). Tolerances: 1e-4 for k L³/EI = 2.8e7 (the correction is O(1/κ) ≈ 4e-8
    /// times the mode's stiffness ratio) and 1e-3 for κ = 2.8e-3 (correction O(κ/λ₁⁴)).
    #[test]
    fn spring_limits() {
        let (l, ei, m) = (30.0, 9.6e9, 1.5e4);
        let stiff = spring_supported_beam_frequencies(l, ei, m, 1e16, 1e16, 3);
        for (n, &wn) in stiff.iter().enumerate() {
            let exact = simply_supported_frequency(n + 1, l, ei, m);
            assert!(((wn - exact) / exact).abs() < 1e-4);
        }
        let k = 1e3;
        let soft = spring_supported_beam_frequencies(l, ei, m, k, k, 1);
        let bounce = (2.0 * k / (m * l)).sqrt();
        assert!(((soft[0] - bounce) / bounce).abs() < 1e-3, "{} vs {bounce}", soft[0]);
    }

    /// The simply supported influence lines satisfy Maxwell reciprocity and the mid-span
    /// values P·L³/(48·EI) and P·L/4 (definitions; round-off tolerance 1e-14).
    #[test]
    fn simply_supported_static_closed_forms() {
        let (l, ei) = (30.0, 9.6e9);
        let mid = simply_supported_deflection(l, ei, 15.0, 15.0);
        assert!((mid / (l * l * l / (48.0 * ei)) - 1.0).abs() < 1e-14);
        assert!((simply_supported_moment(l, 15.0, 15.0) / (l / 4.0) - 1.0).abs() < 1e-14);
        let (a, b) = (simply_supported_deflection(l, ei, 7.0, 21.0), simply_supported_deflection(l, ei, 21.0, 7.0));
        assert!(((a - b) / a).abs() < 1e-14);
    }
}

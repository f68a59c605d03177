//! The time-domain road filters as linear state-space systems in the distance
//! travelled: the OU and Padé transitions, their stationary laws, and a robust
//! Cholesky factor for drawing from them.

use crate::error::{Subsystem, VbiError};

/// Lower Cholesky factor of a symmetric positive semi-definite `dim`×`dim` matrix
/// (row-major), robust to (near-)singular input: a pivot that is not positive, or below
/// 1e-13 of its diagonal entry, is set to zero with its column (that direction carries
/// no noise). The factor satisfies L·Lᵀ = C up to rounding on the retained directions.
pub fn lower_cholesky(covariance: &[f64], dim: usize, factor: &mut [f64]) {
    factor[..dim * dim].fill(0.0);
    for k in 0..dim {
        let diagonal = covariance[k * dim + k];
        let pivot = diagonal - (0..k).map(|m| factor[k * dim + m].powi(2)).sum::<f64>();
        if pivot.is_nan() || pivot <= 0.0 || pivot <= 1e-13 * diagonal.abs() {
            continue;
        }
        let root = pivot.sqrt();
        factor[k * dim + k] = root;
        for i in k + 1..dim {
            let s = covariance[i * dim + k] - (0..k).map(|m| factor[i * dim + m] * factor[k * dim + m]).sum::<f64>();
            factor[i * dim + k] = s / root;
        }
    }
}

/// `(e^{−λ1·ds} − e^{−λ2·ds})/(λ2 − λ1)` given `e1 = e^{−λ1·ds}`, `e2 = e^{−λ2·ds}`:
/// directly when |λ2 − λ1|·ds ≥ 1e-3 (relative rounding ≤ 1e-13), else
/// `ds·e^{−min(λ)·ds}·φ1(−|λ2 − λ1|·ds)` with the Taylor series of φ1(z) = (e^z − 1)/z
/// (truncation ≤ z⁴/120 < 1e-14). No cancellation when λ1 ≈ λ2.
#[inline]
fn divided_difference(e1: f64, e2: f64, lambda1: f64, lambda2: f64, ds: f64) -> f64 {
    let delta = lambda2 - lambda1;
    let z = -delta.abs() * ds;
    if z <= -1e-3 {
        (e1 - e2) / delta
    } else {
        let phi1 = 1.0 + z * (0.5 + z * (1.0 / 6.0 + z / 24.0));
        ds * e1.max(e2) * phi1
    }
}

/// Exact one-step discretization of the spatial OU process `dq/ds = −rate·q + gain·w`
/// over a distance `ds` (m, ≥ 0): `q ← decay·q + √variance·ξ`, returned as
/// `(decay, variance)` = `(e^{−rate·ds}, gain²/(2·rate)·(1 − e^{−2·rate·ds}))`.
pub fn ou_transition(rate: f64, gain: f64, ds: f64) -> (f64, f64) {
    let variance = gain * gain / (2.0 * rate) * (-(-2.0 * rate * ds).exp_m1());
    ((-rate * ds).exp(), variance)
}

/// The front-wheel process and the Padé states of the trailing wheels, as one linear
/// system in the distance travelled s (m):
///
/// ```text
/// d/ds q_f = −Ω_c·q_f + b·w(s)
/// d/ds p_j = (2/l_j)·(2·q_f − p_j)          (p_j = q_{r,j} + q_f, Eq. 24 of the paper)
/// ```
///
/// State order `[q_f, p_1 … p_J]`; wheel j's input is `p_j − q_f`. In time, with
/// `ds = v·dt`, this is exactly the paper's Eqs. 20 and 24 (with the correct gain). The
/// system is time-invariant in s, so [`RoadStateSpace::transition`] depends on the step
/// only through `ds`, and the stationary law does not depend on v.
#[derive(Debug, Clone, PartialEq)]
pub struct RoadStateSpace {
    /// Ω_c, 1/m (> 0).
    pub rate: f64,
    /// b, m^½ (> 0).
    pub gain: f64,
    /// Distances l_j of the trailing wheels behind the front wheel, m (> 0).
    pub trailing: Vec<f64>,
}

impl RoadStateSpace {
    /// Build, checking that every number is finite and positive.
    pub fn new(rate: f64, gain: f64, trailing: Vec<f64>) -> Result<Self, VbiError> {
        if !(rate.is_finite() && rate > 0.0 && gain.is_finite() && gain > 0.0) {
            return Err(VbiError::Road(format!("filter rate {rate} and gain {gain} must be finite and > 0")));
        }
        if let Some(l) = trailing.iter().find(|l| !(l.is_finite() && **l > 0.0)) {
            return Err(VbiError::invalid(Subsystem::Road, "trailing-wheel distance", "finite and > 0 m", *l));
        }
        Ok(Self { rate, gain, trailing })
    }

    /// Number of states, 1 + J.
    pub fn dimension(&self) -> usize {
        1 + self.trailing.len()
    }

    /// The drift matrix A (per metre; row-major, dimension²).
    pub fn drift(&self) -> Vec<f64> {
        let d = self.dimension();
        let mut a = vec![0.0; d * d];
        a[0] = -self.rate;
        for (j, &l) in self.trailing.iter().enumerate() {
            let k = j + 1;
            a[k * d] = 4.0 / l;
            a[k * d + k] = -2.0 / l;
        }
        a
    }

    /// The noise input B = [b, 0 … 0]ᵀ, m^½.
    pub fn noise_input(&self) -> Vec<f64> {
        let mut b = vec![0.0; self.dimension()];
        b[0] = self.gain;
        b
    }

    /// The stationary covariance P (row-major), the solution of A·P + P·Aᵀ + B·Bᵀ = 0,
    /// in closed form (α_j = 2/l_j):
    /// `P_00 = b²/(2Ω_c)`, `P_0j = 2α_j·P_00/(Ω_c + α_j)`,
    /// `P_jk = 2(α_j·P_0k + α_k·P_0j)/(α_j + α_k)`. The Padé delay is all-pass, so every
    /// wheel input has the variance P_00.
    pub fn stationary_covariance(&self) -> Vec<f64> {
        let d = self.dimension();
        let alpha: Vec<f64> = self.trailing.iter().map(|l| 2.0 / l).collect();
        let mut p = vec![0.0; d * d];
        let p00 = self.gain * self.gain / (2.0 * self.rate);
        p[0] = p00;
        for (j, &a) in alpha.iter().enumerate() {
            let v = 2.0 * a * p00 / (self.rate + a);
            p[j + 1] = v;
            p[(j + 1) * d] = v;
        }
        for (j, &aj) in alpha.iter().enumerate() {
            for (k, &ak) in alpha.iter().enumerate() {
                p[(j + 1) * d + k + 1] = 2.0 * (aj * p[k + 1] + ak * p[j + 1]) / (aj + ak);
            }
        }
        p
    }

    /// Exact discretization over a distance `ds` (m, ≥ 0): `x ← Φ·x + ε`, ε ~ N(0, Q).
    /// Writes Φ = e^{A·ds} and Q = ∫₀^ds e^{Au}·B·Bᵀ·e^{Aᵀu} du (both row-major,
    /// dimension²). Φ is in closed form (`Φ_j0 = 2α_j·(e^{−Ω_c ds} − e^{−α_j ds})/(α_j − Ω_c)`,
    /// evaluated without cancellation when α_j ≈ Ω_c); Q = P − Φ·P·Φᵀ, evaluated as
    /// `(I − Φ)·P + Φ·P·(I − Φ)ᵀ` so that its error scales with ds. `ds = 0` gives
    /// Φ = I and Q = 0 exactly.
    pub fn transition(&self, ds: f64, phi: &mut [f64], q: &mut [f64]) {
        let d = self.dimension();
        let p = self.stationary_covariance();
        let mut work = vec![0.0; 3 * d * d];
        self.transition_with(ds, &p, phi, q, &mut work);
    }

    /// [`RoadStateSpace::transition`] with the stationary covariance `stationary`
    /// precomputed and a scratch buffer `work` of at least 3·dimension² values (no
    /// allocation; for hot loops).
    pub fn transition_with(&self, ds: f64, stationary: &[f64], phi: &mut [f64], q: &mut [f64], work: &mut [f64]) {
        let d = self.dimension();
        let omega = self.rate;
        let p = stationary;
        let (minus, rest) = work.split_at_mut(d * d);
        let (dp, rest) = rest.split_at_mut(d * d);
        let phip = &mut rest[..d * d];
        // minus = I − Φ, accurate for small ds.
        minus.fill(0.0);
        phi[..d * d].fill(0.0);
        // Two expm1 per wheel and no other transcendental: e = 1 − m with m = −expm1(−λ·ds).
        let m0 = -(-omega * ds).exp_m1();
        let e0 = 1.0 - m0;
        phi[0] = e0;
        minus[0] = m0;
        for (j, &l) in self.trailing.iter().enumerate() {
            let k = j + 1;
            let alpha = 2.0 / l;
            let mj = -(-alpha * ds).exp_m1();
            let ej = 1.0 - mj;
            let f = 2.0 * alpha * divided_difference(e0, ej, omega, alpha, ds);
            phi[k * d] = f;
            minus[k * d] = -f;
            phi[k * d + k] = ej;
            minus[k * d + k] = mj;
        }
        for i in 0..d {
            for k in 0..d {
                let mut s1 = 0.0;
                let mut s2 = 0.0;
                for m in 0..d {
                    s1 += minus[i * d + m] * p[m * d + k];
                    s2 += phi[i * d + m] * p[m * d + k];
                }
                dp[i * d + k] = s1;
                phip[i * d + k] = s2;
            }
        }
        for i in 0..d {
            for k in 0..d {
                let s: f64 = (0..d).map(|m| phip[i * d + m] * minus[k * d + m]).sum();
                q[i * d + k] = dp[i * d + k] + s;
            }
        }
        for i in 0..d {
            for k in 0..i {
                let mean = 0.5 * (q[i * d + k] + q[k * d + i]);
                q[i * d + k] = mean;
                q[k * d + i] = mean;
            }
        }
        // The front-wheel entry in its exact scalar form (identical to the OU step).
        q[0] = self.gain * self.gain / (2.0 * omega) * m0 * (2.0 - m0);
    }
}

/// The 2-state system `[q_f, p]` of one trailing wheel at distance `l` (m), for filter
/// rate `rate` (Ω_c, 1/m) and gain `gain` (b, m^½), over a distance `ds` (m): returns
/// (Φ, Q) of [`RoadStateSpace::transition`].
pub fn pade_transition(l: f64, rate: f64, gain: f64, ds: f64) -> ([[f64; 2]; 2], [[f64; 2]; 2]) {
    let space = RoadStateSpace { rate, gain, trailing: vec![l] };
    let mut phi = [0.0; 4];
    let mut q = [0.0; 4];
    space.transition(ds, &mut phi, &mut q);
    ([[phi[0], phi[1]], [phi[2], phi[3]]], [[q[0], q[1]], [q[2], q[3]]])
}

/// Stationary covariance of `[q_f, p]` for one trailing wheel at distance `l` (m)
/// (see [`RoadStateSpace::stationary_covariance`]).
pub fn pade_stationary_covariance(l: f64, rate: f64, gain: f64) -> [[f64; 2]; 2] {
    let p = RoadStateSpace { rate, gain, trailing: vec![l] }.stationary_covariance();
    [[p[0], p[1]], [p[2], p[3]]]
}

//! Exact mean and covariance of the response under a random road, without Monte Carlo.
//!
//! The coupled Newmark scheme is an affine map of the state (see [`crate::solve`]), and
//! the time-domain road models are linear filters in the distance travelled driven by
//! white noise ([`RoadStateSpace`]). Together they form one linear time-varying system
//! in the augmented state
//!
//! ```text
//! X_n = [u_n, u̇_n, ü_n, x_n (, x_{n−1})]
//! ```
//!
//! where `x_n` is the road-filter state (the front-wheel process q_f and the Padé states
//! of the trailing wheels) and `x_{n−1}` is carried only when a tyre has a damper (the
//! wheel rate is the backward difference `ṙ_n = H·(x_n − x_{n−1})/dt`, exactly as the
//! road generator forms it). One step is
//!
//! ```text
//! X_{n+1} = Φ_n·X_n + g_n + Γ_n·ε_n,      ε_n ~ N(0, Q_n),
//! ```
//!
//! so the mean and the covariance propagate exactly:
//! `m_{n+1} = Φ_n·m_n + g_n`, `P_{n+1} = Φ_n·P_n·Φ_nᵀ + Γ_n·Q_n·Γ_nᵀ`. With the same
//! discretization as the simulation (the plan's step maps, the road's exact transition
//! over the same Δs), `P_n` *is* the ensemble covariance of the simulated samples; only
//! Monte Carlo's sampling error separates them.
//!
//! Coverage (see `docs/covariance.md`):
//! - `nonstationary`, `stationary`: exact, with or without tyre dampers.
//! - `spatial` with the shaped (filtered-white-noise) spectrum: the front wheel is exact;
//!   each trailing wheel sees the front process through a [k/k] Padé approximant of the
//!   delay e^{−σ·l} (k = [`CovarianceSettings::pade_order`], 1..=3). Tyre dampers, the
//!   tyre patch and the power-law spectrum (harmonic synthesis) are not representable
//!   by a finite filter and give an error.
//! - `smooth`: the covariance is zero and the mean is the deterministic run.
//!
//! The mean never depends on the road: every filter starts at mean zero and is driven
//! by zero-mean noise, so the mean response is the smooth-road response.
//!
//! Cost: with N = 3·dofs + filter states, one step costs about 2·(2·dofs·N²) flops for
//! Φ·P·Φᵀ (Φ is applied block by block from the plan's operators, never formed) plus
//! N²·filter states for the noise. Nothing is factored; the loop does not allocate
//! (except one small matrix exponential per distinct step length for Padé orders 2–3).

use nalgebra::{Complex, DMatrix, DVector};

use super::history::ProbeGeometry;
use super::reference::StaticReference;
use super::single::impact_factor;
use crate::error::{Subsystem, VbiError};
use crate::model::Model;
use crate::road::WheelSchedule;
use crate::road::inputs::{InitialState, InputModel, RandomRoad, RoadStateSpace, TrailingWheels};
use crate::road::spectrum::SpectrumShape;
use crate::solve::gemv_add;
use crate::solve::{NewmarkCoefficients, StepOperator, StepPlan};

/// Default k of the characteristic envelope mean + k·std: 1.645, the one-sided 95 %
/// point of the normal law.
pub const DEFAULT_CHARACTERISTIC_K: f64 = 1.645;

/// Highest Padé order offered for the trailing-wheel delay of the `spatial` model.
pub const MAX_PADE_ORDER: usize = 3;

/// Settings of a covariance run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CovarianceSettings {
    /// k of the characteristic envelope mean + k·std, dimensionless, finite and ≥ 0
    /// (default [`DEFAULT_CHARACTERISTIC_K`] = 1.645).
    pub characteristic_k: f64,
    /// Order of the [k/k] Padé delay that feeds the trailing wheels under the `spatial`
    /// model, 1..=3 (default 1, the paper's Eq. 24). The `nonstationary` and `stationary`
    /// models *are* the order-1 filter, so they accept only 1.
    pub pade_order: usize,
}

impl Default for CovarianceSettings {
    fn default() -> Self {
        Self { characteristic_k: DEFAULT_CHARACTERISTIC_K, pade_order: 1 }
    }
}

/// Mean and standard deviation of the response at every time point.
///
/// The "characteristic" values are **pointwise envelopes**: max over t of
/// mean(t) + k·std(t). They are not the distribution of the maximum over the run (the
/// maximum of a random process exceeds its pointwise k·σ envelope with a probability far
/// above the pointwise 5 %); use Monte Carlo for the distribution of R_dm.
#[derive(Debug, Clone, PartialEq)]
pub struct CovarianceResult {
    /// Times, s.
    pub time: Vec<f64>,
    /// Front-axle position at each time, m.
    pub front_position: Vec<f64>,
    /// Mean deflection (m, down), `[probe][time point]`: the smooth-road response.
    pub mean_deflection: Vec<Vec<f64>>,
    /// Standard deviation of the deflection, m, `[probe][time point]`.
    pub std_deflection: Vec<Vec<f64>>,
    /// Mean sagging moment, N·m, `[probe][time point]`.
    pub mean_moment: Vec<Vec<f64>>,
    /// Standard deviation of the moment, N·m, `[probe][time point]`.
    pub std_moment: Vec<Vec<f64>>,
    /// Mean downward contact force, N, `[wheel][time point]`.
    pub mean_contact_force: Vec<Vec<f64>>,
    /// Standard deviation of the contact force, N, `[wheel][time point]`.
    pub std_contact_force: Vec<Vec<f64>>,
    /// Characteristic impact factor per probe: max_t(mean + k·std)/R_sm − 1, a pointwise
    /// envelope (not a quantile of the impact factor I).
    pub characteristic_impact_factor: Vec<f64>,
    /// The same on the bending moment, in the sense of the largest static moment M_s:
    /// max_t(mean + k·std)/M_s − 1 if M_s ≥ 0, min_t(mean − k·std)/M_s − 1 otherwise.
    pub characteristic_moment_impact_factor: Vec<f64>,
    /// The k used, dimensionless.
    pub characteristic_k: f64,
    /// Smallest mean/std of each wheel's contact force over the run (the pointwise
    /// reliability index against lift-off; ∞ for a deterministic force), `[wheel]`.
    pub min_contact_reliability_index: Vec<f64>,
    /// Number of road-filter states (0 for a smooth road).
    pub filter_dimension: usize,
    /// Size of the augmented state X.
    pub state_dimension: usize,
    /// Padé order used for the trailing wheels (1 for the time-domain models).
    pub pade_order: usize,
}

/// A [k/k] Padé approximant of the delay e^{−σ·l} (σ the Laplace variable of the
/// distance travelled) as a linear filter in distance:
/// `dz/ds = A·z + B·q_f`, `q_r = C·z + D·q_f`.
///
/// Realization: the controllable canonical form of the denominator written in the
/// scaled variable y = σ·l/ω, ω = a_0^{1/k} (a_0 the constant term of the monic
/// denominator in σ·l), so that the polynomial coefficients are O(1) (≤ 2.44 for k = 3)
/// and the state components have comparable sizes; then A = (ω/l)·A_c, B = (ω/l)·e_k.
/// For k = 1 this is the paper's Eq. 24 with z = p/2 (p = q_r + q_f).
#[derive(Debug, Clone, PartialEq)]
pub struct PadeDelay {
    /// Order k (1..=3).
    pub order: usize,
    /// Delay distance l, m (> 0).
    pub distance: f64,
    /// A, per m, row-major k×k.
    pub drift: Vec<f64>,
    /// B, per m, k values.
    pub input: Vec<f64>,
    /// C, k values.
    pub output: Vec<f64>,
    /// D = (−1)^k.
    pub feedthrough: f64,
}

impl PadeDelay {
    /// The order-`order` approximant of a delay over `distance` m.
    pub fn new(order: usize, distance: f64) -> Result<Self, VbiError> {
        if !(1..=MAX_PADE_ORDER).contains(&order) {
            return Err(VbiError::Road(format!("Padé order must be 1 to {MAX_PADE_ORDER}, got {order}")));
        }
        if !(distance.is_finite() && distance > 0.0) {
            return Err(VbiError::invalid(Subsystem::Road, "Padé delay distance", "finite and > 0 m", distance));
        }
        let k = order;
        // Denominator D(x) = Σ c_i x^i, c_i = (2k − i)!·k!/((2k)!·i!·(k − i)!); N(x) = D(−x).
        let fact = |n: usize| (1..=n).map(|v| v as f64).product::<f64>();
        let c: Vec<f64> = (0..=k).map(|i| fact(2 * k - i) * fact(k) / (fact(2 * k) * fact(i) * fact(k - i))).collect();
        // Monic in x: a_i = c_i/c_k.
        let a: Vec<f64> = (0..k).map(|i| c[i] / c[k]).collect();
        let sign = if k.is_multiple_of(2) { 1.0 } else { -1.0 };
        // N/D = (−1)^k + R/D, r_i = a_i·((−1)^i − (−1)^k).
        let r: Vec<f64> = (0..k).map(|i| a[i] * (if i % 2 == 0 { 1.0 } else { -1.0 } - sign)).collect();
        // Scale x = ω·y: monic coefficients ã_i = a_i/ω^{k−i}, r̃_i = r_i/ω^{k−i}.
        let omega = a[0].powf(1.0 / k as f64);
        let rate = omega / distance;
        let mut drift = vec![0.0; k * k];
        for i in 0..k - 1 {
            drift[i * k + i + 1] = rate;
        }
        for i in 0..k {
            drift[(k - 1) * k + i] = -rate * a[i] / omega.powi((k - i) as i32);
        }
        let mut input = vec![0.0; k];
        input[k - 1] = rate;
        let output = (0..k).map(|i| r[i] / omega.powi((k - i) as i32)).collect();
        Ok(Self { order, distance, drift, input, output, feedthrough: sign })
    }

    /// H(iΩ) = C·(iΩ·I − A)⁻¹·B + D at wavenumber Ω (rad/m), as (re, im). The exact
    /// delay is e^{−iΩl}; the approximant is all-pass, |H| = 1.
    pub fn frequency_response(&self, wavenumber: f64) -> (f64, f64) {
        let k = self.order;
        let m = DMatrix::from_fn(k, k, |i, j| {
            let diag = if i == j { Complex::new(0.0, wavenumber) } else { Complex::new(0.0, 0.0) };
            diag - Complex::new(self.drift[i * k + j], 0.0)
        });
        let b = DVector::from_fn(k, |i, _| Complex::new(self.input[i], 0.0));
        let Some(z) = m.lu().solve(&b) else { return (f64::NAN, f64::NAN) };
        let h: Complex<f64> =
            (0..k).map(|i| z[i] * self.output[i]).fold(Complex::new(self.feedthrough, 0.0), |s, v| s + v);
        (h.re, h.im)
    }
}

/// How the road filter's step length is taken from the schedule.
#[derive(Debug, Clone, Copy, PartialEq)]
enum StepRule {
    /// Δs_n = s_{n+1} − s_n (≥ 0): `nonstationary`, `spatial`.
    Travelled,
    /// Δs = v0·dt at every step: `stationary`.
    Frozen(f64),
}

#[derive(Debug, Clone)]
enum FilterKind {
    /// No random input (smooth road).
    Smooth,
    /// The road's own filter with its closed-form transition (bit-for-bit the
    /// generator's Φ and Q).
    Road { space: RoadStateSpace, stationary: Vec<f64> },
    /// A general filter `dx/ds = A·x + B·w`, discretized by Van Loan's matrix exponential.
    General { drift: DMatrix<f64>, noise: DVector<f64> },
}

/// The road as a linear filter in the distance travelled, as the covariance propagation
/// sees it: state x (row-major matrices), wheel inputs r = H·x.
#[derive(Debug, Clone)]
pub struct RoadFilter {
    /// Number of states.
    pub dimension: usize,
    /// H, `wheels × dimension` row-major: wheel j's elevation is `H_j·x`.
    pub output: Vec<f64>,
    /// Stationary covariance of x (solution of A·P + P·Aᵀ + B·Bᵀ = 0), m².
    pub stationary_covariance: Vec<f64>,
    /// Covariance of x at t = 0, m²: stationary, zero (time-domain models, `zero`), or
    /// the stationary law conditioned on q_f = 0 (`spatial`, `zero`: the profile pinned
    /// at the front axle's starting point).
    pub initial_covariance: Vec<f64>,
    /// Padé order of the trailing wheels (1 for the time-domain models).
    pub pade_order: usize,
    kind: FilterKind,
    rule: StepRule,
}

impl RoadFilter {
    /// The filter of `road` on `schedule`, with trailing wheels through Padé order
    /// `pade_order` (spatial model only; the time-domain models need 1).
    pub fn new(road: &RandomRoad, schedule: &WheelSchedule, pade_order: usize) -> Result<Self, VbiError> {
        road.validate()?;
        let wheels = schedule.wheel_count();
        if road.model != InputModel::Spatial && pade_order != 1 {
            return Err(VbiError::Road(format!(
                "pade_order = {pade_order} applies to the spatial model only; the `{}` model is itself \
                 the order-1 Padé filter (use 1)",
                road.model.name()
            )));
        }
        if matches!(road.model, InputModel::Nonstationary | InputModel::Stationary)
            && road.trailing == TrailingWheels::Exact
            && schedule.wheel_offsets.iter().any(|&d| d > 0.0)
        {
            return Err(VbiError::Road(format!(
                "covariance propagation needs a finite-dimensional filter, and the exact delay of the trailing \
                 wheels (trailing = \"exact\") has none; use trailing = \"pade\" with `{}`, or Monte Carlo",
                road.model.name()
            )));
        }
        if !(1..=MAX_PADE_ORDER).contains(&pade_order) {
            return Err(VbiError::Road(format!("pade_order must be 1 to {MAX_PADE_ORDER}, got {pade_order}")));
        }
        let rule = match road.model {
            InputModel::Stationary => {
                StepRule::Frozen(schedule.speed.first().copied().unwrap_or(0.0) * schedule.time_step)
            }
            _ => StepRule::Travelled,
        };
        if road.model == InputModel::Smooth {
            return Ok(Self {
                dimension: 0,
                output: Vec::new(),
                stationary_covariance: Vec::new(),
                initial_covariance: Vec::new(),
                pade_order,
                kind: FilterKind::Smooth,
                rule,
            });
        }
        if road.model == InputModel::Spatial {
            if let SpectrumShape::PowerLaw { .. } = road.spectrum.shape {
                return Err(VbiError::Road(
                    "covariance propagation needs the shaped (filtered-white-noise) spectrum under the \
                     spatial model; the power law is synthesized harmonically and has no finite filter"
                        .into(),
                ));
            }
            if road.patch_length.is_some() {
                return Err(VbiError::Road(
                    "covariance propagation does not support the tyre patch (patch_length)".into(),
                ));
            }
        }
        let (space, index) = road.state_space(schedule)?;
        let (dimension, output, stationary, kind) = if pade_order == 1 {
            let d = space.dimension();
            let mut h = vec![0.0; wheels * d];
            for (j, &k) in index.iter().enumerate() {
                h[j * d] = if k == 0 { 1.0 } else { -1.0 };
                if k > 0 {
                    h[j * d + k] = 1.0;
                }
            }
            let stationary = space.stationary_covariance();
            (d, h, stationary.clone(), FilterKind::Road { space, stationary })
        } else {
            let k = pade_order;
            let delays: Vec<PadeDelay> =
                space.trailing.iter().map(|&l| PadeDelay::new(k, l)).collect::<Result<_, _>>()?;
            let d = 1 + k * delays.len();
            let mut a = DMatrix::zeros(d, d);
            a[(0, 0)] = -space.rate;
            let mut h = vec![0.0; wheels * d];
            for (t, delay) in delays.iter().enumerate() {
                let base = 1 + t * k;
                for i in 0..k {
                    a[(base + i, 0)] = delay.input[i];
                    for m in 0..k {
                        a[(base + i, base + m)] = delay.drift[i * k + m];
                    }
                }
            }
            for (j, &w) in index.iter().enumerate() {
                if w == 0 {
                    h[j * d] = 1.0;
                } else {
                    let delay = &delays[w - 1];
                    h[j * d] = delay.feedthrough;
                    for i in 0..k {
                        h[j * d + 1 + (w - 1) * k + i] = delay.output[i];
                    }
                }
            }
            let mut noise = DVector::zeros(d);
            noise[0] = space.gain;
            let stationary = lyapunov(&a, &noise)?;
            (d, h, stationary, FilterKind::General { drift: a, noise })
        };
        let d = dimension;
        let initial_covariance = match (road.initial, road.model) {
            (InitialState::Stationary, _) => stationary.clone(),
            (InitialState::Zero, InputModel::Spatial) => {
                // The anchored profile with q(s0) = 0: the stationary law given q_f = 0.
                let p00 = stationary[0];
                let mut c = stationary.clone();
                for i in 0..d {
                    for m in 0..d {
                        c[i * d + m] -= stationary[i * d] * stationary[m] / p00;
                    }
                }
                c
            }
            (InitialState::Zero, _) => vec![0.0; d * d],
        };
        Ok(Self { dimension: d, output, stationary_covariance: stationary, initial_covariance, pade_order, kind, rule })
    }

    /// Step length Δs of step n → n + 1, m (the generator's rule).
    fn step_distance(&self, schedule: &WheelSchedule, n: usize) -> f64 {
        match self.rule {
            StepRule::Frozen(ds) => ds.max(0.0),
            StepRule::Travelled => (schedule.front_position[n + 1] - schedule.front_position[n]).max(0.0),
        }
    }

    /// Exact discretization over `ds` m: x ← Φ·x + ε, ε ~ N(0, Q) (row-major, d²).
    /// `work` holds at least 3·d² values.
    pub fn transition(&self, ds: f64, phi: &mut [f64], q: &mut [f64], work: &mut [f64]) -> Result<(), VbiError> {
        let d = self.dimension;
        if !(ds.is_finite() && ds >= 0.0) {
            return Err(VbiError::invalid(Subsystem::Road, "road step", "finite and ≥ 0 m", ds));
        }
        match &self.kind {
            FilterKind::Smooth => Ok(()),
            FilterKind::Road { space, stationary } => {
                space.transition_with(ds, stationary, phi, q, work);
                Ok(())
            }
            FilterKind::General { drift, noise } => {
                phi[..d * d].fill(0.0);
                q[..d * d].fill(0.0);
                if ds == 0.0 {
                    for i in 0..d {
                        phi[i * d + i] = 1.0;
                    }
                    return Ok(());
                }
                // Van Loan (1978): exp([[−A, BBᵀ], [0, Aᵀ]]·ds) = [[·, F12], [0, F22]],
                // Φ = F22ᵀ, Q = Φ·F12.
                let mut c = DMatrix::zeros(2 * d, 2 * d);
                for i in 0..d {
                    for m in 0..d {
                        c[(i, m)] = -drift[(i, m)] * ds;
                        c[(i, d + m)] = noise[i] * noise[m] * ds;
                        c[(d + i, d + m)] = drift[(m, i)] * ds;
                    }
                }
                let e = c.exp();
                if e.iter().any(|v| !v.is_finite()) {
                    return Err(VbiError::Road(format!("the Padé filter's transition over {ds} m is not finite")));
                }
                for i in 0..d {
                    for m in 0..d {
                        phi[i * d + m] = e[(d + m, d + i)];
                    }
                }
                for i in 0..d {
                    for m in 0..d {
                        q[i * d + m] = (0..d).map(|k| phi[i * d + k] * e[(k, d + m)]).sum();
                    }
                }
                for i in 0..d {
                    for m in 0..i {
                        let v = 0.5 * (q[i * d + m] + q[m * d + i]);
                        q[i * d + m] = v;
                        q[m * d + i] = v;
                    }
                }
                Ok(())
            }
        }
    }
}

/// Solve A·P + P·Aᵀ + B·Bᵀ = 0 (A stable) by its Kronecker form; row-major result.
fn lyapunov(a: &DMatrix<f64>, b: &DVector<f64>) -> Result<Vec<f64>, VbiError> {
    let d = a.nrows();
    // vec index i + d·j ↔ P_ij: (A·P)_ij = Σ_k A_ik P_kj, (P·Aᵀ)_ij = Σ_l P_il A_jl.
    let mut k = DMatrix::zeros(d * d, d * d);
    let mut rhs = DVector::zeros(d * d);
    for i in 0..d {
        for j in 0..d {
            let row = i + d * j;
            rhs[row] = -b[i] * b[j];
            for m in 0..d {
                k[(row, m + d * j)] += a[(i, m)];
                k[(row, i + d * m)] += a[(j, m)];
            }
        }
    }
    let p = k.lu().solve(&rhs).ok_or_else(|| VbiError::Road("the road filter has no stationary law".into()))?;
    let mut out = vec![0.0; d * d];
    for i in 0..d {
        for j in 0..d {
            out[i * d + j] = 0.5 * (p[i + d * j] + p[j + d * i]);
        }
    }
    if out.iter().any(|v| !v.is_finite()) {
        return Err(VbiError::Road("the road filter's stationary covariance is not finite".into()));
    }
    Ok(out)
}

/// Block layout of the augmented state.
#[derive(Debug, Clone, Copy)]
struct Layout {
    /// DOFs.
    nd: usize,
    /// Filter states.
    d: usize,
    /// Previous filter states carried (d with tyre dampers, else 0).
    dp: usize,
}

impl Layout {
    fn size(&self) -> usize {
        3 * self.nd + self.d + self.dp
    }
    fn velocity(&self) -> usize {
        self.nd
    }
    fn acceleration(&self) -> usize {
        2 * self.nd
    }
    fn filter(&self) -> usize {
        3 * self.nd
    }
    fn previous(&self) -> usize {
        3 * self.nd + self.d
    }
}

/// `output = Φ·input` for `input` of N rows of length `k` (row-major, N = layout size),
/// with Φ applied block by block: u₊ rows from the plan's operator plus `wx` on the
/// filter rows; ü₊ and u̇₊ by the Newmark relations; x₊ = F·x; x_prev₊ = x.
#[allow(clippy::too_many_arguments)]
fn apply_step(
    op: &StepOperator,
    c: &NewmarkCoefficients,
    layout: Layout,
    wx: &[f64],
    f: &[f64],
    input: &[f64],
    output: &mut [f64],
    k: usize,
) {
    let Layout { nd, d, dp } = layout;
    let (in_u, rest) = input.split_at(nd * k);
    let (in_v, rest) = rest.split_at(nd * k);
    let (in_a, rest) = rest.split_at(nd * k);
    let in_x = &rest[..d * k];
    let (out_u, rest) = output.split_at_mut(nd * k);
    let (out_v, rest) = rest.split_at_mut(nd * k);
    let (out_a, rest) = rest.split_at_mut(nd * k);
    let (out_x, out_xp) = rest.split_at_mut(d * k);
    for i in 0..nd {
        let row = &mut out_u[i * k..(i + 1) * k];
        row.fill(0.0);
        for m in 0..nd {
            let cu = op.from_displacement[i * nd + m];
            let cv = op.from_velocity[i * nd + m];
            let ca = op.from_acceleration[i * nd + m];
            let ru = &in_u[m * k..(m + 1) * k];
            let rv = &in_v[m * k..(m + 1) * k];
            let ra = &in_a[m * k..(m + 1) * k];
            for (o, ((xu, xv), xa)) in row.iter_mut().zip(ru.iter().zip(rv).zip(ra)) {
                *o += cu * xu + cv * xv + ca * xa;
            }
        }
        for m in 0..d {
            let w = wx[i * d + m];
            if w != 0.0 {
                for (o, x) in row.iter_mut().zip(&in_x[m * k..(m + 1) * k]) {
                    *o += w * x;
                }
            }
        }
    }
    for (((un, u), (v, a)), (vn, an)) in
        out_u.iter().zip(in_u).zip(in_v.iter().zip(in_a)).zip(out_v.iter_mut().zip(out_a.iter_mut()))
    {
        let acc = c.a0 * (un - u) - c.a2 * v - c.a3 * a;
        *an = acc;
        *vn = v + c.a6 * a + c.a7 * acc;
    }
    for i in 0..d {
        let row = &mut out_x[i * k..(i + 1) * k];
        row.fill(0.0);
        for m in 0..d {
            let fm = f[i * d + m];
            if fm != 0.0 {
                for (o, x) in row.iter_mut().zip(&in_x[m * k..(m + 1) * k]) {
                    *o += fm * x;
                }
            }
        }
    }
    if dp > 0 {
        out_xp.copy_from_slice(in_x);
    }
}

/// Propagate the exact mean and covariance of the response of `plan` under `road`.
///
/// `references` are the static references of `model.probes` (from
/// [`super::probe_references`]), used for the characteristic impact factors. Errors:
/// invalid settings or road, a road configuration without a finite filter (see the
/// module docs), references that do not match the probes, or a non-finite covariance.
pub fn propagate_covariance(
    model: &Model,
    plan: &StepPlan,
    references: &[StaticReference],
    road: &RandomRoad,
    settings: &CovarianceSettings,
) -> Result<CovarianceResult, VbiError> {
    let k_char = settings.characteristic_k;
    if !(k_char.is_finite() && k_char >= 0.0) {
        return Err(VbiError::invalid(Subsystem::Road, "characteristic_k", "finite and ≥ 0", k_char));
    }
    if references.len() != model.probes.len() {
        return Err(VbiError::ReferenceCount { references: references.len(), probes: model.probes.len() });
    }
    plan.check_model(model)?;
    let nd = plan.dofs();
    let nw = plan.wheels();
    let points = plan.schedule.point_count();
    if plan.operators.len() + 1 != points || plan.schedule.wheel_count() != nw {
        return Err(VbiError::Road("the plan's schedule does not match its step maps".into()));
    }
    if plan.unilateral {
        return Err(VbiError::Vehicle(
            "covariance propagation is linear and cannot represent a wheel leaving the road: it refuses \
             contact = \"unilateral\" (use Monte Carlo, or contact = \"linear\")"
                .into(),
        ));
    }
    let damped = plan.tyre_damping.iter().any(|&ct| ct != 0.0);
    if damped && road.model == InputModel::Spatial {
        return Err(VbiError::Road(
            "covariance propagation of the spatial model needs zero tyre damping: its wheel rate is the \
             slope of the gridded profile, which no finite filter reproduces (use the nonstationary \
             model, or set the tyre dampers to 0)"
                .into(),
        ));
    }
    let filter = RoadFilter::new(road, &plan.schedule, settings.pade_order)?;
    let d = filter.dimension;
    let layout = Layout { nd, d, dp: if damped && d > 0 { d } else { 0 } };
    let n = layout.size();
    let c = plan.coefficients;
    let dt = c.dt;
    let h = &filter.output;
    let geometry = ProbeGeometry::new(&model.bridge, &model.probes);
    let np = geometry.positions.len();

    // Initial state: u = E0·H·x0, u̇ = 0, ü = a_G + A_e·H·x0 (ṙ0 = 0), x = x_prev = x0.
    let mut t0 = vec![0.0; n * d];
    for i in 0..nd {
        for m in 0..d {
            let (mut e, mut a) = (0.0, 0.0);
            for j in 0..nw {
                e += plan.initial_from_elevation[i * nw + j] * h[j * d + m];
                a += plan.initial_acceleration_from_elevation[i * nw + j] * h[j * d + m];
            }
            t0[i * d + m] = e;
            t0[(layout.acceleration() + i) * d + m] = a;
        }
    }
    for m in 0..d {
        t0[(layout.filter() + m) * d + m] = 1.0;
        if layout.dp > 0 {
            t0[(layout.previous() + m) * d + m] = 1.0;
        }
    }
    let mut cov = vec![0.0; n * n];
    {
        let s0 = &filter.initial_covariance;
        let mut ts = vec![0.0; n * d];
        for i in 0..n {
            for m in 0..d {
                ts[i * d + m] = (0..d).map(|l| t0[i * d + l] * s0[l * d + m]).sum();
            }
        }
        for i in 0..n {
            for j in 0..n {
                cov[i * n + j] = (0..d).map(|m| ts[i * d + m] * t0[j * d + m]).sum();
            }
        }
    }
    if let Some(entry) = stationary_entry_covariance(model, plan, &filter, layout)? {
        cov = entry;
    }
    let mut mu = vec![0.0; nd];
    let mut mv = vec![0.0; nd];
    let mut ma = plan.initial_acceleration_from_loads.clone();

    let mut out = Outputs::new(np, nw, points);
    let mut coeff = vec![0.0; n];
    out.observe(plan, &geometry, layout, h, &cov, &mu, &mv, 0, &mut coeff)?;

    // Scratch, allocated once.
    let mut phi_r = vec![0.0; d * d];
    let mut q = vec![0.0; d * d];
    let mut work = vec![0.0; 3 * d * d];
    let mut wn = vec![0.0; nd * d];
    let mut wx = vec![0.0; nd * d];
    let mut gamma = vec![0.0; n * d];
    let mut gq = vec![0.0; n * d];
    let mut prod = vec![0.0; n * n];
    let mut trans = vec![0.0; n * n];
    let mut un = vec![0.0; nd];
    let mut cached_step = f64::NAN;
    let mut noisy = false;

    for (step, op) in plan.operators.iter().enumerate() {
        // Road transition over this step's Δs, reused while Δs repeats (the generator's
        // rule: to 1e-10 relative).
        if d > 0 {
            let ds = filter.step_distance(&plan.schedule, step);
            if ds == 0.0 {
                phi_r.fill(0.0);
                for i in 0..d {
                    phi_r[i * d + i] = 1.0;
                }
                noisy = false;
                cached_step = f64::NAN;
            } else if cached_step.is_nan() || (ds - cached_step).abs() > 1e-10 * ds {
                filter.transition(ds, &mut phi_r, &mut q, &mut work)?;
                cached_step = ds;
                noisy = true;
            } else {
                noisy = true;
            }
        }
        // Wheel terms: u₊ gets W_n·x₊ − W_ṙ·H·x/dt with W_n = (W_r + W_ṙ/dt)·H,
        // x₊ = F·x + ε; so the filter block of Φ is W_n·F − W_ṙ·H/dt and Γ_u = W_n.
        for i in 0..nd {
            for m in 0..d {
                let (mut s, mut r) = (0.0, 0.0);
                for j in 0..nw {
                    let hj = h[j * d + m];
                    s += op.from_elevation[i * nw + j] * hj;
                    if damped {
                        r += op.from_elevation_rate[i * nw + j] * hj / dt;
                    }
                }
                wn[i * d + m] = s + r;
                wx[i * d + m] = -r;
            }
            for m in 0..d {
                let s: f64 = (0..d).map(|l| wn[i * d + l] * phi_r[l * d + m]).sum();
                wx[i * d + m] += s;
            }
        }
        // P ← Φ·(Φ·P)ᵀ = Φ·P·Φᵀ.
        apply_step(op, &c, layout, &wx, &phi_r, &cov, &mut prod, n);
        for i in 0..n {
            for j in 0..n {
                trans[j * n + i] = prod[i * n + j];
            }
        }
        apply_step(op, &c, layout, &wx, &phi_r, &trans, &mut cov, n);
        // + Γ·Q·Γᵀ, Γ = [W_n; a7·a0·W_n; a0·W_n; I; 0].
        if noisy {
            gamma.fill(0.0);
            for i in 0..nd {
                for m in 0..d {
                    let w = wn[i * d + m];
                    gamma[i * d + m] = w;
                    gamma[(layout.velocity() + i) * d + m] = c.a7 * c.a0 * w;
                    gamma[(layout.acceleration() + i) * d + m] = c.a0 * w;
                }
            }
            for m in 0..d {
                gamma[(layout.filter() + m) * d + m] = 1.0;
            }
            for i in 0..n {
                for m in 0..d {
                    gq[i * d + m] = (0..d).map(|l| gamma[i * d + l] * q[l * d + m]).sum();
                }
            }
            for i in 0..n {
                let gi = &gq[i * d..(i + 1) * d];
                let row = &mut cov[i * n..(i + 1) * n];
                for (j, o) in row.iter_mut().enumerate() {
                    let gj = &gamma[j * d..(j + 1) * d];
                    *o += gi.iter().zip(gj).map(|(x, y)| x * y).sum::<f64>();
                }
            }
        }
        for i in 0..n {
            for j in 0..i {
                let v = 0.5 * (cov[i * n + j] + cov[j * n + i]);
                cov[i * n + j] = v;
                cov[j * n + i] = v;
            }
        }
        // Mean: the smooth-road step, in simulate's order.
        un.copy_from_slice(&op.from_loads);
        gemv_add(&op.from_displacement, &mu, &mut un);
        gemv_add(&op.from_velocity, &mv, &mut un);
        gemv_add(&op.from_acceleration, &ma, &mut un);
        for i in 0..nd {
            let an = c.a0 * (un[i] - mu[i]) - c.a2 * mv[i] - c.a3 * ma[i];
            mv[i] += c.a6 * ma[i] + c.a7 * an;
            ma[i] = an;
            mu[i] = un[i];
        }
        out.observe(plan, &geometry, layout, h, &cov, &mu, &mv, step + 1, &mut coeff)?;
    }

    // Characteristic (pointwise-envelope) impact factors.
    let mut characteristic_impact_factor = Vec::with_capacity(np);
    let mut characteristic_moment_impact_factor = Vec::with_capacity(np);
    for (p, reference) in references.iter().enumerate() {
        let upper = |mean: &[f64], std: &[f64]| {
            mean.iter().zip(std).map(|(m, s)| m + k_char * s).fold(f64::NEG_INFINITY, f64::max)
        };
        let lower =
            |mean: &[f64], std: &[f64]| mean.iter().zip(std).map(|(m, s)| m - k_char * s).fold(f64::INFINITY, f64::min);
        let d_env = upper(&out.mean_deflection[p], &out.std_deflection[p]);
        characteristic_impact_factor.push(impact_factor(d_env, reference.max_deflection));
        let m_s = reference.extreme_moment;
        let m_env = if m_s >= 0.0 {
            upper(&out.mean_moment[p], &out.std_moment[p])
        } else {
            lower(&out.mean_moment[p], &out.std_moment[p])
        };
        characteristic_moment_impact_factor.push(impact_factor(m_env, m_s));
    }
    let min_contact_reliability_index = (0..nw)
        .map(|j| {
            out.mean_contact_force[j]
                .iter()
                .zip(&out.std_contact_force[j])
                .map(|(m, s)| if *s > 0.0 { m / s } else { f64::INFINITY })
                .fold(f64::INFINITY, f64::min)
        })
        .collect();
    Ok(CovarianceResult {
        time: plan.schedule.times.clone(),
        front_position: plan.schedule.front_position.clone(),
        mean_deflection: out.mean_deflection,
        std_deflection: out.std_deflection,
        mean_moment: out.mean_moment,
        std_moment: out.std_moment,
        mean_contact_force: out.mean_contact_force,
        std_contact_force: out.std_contact_force,
        characteristic_impact_factor,
        characteristic_moment_impact_factor,
        characteristic_k: k_char,
        min_contact_reliability_index,
        filter_dimension: d,
        state_dimension: n,
        pade_order: filter.pade_order,
    })
}

/// The covariance of the augmented state at t = 0 for a stationary entry
/// ([`crate::model::EntryState::Stationary`]): the joint stationary law of the vehicle
/// on a rigid road and the road filter at the initial speed (the discrete Lyapunov
/// solution of [`super::entry::stationary_joint`], the same law the Monte Carlo engine
/// draws from), the bridge at rest, the acceleration from the equations of motion.
/// `None` for the equilibrium start (or a vehicle at rest, or no filter).
fn stationary_entry_covariance(
    model: &Model,
    plan: &StepPlan,
    filter: &RoadFilter,
    layout: Layout,
) -> Result<Option<Vec<f64>>, VbiError> {
    let nv = plan.vehicle_dofs;
    let d = filter.dimension;
    let v0 = plan.schedule.speed.first().copied().unwrap_or(0.0);
    if model.entry != crate::model::EntryState::Stationary || nv == 0 || d == 0 || v0 <= 0.0 {
        return Ok(None);
    }
    let nd = layout.nd;
    let nw = plan.wheels();
    let c = plan.coefficients;
    let (mut phi, mut q, mut work) = (vec![0.0; d * d], vec![0.0; d * d], vec![0.0; 3 * d * d]);
    filter.transition(v0 * c.dt, &mut phi, &mut q, &mut work)?;
    let step = plan.rigid_road_step(model)?;
    let joint = super::entry::stationary_joint(&step, &c, &phi, &q, &filter.output, d)?;
    // z = [x0 (d), u_v (nv), u̇_v (nv)] and its covariance.
    let nz = d + 2 * nv;
    let at = |i: usize| if i < d { 3 * nv + i } else { i - d };
    let sz = DMatrix::from_fn(nz, nz, |i, k| joint[(at(i), at(k))]);
    let n = layout.size();
    let h = &filter.output;
    let mut map = DMatrix::zeros(n, nz);
    for i in 0..nv {
        map[(i, d + i)] = 1.0;
        map[(layout.velocity() + i, d + nv + i)] = 1.0;
    }
    for i in 0..nd {
        let row = layout.acceleration() + i;
        for m in 0..d {
            let mut s = 0.0;
            for j in 0..nw {
                s += plan.initial_acceleration_from_elevation[i * nw + j] * h[j * d + m];
            }
            for k in 0..nv {
                let mut equilibrium = 0.0;
                for j in 0..nw {
                    equilibrium += plan.initial_from_elevation[k * nw + j] * h[j * d + m];
                }
                s -= plan.initial_acceleration_from_vehicle_displacement[i * nv + k] * equilibrium;
            }
            map[(row, m)] = s;
        }
        for k in 0..nv {
            map[(row, d + k)] = plan.initial_acceleration_from_vehicle_displacement[i * nv + k];
            map[(row, d + nv + k)] = plan.initial_acceleration_from_vehicle_velocity[i * nv + k];
        }
    }
    for m in 0..d {
        map[(layout.filter() + m, m)] = 1.0;
        if layout.dp > 0 {
            map[(layout.previous() + m, m)] = 1.0;
        }
    }
    let cov = &map * sz * map.transpose();
    Ok(Some((0..n).flat_map(|i| (0..n).map(move |k| (i, k))).map(|(i, k)| 0.5 * (cov[(i, k)] + cov[(k, i)])).collect()))
}

/// The recorded moments.
struct Outputs {
    mean_deflection: Vec<Vec<f64>>,
    std_deflection: Vec<Vec<f64>>,
    mean_moment: Vec<Vec<f64>>,
    std_moment: Vec<Vec<f64>>,
    mean_contact_force: Vec<Vec<f64>>,
    std_contact_force: Vec<Vec<f64>>,
}

impl Outputs {
    fn new(np: usize, nw: usize, points: usize) -> Self {
        let table = |rows: usize| (0..rows).map(|_| Vec::with_capacity(points)).collect::<Vec<Vec<f64>>>();
        Self {
            mean_deflection: table(np),
            std_deflection: table(np),
            mean_moment: table(np),
            std_moment: table(np),
            mean_contact_force: table(nw),
            std_contact_force: table(nw),
        }
    }

    /// Record time point `point` from the covariance `cov` (N×N) and the mean (u, u̇).
    #[allow(clippy::too_many_arguments)]
    fn observe(
        &mut self,
        plan: &StepPlan,
        geometry: &ProbeGeometry,
        layout: Layout,
        h: &[f64],
        cov: &[f64],
        mu: &[f64],
        mv: &[f64],
        point: usize,
        coeff: &mut [f64],
    ) -> Result<(), VbiError> {
        let n = layout.size();
        let nv = plan.vehicle_dofs;
        let nm = plan.modes;
        let d = layout.d;
        let dt = plan.coefficients.dt;
        for i in 0..n {
            let v = cov[i * n + i];
            if !v.is_finite() {
                let dof = if i < 3 * layout.nd {
                    plan.dof_names[i % layout.nd].clone()
                } else {
                    format!("road filter state {}", (i - 3 * layout.nd) % d.max(1))
                };
                return Err(VbiError::NonFinite { time: plan.schedule.times[point], step: point, dof });
            }
        }
        let modal_quadratic = |row: &[f64]| {
            let mut s = 0.0;
            for a in 0..nm {
                let ra = row[a];
                if ra == 0.0 {
                    continue;
                }
                let base = (nv + a) * n + nv;
                let r: f64 = (0..nm).map(|b| cov[base + b] * row[b]).sum();
                s += ra * r;
            }
            s.max(0.0).sqrt()
        };
        let xi = &mu[nv..];
        for p in 0..geometry.positions.len() {
            let dr = &geometry.deflection_rows[p];
            let mr = &geometry.moment_rows[p];
            self.mean_deflection[p].push(dr.iter().zip(xi).map(|(a, b)| a * b).sum());
            self.std_deflection[p].push(modal_quadratic(dr));
            self.mean_moment[p].push(mr.iter().zip(xi).map(|(a, b)| a * b).sum());
            self.std_moment[p].push(modal_quadratic(mr));
        }
        // Contact force P = G + kt·(h − z) + ct·(ḣ − ż), h = H·x + φᵀξ,
        // ḣ = H·(x − x_prev)/dt + φᵀξ̇ + v·ψᵀξ.
        let speed = plan.schedule.speed[point];
        for j in 0..plan.wheels() {
            let g = plan.static_loads[j];
            let Some(dof) = plan.wheel_dof[j] else {
                self.mean_contact_force[j].push(g);
                self.std_contact_force[j].push(0.0);
                continue;
            };
            let kt = plan.tyre_stiffness[j];
            let ct = plan.tyre_damping[j];
            let contact = &plan.contacts[point][j];
            coeff.fill(0.0);
            coeff[dof] -= kt;
            coeff[layout.velocity() + dof] -= ct;
            if contact.on_deck {
                for k in 0..nm {
                    coeff[nv + k] += kt * contact.mode_values[k] + ct * speed * contact.mode_slopes[k];
                    coeff[layout.velocity() + nv + k] += ct * contact.mode_values[k];
                }
            }
            for m in 0..d {
                coeff[layout.filter() + m] += kt * h[j * d + m];
                if layout.dp > 0 {
                    coeff[layout.filter() + m] += ct * h[j * d + m] / dt;
                    coeff[layout.previous() + m] -= ct * h[j * d + m] / dt;
                }
            }
            let mean = g + (0..layout.nd).map(|i| coeff[i] * mu[i] + coeff[layout.velocity() + i] * mv[i]).sum::<f64>();
            let mut var = 0.0;
            for a in 0..n {
                let ca = coeff[a];
                if ca == 0.0 {
                    continue;
                }
                let row = &cov[a * n..(a + 1) * n];
                var += ca * row.iter().zip(coeff.iter()).map(|(x, y)| x * y).sum::<f64>();
            }
            self.mean_contact_force[j].push(mean);
            self.std_contact_force[j].push(var.max(0.0).sqrt());
        }
        Ok(())
    }
}

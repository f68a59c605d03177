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

mod filter;
mod maximum;
mod outputs;
mod start;
mod step;

use super::history::ProbeGeometry;
use super::reference::StaticReference;
use super::single::impact_factor;
use crate::error::{Subsystem, VbiError};
use crate::model::Model;
use crate::road::inputs::{InputModel, RandomRoad};
use crate::solve::StepPlan;
use crate::solve::gemv_add;

pub use filter::{PadeDelay, RoadFilter};
pub use maximum::{
    ImpactFactorDistribution, MAXIMUM_LEVELS, MaximumDistribution, MaximumLaw, MaximumMethod, ProcessMoments,
    maximum_distribution, normal_cdf, up_crossing_rate,
};
use outputs::Outputs;
use start::stationary_entry_covariance;
use step::{Layout, add_noise, apply_step, wheel_terms};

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
    /// How the distribution of the maximum is formed from the up-crossing rate (default
    /// [`MaximumMethod::Markov`]; see [`maximum`](MaximumLaw)).
    pub maximum_method: MaximumMethod,
    /// Whether to compute the distribution of the maximum at all (default true; false
    /// leaves [`CovarianceResult::impact_factor_distribution`] and its moment twin
    /// empty, for callers that need only the moments).
    pub distribution_of_maximum: bool,
    /// Let a Padé delay of `pade_order` stand in for the road between vehicles of one
    /// lane under the `spatial` model (default false: refused, because its measured
    /// error is 8.7 % to 44 % of the std for followers 5.5 to 12 m behind; see
    /// docs/traffic.md §3). For measuring that error only.
    pub lane_delays: bool,
}

impl Default for CovarianceSettings {
    fn default() -> Self {
        Self {
            characteristic_k: DEFAULT_CHARACTERISTIC_K,
            pade_order: 1,
            maximum_method: MaximumMethod::default(),
            distribution_of_maximum: true,
            lane_delays: false,
        }
    }
}

/// Mean and standard deviation of the response at every time point.
///
/// The "characteristic" values are **pointwise envelopes**: max over t of
/// mean(t) + k·std(t). They are not the distribution of the maximum over the run (the
/// maximum of a random process exceeds its pointwise k·σ envelope with a probability far
/// above the pointwise 5 %). The distribution of the maximum itself, from Rice's
/// up-crossing rate of the exact moments of the response and its rate, is in
/// [`CovarianceResult::impact_factor_distribution`].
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
    /// Mean deflection rate, m/s (down), `[probe][time point]`.
    pub mean_deflection_rate: Vec<Vec<f64>>,
    /// Standard deviation of the deflection rate, m/s, `[probe][time point]`.
    pub std_deflection_rate: Vec<Vec<f64>>,
    /// Covariance of the deflection and its rate, m²/s, `[probe][time point]`.
    pub deflection_rate_covariance: Vec<Vec<f64>>,
    /// Mean moment rate, N·m/s, `[probe][time point]`.
    pub mean_moment_rate: Vec<Vec<f64>>,
    /// Standard deviation of the moment rate, N·m/s, `[probe][time point]`.
    pub std_moment_rate: Vec<Vec<f64>>,
    /// Covariance of the moment and its rate, (N·m)²/s, `[probe][time point]`.
    pub moment_rate_covariance: Vec<Vec<f64>>,
    /// Per probe: the distribution of the maximum deflection over the run (Rice's
    /// up-crossings, [`CovarianceSettings::maximum_method`]) and so of I = R_dm/R_sm − 1.
    pub impact_factor_distribution: Vec<ImpactFactorDistribution>,
    /// Per probe: the same for the moment, in the sense of the static extreme moment M_s
    /// (the maximum of the moment if M_s ≥ 0, of its negative otherwise).
    pub moment_impact_factor_distribution: Vec<ImpactFactorDistribution>,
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
    let damped = check_request(model, plan, references, road, settings)?;
    let k_char = settings.characteristic_k;
    let nd = plan.dofs();
    let nw = plan.wheels();
    let points = plan.schedule.point_count();
    let filter = RoadFilter::with_lane_delays(road, &plan.schedule, settings.pade_order, settings.lane_delays)?;
    let d = filter.dimension;
    let layout = Layout { nd, d, dp: if damped && d > 0 { d } else { 0 } };
    let n = layout.size();
    let c = plan.coefficients;
    let dt = c.dt;
    let h = &filter.output;
    let geometry = ProbeGeometry::new(&model.bridge, &model.probes);
    let np = geometry.positions.len();

    let mut cov = initial_covariance(plan, &filter, layout);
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
    let mut block_cache = filter::BlockCache::default();

    for step in 0..plan.steps() {
        let op = plan.operator(step)?;
        let op: &crate::solve::StepOperator = &op;
        // Road transition over this step's Δs, reused while Δs repeats (the generator's
        // rule: to 1e-10 relative).
        if d > 0 && filter.is_stacked() {
            noisy = filter.stacked_transition(step, &mut block_cache, &mut phi_r, &mut q)?;
        } else if d > 0 {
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
        wheel_terms(op, h, layout, nw, damped.then_some(dt), &phi_r, &mut wn, &mut wx);
        // P ← Φ·(Φ·P)ᵀ = Φ·P·Φᵀ.
        apply_step(op, &c, layout, &wx, &phi_r, &cov, &mut prod, n);
        for i in 0..n {
            for j in 0..n {
                trans[j * n + i] = prod[i * n + j];
            }
        }
        apply_step(op, &c, layout, &wx, &phi_r, &trans, &mut cov, n);
        if noisy {
            add_noise(&c, layout, &wn, &q, &mut gamma, &mut gq, &mut cov);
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

    let (characteristic_impact_factor, characteristic_moment_impact_factor) =
        characteristic_impact_factors(references, &out, k_char);
    let (impact_factor_distribution, moment_impact_factor_distribution) = if settings.distribution_of_maximum {
        maximum_distributions(references, &plan.schedule.times, &out, settings.maximum_method)?
    } else {
        (Vec::new(), Vec::new())
    };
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
        mean_deflection_rate: out.mean_deflection_rate,
        std_deflection_rate: out.std_deflection_rate,
        deflection_rate_covariance: out.deflection_rate_covariance,
        mean_moment_rate: out.mean_moment_rate,
        std_moment_rate: out.std_moment_rate,
        moment_rate_covariance: out.moment_rate_covariance,
        impact_factor_distribution,
        moment_impact_factor_distribution,
    })
}

/// The distributions of the maximum deflection and moment of every probe, as impact
/// factors. The moment is negated where the static extreme moment is negative, so that
/// its maximum is the extreme in the sense of M_s. The laws are independent and run in
/// parallel (each is a pure function of its moments, so the result is thread-count
/// independent).
fn maximum_distributions(
    references: &[StaticReference],
    time: &[f64],
    out: &Outputs,
    method: MaximumMethod,
) -> Result<(Vec<ImpactFactorDistribution>, Vec<ImpactFactorDistribution>), VbiError> {
    use rayon::prelude::*;
    // The law of one response from its moments, as an impact factor on `reference`.
    let law_of =
        |mean: &[f64], std: &[f64], mean_rate: &[f64], std_rate: &[f64], covariance_rate: &[f64], reference: f64| {
            let moments = ProcessMoments { time, mean, std, mean_rate, std_rate, covariance_rate };
            MaximumLaw::new(&moments, method)
                .map(|law| ImpactFactorDistribution::new(maximum_distribution(&law), reference))
        };
    let one = |p: usize, moment: bool| -> Result<ImpactFactorDistribution, VbiError> {
        let reference = &references[p];
        if !moment {
            return law_of(
                &out.mean_deflection[p],
                &out.std_deflection[p],
                &out.mean_deflection_rate[p],
                &out.std_deflection_rate[p],
                &out.deflection_rate_covariance[p],
                reference.max_deflection,
            );
        }
        let sign = if reference.extreme_moment >= 0.0 { 1.0 } else { -1.0 };
        let flip = |v: &[f64]| v.iter().map(|x| sign * x).collect::<Vec<f64>>();
        // Cov(−M, −Ṁ) = Cov(M, Ṁ): only the means change sign.
        law_of(
            &flip(&out.mean_moment[p]),
            &out.std_moment[p],
            &flip(&out.mean_moment_rate[p]),
            &out.std_moment_rate[p],
            &out.moment_rate_covariance[p],
            reference.extreme_moment.abs(),
        )
    };
    let np = references.len();
    let all: Vec<ImpactFactorDistribution> =
        (0..2 * np).into_par_iter().map(|k| one(k % np, k >= np)).collect::<Result<_, _>>()?;
    let mut all = all.into_iter();
    let deflection = all.by_ref().take(np).collect();
    Ok((deflection, all.collect()))
}

/// Refuse what covariance propagation cannot do (bad settings, references that do not
/// match the probes, a plan of another model, unilateral contact, tyre dampers under
/// the spatial model); whether a tyre has a damper.
fn check_request(
    model: &Model,
    plan: &StepPlan,
    references: &[StaticReference],
    road: &RandomRoad,
    settings: &CovarianceSettings,
) -> Result<bool, VbiError> {
    let k_char = settings.characteristic_k;
    if !(k_char.is_finite() && k_char >= 0.0) {
        return Err(VbiError::invalid(Subsystem::Road, "characteristic_k", "finite and ≥ 0", k_char));
    }
    if references.len() != model.probes.len() {
        return Err(VbiError::ReferenceCount { references: references.len(), probes: model.probes.len() });
    }
    plan.check_model(model)?;
    let points = plan.schedule.point_count();
    if plan.steps() + 1 != points || plan.schedule.wheel_count() != plan.wheels() {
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
    Ok(damped)
}

/// The covariance of the augmented state at t = 0 from the road filter's initial law:
/// u = E0·H·x0, u̇ = 0, ü = a_G + A_e·H·x0 (ṙ0 = 0), x = x_prev = x0.
fn initial_covariance(plan: &StepPlan, filter: &RoadFilter, layout: Layout) -> Vec<f64> {
    let (nd, d, n, nw) = (layout.nd, layout.d, layout.size(), plan.wheels());
    let h = &filter.output;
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
    cov
}

/// The characteristic (pointwise-envelope) impact factors of every probe, on deflection
/// and on moment: max_t(mean + k·std) (min_t(mean − k·std) for a negative static moment)
/// over the static reference, minus 1.
fn characteristic_impact_factors(references: &[StaticReference], out: &Outputs, k_char: f64) -> (Vec<f64>, Vec<f64>) {
    let mut characteristic_impact_factor = Vec::with_capacity(references.len());
    let mut characteristic_moment_impact_factor = Vec::with_capacity(references.len());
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
    (characteristic_impact_factor, characteristic_moment_impact_factor)
}

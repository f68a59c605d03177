//! The road as a finite linear filter in the distance travelled: the time-domain
//! models' state space and the Padé approximants of the trailing wheels' delay.

use nalgebra::{Complex, DMatrix, DVector};

use super::MAX_PADE_ORDER;
use crate::error::{Subsystem, VbiError};
use crate::road::WheelSchedule;
use crate::road::inputs::{InitialState, InputModel, RandomRoad, RoadStateSpace, TrailingWheels};
use crate::road::spectrum::SpectrumShape;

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
    /// Several vehicles: the filters of the input groups (docs/traffic.md §3), whose
    /// states are stacked block-diagonally; empty for one vehicle.
    blocks: Vec<FilterBlock>,
}

/// One input group's filter within a [`RoadFilter`] of several vehicles.
#[derive(Debug, Clone)]
struct FilterBlock {
    /// The group's filter, on its own schedule.
    filter: RoadFilter,
    /// The group's schedule (one vehicle, or a lane leader with its followers at fixed
    /// distances behind), in its travel coordinate.
    schedule: WheelSchedule,
    /// Index of its first state in the stacked state.
    offset: usize,
}

/// Per block of a several-vehicle filter: the last step length and its Φ and Q, reused
/// while the step length repeats (as the one-vehicle propagation does).
#[derive(Debug, Default)]
pub(super) struct BlockCache {
    entries: Vec<(f64, Vec<f64>, Vec<f64>)>,
}

impl RoadFilter {
    /// The filter of `road` on `schedule`, with trailing wheels through Padé order
    /// `pade_order` (spatial model only; the time-domain models need 1).
    pub fn new(road: &RandomRoad, schedule: &WheelSchedule, pade_order: usize) -> Result<Self, VbiError> {
        Self::with_lane_delays(road, schedule, pade_order, false)
    }

    /// [`Self::new`], with `lane_delays` letting Padé delays stand in for the road
    /// between vehicles of one lane (see [`super::CovarianceSettings::lane_delays`]).
    pub fn with_lane_delays(
        road: &RandomRoad,
        schedule: &WheelSchedule,
        pade_order: usize,
        lane_delays: bool,
    ) -> Result<Self, VbiError> {
        road.validate()?;
        if !schedule.vehicles.is_empty() && road.model != InputModel::Smooth {
            return Self::of_traffic(road, schedule, pade_order, lane_delays);
        }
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
                blocks: Vec::new(),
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
        Ok(Self {
            dimension: d,
            output,
            stationary_covariance: stationary,
            initial_covariance,
            pade_order,
            kind,
            rule,
            blocks: Vec::new(),
        })
    }

    /// The filter of several vehicles: one block per input group
    /// ([`crate::road::traffic_inputs`]), stacked. Several vehicles in one lane
    /// (spatial input) are refused unless `lane_delays`: then the followers are Padé
    /// delays behind the leader's front wheel, which needs them to keep their distance.
    fn of_traffic(
        road: &RandomRoad,
        schedule: &WheelSchedule,
        pade_order: usize,
        lane_delays: bool,
    ) -> Result<Self, VbiError> {
        let wheels = schedule.wheel_count();
        let mut blocks = Vec::new();
        let mut offset = 0;
        let mut groups_output = Vec::new();
        for group in crate::road::traffic_inputs::input_groups(road, schedule) {
            if !group.schedule.vehicles.is_empty() && !lane_delays {
                return Err(VbiError::Road(format!(
                    "covariance propagation cannot follow several vehicles in one lane (lane {}) on the spatial road: \
                     the road between them would be a Padé delay, whose error, measured against Monte Carlo, is 8.7 % \
                     to 44 % of the std for followers 5.5 to 12 m behind (docs/traffic.md §3); use Monte Carlo, or put \
                     the vehicles in different lanes",
                    group.key
                )));
            }
            let single = fixed_distance_schedule(&group.schedule)?;
            let filter = RoadFilter::new(&group.road, &single, pade_order)?;
            groups_output.push((group.wheels, offset, filter.dimension));
            let dimension = filter.dimension;
            blocks.push(FilterBlock { filter, schedule: single, offset });
            offset += dimension;
        }
        let d = offset;
        let mut output = vec![0.0; wheels * d];
        let (mut stationary, mut initial) = (vec![0.0; d * d], vec![0.0; d * d]);
        for (block, (group_wheels, base, bd)) in blocks.iter().zip(&groups_output) {
            for (local, &j) in group_wheels.iter().enumerate() {
                for m in 0..*bd {
                    output[j * d + base + m] = block.filter.output[local * bd + m];
                }
            }
            for i in 0..*bd {
                for m in 0..*bd {
                    stationary[(base + i) * d + base + m] = block.filter.stationary_covariance[i * bd + m];
                    initial[(base + i) * d + base + m] = block.filter.initial_covariance[i * bd + m];
                }
            }
        }
        let first = &blocks[0].filter;
        Ok(Self {
            dimension: d,
            output,
            stationary_covariance: stationary,
            initial_covariance: initial,
            pade_order,
            kind: first.kind.clone(),
            rule: first.rule,
            blocks,
        })
    }

    /// True for the filter of several vehicles (stacked blocks).
    pub(super) fn is_stacked(&self) -> bool {
        !self.blocks.is_empty()
    }

    /// Φ and Q of step n → n + 1 of a several-vehicle filter: each block over its own
    /// step length. Returns whether any block moved (else Φ = I and there is no noise).
    pub(super) fn stacked_transition(
        &self,
        n: usize,
        cache: &mut BlockCache,
        phi: &mut [f64],
        q: &mut [f64],
    ) -> Result<bool, VbiError> {
        let d = self.dimension;
        phi[..d * d].fill(0.0);
        q[..d * d].fill(0.0);
        if cache.entries.len() != self.blocks.len() {
            cache.entries = self
                .blocks
                .iter()
                .map(|b| (f64::NAN, vec![0.0; b.filter.dimension.pow(2)], vec![0.0; b.filter.dimension.pow(2)]))
                .collect();
        }
        let mut moved = false;
        for (block, (cached, bphi, bq)) in self.blocks.iter().zip(cache.entries.iter_mut()) {
            let bd = block.filter.dimension;
            let base = block.offset;
            let ds = block.filter.step_distance(&block.schedule, n);
            if ds == 0.0 {
                for i in 0..bd {
                    phi[(base + i) * d + base + i] = 1.0;
                }
                continue;
            }
            moved = true;
            if cached.is_nan() || (ds - *cached).abs() > 1e-10 * ds {
                let mut work = vec![0.0; 3 * bd * bd];
                block.filter.transition(ds, bphi, bq, &mut work)?;
                *cached = ds;
            }
            for i in 0..bd {
                for m in 0..bd {
                    phi[(base + i) * d + base + m] = bphi[i * bd + m];
                    q[(base + i) * d + base + m] = bq[i * bd + m];
                }
            }
        }
        Ok(moved)
    }

    /// Step length Δs of step n → n + 1, m (the generator's rule).
    pub(super) fn step_distance(&self, schedule: &WheelSchedule, n: usize) -> f64 {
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

/// A group's schedule in the one-vehicle form the filters take: a single vehicle as it
/// is; a lane's vehicles as wheels at fixed distances behind the leader's front axle.
/// An error if those distances change over the run (the vehicles do not share a speed
/// law).
fn fixed_distance_schedule(group: &WheelSchedule) -> Result<WheelSchedule, VbiError> {
    if group.vehicles.is_empty() {
        return Ok(group.clone());
    }
    let wheels = group.wheel_count();
    let behind = |n: usize, j: usize| group.front_position[n] - group.wheel_position(n, j);
    let mut offsets = Vec::with_capacity(wheels);
    for j in 0..wheels {
        let d0 = behind(0, j);
        if let Some(n) = (0..group.point_count()).find(|&n| (behind(n, j) - d0).abs() > 1e-9 * d0.abs().max(1.0)) {
            return Err(VbiError::Road(format!(
                "covariance propagation of one lane needs its vehicles to keep their distance (the same speed law): \
                 wheel {} is {:.3} m behind the lane's leader at t = 0 and {:.3} m at t = {:.3} s; use Monte Carlo, or \
                 put the vehicles in different lanes",
                j + 1,
                d0,
                behind(n, j),
                group.times[n]
            )));
        }
        offsets.push(d0.max(0.0));
    }
    Ok(WheelSchedule { wheel_offsets: offsets, vehicles: Vec::new(), wheel_vehicle: Vec::new(), ..group.clone() })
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

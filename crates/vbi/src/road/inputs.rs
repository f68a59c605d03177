//! Random wheel-input models: `spatial`, `nonstationary`, `stationary` (model notes §6).
//!
//! All three share one PSD (a [`RoadSpectrum`]):
//!
//! - [`InputModel::Spatial`]: one profile per sample along the whole path, sampled at
//!   every wheel's position `x_j(t) = s(t) − d_j`. A trailing wheel sees exactly what the
//!   front wheel saw, for any speed law. Rate `ṙ_j = r′(x_j)·v`.
//! - [`InputModel::Nonstationary`]: the paper's Eq. 20 with the correct gain,
//!   `dq_f/dt = −Ω_c·v·q_f + b·√v·W1(t)`, and for each trailing wheel at distance `l`
//!   the paper's Eq. 24 (a first-order Padé delay) written without differentiating
//!   noise: `p = q_r + q_f`, `dp/dt = (2v/l)·(2q_f − p)`. In terms of the distance
//!   travelled both are one linear time-invariant system
//!   `d/ds [q_f, p_1 … p_J] = A·[q_f, p_1 … p_J] + [b, 0 … 0]·w(s)` ([`RoadStateSpace`]),
//!   discretized exactly over the distance `Δs_n = s_{n+1} − s_n` of every step (this is
//!   "v frozen at Δs/dt over the step"). `Δs = 0` is the identity: a stopped wheel's
//!   input is frozen.
//! - [`InputModel::Stationary`]: the same with `Δs = v0·dt` (v frozen at the initial
//!   speed); the paper's "stationary random inputs".
//! - [`InputModel::Smooth`]: r = 0.
//!
//! For the time-domain models the rate is the backward difference
//! `ṙ_n = (r_n − r_{n−1})/dt`, 0 at n = 0 (the inputs have no derivative; the rate only
//! matters if a tyre damper is present).
//!
//! Sample `i` draws only from [`sample_rng`]`(seed, i)`, so a result never depends on
//! the number of threads or the order in which samples are evaluated.

use rand::RngExt;
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;

use super::profile::{GriddedProfile, OuLayout, harmonic_profile, moving_average};
use super::spectrum::{RoadSpectrum, SpectrumShape};
use super::{EntryRoad, PreparedInputs, RoadProfile, Unprepared, WheelInputGenerator, WheelSchedule, sample_rng};
use crate::error::VbiError;

/// Default grid step of spatial profiles, m (model notes §6: dx ≤ 0.05 m).
pub const DEFAULT_GRID_STEP: f64 = 0.05;

/// Which random wheel-input model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum InputModel {
    /// The profile sampled at each wheel's position (exact; the default random model).
    #[default]
    Spatial,
    /// The paper's Eqs. 20 and 24 with the correct gain, exact steps in Δs.
    Nonstationary,
    /// As `Nonstationary` with v frozen at the initial speed v0.
    Stationary,
    /// A smooth road, r = 0 (the default when a scenario has no `[road]` table).
    Smooth,
}

impl InputModel {
    /// Canonical names, in declaration order.
    pub const NAMES: &[&str] = &["spatial", "nonstationary", "stationary", "smooth"];

    /// Parse a name (case-insensitive; `non-stationary` is accepted).
    pub fn from_name(name: &str) -> Option<Self> {
        match name.trim().to_ascii_lowercase().as_str() {
            "spatial" => Some(Self::Spatial),
            "nonstationary" | "non-stationary" | "non_stationary" => Some(Self::Nonstationary),
            "stationary" => Some(Self::Stationary),
            "smooth" => Some(Self::Smooth),
            _ => None,
        }
    }

    /// The canonical name.
    pub fn name(self) -> &'static str {
        match self {
            Self::Spatial => "spatial",
            Self::Nonstationary => "nonstationary",
            Self::Stationary => "stationary",
            Self::Smooth => "smooth",
        }
    }
}

/// How the time-domain models (`nonstationary`, `stationary`) give the trailing
/// wheels' inputs. The spatial model's trailing wheels are always exact.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum TrailingWheels {
    /// The paper's Eq. 24: a first-order Padé approximation of the delay τ = l/v,
    /// integrated through p = q_r + q_f (the default).
    #[default]
    Pade,
    /// The exact delay: each trailing wheel sees the road the front wheel saw at the
    /// same point (at constant speed, q_r(t) = q_f(t − l/v)). Between the front wheel's
    /// time points the road is interpolated linearly; behind the front's start it is
    /// continued backwards from the front's initial value with the exact OU step on
    /// the `grid_step` grid (at most 10 000 points; zero for a zero initial state).
    /// For `stationary` the
    /// positions are the virtual ones, v0·t, so the delay is l/v0.
    Exact,
}

impl TrailingWheels {
    /// Canonical names, in declaration order.
    pub const NAMES: &[&str] = &["pade", "exact"];

    /// Parse `"pade"` (or `"padé"`) or `"exact"` (case-insensitive).
    pub fn from_name(name: &str) -> Option<Self> {
        match name.trim().to_lowercase().as_str() {
            "pade" | "padé" => Some(Self::Pade),
            "exact" => Some(Self::Exact),
            _ => None,
        }
    }

    /// The canonical name.
    pub fn name(self) -> &'static str {
        match self {
            Self::Pade => "pade",
            Self::Exact => "exact",
        }
    }
}

/// The state of the road process where a sample starts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum InitialState {
    /// Drawn from the stationary law (default).
    #[default]
    Stationary,
    /// Zero, as in the paper's Fig. 2.
    Zero,
}

impl InitialState {
    /// Canonical names.
    pub const NAMES: &[&str] = &["stationary", "zero"];

    /// Parse `"stationary"` or `"zero"` (case-insensitive).
    pub fn from_name(name: &str) -> Option<Self> {
        match name.trim().to_ascii_lowercase().as_str() {
            "stationary" => Some(Self::Stationary),
            "zero" => Some(Self::Zero),
            _ => None,
        }
    }

    /// The canonical name.
    pub fn name(self) -> &'static str {
        match self {
            Self::Stationary => "stationary",
            Self::Zero => "zero",
        }
    }
}

/// A random road and the model that turns it into wheel inputs.
#[derive(Debug, Clone)]
pub struct RandomRoad {
    /// The PSD.
    pub spectrum: RoadSpectrum,
    /// The wheel-input model.
    pub model: InputModel,
    /// Initial state (default stationary). For `spatial` it pins the profile at the
    /// front axle's starting position; the power-law (harmonic) profile ignores it.
    pub initial: InitialState,
    /// Scenario seed.
    pub seed: u64,
    /// Grid step of spatial profiles, m (default 0.05, at most 0.05).
    pub grid_step: f64,
    /// Tyre contact length of the moving-average filter, m (`None`, the default: off).
    /// Spatial model only.
    pub patch_length: Option<f64>,
    /// Trailing wheels of the time-domain models (default: the paper's Padé delay).
    pub trailing: TrailingWheels,
}

impl RandomRoad {
    /// A road with the given spectrum, model and seed, and the defaults: stationary
    /// initial state, 0.05 m grid, no tyre patch, Padé trailing wheels.
    pub fn new(spectrum: RoadSpectrum, model: InputModel, seed: u64) -> Self {
        Self {
            spectrum,
            model,
            initial: InitialState::Stationary,
            seed,
            grid_step: DEFAULT_GRID_STEP,
            patch_length: None,
            trailing: TrailingWheels::Pade,
        }
    }

    /// Check the spectrum, the grid step (0 < dx ≤ 0.05 m) and the tyre patch (finite,
    /// > 0, spatial model only).
    pub fn validate(&self) -> Result<(), VbiError> {
        self.spectrum.validate()?;
        if !(self.grid_step.is_finite() && self.grid_step > 0.0 && self.grid_step <= DEFAULT_GRID_STEP * (1.0 + 1e-12))
        {
            return Err(VbiError::Road(format!(
                "grid_step must be in (0, {DEFAULT_GRID_STEP}] m, got {}",
                self.grid_step
            )));
        }
        if let Some(patch) = self.patch_length {
            if !(patch.is_finite() && patch > 0.0) {
                return Err(VbiError::Road(format!("patch_length must be finite and > 0 m, got {patch}")));
            }
            if self.model != InputModel::Spatial {
                return Err(VbiError::Road(format!(
                    "patch_length applies to the spatial model only, not `{}`",
                    self.model.name()
                )));
            }
        }
        Ok(())
    }

    /// As [`WheelInputGenerator::generate`], but returning an error (invalid road or
    /// schedule, or a profile too long to build) instead of filling NaN.
    pub fn try_generate(
        &self,
        schedule: &WheelSchedule,
        sample: u64,
        elevation: &mut [f64],
        rate: &mut [f64],
    ) -> Result<(), VbiError> {
        self.validate()?;
        check_schedule(schedule)?;
        let size = schedule.point_count() * schedule.wheel_count();
        if elevation.len() != size || rate.len() != size {
            return Err(VbiError::Road(format!(
                "wheel-input buffers have {} and {} values, expected {size}",
                elevation.len(),
                rate.len()
            )));
        }
        if size == 0 {
            return Ok(());
        }
        match self.model {
            InputModel::Smooth => {
                elevation.fill(0.0);
                rate.fill(0.0);
                Ok(())
            }
            InputModel::Spatial => {
                let profile = self.spatial_profile(schedule, sample)?;
                let wheels = schedule.wheel_count();
                for n in 0..schedule.point_count() {
                    for j in 0..wheels {
                        let x = schedule.wheel_position(n, j);
                        elevation[n * wheels + j] = profile.elevation(x);
                        rate[n * wheels + j] = profile.slope(x) * schedule.speed[n];
                    }
                }
                Ok(())
            }
            InputModel::Nonstationary | InputModel::Stationary => self.time_domain(schedule, sample, elevation, rate),
        }
    }

    /// The profile that sample `sample` of the spatial model uses on `schedule`: it
    /// covers `schedule.path_extent()` with a margin of two grid steps (plus half the
    /// tyre patch), on a grid through the front axle's starting position.
    pub fn spatial_profile(&self, schedule: &WheelSchedule, sample: u64) -> Result<GriddedProfile, VbiError> {
        self.validate()?;
        check_schedule(schedule)?;
        self.spatial_profile_of_checked(schedule, sample)
    }

    /// The grid of the shaped spectrum's spatial profiles on `schedule`: anchored at the
    /// front axle's starting position, covering `schedule.path_extent()` with a margin
    /// of two grid steps plus half the tyre patch.
    fn spatial_ou_layout(&self, schedule: &WheelSchedule) -> Result<OuLayout, VbiError> {
        let (lo, hi) = schedule.path_extent();
        let margin = 2.0 * self.grid_step + 0.5 * self.patch_length.unwrap_or(0.0);
        let anchor = schedule.front_position.first().copied().unwrap_or(0.0);
        OuLayout::new(
            &self.spectrum,
            anchor,
            (anchor - lo).max(0.0) + margin,
            (hi - anchor).max(0.0) + margin,
            self.grid_step,
            self.initial,
        )
    }

    /// [`Self::spatial_profile`] once the road and the schedule have been checked.
    fn spatial_profile_of_checked(&self, schedule: &WheelSchedule, sample: u64) -> Result<GriddedProfile, VbiError> {
        let mut rng = sample_rng(self.seed, sample);
        let (lo, hi) = schedule.path_extent();
        let patch = self.patch_length.unwrap_or(0.0);
        let margin = 2.0 * self.grid_step + 0.5 * patch;
        let profile = match self.spectrum.shape {
            SpectrumShape::Shaped { .. } => {
                let layout = self.spatial_ou_layout(schedule)?;
                let mut elevation = vec![0.0; layout.points()];
                layout.generate(&mut elevation, 1, 0, &mut rng);
                GriddedProfile { start: layout.start(), step: self.grid_step, elevation }
            }
            SpectrumShape::PowerLaw { .. } => {
                harmonic_profile(&self.spectrum, lo - margin, hi - lo + 2.0 * margin, self.grid_step, &mut rng)?
            }
        };
        Ok(match self.patch_length {
            Some(a) => moving_average(&profile, a),
            None => profile,
        })
    }

    /// The state-space system the time-domain models integrate for `schedule`'s wheels,
    /// and for each wheel its state index (0 = the front process q_f; k ≥ 1 = p_k, whose
    /// wheel input is p_k − q_f). Wheels at the same offset share a state; offsets ≤ 0
    /// are the front wheel.
    pub fn state_space(&self, schedule: &WheelSchedule) -> Result<(RoadStateSpace, Vec<usize>), VbiError> {
        let mut trailing: Vec<f64> = Vec::new();
        let mut index = Vec::with_capacity(schedule.wheel_count());
        for &d in &schedule.wheel_offsets {
            if d <= 0.0 {
                index.push(0);
            } else if let Some(k) = trailing.iter().position(|&l| l == d) {
                index.push(k + 1);
            } else {
                trailing.push(d);
                index.push(trailing.len());
            }
        }
        let space = RoadStateSpace::new(self.spectrum.filter_rate(), self.spectrum.filter_gain(), trailing)?;
        Ok((space, index))
    }

    fn time_domain(
        &self,
        schedule: &WheelSchedule,
        sample: u64,
        elevation: &mut [f64],
        rate: &mut [f64],
    ) -> Result<(), VbiError> {
        self.time_domain_plan(schedule)?.fill(sample, elevation, rate);
        Ok(())
    }

    /// The per-step exact transitions and noise factors of the time-domain models on
    /// `schedule`: they depend on the step's Δs only, so every sample shares them.
    fn time_domain_plan(&self, schedule: &WheelSchedule) -> Result<TimeDomainPlan, VbiError> {
        let exact = self.trailing == TrailingWheels::Exact;
        let (space, index) = if exact {
            let space = RoadStateSpace::new(self.spectrum.filter_rate(), self.spectrum.filter_gain(), Vec::new())?;
            (space, vec![0; schedule.wheel_count()])
        } else {
            self.state_space(schedule)?
        };
        let dim = space.dimension();
        let points = schedule.point_count();
        let stationary = space.stationary_covariance();
        let mut initial_factor = vec![0.0; dim * dim];
        lower_cholesky(&stationary, dim, &mut initial_factor);
        let stationary_step = match self.model {
            InputModel::Stationary => Some(schedule.speed.first().copied().unwrap_or(0.0) * schedule.time_step),
            _ => None,
        };
        let mut work = vec![0.0; 3 * dim * dim];
        let mut transition = vec![0.0; dim * dim];
        let mut covariance = vec![0.0; dim * dim];
        let mut factor = vec![0.0; dim * dim];
        let mut cached_step = f64::NAN;
        let mut steps = Vec::with_capacity(points.saturating_sub(1));
        let mut factors: Vec<(Vec<f64>, Vec<f64>)> = Vec::new();
        for n in 0..points.saturating_sub(1) {
            let ds = stationary_step.unwrap_or(schedule.front_position[n + 1] - schedule.front_position[n]).max(0.0);
            if ds == 0.0 {
                steps.push(None);
                continue;
            }
            // Reuse the last step's factors when Δs repeats (constant speed; to 1e-10
            // relative, the rounding of s_{n+1} − s_n).
            if (ds - cached_step).abs() > 1e-10 * ds || cached_step.is_nan() {
                space.transition_with(ds, &stationary, &mut transition, &mut covariance, &mut work);
                lower_cholesky(&covariance, dim, &mut factor);
                cached_step = ds;
                factors.push((transition.clone(), factor.clone()));
            }
            steps.push(Some(factors.len() - 1));
        }
        Ok(TimeDomainPlan {
            dim,
            index,
            wheels: schedule.wheel_count(),
            points,
            time_step: schedule.time_step,
            seed: self.seed,
            initial: self.initial,
            initial_factor,
            steps,
            factors,
            delay: exact.then(|| {
                let positions: Vec<f64> = match stationary_step {
                    Some(ds) => {
                        let start = schedule.front_position.first().copied().unwrap_or(0.0);
                        (0..points).map(|n| start + n as f64 * ds).collect()
                    }
                    None => schedule.front_position.clone(),
                };
                DelayTaps::new(
                    &positions,
                    &schedule.wheel_offsets,
                    self.grid_step,
                    self.spectrum.filter_rate(),
                    stationary[0],
                )
            }),
        })
    }
}

/// What every sample of a time-domain model shares on one schedule.
struct TimeDomainPlan {
    dim: usize,
    index: Vec<usize>,
    wheels: usize,
    points: usize,
    time_step: f64,
    seed: u64,
    initial: InitialState,
    initial_factor: Vec<f64>,
    /// Per step: index into `factors`, or `None` when the vehicle does not move.
    steps: Vec<Option<usize>>,
    /// Distinct (transition Φ, lower Cholesky factor of Q), row-major dim².
    factors: Vec<(Vec<f64>, Vec<f64>)>,
    /// [`TrailingWheels::Exact`]: how every wheel's input is read off the front
    /// process (`None` for the Padé model, whose state holds the trailing wheels).
    delay: Option<DelayTaps>,
}

/// Most grid points of [`DelayTaps`]' backward continuation (its step is `grid_step`, or
/// longest offset / this when that is coarser: 0.42 mm for a 4.2 m wheelbase).
const MAX_BEHIND_POINTS: usize = 10_000;

/// The exact delay of [`TrailingWheels::Exact`], shared by all samples.
///
/// The front process is the road at the front axle's (possibly virtual) positions
/// `P_n`; a wheel at offset `l` is at `P_n − l`. Behind the start (`P_n − l < P_0`) the
/// road continues backwards from the front's initial value on a grid of step `h`, with
/// the exact backward OU step (the stationary OU process is reversible), or is zero for
/// a zero initial state. Values between grid points are interpolated linearly, as the
/// spatial model does on its grid.
struct DelayTaps {
    /// Backward grid points (each h further behind P_0).
    behind: usize,
    /// exp(−Ω_c·h), the backward OU transition over one grid step.
    behind_transition: f64,
    /// √(σ²·(1 − exp(−2Ω_c·h))), its noise standard deviation, m.
    behind_noise: f64,
    /// Per `[point][wheel]`: `(a, b, w)`, the input being `v[a] + w·(v[b] − v[a])` with
    /// `v` = the front values at the `points` time points, then the `behind` backward
    /// grid values.
    taps: Vec<(usize, usize, f64)>,
}

impl DelayTaps {
    /// Taps for wheels at `offsets` behind the front positions `positions` (non-decreasing).
    fn new(positions: &[f64], offsets: &[f64], grid_step: f64, rate: f64, variance: f64) -> Self {
        let points = positions.len();
        let start = positions.first().copied().unwrap_or(0.0);
        let longest = offsets.iter().fold(0.0f64, |m, &d| m.max(d));
        // At most MAX_BEHIND_POINTS grid points behind the start, whatever `grid_step`.
        let grid_step = grid_step.max(longest / MAX_BEHIND_POINTS as f64);
        let behind = if longest > 0.0 { (longest / grid_step).ceil() as usize + 1 } else { 0 };
        let behind_transition = (-rate * grid_step).exp();
        let behind_noise = (variance * (1.0 - behind_transition * behind_transition)).max(0.0).sqrt();
        // Backward value k (k = 0 is the front's initial value, index 0 of `v`).
        let back = |k: usize| if k == 0 { 0 } else { points + k - 1 };
        let mut taps = Vec::with_capacity(points * offsets.len());
        for (n, &p) in positions.iter().enumerate() {
            for &d in offsets {
                if d <= 0.0 {
                    taps.push((n, n, 0.0));
                    continue;
                }
                let x = p - d;
                if x >= start {
                    // Last m with P_m ≤ x (x ≤ P_n, so m ≤ n).
                    let m = positions.partition_point(|&q| q <= x).saturating_sub(1);
                    let tap = match positions.get(m + 1) {
                        Some(&next) if next > positions[m] => {
                            (m, m + 1, ((x - positions[m]) / (next - positions[m])).clamp(0.0, 1.0))
                        }
                        _ => (m, m, 0.0),
                    };
                    taps.push(tap);
                } else {
                    let y = (start - x) / grid_step;
                    let k = (y.floor() as usize).min(behind.saturating_sub(1));
                    taps.push((back(k), back(k + 1), (y - k as f64).clamp(0.0, 1.0)));
                }
            }
        }
        Self { behind, behind_transition, behind_noise, taps }
    }
}

impl TimeDomainPlan {
    /// Run the state recursion of one sample from `rng` and hand the state at every
    /// time point to `visit(n, state)`, for any dimension (the block version below
    /// specializes dimensions 1–4 and does the same arithmetic).
    fn run_any(&self, rng: &mut ChaCha8Rng, mut visit: impl FnMut(usize, &[f64])) {
        let dim = self.dim;
        let mut state = vec![0.0f64; dim];
        let mut noise = vec![0.0f64; dim];
        let mut next = vec![0.0f64; dim];
        if self.initial == InitialState::Stationary {
            draw(&self.initial_factor, dim, &mut noise, rng);
            state.copy_from_slice(&noise);
        }
        for n in 0..self.points {
            visit(n, &state);
            if n + 1 == self.points {
                break;
            }
            let Some(f) = self.steps[n] else { continue };
            let (transition, factor) = &self.factors[f];
            draw(factor, dim, &mut noise, rng);
            for i in 0..dim {
                let row = &transition[i * dim..(i + 1) * dim];
                next[i] = row.iter().zip(state.iter()).map(|(a, x)| a * x).sum::<f64>() + noise[i];
            }
            state.copy_from_slice(&next);
        }
    }

    /// [`Self::run_any`] for `rngs.len()` samples at once, with the dimension a
    /// constant so that the small matrix products unroll. The state is handed to
    /// `visit(n, state)` laid out `[component][lane]` (`rngs.len()` lanes). Each lane
    /// draws from its own stream in the same order and does the same arithmetic as
    /// `run_any`, so the values do not depend on the block; the update runs across
    /// lanes, which vectorizes.
    fn run_block_fixed<const D: usize>(&self, rngs: &mut [ChaCha8Rng], mut visit: impl FnMut(usize, &[f64])) {
        let count = rngs.len();
        let mut state = vec![0.0f64; D * count];
        let mut xi = vec![0.0f64; D * count];
        let mut next = vec![0.0f64; D * count];
        let draw_all = |xi: &mut [f64], rngs: &mut [ChaCha8Rng]| {
            for (lane, rng) in rngs.iter_mut().enumerate() {
                for d in 0..D {
                    xi[d * count + lane] = rng.sample(StandardNormal);
                }
            }
        };
        // out[i] = Σ_{k<D} a[i,k]·x[k] (+ Σ_{k≤i} l[i,k]·ξ[k]) lane by lane.
        let affine = |a: &[f64], x: &[f64], lower: &[f64], xi: &[f64], with_drift: bool, out: &mut [f64]| {
            for i in 0..D {
                let row = &mut out[i * count..(i + 1) * count];
                for (lane, value) in row.iter_mut().enumerate() {
                    let mut noise = lower[i * D] * xi[lane];
                    for k in 1..=i {
                        noise += lower[i * D + k] * xi[k * count + lane];
                    }
                    *value = if with_drift {
                        let mut sum = a[i * D] * x[lane];
                        for k in 1..D {
                            sum += a[i * D + k] * x[k * count + lane];
                        }
                        sum + noise
                    } else {
                        noise
                    };
                }
            }
        };
        if self.initial == InitialState::Stationary {
            draw_all(&mut xi, rngs);
            let factor = &self.initial_factor[..D * D];
            affine(factor, &[], factor, &xi, false, &mut state);
        }
        for n in 0..self.points {
            visit(n, &state);
            if n + 1 == self.points {
                break;
            }
            let Some(f) = self.steps[n] else { continue };
            let (transition, factor) = &self.factors[f];
            draw_all(&mut xi, rngs);
            affine(&transition[..D * D], &state, &factor[..D * D], &xi, true, &mut next);
            std::mem::swap(&mut state, &mut next);
        }
    }

    /// The states of `rngs.len()` samples, `[component][lane]`, at every time point.
    fn run_block(&self, rngs: &mut [ChaCha8Rng], mut visit: impl FnMut(usize, &[f64])) {
        let count = rngs.len();
        match self.dim {
            1 => self.run_block_fixed::<1>(rngs, visit),
            2 => self.run_block_fixed::<2>(rngs, visit),
            3 => self.run_block_fixed::<3>(rngs, visit),
            4 => self.run_block_fixed::<4>(rngs, visit),
            dim => {
                // One lane at a time, gathered into the block layout per time point.
                let mut states = vec![0.0f64; self.points * dim * count];
                for (lane, rng) in rngs.iter_mut().enumerate() {
                    self.run_any(rng, |n, state| {
                        for (d, x) in state.iter().enumerate() {
                            states[(n * dim + d) * count + lane] = *x;
                        }
                    });
                }
                for n in 0..self.points {
                    visit(n, &states[n * dim * count..(n + 1) * dim * count]);
                }
            }
        }
    }

    /// The wheel input of state index `k` (0: the front process; k ≥ 1: p_k − q_f).
    fn wheel_value(state: &[f64], k: usize, stride: usize, lane: usize) -> f64 {
        if k == 0 { state[lane] } else { state[k * stride + lane] - state[lane] }
    }

    /// The backward continuation behind the start of [`DelayTaps`], drawn from `rng`
    /// after the front process: `values[points + k − 1]` is the road k grid steps
    /// behind P_0 (zero for a zero initial state, where the road starts flat at P_0).
    fn fill_behind(&self, delay: &DelayTaps, rng: &mut ChaCha8Rng, values: &mut [f64], stride: usize, lane: usize) {
        if self.initial == InitialState::Zero {
            return;
        }
        let mut g = values[lane];
        for k in 0..delay.behind {
            let xi: f64 = rng.sample(StandardNormal);
            g = delay.behind_transition * g + delay.behind_noise * xi;
            values[(self.points + k) * stride + lane] = g;
        }
    }
}

impl PreparedInputs for TimeDomainPlan {
    /// A block of one sample.
    fn fill(&self, sample: u64, elevation: &mut [f64], rate: &mut [f64]) {
        self.fill_block(sample, 1, elevation, rate, 1);
    }

    fn fill_block(&self, first: u64, count: usize, elevation: &mut [f64], rate: &mut [f64], stride: usize) {
        let wheels = self.wheels;
        let mut rngs: Vec<ChaCha8Rng> = (0..count).map(|lane| sample_rng(self.seed, first + lane as u64)).collect();
        match &self.delay {
            None => self.run_block(&mut rngs, |n, state| {
                for (j, &k) in self.index.iter().enumerate() {
                    let row = &mut elevation[(n * wheels + j) * stride..(n * wheels + j) * stride + count];
                    for (lane, e) in row.iter_mut().enumerate() {
                        *e = Self::wheel_value(state, k, count, lane);
                    }
                }
            }),
            Some(delay) => {
                // [front value at each point, then the backward grid][lane]
                let mut values = vec![0.0; (self.points + delay.behind) * count];
                self.run_block(&mut rngs, |n, state| {
                    values[n * count..(n + 1) * count].copy_from_slice(&state[..count])
                });
                for (lane, rng) in rngs.iter_mut().enumerate() {
                    self.fill_behind(delay, rng, &mut values, count, lane);
                }
                for (i, &(a, b, w)) in delay.taps.iter().enumerate() {
                    let (va, vb) = (&values[a * count..(a + 1) * count], &values[b * count..(b + 1) * count]);
                    for ((e, xa), xb) in elevation[i * stride..i * stride + count].iter_mut().zip(va).zip(vb) {
                        *e = xa + w * (xb - xa);
                    }
                }
            }
        }
        let dt = self.time_step;
        for row in rate[..wheels * stride].chunks_mut(stride) {
            row[..count].fill(0.0);
        }
        for i in wheels..self.points * wheels {
            let (before, current) = elevation.split_at(i * stride);
            let previous = &before[(i - wheels) * stride..(i - wheels) * stride + count];
            for ((r, e), e_prev) in rate[i * stride..i * stride + count].iter_mut().zip(&current[..count]).zip(previous)
            {
                *r = (e - e_prev) / dt;
            }
        }
    }
}

/// Largest block of profiles [`SpatialPlan::fill_block`] draws lane-parallel, bytes;
/// longer profiles (a very fine `grid_step`) are drawn one sample at a time.
const LANE_PARALLEL_MAX_BYTES: usize = 64 << 20;

/// What every sample of the spatial model shares on one schedule: the profile's grid
/// does not depend on the sample, so where each wheel reads it is worked out once.
struct SpatialPlan<'a> {
    road: &'a RandomRoad,
    schedule: &'a WheelSchedule,
    /// Grid step of the profile, m.
    step: f64,
    /// Per `[point][wheel]`, as [`GriddedProfile`]'s `elevation` and `slope` read it.
    taps: Vec<SpatialTap>,
    /// The shaped spectrum without a tyre patch: the grid on which a block's profiles
    /// are drawn lane-parallel (`None`: one profile at a time).
    lanes_layout: Option<OuLayout>,
}

/// Where one wheel reads the profile at one time point.
#[derive(Debug, Clone, Copy)]
enum SpatialTap {
    /// Inside segment `k` at local coordinate `u`; the rate is the slope times `speed`.
    Inside { k: usize, u: f64, speed: f64 },
    /// Outside the grid: the value of grid point `index`, rate 0.
    Edge { index: usize },
}

impl<'a> SpatialPlan<'a> {
    /// The taps of `schedule`'s wheels on the grid of `road`'s profiles (the road and
    /// the schedule must have been checked).
    fn new(road: &'a RandomRoad, schedule: &'a WheelSchedule) -> Result<Self, VbiError> {
        let grid = road.spatial_profile_of_checked(schedule, 0)?;
        let last = grid.elevation.len().saturating_sub(1);
        let wheels = schedule.wheel_count();
        let mut taps = Vec::with_capacity(schedule.point_count() * wheels);
        for n in 0..schedule.point_count() {
            for j in 0..wheels {
                let x = schedule.wheel_position(n, j);
                taps.push(match grid.locate(x) {
                    Some((k, u)) => SpatialTap::Inside { k, u, speed: schedule.speed[n] },
                    None => SpatialTap::Edge { index: if x < grid.start || x.is_nan() { 0 } else { last } },
                });
            }
        }
        if grid.elevation.is_empty() {
            return Err(VbiError::Road("the road profile has no points".into()));
        }
        let lanes_layout = match (road.spectrum.shape, road.patch_length) {
            (SpectrumShape::Shaped { .. }, None) => Some(road.spatial_ou_layout(schedule)?),
            _ => None,
        };
        Ok(Self { road, schedule, step: grid.step, taps, lanes_layout })
    }

    /// Read sample `sample`'s profile at every tap: `put(i, elevation, rate)`, with
    /// exactly the arithmetic of `GriddedProfile::elevation` and `slope` (times the
    /// speed). NaN everywhere if the profile cannot be built.
    fn read(&self, sample: u64, mut put: impl FnMut(usize, f64, f64)) {
        let Ok(profile) = self.road.spatial_profile_of_checked(self.schedule, sample) else {
            for i in 0..self.taps.len() {
                put(i, f64::NAN, f64::NAN);
            }
            return;
        };
        let e = &profile.elevation;
        for (i, tap) in self.taps.iter().enumerate() {
            match *tap {
                SpatialTap::Inside { k, u, speed } => {
                    put(i, e[k] + u * (e[k + 1] - e[k]), (e[k + 1] - e[k]) / self.step * speed)
                }
                SpatialTap::Edge { index } => put(i, e[index], 0.0),
            }
        }
    }
}

impl PreparedInputs for SpatialPlan<'_> {
    /// A block of one sample.
    fn fill(&self, sample: u64, elevation: &mut [f64], rate: &mut [f64]) {
        self.fill_block(sample, 1, elevation, rate, 1);
    }

    fn fill_block(&self, first: u64, count: usize, elevation: &mut [f64], rate: &mut [f64], stride: usize) {
        // Lane-parallel only while a block's profiles stay small (64 MB).
        let layout = self.lanes_layout.as_ref().filter(|l| l.points() * count * 8 <= LANE_PARALLEL_MAX_BYTES);
        let Some(layout) = layout else {
            for lane in 0..count {
                self.read(first + lane as u64, |i, e, r| {
                    elevation[i * stride + lane] = e;
                    rate[i * stride + lane] = r;
                });
            }
            return;
        };
        // The block's profiles, [grid point][lane], drawn as `read` draws them.
        let mut rngs: Vec<ChaCha8Rng> =
            (0..count).map(|lane| sample_rng(self.road.seed, first + lane as u64)).collect();
        let mut grid = vec![0.0; layout.points() * count];
        layout.generate_lanes(&mut grid, &mut rngs);
        let row = |k: usize| &grid[k * count..(k + 1) * count];
        for (i, tap) in self.taps.iter().enumerate() {
            let e_out = &mut elevation[i * stride..i * stride + count];
            let r_out = &mut rate[i * stride..i * stride + count];
            match *tap {
                SpatialTap::Inside { k, u, speed } => {
                    for (((e, r), a), b) in e_out.iter_mut().zip(r_out.iter_mut()).zip(row(k)).zip(row(k + 1)) {
                        *e = a + u * (b - a);
                        *r = (b - a) / self.step * speed;
                    }
                }
                SpatialTap::Edge { index } => {
                    e_out.copy_from_slice(row(index));
                    r_out.fill(0.0);
                }
            }
        }
    }
}

fn check_schedule(schedule: &WheelSchedule) -> Result<(), VbiError> {
    let n = schedule.point_count();
    if schedule.front_position.len() != n || schedule.speed.len() != n {
        return Err(VbiError::Road(format!(
            "schedule has {n} times but {} positions and {} speeds",
            schedule.front_position.len(),
            schedule.speed.len()
        )));
    }
    if !(schedule.time_step.is_finite() && schedule.time_step > 0.0) {
        return Err(VbiError::Road(format!("time step must be > 0, got {}", schedule.time_step)));
    }
    if let Some(d) = schedule.wheel_offsets.iter().find(|d| !(d.is_finite() && **d >= 0.0)) {
        return Err(VbiError::Road(format!("wheel offsets must be finite and ≥ 0 m, got {d}")));
    }
    if let Some(i) = schedule.front_position.iter().position(|s| !s.is_finite()) {
        return Err(VbiError::Road(format!("front-axle position at point {i} is not finite")));
    }
    if let Some(i) = schedule.speed.iter().position(|v| !(v.is_finite() && *v >= 0.0)) {
        return Err(VbiError::Road(format!("speed at point {i} must be finite and ≥ 0, got {}", schedule.speed[i])));
    }
    Ok(())
}

/// x = L·ξ with ξ standard normal (L lower triangular, row-major, `dim`²).
fn draw<R: rand::Rng + ?Sized>(factor: &[f64], dim: usize, out: &mut [f64], rng: &mut R) {
    let mut xi = [0.0f64; 8];
    let mut heap = Vec::new();
    let xi: &mut [f64] = if dim <= xi.len() {
        &mut xi[..dim]
    } else {
        heap.resize(dim, 0.0);
        &mut heap
    };
    for value in xi.iter_mut() {
        *value = rng.sample(StandardNormal);
    }
    for i in 0..dim {
        out[i] = (0..=i).map(|k| factor[i * dim + k] * xi[k]).sum();
    }
}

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
            return Err(VbiError::Road(format!("trailing-wheel distance must be finite and > 0 m, got {l}")));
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

impl WheelInputGenerator for RandomRoad {
    /// Fills the inputs of sample `sample`; on an invalid road or schedule (see
    /// [`RandomRoad::try_generate`]) every value is NaN, which the solver reports.
    fn generate(&self, schedule: &WheelSchedule, sample: u64, elevation: &mut [f64], rate: &mut [f64]) {
        if self.try_generate(schedule, sample, elevation, rate).is_err() {
            elevation.fill(f64::NAN);
            rate.fill(f64::NAN);
        }
    }

    fn is_random(&self) -> bool {
        self.model != InputModel::Smooth
    }

    fn prepare<'a>(&'a self, schedule: &'a WheelSchedule) -> Box<dyn PreparedInputs + 'a> {
        let time_domain = matches!(self.model, InputModel::Nonstationary | InputModel::Stationary);
        if self.validate().is_ok() && check_schedule(schedule).is_ok() {
            if time_domain && let Ok(plan) = self.time_domain_plan(schedule) {
                return Box::new(plan);
            }
            if self.model == InputModel::Spatial
                && let Ok(plan) = SpatialPlan::new(self, schedule)
            {
                return Box::new(plan);
            }
        }
        Box::new(Unprepared { generator: self, schedule })
    }

    fn description(&self) -> String {
        if self.model == InputModel::Smooth {
            return "smooth road".into();
        }
        let patch = self.patch_length.map(|a| format!(", tyre patch {a} m")).unwrap_or_default();
        format!(
            "random road, {} model, {} initial state, seed {}{patch}; {}",
            self.model.name(),
            self.initial.name(),
            self.seed,
            self.spectrum.summary()
        )
    }

    fn stationary_entry(&self, schedule: &WheelSchedule) -> Result<EntryRoad, VbiError> {
        if self.model != InputModel::Smooth && self.initial == InitialState::Zero {
            return Err(VbiError::Road(
                "a stationary entry state needs the road in its stationary law at the start (initial = \"stationary\"), \
                 not initial = \"zero\""
                    .into(),
            ));
        }
        match self.model {
            InputModel::Smooth => Ok(EntryRoad::Deterministic),
            InputModel::Spatial => Ok(EntryRoad::RunUp),
            InputModel::Nonstationary | InputModel::Stationary => {
                if self.trailing == TrailingWheels::Exact && schedule.wheel_offsets.iter().any(|&d| d > 0.0) {
                    return Ok(EntryRoad::RunUp);
                }
                let (space, index) = self.state_space(schedule)?;
                let d = space.dimension();
                let ds = schedule.speed.first().copied().unwrap_or(0.0) * schedule.time_step;
                let (mut transition, mut noise) = (vec![0.0; d * d], vec![0.0; d * d]);
                space.transition(ds, &mut transition, &mut noise);
                let mut output = vec![0.0; index.len() * d];
                for (j, &k) in index.iter().enumerate() {
                    output[j * d + k] += 1.0;
                    if k > 0 {
                        output[j * d] -= 1.0;
                    }
                }
                Ok(EntryRoad::Markov { transition, noise, output, seed: self.seed })
            }
        }
    }
}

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

use std::borrow::Cow;

use super::profile::{GriddedProfile, OuLayout, harmonic_profile, moving_average};
use super::spectrum::{RoadSpectrum, SpectrumShape};
use super::{
    DelayLine, EntryRoad, MarkovRoad, PreparedInputs, Unprepared, WheelInputGenerator, WheelSchedule, sample_rng,
};
use crate::error::{Subsystem, VbiError};

pub use super::config::{DEFAULT_GRID_STEP, InitialState, InputModel, TrailingWheels};
use super::spatial_plan::{ProfileSource, SpatialPlan};
pub use super::state_space::{
    RoadStateSpace, lower_cholesky, ou_transition, pade_stationary_covariance, pade_transition,
};
use super::time_domain::{DelayTaps, TimeDomainPlan};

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

    /// The spectrum the wheel inputs realize: the time-domain models (`nonstationary`,
    /// `stationary`) realize [`RoadSpectrum::filter_spectrum`] (for the ISO power law, the
    /// shaped spectrum with n_c = n_min), the spatial model the spectrum itself.
    pub fn realized_spectrum(&self) -> RoadSpectrum {
        match self.model {
            InputModel::Nonstationary | InputModel::Stationary => self.spectrum.filter_spectrum(),
            InputModel::Spatial | InputModel::Smooth => self.spectrum,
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
                return Err(VbiError::invalid(Subsystem::Road, "patch_length", "finite and > 0 m", patch));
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
    pub(super) fn spatial_ou_layout(&self, schedule: &WheelSchedule) -> Result<OuLayout, VbiError> {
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
    pub(super) fn spatial_profile_of_checked(
        &self,
        schedule: &WheelSchedule,
        sample: u64,
    ) -> Result<GriddedProfile, VbiError> {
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

    /// The filter of the time-domain models with Padé trailing wheels over one step
    /// v0·dt of `schedule`.
    fn pade_entry_filter(&self, schedule: &WheelSchedule) -> Result<MarkovRoad, VbiError> {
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
        Ok(MarkovRoad { transition, noise, output, seed: self.seed })
    }

    /// The road as a delay line at the time steps of constant speed v0 on `schedule`
    /// (see [`DelayLine`]); `None` where the road is not that process (the power-law
    /// spectrum and the tyre patch of the spatial model), or where the delay line would
    /// be longer than `max_dimension` states.
    pub fn delay_line(&self, schedule: &WheelSchedule, max_dimension: usize) -> Option<DelayLine> {
        if self.model == InputModel::Spatial
            && (matches!(self.spectrum.shape, SpectrumShape::PowerLaw { .. }) || self.patch_length.is_some())
        {
            return None;
        }
        let ds = schedule.speed.first().copied().unwrap_or(0.0) * schedule.time_step;
        let (rate, gain) = (self.spectrum.filter_rate(), self.spectrum.filter_gain());
        if !(ds > 0.0 && rate > 0.0 && gain > 0.0) {
            return None;
        }
        let lags: Vec<f64> = schedule.wheel_offsets.iter().map(|&l| l.max(0.0) / ds).collect();
        let longest = lags.iter().copied().fold(0.0, f64::max);
        let dimension = longest.ceil() as usize + 1;
        if !longest.is_finite() || dimension > max_dimension {
            return None;
        }
        let front_transition = (-rate * ds).exp();
        let variance = gain * gain / (2.0 * rate);
        let front_noise = variance * (1.0 - front_transition * front_transition);
        let mut output = vec![0.0; lags.len() * dimension];
        for (j, &lag) in lags.iter().enumerate() {
            // A lag within 1e-9 of a whole number of steps is that number: the
            // interpolation weight is 0 or 1, not a rounding error's worth of the
            // neighbour (which would make two observed inputs almost the same).
            let whole = lag.round();
            let lag = if (lag - whole).abs() < 1e-9 { whole } else { lag };
            let steps = lag.floor();
            let weight = lag - steps;
            let k = steps as usize;
            output[j * dimension + k] += 1.0 - weight;
            if weight > 0.0 {
                output[j * dimension + k + 1] += weight;
            }
        }
        Some(DelayLine { front_transition, front_noise, dimension, output, seed: self.seed })
    }

    pub(super) fn time_domain(
        &self,
        schedule: &WheelSchedule,
        sample: u64,
        elevation: &mut [f64],
        rate: &mut [f64],
    ) -> Result<(), VbiError> {
        self.time_domain_plan(schedule)?.fill(sample, elevation, rate)
    }

    /// The per-step exact transitions and noise factors of the time-domain models on
    /// `schedule`: they depend on the step's Δs only, so every sample shares them.
    pub(super) fn time_domain_plan(&self, schedule: &WheelSchedule) -> Result<TimeDomainPlan, VbiError> {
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
                let leader = &schedule.front_position;
                let several = !schedule.vehicles.is_empty();
                DelayTaps::new(
                    &positions,
                    |n, j| {
                        if several { leader[n] - schedule.wheel_position(n, j) } else { schedule.wheel_offsets[j] }
                    },
                    schedule.wheel_count(),
                    self.grid_step,
                    self.spectrum.filter_rate(),
                    stationary[0],
                )
            }),
        })
    }
}

/// Check that `elevation` and `rate` hold `points × wheels` values of `schedule`; that
/// size.
pub(super) fn check_buffers(schedule: &WheelSchedule, elevation: &[f64], rate: &[f64]) -> Result<usize, VbiError> {
    let size = schedule.point_count() * schedule.wheel_count();
    if elevation.len() != size || rate.len() != size {
        return Err(VbiError::BufferLength { elevation: elevation.len(), rate: rate.len(), expected: size });
    }
    Ok(size)
}

pub(super) fn check_schedule(schedule: &WheelSchedule) -> Result<(), VbiError> {
    let n = schedule.point_count();
    if schedule.front_position.len() != n || schedule.speed.len() != n {
        return Err(VbiError::ScheduleLength {
            times: n,
            positions: schedule.front_position.len(),
            speeds: schedule.speed.len(),
        });
    }
    if !(schedule.time_step.is_finite() && schedule.time_step > 0.0) {
        return Err(VbiError::invalid(Subsystem::Road, "time step", "> 0", schedule.time_step));
    }
    if let Some(d) = schedule.wheel_offsets.iter().find(|d| !(d.is_finite() && **d >= 0.0)) {
        return Err(VbiError::invalid(Subsystem::Road, "wheel offsets", "finite and ≥ 0 m", *d));
    }
    if let Some(i) = schedule.front_position.iter().position(|s| !s.is_finite()) {
        return Err(VbiError::NonFinitePosition { point: i });
    }
    if let Some(i) = schedule.speed.iter().position(|v| !(v.is_finite() && *v >= 0.0)) {
        return Err(VbiError::invalid(
            Subsystem::Road,
            format!("speed at point {i}"),
            "finite and ≥ 0",
            schedule.speed[i],
        ));
    }
    Ok(())
}

impl ProfileSource for RandomRoad {
    fn profile(&self, schedule: &WheelSchedule, sample: u64) -> Result<GriddedProfile, VbiError> {
        self.spatial_profile_of_checked(schedule, sample)
    }
    fn seed(&self) -> u64 {
        self.seed
    }
}

impl RandomRoad {
    /// The spatial model prepared for `schedule` (road and schedule checked).
    pub(super) fn spatial_plan<'a>(&self, schedule: Cow<'a, WheelSchedule>) -> Result<SpatialPlan<'a>, VbiError> {
        let lanes_layout = match (self.spectrum.shape, self.patch_length) {
            (SpectrumShape::Shaped { .. }, None) => Some(self.spatial_ou_layout(&schedule)?),
            _ => None,
        };
        SpatialPlan::new(Box::new(self.clone()), schedule, lanes_layout)
    }
}

/// Most states of the [`DelayLine`] a stationary entry conditions on (the longest
/// wheel offset over v0·dt, plus one); beyond it (a long vehicle at a crawl) the run-up
/// starts from equilibrium and lasts until the start is forgotten.
pub const MAX_DELAY_LINE: usize = 400;

impl WheelInputGenerator for RandomRoad {
    /// Fills the inputs of sample `sample`; an error for an invalid road or schedule,
    /// buffers of the wrong length, or a profile too long to build.
    fn generate(
        &self,
        schedule: &WheelSchedule,
        sample: u64,
        elevation: &mut [f64],
        rate: &mut [f64],
    ) -> Result<(), VbiError> {
        self.validate()?;
        check_schedule(schedule)?;
        let size = check_buffers(schedule, elevation, rate)?;
        if size == 0 {
            return Ok(());
        }
        match self.model {
            InputModel::Smooth => {
                elevation.fill(0.0);
                rate.fill(0.0);
                Ok(())
            }
            _ if !schedule.vehicles.is_empty() => {
                super::traffic_inputs::GroupedInputs::new(self, schedule)?.fill(sample, elevation, rate)
            }
            InputModel::Spatial => {
                let profile = self.spatial_profile(schedule, sample)?;
                super::sample_profile(&profile, schedule, elevation, rate);
                Ok(())
            }
            InputModel::Nonstationary | InputModel::Stationary => self.time_domain(schedule, sample, elevation, rate),
        }
    }

    fn is_random(&self) -> bool {
        self.model != InputModel::Smooth
    }

    /// The road and the schedule are checked here, and the time-domain and spatial
    /// plans built: a road that cannot be built is refused with its cause.
    fn prepare<'a>(&'a self, schedule: &'a WheelSchedule) -> Result<Box<dyn PreparedInputs + 'a>, VbiError> {
        self.validate()?;
        check_schedule(schedule)?;
        Ok(match self.model {
            InputModel::Nonstationary | InputModel::Stationary | InputModel::Spatial
                if !schedule.vehicles.is_empty() =>
            {
                Box::new(super::traffic_inputs::GroupedInputs::new(self, schedule)?)
            }
            InputModel::Nonstationary | InputModel::Stationary => Box::new(self.time_domain_plan(schedule)?),
            InputModel::Spatial => Box::new(self.spatial_plan(Cow::Borrowed(schedule))?),
            InputModel::Smooth => Box::new(Unprepared { generator: self, schedule }),
        })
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
            InputModel::Spatial => Ok(EntryRoad::RunUp { delay_line: self.delay_line(schedule, MAX_DELAY_LINE) }),
            InputModel::Nonstationary | InputModel::Stationary => {
                if self.trailing == TrailingWheels::Exact && schedule.wheel_offsets.iter().any(|&d| d > 0.0) {
                    return Ok(EntryRoad::RunUp { delay_line: self.delay_line(schedule, MAX_DELAY_LINE) });
                }
                Ok(EntryRoad::Markov(self.pade_entry_filter(schedule)?))
            }
        }
    }
}

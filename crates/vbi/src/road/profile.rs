//! Spatial road profiles: filtered white noise, harmonic superposition, measured data
//! (model notes §6).
//!
//! - [`ou_profile`]: the shaped spectrum is exactly the Ornstein–Uhlenbeck process
//!   `dq/dx = −Ω_c·q + b·w(x)`; on a grid of step Δx it is the AR(1) recursion
//!   `q_{k+1} = e^{−Ω_c Δx}·q_k + σ·√(1 − e^{−2Ω_c Δx})·ξ_k` with no approximation.
//! - [`harmonic_profile`]: a Gaussian spectral synthesis by one inverse real FFT. Each
//!   frequency bin gets independent normal cosine and sine amplitudes whose variance is
//!   the exact integral of the PSD over the bin, so the variance is exact in
//!   expectation. The synthesized profile is periodic with a period of at least
//!   `8/n_low` (n_low = n_c or n_min) and never shorter than the profile.
//! - [`moving_average`]: the tyre-patch filter `r̄(x) = (1/a)·∫ r(u) du` over
//!   `[x − a/2, x + a/2]`, exact for the piecewise-linear profile.
//! - [`MeasuredProfile`]: `x,elevation` data, validated.
//!
//! Gridded and measured profiles interpolate linearly between points and hold the end
//! values outside (slope 0 there).

use std::cell::RefCell;

use rand::RngExt;
use rand_distr::StandardNormal;
use realfft::RealFftPlanner;
use realfft::num_complex::Complex;

use super::RoadProfile;
use super::config::InitialState;
use super::spectrum::RoadSpectrum;
use crate::error::{Subsystem, VbiError};

/// Largest number of grid points a generated profile may have.
pub const MAX_PROFILE_POINTS: usize = 1 << 27;

/// A profile on a uniform grid `x_k = start + k·step`.
#[derive(Debug, Clone, PartialEq)]
pub struct GriddedProfile {
    /// Position of the first point, m.
    pub start: f64,
    /// Grid step, m (> 0).
    pub step: f64,
    /// Elevation at each grid point, m (positive up).
    pub elevation: Vec<f64>,
}

impl GriddedProfile {
    /// The sample RMS of the elevations about their mean, m (the population form,
    /// divided by the number of points; 0 for an empty profile).
    pub fn rms_about_mean(&self) -> f64 {
        if self.elevation.is_empty() {
            return 0.0;
        }
        let n = self.elevation.len() as f64;
        let mean = self.elevation.iter().sum::<f64>() / n;
        (self.elevation.iter().map(|z| (z - mean) * (z - mean)).sum::<f64>() / n).sqrt()
    }

    /// Position of the last point, m.
    pub fn end(&self) -> f64 {
        self.start + self.step * (self.elevation.len().saturating_sub(1)) as f64
    }

    /// Segment index k and local coordinate u ∈ [0, 1] of x, or `None` outside the grid
    /// (or for fewer than two points).
    #[inline]
    pub(crate) fn locate(&self, x: f64) -> Option<(usize, f64)> {
        let last = self.elevation.len().checked_sub(1)?;
        if last == 0 {
            return None;
        }
        let t = (x - self.start) / self.step;
        if !(t >= 0.0 && t <= last as f64) {
            return None;
        }
        let k = (t.floor() as usize).min(last - 1);
        Some((k, t - k as f64))
    }
}

impl RoadProfile for GriddedProfile {
    fn elevation(&self, x: f64) -> f64 {
        match self.locate(x) {
            Some((k, u)) => {
                let e = &self.elevation;
                e[k] + u * (e[k + 1] - e[k])
            }
            None => {
                let Some(&first) = self.elevation.first() else {
                    return 0.0;
                };
                if x < self.start || x.is_nan() { first } else { self.elevation[self.elevation.len() - 1] }
            }
        }
    }

    fn slope(&self, x: f64) -> f64 {
        match self.locate(x) {
            Some((k, _)) => (self.elevation[k + 1] - self.elevation[k]) / self.step,
            None => 0.0,
        }
    }
}

fn check_grid(start: f64, length: f64, step: f64) -> Result<usize, VbiError> {
    if !start.is_finite() {
        return Err(VbiError::invalid(Subsystem::Road, "profile start", "finite", start));
    }
    if !(length.is_finite() && length >= 0.0) {
        return Err(VbiError::invalid(Subsystem::Road, "profile length", "finite and ≥ 0", length));
    }
    if !(step.is_finite() && step > 0.0) {
        return Err(VbiError::invalid(Subsystem::Road, "grid step", "finite and > 0", step));
    }
    let intervals = (length / step - 1e-9).ceil().max(0.0);
    if intervals >= MAX_PROFILE_POINTS as f64 {
        return Err(VbiError::TooLarge(format!(
            "a road profile of {length} m at a step of {step} m needs more than \
             {MAX_PROFILE_POINTS} points"
        )));
    }
    Ok(intervals as usize + 1)
}

/// Filtered-white-noise profile on `[start, start + length]` (m) with grid step `step`
/// (m): exact AR(1) steps of the OU process of `spectrum.filter_spectrum()` (for a power
/// law, the shaped spectrum with n_c = n_min). `initial` sets q(start): drawn from the
/// stationary law N(0, σ²) or zero. The grid covers at least `length`.
pub fn ou_profile<R: rand::Rng + ?Sized>(
    spectrum: &RoadSpectrum,
    start: f64,
    length: f64,
    step: f64,
    initial: InitialState,
    rng: &mut R,
) -> Result<GriddedProfile, VbiError> {
    ou_profile_anchored(spectrum, start, 0.0, length, step, initial, rng)
}

/// Filtered-white-noise profile on a grid through `anchor` (m) that extends at least
/// `before` m behind it and `after` m ahead of it. `initial` sets q(anchor) (stationary
/// draw or zero); the profile is then stepped forward and backward from the anchor (the
/// OU process is reversible, so with `Zero` this is the stationary road conditioned on
/// q(anchor) = 0). Used by the `spatial` input model with the anchor at the front
/// axle's starting position.
pub fn ou_profile_anchored<R: rand::Rng + ?Sized>(
    spectrum: &RoadSpectrum,
    anchor: f64,
    before: f64,
    after: f64,
    step: f64,
    initial: InitialState,
    rng: &mut R,
) -> Result<GriddedProfile, VbiError> {
    let layout = OuLayout::new(spectrum, anchor, before, after, step, initial)?;
    let mut elevation = vec![0.0; layout.points()];
    layout.generate(&mut elevation, 1, 0, rng);
    Ok(GriddedProfile { start: layout.start(), step, elevation })
}

/// The grid and the exact OU constants of [`ou_profile_anchored`], which do not depend
/// on the sample, so that many profiles can be drawn on one layout.
#[derive(Debug, Clone, Copy)]
pub(crate) struct OuLayout {
    anchor: f64,
    step: f64,
    /// Grid points behind and ahead of the anchor.
    back: usize,
    ahead: usize,
    sigma: f64,
    decay: f64,
    noise: f64,
    initial: InitialState,
}

impl OuLayout {
    /// Check the spectrum and the grid (see [`ou_profile_anchored`]).
    pub(crate) fn new(
        spectrum: &RoadSpectrum,
        anchor: f64,
        before: f64,
        after: f64,
        step: f64,
        initial: InitialState,
    ) -> Result<Self, VbiError> {
        spectrum.validate()?;
        let back = check_grid(anchor, before, step)? - 1;
        let ahead = check_grid(anchor, after, step)? - 1;
        if back + ahead + 1 > MAX_PROFILE_POINTS {
            return Err(VbiError::TooLarge(format!(
                "a road profile of {} m at a step of {step} m has too many points",
                before + after
            )));
        }
        let rate = spectrum.filter_rate();
        Ok(Self {
            anchor,
            step,
            back,
            ahead,
            sigma: spectrum.filter_variance().sqrt(),
            decay: (-rate * step).exp(),
            noise: spectrum.filter_variance().sqrt() * (-(-2.0 * rate * step).exp_m1()).sqrt(),
            initial,
        })
    }

    /// Number of grid points.
    pub(crate) fn points(&self) -> usize {
        self.back + self.ahead + 1
    }

    /// Position of the first grid point, m.
    pub(crate) fn start(&self) -> f64 {
        self.anchor - self.back as f64 * self.step
    }

    /// Draw one profile from `rng` into `elevation[k·stride + lane]`, k = 0..points:
    /// the pinned value at the anchor, then the points ahead of it, then those behind it
    /// (walking away from the anchor), one standard normal each, in that order.
    pub(crate) fn generate<R: rand::Rng + ?Sized>(
        &self,
        elevation: &mut [f64],
        stride: usize,
        lane: usize,
        rng: &mut R,
    ) {
        let pin = match self.initial {
            InitialState::Stationary => self.sigma * rng.sample::<f64, _>(StandardNormal),
            InitialState::Zero => 0.0,
        };
        elevation[self.back * stride + lane] = pin;
        let mut q = pin;
        for k in self.back + 1..self.points() {
            q = self.decay * q + self.noise * rng.sample::<f64, _>(StandardNormal);
            elevation[k * stride + lane] = q;
        }
        q = pin;
        for k in (0..self.back).rev() {
            q = self.decay * q + self.noise * rng.sample::<f64, _>(StandardNormal);
            elevation[k * stride + lane] = q;
        }
    }

    /// [`Self::generate`] for `rngs.len()` profiles at once, laid out
    /// `elevation[k·rngs.len() + lane]`: every lane draws in the same order and does the
    /// same arithmetic as `generate`, and the rows are written whole.
    #[inline(always)]
    pub(crate) fn generate_lanes<R: rand::Rng>(&self, elevation: &mut [f64], rngs: &mut [R]) {
        let lanes = rngs.len();
        let mut q = vec![0.0; lanes];
        for (value, rng) in q.iter_mut().zip(rngs.iter_mut()) {
            *value = match self.initial {
                InitialState::Stationary => self.sigma * rng.sample::<f64, _>(StandardNormal),
                InitialState::Zero => 0.0,
            };
        }
        let pin = q.clone();
        elevation[self.back * lanes..(self.back + 1) * lanes].copy_from_slice(&pin);
        let mut step_row = |k: usize, q: &mut [f64], rngs: &mut [R]| {
            for (value, rng) in q.iter_mut().zip(rngs.iter_mut()) {
                *value = self.decay * *value + self.noise * rng.sample::<f64, _>(StandardNormal);
            }
            elevation[k * lanes..(k + 1) * lanes].copy_from_slice(q);
        };
        for k in self.back + 1..self.points() {
            step_row(k, &mut q, rngs);
        }
        q.copy_from_slice(&pin);
        for k in (0..self.back).rev() {
            step_row(k, &mut q, rngs);
        }
    }
}

thread_local! {
    static PLANNER: RefCell<RealFftPlanner<f64>> = RefCell::new(RealFftPlanner::new());
}

/// Gaussian spectral synthesis on `[start, start + length]` (m), grid step `step` (m),
/// by one inverse real FFT of length L (a power of two, period L·step ≥ max(length,
/// 8/n_low)). Bin k (frequency k/(L·step)) gets cosine and sine amplitudes
/// a_k, b_k ~ N(0, ∫_bin G(n) dn), the integral taken in closed form over the bin
/// `[(k − ½)Δn, (k + ½)Δn]`: over `[n_min, n_max]` for the power law, over `[0, 1/(2·step)]`
/// for the shaped spectrum. The result is a stationary Gaussian process (periodic with
/// period L·step) with the target PSD; it has no initial state.
pub fn harmonic_profile<R: rand::Rng + ?Sized>(
    spectrum: &RoadSpectrum,
    start: f64,
    length: f64,
    step: f64,
    rng: &mut R,
) -> Result<GriddedProfile, VbiError> {
    spectrum.validate()?;
    let points = check_grid(start, length, step)?;
    let min_period = 8.0 / spectrum.shape.low_frequency();
    let wanted = (min_period / step).ceil().max(points as f64).max(2.0);
    if wanted > MAX_PROFILE_POINTS as f64 {
        return Err(VbiError::TooLarge(format!(
            "harmonic synthesis needs a period of {min_period} m, more than \
             {MAX_PROFILE_POINTS} points at a step of {step} m"
        )));
    }
    let size = (wanted as usize).next_power_of_two();
    let half = size / 2;
    let bin = 1.0 / (size as f64 * step);
    let plan = PLANNER.with(|p| p.borrow_mut().plan_fft_inverse(size));
    let mut spectrum_bins = plan.make_input_vec();
    for (k, value) in spectrum_bins.iter_mut().enumerate() {
        let lo = (k as f64 - 0.5).max(0.0) * bin;
        let hi = (k as f64 + 0.5).min(half as f64) * bin;
        let weight = spectrum.psd_integral(lo, hi);
        if weight <= 0.0 {
            continue;
        }
        let amplitude = weight.sqrt();
        let a: f64 = rng.sample(StandardNormal);
        if k == 0 || k == half {
            // Real terms: the DC level and the Nyquist cosine carry the whole weight.
            *value = Complex::new(amplitude * a, 0.0);
        } else {
            let b: f64 = rng.sample(StandardNormal);
            // x_j = Σ X_k e^{2πijk/L} + c.c.: X_k = (a − i·b)/2 gives a·cos + b·sin.
            *value = Complex::new(0.5 * amplitude * a, -0.5 * amplitude * b);
        }
    }
    let mut signal = plan.make_output_vec();
    plan.process(&mut spectrum_bins, &mut signal).map_err(|e| VbiError::Road(format!("inverse FFT failed: {e}")))?;
    signal.truncate(points);
    Ok(GriddedProfile { start, step, elevation: signal })
}

/// A profile for `spectrum` on `[start, start + length]` (m): the exact filtered white
/// noise ([`ou_profile`]) for the shaped spectrum, the spectral synthesis
/// ([`harmonic_profile`], which ignores `initial`) for the power law.
pub fn generate_profile<R: rand::Rng + ?Sized>(
    spectrum: &RoadSpectrum,
    start: f64,
    length: f64,
    step: f64,
    initial: InitialState,
    rng: &mut R,
) -> Result<GriddedProfile, VbiError> {
    match spectrum.shape {
        super::spectrum::SpectrumShape::Shaped { .. } => ou_profile(spectrum, start, length, step, initial, rng),
        super::spectrum::SpectrumShape::PowerLaw { .. } => harmonic_profile(spectrum, start, length, step, rng),
    }
}

/// Tyre-patch moving average over a contact length `patch_length` (m):
/// `r̄(x_k) = (1/a)·∫ r(u) du` over `[x_k − a/2, x_k + a/2]`, computed exactly for the
/// piecewise-linear profile (held at its end values outside). Its PSD is the input PSD
/// times `sinc²(π·n·a)`. A non-positive or non-finite `patch_length` returns the profile
/// unchanged. O(points).
pub fn moving_average(profile: &GriddedProfile, patch_length: f64) -> GriddedProfile {
    let count = profile.elevation.len();
    if !(patch_length.is_finite() && patch_length > 0.0) || count < 2 {
        return profile.clone();
    }
    let e = &profile.elevation;
    let h = profile.step;
    // cumulative[k] = ∫ from x_0 to x_k of the linear interpolant.
    let mut cumulative = Vec::with_capacity(count);
    let mut total = 0.0;
    cumulative.push(0.0);
    for k in 0..count - 1 {
        total += 0.5 * h * (e[k] + e[k + 1]);
        cumulative.push(total);
    }
    let last = count - 1;
    // Integral from x_0 to x_0 + t·h (t in grid units, any real).
    let integral = |t: f64| -> f64 {
        if t <= 0.0 {
            t * h * e[0]
        } else if t >= last as f64 {
            cumulative[last] + (t - last as f64) * h * e[last]
        } else {
            let k = (t.floor() as usize).min(last - 1);
            let u = t - k as f64;
            cumulative[k] + h * u * (e[k] + 0.5 * u * (e[k + 1] - e[k]))
        }
    };
    let half_width = 0.5 * patch_length / h;
    let elevation = (0..count)
        .map(|k| {
            let t = k as f64;
            (integral(t + half_width) - integral(t - half_width)) / patch_length
        })
        .collect();
    GriddedProfile { start: profile.start, step: h, elevation }
}

/// A measured profile: elevations at strictly increasing positions.
#[derive(Debug, Clone, PartialEq)]
pub struct MeasuredProfile {
    /// Positions, m (strictly increasing, finite).
    pub x: Vec<f64>,
    /// Elevations, m (positive up, finite).
    pub elevation: Vec<f64>,
}

impl MeasuredProfile {
    /// Validate and build: at least 2 points, equal lengths, all finite, x strictly
    /// increasing. Errors name the 0-based point index.
    pub fn new(x: Vec<f64>, elevation: Vec<f64>) -> Result<Self, VbiError> {
        if x.len() != elevation.len() {
            return Err(VbiError::Road(format!(
                "measured profile has {} positions but {} elevations",
                x.len(),
                elevation.len()
            )));
        }
        if x.len() < 2 {
            return Err(VbiError::Road(format!("a measured profile needs at least 2 points, got {}", x.len())));
        }
        for (i, (&xi, &ri)) in x.iter().zip(&elevation).enumerate() {
            if !xi.is_finite() || !ri.is_finite() {
                return Err(VbiError::Road(format!(
                    "measured profile point {i}: x = {xi}, elevation = {ri} is not finite"
                )));
            }
            if i > 0 && xi <= x[i - 1] {
                return Err(VbiError::Road(format!(
                    "measured profile point {i}: x = {xi} m is not greater than the previous \
                     x = {} m (positions must increase strictly)",
                    x[i - 1]
                )));
            }
        }
        Ok(Self { x, elevation })
    }

    /// Parse CSV text with the header `x,elevation` (m, m). Blank lines and lines
    /// starting with `#` are skipped; fields may be padded with spaces. Errors give the
    /// 1-based line number.
    pub fn parse_csv(text: &str) -> Result<Self, VbiError> {
        let mut header_seen = false;
        let mut x = Vec::new();
        let mut elevation = Vec::new();
        let mut previous_line = 0;
        for (index, raw) in text.lines().enumerate() {
            let line_number = index + 1;
            let line = raw.trim();
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            let fields: Vec<&str> = line.split(',').map(str::trim).collect();
            if !header_seen {
                let ok = fields.len() == 2
                    && fields[0].eq_ignore_ascii_case("x")
                    && fields[1].eq_ignore_ascii_case("elevation");
                if !ok {
                    return Err(VbiError::Road(format!(
                        "line {line_number}: expected the header `x,elevation`, found `{line}`"
                    )));
                }
                header_seen = true;
                continue;
            }
            if fields.len() != 2 {
                return Err(VbiError::Road(format!(
                    "line {line_number}: expected 2 fields `x,elevation`, found {}",
                    fields.len()
                )));
            }
            let mut values = [0.0; 2];
            for (value, (field, name)) in values.iter_mut().zip(fields.iter().zip(["x", "elevation"])) {
                *value = field.parse::<f64>().map_err(|_| {
                    VbiError::Road(format!("line {line_number}: cannot read {name} `{field}` as a number"))
                })?;
                if !value.is_finite() {
                    return Err(VbiError::Road(format!("line {line_number}: {name} = {field} is not finite")));
                }
            }
            let [xi, ri] = values;
            let last = x.last().copied().unwrap_or(f64::NEG_INFINITY);
            if xi <= last {
                return Err(VbiError::Road(format!(
                    "line {line_number}: x = {xi} m is not greater than x = {last} m on line \
                     {previous_line} (positions must increase strictly)"
                )));
            }
            x.push(xi);
            elevation.push(ri);
            previous_line = line_number;
        }
        if !header_seen {
            return Err(VbiError::Road("measured profile: empty file (expected the header `x,elevation`)".into()));
        }
        Self::new(x, elevation)
    }

    /// True if the data cover `[lo, hi]` (m).
    pub fn covers(&self, lo: f64, hi: f64) -> bool {
        match (self.x.first(), self.x.last()) {
            (Some(&first), Some(&last)) => first <= lo && hi <= last,
            _ => false,
        }
    }

    /// First and last positions, m.
    pub fn extent(&self) -> (f64, f64) {
        (self.x.first().copied().unwrap_or(0.0), self.x.last().copied().unwrap_or(0.0))
    }

    /// Segment index k with x_k ≤ x ≤ x_{k+1}, or `None` outside.
    fn segment(&self, x: f64) -> Option<usize> {
        let n = self.x.len();
        if n < 2 || !(x >= self.x[0] && x <= self.x[n - 1]) {
            return None;
        }
        let k = self.x.partition_point(|&xi| xi <= x);
        Some(k.saturating_sub(1).min(n - 2))
    }
}

impl RoadProfile for MeasuredProfile {
    fn elevation(&self, x: f64) -> f64 {
        match self.segment(x) {
            Some(k) => {
                let (x0, x1) = (self.x[k], self.x[k + 1]);
                let (r0, r1) = (self.elevation[k], self.elevation[k + 1]);
                r0 + (x - x0) / (x1 - x0) * (r1 - r0)
            }
            None => match (self.elevation.first(), self.elevation.last()) {
                (Some(&first), Some(&last)) => {
                    if x < self.x[0] || x.is_nan() {
                        first
                    } else {
                        last
                    }
                }
                _ => 0.0,
            },
        }
    }

    fn slope(&self, x: f64) -> f64 {
        match self.segment(x) {
            Some(k) => (self.elevation[k + 1] - self.elevation[k]) / (self.x[k + 1] - self.x[k]),
            None => 0.0,
        }
    }
}

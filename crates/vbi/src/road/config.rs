//! The random roads' configuration: which wheel-input model, how the trailing wheels
//! see the road, and the filters' initial state.
//!
//! The scenario words for these values (`"spatial"`, `"pade"`, `"zero"` …) are parsed
//! by `vbi-scenario`; [`InputModel::name`] and the other `name` methods give them back
//! for output.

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
    /// The canonical name.
    pub fn name(self) -> &'static str {
        match self {
            Self::Stationary => "stationary",
            Self::Zero => "zero",
        }
    }
}

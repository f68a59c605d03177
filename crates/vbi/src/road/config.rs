//! The random roads' configuration: which wheel-input model, how the trailing wheels
//! see the road, and the filters' initial state.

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

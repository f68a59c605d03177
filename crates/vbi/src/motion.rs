//! Speed laws of the vehicle (model notes §5) and the end-of-run rules.
//!
//! The position `s(t)` is that of the front axle, m; `start` is its position at t = 0
//! (0 is the bridge entry, negative is on the approach).

use crate::error::{Subsystem, VbiError};

/// How the speed changes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SpeedLaw {
    /// Constant speed.
    Constant,
    /// s̈ = `acceleration` from t = 0. A positive value may be capped at `max_speed`;
    /// a negative value brings the vehicle to rest, where it stays.
    Uniform {
        /// Acceleration, m/s² (negative decelerates).
        acceleration: f64,
        /// Speed cap, m/s (`None`: no cap).
        max_speed: Option<f64>,
    },
    /// Constant speed until the front axle reaches `position`; then the deceleration
    /// rises linearly from 0 to `deceleration` over `rise_time` and holds until rest.
    Braking {
        /// Front-axle position where braking starts, m.
        position: f64,
        /// Full deceleration, m/s², positive (default 5).
        deceleration: f64,
        /// Rise time, s (0 is a sudden brake).
        rise_time: f64,
    },
}

/// Position, speed and acceleration at one time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Kinematics {
    /// Front-axle position, m.
    pub position: f64,
    /// Speed, m/s (≥ 0).
    pub speed: f64,
    /// Acceleration, m/s².
    pub acceleration: f64,
}

/// A complete motion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Motion {
    /// Front-axle position at t = 0, m (default 0).
    pub start: f64,
    /// Speed at t = 0, m/s (≥ 0).
    pub initial_speed: f64,
    /// The law.
    pub law: SpeedLaw,
}

/// One piece of the motion on which the jerk is constant:
/// `s = s0 + v0 τ + a0 τ²/2 + j τ³/6` for `τ = t − start_time` in `[0, duration]`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Phase {
    /// Time at which the phase begins, s.
    start_time: f64,
    /// Length of the phase, s (`f64::INFINITY` for the last one).
    duration: f64,
    /// Position at the start of the phase, m.
    position: f64,
    /// Speed at the start of the phase, m/s.
    speed: f64,
    /// Acceleration at the start of the phase, m/s².
    acceleration: f64,
    /// Rate of change of the acceleration, m/s³.
    jerk: f64,
    /// The vehicle has come to rest (after a deceleration) and stays there.
    at_rest: bool,
}

impl Phase {
    fn kinematics(&self, tau: f64) -> Kinematics {
        if self.at_rest {
            return Kinematics { position: self.position, speed: 0.0, acceleration: 0.0 };
        }
        let tau = tau.clamp(0.0, self.duration);
        let (v, a, j) = (self.speed, self.acceleration, self.jerk);
        Kinematics {
            position: self.position + tau * (v + tau * (a / 2.0 + tau * j / 6.0)),
            speed: (v + tau * (a + tau * j / 2.0)).max(0.0),
            acceleration: a + tau * j,
        }
    }

    fn end(&self) -> Kinematics {
        self.kinematics(self.duration)
    }

    /// The phase that follows this one, with the given law, starting from its end state.
    fn then(&self, duration: f64, acceleration: f64, jerk: f64) -> Phase {
        let end = self.end();
        Phase {
            start_time: self.start_time + self.duration,
            duration,
            position: end.position,
            speed: end.speed,
            acceleration,
            jerk,
            at_rest: false,
        }
    }

    /// Rest from the end of this phase on.
    fn then_rest(&self) -> Phase {
        Phase { speed: 0.0, at_rest: true, ..self.then(f64::INFINITY, 0.0, 0.0) }
    }

    /// Time into the phase at which the position reaches `x` (> start position), if it
    /// does within the phase.
    fn time_to(&self, x: f64) -> Option<f64> {
        if self.at_rest {
            return None;
        }
        let distance = x - self.position;
        if distance <= 0.0 {
            return Some(0.0);
        }
        if self.duration.is_finite() && self.end().position < x {
            return None;
        }
        let (v, a) = (self.speed, self.acceleration);
        if self.jerk == 0.0 {
            // ½aτ² + vτ − d = 0; the smaller positive root in a cancellation-free form.
            let root = (v * v + 2.0 * a * distance).max(0.0).sqrt();
            let denominator = v + root;
            return (denominator > 0.0).then(|| (2.0 * distance / denominator).min(self.duration));
        }
        // Cubic (linearly rising deceleration): s(τ) is non-decreasing on the phase, so
        // Newton steps kept inside a shrinking bracket (bisection otherwise) converge.
        let (mut low, mut high) = (0.0, self.duration);
        let tolerance = 4.0 * f64::EPSILON * high;
        let mut tau = 0.5 * (low + high);
        for _ in 0..100 {
            let state = self.kinematics(tau);
            let residual = state.position - x;
            if residual == 0.0 {
                break;
            }
            if residual < 0.0 {
                low = tau;
            } else {
                high = tau;
            }
            let newton = tau - residual / state.speed;
            let next = if state.speed > 0.0 && newton > low && newton < high { newton } else { 0.5 * (low + high) };
            let converged = (next - tau).abs() <= tolerance || high - low <= tolerance;
            tau = next;
            if converged {
                break;
            }
        }
        Some(tau)
    }
}

/// The phases of a motion (at most four), in time order; the last one never ends.
struct Phases {
    list: [Phase; 4],
    len: usize,
}

impl Phases {
    fn new(first: Phase) -> Self {
        Self { list: [first; 4], len: 1 }
    }

    fn last(&self) -> Phase {
        self.list[self.len - 1]
    }

    fn push(&mut self, phase: Phase) {
        if self.len < self.list.len() {
            self.list[self.len] = phase;
            self.len += 1;
        }
    }

    fn as_slice(&self) -> &[Phase] {
        &self.list[..self.len]
    }
}

impl Motion {
    /// Kinematics at time `t` ≥ 0, in closed form. A negative (or NaN) `t` is read as 0.
    pub fn at(&self, t: f64) -> Kinematics {
        let t = t.max(0.0);
        let phases = self.phases();
        let phase =
            phases.as_slice().iter().rev().find(|phase| phase.start_time <= t).copied().unwrap_or(phases.list[0]);
        phase.kinematics(t - phase.start_time)
    }

    /// Time at which the vehicle comes to rest, s; `None` if it never stops.
    ///
    /// A vehicle that never moves at all (initial speed 0 and no positive acceleration)
    /// never *comes* to rest either: `None`.
    pub fn stop_time(&self) -> Option<f64> {
        let phases = self.phases();
        let last = phases.last();
        (phases.len > 1 && last.at_rest).then_some(last.start_time)
    }

    /// First time the front axle reaches `x`, s; `None` if never.
    ///
    /// The position never decreases, so this is the first `t` with `s(t) ≥ x`: 0 if `x`
    /// is at or behind `start`.
    pub fn time_at_position(&self, x: f64) -> Option<f64> {
        if x.is_nan() {
            return None;
        }
        if x <= self.start {
            return Some(0.0);
        }
        self.phases().as_slice().iter().find_map(|phase| phase.time_to(x).map(|tau| phase.start_time + tau))
    }

    /// Constant speed `speed` (m/s) from front-axle position `start` (m).
    pub fn constant(start: f64, speed: f64) -> Motion {
        Motion { start, initial_speed: speed, law: SpeedLaw::Constant }
    }

    /// Uniform acceleration `acceleration` (m/s², negative to slow down; no speed cap)
    /// from `initial_speed` (m/s) at front-axle position `start` (m).
    pub fn accelerating(start: f64, initial_speed: f64, acceleration: f64) -> Motion {
        Motion { start, initial_speed, law: SpeedLaw::Uniform { acceleration, max_speed: None } }
    }

    /// Check that the motion is physically meaningful: every value finite, the initial
    /// speed ≥ 0, a speed cap > 0 and not below the initial speed, a braking
    /// deceleration > 0 and a rise time ≥ 0.
    pub fn validate(&self) -> Result<(), VbiError> {
        if !self.start.is_finite() {
            return Err(VbiError::invalid(Subsystem::Motion, "start", "finite (m)", self.start));
        }
        if !(self.initial_speed.is_finite() && self.initial_speed >= 0.0) {
            return Err(VbiError::invalid(
                Subsystem::Motion,
                "initial_speed",
                "finite and ≥ 0 (m/s)",
                self.initial_speed,
            ));
        }
        match self.law {
            SpeedLaw::Constant => {}
            SpeedLaw::Uniform { acceleration, max_speed } => {
                if !acceleration.is_finite() {
                    return Err(VbiError::invalid(Subsystem::Motion, "acceleration", "finite (m/s²)", acceleration));
                }
                if let Some(cap) = max_speed {
                    if !(cap.is_finite() && cap > 0.0) {
                        return Err(VbiError::invalid(Subsystem::Motion, "max_speed", "finite and > 0 (m/s)", cap));
                    }
                    if cap < self.initial_speed {
                        return Err(VbiError::Motion(format!(
                            "max_speed ({cap} m/s) is below initial_speed ({} m/s)",
                            self.initial_speed
                        )));
                    }
                }
            }
            SpeedLaw::Braking { position, deceleration, rise_time } => {
                if !position.is_finite() {
                    return Err(VbiError::invalid(Subsystem::Motion, "braking position", "finite (m)", position));
                }
                if !(deceleration.is_finite() && deceleration > 0.0) {
                    return Err(VbiError::invalid(
                        Subsystem::Motion,
                        "braking deceleration",
                        "finite and > 0 (m/s²)",
                        deceleration,
                    ));
                }
                if !(rise_time.is_finite() && rise_time >= 0.0) {
                    return Err(VbiError::invalid(
                        Subsystem::Motion,
                        "braking rise_time",
                        "finite and ≥ 0 (s)",
                        rise_time,
                    ));
                }
            }
        }
        Ok(())
    }

    /// The piecewise-polynomial description of the motion.
    fn phases(&self) -> Phases {
        let v0 = self.initial_speed;
        let cruise = |duration: f64| Phase {
            start_time: 0.0,
            duration,
            position: self.start,
            speed: v0,
            acceleration: 0.0,
            jerk: 0.0,
            at_rest: false,
        };
        let parked = Phase { at_rest: true, speed: 0.0, ..cruise(f64::INFINITY) };
        match self.law {
            SpeedLaw::Constant => Phases::new(cruise(f64::INFINITY)),
            SpeedLaw::Uniform { acceleration, max_speed } => {
                if acceleration > 0.0 {
                    match max_speed {
                        Some(cap) if cap > v0 => {
                            let accelerating = Phase { acceleration, ..cruise((cap - v0) / acceleration) };
                            let mut phases = Phases::new(accelerating);
                            // Exactly the cap (the closed form may round by an ulp).
                            let capped = Phase { speed: cap, ..accelerating.then(f64::INFINITY, 0.0, 0.0) };
                            phases.push(capped);
                            phases
                        }
                        Some(_) => Phases::new(cruise(f64::INFINITY)),
                        None => Phases::new(Phase { acceleration, ..cruise(f64::INFINITY) }),
                    }
                } else if acceleration < 0.0 {
                    if v0 > 0.0 {
                        let decelerating = Phase { acceleration, ..cruise(v0 / -acceleration) };
                        let mut phases = Phases::new(decelerating);
                        phases.push(decelerating.then_rest());
                        phases
                    } else {
                        Phases::new(parked)
                    }
                } else {
                    Phases::new(cruise(f64::INFINITY))
                }
            }
            SpeedLaw::Braking { position, deceleration, rise_time } => {
                if v0 <= 0.0 {
                    return Phases::new(parked);
                }
                let braking_start = if self.start >= position { 0.0 } else { (position - self.start) / v0 };
                let mut phases = Phases::new(cruise(braking_start));
                let mut current = phases.last();
                if rise_time > 0.0 {
                    let jerk = -deceleration / rise_time;
                    // v0 − D τ²/(2 t_r) = 0: the vehicle may stop before the rise ends.
                    let stop_in_rise = (2.0 * rise_time * v0 / deceleration).sqrt();
                    current = current.then(stop_in_rise.min(rise_time), 0.0, jerk);
                    phases.push(current);
                    if stop_in_rise <= rise_time {
                        phases.push(current.then_rest());
                        return phases;
                    }
                }
                let speed = current.end().speed;
                current = current.then(speed / deceleration, -deceleration, 0.0);
                phases.push(current);
                phases.push(current.then_rest());
                phases
            }
        }
    }
}

/// End-of-run rules (model notes §5).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RunLength {
    /// Extra free-vibration time after the last axle leaves the deck, s (default 0).
    pub free_vibration: f64,
    /// If the vehicle stops on the deck, the run ends this long after the stop, s.
    /// `None` (the default): the default rule, [`default_hold_after_stop`], which needs
    /// the bridge's first mode and the vehicle's modes, so that
    /// [`crate::model::Model::hold_after_stop`] resolves it. `Some(t)`: exactly `t`.
    pub hold_after_stop: Option<f64>,
    /// Overrides both rules: total simulated time, s.
    pub duration: Option<f64>,
}

/// Periods of the bridge's first mode in the default hold after a stop
/// ([`default_hold_after_stop`]).
pub const HOLD_BRIDGE_PERIODS: f64 = 5.0;

/// Periods of the vehicle's slowest mode (on a rigid road) in the default hold after a
/// stop ([`default_hold_after_stop`]).
pub const HOLD_VEHICLE_PERIODS: f64 = 3.0;

/// Which period set the hold after a stop.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HoldSource {
    /// Given by the user (`motion.hold_after_stop`, `run.hold_after_stop`).
    Given,
    /// The default rule, set by [`HOLD_BRIDGE_PERIODS`] periods of the bridge's first mode.
    BridgeMode,
    /// The default rule, set by [`HOLD_VEHICLE_PERIODS`] periods of the vehicle's slowest
    /// mode on a rigid road.
    VehicleMode,
}

impl HoldSource {
    /// Name in summaries: "given", "bridge mode 1", "vehicle's slowest mode".
    pub fn name(self) -> &'static str {
        match self {
            HoldSource::Given => "given",
            HoldSource::BridgeMode => "bridge mode 1",
            HoldSource::VehicleMode => "vehicle's slowest mode",
        }
    }
}

/// The hold after a stop on the deck, and how it was chosen.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hold {
    /// The hold, s.
    pub seconds: f64,
    /// What set it.
    pub source: HoldSource,
    /// Period of the bridge's first mode, s (`None` for a given hold).
    pub bridge_period: Option<f64>,
    /// Period of the vehicle's slowest mode on a rigid road, s (`None` for a given hold
    /// or a vehicle without DOFs).
    pub vehicle_period: Option<f64>,
}

/// The default hold after a stop on the deck, s: the longer of
/// [`HOLD_BRIDGE_PERIODS`] (5) periods of the bridge's first mode and
/// [`HOLD_VEHICLE_PERIODS`] (3) periods of the vehicle's slowest mode standing on a
/// rigid road. `bridge_omega` is the first angular frequency of the bridge, rad/s
/// (> 0); `vehicle_omegas` the vehicle's undamped angular frequencies on a rigid road,
/// rad/s ([`crate::vehicle::VehicleModel::natural_frequencies_on_rigid_road`]; empty
/// for a moving force; values ≤ 0 or not finite are ignored).
///
/// Why: once the vehicle is at rest no new input enters, and what is left is the free
/// vibration of the coupled system, started by the release of the braking moment as a
/// step (model notes §5a). Its extremes come within a few periods of the slowest modes
/// involved. On Example 3 (braking, 21 runs: rise times 0, 0.3, 0.6 s, a smooth road
/// and six rough roads, equilibrium entry, each held 16 s) the last extreme of any
/// output — the probe's deflection and moment, the deck acceleration, shear, every
/// support reaction and contact force — came 1.63 s after the stop (a far support's
/// reaction; the deflection's 0.785 s), that is 3.5 periods of bridge mode 1 (0.463 s)
/// or 2.1 of the truck's slowest mode (0.789 s). The rule gives 2.37 s there, so a 45 % margin.
/// Holding until the free response has decayed to 1 % of its peak would take
/// ln(100)/(ζω) — 17 s for that bridge mode at ζ = 0.02, about 48 s for the truck's
/// slowest transient, forever for an undamped vehicle — and the peaks are long past
/// by then.
pub fn default_hold_after_stop(bridge_omega: f64, vehicle_omegas: &[f64]) -> Result<Hold, VbiError> {
    if !(bridge_omega.is_finite() && bridge_omega > 0.0) {
        return Err(VbiError::invalid(
            Subsystem::Motion,
            "first angular frequency of the bridge (for the default hold_after_stop)",
            "finite and > 0 (rad/s)",
            bridge_omega,
        ));
    }
    let two_pi = 2.0 * std::f64::consts::PI;
    let bridge_period = two_pi / bridge_omega;
    let slowest = vehicle_omegas.iter().copied().filter(|w| w.is_finite() && *w > 0.0).min_by(f64::total_cmp);
    let vehicle_period = slowest.map(|w| two_pi / w);
    let by_bridge = HOLD_BRIDGE_PERIODS * bridge_period;
    let (seconds, source) = match vehicle_period {
        Some(t) if HOLD_VEHICLE_PERIODS * t > by_bridge => (HOLD_VEHICLE_PERIODS * t, HoldSource::VehicleMode),
        _ => (by_bridge, HoldSource::BridgeMode),
    };
    Ok(Hold { seconds, source, bridge_period: Some(bridge_period), vehicle_period })
}

impl RunLength {
    /// The hold after a stop: the given `hold_after_stop`, or else the default rule
    /// ([`default_hold_after_stop`] of `bridge_omega`, rad/s, and `vehicle_omegas`).
    pub fn hold(&self, bridge_omega: f64, vehicle_omegas: &[f64]) -> Result<Hold, VbiError> {
        match self.hold_after_stop {
            Some(seconds) => Ok(Hold { seconds, source: HoldSource::Given, bridge_period: None, vehicle_period: None }),
            None => default_hold_after_stop(bridge_omega, vehicle_omegas),
        }
    }
}

/// Whether the run of `motion` ends by the hold after a stop: the vehicle comes to rest
/// with its front axle at or before `deck_length + wheelbase` (m), its last axle still on
/// the deck or before it.
pub fn stops_on_deck(motion: &Motion, deck_length: f64, wheelbase: f64) -> bool {
    motion.stop_time().is_some_and(|stop| motion.at(stop).position <= deck_length + wheelbase)
}

/// Total simulated time, s: until the last axle (`wheelbase` m behind the front)
/// leaves a deck of length `deck_length`, plus free vibration; or the hold after a
/// stop; or `duration`. An error if the run would never end.
///
/// The last axle has left the deck when the front axle reaches
/// `deck_length + wheelbase`. If the vehicle comes to rest with its front axle at or
/// before that point (its last axle still on the deck, or before it) the run ends
/// `rules.hold_after_stop` after the stop, or `default_hold` (s) after it when that is
/// `None` (the default rule needs the bridge and the vehicle:
/// [`crate::model::Model::run_duration`] passes [`default_hold_after_stop`]). The motion
/// and the rules are validated first (`deck_length` > 0, `wheelbase` ≥ 0, times ≥ 0,
/// `duration` > 0, all finite).
pub fn run_duration(
    motion: &Motion,
    deck_length: f64,
    wheelbase: f64,
    rules: &RunLength,
    default_hold: f64,
) -> Result<f64, VbiError> {
    motion.validate()?;
    if !(deck_length.is_finite() && deck_length > 0.0) {
        return Err(VbiError::invalid(Subsystem::Motion, "deck length", "finite and > 0 (m)", deck_length));
    }
    if !(wheelbase.is_finite() && wheelbase >= 0.0) {
        return Err(VbiError::invalid(Subsystem::Motion, "wheelbase", "finite and ≥ 0 (m)", wheelbase));
    }
    let hold = rules.hold_after_stop.unwrap_or(default_hold);
    for (name, value) in [("free_vibration", rules.free_vibration), ("hold_after_stop", hold)] {
        if !(value.is_finite() && value >= 0.0) {
            return Err(VbiError::invalid(Subsystem::Motion, name, "finite and ≥ 0 (s)", value));
        }
    }
    if let Some(duration) = rules.duration {
        if !(duration.is_finite() && duration > 0.0) {
            return Err(VbiError::invalid(Subsystem::Motion, "duration", "finite and > 0 (s)", duration));
        }
        return Ok(duration);
    }
    let exit_position = deck_length + wheelbase;
    let total = match motion.stop_time() {
        Some(stop) if motion.at(stop).position <= exit_position => stop + hold,
        _ => match motion.time_at_position(exit_position) {
            Some(exit) => exit + rules.free_vibration,
            None => {
                let reason = if motion.initial_speed == 0.0 {
                    "the vehicle never moves (initial speed 0 and no positive acceleration)"
                } else {
                    "the vehicle never leaves the deck and never stops"
                };
                return Err(VbiError::RunNeverEnds { reason, deck_length, exit_position });
            }
        },
    };
    if total <= 0.0 {
        return Err(VbiError::ZeroLengthRun { deck_length });
    }
    Ok(total)
}

/// Most time steps a run may have (the step plan holds one map per step).
pub const MAX_STEPS: f64 = 5.0e7;

/// Time steps of a run of `duration` s at `time_step` s, `ceil(duration / time_step)`,
/// unchecked: it may be 0, above [`MAX_STEPS`], infinite or NaN (memory estimates use
/// it before refusing a run).
pub fn raw_step_count(duration: f64, time_step: f64) -> f64 {
    (duration / time_step).ceil()
}

/// Time steps of a run of `duration` s at `time_step` s: `ceil(duration / time_step)`,
/// at least 1 and at most [`MAX_STEPS`].
///
/// # Errors
/// [`VbiError::RunShorterThanStep`] if that gives no step (or is not finite),
/// [`VbiError::TooManySteps`] above the limit.
pub fn step_count(duration: f64, time_step: f64) -> Result<usize, VbiError> {
    let steps = raw_step_count(duration, time_step);
    if !steps.is_finite() || steps < 1.0 {
        return Err(VbiError::RunShorterThanStep { duration, time_step });
    }
    if steps > MAX_STEPS {
        return Err(VbiError::TooManySteps { steps, duration, time_step });
    }
    Ok(steps as usize)
}

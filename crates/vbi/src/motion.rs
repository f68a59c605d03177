//! Speed laws of the vehicle (model notes §5) and the end-of-run rules.
//!
//! The position `s(t)` is that of the front axle, m; `start` is its position at t = 0
//! (0 is the bridge entry, negative is on the approach).

use crate::error::VbiError;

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

impl Motion {
    /// Kinematics at time `t` ≥ 0, in closed form.
    pub fn at(&self, t: f64) -> Kinematics {
        let _ = t;
        todo!("motion helper")
    }

    /// Time at which the vehicle comes to rest, s; `None` if it never stops.
    pub fn stop_time(&self) -> Option<f64> {
        todo!()
    }

    /// First time the front axle reaches `x`, s; `None` if never.
    pub fn time_at_position(&self, x: f64) -> Option<f64> {
        let _ = x;
        todo!()
    }
}

/// End-of-run rules (model notes §5).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunLength {
    /// Extra free-vibration time after the last axle leaves the deck, s (default 0).
    pub free_vibration: f64,
    /// If the vehicle stops on the deck, the run ends this long after the stop, s
    /// (default 2).
    pub hold_after_stop: f64,
    /// Overrides both rules: total simulated time, s.
    pub duration: Option<f64>,
}

impl Default for RunLength {
    fn default() -> Self {
        Self { free_vibration: 0.0, hold_after_stop: 2.0, duration: None }
    }
}

/// Total simulated time, s: until the last axle (`wheelbase` m behind the front)
/// leaves a deck of length `deck_length`, plus free vibration; or `hold_after_stop`
/// after a stop; or `duration`. An error if the run would never end.
pub fn run_duration(
    motion: &Motion,
    deck_length: f64,
    wheelbase: f64,
    rules: &RunLength,
) -> Result<f64, VbiError> {
    let _ = (motion, deck_length, wheelbase, rules);
    todo!()
}

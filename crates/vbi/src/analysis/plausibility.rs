//! Plausibility of a model's numbers: the signs of a unit mistake (E in GPa, a profile
//! in mm, an acceleration beyond tyre friction). These are findings, not errors: the
//! scenario crate words them with the keys, and the commands print them as warnings.

use super::reference::StaticReference;
use crate::model::Model;
use crate::road::WheelSchedule;

/// Lowest plausible first natural frequency of a road bridge, Hz.
pub const MIN_FIRST_FREQUENCY: f64 = 0.3;
/// Highest plausible first natural frequency of a road bridge, Hz.
pub const MAX_FIRST_FREQUENCY: f64 = 100.0;
/// Largest plausible static deflection as a share of the longest span (1/100).
pub const MAX_DEFLECTION_PER_SPAN: f64 = 0.01;
/// Largest plausible road elevation, m.
pub const MAX_ELEVATION: f64 = 0.2;
/// Largest acceleration or deceleration tyre friction allows, in g (0.9).
pub const MAX_ACCELERATION_G: f64 = 0.9;
/// Largest plausible static tyre deflection G/kt, m.
pub const MAX_TYRE_DEFLECTION: f64 = 0.1;

/// One implausible number.
#[derive(Debug, Clone, PartialEq)]
pub enum Finding {
    /// The first natural frequency, Hz, below [`MIN_FIRST_FREQUENCY`].
    LowFrequency {
        /// Hz.
        frequency: f64,
    },
    /// The first natural frequency, Hz, above [`MAX_FIRST_FREQUENCY`].
    HighFrequency {
        /// Hz.
        frequency: f64,
    },
    /// A probe's static deflection above [`MAX_DEFLECTION_PER_SPAN`] of the longest span.
    LargeStaticDeflection {
        /// Probe position, m.
        probe: f64,
        /// R_sm, m.
        deflection: f64,
        /// Longest span, m.
        span: f64,
    },
    /// A road elevation under a wheel above [`MAX_ELEVATION`] in magnitude.
    HighElevation {
        /// The largest |r|, m.
        elevation: f64,
    },
    /// An acceleration (> 0) or deceleration (< 0) above [`MAX_ACCELERATION_G`]·g.
    HighAcceleration {
        /// The largest in magnitude, m/s².
        acceleration: f64,
        /// g, m/s².
        gravity: f64,
    },
    /// A tyre's static deflection G_j/kt_j above [`MAX_TYRE_DEFLECTION`].
    LargeTyreDeflection {
        /// Wheel index (0 = front).
        wheel: usize,
        /// m.
        deflection: f64,
    },
}

/// The findings for `model` run on `schedule`, with its static `references` and the
/// largest |elevation| of a deterministic road under the wheels (`None`: random or
/// smooth road).
pub fn plausibility(
    model: &Model,
    schedule: &WheelSchedule,
    references: &[StaticReference],
    peak_elevation: Option<f64>,
) -> Vec<Finding> {
    let mut out = Vec::new();
    let hz = model.bridge.angular_frequencies().first().map(|w| w / (2.0 * std::f64::consts::PI));
    match hz {
        Some(f) if f < MIN_FIRST_FREQUENCY => out.push(Finding::LowFrequency { frequency: f }),
        Some(f) if f > MAX_FIRST_FREQUENCY => out.push(Finding::HighFrequency { frequency: f }),
        _ => {}
    }
    let positions = model.bridge.support_positions();
    let span = positions.windows(2).map(|w| w[1] - w[0]).fold(0.0, f64::max);
    if let Some(r) = references.iter().find(|r| r.max_deflection.abs() > MAX_DEFLECTION_PER_SPAN * span) {
        out.push(Finding::LargeStaticDeflection { probe: r.probe, deflection: r.max_deflection, span });
    }
    if let Some(e) = peak_elevation.filter(|e| *e > MAX_ELEVATION) {
        out.push(Finding::HighElevation { elevation: e });
    }
    let peak = schedule.acceleration.iter().copied().fold(0.0f64, |m, a| if a.abs() > m.abs() { a } else { m });
    if peak.abs() > MAX_ACCELERATION_G * model.gravity {
        out.push(Finding::HighAcceleration { acceleration: peak, gravity: model.gravity });
    }
    let loads = model.vehicle.static_axle_loads(model.gravity);
    for (j, (w, g)) in model.vehicle.wheels.iter().zip(&loads).enumerate() {
        if w.dof.is_some() && w.tyre_stiffness > 0.0 && g / w.tyre_stiffness > MAX_TYRE_DEFLECTION {
            out.push(Finding::LargeTyreDeflection { wheel: j, deflection: g / w.tyre_stiffness });
        }
    }
    out
}

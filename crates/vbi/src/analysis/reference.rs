//! R_sm: the static reference response at a probe.

use crate::bridge::Bridge;

/// Static extremes at one probe under the axle loads, over all vehicle positions.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StaticReference {
    /// Probe position, m.
    pub probe: f64,
    /// Largest downward static deflection from the kept modes (R_sm), m.
    pub max_deflection: f64,
    /// Front-axle position where it occurs, m.
    pub max_deflection_position: f64,
    /// Largest downward static deflection from the full FE model, m.
    pub max_deflection_fe: f64,
    /// Static moment of largest magnitude from the kept modes, N·m (sagging positive).
    pub extreme_moment: f64,
    /// The same from the full FE model, N·m.
    pub extreme_moment_fe: f64,
}

/// Scan front-axle positions from 0 to L + wheelbase (at most 1 cm apart) and take the
/// extremes of Σ_j G_j·δ(probe, s − d_j) over the wheels on the deck.
pub fn static_reference(bridge: &Bridge, loads: &[f64], offsets: &[f64], probe: f64) -> StaticReference {
    let length = bridge.length();
    let wheelbase = offsets.iter().copied().fold(0.0, f64::max);
    let span = length + wheelbase;
    let points = ((span / 0.01).ceil() as usize).clamp(2000, 200_000);
    let mut scan = Scan::new(probe);
    for k in 0..=points {
        let s = span * k as f64 / points as f64;
        let wheels = loads.iter().zip(offsets).map(|(g, off)| (*g, s - off));
        scan.add(bridge, wheels, s);
    }
    scan.best
}

/// The static reference of several vehicles (docs/traffic.md §4): at every time point
/// of `schedule`, every wheel's static load `loads[j]` (N) at its position, summed;
/// the extremes over the time points. `max_deflection_position` is vehicle 1's front
/// axle at the time of the largest deflection.
pub fn traffic_static_reference(
    bridge: &Bridge,
    loads: &[f64],
    schedule: &crate::road::WheelSchedule,
    probe: f64,
) -> StaticReference {
    let mut scan = Scan::new(probe);
    for n in 0..schedule.point_count() {
        let wheels = loads.iter().enumerate().map(|(j, g)| (*g, schedule.wheel_position(n, j)));
        scan.add(bridge, wheels, schedule.front_position[n]);
    }
    scan.best
}

/// The running extremes of a scan over load positions.
struct Scan {
    best: StaticReference,
    best_fe_moment_abs: f64,
}

impl Scan {
    fn new(probe: f64) -> Self {
        let best = StaticReference {
            probe,
            max_deflection: 0.0,
            max_deflection_position: 0.0,
            max_deflection_fe: 0.0,
            extreme_moment: 0.0,
            extreme_moment_fe: 0.0,
        };
        Scan { best, best_fe_moment_abs: 0.0 }
    }

    /// Add one position of the loads: `wheels` are (load N, x m); the wheels on the deck
    /// count. `front` is the front axle's position, recorded with the largest deflection.
    fn add(&mut self, bridge: &Bridge, wheels: impl Iterator<Item = (f64, f64)>, front: f64) {
        let (length, probe) = (bridge.length(), self.best.probe);
        let (mut d, mut d_fe, mut m, mut m_fe) = (0.0, 0.0, 0.0, 0.0);
        for (g, x) in wheels {
            if (0.0..=length).contains(&x) {
                d += g * bridge.modal_static_deflection(probe, x);
                d_fe += g * bridge.fe_static_deflection(probe, x);
                m += g * bridge.modal_static_moment(probe, x);
                m_fe += g * bridge.fe_static_moment(probe, x);
            }
        }
        let best = &mut self.best;
        if d > best.max_deflection {
            best.max_deflection = d;
            best.max_deflection_position = front;
        }
        best.max_deflection_fe = best.max_deflection_fe.max(d_fe);
        if m.abs() > best.extreme_moment.abs() {
            best.extreme_moment = m;
        }
        if m_fe.abs() > self.best_fe_moment_abs {
            self.best_fe_moment_abs = m_fe.abs();
            best.extreme_moment_fe = m_fe;
        }
    }
}

//! The longitudinal terms of a plan (model notes §5a): load transfer, deck couples and
//! the slope terms, and each wheel's share of the longitudinal force.

use super::StepPlan;
use crate::error::{Subsystem, VbiError};
use crate::model::Model;

impl StepPlan {
    /// The longitudinal terms of `model.longitudinal` (load transfer, deck couples,
    /// slope terms), worked out once.
    pub(super) fn longitudinal_terms(&mut self, model: &Model) -> Result<(), VbiError> {
        let settings = model.longitudinal;
        let vehicle = &model.vehicle;
        let nv = self.vehicle_dofs;
        let nm = self.modes;
        if settings.load_transfer {
            let mut force = vec![0.0; self.dofs()];
            force[..nv].copy_from_slice(&vehicle.load_transfer_force());
            self.load_transfer = force;
        }
        let offset = settings.surface_offset;
        if !(offset.is_finite() && offset >= 0.0) {
            return Err(VbiError::invalid(Subsystem::Bridge, "surface_offset", "finite and ≥ 0 m", offset));
        }
        if offset > 0.0 {
            let shares = longitudinal_shares(&self.static_loads, settings.brake_front_share)?;
            let mass = vehicle.total_mass(model.gravity);
            self.deck_couple = shares.iter().map(|share| offset * share * mass).collect();
        }
        if settings.slope_inertia && !vehicle.masses.is_empty() {
            self.slope_masses = vehicle.masses.iter().map(|m| (m.dof, m.mass)).collect();
            let length = model.bridge.length();
            let mut slope = vec![0.0; nm];
            self.mass_slopes = (0..self.schedule.point_count())
                .map(|n| {
                    let mut row = vec![0.0; vehicle.masses.len() * nm];
                    for (q, m) in vehicle.masses.iter().enumerate() {
                        let x = self.schedule.front_position[n] - m.offset;
                        if (0.0..=length).contains(&x) {
                            model.bridge.mode_slopes(x, &mut slope);
                            row[q * nm..(q + 1) * nm].copy_from_slice(&slope);
                        }
                    }
                    row
                })
                .collect();
        }
        Ok(())
    }
}

/// Each wheel's share of the vehicle's longitudinal force: in proportion to the static
/// loads, or `front` (0–1) on the first wheel and the rest in proportion to the other
/// static loads.
pub fn longitudinal_shares(static_loads: &[f64], front: Option<f64>) -> Result<Vec<f64>, VbiError> {
    let total: f64 = static_loads.iter().sum();
    if !(total.is_finite() && total > 0.0) {
        return Err(VbiError::Vehicle(format!("longitudinal forces need a positive total static load, got {total} N")));
    }
    let Some(front) = front else {
        return Ok(static_loads.iter().map(|g| g / total).collect());
    };
    if !(front.is_finite() && (0.0..=1.0).contains(&front)) {
        return Err(VbiError::invalid(Subsystem::Vehicle, "brake_front_share", "in [0, 1]", front));
    }
    if static_loads.len() < 2 {
        return Err(VbiError::Vehicle("brake_front_share needs a vehicle with two or more axles".into()));
    }
    let rest: f64 = static_loads[1..].iter().sum();
    if !(rest > 0.0) {
        return Err(VbiError::Vehicle("brake_front_share: the trailing axles carry no static load".into()));
    }
    let mut shares = vec![front];
    shares.extend(static_loads[1..].iter().map(|g| (1.0 - front) * g / rest));
    Ok(shares)
}

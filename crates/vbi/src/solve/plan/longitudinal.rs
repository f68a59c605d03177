//! The longitudinal terms of a plan (model notes §5a): load transfer, deck couples and
//! the slope terms, and each wheel's share of the longitudinal force.

use super::StepPlan;
use crate::error::{Subsystem, VbiError};
use crate::model::Model;
use crate::traffic::Traffic;

impl StepPlan {
    /// The longitudinal terms of `model.longitudinal` (load transfer, deck couples,
    /// slope terms), worked out once.
    pub(super) fn longitudinal_terms(&mut self, model: &Model) -> Result<(), VbiError> {
        if let Some(traffic) = &model.traffic {
            return self.traffic_longitudinal_terms(model, traffic);
        }
        let settings = model.longitudinal;
        let vehicle = &model.vehicle;
        let nv = self.vehicle_dofs;
        let nm = self.modes;
        if settings.load_transfer {
            let mut force = vec![0.0; self.dofs()];
            force[..nv].copy_from_slice(&vehicle.load_transfer_force());
            self.load_transfer = force;
        }
        let offset = checked_surface_offset(settings.surface_offset)?;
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

    /// [`Self::longitudinal_terms`] of several vehicles: each one's load transfer
    /// (times its own acceleration), its deck couples (its static loads' shares of its
    /// own mass, with the sign of its direction) and its slope terms (the deck slope
    /// along its direction of travel).
    fn traffic_longitudinal_terms(&mut self, model: &Model, traffic: &Traffic) -> Result<(), VbiError> {
        let nm = self.modes;
        let placements = traffic.placements();
        let offset = checked_surface_offset(model.longitudinal.surface_offset)?;
        let mut load_transfer = vec![0.0; self.dofs()];
        let mut any_transfer = false;
        let mut couples = vec![0.0; self.wheels()];
        let mut slope_masses = Vec::new();
        let mut slope_owners = Vec::new();
        self.load_transfer_vehicle = vec![0; self.vehicle_dofs];
        for (k, (v, p)) in traffic.vehicles.iter().zip(&placements).enumerate() {
            self.load_transfer_vehicle[p.dofs.clone()].fill(k);
            if v.longitudinal.load_transfer {
                load_transfer[p.dofs.clone()].copy_from_slice(&v.vehicle.load_transfer_force());
                any_transfer = true;
            }
            if offset > 0.0 {
                let shares =
                    longitudinal_shares(&self.static_loads[p.wheels.clone()], v.longitudinal.brake_front_share)
                        .map_err(|e| VbiError::Vehicle(format!("vehicle `{}`: {e}", v.name)))?;
                let mass = v.vehicle.total_mass(model.gravity);
                for (c, share) in couples[p.wheels.clone()].iter_mut().zip(shares) {
                    *c = offset * share * mass;
                }
            }
            if v.longitudinal.slope_inertia {
                for m in &v.vehicle.masses {
                    slope_masses.push((m.dof + p.dofs.start, m.mass));
                    slope_owners.push((k, m.offset));
                }
            }
        }
        if any_transfer {
            self.load_transfer = load_transfer;
        }
        if offset > 0.0 {
            self.deck_couple = couples;
        }
        if !slope_masses.is_empty() {
            let length = model.bridge.length();
            let mut slope = vec![0.0; nm];
            let schedule = &self.schedule;
            self.mass_slopes = (0..schedule.point_count())
                .map(|n| {
                    let mut row = vec![0.0; slope_owners.len() * nm];
                    for (q, &(k, mass_offset)) in slope_owners.iter().enumerate() {
                        let track = &schedule.vehicles[k];
                        let sign = track.direction.sign();
                        let x = track.front_position[n] - sign * mass_offset;
                        if (0.0..=length).contains(&x) {
                            model.bridge.mode_slopes(x, &mut slope);
                            // The slope along the direction of travel.
                            for (r, s) in row[q * nm..(q + 1) * nm].iter_mut().zip(&slope) {
                                *r = sign * s;
                            }
                        }
                    }
                    row
                })
                .collect();
            self.slope_masses = slope_masses;
        }
        Ok(())
    }
}

/// The deck's surface offset, checked: finite and ≥ 0 m.
fn checked_surface_offset(offset: f64) -> Result<f64, VbiError> {
    if !(offset.is_finite() && offset >= 0.0) {
        return Err(VbiError::invalid(Subsystem::Bridge, "surface_offset", "finite and ≥ 0 m", offset));
    }
    Ok(offset)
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

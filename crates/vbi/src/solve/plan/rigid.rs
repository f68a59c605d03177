//! The vehicle alone on a rigid road, with a plan's Newmark coefficients (the run-up
//! before the bridge and the stationary entry law).

use nalgebra::DMatrix;

use super::{RigidRoadStep, StepPlan, row_major};
use crate::error::VbiError;
use crate::model::Model;

impl StepPlan {
    /// The Newmark step of the vehicle alone on a rigid road, with this plan's
    /// coefficients (for a run-up before the bridge and for the stationary entry law).
    pub fn rigid_road_step(&self, model: &Model) -> Result<RigidRoadStep, VbiError> {
        let vehicle = &model.vehicle;
        let nv = vehicle.dof_count();
        let nw = vehicle.wheels.len();
        let c = &self.coefficients;
        let mass = vehicle.mass.clone();
        let damping = &vehicle.damping + vehicle.tyre_damping_matrix();
        let stiffness = &vehicle.stiffness + vehicle.tyre_stiffness_matrix();
        let mut elevation = DMatrix::zeros(nv, nw);
        let mut rate = DMatrix::zeros(nv, nw);
        for (j, wheel) in vehicle.wheels.iter().enumerate() {
            if let Some(d) = wheel.dof.filter(|&d| d < nv) {
                elevation[(d, j)] += wheel.tyre_stiffness;
                rate[(d, j)] += wheel.tyre_damping;
            }
        }
        let effective = &stiffness + &mass * c.a0 + &damping * c.a1;
        let singular = || VbiError::NotPositiveDefinite { what: "vehicle effective matrix on a rigid road".into() };
        let inverse = effective.try_inverse().ok_or_else(singular)?;
        let mass_inverse = mass.clone().try_inverse().ok_or_else(singular)?;
        Ok(RigidRoadStep {
            dofs: nv,
            wheels: nw,
            from_displacement: row_major(&(&inverse * (&mass * c.a0 + &damping * c.a1))),
            from_velocity: row_major(&(&inverse * (&mass * c.a2 + &damping * c.a4))),
            from_acceleration: row_major(&(&inverse * (&mass * c.a3 + &damping * c.a5))),
            from_elevation: row_major(&(&inverse * &elevation)),
            from_elevation_rate: row_major(&(&inverse * &rate)),
            acceleration_from_displacement: row_major(&(-(&mass_inverse * &stiffness))),
            acceleration_from_velocity: row_major(&(-(&mass_inverse * &damping))),
            acceleration_from_elevation: row_major(&(&mass_inverse * &elevation)),
            acceleration_from_rate: row_major(&(&mass_inverse * &rate)),
        })
    }
}

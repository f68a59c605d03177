//! The augmented state's covariance at t = 0 for a stationary entry.

use nalgebra::DMatrix;

use super::filter::RoadFilter;
use super::step::Layout;
use crate::error::VbiError;
use crate::model::Model;
use crate::solve::StepPlan;

/// The covariance of the augmented state at t = 0 for a stationary entry
/// ([`crate::model::EntryState::Stationary`]): the joint stationary law of the vehicle
/// on a rigid road and the road filter at the initial speed (the discrete Lyapunov
/// solution of [`super::super::entry::stationary_joint`], the same law the Monte Carlo engine
/// draws from), the bridge at rest, the acceleration from the equations of motion.
/// `None` for the equilibrium start (or a vehicle at rest, or no filter).
pub(super) fn stationary_entry_covariance(
    model: &Model,
    plan: &StepPlan,
    filter: &RoadFilter,
    layout: Layout,
) -> Result<Option<Vec<f64>>, VbiError> {
    let nv = plan.vehicle_dofs;
    let d = filter.dimension;
    let v0 = plan.schedule.speed.first().copied().unwrap_or(0.0);
    if model.entry != crate::model::EntryState::Stationary || nv == 0 || d == 0 || v0 <= 0.0 {
        return Ok(None);
    }
    let nd = layout.nd;
    let nw = plan.wheels();
    let c = plan.coefficients;
    let (mut phi, mut q, mut work) = (vec![0.0; d * d], vec![0.0; d * d], vec![0.0; 3 * d * d]);
    filter.transition(v0 * c.dt, &mut phi, &mut q, &mut work)?;
    let step = plan.rigid_road_step(model)?;
    let joint = super::super::entry::stationary_joint(&step, &c, &phi, &q, &filter.output, d)?;
    // z = [x0 (d), u_v (nv), u̇_v (nv)] and its covariance.
    let nz = d + 2 * nv;
    let at = |i: usize| if i < d { 3 * nv + i } else { i - d };
    let sz = DMatrix::from_fn(nz, nz, |i, k| joint[(at(i), at(k))]);
    let n = layout.size();
    let h = &filter.output;
    let mut map = DMatrix::zeros(n, nz);
    for i in 0..nv {
        map[(i, d + i)] = 1.0;
        map[(layout.velocity() + i, d + nv + i)] = 1.0;
    }
    for i in 0..nd {
        let row = layout.acceleration() + i;
        for m in 0..d {
            let mut s = 0.0;
            for j in 0..nw {
                s += plan.initial_acceleration_from_elevation[i * nw + j] * h[j * d + m];
            }
            for k in 0..nv {
                let mut equilibrium = 0.0;
                for j in 0..nw {
                    equilibrium += plan.initial_from_elevation[k * nw + j] * h[j * d + m];
                }
                s -= plan.initial_acceleration_from_vehicle_displacement[i * nv + k] * equilibrium;
            }
            map[(row, m)] = s;
        }
        for k in 0..nv {
            map[(row, d + k)] = plan.initial_acceleration_from_vehicle_displacement[i * nv + k];
            map[(row, d + nv + k)] = plan.initial_acceleration_from_vehicle_velocity[i * nv + k];
        }
    }
    for m in 0..d {
        map[(layout.filter() + m, m)] = 1.0;
        if layout.dp > 0 {
            map[(layout.previous() + m, m)] = 1.0;
        }
    }
    let cov = &map * sz * map.transpose();
    Ok(Some((0..n).flat_map(|i| (0..n).map(move |k| (i, k))).map(|(i, k)| 0.5 * (cov[(i, k)] + cov[(k, i)])).collect()))
}

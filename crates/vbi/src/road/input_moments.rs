//! The exact standard deviation of each wheel input over a run, σ_j(t_n), from the
//! random road's own state-space discretization (P₊ = Φ P Φᵀ + Q per step): the
//! theoretical ±σ(t) envelope of the time-domain inputs (paper Figs. 2 and 3).

use super::WheelSchedule;
use super::inputs::{InitialState, InputModel, RandomRoad};
use crate::error::VbiError;

impl RandomRoad {
    /// σ of the elevation input of each wheel of `schedule` at each of its time
    /// points, m: `result[wheel][n]`. The filter starts from its stationary law or
    /// from zero, as [`RandomRoad::initial`] says; the stationary model advances by
    /// v(0)·dt per step, the others by the distance the front axle travels.
    ///
    /// A trailing wheel with a Padé delay is the front input minus the delay state's
    /// output: its variance is P_kk − 2 P_k0 + P_00.
    pub fn input_std(&self, schedule: &WheelSchedule) -> Result<Vec<Vec<f64>>, VbiError> {
        let (space, index) = self.state_space(schedule)?;
        let d = space.dimension();
        let mut p = match self.initial {
            InitialState::Stationary => space.stationary_covariance(),
            InitialState::Zero => vec![0.0; d * d],
        };
        let (mut phi, mut q) = (vec![0.0; d * d], vec![0.0; d * d]);
        let mut sigma = vec![Vec::with_capacity(schedule.point_count()); index.len()];
        let wheel_variance = |p: &[f64], k: usize| {
            if k == 0 { p[0] } else { p[k * d + k] - 2.0 * p[k * d] + p[0] }
        };
        for n in 0..schedule.point_count() {
            if n > 0 {
                let ds = match self.model {
                    InputModel::Stationary => schedule.speed[0] * schedule.time_step,
                    _ => schedule.front_position[n] - schedule.front_position[n - 1],
                };
                space.transition(ds, &mut phi, &mut q);
                p = propagate(&phi, &p, &q, d);
            }
            for (w, &k) in index.iter().enumerate() {
                sigma[w].push(wheel_variance(&p, k).max(0.0).sqrt());
            }
        }
        Ok(sigma)
    }
}

/// Φ P Φᵀ + Q for d × d row-major matrices.
fn propagate(phi: &[f64], p: &[f64], q: &[f64], d: usize) -> Vec<f64> {
    let mut next = q.to_vec();
    for r in 0..d {
        for c in 0..d {
            let mut acc = 0.0;
            for i in 0..d {
                for j in 0..d {
                    acc += phi[r * d + i] * p[i * d + j] * phi[c * d + j];
                }
            }
            next[r * d + c] += acc;
        }
    }
    next
}

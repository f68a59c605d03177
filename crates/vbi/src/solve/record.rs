//! Running one sample through a [`StepPlan`], with output through a [`Recorder`].

use std::ops::ControlFlow;

use super::plan::StepPlan;
use crate::error::VbiError;

/// The state at one time point, as seen by a recorder.
#[derive(Debug, Clone, Copy)]
pub struct StepState<'a> {
    /// Time point index n (0 = initial state).
    pub point: usize,
    /// Time, s.
    pub time: f64,
    /// Front-axle position, m.
    pub front_position: f64,
    /// Speed, m/s.
    pub speed: f64,
    /// Displacements `[z; ξ]` (vehicle m or rad, then modal coordinates).
    pub displacement: &'a [f64],
    /// Velocities.
    pub velocity: &'a [f64],
    /// Accelerations.
    pub acceleration: &'a [f64],
    /// Road elevation under each wheel, m.
    pub elevation: &'a [f64],
    /// Rate of the road elevation under each wheel, m/s.
    pub elevation_rate: &'a [f64],
}

/// Receives every state of a run. Returning `ControlFlow::Break(())` stops the run.
pub trait Recorder {
    /// Called once per time point, starting with the initial state.
    fn record(&mut self, plan: &StepPlan, state: &StepState<'_>) -> ControlFlow<()>;
}

impl Recorder for () {
    fn record(&mut self, _plan: &StepPlan, _state: &StepState<'_>) -> ControlFlow<()> {
        ControlFlow::Continue(())
    }
}

/// `out += A·x` for a row-major `out.len() × x.len()` matrix. The covariance
/// propagation uses the same function, so that its mean reproduces [`simulate`]'s
/// smooth-road run bit for bit.
#[inline]
pub(crate) fn gemv_add(a: &[f64], x: &[f64], out: &mut [f64]) {
    let cols = x.len();
    for (r, o) in out.iter_mut().enumerate() {
        let row = &a[r * cols..(r + 1) * cols];
        let mut s = 0.0;
        for (aij, xj) in row.iter().zip(x) {
            s += aij * xj;
        }
        *o += s;
    }
}

/// Integrate one sample with wheel inputs `elevation` / `rate` (row-major
/// `[time point][wheel]`, as filled by a [`crate::road::WheelInputGenerator`]).
///
/// Stops with [`VbiError::NonFinite`] naming the time, step and DOF if the state
/// stops being finite, and with [`VbiError::Interrupted`] if the recorder breaks.
pub fn simulate(plan: &StepPlan, elevation: &[f64], rate: &[f64], recorder: &mut dyn Recorder) -> Result<(), VbiError> {
    simulate_from(plan, elevation, rate, None, recorder)
}

/// [`simulate`] from a vehicle state that departs from the equilibrium start by
/// `departure` (`None`: the equilibrium start, exactly as [`simulate`]). The initial
/// acceleration follows from the equations of motion at t = 0.
pub fn simulate_from(
    plan: &StepPlan,
    elevation: &[f64],
    rate: &[f64],
    departure: Option<&crate::analysis::EntryDeparture>,
    recorder: &mut dyn Recorder,
) -> Result<(), VbiError> {
    let nd = plan.dofs();
    let nw = plan.wheels();
    let points = plan.schedule.point_count();
    assert_eq!(elevation.len(), points * nw, "elevation has the wrong length");
    assert_eq!(rate.len(), points * nw, "elevation rate has the wrong length");
    let c = plan.coefficients;

    let mut u = vec![0.0; nd];
    let mut v = vec![0.0; nd];
    let mut a = plan.initial_acceleration_from_loads.clone();
    gemv_add(&plan.initial_from_elevation, &elevation[..nw], &mut u);
    gemv_add(&plan.initial_acceleration_from_elevation, &elevation[..nw], &mut a);
    gemv_add(&plan.initial_acceleration_from_rate, &rate[..nw], &mut a);
    if let Some(entry) = departure {
        let nv = plan.vehicle_dofs;
        for i in 0..nv {
            u[i] += entry.displacement[i];
            v[i] = entry.velocity[i];
        }
        gemv_add(&plan.initial_acceleration_from_vehicle_displacement, &entry.displacement, &mut a);
        gemv_add(&plan.initial_acceleration_from_vehicle_velocity, &entry.velocity, &mut a);
    }

    let state = |n: usize, u: &[f64], v: &[f64], a: &[f64]| -> Result<(), VbiError> {
        for (i, x) in u.iter().chain(v).chain(a).enumerate() {
            if !x.is_finite() {
                return Err(VbiError::NonFinite {
                    time: plan.schedule.times[n],
                    step: n,
                    dof: plan.dof_names[i % nd].clone(),
                });
            }
        }
        Ok(())
    };
    state(0, &u, &v, &a)?;
    let emit = |rec: &mut dyn Recorder, n: usize, u: &[f64], v: &[f64], a: &[f64]| {
        rec.record(
            plan,
            &StepState {
                point: n,
                time: plan.schedule.times[n],
                front_position: plan.schedule.front_position[n],
                speed: plan.schedule.speed[n],
                displacement: u,
                velocity: v,
                acceleration: a,
                elevation: &elevation[n * nw..(n + 1) * nw],
                elevation_rate: &rate[n * nw..(n + 1) * nw],
            },
        )
    };
    if emit(recorder, 0, &u, &v, &a).is_break() {
        return Err(VbiError::Interrupted);
    }

    let mut un = vec![0.0; nd];
    for (n, op) in plan.operators.iter().enumerate() {
        let next = n + 1;
        un.copy_from_slice(&op.from_loads);
        gemv_add(&op.from_displacement, &u, &mut un);
        gemv_add(&op.from_velocity, &v, &mut un);
        gemv_add(&op.from_acceleration, &a, &mut un);
        gemv_add(&op.from_elevation, &elevation[next * nw..(next + 1) * nw], &mut un);
        gemv_add(&op.from_elevation_rate, &rate[next * nw..(next + 1) * nw], &mut un);
        for i in 0..nd {
            let an = c.a0 * (un[i] - u[i]) - c.a2 * v[i] - c.a3 * a[i];
            v[i] += c.a6 * a[i] + c.a7 * an;
            a[i] = an;
            u[i] = un[i];
        }
        state(next, &u, &v, &a)?;
        if emit(recorder, next, &u, &v, &a).is_break() {
            return Err(VbiError::Interrupted);
        }
    }
    Ok(())
}

//! Running one sample through a [`StepPlan`], with output through a [`Recorder`].

use std::ops::ControlFlow;

use super::contact::{ContactMaps, ContactRecord, MAX_CONTACT_ITERATIONS, linear_contact_forces, pattern_of};
use super::modal::{ModalScratch, ModalSteps};
use super::plan::{ContactPattern, StepOperator, StepPlan};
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
    /// Wheels in flight (unilateral contact; bit j = wheel j); 0 with linear contact.
    pub contact_pattern: ContactPattern,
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
    let maps = plan.unilateral.then(|| ContactMaps::new(plan));
    simulate_sample(plan, elevation, rate, departure, maps.as_ref(), recorder).map(|_| ())
}

/// [`simulate_from`], with the contact maps of a unilateral-contact plan shared with
/// other samples (`maps`; built here when `None`), returning what the contact did
/// (an empty record with linear contact).
pub fn simulate_sample(
    plan: &StepPlan,
    elevation: &[f64],
    rate: &[f64],
    departure: Option<&crate::analysis::EntryDeparture>,
    maps: Option<&ContactMaps<'_>>,
    recorder: &mut dyn Recorder,
) -> Result<ContactRecord, VbiError> {
    let local;
    let maps = match (plan.unilateral, maps) {
        (false, _) => None,
        (true, Some(m)) => Some(m),
        (true, None) => {
            local = ContactMaps::new(plan);
            Some(&local)
        }
    };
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
    let mut record = ContactRecord::new(if maps.is_some() { nw } else { 0 });
    let mut forces = vec![0.0; nw];
    let mut pattern: ContactPattern = 0;
    let mut landed: ContactPattern = 0;
    if maps.is_some() {
        // A wheel already in the air at t = 0 (a stationary entry): its tyre force, which
        // the full-contact initial acceleration assumed, is taken away.
        linear_contact_forces(plan, 0, &u, &v, &elevation[..nw], &rate[..nw], &mut forces);
        pattern = pattern_of(plan, &forces);
        release_wheels(plan, 0, pattern, &forces, &mut a);
        record.observe(0.0, 0, pattern, &forces, &mut landed);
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
    let emit = |rec: &mut dyn Recorder, n: usize, u: &[f64], v: &[f64], a: &[f64], pattern: ContactPattern| {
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
                contact_pattern: pattern,
            },
        )
    };
    if emit(recorder, 0, &u, &v, &a, pattern).is_break() {
        return Err(VbiError::Interrupted);
    }

    let mut un = vec![0.0; nd];
    let (mut vn, mut an) = (vec![0.0; nd], vec![0.0; nd]);
    let mut modal_scratch = plan.modal.as_ref().map(|m| m.scratch(1, nw));
    for n in 0..plan.steps() {
        let next = n + 1;
        let (e_next, r_next) = (&elevation[next * nw..(next + 1) * nw], &rate[next * nw..(next + 1) * nw]);
        let previous = pattern;
        let mut iterations = 0;
        loop {
            if let (0, Some(modal), Some(scratch)) = (pattern, &plan.modal, modal_scratch.as_mut()) {
                modal_candidate(plan, modal, scratch, n, &c, &u, &v, &a, e_next, r_next, &mut un, &mut vn, &mut an);
            } else {
                let held;
                let map: &StepOperator = if pattern == 0 {
                    &plan.operators[n]
                } else {
                    held = maps.expect("patterns only with unilateral contact").operator(n, pattern)?;
                    &held
                };
                step_candidate(map, &c, &u, &v, &a, e_next, r_next, &mut un, &mut vn, &mut an);
            }
            if maps.is_none() {
                break;
            }
            linear_contact_forces(plan, next, &un, &vn, e_next, r_next, &mut forces);
            let wanted = pattern_of(plan, &forces);
            if wanted == pattern {
                break;
            }
            iterations += 1;
            if iterations > MAX_CONTACT_ITERATIONS {
                record.unresolved_steps += 1;
                break;
            }
            pattern = wanted;
        }
        record.iterations += iterations.min(MAX_CONTACT_ITERATIONS);
        u.copy_from_slice(&un);
        v.copy_from_slice(&vn);
        a.copy_from_slice(&an);
        if maps.is_some() {
            record.observe(c.dt, previous, pattern, &forces, &mut landed);
        }
        state(next, &u, &v, &a)?;
        if emit(recorder, next, &u, &v, &a, pattern).is_break() {
            return Err(VbiError::Interrupted);
        }
    }
    Ok(record)
}

/// One Newmark step with `map`: u₊, u̇₊, ü₊ from u, u̇, ü and the road at the new point.
#[allow(clippy::too_many_arguments)]
pub(crate) fn step_candidate(
    map: &StepOperator,
    c: &super::NewmarkCoefficients,
    u: &[f64],
    v: &[f64],
    a: &[f64],
    elevation: &[f64],
    rate: &[f64],
    un: &mut [f64],
    vn: &mut [f64],
    an: &mut [f64],
) {
    un.copy_from_slice(&map.from_loads);
    gemv_add(&map.from_displacement, u, un);
    gemv_add(&map.from_velocity, v, un);
    gemv_add(&map.from_acceleration, a, un);
    gemv_add(&map.from_elevation, elevation, un);
    gemv_add(&map.from_elevation_rate, rate, un);
    newmark_rates(c, u, v, a, un, vn, an);
}

/// ü₊ = a0(u₊ − u) − a2 u̇ − a3 ü and u̇₊ = u̇ + (a6 ü + a7 ü₊) from the step's u₊.
fn newmark_rates(
    c: &super::NewmarkCoefficients,
    u: &[f64],
    v: &[f64],
    a: &[f64],
    un: &[f64],
    vn: &mut [f64],
    an: &mut [f64],
) {
    for i in 0..u.len() {
        an[i] = c.a0 * (un[i] - u[i]) - c.a2 * v[i] - c.a3 * a[i];
        // The association of the linear integrator, so that full contact is bit for bit.
        vn[i] = v[i] + (c.a6 * a[i] + c.a7 * an[i]);
    }
}

/// [`step_candidate`] with the modal kernel (one lane, the Monte Carlo kernel's
/// arithmetic: [`crate::analysis::monte_carlo::fma_kernel`] chooses fused
/// multiply-adds, so a sample run alone gives the Monte Carlo engine's bits).
#[allow(clippy::too_many_arguments)]
pub(crate) fn modal_candidate(
    plan: &StepPlan,
    modal: &ModalSteps,
    scratch: &mut ModalScratch,
    n: usize,
    c: &super::NewmarkCoefficients,
    u: &[f64],
    v: &[f64],
    a: &[f64],
    elevation: &[f64],
    rate: &[f64],
    un: &mut [f64],
    vn: &mut [f64],
    an: &mut [f64],
) {
    if crate::analysis::monte_carlo::fma_kernel() {
        modal.step::<true, 1, 1>(plan, n, u, v, a, elevation, rate, un, scratch);
    } else {
        modal.step::<false, 1, 1>(plan, n, u, v, a, elevation, rate, un, scratch);
    }
    newmark_rates(c, u, v, a, un, vn, an);
}

/// Remove from the accelerations `a` at point `point` the would-be tyre forces of the
/// wheels of `pattern` (which the full-contact equations applied): −P_j on the wheel's
/// DOF and +P_j·φ(x_j) on the modes. The coupled mass is block diagonal with the
/// vehicle's (diagonal for every model) and unit modal masses.
pub(crate) fn release_wheels(plan: &StepPlan, point: usize, pattern: ContactPattern, forces: &[f64], a: &mut [f64]) {
    if pattern == 0 {
        return;
    }
    let nv = plan.vehicle_dofs;
    let mass = &plan.base_blocks.0;
    for (j, &force) in forces.iter().enumerate() {
        if pattern & (1 << j) == 0 {
            continue;
        }
        let Some(d) = plan.wheel_dof[j] else { continue };
        a[d] -= force / mass[(d, d)];
        let contact = &plan.contacts[point][j];
        if contact.on_deck {
            for (k, phi) in contact.mode_values.iter().enumerate() {
                a[nv + k] += force * phi;
            }
        }
    }
}

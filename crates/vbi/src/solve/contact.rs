//! Unilateral tyres (docs/contact.md): the step maps of the contact patterns that the
//! samples actually visit, built lazily and shared, and the consistency of a step's
//! pattern.
//!
//! A tyre is a unilateral spring, `P = max(0, G + kt(h − z) + ct(ḣ − ż))`. For a given
//! set of wheels in flight the coupled system is linear, so one step is again an affine
//! map, the same for every sample: [`StepPlan::pattern_operator`]. A step takes the
//! pattern that is consistent at its end: starting from the pattern of the previous
//! point, it is solved, the would-be linear force of every wheel at the new point is
//! evaluated, and the step is solved again with the wheels whose force is negative in
//! flight, until the pattern repeats ([`MAX_CONTACT_ITERATIONS`] at most). A contact
//! change inside a step is thus resolved at the end of the step (implicitly): the
//! event time is known to within one step, which makes the scheme first order in dt
//! across a separation or a landing (second order between events).

use std::collections::HashMap;
use std::sync::{Arc, Mutex};

use super::plan::{ContactPattern, StepOperator, StepPlan};
use crate::error::VbiError;

/// Most re-solves of one step while looking for a consistent contact pattern.
pub const MAX_CONTACT_ITERATIONS: usize = 8;

/// Most memory the lazily built maps may hold, bytes (beyond it a map is built each
/// time it is needed, which is slower but gives the same numbers).
pub const PATTERN_CACHE_BYTES: usize = 512 << 20;

/// The maps of the contact patterns in use, built on first use and shared by every
/// sample and thread (each map depends only on its step and pattern, so the order in
/// which they are built never changes a result).
pub struct ContactMaps<'a> {
    plan: &'a StepPlan,
    cache: Mutex<HashMap<(usize, ContactPattern), Arc<StepOperator>>>,
    map_bytes: usize,
}

impl<'a> ContactMaps<'a> {
    /// An empty cache for `plan`.
    pub fn new(plan: &'a StepPlan) -> Self {
        let nd = plan.dofs();
        let nw = plan.wheels();
        let map_bytes = 8 * (3 * nd * nd + nd + 2 * nd * nw);
        Self { plan, cache: Mutex::new(HashMap::new()), map_bytes }
    }

    /// The map of step `n` with the wheels of `pattern` in flight.
    pub fn operator(&self, n: usize, pattern: ContactPattern) -> Result<Arc<StepOperator>, VbiError> {
        if let Some(op) = self.cache.lock().map_err(|_| poisoned())?.get(&(n, pattern)) {
            return Ok(op.clone());
        }
        let op = Arc::new(self.plan.pattern_operator(&self.plan.base_blocks, n, pattern)?);
        let mut cache = self.cache.lock().map_err(|_| poisoned())?;
        if (cache.len() + 1) * self.map_bytes <= PATTERN_CACHE_BYTES {
            cache.entry((n, pattern)).or_insert_with(|| op.clone());
        }
        Ok(op)
    }

    /// Number of maps built and kept.
    pub fn cached(&self) -> usize {
        self.cache.lock().map(|c| c.len()).unwrap_or(0)
    }
}

fn poisoned() -> VbiError {
    VbiError::Vehicle("the contact-map cache was poisoned by a panic in another thread".into())
}

/// The would-be linear contact force `G + kt(h − z) + ct(ḣ − ż)` of every wheel at time
/// point `point` for displacements `u` and velocities `v` (`[z; ξ]`) and the road under
/// the wheels `elevation`, `rate`, N. A moving force's is its load.
pub fn linear_contact_forces(
    plan: &StepPlan,
    point: usize,
    u: &[f64],
    v: &[f64],
    elevation: &[f64],
    rate: &[f64],
    out: &mut [f64],
) {
    for (j, force) in out.iter_mut().enumerate() {
        *force = linear_contact_force(plan, point, j, u, v, elevation[j], rate[j]);
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// The would-be linear contact force `G + kt(h − z) + ct(ḣ − ż)` of wheel `j` at time
/// point `point` for displacements `u`, velocities `v` (`[z; ξ]`) and the road under the
/// wheel (`elevation`, `rate`), N. A moving force's is its load.
pub fn linear_contact_force(
    plan: &StepPlan,
    point: usize,
    j: usize,
    u: &[f64],
    v: &[f64],
    elevation: f64,
    rate: f64,
) -> f64 {
    let g = plan.static_loads[j];
    let Some(d) = plan.wheel_dof[j] else { return g };
    let contact = &plan.contacts[point][j];
    let nv = plan.vehicle_dofs;
    let (mut h, mut h_dot) = (elevation, rate);
    if contact.on_deck {
        h += dot(&contact.mode_values, &u[nv..]);
        h_dot += dot(&contact.mode_values, &v[nv..])
            + plan.schedule.wheel_velocity(point, j) * dot(&contact.mode_slopes, &u[nv..]);
    }
    g + plan.tyre_stiffness[j] * (h - u[d]) + plan.tyre_damping[j] * (h_dot - v[d])
}

/// The wheels whose would-be force is negative: the pattern these forces call for.
/// Wheels without a DOF (a moving force) never separate.
pub fn pattern_of(plan: &StepPlan, forces: &[f64]) -> ContactPattern {
    let mut pattern = 0;
    for (j, f) in forces.iter().enumerate() {
        if plan.wheel_dof[j].is_some() && *f < 0.0 {
            pattern |= 1 << j;
        }
    }
    pattern
}

/// What the unilateral contact did in one sample.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ContactRecord {
    /// Time each wheel spent in flight, s.
    pub time_off: Vec<f64>,
    /// Number of separations of each wheel.
    pub separations: Vec<usize>,
    /// Largest contact force of each wheel after its first landing, N (0 if it never
    /// landed).
    pub landing_force: Vec<f64>,
    /// Re-solves of steps beyond the first (to find the consistent pattern).
    pub iterations: usize,
    /// Steps whose pattern did not settle within [`MAX_CONTACT_ITERATIONS`].
    pub unresolved_steps: usize,
}

impl ContactRecord {
    /// An empty record for `wheels` wheels.
    pub fn new(wheels: usize) -> Self {
        Self {
            time_off: vec![0.0; wheels],
            separations: vec![0; wheels],
            landing_force: vec![0.0; wheels],
            iterations: 0,
            unresolved_steps: 0,
        }
    }

    /// Account for a time point in `pattern`, coming from `previous`, with the
    /// would-be forces `forces` (those of wheels in flight are ignored: they carry 0).
    pub(crate) fn observe(
        &mut self,
        dt: f64,
        previous: ContactPattern,
        pattern: ContactPattern,
        forces: &[f64],
        landed: &mut ContactPattern,
    ) {
        for (j, force) in forces.iter().enumerate() {
            let bit = 1 << j;
            if pattern & bit != 0 {
                self.time_off[j] += dt;
                if previous & bit == 0 {
                    self.separations[j] += 1;
                }
            } else if previous & bit != 0 {
                *landed |= bit;
            }
            if *landed & bit != 0 && pattern & bit == 0 {
                self.landing_force[j] = self.landing_force[j].max(*force);
            }
        }
    }
}

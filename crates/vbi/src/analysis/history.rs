//! A recorder that keeps the time histories of one run.

use std::ops::ControlFlow;

use crate::bridge::Bridge;
use crate::solve::{Recorder, StepPlan, StepState};

/// Mode-shape rows that turn modal coordinates into probe responses.
#[derive(Debug, Clone, PartialEq)]
pub struct ProbeGeometry {
    /// Probe positions, m.
    pub positions: Vec<f64>,
    /// Downward deflection per modal coordinate: −φᵢ(x_p), `[probe][mode]`.
    pub deflection_rows: Vec<Vec<f64>>,
    /// Sagging moment per modal coordinate: EI(x_p)·φᵢ''(x_p), `[probe][mode]`.
    pub moment_rows: Vec<Vec<f64>>,
}

impl ProbeGeometry {
    /// Evaluate the rows at each probe.
    pub fn new(bridge: &Bridge, probes: &[f64]) -> Self {
        let nm = bridge.mode_count();
        let mut deflection_rows = Vec::with_capacity(probes.len());
        let mut moment_rows = Vec::with_capacity(probes.len());
        for &p in probes {
            let mut phi = vec![0.0; nm];
            bridge.mode_values(p, &mut phi);
            deflection_rows.push(phi.iter().map(|v| -v).collect());
            let mut curv = vec![0.0; nm];
            bridge.mode_curvatures(p, &mut curv);
            let ei = bridge.section_at(p).flexural_rigidity;
            moment_rows.push(curv.iter().map(|v| ei * v).collect());
        }
        Self { positions: probes.to_vec(), deflection_rows, moment_rows }
    }

    /// Deflection (m, down) and moment (N·m, sagging) at every probe for modal
    /// coordinates `xi`.
    pub fn responses(&self, xi: &[f64], deflection: &mut [f64], moment: &mut [f64]) {
        for p in 0..self.positions.len() {
            deflection[p] = dot(&self.deflection_rows[p], xi);
            moment[p] = dot(&self.moment_rows[p], xi);
        }
    }
}

#[inline]
fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// A wheel that lifted off (its contact force went negative).
#[derive(Debug, Clone, PartialEq)]
pub struct LiftOffEvent {
    /// Wheel index (0 = front).
    pub wheel: usize,
    /// Wheel name.
    pub wheel_name: String,
    /// First time with a negative contact force, s.
    pub first_time: f64,
    /// Number of time points with a negative contact force.
    pub steps: usize,
    /// Most negative contact force, N.
    pub min_force: f64,
}

/// The histories of one run.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RunHistory {
    /// Times, s.
    pub time: Vec<f64>,
    /// Front-axle position, m.
    pub front_position: Vec<f64>,
    /// Speed, m/s.
    pub speed: Vec<f64>,
    /// Deflection at each probe (m, down): `[probe][time point]`.
    pub deflection: Vec<Vec<f64>>,
    /// Sagging moment at each probe (N·m): `[probe][time point]`.
    pub moment: Vec<Vec<f64>>,
    /// Deck acceleration at each probe (m/s², positive down like the deflection; the
    /// Newmark acceleration of the modal coordinates): `[probe][time point]`.
    pub acceleration: Vec<Vec<f64>>,
    /// Downward contact force of each wheel (N): `[wheel][time point]`.
    pub contact_force: Vec<Vec<f64>>,
    /// Road elevation under each wheel (m): `[wheel][time point]`.
    pub wheel_elevation: Vec<Vec<f64>>,
    /// Every DOF (vehicle then modal): `[dof][time point]`.
    pub dofs: Vec<Vec<f64>>,
}

/// Records a [`RunHistory`] and detects lift-off.
#[derive(Debug, Clone)]
pub struct HistoryRecorder {
    /// The probes.
    pub probes: ProbeGeometry,
    /// Wheel names, front first.
    pub wheel_names: Vec<String>,
    /// Whether to keep the full histories (the extremes and lift-off are always kept).
    pub keep_history: bool,
    /// What was recorded.
    pub history: RunHistory,
    /// Largest downward deflection per probe, m.
    pub max_deflection: Vec<f64>,
    /// Largest moment per probe in the positive sense, N·m.
    pub max_moment: Vec<f64>,
    /// Smallest moment per probe, N·m.
    pub min_moment: Vec<f64>,
    /// Largest |deck acceleration| per probe, m/s².
    pub max_acceleration: Vec<f64>,
    /// Lift-off per wheel: (first time, steps, min force).
    lift_off: Vec<Option<(f64, usize, f64)>>,
    scratch_d: Vec<f64>,
    scratch_m: Vec<f64>,
    scratch_a: Vec<f64>,
}

impl HistoryRecorder {
    /// A recorder for `probes`; `keep_history` keeps every time point.
    pub fn new(probes: ProbeGeometry, wheel_names: Vec<String>, keep_history: bool) -> Self {
        let np = probes.positions.len();
        let nw = wheel_names.len();
        Self {
            probes,
            keep_history,
            history: RunHistory::default(),
            max_deflection: vec![f64::NEG_INFINITY; np],
            max_moment: vec![f64::NEG_INFINITY; np],
            min_moment: vec![f64::INFINITY; np],
            max_acceleration: vec![0.0; np],
            lift_off: vec![None; nw],
            scratch_d: vec![0.0; np],
            scratch_m: vec![0.0; np],
            scratch_a: vec![0.0; np],
            wheel_names,
        }
    }

    /// The lift-off events, one per wheel that lifted off.
    pub fn lift_off_events(&self) -> Vec<LiftOffEvent> {
        self.lift_off
            .iter()
            .enumerate()
            .filter_map(|(j, e)| {
                e.map(|(first_time, steps, min_force)| LiftOffEvent {
                    wheel: j,
                    wheel_name: self.wheel_names[j].clone(),
                    first_time,
                    steps,
                    min_force,
                })
            })
            .collect()
    }
}

/// Downward contact force of wheel `j` in `state`, N (0 for a wheel in flight).
pub(crate) fn contact_force(plan: &StepPlan, state: &StepState<'_>, j: usize) -> f64 {
    if state.contact_pattern & (1 << j) != 0 {
        return 0.0;
    }
    crate::solve::contact::linear_contact_force(
        plan,
        state.point,
        j,
        state.displacement,
        state.velocity,
        state.elevation[j],
        state.elevation_rate[j],
    )
}

impl Recorder for HistoryRecorder {
    fn record(&mut self, plan: &StepPlan, state: &StepState<'_>) -> ControlFlow<()> {
        let nv = plan.vehicle_dofs;
        self.probes.responses(&state.displacement[nv..], &mut self.scratch_d, &mut self.scratch_m);
        for p in 0..self.scratch_d.len() {
            self.max_deflection[p] = self.max_deflection[p].max(self.scratch_d[p]);
            self.max_moment[p] = self.max_moment[p].max(self.scratch_m[p]);
            self.min_moment[p] = self.min_moment[p].min(self.scratch_m[p]);
        }
        let modal_acceleration = &state.acceleration[nv..];
        for p in 0..self.scratch_a.len() {
            self.scratch_a[p] = dot(&self.probes.deflection_rows[p], modal_acceleration);
            self.max_acceleration[p] = self.max_acceleration[p].max(self.scratch_a[p].abs());
        }
        let nw = plan.wheels();
        let h = &mut self.history;
        if self.keep_history && h.deflection.is_empty() {
            h.deflection = vec![Vec::new(); self.scratch_d.len()];
            h.moment = vec![Vec::new(); self.scratch_d.len()];
            h.acceleration = vec![Vec::new(); self.scratch_d.len()];
            h.contact_force = vec![Vec::new(); nw];
            h.wheel_elevation = vec![Vec::new(); nw];
            h.dofs = vec![Vec::new(); plan.dofs()];
        }
        for j in 0..nw {
            let force = contact_force(plan, state, j);
            if force < 0.0 {
                let e = self.lift_off[j].get_or_insert((state.time, 0, force));
                e.1 += 1;
                e.2 = e.2.min(force);
            }
            if self.keep_history {
                h.contact_force[j].push(force);
                h.wheel_elevation[j].push(state.elevation[j]);
            }
        }
        if self.keep_history {
            h.time.push(state.time);
            h.front_position.push(state.front_position);
            h.speed.push(state.speed);
            for p in 0..self.scratch_d.len() {
                h.deflection[p].push(self.scratch_d[p]);
                h.moment[p].push(self.scratch_m[p]);
                h.acceleration[p].push(self.scratch_a[p]);
            }
            for (i, x) in state.displacement.iter().enumerate() {
                h.dofs[i].push(*x);
            }
        }
        ControlFlow::Continue(())
    }
}

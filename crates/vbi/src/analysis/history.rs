//! A recorder that keeps the time histories of one run.

use std::ops::ControlFlow;

use crate::bridge::{Bridge, DeckEquilibrium};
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

/// What the shear at the probes, the support reactions and the static deflection need
/// (docs/shear-and-reactions.md): the deck's equilibrium and the
/// inertia of the deck left of each probe. Opt-in ([`HistoryRecorder::with_deck_forces`]):
/// the Monte Carlo kernel never builds one.
#[derive(Debug, Clone, PartialEq)]
pub struct DeckForceGeometry {
    /// Reactions per unit load ([`Bridge::deck_equilibrium`]).
    pub equilibrium: DeckEquilibrium,
    /// ∫₀^{x_p} m·φᵢ dx per probe, `[probe][mode]`, kg^½ ([`Bridge::modal_mass_integral`]).
    pub inertia_left: Vec<Vec<f64>>,
    /// Downward static deflection per unit modal load: φᵢ(x_p)/ωᵢ², `[probe][mode]`
    /// (m per N·kg^-½): with the wheels' φᵢ(x_j)·G_j, the crawl response behind R_sm.
    pub static_rows: Vec<Vec<f64>>,
}

impl DeckForceGeometry {
    /// The geometry of `probes` (m) on `bridge`: one static solve per support.
    pub fn new(bridge: &Bridge, probes: &[f64]) -> Self {
        let nm = bridge.mode_count();
        let omega = bridge.angular_frequencies();
        let mut inertia_left = Vec::with_capacity(probes.len());
        let mut static_rows = Vec::with_capacity(probes.len());
        for &p in probes {
            let mut row = vec![0.0; nm];
            bridge.modal_mass_integral(p, &mut row);
            inertia_left.push(row);
            let mut phi = vec![0.0; nm];
            bridge.mode_values(p, &mut phi);
            static_rows.push(phi.iter().zip(omega).map(|(f, w)| f / (w * w)).collect());
        }
        Self { equilibrium: bridge.deck_equilibrium(), inertia_left, static_rows }
    }
}

/// The recorder's state for [`DeckForceGeometry`].
#[derive(Debug, Clone)]
struct DeckForces {
    geometry: DeckForceGeometry,
    positions: Vec<f64>,
    reaction: Vec<f64>,
    shear: Vec<f64>,
    /// (position m, downward contact force N) of the wheels on the deck.
    wheels: Vec<(f64, f64)>,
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
    /// Shear force just left of each probe, V(x_p⁻) (N; the sum of the upward forces on
    /// the deck left of the probe, so V = dM/dx with the sagging moment):
    /// `[probe][time point]`; empty without [`HistoryRecorder::with_deck_forces`].
    pub shear: Vec<Vec<f64>>,
    /// Vertical reaction of each support (N, positive up; the supports in the order of
    /// the bridge spec): `[support][time point]`; empty without deck forces.
    pub reaction: Vec<Vec<f64>>,
    /// Static deflection at each probe under the static axle loads at the wheels'
    /// positions (m, down; from the kept modes, as R_sm): `[probe][time point]`; empty
    /// without deck forces.
    pub static_deflection: Vec<Vec<f64>>,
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
    /// Largest |shear force| per probe, N (empty without deck forces).
    pub max_shear: Vec<f64>,
    /// Largest (most upward) reaction per support, N (empty without deck forces).
    pub max_reaction: Vec<f64>,
    deck: Option<DeckForces>,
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
            max_shear: Vec::new(),
            max_reaction: Vec::new(),
            deck: None,
            lift_off: vec![None; nw],
            scratch_d: vec![0.0; np],
            scratch_m: vec![0.0; np],
            scratch_a: vec![0.0; np],
            wheel_names,
        }
    }

    /// Also record the shear at the probes, the support reactions and, with the
    /// histories, the static deflection ([`DeckForceGeometry`] of the same probes).
    pub fn with_deck_forces(mut self, geometry: DeckForceGeometry) -> Self {
        let supports = geometry.equilibrium.support_count();
        let np = self.probes.positions.len();
        self.max_shear = vec![0.0; np];
        self.max_reaction = vec![f64::NEG_INFINITY; supports];
        self.deck = Some(DeckForces {
            geometry,
            positions: self.probes.positions.clone(),
            reaction: vec![0.0; supports],
            shear: vec![0.0; np],
            wheels: Vec::new(),
        });
        self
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
        if let Some(deck) = &mut self.deck {
            deck.record(plan, state);
            for (m, r) in self.max_reaction.iter_mut().zip(&deck.reaction) {
                *m = m.max(*r);
            }
            for (m, v) in self.max_shear.iter_mut().zip(&deck.shear) {
                *m = m.max(v.abs());
            }
        }
        let h = &mut self.history;
        if self.keep_history && h.deflection.is_empty() {
            h.deflection = vec![Vec::new(); self.scratch_d.len()];
            h.moment = vec![Vec::new(); self.scratch_d.len()];
            h.acceleration = vec![Vec::new(); self.scratch_d.len()];
            h.contact_force = vec![Vec::new(); nw];
            h.wheel_elevation = vec![Vec::new(); nw];
            h.dofs = vec![Vec::new(); plan.dofs()];
            if let Some(deck) = &self.deck {
                h.shear = vec![Vec::new(); deck.shear.len()];
                h.reaction = vec![Vec::new(); deck.reaction.len()];
                h.static_deflection = vec![Vec::new(); deck.shear.len()];
            }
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
            if let Some(deck) = &self.deck {
                for (p, v) in deck.shear.iter().enumerate() {
                    h.shear[p].push(*v);
                    h.static_deflection[p].push(deck.static_deflection(plan, state.point, p));
                }
                for (s, r) in deck.reaction.iter().enumerate() {
                    h.reaction[s].push(*r);
                }
            }
        }
        ControlFlow::Continue(())
    }
}

impl DeckForces {
    /// The reactions and the shear at the probes in `state`: the static equilibrium of
    /// the deck under the contact forces on it, the deck couples and the inertia load
    /// −m·ÿ (module docs of [`crate::bridge::DeckEquilibrium`]).
    fn record(&mut self, plan: &StepPlan, state: &StepState<'_>) {
        let nv = plan.vehicle_dofs;
        let modal_acceleration = &state.acceleration[nv..];
        let eq = &self.geometry.equilibrium;
        for (s, r) in self.reaction.iter_mut().enumerate() {
            *r = dot(eq.reaction_per_modal_acceleration(s), modal_acceleration);
        }
        let n = state.point;
        self.wheels.clear();
        for j in 0..plan.wheels() {
            if !plan.contacts[n][j].on_deck {
                continue;
            }
            let (x, force) = (plan.schedule.wheel_position(n, j), contact_force(plan, state, j));
            self.wheels.push((x, force));
            // The wheel's vehicle's acceleration, along +x (the plan's deck couple rule).
            let vehicle = plan.schedule.vehicle_of(j);
            let accel = plan.schedule.vehicle_acceleration(n, vehicle) * plan.schedule.vehicle_direction(vehicle);
            let couple = match plan.deck_couple.get(j) {
                Some(c) if accel != 0.0 && state.contact_pattern & (1 << j) == 0 => accel * c,
                _ => 0.0,
            };
            for (s, r) in self.reaction.iter_mut().enumerate() {
                *r += force * eq.reaction_per_force(s, x);
                if couple != 0.0 {
                    *r += couple * eq.reaction_per_couple(s, x);
                }
            }
        }
        let supports = eq.support_positions();
        for (p, v) in self.shear.iter_mut().enumerate() {
            let at = self.positions[p];
            let mut sum = -dot(&self.geometry.inertia_left[p], modal_acceleration);
            for (s, &xs) in supports.iter().enumerate() {
                if xs < at {
                    sum += self.reaction[s];
                }
            }
            for &(x, force) in &self.wheels {
                if x < at {
                    sum -= force;
                }
            }
            *v = sum;
        }
    }

    /// Downward static deflection at probe `p` under the static axle loads of the
    /// wheels on the deck at time point `n`, m.
    fn static_deflection(&self, plan: &StepPlan, n: usize, p: usize) -> f64 {
        let row = &self.geometry.static_rows[p];
        plan.contacts[n]
            .iter()
            .zip(&plan.static_loads)
            .filter(|(c, _)| c.on_deck)
            .map(|(c, g)| g * dot(row, &c.mode_values))
            .sum()
    }
}

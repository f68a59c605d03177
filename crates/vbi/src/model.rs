//! A validated, ready-to-run model: bridge, vehicle, motion, solver settings, probes.

use crate::bridge::Bridge;
use crate::error::VbiError;
use crate::motion::{Hold, Motion, RunLength};
use crate::road::WheelSchedule;
use crate::traffic::Traffic;
use crate::vehicle::VehicleModel;

/// Newmark-β settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolverSettings {
    /// Time step, s (default 0.005).
    pub time_step: f64,
    /// Newmark β (default 1/4, average acceleration).
    pub beta: f64,
    /// Newmark γ (default 1/2).
    pub gamma: f64,
    /// How each step is applied (default [`StepKernel::Auto`]).
    pub kernel: StepKernel,
}

impl Default for SolverSettings {
    fn default() -> Self {
        Self { time_step: 0.005, beta: 0.25, gamma: 0.5, kernel: StepKernel::Auto }
    }
}

/// How a plan applies one Newmark step to a sample (docs/solver.md, "Step kernels").
/// Both give the same numbers to round-off.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum StepKernel {
    /// The cheaper of the two for the model, by their operation counts per
    /// sample-step ([`crate::solve::StepPlan::kernel_costs`]).
    #[default]
    Auto,
    /// One dense affine map per step, `dofs × (3·dofs + 2·wheels)`: the fastest for a
    /// few modes.
    Dense,
    /// The modal structure: diagonal bridge, constant vehicle block, one low-rank
    /// coupling term per wheel on the deck (Woodbury). Cost and memory per step grow
    /// with modes × wheels on the deck instead of dofs².
    Modal,
}

impl StepKernel {
    /// The scenario's spelling: `"auto"`, `"dense"` or `"modal"`.
    pub fn name(self) -> &'static str {
        match self {
            StepKernel::Auto => "auto",
            StepKernel::Dense => "dense",
            StepKernel::Modal => "modal",
        }
    }
}

/// What speeding up and braking do to the loads besides moving the wheels (model notes
/// §5a, docs/vehicle.md). `Default` switches everything off: today's model, bit for bit.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LongitudinalForces {
    /// Load transfer: each mass's inertial force −m_i·s̈ at its height, reacted by the
    /// tyres at road level, as a generalized force on the vehicle
    /// ([`VehicleModel::load_transfer_force`]). Scenario default: on for the truck and
    /// the half car, off for the other models.
    pub load_transfer: bool,
    /// The paper's terms m_i·s̈·y′(x_i) on the vehicle equations (its Eqs. 1–5), with
    /// y′ the deck slope under mass i (default off). They make the coupled stiffness
    /// non-symmetric; every solver path factors it with LU.
    pub slope_inertia: bool,
    /// Distance from the deck's neutral axis to the running surface, m (default 0: no
    /// couple). The tyres' longitudinal forces, applied at the surface, then load the
    /// beam with a concentrated moment F_x·e each (the beam has no axial DOF, so their
    /// axial part is dropped).
    pub surface_offset: f64,
    /// Share of the longitudinal tyre force taken by the front axle, 0–1 (`None`, the
    /// default: every axle in proportion to its static load). The rest is split over
    /// the other axles in proportion to their static loads.
    pub brake_front_share: Option<f64>,
}

/// How a tyre meets the road (docs/contact.md).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ContactModel {
    /// The tyre always touches and can pull the deck up (today's model; a negative
    /// contact force is reported as lift-off).
    #[default]
    Linear,
    /// The tyre is a unilateral spring: P = max(0, G + kt(h − z) + ct(ḣ − ż)); a wheel
    /// whose force would go negative flies until it touches again.
    Unilateral,
}

impl ContactModel {
    /// Scenario name.
    pub fn name(self) -> &'static str {
        match self {
            ContactModel::Linear => "linear",
            ContactModel::Unilateral => "unilateral",
        }
    }
}

/// The vehicle's state when the run starts (model notes §5b).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum EntryState {
    /// At rest in static equilibrium on the road under its wheels (the default).
    #[default]
    Equilibrium,
    /// Drawn from the stationary random response of the vehicle driving at the initial
    /// speed on the rigid rough road, jointly with the road (docs/vehicle.md §4).
    Stationary,
}

impl EntryState {
    /// Scenario name.
    pub fn name(self) -> &'static str {
        match self {
            EntryState::Equilibrium => "equilibrium",
            EntryState::Stationary => "stationary",
        }
    }
}

/// Everything the solver needs, already validated.
#[derive(Debug, Clone)]
pub struct Model {
    /// The bridge with its modal basis.
    pub bridge: Bridge,
    /// The vehicle.
    pub vehicle: VehicleModel,
    /// The speed law.
    pub motion: Motion,
    /// End-of-run rules.
    pub run_length: RunLength,
    /// Time integration.
    pub solver: SolverSettings,
    /// Probe positions along the deck, m.
    pub probes: Vec<f64>,
    /// Gravity for static axle loads, m/s² (default 9.81).
    pub gravity: f64,
    /// Load transfer, deck couples and slope terms (default: all off).
    pub longitudinal: LongitudinalForces,
    /// The vehicle's state at t = 0 (default: static equilibrium).
    pub entry: EntryState,
    /// Tyre contact (default: linear, always in contact).
    pub contact: ContactModel,
    /// Several vehicles ([`crate::traffic`]; `None`, the default: one vehicle,
    /// `vehicle` with `motion`). With traffic, `vehicle` is [`Traffic::combined`] and
    /// `motion` vehicle 1's speed law: build such a model with [`Model::with_traffic`].
    /// Each vehicle's load transfer, slope terms and brake split are its own
    /// ([`crate::traffic::TrafficVehicle::longitudinal`]); `longitudinal` then gives the
    /// deck's `surface_offset` only.
    pub traffic: Option<Traffic>,
}

impl Model {
    /// A model with the documented defaults: Newmark average acceleration with a
    /// 0.005 s step, the default end-of-run rules, standard gravity, load transfer on
    /// for vehicles with a pitch DOF (as a scenario's default), no deck couple, no
    /// slope terms, an equilibrium entry and linear contact. `probes` are positions
    /// along the deck, m. The fields are public: change any of them afterwards.
    pub fn new(bridge: Bridge, vehicle: VehicleModel, motion: Motion, probes: Vec<f64>) -> Model {
        let load_transfer = vehicle.pitch_dof.is_some();
        Model {
            bridge,
            vehicle,
            motion,
            run_length: RunLength::default(),
            solver: SolverSettings::default(),
            probes,
            gravity: crate::STANDARD_GRAVITY,
            longitudinal: LongitudinalForces { load_transfer, ..LongitudinalForces::default() },
            entry: EntryState::Equilibrium,
            contact: ContactModel::Linear,
            traffic: None,
        }
    }

    /// A model of several vehicles on `bridge`, with the defaults of [`Model::new`]
    /// (each vehicle keeps its own longitudinal settings). One vehicle that is forward
    /// gives the same model as [`Model::new`] would, but for the traffic record.
    /// Errors: no vehicle, a lane of 0, two vehicles of one name, two directions in
    /// one lane, an invalid speed law.
    pub fn with_traffic(bridge: Bridge, traffic: Traffic, probes: Vec<f64>) -> Result<Model, VbiError> {
        traffic.validate()?;
        let first = &traffic.vehicles[0];
        let mut model = Model::new(bridge, traffic.combined(), first.motion, probes);
        model.longitudinal = LongitudinalForces::default();
        model.traffic = Some(traffic);
        Ok(model)
    }

    /// Number of vehicles (1 without traffic).
    pub fn vehicle_count(&self) -> usize {
        self.traffic.as_ref().map_or(1, |t| t.vehicles.len())
    }

    /// The hold after a stop on the deck ([`RunLength::hold`]): the given
    /// `run_length.hold_after_stop`, or the default rule
    /// ([`crate::motion::default_hold_after_stop`]) from the bridge's first angular
    /// frequency and the vehicle's modes on a rigid road (with traffic, of every
    /// vehicle: the combined vehicle's slowest mode).
    pub fn hold_after_stop(&self) -> Result<Hold, VbiError> {
        let bridge_omega = self.bridge.angular_frequencies().first().copied().unwrap_or(f64::NAN);
        match self.run_length.hold_after_stop {
            Some(_) => self.run_length.hold(bridge_omega, &[]),
            None => self.run_length.hold(bridge_omega, &self.vehicle.natural_frequencies_on_rigid_road()),
        }
    }

    /// Whether the run ends by the hold after a stop (a vehicle comes to rest with its
    /// last axle on the deck or before it; [`crate::motion::stops_on_deck`]), rather than
    /// when the vehicles have left or at `duration`.
    pub fn ends_after_stop(&self) -> bool {
        if self.run_length.duration.is_some() {
            return false;
        }
        let length = self.bridge.length();
        match &self.traffic {
            Some(traffic) => {
                traffic.vehicles.iter().any(|v| crate::motion::stops_on_deck(&v.motion, length, v.vehicle.wheelbase()))
            }
            None => crate::motion::stops_on_deck(&self.motion, length, self.vehicle.wheelbase()),
        }
    }

    /// Wheels of every vehicle of the model (one vehicle, or every vehicle of its traffic).
    pub fn wheel_count(&self) -> usize {
        match &self.traffic {
            Some(t) => t.vehicles.iter().map(|v| v.vehicle.wheels.len()).sum(),
            None => self.vehicle.wheels.len(),
        }
    }

    /// Total simulated time, s ([`crate::motion::run_duration`] of the motion over this
    /// deck and wheelbase, under the end-of-run rules, with the hold after a stop of
    /// [`Self::hold_after_stop`]).
    pub fn run_duration(&self) -> Result<f64, VbiError> {
        // The default rule is resolved only when a stop on the deck ends the run (it
        // needs the vehicle's modes); otherwise the hold is not used.
        let hold = match self.run_length.hold_after_stop {
            Some(given) => given,
            None if self.ends_after_stop() => self.hold_after_stop()?.seconds,
            None => 0.0,
        };
        if let Some(traffic) = &self.traffic {
            return traffic.run_duration(self.bridge.length(), &self.run_length, hold);
        }
        crate::motion::run_duration(
            &self.motion,
            self.bridge.length(),
            self.vehicle.wheelbase(),
            &self.run_length,
            hold,
        )
    }

    /// Number of time steps of the run ([`crate::motion::step_count`] of
    /// [`Self::run_duration`] at the solver's time step).
    pub fn step_count(&self) -> Result<usize, VbiError> {
        crate::motion::step_count(self.run_duration()?, self.solver.time_step)
    }

    /// The kinematics of every time point of the run: what [`crate::solve::StepPlan`]
    /// and the wheel inputs use.
    pub fn schedule(&self) -> Result<WheelSchedule, VbiError> {
        let steps = self.step_count()?;
        if let Some(traffic) = &self.traffic {
            let schedule = traffic.schedule(self.bridge.length(), self.solver.time_step, steps);
            crate::traffic::check_spacing(traffic, &schedule)?;
            return Ok(schedule);
        }
        let offsets = self.vehicle.wheels.iter().map(|w| w.offset).collect();
        Ok(WheelSchedule::from_motion(&self.motion, offsets, self.solver.time_step, steps))
    }

    /// Smallest and largest x any wheel visits over the run's time points, m
    /// ([`WheelSchedule::path_extent`] of [`Self::schedule`]).
    pub fn wheel_path_extent(&self) -> Result<(f64, f64), VbiError> {
        Ok(self.schedule()?.path_extent())
    }

    /// A hash of everything a [`crate::solve::StepPlan`] is built from: the bridge's
    /// modes, the vehicle's matrices and wheels, the motion, the end-of-run rules, the
    /// solver settings, gravity, the longitudinal forces and the contact model (not
    /// the probes or the entry state, which the plan does not hold). Bit for bit: two
    /// models with the same fingerprint give the same plan.
    pub fn fingerprint(&self) -> u64 {
        use std::hash::Hasher;
        let mut hasher = std::collections::hash_map::DefaultHasher::new();
        self.bridge.hash_modal(&mut hasher);
        let v = &self.vehicle;
        for matrix in [&v.mass, &v.damping, &v.stiffness] {
            hasher.write_usize(matrix.nrows());
            for x in matrix.iter() {
                hasher.write_u64(x.to_bits());
            }
        }
        for values in [&v.gravity_mass, &v.constant_loads] {
            hasher.write_usize(values.len());
            for x in values {
                hasher.write_u64(x.to_bits());
            }
        }
        // `{:?}` of an f64 is its shortest round-trip form: exact.
        let rest = format!(
            "{:?}{:?}{:?}{:?}{:?}{:?}{:?}{:?}{:?}{}",
            v.wheels,
            v.masses,
            v.pitch_dof,
            self.motion,
            self.run_length,
            self.solver,
            self.gravity.to_bits(),
            self.longitudinal,
            self.contact,
            self.traffic.as_ref().map(|t| format!("{t:?}")).unwrap_or_default()
        );
        hasher.write(rest.as_bytes());
        hasher.finish()
    }
}

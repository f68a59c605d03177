//! Checked construction of bridges, motions and models for Rust users and tests.
//!
//! [`ModelBuilder`] assembles a [`Model`] from a built bridge, a vehicle and a motion,
//! with the documented defaults of [`Model::new`], and refuses what the solver cannot
//! run (a time step that is not positive, a probe off the deck, a motion that is not
//! physical, …) with a typed [`VbiError`] before any step plan is built.
//!
//! ```
//! use vbi::bridge::{Bridge, DampingModel, Support};
//! use vbi::builder::{ModelBuilder, uniform_span};
//! use vbi::motion::Motion;
//! use vbi::vehicle::{VehicleKind, VehicleModel};
//! use vbi::{Road, Simulation};
//!
//! // A 30 m simply supported beam (EI = 9.6e9 N·m², m = 1.5e4 kg/m), 3 modes, 2 % Rayleigh.
//! let spec = uniform_span(30.0, 9.6e9, 1.5e4, Support::default(), 3, 20, DampingModel::Rayleigh { ratio: 0.02 });
//! let bridge = Bridge::build(&spec)?;
//! let vehicle: VehicleModel = VehicleKind::QuarterCar.defaults().build()?;
//! let model = ModelBuilder::new(bridge)
//!     .vehicle(vehicle)
//!     .motion(Motion::constant(0.0, 20.0))
//!     .time_step(0.005)
//!     .probes(vec![15.0])
//!     .build()?;
//! assert_eq!(model.step_count()?, 300); // 30 m at 20 m/s
//!
//! // A probe off the deck is refused.
//! let off_deck = ModelBuilder::new(model.bridge.clone())
//!     .vehicle(model.vehicle.clone())
//!     .motion(Motion::constant(0.0, 20.0))
//!     .probes(vec![31.0])
//!     .build();
//! assert_eq!(off_deck.unwrap_err().to_string(), "bridge: probe 1 at x = 31 m is off the deck [0, 30] m");
//!
//! let report = Simulation::new(model, Road::Smooth)?.run(0)?;
//! assert!(report.probes[0].max_dynamic_deflection > 0.0);
//! # Ok::<(), vbi::VbiError>(())
//! ```

use crate::bridge::{Bridge, BridgeSpec, DampingModel, SectionProperties, SectionVariation, Segment, Support};
use crate::error::{Subsystem, VbiError};
use crate::model::{ContactModel, EntryState, LongitudinalForces, Model, SolverSettings};
use crate::motion::{Motion, RunLength};
use crate::vehicle::VehicleModel;

/// The spec of a one-span beam of uniform section on two equal supports.
///
/// `length` m, `flexural_rigidity` EI in N·m², `mass_per_length` kg/m, `modes` kept,
/// `elements` finite elements on the span. Build it with [`Bridge::build`], which
/// checks every value.
pub fn uniform_span(
    length: f64,
    flexural_rigidity: f64,
    mass_per_length: f64,
    support: Support,
    modes: usize,
    elements: usize,
    damping: DampingModel,
) -> BridgeSpec {
    BridgeSpec {
        spans: vec![length],
        segments: vec![Segment {
            from: 0.0,
            to: length,
            section: SectionVariation::Uniform(SectionProperties { flexural_rigidity, mass_per_length }),
        }],
        supports: vec![support, support],
        elements_per_span: elements,
        modes,
        damping,
    }
}

/// A [`Model`] assembled step by step and checked by [`ModelBuilder::build`].
///
/// Everything not set keeps the defaults of [`Model::new`]: a 0.005 s time step with
/// Newmark average acceleration, the default end-of-run rules, standard gravity, load
/// transfer on for vehicles with a pitch DOF, an equilibrium entry, linear contact and
/// no probes.
#[derive(Debug, Clone)]
pub struct ModelBuilder {
    bridge: Bridge,
    vehicle: Option<VehicleModel>,
    motion: Option<Motion>,
    probes: Vec<f64>,
    solver: SolverSettings,
    run_length: RunLength,
    gravity: f64,
    longitudinal: Option<LongitudinalForces>,
    entry: EntryState,
    contact: ContactModel,
}

impl ModelBuilder {
    /// Start from a built bridge.
    pub fn new(bridge: Bridge) -> Self {
        Self {
            bridge,
            vehicle: None,
            motion: None,
            probes: Vec::new(),
            solver: SolverSettings::default(),
            run_length: RunLength::default(),
            gravity: crate::STANDARD_GRAVITY,
            longitudinal: None,
            entry: EntryState::default(),
            contact: ContactModel::default(),
        }
    }

    /// The vehicle (required).
    pub fn vehicle(mut self, vehicle: VehicleModel) -> Self {
        self.vehicle = Some(vehicle);
        self
    }

    /// The speed law (required).
    pub fn motion(mut self, motion: Motion) -> Self {
        self.motion = Some(motion);
        self
    }

    /// Time step, s (default 0.005; must be finite and > 0).
    pub fn time_step(mut self, dt: f64) -> Self {
        self.solver.time_step = dt;
        self
    }

    /// All Newmark settings (default: average acceleration, dt = 0.005 s).
    pub fn solver(mut self, solver: SolverSettings) -> Self {
        self.solver = solver;
        self
    }

    /// Probe positions along the deck, m (default none; each in [0, deck length]).
    pub fn probes(mut self, probes: Vec<f64>) -> Self {
        self.probes = probes;
        self
    }

    /// End-of-run rules (default [`RunLength::default`]).
    pub fn run_length(mut self, run_length: RunLength) -> Self {
        self.run_length = run_length;
        self
    }

    /// Gravity for the static axle loads, m/s² (default 9.81; finite and > 0).
    pub fn gravity(mut self, gravity: f64) -> Self {
        self.gravity = gravity;
        self
    }

    /// Load transfer, deck couples and slope terms (default: load transfer on for a
    /// vehicle with a pitch DOF, the rest off).
    pub fn longitudinal(mut self, longitudinal: LongitudinalForces) -> Self {
        self.longitudinal = Some(longitudinal);
        self
    }

    /// The vehicle's state at t = 0 (default: static equilibrium).
    pub fn entry(mut self, entry: EntryState) -> Self {
        self.entry = entry;
        self
    }

    /// Tyre contact (default: linear).
    pub fn contact(mut self, contact: ContactModel) -> Self {
        self.contact = contact;
        self
    }

    /// The checked model.
    ///
    /// # Errors
    /// [`VbiError::Vehicle`] / [`VbiError::Motion`] if the vehicle or the motion is
    /// missing; [`VbiError::InvalidParameter`] for a time step, β, γ or gravity that is
    /// not finite and > 0 (γ ≥ 0) or a probe off the deck; the motion's own checks
    /// ([`Motion::validate`]) and the run length's ([`Model::step_count`]: the run must
    /// end, and have 1 to 5e7 steps).
    pub fn build(self) -> Result<Model, VbiError> {
        let vehicle = self.vehicle.ok_or_else(|| VbiError::Vehicle("the model has no vehicle".into()))?;
        let motion = self.motion.ok_or_else(|| VbiError::Motion("the model has no motion".into()))?;
        let positive = |what: &'static str, value: f64| {
            if value.is_finite() && value > 0.0 {
                Ok(())
            } else {
                Err(VbiError::invalid(Subsystem::Motion, what, "finite and > 0", value))
            }
        };
        positive("time step (s)", self.solver.time_step)?;
        positive("Newmark beta", self.solver.beta)?;
        if !(self.solver.gamma.is_finite() && self.solver.gamma >= 0.0) {
            return Err(VbiError::invalid(Subsystem::Motion, "Newmark gamma", "finite and ≥ 0", self.solver.gamma));
        }
        if !(self.gravity.is_finite() && self.gravity > 0.0) {
            return Err(VbiError::invalid(Subsystem::Vehicle, "gravity (m/s²)", "finite and > 0", self.gravity));
        }
        let length = self.bridge.length();
        if let Some((i, &x)) = self.probes.iter().enumerate().find(|(_, x)| !(0.0..=length).contains(*x)) {
            return Err(VbiError::ProbeOffDeck { probe: i + 1, position: x, length });
        }
        motion.validate()?;
        let mut model = Model::new(self.bridge, vehicle, motion, self.probes);
        model.solver = self.solver;
        model.run_length = self.run_length;
        model.gravity = self.gravity;
        if let Some(longitudinal) = self.longitudinal {
            model.longitudinal = longitudinal;
        }
        model.entry = self.entry;
        model.contact = self.contact;
        model.step_count()?;
        Ok(model)
    }
}

//! Vehicle models: moving force, sprung mass, quarter car, half car and the paper's
//! 5-DOF two-axle truck (model notes §3). Every model is reduced to one generic
//! linear form, [`VehicleModel`]: suspension matrices over the vehicle DOFs plus a
//! list of wheels (contact points) with their tyres.
//!
//! DOFs are positive **up**, measured from static equilibrium on a rigid smooth road;
//! rotations are positive nose-up. The contact force of wheel j, positive pushing the
//! deck **down**, is `P_j = G_j + kt_j (h_j − z_j) + ct_j (ḣ_j − ż_j)`, where `h_j` is
//! the road surface height under the wheel and `z_j` the DOF the tyre is attached to.

use nalgebra::DMatrix;

use crate::error::VbiError;

/// One contact point.
#[derive(Debug, Clone, PartialEq)]
pub struct Wheel {
    /// Display name (e.g. "front", "rear").
    pub name: String,
    /// Distance behind the front axle, m (0 for the front axle).
    pub offset: f64,
    /// Tyre (contact spring) stiffness, N/m; 0 for a moving force.
    pub tyre_stiffness: f64,
    /// Tyre (contact) damping, N·s/m (default 0).
    pub tyre_damping: f64,
    /// Vehicle DOF the tyre acts on; `None` for a moving force (no DOF).
    pub dof: Option<usize>,
}

/// A linear vehicle, ready to couple to a bridge.
#[derive(Debug, Clone, PartialEq)]
pub struct VehicleModel {
    /// Model name as in scenarios (e.g. "truck-5dof").
    pub name: String,
    /// Name of each DOF (e.g. "seat", "body_bounce", "body_pitch", "front_axle").
    pub dof_names: Vec<String>,
    /// Mass matrix over the DOFs, kg (kg·m² on rotations).
    pub mass: DMatrix<f64>,
    /// Suspension damping matrix (tyres excluded), N·s/m.
    pub damping: DMatrix<f64>,
    /// Suspension stiffness matrix (tyres excluded), N/m.
    pub stiffness: DMatrix<f64>,
    /// Mass on which gravity acts, per DOF, kg (0 on rotational DOFs).
    pub gravity_mass: Vec<f64>,
    /// Wheels, front first, offsets non-decreasing.
    pub wheels: Vec<Wheel>,
    /// For a moving force: the constant downward load of each wheel, N. Empty otherwise.
    pub constant_loads: Vec<f64>,
}

impl VehicleModel {
    /// Number of vehicle DOFs.
    pub fn dof_count(&self) -> usize {
        self.dof_names.len()
    }

    /// Static downward axle loads G_j (N), one per wheel, from statics on a rigid road
    /// under gravity `gravity` (m/s²; [`crate::STANDARD_GRAVITY`] by default). For a
    /// moving force these are its constant loads.
    pub fn static_axle_loads(&self, gravity: f64) -> Vec<f64> {
        let _ = gravity;
        todo!("vehicle helper")
    }

    /// Total weight, N.
    pub fn total_weight(&self, gravity: f64) -> f64 {
        self.static_axle_loads(gravity).iter().sum()
    }

    /// Distance from the front axle to the last axle, m.
    pub fn wheelbase(&self) -> f64 {
        self.wheels.iter().map(|w| w.offset).fold(0.0, f64::max)
    }
}

/// Which model, with its parameters. `Default` values are the documented ones.
#[derive(Debug, Clone, PartialEq)]
pub enum VehicleSpec {
    /// A constant downward force.
    MovingForce {
        /// Load, N (default 1.0e5).
        load: f64,
    },
    /// One mass on a spring and damper whose foot is the contact point.
    SprungMass {
        /// Mass, kg (default 5750).
        mass: f64,
        /// Spring stiffness, N/m (default 1.595e6).
        stiffness: f64,
        /// Damping, N·s/m (default 0).
        damping: f64,
    },
    /// Quarter car, 2 DOF.
    QuarterCar(QuarterCarParameters),
    /// Half car, 4 DOF (bounce, pitch, front and rear axles).
    HalfCar(HalfCarParameters),
    /// The paper's 5-DOF truck.
    Truck5Dof(TruckParameters),
}

/// Quarter-car parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct QuarterCarParameters {
    /// Sprung mass `ms`, kg.
    pub ms: f64,
    /// Unsprung mass `mu`, kg.
    pub mu: f64,
    /// Suspension stiffness `ks`, N/m.
    pub ks: f64,
    /// Suspension damping `cs`, N·s/m.
    pub cs: f64,
    /// Tyre stiffness `kt`, N/m.
    pub kt: f64,
    /// Tyre damping `ct`, N·s/m.
    pub ct: f64,
}

/// Half-car parameters (names as in the model notes).
#[derive(Debug, Clone, PartialEq)]
pub struct HalfCarParameters {
    /// Body mass, kg.
    pub mb: f64,
    /// Body pitch inertia, kg·m².
    pub j: f64,
    /// Front axle mass, kg.
    pub mf: f64,
    /// Rear axle mass, kg.
    pub mr: f64,
    /// Front axle ahead of the body centroid, m.
    pub l1: f64,
    /// Rear axle behind the body centroid, m.
    pub l2: f64,
    /// Front suspension stiffness, N/m.
    pub kf: f64,
    /// Rear suspension stiffness, N/m.
    pub kr: f64,
    /// Front suspension damping, N·s/m.
    pub cf: f64,
    /// Rear suspension damping, N·s/m.
    pub cr: f64,
    /// Front tyre stiffness, N/m.
    pub ktf: f64,
    /// Rear tyre stiffness, N/m.
    pub ktr: f64,
    /// Front tyre damping, N·s/m.
    pub ctf: f64,
    /// Rear tyre damping, N·s/m.
    pub ctr: f64,
}

/// The paper's 5-DOF truck (model notes §3); `Default` gives the documented values.
#[derive(Debug, Clone, PartialEq)]
pub struct TruckParameters {
    /// Seat mass, kg (850).
    pub mp: f64,
    /// Body mass, kg (21 015).
    pub mb: f64,
    /// Body pitch inertia, kg·m² (6.0e4, not in the paper).
    pub j: f64,
    /// Front axle mass, kg (2500).
    pub mf: f64,
    /// Rear axle mass, kg (2500).
    pub mr: f64,
    /// Front axle ahead of the body centroid, m (1.2).
    pub l1: f64,
    /// Rear axle behind the body centroid, m (3.0).
    pub l2: f64,
    /// Seat ahead of the body centroid, m (1.0, not in the paper).
    pub l3: f64,
    /// Seat stiffness, N/m (230 710).
    pub kp: f64,
    /// Front suspension stiffness, N/m (1 932 600).
    pub kf: f64,
    /// Rear suspension stiffness, N/m (2 029 200).
    pub kr: f64,
    /// Front tyre stiffness, N/m (2.08e6).
    pub ktf: f64,
    /// Rear tyre stiffness, N/m (3.7e6).
    pub ktr: f64,
    /// Seat damping, N·s/m (8.0e3, not in the paper).
    pub cp: f64,
    /// Front suspension damping, N·s/m (1.0e4).
    pub cf: f64,
    /// Rear suspension damping, N·s/m (1.0e4).
    pub cr: f64,
    /// Front tyre damping, N·s/m (0).
    pub ctf: f64,
    /// Rear tyre damping, N·s/m (0).
    pub ctr: f64,
}

impl VehicleSpec {
    /// The model names accepted in scenarios.
    pub const MODEL_NAMES: [&'static str; 5] =
        ["moving-force", "sprung-mass", "quarter-car", "half-car", "truck-5dof"];

    /// The spec of model `name` with its documented defaults; `None` if unknown.
    pub fn with_defaults(name: &str) -> Option<VehicleSpec> {
        let _ = name;
        todo!("vehicle helper")
    }

    /// Scenario name of this model.
    pub fn model_name(&self) -> &'static str {
        todo!()
    }

    /// Names of the parameters this model accepts as overrides.
    pub fn parameter_names(&self) -> &'static [&'static str] {
        todo!()
    }

    /// Override one parameter by its model-notes name (e.g. "kf", "J", "mass").
    /// Returns an error naming the allowed names if `name` is unknown.
    pub fn set_parameter(&mut self, name: &str, value: f64) -> Result<(), VbiError> {
        let _ = (name, value);
        todo!()
    }

    /// Current value of a parameter by name.
    pub fn parameter(&self, name: &str) -> Option<f64> {
        let _ = name;
        todo!()
    }

    /// Check signs and finiteness, then build the generic model.
    pub fn build(&self) -> Result<VehicleModel, VbiError> {
        todo!()
    }
}

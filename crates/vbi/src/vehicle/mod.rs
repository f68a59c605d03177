//! Vehicle models: moving force, sprung mass, quarter car, half car and the paper's
//! 5-DOF two-axle truck (model notes §3). Every model is reduced to one generic
//! linear form, [`VehicleModel`]: suspension matrices over the vehicle DOFs plus a
//! list of wheels (contact points) with their tyres.
//!
//! DOFs are positive **up**, measured from static equilibrium on a rigid smooth road;
//! rotations are positive nose-up. The contact force of wheel j, positive pushing the
//! deck **down**, is `P_j = G_j + kt_j (h_j − z_j) + ct_j (ḣ_j − ż_j)`, where `h_j` is
//! the road surface height under the wheel and `z_j` the DOF the tyre is attached to.
//!
//! | model | DOFs (in order) | wheels (offset, DOF) |
//! |---|---|---|
//! | `moving-force` | none (0×0 matrices) | `force` (0, none), tyre 0, `constant_loads = [load]` |
//! | `sprung-mass` | `mass` (1×1 zero suspension matrices: the spring is the tyre) | `wheel` (0, 0) |
//! | `quarter-car` | `sprung`, `unsprung` | `wheel` (0, 1) |
//! | `half-car` | `body_bounce`, `body_pitch`, `front_axle`, `rear_axle` | `front` (0, 2), `rear` (l1 + l2, 3) |
//! | `truck-5dof` | `seat`, `body_bounce`, `body_pitch`, `front_axle`, `rear_axle` | `front` (0, 3), `rear` (l1 + l2, 4) |
//!
//! The suspension matrices follow from the potential energy of model notes §3, e.g. for
//! the truck `V = ½kp(x1 − x2 − l3·x3)² + ½kf(x2 + l1·x3 − x4)² + ½kr(x2 − l2·x3 − x5)²`
//! (dampers alike); the tyres are **not** in them but on the [`Wheel`]s.

use nalgebra::{DMatrix, DVector, SymmetricEigen};

mod spec;

pub use spec::{ParameterInfo, ParameterKind, VehicleKind};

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

/// Where one translational mass of a vehicle sits, for the longitudinal effects of
/// speeding up and braking (load transfer, model notes §5a, and the paper's slope terms).
#[derive(Debug, Clone, PartialEq)]
pub struct MassPoint {
    /// The vertical DOF the mass moves with.
    pub dof: usize,
    /// Mass, kg.
    pub mass: f64,
    /// Distance of its centre behind the front axle, m (negative: ahead of it).
    pub offset: f64,
    /// Height of its centre above the road surface, m.
    pub height: f64,
    /// The parameter that sets the height ("hp", "hb", "hf", "hr", "hs", "hu"), or ""
    /// when it has none (the sprung mass, whose height plays no part).
    pub height_name: &'static str,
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
    /// Every translational mass with its position and height (empty for a moving force).
    pub masses: Vec<MassPoint>,
    /// The body pitch DOF (positive nose-up), if the model has one.
    pub pitch_dof: Option<usize>,
}

impl VehicleModel {
    /// Number of vehicle DOFs.
    pub fn dof_count(&self) -> usize {
        self.dof_names.len()
    }

    /// Static downward axle loads G_j (N), one per wheel, from statics on a rigid road
    /// under gravity `gravity` (m/s²; [`crate::STANDARD_GRAVITY`] by default). For a
    /// moving force these are its constant loads.
    ///
    /// The full vehicle is solved at once: `(K + K_t) x = −g·m_g`, where `K_t` holds the
    /// tyres as springs to rigid ground and `m_g` is [`VehicleModel::gravity_mass`]; the
    /// load of wheel j is its tyre's compression force `−kt_j·x_{dof_j}` (plus its
    /// constant load, if any). If the matrices are inconsistent (wrong shapes, or
    /// `K + K_t` not positive definite, which [`VehicleSpec::build`] never produces)
    /// every load is NaN.
    pub fn static_axle_loads(&self, gravity: f64) -> Vec<f64> {
        let constant = |j: usize| self.constant_loads.get(j).copied().unwrap_or(0.0);
        if self.dof_count() == 0 {
            return (0..self.wheels.len()).map(constant).collect();
        }
        let nan = || vec![f64::NAN; self.wheels.len()];
        let Some((_, rigid_road_stiffness)) = self.rigid_road_matrices() else {
            return nan();
        };
        let Some(cholesky) = rigid_road_stiffness.cholesky() else {
            return nan();
        };
        let n = self.dof_count();
        let gravity_load = DVector::from_fn(n, |i, _| -gravity * self.gravity_mass.get(i).copied().unwrap_or(0.0));
        let displacement = cholesky.solve(&gravity_load);
        self.wheels
            .iter()
            .enumerate()
            .map(|(j, wheel)| {
                let tyre = match wheel.dof {
                    Some(dof) if dof < n => -wheel.tyre_stiffness * displacement[dof],
                    _ => 0.0,
                };
                constant(j) + tyre
            })
            .collect()
    }

    /// Generalized force on each DOF per unit longitudinal acceleration s̈ of the
    /// vehicle (N per m/s² on translations, N·m per m/s² = kg·m on the pitch DOF): the
    /// load transfer of model notes §5a.
    ///
    /// Each mass m_i feels the inertial force −m_i·s̈ at its height h_i; the tyres react
    /// the sum, M·s̈, at road level. The transmission model: the vehicle is rigid in the
    /// longitudinal direction (the axles are held by rigid longitudinal links, and the
    /// brake and drive torques react into the body). Then, by virtual work, the only
    /// generalized force is a pitch moment. A horizontal force F at height h does the
    /// virtual work −F·(h − h_b)·δθ on a pitch δθ about the body centroid (height h_b),
    /// so the inertial forces give s̈·Σ m_i (h_i − h_b) and the tyres' M·s̈ at road level
    /// gives M·s̈·h_b: `Q_θ = s̈·Σ_i m_i·h_i`, nose-up positive. Braking (s̈ < 0) pitches
    /// the nose down, and in steady state the front tyre carries `−s̈·Σ m_i h_i/(l1 + l2)`
    /// more and the rear as much less. Vehicles without a pitch DOF (moving force,
    /// sprung mass, quarter car) get zeros. See docs/vehicle.md.
    pub fn load_transfer_force(&self) -> Vec<f64> {
        let mut force = vec![0.0; self.dof_count()];
        if let Some(pitch) = self.pitch_dof.filter(|&d| d < force.len()) {
            force[pitch] = self.masses.iter().map(|m| m.mass * m.height).sum();
        }
        force
    }

    /// Steady-state change of each wheel's contact force under a constant longitudinal
    /// acceleration `acceleration` (m/s²) on a rigid road, N (positive: more load),
    /// from moment balance about the road for a rigid two-axle vehicle:
    /// front `−s̈·Σ m_i h_i/L`, rear `+s̈·Σ m_i h_i/L` (L the wheelbase). `None` unless load
    /// transfer applies (a pitch DOF and exactly two wheels at different offsets).
    pub fn steady_load_transfer(&self, acceleration: f64) -> Option<Vec<f64>> {
        let pitch = self.pitch_dof?;
        let moment = self.load_transfer_force().get(pitch).copied()?;
        let base = self.wheelbase();
        if self.wheels.len() != 2 || !(base > 0.0) {
            return None;
        }
        let front = -acceleration * moment / base;
        Some(vec![front, -front])
    }

    /// Total mass, kg: the sum of the masses, or for a moving force its load over
    /// `gravity` (m/s²).
    pub fn total_mass(&self, gravity: f64) -> f64 {
        if self.masses.is_empty() {
            self.constant_loads.iter().sum::<f64>() / gravity
        } else {
            self.masses.iter().map(|m| m.mass).sum()
        }
    }

    /// Total weight, N.
    pub fn total_weight(&self, gravity: f64) -> f64 {
        self.static_axle_loads(gravity).iter().sum()
    }

    /// Distance from the front axle to the last axle, m.
    pub fn wheelbase(&self) -> f64 {
        self.wheels.iter().map(|w| w.offset).fold(0.0, f64::max)
    }

    /// Stiffness of the tyres as springs from their DOFs to rigid ground, N/m
    /// (`dof_count` × `dof_count`; wheels without a DOF contribute nothing).
    pub fn tyre_stiffness_matrix(&self) -> DMatrix<f64> {
        self.tyre_matrix(|wheel| wheel.tyre_stiffness)
    }

    /// Damping of the tyres as dampers from their DOFs to rigid ground, N·s/m.
    pub fn tyre_damping_matrix(&self) -> DMatrix<f64> {
        self.tyre_matrix(|wheel| wheel.tyre_damping)
    }

    /// Undamped natural frequencies of the vehicle standing on a rigid road (tyres as
    /// springs to ground), rad/s, ascending. Empty for a moving force, and empty if the
    /// matrices are inconsistent (wrong shapes, mass not positive definite). Useful to
    /// check that the time step resolves the vehicle (e.g. `ω_max·dt` well below 1).
    pub fn natural_frequencies_on_rigid_road(&self) -> Vec<f64> {
        let n = self.dof_count();
        if n == 0 {
            return Vec::new();
        }
        let Some((mass, stiffness)) = self.rigid_road_matrices() else {
            return Vec::new();
        };
        let Some(cholesky) = mass.cholesky() else {
            return Vec::new();
        };
        // Standard form: A = L⁻¹ K L⁻ᵀ with M = L Lᵀ; same eigenvalues ω².
        let lower = cholesky.l();
        let Some(left) = lower.solve_lower_triangular(&stiffness) else {
            return Vec::new();
        };
        let Some(reduced) = lower.solve_lower_triangular(&left.transpose()) else {
            return Vec::new();
        };
        let symmetric = (&reduced + reduced.transpose()) * 0.5;
        let mut frequencies: Vec<f64> =
            SymmetricEigen::new(symmetric).eigenvalues.iter().map(|&lambda| lambda.max(0.0).sqrt()).collect();
        frequencies.sort_by(f64::total_cmp);
        frequencies
    }

    /// Mass matrix and suspension + tyre stiffness, if all shapes agree with the DOFs.
    fn rigid_road_matrices(&self) -> Option<(DMatrix<f64>, DMatrix<f64>)> {
        let n = self.dof_count();
        let square = (n, n);
        if self.mass.shape() != square || self.stiffness.shape() != square {
            return None;
        }
        Some((self.mass.clone(), &self.stiffness + self.tyre_stiffness_matrix()))
    }

    fn tyre_matrix(&self, coefficient: impl Fn(&Wheel) -> f64) -> DMatrix<f64> {
        let n = self.dof_count();
        let mut matrix = DMatrix::zeros(n, n);
        for wheel in &self.wheels {
            if let Some(dof) = wheel.dof.filter(|&dof| dof < n) {
                matrix[(dof, dof)] += coefficient(wheel);
            }
        }
        matrix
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

/// Quarter-car parameters. `Default` gives truck-like values (not from the paper):
/// roughly one axle's share of the paper's truck, with a body bounce of about 2 Hz
/// and a wheel hop of about 15 Hz on a rigid road.
#[derive(Debug, Clone, PartialEq)]
pub struct QuarterCarParameters {
    /// Sprung mass `ms`, kg (default 4500).
    pub ms: f64,
    /// Unsprung mass `mu`, kg (default 500).
    pub mu: f64,
    /// Suspension stiffness `ks`, N/m (default 1.0e6).
    pub ks: f64,
    /// Suspension damping `cs`, N·s/m (default 1.0e4).
    pub cs: f64,
    /// Tyre stiffness `kt`, N/m (default 3.5e6).
    pub kt: f64,
    /// Tyre damping `ct`, N·s/m (default 0).
    pub ct: f64,
    /// Height of the sprung mass's centre above the road `hs`, m (default 1.0; an
    /// assumption, not from a source). A quarter car has no pitch, so no load transfer.
    pub hs: f64,
    /// Height of the unsprung mass's centre above the road `hu`, m (default 0.5; an
    /// assumption).
    pub hu: f64,
}

/// Half-car parameters (names as in the model notes). `Default` is the paper's truck
/// without its seat DOF ([`HalfCarParameters::from_truck`] of the default truck): the
/// seat mass is lumped into the body at its centroid, everything else is the truck's.
#[derive(Debug, Clone, PartialEq)]
pub struct HalfCarParameters {
    /// Body mass `mb`, kg (default 21 865 = truck mb + mp).
    pub mb: f64,
    /// Body pitch inertia `J`, kg·m² (default 6.0e4).
    pub j: f64,
    /// Front axle mass `mf`, kg (default 2500).
    pub mf: f64,
    /// Rear axle mass `mr`, kg (default 2500).
    pub mr: f64,
    /// Front axle ahead of the body centroid `l1`, m (default 1.2).
    pub l1: f64,
    /// Rear axle behind the body centroid `l2`, m (default 3.0).
    pub l2: f64,
    /// Front suspension stiffness `kf`, N/m (default 1 932 600).
    pub kf: f64,
    /// Rear suspension stiffness `kr`, N/m (default 2 029 200).
    pub kr: f64,
    /// Front suspension damping `cf`, N·s/m (default 1.0e4).
    pub cf: f64,
    /// Rear suspension damping `cr`, N·s/m (default 1.0e4).
    pub cr: f64,
    /// Front tyre stiffness `ktf`, N/m (default 2.08e6).
    pub ktf: f64,
    /// Rear tyre stiffness `ktr`, N/m (default 3.7e6).
    pub ktr: f64,
    /// Front tyre damping `ctf`, N·s/m (default 0).
    pub ctf: f64,
    /// Rear tyre damping `ctr`, N·s/m (default 0).
    pub ctr: f64,
    /// Height of the body's centre of mass above the road `hb`, m (default 1.512: the
    /// truck's body and seat together; an assumption, model notes §5a).
    pub hb: f64,
    /// Height of the front axle above the road `hf`, m (default 0.5; an assumption).
    pub hf: f64,
    /// Height of the rear axle above the road `hr`, m (default 0.5; an assumption).
    pub hr: f64,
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
    /// Height of the seat's centre above the road, m (1.8, not in the paper: an
    /// assumption, model notes §5a).
    pub hp: f64,
    /// Height of the body's centre of mass above the road, m (1.5, an assumption).
    pub hb: f64,
    /// Height of the front axle above the road, m (0.5, an assumption).
    pub hf: f64,
    /// Height of the rear axle above the road, m (0.5, an assumption).
    pub hr: f64,
}

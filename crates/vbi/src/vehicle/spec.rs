//! Defaults, named parameters, validation and assembly of the vehicle specs.

use nalgebra::{DMatrix, DVector};

use super::{HalfCarParameters, MassPoint, QuarterCarParameters, TruckParameters, VehicleModel, VehicleSpec, Wheel};
use crate::error::VbiError;

const MOVING_FORCE_NAMES: [&str; 1] = ["load"];
const SPRUNG_MASS_NAMES: [&str; 3] = ["mass", "stiffness", "damping"];
const QUARTER_CAR_NAMES: [&str; 8] = ["ms", "mu", "ks", "cs", "kt", "ct", "hs", "hu"];
const HALF_CAR_NAMES: [&str; 17] =
    ["mb", "J", "mf", "mr", "l1", "l2", "kf", "kr", "cf", "cr", "ktf", "ktr", "ctf", "ctr", "hb", "hf", "hr"];
const TRUCK_NAMES: [&str; 22] = [
    "mp", "mb", "J", "mf", "mr", "l1", "l2", "l3", "kp", "kf", "kr", "ktf", "ktr", "cp", "cf", "cr", "ctf", "ctr",
    "hp", "hb", "hf", "hr",
];

/// What a parameter's value must satisfy.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Rule {
    /// Masses, inertias, stiffnesses, lengths: finite and > 0.
    Positive,
    /// Dampings: finite and ≥ 0.
    NonNegative,
    /// A load: finite, any sign.
    Finite,
}

/// Rule and unit of a parameter, from its name (shared by every model).
fn rule_and_unit(name: &str) -> (Rule, &'static str) {
    match name {
        "load" => (Rule::Finite, "N"),
        "mass" | "ms" | "mu" | "mp" | "mb" | "mf" | "mr" => (Rule::Positive, "kg"),
        "J" => (Rule::Positive, "kg·m²"),
        "l1" | "l2" | "l3" | "hp" | "hb" | "hf" | "hr" | "hs" | "hu" => (Rule::Positive, "m"),
        "stiffness" | "ks" | "kt" | "kp" | "kf" | "kr" | "ktf" | "ktr" => (Rule::Positive, "N/m"),
        _ => (Rule::NonNegative, "N·s/m"),
    }
}

impl Default for TruckParameters {
    fn default() -> Self {
        Self {
            mp: 850.0,
            mb: 21_015.0,
            j: 6.0e4,
            mf: 2500.0,
            mr: 2500.0,
            l1: 1.2,
            l2: 3.0,
            l3: 1.0,
            kp: 230_710.0,
            kf: 1_932_600.0,
            kr: 2_029_200.0,
            ktf: 2.08e6,
            ktr: 3.7e6,
            cp: 8.0e3,
            cf: 1.0e4,
            cr: 1.0e4,
            ctf: 0.0,
            ctr: 0.0,
            hp: 1.8,
            hb: 1.5,
            hf: 0.5,
            hr: 0.5,
        }
    }
}

impl Default for QuarterCarParameters {
    fn default() -> Self {
        Self { ms: 4500.0, mu: 500.0, ks: 1.0e6, cs: 1.0e4, kt: 3.5e6, ct: 0.0, hs: 1.0, hu: 0.5 }
    }
}

impl HalfCarParameters {
    /// The half car of a truck: its seat mass `mp` is lumped into the body (at the body
    /// centroid, so the seat's lever arm `l3` and its spring and damper are dropped; the
    /// body's height becomes the mass-weighted height of body and seat, so that
    /// Σ m·h, and with it the load transfer, is the truck's); every other parameter is
    /// copied.
    pub fn from_truck(truck: &TruckParameters) -> Self {
        Self {
            mb: truck.mb + truck.mp,
            j: truck.j,
            mf: truck.mf,
            mr: truck.mr,
            l1: truck.l1,
            l2: truck.l2,
            kf: truck.kf,
            kr: truck.kr,
            cf: truck.cf,
            cr: truck.cr,
            ktf: truck.ktf,
            ktr: truck.ktr,
            ctf: truck.ctf,
            ctr: truck.ctr,
            hb: (truck.mb * truck.hb + truck.mp * truck.hp) / (truck.mb + truck.mp),
            hf: truck.hf,
            hr: truck.hr,
        }
    }
}

impl Default for HalfCarParameters {
    fn default() -> Self {
        Self::from_truck(&TruckParameters::default())
    }
}

impl VehicleSpec {
    /// The model names accepted in scenarios.
    pub const MODEL_NAMES: [&'static str; 5] = ["moving-force", "sprung-mass", "quarter-car", "half-car", "truck-5dof"];

    /// The spec of model `name` with its documented defaults; `None` if unknown.
    ///
    /// Defaults: moving force `load` = 1.0e5 N; sprung mass `mass` = 5750 kg,
    /// `stiffness` = 1.595e6 N/m, `damping` = 0 (the VBI-2D / Yang & Yau vehicle);
    /// quarter car [`QuarterCarParameters::default`]; half car
    /// [`HalfCarParameters::default`]; truck [`TruckParameters::default`].
    pub fn with_defaults(name: &str) -> Option<VehicleSpec> {
        match name {
            "moving-force" => Some(VehicleSpec::MovingForce { load: 1.0e5 }),
            "sprung-mass" => Some(VehicleSpec::SprungMass { mass: 5750.0, stiffness: 1.595e6, damping: 0.0 }),
            "quarter-car" => Some(VehicleSpec::QuarterCar(QuarterCarParameters::default())),
            "half-car" => Some(VehicleSpec::HalfCar(HalfCarParameters::default())),
            "truck-5dof" => Some(VehicleSpec::Truck5Dof(TruckParameters::default())),
            _ => None,
        }
    }

    /// Scenario name of this model.
    pub fn model_name(&self) -> &'static str {
        match self {
            VehicleSpec::MovingForce { .. } => "moving-force",
            VehicleSpec::SprungMass { .. } => "sprung-mass",
            VehicleSpec::QuarterCar(_) => "quarter-car",
            VehicleSpec::HalfCar(_) => "half-car",
            VehicleSpec::Truck5Dof(_) => "truck-5dof",
        }
    }

    /// Names of the parameters this model accepts as overrides.
    pub fn parameter_names(&self) -> &'static [&'static str] {
        match self {
            VehicleSpec::MovingForce { .. } => &MOVING_FORCE_NAMES,
            VehicleSpec::SprungMass { .. } => &SPRUNG_MASS_NAMES,
            VehicleSpec::QuarterCar(_) => &QUARTER_CAR_NAMES,
            VehicleSpec::HalfCar(_) => &HALF_CAR_NAMES,
            VehicleSpec::Truck5Dof(_) => &TRUCK_NAMES,
        }
    }

    /// Override one parameter by its model-notes name (e.g. "kf", "J", "mass").
    /// Returns an error naming the allowed names if `name` is unknown. Names are
    /// case-sensitive. The value is checked by [`VehicleSpec::build`], not here.
    pub fn set_parameter(&mut self, name: &str, value: f64) -> Result<(), VbiError> {
        let model = self.model_name();
        let allowed = self.parameter_names();
        match self.parameter_mut(name) {
            Some(slot) => {
                *slot = value;
                Ok(())
            }
            None => {
                Err(VbiError::Vehicle(format!("{model}: unknown parameter `{name}`; allowed: {}", allowed.join(", "))))
            }
        }
    }

    /// Current value of a parameter by name.
    pub fn parameter(&self, name: &str) -> Option<f64> {
        self.clone().parameter_mut(name).map(|slot| *slot)
    }

    /// Check signs and finiteness, then build the generic model.
    ///
    /// Masses, inertia, stiffnesses and lengths must be finite and > 0, dampings finite
    /// and ≥ 0, a moving force's load finite. The error names the first offending
    /// parameter and its value.
    pub fn build(&self) -> Result<VehicleModel, VbiError> {
        self.validate()?;
        Ok(match self {
            VehicleSpec::MovingForce { load } => moving_force(*load),
            VehicleSpec::SprungMass { mass, stiffness, damping } => sprung_mass(*mass, *stiffness, *damping),
            VehicleSpec::QuarterCar(p) => quarter_car(p),
            VehicleSpec::HalfCar(p) => half_car(p),
            VehicleSpec::Truck5Dof(p) => truck(p),
        })
    }

    fn validate(&self) -> Result<(), VbiError> {
        let model = self.model_name();
        for &name in self.parameter_names() {
            let Some(value) = self.parameter(name) else {
                continue;
            };
            let (rule, unit) = rule_and_unit(name);
            let requirement = match rule {
                Rule::Positive if !(value.is_finite() && value > 0.0) => "positive and finite",
                Rule::NonNegative if !(value.is_finite() && value >= 0.0) => "non-negative and finite",
                Rule::Finite if !value.is_finite() => "finite",
                _ => continue,
            };
            return Err(VbiError::Vehicle(format!(
                "{model}: parameter `{name}` must be {requirement} ({unit}), got {value}"
            )));
        }
        Ok(())
    }

    fn parameter_mut(&mut self, name: &str) -> Option<&mut f64> {
        let slot = match self {
            VehicleSpec::MovingForce { load } => match name {
                "load" => load,
                _ => return None,
            },
            VehicleSpec::SprungMass { mass, stiffness, damping } => match name {
                "mass" => mass,
                "stiffness" => stiffness,
                "damping" => damping,
                _ => return None,
            },
            VehicleSpec::QuarterCar(p) => match name {
                "ms" => &mut p.ms,
                "mu" => &mut p.mu,
                "ks" => &mut p.ks,
                "cs" => &mut p.cs,
                "kt" => &mut p.kt,
                "ct" => &mut p.ct,
                "hs" => &mut p.hs,
                "hu" => &mut p.hu,
                _ => return None,
            },
            VehicleSpec::HalfCar(p) => match name {
                "mb" => &mut p.mb,
                "J" => &mut p.j,
                "mf" => &mut p.mf,
                "mr" => &mut p.mr,
                "l1" => &mut p.l1,
                "l2" => &mut p.l2,
                "kf" => &mut p.kf,
                "kr" => &mut p.kr,
                "cf" => &mut p.cf,
                "cr" => &mut p.cr,
                "ktf" => &mut p.ktf,
                "ktr" => &mut p.ktr,
                "ctf" => &mut p.ctf,
                "ctr" => &mut p.ctr,
                "hb" => &mut p.hb,
                "hf" => &mut p.hf,
                "hr" => &mut p.hr,
                _ => return None,
            },
            VehicleSpec::Truck5Dof(p) => match name {
                "mp" => &mut p.mp,
                "mb" => &mut p.mb,
                "J" => &mut p.j,
                "mf" => &mut p.mf,
                "mr" => &mut p.mr,
                "l1" => &mut p.l1,
                "l2" => &mut p.l2,
                "l3" => &mut p.l3,
                "kp" => &mut p.kp,
                "kf" => &mut p.kf,
                "kr" => &mut p.kr,
                "ktf" => &mut p.ktf,
                "ktr" => &mut p.ktr,
                "cp" => &mut p.cp,
                "cf" => &mut p.cf,
                "cr" => &mut p.cr,
                "ctf" => &mut p.ctf,
                "ctr" => &mut p.ctr,
                "hp" => &mut p.hp,
                "hb" => &mut p.hb,
                "hf" => &mut p.hf,
                "hr" => &mut p.hr,
                _ => return None,
            },
        };
        Some(slot)
    }
}

/// Suspension matrices built from two-node elements. An element with relative
/// displacement `δ = Σ aᵢ xᵢ` stores `½kδ²` and dissipates through `c δ̇`, so it adds
/// `k a aᵀ` to K and `c a aᵀ` to C.
struct Suspension {
    stiffness: DMatrix<f64>,
    damping: DMatrix<f64>,
}

impl Suspension {
    fn new(dof_count: usize) -> Self {
        Self { stiffness: DMatrix::zeros(dof_count, dof_count), damping: DMatrix::zeros(dof_count, dof_count) }
    }

    /// Adds a spring `stiffness` and damper `damping` acting on `δ = Σ aᵢ x_{dofᵢ}`.
    fn element(&mut self, stiffness: f64, damping: f64, deformation: &[(usize, f64)]) {
        for &(row, a_row) in deformation {
            for &(column, a_column) in deformation {
                self.stiffness[(row, column)] += stiffness * a_row * a_column;
                self.damping[(row, column)] += damping * a_row * a_column;
            }
        }
    }
}

fn diagonal(values: &[f64]) -> DMatrix<f64> {
    DMatrix::from_diagonal(&DVector::from_column_slice(values))
}

fn names(list: &[&str]) -> Vec<String> {
    list.iter().map(|name| name.to_string()).collect()
}

fn wheel(name: &str, offset: f64, stiffness: f64, damping: f64, dof: Option<usize>) -> Wheel {
    Wheel { name: name.to_string(), offset, tyre_stiffness: stiffness, tyre_damping: damping, dof }
}

fn moving_force(load: f64) -> VehicleModel {
    VehicleModel {
        name: "moving-force".to_string(),
        dof_names: Vec::new(),
        mass: DMatrix::zeros(0, 0),
        damping: DMatrix::zeros(0, 0),
        stiffness: DMatrix::zeros(0, 0),
        gravity_mass: Vec::new(),
        wheels: vec![wheel("force", 0.0, 0.0, 0.0, None)],
        constant_loads: vec![load],
        masses: Vec::new(),
        pitch_dof: None,
    }
}

/// One DOF; the spring and damper are the "tyre" (their foot is the contact point), so
/// the suspension matrices are 1×1 zeros.
fn sprung_mass(mass: f64, stiffness: f64, damping: f64) -> VehicleModel {
    VehicleModel {
        name: "sprung-mass".to_string(),
        dof_names: names(&["mass"]),
        mass: DMatrix::from_element(1, 1, mass),
        damping: DMatrix::zeros(1, 1),
        stiffness: DMatrix::zeros(1, 1),
        gravity_mass: vec![mass],
        wheels: vec![wheel("wheel", 0.0, stiffness, damping, Some(0))],
        constant_loads: Vec::new(),
        masses: vec![MassPoint { dof: 0, mass, offset: 0.0, height: 0.0, height_name: "" }],
        pitch_dof: None,
    }
}

/// DOFs: sprung mass, unsprung mass; V = ½ks(xs − xu)² (+ tyre on xu).
fn quarter_car(p: &QuarterCarParameters) -> VehicleModel {
    const SPRUNG: usize = 0;
    const UNSPRUNG: usize = 1;
    let mut suspension = Suspension::new(2);
    suspension.element(p.ks, p.cs, &[(SPRUNG, 1.0), (UNSPRUNG, -1.0)]);
    VehicleModel {
        name: "quarter-car".to_string(),
        dof_names: names(&["sprung", "unsprung"]),
        mass: diagonal(&[p.ms, p.mu]),
        damping: suspension.damping,
        stiffness: suspension.stiffness,
        gravity_mass: vec![p.ms, p.mu],
        wheels: vec![wheel("wheel", 0.0, p.kt, p.ct, Some(UNSPRUNG))],
        constant_loads: Vec::new(),
        masses: vec![
            MassPoint { dof: SPRUNG, mass: p.ms, offset: 0.0, height: p.hs, height_name: "hs" },
            MassPoint { dof: UNSPRUNG, mass: p.mu, offset: 0.0, height: p.hu, height_name: "hu" },
        ],
        pitch_dof: None,
    }
}

/// DOFs: body bounce (centroid), body pitch (nose-up), front axle, rear axle;
/// V = ½kf(z + l1θ − uf)² + ½kr(z − l2θ − ur)² (+ tyres on uf, ur).
fn half_car(p: &HalfCarParameters) -> VehicleModel {
    const BOUNCE: usize = 0;
    const PITCH: usize = 1;
    const FRONT: usize = 2;
    const REAR: usize = 3;
    let mut suspension = Suspension::new(4);
    suspension.element(p.kf, p.cf, &[(BOUNCE, 1.0), (PITCH, p.l1), (FRONT, -1.0)]);
    suspension.element(p.kr, p.cr, &[(BOUNCE, 1.0), (PITCH, -p.l2), (REAR, -1.0)]);
    VehicleModel {
        name: "half-car".to_string(),
        dof_names: names(&["body_bounce", "body_pitch", "front_axle", "rear_axle"]),
        mass: diagonal(&[p.mb, p.j, p.mf, p.mr]),
        damping: suspension.damping,
        stiffness: suspension.stiffness,
        gravity_mass: vec![p.mb, 0.0, p.mf, p.mr],
        wheels: vec![
            wheel("front", 0.0, p.ktf, p.ctf, Some(FRONT)),
            wheel("rear", p.l1 + p.l2, p.ktr, p.ctr, Some(REAR)),
        ],
        constant_loads: Vec::new(),
        masses: vec![
            MassPoint { dof: BOUNCE, mass: p.mb, offset: p.l1, height: p.hb, height_name: "hb" },
            MassPoint { dof: FRONT, mass: p.mf, offset: 0.0, height: p.hf, height_name: "hf" },
            MassPoint { dof: REAR, mass: p.mr, offset: p.l1 + p.l2, height: p.hr, height_name: "hr" },
        ],
        pitch_dof: Some(PITCH),
    }
}

/// The paper's truck (model notes §3). DOFs x1 seat, x2 body bounce, x3 body pitch,
/// x4 front axle, x5 rear axle;
/// V = ½kp(x1 − x2 − l3x3)² + ½kf(x2 + l1x3 − x4)² + ½kr(x2 − l2x3 − x5)² (+ tyres).
fn truck(p: &TruckParameters) -> VehicleModel {
    const SEAT: usize = 0;
    const BOUNCE: usize = 1;
    const PITCH: usize = 2;
    const FRONT: usize = 3;
    const REAR: usize = 4;
    let mut suspension = Suspension::new(5);
    suspension.element(p.kp, p.cp, &[(SEAT, 1.0), (BOUNCE, -1.0), (PITCH, -p.l3)]);
    suspension.element(p.kf, p.cf, &[(BOUNCE, 1.0), (PITCH, p.l1), (FRONT, -1.0)]);
    suspension.element(p.kr, p.cr, &[(BOUNCE, 1.0), (PITCH, -p.l2), (REAR, -1.0)]);
    VehicleModel {
        name: "truck-5dof".to_string(),
        dof_names: names(&["seat", "body_bounce", "body_pitch", "front_axle", "rear_axle"]),
        mass: diagonal(&[p.mp, p.mb, p.j, p.mf, p.mr]),
        damping: suspension.damping,
        stiffness: suspension.stiffness,
        gravity_mass: vec![p.mp, p.mb, 0.0, p.mf, p.mr],
        wheels: vec![
            wheel("front", 0.0, p.ktf, p.ctf, Some(FRONT)),
            wheel("rear", p.l1 + p.l2, p.ktr, p.ctr, Some(REAR)),
        ],
        constant_loads: Vec::new(),
        masses: vec![
            MassPoint { dof: SEAT, mass: p.mp, offset: p.l1 - p.l3, height: p.hp, height_name: "hp" },
            MassPoint { dof: BOUNCE, mass: p.mb, offset: p.l1, height: p.hb, height_name: "hb" },
            MassPoint { dof: FRONT, mass: p.mf, offset: 0.0, height: p.hf, height_name: "hf" },
            MassPoint { dof: REAR, mass: p.mr, offset: p.l1 + p.l2, height: p.hr, height_name: "hr" },
        ],
        pitch_dof: Some(PITCH),
    }
}

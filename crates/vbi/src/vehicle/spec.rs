//! Defaults, named parameters, validation and assembly of the vehicle specs.

use nalgebra::{DMatrix, DVector};

use super::{HalfCarParameters, MassPoint, QuarterCarParameters, TruckParameters, VehicleModel, VehicleSpec, Wheel};
use crate::error::VbiError;

/// What a vehicle parameter is: its unit and the rule its value must satisfy.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ParameterKind {
    /// A mass, kg, finite and > 0.
    Mass,
    /// A pitch inertia, kg·m², finite and > 0.
    Inertia,
    /// An axle or seat distance from the body centroid, m, finite and > 0.
    Distance,
    /// A stiffness, N/m, finite and > 0.
    Stiffness,
    /// A damping coefficient, N·s/m, finite and ≥ 0.
    Damping,
    /// A load, N, finite, any sign (a negative load pulls the deck up).
    Force,
    /// The height of a mass's centre above the road, m, finite and > 0.
    Height,
}

impl ParameterKind {
    /// The SI unit.
    pub fn unit(self) -> &'static str {
        match self {
            Self::Mass => "kg",
            Self::Inertia => "kg·m²",
            Self::Distance | Self::Height => "m",
            Self::Stiffness => "N/m",
            Self::Damping => "N·s/m",
            Self::Force => "N",
        }
    }

    /// What `value` fails to be (`"positive and finite"` …), or `None` if it is valid.
    pub fn violated_requirement(self, value: f64) -> Option<&'static str> {
        match self {
            Self::Force => (!value.is_finite()).then_some("finite"),
            Self::Damping => (!(value.is_finite() && value >= 0.0)).then_some("non-negative and finite"),
            _ => (!(value.is_finite() && value > 0.0)).then_some("positive and finite"),
        }
    }
}

/// One row of a vehicle model's parameter table: the model-notes name, its kind (unit
/// and rule), its default, and where it lives in the [`VehicleSpec`].
#[derive(Debug, Clone, Copy)]
pub struct ParameterInfo {
    /// The model-notes name, e.g. `"kf"` or `"J"` (case-sensitive).
    pub name: &'static str,
    /// Unit and rule.
    pub kind: ParameterKind,
    /// The documented default.
    pub default: f64,
    slot: fn(&mut VehicleSpec) -> Option<&mut f64>,
}

impl ParameterInfo {
    /// The SI unit ([`ParameterKind::unit`]).
    pub fn unit(&self) -> &'static str {
        self.kind.unit()
    }

    /// The value of this parameter in `spec`; `None` if `spec` is another model.
    pub fn get(&self, spec: &VehicleSpec) -> Option<f64> {
        (self.slot)(&mut spec.clone()).map(|slot| *slot)
    }

    /// Set this parameter in `spec`; false (and `spec` unchanged) if `spec` is another
    /// model. The value is checked by [`VehicleSpec::build`], not here.
    pub fn set(&self, spec: &mut VehicleSpec, value: f64) -> bool {
        match (self.slot)(spec) {
            Some(slot) => {
                *slot = value;
                true
            }
            None => false,
        }
    }
}

/// One table per model: the defaults (a `const` of the model's type) and the
/// [`ParameterInfo`] rows, both from one list of `field = "name", Kind, default;`.
macro_rules! parameter_table {
    ($table:ident, $defaults:ident: $variant:ident($ty:ident) { $($field:ident = $name:literal, $kind:ident, $default:expr;)* }) => {
        const $defaults: $ty = $ty { $($field: $default),* };
        const $table: &[ParameterInfo] = &[$(ParameterInfo {
            name: $name,
            kind: ParameterKind::$kind,
            default: $default,
            slot: |spec| match spec {
                VehicleSpec::$variant(p) => Some(&mut p.$field),
                _ => None,
            },
        }),*];
    };
    ($table:ident, $defaults:ident: $variant:ident { $($field:ident = $name:literal, $kind:ident, $default:expr;)* }) => {
        const $defaults: VehicleSpec = VehicleSpec::$variant { $($field: $default),* };
        const $table: &[ParameterInfo] = &[$(ParameterInfo {
            name: $name,
            kind: ParameterKind::$kind,
            default: $default,
            slot: |spec| match spec {
                VehicleSpec::$variant { $field, .. } => Some($field),
                _ => None,
            },
        }),*];
    };
}

parameter_table!(MOVING_FORCE, MOVING_FORCE_DEFAULTS: MovingForce {
    load = "load", Force, 1.0e5;
});

// The VBI-2D / Yang & Yau vehicle.
parameter_table!(SPRUNG_MASS, SPRUNG_MASS_DEFAULTS: SprungMass {
    mass = "mass", Mass, 5750.0;
    stiffness = "stiffness", Stiffness, 1.595e6;
    damping = "damping", Damping, 0.0;
});

parameter_table!(QUARTER_CAR, QUARTER_CAR_DEFAULTS: QuarterCar(QuarterCarParameters) {
    ms = "ms", Mass, 4500.0;
    mu = "mu", Mass, 500.0;
    ks = "ks", Stiffness, 1.0e6;
    cs = "cs", Damping, 1.0e4;
    kt = "kt", Stiffness, 3.5e6;
    ct = "ct", Damping, 0.0;
    hs = "hs", Height, 1.0;
    hu = "hu", Height, 0.5;
});

// The truck without its seat: [`HalfCarParameters::from_truck`] of the default truck.
parameter_table!(HALF_CAR, HALF_CAR_DEFAULTS: HalfCar(HalfCarParameters) {
    mb = "mb", Mass, TRUCK_DEFAULTS.mb + TRUCK_DEFAULTS.mp;
    j = "J", Inertia, TRUCK_DEFAULTS.j;
    mf = "mf", Mass, TRUCK_DEFAULTS.mf;
    mr = "mr", Mass, TRUCK_DEFAULTS.mr;
    l1 = "l1", Distance, TRUCK_DEFAULTS.l1;
    l2 = "l2", Distance, TRUCK_DEFAULTS.l2;
    kf = "kf", Stiffness, TRUCK_DEFAULTS.kf;
    kr = "kr", Stiffness, TRUCK_DEFAULTS.kr;
    cf = "cf", Damping, TRUCK_DEFAULTS.cf;
    cr = "cr", Damping, TRUCK_DEFAULTS.cr;
    ktf = "ktf", Stiffness, TRUCK_DEFAULTS.ktf;
    ktr = "ktr", Stiffness, TRUCK_DEFAULTS.ktr;
    ctf = "ctf", Damping, TRUCK_DEFAULTS.ctf;
    ctr = "ctr", Damping, TRUCK_DEFAULTS.ctr;
    hb = "hb", Height,
        (TRUCK_DEFAULTS.mb * TRUCK_DEFAULTS.hb + TRUCK_DEFAULTS.mp * TRUCK_DEFAULTS.hp)
            / (TRUCK_DEFAULTS.mb + TRUCK_DEFAULTS.mp);
    hf = "hf", Height, TRUCK_DEFAULTS.hf;
    hr = "hr", Height, TRUCK_DEFAULTS.hr;
});

// The paper's truck, model notes §3 (J, l3, cp, ctf, ctr and the heights are not
// given by the paper).
parameter_table!(TRUCK, TRUCK_DEFAULTS: Truck5Dof(TruckParameters) {
    mp = "mp", Mass, 850.0;
    mb = "mb", Mass, 21_015.0;
    j = "J", Inertia, 6.0e4;
    mf = "mf", Mass, 2500.0;
    mr = "mr", Mass, 2500.0;
    l1 = "l1", Distance, 1.2;
    l2 = "l2", Distance, 3.0;
    l3 = "l3", Distance, 1.0;
    kp = "kp", Stiffness, 230_710.0;
    kf = "kf", Stiffness, 1_932_600.0;
    kr = "kr", Stiffness, 2_029_200.0;
    ktf = "ktf", Stiffness, 2.08e6;
    ktr = "ktr", Stiffness, 3.7e6;
    cp = "cp", Damping, 8.0e3;
    cf = "cf", Damping, 1.0e4;
    cr = "cr", Damping, 1.0e4;
    ctf = "ctf", Damping, 0.0;
    ctr = "ctr", Damping, 0.0;
    hp = "hp", Height, 1.8;
    hb = "hb", Height, 1.5;
    hf = "hf", Height, 0.5;
    hr = "hr", Height, 0.5;
});

impl Default for TruckParameters {
    fn default() -> Self {
        TRUCK_DEFAULTS
    }
}

impl Default for QuarterCarParameters {
    fn default() -> Self {
        QUARTER_CAR_DEFAULTS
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
    /// [`HalfCarParameters::from_truck`] of the default truck.
    fn default() -> Self {
        HALF_CAR_DEFAULTS
    }
}

/// The vehicle models, without their parameters.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum VehicleKind {
    /// [`VehicleSpec::MovingForce`].
    MovingForce,
    /// [`VehicleSpec::SprungMass`].
    SprungMass,
    /// [`VehicleSpec::QuarterCar`].
    QuarterCar,
    /// [`VehicleSpec::HalfCar`].
    HalfCar,
    /// [`VehicleSpec::Truck5Dof`].
    Truck5Dof,
}

impl VehicleKind {
    /// Every model, simplest first.
    pub const ALL: [VehicleKind; 5] =
        [Self::MovingForce, Self::SprungMass, Self::QuarterCar, Self::HalfCar, Self::Truck5Dof];

    /// The model's name in scenarios and output (`"truck-5dof"` …).
    pub fn name(self) -> &'static str {
        match self {
            Self::MovingForce => "moving-force",
            Self::SprungMass => "sprung-mass",
            Self::QuarterCar => "quarter-car",
            Self::HalfCar => "half-car",
            Self::Truck5Dof => "truck-5dof",
        }
    }

    /// The model's parameter table, in the model notes' order.
    pub fn parameters(self) -> &'static [ParameterInfo] {
        match self {
            Self::MovingForce => MOVING_FORCE,
            Self::SprungMass => SPRUNG_MASS,
            Self::QuarterCar => QUARTER_CAR,
            Self::HalfCar => HALF_CAR,
            Self::Truck5Dof => TRUCK,
        }
    }

    /// The model with its documented defaults (those of [`VehicleKind::parameters`]).
    pub fn defaults(self) -> VehicleSpec {
        match self {
            Self::MovingForce => MOVING_FORCE_DEFAULTS,
            Self::SprungMass => SPRUNG_MASS_DEFAULTS,
            Self::QuarterCar => VehicleSpec::QuarterCar(QUARTER_CAR_DEFAULTS),
            Self::HalfCar => VehicleSpec::HalfCar(HALF_CAR_DEFAULTS),
            Self::Truck5Dof => VehicleSpec::Truck5Dof(TRUCK_DEFAULTS),
        }
    }
}

impl VehicleSpec {
    /// Which model this is.
    pub fn kind(&self) -> VehicleKind {
        match self {
            VehicleSpec::MovingForce { .. } => VehicleKind::MovingForce,
            VehicleSpec::SprungMass { .. } => VehicleKind::SprungMass,
            VehicleSpec::QuarterCar(_) => VehicleKind::QuarterCar,
            VehicleSpec::HalfCar(_) => VehicleKind::HalfCar,
            VehicleSpec::Truck5Dof(_) => VehicleKind::Truck5Dof,
        }
    }

    /// Scenario name of this model ([`VehicleKind::name`]).
    pub fn model_name(&self) -> &'static str {
        self.kind().name()
    }

    /// This model's parameter table ([`VehicleKind::parameters`]).
    pub fn parameters(&self) -> &'static [ParameterInfo] {
        self.kind().parameters()
    }

    /// Names of the parameters this model accepts as overrides, in table order.
    pub fn parameter_names(&self) -> Vec<&'static str> {
        self.parameters().iter().map(|p| p.name).collect()
    }

    /// Override one parameter by its model-notes name (e.g. "kf", "J", "mass"), a
    /// lookup in [`VehicleSpec::parameters`]. Returns an error naming the allowed names
    /// if `name` is unknown. Names are case-sensitive. The value is checked by
    /// [`VehicleSpec::build`], not here.
    pub fn set_parameter(&mut self, name: &str, value: f64) -> Result<(), VbiError> {
        match self.parameters().iter().find(|p| p.name == name) {
            Some(info) => {
                info.set(self, value);
                Ok(())
            }
            None => Err(VbiError::Vehicle(format!(
                "{}: unknown parameter `{name}`; allowed: {}",
                self.model_name(),
                self.parameter_names().join(", ")
            ))),
        }
    }

    /// Current value of a parameter by name.
    pub fn parameter(&self, name: &str) -> Option<f64> {
        self.parameters().iter().find(|p| p.name == name).and_then(|p| p.get(self))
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
        for info in self.parameters() {
            let Some(value) = info.get(self) else {
                continue;
            };
            if let Some(requirement) = info.kind.violated_requirement(value) {
                return Err(VbiError::Vehicle(format!(
                    "{}: parameter `{}` must be {requirement} ({}), got {value}",
                    self.model_name(),
                    info.name,
                    info.unit()
                )));
            }
        }
        Ok(())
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The half car's table defaults are `from_truck` of the truck's, bit for bit.
    #[test]
    fn half_car_defaults_are_the_lumped_truck() {
        assert_eq!(HalfCarParameters::default(), HalfCarParameters::from_truck(&TruckParameters::default()));
    }

    /// Every row reads and writes its own field: setting each parameter to a distinct
    /// value and reading all of them back gives those values.
    #[test]
    fn every_row_has_its_own_slot() {
        for kind in VehicleKind::ALL {
            let mut spec = kind.defaults();
            assert_eq!(spec.kind(), kind);
            for (i, info) in kind.parameters().iter().enumerate() {
                assert_eq!(info.get(&spec), Some(info.default), "{}.{}", kind.name(), info.name);
                assert!(info.set(&mut spec, 1000.0 + i as f64));
            }
            for (i, info) in kind.parameters().iter().enumerate() {
                assert_eq!(info.get(&spec), Some(1000.0 + i as f64), "{}.{}", kind.name(), info.name);
            }
        }
    }
}

//! The vehicle models' parameter names (for validation with suggestions) and a local
//! mirror of their defaults.
//!
//! INTEGRATION: `vbi::vehicle::VehicleSpec::{with_defaults, set_parameter,
//! parameter_names}` are being written concurrently. Once they land, `spec_for` should
//! call `VehicleSpec::with_defaults(model)` and `set_parameter` instead of
//! `mirror_defaults` / `set_mirror_parameter`, and `PARAMETERS` should be checked
//! against `parameter_names()` (a test). The defaults and value rules below copy
//! those of the vehicle library as committed on its branch (truck: model notes §3;
//! half car = the truck with its seat mass lumped into the body; quarter car
//! 4500/500 kg, 1e6 and 3.5e6 N/m, 1e4 N·s/m). `ScenarioSpec::build` already uses the
//! library's `with_defaults` + `set_parameter`, so the numerics always run with the
//! library's defaults.

use vbi::vehicle::{HalfCarParameters, QuarterCarParameters, TruckParameters, VehicleSpec};

/// What a parameter is, for its range check.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum ParameterKind {
    /// kg, > 0.
    Mass,
    /// kg·m², > 0.
    Inertia,
    /// m, > 0 (axle and seat distances from the centroid).
    Distance,
    /// N/m, > 0.
    Stiffness,
    /// N·s/m, ≥ 0.
    Damping,
    /// N, any sign (a negative load pulls the deck up).
    Force,
}

impl ParameterKind {
    pub fn unit(self) -> &'static str {
        match self {
            Self::Mass => "kg",
            Self::Inertia => "kg·m²",
            Self::Distance => "m",
            Self::Stiffness => "N/m",
            Self::Damping => "N·s/m",
            Self::Force => "N",
        }
    }
}

/// Model name → its parameters (model-notes names) with their kinds.
pub(crate) const PARAMETERS: &[(&str, &[(&str, ParameterKind)])] = {
    use ParameterKind::*;
    &[
        ("moving-force", &[("load", Force)]),
        ("sprung-mass", &[("mass", Mass), ("stiffness", Stiffness), ("damping", Damping)]),
        (
            "quarter-car",
            &[("ms", Mass), ("mu", Mass), ("ks", Stiffness), ("cs", Damping), ("kt", Stiffness), ("ct", Damping)],
        ),
        (
            "half-car",
            &[
                ("mb", Mass),
                ("J", Inertia),
                ("mf", Mass),
                ("mr", Mass),
                ("l1", Distance),
                ("l2", Distance),
                ("kf", Stiffness),
                ("kr", Stiffness),
                ("cf", Damping),
                ("cr", Damping),
                ("ktf", Stiffness),
                ("ktr", Stiffness),
                ("ctf", Damping),
                ("ctr", Damping),
            ],
        ),
        (
            "truck-5dof",
            &[
                ("mp", Mass),
                ("mb", Mass),
                ("J", Inertia),
                ("mf", Mass),
                ("mr", Mass),
                ("l1", Distance),
                ("l2", Distance),
                ("l3", Distance),
                ("kp", Stiffness),
                ("kf", Stiffness),
                ("kr", Stiffness),
                ("ktf", Stiffness),
                ("ktr", Stiffness),
                ("cp", Damping),
                ("cf", Damping),
                ("cr", Damping),
                ("ctf", Damping),
                ("ctr", Damping),
            ],
        ),
    ]
};

/// The parameters of `model`; `None` if the model is unknown.
pub(crate) fn parameters_of(model: &str) -> Option<&'static [(&'static str, ParameterKind)]> {
    PARAMETERS.iter().find(|(m, _)| *m == model).map(|(_, p)| *p)
}

/// Scenario name of a spec's model (no call into the numerics).
#[cfg(test)]
pub(crate) fn model_name(spec: &VehicleSpec) -> &'static str {
    match spec {
        VehicleSpec::MovingForce { .. } => "moving-force",
        VehicleSpec::SprungMass { .. } => "sprung-mass",
        VehicleSpec::QuarterCar(_) => "quarter-car",
        VehicleSpec::HalfCar(_) => "half-car",
        VehicleSpec::Truck5Dof(_) => "truck-5dof",
    }
}

fn truck_defaults() -> TruckParameters {
    TruckParameters {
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
    }
}

/// Mirror of `VehicleSpec::with_defaults` (see the module note).
pub(crate) fn mirror_defaults(model: &str) -> Option<VehicleSpec> {
    let t = truck_defaults();
    Some(match model {
        "moving-force" => VehicleSpec::MovingForce { load: 1.0e5 },
        "sprung-mass" => VehicleSpec::SprungMass { mass: 5750.0, stiffness: 1.595e6, damping: 0.0 },
        "quarter-car" => VehicleSpec::QuarterCar(QuarterCarParameters {
            ms: 4500.0,
            mu: 500.0,
            ks: 1.0e6,
            cs: 1.0e4,
            kt: 3.5e6,
            ct: 0.0,
        }),
        "half-car" => VehicleSpec::HalfCar(HalfCarParameters {
            mb: t.mb + t.mp,
            j: t.j,
            mf: t.mf,
            mr: t.mr,
            l1: t.l1,
            l2: t.l2,
            kf: t.kf,
            kr: t.kr,
            cf: t.cf,
            cr: t.cr,
            ktf: t.ktf,
            ktr: t.ktr,
            ctf: t.ctf,
            ctr: t.ctr,
        }),
        "truck-5dof" => VehicleSpec::Truck5Dof(t),
        _ => return None,
    })
}

/// Mirror of `VehicleSpec::set_parameter`; false if the name is not the model's.
pub(crate) fn set_mirror_parameter(spec: &mut VehicleSpec, name: &str, value: f64) -> bool {
    let slot: Option<&mut f64> = match spec {
        VehicleSpec::MovingForce { load } => match name {
            "load" => Some(load),
            _ => None,
        },
        VehicleSpec::SprungMass { mass, stiffness, damping } => match name {
            "mass" => Some(mass),
            "stiffness" => Some(stiffness),
            "damping" => Some(damping),
            _ => None,
        },
        VehicleSpec::QuarterCar(p) => match name {
            "ms" => Some(&mut p.ms),
            "mu" => Some(&mut p.mu),
            "ks" => Some(&mut p.ks),
            "cs" => Some(&mut p.cs),
            "kt" => Some(&mut p.kt),
            "ct" => Some(&mut p.ct),
            _ => None,
        },
        VehicleSpec::HalfCar(p) => match name {
            "mb" => Some(&mut p.mb),
            "J" => Some(&mut p.j),
            "mf" => Some(&mut p.mf),
            "mr" => Some(&mut p.mr),
            "l1" => Some(&mut p.l1),
            "l2" => Some(&mut p.l2),
            "kf" => Some(&mut p.kf),
            "kr" => Some(&mut p.kr),
            "cf" => Some(&mut p.cf),
            "cr" => Some(&mut p.cr),
            "ktf" => Some(&mut p.ktf),
            "ktr" => Some(&mut p.ktr),
            "ctf" => Some(&mut p.ctf),
            "ctr" => Some(&mut p.ctr),
            _ => None,
        },
        VehicleSpec::Truck5Dof(p) => match name {
            "mp" => Some(&mut p.mp),
            "mb" => Some(&mut p.mb),
            "J" => Some(&mut p.j),
            "mf" => Some(&mut p.mf),
            "mr" => Some(&mut p.mr),
            "l1" => Some(&mut p.l1),
            "l2" => Some(&mut p.l2),
            "l3" => Some(&mut p.l3),
            "kp" => Some(&mut p.kp),
            "kf" => Some(&mut p.kf),
            "kr" => Some(&mut p.kr),
            "ktf" => Some(&mut p.ktf),
            "ktr" => Some(&mut p.ktr),
            "cp" => Some(&mut p.cp),
            "cf" => Some(&mut p.cf),
            "cr" => Some(&mut p.cr),
            "ctf" => Some(&mut p.ctf),
            "ctr" => Some(&mut p.ctr),
            _ => None,
        },
    };
    match slot {
        Some(s) => {
            *s = value;
            true
        }
        None => false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every listed parameter of every model can be set on the mirror, and no other.
    #[test]
    fn parameter_table_matches_the_mirror() {
        for (model, params) in PARAMETERS {
            let mut spec = mirror_defaults(model).unwrap();
            assert_eq!(model_name(&spec), *model);
            for (name, _) in *params {
                assert!(set_mirror_parameter(&mut spec, name, 1.0), "{model}.{name}");
            }
            assert!(!set_mirror_parameter(&mut spec, "nonsense", 1.0));
        }
        assert_eq!(PARAMETERS.len(), VehicleSpec::MODEL_NAMES.len());
        for name in VehicleSpec::MODEL_NAMES {
            assert!(parameters_of(name).is_some(), "{name}");
        }
    }
}

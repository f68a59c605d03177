//! The vehicle models' parameter names and kinds, for validation with units, ranges and
//! suggestions. The defaults and the assignment by name are the vehicle library's own
//! (`vbi::vehicle::VehicleSpec::{with_defaults, set_parameter}`); a test checks that this
//! table lists exactly the library's `parameter_names()`.

#[cfg(test)]
use vbi::vehicle::VehicleSpec;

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
    /// m, > 0: height of a mass's centre above the road.
    Height,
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
            Self::Height => "m",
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
            &[
                ("ms", Mass),
                ("mu", Mass),
                ("ks", Stiffness),
                ("cs", Damping),
                ("kt", Stiffness),
                ("ct", Damping),
                ("hs", Height),
                ("hu", Height),
            ],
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
                ("hb", Height),
                ("hf", Height),
                ("hr", Height),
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
                ("hp", Height),
                ("hb", Height),
                ("hf", Height),
                ("hr", Height),
            ],
        ),
    ]
};

/// The parameters of `model`; `None` if the model is unknown.
pub(crate) fn parameters_of(model: &str) -> Option<&'static [(&'static str, ParameterKind)]> {
    PARAMETERS.iter().find(|(m, _)| *m == model).map(|(_, p)| *p)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The table lists exactly the library's parameters of every model, each of which the
    /// library accepts by that name; an unknown name is refused.
    #[test]
    fn parameter_table_matches_the_library() {
        for (model, params) in PARAMETERS {
            let mut spec = VehicleSpec::with_defaults(model).unwrap();
            assert_eq!(spec.model_name(), *model);
            let mut ours: Vec<&str> = params.iter().map(|(n, _)| *n).collect();
            let mut theirs: Vec<&str> = spec.parameter_names().to_vec();
            ours.sort_unstable();
            theirs.sort_unstable();
            assert_eq!(ours, theirs, "{model}");
            for (name, _) in *params {
                assert!(spec.set_parameter(name, 1.0).is_ok(), "{model}.{name}");
            }
            assert!(spec.set_parameter("nonsense", 1.0).is_err());
        }
        assert_eq!(PARAMETERS.len(), VehicleSpec::MODEL_NAMES.len());
        for name in VehicleSpec::MODEL_NAMES {
            assert!(parameters_of(name).is_some(), "{name}");
        }
    }
}

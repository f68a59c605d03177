//! The vehicle models' scenario words (`vehicle.model`). Their parameters, with units,
//! rules and defaults, are the library's one table
//! ([`vbi::vehicle::VehicleKind::parameters`]); the scenario adds the ranges
//! (`validate::vehicle`), and a test checks that docs/scenario.md lists that table.

use vbi::vehicle::VehicleKind;

/// `vehicle.model` words and their models.
pub(crate) const MODELS: [(&str, VehicleKind); 5] = [
    ("moving-force", VehicleKind::MovingForce),
    ("sprung-mass", VehicleKind::SprungMass),
    ("quarter-car", VehicleKind::QuarterCar),
    ("half-car", VehicleKind::HalfCar),
    ("truck-5dof", VehicleKind::Truck5Dof),
];

/// The model of a `vehicle.model` word (exact); `None` if unknown.
pub(crate) fn model_of(name: &str) -> Option<VehicleKind> {
    MODELS.iter().find(|(word, _)| *word == name).map(|(_, kind)| *kind)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every model has its word, which is the name it reports in output.
    #[test]
    fn every_model_has_its_word() {
        assert_eq!(MODELS.len(), VehicleKind::ALL.len());
        for kind in VehicleKind::ALL {
            assert_eq!(model_of(kind.name()), Some(kind));
        }
    }
}

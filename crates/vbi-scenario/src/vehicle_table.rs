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

/// The markdown table of every model's parameters (name, unit, default), as
/// docs/scenario.md shows it between [`DOCS_BEGIN`] and [`DOCS_END`].
#[cfg(test)]
fn docs_table() -> String {
    let mut table = String::from("| model | parameter | unit | default |\n|---|---|---|---|\n");
    for (word, kind) in MODELS {
        for p in kind.parameters() {
            table.push_str(&format!("| `{word}` | `{}` | {} | {} |\n", p.name, p.unit(), docs_number(p.default)));
        }
    }
    table
}

/// A default as the docs print it: as written below 1e6 (up to four decimals, with
/// "≈" if rounded), in e-notation from 1e6.
#[cfg(test)]
fn docs_number(x: f64) -> String {
    if x.abs() >= 1e6 {
        return format!("{x:e}");
    }
    let exact = format!("{x}");
    let rounded = format!("{x:.4}");
    if exact.len() <= rounded.len() { exact } else { format!("≈ {}", rounded.trim_end_matches('0')) }
}

/// The markers around the generated table in docs/scenario.md.
#[cfg(test)]
const DOCS_BEGIN: &str = "<!-- vehicle-parameters: generated from vbi::vehicle::VehicleKind::parameters (test in crates/vbi-scenario/src/vehicle_table.rs; VBI_UPDATE_DOCS=1 rewrites it) -->\n";
#[cfg(test)]
const DOCS_END: &str = "<!-- /vehicle-parameters -->";

#[cfg(test)]
mod tests {
    use super::*;

    /// docs/scenario.md lists exactly the library's parameter table: every model's
    /// names, units and defaults, in order. With `VBI_UPDATE_DOCS=1` the test writes
    /// the table into the file instead.
    #[test]
    fn docs_list_the_parameter_table() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../docs/scenario.md");
        let text = std::fs::read_to_string(path).expect("docs/scenario.md");
        let begin = text.find(DOCS_BEGIN).expect("the begin marker") + DOCS_BEGIN.len();
        let end = begin + text[begin..].find(DOCS_END).expect("the end marker");
        let expected = docs_table();
        if std::env::var_os("VBI_UPDATE_DOCS").is_some() {
            std::fs::write(path, format!("{}{expected}{}", &text[..begin], &text[end..])).expect("write the docs");
            return;
        }
        assert_eq!(text[begin..end], expected, "docs/scenario.md's vehicle parameter table is stale");
    }

    /// Every model has its word, which is the name it reports in output.
    #[test]
    fn every_model_has_its_word() {
        assert_eq!(MODELS.len(), VehicleKind::ALL.len());
        for kind in VehicleKind::ALL {
            assert_eq!(model_of(kind.name()), Some(kind));
        }
    }
}

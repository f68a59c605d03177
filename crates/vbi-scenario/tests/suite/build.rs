//! `ScenarioSpec::build` on the shipped examples: the scenario reaches the numerics
//! intact.
//!
//! INTEGRATION: these tests call the numerics (`Bridge::build`,
//! `VehicleKind::defaults`, …), which were still `todo!()` on this branch when it
//! was written. They are `#[ignore]`d here; remove the `#[ignore]` once the bridge,
//! vehicle and motion branches are merged. (They were run against a local merge of
//! those branches; see the report.)

use std::path::PathBuf;

use vbi_scenario::{ScenarioSpec, parse_scenario};

fn example(name: &str) -> ScenarioSpec {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples").join(name);
    let text = std::fs::read_to_string(path).expect("example exists");
    parse_scenario(&text, name).unwrap_or_else(|e| panic!("{}", e.render_plain()))
}

#[test]
fn every_example_builds() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples");
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
        .filter(|n| n.ends_with(".toml"))
        .collect();
    names.sort();
    for name in names {
        let spec = example(&name);
        let model = spec.build_model().unwrap_or_else(|e| panic!("{name}: {}", e.render_plain()));
        assert_eq!(model.bridge.mode_count(), spec.bridge.modes, "{name}");
        assert_eq!(model.probes, spec.probes, "{name}");
        // With [[vehicles]], `vehicle_model` is vehicle 1's and `model.vehicle` their union.
        let first = model.traffic.as_ref().map_or(&model.vehicle, |t| &t.vehicles[0].vehicle);
        assert_eq!(first.name, spec.vehicle_model, "{name}");
        assert_eq!(model.vehicle_count(), spec.traffic.len().max(1), "{name}");
        let w = model.bridge.angular_frequencies();
        assert!(w.windows(2).all(|p| p[0] <= p[1]) && w[0] > 0.0, "{name}: {w:?}");
        // The scenario's mirror of the vehicle defaults is the library's.
        let kind = vbi::vehicle::VehicleKind::ALL.into_iter().find(|k| k.name() == spec.vehicle_model).unwrap();
        let mut library = kind.defaults();
        for (k, v) in &spec.vehicle_parameters {
            library.set_parameter(k, *v).unwrap();
        }
        assert_eq!(library, spec.vehicle, "{name}");
    }
}

/// Paper Example 2 through the scenario file: ω1–ω4 against the model notes' §2/§8
/// independent FE check (38.98, 47.63, 75.24, 152.10 rad/s; the paper prints 38.9,
/// 47.6, 75.3, 152.1). Tolerance 0.1 %: both are converged FE results of the same
/// beam, so only the mesh (20 elements per span) differs.
#[test]
fn example2_frequencies_match_the_model_notes() {
    let model = example("example2.toml").build_model().unwrap();
    let expected = [38.98, 47.63, 75.24, 152.10];
    let got = model.bridge.angular_frequencies();
    for (g, e) in got.iter().zip(expected) {
        assert!((g - e).abs() <= 1e-3 * e, "ω = {g} rad/s vs {e} (model notes §2)");
    }
}

/// Paper Example 1's truck through the scenario: the total weight from the model notes
/// §3, 263.5 kN (G1 ≈ 179.7 kN, G2 ≈ 83.8 kN). Tolerance 0.05 %: the notes round to
/// 0.1 kN.
#[test]
fn example1_truck_weighs_what_the_model_notes_say() {
    let spec = example("example1.toml");
    let model = spec.build_model().unwrap();
    let loads = model.vehicle.static_axle_loads(spec.gravity);
    let total: f64 = loads.iter().sum();
    assert!((total - 263.5e3).abs() <= 0.0005 * 263.5e3, "W = {total} N");
    assert!((loads[0] - 179.7e3).abs() <= 0.1e3, "G1 = {} N", loads[0]);
    assert!((loads[1] - 83.8e3).abs() <= 0.1e3, "G2 = {} N", loads[1]);
}

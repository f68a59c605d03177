//! Named parameter overrides and validation of the vehicle specs.

use nalgebra::{DMatrix, DVector};
use vbi::VbiError;
use vbi::vehicle::{TruckParameters, VehicleKind, VehicleModel, VehicleSpec};

fn defaults(name: &str) -> VehicleSpec {
    VehicleKind::ALL.into_iter().find(|k| k.name() == name).expect("known model").defaults()
}

fn message(error: VbiError) -> String {
    match error {
        e if e.subsystem() == Some(vbi::Subsystem::Vehicle) => e.to_string(),
        other => panic!("expected VbiError::Vehicle, got {other:?}"),
    }
}

#[test]
fn parameter_names_are_those_of_the_model_notes() {
    // The model notes' names, then the heights of the masses (issue 11: load transfer;
    // documented assumptions, docs/vehicle.md).
    let expected: [(&str, &[&str]); 5] = [
        ("moving-force", &["load"]),
        ("sprung-mass", &["mass", "stiffness", "damping"]),
        ("quarter-car", &["ms", "mu", "ks", "cs", "kt", "ct", "hs", "hu"]),
        (
            "half-car",
            &["mb", "J", "mf", "mr", "l1", "l2", "kf", "kr", "cf", "cr", "ktf", "ktr", "ctf", "ctr", "hb", "hf", "hr"],
        ),
        (
            "truck-5dof",
            &[
                "mp", "mb", "J", "mf", "mr", "l1", "l2", "l3", "kp", "kf", "kr", "ktf", "ktr", "cp", "cf", "cr", "ctf",
                "ctr", "hp", "hb", "hf", "hr",
            ],
        ),
    ];
    for (model, names) in expected {
        assert_eq!(defaults(model).parameter_names(), names, "{model}");
    }
}

#[test]
fn documented_defaults_are_readable_by_name() {
    let truck = defaults("truck-5dof");
    let paper = [
        ("mp", 850.0),
        ("mb", 21_015.0),
        ("mf", 2500.0),
        ("mr", 2500.0),
        ("l1", 1.2),
        ("l2", 3.0),
        ("kp", 230_710.0),
        ("kf", 1_932_600.0),
        ("kr", 2_029_200.0),
        ("ktf", 2.08e6),
        ("ktr", 3.7e6),
        ("cf", 1.0e4),
        ("cr", 1.0e4),
        // Documented defaults, not in the paper (model notes §3).
        ("J", 6.0e4),
        ("l3", 1.0),
        ("cp", 8.0e3),
        ("ctf", 0.0),
        ("ctr", 0.0),
    ];
    for (name, value) in paper {
        assert_eq!(truck.parameter(name), Some(value), "{name}");
    }
    assert_eq!(defaults("moving-force").parameter("load"), Some(1.0e5));
    let sprung = defaults("sprung-mass");
    assert_eq!(sprung.parameter("mass"), Some(5750.0));
    assert_eq!(sprung.parameter("stiffness"), Some(1.595e6));
    assert_eq!(sprung.parameter("damping"), Some(0.0));
    let quarter = defaults("quarter-car");
    for (name, value) in [("ms", 4500.0), ("mu", 500.0), ("ks", 1.0e6), ("cs", 1.0e4), ("kt", 3.5e6), ("ct", 0.0)] {
        assert_eq!(quarter.parameter(name), Some(value), "{name}");
    }
    let half = defaults("half-car");
    assert_eq!(half.parameter("mb"), Some(21_015.0 + 850.0));
    assert_eq!(half.parameter("J"), Some(6.0e4));
    assert_eq!(half.parameter("kp"), None, "the half car has no seat");
}

#[test]
fn every_parameter_override_is_stored_and_changes_the_model() {
    for model_name in VehicleKind::ALL.map(VehicleKind::name) {
        let base = defaults(model_name);
        let base_model = base.build().unwrap();
        for name in base.parameter_names() {
            let old = base.parameter(name).unwrap();
            let new = if old == 0.0 { 123.0 } else { old * 1.37 };
            let mut spec = base.clone();
            spec.set_parameter(name, new).unwrap();
            assert_eq!(spec.parameter(name), Some(new), "{model_name}.{name}");
            for &other in base.parameter_names().iter().filter(|&&other| other != name) {
                assert_eq!(spec.parameter(other), base.parameter(other), "{model_name}.{other}");
            }
            let model = spec.build().unwrap();
            assert_ne!(model, base_model, "{model_name}.{name} has no effect on the model");
        }
    }
}

fn rank_one(k: f64, a: &[f64]) -> DMatrix<f64> {
    let a = DVector::from_column_slice(a);
    k * &a * a.transpose()
}

fn assert_matrix_close(actual: &DMatrix<f64>, expected: &DMatrix<f64>, what: &str) {
    // Differences of sums of O(1e6) entries: allow rounding, 1e-9 of the largest entry.
    let tolerance = 1e-9 * expected.amax().max(1.0);
    assert!((actual - expected).amax() <= tolerance, "{what}:\n{actual}\nvs\n{expected}");
}

#[test]
fn truck_overrides_change_the_right_entries() {
    let p = TruckParameters::default();
    let build = |name: &str, value: f64| -> VehicleModel {
        let mut spec = VehicleSpec::Truck5Dof(p.clone());
        spec.set_parameter(name, value).unwrap();
        spec.build().unwrap()
    };
    let base = VehicleSpec::Truck5Dof(p.clone()).build().unwrap();

    // kf: K changes by Δkf·a·aᵀ with a = ∂(x2 + l1·x3 − x4)/∂x; nothing else moves.
    let model = build("kf", 3.0e6);
    let expected = &base.stiffness + rank_one(3.0e6 - p.kf, &[0.0, 1.0, p.l1, -1.0, 0.0]);
    assert_matrix_close(&model.stiffness, &expected, "kf");
    assert_eq!((&model.mass, &model.damping, &model.wheels), (&base.mass, &base.damping, &base.wheels));

    // cr: C changes by Δcr·a·aᵀ with a = ∂(x2 − l2·x3 − x5)/∂x.
    let model = build("cr", 2.5e4);
    let expected = &base.damping + rank_one(2.5e4 - p.cr, &[0.0, 1.0, -p.l2, 0.0, -1.0]);
    assert_matrix_close(&model.damping, &expected, "cr");
    assert_eq!(model.stiffness, base.stiffness);

    // kp, cp: the seat spring on x1 − x2 − l3·x3.
    let seat = [1.0, -1.0, -p.l3, 0.0, 0.0];
    let model = build("kp", 1.0e5);
    assert_matrix_close(&model.stiffness, &(&base.stiffness + rank_one(1.0e5 - p.kp, &seat)), "kp");
    let model = build("cp", 0.0);
    assert_matrix_close(&model.damping, &(&base.damping + rank_one(-p.cp, &seat)), "cp");

    // Tyres live on the wheels only.
    let model = build("ktr", 5.0e6);
    assert_eq!(model.wheels[1].tyre_stiffness, 5.0e6);
    assert_eq!(model.wheels[0], base.wheels[0]);
    assert_eq!(model.stiffness, base.stiffness);
    let model = build("ctf", 750.0);
    assert_eq!(model.wheels[0].tyre_damping, 750.0);
    assert_eq!(model.damping, base.damping);

    // Masses and inertia: one diagonal entry (and gravity mass for translations).
    let model = build("J", 8.0e4);
    assert_eq!(model.mass[(2, 2)], 8.0e4);
    assert_eq!(model.gravity_mass, base.gravity_mass);
    let model = build("mf", 3100.0);
    assert_eq!(model.mass[(3, 3)], 3100.0);
    assert_eq!(model.gravity_mass[3], 3100.0);
    assert_eq!(model.stiffness, base.stiffness);

    // Lengths: l2 moves the rear wheel and the lever arms.
    let model = build("l2", 3.5);
    assert_eq!(model.wheels[1].offset, p.l1 + 3.5);
    assert_eq!(model.wheelbase(), p.l1 + 3.5);
    assert_eq!(model.stiffness[(4, 2)], p.kr * 3.5);
    // l3 only moves the seat lever arm.
    let model = build("l3", 0.4);
    assert_eq!(model.stiffness[(0, 2)], -p.kp * 0.4);
    assert_eq!(model.wheels, base.wheels);
}

#[test]
fn unknown_names_are_rejected_with_the_allowed_list() {
    for model_name in VehicleKind::ALL.map(VehicleKind::name) {
        let mut spec = defaults(model_name);
        let before = spec.clone();
        let text = message(spec.set_parameter("kx", 1.0).unwrap_err());
        assert!(text.contains("`kx`"), "{text}");
        assert!(text.contains(model_name), "{text}");
        for allowed in spec.parameter_names() {
            assert!(text.contains(allowed), "{text} should list {allowed}");
        }
        assert_eq!(spec, before, "a rejected override must not change the spec");
        assert_eq!(spec.parameter("kx"), None);
    }
    // Names are case-sensitive: the inertia is `J`, not `j`.
    assert!(defaults("truck-5dof").set_parameter("j", 1.0).is_err());
    // A name of another model is unknown here.
    assert!(defaults("quarter-car").set_parameter("kf", 1.0).is_err());
}

#[test]
fn bad_values_are_rejected_by_build_naming_parameter_and_value() {
    for model_name in VehicleKind::ALL.map(VehicleKind::name) {
        let base = defaults(model_name);
        for name in base.parameter_names() {
            let is_damping = name.starts_with('c') || name == "damping";
            let is_load = name == "load";
            let mut bad = vec![f64::NAN, f64::INFINITY, f64::NEG_INFINITY];
            if !is_load {
                bad.push(-2.5);
            }
            if !is_load && !is_damping {
                bad.push(0.0);
            }
            for value in bad {
                let mut spec = base.clone();
                spec.set_parameter(name, value).unwrap();
                let text = message(spec.build().unwrap_err());
                assert!(text.contains(&format!("`{name}`")), "{model_name}: {text}");
                assert!(text.contains(&format!("{value}")), "{model_name}: {text}");
            }
            // Accepted boundary values: zero damping, any finite load.
            let mut spec = base.clone();
            if is_damping {
                spec.set_parameter(name, 0.0).unwrap();
                assert!(spec.build().is_ok(), "{model_name}.{name} = 0 is a valid damping");
            }
            if is_load {
                spec.set_parameter(name, -3.0e4).unwrap();
                assert!(spec.build().is_ok(), "an upward moving force is allowed");
            }
        }
    }
}

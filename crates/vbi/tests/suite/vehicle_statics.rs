//! Static axle loads of every model against lever-rule statics and the model notes.

use vbi::STANDARD_GRAVITY;
use vbi::vehicle::{HalfCarParameters, QuarterCarParameters, TruckParameters, VehicleKind, VehicleSpec};

const G: f64 = STANDARD_GRAVITY;

fn relative_error(actual: f64, expected: f64) -> f64 {
    (actual / expected - 1.0).abs()
}

/// Independent lever rule for the truck: the body (mb at the centroid) and the seat
/// (mp, l3 ahead of the centroid) are carried by the two suspensions, l1 ahead and
/// l2 behind; each axle adds its own mass. Moments about the rear axle give the front
/// share. Valid because the suspension of a statically determinate two-support body
/// carries the loads by statics alone, whatever the spring stiffnesses.
fn truck_lever_rule(p: &TruckParameters, g: f64) -> (f64, f64) {
    let l = p.l1 + p.l2;
    let front = ((p.mb * p.l2 + p.mp * (p.l2 + p.l3)) / l + p.mf) * g;
    let rear = ((p.mb * p.l1 + p.mp * (p.l1 - p.l3)) / l + p.mr) * g;
    (front, rear)
}

#[test]
fn truck_static_loads_match_the_lever_rule() {
    // Tolerance 1e-9 relative: the library solves the 5×5 (K + K_tyre) system, whose
    // condition number is ≈ 1e2·(ratio of stiffnesses); rounding stays far below 1e-9.
    let defaults = TruckParameters::default();
    let variants = [
        defaults.clone(),
        TruckParameters { l3: 2.5, mp: 1500.0, kp: 5.0e4, ..defaults.clone() },
        TruckParameters { l1: 2.0, l2: 1.0, kf: 4.0e5, ktr: 9.0e6, ..defaults },
    ];
    for p in variants {
        let model = VehicleSpec::Truck5Dof(p.clone()).build().unwrap();
        for g in [G, 9.80665] {
            let loads = model.static_axle_loads(g);
            let (front, rear) = truck_lever_rule(&p, g);
            assert_eq!(loads.len(), 2);
            assert!(relative_error(loads[0], front) < 1e-9, "G1 = {} vs {front}", loads[0]);
            assert!(relative_error(loads[1], rear) < 1e-9, "G2 = {} vs {rear}", loads[1]);
        }
    }
}

#[test]
fn truck_static_loads_match_the_model_notes() {
    // Model notes §3: G1 ≈ 179.7 kN, G2 ≈ 83.8 kN, total 263.5 kN (rounded to 0.1 kN,
    // i.e. ≤ 0.03 % for G1; tolerance 0.1 % covers the rounding).
    let model = VehicleKind::Truck5Dof.defaults().build().unwrap();
    let loads = model.static_axle_loads(G);
    for (actual, published) in [(loads[0], 179.7e3), (loads[1], 83.8e3)] {
        assert!(relative_error(actual, published) < 1e-3, "{actual} vs {published}");
    }
    let total = model.total_weight(G);
    assert!(relative_error(total, 263.5e3) < 1e-3, "total {total}");
    // Conservation of vertical force: the tyres carry the total mass exactly.
    let p = TruckParameters::default();
    let weight = (p.mp + p.mb + p.mf + p.mr) * G;
    assert!(relative_error(total, weight) < 1e-12, "total {total} vs weight {weight}");
}

#[test]
fn half_car_static_loads_match_the_lever_rule() {
    // Lever rule: front = (mb·l2/L + mf)·g, rear = (mb·l1/L + mr)·g. Tolerance as above.
    let p = HalfCarParameters { l1: 1.7, l2: 2.2, ..HalfCarParameters::default() };
    let model = VehicleSpec::HalfCar(p.clone()).build().unwrap();
    let loads = model.static_axle_loads(G);
    let l = p.l1 + p.l2;
    let front = (p.mb * p.l2 / l + p.mf) * G;
    let rear = (p.mb * p.l1 / l + p.mr) * G;
    assert!(relative_error(loads[0], front) < 1e-9, "{} vs {front}", loads[0]);
    assert!(relative_error(loads[1], rear) < 1e-9, "{} vs {rear}", loads[1]);
}

#[test]
fn half_car_defaults_lump_the_truck_seat_into_the_body() {
    let truck = TruckParameters::default();
    let half = HalfCarParameters::default();
    assert_eq!(half, HalfCarParameters::from_truck(&truck));
    assert_eq!(half.mb, truck.mb + truck.mp);
    let half_weight = VehicleSpec::HalfCar(half).build().unwrap().total_weight(G);
    let truck_weight = VehicleSpec::Truck5Dof(truck).build().unwrap().total_weight(G);
    assert!(relative_error(half_weight, truck_weight) < 1e-12);
}

#[test]
fn single_wheel_models_carry_their_whole_weight() {
    // One wheel: statics give P = (total mass)·g, or the constant load of a moving force.
    let quarter = QuarterCarParameters::default();
    let expected = (quarter.ms + quarter.mu) * G;
    let loads = VehicleSpec::QuarterCar(quarter).build().unwrap().static_axle_loads(G);
    assert_eq!(loads.len(), 1);
    assert!(relative_error(loads[0], expected) < 1e-12, "{} vs {expected}", loads[0]);

    let sprung = VehicleKind::SprungMass.defaults().build().unwrap();
    let loads = sprung.static_axle_loads(G);
    assert!(relative_error(loads[0], 5750.0 * G) < 1e-12, "{}", loads[0]);

    let mut force = VehicleKind::MovingForce.defaults();
    force.set_parameter("load", 2.5e5).unwrap();
    let model = force.build().unwrap();
    // The constant load, whatever the gravity.
    assert_eq!(model.static_axle_loads(G), vec![2.5e5]);
    assert_eq!(model.static_axle_loads(1.62), vec![2.5e5]);
}

#[test]
fn inconsistent_hand_built_models_give_nan_loads_not_a_panic() {
    let mut model = VehicleKind::Truck5Dof.defaults().build().unwrap();
    model.wheels[0].tyre_stiffness = 0.0;
    model.wheels[1].tyre_stiffness = 0.0; // free-floating: K + K_t singular
    assert!(model.static_axle_loads(G).iter().all(|load| load.is_nan()));
    model.stiffness = nalgebra::DMatrix::zeros(2, 2); // wrong shape
    assert!(model.static_axle_loads(G).iter().all(|load| load.is_nan()));
    assert!(model.natural_frequencies_on_rigid_road().is_empty());
}

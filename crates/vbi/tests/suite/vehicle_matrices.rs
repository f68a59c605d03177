//! Structural properties of every vehicle model's matrices, and their natural
//! frequencies against closed forms and an independent change of coordinates.

use nalgebra::{DMatrix, DVector, SymmetricEigen};
use proptest::prelude::*;
use vbi::vehicle::{HalfCarParameters, QuarterCarParameters, TruckParameters, VehicleKind, VehicleModel, VehicleSpec};

fn build(name: &str) -> VehicleModel {
    VehicleKind::ALL
        .into_iter()
        .find(|k| k.name() == name)
        .expect("known model")
        .defaults()
        .build()
        .expect("defaults are valid")
}

fn asymmetry(matrix: &DMatrix<f64>) -> f64 {
    (matrix - matrix.transpose()).amax()
}

fn eigenvalues(matrix: &DMatrix<f64>) -> Vec<f64> {
    let mut values: Vec<f64> = SymmetricEigen::new(matrix.clone()).eigenvalues.iter().copied().collect();
    values.sort_by(f64::total_cmp);
    values
}

/// Generalized eigenvalues ω of (K, M) by an independent route: M^{-1/2} K M^{-1/2}
/// through the eigen-decomposition of M (the library uses a Cholesky factor).
fn frequencies(stiffness: &DMatrix<f64>, mass: &DMatrix<f64>) -> Vec<f64> {
    let mass_eigen = SymmetricEigen::new(mass.clone());
    let inverse_root = DMatrix::from_diagonal(&mass_eigen.eigenvalues.map(|m| 1.0 / m.sqrt()));
    let transform = &mass_eigen.eigenvectors * inverse_root * mass_eigen.eigenvectors.transpose();
    let reduced = &transform * stiffness * &transform;
    let symmetric = (&reduced + reduced.transpose()) * 0.5;
    eigenvalues(&symmetric).into_iter().map(|lambda| lambda.max(0.0).sqrt()).collect()
}

/// Checks M SPD, K and C symmetric PSD, K + tyres SPD, shapes and wheel bookkeeping.
fn check_structure(model: &VehicleModel) {
    let n = model.dof_count();
    assert_eq!(model.mass.shape(), (n, n), "{}", model.name);
    assert_eq!(model.stiffness.shape(), (n, n), "{}", model.name);
    assert_eq!(model.damping.shape(), (n, n), "{}", model.name);
    assert_eq!(model.gravity_mass.len(), n, "{}", model.name);
    assert!(!model.wheels.is_empty(), "{}", model.name);
    for pair in model.wheels.windows(2) {
        assert!(pair[0].offset <= pair[1].offset, "{}: offsets must not decrease", model.name);
    }
    assert_eq!(model.wheels[0].offset, 0.0, "{}: the first wheel is the front axle", model.name);
    if n == 0 {
        return;
    }
    // Symmetry is exact by construction (k·a·aᵀ); allow only rounding of the sums.
    let scale = model.stiffness.amax().max(1.0);
    assert!(asymmetry(&model.mass) == 0.0, "{}: M not symmetric", model.name);
    assert!(asymmetry(&model.stiffness) <= 1e-12 * scale, "{}: K not symmetric", model.name);
    assert!(asymmetry(&model.damping) <= 1e-12 * scale, "{}: C not symmetric", model.name);
    assert!(model.mass.clone().cholesky().is_some(), "{}: M not positive definite", model.name);
    // PSD: eigenvalues ≥ −1e-9·max|K| (rounding of a dense eigen-solver on O(1e6) entries).
    for (what, matrix) in [("K", &model.stiffness), ("C", &model.damping)] {
        let floor = -1e-9 * matrix.amax().max(1.0);
        let lowest = eigenvalues(matrix)[0];
        assert!(lowest >= floor, "{}: {what} has eigenvalue {lowest}", model.name);
    }
    let rigid_road = &model.stiffness + model.tyre_stiffness_matrix();
    assert!(rigid_road.cholesky().is_some(), "{}: K + tyres not positive definite", model.name);
    for wheel in &model.wheels {
        let dof = wheel.dof.expect("every model but the moving force puts its wheels on DOFs");
        assert!(dof < n);
        assert!(wheel.tyre_stiffness > 0.0);
    }
}

#[test]
fn every_default_model_has_consistent_matrices() {
    for name in VehicleKind::ALL.map(VehicleKind::name) {
        let spec = VehicleKind::ALL.into_iter().find(|k| k.name() == name).expect("known model").defaults();
        assert_eq!(spec.model_name(), name);
        let model = spec.build().expect("defaults are valid");
        assert_eq!(model.name, name);
        check_structure(&model);
    }
}

#[test]
fn moving_force_has_no_dofs_and_one_constant_load() {
    let model = build("moving-force");
    assert_eq!(model.dof_count(), 0);
    assert_eq!(model.wheels.len(), 1);
    assert_eq!(model.wheels[0].dof, None);
    assert_eq!(model.wheels[0].tyre_stiffness, 0.0);
    assert_eq!(model.constant_loads, vec![1.0e5]);
    assert!(model.natural_frequencies_on_rigid_road().is_empty());
    assert_eq!(model.wheelbase(), 0.0);
}

#[test]
fn sprung_mass_frequency_is_root_k_over_m() {
    // Closed form ω = √(k/m) of a single-DOF oscillator; tolerance 1e-12 relative
    // (one Cholesky, one 1×1 eigenvalue: rounding only).
    let model = build("sprung-mass");
    assert_eq!(model.stiffness, DMatrix::zeros(1, 1), "the spring is the tyre");
    assert_eq!(model.wheels[0].tyre_stiffness, 1.595e6);
    let omega = model.natural_frequencies_on_rigid_road();
    let expected = (1.595e6_f64 / 5750.0).sqrt();
    assert_eq!(omega.len(), 1);
    assert!((omega[0] / expected - 1.0).abs() < 1e-12, "ω = {} vs {expected}", omega[0]);
}

#[test]
fn quarter_car_frequencies_match_the_two_dof_quadratic() {
    // Closed form: det(K − ω²M) = 0 with K = [[ks, −ks], [−ks, ks + kt]], M = diag(ms, mu):
    // ms·mu·λ² − (ks·mu + (ks + kt)·ms)·λ + ks·kt = 0, λ = ω².
    // Tolerance 1e-10 relative: the roots are well separated (λ2/λ1 ≈ 50).
    for parameters in [
        QuarterCarParameters::default(),
        QuarterCarParameters {
            ms: 300.0,
            mu: 40.0,
            ks: 2.0e4,
            cs: 1.5e3,
            kt: 2.0e5,
            ct: 10.0,
            ..QuarterCarParameters::default()
        },
    ] {
        let QuarterCarParameters { ms, mu, ks, kt, .. } = parameters;
        let model = VehicleSpec::QuarterCar(parameters.clone()).build().unwrap();
        let a = ms * mu;
        let b = ks * mu + (ks + kt) * ms;
        let c = ks * kt;
        let root = (b * b - 4.0 * a * c).sqrt();
        let low = (2.0 * c / (b + root)).sqrt();
        let high = ((b + root) / (2.0 * a)).sqrt();
        let omega = model.natural_frequencies_on_rigid_road();
        assert_eq!(omega.len(), 2);
        assert!((omega[0] / low - 1.0).abs() < 1e-10, "ω1 = {} vs {low}", omega[0]);
        assert!((omega[1] / high - 1.0).abs() < 1e-10, "ω2 = {} vs {high}", omega[1]);
    }
}

/// The half car in axle-point coordinates (zf, zr, uf, ur), written independently:
/// body points above the axles zf = z + l1·θ, zr = z − l2·θ, so with L = l1 + l2,
/// z = (l2·zf + l1·zr)/L and θ = (zf − zr)/L; the kinetic energy ½mb·ż² + ½J·θ̇² gives a
/// full 2×2 body mass block, and the springs become simple two-node springs.
fn half_car_in_axle_coordinates(p: &HalfCarParameters) -> (DMatrix<f64>, DMatrix<f64>) {
    let l = p.l1 + p.l2;
    let (front, rear) = (p.l2 / l, p.l1 / l);
    let mut mass = DMatrix::zeros(4, 4);
    mass[(0, 0)] = p.mb * front * front + p.j / (l * l);
    mass[(1, 1)] = p.mb * rear * rear + p.j / (l * l);
    mass[(0, 1)] = p.mb * front * rear - p.j / (l * l);
    mass[(1, 0)] = mass[(0, 1)];
    mass[(2, 2)] = p.mf;
    mass[(3, 3)] = p.mr;
    let stiffness = DMatrix::from_row_slice(
        4,
        4,
        &[
            p.kf,
            0.0,
            -p.kf,
            0.0, //
            0.0,
            p.kr,
            0.0,
            -p.kr, //
            -p.kf,
            0.0,
            p.kf + p.ktf,
            0.0, //
            0.0,
            -p.kr,
            0.0,
            p.kr + p.ktr,
        ],
    );
    (mass, stiffness)
}

fn assert_same_frequencies(actual: &[f64], expected: &[f64], what: &str) {
    // Tolerance 1e-9 relative: two dense eigen-solutions of well-conditioned 4×4/5×5
    // problems (condition of M ≈ 1e2) agree to rounding; a wrong lever arm or sign moves
    // a frequency by percents.
    assert_eq!(actual.len(), expected.len(), "{what}");
    for (a, e) in actual.iter().zip(expected) {
        assert!((a / e - 1.0).abs() < 1e-9, "{what}: ω = {a} vs independent {e}");
    }
}

#[test]
fn half_car_frequencies_match_axle_point_coordinates() {
    let unbalanced = HalfCarParameters::default();
    // kf·l1 ≠ kr·l2 in the defaults, so bounce and pitch are coupled: a real test.
    assert!((unbalanced.kf * unbalanced.l1 - unbalanced.kr * unbalanced.l2).abs() > 1e5);
    let parameter_sets =
        [unbalanced.clone(), HalfCarParameters { l1: 2.5, l2: 1.5, j: 3.0e4, mr: 900.0, ktr: 1.0e6, ..unbalanced }];
    for p in parameter_sets {
        let model = VehicleSpec::HalfCar(p.clone()).build().unwrap();
        let (mass, stiffness) = half_car_in_axle_coordinates(&p);
        assert_same_frequencies(
            &model.natural_frequencies_on_rigid_road(),
            &frequencies(&stiffness, &mass),
            "half car",
        );
    }
}

#[test]
fn half_car_bounce_and_pitch_decouple_when_kf_l1_equals_kr_l2() {
    // Textbook result (e.g. Gillespie, Fundamentals of Vehicle Dynamics, §"pitch and
    // bounce"): the body stiffness coupling is kf·l1 − kr·l2, zero when kf·l1 = kr·l2.
    let mut p = HalfCarParameters::default();
    let coupling = |model: &VehicleModel| model.stiffness[(0, 1)];
    let model = VehicleSpec::HalfCar(p.clone()).build().unwrap();
    let expected = p.kf * p.l1 - p.kr * p.l2;
    assert!((coupling(&model) - expected).abs() <= 1e-9 * expected.abs());
    p.kr = p.kf * p.l1 / p.l2;
    let model = VehicleSpec::HalfCar(p.clone()).build().unwrap();
    // Exact up to rounding of kf·l1 − (kf·l1/l2)·l2: a few ulps of kf·l1 ≈ 2.3e6.
    assert!(coupling(&model).abs() <= 1e-9 * p.kf * p.l1, "coupling {}", coupling(&model));
    // Same for the damping when cf·l1 = cr·l2.
    p.cr = p.cf * p.l1 / p.l2;
    let model = VehicleSpec::HalfCar(p.clone()).build().unwrap();
    assert!(model.damping[(0, 1)].abs() <= 1e-9 * p.cf * p.l1);
    // With the axles held fixed (rigid ground under the body springs) the body is then
    // two independent oscillators: ω_bounce² = (kf + kr)/mb, ω_pitch² = (kf·l1² + kr·l2²)/J.
    let body_stiffness = model.stiffness.view((0, 0), (2, 2)).clone_owned();
    let body_mass = model.mass.view((0, 0), (2, 2)).clone_owned();
    let mut expected = vec![((p.kf + p.kr) / p.mb).sqrt(), ((p.kf * p.l1 * p.l1 + p.kr * p.l2 * p.l2) / p.j).sqrt()];
    expected.sort_by(f64::total_cmp);
    assert_same_frequencies(&frequencies(&body_stiffness, &body_mass), &expected, "body block");
}

/// The truck in coordinates (x1, zf, zr, x4, x5): body points above the axles. The seat
/// spring acts on x1 − [(l2 + l3)·zf + (l1 − l3)·zr]/L (the body point l3 ahead of the
/// centroid), the axle springs on zf − x4 and zr − x5.
fn truck_in_axle_coordinates(p: &TruckParameters) -> (DMatrix<f64>, DMatrix<f64>) {
    let l = p.l1 + p.l2;
    let (front, rear) = (p.l2 / l, p.l1 / l);
    let mut mass = DMatrix::zeros(5, 5);
    mass[(0, 0)] = p.mp;
    mass[(1, 1)] = p.mb * front * front + p.j / (l * l);
    mass[(2, 2)] = p.mb * rear * rear + p.j / (l * l);
    mass[(1, 2)] = p.mb * front * rear - p.j / (l * l);
    mass[(2, 1)] = mass[(1, 2)];
    mass[(3, 3)] = p.mf;
    mass[(4, 4)] = p.mr;
    let mut stiffness = DMatrix::zeros(5, 5);
    let mut spring = |k: f64, a: DVector<f64>| stiffness += k * &a * a.transpose();
    let seat = DVector::from_column_slice(&[1.0, -(p.l2 + p.l3) / l, -(p.l1 - p.l3) / l, 0.0, 0.0]);
    spring(p.kp, seat);
    spring(p.kf, DVector::from_column_slice(&[0.0, 1.0, 0.0, -1.0, 0.0]));
    spring(p.kr, DVector::from_column_slice(&[0.0, 0.0, 1.0, 0.0, -1.0]));
    spring(p.ktf, DVector::from_column_slice(&[0.0, 0.0, 0.0, 1.0, 0.0]));
    spring(p.ktr, DVector::from_column_slice(&[0.0, 0.0, 0.0, 0.0, 1.0]));
    (mass, stiffness)
}

#[test]
fn truck_frequencies_match_axle_point_coordinates() {
    let defaults = TruckParameters::default();
    for p in [defaults.clone(), TruckParameters { l3: 2.0, j: 9.0e4, kp: 5.0e5, ..defaults }] {
        let model = VehicleSpec::Truck5Dof(p.clone()).build().unwrap();
        let (mass, stiffness) = truck_in_axle_coordinates(&p);
        let omega = model.natural_frequencies_on_rigid_road();
        assert_same_frequencies(&omega, &frequencies(&stiffness, &mass), "truck");
    }
}

#[test]
fn truck_pitch_sign_convention() {
    // A body point a ahead of the centroid moves x2 + a·x3: lifting the nose (x3 > 0,
    // x2 = 0) with the axles fixed stretches the front spring by l1·x3 and compresses the
    // rear one by l2·x3. Energy V = ½kf(l1·θ)² + ½kr(l2·θ)² + ½kp(l3·θ)² (seat at rest
    // relative to ground, x1 = 0), i.e. xᵀKx/2 with x = (0, 0, θ, 0, 0).
    let p = TruckParameters::default();
    let model = VehicleSpec::Truck5Dof(p.clone()).build().unwrap();
    let expected = p.kf * p.l1 * p.l1 + p.kr * p.l2 * p.l2 + p.kp * p.l3 * p.l3;
    assert!((model.stiffness[(2, 2)] / expected - 1.0).abs() < 1e-14);
    // Bounce–pitch coupling: kf·l1 − kr·l2 + kp·l3 (the seat, like the front axle, is
    // ahead of the centroid).
    let coupling = p.kf * p.l1 - p.kr * p.l2 + p.kp * p.l3;
    assert!((model.stiffness[(1, 2)] / coupling - 1.0).abs() < 1e-12);
    // Seat–pitch: −kp·l3; front axle–pitch: −kf·l1; rear axle–pitch: +kr·l2.
    assert_eq!(model.stiffness[(0, 2)], -p.kp * p.l3);
    assert_eq!(model.stiffness[(3, 2)], -p.kf * p.l1);
    assert_eq!(model.stiffness[(4, 2)], p.kr * p.l2);
    assert_eq!(model.dof_names, ["seat", "body_bounce", "body_pitch", "front_axle", "rear_axle"]);
    assert_eq!(model.wheels[0].dof, Some(3));
    assert_eq!(model.wheels[1].dof, Some(4));
    assert_eq!(model.wheelbase(), p.l1 + p.l2);
    assert_eq!(model.gravity_mass, vec![p.mp, p.mb, 0.0, p.mf, p.mr]);
}

#[test]
fn frequencies_are_ascending_and_one_per_dof() {
    for name in VehicleKind::ALL.map(VehicleKind::name) {
        let model = build(name);
        let omega = model.natural_frequencies_on_rigid_road();
        assert_eq!(omega.len(), model.dof_count(), "{name}");
        assert!(omega.windows(2).all(|w| w[0] <= w[1]), "{name}: {omega:?}");
        assert!(omega.iter().all(|w| w.is_finite() && *w > 0.0), "{name}: {omega:?}");
    }
}

fn positive(low: f64, high: f64) -> impl Strategy<Value = f64> {
    low..high
}

proptest! {
    // 64 random trucks over wide parameter ranges: the invariants hold for any valid
    // parameters, not only for the defaults.
    #![proptest_config(ProptestConfig::with_cases(64))]
    #[test]
    fn random_trucks_keep_the_invariants(
        mp in positive(10.0, 5e3), mb in positive(1e3, 5e4), j in positive(1e3, 5e5),
        mf in positive(100.0, 5e3), mr in positive(100.0, 5e3),
        l1 in positive(0.2, 5.0), l2 in positive(0.2, 5.0), l3 in positive(0.1, 4.0),
        kp in positive(1e4, 1e6), kf in positive(1e5, 1e7), kr in positive(1e5, 1e7),
        ktf in positive(1e5, 1e7), ktr in positive(1e5, 1e7),
        cp in positive(0.0, 1e4), cf in positive(0.0, 5e4), cr in positive(0.0, 5e4),
    ) {
        let p = TruckParameters {
            mp, mb, j, mf, mr, l1, l2, l3, kp, kf, kr, ktf, ktr, cp, cf, cr, ctf: 0.0, ctr: 0.0,
            ..TruckParameters::default()
        };
        let model = VehicleSpec::Truck5Dof(p).build().unwrap();
        check_structure(&model);
        // Vertical force balance: the tyre loads carry the whole weight (1e-10 relative:
        // one 5×5 Cholesky solve with condition ≲ 1e8).
        let weight = (mp + mb + mf + mr) * 9.81;
        let total = model.total_weight(9.81);
        prop_assert!((total / weight - 1.0).abs() < 1e-10, "total {total} vs weight {weight}");
    }
}

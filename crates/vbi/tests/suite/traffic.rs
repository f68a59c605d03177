//! Several vehicles (docs/traffic.md): superposition, mirror symmetry, the road under
//! vehicles of one lane and of two lanes, and the static reference of a convoy.

use crate::common::*;
use vbi::analysis::{probe_references, run_once};
use vbi::bridge::{Bridge, DampingModel, Support};
use vbi::model::{LongitudinalForces, Model};
use vbi::motion::{Motion, RunLength};
use vbi::road::inputs::{InputModel, RandomRoad, TrailingWheels};
use vbi::road::{CosineBump, ProfileInputs, SmoothRoad, WheelInputGenerator};
use vbi::solve::StepPlan;
use vbi::traffic::{Direction, Traffic, TrafficVehicle};
use vbi::vehicle::VehicleModel;

fn member(name: &str, vehicle: VehicleModel, motion: Motion, lane: u32, direction: Direction) -> TrafficVehicle {
    TrafficVehicle { name: name.into(), vehicle, motion, lane, direction, longitudinal: LongitudinalForces::default() }
}

fn traffic_model(bridge: Bridge, vehicles: Vec<TrafficVehicle>, dt: f64, duration: f64, probes: Vec<f64>) -> Model {
    let mut m = Model::with_traffic(bridge, Traffic { vehicles }, probes).expect("traffic model");
    m.solver.time_step = dt;
    m.run_length = RunLength { duration: Some(duration), ..RunLength::default() };
    m
}

fn single_model(
    bridge: Bridge,
    vehicle: VehicleModel,
    motion: Motion,
    dt: f64,
    duration: f64,
    probes: Vec<f64>,
) -> Model {
    let mut m = model(bridge, vehicle, motion, dt, probes);
    m.run_length = RunLength { duration: Some(duration), ..RunLength::default() };
    m
}

/// The deflection and moment histories at the probes, and the contact forces.
fn histories(m: &Model, generator: &dyn WheelInputGenerator) -> vbi::analysis::RunHistory {
    let plan = StepPlan::new(m).expect("plan");
    let references = probe_references(m);
    run_once(m, &plan, &references, generator, 0, true).expect("run").history
}

fn smooth() -> ProfileInputs<SmoothRoad> {
    ProfileInputs { profile: SmoothRoad, label: "smooth".into() }
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m, x| m.max(x.abs()))
}

fn force(load: f64) -> VehicleModel {
    vehicle("moving-force", &[("load", load)])
}

/// Superposition (linearity of the beam): two moving forces, in two lanes at different
/// speeds and starts, give the sum of the two single runs at every step, deflection and
/// moment, to 1e-10 of the peak. The single runs go through the one-vehicle path, so
/// this also checks the several-vehicle path against it.
#[test]
fn two_moving_forces_give_the_sum_of_their_single_runs() {
    let bridge = || example1_bridge(None, 5, 20);
    let (a, b) = (Motion::constant(0.0, 10.0), Motion::constant(-7.0, 13.0));
    let (dt, duration) = (0.005, 4.0);
    let both = traffic_model(
        bridge(),
        vec![member("a", force(1.2e5), a, 1, Direction::Forward), member("b", force(0.7e5), b, 2, Direction::Forward)],
        dt,
        duration,
        vec![10.0, 15.0],
    );
    let one = single_model(bridge(), force(1.2e5), a, dt, duration, vec![10.0, 15.0]);
    let two = single_model(bridge(), force(0.7e5), b, dt, duration, vec![10.0, 15.0]);
    let (h, h1, h2) = (histories(&both, &smooth()), histories(&one, &smooth()), histories(&two, &smooth()));
    assert_eq!(h.time.len(), h1.time.len());
    for p in 0..2 {
        for (series, s1, s2) in
            [(&h.deflection[p], &h1.deflection[p], &h2.deflection[p]), (&h.moment[p], &h1.moment[p], &h2.moment[p])]
        {
            let scale = max_abs(series);
            let worst = (0..series.len()).map(|n| (series[n] - s1[n] - s2[n]).abs()).fold(0.0, f64::max);
            assert!(worst <= 1e-10 * scale, "probe {p}: superposition off by {worst:e} of {scale:e}");
        }
    }
}

/// Two sprung masses over a bump on a deck so stiff that it does not move (EI =
/// 1e22 N·m²: its deflection under the masses is ~1e-13 m against a 10 mm bump): they
/// do not couple, so each one's DOF and contact-force histories equal its single run
/// to 1e-9 of their peak (the deck's residual motion is below 1e-10 of it).
#[test]
fn sprung_masses_on_a_rigid_deck_do_not_couple() {
    let bridge = || {
        uniform_span(
            30.0,
            1e22,
            1.5e4,
            Support { vertical_stiffness: None, rotational_stiffness: None },
            3,
            10,
            DampingModel::Rayleigh { ratio: 0.02 },
        )
    };
    let mass = || vehicle("sprung-mass", &[]);
    let bump =
        || ProfileInputs { profile: CosineBump { center: 12.0, length: 2.0, height: 0.01 }, label: "bump".into() };
    let (a, b) = (Motion::constant(0.0, 10.0), Motion::constant(0.0, 8.0));
    let (dt, duration) = (0.002, 3.0);
    let both = traffic_model(
        bridge(),
        vec![member("a", mass(), a, 1, Direction::Forward), member("b", mass(), b, 2, Direction::Backward)],
        dt,
        duration,
        vec![15.0],
    );
    let h = histories(&both, &bump());
    let h1 = histories(&single_model(bridge(), mass(), a, dt, duration, vec![15.0]), &bump());
    // Vehicle b drives backward from x = 30 m: as a forward vehicle it meets the bump at
    // u = 30 − 12 = 18 m.
    let mirrored =
        || ProfileInputs { profile: CosineBump { center: 18.0, length: 2.0, height: 0.01 }, label: "bump".into() };
    let h2 =
        histories(&single_model(bridge(), mass(), Motion::constant(0.0, 8.0), dt, duration, vec![15.0]), &mirrored());
    for (k, single) in [(0, &h1), (1, &h2)] {
        let (dof, one) = (&h.dofs[k], &single.dofs[0]);
        let scale = max_abs(one);
        assert!(scale > 1e-4, "the bump must excite the mass: {scale}");
        let worst = (0..one.len()).map(|n| (dof[n] - one[n]).abs()).fold(0.0, f64::max);
        assert!(worst <= 1e-9 * scale, "vehicle {k}: coupled run off its single run by {worst:e} of {scale:e}");
        let (f, f1) = (&h.contact_force[k], &single.contact_force[0]);
        let fscale = max_abs(f1);
        let worst = (0..f1.len()).map(|n| (f[n] - f1[n]).abs()).fold(0.0, f64::max);
        assert!(worst <= 1e-9 * fscale, "vehicle {k}: contact force off by {worst:e} of {fscale:e}");
    }
}

/// Mirror symmetry: on a symmetric bridge (uniform, simply supported, an even mesh), a
/// truck driving backward from x = L gives at probe L − a the response a forward truck
/// from x = 0 gives at probe a, to 1e-10 of the peak (deflection, moment, contact
/// forces, every DOF).
#[test]
fn a_backward_vehicle_mirrors_a_forward_one_on_a_symmetric_bridge() {
    let bridge = || example1_bridge(None, 6, 20);
    let truck = || vehicle("truck-5dof", &[]);
    let (dt, duration) = (0.005, 3.5);
    let backward = traffic_model(
        bridge(),
        vec![member("b", truck(), Motion::constant(0.0, 10.0), 1, Direction::Backward)],
        dt,
        duration,
        vec![30.0 - 11.0],
    );
    let forward = single_model(bridge(), truck(), Motion::constant(0.0, 10.0), dt, duration, vec![11.0]);
    let bump = || ProfileInputs { profile: SmoothRoad, label: "smooth".into() };
    let (hb, hf) = (histories(&backward, &bump()), histories(&forward, &bump()));
    let pairs: Vec<(&Vec<f64>, &Vec<f64>)> =
        vec![(&hb.deflection[0], &hf.deflection[0]), (&hb.moment[0], &hf.moment[0])]
            .into_iter()
            .chain(hb.contact_force.iter().zip(&hf.contact_force))
            .chain(hb.dofs.iter().zip(&hf.dofs).take(5))
            .collect();
    for (i, (b, f)) in pairs.into_iter().enumerate() {
        let scale = max_abs(f);
        let worst = (0..f.len()).map(|n| (b[n] - f[n]).abs()).fold(0.0, f64::max);
        assert!(worst <= 1e-10 * scale.max(1e-300), "series {i}: mirror off by {worst:e} of {scale:e}");
    }
}

/// The inputs of `generator` for the schedule of `m`, sample `sample`: `[point][wheel]`.
fn inputs(m: &Model, generator: &RandomRoad, sample: u64) -> (Vec<f64>, usize) {
    let schedule = m.schedule().unwrap();
    let size = schedule.point_count() * schedule.wheel_count();
    let (mut e, mut r) = (vec![0.0; size], vec![0.0; size]);
    generator.prepare(&schedule).unwrap().fill(sample, &mut e, &mut r).unwrap();
    (e, schedule.wheel_count())
}

fn convoy(spacing: f64, second_lane: u32) -> Model {
    let truck = || vehicle("truck-5dof", &[]);
    traffic_model(
        example1_bridge(None, 3, 10),
        vec![
            member("leader", truck(), Motion::constant(0.0, 10.0), 1, Direction::Forward),
            member("follower", truck(), Motion::constant(-spacing, 10.0), second_lane, Direction::Forward),
        ],
        0.005,
        6.0,
        vec![15.0],
    )
}

/// Same lane, exact inputs: at constant speed the follower's wheels read what the
/// leader's read spacing/v earlier (15 m at 10 m/s: 300 steps of 0.005 s), for the
/// spatial model and for the time-domain model with `trailing = "exact"`; to 1e-9 of
/// the inputs' RMS (the positions s0 + v·t of the two differ in their rounding only).
#[test]
fn followers_in_one_lane_read_the_leaders_road_shifted_by_spacing_over_speed() {
    let m = convoy(15.0, 1);
    let lag = 300;
    for (model, trailing) in
        [(InputModel::Spatial, TrailingWheels::Pade), (InputModel::Nonstationary, TrailingWheels::Exact)]
    {
        let mut road = RandomRoad::new(spectrum_of("poor"), model, 7);
        road.trailing = trailing;
        let (e, w) = inputs(&m, &road, 3);
        let points = e.len() / w;
        let rms = (e.iter().map(|x| x * x).sum::<f64>() / e.len() as f64).sqrt();
        assert!(rms > 1e-3, "{model:?}: the road must be rough: {rms}");
        for (leader_wheel, follower_wheel) in [(0, 2), (1, 3)] {
            let worst = (lag..points)
                .map(|n| (e[n * w + follower_wheel] - e[(n - lag) * w + leader_wheel]).abs())
                .fold(0.0, f64::max);
            assert!(worst <= 1e-9 * rms, "{model:?} wheel {follower_wheel}: off by {worst:e} (RMS {rms:e})");
        }
    }
}

/// Different lanes: the two lanes' profiles are independent. Over 2000 samples, the
/// sample correlation of the leader's and the follower's front-wheel inputs at several
/// times is within 3 standard errors (1/√n) of 0, for the spatial and the nonstationary
/// models; and, as a check that the statistic can fail, in one lane (spatial) the same
/// statistic at the follower's lagged time is ≈ 1.
#[test]
fn two_lanes_have_independent_roads() {
    let n = 2000;
    for model in [InputModel::Spatial, InputModel::Nonstationary] {
        let road = RandomRoad::new(spectrum_of("poor"), model, 11);
        let m = convoy(15.0, 2);
        let draws: Vec<(Vec<f64>, usize)> = (0..n as u64).map(|s| inputs(&m, &road, s)).collect();
        for point in [400, 700, 1000] {
            let r = correlation(&draws, |e, w| e[point * w], |e, w| e[point * w + 2]);
            assert!(r.abs() < 3.0 / (n as f64).sqrt(), "{model:?} at point {point}: correlation {r}");
        }
    }
    let road = RandomRoad::new(spectrum_of("poor"), InputModel::Spatial, 11);
    let m = convoy(15.0, 1);
    let draws: Vec<(Vec<f64>, usize)> = (0..200u64).map(|s| inputs(&m, &road, s)).collect();
    let r = correlation(&draws, |e, w| e[400 * w], |e, w| e[700 * w + 2]);
    assert!(r > 0.999, "one lane: the follower reads the leader's road, correlation {r}");
}

fn correlation(draws: &[(Vec<f64>, usize)], x: impl Fn(&[f64], usize) -> f64, y: impl Fn(&[f64], usize) -> f64) -> f64 {
    let n = draws.len() as f64;
    let xs: Vec<f64> = draws.iter().map(|(e, w)| x(e, *w)).collect();
    let ys: Vec<f64> = draws.iter().map(|(e, w)| y(e, *w)).collect();
    let (mx, my) = (xs.iter().sum::<f64>() / n, ys.iter().sum::<f64>() / n);
    let sxy: f64 = xs.iter().zip(&ys).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = xs.iter().map(|a| (a - mx) * (a - mx)).sum();
    let syy: f64 = ys.iter().map(|b| (b - my) * (b - my)).sum();
    sxy / (sxx * syy).sqrt()
}

/// Static reference of a convoy: three moving forces 6 m apart on a simply supported
/// beam. R_sm (from the full FE model, `max_deflection_fe`) equals the largest, over
/// the run's time steps, of the summed closed-form influence lines
/// δ(a, x) = b·x·(L² − b² − x²)/(6·EI·L) for x ≤ a (b = L − a; mirrored for x > a),
/// to 1e-9 relative (Hermite elements are exact at the nodes for consistent loads; the
/// probe is a node).
#[test]
fn the_static_reference_of_a_convoy_is_the_largest_summed_influence_line() {
    let (length, ei, probe) = (30.0, 2e11 * 0.048, 12.0);
    let loads = [1.0e5, 1.5e5, 0.8e5];
    let vehicles = loads
        .iter()
        .enumerate()
        .map(|(k, &g)| {
            member(&format!("f{k}"), force(g), Motion::constant(-6.0 * k as f64, 10.0), 1, Direction::Forward)
        })
        .collect();
    let mut m = Model::with_traffic(example1_bridge(None, 4, 20), Traffic { vehicles }, vec![probe]).unwrap();
    m.solver.time_step = 0.01;
    let reference = probe_references(&m)[0];
    let schedule = m.schedule().unwrap();
    let influence = |x: f64| {
        if !(0.0..=length).contains(&x) {
            return 0.0;
        }
        let (a, x) = if x <= probe { (probe, x) } else { (length - probe, length - x) };
        let b = length - a;
        b * x * (length * length - b * b - x * x) / (6.0 * ei * length)
    };
    let expected = (0..schedule.point_count())
        .map(|n| (0..3).map(|j| loads[j] * influence(schedule.wheel_position(n, j))).sum::<f64>())
        .fold(0.0, f64::max);
    let error = (reference.max_deflection_fe - expected).abs() / expected;
    assert!(error < 1e-9, "R_sm (FE) {} against the closed form {expected}: {error:e}", reference.max_deflection_fe);
    // The modal R_sm is the same scan with 4 modes: close, not equal.
    assert!((reference.max_deflection - expected).abs() / expected < 0.02);
}

/// The Monte Carlo block engine with several vehicles multiplies only the non-zero
/// coefficients of the step maps (a vehicle on the approach is coupled to nothing but
/// its own wheels). Its samples equal the single-sample integrator's (`run_once`, the
/// dense maps) to 1e-12 relative, for a convoy of four trucks 20 m apart (most of them
/// off the 30 m deck most of the time) and an oncoming one, spatial and nonstationary.
#[test]
fn the_monte_carlo_engine_with_several_vehicles_equals_single_runs() {
    let truck = || vehicle("truck-5dof", &[]);
    let mut vehicles: Vec<TrafficVehicle> = (0..4)
        .map(|k| member(&format!("t{k}"), truck(), Motion::constant(-20.0 * k as f64, 15.0), 1, Direction::Forward))
        .collect();
    vehicles.push(member("oncoming", truck(), Motion::constant(-5.0, 12.0), 2, Direction::Backward));
    let mut m = Model::with_traffic(example1_bridge(Some(1e9), 4, 10), Traffic { vehicles }, vec![10.0, 15.0]).unwrap();
    m.solver.time_step = 0.005;
    let plan = StepPlan::new(&m).unwrap();
    let references = probe_references(&m);
    for input in [InputModel::Spatial, InputModel::Nonstationary] {
        let road = RandomRoad::new(spectrum_of("poor"), input, 5);
        let mc = vbi::analysis::run_monte_carlo(&m, &plan, &references, &road, 40, &|_| {}).unwrap();
        for s in [0usize, 17, 39] {
            let one = run_once(&m, &plan, &references, &road, s as u64, false).unwrap();
            for p in 0..2 {
                let (a, b) = (mc.per_sample[s].max_dynamic_deflection[p], one.probes[p].max_dynamic_deflection);
                assert!((a - b).abs() <= 1e-12 * b.abs(), "{input:?} sample {s} probe {p}: engine {a} against {b}");
            }
        }
    }
}

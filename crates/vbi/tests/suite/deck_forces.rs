//! Shear at the probes and support reactions (`shear_k`, `reaction_s`, `max_shear`,
//! `max_support_reactions`): the equilibrium of the deck under the wheel forces, the
//! deck couples and its inertia (docs/shear-and-reactions.md).

use std::ops::ControlFlow;

use crate::common::*;
use vbi::analysis::{DeckForceGeometry, HistoryRecorder, ProbeGeometry, RunHistory, probe_references, run_once};
use vbi::bridge::{Bridge, BridgeSpec, DampingModel, SectionProperties, SectionVariation, Segment, Support};
use vbi::model::{LongitudinalForces, Model};
use vbi::road::{CosineBump, ProfileInputs, SmoothRoad, WheelInputGenerator};
use vbi::solve::{Recorder, StepPlan, StepState, simulate};

/// A [`HistoryRecorder`] with deck forces that also keeps the modal accelerations ξ̈
/// of every time point.
struct Keeping {
    inner: HistoryRecorder,
    modal_acceleration: Vec<Vec<f64>>,
}

impl Recorder for Keeping {
    fn record(&mut self, plan: &StepPlan, state: &StepState<'_>) -> ControlFlow<()> {
        self.modal_acceleration.push(state.acceleration[plan.vehicle_dofs..].to_vec());
        self.inner.record(plan, state)
    }
}

/// Run `m` over `road` with the deck forces recorded: the history and ξ̈ per point.
fn run(m: &Model, road: &dyn WheelInputGenerator) -> (StepPlan, RunHistory, Vec<Vec<f64>>) {
    let plan = StepPlan::new(m).unwrap();
    let n = plan.schedule.point_count() * plan.wheels();
    let (mut e, mut r) = (vec![0.0; n], vec![0.0; n]);
    road.generate(&plan.schedule, 0, &mut e, &mut r).unwrap();
    let names = m.vehicle.wheels.iter().map(|w| w.name.clone()).collect();
    let inner = HistoryRecorder::new(ProbeGeometry::new(&m.bridge, &m.probes), names, true)
        .with_deck_forces(DeckForceGeometry::new(&m.bridge, &m.probes));
    let mut rec = Keeping { inner, modal_acceleration: Vec::new() };
    simulate(&plan, &e, &r, &mut rec).unwrap();
    (plan, rec.inner.history, rec.modal_acceleration)
}

/// ∫₀ᴸ m(x)·φᵢ(x)·x^power dx of every mode by a composite 6-point Gauss rule on 400
/// cells per span, from the public evaluation of the modes and the section (an
/// implementation independent of the recorder's element-wise integral).
fn mode_moments(bridge: &Bridge, power: i32) -> Vec<f64> {
    const G: [(f64, f64); 3] = [
        (0.238_619_186_083_196_9, 0.467_913_934_572_691),
        (0.661_209_386_466_264_5, 0.360_761_573_048_138_6),
        (0.932_469_514_203_152, 0.171_324_492_379_170_3),
    ];
    let length = bridge.length();
    let nm = bridge.mode_count();
    let cells = 400 * bridge.support_positions().len();
    let h = length / cells as f64;
    let mut out = vec![0.0; nm];
    let mut phi = vec![0.0; nm];
    for c in 0..cells {
        let mid = (c as f64 + 0.5) * h;
        for (s, w) in G {
            for x in [mid - 0.5 * h * s, mid + 0.5 * h * s] {
                bridge.mode_values(x, &mut phi);
                let m = bridge.section_at(x).mass_per_length;
                for i in 0..nm {
                    out[i] += 0.5 * h * w * m * phi[i] * x.powi(power);
                }
            }
        }
    }
    out
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// (position, downward force) of the wheels on the deck at point `n`.
fn deck_wheels(m: &Model, plan: &StepPlan, h: &RunHistory, n: usize) -> Vec<(f64, f64)> {
    let length = m.bridge.length();
    (0..plan.wheels())
        .map(|j| (plan.schedule.wheel_position(n, j), h.contact_force[j][n]))
        .filter(|(x, _)| (0.0..=length).contains(x))
        .collect()
}

/// Static limit (closed form of statics): a 100 kN force crawling at 0.1 m/s over the
/// simply supported Example 1 span (L = 30 m) loads the supports with P(L − x)/L and
/// P·x/L, and the shear just left of a probe at a is the shear influence line:
/// −P·x/L for a force left of the probe, P(L − x)/L right of it (the jump P as it
/// passes). What remains is the deck's inertia: at a crawl the quasi-static part is
/// of order (πv/L)²/ω₁² ≈ 1e-6 of P, and the free vibration the entering force starts
/// has an inertia force of order α·π⁴/48 ≈ 2.4e-3·P (α = πv/(ω₁L) = 1.2e-3), which
/// decays as e^(−ζω₁t): by x = 3 m (t = 30 s, ζω₁t ≈ 5) to below 1e-5. Tolerances: 2.4e-3·P
/// while the force is on the first 3 m, 1e-5·P beyond (measured 9.0e-4 and 5.0e-6).
/// Rigid supports: on bearings the force steps onto a moving support and starts a
/// bearing bounce that is not a crawl (0.6·P on soft 1e8 N/m bearings); the
/// statically determinate span on bearings is checked by its moment balance below.
#[test]
fn crawling_force_gives_the_static_reactions_and_shear_influence_line() {
    let p = 1e5;
    let (length, probes) = (30.0, [7.5, 15.0, 22.0]);
    {
        let bridge = example1_bridge(None, 3, 20);
        let m = model(bridge, vehicle("moving-force", &[("load", p)]), constant(0.1), 0.05, probes.to_vec());
        let smooth = ProfileInputs { profile: SmoothRoad, label: "smooth".into() };
        let (plan, h, _) = run(&m, &smooth);
        // [entry (x < 3 m), the rest] × [reactions, shear]
        let mut worst = [[0.0f64; 2]; 2];
        for n in 0..h.time.len() {
            let x = plan.schedule.wheel_position(n, 0);
            if !(0.0..=length).contains(&x) {
                continue;
            }
            let w = &mut worst[usize::from(x >= 3.0)];
            w[0] = w[0].max((h.reaction[0][n] - p * (length - x) / length).abs() / p);
            w[0] = w[0].max((h.reaction[1][n] - p * x / length).abs() / p);
            for (k, &a) in probes.iter().enumerate() {
                let line = if x < a { -p * x / length } else { p * (length - x) / length };
                w[1] = w[1].max((h.shear[k][n] - line).abs() / p);
            }
        }
        println!(
            "reactions, shear within {:.2e}, {:.2e} of P at entry, {:.2e}, {:.2e} beyond 3 m",
            worst[0][0], worst[0][1], worst[1][0], worst[1][1]
        );
        assert!(worst[0].iter().all(|&e| e <= 2.4e-3), "at entry: {:?}", worst[0]);
        assert!(worst[1].iter().all(|&e| e <= 1e-5), "beyond 3 m: {:?}", worst[1]);
    }
}

/// The models of the conservation checks: a truck braking on Example 1 on its 1e9 N/m
/// bearings with every longitudinal force on (load transfer, 1.2 m surface offset: the
/// deck couples), over a 2 cm cosine bump; and the same truck on Example 2 (three
/// continuous spans, rigid supports), accelerating.
fn conservation_models() -> Vec<(&'static str, Model)> {
    let forces = LongitudinalForces { load_transfer: true, surface_offset: 1.2, ..Default::default() };
    let with = |bridge: Bridge, motion, probes: Vec<f64>| {
        vbi::builder::ModelBuilder::new(bridge)
            .vehicle(vehicle("truck-5dof", &[]))
            .motion(motion)
            .time_step(0.005)
            .probes(probes)
            .longitudinal(forces)
            .build()
            .unwrap()
    };
    let braking = vbi::motion::Motion {
        start: 0.0,
        initial_speed: 20.0,
        law: vbi::motion::SpeedLaw::Braking { position: 5.0, deceleration: 5.0, rise_time: 0.3 },
    };
    // Several vehicles (docs/traffic.md): a braking truck, a follower 25 m behind it,
    // and an oncoming truck braking the other way (its couples change sign).
    let traffic = {
        use vbi::traffic::{Direction, Traffic, TrafficVehicle};
        let truck = |name: &str, motion, lane, direction| TrafficVehicle {
            name: name.into(),
            vehicle: vehicle("truck-5dof", &[]),
            motion,
            lane,
            direction,
            longitudinal: forces,
        };
        let oncoming = vbi::motion::Motion {
            start: 0.0,
            initial_speed: 15.0,
            law: vbi::motion::SpeedLaw::Braking { position: 8.0, deceleration: 4.0, rise_time: 0.2 },
        };
        let vehicles = vec![
            truck("lead", braking, 1, Direction::Forward),
            truck("follower", vbi::motion::Motion::constant(-25.0, 10.0), 1, Direction::Forward),
            truck("oncoming", oncoming, 2, Direction::Backward),
        ];
        let mut m =
            Model::with_traffic(example1_bridge(Some(1e9), 3, 20), Traffic { vehicles }, vec![7.5, 15.0]).unwrap();
        m.longitudinal.surface_offset = forces.surface_offset;
        m
    };
    vec![
        ("example 1, braking", with(example1_bridge(Some(1e9), 3, 20), braking, vec![7.5, 15.0])),
        (
            "example 2, accelerating",
            with(
                Bridge::build(&vbi::bridge::paper::example2_spec()).unwrap(),
                accelerating(10.0, 3.0),
                vec![10.0, 20.0, 30.0],
            ),
        ),
        ("example 1, three trucks, one backward", traffic),
    ]
}

/// Conservation (vertical equilibrium of the whole deck, d'Alembert): at every time
/// point Σ_s R_s = Σ_j P_j + ∫₀ᴸ m·ÿ dx, the contact forces of the wheels on the deck
/// and the deck's inertia (ÿ = Σ φᵢ·ξ̈ᵢ, up), the integral by an independent composite
/// Gauss rule. The reactions come from static solves of the FE deck under these loads,
/// so they balance them to the rounding of the solve (refined once): tolerance 1e-9 of
/// the largest reaction (measured 5e-14 and 2e-12).
#[test]
fn reactions_balance_the_wheel_forces_and_the_deck_inertia() {
    for (what, m) in conservation_models() {
        let bump =
            ProfileInputs { profile: CosineBump { center: 12.0, length: 0.5, height: 0.02 }, label: "bump".into() };
        let (plan, h, acc) = run(&m, &bump);
        let mass = mode_moments(&m.bridge, 0);
        let peak = h.reaction.iter().flatten().fold(0.0f64, |a, r| a.max(r.abs()));
        let mut worst = 0.0f64;
        for n in 0..h.time.len() {
            let wheels: f64 = deck_wheels(&m, &plan, &h, n).iter().map(|w| w.1).sum();
            let inertia = dot(&mass, &acc[n]);
            let sum: f64 = h.reaction.iter().map(|r| r[n]).sum();
            worst = worst.max((sum - wheels - inertia).abs());
        }
        println!("{what}: |ΣR − ΣP − ∫mÿ| ≤ {:.3e} of the peak reaction {peak:.4e} N", worst / peak);
        assert!(worst <= 1e-9 * peak, "{what}: {worst} N against {peak} N");
    }
}

/// Consistency on a statically determinate deck: Example 1 on its 1e9 N/m bearings
/// with a braking truck over a bump (the case above) must satisfy the moment balance
/// about the left support too, which the vertical balance does not test:
/// R₂·L = Σ P_j·x_j + ∫ m·ÿ·x dx − Σ C_j, C_j the deck couples (counter-clockwise), at
/// every point; tolerance 1e-9 of the peak of R₂·L. The bearings' stiffness does not
/// enter: two supports leave nothing to compatibility.
#[test]
fn reactions_of_one_span_on_bearings_satisfy_the_moment_balance() {
    for (what, m) in conservation_models().into_iter().filter(|(_, m)| m.bridge.support_positions().len() == 2) {
        let bump =
            ProfileInputs { profile: CosineBump { center: 12.0, length: 0.5, height: 0.02 }, label: "bump".into() };
        let (plan, h, acc) = run(&m, &bump);
        assert!(!plan.deck_couple.is_empty(), "the deck couples are on");
        let length = m.bridge.length();
        let first_moment = mode_moments(&m.bridge, 1);
        let (mut worst, mut peak) = (0.0f64, 0.0f64);
        for n in 0..h.time.len() {
            let mut right = dot(&first_moment, &acc[n]);
            for j in 0..plan.wheels() {
                let x = plan.schedule.wheel_position(n, j);
                if (0.0..=length).contains(&x) {
                    // The couple of the wheel's vehicle: its acceleration along +x.
                    let v = plan.schedule.vehicle_of(j);
                    let accel = plan.schedule.vehicle_acceleration(n, v) * plan.schedule.vehicle_direction(v);
                    right += h.contact_force[j][n] * x - accel * plan.deck_couple[j];
                }
            }
            peak = peak.max(right.abs());
            worst = worst.max((h.reaction[1][n] * length - right).abs());
        }
        println!("{what}: moment balance about the left bearing within {:.3e} of {peak:.4e} N·m", worst / peak);
        assert!(worst <= 1e-9 * peak, "{what}: {worst} N·m against {peak} N·m");
    }
}

/// Consistency on a statically indeterminate deck (Clapeyron's three-moment equation;
/// e.g. Timoshenko & Young, *Theory of Structures*, 1965, §9.3): two equal uniform 20 m
/// spans on rigid supports, a 100 kN force at a in span 1 gives M_B = −P·a(L² − a²)/(4L²),
/// R_A = (P(L − a) + M_B)/L, R_C = M_B/L (uplift) and R_B = P − R_A − R_C. Crawling at
/// 0.1 m/s over span 1, the reactions follow these to the inertia of the crawl, with the
/// tolerances and reasons of the simply supported case (2.4e-3·P on the first 3 m, 1e-5·P
/// beyond); the Hermite FE reactions of a uniform beam are exact.
#[test]
fn continuous_beam_reactions_follow_the_three_moment_equation() {
    let (l, p) = (20.0, 1e5);
    let spec = BridgeSpec {
        spans: vec![l, l],
        segments: vec![Segment {
            from: 0.0,
            to: 2.0 * l,
            section: SectionVariation::Uniform(SectionProperties { flexural_rigidity: 2e9, mass_per_length: 1000.0 }),
        }],
        supports: vec![Support::default(); 3],
        elements_per_span: 20,
        modes: 4,
        damping: DampingModel::Rayleigh { ratio: 0.02 },
    };
    let bridge = Bridge::build(&spec).unwrap();
    let m = model(bridge, vehicle("moving-force", &[("load", p)]), constant(0.1), 0.05, vec![10.0, 30.0]);
    let smooth = ProfileInputs { profile: SmoothRoad, label: "smooth".into() };
    let (plan, h, _) = run(&m, &smooth);
    let mut worst = [0.0f64; 2];
    for n in 0..h.time.len() {
        let a = plan.schedule.wheel_position(n, 0);
        if !(0.0..=l).contains(&a) {
            continue;
        }
        let worst = &mut worst[usize::from(a >= 3.0)];
        let mb = -p * a * (l * l - a * a) / (4.0 * l * l);
        let ra = (p * (l - a) + mb) / l;
        let rc = mb / l;
        let rb = p - ra - rc;
        for (s, exact) in [ra, rb, rc].into_iter().enumerate() {
            *worst = worst.max((h.reaction[s][n] - exact).abs() / p);
        }
    }
    println!(
        "two-span reactions within {:.2e}·P at entry, {:.2e}·P beyond 3 m of the three-moment equation",
        worst[0], worst[1]
    );
    assert!(worst[0] <= 2.4e-3 && worst[1] <= 1e-5, "{worst:?}");
}

/// The report's extremes are the histories' extremes: `max_shear` the largest |V| of
/// each probe, `max_support_reactions` the largest R of each support (exact: the same
/// numbers), on Example 2 with a truck.
#[test]
fn reported_extremes_are_those_of_the_histories() {
    let (_, m) = conservation_models().remove(1);
    let plan = StepPlan::new(&m).unwrap();
    let smooth = ProfileInputs { profile: SmoothRoad, label: "smooth".into() };
    let report = run_once(&m, &plan, &probe_references(&m), &smooth, 0, true).unwrap();
    let h = &report.history;
    assert_eq!(report.max_support_reactions.len(), 4);
    for (s, r) in h.reaction.iter().enumerate() {
        assert_eq!(report.max_support_reactions[s], r.iter().copied().fold(f64::NEG_INFINITY, f64::max));
    }
    for (k, v) in h.shear.iter().enumerate() {
        assert_eq!(report.probes[k].max_shear, v.iter().fold(0.0f64, |a, v| a.max(v.abs())));
    }
    let quiet = run_once(&m, &plan, &probe_references(&m), &smooth, 0, false).unwrap();
    assert_eq!(quiet.max_support_reactions, report.max_support_reactions);
    assert!(quiet.history.shear.is_empty());
}

/// The static deflection beside the dynamic one (`static_deflection_k`): at each point
/// Σ_j G_j·δ(x_p, x_j) over the wheels on the deck, δ the modal static flexibility of
/// R_sm ([`Bridge::modal_static_deflection`]); the same sums in another order, so to
/// 1e-12 of R_sm; and its largest value is R_sm up to R_sm's 1 cm scan of positions
/// (the time grid is another sampling of the same curve: 1e-4 relative).
#[test]
fn static_deflection_is_the_crawl_response_behind_r_sm() {
    let (_, m) = conservation_models().remove(0);
    let plan = StepPlan::new(&m).unwrap();
    let smooth = ProfileInputs { profile: SmoothRoad, label: "smooth".into() };
    let report = run_once(&m, &plan, &probe_references(&m), &smooth, 0, true).unwrap();
    let h = &report.history;
    let loads = &plan.static_loads;
    for (k, probe) in report.probes.iter().enumerate() {
        let r_sm = probe.reference.max_deflection;
        for n in 0..h.time.len() {
            let expected: f64 = (0..plan.wheels())
                .map(|j| {
                    loads[j] * m.bridge.modal_static_deflection(probe.position, plan.schedule.wheel_position(n, j))
                })
                .sum();
            assert!((h.static_deflection[k][n] - expected).abs() <= 1e-12 * r_sm, "probe {k}, point {n}");
        }
        let peak = h.static_deflection[k].iter().copied().fold(f64::NEG_INFINITY, f64::max);
        println!("probe {k}: largest static deflection {peak:.6e} m, R_sm {r_sm:.6e} m");
        assert!(peak <= r_sm * (1.0 + 1e-12) && peak >= r_sm * (1.0 - 1e-4), "{peak} against {r_sm}");
    }
}

/// The banded solver path (large bridges) gives the dense path's reactions: a 6-span
/// viaduct with soft bearings at both ends, built both ways. Per unit force, the reaction
/// influence lines agree to 1e-10 (two factorizations of one K, each refined once) and
/// sum to 1 to 1e-12 at every point (vertical equilibrium of a unit load); the reactions
/// of each mode's inertia agree to 1e-9 of their largest (the modes themselves agree to
/// the eigen-solvers' tolerance, far below).
#[test]
fn banded_and_dense_bridges_give_the_same_reactions() {
    use vbi::bridge::EigenSolver;
    let spans = 6;
    let mut supports = vec![Support::default(); spans + 1];
    supports[0].vertical_stiffness = Some(5e8);
    supports[spans].vertical_stiffness = Some(5e8);
    let spec = BridgeSpec {
        spans: vec![30.0; spans],
        segments: vec![Segment {
            from: 0.0,
            to: 30.0 * spans as f64,
            section: SectionVariation::Uniform(SectionProperties { flexural_rigidity: 9.6e9, mass_per_length: 1.5e4 }),
        }],
        supports,
        elements_per_span: 20,
        modes: 6,
        damping: DampingModel::default(),
    };
    let banded = Bridge::build_with_solver(&spec, EigenSolver::Banded).unwrap().deck_equilibrium();
    let dense = Bridge::build_with_solver(&spec, EigenSolver::Dense).unwrap().deck_equilibrium();
    let (mut worst_pair, mut worst_sum) = (0.0f64, 0.0f64);
    for k in 0..=1800 {
        let x = 0.1 * k as f64 + 0.037 * (k % 3) as f64;
        let mut sum = 0.0;
        for s in 0..=spans {
            let (b, d) = (banded.reaction_per_force(s, x), dense.reaction_per_force(s, x));
            worst_pair = worst_pair.max((b - d).abs());
            sum += b;
        }
        if x <= 180.0 {
            worst_sum = worst_sum.max((sum - 1.0).abs());
        }
    }
    println!("banded − dense {worst_pair:.2e}, |Σ R − 1| {worst_sum:.2e} per unit force");
    assert!(worst_pair <= 1e-10 && worst_sum <= 1e-12, "{worst_pair}, {worst_sum}");
    for s in 0..=spans {
        let (b, d) = (banded.reaction_per_modal_acceleration(s), dense.reaction_per_modal_acceleration(s));
        let peak = d.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        for (i, (b, d)) in b.iter().zip(d).enumerate() {
            assert!((b - d).abs() <= 1e-9 * peak, "support {s}, mode {i}: {b} against {d}");
        }
    }
}

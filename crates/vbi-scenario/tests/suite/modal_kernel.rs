//! The modal step kernel (`solver.kernel = "modal"`, crates/vbi/src/solve/modal.rs)
//! against the dense one (`"dense"`), on every built-in example and on a 10-span
//! viaduct with 30 modes.
//!
//! Reference: the dense kernel, which applies the exact LU-factored Newmark map of each
//! step (verified against closed forms and the paper in the core suite). The modal
//! kernel solves the same linear system by the Woodbury identity, so the two must agree
//! to round-off. Tolerances: R_dm 1e-12 relative and I 1e-12 absolute (the issue asks
//! for "about 1e-12 relative on R_dm"); whole histories 1e-11 of their largest
//! magnitude (round-off of either kernel accumulates over the 2000-step runs: measured
//! up to 1.7e-12 on Example 3's vehicle DOFs); Monte Carlo statistics 1e-10 relative.

use vbi::Simulation;
use vbi::analysis::CovarianceSettings;
use vbi::model::StepKernel;
use vbi::simulation::MonteCarloOptions;
use vbi::solve::StepPlan;
use vbi_scenario::parse_scenario_with_overrides;

/// The built-in examples, and the bench's 10-span viaduct with 30 modes.
fn scenarios() -> Vec<(String, String)> {
    let mut out: Vec<(String, String)> = ["example1", "example1_smooth", "example2", "example3", "example4"]
        .iter()
        .map(|name| (name.to_string(), vbi_scenario::read_source(name).expect("built-in").text))
        .collect();
    out.push(("viaduct10".into(), VIADUCT10.into()));
    out
}

/// The bench's 10-span viaduct (crates/vbi-cli/src/commands/bench.rs), 100 m shorter
/// run: the truck crosses 4 spans only (`run_length`-independent: the deck is 300 m).
/// Equilibrium entry, as the tolerances below were measured (the kernels' agreement is
/// the point, not the entry; a stationary entry, the default on this road since issue
/// 27, gives sample 31 a moment I of −0.0082 whose 1.3e-12 gap is 1.5e-10 relative).
const VIADUCT10: &str = "name = \"viaduct10\"\n[bridge]\nspans = [30.0, 30.0, 30.0, 30.0, 30.0, 30.0, 30.0, 30.0, 30.0, 30.0]\n\
flexural_rigidity = 9.6e9\nmass_per_length = 1.5e4\nmodes = 30\nelements_per_span = 20\n\
damping = { ratio = 0.02, kind = \"rayleigh\" }\n[vehicle]\nmodel = \"truck-5dof\"\nentry_state = \"equilibrium\"\n[motion]\ninitial_speed = 25.0\n\
[output]\nprobes = [45.0, 165.0]\n[road]\nclass = \"poor\"\ninput = \"spatial\"\n";

fn simulation(name: &str, text: &str, kernel: &str, extra: &[(&str, toml::Value)]) -> Simulation {
    let mut overrides = vec![("solver.kernel".to_string(), toml::Value::String(kernel.into()))];
    overrides.extend(extra.iter().map(|(k, v)| (k.to_string(), v.clone())));
    let spec = parse_scenario_with_overrides(text, name, &overrides).unwrap_or_else(|e| panic!("{}", e.render_plain()));
    spec.build().unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// Largest |a − b| over the largest |a| of two equally long histories.
fn relative_gap(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    let scale = a.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let gap = a.iter().zip(b).fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    if scale == 0.0 { gap } else { gap / scale }
}

/// The largest gaps (history, R_dm), after asserting their tolerances.
fn assert_histories_agree(name: &str, dense: &Simulation, modal: &Simulation, sample: u64) -> (f64, f64) {
    assert_eq!(dense.plan().kernel(), StepKernel::Dense, "{name}");
    assert_eq!(modal.plan().kernel(), StepKernel::Modal, "{name}");
    let (a, b) = (dense.run(sample).unwrap(), modal.run(sample).unwrap());
    let (ha, hb) = (&a.history, &b.history);
    assert_eq!(ha.dofs.len(), hb.dofs.len(), "{name}");
    let mut worst = (0.0f64, 0.0f64);
    for (k, (x, y)) in ha.dofs.iter().zip(&hb.dofs).enumerate() {
        let gap = relative_gap(x, y);
        assert!(gap < 1e-11, "{name}: DOF {k} differs by {gap:.2e} of its largest value");
        worst.0 = worst.0.max(gap);
    }
    for (x, y) in ha.deflection.iter().zip(&hb.deflection).chain(ha.contact_force.iter().zip(&hb.contact_force)) {
        let gap = relative_gap(x, y);
        assert!(gap < 1e-11, "{name}: a deflection or contact-force history differs by {gap:.2e}");
        worst.0 = worst.0.max(gap);
    }
    for (p, q) in a.probes.iter().zip(&b.probes) {
        let gap = (p.max_dynamic_deflection - q.max_dynamic_deflection).abs() / p.max_dynamic_deflection.abs();
        assert!(gap < 1e-12, "{name}: R_dm differs by {gap:.2e}");
        assert!(
            (p.impact_factor - q.impact_factor).abs() < 1e-12,
            "{name}: I {} against {}",
            p.impact_factor,
            q.impact_factor
        );
        worst.1 = worst.1.max(gap);
    }
    eprintln!("{name}: largest history gap {:.2e}, R_dm gap {:.2e}", worst.0, worst.1);
    worst
}

#[test]
fn modal_kernel_reproduces_the_dense_histories_of_every_example() {
    for (name, text) in scenarios() {
        let dense = simulation(&name, &text, "dense", &[]);
        let modal = simulation(&name, &text, "modal", &[]);
        assert_histories_agree(&name, &dense, &modal, 3);
    }
}

/// Unilateral tyres (the lanes in flight take the dense pattern maps in both kernels),
/// braking with the paper's slope terms and a deck couple (the modal kernel's slope
/// rows and load response), and a moving-force vehicle (no tyre coupling at all).
#[test]
fn modal_kernel_reproduces_contact_slope_terms_and_moving_forces() {
    let example3 = vbi_scenario::read_source("example3").unwrap().text;
    let example1 = vbi_scenario::read_source("example1").unwrap().text;
    let cases: Vec<(&str, &str, Vec<(&str, toml::Value)>)> = vec![
        (
            "example3 unilateral",
            &example3,
            vec![("vehicle.contact", "unilateral".into()), ("road.class", "poor".into())],
        ),
        (
            "example3 slope terms and couple",
            &example3,
            vec![("vehicle.slope_inertia", true.into()), ("bridge.surface_offset", 0.6.into())],
        ),
        ("example1 moving force", &example1, vec![("vehicle.model", "moving-force".into())]),
    ];
    for (name, text, extra) in cases {
        let dense = simulation(name, text, "dense", &extra);
        let modal = simulation(name, text, "modal", &extra);
        assert_histories_agree(name, &dense, &modal, 5);
    }
}

/// Monte Carlo statistics of both kernels agree; the modal kernel's are the same bits
/// on 1 and 2 threads (each sample is a pure function of its index).
#[test]
fn modal_kernel_monte_carlo_agrees_and_is_thread_count_independent() {
    for (name, text) in scenarios().into_iter().filter(|(n, _)| n != "example1_smooth") {
        let dense = simulation(&name, &text, "dense", &[]);
        let modal = simulation(&name, &text, "modal", &[]);
        let options = MonteCarloOptions::default();
        let a = dense.monte_carlo(130, &options).unwrap();
        let b = modal.monte_carlo(130, &options).unwrap();
        for (p, q) in a.probes.iter().zip(&b.probes) {
            for (x, y) in [
                (p.impact_factor.mean, q.impact_factor.mean),
                (p.impact_factor.std, q.impact_factor.std),
                (p.max_dynamic_deflection.mean, q.max_dynamic_deflection.mean),
            ] {
                assert!((x - y).abs() <= 1e-10 * x.abs().max(1e-3), "{name}: {x} against {y}");
            }
        }
        let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
        let two = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
        let c = one.install(|| modal.monte_carlo(130, &options).unwrap());
        let d = two.install(|| modal.monte_carlo(130, &options).unwrap());
        for (x, y) in c.per_sample.iter().zip(&d.per_sample) {
            let bits = |v: &[f64]| v.iter().map(|f| f.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&x.impact_factor), bits(&y.impact_factor), "{name}: sample {}", x.index);
        }
    }
}

/// The covariance propagation of a modal plan (its dense maps built on demand) is the
/// dense plan's.
#[test]
fn covariance_on_a_modal_plan_equals_the_dense_plan() {
    let text = vbi_scenario::read_source("example1").unwrap().text;
    let dense = simulation("example1", &text, "dense", &[]);
    let modal = simulation("example1", &text, "modal", &[]);
    let settings = CovarianceSettings::default();
    let (a, b) = (dense.covariance(&settings).unwrap(), modal.covariance(&settings).unwrap());
    for (x, y) in a.std_deflection.iter().zip(&b.std_deflection).chain(a.mean_deflection.iter().zip(&b.mean_deflection))
    {
        assert_eq!(x, y, "the on-demand dense maps are the stored ones, bit for bit");
    }
}

/// `auto` takes the modal kernel where its count of multiply-adds is lower: the viaduct
/// (35 DOFs) and not Example 1 (8 DOFs).
#[test]
fn auto_kernel_chooses_by_cost() {
    let example1 = vbi_scenario::read_source("example1").unwrap().text;
    assert_eq!(simulation("example1", &example1, "auto", &[]).plan().kernel(), StepKernel::Dense);
    let viaduct = simulation("viaduct10", VIADUCT10, "auto", &[]);
    assert_eq!(viaduct.plan().kernel(), StepKernel::Modal);
    let (dense, modal) = viaduct.plan().kernel_costs();
    assert!(modal < 0.5 * dense, "{modal} against {dense}");
    // The estimate of the modal plan's memory is at least what it holds.
    let plan: &StepPlan = viaduct.plan();
    let (estimate, _) = StepPlan::estimate_for(viaduct.model()).unwrap();
    let held = plan.modal_steps().unwrap().bytes() as f64;
    assert!(estimate >= held, "estimate {estimate} B below the {held} B held");
}

/// The Monte Carlo engine's fused sweep (monte_carlo/modal_sweep.rs: pass 2, the
/// Newmark update and the observation in one pass over the modes, the contact forces
/// from the kernel's own sums) against two references on the viaduct, whose Poor road
/// lifts a wheel in most samples (so the lift-off counts and times are exercised):
/// - the separate passes, which the engine runs with a third probe (the sweep has
///   versions for one and two probes only). The state and the probes' values are the
///   same operations in the same order, so the deflections are the same bits; the
///   contact forces come from another grouping of the same sums, so the smallest force
///   agrees to round-off (1e-12 of the heavier axle's static load).
/// - the dense kernel: every per-sample value within the Monte Carlo tolerance (1e-10
///   relative; forces 1e-10 of the static load), the lift-off counts and first times
///   equal, and the envelope within 1e-10 of its largest mean.
///
/// Twice: with the truck's undamped tyres (its defaults), and with tyre damping
/// (ctf = ctr = 3 kN·s/m), which brings in the σ_j terms of the forces and of pass 1.
#[test]
fn fused_sweep_agrees_with_the_separate_passes_and_the_dense_kernel() {
    check_fused_sweep(&[]);
    check_fused_sweep(&[("vehicle.parameters.ctf", 3.0e3.into()), ("vehicle.parameters.ctr", 3.0e3.into())]);
}

fn check_fused_sweep(extra: &[(&str, toml::Value)]) {
    let three_probes = VIADUCT10.replace("probes = [45.0, 165.0]", "probes = [45.0, 165.0, 255.0]");
    assert_ne!(three_probes, VIADUCT10);
    let fused = simulation("viaduct10", VIADUCT10, "modal", extra);
    let separate = simulation("viaduct10", &three_probes, "modal", extra);
    let dense = simulation("viaduct10", VIADUCT10, "dense", extra);
    let damped = fused.plan().tyre_damping.iter().any(|&c| c != 0.0);
    assert_eq!(damped, !extra.is_empty(), "the overrides give the tyres damping");
    let options = MonteCarloOptions::default();
    let samples = 70; // two blocks, the second partial
    let (f, s, d) = (
        fused.monte_carlo(samples, &options).unwrap(),
        separate.monte_carlo(samples, &options).unwrap(),
        dense.monte_carlo(samples, &options).unwrap(),
    );
    let load = fused.plan().static_loads.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let lifted = f.per_sample.iter().filter(|x| x.lifted_off).count();
    assert!(lifted > samples / 2, "only {lifted} of {samples} samples lift a wheel: the test would not see the counts");
    for ((a, b), c) in f.per_sample.iter().zip(&s.per_sample).zip(&d.per_sample) {
        let i = a.index;
        for p in 0..2 {
            assert_eq!(a.max_dynamic_deflection[p].to_bits(), b.max_dynamic_deflection[p].to_bits(), "sample {i}");
            assert_eq!(a.impact_factor[p].to_bits(), b.impact_factor[p].to_bits(), "sample {i}");
            assert_eq!(a.moment_impact_factor[p].to_bits(), b.moment_impact_factor[p].to_bits(), "sample {i}");
            for (x, y) in [
                (a.max_dynamic_deflection[p], c.max_dynamic_deflection[p]),
                (a.moment_impact_factor[p], c.moment_impact_factor[p]),
            ] {
                assert!((x - y).abs() <= 1e-10 * x.abs(), "sample {i}: {x} against the dense {y}");
            }
            let (x, y) = (a.impact_factor[p], c.impact_factor[p]);
            assert!((x - y).abs() <= 1e-10, "sample {i}: I {x} against the dense {y}");
        }
        let gap = (a.min_contact_force - b.min_contact_force).abs();
        assert!(
            gap <= 1e-12 * load,
            "sample {i}: smallest force {} against {}",
            a.min_contact_force,
            b.min_contact_force
        );
        let gap = (a.min_contact_force - c.min_contact_force).abs();
        assert!(
            gap <= 1e-10 * load,
            "sample {i}: smallest force {} against the dense {}",
            a.min_contact_force,
            c.min_contact_force
        );
        for other in [b, c] {
            assert_eq!(a.lifted_off, other.lifted_off, "sample {i}");
            assert_eq!(a.lift_off_points, other.lift_off_points, "sample {i}");
            assert_eq!(a.first_lift_off_time, other.first_lift_off_time, "sample {i}");
        }
    }
    for (p, (a, b)) in f.envelope_mean.iter().zip(&d.envelope_mean).enumerate() {
        let scale = a.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        for (x, y) in a.iter().zip(b).chain(f.envelope_std[p].iter().zip(&d.envelope_std[p])) {
            assert!((x - y).abs() <= 1e-10 * scale, "probe {p}: envelope {x} against the dense {y}");
        }
    }
}

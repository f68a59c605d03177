//! `vbi::Simulation`, the library entry point: it gives exactly what the analysis
//! functions give on the same model and road, and its progress callback can cancel.

use std::ops::ControlFlow;

use vbi::analysis::{probe_references, run_monte_carlo, run_once};
use vbi::bridge::{Bridge, paper};
use vbi::model::Model;
use vbi::motion::{Motion, SpeedLaw};
use vbi::road::inputs::{InputModel, RandomRoad};
use vbi::road::spectrum::{RoadClass, RoadSpectrum};
use vbi::simulation::MonteCarloOptions;
use vbi::solve::StepPlan;
use vbi::vehicle::VehicleKind;
use vbi::{Road, Simulation, VbiError};

fn example1() -> Model {
    let bridge = Bridge::build(&paper::example1_spec(Some(1e9))).unwrap();
    let truck = VehicleKind::Truck5Dof.defaults().build().unwrap();
    let motion =
        Motion { start: 0.0, initial_speed: 10.0, law: SpeedLaw::Uniform { acceleration: 4.0, max_speed: None } };
    Model::new(bridge, truck, motion, vec![15.0])
}

/// Same model, same road: the same numbers, bit for bit, as `run_once` and
/// `run_monte_carlo` (the object only owns what those functions were handed).
#[test]
fn simulation_gives_what_the_analysis_functions_give() {
    let model = example1();
    assert!(model.longitudinal.load_transfer, "Model::new has the scenario's default: load transfer for the truck");
    let road = RandomRoad::new(RoadSpectrum::iso_class(RoadClass::C), InputModel::Spatial, 4);
    let simulation = Simulation::new(model.clone(), Road::Random(road.clone())).unwrap();
    let plan = StepPlan::new(&model).unwrap();
    let references = probe_references(&model);
    assert_eq!(simulation.run(3).unwrap(), run_once(&model, &plan, &references, &road, 3, true).unwrap());
    let mc = simulation.monte_carlo(300, &MonteCarloOptions::default()).unwrap();
    assert_eq!(mc, run_monte_carlo(&model, &plan, &references, &road, 300, &|_| {}).unwrap());
}

/// A progress callback that answers Break cancels the run: it ends with `Interrupted`
/// before all samples are done (checked between groups of 4096 samples).
#[test]
fn progress_callback_cancels_a_monte_carlo_run() {
    let road = RandomRoad::new(RoadSpectrum::iso_class(RoadClass::B), InputModel::Nonstationary, 1);
    let simulation = Simulation::new(example1(), Road::Random(road)).unwrap();
    let seen = std::sync::atomic::AtomicUsize::new(0);
    let stop = |n: usize| {
        seen.fetch_add(n, std::sync::atomic::Ordering::Relaxed);
        ControlFlow::Break(())
    };
    let result = simulation.monte_carlo(20_000, &MonteCarloOptions { progress: Some(&stop) });
    assert_eq!(result.unwrap_err(), VbiError::Interrupted);
    assert!(seen.load(std::sync::atomic::Ordering::Relaxed) < 20_000);
    assert!(simulation.covariance(&Default::default()).is_ok());
    let smooth = Simulation::new(example1(), Road::Smooth).unwrap();
    assert!(smooth.covariance(&Default::default()).is_err(), "covariance needs a random road");
}

/// A step plan used with a model it was not built from is refused (`PlanMismatch`)
/// by every analysis that takes `(model, plan)`, instead of running the wrong maps.
#[test]
fn a_plan_from_another_model_is_refused() {
    use crate::common;
    use vbi::analysis::covariance::{CovarianceSettings, propagate_covariance};
    use vbi::solve::StepPlan;

    let bridge = common::example1_bridge(Some(1e9), 3, 20);
    let base = common::model(bridge, common::vehicle("quarter-car", &[]), common::constant(20.0), 0.005, vec![15.0]);
    let plan = StepPlan::new(&base).unwrap();
    let road = RandomRoad::new(crate::common::spectrum_of("C"), InputModel::Nonstationary, 1);
    let references = probe_references(&base);
    run_once(&base, &plan, &references, &road, 0, false).expect("the plan's own model runs");

    let mut faster = base.clone();
    faster.motion.initial_speed = 25.0;
    let mut finer = base.clone();
    finer.solver.time_step = 0.004;
    let mut stiffer = base.clone();
    stiffer.vehicle.stiffness *= 1.01;
    let mut heavier_truck = base.clone();
    heavier_truck.vehicle = common::vehicle("half-car", &[]);
    let cases = [(faster, "steps"), (finer, "time step"), (stiffer, "fingerprint"), (heavier_truck, "DOFs")];
    for (other, what) in cases {
        let references = probe_references(&other);
        let is_mismatch = |e: VbiError| matches!(e, VbiError::PlanMismatch { what: w, .. } if w == what);
        assert!(is_mismatch(run_once(&other, &plan, &references, &road, 0, false).unwrap_err()), "{what}");
        assert!(is_mismatch(run_monte_carlo(&other, &plan, &references, &road, 3, &|_| {}).unwrap_err()), "{what}");
        let settings = CovarianceSettings::default();
        assert!(is_mismatch(propagate_covariance(&other, &plan, &references, &road, &settings).unwrap_err()), "{what}");
    }
    // Probes are not part of the plan: moving them is fine.
    let mut moved = base.clone();
    moved.probes = vec![7.5];
    run_once(&moved, &plan, &probe_references(&moved), &road, 0, false).expect("probes may differ");
}

/// The model's step count, schedule and wheel path are the plan's, worked out without
/// building it; the memory estimate follows the `StepOperator` layout.
#[test]
fn model_step_count_path_and_plan_estimate_agree_with_the_plan() {
    use crate::common;
    use vbi::solve::StepPlan;

    let bridge = common::example1_bridge(Some(1e9), 3, 20);
    let m =
        common::model(bridge, common::vehicle("truck-5dof", &[]), common::accelerating(10.0, 1.5), 0.005, vec![15.0]);
    let plan = StepPlan::new(&m).unwrap();
    assert_eq!(m.step_count().unwrap(), plan.steps());
    assert_eq!(m.schedule().unwrap(), plan.schedule);
    assert_eq!(m.wheel_path_extent().unwrap(), plan.schedule.path_extent());
    let (bytes, steps) = StepPlan::estimate_for(&m).unwrap();
    assert_eq!(steps, plan.steps() as f64);
    let (nd, nw, nm) = (plan.dofs() as f64, plan.wheels() as f64, plan.modes as f64);
    // The layout the CLI's size limit used (crates/vbi-cli/src/commands/limits.rs).
    let per_step = 8.0 * (3.0 * nd * nd + nd + 2.0 * nd * nw + 2.0 * nw * nm) + 6.0 * 24.0 + nw * 72.0;
    assert_eq!(bytes, 1.25 * per_step * steps);
}

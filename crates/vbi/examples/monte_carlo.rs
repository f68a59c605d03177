//! A Monte Carlo study of Example 1 on a Poor (ISO C) road, with a progress callback
//! that could cancel the run.
//!
//! `cargo run --release -p vbi --example monte_carlo`

use std::ops::ControlFlow;
use std::sync::atomic::{AtomicUsize, Ordering};

use vbi::bridge::{Bridge, paper};
use vbi::model::Model;
use vbi::motion::{Motion, SpeedLaw};
use vbi::road::inputs::{InputModel, RandomRoad};
use vbi::road::spectrum::{RoadClass, RoadSpectrum};
use vbi::simulation::MonteCarloOptions;
use vbi::vehicle::VehicleKind;
use vbi::{Road, Simulation};

fn main() -> Result<(), vbi::VbiError> {
    let bridge = Bridge::build(&paper::example1_spec(Some(1e9)))?;
    let truck = VehicleKind::Truck5Dof.defaults().build()?;
    let motion =
        Motion { start: 0.0, initial_speed: 10.0, law: SpeedLaw::Uniform { acceleration: 4.0, max_speed: None } };
    let road = RandomRoad::new(RoadSpectrum::iso_class(RoadClass::C), InputModel::Nonstationary, 1);
    let simulation = Simulation::new(Model::new(bridge, truck, motion, vec![15.0]), Road::Random(road))?;
    let done = AtomicUsize::new(0);
    let progress = |n: usize| {
        done.fetch_add(n, Ordering::Relaxed);
        ControlFlow::Continue(())
    };
    let mc = simulation.monte_carlo(10_000, &MonteCarloOptions { progress: Some(&progress) })?;
    let i = &mc.probes[0].impact_factor;
    println!(
        "{} samples: mean I = {:.4} ± {:.4} (SE), p95 = {:.4}; {} samples lifted a wheel",
        done.load(Ordering::Relaxed),
        i.mean,
        i.sem,
        i.p95,
        mc.lift_off_samples
    );
    Ok(())
}

//! One deterministic run of the paper's Example 1 on a smooth road, braking on the deck.
//!
//! `cargo run --release -p vbi --example smooth_run`

use vbi::bridge::{Bridge, paper};
use vbi::model::Model;
use vbi::motion::{Motion, SpeedLaw};
use vbi::vehicle::VehicleKind;
use vbi::{Road, Simulation};

fn main() -> Result<(), vbi::VbiError> {
    let bridge = Bridge::build(&paper::example1_spec(Some(1e9)))?;
    let truck = VehicleKind::Truck5Dof.defaults().build()?;
    // 10 m/s, braking at 5 m/s² from 12 m after a 0.3 s rise; load transfer is on.
    let motion = Motion {
        start: 0.0,
        initial_speed: 10.0,
        law: SpeedLaw::Braking { position: 12.0, deceleration: 5.0, rise_time: 0.3 },
    };
    let simulation = Simulation::new(Model::new(bridge, truck, motion, vec![15.0]), Road::Smooth)?;
    let run = simulation.run(0)?;
    let probe = &run.probes[0];
    println!(
        "{} steps: R_sm = {:.3} mm, R_dm = {:.3} mm, I = {:.4}",
        run.steps,
        probe.reference.max_deflection * 1e3,
        probe.max_dynamic_deflection * 1e3,
        probe.impact_factor
    );
    Ok(())
}

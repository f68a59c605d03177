//! Exact mean and standard deviation of Example 1's mid-span deflection, without Monte
//! Carlo (covariance propagation).
//!
//! `cargo run --release -p vbi --example covariance`

use vbi::analysis::CovarianceSettings;
use vbi::bridge::{Bridge, paper};
use vbi::model::Model;
use vbi::motion::{Motion, SpeedLaw};
use vbi::road::inputs::{InputModel, RandomRoad};
use vbi::road::spectrum::{RoadClass, RoadSpectrum};
use vbi::vehicle::VehicleKind;
use vbi::{Road, Simulation};

fn main() -> Result<(), vbi::VbiError> {
    let bridge = Bridge::build(&paper::example1_spec(Some(1e9)))?;
    let truck = VehicleKind::Truck5Dof.defaults().build()?;
    let motion =
        Motion { start: 0.0, initial_speed: 10.0, law: SpeedLaw::Uniform { acceleration: 4.0, max_speed: None } };
    let road = RandomRoad::new(RoadSpectrum::iso_class(RoadClass::C), InputModel::Nonstationary, 1);
    let simulation = Simulation::new(Model::new(bridge, truck, motion, vec![15.0]), Road::Random(road))?;
    let cov = simulation.covariance(&CovarianceSettings::default())?;
    let peak_std = cov.std_deflection[0].iter().copied().fold(0.0, f64::max);
    println!(
        "{} states: largest std of the deflection {:.3} mm; characteristic I (mean + 1.645 std, pointwise) = {:.4}",
        cov.state_dimension,
        peak_std * 1e3,
        cov.characteristic_impact_factor[0]
    );
    Ok(())
}

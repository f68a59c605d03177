//! Plausibility findings (issue 15): the signs of a unit mistake. Regressions: E given
//! in kPa (2e8 for 2e11 Pa) gave ω ≈ 0 and I ≈ −1 silently, a profile in mm gave I =
//! 371, and 40 m/s² was accepted; each is now a finding that the scenario crate words
//! as a warning.

use std::sync::Arc;

use crate::common::*;
use vbi::analysis::plausibility::Finding;
use vbi::road::{RoadProfile, SmoothRoad};
use vbi::simulation::{Road, Simulation};

fn findings(model: vbi::model::Model, road: Road) -> Vec<Finding> {
    Simulation::new(model, road).expect("builds").plausibility()
}

/// Example 1 with the truck is plausible; each mistake gives its own finding:
/// E × 1e-3 (f1 = 1.387/√1000 = 0.044 Hz < 0.3 Hz; R_sm = 15.2 mm × 1000 > 30 m/100),
/// m × 1e-6 (f1 = 1.387 × 1000 = 1387 Hz > 100 Hz), 40 m/s² (> 0.9 g), a tyre of
/// 3500 N/m (G/kt = 9810·1150/3500 ≫ 0.1 m), a profile of 5 "m" (a profile in mm).
#[test]
fn each_unit_mistake_gives_its_finding() {
    let truck = || vehicle("truck-5dof", &[]);
    let plain = model(example1_bridge(Some(1e9), 3, 20), truck(), constant(10.0), 0.005, vec![15.0]);
    assert_eq!(findings(plain.clone(), Road::Smooth), []);

    let soft = uniform_span(30.0, 2e8 * 0.048, 1.5e4, Default::default(), 3, 20, Default::default());
    let f = findings(model(soft, truck(), constant(10.0), 0.005, vec![15.0]), Road::Smooth);
    assert!(matches!(f[0], Finding::LowFrequency { frequency } if frequency < 0.3), "{f:?}");
    assert!(
        matches!(f[1], Finding::LargeStaticDeflection { deflection, span, .. } if deflection > span / 100.0),
        "{f:?}"
    );

    let light = uniform_span(30.0, 2e11 * 0.048, 1.5e-2, Default::default(), 3, 20, Default::default());
    let f = findings(model(light, truck(), constant(10.0), 0.005, vec![15.0]), Road::Smooth);
    assert!(matches!(f[..], [Finding::HighFrequency { frequency }] if frequency > 100.0), "{f:?}");

    let fast = model(example1_bridge(Some(1e9), 3, 20), truck(), accelerating(10.0, 40.0), 0.005, vec![15.0]);
    let f = findings(fast, Road::Smooth);
    assert!(matches!(f[..], [Finding::HighAcceleration { acceleration, .. }] if acceleration == 40.0), "{f:?}");

    let soft_tyre = vehicle("quarter-car", &[("ms", 1000.0), ("mu", 150.0), ("kt", 3500.0)]);
    let f =
        findings(model(example1_bridge(Some(1e9), 3, 20), soft_tyre, constant(10.0), 0.005, vec![15.0]), Road::Smooth);
    assert!(
        f.iter().any(|x| matches!(x, Finding::LargeTyreDeflection { wheel: 0, deflection } if *deflection > 0.1)),
        "{f:?}"
    );

    struct Millimetres;
    impl RoadProfile for Millimetres {
        fn elevation(&self, x: f64) -> f64 {
            5.0 * (x / 3.0).sin()
        }
        fn slope(&self, x: f64) -> f64 {
            5.0 / 3.0 * (x / 3.0).cos()
        }
    }
    let f = findings(plain.clone(), Road::Profile(Arc::new(Millimetres)));
    assert!(matches!(f[..], [Finding::HighElevation { elevation }] if elevation > 4.9), "{f:?}");
    assert_eq!(findings(plain, Road::Profile(Arc::new(SmoothRoad))), []);
}

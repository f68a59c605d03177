//! Builders shared by the integration tests.
#![allow(dead_code)]

use vbi::bridge::{Bridge, DampingModel, Support};
use vbi::builder::ModelBuilder;
use vbi::model::{LongitudinalForces, Model};
use vbi::motion::Motion;
use vbi::vehicle::{VehicleKind, VehicleModel};

/// A uniform single-span beam with the given supports.
pub fn uniform_span(
    length: f64,
    ei: f64,
    m: f64,
    support: Support,
    modes: usize,
    elements: usize,
    damping: DampingModel,
) -> Bridge {
    Bridge::build(&vbi::builder::uniform_span(length, ei, m, support, modes, elements, damping)).expect("bridge builds")
}

/// The paper's Example 1 bridge (L = 30 m, EI = 9.6e9, m = 1.5e4) on bearings `k`
/// (None: rigid), Rayleigh 2 %.
pub fn example1_bridge(k: Option<f64>, modes: usize, elements: usize) -> Bridge {
    uniform_span(
        30.0,
        2e11 * 0.048,
        1.5e4,
        Support { vertical_stiffness: k, rotational_stiffness: None },
        modes,
        elements,
        DampingModel::Rayleigh { ratio: 0.02 },
    )
}

/// A vehicle from its scenario name with overrides.
pub fn vehicle(name: &str, overrides: &[(&str, f64)]) -> VehicleModel {
    let mut spec = VehicleKind::ALL.into_iter().find(|k| k.name() == name).expect("known model").defaults();
    for (k, v) in overrides {
        spec.set_parameter(k, *v).expect("known parameter");
    }
    spec.build().expect("vehicle builds")
}

/// A checked model with time step `dt` (s) and every longitudinal force off.
pub fn model(bridge: Bridge, vehicle: VehicleModel, motion: Motion, dt: f64, probes: Vec<f64>) -> Model {
    ModelBuilder::new(bridge)
        .vehicle(vehicle)
        .motion(motion)
        .time_step(dt)
        .probes(probes)
        .longitudinal(LongitudinalForces::default())
        .build()
        .expect("model builds")
}

/// Constant speed `v` from the bridge entry.
pub fn constant(v: f64) -> Motion {
    Motion::constant(0.0, v)
}

/// Uniform acceleration from the bridge entry.
pub fn accelerating(v0: f64, a: f64) -> Motion {
    Motion::accelerating(0.0, v0, a)
}

/// A recorder that keeps every displacement and velocity.
#[derive(Default)]
pub struct Keep {
    /// Displacements `[time point][dof]`.
    pub u: Vec<Vec<f64>>,
    /// Velocities `[time point][dof]`.
    pub v: Vec<Vec<f64>>,
}

impl vbi::solve::Recorder for Keep {
    fn record(&mut self, _plan: &vbi::solve::StepPlan, s: &vbi::solve::StepState<'_>) -> std::ops::ControlFlow<()> {
        self.u.push(s.displacement.to_vec());
        self.v.push(s.velocity.to_vec());
        std::ops::ControlFlow::Continue(())
    }
}

/// The default shaped ISO spectrum of a class named as the tests write it: "A"–"H", or
/// the paper's "good", "average", "poor", "very-poor" (= A–D). The scenario files' own
/// parser is vbi-scenario's; the core takes a `RoadClass`.
pub fn spectrum_of(name: &str) -> vbi::road::spectrum::RoadSpectrum {
    use vbi::road::spectrum::{RoadClass, RoadSpectrum};
    let class = match name {
        "good" => RoadClass::A,
        "average" => RoadClass::B,
        "poor" => RoadClass::C,
        "very-poor" => RoadClass::D,
        letter => *RoadClass::ALL
            .iter()
            .find(|c| c.letter().to_string() == letter)
            .unwrap_or_else(|| panic!("no road class `{letter}` in the tests")),
    };
    RoadSpectrum::iso_class(class)
}

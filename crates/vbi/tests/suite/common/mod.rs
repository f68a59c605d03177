//! Builders shared by the integration tests.
#![allow(dead_code)]

use vbi::bridge::{Bridge, BridgeSpec, DampingModel, SectionProperties, SectionVariation, Segment, Support};
use vbi::model::{Model, SolverSettings};
use vbi::motion::{Motion, RunLength, SpeedLaw};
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
    let spec = BridgeSpec {
        spans: vec![length],
        segments: vec![Segment {
            from: 0.0,
            to: length,
            section: SectionVariation::Uniform(SectionProperties { flexural_rigidity: ei, mass_per_length: m }),
        }],
        supports: vec![support, support],
        elements_per_span: elements,
        modes,
        damping,
    };
    Bridge::build(&spec).expect("bridge builds")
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

/// A model with a constant-speed or accelerating motion from x = start.
pub fn model(bridge: Bridge, vehicle: VehicleModel, motion: Motion, dt: f64, probes: Vec<f64>) -> Model {
    Model {
        bridge,
        vehicle,
        motion,
        run_length: RunLength::default(),
        solver: SolverSettings { time_step: dt, ..SolverSettings::default() },
        probes,
        gravity: vbi::STANDARD_GRAVITY,
        longitudinal: Default::default(),
        entry: Default::default(),
        contact: Default::default(),
    }
}

/// Constant speed `v` from the bridge entry.
pub fn constant(v: f64) -> Motion {
    Motion { start: 0.0, initial_speed: v, law: SpeedLaw::Constant }
}

/// Uniform acceleration from the bridge entry.
pub fn accelerating(v0: f64, a: f64) -> Motion {
    Motion { start: 0.0, initial_speed: v0, law: SpeedLaw::Uniform { acceleration: a, max_speed: None } }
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

//! A validated, ready-to-run model: bridge, vehicle, motion, solver settings, probes.

use crate::bridge::Bridge;
use crate::motion::{Motion, RunLength};
use crate::vehicle::VehicleModel;

/// Newmark-β settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolverSettings {
    /// Time step, s (default 0.005).
    pub time_step: f64,
    /// Newmark β (default 1/4, average acceleration).
    pub beta: f64,
    /// Newmark γ (default 1/2).
    pub gamma: f64,
}

impl Default for SolverSettings {
    fn default() -> Self {
        Self { time_step: 0.005, beta: 0.25, gamma: 0.5 }
    }
}

/// Everything the solver needs, already validated.
#[derive(Debug, Clone)]
pub struct Model {
    /// The bridge with its modal basis.
    pub bridge: Bridge,
    /// The vehicle.
    pub vehicle: VehicleModel,
    /// The speed law.
    pub motion: Motion,
    /// End-of-run rules.
    pub run_length: RunLength,
    /// Time integration.
    pub solver: SolverSettings,
    /// Probe positions along the deck, m.
    pub probes: Vec<f64>,
    /// Gravity for static axle loads, m/s² (default 9.81).
    pub gravity: f64,
}

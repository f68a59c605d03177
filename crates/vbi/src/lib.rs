//! # vbi — vehicle–bridge interaction under random road roughness
//!
//! The numerics library behind the `vbi` command. It implements the method of
//! Yin, Fang, Cai & Deng (2010), *Non-stationary random vibration of bridges under
//! vehicles with variable speed*, Eng. Struct. 32, 2166–2174, with the corrections of
//! the project's model notes.
//!
//! Data flows one way: a validated [`model::Model`] (bridge, vehicle, motion, solver
//! settings, probes) is turned into a [`solve::StepPlan`] (the per-step linear maps of
//! the coupled Newmark scheme, shared by every road sample); a road
//! [`road::WheelInputGenerator`] supplies the wheel elevations; a [`solve::Recorder`]
//! receives the states. Nothing in this crate touches files.
//!
//! ## Conventions
//! SI units (m, kg, N, s, rad). Every vertical DOF is positive **up**, measured from
//! static equilibrium on a rigid smooth road. Deflection, as reported, is positive
//! **down** (`deflection = -y`). `x` runs along the deck from the left end; vehicles
//! travel in +x; the vehicle's position is that of its front axle.
#![warn(missing_docs)]

pub mod analysis;
pub mod bridge;
pub mod builder;
mod cpu;
pub mod design_codes;
pub mod error;
pub mod model;
pub mod motion;
pub mod reference;
pub mod road;
pub mod simulation;
pub mod solve;
pub mod traffic;
pub mod vehicle;

pub use error::{Subsystem, VbiError};
pub use simulation::{Road, Simulation};

/// Standard gravity used for static axle loads, m/s² (a scenario may change it).
pub const STANDARD_GRAVITY: f64 = 9.81;

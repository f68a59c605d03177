//! The coupled vehicle–bridge system and its Newmark-β integration (model notes §4).
//!
//! The unknowns are `U = [z; ξ]`: the vehicle DOFs `z` (positive up, from static
//! equilibrium) followed by the bridge's modal coordinates `ξ`. The mass matrix is
//! constant; the damping and stiffness matrices depend on time through the mode shapes
//! at the wheels, φ(x_j(t)). Because the system is linear, one Newmark step is an
//! affine map of the previous state and of the new wheel inputs:
//!
//! ```text
//! u₊ = P_u·u + P_v·u̇ + P_a·ü + g + W_r·r₊ + W_ṙ·ṙ₊
//! ü₊ = a0·(u₊ − u) − a2·u̇ − a3·ü
//! u̇₊ = u̇ + a6·ü + a7·ü₊
//! ```
//!
//! [`StepPlan::new`] builds these maps once per scenario (factoring the effective
//! matrix once per step); every road sample — one deterministic run, or thousands of
//! Monte Carlo samples — reuses them. Only the wheel terms change from step to step;
//! the position-independent blocks (vehicle suspension, modal mass, damping and
//! stiffness) are assembled once.

pub mod contact;
mod modal;
mod plan;
mod record;

pub use modal::ModalSteps;
pub(crate) use modal::{ModalScratch, first_pass_mode};
pub use plan::{
    ContactPattern, MAX_UNILATERAL_WHEELS, NewmarkCoefficients, RigidRoadStep, StepOperator, StepPlan, WheelContact,
    longitudinal_shares,
};
pub use record::{Recorder, StepState, simulate, simulate_from, simulate_sample};
pub(crate) use record::{gemv_add, release_wheels, step_candidate};

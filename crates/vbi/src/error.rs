//! Errors of the numerics, each carrying its physical context.
use thiserror::Error;

/// Any failure raised by the numerics library.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum VbiError {
    /// The bridge description is inconsistent or the FE model cannot be built.
    #[error("bridge: {0}")]
    Bridge(String),
    /// The vehicle description is inconsistent.
    #[error("vehicle: {0}")]
    Vehicle(String),
    /// The motion law is impossible or the run never ends.
    #[error("motion: {0}")]
    Motion(String),
    /// The road description is inconsistent.
    #[error("road: {0}")]
    Road(String),
    /// A matrix that must be positive definite is not.
    #[error("{what} is not positive definite")]
    NotPositiveDefinite {
        /// Which matrix.
        what: String,
    },
    /// The effective Newmark matrix is singular at a step.
    #[error("singular effective matrix at step {step} (t = {time:.6} s)")]
    SingularSystem {
        /// Step index (0-based; the step that goes to time `time`).
        step: usize,
        /// Time, s.
        time: f64,
    },
    /// A state became NaN or infinite.
    #[error("non-finite state at t = {time:.6} s (step {step}) in DOF `{dof}`")]
    NonFinite {
        /// Time, s.
        time: f64,
        /// Step index.
        step: usize,
        /// Name of the DOF.
        dof: String,
    },
    /// The request is too large to run.
    #[error("request too large: {0}")]
    TooLarge(String),
    /// A run was asked to stop by its recorder or by the user.
    #[error("run interrupted")]
    Interrupted,
}

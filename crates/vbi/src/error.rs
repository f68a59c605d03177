//! Errors of the numerics, each carrying its physical context.
//!
//! A condition that callers can recognise has its own variant with the values that
//! describe it ([`VbiError::InvalidParameter`], [`VbiError::RunNeverEnds`],
//! [`VbiError::PlanMismatch`] …). The four subsystem variants ([`VbiError::Bridge`],
//! [`VbiError::Vehicle`], [`VbiError::Motion`], [`VbiError::Road`]) remain for messages
//! that are genuinely free-form (an unsupported combination of options, a malformed
//! line of a measured profile). Every `Display` text starts with the subsystem, as the
//! CLI prints it.
use std::fmt;

use thiserror::Error;

/// The part of the model an error is about (the prefix of its message).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Subsystem {
    /// The bridge: spans, sections, supports, modes.
    Bridge,
    /// The vehicle: parameters, axle loads, contact.
    Vehicle,
    /// The motion law and the run length.
    Motion,
    /// The road and its wheel inputs.
    Road,
}

impl fmt::Display for Subsystem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Subsystem::Bridge => "bridge",
            Subsystem::Vehicle => "vehicle",
            Subsystem::Motion => "motion",
            Subsystem::Road => "road",
        })
    }
}

/// Any failure raised by the numerics library.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum VbiError {
    /// The bridge description is inconsistent or the FE model cannot be built (a
    /// free-form message; recognisable conditions have their own variants).
    #[error("bridge: {0}")]
    Bridge(String),
    /// The vehicle description is inconsistent (free-form).
    #[error("vehicle: {0}")]
    Vehicle(String),
    /// The motion law is impossible (free-form).
    #[error("motion: {0}")]
    Motion(String),
    /// The road description is inconsistent (free-form).
    #[error("road: {0}")]
    Road(String),
    /// A scalar parameter breaks its rule, e.g. `road: grid step must be finite and > 0,
    /// got 0`.
    #[error("{subsystem}: {what} must be {rule}, got {value}")]
    InvalidParameter {
        /// Which part of the model.
        subsystem: Subsystem,
        /// The parameter, as the user knows it (`time step`, `max_speed` …).
        what: String,
        /// What it must be, with its unit where the message gives one (`finite and > 0
        /// (m/s)`).
        rule: &'static str,
        /// The value given.
        value: f64,
    },
    /// The motion never brings the last axle off the deck and never stops.
    #[error(
        "motion: the run never ends: {reason}; the last axle must pass x = {deck_length} m \
         (front axle at {exit_position} m). Set a `duration`"
    )]
    RunNeverEnds {
        /// Why (the vehicle never moves, or never leaves the deck and never stops).
        reason: &'static str,
        /// Deck length, m.
        deck_length: f64,
        /// Front-axle position at which the last axle leaves the deck, m.
        exit_position: f64,
    },
    /// The last axle is past the deck end at t = 0 and there is no free vibration.
    #[error(
        "motion: the run has zero length: the last axle is already past the deck end \
         (x = {deck_length} m) at t = 0 and free_vibration is 0"
    )]
    ZeroLengthRun {
        /// Deck length, m.
        deck_length: f64,
    },
    /// The run is shorter than one time step.
    #[error("motion: the run lasts {duration} s, which gives no time step of {time_step} s")]
    RunShorterThanStep {
        /// Run duration, s.
        duration: f64,
        /// Time step, s.
        time_step: f64,
    },
    /// The run needs more time steps than the solver allows ([`crate::motion::MAX_STEPS`]).
    #[error(
        "request too large: {steps:.0} time steps (duration {duration} s / time step {time_step} s); the limit is 5e7"
    )]
    TooManySteps {
        /// duration / time step (not rounded).
        steps: f64,
        /// Run duration, s.
        duration: f64,
        /// Time step, s.
        time_step: f64,
    },
    /// Wheel-input buffers of the wrong length.
    #[error("road: wheel-input buffers have {elevation} and {rate} values, expected {expected}")]
    BufferLength {
        /// Length of the elevation buffer.
        elevation: usize,
        /// Length of the rate buffer.
        rate: usize,
        /// points × wheels.
        expected: usize,
    },
    /// A wheel schedule whose columns have different lengths.
    #[error("road: schedule has {times} times but {positions} positions and {speeds} speeds")]
    ScheduleLength {
        /// Number of times.
        times: usize,
        /// Number of front-axle positions.
        positions: usize,
        /// Number of speeds.
        speeds: usize,
    },
    /// A schedule column that is not finite at a time point.
    #[error("road: front-axle position at point {point} is not finite")]
    NonFinitePosition {
        /// Time point index.
        point: usize,
    },
    /// One static reference per probe is needed.
    #[error("road: {references} static references for {probes} probes")]
    ReferenceCount {
        /// Static references given.
        references: usize,
        /// Probes of the model.
        probes: usize,
    },
    /// A step plan used with a model it was not built from.
    #[error("the step plan was built from another model ({what}: the plan's {plan}, the model's {model})")]
    PlanMismatch {
        /// What differs (`steps`, `time step`, `DOFs`, `fingerprint`).
        what: &'static str,
        /// The plan's value.
        plan: String,
        /// The model's value.
        model: String,
    },
    /// More modes asked for than the FE model has free DOFs.
    #[error("bridge: {requested} modes requested but the FE model has only {free} free DOFs")]
    TooManyModes {
        /// Modes requested.
        requested: usize,
        /// Free DOFs of the FE model.
        free: usize,
    },
    /// A probe outside the deck.
    #[error("bridge: probe {probe} at x = {position} m is off the deck [0, {length}] m")]
    ProbeOffDeck {
        /// Probe number, 1-based.
        probe: usize,
        /// Its position, m.
        position: f64,
        /// Deck length, m.
        length: f64,
    },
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
    /// A sample count, a sample range or a set of parts that does not describe a Monte
    /// Carlo study (none, misaligned, overlapping, missing, of another study).
    #[error("{0}")]
    Samples(String),
    /// A run was asked to stop by its recorder or by the user.
    #[error("run interrupted")]
    Interrupted,
}

impl VbiError {
    /// [`VbiError::InvalidParameter`].
    pub fn invalid(subsystem: Subsystem, what: impl Into<String>, rule: &'static str, value: f64) -> Self {
        VbiError::InvalidParameter { subsystem, what: what.into(), rule, value }
    }

    /// The subsystem a description error is about; `None` for a numerical failure
    /// (a singular system, a non-finite state, …), a too-large request or an
    /// interruption.
    pub fn subsystem(&self) -> Option<Subsystem> {
        match self {
            VbiError::Bridge(_) | VbiError::TooManyModes { .. } | VbiError::ProbeOffDeck { .. } => {
                Some(Subsystem::Bridge)
            }
            VbiError::Vehicle(_) => Some(Subsystem::Vehicle),
            VbiError::Motion(_)
            | VbiError::RunNeverEnds { .. }
            | VbiError::ZeroLengthRun { .. }
            | VbiError::RunShorterThanStep { .. } => Some(Subsystem::Motion),
            VbiError::Road(_)
            | VbiError::BufferLength { .. }
            | VbiError::ScheduleLength { .. }
            | VbiError::NonFinitePosition { .. }
            | VbiError::ReferenceCount { .. } => Some(Subsystem::Road),
            VbiError::InvalidParameter { subsystem, .. } => Some(*subsystem),
            VbiError::PlanMismatch { .. }
            | VbiError::NotPositiveDefinite { .. }
            | VbiError::SingularSystem { .. }
            | VbiError::NonFinite { .. }
            | VbiError::TooManySteps { .. }
            | VbiError::TooLarge(_)
            | VbiError::Samples(_)
            | VbiError::Interrupted => None,
        }
    }
}

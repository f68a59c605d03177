//! Errors of the command and their exit codes.

use std::process::ExitCode;

/// What went wrong, and whose fault it was.
#[derive(Debug)]
pub enum CliError {
    /// Bad input: scenario, options or input files (exit code 2).
    Input(miette::Report),
    /// A failure at run time: numerics or writing results (exit code 1).
    Runtime(String),
    /// Standard output was closed by its reader (a broken pipe): exit code 1, and
    /// nothing more is printed.
    ClosedOutput,
}

impl CliError {
    /// A bad-input error from a plain message.
    pub fn input(message: impl Into<String>) -> Self {
        Self::Input(miette::Report::msg(message.into()))
    }

    /// A run-time error from a plain message.
    pub fn runtime(message: impl Into<String>) -> Self {
        Self::Runtime(message.into())
    }

    /// Print the error on stderr and give the exit code.
    pub fn report(self) -> ExitCode {
        match self {
            Self::Input(report) => {
                eprintln!("{report:?}");
                ExitCode::from(2)
            }
            Self::Runtime(message) => {
                eprintln!("error: {message}");
                ExitCode::from(1)
            }
            Self::ClosedOutput => ExitCode::from(1),
        }
    }
}

impl From<std::io::Error> for CliError {
    /// `InvalidInput` is what the output transaction says of a path the user gave that it
    /// refuses (a link or a special file as the lock file): bad input, exit 2. Any other
    /// I/O error is a failure at run time, exit 1.
    fn from(e: std::io::Error) -> Self {
        if e.kind() == std::io::ErrorKind::InvalidInput {
            Self::input(format!("output directory: {e}"))
        } else {
            Self::Runtime(format!("I/O error: {e}"))
        }
    }
}

impl From<vbi::VbiError> for CliError {
    fn from(e: vbi::VbiError) -> Self {
        match &e {
            // A state that blew up: say where to look (issue 17: "non-finite state … in DOF
            // `seat`" alone named no key).
            vbi::VbiError::NonFinite { step, .. } => Self::Runtime(format!(
                "{e}; likely causes: {}extreme values in [vehicle.parameters] or [bridge], or a road far too \
                 rough (`road.class`, `road.coefficient`, `road.n_min`)",
                if *step == 0 {
                    "at the first step, the road input or the initial state (`road.grid_step`, `road.initial`); "
                } else {
                    "`solver.time_step` too coarse for the kept modes (`bridge.modes`) with `solver.beta` below ¼(½ + γ)²; "
                }
            )),
            _ => Self::Runtime(e.to_string()),
        }
    }
}

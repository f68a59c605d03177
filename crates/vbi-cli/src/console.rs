//! What the command prints on stdout, through a locked handle: a closed pipe (as in
//! `vbi bench | head -3`) is an `io::ErrorKind::BrokenPipe` that ends the command
//! quietly with exit code 1 ([`crate::error::CliError::ClosedOutput`]), never a panic.

use std::io::{self, Write};

use crate::error::CliError;

/// Write `text` to stdout and flush. `BrokenPipe` becomes [`CliError::ClosedOutput`],
/// any other error a run-time error.
pub fn write(text: std::fmt::Arguments<'_>) -> Result<(), CliError> {
    let mut out = io::stdout().lock();
    out.write_fmt(text).and_then(|()| out.flush()).map_err(|e| match e.kind() {
        io::ErrorKind::BrokenPipe => CliError::ClosedOutput,
        _ => CliError::runtime(format!("cannot write to standard output: {e}")),
    })
}

/// `println!` through [`write`]; returns from the enclosing function on error.
macro_rules! say {
    () => {
        $crate::console::write(format_args!("\n"))?
    };
    ($($arg:tt)*) => {
        $crate::console::write(format_args!("{}\n", format_args!($($arg)*)))?
    };
}

/// `print!` through [`write`]; returns from the enclosing function on error.
macro_rules! say_raw {
    ($($arg:tt)*) => {
        $crate::console::write(format_args!($($arg)*))?
    };
}

pub(crate) use {say, say_raw};

//! Errors of the plotting crate.

use std::path::PathBuf;

/// What went wrong while drawing a figure, reading a CSV file or writing an output file.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// The drawing backend failed (a plotters error, as text).
    #[error("drawing failed: {0}")]
    Render(String),
    /// The chart cannot be drawn as given (e.g. a zero width, or x and y of different lengths).
    #[error("invalid chart '{chart}': {reason}")]
    InvalidChart {
        /// Title of the chart.
        chart: String,
        /// What is wrong with it.
        reason: String,
    },
    /// A CSV file is malformed: `line` is 1-based and counts the header line.
    #[error("{}:{line}: {message}", file.display())]
    Csv {
        /// The file.
        file: PathBuf,
        /// Line number in the file (1 = header).
        line: u64,
        /// What is wrong at that line.
        message: String,
    },
    /// Reading or writing a file failed.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file or directory.
        path: PathBuf,
        /// The operating-system error.
        #[source]
        source: std::io::Error,
    },
    /// PNG encoding failed.
    #[error("PNG encoding failed: {0}")]
    Png(String),
}

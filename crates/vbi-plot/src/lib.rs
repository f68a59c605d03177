//! Figures and the self-contained HTML report of vbi.
//!
//! This crate knows nothing about vehicle–bridge physics: plain data goes in ([`Chart`] of
//! [`Series`] and [`Band`]s, [`Table`]s, a [`Report`]), SVG, PNG, CSV and HTML come out.
//! [`csvplot`] turns the CSV files that `vbi run` and `vbi sweep` write into the standard figures.
//!
//! One look everywhere: white background, the Okabe–Ito colour-blind-safe palette ([`PALETTE`]),
//! a light grid, 1-2-5 ticks printed without floating-point noise, and a legend that covers no
//! data (a free place inside the plot, found from the drawn pixels, else below the plot).
//! Non-finite values break a line instead of crashing the plot; a chart without data is drawn
//! empty with a note.
//!
//! PNG text is drawn with DejaVu Sans, embedded in the binary (no system fonts, no fontconfig).
#![warn(missing_docs)]

mod chart;
pub mod csvplot;
mod error;
mod fsio;
mod html;
mod render;
mod report;
mod table;
mod ticks;
mod tidy;

pub use chart::{Band, Chart, LineStyle, PALETTE, Series, curve_look, palette_color};
pub use error::PlotError;
pub use fsio::{write_atomic, write_chart_files, write_grid_files};
pub use render::{render_grid_png, render_grid_svg, render_png, render_svg};
pub use report::{Figure, Report, Section, render_html, write_report};
pub use table::{INVALID_MARK, INVALID_NOTE, Table};
pub use ticks::{format_number, nice_ticks};
pub use tidy::tidy_numbers;

//! `vbi road`: write a random profile or a scenario's wheel inputs.

use std::path::PathBuf;

use clap::Args;

use crate::error::CliError;

/// Options of `vbi road`.
#[derive(Debug, Args)]
pub struct RoadArgs {
    /// Road class: A–H, good, average, poor, very-poor.
    #[arg(long)]
    pub class: Option<String>,
    /// Roughness coefficient Gd(n0), m³ (instead of --class).
    #[arg(long)]
    pub coefficient: Option<f64>,
    /// Profile length, m.
    #[arg(long, default_value_t = 1000.0)]
    pub length: f64,
    /// Grid step, m.
    #[arg(long, default_value_t = 0.05)]
    pub dx: f64,
    /// Seed.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Convention: iso (default) or paper.
    #[arg(long, default_value = "iso")]
    pub convention: String,
    /// Spectrum shape: shaped (default) or iso.
    #[arg(long, default_value = "shaped")]
    pub spectrum: String,
    /// Write what each wheel of this scenario sees (time,wheel_1,...) instead.
    #[arg(long, value_name = "SCENARIO")]
    pub wheel_inputs: Option<String>,
    /// Output CSV file.
    #[arg(long)]
    pub out: PathBuf,
}

/// `vbi road ...`.
pub fn road(args: &RoadArgs) -> Result<(), CliError> {
    let _ = args;
    Err(CliError::runtime("INTEGRATION: road command pending"))
}

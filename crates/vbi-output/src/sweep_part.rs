//! The files of one part of a split sweep (`vbi sweep --cells A..B`), for `vbi merge`.
//!
//! A sweep part directory holds, besides its `manifest.json`:
//! - `sweep_part.json`: what sweep it belongs to — `format` ("vbi-sweep-part"),
//!   `format_version` (1), `vbi_version`, `cells` (the grid's cell count),
//!   `cell_range` ([A, B], half-open, in `vbi sweep`'s cell order:
//!   [`vbi_scenario::sweep_cells`], the first axis varying slowest), `seed`,
//!   `scenario_sha256` (of the effective scenario text), `scenario_name`, `analysis`
//!   ("monte_carlo" or "covariance"), `axes` (the dotted key paths), `probes` (m);
//! - `sweep_part.csv` and `sweep_part.md`: sweep.csv and sweep.md of the part's cells
//!   alone, with their headers ([`crate::sweep::SweepTable`]).
//!
//! A sweep's cells are independent and each row of its tables is formatted from its own
//! cell's result, so the merge only checks the parts and concatenates their rows in cell
//! order: byte-identical to the whole sweep's tables.

use serde_json::{Value, json};

/// `format` of sweep_part.json.
pub const SWEEP_PART_FORMAT: &str = "vbi-sweep-part";
/// `format_version` of sweep_part.json.
pub const SWEEP_PART_FORMAT_VERSION: u64 = 1;
/// The sweep part's descriptor.
pub const SWEEP_PART_META: &str = "sweep_part.json";
/// The sweep part's sweep.csv rows, with the header.
pub const SWEEP_PART_CSV: &str = "sweep_part.csv";
/// The sweep part's sweep.md rows, with the heading and table header.
pub const SWEEP_PART_MD: &str = "sweep_part.md";

/// What a sweep part says about the sweep it belongs to.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepPartMeta<'a> {
    /// Cells of the whole grid.
    pub cells: usize,
    /// The part's cells, A..B (half-open).
    pub range: std::ops::Range<usize>,
    /// The road's seed (None without a random road).
    pub seed: Option<u64>,
    /// SHA-256 (hex) of the effective scenario text.
    pub scenario_sha256: &'a str,
    /// The scenario's name, as the whole sweep names it in sweep.md.
    pub scenario_name: &'a str,
    /// Covariance propagation in every cell (else Monte Carlo).
    pub covariance: bool,
    /// The axes' dotted key paths, in file order.
    pub axes: &'a [&'a str],
    /// Probe positions, m.
    pub probes: &'a [f64],
}

/// sweep_part.json of a sweep part.
pub fn sweep_part_meta(meta: &SweepPartMeta<'_>) -> Value {
    json!({
        "format": SWEEP_PART_FORMAT,
        "format_version": SWEEP_PART_FORMAT_VERSION,
        "vbi_version": env!("CARGO_PKG_VERSION"),
        "cells": meta.cells,
        "cell_range": [meta.range.start, meta.range.end],
        "seed": meta.seed,
        "scenario_sha256": meta.scenario_sha256,
        "scenario_name": meta.scenario_name,
        "analysis": if meta.covariance { "covariance" } else { "monte_carlo" },
        "axes": meta.axes,
        "probes": meta.probes,
    })
}

//! vbi's results as files, shared by the `vbi` command and any other front end.
//!
//! - [`summary`]: summary.json of one run, a Monte Carlo study or a covariance
//!   propagation, and the CSV tables (history.csv, samples.csv, envelope.csv,
//!   covariance.csv); [`summary::RoadFacts`] describes the road for them.
//! - [`sweep`]: sweep.csv and sweep.md, one row per cell.
//! - [`part`]: the files of one part of a split Monte Carlo study, and reading them
//!   back for the merge.
//! - [`sweep_part`]: the files of one part of a split sweep (a range of its cells).
//! - [`transaction`]: an output directory whose files are published as one
//!   transaction, with manifest.json vouching for each by SHA-256.
//!
//! The writers only format what the numerics computed: they never run a model.

pub mod checks;
pub mod part;
pub mod road;
mod road_facts;
pub mod summary;
pub mod sweep;
pub mod sweep_part;
pub mod transaction;

pub use summary::RoadFacts;
pub use transaction::OutputDir;

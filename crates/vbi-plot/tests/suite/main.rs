//! vbi-plot's integration tests, as one test binary (one link instead of one per file).
//! Each module is one former test file; run one with
//! `cargo test --release -p vbi-plot --test suite MODULE::`.

mod charts;
mod csvplot;
mod report;

//! The scenario crate's integration tests, as one test binary (one link instead of one
//! per file). Each module is one former test file; run one with
//! `cargo test --release -p vbi-scenario --test suite MODULE::`. The bad-input corpus
//! stays in `tests/bad/`, its snapshots are `suite/snapshots/suite__bad__*.snap`.

mod bad;
mod build;
mod entry_default;
mod examples;
mod good;
mod hold_after_stop;
mod modal_kernel;
mod proptest_scenarios;
mod robust;

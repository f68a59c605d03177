//! The `vbi` command's integration tests, one test binary (one link instead of nine).
//! Run one group with `cargo test --release -p vbi-cli --test suite MODULE::`.

mod common;

mod bad_input;
mod cli_info;
mod cli_run;
mod concurrent_output;
mod determinism;
mod engineer_view;
mod kill;
mod maximum_outputs;
mod output_transaction;
mod progress;
mod reproduce_report;
mod speed_trend_entry;
mod split_merge;
mod sweep_parts;
mod traffic_outputs;

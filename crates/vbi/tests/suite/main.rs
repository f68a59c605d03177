//! The numerics library's integration tests, as one test binary (one link instead of
//! one per file: the release test build is dominated by linking). Each module is one
//! former test file; run one with `cargo test --release -p vbi --test suite MODULE::`.

mod common;
mod road_common;

mod braking_physics;
mod bridge_banded;
mod bridge_closed_forms;
mod bridge_evaluation;
mod bridge_invariants;
mod bridge_paper;
mod bridge_sections;
mod bridge_supports;
mod bridge_validation;
mod chacha_stream;
mod covariance_bench;
mod covariance_exact;
mod covariance_filters;
mod covariance_monte_carlo;
mod deck_forces;
mod entry_state;
mod error_messages;
mod input_moments;
mod lift_off_summary;
mod maximum_distribution;
mod monte_carlo_engine;
mod monte_carlo_statistics;
mod motion_laws;
mod motion_run_duration;
mod plausibility;
mod realized_roughness;
mod road_inputs;
mod road_profile;
mod road_spectrum;
mod simulation;
mod solver_invariants;
mod solver_references;
mod traffic;
mod unilateral_contact;
mod vehicle_matrices;
mod vehicle_parameters;
mod vehicle_statics;

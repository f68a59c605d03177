//! Random wheel-input models: `spatial`, `nonstationary`, `stationary`.

//! Closed-form and published reference solutions used by the tests.

pub mod beams;
pub mod moving_load;

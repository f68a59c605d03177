//! Closed-form and published reference solutions used by the tests.

pub mod beams;

//! The built-in example scenarios (the files of `examples/`, compiled in); one copy,
//! in vbi-scenario, shared with the Python package.

pub use vbi_scenario::source::{EXAMPLES, example};

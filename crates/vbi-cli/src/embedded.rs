//! The built-in example scenarios (the files of `examples/`, compiled in).

/// (name, file text) of every built-in example.
pub const EXAMPLES: &[(&str, &str)] = &[
    ("example1", include_str!("../../../examples/example1.toml")),
    ("example1_smooth", include_str!("../../../examples/example1_smooth.toml")),
    ("example2", include_str!("../../../examples/example2.toml")),
    ("example3", include_str!("../../../examples/example3.toml")),
];

/// The text of a built-in example.
pub fn example(name: &str) -> Option<&'static str> {
    EXAMPLES.iter().find(|(n, _)| *n == name).map(|(_, t)| *t)
}

//! Where a scenario's text comes from: a file, or one of the built-in examples (the
//! files of `examples/`, compiled in). The CLI and the Python package read scenarios
//! through these, so that a name means the same scenario in both.

use std::path::{Path, PathBuf};

/// (name, file text) of every built-in example.
pub const EXAMPLES: &[(&str, &str)] = &[
    ("example1", include_str!("../../../examples/example1.toml")),
    ("example1_smooth", include_str!("../../../examples/example1_smooth.toml")),
    ("example2", include_str!("../../../examples/example2.toml")),
    ("example3", include_str!("../../../examples/example3.toml")),
    ("example4", include_str!("../../../examples/example4.toml")),
];

/// The text of a built-in example.
pub fn example(name: &str) -> Option<&'static str> {
    EXAMPLES.iter().find(|(n, _)| *n == name).map(|(_, t)| *t)
}

/// A scenario text and where it came from.
#[derive(Debug, Clone)]
pub struct Source {
    /// Name for diagnostics (the path, or `example1 (built-in)`).
    pub origin: String,
    /// The TOML text.
    pub text: String,
    /// Directory relative paths in the scenario are resolved against.
    pub base_dir: PathBuf,
}

/// Why a scenario's text could not be had (a file that cannot be read, or a name that
/// is neither a file nor a built-in example): the message says which.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SourceError(pub String);

impl std::fmt::Display for SourceError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for SourceError {}

impl Source {
    /// A built-in example by name (origin `NAME (built-in)`).
    pub fn example(name: &str) -> Result<Source, SourceError> {
        match example(name) {
            Some(text) => Ok(Source {
                origin: format!("{name} (built-in)"),
                text: text.to_string(),
                base_dir: PathBuf::from("."),
            }),
            None => Err(SourceError(format!("`{name}` is not a built-in example (built-in: {})", example_names()))),
        }
    }

    /// A scenario file, read bounded ([`crate::fsread::SCENARIO_LIMIT`]); relative paths
    /// in it resolve against its directory.
    pub fn file(path: &Path) -> Result<Source, SourceError> {
        let text = crate::fsread::read_text_bounded(path, crate::fsread::SCENARIO_LIMIT)
            .map_err(|e| SourceError(format!("cannot read scenario file `{}`: {e}", path.display())))?;
        let base_dir = path.parent().map(Path::to_path_buf).unwrap_or_else(|| PathBuf::from("."));
        Ok(Source { origin: path.display().to_string(), text, base_dir })
    }
}

fn example_names() -> String {
    EXAMPLES.iter().map(|(n, _)| *n).collect::<Vec<_>>().join(", ")
}

/// Read `arg`: a path to a TOML file, or the name of a built-in example (a file of that
/// name wins).
pub fn read_source(arg: &str) -> Result<Source, SourceError> {
    let path = Path::new(arg);
    if path.exists() || std::fs::symlink_metadata(path).is_ok() {
        return Source::file(path);
    }
    if let Some(text) = example(arg) {
        return Ok(Source {
            origin: format!("{arg} (built-in)"),
            text: text.to_string(),
            base_dir: PathBuf::from("."),
        });
    }
    Err(SourceError(format!(
        "scenario `{arg}` is neither a file nor a built-in example (built-in: {})",
        example_names()
    )))
}

/// The largest value `road.seed` and `road.samples` can hold: a scenario's integers are
/// TOML's, signed 64-bit (2⁶³ − 1 = 9 223 372 036 854 775 807).
pub const MAX_STUDY_OPTION: u64 = i64::MAX as u64;

/// A study option (`--samples`, `--seed`, or the Python arguments `samples` and `seed`)
/// that a scenario cannot hold: it is refused, never clamped, so that two different seeds
/// never give the same samples.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error(
    "`{key}` = {value} is out of range: {what} is an integer from 0 to {MAX_STUDY_OPTION} \
     (a scenario's integers are signed 64-bit)"
)]
pub struct StudyOptionError {
    /// The scenario key the option overrides: `road.samples` or `road.seed`.
    pub key: &'static str,
    /// The value asked for.
    pub value: u64,
    /// What the key is, for the message.
    pub what: &'static str,
}

/// The overrides of a study's options: `road.samples` and `road.seed` (as `vbi run
/// --samples N --seed S` gives them). A value above [`MAX_STUDY_OPTION`] is an error.
pub fn study_overrides(
    samples: Option<u64>,
    seed: Option<u64>,
) -> Result<Vec<(String, toml::Value)>, StudyOptionError> {
    let mut v = Vec::new();
    for (key, what, value) in [("road.samples", "the number of samples", samples), ("road.seed", "the seed", seed)] {
        let Some(value) = value else { continue };
        let integer = i64::try_from(value).map_err(|_| StudyOptionError { key, value, what })?;
        v.push((key.to_string(), toml::Value::Integer(integer)));
    }
    Ok(v)
}

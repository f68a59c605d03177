//! `vbi plot DIR`.
//!
//! Under the directory's lock (a run publishing into DIR is waited for), and only from
//! files it can vouch for: when DIR has a `manifest.json`, only the files it lists are
//! used, each read up to the length the manifest records and checked against its
//! SHA-256; a file that does not match, a manifest that is not valid JSON, or a
//! `summary.json` that is not, is refused (exit 2). A directory without a manifest but
//! with a staging directory is an interrupted (or running) run and is refused; one with
//! neither (CSV files made by hand) is drawn after a warning that nothing was verified.

use std::path::{Path, PathBuf};

use crate::console::say;
use crate::error::CliError;
use vbi_output::transaction::{DirLock, MANIFEST, MANIFEST_LIMIT, STAGING_PREFIX, is_plain_name, sha256_hex_bytes};
use vbi_scenario::fsread::{read_bounded, read_text_bounded};

/// The files `vbi plot` reads.
const INPUTS: [&str; 5] = ["history.csv", "envelope.csv", "sweep.csv", "samples.csv", "summary.json"];
/// Largest file read from a directory without a manifest, bytes (1 GiB).
const UNLISTED_LIMIT: u64 = vbi_plot::csvplot::CSV_LIMIT;

fn bad(dir: &Path, message: String) -> CliError {
    CliError::input(format!("`{}`: {message}", dir.display()))
}

/// The inputs of `dir` as (path, bytes), verified against its manifest.
fn verified_inputs(dir: &Path) -> Result<Vec<(PathBuf, Vec<u8>)>, CliError> {
    let manifest_path = dir.join(MANIFEST);
    let text = read_text_bounded(&manifest_path, MANIFEST_LIMIT)
        .map_err(|e| bad(dir, format!("cannot read {MANIFEST}: {e}")))?;
    let m: serde_json::Value = serde_json::from_str(&text)
        .map_err(|e| bad(dir, format!("{MANIFEST} is not valid JSON ({e}): the directory is not a complete run")))?;
    let files = m["files"].as_array().ok_or_else(|| bad(dir, format!("{MANIFEST} has no `files` list")))?;
    let mut out = Vec::new();
    for name in files.iter().filter_map(|f| f.as_str()) {
        if !is_plain_name(name) {
            return Err(bad(dir, format!("{MANIFEST} lists `{name}`, which is not a file name in the directory")));
        }
        if !INPUTS.contains(&name) {
            continue;
        }
        let path = dir.join(name);
        let expected = m["file_sha256"][name]
            .as_str()
            .ok_or_else(|| bad(dir, format!("{MANIFEST} lists {name} without its SHA-256")))?;
        let limit = m["file_bytes"][name].as_u64().unwrap_or(UNLISTED_LIMIT).min(UNLISTED_LIMIT);
        let bytes = read_bounded(&path, limit).map_err(|e| {
            bad(
                dir,
                format!("{name} (listed in {MANIFEST}) cannot be read: {e}; the directory is not one complete run"),
            )
        })?;
        if sha256_hex_bytes(&bytes) != expected {
            return Err(bad(
                dir,
                format!(
                    "{name} does not match its SHA-256 in {MANIFEST}: the file was changed after the run, or the \
                     directory mixes runs"
                ),
            ));
        }
        out.push((path, bytes));
    }
    for name in INPUTS {
        if dir.join(name).exists() && !out.iter().any(|(p, _)| p.file_name().is_some_and(|n| n == name)) {
            eprintln!("warning: `{}` is not listed in {MANIFEST}; it is not drawn", dir.join(name).display());
        }
    }
    Ok(out)
}

/// The inputs of a directory without a manifest (files made by hand), bounded.
fn unverified_inputs(dir: &Path) -> Result<Vec<(PathBuf, Vec<u8>)>, CliError> {
    let mut out = Vec::new();
    for name in INPUTS {
        let path = dir.join(name);
        if std::fs::symlink_metadata(&path).is_err() {
            continue;
        }
        let bytes = read_bounded(&path, UNLISTED_LIMIT)
            .map_err(|e| CliError::input(format!("`{}` cannot be read: {e}", path.display())))?;
        out.push((path, bytes));
    }
    Ok(out)
}

/// Draw the standard figures for the outputs found in `dir`.
pub fn plot(dir: &Path) -> Result<(), CliError> {
    if !dir.is_dir() {
        return Err(CliError::input(format!("`{}` is not a directory", dir.display())));
    }
    let _lock = DirLock::acquire(dir)?;
    let sources = if dir.join(MANIFEST).exists() || std::fs::symlink_metadata(dir.join(MANIFEST)).is_ok() {
        verified_inputs(dir)?
    } else {
        let staging = std::fs::read_dir(dir)?
            .filter_map(Result::ok)
            .any(|e| e.file_name().to_string_lossy().starts_with(STAGING_PREFIX));
        if staging {
            return Err(bad(
                dir,
                format!(
                    "no {MANIFEST} and a `{STAGING_PREFIX}*` staging directory: a run into it was interrupted (or is \
                     running); run it again"
                ),
            ));
        }
        let sources = unverified_inputs(dir)?;
        if !sources.is_empty() {
            eprintln!("warning: `{}` has no {MANIFEST}: its files are drawn unverified", dir.display());
        }
        sources
    };
    if let Some((path, bytes)) = sources.iter().find(|(p, _)| p.file_name().is_some_and(|n| n == "summary.json")) {
        serde_json::from_slice::<serde_json::Value>(bytes)
            .map_err(|e| CliError::input(format!("`{}` is not valid JSON: {e}", path.display())))?;
    }
    let written = vbi_plot::csvplot::write_plots_from(dir, &sources).map_err(|e| CliError::input(e.to_string()))?;
    if written.is_empty() {
        return Err(CliError::input(format!(
            "`{}` holds none of history.csv, envelope.csv, sweep.csv, samples.csv: nothing to plot",
            dir.display()
        )));
    }
    for p in written {
        say!("wrote {}", p.display());
    }
    Ok(())
}

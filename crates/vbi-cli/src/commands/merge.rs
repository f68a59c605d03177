//! `vbi merge PART_DIR... --out DIR`: the parts of a split Monte Carlo study into what one
//! run writes.
//!
//! Order: every part is read and checked (complete and untampered against its manifest,
//! the same study, covering 0..N once) before anything is written (exit 2 naming the
//! part and the range at fault); then the scenario is rebuilt from the text the parts
//! recorded, the parts are reduced in block order exactly as one run reduces its blocks,
//! and the outputs are written by the same code as `vbi run` (byte-identical).

use std::path::{Path, PathBuf};

use serde_json::Value;
use vbi::analysis::monte_carlo::MonteCarloPart;
use vbi_output::OutputDir;
use vbi_output::part::{self, PART_ENVELOPE, PART_META, PART_SAMPLES};
use vbi_output::transaction::{sha256_file, sha256_hex};
use vbi_scenario::fsread::read_bounded;

use crate::console::say;
use crate::error::CliError;
use crate::load::{Source, load_source, overrides};

/// Largest manifest.json or part.json read, bytes (a manifest holds the scenario text
/// twice).
const META_LIMIT: u64 = 16 << 20;

/// Bytes per line of part_samples.csv allowed per probe, and for the line's other fields
/// (round-trip floats are at most 24 characters).
const LINE_BYTES_PER_PROBE: u64 = 3 * 26;
const LINE_BYTES_FIXED: u64 = 128;

/// One part as read from its directory, checked against its manifest.
struct PartDir {
    dir: PathBuf,
    manifest: Value,
    meta: Value,
    range: std::ops::Range<usize>,
}

fn describe(dir: &Path) -> String {
    format!("`{}`", dir.display())
}

fn read_json(path: &Path, dir: &Path, what: &str) -> Result<Value, CliError> {
    let bytes = read_bounded(path, META_LIMIT).map_err(|e| {
        CliError::input(format!("{}: cannot read its {what} ({e}); is it a complete part directory?", describe(dir)))
    })?;
    serde_json::from_slice(&bytes)
        .map_err(|e| CliError::input(format!("{}: its {what} is not valid JSON ({e})", describe(dir))))
}

/// Read a part directory's manifest and part.json, and check every file the manifest
/// lists against its SHA-256 and length.
fn read_part_dir(dir: &Path) -> Result<PartDir, CliError> {
    if !dir.is_dir() {
        return Err(CliError::input(format!(
            "{} is not a directory (give the part directories written by `vbi run --sample-range`)",
            describe(dir)
        )));
    }
    let manifest = read_json(&dir.join("manifest.json"), dir, "manifest.json")?;
    let files = manifest["files"].as_array().cloned().unwrap_or_default();
    let listed: Vec<&str> = files.iter().filter_map(Value::as_str).collect();
    if !listed.contains(&PART_META) {
        return Err(CliError::input(format!(
            "{} is not a part of a split study (its manifest lists no {PART_META}); write parts with `vbi run --samples N --sample-range A..B --out DIR`",
            describe(dir)
        )));
    }
    for name in &listed {
        if !vbi_output::transaction::is_plain_name(name) {
            return Err(CliError::input(format!(
                "{}: its manifest lists `{name}`, not a plain file name",
                describe(dir)
            )));
        }
        let path = dir.join(name);
        let (hash, len) = sha256_file(&path).map_err(|e| {
            CliError::input(format!(
                "{}: `{name}` is missing or unreadable ({e}): the part is incomplete",
                describe(dir)
            ))
        })?;
        if Some(hash.as_str()) != manifest["file_sha256"][*name].as_str()
            || Some(len) != manifest["file_bytes"][*name].as_u64()
        {
            return Err(CliError::input(format!(
                "{}: `{name}` does not match its manifest (SHA-256 or length): the part was changed after it was written",
                describe(dir)
            )));
        }
    }
    let meta = read_json(&dir.join(PART_META), dir, PART_META)?;
    if meta["format"] != part::PART_FORMAT || meta["format_version"] != part::PART_FORMAT_VERSION {
        return Err(CliError::input(format!(
            "{}: {PART_META} is not a vbi part of format {} version {}",
            describe(dir),
            part::PART_FORMAT,
            part::PART_FORMAT_VERSION
        )));
    }
    let range = match (meta["sample_range"][0].as_u64(), meta["sample_range"][1].as_u64()) {
        (Some(a), Some(b)) if a < b => a as usize..b as usize,
        _ => return Err(CliError::input(format!("{}: {PART_META} has no valid sample_range", describe(dir)))),
    };
    Ok(PartDir { dir: dir.to_path_buf(), manifest, meta, range })
}

/// Every part belongs to the same study as the first, and to this vbi.
fn check_same_study(parts: &[PartDir]) -> Result<(), CliError> {
    let first = &parts[0];
    if first.meta["vbi_version"] != env!("CARGO_PKG_VERSION") {
        return Err(CliError::input(format!(
            "{} was written by vbi {}, and this is vbi {}: merge with the version that wrote the parts",
            describe(&first.dir),
            first.meta["vbi_version"],
            env!("CARGO_PKG_VERSION")
        )));
    }
    for p in &parts[1..] {
        for (key, what) in [
            ("seed", "seed"),
            ("samples", "number of samples N"),
            ("vbi_version", "vbi version"),
            ("block", "reduction block"),
            ("probes", "probes"),
            ("points", "time points"),
            ("scenario_sha256", "scenario text (SHA-256 of the effective scenario)"),
        ] {
            if p.meta[key] != first.meta[key] {
                return Err(CliError::input(format!(
                    "{} and {} are parts of different studies: their {what} differ ({} against {})",
                    describe(&first.dir),
                    describe(&p.dir),
                    first.meta[key],
                    p.meta[key]
                )));
            }
        }
    }
    Ok(())
}

/// The parts cover 0..N once: name the missing range, or the two parts that overlap.
fn check_coverage(parts: &mut [PartDir], samples: usize) -> Result<(), CliError> {
    parts.sort_by_key(|p| p.range.start);
    let mut next = 0;
    let mut previous: Option<&PartDir> = None;
    for p in parts.iter() {
        if p.range.start > next {
            return Err(CliError::input(format!(
                "samples {next}..{} of the {samples} are in no part{}",
                p.range.start,
                previous
                    .map(|q| format!(" (between {} and {})", describe(&q.dir), describe(&p.dir)))
                    .unwrap_or_default()
            )));
        }
        if p.range.start < next {
            let q = previous.expect("a part before");
            return Err(CliError::input(format!(
                "{} ({}..{}) and {} ({}..{}) overlap on samples {}..{}: every sample must be in one part",
                describe(&q.dir),
                q.range.start,
                q.range.end,
                describe(&p.dir),
                p.range.start,
                p.range.end,
                p.range.start,
                next.min(p.range.end)
            )));
        }
        next = p.range.end;
        previous = Some(p);
    }
    if next != samples {
        return Err(CliError::input(format!(
            "samples {next}..{samples} of the {samples} are in no part (after {})",
            previous.map(|q| describe(&q.dir)).unwrap_or_default()
        )));
    }
    Ok(())
}

/// `vbi merge PART_DIR... --out DIR`.
pub fn merge(dirs: &[PathBuf], out: &Path, quiet: bool) -> Result<(), CliError> {
    crate::commands::notes::check_out_dir(out)?;
    let mut parts = dirs.iter().map(|d| read_part_dir(d)).collect::<Result<Vec<_>, _>>()?;
    check_same_study(&parts)?;
    let samples = parts[0].meta["samples"].as_u64().unwrap_or(0) as usize;
    check_coverage(&mut parts, samples)?;

    // The study as its parts ran it: the scenario text and the command line's overrides
    // (less the sample range), which the single run records the same way.
    let first = &parts[0];
    let text = first.manifest["scenario"]
        .as_str()
        .ok_or_else(|| CliError::input(format!("{}: its manifest has no scenario text", describe(&first.dir))))?
        .to_string();
    let mut given = first.manifest["overrides"].as_object().cloned().unwrap_or_default();
    given.remove("sample_range");
    let ov = overrides(given.get("samples").and_then(Value::as_u64), given.get("seed").and_then(Value::as_u64));
    let effective = vbi_scenario::effective_text(&text, &ov);
    if Some(sha256_hex(&effective).as_str()) != first.meta["scenario_sha256"].as_str() {
        return Err(CliError::input(format!(
            "{}: the scenario its manifest records does not give the scenario its {PART_META} names (SHA-256)",
            describe(&first.dir)
        )));
    }
    let source = Source {
        origin: format!("the scenario of the part {}", describe(&first.dir)),
        text,
        base_dir: first.dir.clone(),
    };
    let loaded = load_source(source, &ov)?;
    if loaded.spec.samples != samples {
        return Err(CliError::input(format!(
            "the parts say N = {samples}, but their scenario runs {} samples",
            loaded.spec.samples
        )));
    }
    let probes = loaded.model.probes.len();
    let points = parts[0].meta["points"].as_u64().unwrap_or(0) as usize;
    let mut read = Vec::with_capacity(parts.len());
    for p in &parts {
        let limit = p.range.len() as u64 * (LINE_BYTES_PER_PROBE * probes as u64 + LINE_BYTES_FIXED) + 4096;
        let csv = read_bounded(&p.dir.join(PART_SAMPLES), limit)
            .map_err(|e| CliError::input(format!("{}: {PART_SAMPLES}: {e}", describe(&p.dir))))?;
        let csv = String::from_utf8(csv)
            .map_err(|_| CliError::input(format!("{}: {PART_SAMPLES} is not UTF-8 text", describe(&p.dir))))?;
        let envelope = read_bounded(&p.dir.join(PART_ENVELOPE), part::part_envelope_len(&p.range, probes, points))
            .map_err(|e| CliError::input(format!("{}: {PART_ENVELOPE}: {e}", describe(&p.dir))))?;
        let one: MonteCarloPart = part::read_part(samples, p.range.clone(), probes, points, &csv, &envelope)
            .map_err(|e| CliError::input(format!("{}: {e}", describe(&p.dir))))?;
        read.push(one);
    }

    // Everything is checked: only now is the output directory made.
    let mut output = OutputDir::create(out)?;
    output.set_provenance(Value::Object(given), Some(effective));
    let ready = loaded.simulation(quiet)?;
    if ready.simulation.plan().schedule.point_count() != points {
        return Err(CliError::input(format!(
            "the parts hold {points} time points, and their scenario runs {}: they were written by another build",
            ready.simulation.plan().schedule.point_count()
        )));
    }
    say!("merging {} parts of a {samples}-sample study", read.len());
    let mc = ready.simulation.merge_parts(read).map_err(|e| CliError::input(format!("vbi merge: {e}")))?;
    let first_sample = crate::progress::spinner_while(quiet, "running sample 0", || ready.simulation.run(0))?;
    let warnings = crate::commands::notes::warnings(&ready.spec, &ready.simulation);
    crate::commands::run::report_study(&ready, &first_sample, Some(&mc), &warnings, Some(output))
}

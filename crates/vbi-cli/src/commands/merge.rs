//! `vbi merge PART_DIR... --out DIR`: the parts of a split Monte Carlo study into what one
//! run writes, or the parts of a split sweep into what one sweep writes.
//!
//! Order: every part is read and checked (complete and untampered against its manifest,
//! all of one kind, the same study, covering 0..N or the grid's cells once) before
//! anything is written (exit 2 naming the part and the range at fault); then the
//! scenario is rebuilt from the text the parts recorded. A Monte Carlo study's parts are
//! reduced in block order exactly as one run reduces its blocks, and the outputs are
//! written by the same code as `vbi run`; a sweep's parts hold their cells' finished
//! rows, which are concatenated in cell order under the table's header and written by the
//! same code as `vbi sweep` (byte-identical in both cases).

use std::path::{Path, PathBuf};

use serde_json::Value;
use vbi::analysis::monte_carlo::MonteCarloPart;
use vbi_output::OutputDir;
use vbi_output::part::{self, PART_ENVELOPE, PART_META, PART_SAMPLES};
use vbi_output::sweep_part::{
    SWEEP_PART_CSV, SWEEP_PART_FORMAT, SWEEP_PART_FORMAT_VERSION, SWEEP_PART_MD, SWEEP_PART_META,
};
use vbi_output::transaction::{sha256_hex, sha256_regular_file};
use vbi_scenario::fsread::read_bounded;

use crate::console::{say, say_raw};
use crate::error::CliError;
use crate::load::{Source, load_source, overrides};

/// Largest manifest.json or part.json read, bytes (a manifest holds the scenario text
/// twice).
const META_LIMIT: u64 = 16 << 20;

/// Bytes per line of part_samples.csv allowed per probe, and for the line's other fields
/// (round-trip floats are at most 24 characters).
const LINE_BYTES_PER_PROBE: u64 = 3 * 26;
const LINE_BYTES_FIXED: u64 = 128;

/// Bytes per cell allowed in a sweep part's CSV or markdown table: a row's axis values
/// and, per probe, up to 8 numbers of at most 14 characters with their separators.
const SWEEP_ROW_BYTES_FIXED: u64 = 4096;
const SWEEP_ROW_BYTES_PER_PROBE: u64 = 8 * 24;
/// Bytes allowed for a sweep part table's header.
const SWEEP_HEADER_BYTES: u64 = 64 << 10;

/// What a part directory holds: a range of a Monte Carlo study's samples (`vbi run
/// --sample-range`) or a range of a sweep's cells (`vbi sweep --cells`). Told from the
/// descriptor its manifest lists.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum PartKind {
    MonteCarlo,
    Sweep,
}

impl PartKind {
    /// The descriptor file (part.json, sweep_part.json).
    fn meta_file(self) -> &'static str {
        match self {
            Self::MonteCarlo => PART_META,
            Self::Sweep => SWEEP_PART_META,
        }
    }

    /// The descriptor's `format` and `format_version`.
    fn format(self) -> (&'static str, u64) {
        match self {
            Self::MonteCarlo => (part::PART_FORMAT, part::PART_FORMAT_VERSION),
            Self::Sweep => (SWEEP_PART_FORMAT, SWEEP_PART_FORMAT_VERSION),
        }
    }

    /// The descriptor's key of the part's range [A, B].
    fn range_key(self) -> &'static str {
        match self {
            Self::MonteCarlo => "sample_range",
            Self::Sweep => "cell_range",
        }
    }

    /// The descriptor's key of the whole study's count (N samples, or the grid's cells).
    fn total_key(self) -> &'static str {
        match self {
            Self::MonteCarlo => "samples",
            Self::Sweep => "cells",
        }
    }

    /// What the range counts ("samples", "cells").
    fn unit(self) -> &'static str {
        self.total_key()
    }

    /// The command line's override that names the part's range in its manifest.
    fn range_override(self) -> &'static str {
        match self {
            Self::MonteCarlo => "sample_range",
            Self::Sweep => "cells",
        }
    }

    /// What such a part is, for messages.
    fn name(self) -> &'static str {
        match self {
            Self::MonteCarlo => "a part of a split Monte Carlo study (`vbi run --sample-range`)",
            Self::Sweep => "a part of a split sweep (`vbi sweep --cells`)",
        }
    }

    /// The descriptor's keys that must agree between the parts of one study, and what
    /// each means.
    fn study_keys(self) -> &'static [(&'static str, &'static str)] {
        match self {
            Self::MonteCarlo => &[
                ("seed", "seed"),
                ("samples", "number of samples N"),
                ("vbi_version", "vbi version"),
                ("block", "reduction block"),
                ("probes", "probes"),
                ("points", "time points"),
                ("scenario_name", "scenario name"),
                ("scenario_sha256", "scenario text (SHA-256 of the effective scenario)"),
            ],
            Self::Sweep => &[
                ("seed", "seed"),
                ("cells", "number of cells"),
                ("vbi_version", "vbi version"),
                ("analysis", "analysis"),
                ("axes", "sweep axes"),
                ("probes", "probes"),
                ("scenario_name", "scenario name"),
                ("scenario_sha256", "scenario text (SHA-256 of the effective scenario)"),
            ],
        }
    }
}

/// One part as read from its directory, checked against its manifest.
struct PartDir {
    dir: PathBuf,
    kind: PartKind,
    manifest: Value,
    meta: Value,
    range: std::ops::Range<usize>,
}

fn describe(dir: &Path) -> String {
    format!("`{}`", dir.display())
}

fn read_json(path: &Path, dir: &Path, what: &str) -> Result<Value, CliError> {
    let bytes = vbi_output::transaction::read_regular_no_follow(path, META_LIMIT).map_err(|e| {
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
    let kind = match (listed.contains(&PART_META), listed.contains(&SWEEP_PART_META)) {
        (true, false) => PartKind::MonteCarlo,
        (false, true) => PartKind::Sweep,
        (true, true) => {
            return Err(CliError::input(format!(
                "{}: its manifest lists both {PART_META} and {SWEEP_PART_META}: it is not a part vbi wrote",
                describe(dir)
            )));
        }
        (false, false) => {
            return Err(CliError::input(format!(
                "{} is not a part of a split study or sweep (its manifest lists no {PART_META} and no \
                 {SWEEP_PART_META}); write parts with `vbi run --samples N --sample-range A..B --out DIR` or \
                 `vbi sweep SCENARIO --cells A..B --out DIR`",
                describe(dir)
            )));
        }
    };
    for name in &listed {
        if !vbi_output::transaction::is_plain_name(name) {
            return Err(CliError::input(format!(
                "{}: its manifest lists `{name}`, not a plain file name",
                describe(dir)
            )));
        }
        let path = dir.join(name);
        // Read no more than the manifest says the file holds (issue 29: a FIFO or a link
        // to /dev/zero hung merge; a link to another file made a hash oracle).
        let Some(declared) = manifest["file_bytes"][*name].as_u64() else {
            return Err(CliError::input(format!("{}: its manifest gives no length for `{name}`", describe(dir))));
        };
        let (hash, len) = sha256_regular_file(&path, declared).map_err(|e| {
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
    let meta_file = kind.meta_file();
    let meta = read_json(&dir.join(meta_file), dir, meta_file)?;
    let (format, version) = kind.format();
    if meta["format"] != format || meta["format_version"] != version {
        return Err(CliError::input(format!(
            "{}: {meta_file} is not a vbi part of format {format} version {version}",
            describe(dir)
        )));
    }
    let key = kind.range_key();
    let range = match (meta[key][0].as_u64(), meta[key][1].as_u64()) {
        (Some(a), Some(b)) if a < b => a as usize..b as usize,
        _ => return Err(CliError::input(format!("{}: {meta_file} has no valid {key}", describe(dir)))),
    };
    Ok(PartDir { dir: dir.to_path_buf(), kind, manifest, meta, range })
}

/// Every part is of the first part's kind, belongs to the same study as the first, and
/// to this vbi.
fn check_same_study(parts: &[PartDir]) -> Result<(), CliError> {
    let first = &parts[0];
    if let Some(p) = parts.iter().find(|p| p.kind != first.kind) {
        return Err(CliError::input(format!(
            "{} is {} and {} is {}: merge the parts of one study at a time",
            describe(&first.dir),
            first.kind.name(),
            describe(&p.dir),
            p.kind.name()
        )));
    }
    if first.meta["vbi_version"] != env!("CARGO_PKG_VERSION") {
        return Err(CliError::input(format!(
            "{} was written by vbi {}, and this is vbi {}: merge with the version that wrote the parts",
            describe(&first.dir),
            first.meta["vbi_version"],
            env!("CARGO_PKG_VERSION")
        )));
    }
    for p in &parts[1..] {
        for &(key, what) in first.kind.study_keys() {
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

/// The parts cover 0..`total` once (`total` samples or cells): name the missing range,
/// or the two parts that overlap.
fn check_coverage(parts: &mut [PartDir], total: usize) -> Result<(), CliError> {
    let unit = parts[0].kind.unit();
    let one = unit.trim_end_matches('s');
    if let Some(p) = parts.iter().find(|p| p.range.end > total) {
        return Err(CliError::input(format!(
            "{} holds {unit} {}..{}, outside the study's 0..{total}",
            describe(&p.dir),
            p.range.start,
            p.range.end
        )));
    }
    parts.sort_by_key(|p| p.range.start);
    let mut next = 0;
    let mut previous: Option<&PartDir> = None;
    for p in parts.iter() {
        if p.range.start > next {
            return Err(CliError::input(format!(
                "{unit} {next}..{} of the {total} are in no part{}",
                p.range.start,
                previous
                    .map(|q| format!(" (between {} and {})", describe(&q.dir), describe(&p.dir)))
                    .unwrap_or_default()
            )));
        }
        if p.range.start < next {
            let q = previous.expect("a part before");
            return Err(CliError::input(format!(
                "{} ({}..{}) and {} ({}..{}) overlap on {unit} {}..{}: every {one} must be in one part",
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
    if next != total {
        return Err(CliError::input(format!(
            "{unit} {next}..{total} of the {total} are in no part (after {})",
            previous.map(|q| describe(&q.dir)).unwrap_or_default()
        )));
    }
    Ok(())
}

/// `vbi merge PART_DIR... --out DIR`.
pub fn merge(dirs: &[PathBuf], out: &Path, quiet: bool) -> Result<(), CliError> {
    crate::commands::notes::check_out_dir(out)?;
    check_out_is_not_a_part(dirs, out)?;
    let mut parts = dirs.iter().map(|d| read_part_dir(d)).collect::<Result<Vec<_>, _>>()?;
    check_same_study(&parts)?;
    let total_key = parts[0].kind.total_key();
    let total = parts[0].meta[total_key].as_u64().unwrap_or(0) as usize;
    check_coverage(&mut parts, total)?;
    match parts[0].kind {
        PartKind::MonteCarlo => merge_monte_carlo(&parts, total, out, quiet),
        PartKind::Sweep => merge_sweep(&parts, total, out),
    }
}

/// Issue 29: `vbi merge p0 p1 --out p0` replaced part p0 by the merged study, so the parts
/// could not be merged again. `--out` must be neither a part's directory nor inside one,
/// compared as canonical paths so that `./p0`, `p0/.` and a link to p0 are the same.
fn check_out_is_not_a_part(dirs: &[PathBuf], out: &Path) -> Result<(), CliError> {
    // `out` may not exist yet: canonicalize its nearest existing ancestor.
    let mut existing = out.to_path_buf();
    let mut rest = Vec::new();
    while !existing.exists() {
        match (existing.parent(), existing.file_name()) {
            (Some(parent), Some(name)) => {
                rest.push(name.to_owned());
                existing = if parent.as_os_str().is_empty() { PathBuf::from(".") } else { parent.to_path_buf() };
            }
            _ => break,
        }
    }
    let Ok(mut out_real) = existing.canonicalize() else { return Ok(()) };
    for name in rest.iter().rev() {
        out_real.push(name);
    }
    for dir in dirs {
        let Ok(part) = dir.canonicalize() else { continue };
        if out_real.starts_with(&part) {
            return Err(CliError::input(format!(
                "--out `{}` is {} the part `{}`: merging into a part would replace it; choose another directory",
                out.display(),
                if out_real == part { "the same directory as" } else { "inside" },
                dir.display()
            )));
        }
    }
    Ok(())
}

/// The scenario the parts ran, as the first part's manifest records it.
struct PartsScenario {
    /// The scenario text, named after the part.
    source: Source,
    /// The command line's overrides less the part's range, as the whole run records them.
    given: serde_json::Map<String, Value>,
    /// The same overrides as scenario keys.
    overrides: Vec<(String, toml::Value)>,
    /// The effective scenario text (checked against the SHA-256 the descriptor names).
    effective: String,
}

/// The scenario the parts ran, from the first part's manifest, checked against the
/// SHA-256 the part's descriptor names.
fn parts_scenario(first: &PartDir) -> Result<PartsScenario, CliError> {
    let text = first.manifest["scenario"]
        .as_str()
        .ok_or_else(|| CliError::input(format!("{}: its manifest has no scenario text", describe(&first.dir))))?
        .to_string();
    let mut given = first.manifest["overrides"].as_object().cloned().unwrap_or_default();
    given.remove(first.kind.range_override());
    let ov = overrides(given.get("samples").and_then(Value::as_u64), given.get("seed").and_then(Value::as_u64))?;
    let effective = vbi_scenario::effective_text(&text, &ov);
    if Some(sha256_hex(&effective).as_str()) != first.meta["scenario_sha256"].as_str() {
        return Err(CliError::input(format!(
            "{}: the scenario its manifest records does not give the scenario its {} names (SHA-256)",
            describe(&first.dir),
            first.kind.meta_file()
        )));
    }
    let source = Source {
        origin: format!("the scenario of the part {}", describe(&first.dir)),
        text,
        base_dir: first.dir.clone(),
    };
    Ok(PartsScenario { source, given, overrides: ov, effective })
}

/// The parts of a Monte Carlo study of `samples` samples (checked, in sample order).
fn merge_monte_carlo(parts: &[PartDir], samples: usize, out: &Path, quiet: bool) -> Result<(), CliError> {
    let PartsScenario { source, given, overrides: ov, effective } = parts_scenario(&parts[0])?;
    let mut loaded = load_source(source, &ov)?;
    // The name the parts ran under (a scenario without `name` is named after its file,
    // which the merge does not have; parts written before part.json recorded it keep the
    // scenario's own).
    if let Some(name) = parts[0].meta["scenario_name"].as_str() {
        // The rule of a scenario's `name` (issue 29: a forged name of 5 MB with control
        // characters went into summary.json).
        if !vbi_scenario::is_scenario_name(name) {
            return Err(CliError::input(format!(
                "{}: part.json's scenario_name is not a name vbi writes (1 to 200 printable characters; it has {} \
                 characters): the part was not written by vbi",
                describe(&parts[0].dir),
                name.chars().count()
            )));
        }
        loaded.spec.name = name.to_string();
    }
    if loaded.spec.samples != samples {
        return Err(CliError::input(format!(
            "the parts say N = {samples}, but their scenario runs {} samples",
            loaded.spec.samples
        )));
    }
    let probes = loaded.model.probes.len();
    // The reduction block and the probes the parts claim are those of this vbi and of
    // their scenario (issue 29: both were read unchecked).
    for (key, want) in [("block", vbi::analysis::monte_carlo::BLOCK as u64), ("probes", probes as u64)] {
        if parts[0].meta[key].as_u64() != Some(want) {
            return Err(CliError::input(format!(
                "{}: part.json gives {key} = {}, and this vbi with the parts' scenario has {want}: the part was not \
                 written by vbi",
                describe(&parts[0].dir),
                parts[0].meta[key]
            )));
        }
    }
    // The merged study holds every sample's record, as one run of N samples does: its
    // memory is checked here (each part was checked against its own samples only).
    let (plan_bytes, steps) = crate::commands::limits::plan_estimate(&loaded.model)?;
    vbi_scenario::limits::check_study_memory(
        plan_bytes,
        steps,
        samples,
        crate::commands::limits::sample_bytes(probes.max(1), true),
        probes.max(1),
        loaded.model.wheel_count(),
        rayon::current_num_threads(),
        "the merged study holds every sample's record: merge on a machine with more memory, or split the study \
         into fewer samples",
    )?;
    // The time points the parts claim, checked against their scenario's before any size
    // is computed from them (issue 29: a forged `points` of 2^60 overflowed the size
    // arithmetic and merge panicked).
    let ready = loaded.simulation(quiet)?;
    let points = ready.simulation.plan().schedule.point_count();
    if parts[0].meta["points"].as_u64() != Some(points as u64) {
        return Err(CliError::input(format!(
            "the parts hold {} time points, and their scenario runs {points}: they were written by another build",
            parts[0].meta["points"]
        )));
    }
    let mut read = Vec::with_capacity(parts.len());
    for p in parts {
        let limit = (p.range.len() as u64)
            .saturating_mul(LINE_BYTES_PER_PROBE * probes as u64 + LINE_BYTES_FIXED)
            .saturating_add(4096);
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

    say!("merging {} parts of a {samples}-sample study", read.len());
    let mc = ready.simulation.merge_parts(read).map_err(|e| CliError::input(format!("vbi merge: {e}")))?;
    let first_sample = crate::progress::spinner_while(quiet, "running sample 0", || ready.simulation.run(0))?;
    // Parts vbi wrote hold finite samples whose statistics are finite (a run with a
    // non-finite result fails before it writes): a merge that is not finite was given
    // forged or corrupted parts (fuzz/merge_parts.py: 1e308 in part_samples.csv made the
    // standard deviation infinite, and merge blamed the time step with exit 1).
    if let Some(problem) = vbi_output::checks::non_finite_problem(&first_sample, Some(&mc)) {
        // The figures only ("probe 1: std of I = inf"): the causes a run's message lists
        // (the time step, the road) are not those of a changed part.
        let figures =
            problem.split_once('(').and_then(|(_, r)| r.split_once(");")).map_or(problem.as_str(), |(f, _)| f);
        return Err(CliError::input(format!(
            "the merged parts give results that are not finite ({figures}): a part was changed after vbi wrote it"
        )));
    }
    // Everything is checked, the merged results too: only now is the output directory made.
    let mut output = OutputDir::create(out)?;
    output.set_provenance(Value::Object(given), Some(effective));
    let warnings = crate::commands::notes::warnings(&ready.spec, &ready.simulation);
    crate::commands::run::report_study(&ready, &first_sample, Some(&mc), &warnings, Some(output))
}

/// Read a sweep part's table file, bounded by the size `cells` rows of `probes` probes
/// can have.
fn read_sweep_table(p: &PartDir, name: &str, probes: usize) -> Result<String, CliError> {
    let limit = SWEEP_HEADER_BYTES.saturating_add(
        (p.range.len() as u64).saturating_mul(SWEEP_ROW_BYTES_FIXED + SWEEP_ROW_BYTES_PER_PROBE * probes as u64),
    );
    let bytes = read_bounded(&p.dir.join(name), limit)
        .map_err(|e| CliError::input(format!("{}: {name}: {e}", describe(&p.dir))))?;
    String::from_utf8(bytes).map_err(|_| CliError::input(format!("{}: {name} is not UTF-8 text", describe(&p.dir))))
}

/// The parts of a sweep of `cells` cells (checked, in cell order): the scenario is
/// parsed again (not built: the rows are finished) for the table's header, each part's
/// rows are checked to sit under that header, and sweep.csv and sweep.md are written
/// as `vbi sweep` writes them.
fn merge_sweep(parts: &[PartDir], cells: usize, out: &Path) -> Result<(), CliError> {
    let first = &parts[0];
    let PartsScenario { source, given, overrides: ov, effective } = parts_scenario(first)?;
    let mut spec = vbi_scenario::parse_scenario_with_overrides(&source.text, &source.origin, &ov)
        .map_err(|e| CliError::Input(miette::Report::new(e)))?;
    // The name the parts ran under (a scenario without `name` is named after its file,
    // which the merge does not have).
    spec.name = first.meta["scenario_name"]
        .as_str()
        .ok_or_else(|| CliError::input(format!("{}: {SWEEP_PART_META} has no scenario_name", describe(&first.dir))))?
        .to_string();
    crate::commands::limits::check_sweep_cells(&spec.sweep)?;
    let grid = if spec.sweep.is_empty() { 0 } else { vbi_scenario::sweep_cells(&spec.sweep).len() };
    if grid != cells {
        return Err(CliError::input(format!(
            "the parts say the sweep has {cells} cells, but their scenario's [sweep] grid has {grid}"
        )));
    }
    let covariance = first.meta["analysis"] == "covariance";
    let scenario_covariance = matches!(&spec.road, vbi_scenario::RoadSettings::Random(s)
        if s.analysis == vbi_scenario::road::AnalysisMethod::Covariance);
    if covariance != scenario_covariance {
        return Err(CliError::input(format!(
            "{}: {SWEEP_PART_META} says analysis = {}, but its scenario's is not: the part was not written by `vbi sweep`",
            describe(&first.dir),
            first.meta["analysis"]
        )));
    }
    let mut table = crate::commands::sweep::empty_table_of(&spec, &spec.probes, &spec.sweep, covariance);
    for p in parts {
        let csv = read_sweep_table(p, SWEEP_PART_CSV, spec.probes.len())?;
        let markdown = read_sweep_table(p, SWEEP_PART_MD, spec.probes.len())?;
        table.append_part(&csv, &markdown, p.range.len()).map_err(|e| {
            CliError::input(format!(
                "{} (cells {}..{}): {e}: it is not a part of this sweep",
                describe(&p.dir),
                p.range.start,
                p.range.end
            ))
        })?;
    }

    // Everything is checked: only now is the output directory made.
    let mut output = OutputDir::create(out)?;
    output.set_provenance(Value::Object(given), Some(effective));
    say!("merged {} parts of a {cells}-cell sweep", parts.len());
    say_raw!("{}", table.markdown());
    let seed = vbi_output::RoadFacts::of_spec(&spec).seed;
    crate::commands::sweep::publish_tables(output, &table, &source.text, seed)
}

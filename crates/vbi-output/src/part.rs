//! The files of one part of a split Monte Carlo study (`vbi run --sample-range A..B`),
//! and reading them back for `vbi merge`.
//!
//! A part directory holds, besides its `manifest.json`:
//! - `part.json`: what study it belongs to — `format` ("vbi-part"), `format_version`
//!   (1), `vbi_version`, `samples` (N), `sample_range` ([A, B], half-open), `block`
//!   (the engine's reduction block, 64), `seed`, `scenario_sha256` (of the effective
//!   scenario text), `scenario_name` (the name the study ran under: a scenario without
//!   `name` is named after its file, which the merge does not have), `probes`, `points`
//!   (time points of the run);
//! - `part_samples.csv`: every sample of the range with its exact values (Rust's
//!   shortest round-trip decimal form of each f64, so the merge recovers the same bits);
//! - `part_envelope.bin`: the envelope's per-block partials, little-endian: for every
//!   block, u64 first sample, u64 count, then points × probes f64 means and as many
//!   sums of squared deviations, `[point·probes + probe]`.
//!
//! The merge recomputes nothing that a part holds: it reduces the blocks in order,
//! exactly as one run does, so its outputs are byte-identical to the single run's.

use serde_json::{Value, json};
use vbi::analysis::SampleResult;
use vbi::analysis::monte_carlo::{BLOCK, BlockPartial, MonteCarloPart};

/// `format` of part.json.
pub const PART_FORMAT: &str = "vbi-part";
/// `format_version` of part.json.
pub const PART_FORMAT_VERSION: u64 = 1;
/// The part's descriptor.
pub const PART_META: &str = "part.json";
/// The part's samples.
pub const PART_SAMPLES: &str = "part_samples.csv";
/// The part's envelope partials.
pub const PART_ENVELOPE: &str = "part_envelope.bin";

/// part.json of a part.
pub fn part_meta(
    part: &MonteCarloPart,
    seed: Option<u64>,
    scenario_sha256: &str,
    scenario_name: &str,
    probes: usize,
    points: usize,
) -> Value {
    json!({
        "format": PART_FORMAT,
        "format_version": PART_FORMAT_VERSION,
        "vbi_version": env!("CARGO_PKG_VERSION"),
        "samples": part.samples,
        "sample_range": [part.range.start, part.range.end],
        "block": BLOCK,
        "seed": seed,
        "scenario_sha256": scenario_sha256,
        "scenario_name": scenario_name,
        "probes": probes,
        "points": points,
    })
}

/// The header of part_samples.csv for `probes` probes.
fn samples_header(probes: usize) -> String {
    let mut h = vec!["sample".to_string()];
    for k in 1..=probes {
        h.push(format!("max_dynamic_deflection_{k}"));
        h.push(format!("impact_factor_{k}"));
        h.push(format!("moment_impact_factor_{k}"));
    }
    h.extend(["lifted_off", "min_contact_force", "lift_off_points", "first_lift_off_time"].map(String::from));
    h.join(",")
}

/// part_samples.csv: exact (round-trip) values of every sample of the part.
pub fn part_samples_csv(part: &MonteCarloPart, probes: usize) -> String {
    let mut s = samples_header(probes);
    s.push('\n');
    for r in &part.per_sample {
        s.push_str(&r.index.to_string());
        for p in 0..probes {
            s.push_str(&format!(
                ",{},{},{}",
                r.max_dynamic_deflection[p], r.impact_factor[p], r.moment_impact_factor[p]
            ));
        }
        s.push_str(&format!(
            ",{},{},{},{}\n",
            u8::from(r.lifted_off),
            r.min_contact_force,
            r.lift_off_points,
            r.first_lift_off_time.map(|t| t.to_string()).unwrap_or_default()
        ));
    }
    s
}

/// part_envelope.bin: the per-block partials.
pub fn part_envelope_bytes(part: &MonteCarloPart) -> Vec<u8> {
    let mut bytes = Vec::new();
    for b in &part.blocks {
        bytes.extend_from_slice(&(b.first as u64).to_le_bytes());
        bytes.extend_from_slice(&(b.count as u64).to_le_bytes());
        for v in b.env_mean.iter().chain(&b.env_m2) {
            bytes.extend_from_slice(&v.to_le_bytes());
        }
    }
    bytes
}

/// The size part_envelope.bin must have, bytes.
pub fn part_envelope_len(range: &std::ops::Range<usize>, probes: usize, points: usize) -> u64 {
    // Saturating: a forged size gives a limit no file meets, never an overflow.
    let per_block = (probes as u64).saturating_mul(points as u64).saturating_mul(16).saturating_add(16);
    (range.len().div_ceil(BLOCK) as u64).saturating_mul(per_block)
}

/// Rebuild a part from its files' contents (already checked against their manifest).
/// `samples` is N and `range` A..B as part.json states them. Errors name the file and
/// the line or block at fault.
pub fn read_part(
    samples: usize,
    range: std::ops::Range<usize>,
    probes: usize,
    points: usize,
    samples_csv: &str,
    envelope: &[u8],
) -> Result<MonteCarloPart, String> {
    let mut lines = samples_csv.lines();
    if lines.next() != Some(samples_header(probes).as_str()) {
        return Err(format!("{PART_SAMPLES}: the header is not that of a part with {probes} probe(s)"));
    }
    let mut per_sample = Vec::with_capacity(range.len());
    for (k, line) in lines.enumerate() {
        let at = |what: &str| format!("{PART_SAMPLES} line {}: {what}", k + 2);
        let fields: Vec<&str> = line.split(',').collect();
        if fields.len() != 1 + 3 * probes + 4 {
            return Err(at(&format!("{} fields, expected {}", fields.len(), 1 + 3 * probes + 4)));
        }
        let number = |i: usize| match fields[i].parse::<f64>() {
            Ok(x) if x.is_finite() => Ok(x),
            // A part holds finite samples only (a run with a non-finite one fails).
            Ok(_) => Err(at(&format!("`{}` is not a finite number", fields[i]))),
            Err(_) => Err(at(&format!("`{}` is not a number", fields[i]))),
        };
        let index: u64 = fields[0].parse().map_err(|_| at("the sample index is not an integer"))?;
        if index != (range.start + k) as u64 {
            return Err(at(&format!("sample {index}, expected {}", range.start + k)));
        }
        let (mut r_dm, mut ifs, mut mifs) = (Vec::new(), Vec::new(), Vec::new());
        for p in 0..probes {
            r_dm.push(number(1 + 3 * p)?);
            ifs.push(number(2 + 3 * p)?);
            mifs.push(number(3 + 3 * p)?);
        }
        let base = 1 + 3 * probes;
        let lifted_off = match fields[base] {
            "0" => false,
            "1" => true,
            other => return Err(at(&format!("lifted_off `{other}` is not 0 or 1"))),
        };
        let lift_off_points = fields[base + 2].parse().map_err(|_| at("lift_off_points is not an integer"))?;
        let first_lift_off_time = if fields[base + 3].is_empty() { None } else { Some(number(base + 3)?) };
        per_sample.push(SampleResult {
            index,
            max_dynamic_deflection: r_dm,
            impact_factor: ifs,
            moment_impact_factor: mifs,
            lifted_off,
            min_contact_force: number(base + 1)?,
            lift_off_points,
            first_lift_off_time,
            contact: None,
        });
    }
    if per_sample.len() != range.len() {
        return Err(format!(
            "{PART_SAMPLES}: {} samples, expected {} ({}..{})",
            per_sample.len(),
            range.len(),
            range.start,
            range.end
        ));
    }
    let expected = part_envelope_len(&range, probes, points);
    if envelope.len() as u64 != expected {
        return Err(format!("{PART_ENVELOPE}: {} bytes, expected {expected}", envelope.len()));
    }
    let width = probes * points;
    let mut blocks = Vec::new();
    let mut chunks = envelope.chunks_exact(16 + 16 * width);
    for (b, chunk) in chunks.by_ref().enumerate() {
        let u = |i: usize| u64::from_le_bytes(chunk[i..i + 8].try_into().expect("8 bytes"));
        let f = |i: usize| f64::from_le_bytes(chunk[16 + 8 * i..24 + 8 * i].try_into().expect("8 bytes"));
        let (first, count) = (u(0) as usize, u(8) as usize);
        let want_first = range.start + b * BLOCK;
        let want_count = BLOCK.min(range.end - want_first);
        if first != want_first || count != want_count {
            return Err(format!(
                "{PART_ENVELOPE}: block {b} holds samples {first}..{}, expected {want_first}..{}",
                first + count,
                want_first + want_count
            ));
        }
        let env_mean: Vec<f64> = (0..width).map(f).collect();
        let env_m2: Vec<f64> = (width..2 * width).map(f).collect();
        // A run writes finite partials only (a non-finite state fails the run), and a sum
        // of squared deviations is never negative (issue 29: forged NaN partials merged).
        if env_mean.iter().any(|x| !x.is_finite()) || env_m2.iter().any(|x| !(x.is_finite() && *x >= 0.0)) {
            return Err(format!(
                "{PART_ENVELOPE}: block {b} holds a value that is not finite (or a negative sum of squares): \
                 the part was not written by vbi"
            ));
        }
        blocks.push(BlockPartial { first, count, env_mean, env_m2 });
    }
    Ok(MonteCarloPart { samples, range, per_sample, blocks })
}

//! A bounded random-mutation fuzzer that builds on stable Rust (no libFuzzer):
//! it mutates the example scenarios and the bad corpus and feeds every mutant to
//! `vbi_fuzz::exercise`, catching panics.
//!
//! `cargo run --release --manifest-path fuzz/Cargo.toml --bin mutate -- SECONDS [SEED]`
//!
//! Each panicking input is written to `fuzz/artifacts/mutate/panic-<hash>.toml`.
//! The summary on stdout gives the run time, the number of inputs, how far they got,
//! and the panics found. Exit code 1 if any input panicked.

use std::collections::BTreeMap;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use vbi_fuzz::{Outcome, exercise};

/// Tokens worth splicing in: keys, table headers, extreme numbers, TOML punctuation.
const TOKENS: &[&str] = &[
    "nan",
    "inf",
    "-inf",
    "+nan",
    "0",
    "-0.0",
    "1e308",
    "-1e308",
    "5e-324",
    "1e-300",
    "9223372036854775807",
    "-9223372036854775808",
    "18446744073709551616",
    "0x7fffffff",
    "1_000",
    "0.0",
    "1.0",
    "2.5",
    "-1",
    "1e9",
    "true",
    "false",
    "\"\"",
    "\"x\"",
    "[]",
    "[[]]",
    "{}",
    "[1.0, 2.0]",
    "[0.0, 1e9]",
    "= ",
    "\n",
    ",",
    ".",
    "\"",
    "'",
    "#",
    "[bridge]",
    "[vehicle]",
    "[motion]",
    "[solver]",
    "[output]",
    "[road]",
    "[sweep]",
    "[[bridge.segments]]",
    "[vehicle.parameters]",
    "[motion.braking]",
    "[bridge.damping]",
    "spans",
    "modes",
    "elements_per_span",
    "bearing_stiffness",
    "supports",
    "damping",
    "ratio",
    "kind",
    "\"modal\"",
    "\"rayleigh\"",
    "segments",
    "from",
    "to",
    "flexural_rigidity",
    "E",
    "I",
    "mass_per_length",
    "density",
    "area",
    "section",
    "shape",
    "\"rectangular\"",
    "width",
    "depth",
    "taper",
    "\"parabolic\"",
    "model",
    "\"moving-force\"",
    "\"sprung-mass\"",
    "\"quarter-car\"",
    "\"half-car\"",
    "\"truck-5dof\"",
    "gravity",
    "parameters",
    "load",
    "mass",
    "stiffness",
    "kf",
    "J",
    "l1",
    "l3",
    "start",
    "initial_speed",
    "acceleration",
    "max_speed",
    "braking",
    "position",
    "deceleration",
    "rise_time",
    "free_vibration",
    "hold_after_stop",
    "duration",
    "time_step",
    "beta",
    "gamma",
    "probes",
    "class",
    "\"average\"",
    "\"H\"",
    "coefficient",
    "spectrum",
    "\"iso\"",
    "\"shaped\"",
    "cutoff",
    "n_min",
    "n_max",
    "waviness",
    "convention",
    "\"paper\"",
    "input",
    "\"spatial\"",
    "\"stationary\"",
    "\"nonstationary\"",
    "\"smooth\"",
    "initial",
    "\"zero\"",
    "seed",
    "samples",
    "grid_step",
    "patch_length",
    "profile_file",
    "analysis",
    "\"covariance\"",
    "characteristic_k",
    "motion.initial_speed",
    "road.input",
    "bridge.bearing_stiffness",
    "\"motion.acceleration\"",
    "name",
];

/// Extreme values for replacing a number of a seed.
const NUMBERS: &[&str] = &[
    "0",
    "0.0",
    "-0.0",
    "1e-12",
    "1e-300",
    "5e-324",
    "1e12",
    "1e300",
    "1e308",
    "-1",
    "-1e300",
    "nan",
    "inf",
    "-inf",
    "3",
    "1",
    "2",
    "100",
    "5000",
    "6000",
    "1e7",
    "1e8",
    "1e15",
    "1e16",
    "0.5",
    "0.25",
    "10",
    "0.05",
    "0.0500000001",
    "9223372036854775807",
    "-9223372036854775808",
];

/// xorshift64*: reproducible, no dependency.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    fn below(&mut self, n: usize) -> usize {
        if n == 0 { 0 } else { (self.next() % n as u64) as usize }
    }
}

fn seeds(root: &Path) -> Vec<String> {
    let mut out = Vec::new();
    for dir in ["examples", "crates/vbi-scenario/tests/bad"] {
        let Ok(entries) = std::fs::read_dir(root.join(dir)) else { continue };
        let mut paths: Vec<PathBuf> = entries
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|e| e == "toml"))
            .collect();
        paths.sort();
        for p in paths {
            if let Ok(text) = std::fs::read_to_string(&p) {
                out.push(text);
            }
        }
    }
    out
}

/// Byte ranges of the numbers in a text (a run of digits, signs, dots, e/E).
fn number_spans(text: &str) -> Vec<(usize, usize)> {
    let b = text.as_bytes();
    let mut spans = Vec::new();
    let mut i = 0;
    while i < b.len() {
        if b[i].is_ascii_digit() {
            let start = i;
            while i < b.len() && (b[i].is_ascii_alphanumeric() || matches!(b[i], b'.' | b'_' | b'+' | b'-')) {
                i += 1;
            }
            spans.push((start, i));
        } else {
            i += 1;
        }
    }
    spans
}

fn floor_boundary(s: &str, mut i: usize) -> usize {
    i = i.min(s.len());
    while !s.is_char_boundary(i) {
        i -= 1;
    }
    i
}

fn mutate(rng: &mut Rng, seeds: &[String], base: &str) -> String {
    let mut text = base.to_string();
    let rounds = 1 + rng.below(4);
    for _ in 0..rounds {
        let len = text.len();
        match rng.below(9) {
            // Replace a number by an extreme one.
            0 | 1 => {
                let spans = number_spans(&text);
                if !spans.is_empty() {
                    let (a, b) = spans[rng.below(spans.len())];
                    text.replace_range(a..b, NUMBERS[rng.below(NUMBERS.len())]);
                }
            }
            // Insert a token.
            2 | 3 => {
                let at = floor_boundary(&text, rng.below(len + 1));
                text.insert_str(at, TOKENS[rng.below(TOKENS.len())]);
            }
            // Delete a range.
            4 => {
                if len > 0 {
                    let a = floor_boundary(&text, rng.below(len));
                    let b = floor_boundary(&text, a + 1 + rng.below(16));
                    text.replace_range(a..b.max(a), "");
                }
            }
            // Duplicate, drop or swap lines.
            5 => {
                let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
                if !lines.is_empty() {
                    let i = rng.below(lines.len());
                    match rng.below(3) {
                        0 => {
                            let l = lines[i].clone();
                            lines.insert(rng.below(lines.len() + 1), l);
                        }
                        1 => {
                            lines.remove(i);
                        }
                        _ => {
                            let j = rng.below(lines.len());
                            lines.swap(i, j);
                        }
                    }
                    text = lines.join("\n");
                }
            }
            // Splice in lines of another seed.
            6 => {
                let other = &seeds[rng.below(seeds.len())];
                let other_lines: Vec<&str> = other.lines().collect();
                if !other_lines.is_empty() {
                    let a = rng.below(other_lines.len());
                    let b = (a + 1 + rng.below(8)).min(other_lines.len());
                    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
                    let at = rng.below(lines.len() + 1);
                    for (k, l) in other_lines[a..b].iter().enumerate() {
                        lines.insert(at + k, (*l).to_string());
                    }
                    text = lines.join("\n");
                }
            }
            // Flip one byte to a printable ASCII character.
            7 => {
                if len > 0 {
                    let at = floor_boundary(&text, rng.below(len));
                    let end = floor_boundary(&text, at + 1).max(at + 1).min(len);
                    let c = (b' ' + rng.below(95) as u8) as char;
                    if text.is_char_boundary(end) {
                        text.replace_range(at..end, &c.to_string());
                    }
                }
            }
            // Truncate.
            _ => {
                let at = floor_boundary(&text, rng.below(len + 1));
                text.truncate(at);
            }
        }
    }
    text
}

fn fnv1a(text: &str) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    h
}

fn main() {
    let mut args = std::env::args().skip(1);
    let seconds: f64 = args.next().and_then(|s| s.parse().ok()).unwrap_or(60.0);
    let seed: u64 = args.next().and_then(|s| s.parse().ok()).unwrap_or(0x5EED_1234_ABCD_0001);
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
    let seeds = seeds(&root);
    assert!(!seeds.is_empty(), "no seed scenarios found under {}", root.display());
    let artifacts = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("artifacts/mutate");

    // Keep the panic message; print nothing per panic (the summary lists them).
    let last_panic: Arc<Mutex<String>> = Arc::new(Mutex::new(String::new()));
    {
        let last_panic = Arc::clone(&last_panic);
        std::panic::set_hook(Box::new(move |info| {
            if let Ok(mut m) = last_panic.lock() {
                *m = info.to_string();
            }
        }));
    }

    let mut rng = Rng(seed | 1);
    // The mutants that got furthest become seeds too (a crude coverage proxy).
    let mut pool: Vec<String> = seeds.clone();
    let mut outcomes: BTreeMap<Outcome, u64> = BTreeMap::new();
    let mut panics: BTreeMap<String, (String, PathBuf)> = BTreeMap::new();
    let start = Instant::now();
    let limit = Duration::from_secs_f64(seconds.max(0.0));
    let mut inputs: u64 = 0;
    while start.elapsed() < limit {
        let base = pool[rng.below(pool.len())].clone();
        let text = mutate(&mut rng, &seeds, &base);
        inputs += 1;
        match catch_unwind(AssertUnwindSafe(|| exercise(&text))) {
            Ok(outcome) => {
                *outcomes.entry(outcome).or_default() += 1;
                if matches!(outcome, Outcome::Planned | Outcome::BuildRefused | Outcome::PlanRefused)
                    && pool.len() < 4000
                {
                    pool.push(text);
                }
            }
            Err(_) => {
                let message = last_panic.lock().map(|m| m.clone()).unwrap_or_default();
                // One artifact per distinct panic location.
                let location = message.lines().next().unwrap_or("").to_string();
                if let std::collections::btree_map::Entry::Vacant(slot) = panics.entry(location) {
                    let _ = std::fs::create_dir_all(&artifacts);
                    let path = artifacts.join(format!("panic-{:016x}.toml", fnv1a(&text)));
                    let _ = std::fs::write(&path, &text);
                    slot.insert((message, path));
                }
            }
        }
    }
    let elapsed = start.elapsed().as_secs_f64();
    println!(
        "mutate: {elapsed:.1} s, {inputs} inputs ({:.0}/s), seed {seed}, {} seed files",
        inputs as f64 / elapsed,
        seeds.len()
    );
    for (outcome, n) in &outcomes {
        println!("  {outcome:?}: {n}");
    }
    println!("  panics (distinct locations): {}", panics.len());
    for (message, path) in panics.values() {
        println!("  PANIC {message}\n    input: {}", path.display());
    }
    if !panics.is_empty() {
        std::process::exit(1);
    }
}

//! The parser never panics: truncated files, random corruption, and extreme values
//! substituted for every number of the examples. Each input must give `Ok` or a
//! rendered diagnostic; a panic fails the test and prints the input.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::PathBuf;

use vbi_scenario::parse_scenario;

fn examples() -> Vec<(String, String)> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples");
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .expect("examples/ exists")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    files
        .into_iter()
        .map(|p| (p.file_name().unwrap().to_string_lossy().to_string(), std::fs::read_to_string(&p).unwrap()))
        .collect()
}

/// Parse and render; report a panic with the input that caused it.
fn survives(text: &str, what: &str) -> Result<(), String> {
    catch_unwind(AssertUnwindSafe(|| match parse_scenario(text, "fuzz.toml") {
        Ok(spec) => {
            for w in &spec.warnings {
                let _ = w.render_plain();
            }
        }
        Err(e) => {
            let rendered = e.render_plain();
            assert!(!rendered.is_empty());
        }
    }))
    .map_err(|_| format!("panic on {what}:\n{text}"))
}

#[test]
fn truncated_examples_do_not_panic() {
    for (name, text) in examples() {
        let cuts: Vec<usize> = (0..text.len()).step_by(5).filter(|&i| text.is_char_boundary(i)).collect();
        for cut in cuts {
            survives(&text[..cut], &format!("{name} cut at byte {cut}")).unwrap();
        }
    }
}

#[test]
fn corrupted_examples_do_not_panic() {
    // A fixed linear congruential generator: reproducible, no dependency.
    let mut state: u64 = 0x9E37_79B9_7F4A_7C15;
    let mut next = move || {
        state = state.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
        (state >> 33) as usize
    };
    let alphabet: Vec<char> = "[]{}=\",.-+0123456789eEnaif#\n '_xX".chars().collect();
    for (name, text) in examples() {
        let chars: Vec<char> = text.chars().collect();
        for round in 0..150 {
            let mut mutated = chars.clone();
            for _ in 0..1 + next() % 4 {
                let at = next() % mutated.len();
                match next() % 3 {
                    0 => mutated[at] = alphabet[next() % alphabet.len()],
                    1 => {
                        mutated.remove(at);
                    }
                    _ => mutated.insert(at, alphabet[next() % alphabet.len()]),
                }
            }
            let s: String = mutated.into_iter().collect();
            survives(&s, &format!("{name} corruption {round}")).unwrap();
        }
    }
}

#[test]
fn extreme_values_do_not_panic() {
    let extremes = [
        "-1",
        "0",
        "-0.0",
        "nan",
        "-nan",
        "inf",
        "-inf",
        "1e308",
        "-1e308",
        "1e-308",
        "5e-324",
        "9223372036854775807",
        "-9223372036854775808",
        "\"x\"",
        "[]",
        "[1, 2, 3]",
        "{}",
        "true",
        "1979-05-27",
    ];
    for (name, text) in examples() {
        let lines: Vec<&str> = text.lines().collect();
        for (i, line) in lines.iter().enumerate() {
            let Some((key, rest)) = line.split_once(" = ") else {
                continue;
            };
            let value = rest.split('#').next().unwrap_or("").trim();
            let numeric = value.starts_with(|c: char| c.is_ascii_digit() || c == '-' || c == '[' || c == '"');
            if !numeric {
                continue;
            }
            for x in extremes {
                let mut copy = lines.clone();
                let replaced = format!("{key} = {x}");
                copy[i] = &replaced;
                let joined = copy.join("\n");
                survives(&joined, &format!("{name} line {} = {x}", i + 1)).unwrap();
            }
        }
    }
}

/// Deep nesting (arrays, inline tables, dotted keys, headers, sweep paths) is refused
/// by the TOML parser's recursion limit with a diagnostic, not a stack overflow.
#[test]
fn deep_nesting_is_refused() {
    let depth = 100_000;
    let texts = [
        format!("name = {}{}\n", "[".repeat(depth), "]".repeat(depth)),
        format!("a = {}1{}\n", "{b = ".repeat(depth), "}".repeat(depth)),
        format!("a{} = 1\n", ".b".repeat(depth)),
        format!("[a{}]\nx = 1\n", ".b".repeat(depth)),
        format!("[sweep]\na{} = [1]\n", ".b".repeat(depth)),
    ];
    for text in texts {
        let e = parse_scenario(&text, "deep.toml").expect_err("deep nesting must be refused");
        assert_eq!(e.kind(), vbi_scenario::ErrorKind::Syntax, "{e}");
    }
}

/// Oversized inputs are refused by their limits before any expensive work.
#[test]
fn oversized_lists_are_refused() {
    let base = "[bridge]\nflexural_rigidity = 9.6e9\nmass_per_length = 1.5e4\n\n[motion]\ninitial_speed = 10.0\n";
    let spans = format!("[bridge]\nspans = [{}]\n", vec!["1.0"; 100_000].join(", "));
    let text = format!("{}{}", spans, &base["[bridge]\n".len()..]);
    let e = parse_scenario(&text, "big.toml").unwrap_err();
    assert_eq!(e.key_path(), Some("bridge.spans"), "{e}");
    let sweep = format!(
        "[bridge]\nspans = [30.0]\n{}\n[sweep]\nmotion.initial_speed = [{}]\n",
        &base["[bridge]\n".len()..],
        vec!["1.0"; 20_000].join(", ")
    );
    let e = parse_scenario(&sweep, "big.toml").unwrap_err();
    assert_eq!(e.key_path(), Some("sweep.motion.initial_speed"), "{e}");
}

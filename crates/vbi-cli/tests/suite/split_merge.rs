//! Splitting a Monte Carlo study into sample ranges and merging the parts: the merge
//! writes exactly what one run writes, byte for byte, and refuses parts that are
//! missing, overlapping, of another study or changed, before writing anything.

use std::path::{Path, PathBuf};

use crate::common::*;

const FILES: [&str; 5] = ["summary.json", "history.csv", "samples.csv", "envelope.csv", "manifest.json"];

fn part(dir: &Path, name: &str, scenario: &str, samples: &str, range: &str, extra: &[&str]) -> PathBuf {
    let out = dir.join(name);
    let o = run(vbi()
        .args(["run", scenario, "--samples", samples, "--sample-range", range, "--quiet", "--out"])
        .arg(&out)
        .args(extra));
    assert_code(&o, 0);
    out
}

fn assert_identical(a: &Path, b: &Path) {
    for f in FILES {
        let (x, y) = (std::fs::read(a.join(f)).unwrap(), std::fs::read(b.join(f)).unwrap());
        assert!(x == y, "{f} differs between {} and {}", a.display(), b.display());
    }
}

/// Example 1 (1000 samples, three uneven parts given out of order) and Example 2 with a
/// seed override (a last part that ends at N, not on a block): the merge equals the
/// single run in every file, manifest included.
#[test]
fn merged_parts_are_byte_identical_to_one_run() {
    let dir = TempDir::new("merge");
    for (scenario, samples, ranges, extra) in [
        ("example1", "1000", vec!["640..1000", "0..64", "64..640"], vec![]),
        ("example2", "300", vec!["128..300", "0..128"], vec!["--seed", "7"]),
    ] {
        let whole = dir.join(&format!("{scenario}-whole"));
        let o = run(vbi().args(["run", scenario, "--samples", samples, "--quiet", "--out"]).arg(&whole).args(&extra));
        assert_code(&o, 0);
        let parts: Vec<PathBuf> = ranges
            .iter()
            .enumerate()
            .map(|(k, r)| part(dir.path(), &format!("{scenario}-part{k}"), scenario, samples, r, &extra))
            .collect();
        let merged = dir.join(&format!("{scenario}-merged"));
        let o = run(vbi().arg("merge").args(&parts).arg("--out").arg(&merged).arg("--quiet"));
        assert_code(&o, 0);
        assert_identical(&whole, &merged);
    }
}

/// Regression: a scenario file without `name` is named after its file, which the merge
/// does not have; the merged summary.json said "the scenario of the part `…`" and
/// differed from the single run's. part.json now records the name.
#[test]
fn merge_keeps_the_name_of_a_scenario_without_one() {
    let dir = TempDir::new("merge-name");
    let text: String = example1_text().lines().filter(|l| !l.starts_with("name")).map(|l| format!("{l}\n")).collect();
    let scenario = dir.join("unnamed.toml");
    std::fs::write(&scenario, text).unwrap();
    let scenario = scenario.to_str().unwrap();
    let whole = dir.join("whole");
    assert_code(&run(vbi().args(["run", scenario, "--samples", "100", "--quiet", "--out"]).arg(&whole)), 0);
    let parts = [
        part(dir.path(), "p0", scenario, "100", "0..64", &[]),
        part(dir.path(), "p1", scenario, "100", "64..100", &[]),
    ];
    let merged = dir.join("merged");
    assert_code(&run(vbi().arg("merge").args(&parts).arg("--out").arg(&merged).arg("--quiet")), 0);
    assert_eq!(json(&merged.join("summary.json"))["scenario"], "unnamed");
    assert_identical(&whole, &merged);
}

/// The issue's check: the same split and merge through 4 processes running at once.
#[test]
fn four_concurrent_processes_split_and_merge_exactly() {
    let dir = TempDir::new("merge4");
    let whole = dir.join("whole");
    assert_code(&run(vbi().args(["run", "example1", "--samples", "2000", "--quiet", "--out"]).arg(&whole)), 0);
    let ranges = ["0..512", "512..1024", "1024..1536", "1536..2000"];
    let children: Vec<(PathBuf, std::process::Child)> = ranges
        .iter()
        .enumerate()
        .map(|(k, r)| {
            let out = dir.join(&format!("part{k}"));
            let child = vbi()
                .args(["run", "example1", "--samples", "2000", "--sample-range", r, "--quiet", "--out"])
                .arg(&out)
                .env("RAYON_NUM_THREADS", "1")
                .stdout(std::process::Stdio::null())
                .spawn()
                .expect("vbi starts");
            (out, child)
        })
        .collect();
    let mut parts = Vec::new();
    for (out, mut child) in children {
        assert!(child.wait().unwrap().success(), "part {}", out.display());
        parts.push(out);
    }
    let merged = dir.join("merged");
    assert_code(&run(vbi().arg("merge").args(&parts).arg("--out").arg(&merged).arg("--quiet")), 0);
    assert_identical(&whole, &merged);
}

/// Bad parts exit 2, name the range or file at fault, and leave no output directory.
#[test]
fn bad_parts_are_refused_before_anything_is_written() {
    let dir = TempDir::new("merge-bad");
    let a = part(dir.path(), "a", "example1", "300", "0..128", &[]);
    let b = part(dir.path(), "b", "example1", "300", "128..300", &[]);
    let c = part(dir.path(), "c", "example1", "300", "64..192", &[]);
    let other_seed = part(dir.path(), "s", "example1", "300", "128..300", &["--seed", "9"]);
    let merged = dir.join("merged");
    let refuse = |parts: &[&PathBuf], expect: &[&str]| {
        let o = run(vbi().arg("merge").args(parts).arg("--out").arg(&merged));
        assert_code(&o, 2);
        // miette wraps long messages: compare with the line breaks and gutters removed.
        let err = stderr(&o).replace('│', " ").split_whitespace().collect::<Vec<_>>().join(" ");
        for e in expect {
            assert!(err.contains(e), "expected `{e}` in: {err}");
        }
        assert!(!err.contains("too large"), "{err}");
        assert!(!merged.exists(), "nothing is written on refusal");
    };
    refuse(&[&a], &["samples 128..300 of the 300 are in no part"]);
    refuse(&[&b], &["samples 0..128 of the 300 are in no part"]);
    refuse(&[&a, &b, &c], &["overlap on samples 64..128", "(0..128)", "(64..192)"]);
    refuse(&[&a, &other_seed], &["parts of different studies", "seed"]);
    // A changed byte in a part's samples is caught by its manifest.
    let tampered = dir.join("t");
    copy_dir(&b, &tampered);
    let path = tampered.join("part_samples.csv");
    let mut text = std::fs::read_to_string(&path).unwrap();
    let at = text.find("\n1").unwrap() + 5;
    text.replace_range(at..at + 1, if &text[at..at + 1] == "7" { "8" } else { "7" });
    std::fs::write(&path, text).unwrap();
    refuse(&[&a, &tampered], &["part_samples.csv", "does not match its manifest"]);
    // A directory that is not a part.
    let whole = dir.join("whole");
    assert_code(&run(vbi().args(["run", "example1", "--samples", "100", "--quiet", "--out"]).arg(&whole)), 0);
    refuse(&[&whole], &["is not a part of a split study"]);
}

/// `--sample-range` requests that cannot give a part are bad input (exit 2), checked
/// before any work: off the reduction blocks, outside 0..N, without --out, on a
/// covariance run, on a single run.
#[test]
fn bad_sample_ranges_are_bad_input() {
    let dir = TempDir::new("range-bad");
    let out = dir.join("out");
    for (args, expect) in [
        (vec!["run", "example1", "--samples", "300", "--sample-range", "100..200"], "multiples of 64"),
        (vec!["run", "example1", "--samples", "300", "--sample-range", "256..320"], "part of 0..300"),
        (vec!["run", "example1", "--samples", "300", "--sample-range", "5..2"], "not a sample range"),
        (vec!["run", "example1", "--samples", "300", "--covariance", "--sample-range", "0..64"], "covariance"),
        (vec!["run", "example1_smooth", "--sample-range", "0..64"], "give --samples N"),
    ] {
        let o = run(vbi().args(&args).arg("--out").arg(&out));
        assert_code(&o, 2);
        let err = stderr(&o).replace('│', " ").split_whitespace().collect::<Vec<_>>().join(" ");
        assert!(err.contains(expect), "{args:?}: expected `{expect}` in {err}");
        // Issue 29, item 15: these were all prefixed "request too large:".
        assert!(!err.contains("too large"), "{args:?}: {err}");
        assert!(!out.exists(), "{args:?} wrote {}", out.display());
    }
    let o = run(vbi().args(["run", "example1", "--samples", "300", "--sample-range", "0..64"]));
    assert_code(&o, 2);
    assert!(stderr(&o).contains("give --out DIR"), "{}", stderr(&o));
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        std::fs::copy(e.path(), to.join(e.file_name())).unwrap();
    }
}

/// Issue 29, item 4: `vbi merge p0 p1 --out p0` silently replaced part p0 by the merged
/// study, so the parts could not be merged again. `--out` equal to a part (also spelled
/// `p0/.`) or inside one is bad input (exit 2), and the part is untouched.
#[test]
fn issue_29_merge_refuses_to_write_into_a_part() {
    let dir = TempDir::new("merge-into-part");
    let p0 = part(dir.path(), "p0", "example1", "128", "0..64", &[]);
    let p1 = part(dir.path(), "p1", "example1", "128", "64..128", &[]);
    let before: Vec<Vec<u8>> =
        ["part.json", "manifest.json"].iter().map(|f| std::fs::read(p0.join(f)).unwrap()).collect();
    for out in [p0.clone(), p0.join("."), p0.join("merged")] {
        let o = run(vbi().arg("merge").arg(&p0).arg(&p1).arg("--out").arg(&out).arg("--quiet"));
        assert_code(&o, 2);
        assert!(stderr(&o).contains("part"), "{}", stderr(&o));
    }
    let after: Vec<Vec<u8>> =
        ["part.json", "manifest.json"].iter().map(|f| std::fs::read(p0.join(f)).unwrap()).collect();
    assert_eq!(before, after, "part p0 changed");
    let merged = dir.join("merged");
    assert_code(&run(vbi().arg("merge").arg(&p0).arg(&p1).arg("--out").arg(&merged).arg("--quiet")), 0);
}

/// Issue 29, items 5 and 6: a part file that is a FIFO hung `vbi merge` for ever, and a
/// listed file that is a symbolic link (to a file with the same bytes: a hash oracle on
/// any readable file) merged with exit 0. Both are bad input now, and quickly.
#[test]
fn issue_29_merge_refuses_special_and_linked_part_files() {
    let dir = TempDir::new("merge-special");
    let p0 = part(dir.path(), "p0", "example1", "128", "0..64", &[]);
    let p1 = part(dir.path(), "p1", "example1", "128", "64..128", &[]);
    // A link to a copy with the very same bytes: the hash matches, the link is refused.
    let copy = dir.join("copy.csv");
    std::fs::copy(p1.join("part_samples.csv"), &copy).unwrap();
    std::fs::remove_file(p1.join("part_samples.csv")).unwrap();
    std::os::unix::fs::symlink(&copy, p1.join("part_samples.csv")).unwrap();
    let o = run(vbi().arg("merge").arg(&p0).arg(&p1).arg("--out").arg(dir.join("m1")).arg("--quiet"));
    assert_code(&o, 2);
    assert!(stderr(&o).contains("symbolic link"), "{}", stderr(&o));
    // A FIFO in place of a listed file: refused without waiting for a writer.
    std::fs::remove_file(p1.join("part_samples.csv")).unwrap();
    let fifo = std::ffi::CString::new(p1.join("part_samples.csv").to_str().unwrap()).unwrap();
    assert_eq!(unsafe { libc::mkfifo(fifo.as_ptr(), 0o644) }, 0);
    let mut child = vbi()
        .arg("merge")
        .arg(&p0)
        .arg(&p1)
        .arg("--out")
        .arg(dir.join("m2"))
        .arg("--quiet")
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let started = std::time::Instant::now();
    while child.try_wait().unwrap().is_none() {
        if started.elapsed() > std::time::Duration::from_secs(60) {
            let _ = child.kill();
            panic!("vbi merge hangs on a FIFO part file");
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let o = child.wait_with_output().unwrap();
    assert_code(&o, 2);
    assert!(stderr(&o).contains("not a regular file"), "{}", stderr(&o));
    assert!(!dir.join("m1").join("summary.json").exists() && !dir.join("m2").join("summary.json").exists());
}

/// Issue 29, item 8: a forged part.json with `"points": 2^60` and resealed hashes made the
/// size arithmetic wrap, and merge panicked ("capacity overflow", exit 101). The points
/// are checked against the scenario's before any size is computed: exit 2.
#[test]
fn issue_29_a_forged_point_count_is_bad_input_not_a_panic() {
    let dir = TempDir::new("merge-forged-points");
    let p0 = part(dir.path(), "p0", "example1", "128", "0..64", &[]);
    let p1 = part(dir.path(), "p1", "example1", "128", "64..128", &[]);
    for p in [&p0, &p1] {
        let mut meta = json(&p.join("part.json"));
        meta["points"] = serde_json::json!(1u64 << 60);
        let text = serde_json::to_string_pretty(&meta).unwrap();
        std::fs::write(p.join("part.json"), &text).unwrap();
        let bytes = text.as_bytes();
        let mut manifest = json(&p.join("manifest.json"));
        let hash = vbi_output::transaction::sha256_hex(&text);
        manifest["file_sha256"]["part.json"] = serde_json::json!(hash);
        manifest["file_bytes"]["part.json"] = serde_json::json!(bytes.len());
        std::fs::write(p.join("manifest.json"), serde_json::to_vec_pretty(&manifest).unwrap()).unwrap();
    }
    let o = run(vbi().arg("merge").arg(&p0).arg(&p1).arg("--out").arg(dir.join("m")).arg("--quiet"));
    assert_code(&o, 2);
    assert!(stderr(&o).contains("time points"), "{}", stderr(&o));
}

/// Issue 29, item 14: a part was checked against the whole study's work. A 64-sample part
/// of a 4e7-sample study (its own records: a few MB) was refused with 4 GB available, and
/// every part of a 1e8-sample study by the work cap. A part is checked against its own
/// samples; the merge, which holds every sample's record, against the whole study's.
#[test]
fn issue_29_a_part_is_checked_against_its_own_work() {
    let dir = TempDir::new("part-own-work");
    for samples in ["40000000", "100000000"] {
        let out = dir.join(&format!("p{samples}"));
        let o = run(vbi()
            .env("VBI_MEMORY_AVAILABLE", "4e9")
            .args(["run", "example1", "--samples", samples, "--sample-range", "0..64", "--quiet", "--out"])
            .arg(&out));
        assert_code(&o, 0);
        assert_eq!(json(&out.join("part.json"))["samples"], serde_json::json!(samples.parse::<u64>().unwrap()));
    }
    // The whole study in one run is still refused (its memory), and so is its merge.
    let o = run(vbi().env("VBI_MEMORY_AVAILABLE", "4e9").args(["run", "example1", "--samples", "40000000", "--quiet"]));
    assert_code(&o, 2);
    let p0 = part(dir.path(), "q0", "example1", "128", "0..64", &[]);
    let p1 = part(dir.path(), "q1", "example1", "128", "64..128", &[]);
    let o = run(vbi()
        .env("VBI_MEMORY_AVAILABLE", "1e5")
        .arg("merge")
        .arg(&p0)
        .arg(&p1)
        .arg("--out")
        .arg(dir.join("m"))
        .arg("--quiet"));
    assert_code(&o, 2);
    assert!(flat(&stderr(&o)).contains("memory"), "{}", stderr(&o));
    assert!(!dir.join("m").exists());
}

/// Write `bytes` as `file` of part `p` and reseal the part's manifest (its hash and
/// length), as a forger would.
fn forge(p: &Path, file: &str, bytes: &[u8]) {
    std::fs::write(p.join(file), bytes).unwrap();
    let mut manifest = json(&p.join("manifest.json"));
    let hash = vbi_output::transaction::sha256_hex_bytes(bytes);
    manifest["file_sha256"][file] = serde_json::json!(hash);
    manifest["file_bytes"][file] = serde_json::json!(bytes.len());
    std::fs::write(p.join("manifest.json"), serde_json::to_vec_pretty(&manifest).unwrap()).unwrap();
}

/// Issue 29, item 16: merge accepted a forged `scenario_name` (control characters, 5 MB)
/// into summary.json, NaN envelope partials, and unchecked `block` and `probes` values.
/// Each is bad input (exit 2) with nothing written, after the manifest was resealed.
#[test]
fn issue_29_forged_part_fields_are_bad_input() {
    let dir = TempDir::new("merge-forged-fields");
    let meta_cases: Vec<(&str, serde_json::Value, &str)> = vec![
        ("scenario_name", serde_json::json!(format!("evil\u{1b}[2J{}", "x".repeat(5 << 20))), "scenario_name"),
        ("scenario_name", serde_json::json!("tab\tname"), "scenario_name"),
        ("block", serde_json::json!(32), "block"),
        ("probes", serde_json::json!(7), "probes"),
    ];
    for (i, (key, value, needle)) in meta_cases.into_iter().enumerate() {
        let p0 = part(dir.path(), &format!("a{i}"), "example1", "128", "0..64", &[]);
        let p1 = part(dir.path(), &format!("b{i}"), "example1", "128", "64..128", &[]);
        for p in [&p0, &p1] {
            let mut meta = json(&p.join("part.json"));
            meta[key] = value.clone();
            forge(p, "part.json", serde_json::to_string_pretty(&meta).unwrap().as_bytes());
        }
        let out = dir.join(&format!("m{i}"));
        let o = run(vbi().arg("merge").arg(&p0).arg(&p1).arg("--out").arg(&out).arg("--quiet"));
        assert_code(&o, 2);
        let err = stderr(&o);
        assert!(flat(&err).contains(needle) && err.len() < 2000, "{key}: {}", &err[..err.len().min(2000)]);
        assert!(!out.exists(), "{key}: nothing is written");
    }
    // A NaN in the envelope partials.
    let p0 = part(dir.path(), "n0", "example1", "128", "0..64", &[]);
    let p1 = part(dir.path(), "n1", "example1", "128", "64..128", &[]);
    let mut envelope = std::fs::read(p1.join("part_envelope.bin")).unwrap();
    envelope[16..24].copy_from_slice(&f64::NAN.to_le_bytes());
    forge(&p1, "part_envelope.bin", &envelope);
    let out = dir.join("mnan");
    let o = run(vbi().arg("merge").arg(&p0).arg(&p1).arg("--out").arg(&out).arg("--quiet"));
    assert_code(&o, 2);
    assert!(flat(&stderr(&o)).contains("not finite"), "{}", stderr(&o));
    assert!(!out.exists());
}

/// fuzz/merge_parts.py's first hour found one class (25 inputs of 1.1e5): a resealed
/// part_samples.csv holding 1e308 or inf made the merged standard deviation infinite,
/// and merge exited 1 blaming `solver.time_step`. A non-finite sample is refused as it is
/// read, and a merge whose statistics are not finite is bad input (exit 2) that names
/// the changed part as the cause, with nothing written.
#[test]
fn issue_29_forged_extreme_samples_are_bad_input() {
    let dir = TempDir::new("merge-extreme-samples");
    for (i, value) in ["1e308", "inf", "NaN"].into_iter().enumerate() {
        let p0 = part(dir.path(), &format!("x{i}"), "example1", "128", "0..64", &[]);
        let p1 = part(dir.path(), &format!("y{i}"), "example1", "128", "64..128", &[]);
        let text = std::fs::read_to_string(p1.join("part_samples.csv")).unwrap();
        let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
        let mut fields: Vec<String> = lines[1].split(',').map(str::to_string).collect();
        fields[2] = value.to_string(); // impact_factor_1 of sample 64
        lines[1] = fields.join(",");
        forge(&p1, "part_samples.csv", (lines.join("\n") + "\n").as_bytes());
        let out = dir.join(&format!("m{i}"));
        let o = run(vbi().arg("merge").arg(&p0).arg(&p1).arg("--out").arg(&out).arg("--quiet"));
        assert_code(&o, 2);
        let err = flat(&stderr(&o));
        assert!(err.contains("finite") && !err.contains("time_step`"), "{value}: {err}");
        assert!(!out.exists(), "{value}: nothing is written");
    }
}

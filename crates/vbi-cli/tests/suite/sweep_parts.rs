//! Splitting a sweep into cell ranges (`vbi sweep --cells A..B`) and merging the parts:
//! the merge writes exactly what one `vbi sweep` writes (sweep.csv, sweep.md and
//! manifest.json, byte for byte; they hold no timing), and refuses parts that are
//! missing, overlapping, of another sweep, of another vbi, changed, or of another kind,
//! before writing anything. Kept cheap: 8 samples per cell, 6 cells.

use std::path::{Path, PathBuf};

use crate::common::*;

const FILES: [&str; 3] = ["sweep.csv", "sweep.md", "manifest.json"];

/// Example 1 with 8 samples, without its `name` (so that the sweep is named after its
/// file, which the merge must keep), over 3 speeds × 2 wheel inputs: 6 cells.
fn small_sweep(dir: &TempDir, file: &str, samples: &str) -> PathBuf {
    let text: String = example1_text()
        .replace("samples = 100", &format!("samples = {samples}"))
        .lines()
        .filter(|l| !l.starts_with("name"))
        .map(|l| format!("{l}\n"))
        .collect::<String>()
        + "\n[sweep]\nmotion.initial_speed = [10.0, 15.0, 20.0]\nroad.input = [\"stationary\", \"nonstationary\"]\n";
    let path = dir.join(file);
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    std::fs::write(&path, text).unwrap();
    path
}

fn sweep_part(dir: &TempDir, name: &str, scenario: &Path, cells: &str, extra: &[&str]) -> PathBuf {
    let out = dir.join(name);
    let o = run(vbi().arg("sweep").arg(scenario).args(["--cells", cells, "--quiet", "--out"]).arg(&out).args(extra));
    assert_code(&o, 0);
    assert_eq!(entries(&out), ["manifest.json", "sweep_part.csv", "sweep_part.json", "sweep_part.md"]);
    out
}

fn merge(parts: &[&PathBuf], out: &Path) -> std::process::Output {
    run(vbi().arg("merge").args(parts).arg("--out").arg(out).arg("--quiet"))
}

fn assert_identical(a: &Path, b: &Path) {
    for f in FILES {
        let (x, y) = (std::fs::read(a.join(f)).unwrap(), std::fs::read(b.join(f)).unwrap());
        assert!(x == y, "{f} differs between {} and {}", a.display(), b.display());
    }
    assert_eq!(entries(a), entries(b));
}

/// A Monte Carlo sweep in three uneven parts given out of order (with `--seed`), and a
/// covariance sweep in two: the merge equals the single sweep in every file, manifest
/// included, and prints the same table.
#[test]
fn merged_sweep_parts_are_byte_identical_to_one_sweep() {
    let dir = TempDir::new("sweep-merge");
    let scenario = small_sweep(&dir, "speeds.toml", "8");
    let whole = dir.join("whole");
    let single = run(vbi().arg("sweep").arg(&scenario).args(["--seed", "3", "--quiet", "--out"]).arg(&whole));
    assert_code(&single, 0);
    let parts = [("p2", "5..6"), ("p0", "0..1"), ("p1", "1..5")]
        .map(|(name, cells)| sweep_part(&dir, name, &scenario, cells, &["--seed", "3"]));
    let merged = dir.join("merged");
    let o = merge(&parts.iter().collect::<Vec<_>>(), &merged);
    assert_code(&o, 0);
    assert_identical(&whole, &merged);
    assert!(stdout(&o).contains(&std::fs::read_to_string(whole.join("sweep.md")).unwrap()), "{}", stdout(&o));

    let text = std::fs::read_to_string(&scenario).unwrap().replace("samples = 8", "analysis = \"covariance\"");
    let covariance = dir.join("covariance.toml");
    std::fs::write(&covariance, text).unwrap();
    let whole = dir.join("cov-whole");
    assert_code(&run(vbi().arg("sweep").arg(&covariance).arg("--quiet").arg("--out").arg(&whole)), 0);
    let parts = [("c1", "4..6"), ("c0", "0..4")].map(|(name, cells)| sweep_part(&dir, name, &covariance, cells, &[]));
    let merged = dir.join("cov-merged");
    assert_code(&merge(&parts.iter().collect::<Vec<_>>(), &merged), 0);
    assert_identical(&whole, &merged);
}

/// Run `vbi merge` on `parts`, expect exit 2 with every phrase of `expect` in the
/// diagnostic, and no output directory.
#[track_caller]
fn refuse(parts: &[&PathBuf], out: &Path, expect: &[&str]) {
    let o = merge(parts, out);
    assert_code(&o, 2);
    let err = flat(&stderr(&o));
    for e in expect {
        assert!(err.contains(e), "expected `{e}` in: {err}");
    }
    assert!(!out.exists(), "nothing is written on refusal");
}

/// Cells in no part: the missing range is named, with the parts around it.
#[test]
fn missing_cells_are_named() {
    let dir = TempDir::new("sweep-missing");
    let scenario = small_sweep(&dir, "s.toml", "8");
    let a = sweep_part(&dir, "a", &scenario, "0..2", &[]);
    let c = sweep_part(&dir, "c", &scenario, "4..6", &[]);
    let out = dir.join("merged");
    refuse(&[&a, &c], &out, &["cells 2..4 of the 6 are in no part", "`", "a`", "c`"]);
    refuse(&[&a], &out, &["cells 2..6 of the 6 are in no part"]);
    refuse(&[&c], &out, &["cells 0..4 of the 6 are in no part"]);
}

/// Two parts that share cells: both are named, with their ranges and the overlap.
#[test]
fn overlapping_cells_are_named() {
    let dir = TempDir::new("sweep-overlap");
    let scenario = small_sweep(&dir, "s.toml", "8");
    let a = sweep_part(&dir, "a", &scenario, "0..3", &[]);
    let b = sweep_part(&dir, "b", &scenario, "2..6", &[]);
    refuse(&[&b, &a], &dir.join("merged"), &["(0..3)", "(2..6)", "overlap on cells 2..3"]);
}

/// Parts of another sweep: another seed, another scenario text (here another sample
/// count), another vbi version (part and manifest rewritten consistently, so that only
/// the version differs).
#[test]
fn parts_of_different_sweeps_are_refused() {
    let dir = TempDir::new("sweep-mismatch");
    let scenario = small_sweep(&dir, "s.toml", "8");
    let a = sweep_part(&dir, "a", &scenario, "0..3", &[]);
    let b = sweep_part(&dir, "b", &scenario, "3..6", &[]);
    let out = dir.join("merged");
    let seeded = sweep_part(&dir, "seeded", &scenario, "3..6", &["--seed", "9"]);
    refuse(&[&a, &seeded], &out, &["parts of different studies", "seed"]);
    let other = small_sweep(&dir, "other/s.toml", "16");
    let other_text = sweep_part(&dir, "other-text", &other, "3..6", &[]);
    refuse(&[&a, &other_text], &out, &["parts of different studies", "scenario text (SHA-256"]);

    let old = dir.join("old");
    copy_dir(&b, &old);
    let meta_path = old.join("sweep_part.json");
    let meta = std::fs::read_to_string(&meta_path).unwrap().replace(env!("CARGO_PKG_VERSION"), "9.9.9");
    std::fs::write(&meta_path, &meta).unwrap();
    let manifest_path = old.join("manifest.json");
    let mut manifest = json(&manifest_path);
    manifest["file_sha256"]["sweep_part.json"] = vbi_output::transaction::sha256_hex(&meta).into();
    manifest["file_bytes"]["sweep_part.json"] = meta.len().into();
    std::fs::write(&manifest_path, serde_json::to_string_pretty(&manifest).unwrap()).unwrap();
    refuse(&[&a, &old], &out, &["parts of different studies", "vbi version", "9.9.9"]);
    refuse(&[&old, &a], &out, &["was written by vbi \"9.9.9\""]);
}

/// A changed byte in a part's rows, or a file of the part removed: caught by its
/// manifest, the part and the file named.
#[test]
fn tampered_or_incomplete_sweep_parts_are_refused() {
    let dir = TempDir::new("sweep-tamper");
    let scenario = small_sweep(&dir, "s.toml", "8");
    let a = sweep_part(&dir, "a", &scenario, "0..3", &[]);
    let b = sweep_part(&dir, "b", &scenario, "3..6", &[]);
    let out = dir.join("merged");
    let tampered = dir.join("tampered");
    copy_dir(&b, &tampered);
    let path = tampered.join("sweep_part.csv");
    let text = std::fs::read_to_string(&path).unwrap();
    let at = text.rfind("e-").unwrap() - 1;
    let mut changed = text.clone();
    changed.replace_range(at..at + 1, if &text[at..at + 1] == "7" { "8" } else { "7" });
    std::fs::write(&path, changed).unwrap();
    refuse(&[&a, &tampered], &out, &["tampered`", "`sweep_part.csv` does not match its manifest"]);
    let incomplete = dir.join("incomplete");
    copy_dir(&b, &incomplete);
    std::fs::remove_file(incomplete.join("sweep_part.md")).unwrap();
    refuse(&[&a, &incomplete], &out, &["incomplete`", "`sweep_part.md` is missing", "the part is incomplete"]);
}

/// A Monte Carlo part and a sweep part do not merge: both are named with their kinds.
#[test]
fn parts_of_different_kinds_are_refused() {
    let dir = TempDir::new("sweep-kinds");
    let scenario = small_sweep(&dir, "s.toml", "8");
    let a = sweep_part(&dir, "a", &scenario, "0..6", &[]);
    let mc = dir.join("mc");
    assert_code(
        &run(vbi()
            .args(["run", "example1", "--samples", "100", "--sample-range", "0..100", "--quiet", "--out"])
            .arg(&mc)),
        0,
    );
    refuse(
        &[&a, &mc],
        &dir.join("merged"),
        &["a part of a split sweep", "a part of a split Monte Carlo study", "one study at a time"],
    );
}

/// `--cells` ranges that cannot give a part are bad input (exit 2) naming the flag, the
/// value and what is allowed, before any work (no output directory): malformed, empty,
/// reversed, beyond the grid's cells, and without --out.
#[test]
fn bad_cell_ranges_are_bad_input() {
    let dir = TempDir::new("sweep-cells-bad");
    let scenario = small_sweep(&dir, "s.toml", "8");
    let out = dir.join("out");
    for (cells, expect) in [
        ("a..b", "`a..b` is not two whole numbers A..B"),
        ("3", "`3` is not A..B"),
        ("2..2", "`2..2` is empty"),
        ("4..1", "`4..1` is reversed"),
        ("0..7", "--cells 0..7: the sweep has 6 cells"),
        ("6..8", "0 ≤ A < B ≤ 6"),
    ] {
        let o = run(vbi().arg("sweep").arg(&scenario).args(["--cells", cells, "--out"]).arg(&out));
        assert_code(&o, 2);
        let err = flat(&stderr(&o));
        assert!(err.contains(expect), "--cells {cells}: expected `{expect}` in {err}");
        assert!(err.contains("--cells") && err.contains("A..B"), "--cells {cells}: {err}");
        assert!(!out.exists(), "--cells {cells}: nothing is written");
    }
    let o = run(vbi().arg("sweep").arg(&scenario).args(["--cells", "0..2"]));
    assert_code(&o, 2);
    assert!(flat(&stderr(&o)).contains("give --out DIR"), "{}", stderr(&o));
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        std::fs::copy(e.path(), to.join(e.file_name())).unwrap();
    }
}

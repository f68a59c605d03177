//! An interrupted run leaves nothing, or a result clearly marked partial (issue 6):
//! `vbi run --out DIR` makes `DIR/.vbi-partial-<pid>/` before it computes, stages its
//! files there, and renames them into DIR only at the end, under the directory's lock,
//! removing an earlier manifest.json and the earlier run's files first and renaming the
//! new manifest in last (crates/vbi-cli/src/output.rs, docs/robustness.md). The next
//! run removes the staging directories that killed runs left.
//!
//! The test kills (SIGKILL: `Child::kill` on Unix) Monte Carlo runs of Example 1 while
//! they compute and while they write, in a directory that already holds a completed
//! run, and checks after each kill that
//! - summary.json is a complete, valid JSON document (the earlier one or the new one);
//! - no visible file is truncated (every CSV ends with a newline, all rows have the
//!   header's number of fields);
//! - if manifest.json is there, every file it lists is there with the SHA-256 it
//!   records (the files belong to the run it describes); if it is not, a
//!   `.vbi-partial-*` directory marks the directory as partial.

use std::path::Path;
use std::process::{Child, Stdio};
use std::time::{Duration, Instant};

use crate::common::*;

fn spawn_run(out: &Path, samples: &str, seed: &str) -> Child {
    vbi()
        .args(["run", "example1", "--quiet", "--samples", samples, "--seed", seed, "--out"])
        .arg(out)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("spawn vbi")
}

fn staging_present(out: &Path) -> bool {
    entries(out).iter().any(|n| n.starts_with(".vbi-partial-"))
}

/// The invariants of the module doc; returns a short description of the state seen.
fn check_state(out: &Path) -> &'static str {
    let names = entries(out);
    let visible: Vec<&String> = names.iter().filter(|n| !n.starts_with('.')).collect();
    let summary = out.join("summary.json");
    assert!(summary.exists(), "summary.json of the completed run vanished: {names:?}");
    let text = std::fs::read_to_string(&summary).unwrap();
    let v: serde_json::Value =
        serde_json::from_str(&text).unwrap_or_else(|e| panic!("truncated or invalid summary.json ({e}): {names:?}"));
    assert!(v["probes"][0]["impact_factor_stats"]["mean"].is_number(), "incomplete summary.json");
    for name in visible.iter().filter(|n| n.ends_with(".csv")) {
        let t = std::fs::read_to_string(out.join(name)).unwrap();
        assert!(t.ends_with('\n'), "{name} is truncated");
        let (header, rows) = csv(&t);
        assert!(rows.iter().all(|r| r.len() == header.len()), "{name} has a short row");
    }
    if out.join("manifest.json").exists() {
        let m = json(&out.join("manifest.json"));
        for (name, hash) in m["file_sha256"].as_object().expect("file_sha256") {
            let bytes = std::fs::read(out.join(name)).unwrap_or_else(|_| panic!("manifest lists missing {name}"));
            let o = std::process::Command::new("sha256sum").arg(out.join(name)).output().unwrap();
            let actual = String::from_utf8(o.stdout).unwrap();
            assert!(!bytes.is_empty());
            assert_eq!(actual.split_whitespace().next(), hash.as_str(), "{name} does not belong to its manifest");
        }
        if staging_present(out) { "manifest + staging" } else { "complete" }
    } else {
        assert!(staging_present(out), "no manifest.json and no .vbi-partial-* marker: {names:?}");
        "no manifest, staging"
    }
}

#[test]
fn killed_monte_carlo_runs_leave_no_truncated_summary() {
    let dir = TempDir::new("kill");
    let out = dir.join("out");
    assert_code(&run(vbi().args(["run", "example1", "--quiet", "--samples", "20", "--out"]).arg(&out)), 0);
    let completed = entries(&out);
    let summary_before = std::fs::read(out.join("summary.json")).unwrap();
    assert_eq!(check_state(&out), "complete");

    // Killed while computing (200 000 samples take tens of seconds): the visible files
    // do not change. Since issue 17 the staging directory is made before the
    // computation (the output path is checked first), so a SIGKILL leaves it behind as
    // debris, which the next run into the directory removes.
    let visible = |names: Vec<String>| names.into_iter().filter(|n| !n.starts_with('.')).collect::<Vec<_>>();
    let mut child = spawn_run(&out, "200000", "2");
    std::thread::sleep(Duration::from_millis(800));
    if child.try_wait().unwrap().is_none() {
        child.kill().unwrap();
        child.wait().unwrap();
        assert_eq!(visible(entries(&out)), completed);
        assert_eq!(std::fs::read(out.join("summary.json")).unwrap(), summary_before);
    } else {
        // A machine fast enough to finish 200 000 samples in 0.8 s: a complete result.
        assert_eq!(check_state(&out), "complete");
    }

    // Killed while writing: wait for the first staged file of this run to appear
    // (history.csv inside its staging directory), then kill after a delay (0 to 20 ms
    // spans the writes into staging and the renames).
    let mut seen = Vec::new();
    for (i, delay_ms) in [0u64, 1, 3, 8, 20, 40, 80].into_iter().enumerate() {
        let mut child = spawn_run(&out, "20000", &(10 + i).to_string());
        let marker = out.join(format!(".vbi-partial-{}", child.id())).join("history.csv");
        let start = Instant::now();
        let mut exited = false;
        while !marker.exists() {
            if child.try_wait().unwrap().is_some() {
                exited = true;
                break;
            }
            assert!(start.elapsed() < Duration::from_secs(50), "the run never staged its files");
            std::thread::sleep(Duration::from_micros(200));
        }
        std::thread::sleep(Duration::from_millis(delay_ms));
        let _ = child.kill();
        let status = child.wait().unwrap();
        let state = check_state(&out);
        let earlier = std::fs::read(out.join("summary.json")).unwrap() == summary_before;
        let which = if earlier { "earlier summary.json" } else { "new summary.json" };
        seen.push(format!("delay {delay_ms} ms: {state}, {which} (exited by itself: {})", exited || status.success()));
    }
    eprintln!("states after the kills: {seen:#?}");

    // A later run in the same directory completes normally and removes the debris of
    // the killed runs (their staging directories' owner locks are free).
    assert_code(&run(vbi().args(["run", "example1", "--quiet", "--samples", "20", "--out"]).arg(&out)), 0);
    assert_eq!(std::fs::read(out.join("summary.json")).unwrap(), summary_before);
    assert_eq!(check_state(&out), "complete");
    assert_eq!(entries(&out), completed, "debris or stale files left");
}

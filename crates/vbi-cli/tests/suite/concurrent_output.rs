//! Concurrent runs into one `--out` directory never mix their files (issue 17, item 1).
//!
//! The reproduction: four different runs (`example1 --samples 300`, `example1_smooth`,
//! `example1 --covariance`, `example2 --samples 50`) started at once into one
//! directory. Before publishing became a transaction under the directory's lock
//! (crates/vbi-cli/src/output.rs), in about 1 trial in 10 the manifest's hashes did not
//! match the files, files of the other runs stayed behind unlisted, and `vbi plot` drew
//! the mixture. Here, after each of 20 trials, the directory must hold exactly one
//! complete run: every file listed, every hash matching, nothing unlisted (no stale
//! file, no lock file, no staging directory), and the file set of one of the four runs.

use std::collections::BTreeSet;
use std::path::Path;
use std::process::Stdio;

use crate::common::*;

/// SHA-256 by coreutils' `sha256sum`, independent of vbi's.
fn sha256sum(path: &Path) -> String {
    let o = std::process::Command::new("sha256sum").arg(path).output().expect("sha256sum runs");
    String::from_utf8(o.stdout).unwrap().split_whitespace().next().unwrap_or_default().to_string()
}

/// The four runs and the files each writes.
fn runs() -> Vec<(Vec<&'static str>, BTreeSet<&'static str>)> {
    let set = |v: &[&'static str]| v.iter().copied().collect::<BTreeSet<_>>();
    vec![
        (
            vec!["run", "example1", "--samples", "300"],
            set(&["history.csv", "samples.csv", "envelope.csv", "summary.json"]),
        ),
        (vec!["run", "example1_smooth"], set(&["history.csv", "summary.json"])),
        (
            vec!["run", "example1", "--covariance"],
            set(&["history.csv", "envelope.csv", "covariance.csv", "maximum.csv", "summary.json"]),
        ),
        (
            vec!["run", "example2", "--samples", "50"],
            set(&["history.csv", "samples.csv", "envelope.csv", "summary.json"]),
        ),
    ]
}

/// The directory holds one complete run; returns the index of the run it is.
fn check_one_complete_run(out: &Path, trial: usize) -> usize {
    let names = entries(out);
    let m = json(&out.join("manifest.json"));
    let listed: BTreeSet<String> =
        m["files"].as_array().expect("files").iter().map(|f| f.as_str().unwrap().to_string()).collect();
    let present: BTreeSet<String> = names.iter().filter(|n| *n != "manifest.json").cloned().collect();
    assert_eq!(listed, present, "trial {trial}: listed files vs directory (unlisted or missing files)");
    for name in &listed {
        assert_eq!(m["file_sha256"][name].as_str(), Some(sha256sum(&out.join(name)).as_str()), "trial {trial}: {name}");
    }
    let listed: BTreeSet<&str> = listed.iter().map(String::as_str).collect();
    let overrides = &m["overrides"];
    let which = runs()
        .iter()
        .position(|(args, files)| {
            let samples = args.iter().position(|a| *a == "--samples").map(|i| args[i + 1].parse::<u64>().unwrap());
            let cov = args.contains(&"--covariance");
            *files == listed
                && overrides["samples"].as_u64() == samples
                && (overrides["analysis"].as_str() == Some("covariance")) == cov
                && m["scenario"].as_str().unwrap().contains(&format!("name = \"{}\"", args[1]))
        })
        .unwrap_or_else(|| panic!("trial {trial}: the directory is none of the four runs: {listed:?}, {overrides}"));
    // The summary belongs to the same run as the manifest.
    let summary = json(&out.join("summary.json"));
    assert!(summary["scenario"].as_str().is_some_and(|s| s.starts_with(runs()[which].0[1])), "trial {trial}");
    which
}

#[test]
fn four_concurrent_runs_into_one_directory_leave_one_complete_run() {
    let dir = TempDir::new("concurrent");
    let out = dir.join("out");
    let mut winners = [0usize; 4];
    let mut waits = 0;
    for trial in 0..20 {
        let children: Vec<_> = runs()
            .into_iter()
            .map(|(args, _)| {
                vbi().args(&args).arg("--quiet").arg("--out").arg(&out).stdout(Stdio::null()).spawn().expect("spawn")
            })
            .collect();
        for child in children {
            let o = child.wait_with_output().unwrap();
            assert!(o.status.success(), "trial {trial}: a run failed: {}", stderr(&o));
            waits += usize::from(stderr(&o).contains("waiting for another vbi process"));
        }
        winners[check_one_complete_run(&out, trial)] += 1;
    }
    eprintln!("last publisher per run over 20 trials: {winners:?}; runs that waited for the lock: {waits}");
}

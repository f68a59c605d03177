//! Publishing an output directory is one transaction (issue 17, items 3, 9 and 10):
//! stale files of an earlier run go, the manifest records what the command line
//! changed, staging debris is removed (on SIGINT/SIGTERM by the run itself, after a
//! kill by the next run), and `vbi plot` draws only what the manifest vouches for.

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use crate::common::*;

/// A run into a used directory once kept the earlier run's covariance.csv and
/// envelope.csv, unlisted, and `vbi plot` drew them (and the earlier figures stayed).
/// A file that vbi does not write (notes.txt) is left alone.
#[test]
fn stale_files_of_an_earlier_run_are_removed() {
    let dir = TempDir::new("stale");
    let out = dir.join("out");
    assert_code(&run(vbi().args(["run", "example1", "--covariance", "--quiet", "--out"]).arg(&out)), 0);
    assert_code(&run(vbi().arg("plot").arg(&out)), 0);
    assert!(out.join("covariance.csv").exists() && out.join("deflection_envelope.svg").exists());
    std::fs::write(out.join("notes.txt"), "mine").unwrap();
    assert_code(&run(vbi().args(["run", "example1_smooth", "--quiet", "--out"]).arg(&out)), 0);
    assert_eq!(entries(&out), ["history.csv", "manifest.json", "notes.txt", "summary.json"]);
}

/// After `--samples 3000` the manifest's scenario text still said `samples = 100`:
/// the overrides and the effective scenario are now recorded beside the original text.
#[test]
fn manifest_records_command_line_overrides() {
    let dir = TempDir::new("overrides");
    let out = dir.join("out");
    let args = ["run", "example1", "--samples", "30", "--seed", "7", "--covariance", "--quiet", "--out"];
    assert_code(&run(vbi().args(args).arg(&out)), 0);
    let m = json(&out.join("manifest.json"));
    assert_eq!(m["overrides"]["samples"], 30);
    assert_eq!(m["overrides"]["seed"], 7);
    assert_eq!(m["overrides"]["analysis"], "covariance");
    let effective: toml::Table = m["effective_scenario"].as_str().unwrap().parse().expect("effective scenario is TOML");
    assert_eq!(effective["road"]["samples"].as_integer(), Some(30));
    assert_eq!(effective["road"]["seed"].as_integer(), Some(7));
    assert_eq!(effective["road"]["analysis"].as_str(), Some("covariance"));
    assert!(m["scenario"].as_str().unwrap().contains("samples = 100"), "the original text is kept");
    // Without overrides: an empty object, and the effective scenario is the text itself.
    assert_code(&run(vbi().args(["run", "example1_smooth", "--quiet", "--out"]).arg(&out)), 0);
    let m = json(&out.join("manifest.json"));
    assert_eq!(m["overrides"], serde_json::json!({}));
    assert_eq!(m["effective_scenario"], m["scenario"]);
}

/// Staging directories of dead processes (SIGKILL, or from before this version, with no
/// owner lock) are removed by the next run into the directory; a staging directory of
/// a live run is not.
#[test]
fn debris_of_dead_runs_is_removed_by_the_next_run() {
    let dir = TempDir::new("debris");
    let out = dir.join("out");
    std::fs::create_dir_all(out.join(".vbi-partial-4000000/")).unwrap();
    std::fs::write(out.join(".vbi-partial-4000000/history.csv"), "time\n").unwrap();
    // A live run's staging: its owner lock is held by this test process.
    let live = out.join(".vbi-partial-live");
    std::fs::create_dir_all(&live).unwrap();
    let owner = std::fs::File::create(live.join(".owner")).unwrap();
    owner.lock().unwrap();
    assert_code(&run(vbi().args(["run", "example1_smooth", "--quiet", "--out"]).arg(&out)), 0);
    assert_eq!(entries(&out), [".vbi-partial-live", "history.csv", "manifest.json", "summary.json"]);
    drop(owner);
    assert_code(&run(vbi().args(["run", "example1_smooth", "--quiet", "--out"]).arg(&out)), 0);
    assert_eq!(entries(&out), ["history.csv", "manifest.json", "summary.json"]);
}

/// SIGINT or SIGTERM during a run once left `.vbi-partial-<pid>/` behind: the run now
/// removes it before exiting (exit code 128 + the signal), and the directory it created
/// for the run is removed too when nothing else is in it.
#[test]
fn sigint_and_sigterm_remove_the_staging_directory() {
    for (signal, code) in [("INT", 130), ("TERM", 143)] {
        let dir = TempDir::new("signal");
        let out = dir.join("out");
        let mut child = vbi()
            .args(["run", "example1", "--samples", "2000000", "--quiet", "--out"])
            .arg(&out)
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        let marker = out.join(format!(".vbi-partial-{}", child.id()));
        let start = Instant::now();
        while !marker.exists() {
            assert!(child.try_wait().unwrap().is_none(), "the run ended before it was signalled");
            assert!(start.elapsed() < Duration::from_secs(60), "no staging directory");
            std::thread::sleep(Duration::from_millis(5));
        }
        std::thread::sleep(Duration::from_millis(100));
        let k = Command::new("kill").arg(format!("-{signal}")).arg(child.id().to_string()).status().unwrap();
        assert!(k.success());
        let status = child.wait().unwrap();
        assert_eq!(status.code(), Some(code), "SIG{signal}");
        assert!(!out.exists(), "SIG{signal}: left {:?}", entries(&out));
    }
}

/// `vbi plot` once accepted corrupted inputs with exit code 0. With a manifest, a file
/// changed after the run (a line cut mid-way, appended bytes) no longer matches its
/// SHA-256; an invalid manifest or summary.json is refused; unlisted files are not
/// drawn. Each case: exit 2, the file named, no figure written.
#[test]
fn plot_verifies_the_manifest() {
    let dir = TempDir::new("plot-verify");
    let good = dir.join("good");
    assert_code(&run(vbi().args(["run", "example1", "--samples", "20", "--quiet", "--out"]).arg(&good)), 0);
    type Corrupt = fn(&Path);
    let cases: [(&str, Corrupt, &str); 5] = [
        (
            "cut history",
            |d| {
                let t = std::fs::read_to_string(d.join("history.csv")).unwrap();
                std::fs::write(d.join("history.csv"), &t[..t.len() - 7]).unwrap();
            },
            "history.csv",
        ),
        (
            "appended envelope",
            |d| {
                let mut t = std::fs::read_to_string(d.join("envelope.csv")).unwrap();
                t.push_str("9,9,9\n");
                std::fs::write(d.join("envelope.csv"), t).unwrap();
            },
            "envelope.csv",
        ),
        ("invalid manifest", |d| std::fs::write(d.join("manifest.json"), "{\"files\": [").unwrap(), "manifest.json"),
        ("invalid summary", |d| std::fs::write(d.join("summary.json"), "{").unwrap(), "summary.json"),
        (
            "mixed run",
            |d| {
                let other = d.with_extension("other");
                let o = vbi()
                    .args(["run", "example1", "--samples", "20", "--seed", "9", "--quiet", "--out"])
                    .arg(&other)
                    .output();
                assert!(o.unwrap().status.success());
                std::fs::copy(other.join("samples.csv"), d.join("samples.csv")).unwrap();
                std::fs::copy(other.join("envelope.csv"), d.join("envelope.csv")).unwrap();
            },
            // `vbi plot` reads samples.csv too (the histogram of I), and meets it first.
            "samples.csv",
        ),
    ];
    for (what, corrupt, needle) in cases {
        let d = dir.join(&what.replace(' ', "-"));
        std::fs::create_dir_all(&d).unwrap();
        for f in entries(&good) {
            std::fs::copy(good.join(&f), d.join(&f)).unwrap();
        }
        corrupt(&d);
        let before = entries(&d);
        let r = run(vbi().arg("plot").arg(&d));
        assert_code(&r, 2);
        assert!(stderr(&r).contains(needle), "{what}: {}", stderr(&r));
        assert!(!stderr(&r).contains("panicked"));
        assert_eq!(entries(&d), before, "{what}: a figure was written");
    }
    // An unlisted history.csv beside a manifest that does not list one is not drawn.
    let d = dir.join("unlisted");
    assert_code(&run(vbi().args(["run", "example1", "--samples", "20", "--quiet", "--out"]).arg(&d)), 0);
    let m = json(&d.join("manifest.json"));
    let mut m2 = m.clone();
    m2["files"] = serde_json::json!(["envelope.csv"]);
    std::fs::write(d.join("manifest.json"), serde_json::to_string(&m2).unwrap()).unwrap();
    let r = run(vbi().arg("plot").arg(&d));
    assert_code(&r, 0);
    assert!(stderr(&r).contains("not listed"), "{}", stderr(&r));
    assert!(!d.join("deflection_history.svg").exists() && d.join("deflection_envelope.svg").exists());
}

/// Issue 29, item 1: a symbolic link planted as `DIR/.vbi-lock` made every run into DIR
/// spin for ever at 100 % CPU (the link never names the locked file), and through a
/// dangling link vbi created the link's target anywhere. Now the run refuses the link with
/// exit 2, naming it, before it publishes anything, and creates nothing through it.
#[test]
fn issue_29_a_symlink_as_the_lock_file_is_refused_not_followed() {
    let dir = TempDir::new("lock-link");
    let out = dir.join("out");
    std::fs::create_dir_all(&out).unwrap();
    let target = dir.join("created-through-the-link");
    std::os::unix::fs::symlink(&target, out.join(".vbi-lock")).unwrap();
    let mut child = vbi()
        .args(["run", "example1_smooth", "--quiet", "--out"])
        .arg(&out)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // A watchdog: the old build never returned.
    let started = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if started.elapsed() > Duration::from_secs(60) {
            let _ = child.kill();
            panic!("vbi hangs on a symlinked lock file");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let o = child.wait_with_output().unwrap();
    assert_code(&o, 2);
    let err = stderr(&o);
    assert!(err.contains(".vbi-lock") && err.contains("symbolic link"), "{err}");
    assert!(!target.exists(), "vbi created a file through the link");
    assert!(!out.join("summary.json").exists(), "nothing is published");
}

//! Bad input through the binary (issue 6): every bad scenario, profile file and option
//! exits with code 2, names what is wrong, does not panic, and writes no output file.
//! Run-time failures (a result that cannot be written) exit with code 1.

mod common;

use std::path::{Path, PathBuf};
use std::process::Output;

use common::*;

/// The corpus of the scenario crate: `crates/vbi-scenario/tests/bad/*.toml`, each with
/// its expected key path on the first line (`# expect: <key path>` or `syntax`), as
/// read by crates/vbi-scenario/tests/bad.rs.
fn corpus() -> Vec<(String, String)> {
    let dir = bad_dir();
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .expect("the bad corpus exists")
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    files
        .into_iter()
        .map(|p| {
            let text = std::fs::read_to_string(&p).unwrap();
            let expect = text
                .lines()
                .next()
                .and_then(|l| l.strip_prefix("# expect: "))
                .unwrap_or_else(|| panic!("{}: no `# expect:` line", p.display()))
                .trim()
                .to_string();
            (p.file_name().unwrap().to_string_lossy().into_owned(), expect)
        })
        .collect()
}

fn bad_dir() -> PathBuf {
    root().join("crates/vbi-scenario/tests/bad")
}

/// Exit code 2, no panic, the output directory absent or empty.
#[track_caller]
fn assert_refused(o: &Output, out: &Path, what: &str) {
    let err = stderr(o);
    assert_eq!(o.status.code(), Some(2), "{what}: exit {:?}\n{err}", o.status);
    assert!(!err.contains("panicked"), "{what}: a panic\n{err}");
    assert!(!err.trim().is_empty(), "{what}: no message");
    assert!(entries(out).is_empty(), "{what}: output left behind: {:?}", entries(out));
}

/// Every bad scenario of the corpus, run as `vbi run FILE --out DIR`: exit code 2, the
/// message names the corpus's expected key path (or is a TOML syntax error), no panic,
/// and DIR is not created.
#[test]
fn bad_corpus_through_the_binary() {
    let corpus = corpus();
    assert!(corpus.len() >= 40, "only {} bad scenarios", corpus.len());
    let tmp = TempDir::new("corpus");
    let mut failures = Vec::new();
    for (file, expect) in &corpus {
        let out = tmp.join(&format!("out-{file}"));
        let o = run(vbi().current_dir(bad_dir()).args(["run", file, "--out"]).arg(&out));
        let err = stderr(&o);
        if o.status.code() != Some(2) {
            failures.push(format!("{file}: exit {:?}", o.status));
        }
        if err.contains("panicked") {
            failures.push(format!("{file}: panicked"));
        }
        // A key path is written `a.b[1]`; a missing table `[a]`.
        let named = if expect == "syntax" {
            err.contains("scenario::syntax")
        } else {
            err.contains(&format!("`{expect}`")) || err.contains(&format!("[{expect}]"))
        };
        if !named {
            failures.push(format!("{file}: stderr does not name `{expect}`:\n{err}"));
        }
        // The diagnostic points at the file (miette prints `[file:line:column]`).
        if !matches!(file.as_str(), "missing_bridge.toml" | "missing_motion.toml")
            && !err.contains(&format!("[{file}:"))
        {
            failures.push(format!("{file}: no line/column pointer:\n{err}"));
        }
        if out.exists() {
            failures.push(format!("{file}: created {}", out.display()));
        }
    }
    assert!(failures.is_empty(), "{} of {} failed:\n{}", failures.len(), corpus.len(), failures.join("\n"));
}

/// The same corpus through `vbi check` and `vbi modes --json`: exit code 2 and nothing
/// on stdout (a script reading `--json` output never sees a partial object).
#[test]
fn bad_corpus_check_and_modes() {
    for (file, _) in corpus() {
        for args in [vec!["check", file.as_str()], vec!["modes", file.as_str(), "--json"]] {
            let o = run(vbi().current_dir(bad_dir()).args(&args));
            assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
            assert!(!stderr(&o).contains("panicked"));
            assert_eq!(stdout(&o), "", "{args:?} printed on stdout");
        }
    }
}

/// A few CLI renderings of corpus errors, snapshotted: what the user sees.
#[test]
fn corpus_error_snapshots() {
    for name in ["negative_span", "unknown_bridge_key", "misspelt_class", "syntax_unclosed_table", "sweep_unknown_path"]
    {
        let o = run(vbi().current_dir(bad_dir()).args(["run", &format!("{name}.toml")]));
        assert_code(&o, 2);
        insta::assert_snapshot!(format!("corpus_{name}"), stderr(&o));
    }
}

/// A scenario with a measured road profile `p.csv` beside it (example1's bridge and
/// truck). The wheels travel from x = −wheelbase (the rear axle at the start) to the
/// end of the run.
fn measured_scenario(dir: &Path) -> PathBuf {
    let text = example1_text();
    let road = text.find("[road]").unwrap();
    let text = format!("{}[road]\nprofile_file = \"p.csv\"\n", &text[..road]);
    let path = dir.join("measured.toml");
    std::fs::write(&path, text).unwrap();
    path
}

/// A profile that covers x = −20 … 60 m with `rows` as given.
fn profile(rows: &[(f64, f64)]) -> String {
    let mut s = String::from("x,elevation\n");
    for (x, z) in rows {
        s.push_str(&format!("{x},{z}\n"));
    }
    s
}

/// Bad profile files: missing, unsorted x, NaN, not covering the path, wrong header,
/// empty, a non-number. Each: exit 2, stderr names `road.profile_file` and the reason,
/// no output. A good file is accepted (the harness can pass).
#[test]
fn bad_profile_files() {
    let dir = TempDir::new("profiles");
    let scenario = measured_scenario(dir.path());
    let good: Vec<(f64, f64)> = (0..=80).map(|k| (-20.0 + k as f64, 0.001 * (k % 3) as f64)).collect();
    let mut unsorted = good.clone();
    unsorted.swap(10, 11);
    let nan_text = profile(&good).replace("\n-10,", "\nNaN,");
    let short: Vec<(f64, f64)> = good.iter().copied().filter(|(x, _)| *x <= 20.0).collect();
    let cases: Vec<(&str, Option<String>, &str)> = vec![
        ("missing file", None, "cannot read"),
        ("unsorted x", Some(profile(&unsorted)), "increase strictly"),
        ("NaN", Some(nan_text), "not finite"),
        ("not covering the path", Some(profile(&short)), "but the wheels travel over"),
        ("wrong header", Some("position,height\n0,0\n".into()), "header"),
        ("empty file", Some(String::new()), "empty file"),
        ("not a number", Some(profile(&good).replace("\n5,", "\nfive,")), "as a number"),
        ("three columns", Some(profile(&good).replace("\n5,", "\n5,7,")), "2 fields"),
    ];
    for (what, content, reason) in cases {
        let p = dir.join("p.csv");
        let _ = std::fs::remove_file(&p);
        if let Some(c) = content {
            std::fs::write(&p, c).unwrap();
        }
        let out = dir.join("out");
        let o = run(vbi().arg("run").arg(&scenario).arg("--out").arg(&out));
        assert_refused(&o, &out, what);
        let err = flat(&stderr(&o));
        assert!(err.contains("`road.profile_file` = \"p.csv\""), "{what}: key and value not named\n{err}");
        assert!(err.contains(reason), "{what}: reason `{reason}` not given\n{err}");
        assert!(err.contains("measured.toml:"), "{what}: no pointer into the scenario\n{err}");
    }
    std::fs::write(dir.join("p.csv"), profile(&good)).unwrap();
    let out = dir.join("out");
    assert_code(&run(vbi().arg("run").arg(&scenario).arg("--out").arg(&out)), 0);
    assert!(out.join("summary.json").exists());
}

/// Bad options: each exits with code 2, names the option (or the key it sets), does not
/// panic and writes nothing.
#[test]
fn bad_options_exit_2() {
    let dir = TempDir::new("options");
    let out = dir.join("out");
    let csv_out = dir.join("out.csv");
    let o = |s: &str| s.to_string();
    let out_s = out.to_string_lossy().into_owned();
    let csv_s = csv_out.to_string_lossy().into_owned();
    let cases: Vec<(Vec<String>, &str)> = vec![
        (vec![], "Usage"),
        (vec![o("frobnicate")], "frobnicate"),
        (vec![o("run")], "<SCENARIO>"),
        (vec![o("run"), o("example1"), o("--samples"), o("many"), o("--out"), out_s.clone()], "--samples"),
        (vec![o("run"), o("example1"), o("--samples"), o("-5"), o("--out"), out_s.clone()], "-5"),
        (vec![o("run"), o("example1"), o("--samples"), o("0"), o("--out"), out_s.clone()], "road.samples"),
        (vec![o("run"), o("example1"), o("--samples"), o("1000000000"), o("--out"), out_s.clone()], "road.samples"),
        (vec![o("run"), o("example1"), o("--seed"), o("-1"), o("--out"), out_s.clone()], "'-1'"),
        (vec![o("run"), o("example1"), o("--frobnicate")], "--frobnicate"),
        (vec![o("run"), o("no-such-scenario.toml"), o("--out"), out_s.clone()], "no-such-scenario.toml"),
        (vec![o("modes"), o("no-such-scenario")], "neither a file nor a built-in example"),
        (vec![o("sweep"), o("example1"), o("--out"), out_s.clone()], "no [sweep] table"),
        (vec![o("road"), o("--out"), csv_s.clone()], "--class"),
        (vec![o("road"), o("--class"), o("Z"), o("--out"), csv_s.clone()], "--class `Z`"),
        (vec![o("road"), o("--class"), o("B"), o("--coefficient"), o("1e-4"), o("--out"), csv_s.clone()], "not both"),
        (vec![o("road"), o("--coefficient=-1"), o("--out"), csv_s.clone()], "--coefficient"),
        (vec![o("road"), o("--coefficient"), o("nan"), o("--out"), csv_s.clone()], "--coefficient"),
        (vec![o("road"), o("--class"), o("B"), o("--dx"), o("0"), o("--out"), csv_s.clone()], "--dx"),
        (vec![o("road"), o("--class"), o("B"), o("--dx"), o("nan"), o("--out"), csv_s.clone()], "--dx"),
        (vec![o("road"), o("--class"), o("B"), o("--length=-5"), o("--out"), csv_s.clone()], "--length"),
        (vec![o("road"), o("--class"), o("B"), o("--length"), o("inf"), o("--out"), csv_s.clone()], "--length"),
        (vec![o("road"), o("--class"), o("B"), o("--length"), o("1e12"), o("--out"), csv_s.clone()], "above the limit"),
        (
            vec![o("road"), o("--class"), o("B"), o("--convention"), o("metric"), o("--out"), csv_s.clone()],
            "--convention",
        ),
        (vec![o("road"), o("--class"), o("B"), o("--spectrum"), o("pink"), o("--out"), csv_s.clone()], "--spectrum"),
        (vec![o("road"), o("--class"), o("B")], "--out"),
        (vec![o("road"), o("--wheel-inputs"), o("no-such.toml"), o("--out"), csv_s.clone()], "no-such.toml"),
        (vec![o("plot"), dir.join("missing").to_string_lossy().into_owned()], "is not a directory"),
        (vec![o("bench"), o("--samples"), o("0")], "--samples"),
        (vec![o("examples"), o("example9")], "example9"),
    ];
    for (args, needle) in cases {
        let r = run(vbi().args(&args));
        assert_refused(&r, &out, &format!("{args:?}"));
        assert!(!csv_out.exists(), "{args:?} wrote {}", csv_out.display());
        assert!(flat(&stderr(&r)).contains(needle), "{args:?}: `{needle}` not in\n{}", stderr(&r));
    }
    // `vbi plot` on a directory without results.
    let empty = TempDir::new("empty");
    let r = run(vbi().arg("plot").arg(empty.path()));
    assert_refused(&r, empty.path(), "plot of an empty directory");
    assert!(flat(&stderr(&r)).contains("nothing to plot"));
    // `vbi plot` on malformed results: a short row, a file that is not a history.
    for (file, text, needle) in [
        ("history.csv", "time,front_axle_position\n0,1\n0.1", "history.csv:3"),
        ("history.csv", "garbage", "history.csv:1"),
        ("sweep.csv", "a,b\n", "sweep.csv:1"),
    ] {
        let bad = TempDir::new("bad-plot");
        std::fs::write(bad.join(file), text).unwrap();
        let r = run(vbi().arg("plot").arg(bad.path()));
        assert_eq!(r.status.code(), Some(2), "{file}: {}", stderr(&r));
        assert!(!stderr(&r).contains("panicked"));
        assert!(stderr(&r).contains(needle), "{}", stderr(&r));
        assert_eq!(entries(bad.path()), [file], "no figure for a malformed {file}");
    }
}

/// Snapshots of CLI option errors (stable texts of our own, not clap's usage).
#[test]
fn option_error_snapshots() {
    let dir = TempDir::new("option-snap");
    let csv_out = dir.join("out.csv");
    for (name, args) in [
        ("road_bad_class", vec!["road", "--class", "Z", "--out"]),
        ("road_bad_dx", vec!["road", "--class", "B", "--dx", "0", "--out"]),
        ("run_zero_samples", vec!["run", "example1", "--samples", "0", "--out"]),
    ] {
        let mut c = vbi();
        c.args(&args).arg(&csv_out);
        let r = run(&mut c);
        assert_code(&r, 2);
        insta::assert_snapshot!(format!("option_{name}"), stderr(&r));
    }
}

/// Very large requests are refused up front, with an estimate, before any work or
/// output: the Monte Carlo cap (VBI_MAX_SAMPLE_STEPS set to 1e5; example1 has 467 steps,
/// so 1000 samples are 4.67e5 sample-steps and 10 samples 4.67e3), the memory of the
/// step plan (a 2e-7 s time step gives 1.2e7 steps, about 30 GB: above the 4 GB default
/// cap), and a sweep grid of 101 × 101 = 10 201 cells (the limit is 10 000).
#[test]
fn size_limits_refuse_up_front() {
    let dir = TempDir::new("limits");
    let out = dir.join("out");
    let r =
        run(vbi().env("VBI_MAX_SAMPLE_STEPS", "1e5").args(["run", "example1", "--samples", "1000", "--out"]).arg(&out));
    assert_refused(&r, &out, "sample-step cap");
    let err = flat(&stderr(&r));
    assert!(err.contains("sample-steps") && err.contains("estimated") && err.contains("VBI_MAX_SAMPLE_STEPS"), "{err}");
    // Below the cap the same run is accepted (the cap is what refused it).
    let r = run(vbi().env("VBI_MAX_SAMPLE_STEPS", "1e5").args(["run", "example1", "--samples", "10", "--quiet"]));
    assert_code(&r, 0);

    let text = example1_text().replace("time_step = 0.005", "time_step = 2.0e-7");
    let scenario = dir.join("tiny_step.toml");
    std::fs::write(&scenario, text).unwrap();
    let r = run(vbi().arg("run").arg(&scenario).arg("--out").arg(&out));
    assert_refused(&r, &out, "step-plan memory");
    let err = flat(&stderr(&r));
    assert!(err.contains("GB of memory") && err.contains("time steps"), "{err}");
    let r = run(vbi().arg("check").arg(&scenario));
    assert_code(&r, 2);
    let r = run(vbi().args(["road", "--wheel-inputs"]).arg(&scenario).arg("--out").arg(dir.join("w.csv")));
    assert_code(&r, 2);
    assert!(!dir.join("w.csv").exists());

    // A sweep grid beyond 10 000 cells is refused before it is listed.
    let values = (0..101).map(|k| format!("{}.0", 5 + k % 20)).collect::<Vec<_>>().join(", ");
    let accels = (0..101).map(|k| format!("{}.0", 1 + k % 5)).collect::<Vec<_>>().join(", ");
    let text =
        format!("{}\n[sweep]\nmotion.initial_speed = [{values}]\nmotion.acceleration = [{accels}]\n", example1_text());
    let scenario = dir.join("big_sweep.toml");
    std::fs::write(&scenario, text).unwrap();
    let r = run(vbi().arg("sweep").arg(&scenario).arg("--out").arg(&out));
    assert_refused(&r, &out, "sweep cells");
    assert!(flat(&stderr(&r)).contains("10201 cells"), "{}", stderr(&r));
}

/// Run-time failures exit with code 1: the output cannot be written (the --out path is
/// a regular file, or its directory does not exist).
#[test]
fn unwritable_output_exits_1() {
    let dir = TempDir::new("unwritable");
    let file = dir.join("a-file");
    std::fs::write(&file, "x").unwrap();
    let r = run(vbi().args(["run", "example1_smooth", "--out"]).arg(&file));
    assert_code(&r, 1);
    assert!(stderr(&r).starts_with("error: I/O error"), "{}", stderr(&r));
    assert!(!stderr(&r).contains("panicked"));
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "x");
    let r = run(vbi().args(["road", "--class", "B", "--length", "10", "--out"]).arg(dir.join("no/such/dir/p.csv")));
    assert_code(&r, 1);
    assert!(!stderr(&r).contains("panicked"));
}

/// Success is 0; `--help` and `--version` are successes too.
#[test]
fn success_exit_codes() {
    for args in [vec!["--help"], vec!["--version"], vec!["run", "--help"], vec!["check", "example1"]] {
        let r = run(vbi().args(&args));
        assert_code(&r, 0);
    }
    assert!(stdout(&run(vbi().arg("--version"))).contains(env!("CARGO_PKG_VERSION")));
}

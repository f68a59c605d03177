//! Bad input through the binary (issue 6): every bad scenario, profile file and option
//! exits with code 2, names what is wrong, does not panic, and writes no output file.
//! Run-time failures (a result that cannot be written) exit with code 1.

use std::path::{Path, PathBuf};
use std::process::Output;

use crate::common::*;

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
        // Issue 29, item 12: a seed above 2^63 - 1 was clamped to it (two seeds, one road).
        (
            vec![o("run"), o("example1"), o("--seed"), o("9223372036854775808"), o("--out"), out_s.clone()],
            "`road.seed`",
        ),
        (
            vec![o("run"), o("example1"), o("--seed"), o("18446744073709551615"), o("--out"), out_s.clone()],
            "out of range",
        ),
        (
            vec![o("run"), o("example1"), o("--samples"), o("18446744073709551615"), o("--out"), out_s.clone()],
            "`road.samples`",
        ),
        (
            vec![
                o("road"),
                o("--wheel-inputs"),
                o("example1"),
                o("--seed"),
                o("9223372036854775808"),
                o("--out"),
                csv_s.clone(),
            ],
            "`road.seed`",
        ),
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
        // Issue 17, item 10: each of these was drawn with exit code 0.
        (
            "history.csv",
            "time,front_axle_position,deflection_1\n0,0,0.001\n0.005,0.05,0.00",
            "history.csv:3: the line is cut",
        ),
        ("history.csv", "time,front_axle_position,deflection_1\n", "no data rows"),
        ("history.csv", "time,front_axle_position,deflection_1\n0,0,NaN\n0.1,1,NaN\n", "no finite value"),
        ("envelope.csv", "time,mean_1,std_1\n0,0.001,0.0001\n0.005,0.001,-0.0001\n", "envelope.csv:3: column 'std_1'"),
        ("summary.json", "{\"probes\": [", "summary.json` is not valid JSON"),
    ] {
        let bad = TempDir::new("bad-plot");
        std::fs::write(bad.join(file), text).unwrap();
        let r = run(vbi().arg("plot").arg(bad.path()));
        assert_eq!(r.status.code(), Some(2), "{file}: {}", stderr(&r));
        assert!(!stderr(&r).contains("panicked"));
        assert!(flat(&stderr(&r)).contains(needle), "{}", stderr(&r));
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

/// Run-time failures exit with code 1: the output cannot be written (its directory does
/// not exist). A --out path that is a regular file is bad input (exit 2, issue 15: it
/// was "I/O error: File exists (os error 17)" and exit 1), naming the path.
#[test]
fn unwritable_output_exits_1() {
    let dir = TempDir::new("unwritable");
    let file = dir.join("a-file");
    std::fs::write(&file, "x").unwrap();
    let r = run(vbi().args(["run", "example1_smooth", "--out"]).arg(&file));
    assert_code(&r, 2);
    assert!(
        flat(&stderr(&r)).contains(&format!("--out `{}`: it is an existing file", file.display())),
        "{}",
        stderr(&r)
    );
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

/// Run `cmd` but give up after `secs` seconds (a FIFO once blocked `vbi` forever): the
/// child is killed and the test fails with `what`.
fn run_with_watchdog(cmd: &mut std::process::Command, secs: u64, what: &str) -> Output {
    // The streams go to files, not pipes: a child blocked on a full pipe would look hung.
    static N: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let n = N.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
    let base = std::env::temp_dir().join(format!("vbi-watchdog-{}-{n}", std::process::id()));
    let (out_path, err_path) = (base.with_extension("out"), base.with_extension("err"));
    let mut child = cmd
        .stdout(std::fs::File::create(&out_path).unwrap())
        .stderr(std::fs::File::create(&err_path).unwrap())
        .spawn()
        .expect("spawn vbi");
    let start = std::time::Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        if start.elapsed() > std::time::Duration::from_secs(secs) {
            let _ = child.kill();
            let _ = child.wait();
            panic!("{what}: still running after {secs} s (blocked?)");
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    };
    let o = Output { status, stdout: std::fs::read(&out_path).unwrap(), stderr: std::fs::read(&err_path).unwrap() };
    let _ = std::fs::remove_file(&out_path);
    let _ = std::fs::remove_file(&err_path);
    o
}

fn mkfifo(path: &Path) {
    let ok = std::process::Command::new("mkfifo").arg(path).status().expect("mkfifo runs").success();
    assert!(ok, "mkfifo {}", path.display());
}

/// Issue 17, item 2: nothing bounded what was read. `vbi run` on a 2 GB sparse file
/// aborted (exit 134), `/dev/zero` as the scenario or as `profile_file` took 8–12 GB,
/// `vbi plot` of a history.csv linked to /dev/zero grew to 24 GB, and a FIFO blocked
/// forever. Now: a regular file within its limit (scenario 16 MiB, profile 256 MiB),
/// or exit 2 naming the file, at once.
#[test]
fn non_regular_and_oversized_inputs_are_refused() {
    let dir = TempDir::new("bounded");
    let out = dir.join("out");
    // The scenario.
    let fifo = dir.join("fifo.toml");
    mkfifo(&fifo);
    let sparse = dir.join("sparse.toml");
    std::fs::File::create(&sparse).unwrap().set_len(2 << 30).unwrap();
    for (file, needle) in [
        (PathBuf::from("/dev/zero"), "a character device"),
        (fifo.clone(), "a FIFO"),
        (sparse.clone(), "above the limit of 16.0 MiB"),
    ] {
        let o = run_with_watchdog(vbi().arg("run").arg(&file).arg("--out").arg(&out), 30, needle);
        assert_refused(&o, &out, needle);
        let err = flat(&stderr(&o));
        let name = file.file_name().unwrap().to_string_lossy().into_owned();
        assert!(err.contains(&name) && err.contains(needle), "{err}");
    }
    // The profile file.
    let scenario = measured_scenario(dir.path());
    for (target, needle) in [(None, "a character device"), (Some(()), "a FIFO")] {
        let p = dir.join("p.csv");
        let _ = std::fs::remove_file(&p);
        match target {
            None => std::os::unix::fs::symlink("/dev/zero", &p).unwrap(),
            Some(()) => mkfifo(&p),
        }
        let o = run_with_watchdog(vbi().arg("run").arg(&scenario).arg("--out").arg(&out), 30, needle);
        assert_refused(&o, &out, needle);
        let err = flat(&stderr(&o));
        assert!(err.contains("`road.profile_file` = \"p.csv\"") && err.contains(needle), "{err}");
    }
    // What `vbi plot` reads.
    for (name, needle) in [("history.csv", "a character device"), ("envelope.csv", "a FIFO")] {
        let d = TempDir::new("plot-bounded");
        if needle == "a FIFO" {
            mkfifo(&d.join(name));
        } else {
            std::os::unix::fs::symlink("/dev/zero", d.join(name)).unwrap();
        }
        let o = run_with_watchdog(vbi().arg("plot").arg(d.path()), 30, needle);
        assert_code(&o, 2);
        assert!(flat(&stderr(&o)).contains(needle) && stderr(&o).contains(name), "{}", stderr(&o));
        assert_eq!(entries(d.path()), [name], "{name}: a figure or a lock file was left");
    }
}

/// Issue 17, item 4: `--out` naming an existing file was found only after a 47 s Monte
/// Carlo run, with a bare "File exists (os error 17)"; a dangling symlink, a symlink
/// loop and /dev/null the same. The output path is now checked before any work: each
/// case is bad input, exit 2 at once (2 million samples would take minutes; it was exit 1
/// until issue 29 made every refused output path bad input), naming the path and what it
/// is, and changes nothing.
#[test]
fn output_path_is_checked_before_the_computation() {
    let dir = TempDir::new("out-first");
    let file = dir.join("a-file");
    std::fs::write(&file, "x").unwrap();
    let dangling = dir.join("dangling");
    std::os::unix::fs::symlink(dir.join("nowhere"), &dangling).unwrap();
    let looping = dir.join("loop");
    std::os::unix::fs::symlink(&looping, &looping).unwrap();
    for (out, what) in [
        (dangling.clone(), "it is a dangling symbolic link"),
        (looping.clone(), "it is a symbolic link loop"),
        (PathBuf::from("/dev/null"), "it is a character device"),
    ] {
        let o = run_with_watchdog(
            vbi().args(["run", "example1", "--samples", "2000000", "--quiet", "--out"]).arg(&out),
            60,
            what,
        );
        assert_code(&o, 2);
        let err = flat(&stderr(&o));
        assert!(err.contains("output directory") && err.contains(&out.display().to_string()), "{err}");
        assert!(err.contains(what), "{what}: {err}");
        assert!(stdout(&o).is_empty(), "{what}: the run started: {}", stdout(&o));
    }
    // A regular file is bad input (exit 2, issue 15), refused as early.
    let o = run_with_watchdog(
        vbi().args(["run", "example1", "--samples", "2000000", "--quiet", "--out"]).arg(&file),
        60,
        "a regular file",
    );
    assert_code(&o, 2);
    assert!(flat(&stderr(&o)).contains("it is an existing file (a regular file)"), "{}", stderr(&o));
    assert!(stdout(&o).is_empty());
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "x");
    assert!(std::fs::symlink_metadata(&dangling).unwrap().file_type().is_symlink());
    assert!(!dir.join("nowhere").exists());
}

/// Issue 17, item 7: `samples = 40000000` was accepted at ~9 GB with no memory check,
/// and fine meshes ran for minutes. Memory is now estimated before anything is
/// allocated, against MemAvailable (here VBI_MEMORY_AVAILABLE stands for a 1 GB
/// machine), with the figures in the message.
#[test]
fn memory_is_estimated_before_allocating() {
    let dir = TempDir::new("memory");
    let out = dir.join("out");
    let o = run(vbi()
        .env("VBI_MEMORY_AVAILABLE", "1e9")
        .args(["run", "example1", "--samples", "40000000", "--out"])
        .arg(&out));
    assert_refused(&o, &out, "samples");
    let err = flat(&stderr(&o));
    assert!(err.contains("40000000 samples") && err.contains("GB") && err.contains("MemAvailable"), "{err}");
    // The same run fits a machine with 100 GB (the estimate is what refused it).
    let o = run(vbi().env("VBI_MEMORY_AVAILABLE", "1e11").env("VBI_MAX_SAMPLE_STEPS", "1e3").args([
        "run",
        "example1",
        "--samples",
        "40000000",
    ]));
    assert!(flat(&stderr(&o)).contains("sample-steps"), "{}", stderr(&o));
    // A fine mesh: 1499 elements in each of 2 spans (about 6000 FE DOFs, the most allowed;
    // the banded eigen-solve needs about 5 MB) on a machine with 1 MB.
    let text = example1_text()
        .replace("spans = [30.0]", "spans = [15.0, 15.0]")
        .replace("elements_per_span = 20", "elements_per_span = 1499");
    let scenario = dir.join("fine.toml");
    std::fs::write(&scenario, text).unwrap();
    let o = run(vbi().env("VBI_MEMORY_AVAILABLE", "1e6").arg("run").arg(&scenario).arg("--out").arg(&out));
    assert_refused(&o, &out, "mesh");
    let err = flat(&stderr(&o));
    assert!(err.contains("FE DOFs") && err.contains("bridge.elements_per_span"), "{err}");
}

/// Issue 17, item 6: all truck masses at 1e-300 gave I = 3.5e287, and a moving force
/// with `load = -1e8` gave R_sm = 0 and I = NaN, both reported as success. The impact
/// factor divides by R_sm, so a run with R_sm below 1 nm is refused before any work.
#[test]
fn meaningless_impact_factors_are_refused() {
    let dir = TempDir::new("meaningless");
    let out = dir.join("out");
    let road = "[road]\nclass = \"B\"\nsamples = 20\n";
    let negative = format!(
        "[bridge]\nspans = [30.0]\nflexural_rigidity = 9.6e9\nmass_per_length = 1.5e4\n\n[vehicle]\n\
         model = \"moving-force\"\nparameters = {{ load = -1e8 }}\n\n[motion]\ninitial_speed = 10.0\n\n{road}"
    );
    let tiny = example1_text().replace(
        "model = \"truck-5dof\"",
        "model = \"truck-5dof\"\nparameters = { mp = 1e-300, mb = 1e-300, J = 1e-300, mf = 1e-300, mr = 1e-300 }",
    );
    for (name, text) in [("negative_load.toml", negative), ("tiny_masses.toml", tiny)] {
        let scenario = dir.join(name);
        std::fs::write(&scenario, text).unwrap();
        let o = run(vbi().arg("run").arg(&scenario).arg("--out").arg(&out));
        assert_refused(&o, &out, name);
        let err = flat(&stderr(&o));
        assert!(err.contains("R_sm") && err.contains("no meaning"), "{name}: {err}");
        assert!(stdout(&o).is_empty(), "{name}: work started");
    }
}

/// Issue 17, item 5: `road.grid_step = 1e-9`, and `grid_step = 1e-4` with
/// `free_vibration = 100` (2.2e8 profile points), failed at run time with "non-finite
/// state … in DOF 'seat'" and no key. The profile's point count is now checked first,
/// at `road.grid_step`, with the smallest step that would do.
#[test]
fn grid_step_is_bounded_by_the_profile_length() {
    let dir = TempDir::new("grid");
    let out = dir.join("out");
    let spatial = example1_text().replace("input = \"nonstationary\"", "input = \"spatial\"");
    assert!(spatial.contains("input = \"spatial\""));
    for (name, text) in [
        ("fine.toml", spatial.replace("[road]", "[road]\ngrid_step = 1e-9")),
        (
            "long.toml",
            spatial.replace("[road]", "[road]\ngrid_step = 1e-4").replace("[motion]", "[motion]\nfree_vibration = 100"),
        ),
    ] {
        let scenario = dir.join(name);
        std::fs::write(&scenario, text).unwrap();
        let o = run(vbi().arg("run").arg(&scenario).arg("--out").arg(&out));
        assert_refused(&o, &out, name);
        let err = flat(&stderr(&o));
        assert!(
            err.contains("`road.grid_step`") && err.contains("points") && err.contains(&format!("{name}:")),
            "{err}"
        );
    }
}

/// Issue 17, item 4: a [sweep] of two axes of 10 000 values was not refused within
/// 120 s (each value was validated by re-parsing a text that holds all of them), and a
/// 100 × 100 sweep spent 17.8 s and 3.5 GB before the plan-memory cap refused it. The
/// cell count is now checked before any value, cells are parsed without re-validating
/// the sweep, and every plan is estimated before any is built.
#[test]
fn large_sweeps_are_refused_up_front() {
    let dir = TempDir::new("sweeps");
    let out = dir.join("out");
    let axis = |n: usize, step: f64, base: f64| {
        (0..n).map(|k| format!("{:.4}", base + step * k as f64)).collect::<Vec<_>>().join(", ")
    };
    for (name, n, needle) in [("huge.toml", 10_000, "100000000 cells"), ("square.toml", 100, "memory")] {
        let text = format!(
            "{}\n[sweep]\nmotion.initial_speed = [{}]\nmotion.acceleration = [{}]\n",
            example1_text(),
            axis(n, 0.001, 5.0),
            axis(n, 0.0001, 1.0)
        );
        let scenario = dir.join(name);
        std::fs::write(&scenario, text).unwrap();
        let o = run_with_watchdog(vbi().arg("sweep").arg(&scenario).arg("--out").arg(&out), 120, name);
        assert_refused(&o, &out, name);
        assert!(flat(&stderr(&o)).contains(needle), "{name}: {}", stderr(&o));
    }
}

/// Issue 17, item 8: size refusals printed 300-digit or "inf" step counts without a key
/// or a line. `solver.time_step = 1e-300` is now refused at its key, in exponent form.
#[test]
fn size_refusals_name_the_key_in_exponent_form() {
    let dir = TempDir::new("digits");
    let out = dir.join("out");
    let scenario = dir.join("tiny_step.toml");
    std::fs::write(&scenario, example1_text().replace("time_step = 0.005", "time_step = 1e-300")).unwrap();
    let o = run(vbi().arg("run").arg(&scenario).arg("--out").arg(&out));
    assert_refused(&o, &out, "1e-300");
    let err = flat(&stderr(&o));
    assert!(err.contains("`solver.time_step` = 1e-300 s") && err.contains("e300 time steps"), "{err}");
    assert!(err.contains("tiny_step.toml:") && !err.contains("0000000000") && !err.contains("inf"), "{err}");
}

/// Issue 17, item 5: a state that blew up was reported as "non-finite state … in DOF
/// `seat`", exit 1 and no key. Newmark with β = 0.01 (conditionally stable, allowed with
/// a warning) and 30 modes at 5 ms diverges: exit 1, the likely keys named, and the
/// output directory this run created is removed again.
#[test]
fn non_finite_results_exit_1_naming_the_likely_keys() {
    let dir = TempDir::new("non-finite");
    let out = dir.join("out");
    let text = std::fs::read_to_string(example("example1_smooth.toml"))
        .unwrap()
        .replace("[solver]", "[solver]\nbeta = 0.01")
        .replace("modes = 3", "modes = 30");
    let scenario = dir.join("unstable.toml");
    std::fs::write(&scenario, text).unwrap();
    let o = run(vbi().arg("run").arg(&scenario).arg("--out").arg(&out));
    assert_code(&o, 1);
    let err = flat(&stderr(&o));
    assert!(err.contains("non-finite") && err.contains("`solver.time_step`") && err.contains("`solver.beta`"), "{err}");
    assert!(!err.contains("panicked"));
    assert!(!out.exists(), "left {:?}", entries(&out));
}

/// A path in a diagnostic is never split: miette's default wrapping broke
/// `…/vbi-cli-test-5703-out-first-21/dangling` at a hyphen (and elsewhere after a slash),
/// so a user could not copy it from the terminal, and a search for it failed. The CLI
/// wraps at spaces only, so every line of stderr that holds part of the path holds all
/// of it.
#[test]
fn a_path_in_a_diagnostic_stays_whole() {
    let dir = TempDir::new("whole-path");
    let long = dir.join("a-directory-name-with-many-hyphens-in-it/so-that-the-message-must-wrap-somewhere");
    std::fs::create_dir_all(long.parent().unwrap()).unwrap();
    std::os::unix::fs::symlink(dir.join("nowhere"), &long).unwrap();
    let o = vbi().args(["run", "example1", "--quiet", "--out"]).arg(&long).output().unwrap();
    assert_code(&o, 2);
    let err = stderr(&o);
    let whole = long.display().to_string();
    assert!(err.lines().any(|line| line.contains(&whole)), "the path is not on one line of stderr:\n{err}");
}

/// Issue 29, item 15: `vehicle.entry_state = "stationary"` on an undamped vehicle (the
/// built-in sprung mass) failed at run time with exit 1 and no key; `road.cutoff = 1e-300`
/// (then inside the documented range) failed at run time with exit 1, blaming the time
/// step, the vehicle or the road class. Both are bad input, exit 2, naming their key at
/// its line, with nothing written.
#[test]
fn impossible_entry_states_and_cutoffs_are_bad_input_at_their_key() {
    let dir = TempDir::new("entry-cutoff");
    let out = dir.join("out");
    let base = "[bridge]\nspans = [30.0]\nflexural_rigidity = 9.6e9\nmass_per_length = 1.5e4\n\n[motion]\n\
                initial_speed = 10.0\n\n";
    for (name, text, key) in [
        (
            "undamped.toml",
            format!(
                "{base}[vehicle]\nmodel = \"sprung-mass\"\nentry_state = \"stationary\"\n\n[road]\nclass = \"B\"\n"
            ),
            "vehicle.entry_state",
        ),
        ("cutoff.toml", format!("{base}[road]\nclass = \"B\"\ncutoff = 1e-300\n"), "road.cutoff"),
    ] {
        let scenario = dir.join(name);
        std::fs::write(&scenario, &text).unwrap();
        let o = run(vbi().arg("run").arg(&scenario).arg("--out").arg(&out));
        assert_refused(&o, &out, name);
        let err = flat(&stderr(&o));
        assert!(err.contains(&format!("`{key}`")) && err.contains(&format!("{name}:")), "{name}: {err}");
        let o = run(vbi().arg("check").arg(&scenario));
        assert_eq!(o.status.code(), Some(2), "vbi check {name}: {}", stderr(&o));
    }
}

/// Issue 29, item 16: a 15 MB unknown key took 23 s to refuse (its typo suggestion was
/// an edit distance against every key, and miette printed the 15 MB line and its
/// underline one byte at a time). The refusal now takes well under a second (a 20 s
/// watchdog), exit 2, and its message is short: the key cut to 60 characters with its
/// length, the line and column told instead of shown.
#[test]
fn a_huge_unknown_key_is_refused_at_once_with_a_short_message() {
    let dir = TempDir::new("huge-key");
    let scenario = dir.join("huge.toml");
    let key = "k".repeat(15 << 20);
    std::fs::write(&scenario, example1_text().replacen("[bridge]", &format!("[bridge]\n{key} = 1.0"), 1)).unwrap();
    let o = run_with_watchdog(vbi().arg("check").arg(&scenario), 20, "vbi check of a 15 MB key");
    assert_code(&o, 2);
    let err = flat(&stderr(&o));
    assert!(err.len() < 4000, "{} bytes of stderr", err.len());
    assert!(err.contains("(15728647 characters)") && err.contains("too long to show"), "{err}");
    assert!(err.contains("huge.toml:13:1"), "{err}");
}

/// Issue 29, item 9: the memory check underestimated long runs. Example 1 starting
/// 99 990 m up the road with 8 samples was estimated at 129.5 MB and peaked at 309 MB RSS
/// (massif: the engine's 79 MB copy of the step operators and two blocks' road inputs of
/// 45 MB each were not counted). The estimate now counts both, 434.5 MB (1.4× the
/// measured peak), so a machine with 300 MB available refuses the run before any work
/// instead of running out of memory.
#[test]
fn the_memory_estimate_covers_long_runs() {
    let dir = TempDir::new("long-run-memory");
    let scenario = dir.join("long.toml");
    let text = example1_text();
    let start = text.lines().find(|l| l.starts_with("start =")).expect("example1 has a start").to_string();
    std::fs::write(&scenario, text.replacen(&start, "start = -99990.0", 1)).unwrap();
    let out = dir.join("out");
    let o = run(vbi()
        .env("VBI_MEMORY_AVAILABLE", "3e8")
        .env("RAYON_NUM_THREADS", "2")
        .arg("run")
        .arg(&scenario)
        .args(["--samples", "8", "--out"])
        .arg(&out));
    assert_refused(&o, &out, "long run at 300 MB");
    let err = flat(&stderr(&o));
    assert!(err.contains("the engine's step operators") && err.contains("road inputs of 2 block(s)"), "{err}");
    // With enough memory it runs.
    let o = run(vbi()
        .env("VBI_MEMORY_AVAILABLE", "1e9")
        .env("RAYON_NUM_THREADS", "2")
        .arg("run")
        .arg(&scenario)
        .args(["--samples", "8", "--quiet", "--out"])
        .arg(&out));
    assert_code(&o, 0);
}

//! `vbi modes`, `vbi check`, `vbi examples` and `vbi road`, run as a user would.

use crate::common::*;

/// `vbi modes --json` prints exactly one JSON object with the two arrays, nothing else.
/// Example 2's frequencies: model notes §2/§8 ("our independent FE check gives 38.98,
/// 47.63, 75.24 and 152.10 rad/s"; the paper prints 38.9, 47.6, 75.3, 152.1).
/// Tolerance 0.1 %: the reference is printed to 4 significant digits (±0.005 rad/s,
/// ≤ 0.013 % of 38.98), and the FE mesh of example2.toml (20 elements per span) is
/// converged far below 0.1 % for the first four modes.
#[test]
fn modes_json_is_one_object_with_example2_frequencies() {
    let o = run(vbi().arg("modes").arg(example("example2.toml")).arg("--json"));
    assert_code(&o, 0);
    let out = stdout(&o);
    assert_eq!(out.lines().count(), 1, "stdout must be one line of JSON: {out:?}");
    let v: serde_json::Value = serde_json::from_str(&out).expect("stdout is exactly one JSON value");
    let obj = v.as_object().expect("a JSON object");
    let mut keys: Vec<&str> = obj.keys().map(String::as_str).collect();
    keys.sort();
    assert_eq!(keys, ["angular_frequency", "frequency_hz"]);
    let omega: Vec<f64> = obj["angular_frequency"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
    let hz: Vec<f64> = obj["frequency_hz"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
    let reference = [38.98, 47.63, 75.24, 152.10];
    assert_eq!(omega.len(), 4);
    for (k, (w, r)) in omega.iter().zip(reference).enumerate() {
        let rel = (w - r).abs() / r;
        assert!(rel < 1e-3, "ω{} = {w} rad/s vs {r} ({:.4} %)", k + 1, rel * 100.0);
    }
    // f = ω / 2π (definition).
    for (w, f) in omega.iter().zip(&hz) {
        assert!((f - w / (2.0 * std::f64::consts::PI)).abs() <= 1e-12 * w);
    }
}

/// The plain table of `vbi modes` lists the same frequencies (4 decimals).
#[test]
fn modes_table_lists_every_mode() {
    let o = run(vbi().arg("modes").arg("example2"));
    assert_code(&o, 0);
    let out = stdout(&o);
    for w in ["38.98", "47.63", "75.2", "152.1"] {
        assert!(out.contains(w), "{w} missing in\n{out}");
    }
    assert_eq!(out.lines().filter(|l| l.trim_start().starts_with(char::is_numeric)).count(), 4, "{out}");
}

/// What `vbi check examples/example1.toml` prints is part of the user interface.
#[test]
fn check_example1_output_snapshot() {
    let o = run(vbi().current_dir(root()).args(["check", "examples/example1.toml"]));
    assert_code(&o, 0);
    assert_eq!(stderr(&o), "", "no warnings for example1");
    insta::assert_snapshot!("check_example1", stdout(&o));
}

/// `vbi check` reports the facts the issue asks for: total length, axle loads,
/// frequencies, number of steps. Consistency checks on the printed numbers: the axle
/// loads add up to the printed total (each rounded to 0.01 kN), and steps × time step
/// is the printed simulated time (to one step and the 1e-3 s print precision).
#[test]
fn check_reports_length_loads_frequencies_steps() {
    let o = run(vbi().args(["check", "example2"]));
    assert_code(&o, 0);
    let out = stdout(&o);
    assert!(out.starts_with("ok: the scenario is valid"), "{out}");
    assert!(out.contains("total length 60.000 m"), "{out}");
    let loads_line = out.lines().find(|l| l.contains("static axle loads")).expect("axle loads line");
    let inside = &loads_line[loads_line.find('[').unwrap() + 1..loads_line.find(']').unwrap()];
    let loads: Vec<f64> = inside.split(',').map(|s| s.trim().parse().unwrap()).collect();
    let total: f64 = loads_line.split("total ").nth(1).unwrap().trim_end_matches(" kN)").parse().unwrap();
    // Printed to 0.01 kN: the sum of two rounded values is within 0.01 of the rounded total.
    assert!((loads.iter().sum::<f64>() - total).abs() <= 0.011, "{loads_line}");
    let run_line = out.lines().find(|l| l.starts_with("run:")).expect("run line");
    let words: Vec<&str> = run_line.split_whitespace().collect();
    let steps: f64 = words[1].parse().unwrap();
    let dt: f64 = words[4].parse().unwrap();
    let simulated: f64 = words[6].parse().unwrap();
    assert!((steps * dt - simulated).abs() <= dt + 1e-3, "{run_line}");
    assert!(out.contains("ω = [38.98"), "{out}");
}

#[test]
fn examples_lists_and_prints_the_built_ins() {
    let o = run(vbi().arg("examples"));
    assert_code(&o, 0);
    let out = stdout(&o);
    for name in ["example1", "example1_smooth", "example2", "example3"] {
        assert!(out.lines().any(|l| l.split_whitespace().next() == Some(name)), "{name} not listed:\n{out}");
    }
    let o = run(vbi().args(["examples", "example2"]));
    assert_code(&o, 0);
    assert_eq!(stdout(&o), std::fs::read_to_string(example("example2.toml")).unwrap());
}

/// Parse `sample RMS a mm, theoretical RMS b mm`.
fn rms_line(out: &str) -> (f64, f64) {
    let line = out.lines().find(|l| l.starts_with("sample RMS")).unwrap_or_else(|| panic!("no RMS line in\n{out}"));
    let nums: Vec<f64> = line
        .split(|c: char| !(c.is_ascii_digit() || c == '.'))
        .filter(|s| !s.is_empty())
        .filter_map(|s| s.parse().ok())
        .collect();
    (nums[0], nums[1])
}

/// `vbi road --class C --length 20000 --dx 0.05 --seed 1`: the file has the header
/// `x,elevation` and one row per printed point; the printed theoretical RMS is the
/// closed form σ² = π·n0²·Gd(n0)/(2·n_c) (model notes §6) with Gd = 256e-6 m³ (class C),
/// n0 = 0.1, n_c = 0.011 cycles/m, i.e. 19.1198 mm (printed to 1e-4 mm); the printed
/// sample RMS equals the RMS recomputed from the file (same data, 1e-4 mm print
/// precision), and lies within 10 % of the theoretical one: the profile is an
/// Ornstein–Uhlenbeck process in x with rate α = 2π·n_c = 0.0691 /m, so the relative
/// standard error of the sample variance over L = 20 000 m is √(2/(α·L)) = 3.8 % (1.9 %
/// on the RMS); 10 % is about 5 standard errors (fixed seed 1).
#[test]
fn road_profile_file_and_rms_lines() {
    let dir = TempDir::new("road");
    let file = dir.join("profile.csv");
    let o = run(vbi()
        .args(["road", "--class", "C", "--length", "20000", "--dx", "0.05", "--seed", "1", "--out"])
        .arg(&file));
    assert_code(&o, 0);
    let out = stdout(&o);
    let points: usize = out
        .lines()
        .find(|l| l.starts_with("profile:"))
        .and_then(|l| l.split_whitespace().nth(1))
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("no `profile: N points` line in\n{out}"));
    // 20 000 m at 0.05 m: 400 000 intervals.
    assert!(points == 400_000 || points == 400_001, "{points} points");
    let text = std::fs::read_to_string(&file).unwrap();
    let (header, rows) = csv(&text);
    assert_eq!(header, ["x", "elevation"]);
    assert_eq!(rows.len(), points);
    let z: Vec<f64> = rows.iter().map(|r| r[1].parse::<f64>().unwrap()).collect();
    let x_last: f64 = rows.last().unwrap()[0].parse().unwrap();
    assert!((x_last - (points - 1) as f64 * 0.05).abs() < 1e-6);
    let n = z.len() as f64;
    let mean = z.iter().sum::<f64>() / n;
    let file_rms_mm = (z.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / n).sqrt() * 1e3;
    let (sample, theory) = rms_line(&out);
    let closed_form_mm = (std::f64::consts::PI * 0.01 * 256e-6 / (2.0 * 0.011)).sqrt() * 1e3;
    assert!((theory - closed_form_mm).abs() < 1.5e-4, "theoretical {theory} vs closed form {closed_form_mm}");
    assert!((sample - file_rms_mm).abs() < 1.5e-4, "printed sample RMS {sample} vs file {file_rms_mm}");
    assert!((sample / theory - 1.0).abs() < 0.10, "sample RMS {sample} mm vs theoretical {theory} mm");
}

/// `--convention paper` scales the variance by κ = 12.5/π⁴ ≈ 0.12833 (model notes §6 and
/// the derivation in crates/vbi/src/road/spectrum.rs), i.e. the RMS by √κ ≈ 0.358.
/// Tolerance: both RMS values are printed to 1e-4 mm.
#[test]
fn road_paper_convention_scales_the_rms() {
    let dir = TempDir::new("road-paper");
    let mut theory = Vec::new();
    for convention in ["iso", "paper"] {
        let file = dir.join(&format!("{convention}.csv"));
        let o = run(vbi()
            .args(["road", "--class", "B", "--length", "200", "--dx", "0.05", "--convention", convention, "--out"])
            .arg(&file));
        assert_code(&o, 0);
        theory.push(rms_line(&stdout(&o)).1);
    }
    let kappa: f64 = 12.5 / std::f64::consts::PI.powi(4);
    assert!((theory[1] - theory[0] * kappa.sqrt()).abs() < 2e-4, "{theory:?}");
}

/// `--spectrum iso` (the power law) also writes a profile with the same header.
#[test]
fn road_iso_power_law_profile() {
    let dir = TempDir::new("road-iso");
    let file = dir.join("p.csv");
    let o = run(vbi()
        .args(["road", "--class", "A", "--length", "100", "--dx", "0.05", "--spectrum", "iso", "--out"])
        .arg(&file));
    assert_code(&o, 0);
    let (header, rows) = csv(&std::fs::read_to_string(&file).unwrap());
    assert_eq!(header, ["x", "elevation"]);
    assert!(rows.len() >= 2000);
    let (_, theory) = rms_line(&stdout(&o));
    assert!(theory > 0.0);
}

/// `vbi road --wheel-inputs SCENARIO`: header `time,wheel_1,wheel_2` (the truck has two
/// axles, front = wheel 1), one row per time point (the steps of `vbi check` + 1), every
/// value finite; `--seed` changes the inputs.
#[test]
fn wheel_inputs_header_and_rows() {
    let dir = TempDir::new("wheels");
    let file = dir.join("w.csv");
    let o = run(vbi().args(["road", "--wheel-inputs", "example1", "--seed", "3", "--out"]).arg(&file));
    assert_code(&o, 0);
    assert!(stdout(&o).contains("seed 3"), "{}", stdout(&o));
    let (header, rows) = csv(&std::fs::read_to_string(&file).unwrap());
    assert_eq!(header, ["time", "wheel_1", "wheel_2"]);
    let check = stdout(&run(vbi().args(["check", "example1"])));
    let steps: usize =
        check.lines().find(|l| l.starts_with("run:")).unwrap().split_whitespace().nth(1).unwrap().parse().unwrap();
    assert_eq!(rows.len(), steps + 1);
    for r in &rows {
        assert_eq!(r.len(), 3);
        assert!(r.iter().all(|v| v.parse::<f64>().is_ok_and(f64::is_finite)), "{r:?}");
    }
    // A different seed gives different inputs (the seed is used).
    let other = dir.join("w2.csv");
    assert_code(&run(vbi().args(["road", "--wheel-inputs", "example1", "--seed", "4", "--out"]).arg(&other)), 0);
    assert_ne!(std::fs::read(&file).unwrap(), std::fs::read(&other).unwrap());
}

/// A reader that closes the pipe early (`vbi bench | head -1`) ends the program with
/// exit code 1 and no panic report: `println!` on a closed stdout panics, and vbi turns
/// that one panic into a quiet exit. `bench` prints its first lines after the Monte
/// Carlo runs and the deterministic-run line ≈ 0.3 s later, after the pipe is closed.
#[test]
fn closed_stdout_exits_quietly() {
    use std::io::{BufRead, BufReader};
    use std::process::Stdio;
    let mut child = vbi()
        .args(["bench", "--samples", "200", "--repeat", "1"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("vbi starts");
    let mut first = String::new();
    BufReader::new(child.stdout.take().expect("piped stdout")).read_line(&mut first).expect("one line");
    assert!(first.starts_with("vbi bench:"), "first line: {first}");
    // The reader (and the pipe) is dropped here.
    let output = child.wait_with_output().expect("vbi ends");
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(!stderr.contains("panicked"), "a panic was reported: {stderr}");
    assert_eq!(output.status.code(), Some(1), "exit status {:?}, stderr: {stderr}", output.status);
}

/// `vbi modes --shapes`: the mass-normalized shapes of a simply supported uniform beam
/// against the closed form φₙ(x) = √(2/(m·L))·sin(nπx/L) (Clough & Penzien, Dynamics of
/// Structures, §18-2), modes 1 and 2, at every written point: within 1e-4 of the peak
/// (measured: 1.35e-5, the FE error of the default mesh). A directory that
/// does not exist is bad input (exit 2).
#[test]
fn modes_writes_mass_normalized_shapes() {
    let dir = TempDir::new("shapes");
    let scenario = dir.join("beam.toml");
    std::fs::write(
        &scenario,
        "[bridge]\nspans = [30.0]\nflexural_rigidity = 9.6e9\nmass_per_length = 1.5e4\nmodes = 2\n\n[motion]\ninitial_speed = 10.0\n",
    )
    .unwrap();
    let out = dir.join("shapes.csv");
    let o = run(vbi().arg("modes").arg(&scenario).arg("--shapes").arg(&out));
    assert_code(&o, 0);
    let (header, rows) = csv(&std::fs::read_to_string(&out).unwrap());
    assert_eq!(header, ["x", "mode_1", "mode_2"]);
    assert_eq!(rows.len(), 801);
    let (m, l) = (1.5e4f64, 30.0f64);
    let peak = (2.0 / (m * l)).sqrt();
    let mut worst = 0.0f64;
    for n in 1..=2 {
        // The sign of a mode is a convention: compare with the sign that matches.
        let sign = {
            let r = &rows[200];
            let v: f64 = r[n].parse().unwrap();
            v.signum()
        };
        for r in &rows {
            let x: f64 = r[0].parse().unwrap();
            let phi: f64 = r[n].parse().unwrap();
            let exact = sign * peak * (n as f64 * std::f64::consts::PI * x / l).sin();
            worst = worst.max((phi - exact).abs() / peak);
            assert!((phi - exact).abs() <= 1e-4 * peak, "mode {n} at x = {x}: {phi} against {exact}");
        }
    }
    println!("largest error of the shapes: {worst:.2e} of the peak");
    let o = run(vbi().arg("modes").arg(&scenario).arg("--shapes").arg(dir.join("no/such/dir.csv")));
    assert_code(&o, 2);
}

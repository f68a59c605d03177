//! `vbi run --out`, `vbi sweep`, `vbi plot`: the files written and what is in them.

use std::collections::BTreeSet;
use std::path::Path;

use crate::common::*;
use serde_json::Value;

/// A number field of a JSON object that must be present and finite.
#[track_caller]
fn finite(v: &Value, key: &str) -> f64 {
    let x = v.get(key).unwrap_or_else(|| panic!("missing `{key}` in {v}")).as_f64();
    let x = x.unwrap_or_else(|| panic!("`{key}` is not a number in {v}"));
    assert!(x.is_finite(), "`{key}` = {x} is not finite");
    x
}

/// SHA-256 of a file by the system's `sha256sum` (coreutils): an implementation
/// independent of vbi's own (crates/vbi-cli/src/output.rs).
fn sha256sum(path: &Path) -> String {
    let o = std::process::Command::new("sha256sum").arg(path).output().expect("sha256sum (coreutils) runs");
    assert!(o.status.success());
    String::from_utf8(o.stdout).unwrap().split_whitespace().next().unwrap().to_string()
}

/// manifest.json lists exactly the other files of the directory, with their SHA-256;
/// holds the scenario text and its SHA-256 (checked against `sha256sum` of the scenario
/// file), the vbi version and the seed.
fn check_manifest(dir: &Path, scenario_file: &Path, seed: Option<u64>) {
    let m = json(&dir.join("manifest.json"));
    let listed: BTreeSet<String> =
        m["files"].as_array().expect("files").iter().map(|f| f.as_str().unwrap().to_string()).collect();
    let present: BTreeSet<String> = entries(dir).into_iter().filter(|n| n != "manifest.json").collect();
    assert_eq!(listed, present, "manifest files vs directory");
    let hashes = m["file_sha256"].as_object().expect("file_sha256");
    for name in &listed {
        assert_eq!(hashes[name].as_str().unwrap(), sha256sum(&dir.join(name)), "sha256 of {name}");
    }
    let text = std::fs::read_to_string(scenario_file).unwrap();
    assert_eq!(m["scenario"].as_str().unwrap(), text);
    assert_eq!(m["scenario_sha256"].as_str().unwrap(), sha256sum(scenario_file));
    assert_eq!(m["vbi_version"].as_str().unwrap(), env!("CARGO_PKG_VERSION"));
    assert_eq!(m["seed"].as_u64(), seed);
}

/// The fields every summary.json has (issue 2), present and finite.
fn check_summary_common(s: &Value, name: &str, probes: usize) {
    assert_eq!(s["scenario"].as_str(), Some(name));
    let omega = s["angular_frequency"].as_array().expect("angular_frequency");
    assert!(!omega.is_empty());
    assert!(omega.iter().all(|w| w.as_f64().is_some_and(|w| w.is_finite() && w > 0.0)));
    let ps = s["probes"].as_array().expect("probes");
    assert_eq!(ps.len(), probes);
    for p in ps {
        for key in
            ["position", "max_static_deflection", "max_dynamic_deflection", "impact_factor", "moment_impact_factor"]
        {
            finite(p, key);
        }
        // Deflection is reported positive down: a truck pushes the deck down.
        assert!(finite(p, "max_static_deflection") > 0.0);
    }
    let lift = &s["lift_off"];
    assert!(lift["occurred"].is_boolean(), "lift_off.occurred: {lift}");
    assert!(lift["events"].is_array(), "lift_off.events: {lift}");
}

/// history.csv: time, front_axle_position, speed, deflection per probe, then moments,
/// contact forces and elevations per wheel, then the vehicle and modal DOFs; one row
/// per time point, every value finite.
fn check_history(dir: &Path, probes: usize, wheels: usize, steps: usize) -> (Vec<String>, Vec<Vec<f64>>) {
    let (header, rows) = csv(&std::fs::read_to_string(dir.join("history.csv")).unwrap());
    let mut expect = vec!["time".to_string(), "front_axle_position".into(), "speed".into()];
    expect.extend((1..=probes).map(|k| format!("deflection_{k}")));
    expect.extend((1..=probes).map(|k| format!("moment_{k}")));
    expect.extend((1..=wheels).map(|j| format!("contact_force_{j}")));
    expect.extend((1..=wheels).map(|j| format!("elevation_{j}")));
    assert_eq!(header[..expect.len()], expect[..], "history.csv header {header:?}");
    assert!(header.len() > expect.len(), "history.csv has no DOF columns: {header:?}");
    assert!(header.iter().any(|h| h == "mode_1"), "{header:?}");
    assert_eq!(rows.len(), steps + 1);
    let values: Vec<Vec<f64>> = rows
        .iter()
        .map(|r| {
            assert_eq!(r.len(), header.len());
            r.iter().map(|v| v.parse::<f64>().expect("a number")).collect()
        })
        .collect();
    assert!(values.iter().flatten().all(|v| v.is_finite()));
    (header, values)
}

/// A deterministic run (smooth road) with --out: summary.json fields, history.csv, and
/// the definitions that tie them together: R_dm is the largest deflection in
/// history.csv (same numbers, printed to 10 significant digits), and I = R_dm/R_sm − 1
/// (the impact factor's definition, paper Eq. 27; to rounding, 1e-12).
#[test]
fn single_run_writes_summary_history_manifest() {
    let dir = TempDir::new("single");
    let out = dir.join("out");
    let scenario = example("example1_smooth.toml");
    let o = run(vbi().arg("run").arg(&scenario).arg("--out").arg(&out));
    assert_code(&o, 0);
    assert!(stdout(&o).contains("R_dm ="), "{}", stdout(&o));
    assert_eq!(entries(&out), ["history.csv", "manifest.json", "summary.json"]);
    let s = json(&out.join("summary.json"));
    check_summary_common(&s, "example1_smooth", 1);
    assert_eq!(s["samples"].as_u64(), Some(1));
    let steps = s["run"]["steps"].as_u64().unwrap() as usize;
    let (header, values) = check_history(&out, 1, 2, steps);
    let p = &s["probes"][0];
    let k = header.iter().position(|h| h == "deflection_1").unwrap();
    let max_history = values.iter().map(|r| r[k]).fold(f64::NEG_INFINITY, f64::max);
    let r_dm = finite(p, "max_dynamic_deflection");
    assert!((max_history - r_dm).abs() <= 1e-9 * r_dm, "history max {max_history} vs R_dm {r_dm}");
    let r_sm = finite(p, "max_static_deflection");
    assert!((finite(p, "impact_factor") - (r_dm / r_sm - 1.0)).abs() < 1e-12);
    // The front axle moves forward and the time is increasing.
    assert!(values.windows(2).all(|w| w[1][0] > w[0][0] && w[1][1] >= w[0][1]));
    check_manifest(&out, &scenario, None);
}

/// Recompute the statistics of one samples.csv column with the definitions of the
/// summary (mean; sample std with n − 1; percentiles by linear interpolation between
/// order statistics, Hyndman & Fan type 7).
fn stats(mut v: Vec<f64>) -> [f64; 8] {
    let n = v.len() as f64;
    let mean = v.iter().sum::<f64>() / n;
    let std = (v.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / (n - 1.0)).sqrt();
    v.sort_by(f64::total_cmp);
    let q = |p: f64| {
        let h = p * (v.len() - 1) as f64;
        let lo = h.floor() as usize;
        let hi = (lo + 1).min(v.len() - 1);
        v[lo] + (h - lo as f64) * (v[hi] - v[lo])
    };
    [mean, std, std / n.sqrt(), q(0.05), q(0.5), q(0.95), v[0], v[v.len() - 1]]
}

/// A Monte Carlo run (example2: two probes, 40 samples) with --out: summary.json has
/// "samples" and per probe "impact_factor_stats" and "moment_impact_factor_stats" with
/// the 8 statistics; samples.csv has samples + 1 lines and the documented columns, and
/// its columns give back the summary's statistics (values printed to 10 significant
/// digits: relative tolerance 1e-8); envelope.csv has time, mean_k, std_k per probe,
/// one row per time point.
#[test]
fn monte_carlo_run_writes_samples_and_envelope() {
    let dir = TempDir::new("mc");
    let out = dir.join("out");
    let scenario = example("example2.toml");
    let samples = 40;
    let o = run(vbi().arg("run").arg(&scenario).args(["--samples", "40", "--seed", "5", "--quiet", "--out"]).arg(&out));
    assert_code(&o, 0);
    assert!(stdout(&o).contains("Monte Carlo: 40 samples"), "{}", stdout(&o));
    assert_eq!(entries(&out), ["envelope.csv", "history.csv", "manifest.json", "samples.csv", "summary.json"]);
    let s = json(&out.join("summary.json"));
    check_summary_common(&s, "example2", 2);
    assert_eq!(s["samples"].as_u64(), Some(samples));
    assert_eq!(s["seed"].as_u64(), Some(5));
    let (header, rows) = csv(&std::fs::read_to_string(out.join("samples.csv")).unwrap());
    let mut expect = vec!["sample".to_string()];
    for k in 1..=2 {
        expect.extend([
            format!("max_dynamic_deflection_{k}"),
            format!("impact_factor_{k}"),
            format!("moment_impact_factor_{k}"),
        ]);
    }
    expect.push("lifted_off".into());
    assert_eq!(header, expect);
    assert_eq!(rows.len() as u64, samples, "samples.csv must have samples + 1 lines");
    let indices: Vec<u64> = rows.iter().map(|r| r[0].parse().unwrap()).collect();
    assert_eq!(indices, (0..samples).collect::<Vec<_>>(), "one row per seed index, in order");
    for (k, p) in s["probes"].as_array().unwrap().iter().enumerate() {
        for (field, col) in [("impact_factor_stats", 2 + 3 * k), ("moment_impact_factor_stats", 3 + 3 * k)] {
            let st = &p[field];
            let column: Vec<f64> = rows.iter().map(|r| r[col].parse().unwrap()).collect();
            let recomputed = stats(column);
            for (name, want) in ["mean", "std", "sem", "p05", "p50", "p95", "min", "max"].iter().zip(recomputed) {
                let got = finite(st, name);
                assert!((got - want).abs() <= 1e-8 * want.abs().max(1e-3), "probe {k} {field}.{name}: {got} vs {want}");
            }
        }
        assert_eq!(finite(p, "impact_factor"), finite(&p["impact_factor_stats"], "mean"));
    }
    let (eh, er) = csv(&std::fs::read_to_string(out.join("envelope.csv")).unwrap());
    assert_eq!(eh[..5], ["time", "mean_1", "std_1", "mean_2", "std_2"]);
    let steps = s["run"]["steps"].as_u64().unwrap() as usize;
    assert_eq!(er.len(), steps + 1);
    for r in &er {
        let std1: f64 = r[2].parse().unwrap();
        assert!(std1 >= 0.0 && std1.is_finite());
    }
    check_history(&out, 2, 2, steps);
    check_manifest(&out, &scenario, Some(5));
}

/// `vbi run` with a random road and one sample runs one sample and reports the RMS
/// roughness and the seed. Example 1 is class B (average), Gd(n0) = 64e-6 m³: the closed
/// form σ = √(π·n0²·Gd/(2·n_c)) = 9.560 mm (model notes §6; printed to 1e-3 mm).
#[test]
fn random_single_sample_reports_rms_and_seed() {
    let o = run(vbi().args(["run", "example1", "--samples", "1", "--seed", "7"]));
    assert_code(&o, 0);
    let out = stdout(&o);
    let sigma_mm = (std::f64::consts::PI * 0.01 * 64e-6 / (2.0 * 0.011)).sqrt() * 1e3;
    assert!(out.contains(&format!("RMS roughness {sigma_mm:.3} mm")), "expected {sigma_mm:.3} mm in\n{out}");
    assert!(out.contains("seed 7"), "{out}");
    assert!(!out.contains("Monte Carlo"), "one sample is not a Monte Carlo study:\n{out}");
    assert!(out.contains("R_dm ="), "{out}");
}

/// `vbi sweep` on a small sweep (2 speeds × 2 inputs, 8 samples each) writes sweep.csv
/// (one row per cell) and sweep.md (a markdown table), prints the table, and `vbi plot`
/// on the result and on a run directory writes SVG and PNG figures.
#[test]
fn sweep_and_plot_write_their_files() {
    let dir = TempDir::new("sweep");
    let text = example1_text().replace("samples = 100", "samples = 8")
        + "\n[sweep]\nmotion.initial_speed = [10.0, 15.0]\nroad.input = [\"stationary\", \"nonstationary\"]\n";
    let scenario = dir.join("small_sweep.toml");
    std::fs::write(&scenario, &text).unwrap();
    let out = dir.join("sweep");
    let o = run(vbi().arg("sweep").arg(&scenario).arg("--quiet").arg("--out").arg(&out));
    assert_code(&o, 0);
    assert_eq!(entries(&out), ["manifest.json", "sweep.csv", "sweep.md"]);
    let (header, rows) = csv(&std::fs::read_to_string(out.join("sweep.csv")).unwrap());
    assert_eq!(header[..3], ["motion.initial_speed", "road.input", "samples"]);
    assert!(header.iter().any(|h| h == "impact_factor_mean_1"), "{header:?}");
    assert_eq!(rows.len(), 4);
    let cells: Vec<(String, String)> = rows.iter().map(|r| (r[0].clone(), r[1].clone())).collect();
    assert_eq!(
        cells,
        [("10.0", "stationary"), ("10.0", "nonstationary"), ("15.0", "stationary"), ("15.0", "nonstationary")]
            .map(|(a, b)| (a.to_string(), b.to_string()))
    );
    assert!(rows.iter().all(|r| r[2] == "8"));
    let md = std::fs::read_to_string(out.join("sweep.md")).unwrap();
    let table: Vec<&str> = md.lines().filter(|l| l.starts_with('|')).collect();
    assert_eq!(table.len(), 2 + 4, "header, rule and 4 rows:\n{md}");
    assert!(stdout(&o).contains(table[2]));
    check_manifest(&out, &scenario, Some(1));

    let o = run(vbi().arg("plot").arg(&out));
    assert_code(&o, 0);
    check_figures(&out, "sweep");

    let run_dir = dir.join("run");
    assert_code(&run(vbi().args(["run", "example1", "--samples", "8", "--quiet", "--out"]).arg(&run_dir)), 0);
    let o = run(vbi().arg("plot").arg(&run_dir));
    assert_code(&o, 0);
    check_figures(&run_dir, "history");
    check_figures(&run_dir, "envelope");
}

/// At least one SVG and one PNG whose name contains `stem`, with the right magic.
fn check_figures(dir: &Path, stem: &str) {
    let names = entries(dir);
    let svg: Vec<&String> = names.iter().filter(|n| n.contains(stem) && n.ends_with(".svg")).collect();
    let png: Vec<&String> = names.iter().filter(|n| n.contains(stem) && n.ends_with(".png")).collect();
    assert!(!svg.is_empty() && !png.is_empty(), "no {stem} SVG/PNG in {names:?}");
    for f in svg {
        let t = std::fs::read_to_string(dir.join(f)).unwrap();
        assert!(t.contains("<svg") && t.trim_end().ends_with("</svg>"), "{f} is not a complete SVG");
    }
    for f in png {
        let b = std::fs::read(dir.join(f)).unwrap();
        assert!(b.starts_with(b"\x89PNG\r\n\x1a\n") && b.len() > 1000, "{f} is not a PNG");
    }
}

/// The progress bar is silent when stderr is not a terminal (here a pipe), even without
/// --quiet: a Monte Carlo run prints nothing on stderr.
#[test]
fn progress_bar_is_silent_on_a_pipe() {
    let o = run(vbi().args(["run", "example1", "--samples", "200"]));
    assert_code(&o, 0);
    assert_eq!(stderr(&o), "", "stderr of a piped Monte Carlo run");
    assert!(stdout(&o).contains("Monte Carlo: 200 samples"));
}

/// Scenario warnings (doubtful but legal settings) are printed on stderr, and stdout
/// stays clean: `road.samples` = 5 on a smooth road makes one run and says so.
#[test]
fn scenario_warnings_go_to_stderr() {
    let dir = TempDir::new("warn");
    let text = example1_text();
    let road = text.find("[road]").unwrap();
    let scenario = dir.join("smooth_samples.toml");
    std::fs::write(&scenario, format!("{}[road]\ninput = \"smooth\"\nsamples = 5\n", &text[..road])).unwrap();
    let o = run(vbi().arg("run").arg(&scenario));
    assert_code(&o, 0);
    let err = flat(&stderr(&o));
    assert!(err.contains("`road.samples` = 5 is ignored"), "{err}");
    assert!(!stdout(&o).contains("Monte Carlo"), "{}", stdout(&o));
    let o = run(vbi().arg("modes").arg(&scenario).arg("--json"));
    assert_code(&o, 0);
    assert!(serde_json::from_str::<serde_json::Value>(&stdout(&o)).is_ok(), "stdout: {}", stdout(&o));
    assert!(flat(&stderr(&o)).contains("is ignored"));
}

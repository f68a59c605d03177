//! Issue 15, part A ("What a bridge engineer sees"): what `check`, `run`, `sweep` and
//! `examples` print and what summary.json records beside the impact factor. Each test
//! is named after what it guards, with the failure it would have caught.

use crate::common::*;

/// Example 1 with `[vehicle]` and `[road]` edited: a light quarter car (ms = 1000 kg,
/// mu = 150 kg, as in the core's lift-off tests) on road `class`.
fn quarter_car_on(class: &str) -> String {
    example1_text()
        .replace(
            "model = \"truck-5dof\"           # the paper's truck (model notes §3)",
            "model = \"quarter-car\"\nparameters = { ms = 1000.0, mu = 150.0 }",
        )
        .replace("class = \"average\"", &format!("class = \"{class}\""))
}

fn write(dir: &TempDir, name: &str, text: &str) -> std::path::PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

/// Lift-off across the samples. Regression: `vbi run --samples N` printed "samples with
/// lift-off: 8" and then "lift-off: none (every contact force stayed positive)" (sample
/// 0's), summary.json had `"occurred": true, "events": []`, and a quarter car lifting
/// off in every sample printed I like any other result. Now: the share, the worst
/// samples and the first time are printed and recorded, every I is marked outside the
/// model's validity (more than 5 % of samples lift off), summary.json has `valid` =
/// false with its reason (also in each probe).
#[test]
fn lift_off_over_samples_marks_the_result_outside_validity() {
    let dir = TempDir::new("liftoff");
    let scenario = write(&dir, "qc.toml", &quarter_car_on("D"));
    let out = dir.join("out");
    let o = run(vbi().arg("run").arg(&scenario).args(["--samples", "200", "--quiet", "--out"]).arg(&out));
    assert_code(&o, 0);
    let text = stdout(&o);
    assert!(text.contains("samples with lift-off: 200 of 200 (100.00 %)"), "{text}");
    assert!(text.contains("most negative contact force:") && text.contains("longest lift-off:"), "{text}");
    let probe = text.lines().find(|l| l.starts_with("probe x =")).unwrap();
    assert!(probe.contains("[outside the model's validity: lift-off]"), "{probe}");
    assert!(text.contains("OUTSIDE THE MODEL'S VALIDITY: lift-off in 200 of 200 samples"), "{text}");
    assert!(!text.contains("lift-off: none"), "{text}");
    let s = json(&out.join("summary.json"));
    assert_eq!(s["valid"], false);
    assert!(s["validity_reason"].as_str().unwrap().contains("unilateral"));
    assert_eq!(s["probes"][0]["valid"], false);
    let l = &s["lift_off"];
    assert_eq!((l["occurred"].as_bool(), l["samples_with_lift_off"].as_u64()), (Some(true), Some(200)));
    assert_eq!(l["share_of_samples"], 1.0);
    assert!(l["most_negative_sample"]["min_contact_force"].as_f64().unwrap() < 0.0);
    assert!(l["longest_sample"]["time_with_negative_force"].as_f64().unwrap() > 0.0);
    assert!(l["first_time"].as_f64().is_some());
}

/// A study in which no sample lifts off is valid, says so once for all samples, and
/// does not print sample 0's "none" as if it were the study's.
#[test]
fn no_lift_off_is_valid_and_said_once() {
    let dir = TempDir::new("noliftoff");
    let out = dir.join("out");
    let o = run(vbi().args(["run", "example1", "--samples", "64", "--quiet", "--out"]).arg(&out));
    assert_code(&o, 0);
    let text = stdout(&o);
    assert!(text.contains("lift-off: none in 64 samples"), "{text}");
    assert!(!text.contains("sample 0"), "{text}");
    assert!(!text.contains("OUTSIDE"), "{text}");
    let s = json(&out.join("summary.json"));
    assert_eq!(s["valid"], true);
    assert!(s["validity_reason"].is_null());
    assert!(s["lift_off"]["most_negative_sample"].is_null());
}

/// The single run that lifts off is outside the model's validity (class G).
#[test]
fn single_run_with_lift_off_is_outside_validity() {
    let dir = TempDir::new("single-liftoff");
    let scenario = write(&dir, "qc.toml", &quarter_car_on("G"));
    let out = dir.join("out");
    let o = run(vbi().arg("run").arg(&scenario).args(["--samples", "1", "--quiet", "--out"]).arg(&out));
    assert_code(&o, 0);
    assert!(stdout(&o).contains("OUTSIDE THE MODEL'S VALIDITY: the run lifts off"), "{}", stdout(&o));
    assert_eq!(json(&out.join("summary.json"))["valid"], false);
}

/// RMS roughness of what is realized. Regression: with `spectrum = "iso"` and a
/// time-domain input, `check`, `run` and summary.json gave the ISO spectrum's 3.806 mm
/// (class A) while the inputs follow the shaped spectrum with n_c = n_min: 4.780 mm
/// (σ = √(π·n0²·Gd/(2·n_c)), model notes §6). Both are printed, labelled.
#[test]
fn iso_spectrum_with_time_domain_input_reports_the_realized_rms() {
    let dir = TempDir::new("rms");
    let text = example1_text().replace("class = \"average\"", "class = \"A\"\nspectrum = \"iso\"");
    let scenario = write(&dir, "iso.toml", &text);
    let o = run(vbi().arg("check").arg(&scenario));
    assert_code(&o, 0);
    let out = stdout(&o);
    assert!(out.contains("RMS roughness 3.806 mm of the spectrum named"), "{out}");
    assert!(out.contains("RMS roughness realized by the wheel inputs 4.780 mm"), "{out}");
    let dest = dir.join("out");
    assert_code(&run(vbi().arg("run").arg(&scenario).args(["--samples", "2", "--quiet", "--out"]).arg(&dest)), 0);
    let road = &json(&dest.join("summary.json"))["road"];
    assert!((road["rms_roughness"].as_f64().unwrap() - 3.806e-3).abs() < 5e-7, "{road}");
    assert!((road["rms_roughness_realized"].as_f64().unwrap() - 4.780e-3).abs() < 5e-7, "{road}");
    assert!(road["rms_roughness_realized_of"].as_str().unwrap().contains("n_c = n_min"));
    // `vbi road --wheel-inputs` gives the realized RMS first.
    let o = run(vbi().args(["road", "--wheel-inputs"]).arg(&scenario).arg("--out").arg(dir.join("wi.csv")));
    assert_code(&o, 0);
    assert!(stdout(&o).contains("theoretical RMS 4.7800 mm of the inputs realized"), "{}", stdout(&o));
    // A shaped spectrum realizes itself: one line, labelled.
    let o = run(vbi().args(["check", "example1"]));
    assert!(stdout(&o).contains(
        "RMS roughness 9.560 mm of the spectrum named (paper convention: 3.425 mm), as realized by the inputs"
    ));
}

/// Sweeps honour `analysis = "covariance"`. Regression: they warned that samples are
/// ignored and then ran Monte Carlo. Now each cell propagates the covariance: its
/// characteristic I equals `vbi run`'s for the same scenario (printed to 4 decimals).
#[test]
fn sweep_honours_covariance() {
    let dir = TempDir::new("covsweep");
    let text = example1_text().replace("samples = 100", "analysis = \"covariance\"")
        + "\n[sweep]\nmotion.initial_speed = [10.0, 15.0]\n";
    let scenario = write(&dir, "cov.toml", &text);
    let out = dir.join("sweep");
    let o = run(vbi().arg("sweep").arg(&scenario).arg("--quiet").arg("--out").arg(&out));
    assert_code(&o, 0);
    assert!(!stdout(&o).contains("Monte Carlo"), "{}", stdout(&o));
    let (header, rows) = csv(&std::fs::read_to_string(out.join("sweep.csv")).unwrap());
    assert_eq!(header[0], "motion.initial_speed");
    assert_eq!(header[1], "characteristic_impact_factor_1");
    assert_eq!(header.last().unwrap(), "valid");
    assert_eq!(rows.len(), 2);
    let run_dir = dir.join("run");
    let base = write(&dir, "base.toml", &text.replace("[sweep]\nmotion.initial_speed = [10.0, 15.0]\n", ""));
    assert_code(&run(vbi().arg("run").arg(&base).arg("--quiet").arg("--out").arg(&run_dir)), 0);
    let s = json(&run_dir.join("summary.json"));
    let from_run = s["probes"][0]["characteristic_impact_factor"].as_f64().unwrap();
    let from_sweep: f64 = rows[0][1].parse().unwrap();
    assert!((from_run - from_sweep).abs() < 1e-6 * from_run.abs(), "{from_run} vs {from_sweep}");
}

/// Units and plausibility. Regressions: E in kPa gave ω ≈ 0 and I ≈ −1 silently, a
/// profile in mm gave I = 371, 40 m/s² was accepted. Each warning names the likely unit
/// mistake, is printed by `check` and `run` (stderr) and listed in summary.json
/// `warnings`.
#[test]
fn unit_mistakes_are_warned_with_their_likely_cause() {
    let dir = TempDir::new("units");
    let cases = [
        ("soft.toml", example1_text().replace("E = 2.0e11", "E = 2.0e8"), "bridge.E = 2e8 looks like kPa; E is in Pa"),
        ("stiff.toml", example1_text().replace("mass_per_length = 1.5e4", "mass_per_length = 0.015"), "looks like t/m"),
        ("fast.toml", example1_text().replace("acceleration = 4.0 ", "acceleration = 40.0 "), "beyond tyre friction"),
        (
            "tyre.toml",
            quarter_car_on("A").replace("mu = 150.0 }", "mu = 150.0, kt = 3500.0 }"),
            "looks like kN/m; it is in N/m",
        ),
    ];
    for (name, text, phrase) in cases {
        let scenario = write(&dir, name, &text);
        let o = run(vbi().arg("check").arg(&scenario));
        assert_code(&o, 0);
        assert!(stderr(&o).contains(phrase), "{name}: `{phrase}` not in\n{}", stderr(&o));
        let out = dir.join(&format!("{name}.out"));
        let o = run(vbi().arg("run").arg(&scenario).args(["--samples", "2", "--quiet", "--out"]).arg(&out));
        assert!(stderr(&o).contains(phrase), "{name}: run\n{}", stderr(&o));
        if o.status.success() {
            let warnings = json(&out.join("summary.json"))["warnings"].clone();
            assert!(warnings.as_array().unwrap().iter().any(|w| w.as_str().unwrap().contains(phrase)), "{warnings}");
        }
    }
    // A measured profile in mm (elevations of 5 "m").
    let profile: String = std::iter::once("x,elevation\n".to_string())
        .chain((0..=160).map(|i| format!("{},{}\n", -20.0 + 0.5 * i as f64, 5.0 * ((i % 7) as f64 / 7.0))))
        .collect();
    std::fs::write(dir.join("mm.csv"), profile).unwrap();
    let text = example1_text().replace(
        "class = \"average\"              # ISO B, Gd(n0) = 64e-6 m³ (paper Table 1)\ninput = \"nonstationary\"        # the paper's covariance-equivalent time-domain input\nsamples = 100                  # Monte Carlo samples (the paper shows single realizations)\nseed = 1",
        "profile_file = \"mm.csv\"",
    );
    assert!(text.contains("profile_file"));
    let scenario = write(&dir, "mm.toml", &text);
    let o = run(vbi().arg("check").arg(&scenario));
    assert_code(&o, 0);
    assert!(stderr(&o).contains("the profile looks like mm"), "{}", stderr(&o));
    // example1 is plausible: no warning, and summary.json has an empty list.
    let out = dir.join("plain");
    let o = run(vbi().args(["run", "example1", "--samples", "2", "--quiet", "--out"]).arg(&out));
    assert_eq!(stderr(&o), "");
    assert_eq!(json(&out.join("summary.json"))["warnings"], serde_json::json!([]));
}

/// `--out` naming an existing file. Regression: "I/O error: File exists (os error 17)"
/// and exit 1. Now exit 2, naming the path, for `run` and `sweep`, also for a file
/// among the path's parents.
#[test]
fn out_on_an_existing_file_is_bad_input_naming_it() {
    let dir = TempDir::new("outfile");
    let file = write(&dir, "results.txt", "not a directory\n");
    for args in [vec!["run", "example1", "--samples", "2"], vec!["sweep", "examples/example1_table3.toml"]] {
        let o = run(vbi().current_dir(root()).args(&args).arg("--out").arg(&file));
        assert_code(&o, 2);
        let err = flat(&stderr(&o));
        assert!(
            err.contains(&format!(
                "--out `{}`: it is an existing file (a regular file), not a directory",
                file.display()
            )),
            "{err}"
        );
    }
    let o = run(vbi().args(["run", "example1", "--samples", "2", "--out"]).arg(file.join("sub")));
    assert_code(&o, 2);
    assert!(flat(&stderr(&o)).contains("is an existing file (a regular file), not a directory"));
}

/// `vbi run` on a scenario with a [sweep] table. Regression: it quietly ran the base
/// case only. Now a notice on stderr names the table and `vbi sweep`.
#[test]
fn run_notices_an_ignored_sweep_table() {
    let o = run(vbi().current_dir(root()).args(["run", "examples/example1_table3.toml", "--samples", "2", "--quiet"]));
    assert_code(&o, 0);
    let err = stderr(&o);
    assert!(err.contains("has a [sweep] table") && err.contains("`vbi run` ignores it"), "{err}");
    assert!(err.contains("vbi sweep examples/example1_table3.toml"), "{err}");
}

/// `vbi examples` wraps. Regression: descriptions were cut mid-sentence at the first
/// comment line ("… a uniform single-span deck on"). Each description is now its first
/// full sentence, wrapped to 100 columns under the description column.
#[test]
fn examples_wrap_whole_sentences() {
    let o = run(vbi().arg("examples"));
    assert_code(&o, 0);
    let out = stdout(&o);
    assert!(out.lines().all(|l| l.chars().count() <= 100), "{out}");
    let mut descriptions: Vec<String> = Vec::new();
    for line in out.lines() {
        if line.starts_with(' ') {
            let last = descriptions.last_mut().unwrap();
            last.push(' ');
            last.push_str(line.trim());
        } else {
            descriptions.push(line[19..].to_string());
        }
    }
    assert_eq!(descriptions.len(), vbi_scenario::source::EXAMPLES.len(), "{out}");
    for d in &descriptions {
        assert!(d.ends_with('.'), "cut mid-sentence: {d}");
    }
    assert!(descriptions[0].contains("with the paper's non-stationary inputs."), "{}", descriptions[0]);
}

/// The console: the Monte Carlo summary gives mean R_dm ± SE (one convention, said
/// once), Hz beside rad/s, and `check` prints the supports and sections (Example 3's
/// haunch: EI(x) at five points of each haunch segment).
#[test]
fn console_gives_r_dm_hz_supports_and_sections() {
    let o = run(vbi().args(["run", "example1", "--samples", "64", "--quiet"]));
    let out = stdout(&o);
    assert!(out.contains("(mean ± SE: the standard error of the mean, std/√n)"), "{out}");
    let probe = out.lines().find(|l| l.starts_with("probe x =")).unwrap();
    assert!(probe.contains("R_dm = ") && probe.contains(" mm; I = "), "{probe}");
    // The one "95 %" allowed is the fractiles' own order-statistic intervals (issue 16).
    let means_only = out.lines().filter(|l| !l.contains("order-statistic intervals")).collect::<Vec<_>>().join("\n");
    assert!(!out.contains("(sem)") && !means_only.contains("95 %"), "{out}");
    assert!(out.contains("rad/s (f = [1.387, 5.429, 11.757] Hz)"), "{out}");
    let o = run(vbi().args(["check", "example3"]));
    let out = stdout(&o);
    assert!(out.contains("supports: x = 0.000 m rigid; x = 24.000 m rigid"), "{out}");
    assert!(out.contains("section:  [17.600, 24.000] m: EI(x) at x = [17.60, 19.20, 20.80, 22.40, 24.00] m"), "{out}");
}

/// Design codes beside the computed I (issue item 6): summary.json
/// `code_impact_factors` and a printed line with the reminder. Example 1: f1 = 8.712
/// rad/s = 1.387 Hz (< 1.5 Hz: JTG D60-2015 cl. 4.3.2 gives 0.05), the truck has two
/// axles (CSA S6 cl. 3.8.4.5.3: 0.30), AASHTO LRFD Art. 3.6.2.1: 0.33 (0.15 fatigue).
#[test]
fn design_codes_beside_the_impact_factor() {
    let dir = TempDir::new("codes");
    let out = dir.join("out");
    let o = run(vbi().args(["run", "example1", "--samples", "2", "--quiet", "--out"]).arg(&out));
    assert_code(&o, 0);
    let text = stdout(&o);
    assert!(
        text.contains("AASHTO LRFD IM = 0.33 (0.15 fatigue); JTG D60-2015 μ = 0.0500; CSA S6 (CHBDC) DLA = 0.30"),
        "{text}"
    );
    assert!(text.contains("design codes define their allowances differently"), "{text}");
    let c = &json(&out.join("summary.json"))["code_impact_factors"];
    assert_eq!(
        (c["aashto_lrfd"].as_f64(), c["jtg_d60_2015"].as_f64(), c["chbdc"].as_f64()),
        (Some(0.33), Some(0.05), Some(0.30))
    );
    assert_eq!(c["axles"], 2);
}

/// Every top-level field of summary.json (single run, Monte Carlo, covariance) and of
/// its `road`, `lift_off` and `code_impact_factors` objects is named in the README's
/// output section. Regression: `units`, `wheel_offsets` and
/// `max_static_deflection_vehicle_position` were written but not documented.
#[test]
fn summary_fields_are_documented_in_the_readme() {
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap();
    let start = readme.find("## Outputs").expect("README has ## Outputs");
    let section = &readme[start..start + readme[start + 3..].find("\n## ").unwrap()];
    let dir = TempDir::new("fields");
    let mut missing = Vec::new();
    for (label, args) in [
        ("single", vec!["run", "example1_smooth"]),
        ("monte carlo", vec!["run", "example1", "--samples", "8"]),
        ("covariance", vec!["run", "example1", "--covariance"]),
    ] {
        let out = dir.join(label);
        assert_code(&run(vbi().args(&args).arg("--quiet").arg("--out").arg(&out)), 0);
        let s = json(&out.join("summary.json"));
        let mut keys: Vec<String> = s.as_object().unwrap().keys().cloned().collect();
        for nested in ["road", "lift_off", "code_impact_factors", "vehicle"] {
            if let Some(o) = s[nested].as_object() {
                keys.extend(o.keys().cloned());
            }
        }
        keys.extend(s["probes"][0].as_object().unwrap().keys().cloned());
        for k in keys {
            if !section.contains(&format!("`{k}`")) {
                missing.push(format!("{label}: {k}"));
            }
        }
    }
    missing.sort();
    missing.dedup();
    assert!(missing.is_empty(), "summary.json fields not in the README's output section: {missing:?}");
}

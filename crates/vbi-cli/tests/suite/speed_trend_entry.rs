//! Issue 27: the entry state decides the sign of the speed trend, as the report's speed-
//! trend rows say. Reference (issue 27 and model notes §5b, measured independently on
//! Example 1, class C, non-stationary inputs, linear contact, 4 000 samples per cell,
//! pooled over a = 2, 4, 6 m/s²): the slope of mean I against v0 is −0.0091
//! [−0.0095, −0.0087] per m/s from equilibrium at the entry and +0.0085 [+0.0074, +0.0096]
//! from the steady state (a 300 m run-up). Here 1 000 samples per cell: each slope must have
//! the reference's sign with its 95 % interval clear of 0, and lie within 3 combined SE of
//! the reference value (the reference's SE from its interval, ours from the cells' SEs).

use std::process::Command;

fn vbi() -> Command {
    Command::new(env!("CARGO_BIN_EXE_vbi"))
}

const SAMPLES: usize = 1000;

/// Mean I at mid-span and its SE from `vbi run` of Example 1 at (v0, a) from `entry`.
fn mean_impact(v0: f64, a: f64, entry: &str) -> (f64, f64) {
    let dir = std::env::temp_dir().join(format!("vbi-speed-trend-{}-{v0}-{a}-{entry}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let example = vbi().args(["examples", "example1"]).output().unwrap();
    let mut text = String::from_utf8(example.stdout).unwrap();
    text = text
        .replace("initial_speed = 10.0", &format!("initial_speed = {v0:.1}"))
        .replace("acceleration = 4.0", &format!("acceleration = {a:.1}"))
        .replace("class = \"average\"", "class = \"poor\"")
        .replace(
            "model = \"truck-5dof\"",
            &format!("model = \"truck-5dof\"\nentry_state = \"{entry}\"\ncontact = \"linear\""),
        );
    let scenario = dir.join("scenario.toml");
    std::fs::write(&scenario, text).unwrap();
    let out = vbi()
        .arg("run")
        .arg(&scenario)
        .args(["--samples", &SAMPLES.to_string(), "--seed", "27", "--quiet", "--out"])
        .arg(dir.join("out"))
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("out/summary.json")).unwrap()).unwrap();
    let stats = &summary["probes"][0]["impact_factor_stats"];
    let _ = std::fs::remove_dir_all(&dir);
    (stats["mean"].as_f64().unwrap(), stats["sem"].as_f64().unwrap())
}

/// Least-squares slope of the means against v0 and its SE from the cells' SEs.
fn slope(cells: &[(f64, f64, f64)]) -> (f64, f64) {
    let n = cells.len() as f64;
    let xm = cells.iter().map(|c| c.0).sum::<f64>() / n;
    let sxx: f64 = cells.iter().map(|c| (c.0 - xm).powi(2)).sum();
    let b = cells.iter().map(|c| (c.0 - xm) * c.1).sum::<f64>() / sxx;
    let var = cells.iter().map(|c| (c.0 - xm).powi(2) * c.2 * c.2).sum::<f64>() / (sxx * sxx);
    (b, var.sqrt())
}

#[test]
fn the_entry_state_decides_the_sign_of_the_speed_trend() {
    // (entry state, reference slope, its SE from the 95 % interval)
    for (entry, reference, reference_se) in
        [("equilibrium", -0.0091f64, 0.0004 / 1.96), ("stationary", 0.0085, 0.0011 / 1.96)]
    {
        let mut cells = Vec::new();
        for v0 in [5.0, 10.0, 15.0] {
            for a in [2.0, 4.0, 6.0] {
                let (mean, sem) = mean_impact(v0, a, entry);
                cells.push((v0, mean, sem));
            }
        }
        let (b, se) = slope(&cells);
        println!("{entry} entry: slope {b:+.4} ± {:.4} per m/s (reference {reference:+.4})", 1.96 * se);
        assert_eq!(b.signum(), reference.signum(), "{entry}: {b}");
        assert!(b.abs() > 1.96 * se, "{entry}: the slope {b} is not resolved from 0 (SE {se})");
        let z = (b - reference) / se.hypot(reference_se);
        assert!(z.abs() < 3.0, "{entry}: {b} against {reference}: {z:+.1} combined SE");
    }
}

//! The distribution of the maximum as the CLI writes it: summary.json's
//! `impact_factor_distribution`, maximum.csv and the console, and Monte Carlo's
//! fractile intervals (docs/covariance.md §4a).

use crate::common::*;

/// A covariance run writes maximum.csv with the documented columns; its probability
/// column rises from 1e-4 to 1 − 1e-6 over each block; the fractiles of summary.json lie
/// between the table's levels that bracket them, and I = level/R_sm − 1 in every row.
#[test]
fn covariance_run_writes_the_distribution_of_the_maximum() {
    let dir = TempDir::new("maximum");
    let out = dir.join("out");
    let o = run(vbi().args(["run", "example1", "--covariance", "--quiet", "--out"]).arg(&out));
    assert_code(&o, 0);
    let text = stdout(&o);
    assert!(text.contains("distribution of the maximum (rice-markov), I: p05"), "{text}");
    let summary = json(&out.join("summary.json"));
    let probe = &summary["probes"][0];
    let d = &probe["impact_factor_distribution"];
    assert_eq!(d["method"], "rice-markov");
    let r_sm = probe["max_static_deflection"].as_f64().unwrap();
    let p95 = d["p95"].as_f64().unwrap();
    assert!((d["maximum"]["p95"].as_f64().unwrap() / r_sm - 1.0 - p95).abs() < 1e-12);
    for key in ["p05", "p50", "p95", "p99", "mean"] {
        assert!(d[key].is_f64() && probe["moment_impact_factor_distribution"][key].is_f64(), "{key}");
    }
    let (header, rows) = csv(&std::fs::read_to_string(out.join("maximum.csv")).unwrap());
    assert_eq!(header, ["probe", "position", "quantity", "method", "level", "probability", "impact_factor"]);
    assert_eq!(rows.len(), 2 * 101, "two quantities × 101 levels for one probe");
    let deflection: Vec<(f64, f64, f64)> = rows
        .iter()
        .filter(|r| r[2] == "deflection")
        .map(|r| (r[4].parse().unwrap(), r[5].parse().unwrap(), r[6].parse().unwrap()))
        .collect();
    assert!((deflection[0].1 - 1e-4).abs() < 1e-6 && (deflection[100].1 - (1.0 - 1e-6)).abs() < 1e-7);
    for w in deflection.windows(2) {
        assert!(w[1].0 > w[0].0 && w[1].1 >= w[0].1, "levels and probabilities rise: {w:?}");
    }
    for (level, _, i) in &deflection {
        assert!((level / r_sm - 1.0 - i).abs() < 1e-8, "I = level/R_sm − 1");
    }
    let k = deflection.iter().position(|r| r.1 >= 0.95).unwrap();
    let (lo, hi) = (deflection[k - 1].2, deflection[k].2);
    assert!(lo <= p95 && p95 <= hi, "p95 {p95} between the bracketing levels' I {lo} and {hi}");
}

/// Monte Carlo's statistics carry p99 and the 95 % order-statistic intervals; each
/// interval holds its fractile, and with 100 samples p99 has no upper bound (null).
#[test]
fn monte_carlo_fractiles_have_intervals() {
    let dir = TempDir::new("fractiles");
    let out = dir.join("out");
    let o = run(vbi().args(["run", "example1", "--samples", "100", "--quiet", "--out"]).arg(&out));
    assert_code(&o, 0);
    assert!(stdout(&o).contains("fractiles of I with 95 % order-statistic intervals: p05"), "{}", stdout(&o));
    let s = json(&out.join("summary.json"));
    let st = &s["probes"][0]["impact_factor_stats"];
    assert_eq!(st["interval_confidence"], 0.95);
    for p in ["p05", "p50", "p95"] {
        let v = st[p].as_f64().unwrap();
        let i = st[format!("{p}_interval")].as_array().unwrap();
        let (lo, hi) = (i[0].as_f64().unwrap(), i[1].as_f64().unwrap());
        assert!(lo <= v && v <= hi, "{p} = {v} outside [{lo}, {hi}]");
    }
    assert!(st["p99_interval"][1].is_null(), "100 samples cannot bound p99 from above: {}", st["p99_interval"]);
}

//! The default hold after a stop on the deck (`motion.hold_after_stop` absent:
//! `vbi::motion::default_hold_after_stop`, the longer of 5 periods of bridge mode 1 and
//! 3 periods of the vehicle's slowest mode on a rigid road) captures the response, by
//! convergence: on Example 3's sharp-braking smooth-road case (the built-in `example3`
//! with `rise_time = 0.0` and no `[road]`), doubling the hold changes R_dm (the largest
//! dynamic deflection at the probe, x = 40 m) by less than 0.2 %, and so does holding
//! 8 times as long.
//!
//! Why this case: its deflection peak is the stop rebound, 0.74–0.78 s after the truck
//! stops (model notes §5a), the latest of the three rise times. Tolerance: 0.2 %, the
//! criterion of issue 27 (R_dm is a maximum over the run, so a longer hold can only
//! raise it; 0.2 % is well below the 5–25 % by which a hold too short misses the
//! rebound, measured below). Measured when written: doubling the default 2.367 s or
//! holding 18.9 s changes R_dm by 0 (11.7999 mm); the former fixed 2 s also passes
//! (2 s → 4 s: 0 change), because the rebound comes at 0.78 s. The default was lengthened
//! for the other outputs: a far support's reaction peaked 1.63 s after the stop on a
//! rough road (21 runs of Example 3 held 16 s; see the rule's doc comment).

use vbi::motion::HoldSource;
use vbi_scenario::parse_scenario_with_overrides;

/// Example 3 with a sudden brake on a smooth road, and `overrides`.
fn sharp_braking(overrides: &[(&str, toml::Value)]) -> vbi_scenario::ScenarioSpec {
    let text = vbi_scenario::read_source("example3").expect("built-in").text;
    let smooth = text.split("\n[road]").next().expect("text").to_string();
    let mut all = vec![("motion.braking.rise_time".to_string(), toml::Value::Float(0.0))];
    all.extend(overrides.iter().map(|(k, v)| (k.to_string(), v.clone())));
    parse_scenario_with_overrides(&smooth, "example3", &all).unwrap_or_else(|e| panic!("{}", e.render_plain()))
}

/// R_dm at the probe, m, with the hold after the stop given (s) or the default.
fn max_dynamic_deflection(hold: Option<f64>) -> f64 {
    let overrides: Vec<(&str, toml::Value)> =
        hold.map(|h| ("motion.hold_after_stop", toml::Value::Float(h))).into_iter().collect();
    let simulation = sharp_braking(&overrides).build().unwrap_or_else(|e| panic!("{e}"));
    let report = simulation.run(0).expect("run");
    report.probes[0].max_dynamic_deflection
}

#[test]
fn doubling_the_default_hold_leaves_the_sharp_braking_peak_unchanged() {
    let model = sharp_braking(&[]).build_model().expect("model");
    assert!(model.ends_after_stop(), "the truck must stop on the deck for this test to mean anything");
    let hold = model.hold_after_stop().expect("hold");
    // 3 periods of the truck's slowest mode (0.789 s) beat 5 of bridge mode 1 (0.463 s).
    assert_eq!(hold.source, HoldSource::VehicleMode);
    assert!((hold.seconds - 2.367).abs() < 1e-3, "default hold {} s", hold.seconds);
    let default = max_dynamic_deflection(None);
    for factor in [2.0, 8.0] {
        let longer = max_dynamic_deflection(Some(factor * hold.seconds));
        let change = (longer - default).abs() / default;
        assert!(
            change < 2e-3,
            "R_dm {default} m with the default {} s hold, {longer} m held {factor}× as long: {:.3} %",
            hold.seconds,
            100.0 * change
        );
    }
    // The criterion can fail: a 0.5 s hold ends before the rebound, and doubling it
    // raises R_dm by 5.7 % (measured: 11.160 → 11.800 mm).
    let (short, doubled) = (max_dynamic_deflection(Some(0.5)), max_dynamic_deflection(Some(1.0)));
    assert!((doubled - short) / short > 2e-3, "0.5 s: {short} m, 1 s: {doubled} m");
}

#[test]
fn a_given_hold_is_used_exactly() {
    let model = sharp_braking(&[("motion.hold_after_stop", toml::Value::Float(2.0))]).build_model().expect("model");
    let hold = model.hold_after_stop().expect("hold");
    assert_eq!((hold.seconds, hold.source), (2.0, HoldSource::Given));
    // The truck stops at 5.68 s (36.8 m at 10 m/s, then 10/5 s at 5 m/s²): 1536 steps of
    // 0.005 s to 7.68 s, as before the default rule.
    assert_eq!(model.step_count(), Ok(1536));
}

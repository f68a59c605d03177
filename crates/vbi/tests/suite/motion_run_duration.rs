//! End-of-run rules (model notes §5): last axle off the deck + free vibration, hold
//! after a stop on the deck, `duration` override, and runs that would never end.

use vbi::motion::{Motion, RunLength, SpeedLaw, run_duration};
use vbi::{Subsystem, VbiError};

const DECK: f64 = 30.0;
/// The paper's truck: l1 + l2 = 4.2 m.
const WHEELBASE: f64 = 4.2;

fn constant(start: f64, speed: f64) -> Motion {
    Motion { start, initial_speed: speed, law: SpeedLaw::Constant }
}

fn braking(initial_speed: f64, position: f64, rise_time: f64) -> Motion {
    Motion { start: 0.0, initial_speed, law: SpeedLaw::Braking { position, deceleration: 5.0, rise_time } }
}

/// Durations are a few flops of closed form: 1e-12 relative is rounding only.
fn assert_close(actual: f64, expected: f64) {
    assert!((actual / expected - 1.0).abs() < 1e-12, "{actual} vs {expected}");
}

fn motion_error(result: Result<f64, VbiError>) -> String {
    match result {
        Err(e) if e.subsystem() == Some(Subsystem::Motion) => e.to_string(),
        other => panic!("expected a motion error, got {other:?}"),
    }
}

#[test]
fn ends_when_the_last_axle_leaves_plus_free_vibration() {
    let rules = RunLength::default();
    assert_eq!(rules, RunLength { free_vibration: 0.0, hold_after_stop: 2.0, duration: None });
    // The last axle leaves when the front axle reaches L + wheelbase = 34.2 m.
    let t = run_duration(&constant(0.0, 20.0), DECK, WHEELBASE, &rules).unwrap();
    assert_close(t, 34.2 / 20.0);
    let with_free = RunLength { free_vibration: 1.5, ..rules };
    let t = run_duration(&constant(-10.0, 20.0), DECK, WHEELBASE, &with_free).unwrap();
    assert_close(t, 44.2 / 20.0 + 1.5);
    // Accelerating from rest, a = 2: 34.2 = t².
    let from_rest =
        Motion { start: 0.0, initial_speed: 0.0, law: SpeedLaw::Uniform { acceleration: 2.0, max_speed: None } };
    assert_close(run_duration(&from_rest, DECK, WHEELBASE, &rules).unwrap(), 34.2_f64.sqrt());
    // A moving force (wheelbase 0) leaves with its only axle.
    assert_close(run_duration(&constant(0.0, 10.0), DECK, 0.0, &rules).unwrap(), 3.0);
}

#[test]
fn braking_that_stops_past_the_deck_ends_at_the_exit() {
    // Braking at 28 m from 20 m/s, sudden: t_b = 1.4 s, then 34.2 − 28 = 6.2 m at
    // v = 20 − 5τ: 2.5τ² − 20τ + 6.2 = 0, τ = (20 − √338)/5. The stop (at 68 m) is
    // after the exit, so the exit rule applies.
    let t = run_duration(&braking(20.0, 28.0, 0.0), DECK, WHEELBASE, &RunLength::default()).unwrap();
    assert_close(t, 1.4 + (20.0 - 338.0_f64.sqrt()) / 5.0);
}

#[test]
fn stop_on_the_deck_ends_hold_after_stop_later() {
    // Braking at 5 m from 10 m/s, sudden, D = 5: stop at 0.5 + 2 = 2.5 s at 15 m (last
    // axle at 10.8 m, on the deck). The run ends 2 s (default) after the stop.
    let rules = RunLength::default();
    let t = run_duration(&braking(10.0, 5.0, 0.0), DECK, WHEELBASE, &rules).unwrap();
    assert_close(t, 4.5);
    let rules = RunLength { hold_after_stop: 0.75, free_vibration: 9.0, duration: None };
    let t = run_duration(&braking(10.0, 5.0, 0.0), DECK, WHEELBASE, &rules).unwrap();
    assert_close(t, 3.25);
    // With the paper's 0.6 s rise: stop 0.6 + (10 − 1.5)/5 = 2.3 s after braking starts.
    let t = run_duration(&braking(10.0, 5.0, 0.6), DECK, WHEELBASE, &RunLength::default()).unwrap();
    assert_close(t, 0.5 + 2.3 + 2.0);
    // Front axle past the deck end but the last one still on it: still the stop rule.
    // Braking at 20 m from 10 m/s stops at 30 m (last axle at 25.8 m).
    let t = run_duration(&braking(10.0, 20.0, 0.0), DECK, WHEELBASE, &RunLength::default()).unwrap();
    assert_close(t, 2.0 + 2.0 + 2.0);
    // Stopping on the approach, before the bridge, also holds after the stop:
    // from −100 m at 10 m/s with a = −1: rest at 10 s at −50 m.
    let approach =
        Motion { start: -100.0, initial_speed: 10.0, law: SpeedLaw::Uniform { acceleration: -1.0, max_speed: None } };
    assert_close(run_duration(&approach, DECK, WHEELBASE, &RunLength::default()).unwrap(), 12.0);
}

#[test]
fn duration_overrides_both_rules() {
    let rules = RunLength { duration: Some(7.25), ..RunLength::default() };
    for motion in [constant(0.0, 20.0), braking(10.0, 5.0, 0.3), constant(0.0, 0.0)] {
        assert_eq!(run_duration(&motion, DECK, WHEELBASE, &rules), Ok(7.25));
    }
}

#[test]
fn a_run_that_never_ends_is_an_error() {
    let parked = [
        constant(0.0, 0.0),
        braking(0.0, 10.0, 0.3),
        Motion { start: 0.0, initial_speed: 0.0, law: SpeedLaw::Uniform { acceleration: 0.0, max_speed: None } },
        Motion { start: 0.0, initial_speed: 0.0, law: SpeedLaw::Uniform { acceleration: -1.0, max_speed: None } },
    ];
    for motion in parked {
        let message = motion_error(run_duration(&motion, DECK, WHEELBASE, &RunLength::default()));
        assert!(message.contains("never"), "{message}");
        assert!(message.contains("duration"), "{message} should suggest a duration");
    }
}

#[test]
fn invalid_inputs_are_errors() {
    let motion = constant(0.0, 20.0);
    let rules = RunLength::default();
    let cases = [
        (run_duration(&motion, 0.0, WHEELBASE, &rules), "deck length"),
        (run_duration(&motion, f64::NAN, WHEELBASE, &rules), "deck length"),
        (run_duration(&motion, DECK, -1.0, &rules), "wheelbase"),
        (run_duration(&motion, DECK, WHEELBASE, &RunLength { free_vibration: -1.0, ..rules }), "free_vibration"),
        (run_duration(&motion, DECK, WHEELBASE, &RunLength { hold_after_stop: f64::NAN, ..rules }), "hold_after_stop"),
        (run_duration(&motion, DECK, WHEELBASE, &RunLength { duration: Some(0.0), ..rules }), "duration"),
        (run_duration(&constant(0.0, -3.0), DECK, WHEELBASE, &rules), "initial_speed"),
        // Already past the deck at t = 0 and no free vibration: nothing to simulate.
        (run_duration(&constant(40.0, 10.0), DECK, WHEELBASE, &rules), "zero length"),
    ];
    for (result, needle) in cases {
        let message = motion_error(result);
        assert!(message.contains(needle), "{message} should mention {needle}");
    }
    // With free vibration, a vehicle already past the deck gives just that time.
    let free = RunLength { free_vibration: 3.0, ..rules };
    assert_eq!(run_duration(&constant(40.0, 10.0), DECK, WHEELBASE, &free), Ok(3.0));
}

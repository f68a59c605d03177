//! End-of-run rules (model notes §5): last axle off the deck + free vibration, hold
//! after a stop on the deck (a given one, and the default rule
//! `vbi::motion::default_hold_after_stop`), `duration` override, and runs that would
//! never end. The default hold's convergence on Example 3 is in
//! crates/vbi-scenario/tests/suite/hold_after_stop.rs (it needs the scenario).

use vbi::motion::{
    HOLD_BRIDGE_PERIODS, HOLD_VEHICLE_PERIODS, HoldSource, Motion, RunLength, SpeedLaw, default_hold_after_stop,
    run_duration, stops_on_deck,
};
use vbi::{Subsystem, VbiError};

/// The hold passed for `hold_after_stop = None` (what the model would resolve from its
/// bridge and vehicle; 2 s keeps the closed forms below simple).
const HOLD: f64 = 2.0;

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
    assert_eq!(rules, RunLength { free_vibration: 0.0, hold_after_stop: None, duration: None });
    // The last axle leaves when the front axle reaches L + wheelbase = 34.2 m.
    let t = run_duration(&constant(0.0, 20.0), DECK, WHEELBASE, &rules, HOLD).unwrap();
    assert_close(t, 34.2 / 20.0);
    let with_free = RunLength { free_vibration: 1.5, ..rules };
    let t = run_duration(&constant(-10.0, 20.0), DECK, WHEELBASE, &with_free, HOLD).unwrap();
    assert_close(t, 44.2 / 20.0 + 1.5);
    // Accelerating from rest, a = 2: 34.2 = t².
    let from_rest =
        Motion { start: 0.0, initial_speed: 0.0, law: SpeedLaw::Uniform { acceleration: 2.0, max_speed: None } };
    assert_close(run_duration(&from_rest, DECK, WHEELBASE, &rules, HOLD).unwrap(), 34.2_f64.sqrt());
    // A moving force (wheelbase 0) leaves with its only axle.
    assert_close(run_duration(&constant(0.0, 10.0), DECK, 0.0, &rules, HOLD).unwrap(), 3.0);
}

#[test]
fn braking_that_stops_past_the_deck_ends_at_the_exit() {
    // Braking at 28 m from 20 m/s, sudden: t_b = 1.4 s, then 34.2 − 28 = 6.2 m at
    // v = 20 − 5τ: 2.5τ² − 20τ + 6.2 = 0, τ = (20 − √338)/5. The stop (at 68 m) is
    // after the exit, so the exit rule applies.
    let t = run_duration(&braking(20.0, 28.0, 0.0), DECK, WHEELBASE, &RunLength::default(), HOLD).unwrap();
    assert_close(t, 1.4 + (20.0 - 338.0_f64.sqrt()) / 5.0);
}

#[test]
fn stop_on_the_deck_ends_hold_after_stop_later() {
    // Braking at 5 m from 10 m/s, sudden, D = 5: stop at 0.5 + 2 = 2.5 s at 15 m (last
    // axle at 10.8 m, on the deck). The run ends HOLD = 2 s (the default passed in) after
    // the stop.
    let rules = RunLength::default();
    let t = run_duration(&braking(10.0, 5.0, 0.0), DECK, WHEELBASE, &rules, HOLD).unwrap();
    assert_close(t, 4.5);
    // A given hold is used exactly, whatever the default.
    let rules = RunLength { hold_after_stop: Some(0.75), free_vibration: 9.0, duration: None };
    let t = run_duration(&braking(10.0, 5.0, 0.0), DECK, WHEELBASE, &rules, HOLD).unwrap();
    assert_close(t, 3.25);
    let t = run_duration(&braking(10.0, 5.0, 0.0), DECK, WHEELBASE, &rules, 40.0).unwrap();
    assert_close(t, 3.25);
    let given_two = RunLength { hold_after_stop: Some(2.0), ..RunLength::default() };
    assert_close(run_duration(&braking(10.0, 5.0, 0.0), DECK, WHEELBASE, &given_two, 40.0).unwrap(), 4.5);
    assert!(stops_on_deck(&braking(10.0, 5.0, 0.0), DECK, WHEELBASE));
    assert!(!stops_on_deck(&braking(20.0, 28.0, 0.0), DECK, WHEELBASE));
    assert!(!stops_on_deck(&constant(0.0, 20.0), DECK, WHEELBASE));
    // With the paper's 0.6 s rise: stop 0.6 + (10 − 1.5)/5 = 2.3 s after braking starts.
    let t = run_duration(&braking(10.0, 5.0, 0.6), DECK, WHEELBASE, &RunLength::default(), HOLD).unwrap();
    assert_close(t, 0.5 + 2.3 + 2.0);
    // Front axle past the deck end but the last one still on it: still the stop rule.
    // Braking at 20 m from 10 m/s stops at 30 m (last axle at 25.8 m).
    let t = run_duration(&braking(10.0, 20.0, 0.0), DECK, WHEELBASE, &RunLength::default(), HOLD).unwrap();
    assert_close(t, 2.0 + 2.0 + 2.0);
    // Stopping on the approach, before the bridge, also holds after the stop:
    // from −100 m at 10 m/s with a = −1: rest at 10 s at −50 m.
    let approach =
        Motion { start: -100.0, initial_speed: 10.0, law: SpeedLaw::Uniform { acceleration: -1.0, max_speed: None } };
    assert_close(run_duration(&approach, DECK, WHEELBASE, &RunLength::default(), HOLD).unwrap(), 12.0);
}

#[test]
fn duration_overrides_both_rules() {
    let rules = RunLength { duration: Some(7.25), ..RunLength::default() };
    for motion in [constant(0.0, 20.0), braking(10.0, 5.0, 0.3), constant(0.0, 0.0)] {
        assert_eq!(run_duration(&motion, DECK, WHEELBASE, &rules, HOLD), Ok(7.25));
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
        let message = motion_error(run_duration(&motion, DECK, WHEELBASE, &RunLength::default(), HOLD));
        assert!(message.contains("never"), "{message}");
        assert!(message.contains("duration"), "{message} should suggest a duration");
    }
}

#[test]
fn invalid_inputs_are_errors() {
    let motion = constant(0.0, 20.0);
    let rules = RunLength::default();
    let cases = [
        (run_duration(&motion, 0.0, WHEELBASE, &rules, HOLD), "deck length"),
        (run_duration(&motion, f64::NAN, WHEELBASE, &rules, HOLD), "deck length"),
        (run_duration(&motion, DECK, -1.0, &rules, HOLD), "wheelbase"),
        (run_duration(&motion, DECK, WHEELBASE, &RunLength { free_vibration: -1.0, ..rules }, HOLD), "free_vibration"),
        (
            run_duration(&motion, DECK, WHEELBASE, &RunLength { hold_after_stop: Some(f64::NAN), ..rules }, HOLD),
            "hold_after_stop",
        ),
        (run_duration(&motion, DECK, WHEELBASE, &rules, -1.0), "hold_after_stop"),
        (run_duration(&motion, DECK, WHEELBASE, &RunLength { duration: Some(0.0), ..rules }, HOLD), "duration"),
        (run_duration(&constant(0.0, -3.0), DECK, WHEELBASE, &rules, HOLD), "initial_speed"),
        // Already past the deck at t = 0 and no free vibration: nothing to simulate.
        (run_duration(&constant(40.0, 10.0), DECK, WHEELBASE, &rules, HOLD), "zero length"),
    ];
    for (result, needle) in cases {
        let message = motion_error(result);
        assert!(message.contains(needle), "{message} should mention {needle}");
    }
    // With free vibration, a vehicle already past the deck gives just that time.
    let free = RunLength { free_vibration: 3.0, ..rules };
    assert_eq!(run_duration(&constant(40.0, 10.0), DECK, WHEELBASE, &free, HOLD), Ok(3.0));
}

/// Angular frequency of Example 3's first bridge mode, rad/s (`vbi modes example3`).
const EXAMPLE3_OMEGA1: f64 = 13.567;

/// The truck's (truck-5dof defaults) undamped modes on a rigid road, rad/s
/// (`VehicleModel::natural_frequencies_on_rigid_road`; the slowest, 7.965 rad/s, is a
/// 0.789 s period).
const TRUCK_OMEGAS: [f64; 5] = [7.964_976_6, 15.580_220_3, 17.029_451_2, 40.931_237_6, 49.504_539_0];

#[test]
fn the_default_hold_is_the_longer_of_the_bridge_and_vehicle_periods() {
    let two_pi = 2.0 * std::f64::consts::PI;
    // Example 3 and the truck: 5 × 0.4631 = 2.316 s against 3 × 0.7889 = 2.367 s, the truck's.
    let hold = default_hold_after_stop(EXAMPLE3_OMEGA1, &TRUCK_OMEGAS).unwrap();
    assert_eq!(hold.source, HoldSource::VehicleMode);
    assert_close(hold.seconds, HOLD_VEHICLE_PERIODS * two_pi / TRUCK_OMEGAS[0]);
    assert_close(hold.bridge_period.unwrap(), two_pi / EXAMPLE3_OMEGA1);
    assert_close(hold.vehicle_period.unwrap(), two_pi / TRUCK_OMEGAS[0]);
    assert!((hold.seconds - 2.367).abs() < 1e-3, "{}", hold.seconds);
    // The order of the vehicle's frequencies does not matter; non-positive ones are ignored.
    let shuffled = [49.5, 0.0, f64::NAN, TRUCK_OMEGAS[0], 15.6];
    assert_close(default_hold_after_stop(EXAMPLE3_OMEGA1, &shuffled).unwrap().seconds, hold.seconds);
    // A slow bridge (f1 = 0.5 Hz) sets it: 5 periods of 2 s.
    let slow = default_hold_after_stop(std::f64::consts::PI, &TRUCK_OMEGAS).unwrap();
    assert_eq!(slow.source, HoldSource::BridgeMode);
    assert_close(slow.seconds, HOLD_BRIDGE_PERIODS * 2.0);
    // A moving force has no modes: the bridge alone.
    let force = default_hold_after_stop(EXAMPLE3_OMEGA1, &[]).unwrap();
    assert_eq!((force.source, force.vehicle_period), (HoldSource::BridgeMode, None));
    assert_close(force.seconds, HOLD_BRIDGE_PERIODS * two_pi / EXAMPLE3_OMEGA1);
    // A given hold is reported as given, whatever the modes.
    let given = RunLength { hold_after_stop: Some(2.0), ..RunLength::default() }.hold(EXAMPLE3_OMEGA1, &TRUCK_OMEGAS);
    assert_eq!(given.map(|h| (h.seconds, h.source)), Ok((2.0, HoldSource::Given)));
    // No bridge frequency: an error that names what is missing and its value.
    for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let message = motion_error(default_hold_after_stop(bad, &TRUCK_OMEGAS).map(|h| h.seconds));
        assert!(message.contains("first angular frequency of the bridge"), "{message}");
        assert!(message.contains("> 0"), "{message}");
    }
}

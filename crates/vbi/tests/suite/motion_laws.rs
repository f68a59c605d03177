//! Speed laws (model notes §5): closed-form values, phase continuity, stops, and an
//! independent check by integrating the reported acceleration numerically.

use vbi::Subsystem;
use vbi::motion::{Kinematics, Motion, SpeedLaw};

fn uniform(start: f64, initial_speed: f64, acceleration: f64, max_speed: Option<f64>) -> Motion {
    Motion { start, initial_speed, law: SpeedLaw::Uniform { acceleration, max_speed } }
}

fn braking(initial_speed: f64, position: f64, deceleration: f64, rise_time: f64) -> Motion {
    Motion { start: 0.0, initial_speed, law: SpeedLaw::Braking { position, deceleration, rise_time } }
}

/// Closed-form values are evaluated with a handful of flops: 1e-12 relative (or 1e-12
/// absolute near zero) is rounding only.
fn assert_close(actual: f64, expected: f64, what: &str) {
    let tolerance = 1e-12 * expected.abs().max(1.0);
    assert!((actual - expected).abs() <= tolerance, "{what}: {actual} vs {expected}");
}

fn assert_state(motion: &Motion, t: f64, position: f64, speed: f64, acceleration: f64) {
    let Kinematics { position: s, speed: v, acceleration: a } = motion.at(t);
    assert_close(s, position, &format!("s({t})"));
    assert_close(v, speed, &format!("v({t})"));
    assert_close(a, acceleration, &format!("a({t})"));
}

#[test]
fn constant_speed() {
    let motion = Motion { start: -12.0, initial_speed: 15.0, law: SpeedLaw::Constant };
    assert_state(&motion, 0.0, -12.0, 15.0, 0.0);
    assert_state(&motion, 2.0, 18.0, 15.0, 0.0);
    assert_eq!(motion.stop_time(), None);
    assert_close(motion.time_at_position(18.0).unwrap(), 2.0, "t(18)");
    assert_eq!(motion.time_at_position(-20.0), Some(0.0), "already past");
}

#[test]
fn uniform_acceleration_without_cap() {
    // The paper's Example 2: v0 = 10 m/s, a = 4 m/s². s = s0 + v0·t + a·t²/2.
    let motion = uniform(-5.0, 10.0, 4.0, None);
    assert_state(&motion, 0.0, -5.0, 10.0, 4.0);
    assert_state(&motion, 2.5, -5.0 + 25.0 + 12.5, 20.0, 4.0);
    assert_state(&motion, 10.0, -5.0 + 100.0 + 200.0, 50.0, 4.0);
    assert_eq!(motion.stop_time(), None);
    assert_close(motion.time_at_position(32.5).unwrap(), 2.5, "t(32.5)");
    // From rest: s = a·t²/2, so x = 18 is reached at t = 3.
    let from_rest = uniform(0.0, 0.0, 4.0, None);
    assert_close(from_rest.time_at_position(18.0).unwrap(), 3.0, "t(18) from rest");
}

#[test]
fn uniform_acceleration_with_cap() {
    // v0 = 10, a = 4, cap 20: the cap is reached at t = 2.5 s after 37.5 m, then 20 m/s.
    let motion = uniform(0.0, 10.0, 4.0, Some(20.0));
    assert_state(&motion, 1.0, 12.0, 14.0, 4.0);
    assert_state(&motion, 2.5, 37.5, 20.0, 0.0);
    assert_state(&motion, 4.0, 37.5 + 30.0, 20.0, 0.0);
    assert_eq!(motion.stop_time(), None);
    assert_close(motion.time_at_position(12.0).unwrap(), 1.0, "t(12)");
    assert_close(motion.time_at_position(67.5).unwrap(), 4.0, "t(67.5)");
    check_continuity(&motion, &[2.5]);
    // A cap equal to the initial speed: constant speed.
    let capped = uniform(0.0, 10.0, 4.0, Some(10.0));
    assert_state(&capped, 3.0, 30.0, 10.0, 0.0);
}

#[test]
fn uniform_deceleration_to_rest() {
    // v0 = 20, a = −4: rest at t = 5 s after v0²/(2|a|) = 50 m, then frozen.
    let motion = uniform(10.0, 20.0, -4.0, None);
    assert_state(&motion, 3.0, 10.0 + 60.0 - 18.0, 8.0, -4.0);
    assert_state(&motion, 5.0, 60.0, 0.0, 0.0);
    assert_state(&motion, 9.0, 60.0, 0.0, 0.0);
    assert_close(motion.stop_time().unwrap(), 5.0, "stop");
    assert_close(motion.time_at_position(60.0).unwrap(), 5.0, "t(60)");
    assert_close(motion.time_at_position(52.0).unwrap(), 3.0, "t(52)");
    assert_eq!(motion.time_at_position(60.001), None, "never goes past the stop");
    check_continuity(&motion, &[5.0]);
    // Already at rest at t = 0: it never moves, so it never *comes* to rest.
    let parked = uniform(0.0, 0.0, -1.0, None);
    assert_state(&parked, 4.0, 0.0, 0.0, 0.0);
    assert_eq!(parked.stop_time(), None);
}

/// Braking with v0 = 20 m/s from x = 20 m (so t_b = 1 s), D = 5 m/s².
/// Hand computation (model notes §5 law): after the rise, v1 = v0 − D·t_r/2 and
/// s1 = s_b + v0·t_r − D·t_r²/6; stop at t_b + t_r + v1/D.
/// t_r = 0:   v1 = 20,    s1 = 20,       stop 5.0 s,  stop position 60
/// t_r = 0.3: v1 = 19.25, s1 = 25.925,   stop 5.15 s, stop position 25.925 + 19.25²/10 = 62.98125
/// t_r = 0.6: v1 = 18.5,  s1 = 31.7,     stop 5.3 s,  stop position 31.7 + 18.5²/10 = 65.925
const BRAKING_CASES: [(f64, f64, f64, f64, f64); 3] = [
    // (rise time, v1, s1, stop time, stop position)
    (0.0, 20.0, 20.0, 5.0, 60.0),
    (0.3, 19.25, 25.925, 5.15, 62.98125),
    (0.6, 18.5, 31.7, 5.3, 65.925),
];

#[test]
fn braking_closed_form_values() {
    for (rise, v1, s1, stop, stop_position) in BRAKING_CASES {
        let motion = braking(20.0, 20.0, 5.0, rise);
        // Cruise.
        assert_state(&motion, 0.5, 10.0, 20.0, 0.0);
        // Inside the rise (τ = 0.2 s after t_b): a = −D·τ/t_r, v = v0 − D·τ²/(2t_r),
        // s = s_b + v0·τ − D·τ³/(6t_r).
        if rise > 0.0 {
            let tau: f64 = 0.2;
            assert_state(
                &motion,
                1.0 + tau,
                20.0 + 20.0 * tau - 5.0 * tau.powi(3) / (6.0 * rise),
                20.0 - 5.0 * tau * tau / (2.0 * rise),
                -5.0 * tau / rise,
            );
        }
        // End of the rise: full deceleration.
        let k = motion.at(1.0 + rise);
        assert_close(k.speed, v1, "v1");
        assert_close(k.position, s1, "s1");
        // Hold: 1 s after the rise.
        assert_state(&motion, 2.0 + rise, s1 + v1 - 2.5, v1 - 5.0, -5.0);
        // Stop and rest.
        let stop_time = motion.stop_time().unwrap();
        assert_close(stop_time, stop, "stop time");
        // At the reported stop time itself (the hand value 5.3 may fall an ulp before it,
        // where the deceleration still acts), the vehicle is at rest.
        assert_state(&motion, stop_time, stop_position, 0.0, 0.0);
        assert_state(&motion, stop + 3.0, stop_position, 0.0, 0.0);
        // Braking distance with a linear rise (e.g. Law & Zhu 2005's braking law):
        // v0²/(2D) + v0·t_r/2 − D·t_r²/24, an independent closed form of the same law.
        let distance = 400.0 / 10.0 + 20.0 * rise / 2.0 - 5.0 * rise * rise / 24.0;
        assert_close(stop_position - 20.0, distance, "braking distance");
        let mut boundaries = vec![1.0, stop];
        if rise > 0.0 {
            boundaries.push(1.0 + rise);
        }
        check_continuity(&motion, &boundaries);
    }
}

#[test]
fn braking_may_stop_during_the_rise() {
    // v0 = 1 m/s ≤ D·t_r/2 = 1.5 m/s: v0 − D·τ²/(2t_r) = 0 at τ = √(2·t_r·v0/D) = √0.24,
    // before the deceleration is full.
    let motion = Motion {
        start: 5.0,
        initial_speed: 1.0,
        law: SpeedLaw::Braking { position: 3.0, deceleration: 5.0, rise_time: 0.6 },
    };
    // start ≥ position: braking begins at t = 0.
    assert_eq!(motion.at(0.0).acceleration, 0.0);
    assert!(motion.at(0.1).acceleration < 0.0);
    let tau = 0.24_f64.sqrt();
    assert_close(motion.stop_time().unwrap(), tau, "stop in rise");
    let stop_position = 5.0 + tau - 5.0 * tau.powi(3) / 3.6;
    assert_state(&motion, 1.0, stop_position, 0.0, 0.0);
    let just_before = motion.at(tau - 1e-9);
    assert!(just_before.acceleration > -5.0 * tau / 0.6 - 1e-6);
    assert!(just_before.acceleration < -0.5 * 5.0, "deceleration not yet full but large");
    check_continuity(&motion, &[tau]);
}

#[test]
fn braking_without_speed_never_brakes() {
    let motion = braking(0.0, 10.0, 5.0, 0.3);
    assert_state(&motion, 7.0, 0.0, 0.0, 0.0);
    assert_eq!(motion.stop_time(), None);
    assert_eq!(motion.time_at_position(1.0), None);
}

/// s and v are continuous across each phase boundary t_b: over [t_b − ε, t_b + ε],
/// Δs = 2ε·v(t_b) + O(ε²·|a|) and Δv = O(ε·|a|). A jump of even 1e-6 fails.
fn check_continuity(motion: &Motion, boundaries: &[f64]) {
    let epsilon = 1e-7;
    for &t in boundaries {
        let (before, at, after) = (motion.at(t - epsilon), motion.at(t), motion.at(t + epsilon));
        let drift = after.position - before.position - 2.0 * epsilon * at.speed;
        assert!(drift.abs() < 1e-10, "s jumps by {drift} at t = {t}");
        let jump = after.speed - before.speed;
        assert!(jump.abs() < 2.0 * epsilon * 10.0, "v jumps by {jump} at t = {t}");
    }
}

/// Integrate `at(t).acceleration` with the trapezoid rule on `[0, end]`, splitting at
/// the phase boundaries (where the acceleration may jump) and taking one-sided values
/// there, and compare speed and position with `at(t)` at every node.
fn check_against_integrated_acceleration(motion: &Motion, boundaries: &[f64], end: f64) {
    // Step 1e-4 s: the acceleration is piecewise linear, so the trapezoid is exact on
    // each piece for v; for s (integrating a piecewise quadratic v) the error is
    // ≤ h²/12·max|v''|·T ≈ 1e-8/12·(D/t_r)·6 ≈ 1e-7 < 1e-6.
    let step = 1e-4;
    let one_sided = 1e-12;
    let mut knots: Vec<f64> = boundaries.iter().copied().filter(|&t| t > 0.0 && t < end).collect();
    knots.push(0.0);
    knots.push(end);
    knots.sort_by(f64::total_cmp);
    let start = motion.at(0.0);
    let (mut speed, mut position) = (start.speed, start.position);
    for piece in knots.windows(2) {
        let (from, to) = (piece[0], piece[1]);
        let n = ((to - from) / step).ceil().max(1.0) as usize;
        let h = (to - from) / n as f64;
        let acceleration_at = |i: usize| {
            let t = from + i as f64 * h;
            let t = if i == 0 {
                t + one_sided
            } else if i == n {
                t - one_sided
            } else {
                t
            };
            motion.at(t).acceleration
        };
        for i in 0..n {
            let previous_speed = speed;
            speed += 0.5 * h * (acceleration_at(i) + acceleration_at(i + 1));
            position += 0.5 * h * (previous_speed + speed);
            let reference = motion.at(from + (i + 1) as f64 * h);
            assert!((speed - reference.speed).abs() < 1e-6, "v: {speed} vs {}", reference.speed);
            assert!((position - reference.position).abs() < 1e-6, "s: {position} vs {}", reference.position);
        }
    }
}

#[test]
fn integrating_the_acceleration_reproduces_speed_and_position() {
    check_against_integrated_acceleration(&uniform(-3.0, 10.0, 4.0, Some(20.0)), &[2.5], 6.0);
    check_against_integrated_acceleration(&uniform(0.0, 20.0, -4.0, None), &[5.0], 7.0);
    for (rise, _, _, stop, _) in BRAKING_CASES {
        let motion = braking(20.0, 20.0, 5.0, rise);
        check_against_integrated_acceleration(&motion, &[1.0, 1.0 + rise, stop], stop + 1.0);
    }
}

#[test]
fn speed_never_negative_and_position_never_decreases() {
    let motions = [
        uniform(0.0, 20.0, -4.0, None),
        braking(20.0, 20.0, 5.0, 0.0),
        braking(20.0, 20.0, 5.0, 0.6),
        braking(1.0, 0.0, 5.0, 0.6),
        braking(3.0, -1.0, 7.0, 2.0),
    ];
    for motion in motions {
        let mut previous = motion.at(0.0).position;
        for i in 0..=20_000 {
            let k = motion.at(i as f64 * 5e-4);
            assert!(k.speed >= 0.0, "{motion:?}: v = {}", k.speed);
            assert!(k.position >= previous, "{motion:?}: s decreases");
            previous = k.position;
        }
    }
}

#[test]
fn time_at_position_inverts_the_position() {
    // For x along the whole path, s(t(x)) = x (1e-9 m: a root of a monotone cubic or a
    // quadratic, solved to machine precision), and t(x) is the first such time.
    let motions = [
        uniform(-10.0, 5.0, 2.0, Some(25.0)),
        uniform(0.0, 20.0, -4.0, None),
        braking(20.0, 20.0, 5.0, 0.0),
        braking(20.0, 20.0, 5.0, 0.3),
        braking(20.0, 20.0, 5.0, 0.6),
        braking(1.0, 0.0, 5.0, 0.6),
    ];
    for motion in motions {
        let furthest = motion.stop_time().map_or(200.0, |t| motion.at(t).position);
        for i in 1..=400 {
            let x = motion.start + (furthest - motion.start) * i as f64 / 400.0;
            let t = motion.time_at_position(x).unwrap_or_else(|| panic!("{motion:?}: x = {x}"));
            let reached = motion.at(t).position;
            assert!((reached - x).abs() < 1e-9, "{motion:?}: s(t({x})) = {reached}");
            if motion.at(t).speed > 1e-3 {
                assert!(motion.at(t - 1e-6).position < x, "{motion:?}: t({x}) not the first");
            }
        }
        if motion.stop_time().is_some() {
            assert_eq!(motion.time_at_position(furthest + 1e-6), None);
        }
        assert_eq!(motion.time_at_position(f64::NAN), None);
    }
}

#[test]
fn negative_or_nan_time_reads_as_zero() {
    let motion = uniform(2.0, 10.0, 1.0, None);
    assert_eq!(motion.at(-1.0), motion.at(0.0));
    assert_eq!(motion.at(f64::NAN), motion.at(0.0));
}

#[test]
fn validate_rejects_impossible_laws_naming_the_value() {
    let cases = [
        (Motion { start: f64::NAN, initial_speed: 1.0, law: SpeedLaw::Constant }, "start"),
        (Motion { start: 0.0, initial_speed: -1.0, law: SpeedLaw::Constant }, "initial_speed"),
        (Motion { start: 0.0, initial_speed: f64::INFINITY, law: SpeedLaw::Constant }, "initial_speed"),
        (uniform(0.0, 1.0, f64::NAN, None), "acceleration"),
        (uniform(0.0, 1.0, 2.0, Some(0.0)), "max_speed"),
        (uniform(0.0, 1.0, 2.0, Some(-3.0)), "max_speed"),
        (uniform(0.0, 10.0, 2.0, Some(5.0)), "below initial_speed"),
        (uniform(0.0, 1.0, 2.0, Some(f64::INFINITY)), "max_speed"),
        (braking(10.0, f64::NAN, 5.0, 0.3), "position"),
        (braking(10.0, 5.0, 0.0, 0.3), "deceleration"),
        (braking(10.0, 5.0, -5.0, 0.3), "deceleration"),
        (braking(10.0, 5.0, 5.0, -0.1), "rise_time"),
        (braking(10.0, 5.0, 5.0, f64::NAN), "rise_time"),
    ];
    for (motion, needle) in cases {
        match motion.validate() {
            Err(e) if e.subsystem() == Some(Subsystem::Motion) => {
                let message = e.to_string();
                assert!(message.contains(needle), "{message} should mention {needle}")
            }
            other => panic!("{motion:?}: expected a motion error, got {other:?}"),
        }
    }
    for valid in [
        uniform(0.0, 0.0, -2.0, None),
        uniform(0.0, 10.0, 2.0, Some(10.0)),
        braking(0.0, 5.0, 5.0, 0.0),
        Motion { start: -50.0, initial_speed: 0.0, law: SpeedLaw::Constant },
    ] {
        assert_eq!(valid.validate(), Ok(()), "{valid:?}");
    }
}

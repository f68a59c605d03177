//! The structured errors print exactly what the string variants they replaced printed
//! (the CLI shows these texts and its snapshot tests compare them byte for byte): each
//! case pairs a variant with the `format!` the library used before.

use vbi::motion::{Motion, RunLength, SpeedLaw, run_duration, step_count};
use vbi::{Subsystem, VbiError};

#[test]
fn structured_errors_print_the_former_messages() {
    let cases: Vec<(VbiError, String)> = vec![
        (
            VbiError::invalid(Subsystem::Motion, "max_speed", "finite and > 0 (m/s)", -3.0),
            format!("motion: max_speed must be finite and > 0 (m/s), got {}", -3.0),
        ),
        (
            VbiError::invalid(Subsystem::Road, "grid step", "finite and > 0", f64::NAN),
            format!("road: grid step must be finite and > 0, got {}", f64::NAN),
        ),
        (
            VbiError::invalid(Subsystem::Bridge, "surface_offset", "finite and ≥ 0 m", -0.5),
            format!("bridge: surface_offset must be finite and ≥ 0 m, got {}", -0.5),
        ),
        (
            VbiError::RunShorterThanStep { duration: 0.001, time_step: 0.005 },
            format!("motion: the run lasts {} s, which gives no time step of {} s", 0.001, 0.005),
        ),
        (
            VbiError::TooManySteps { steps: 2.0e8, duration: 1.0, time_step: 5e-9 },
            format!(
                "request too large: {:.0} time steps (duration {} s / time step {} s); the limit is 5e7",
                2.0e8, 1.0, 5e-9
            ),
        ),
        (
            VbiError::BufferLength { elevation: 3, rate: 4, expected: 6 },
            format!("road: wheel-input buffers have {} and {} values, expected {}", 3, 4, 6),
        ),
        (
            VbiError::ScheduleLength { times: 3, positions: 2, speeds: 3 },
            format!("road: schedule has {} times but {} positions and {} speeds", 3, 2, 3),
        ),
        (VbiError::NonFinitePosition { point: 7 }, format!("road: front-axle position at point {} is not finite", 7)),
        (
            VbiError::ReferenceCount { references: 0, probes: 1 },
            format!("road: {} static references for {} probes", 0, 1),
        ),
        (
            VbiError::TooManyModes { requested: 40, free: 30 },
            format!("bridge: {} modes requested but the FE model has only {} free DOFs", 40, 30),
        ),
    ];
    for (error, expected) in cases {
        assert_eq!(error.to_string(), expected, "{error:?}");
    }
}

#[test]
fn run_length_errors_carry_their_values() {
    let parked = Motion { start: 0.0, initial_speed: 0.0, law: SpeedLaw::Constant };
    let error = run_duration(&parked, 32.0, 4.2, &RunLength::default(), 2.0).unwrap_err();
    assert_eq!(
        error,
        VbiError::RunNeverEnds {
            reason: "the vehicle never moves (initial speed 0 and no positive acceleration)",
            deck_length: 32.0,
            exit_position: 36.2
        }
    );
    assert_eq!(
        error.to_string(),
        format!(
            "motion: the run never ends: {}; the last axle must pass x = {} m (front axle at {} m). Set a `duration`",
            "the vehicle never moves (initial speed 0 and no positive acceleration)", 32.0, 36.2
        )
    );
    let past = Motion { start: 100.0, initial_speed: 10.0, law: SpeedLaw::Constant };
    let error = run_duration(&past, 32.0, 4.2, &RunLength::default(), 2.0).unwrap_err();
    assert_eq!(error, VbiError::ZeroLengthRun { deck_length: 32.0 });
    assert_eq!(
        error.to_string(),
        format!(
            "motion: the run has zero length: the last axle is already past the deck end (x = {} m) at t = 0 and \
             free_vibration is 0",
            32.0
        )
    );
    assert_eq!(step_count(1.0, 0.25), Ok(4));
    assert!(matches!(step_count(0.0, 0.005), Err(VbiError::RunShorterThanStep { .. })));
    assert!(matches!(step_count(1.0, 1e-9), Err(VbiError::TooManySteps { .. })));
}

/// The model builder refuses what no plan can run, with typed errors.
#[test]
fn model_builder_checks_its_inputs() {
    use crate::common;
    use vbi::builder::ModelBuilder;

    let bridge = common::example1_bridge(None, 3, 20);
    let car = common::vehicle("quarter-car", &[]);
    let start = || ModelBuilder::new(bridge.clone()).vehicle(car.clone()).motion(Motion::constant(0.0, 20.0));
    assert!(start().probes(vec![0.0, 15.0, 30.0]).build().is_ok());
    assert_eq!(
        start().time_step(0.0).build().unwrap_err(),
        VbiError::invalid(Subsystem::Motion, "time step (s)", "finite and > 0", 0.0)
    );
    assert_eq!(
        start().probes(vec![15.0, -1.0]).build().unwrap_err(),
        VbiError::ProbeOffDeck { probe: 2, position: -1.0, length: 30.0 }
    );
    assert!(matches!(start().motion(Motion::constant(0.0, 0.0)).build(), Err(VbiError::RunNeverEnds { .. })));
    assert!(matches!(start().time_step(1e-9).build(), Err(VbiError::TooManySteps { .. })));
    let no_vehicle = ModelBuilder::new(bridge.clone()).motion(Motion::constant(0.0, 20.0)).build();
    assert_eq!(no_vehicle.unwrap_err().subsystem(), Some(Subsystem::Vehicle));
}

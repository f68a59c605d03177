//! `RandomRoad::input_std`: the exact σ(t) of the time-domain wheel inputs against
//! closed forms.
//!
//! References:
//! - the front wheel of the shaped spectrum is an Ornstein–Uhlenbeck process in the
//!   distance travelled, dV/ds = −4π n_c V + b² (model notes §6), so from a zero state
//!   V(s) = V∞ (1 − e^{−4π n_c s}), and V∞ = ∫G(n) dn = the spectrum's RMS²;
//! - the first-order Padé delay (paper Eq. 24) is all-pass, so a trailing wheel started
//!   in the joint stationary law keeps the front wheel's variance.

use vbi::motion::{Motion, SpeedLaw};
use vbi::road::WheelSchedule;
use vbi::road::inputs::{InitialState, InputModel, RandomRoad};
use vbi::road::spectrum::{RoadSpectrum, SpectrumShape};

fn schedule(motion: Motion) -> WheelSchedule {
    WheelSchedule::from_motion(&motion, vec![0.0, 4.2], 0.005, 2000)
}

/// From a zero state at 10 m/s: the front σ(t) follows V∞(1 − e^{−4π n_c v t}) to
/// 1e-9 relative (exact discretization, round-off only).
#[test]
fn zero_start_front_wheel_follows_the_closed_form() {
    let spectrum = RoadSpectrum::iso(256e-6);
    let SpectrumShape::Shaped { cutoff } = spectrum.shape else { panic!("the default shape is shaped") };
    let mut road = RandomRoad::new(spectrum, InputModel::Nonstationary, 1);
    road.initial = InitialState::Zero;
    let sch = schedule(Motion { start: 0.0, initial_speed: 10.0, law: SpeedLaw::Constant });
    let sigma = road.input_std(&sch).unwrap();
    let v_inf = spectrum.rms().powi(2);
    let mut worst = 0.0f64;
    for (n, &s) in sigma[0].iter().enumerate().skip(1) {
        let distance = sch.front_position[n] - sch.front_position[0];
        let expected = (v_inf * (1.0 - (-4.0 * std::f64::consts::PI * cutoff * distance).exp())).sqrt();
        worst = worst.max((s - expected).abs() / expected);
    }
    assert!(sigma[0][0] == 0.0);
    assert!(worst < 1e-9, "worst relative error {worst:.3e}");
}

/// From the stationary law, braking from 20 m/s: the front and the Padé rear wheel
/// keep σ = RMS of the spectrum at every step, to 1e-9 relative.
#[test]
fn stationary_start_stays_stationary_for_both_wheels() {
    let spectrum = RoadSpectrum::iso(64e-6);
    let road = RandomRoad::new(spectrum, InputModel::Nonstationary, 1);
    assert_eq!(road.initial, InitialState::Stationary);
    let sch = schedule(Motion {
        start: 0.0,
        initial_speed: 20.0,
        law: SpeedLaw::Uniform { acceleration: -4.0, max_speed: None },
    });
    let sigma = road.input_std(&sch).unwrap();
    let rms = spectrum.rms();
    for (wheel, s) in sigma.iter().enumerate() {
        let worst = s.iter().map(|v| (v - rms).abs() / rms).fold(0.0, f64::max);
        assert!(worst < 1e-9, "wheel {wheel}: worst relative deviation {worst:.3e}");
    }
}

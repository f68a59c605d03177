//! The RMS roughness realized by the time-domain inputs (issue 15). With `spectrum =
//! "iso"` and `input = "nonstationary"` or `"stationary"`, the inputs follow the shaped
//! spectrum with n_c = n_min, not the ISO power law: `RandomRoad::realized_spectrum`
//! says so, and its RMS is the exact stationary σ of the wheel inputs.
//!
//! Regression: `vbi check`, `run` and summary.json printed the ISO spectrum's 3.806 mm
//! for class A where the inputs realized 4.78 mm.

use crate::common::*;
use vbi::road::WheelSchedule;
use vbi::road::inputs::{InputModel, RandomRoad};
use vbi::road::spectrum::{Convention, RoadSpectrum, SpectrumShape};

/// Class A, ISO convention, the default power law (n_min = 0.011 cycles/m): its RMS
/// is 3.806 mm; the shaped spectrum with n_c = 0.011 has σ = √(π·n0²·Gd/(2·n_c)) =
/// 4.780 mm (model notes §6). The exact σ(t) of the stationary input (its state-space
/// discretization from the stationary law, `RandomRoad::input_std`) equals the realized
/// RMS to 1e-9 relative (it is the same variance, propagated exactly).
#[test]
fn time_domain_inputs_realize_the_shaped_spectrum() {
    let iso = RoadSpectrum::new(16e-6, Convention::Iso, SpectrumShape::default_power_law());
    let shaped = (std::f64::consts::PI * 0.01 * 16e-6 / (2.0 * 0.011)).sqrt();
    assert!((iso.rms() * 1e3 - 3.806).abs() < 5e-4, "ISO class A RMS {}", iso.rms());
    for model in [InputModel::Nonstationary, InputModel::Stationary] {
        let road = RandomRoad::new(iso, model, 1);
        let realized = road.realized_spectrum().rms();
        assert!((realized - shaped).abs() < 1e-12 * shaped, "{model:?}: {realized} vs {shaped}");
        let schedule = WheelSchedule::from_motion(&constant(10.0), vec![0.0], 0.005, 200);
        let sigma = road.input_std(&schedule).unwrap();
        for s in &sigma[0] {
            assert!((s - realized).abs() < 1e-9 * realized, "{model:?}: σ(t) = {s} vs {realized}");
        }
    }
    // The spatial model realizes the power law itself.
    let spatial = RandomRoad::new(iso, InputModel::Spatial, 1);
    assert_eq!(spatial.realized_spectrum().rms(), iso.rms());
}

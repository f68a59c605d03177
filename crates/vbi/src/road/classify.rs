//! A measured profile summarized: its grid, RMS and the ISO 8608 class estimated from
//! its PSD.
//!
//! ISO 8608 (2016, §5 and Table 3) classifies a road by Gd(n0), the one-sided
//! displacement PSD at n0 = 0.1 cycles/m of the fitted line Gd(n) = Gd(n0)·(n/n0)^−w
//! with waviness w = 2. The class limits are the geometric midpoints between the class
//! centres 16e-6·4^k m³: A below 32e-6 m³, B 32–128e-6, C 128–512e-6, D 512–2048e-6, …,
//! H from 131 072e-6 m³ on.
//!
//! The estimate: Welch's PSD of the profile (Hann, 50 % overlap, segments of the largest
//! power of two that gives at least 8 of them), averaged in octave bands whose centres
//! lie inside both ISO's range 0.011–2.83 cycles/m and what the profile resolves (from
//! two cycles per segment to a quarter of the sampling rate), and Gd(n0) the geometric
//! mean over those bands of G(n_c)·(n_c/n0)². A profile that is not on a uniform grid is
//! first interpolated linearly onto one at its median spacing.

use super::profile::MeasuredProfile;
use super::spectral::welch_psd;
use super::spectrum::RoadClass;
use crate::error::VbiError;

/// ISO 8608's reference spatial frequency, cycles/m.
const N0: f64 = 0.1;
/// ISO 8608's range of spatial frequencies, cycles/m.
const ISO_BAND: (f64, f64) = (0.011, 2.83);

/// What [`analyze_profile`] finds.
#[derive(Debug, Clone, PartialEq)]
pub struct ProfileAnalysis {
    /// Points of the profile.
    pub points: usize,
    /// Its length, m.
    pub length: f64,
    /// Grid spacing used, m (the median spacing).
    pub dx: f64,
    /// Whether the input was on a uniform grid (to 1e-6 of the spacing); if not, it was
    /// interpolated onto one.
    pub uniform: bool,
    /// RMS of the elevation about its mean, m.
    pub rms: f64,
    /// The fitted Gd(n0), m³ (ISO convention, waviness 2).
    pub coefficient: f64,
    /// The ISO 8608 class of that Gd(n0).
    pub class: RoadClass,
    /// The spatial frequencies fitted, cycles/m (lowest and highest octave-band centre).
    pub band: (f64, f64),
    /// Octave bands averaged.
    pub bands: usize,
    /// Welch segments averaged.
    pub segments: usize,
}

/// The ISO 8608 class of a roughness coefficient Gd(n0) (m³), by the limits of ISO 8608
/// Table 3.
pub fn iso_class_of(coefficient: f64) -> RoadClass {
    let mut class = RoadClass::A;
    for c in RoadClass::ALL {
        // The lower limit of class c is half its centre value.
        if coefficient >= 0.5 * c.coefficient() {
            class = c;
        }
    }
    class
}

/// Summarize a measured profile (module docs). Errors: fewer than 256 points, or no
/// octave band of ISO's range that the profile resolves.
pub fn analyze_profile(profile: &MeasuredProfile) -> Result<ProfileAnalysis, VbiError> {
    let n = profile.x.len();
    if n < 256 {
        return Err(VbiError::Road(format!(
            "a profile of {n} points is too short to estimate its PSD (at least 256 are needed)"
        )));
    }
    let mut steps: Vec<f64> = profile.x.windows(2).map(|w| w[1] - w[0]).collect();
    steps.sort_by(f64::total_cmp);
    let dx = steps[steps.len() / 2];
    let uniform = steps.iter().all(|s| (s - dx).abs() <= 1e-6 * dx);
    let (x0, x1) = (profile.x[0], profile.x[n - 1]);
    let elevation: Vec<f64> = if uniform {
        profile.elevation.clone()
    } else {
        let m = ((x1 - x0) / dx).floor() as usize + 1;
        let mut j = 0;
        (0..m)
            .map(|i| {
                let x = x0 + i as f64 * dx;
                while j + 2 < n && profile.x[j + 1] < x {
                    j += 1;
                }
                let t = ((x - profile.x[j]) / (profile.x[j + 1] - profile.x[j])).clamp(0.0, 1.0);
                profile.elevation[j] + t * (profile.elevation[j + 1] - profile.elevation[j])
            })
            .collect()
    };
    let mean = elevation.iter().sum::<f64>() / elevation.len() as f64;
    let rms = (elevation.iter().map(|e| (e - mean) * (e - mean)).sum::<f64>() / elevation.len() as f64).sqrt();
    // The largest power of two giving at least 8 half-overlapping segments.
    let mut segment = 4usize;
    while 2 * segment <= elevation.len() * 2 / 9 {
        segment *= 2;
    }
    let psd = welch_psd(&elevation, dx, segment)?;
    let lowest = (2.0 / (segment as f64 * dx)).max(ISO_BAND.0);
    let highest = (0.25 / dx).min(ISO_BAND.1);
    // Octave bands centred on n0·2^k.
    let mut logs = Vec::new();
    let mut band = (f64::NAN, f64::NAN);
    for k in -4..=5 {
        let centre = N0 * 2f64.powi(k);
        if centre < lowest || centre > highest {
            continue;
        }
        let (lo, hi) = (centre / 2f64.sqrt(), centre * 2f64.sqrt());
        let values: Vec<f64> = psd
            .frequency
            .iter()
            .zip(&psd.density)
            .filter(|(f, _)| **f >= lo && **f < hi)
            .map(|(f, d)| d * (f / N0).powi(2))
            .collect();
        if values.is_empty() {
            continue;
        }
        let g = values.iter().sum::<f64>() / values.len() as f64;
        if g > 0.0 {
            logs.push(g.ln());
            band = (if band.0.is_nan() { centre } else { band.0 }, centre);
        }
    }
    if logs.is_empty() {
        return Err(VbiError::Road(format!(
            "the profile (length {:.1} m, spacing {dx} m) resolves no octave band of ISO 8608's 0.011–2.83 cycles/m",
            x1 - x0
        )));
    }
    let coefficient = (logs.iter().sum::<f64>() / logs.len() as f64).exp();
    Ok(ProfileAnalysis {
        points: n,
        length: x1 - x0,
        dx,
        uniform,
        rms,
        coefficient,
        class: iso_class_of(coefficient),
        band,
        bands: logs.len(),
        segments: psd.segments,
    })
}

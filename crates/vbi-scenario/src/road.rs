//! Validated road settings of a scenario (the `[road]` table).
//!
//! These mirror the numerics' `vbi::road::spectrum` and `vbi::road::inputs` types
//! (being written concurrently); `RandomRoadSettings::to_numerics` will convert them
//! once those land (see the `INTEGRATION:` note below).

use std::ops::Range;
use std::path::{Path, PathBuf};

/// Low cut-off of the shaped spectrum, cycles/m (default 0.011; model notes §6).
pub const DEFAULT_CUTOFF: f64 = 0.011;
/// Lower spatial frequency of the ISO power law, cycles/m (default 0.011).
pub const DEFAULT_N_MIN: f64 = 0.011;
/// Upper spatial frequency of the ISO power law, cycles/m (default 2.83).
pub const DEFAULT_N_MAX: f64 = 2.83;
/// Waviness exponent w of the ISO power law Gd(n0)·(n/n0)^−w (default 2).
pub const DEFAULT_WAVINESS: f64 = 2.0;
/// Grid step of the spatial road profile, m (default 0.05).
pub const DEFAULT_GRID_STEP: f64 = 0.05;
/// Default seed of the random road.
pub const DEFAULT_SEED: u64 = 1;
/// Default k of the characteristic value mean + k·σ (1.645: the 95 % fractile of a
/// normal law).
pub const DEFAULT_CHARACTERISTIC_K: f64 = 1.645;

/// Road class names accepted by `road.class`, with Gd(n0) in m³ (n0 = 0.1 cycles/m).
///
/// ISO 8608 classes A–H have Gd(n0) = 16e-6·4^k (the geometric mean of each class);
/// the paper's "good", "average", "poor" and "very poor" (its Table 1) are A, B, C and D
/// (model notes §6). Matching is case-insensitive.
pub const ROAD_CLASSES: [(&str, f64); 12] = [
    ("A", 16e-6),
    ("B", 64e-6),
    ("C", 256e-6),
    ("D", 1024e-6),
    ("E", 4096e-6),
    ("F", 16384e-6),
    ("G", 65536e-6),
    ("H", 262144e-6),
    ("good", 16e-6),
    ("average", 64e-6),
    ("poor", 256e-6),
    ("very-poor", 1024e-6),
];

/// Gd(n0) of a class name, m³; `None` if unknown. Case-insensitive; "very poor" and
/// "very_poor" are accepted for "very-poor" (as in `vbi::road::spectrum`).
pub fn class_coefficient(name: &str) -> Option<f64> {
    class_entry(name).map(|(_, c)| c)
}

/// The canonical class name and its Gd(n0).
pub(crate) fn class_entry(name: &str) -> Option<(&'static str, f64)> {
    let normalized = name.trim().replace([' ', '_'], "-");
    ROAD_CLASSES.iter().find(|(n, _)| n.eq_ignore_ascii_case(&normalized)).copied()
}

/// Which constants scale the PSD (model notes §6).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ConventionSetting {
    /// ISO 8608: n0 = 0.1 cycles/m (default).
    Iso,
    /// The paper's Eqs. 15 and 20: n0 = 1/(2π), b = n0·√Gd (≈ 0.36× the ISO RMS).
    Paper,
}

/// Shape of the displacement PSD.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SpectrumShapeSetting {
    /// G(n) = Gd(n0)·n0²/(n² + n_c²) (`spectrum = "shaped"`, the default; paper Eq. 12).
    Shaped {
        /// Low cut-off n_c, cycles/m (default 0.011).
        cutoff: f64,
    },
    /// G(n) = Gd(n0)·(n/n0)^−w on [n_min, n_max] (`spectrum = "iso"`).
    PowerLaw {
        /// Lower frequency, cycles/m (default 0.011).
        n_min: f64,
        /// Upper frequency, cycles/m (default 2.83).
        n_max: f64,
        /// Waviness w (default 2).
        waviness: f64,
    },
}

/// The road's PSD.
#[derive(Debug, Clone, PartialEq)]
pub struct RoadSpectrumSettings {
    /// The class name as written (normalized: `"C"`, `"poor"` …), if a class was given.
    pub class: Option<String>,
    /// Gd(n0), m³ (from the class or `road.coefficient`).
    pub coefficient: f64,
    /// Scaling convention (default ISO).
    pub convention: ConventionSetting,
    /// Shape (default shaped, n_c = 0.011 cycles/m).
    pub shape: SpectrumShapeSetting,
}

/// How the wheel inputs are generated from the PSD (model notes §6).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum InputModelSetting {
    /// One profile q(x) along the path, sampled under every wheel (default).
    Spatial,
    /// The paper's time-domain filter with the true speed v(t) and a Padé delay.
    Nonstationary,
    /// The same filter with v frozen at the initial speed (the paper's baseline).
    Stationary,
}

/// Initial state of the time-domain / spatial filters.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum InitialStateSetting {
    /// Drawn from the stationary law (default).
    Stationary,
    /// Zero, as in the paper's Fig. 2.
    Zero,
}

/// Trailing wheels of the time-domain inputs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TrailingSetting {
    /// The paper's first-order Padé delay, Eq. 24 (default).
    Pade,
    /// The exact delay: the road the front wheel saw at the same point.
    Exact,
}

/// How the statistics are obtained.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AnalysisMethod {
    /// Independent samples (default).
    MonteCarlo,
    /// Propagation of the covariance of the time-domain filters (needs input
    /// "nonstationary" or "stationary" and the shaped spectrum).
    Covariance,
}

/// A random road with its generation and analysis settings.
#[derive(Debug, Clone, PartialEq)]
pub struct RandomRoadSettings {
    /// The PSD.
    pub spectrum: RoadSpectrumSettings,
    /// Wheel-input model (default spatial).
    pub model: InputModelSetting,
    /// Initial state (default stationary).
    pub initial: InitialStateSetting,
    /// Seed of the random streams (default 1; same as [`crate::ScenarioSpec::seed`]).
    pub seed: u64,
    /// Grid step of the spatial profile, m (default 0.05, at most 0.05).
    pub grid_step: f64,
    /// Tyre contact length of the moving-average filter on the spatial profile, m
    /// (`None`, the default: no filter; spatial input only).
    pub patch_length: Option<f64>,
    /// Monte Carlo (default) or covariance propagation.
    pub analysis: AnalysisMethod,
    /// k of the characteristic value mean + k·σ (default 1.645).
    pub characteristic_k: f64,
    /// Order (1–3) of the Padé delay that stands for the trailing wheels' exact delay
    /// when `analysis = "covariance"` is used with `input = "spatial"` (default 1).
    pub pade_order: usize,
    /// How `nonstationary` and `stationary` give the trailing wheels' inputs (default
    /// Padé; the spatial model's trailing wheels are always exact).
    pub trailing: TrailingSetting,
}

/// The road of a scenario.
#[derive(Debug, Clone, PartialEq)]
pub enum RoadSettings {
    /// A perfectly smooth road (no `[road]` table, or `input = "smooth"`).
    Smooth,
    /// A random road.
    Random(RandomRoadSettings),
    /// A measured profile, a CSV file `x,elevation` (m, m). The file is not read by
    /// the parser: `path` is as written, relative to the scenario file (see
    /// [`RoadSettings::resolved_profile_path`]); `span` is the byte range of the
    /// `profile_file` value in [`crate::ScenarioSpec::source`], for diagnostics when
    /// the file cannot be read (see [`crate::ScenarioSpec::error_at`]).
    Measured {
        /// Path as written in the scenario.
        path: PathBuf,
        /// Byte range of the value in the scenario source.
        span: Range<usize>,
    },
}

impl RoadSettings {
    /// True for a random road (different samples differ).
    pub fn is_random(&self) -> bool {
        matches!(self, Self::Random(_))
    }

    /// The measured profile's path resolved against the directory of the scenario
    /// file `scenario_path`; `None` if the road is not measured. Absolute paths are
    /// kept as they are.
    pub fn resolved_profile_path(&self, scenario_path: &Path) -> Option<PathBuf> {
        match self {
            Self::Measured { path, .. } => Some(if path.is_absolute() {
                path.clone()
            } else {
                scenario_path.parent().unwrap_or_else(|| Path::new("")).join(path)
            }),
            _ => None,
        }
    }
}

impl RandomRoadSettings {
    /// The numerics' description of this random road.
    pub fn to_numerics(&self) -> vbi::road::inputs::RandomRoad {
        use vbi::road::{inputs, spectrum};
        let convention = match self.spectrum.convention {
            ConventionSetting::Iso => spectrum::Convention::Iso,
            ConventionSetting::Paper => spectrum::Convention::Paper,
        };
        let shape = match self.spectrum.shape {
            SpectrumShapeSetting::Shaped { cutoff } => spectrum::SpectrumShape::Shaped { cutoff },
            SpectrumShapeSetting::PowerLaw { n_min, n_max, waviness } => {
                spectrum::SpectrumShape::PowerLaw { n_min, n_max, waviness }
            }
        };
        inputs::RandomRoad {
            spectrum: spectrum::RoadSpectrum { coefficient: self.spectrum.coefficient, convention, shape },
            model: match self.model {
                InputModelSetting::Spatial => inputs::InputModel::Spatial,
                InputModelSetting::Nonstationary => inputs::InputModel::Nonstationary,
                InputModelSetting::Stationary => inputs::InputModel::Stationary,
            },
            initial: match self.initial {
                InitialStateSetting::Stationary => inputs::InitialState::Stationary,
                InitialStateSetting::Zero => inputs::InitialState::Zero,
            },
            seed: self.seed,
            grid_step: self.grid_step,
            patch_length: self.patch_length,
            trailing: match self.trailing {
                TrailingSetting::Pade => inputs::TrailingWheels::Pade,
                TrailingSetting::Exact => inputs::TrailingWheels::Exact,
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// ISO 8608 class means: Gd(n0) = 16e-6·4^k for k = 0 (A) … 7 (H), model notes §6;
    /// the paper's words are A–D (its Table 1: 16, 64, 256, 1024e-6). Exact in binary
    /// up to the last bit, so the tolerance is 1e-12 relative.
    #[test]
    fn class_coefficients_follow_iso_8608() {
        for (k, letter) in ["A", "B", "C", "D", "E", "F", "G", "H"].iter().enumerate() {
            let expected = 16e-6 * 4f64.powi(k as i32);
            let got = class_coefficient(letter).unwrap();
            assert!((got - expected).abs() <= 1e-12 * expected, "{letter}: {got} vs {expected}");
            assert_eq!(class_coefficient(&letter.to_lowercase()), Some(got));
        }
        for (word, letter) in [("good", "A"), ("average", "B"), ("poor", "C"), ("very-poor", "D")] {
            assert_eq!(class_coefficient(word), class_coefficient(letter));
        }
        assert_eq!(class_coefficient("I"), None);
        assert_eq!(class_coefficient("Very Poor"), class_coefficient("D"));
        assert_eq!(class_coefficient("very_poor"), class_coefficient("D"));
    }
}

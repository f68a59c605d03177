//! Validated road settings of a scenario (the `[road]` table).
//!
//! A random road is the numerics' own [`RandomRoad`] (spectrum, input model, initial
//! state, seed, grid, tyre patch, trailing wheels), with what is genuinely the
//! scenario's around it: the class name as written (for reports), the analysis method
//! and its settings. The words of the file (`"average"`, `"nonstationary"`, `"pade"` …)
//! are parsed here, in `validate::road`, into the numerics' types.

use std::ops::Range;
use std::path::{Path, PathBuf};

pub use vbi::analysis::MaximumMethod;
pub use vbi::road::inputs::{DEFAULT_GRID_STEP, InitialState, InputModel, RandomRoad, TrailingWheels};
pub use vbi::road::spectrum::{
    Convention, DEFAULT_CUTOFF, DEFAULT_N_MAX, DEFAULT_N_MIN, DEFAULT_WAVINESS, RoadClass, RoadSpectrum, SpectrumShape,
};

/// Default seed of the random road.
pub const DEFAULT_SEED: u64 = 1;
/// Default k of the characteristic value mean + k·σ (1.645: the 95 % fractile of a
/// normal law).
pub const DEFAULT_CHARACTERISTIC_K: f64 = 1.645;

/// Road class names accepted by `road.class`, with their ISO 8608 class (Gd(n0) =
/// 16e-6·4^k m³ for class k, n0 = 0.1 cycles/m, [`RoadClass::coefficient`]).
///
/// The paper's "good", "average", "poor" and "very poor" (its Table 1) are A, B, C and D
/// (model notes §6). Matching is case-insensitive.
pub const ROAD_CLASSES: [(&str, RoadClass); 12] = [
    ("A", RoadClass::A),
    ("B", RoadClass::B),
    ("C", RoadClass::C),
    ("D", RoadClass::D),
    ("E", RoadClass::E),
    ("F", RoadClass::F),
    ("G", RoadClass::G),
    ("H", RoadClass::H),
    ("good", RoadClass::A),
    ("average", RoadClass::B),
    ("poor", RoadClass::C),
    ("very-poor", RoadClass::D),
];

/// Gd(n0) of a class name, m³; `None` if unknown. Case-insensitive; "very poor" and
/// "very_poor" are accepted for "very-poor".
pub fn class_coefficient(name: &str) -> Option<f64> {
    class_entry(name).map(|(_, c)| c.coefficient())
}

/// The canonical class name and its class.
pub(crate) fn class_entry(name: &str) -> Option<(&'static str, RoadClass)> {
    let normalized = name.trim().replace([' ', '_'], "-");
    ROAD_CLASSES.iter().find(|(n, _)| n.eq_ignore_ascii_case(&normalized)).copied()
}

/// How the scenario named the road's PSD, for reports (the PSD itself is
/// [`RandomRoadSettings::road`]`.spectrum`).
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct SpectrumLabel {
    /// The class name as written (normalized: `"C"`, `"poor"` …), if a class was given
    /// (`None` for `road.coefficient`).
    pub class: Option<String>,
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
#[derive(Debug, Clone)]
pub struct RandomRoadSettings {
    /// The numerics' road: the PSD (Gd(n0) from the class or `road.coefficient`,
    /// convention default ISO, shape default shaped with n_c = 0.011 cycles/m), the
    /// wheel-input model (default spatial), the initial state (default stationary), the
    /// seed (default 1; same as [`crate::ScenarioSpec::seed`]), the grid step (m,
    /// default 0.05, at most 0.05), the tyre patch length (m, default none; spatial
    /// input only) and the trailing wheels of the time-domain inputs (default Padé; the
    /// spatial model's are always exact).
    pub road: RandomRoad,
    /// The class name as written, for reports.
    pub spectrum: SpectrumLabel,
    /// Monte Carlo (default) or covariance propagation.
    pub analysis: AnalysisMethod,
    /// k of the characteristic value mean + k·σ (default 1.645).
    pub characteristic_k: f64,
    /// Order (1–3) of the Padé delay that stands for the trailing wheels' exact delay
    /// when `analysis = "covariance"` is used with `input = "spatial"` (default 1).
    pub pade_order: usize,
    /// How a covariance run turns Rice's up-crossing rate into the distribution of the
    /// maximum (`road.maximum_method`: "rice-markov", the default, or "rice-poisson").
    pub maximum_method: MaximumMethod,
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

/// Field by field (the numerics' `RandomRoad` has no `PartialEq`).
impl PartialEq for RandomRoadSettings {
    fn eq(&self, other: &Self) -> bool {
        let (a, b) = (&self.road, &other.road);
        a.spectrum == b.spectrum
            && a.model == b.model
            && a.initial == b.initial
            && a.seed == b.seed
            && a.grid_step == b.grid_step
            && a.patch_length == b.patch_length
            && a.trailing == b.trailing
            && self.spectrum == other.spectrum
            && self.analysis == other.analysis
            && self.characteristic_k == other.characteristic_k
            && self.pade_order == other.pade_order
            && self.maximum_method == other.maximum_method
    }
}

impl RandomRoadSettings {
    /// The numerics' description of this random road (a copy of
    /// [`RandomRoadSettings::road`]).
    pub fn to_numerics(&self) -> RandomRoad {
        self.road.clone()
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
            assert_eq!(got, RoadClass::ALL[k].coefficient());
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

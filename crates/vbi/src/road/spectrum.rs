//! Road roughness spectra: ISO 8608 classes, the paper's names and convention
//! (model notes §6).
//!
//! A [`RoadSpectrum`] is a one-sided displacement PSD `G(n)` in spatial frequency `n`
//! (cycles/m), in m³ (= m²/(cycle/m)). Two shapes:
//!
//! - [`SpectrumShape::Shaped`] (the paper's Eq. 12, the default):
//!   `G(n) = Gd(n0)·n0² / (n² + n_c²)`, the PSD of the spatial filtered white noise
//!   `dq/dx = −Ω_c·q + b·w(x)`, `Ω_c = 2π·n_c`, `E[w(x)w(x′)] = δ(x − x′)`.
//!   Variance `σ² = b²/(2Ω_c)`.
//! - [`SpectrumShape::PowerLaw`] (ISO 8608 as printed): `G(n) = Gd(n0)·(n/n0)^−w`
//!   on `[n_min, n_max]`, zero outside.
//!
//! ## Conventions
//! - [`Convention::Iso`] (default): `n0 = 0.1` cycles/m and the gain that reproduces the
//!   ISO PSD, `b = π·n0·√(2·Gd)`.
//! - [`Convention::Paper`]: the paper's Eqs. 15 and 20 use `n0 = 1/(2π)` and
//!   `b = n0·√Gd`. We keep the same shape and take the paper's gain at face value; the
//!   PSD it generates is `b²/(2π²)/(n² + n_c²)` (the one-sided PSD in cycles/m of the
//!   filter output), i.e. the ISO PSD times
//!   `κ = b_paper² / b_iso² = (Gd/(4π²)) / (2π²·0.01·Gd) = 1/(0.08·π⁴) = 12.5/π⁴ ≈ 0.12833`
//!   for every n, hence the same factor on the variance (≈ 0.358× the RMS).
//!   For the power-law shape the paper convention scales the ISO PSD by the same κ.
//!
//! ## Derivation of the gain
//! For `dq/dx = −Ω_c q + b w`, the two-sided PSD in angular wavenumber Ω (rad/m) is
//! `S(Ω) = (b²/2π)/(Ω² + Ω_c²)`. The one-sided PSD in cycles/m is
//! `G(n) = 2·2π·S(2πn) = b²/(2π²)/(n² + n_c²)`. Equating with `Gd·n0²/(n² + n_c²)` gives
//! `b² = 2π²·n0²·Gd`, and `σ² = b²/(2Ω_c) = π·n0²·Gd/(2·n_c)`.

use std::f64::consts::PI;

use crate::error::VbiError;

/// ISO 8608 reference spatial frequency n0, cycles/m.
pub const ISO_REFERENCE_FREQUENCY: f64 = 0.1;
/// The paper's reference spatial frequency n0 = 1/(2π), cycles/m.
pub const PAPER_REFERENCE_FREQUENCY: f64 = 1.0 / (2.0 * PI);
/// Default low cut-off n_c of the shaped spectrum, cycles/m.
pub const DEFAULT_CUTOFF: f64 = 0.011;
/// Default lower band limit n_min of the power-law spectrum, cycles/m.
pub const DEFAULT_N_MIN: f64 = 0.011;
/// Default upper band limit n_max of the power-law spectrum, cycles/m.
pub const DEFAULT_N_MAX: f64 = 2.83;
/// Default waviness w of the power-law spectrum (dimensionless).
pub const DEFAULT_WAVINESS: f64 = 2.0;

/// An ISO 8608 roughness class, A (smoothest) to H.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum RoadClass {
    /// Gd(n0) = 16e-6 m³ (the paper's "good").
    A,
    /// Gd(n0) = 64e-6 m³ (the paper's "average").
    B,
    /// Gd(n0) = 256e-6 m³ (the paper's "poor").
    C,
    /// Gd(n0) = 1024e-6 m³ (the paper's "very poor").
    D,
    /// Gd(n0) = 4096e-6 m³.
    E,
    /// Gd(n0) = 16384e-6 m³.
    F,
    /// Gd(n0) = 65536e-6 m³.
    G,
    /// Gd(n0) = 262144e-6 m³.
    H,
}

impl RoadClass {
    /// The classes A–H in order.
    pub const ALL: [RoadClass; 8] = [Self::A, Self::B, Self::C, Self::D, Self::E, Self::F, Self::G, Self::H];

    /// Gd(n0) of the class, m³: the geometric mean `16e-6·4^k` of class k (A = 0 … H = 7).
    pub fn coefficient(self) -> f64 {
        16e-6 * 4f64.powi(self as i32)
    }

    /// The class letter.
    pub fn letter(self) -> char {
        (b'A' + self as u8) as char
    }
}

/// The ISO 8608 class letter whose geometric mean equals `coefficient` (to 1e-9
/// relative), if any.
pub fn class_letter(coefficient: f64) -> Option<char> {
    RoadClass::ALL.into_iter().find_map(|class| {
        let gd = class.coefficient();
        ((coefficient - gd).abs() <= 1e-9 * gd).then(|| class.letter())
    })
}

/// How the roughness coefficient is turned into a filter gain (model notes §6).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Convention {
    /// ISO 8608: n0 = 0.1 cycles/m, b = π·n0·√(2·Gd) (default).
    #[default]
    Iso,
    /// The paper's Eqs. 15 and 20: n0 = 1/(2π), b = n0·√Gd (≈ 0.128× the ISO variance).
    Paper,
}

impl Convention {
    /// The canonical name.
    pub fn name(self) -> &'static str {
        match self {
            Self::Iso => "iso",
            Self::Paper => "paper",
        }
    }
}

/// The shape of the PSD.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SpectrumShape {
    /// `Gd·n0²/(n² + n_c²)` (the paper's Eq. 12): exactly filtered white noise.
    Shaped {
        /// Low cut-off n_c, cycles/m (> 0; default [`DEFAULT_CUTOFF`] = 0.011).
        cutoff: f64,
    },
    /// `Gd·(n/n0)^−w` on `[n_min, n_max]`, zero outside (ISO 8608 as printed).
    PowerLaw {
        /// Lower band limit, cycles/m (> 0; default [`DEFAULT_N_MIN`] = 0.011).
        n_min: f64,
        /// Upper band limit, cycles/m (> n_min; default [`DEFAULT_N_MAX`] = 2.83).
        n_max: f64,
        /// Waviness w (> 0; default [`DEFAULT_WAVINESS`] = 2).
        waviness: f64,
    },
}

impl Default for SpectrumShape {
    fn default() -> Self {
        Self::Shaped { cutoff: DEFAULT_CUTOFF }
    }
}

impl SpectrumShape {
    /// The default power law: [0.011, 2.83] cycles/m, w = 2.
    pub fn default_power_law() -> Self {
        Self::PowerLaw { n_min: DEFAULT_N_MIN, n_max: DEFAULT_N_MAX, waviness: DEFAULT_WAVINESS }
    }

    /// The lowest frequency that matters, cycles/m: n_c (shaped) or n_min (power law).
    pub fn low_frequency(&self) -> f64 {
        match *self {
            Self::Shaped { cutoff } => cutoff,
            Self::PowerLaw { n_min, .. } => n_min,
        }
    }
}

/// A road roughness PSD: coefficient, convention and shape.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RoadSpectrum {
    /// Roughness coefficient Gd(n0), m³ (> 0), e.g. [`RoadClass::coefficient`].
    pub coefficient: f64,
    /// Convention (default [`Convention::Iso`]).
    pub convention: Convention,
    /// Shape (default [`SpectrumShape::Shaped`] with n_c = 0.011 cycles/m).
    pub shape: SpectrumShape,
}

fn positive_finite(value: f64, what: &str) -> Result<(), VbiError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(VbiError::Road(format!("{what} must be finite and > 0, got {value}")))
    }
}

impl RoadSpectrum {
    /// The default shaped ISO spectrum with roughness coefficient `coefficient` (m³).
    pub fn iso(coefficient: f64) -> Self {
        Self { coefficient, convention: Convention::Iso, shape: SpectrumShape::default() }
    }

    /// A spectrum with the given coefficient Gd(n0) (m³), convention and shape.
    pub fn new(coefficient: f64, convention: Convention, shape: SpectrumShape) -> Self {
        Self { coefficient, convention, shape }
    }

    /// The default shaped ISO spectrum of an ISO 8608 class.
    pub fn iso_class(class: RoadClass) -> Self {
        Self::iso(class.coefficient())
    }

    /// Check that every number is finite and positive, and n_min < n_max.
    pub fn validate(&self) -> Result<(), VbiError> {
        positive_finite(self.coefficient, "roughness coefficient Gd(n0)")?;
        match self.shape {
            SpectrumShape::Shaped { cutoff } => positive_finite(cutoff, "cut-off n_c")?,
            SpectrumShape::PowerLaw { n_min, n_max, waviness } => {
                positive_finite(n_min, "n_min")?;
                positive_finite(n_max, "n_max")?;
                positive_finite(waviness, "waviness")?;
                if n_max <= n_min {
                    return Err(VbiError::Road(format!(
                        "n_max ({n_max} cycles/m) must exceed n_min ({n_min} cycles/m)"
                    )));
                }
            }
        }
        Ok(())
    }

    /// Reference spatial frequency n0 of the convention, cycles/m: 0.1 (ISO) or 1/(2π)
    /// (paper).
    pub fn reference_frequency(&self) -> f64 {
        match self.convention {
            Convention::Iso => ISO_REFERENCE_FREQUENCY,
            Convention::Paper => PAPER_REFERENCE_FREQUENCY,
        }
    }

    /// The factor κ by which this convention scales the ISO PSD and variance:
    /// 1 (ISO) or `1/(8π⁴·0.1²) = 12.5/π⁴ ≈ 0.12833` (paper).
    pub fn convention_factor(&self) -> f64 {
        match self.convention {
            Convention::Iso => 1.0,
            Convention::Paper => {
                let n0 = ISO_REFERENCE_FREQUENCY;
                1.0 / (8.0 * PI.powi(4) * n0 * n0)
            }
        }
    }

    /// `G(n)·n²` in the tail, m: `b²/(2π²)` (ISO: `Gd·n0²`).
    fn tail_level(&self) -> f64 {
        let n0 = ISO_REFERENCE_FREQUENCY;
        self.convention_factor() * self.coefficient * n0 * n0
    }

    /// One-sided displacement PSD G(n) at spatial frequency `n` (cycles/m, ≥ 0), m³.
    pub fn psd(&self, n: f64) -> f64 {
        let n = n.abs();
        match self.shape {
            SpectrumShape::Shaped { cutoff } => self.tail_level() / (n * n + cutoff * cutoff),
            SpectrumShape::PowerLaw { n_min, n_max, waviness } => {
                if n < n_min || n > n_max {
                    0.0
                } else {
                    let n0 = ISO_REFERENCE_FREQUENCY;
                    self.convention_factor() * self.coefficient * (n / n0).powf(-waviness)
                }
            }
        }
    }

    /// `∫ G(n) dn` over `[lo, hi]` (cycles/m, 0 ≤ lo ≤ hi; `hi` may be infinite), m², in
    /// closed form.
    pub fn psd_integral(&self, lo: f64, hi: f64) -> f64 {
        let lo = lo.max(0.0);
        if hi.is_nan() || hi <= lo {
            return 0.0;
        }
        match self.shape {
            SpectrumShape::Shaped { cutoff } => {
                // ∫ K/(n² + n_c²) dn = (K/n_c)·atan(n/n_c); the difference of two atans
                // is taken as one atan for accuracy on narrow bins.
                let a = lo / cutoff;
                let angle = if hi.is_infinite() {
                    0.5 * PI - a.atan()
                } else {
                    let b = hi / cutoff;
                    ((b - a) / (1.0 + a * b)).atan()
                };
                self.tail_level() / cutoff * angle
            }
            SpectrumShape::PowerLaw { n_min, n_max, waviness } => {
                let lo = lo.max(n_min);
                let hi = hi.min(n_max);
                if hi.is_nan() || hi <= lo {
                    return 0.0;
                }
                let n0 = ISO_REFERENCE_FREQUENCY;
                let scale = self.convention_factor() * self.coefficient;
                // ∫ (n/n0)^−w dn = n0·∫ u^−w du, u = n/n0.
                let (ul, uh) = (lo / n0, hi / n0);
                let integral = if (waviness - 1.0).abs() < 1e-12 {
                    (uh / ul).ln()
                } else {
                    let e = 1.0 - waviness;
                    // (uh^e − ul^e)/e, written as ul^e·expm1(e·ln(uh/ul))/e.
                    ul.powf(e) * (e * (uh / ul).ln()).exp_m1() / e
                };
                scale * n0 * integral
            }
        }
    }

    /// Variance σ² = ∫₀^∞ G(n) dn, m². Shaped: `π·n0²·Gd/(2·n_c)` (ISO) = `b²/(2Ω_c)`.
    pub fn variance(&self) -> f64 {
        match self.shape {
            SpectrumShape::Shaped { cutoff } => self.tail_level() * PI / (2.0 * cutoff),
            SpectrumShape::PowerLaw { .. } => self.psd_integral(0.0, f64::INFINITY),
        }
    }

    /// RMS roughness σ, m.
    pub fn rms(&self) -> f64 {
        self.variance().sqrt()
    }

    /// Rate Ω_c = 2π·n_c of the spatial filter `dq/dx = −Ω_c·q + b·w`, 1/m.
    ///
    /// For the power-law shape (which no finite filter reproduces), the time-domain
    /// models and the filtered-white-noise profile use the shaped spectrum with
    /// n_c = n_min, i.e. Ω_c = 2π·n_min, and the same gain: its PSD has the same w = 2
    /// tail `Gd·n0²/n²`. See [`RoadSpectrum::filter_spectrum`].
    pub fn filter_rate(&self) -> f64 {
        2.0 * PI * self.shape.low_frequency()
    }

    /// Gain b of the spatial filter, m^½: `π·n0·√(2·Gd)` (ISO, n0 = 0.1) or `n0·√Gd`
    /// (paper, n0 = 1/(2π)). In both cases `b² = 2π²·G(n)·n²` in the tail.
    pub fn filter_gain(&self) -> f64 {
        match self.convention {
            Convention::Iso => PI * ISO_REFERENCE_FREQUENCY * (2.0 * self.coefficient).sqrt(),
            Convention::Paper => PAPER_REFERENCE_FREQUENCY * self.coefficient.sqrt(),
        }
    }

    /// Stationary variance of the spatial filter, `b²/(2Ω_c)`, m² (equal to
    /// [`RoadSpectrum::variance`] for the shaped spectrum).
    pub fn filter_variance(&self) -> f64 {
        let b = self.filter_gain();
        b * b / (2.0 * self.filter_rate())
    }

    /// The shaped spectrum that the filter (and the time-domain models) realize: `self`
    /// for a shaped spectrum; for a power law, the shaped spectrum with n_c = n_min.
    pub fn filter_spectrum(&self) -> RoadSpectrum {
        RoadSpectrum { shape: SpectrumShape::Shaped { cutoff: self.shape.low_frequency() }, ..*self }
    }

    /// The same coefficient and shape under another convention.
    pub fn with_convention(&self, c: Convention) -> RoadSpectrum {
        RoadSpectrum { convention: c, ..*self }
    }

    /// One line for reports, with the RMS under both conventions, e.g.
    /// `Gd(n0) = 6.4e-5 m³ (ISO class B), shaped n_c = 0.011 cycles/m, iso convention:
    /// RMS 9.56 mm (iso) / 3.42 mm (paper)`.
    pub fn summary(&self) -> String {
        let class = class_letter(self.coefficient).map(|c| format!(" (ISO class {c})")).unwrap_or_default();
        let shape = match self.shape {
            SpectrumShape::Shaped { cutoff } => format!("shaped n_c = {cutoff} cycles/m"),
            SpectrumShape::PowerLaw { n_min, n_max, waviness } => {
                format!("power law w = {waviness} on [{n_min}, {n_max}] cycles/m")
            }
        };
        let iso = self.with_convention(Convention::Iso).rms();
        let paper = self.with_convention(Convention::Paper).rms();
        format!(
            "Gd(n0) = {:e} m³{class}, {shape}, {} convention: RMS {:.3} mm (iso) / {:.3} mm (paper)",
            self.coefficient,
            self.convention.name(),
            iso * 1e3,
            paper * 1e3
        )
    }
}

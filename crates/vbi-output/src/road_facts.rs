//! What the outputs say about the road: its description, RMS and seed.

use vbi::road::inputs::{InputModel, RandomRoad};
use vbi::road::spectrum::{Convention, SpectrumShape};

/// Facts about the road used, for reports.
#[derive(Debug, Clone)]
pub struct RoadFacts {
    /// One-line description.
    pub description: String,
    /// Input model name ("smooth", "spatial", ...).
    pub input: String,
    /// RMS roughness of the spectrum used, m (None for deterministic roads).
    pub rms: Option<f64>,
    /// RMS of the same class under the other convention, m.
    pub rms_other_convention: Option<(String, f64)>,
    /// Seed.
    pub seed: Option<u64>,
    /// Trailing-wheel model of the time-domain inputs ("pade" or "exact"; None for the
    /// other roads).
    pub trailing: Option<String>,
    /// RMS roughness of the spectrum the wheel inputs realize, m: with the ISO power law
    /// and a time-domain input (`nonstationary`, `stationary`), the shaped spectrum with
    /// n_c = n_min; otherwise equal to `rms` (None for deterministic roads).
    pub rms_realized: Option<f64>,
    /// What `rms_realized` is the RMS of, e.g. "the shaped spectrum with n_c = n_min =
    /// 0.011 cycles/m (what the time-domain inputs realize)".
    pub realized_spectrum: Option<String>,
}

impl RoadFacts {
    /// The facts of a validated scenario's road (what `vbi run` reports for it).
    pub fn of_spec(spec: &vbi_scenario::ScenarioSpec) -> Self {
        use vbi_scenario::RoadSettings;
        match &spec.road {
            RoadSettings::Smooth => RoadFacts::smooth(),
            RoadSettings::Random(settings) => {
                RoadFacts::random(&settings.to_numerics(), settings.spectrum.class.as_deref())
            }
            RoadSettings::Measured { .. } => {
                RoadFacts::measured(format!("measured profile {}", spec.profile_path().unwrap_or_default().display()))
            }
        }
    }

    /// A perfectly smooth road.
    pub fn smooth() -> Self {
        Self::deterministic("smooth road".into(), "smooth")
    }

    /// A measured profile, described by `label` (e.g. "measured profile PATH").
    pub fn measured(label: String) -> Self {
        Self::deterministic(label, "measured")
    }

    fn deterministic(description: String, input: &str) -> Self {
        Self {
            description,
            input: input.into(),
            rms: None,
            rms_other_convention: None,
            seed: None,
            trailing: None,
            rms_realized: None,
            realized_spectrum: None,
        }
    }

    /// A random road; `class` is the class as the scenario names it ("C", "poor"),
    /// `None` when the roughness coefficient was given instead.
    pub fn random(road: &RandomRoad, class: Option<&str>) -> Self {
        let sp = road.spectrum;
        let other = match sp.convention {
            Convention::Iso => Convention::Paper,
            Convention::Paper => Convention::Iso,
        };
        let class = class.map(str::to_string).unwrap_or_else(|| format!("Gd(n0) = {:.3e} m³", sp.coefficient));
        let time_domain = matches!(road.model, InputModel::Nonstationary | InputModel::Stationary);
        let description =
            format!(
                "random road, class {class}, {} convention, {} spectrum, input `{}`, initial `{}`",
                sp.convention.name(),
                match sp.shape {
                    SpectrumShape::Shaped { cutoff } => format!("shaped (n_c = {cutoff} cycles/m)"),
                    SpectrumShape::PowerLaw { n_min, n_max, waviness } =>
                        format!("ISO power law (w = {waviness}, {n_min}–{n_max} cycles/m)"),
                },
                road.model.name(),
                road.initial.name(),
            ) + &if time_domain { format!(", trailing wheels `{}`", road.trailing.name()) } else { String::new() };
        Self {
            description,
            input: road.model.name().to_string(),
            rms: Some(sp.rms()),
            rms_other_convention: Some((other.name().to_string(), sp.with_convention(other).rms())),
            seed: Some(road.seed),
            trailing: time_domain.then(|| road.trailing.name().to_string()),
            rms_realized: Some(road.realized_spectrum().rms()),
            realized_spectrum: Some(match (sp.shape, time_domain) {
                (SpectrumShape::PowerLaw { n_min, .. }, true) => format!(
                    "the shaped spectrum with n_c = n_min = {n_min} cycles/m (what the time-domain inputs realize)"
                ),
                _ => "the spectrum named (the inputs realize it)".to_string(),
            }),
        }
    }
}

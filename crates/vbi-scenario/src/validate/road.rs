//! `[road]`: spectrum, wheel-input model, seed, samples and analysis.

use std::path::PathBuf;

use super::{Lower, Quantity, Res, Warnings, q};
use crate::document::Ctx;
use crate::error::{ErrorKind, fmt_number, quoted_list, suggest};
use crate::raw::{RawRoad, S};
use crate::road::{
    AnalysisMethod, Convention, DEFAULT_CHARACTERISTIC_K, DEFAULT_CUTOFF, DEFAULT_GRID_STEP, DEFAULT_N_MAX,
    DEFAULT_N_MIN, DEFAULT_SEED, DEFAULT_WAVINESS, InitialState, InputModel, MaximumMethod, ROAD_CLASSES, RandomRoad,
    RandomRoadSettings, RoadSettings, RoadSpectrum, SpectrumLabel, SpectrumShape, TrailingWheels,
};

const COEFFICIENT: Quantity = q("roughness coefficient Gd(n0)", "m³", Lower::Positive, 1.0);
const CUTOFF: Quantity = q("cut-off frequency", "cycles/m", Lower::AtLeast(1e-4), 10.0).because_low(
    "wavelengths beyond 10 km are not road roughness, and the shaped spectrum's variance grows as 1/n_c: \
     below about 1e-15 cycles/m its road filter no longer decays",
);
const FREQUENCY: Quantity = q("spatial frequency", "cycles/m", Lower::Positive, 100.0);
const N_MIN: Quantity = q("lowest spatial frequency", "cycles/m", Lower::AtLeast(1e-4), 100.0).because_low(
    "wavelengths beyond 10 km are not road roughness, and the ISO power law's variance grows as 1/n_min: \
     below about 1e-5 cycles/m the sampled profile overflows",
);
const WAVINESS: Quantity = q("waviness", "", Lower::Positive, 10.0);
const PATCH: Quantity =
    q("tyre contact length", "m", Lower::Positive, 5.0).because("a tyre contact patch is a few tenths of a metre long");
const GRID: Quantity = q("grid step", "m", Lower::Positive, DEFAULT_GRID_STEP).because(
    "a coarser grid loses the short road waves that excite the axles; the road model needs dx ≤ 0.05 m \
     (model notes §6)",
);
const K: Quantity = q("characteristic factor k", "", Lower::NonNegative, 10.0);

/// Most Monte Carlo samples.
const MAX_SAMPLES: i64 = 100_000_000;

pub(crate) struct RoadOut {
    pub road: RoadSettings,
    pub samples: usize,
    pub seed: u64,
}

/// `road.input` words.
const INPUTS: [(&str, InputModel); 4] = [
    ("spatial", InputModel::Spatial),
    ("nonstationary", InputModel::Nonstationary),
    ("stationary", InputModel::Stationary),
    ("smooth", InputModel::Smooth),
];
/// `road.convention` words.
const CONVENTIONS: [(&str, Convention); 2] = [("iso", Convention::Iso), ("paper", Convention::Paper)];
/// `road.initial` words.
/// The words of `road.maximum_method`.
const MAXIMUM_METHODS: [(&str, MaximumMethod); 2] =
    [("rice-markov", MaximumMethod::Markov), ("rice-poisson", MaximumMethod::Poisson)];

const INITIAL_STATES: [(&str, InitialState); 2] =
    [("stationary", InitialState::Stationary), ("zero", InitialState::Zero)];
/// `road.trailing` words.
const TRAILING: [(&str, TrailingWheels); 2] = [("pade", TrailingWheels::Pade), ("exact", TrailingWheels::Exact)];
/// `road.analysis` words.
const ANALYSES: [(&str, AnalysisMethod); 2] =
    [("monte-carlo", AnalysisMethod::MonteCarlo), ("covariance", AnalysisMethod::Covariance)];

/// `road.spectrum`: the shaped spectrum or the ISO power law.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum SpectrumKind {
    Shaped,
    Iso,
}
/// `road.spectrum` words.
const SPECTRA: [(&str, SpectrumKind); 2] = [("shaped", SpectrumKind::Shaped), ("iso", SpectrumKind::Iso)];

pub(crate) fn validate(ctx: &Ctx, raw: Option<S<RawRoad>>, warnings: &mut Warnings) -> Res<RoadOut> {
    let Some(raw) = raw else {
        return Ok(RoadOut { road: RoadSettings::Smooth, samples: 1, seed: DEFAULT_SEED });
    };
    let table_span = raw.span();
    let r = raw.into_inner();

    let seed = match &r.seed {
        Some(s) => ctx.int("road.seed", s, 0, i64::MAX, "the seed")? as u64,
        None => DEFAULT_SEED,
    };
    let samples = match &r.samples {
        Some(s) => ctx.int("road.samples", s, 1, MAX_SAMPLES, "the number of samples")? as usize,
        None => 1,
    };
    let model = ctx.choice_or("road.input", r.input.as_ref(), &INPUTS, InputModel::Spatial)?;

    if let Some(file) = &r.profile_file {
        let road = measured(ctx, &r, file, model)?;
        warn_ignored_samples(ctx, &r, warnings, "a measured profile");
        return Ok(RoadOut { road, samples: 1, seed });
    }
    if model == InputModel::Smooth {
        warn_ignored_samples(ctx, &r, warnings, "a smooth road");
        return Ok(RoadOut { road: RoadSettings::Smooth, samples: 1, seed });
    }

    let (class, coefficient) = roughness(ctx, &r, table_span, model)?;
    let shape = shape(ctx, &r)?;
    let convention = ctx.choice_or("road.convention", r.convention.as_ref(), &CONVENTIONS, Convention::Iso)?;
    let initial = ctx.choice_or("road.initial", r.initial.as_ref(), &INITIAL_STATES, InitialState::Stationary)?;
    let grid_step = ctx.num_or("road.grid_step", r.grid_step.as_ref(), DEFAULT_GRID_STEP, &GRID)?;
    let patch_length = patch_length(ctx, &r, model)?;
    warn_power_law_in_time_domain(ctx, &r, warnings, &shape, model);
    let analysis = analysis(ctx, &r, warnings, &shape)?;
    let characteristic_k =
        ctx.num_or("road.characteristic_k", r.characteristic_k.as_ref(), DEFAULT_CHARACTERISTIC_K, &K)?;
    let pade_order = match &r.pade_order {
        Some(p) => ctx.int("road.pade_order", p, 1, 3, "the order of the Padé delay")? as usize,
        None => 1,
    };
    let trailing = trailing(ctx, &r, model, analysis)?;
    let maximum_method =
        ctx.choice_or("road.maximum_method", r.maximum_method.as_ref(), &MAXIMUM_METHODS, MaximumMethod::default())?;

    Ok(RoadOut {
        road: RoadSettings::Random(RandomRoadSettings {
            road: RandomRoad {
                spectrum: RoadSpectrum::new(coefficient, convention, shape),
                model,
                initial,
                seed,
                grid_step,
                patch_length,
                trailing,
            },
            spectrum: SpectrumLabel { class },
            analysis,
            characteristic_k,
            pade_order,
            maximum_method,
        }),
        samples,
        seed,
    })
}

/// The warning that `road.samples` > 1 is ignored because `what` is deterministic.
fn warn_ignored_samples(ctx: &Ctx, r: &RawRoad, warnings: &mut Warnings, what: &str) {
    warn_samples_ignored(ctx, r, warnings, &format!(": {what} is deterministic, so one run is made"));
}

/// The warning "`road.samples` = N is ignored`why`", where `road.samples` > 1.
fn warn_samples_ignored(ctx: &Ctx, r: &RawRoad, warnings: &mut Warnings, why: &str) {
    if let Some(s) = &r.samples
        && *s.get_ref() > 1
    {
        warnings.push(
            ctx,
            "road.samples",
            Some(s.span()),
            format!("`road.samples` = {} is ignored{why}", s.get_ref()),
            None,
        );
    }
}

/// A measured profile (`road.profile_file`), which excludes the random road's keys.
fn measured(ctx: &Ctx, r: &RawRoad, file: &S<String>, model: InputModel) -> Res<RoadSettings> {
    if file.get_ref().trim().is_empty() {
        return Err(ctx.error(
            ErrorKind::InvalidValue,
            "road.profile_file",
            Some(file.span()),
            "`road.profile_file` = \"\" is empty: give the path of a CSV file with columns x,elevation (m)".to_string(),
            "empty path",
            None,
        ));
    }
    for (key, span) in
        [("class", r.class.as_ref().map(|v| v.span())), ("coefficient", r.coefficient.as_ref().map(|v| v.span()))]
    {
        if let Some(span) = span {
            return Err(ctx.conflict(
                &format!("road.{key}"),
                Some(span),
                format!("`road.{key}` cannot be given together with `road.profile_file`"),
                "conflicts with `profile_file`",
                "a measured profile is one deterministic road; remove `class`/`coefficient`, or remove \
                 `profile_file` for a random road"
                    .into(),
            ));
        }
    }
    if let Some(i) = &r.input
        && model != InputModel::Spatial
    {
        return Err(ctx.conflict(
            "road.input",
            Some(i.span()),
            format!("`road.input` = \"{}\" cannot be used with `road.profile_file`", model.name()),
            "conflicts with `profile_file`",
            "a measured profile is sampled in space under each wheel; remove `input` (or set \"spatial\")".into(),
        ));
    }
    Ok(RoadSettings::Measured { path: PathBuf::from(file.get_ref()), span: file.span() })
}

/// The roughness: the class name as written (normalized) and Gd(n0), m³, from
/// `road.class` or `road.coefficient` (exactly one of them).
fn roughness(
    ctx: &Ctx,
    r: &RawRoad,
    table_span: std::ops::Range<usize>,
    model: InputModel,
) -> Res<(Option<String>, f64)> {
    match (&r.class, &r.coefficient) {
        (Some(c), Some(k)) => Err(ctx.conflict(
            "road.coefficient",
            Some(k.span()),
            format!(
                "`road.class` = \"{}\" and `road.coefficient` = {} cannot both be given",
                c.get_ref(),
                fmt_number(*k.get_ref())
            ),
            "conflicts with `road.class`",
            "a class stands for its Gd(n0); give either the class or the coefficient Gd(n0) in m³".into(),
        )),
        (Some(c), None) => {
            let (name, class) = road_class(ctx, c)?;
            Ok((Some(name.to_string()), class.coefficient()))
        }
        (None, Some(k)) => Ok((None, ctx.num("road.coefficient", k, &COEFFICIENT)?)),
        (None, None) => Err(ctx.missing(
            "road.class",
            Some(table_span),
            format!(
                "[road] with input = \"{}\" needs the roughness: `road.class` or `road.coefficient` (Gd(n0), m³)",
                model.name()
            ),
            "e.g. `class = \"average\"` (ISO B); or `input = \"smooth\"` for a smooth road".into(),
        )),
    }
}

/// `road.class`: a class name of [`ROAD_CLASSES`], with a did-you-mean otherwise.
fn road_class(ctx: &Ctx, c: &S<String>) -> Res<(&'static str, vbi::road::spectrum::RoadClass)> {
    let v = c.get_ref();
    if let Some(entry) = crate::road::class_entry(v) {
        return Ok(entry);
    }
    let names: Vec<&str> = ROAD_CLASSES.iter().map(|(n, _)| *n).collect();
    let suggestion = suggest(v, names.iter().copied());
    let mut help = match suggestion {
        Some(s) => format!("did you mean \"{s}\"? "),
        None => String::new(),
    };
    help.push_str(
        "ISO 8608 classes \"A\" to \"H\" (Gd(n0) = 16e-6·4^k m³), or the paper's \"good\" (A), \
         \"average\" (B), \"poor\" (C), \"very-poor\" (D); or give `coefficient` = Gd(n0) in m³",
    );
    Err(ctx.error(
        ErrorKind::InvalidValue,
        "road.class",
        Some(c.span()),
        format!("`road.class` = \"{v}\" is not a known road class: allowed {}", quoted_list(&names)),
        match suggestion {
            Some(s) => format!("unknown class; did you mean \"{s}\"?"),
            None => "unknown class".to_string(),
        },
        Some(help),
    ))
}

/// `road.spectrum` and the keys of its shape.
fn shape(ctx: &Ctx, r: &RawRoad) -> Res<SpectrumShape> {
    match ctx.choice_or("road.spectrum", r.spectrum.as_ref(), &SPECTRA, SpectrumKind::Shaped)? {
        SpectrumKind::Shaped => shaped(ctx, r),
        SpectrumKind::Iso => power_law(ctx, r),
    }
}

/// The shaped spectrum: `cutoff`, and none of the power law's keys.
fn shaped(ctx: &Ctx, r: &RawRoad) -> Res<SpectrumShape> {
    for (key, span) in [
        ("n_min", r.n_min.as_ref().map(|v| v.span())),
        ("n_max", r.n_max.as_ref().map(|v| v.span())),
        ("waviness", r.waviness.as_ref().map(|v| v.span())),
    ] {
        if let Some(span) = span {
            return Err(ctx.conflict(
                &format!("road.{key}"),
                Some(span),
                format!("`road.{key}` applies to `spectrum = \"iso\"`, but the spectrum is \"shaped\""),
                "not used by the shaped spectrum",
                "set `spectrum = \"iso\"` for the band-limited power law, or remove the key (the shaped spectrum \
                 takes `cutoff`)"
                    .into(),
            ));
        }
    }
    Ok(SpectrumShape::Shaped { cutoff: ctx.num_or("road.cutoff", r.cutoff.as_ref(), DEFAULT_CUTOFF, &CUTOFF)? })
}

/// The ISO power law: `n_min` < `n_max` and `waviness`, and no `cutoff`.
fn power_law(ctx: &Ctx, r: &RawRoad) -> Res<SpectrumShape> {
    if let Some(c) = &r.cutoff {
        return Err(ctx.conflict(
            "road.cutoff",
            Some(c.span()),
            "`road.cutoff` applies to `spectrum = \"shaped\"`, but the spectrum is \"iso\"".into(),
            "not used by the ISO spectrum",
            "the ISO power law is band-limited by `n_min` and `n_max` instead".into(),
        ));
    }
    let n_min = ctx.num_or("road.n_min", r.n_min.as_ref(), DEFAULT_N_MIN, &N_MIN)?;
    let n_max = ctx.num_or("road.n_max", r.n_max.as_ref(), DEFAULT_N_MAX, &FREQUENCY)?;
    if n_max <= n_min {
        let span = r.n_max.as_ref().or(r.n_min.as_ref()).map(|v| v.span());
        return Err(ctx.conflict(
            if r.n_max.is_some() { "road.n_max" } else { "road.n_min" },
            span,
            format!(
                "`road.n_max` = {} is not above `road.n_min` = {} cycles/m: the band is empty",
                fmt_number(n_max),
                fmt_number(n_min)
            ),
            "empty band",
            format!("defaults: n_min = {DEFAULT_N_MIN}, n_max = {DEFAULT_N_MAX} cycles/m"),
        ));
    }
    let waviness = ctx.num_or("road.waviness", r.waviness.as_ref(), DEFAULT_WAVINESS, &WAVINESS)?;
    Ok(SpectrumShape::PowerLaw { n_min, n_max, waviness })
}

/// `road.patch_length`, for the spatial input only.
fn patch_length(ctx: &Ctx, r: &RawRoad, model: InputModel) -> Res<Option<f64>> {
    let patch_length = ctx.opt_num("road.patch_length", r.patch_length.as_ref(), &PATCH)?;
    if let Some(p) = &r.patch_length
        && model != InputModel::Spatial
    {
        return Err(ctx.conflict(
            "road.patch_length",
            Some(p.span()),
            format!(
                "`road.patch_length` (the tyre contact length of the moving-average filter) applies to \
                 `road.input` = \"spatial\" only, not \"{}\"",
                model.name()
            ),
            "spatial input only",
            "the time-domain inputs have no tyre-patch filter; remove `patch_length`, or use \
             `input = \"spatial\"`"
                .into(),
        ));
    }
    Ok(patch_length)
}

/// The warning that the time-domain inputs realize the shaped spectrum, not the ISO
/// power law.
fn warn_power_law_in_time_domain(
    ctx: &Ctx,
    r: &RawRoad,
    warnings: &mut Warnings,
    shape: &SpectrumShape,
    model: InputModel,
) {
    if matches!(shape, SpectrumShape::PowerLaw { .. }) && model != InputModel::Spatial {
        warnings.push(
            ctx,
            "road.spectrum",
            r.spectrum.as_ref().map(|s| s.span()),
            format!(
                "`road.spectrum` = \"iso\" with `road.input` = \"{}\": the time-domain inputs realize \
                 the shaped spectrum with its cut-off at `n_min`",
                model.name()
            ),
            Some(
                "a first-order filter cannot produce a band-limited power law; use `input = \"spatial\"` for it".into(),
            ),
        );
    }
}

/// `road.analysis`; covariance propagation needs the shaped spectrum and ignores
/// `road.samples`.
fn analysis(ctx: &Ctx, r: &RawRoad, warnings: &mut Warnings, shape: &SpectrumShape) -> Res<AnalysisMethod> {
    let analysis = ctx.choice_or("road.analysis", r.analysis.as_ref(), &ANALYSES, AnalysisMethod::MonteCarlo)?;
    if analysis != AnalysisMethod::Covariance {
        return Ok(analysis);
    }
    if !matches!(shape, SpectrumShape::Shaped { .. }) {
        return Err(ctx.conflict(
            "road.analysis",
            r.analysis.as_ref().map(|v| v.span()),
            "`road.analysis` = \"covariance\" needs `road.spectrum` = \"shaped\" (a filtered white noise)".into(),
            "needs the shaped spectrum",
            "the ISO power law has no finite shaping filter; use the shaped spectrum or Monte Carlo".into(),
        ));
    }
    warn_samples_ignored(ctx, r, warnings, " by `analysis = \"covariance\"`");
    Ok(analysis)
}

/// `road.trailing`: Padé only for the time-domain inputs, exact not under covariance
/// propagation.
fn trailing(ctx: &Ctx, r: &RawRoad, model: InputModel, analysis: AnalysisMethod) -> Res<TrailingWheels> {
    let trailing = ctx.choice_or("road.trailing", r.trailing.as_ref(), &TRAILING, TrailingWheels::Pade)?;
    let Some(t) = &r.trailing else {
        return Ok(trailing);
    };
    if model == InputModel::Spatial && trailing == TrailingWheels::Pade {
        return Err(ctx.conflict(
            "road.trailing",
            Some(t.span()),
            "`road.trailing` = \"pade\" applies to the time-domain inputs (\"nonstationary\", \"stationary\"), \
             but `road.input` = \"spatial\", whose trailing wheels are always exact"
                .into(),
            "time-domain inputs only",
            "remove `trailing` (or write \"exact\", which is what the spatial model does); for a Padé delay under \
             covariance propagation of the spatial model, use `pade_order`"
                .into(),
        ));
    }
    if trailing == TrailingWheels::Exact && analysis == AnalysisMethod::Covariance {
        return Err(ctx.conflict(
            "road.trailing",
            Some(t.span()),
            "`road.trailing` = \"exact\" cannot be used with `road.analysis` = \"covariance\": the exact delay \
             has no finite-dimensional filter to propagate"
                .into(),
            "no finite filter",
            "use `trailing = \"pade\"` (the default) for covariance propagation, or Monte Carlo for the exact delay"
                .into(),
        ));
    }
    Ok(trailing)
}

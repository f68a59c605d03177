//! A segment's section: E·I and mass per length, uniform, tapered or from a
//! rectangular shape with a linear or parabolic depth.

use std::ops::Range;
use std::sync::Arc;

use vbi::bridge::{SectionProperties, SectionVariation};

use super::SECTION_HELP;
use crate::document::Ctx;
use crate::error::ErrorKind;
use crate::raw::{RawSection, RawShape, S};
use crate::validate::{Ends, Lower, Quantity, Res, q};

const EI: Quantity = q("flexural rigidity", "N·m²", Lower::Positive, 1e16);
const YOUNG: Quantity = q("Young's modulus", "N/m²", Lower::AtLeast(1e5), 1e13).because_low(
    "E is in Pa (N/m²): a value this small looks like GPa or MPa (steel's 200 GPa is E = 2.0e11); no \
     structural material is softer than 1e5 N/m² (rubber is about 1e6); a far smaller value makes the \
     bridge's eigenproblem ill-conditioned (E = 1e-308 was reported as an inaccurate eigen-solution)",
);
const INERTIA: Quantity = q("second moment of area", "m⁴", Lower::Positive, 1e4);
const MASS: Quantity = q("mass per length", "kg/m", Lower::Positive, 1e7);
const DENSITY: Quantity = q("density", "kg/m³", Lower::Positive, 1e5);
const AREA: Quantity = q("cross-section area", "m²", Lower::Positive, 1e4);
const WIDTH: Quantity = q("section width", "m", Lower::Positive, 100.0);
const DEPTH: Quantity = q("section depth", "m", Lower::Positive, 100.0);

/// A property along a segment, as a function of t ∈ [0, 1].
#[derive(Clone, Copy)]
enum Law {
    /// Linear in t (constant when both ends agree).
    Linear(f64, f64),
    /// Product of two linear laws (E·I or ρ·A with both tapered).
    Product(Ends, Ends),
    /// Rectangular section: c·d(t)^p with the depth law.
    Depth { factor: f64, power: i32, depth: DepthLaw },
}

#[derive(Clone, Copy)]
enum DepthLaw {
    Linear(f64, f64),
    /// Parabolic haunch with zero slope at the shallower end.
    Parabolic(f64, f64),
}

impl DepthLaw {
    fn at(self, t: f64) -> f64 {
        match self {
            Self::Linear(a, b) => a + t * (b - a),
            Self::Parabolic(a, b) => {
                if a <= b {
                    a + (b - a) * t * t
                } else {
                    b + (a - b) * (1.0 - t) * (1.0 - t)
                }
            }
        }
    }
}

impl Law {
    fn at(self, t: f64) -> f64 {
        match self {
            Self::Linear(a, b) => a + t * (b - a),
            Self::Product(u, v) => u.at(t) * v.at(t),
            Self::Depth { factor, power, depth } => factor * depth.at(t).powi(power),
        }
    }
    fn linear_ends(self) -> Option<(f64, f64)> {
        match self {
            Self::Linear(a, b) => Some((a, b)),
            _ => None,
        }
    }
    fn product(u: Ends, v: Ends) -> Self {
        if u.is_tapered() && v.is_tapered() {
            Self::Product(u, v)
        } else {
            Self::Linear(u.start() * v.start(), u.end() * v.end())
        }
    }
}

/// The section of the stretch `[from, to]` of `prefix` (`bridge` or
/// `bridge.segments[k]`).
pub(super) fn section_variation(
    ctx: &Ctx,
    prefix: &str,
    s: RawSection,
    from: f64,
    to: f64,
    owner_span: Range<usize>,
) -> Res<SectionVariation> {
    let p = |k: &str| format!("{prefix}.{k}");
    let (ei, mass) = if let Some(shape) = &s.section {
        // Rectangular section with E and density.
        for (key, present) in [
            ("flexural_rigidity", s.flexural_rigidity.as_ref().map(|v| v.span())),
            ("I", s.i.as_ref().map(|v| v.span())),
            ("mass_per_length", s.mass_per_length.as_ref().map(|v| v.span())),
            ("area", s.area.as_ref().map(|v| v.span())),
        ] {
            if let Some(span) = present {
                return Err(ctx.conflict(
                    &p(key),
                    Some(span),
                    format!("`{}` cannot be given together with `{}`", p(key), p("section")),
                    "conflicts with `section`",
                    "a rectangular `section` gives I = b·d³/12 and A = b·d itself; give only `E` and `density` with it"
                        .into(),
                ));
            }
        }
        let depth = shape_depth(ctx, &p("section"), shape)?;
        let width = match &shape.get_ref().width {
            Some(w) => ctx.num(&p("section.width"), w, &WIDTH)?,
            None => {
                return Err(ctx.missing(
                    &p("section.width"),
                    Some(shape.span()),
                    format!("`{}` is required for a rectangular section (m)", p("section.width")),
                    "e.g. `section = { shape = \"rectangular\", width = 4.0, depth = 1.0 }`".into(),
                ));
            }
        };
        let e = scalar_required(
            ctx,
            &p("E"),
            s.e.as_ref(),
            &YOUNG,
            &owner_span,
            "with a rectangular `section`, give `E` (N/m²)",
        )?;
        let rho = scalar_required(
            ctx,
            &p("density"),
            s.density.as_ref(),
            &DENSITY,
            &owner_span,
            "with a rectangular `section`, give `density` (kg/m³)",
        )?;
        let ei = Law::Depth { factor: e * width / 12.0, power: 3, depth };
        let mass = Law::Depth { factor: rho * width, power: 1, depth };
        (collapse(ei), collapse(mass))
    } else {
        let ei = match (&s.flexural_rigidity, &s.e, &s.i) {
            (Some(fr), e, i) => {
                if let Some((key, span)) =
                    [("E", e), ("I", i)].into_iter().find_map(|(k, v)| v.as_ref().map(|v| (k, v.span())))
                {
                    return Err(ctx.conflict(
                        &p(key),
                        Some(span),
                        format!("`{}` cannot be given together with `{}`", p(key), p("flexural_rigidity")),
                        "conflicts with `flexural_rigidity`",
                        "give the flexural rigidity either as `flexural_rigidity` (N·m²) or as `E` and `I`, not both"
                            .into(),
                    ));
                }
                let v = ctx.ends(&p("flexural_rigidity"), fr, &EI)?;
                Law::Linear(v.start(), v.end())
            }
            (None, Some(e), Some(i)) => Law::product(ctx.ends(&p("E"), e, &YOUNG)?, ctx.ends(&p("I"), i, &INERTIA)?),
            (None, Some(e), None) => {
                return Err(ctx.missing(
                    &p("I"),
                    Some(e.span()),
                    format!("`{}` is given without `{}`: EI needs both (m⁴)", p("E"), p("I")),
                    SECTION_HELP.into(),
                ));
            }
            (None, None, Some(i)) => {
                return Err(ctx.missing(
                    &p("E"),
                    Some(i.span()),
                    format!("`{}` is given without `{}`: EI needs both (N/m²)", p("I"), p("E")),
                    SECTION_HELP.into(),
                ));
            }
            (None, None, None) => {
                return Err(ctx.missing(
                    &p("flexural_rigidity"),
                    Some(owner_span),
                    format!("`{prefix}` has no flexural rigidity: give `flexural_rigidity` (N·m²), or `E` and `I`"),
                    SECTION_HELP.into(),
                ));
            }
        };
        let mass = match (&s.mass_per_length, &s.density, &s.area) {
            (Some(m), d, a) => {
                if let Some((key, span)) =
                    [("density", d), ("area", a)].into_iter().find_map(|(k, v)| v.as_ref().map(|v| (k, v.span())))
                {
                    return Err(ctx.conflict(
                        &p(key),
                        Some(span),
                        format!("`{}` cannot be given together with `{}`", p(key), p("mass_per_length")),
                        "conflicts with `mass_per_length`",
                        "give the mass either as `mass_per_length` (kg/m) or as `density` and `area`, not both".into(),
                    ));
                }
                let v = ctx.ends(&p("mass_per_length"), m, &MASS)?;
                Law::Linear(v.start(), v.end())
            }
            (None, Some(d), Some(a)) => {
                Law::product(ctx.ends(&p("density"), d, &DENSITY)?, ctx.ends(&p("area"), a, &AREA)?)
            }
            (None, Some(d), None) => {
                return Err(ctx.missing(
                    &p("area"),
                    Some(d.span()),
                    format!("`{}` is given without `{}`: the mass per length needs both (m²)", p("density"), p("area")),
                    SECTION_HELP.into(),
                ));
            }
            (None, None, Some(a)) => {
                return Err(ctx.missing(
                    &p("density"),
                    Some(a.span()),
                    format!(
                        "`{}` is given without `{}`: the mass per length needs both (kg/m³)",
                        p("area"),
                        p("density")
                    ),
                    SECTION_HELP.into(),
                ));
            }
            (None, None, None) => {
                return Err(ctx.missing(
                    &p("mass_per_length"),
                    Some(owner_span),
                    format!("`{prefix}` has no mass: give `mass_per_length` (kg/m), or `density` and `area`"),
                    SECTION_HELP.into(),
                ));
            }
        };
        (ei, mass)
    };
    Ok(match (ei.linear_ends(), mass.linear_ends()) {
        (Some((e0, e1)), Some((m0, m1))) => {
            let start = SectionProperties { flexural_rigidity: e0, mass_per_length: m0 };
            let end = SectionProperties { flexural_rigidity: e1, mass_per_length: m1 };
            if start == end { SectionVariation::Uniform(start) } else { SectionVariation::Linear { start, end } }
        }
        _ => {
            let length = to - from;
            SectionVariation::Function(Arc::new(move |x: f64| {
                let t = ((x - from) / length).clamp(0.0, 1.0);
                SectionProperties { flexural_rigidity: ei.at(t), mass_per_length: mass.at(t) }
            }))
        }
    })
}

/// A rectangular law with a constant depth is just a constant.
fn collapse(law: Law) -> Law {
    match law {
        Law::Depth { factor, power, depth: DepthLaw::Linear(a, b) } if a == b => {
            let v = factor * a.powi(power);
            Law::Linear(v, v)
        }
        other => other,
    }
}

fn shape_depth(ctx: &Ctx, path: &str, shape: &S<RawShape>) -> Res<DepthLaw> {
    let s = shape.get_ref();
    match &s.shape {
        Some(kind) => {
            ctx.word(&format!("{path}.shape"), kind, &["rectangular"])?;
        }
        None => {
            return Err(ctx.missing(
                &format!("{path}.shape"),
                Some(shape.span()),
                format!("`{path}.shape` is required; the only shape is \"rectangular\""),
                "e.g. `section = { shape = \"rectangular\", width = 4.0, depth = 1.0 }`".into(),
            ));
        }
    }
    let Some(depth) = &s.depth else {
        return Err(ctx.missing(
            &format!("{path}.depth"),
            Some(shape.span()),
            format!("`{path}.depth` is required (m), one value or [start, end]"),
            "e.g. `depth = 1.0`, or `depth = [1.0, 1.8], taper = \"parabolic\"` for a haunch".into(),
        ));
    };
    let d = ctx.ends(&format!("{path}.depth"), depth, &DEPTH)?;
    let taper = match &s.taper {
        Some(t) => {
            let w = ctx.word(&format!("{path}.taper"), t, &["linear", "parabolic"])?;
            if !d.is_tapered() {
                return Err(ctx.conflict(
                    &format!("{path}.taper"),
                    Some(t.span()),
                    format!("`{path}.taper` = \"{w}\" needs a tapered depth, but `{path}.depth` is a single value"),
                    "no taper to shape",
                    "give `depth = [start, end]` (m), or remove `taper`".into(),
                ));
            }
            w
        }
        None => "linear",
    };
    Ok(match taper {
        "parabolic" => DepthLaw::Parabolic(d.start(), d.end()),
        _ => DepthLaw::Linear(d.start(), d.end()),
    })
}

fn scalar_required(
    ctx: &Ctx,
    path: &str,
    value: Option<&S<toml::Value>>,
    quantity: &Quantity,
    owner_span: &Range<usize>,
    help: &str,
) -> Res<f64> {
    let Some(v) = value else {
        return Err(ctx.missing(
            path,
            Some(owner_span.clone()),
            format!("`{path}` is required: {help}"),
            SECTION_HELP.into(),
        ));
    };
    match ctx.ends(path, v, quantity)? {
        Ends::Constant(c) => Ok(c),
        Ends::Taper(..) => Err(ctx.error(
            ErrorKind::InvalidValue,
            path,
            Some(v.span()),
            format!("`{path}` must be a single number with a rectangular `section` (only the depth may taper)"),
            "expected one number",
            Some("split the deck into segments if the material changes".into()),
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The haunch law of the model notes §2 (Example 3 stand-in):
    /// d(x) = 1.0 + 0.8·(1 − |x − 24|/6.4)² for |x − 24| ≤ 6.4. Evaluated exactly by
    /// both the closed form and the segment law, so the tolerance is rounding (1e-12).
    #[test]
    fn parabolic_haunch_matches_model_notes() {
        let rising = DepthLaw::Parabolic(1.0, 1.8); // 17.6 → 24
        let falling = DepthLaw::Parabolic(1.8, 1.0); // 24 → 30.4
        for k in 0..=64 {
            let x = 17.6 + 0.1 * k as f64;
            let t = (x - 17.6) / 6.4;
            let notes = 1.0 + 0.8 * (1.0 - (x - 24.0).abs() / 6.4).powi(2);
            assert!((rising.at(t) - notes).abs() < 1e-12, "x = {x}");
            let x2 = 24.0 + 0.1 * k as f64;
            let t2 = (x2 - 24.0) / 6.4;
            let notes2 = 1.0 + 0.8 * (1.0 - (x2 - 24.0).abs() / 6.4).powi(2);
            assert!((falling.at(t2) - notes2).abs() < 1e-12, "x = {x2}");
        }
    }
}

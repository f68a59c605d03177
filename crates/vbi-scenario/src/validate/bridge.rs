//! `[bridge]`: spans, sections, supports, mesh, modes and damping.

use std::ops::Range;
use std::sync::Arc;

use vbi::bridge::{BridgeSpec, DampingModel, SectionProperties, SectionVariation, Segment, Support};

use super::{Ends, Lower, Quantity, Res, q};
use crate::document::Ctx;
use crate::error::{ErrorKind, fmt_number};
use crate::raw::{RawBridge, RawSection, RawShape, S};

const SPAN: Quantity = q("span length", "m", Lower::Positive, 5000.0);
const POSITION: Quantity = q("position along the deck", "m", Lower::NonNegative, 5.0e5);
const STIFFNESS: Quantity = q("support stiffness", "N/m", Lower::Positive, 1e15);
const ROTATIONAL: Quantity = q("rotational stiffness", "N·m/rad", Lower::Positive, 1e15);
const EI: Quantity = q("flexural rigidity", "N·m²", Lower::Positive, 1e16);
const YOUNG: Quantity = q("Young's modulus", "N/m²", Lower::AtLeast(1e5), 1e13).because_low(
    "no structural material is softer than 1e5 N/m² (rubber is about 1e6); a far smaller value makes the \
     bridge's eigenproblem ill-conditioned (E = 1e-308 was reported as an inaccurate eigen-solution)",
);
const INERTIA: Quantity = q("second moment of area", "m⁴", Lower::Positive, 1e4);
const MASS: Quantity = q("mass per length", "kg/m", Lower::Positive, 1e7);
const DENSITY: Quantity = q("density", "kg/m³", Lower::Positive, 1e5);
const AREA: Quantity = q("cross-section area", "m²", Lower::Positive, 1e4);
const WIDTH: Quantity = q("section width", "m", Lower::Positive, 100.0);
const DEPTH: Quantity = q("section depth", "m", Lower::Positive, 100.0);
const RATIO: Quantity = q("damping ratio", "", Lower::NonNegative, 0.999_999);

/// Most spans a bridge may have.
const MAX_SPANS: usize = 100;
/// Most elements per span.
const MAX_ELEMENTS_PER_SPAN: i64 = 5000;
/// Most free FE DOFs: the eigenproblem is solved densely (model notes §2), so memory
/// grows as DOFs²; 6000 DOFs is ≈ 0.3 GB per matrix.
const MAX_DOFS: usize = 6000;

const SECTION_HELP: &str = "give the flexural rigidity as `flexural_rigidity` (N·m²) or as `E` (N/m²) and `I` (m⁴), \
and the mass as `mass_per_length` (kg/m) or as `density` (kg/m³) and `area` (m²); \
or `section = { shape = \"rectangular\", width = …, depth = … }` with `E` and `density`";

/// The validated bridge, its deck length, and the span of `[bridge]`.
pub(crate) struct BridgeOut {
    pub spec: BridgeSpec,
    pub length: f64,
    /// `bridge.surface_offset`, m (default 0).
    pub surface_offset: f64,
}

const SURFACE_OFFSET: Quantity =
    q("the distance from the neutral axis to the running surface", "m", Lower::NonNegative, 10.0);

pub(crate) fn validate(ctx: &Ctx, raw: Option<S<RawBridge>>) -> Res<BridgeOut> {
    let Some(raw) = raw else {
        return Err(ctx.missing(
            "bridge",
            None,
            "the scenario has no [bridge] table".into(),
            "add e.g.\n[bridge]\nspans = [30.0]\nflexural_rigidity = 9.6e9\nmass_per_length = 1.5e4".into(),
        ));
    };
    let table_span = raw.span();
    let mut raw = raw.into_inner();

    // Spans.
    let Some(spans_raw) = raw.spans.take() else {
        return Err(ctx.missing(
            "bridge.spans",
            Some(table_span),
            "`bridge.spans` is required: the span lengths in m, left to right".into(),
            "e.g. `spans = [30.0]` for one span, `spans = [20.0, 20.0, 20.0]` for three".into(),
        ));
    };
    if spans_raw.get_ref().is_empty() || spans_raw.get_ref().len() > MAX_SPANS {
        let n = spans_raw.get_ref().len();
        return Err(ctx.error(
            ErrorKind::InvalidValue,
            "bridge.spans",
            Some(spans_raw.span()),
            format!("`bridge.spans` has {n} entries: a bridge has from 1 to {MAX_SPANS} spans"),
            if n == 0 { "empty" } else { "too many spans" },
            Some("list the span lengths in m, e.g. `spans = [20.0, 20.0, 20.0]`".into()),
        ));
    }
    let mut spans = Vec::new();
    for (k, s) in spans_raw.get_ref().iter().enumerate() {
        spans.push(ctx.num(&format!("bridge.spans[{k}]"), s, &SPAN)?);
    }
    let length: f64 = spans.iter().sum();
    let n_spans = spans.len();

    // Mesh.
    let elements_per_span = match &raw.elements_per_span {
        Some(v) => ctx.int("bridge.elements_per_span", v, 1, MAX_ELEMENTS_PER_SPAN, "elements per span")? as usize,
        None => 20,
    };

    // Supports.
    let supports = supports(ctx, &raw, n_spans)?;

    // Sections.
    let shortcut = raw.take_section();
    let segments = match (raw.segments.take(), shortcut.is_empty()) {
        (Some(segs), false) => {
            let (key, span) = first_section_key(&shortcut);
            return Err(ctx.conflict(
                &format!("bridge.{key}"),
                Some(span),
                format!("`bridge.{key}` (the uniform-deck shortcut) cannot be given together with [[bridge.segments]]"),
                "conflicts with [[bridge.segments]]",
                format!(
                    "either describe the whole deck in [bridge] (uniform or one taper), or give every stretch as a \
                     [[bridge.segments]] entry (the first is at line {}); not both",
                    ctx.line_of(segs.span().start)
                ),
            ));
        }
        (Some(segs), true) => segments(ctx, segs, length)?,
        (None, false) => vec![Segment {
            from: 0.0,
            to: length,
            section: section_variation(ctx, "bridge", shortcut, 0.0, length, table_span.clone())?,
        }],
        (None, true) => {
            return Err(ctx.missing(
                "bridge.segments",
                Some(table_span),
                "the bridge has no section properties: give [[bridge.segments]] or, for a uniform deck, \
                 `flexural_rigidity` and `mass_per_length` in [bridge]"
                    .into(),
                SECTION_HELP.into(),
            ));
        }
    };

    // Modes: at most the number of free FE DOFs.
    let nodes = n_spans * elements_per_span + 1 + off_node_boundaries(&spans, elements_per_span, &segments);
    let rigid = supports.iter().filter(|s| s.vertical_stiffness.is_none()).count();
    let dofs = 2 * nodes - rigid;
    if dofs > MAX_DOFS {
        let span = raw.elements_per_span.as_ref().map_or(spans_raw.span(), |v| v.span());
        return Err(ctx.error(
            ErrorKind::InvalidValue,
            "bridge.elements_per_span",
            Some(span),
            format!(
                "`bridge.elements_per_span` = {elements_per_span} gives an FE model of {dofs} degrees of freedom \
                 ({nodes} nodes over {n_spans} span(s)); at most {MAX_DOFS} are allowed"
            ),
            "too many elements",
            Some("the eigenproblem is dense; 20 elements per span resolve the first modes to well below 0.1 %".into()),
        ));
    }
    let modes = match &raw.modes {
        Some(v) if *v.get_ref() > dofs as i64 => {
            return Err(ctx.error(
                ErrorKind::InvalidValue,
                "bridge.modes",
                Some(v.span()),
                format!(
                    "`bridge.modes` = {} is more than the {dofs} degrees of freedom of the FE model \
                     (2 per node × {nodes} nodes − {rigid} rigid supports)",
                    v.get_ref()
                ),
                "too many modes",
                Some("keep fewer modes, or raise `bridge.elements_per_span`".into()),
            ));
        }
        Some(v) => ctx.int("bridge.modes", v, 1, dofs as i64, "the number of modes")? as usize,
        None => (if n_spans == 1 { 3 } else { 4 }).min(dofs),
    };

    let damping = damping(ctx, &raw, modes)?;

    let surface_offset = ctx.num_or("bridge.surface_offset", raw.surface_offset.as_ref(), 0.0, &SURFACE_OFFSET)?;
    Ok(BridgeOut {
        spec: BridgeSpec { spans, segments, supports, elements_per_span, modes, damping },
        length,
        surface_offset,
    })
}

fn first_section_key(s: &RawSection) -> (&'static str, Range<usize>) {
    let candidates: [(&str, Option<Range<usize>>); 7] = [
        ("flexural_rigidity", s.flexural_rigidity.as_ref().map(|v| v.span())),
        ("E", s.e.as_ref().map(|v| v.span())),
        ("I", s.i.as_ref().map(|v| v.span())),
        ("mass_per_length", s.mass_per_length.as_ref().map(|v| v.span())),
        ("density", s.density.as_ref().map(|v| v.span())),
        ("area", s.area.as_ref().map(|v| v.span())),
        ("section", s.section.as_ref().map(|v| v.span())),
    ];
    candidates.into_iter().find_map(|(k, s)| s.map(|s| (k, s))).unwrap_or(("flexural_rigidity", 0..0))
}

fn supports(ctx: &Ctx, raw: &RawBridge, n_spans: usize) -> Res<Vec<Support>> {
    match (&raw.bearing_stiffness, &raw.supports) {
        (Some(k), Some(s)) => Err(ctx.conflict(
            "bridge.bearing_stiffness",
            Some(k.span()),
            "`bridge.bearing_stiffness` and `bridge.supports` cannot both be given".into(),
            "conflicts with `bridge.supports`",
            format!(
                "`bearing_stiffness` puts the same vertical spring under every support; `supports` (line {}) \
                 describes each support; keep one of them",
                ctx.line_of(s.span().start)
            ),
        )),
        (Some(k), None) => {
            let k = ctx.num("bridge.bearing_stiffness", k, &STIFFNESS)?;
            Ok(vec![Support { vertical_stiffness: Some(k), rotational_stiffness: None }; n_spans + 1])
        }
        (None, Some(list)) => {
            let n = list.get_ref().len();
            if n != n_spans + 1 {
                return Err(ctx.conflict(
                    "bridge.supports",
                    Some(list.span()),
                    format!(
                        "`bridge.supports` has {n} entries, but a bridge of {n_spans} span(s) has {} supports \
                         (spans + 1)",
                        n_spans + 1
                    ),
                    "wrong number of supports",
                    format!(
                        "give one entry per support, left to right, e.g. `supports = [{}]`; `{{}}` is a rigid support",
                        vec!["{}"; n_spans + 1].join(", ")
                    ),
                ));
            }
            let mut out = Vec::with_capacity(n);
            for (k, s) in list.get_ref().iter().enumerate() {
                let s = s.get_ref();
                let vertical =
                    ctx.opt_num(&format!("bridge.supports[{k}].stiffness"), s.stiffness.as_ref(), &STIFFNESS)?;
                let rotational = ctx.opt_num(
                    &format!("bridge.supports[{k}].rotational_stiffness"),
                    s.rotational_stiffness.as_ref(),
                    &ROTATIONAL,
                )?;
                out.push(Support { vertical_stiffness: vertical, rotational_stiffness: rotational });
            }
            Ok(out)
        }
        (None, None) => Ok(vec![Support::default(); n_spans + 1]),
    }
}

fn segments(ctx: &Ctx, segs: S<Vec<S<crate::raw::RawSegment>>>, length: f64) -> Res<Vec<Segment>> {
    let list_span = segs.span();
    let list = segs.into_inner();
    if list.is_empty() {
        return Err(ctx.error(
            ErrorKind::InvalidValue,
            "bridge.segments",
            Some(list_span),
            "`bridge.segments` is empty: the segments must cover the deck".to_string(),
            "empty",
            Some(SECTION_HELP.into()),
        ));
    }
    let tol = 1e-9 * length;
    let mut bounds = Vec::with_capacity(list.len());
    for (k, seg) in list.iter().enumerate() {
        let path = format!("bridge.segments[{k}]");
        let span = seg.span();
        let seg = seg.get_ref();
        let Some(from) = &seg.from else {
            return Err(ctx.missing(
                &format!("{path}.from"),
                Some(span),
                format!("`{path}.from` is required: where the segment starts, m from the left end"),
                "every segment has `from` and `to` (m); together the segments cover [0, deck length]".into(),
            ));
        };
        let Some(to) = &seg.to else {
            return Err(ctx.missing(
                &format!("{path}.to"),
                Some(span),
                format!("`{path}.to` is required: where the segment ends, m from the left end"),
                "every segment has `from` and `to` (m); together the segments cover [0, deck length]".into(),
            ));
        };
        let a = ctx.num(&format!("{path}.from"), from, &POSITION)?;
        let b = ctx.num(&format!("{path}.to"), to, &POSITION)?;
        if b <= a {
            return Err(ctx.error(
                ErrorKind::InvalidValue,
                &format!("{path}.to"),
                Some(to.span()),
                format!(
                    "`{path}.to` = {} is not after `{path}.from` = {}: a segment runs from `from` to a larger `to`",
                    fmt_number(b),
                    fmt_number(a)
                ),
                "must be > from",
                None,
            ));
        }
        bounds.push((a, b, from.span(), to.span()));
    }
    // Coverage of [0, L]: in order, no gap, no overlap.
    if bounds[0].0.abs() > tol {
        return Err(ctx.conflict(
            "bridge.segments[0].from",
            Some(bounds[0].2.clone()),
            format!(
                "`bridge.segments[0].from` = {} leaves [0, {}] m uncovered: the first segment must start at 0",
                fmt_number(bounds[0].0),
                fmt_number(bounds[0].0)
            ),
            "must be 0",
            "the segments, in order, must cover the deck from 0 to the sum of `bridge.spans` without gap or overlap"
                .into(),
        ));
    }
    for k in 1..bounds.len() {
        let prev_end = bounds[k - 1].1;
        let start = bounds[k].0;
        if start > prev_end + tol {
            return Err(ctx.conflict(
                &format!("bridge.segments[{k}].from"),
                Some(bounds[k].2.clone()),
                format!(
                    "gap in the deck: `bridge.segments[{k}].from` = {} but `bridge.segments[{}].to` = {}, so [{}, {}] m \
                     has no section",
                    fmt_number(start),
                    k - 1,
                    fmt_number(prev_end),
                    fmt_number(prev_end),
                    fmt_number(start)
                ),
                "gap before this segment",
                format!("start this segment where the previous one ends: `from = {}`", fmt_number(prev_end)),
            ));
        }
        if start < prev_end - tol {
            return Err(ctx.conflict(
                &format!("bridge.segments[{k}].from"),
                Some(bounds[k].2.clone()),
                format!(
                    "overlap in the deck: `bridge.segments[{k}].from` = {} is before `bridge.segments[{}].to` = {}",
                    fmt_number(start),
                    k - 1,
                    fmt_number(prev_end)
                ),
                "overlaps the previous segment",
                format!(
                    "segments must be listed left to right without overlap; start this one at `from = {}`",
                    fmt_number(prev_end)
                ),
            ));
        }
    }
    let last = bounds.len() - 1;
    if (bounds[last].1 - length).abs() > tol {
        let spans_sum = fmt_number(length);
        return Err(ctx.conflict(
            &format!("bridge.segments[{last}].to"),
            Some(bounds[last].3.clone()),
            format!(
                "`bridge.segments[{last}].to` = {} but the deck is {spans_sum} m long (the sum of `bridge.spans`): \
                 the segments must end at the right end of the deck",
                fmt_number(bounds[last].1)
            ),
            if bounds[last].1 < length { "deck not covered to its end" } else { "beyond the end of the deck" },
            format!("end the last segment at `to = {spans_sum}`, or correct `bridge.spans`"),
        ));
    }
    // Snap the boundaries (within the tolerance) and build the section laws.
    let mut out = Vec::with_capacity(list.len());
    let mut start = 0.0;
    for (k, (seg, &(_, b, _, _))) in list.into_iter().zip(bounds.iter()).enumerate() {
        let span = seg.span();
        let mut seg = seg.into_inner();
        let end = if k == last { length } else { b };
        let section = section_variation(ctx, &format!("bridge.segments[{k}]"), seg.take_section(), start, end, span)?;
        out.push(Segment { from: start, to: end, section });
        start = end;
    }
    Ok(out)
}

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

fn section_variation(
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

/// Extra FE nodes that the segment boundaries add to the uniform mesh of each span.
///
/// This mirrors the mesher of `vbi::bridge` (documented on `Bridge`): a boundary on a
/// regular node adds nothing; a boundary closer than h/4 to a regular interior node
/// that has not been moved yet moves that node (nothing added); any other boundary
/// inside a span adds a node. Boundaries at supports add nothing.
fn off_node_boundaries(spans: &[f64], elements_per_span: usize, segments: &[Segment]) -> usize {
    let length: f64 = spans.iter().sum();
    let tol = 1e-9 * length;
    let boundaries: Vec<f64> = segments[..segments.len().saturating_sub(1)].iter().map(|s| s.to).collect();
    let n = elements_per_span;
    let mut count = 0;
    let mut x0 = 0.0;
    for &span in spans {
        let x1 = x0 + span;
        let h = span / n as f64;
        // Node j of the span: its position and whether it is a support or has
        // already been claimed (or moved) by a boundary.
        let mut nodes: Vec<(f64, bool)> =
            (0..=n).map(|j| (if j == n { x1 } else { x0 + j as f64 * h }, j == 0 || j == n)).collect();
        for &b in boundaries.iter().filter(|&&b| b > x0 + tol && b < x1 - tol) {
            let j = (((b - x0) / h).round() as usize).min(n);
            let (xj, fixed) = nodes[j];
            if (b - xj).abs() <= tol {
                nodes[j] = (xj, true);
            } else if !fixed && (b - xj).abs() < 0.25 * h {
                nodes[j] = (b, true);
            } else {
                count += 1;
            }
        }
        x0 = x1;
    }
    count
}

fn damping(ctx: &Ctx, raw: &RawBridge, modes: usize) -> Res<DampingModel> {
    let Some(d) = &raw.damping else {
        return Ok(DampingModel::default());
    };
    let d = d.get_ref();
    let kind = ctx.word_or("bridge.damping.kind", d.kind.as_ref(), &["rayleigh", "modal"], "rayleigh")?;
    let ratios: Vec<f64> = match &d.ratio {
        None => vec![0.02],
        Some(v) => match v.get_ref() {
            toml::Value::Array(items) => {
                if kind == "rayleigh" {
                    return Err(ctx.error(
                        ErrorKind::InvalidValue,
                        "bridge.damping.ratio",
                        Some(v.span()),
                        "`bridge.damping.ratio` is an array, but Rayleigh damping takes one ratio (fitted at modes 1 and 2)"
                            .to_string(),
                        "expected one number",
                        Some("use `kind = \"modal\"` for one ratio per mode".into()),
                    ));
                }
                if items.len() != 1 && items.len() != modes {
                    return Err(ctx.error(
                        ErrorKind::InvalidValue,
                        "bridge.damping.ratio",
                        Some(v.span()),
                        format!(
                            "`bridge.damping.ratio` has {} values, but the bridge keeps {modes} modes: give 1 value \
                             (all modes) or {modes} (one per mode)",
                            items.len()
                        ),
                        "wrong number of ratios",
                        None,
                    ));
                }
                let mut out = Vec::new();
                for (k, item) in items.iter().enumerate() {
                    let path = format!("bridge.damping.ratio[{k}]");
                    let x = match item {
                        toml::Value::Float(f) => *f,
                        toml::Value::Integer(i) => *i as f64,
                        other => {
                            return Err(ctx.error(
                                ErrorKind::WrongType,
                                &path,
                                Some(v.span()),
                                format!("`{path}` has the wrong type: expected a number, found {}", other.type_str()),
                                "expected numbers",
                                None,
                            ));
                        }
                    };
                    out.push(check_ratio(ctx, &path, v.span(), x)?);
                }
                out
            }
            toml::Value::Float(_) | toml::Value::Integer(_) => {
                let x = match v.get_ref() {
                    toml::Value::Float(f) => *f,
                    toml::Value::Integer(i) => *i as f64,
                    _ => 0.0,
                };
                vec![check_ratio(ctx, "bridge.damping.ratio", v.span(), x)?]
            }
            other => {
                return Err(ctx.error(
                    ErrorKind::WrongType,
                    "bridge.damping.ratio",
                    Some(v.span()),
                    format!(
                        "`bridge.damping.ratio` has the wrong type: expected a number (or an array for modal damping), \
                         found {} {other}",
                        other.type_str()
                    ),
                    "expected a number",
                    Some("e.g. `damping = { ratio = 0.02, kind = \"rayleigh\" }`".into()),
                ));
            }
        },
    };
    Ok(match kind {
        "modal" => DampingModel::Modal { ratios },
        _ => DampingModel::Rayleigh { ratio: ratios[0] },
    })
}

fn check_ratio(ctx: &Ctx, path: &str, span: Range<usize>, x: f64) -> Res<f64> {
    if x.is_finite() && (1.0..).contains(&x) {
        return Err(ctx.error(
            ErrorKind::InvalidValue,
            path,
            Some(span),
            format!("`{path}` = {} is out of range: a damping ratio must be ≥ 0 and < 1", fmt_number(x)),
            "must be < 1",
            Some("ratios are fractions of critical damping: 0.02 is 2 %".into()),
        ));
    }
    ctx.check(path, span, x, &RATIO)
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

    #[test]
    fn off_node_boundaries_follow_the_mesher() {
        // Contiguous segments between the given boundaries (0 … 80 m deck).
        let segs = |bounds: &[f64]| -> Vec<Segment> {
            let mut all = bounds.to_vec();
            all.push(80.0);
            all.windows(2)
                .map(|w| Segment {
                    from: w[0],
                    to: w[1],
                    section: SectionVariation::Uniform(SectionProperties {
                        flexural_rigidity: 1.0,
                        mass_per_length: 1.0,
                    }),
                })
                .collect()
        };
        // Spans 24/32/24 with 20 elements: h = 1.2, 1.6, 1.2 m. 24 and 56 are supports.
        let example3 = segs(&[0.0, 17.6, 24.0, 30.4, 49.6, 56.0, 62.4]);
        let segs_near = segs(&[0.0, 17.9]);
        let segs_two = segs(&[0.0, 17.9, 18.1]);
        // 17.6 is 0.4 m (> h/4 = 0.3 m) from node 18.0, and 62.4 is 0.4 m from 62.0:
        // two added nodes; 30.4 and 49.6 are nodes already.
        assert_eq!(off_node_boundaries(&[24.0, 32.0, 24.0], 20, &example3), 2);
        // 17.9 is 0.1 m (< h/4) from the regular node 18.0, which is moved: no node added.
        assert_eq!(off_node_boundaries(&[24.0, 32.0, 24.0], 20, &segs_near), 0);
        // A second boundary next to the same (already moved) node adds one.
        assert_eq!(off_node_boundaries(&[24.0, 32.0, 24.0], 20, &segs_two), 1);
        // A boundary on the regular position of a node that was moved away adds one.
        let segs_moved = segs(&[0.0, 17.9, 18.0]);
        assert_eq!(off_node_boundaries(&[24.0, 32.0, 24.0], 20, &segs_moved), 1);
    }
}

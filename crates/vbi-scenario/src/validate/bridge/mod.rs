//! `[bridge]`: spans, mesh and modes here; the supports, the segments and their
//! sections, and the damping in the submodules.

mod damping;
mod sections;
mod segments;
mod supports;

use std::ops::Range;

use vbi::bridge::{BridgeSpec, Segment};

use super::{Lower, Quantity, Res, q};
use crate::document::Ctx;
use crate::error::ErrorKind;
use crate::raw::{RawBridge, RawSection, S};

const SPAN: Quantity = q("span length", "m", Lower::Positive, 5000.0);

/// Most spans a bridge may have.
const MAX_SPANS: usize = 100;
/// Most elements per span.
const MAX_ELEMENTS_PER_SPAN: i64 = 5000;
/// Most free FE DOFs. The eigenproblem is solved densely up to 200 free DOFs and by the
/// banded Lanczos solver above (`vbi::bridge::EigenSolver`), whose memory grows as
/// DOFs × modes (6000 DOFs: ≈5 MB); the limit is where the banded path has been
/// checked (the finest mesh it allows converges to the closed form, 1e-5).
const MAX_DOFS: usize = 6000;

/// How a deck's sections may be given (the help of every missing-section error).
pub(super) const SECTION_HELP: &str = "give the flexural rigidity as `flexural_rigidity` (N·m²) or as `E` (N/m²) and `I` (m⁴), \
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
    let supports = supports::supports(ctx, &raw, n_spans)?;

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
        (Some(segs), true) => segments::segments(ctx, segs, length)?,
        (None, false) => vec![Segment {
            from: 0.0,
            to: length,
            section: sections::section_variation(ctx, "bridge", shortcut, 0.0, length, table_span.clone())?,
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

    let damping = damping::damping(ctx, &raw, modes)?;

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

#[cfg(test)]
mod tests {
    use super::*;
    use vbi::bridge::{SectionProperties, SectionVariation};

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

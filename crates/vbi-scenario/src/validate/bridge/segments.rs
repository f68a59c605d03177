//! `[[bridge.segments]]`: stretches of the deck that cover it end to end.

use vbi::bridge::Segment;

use super::SECTION_HELP;
use super::sections::section_variation;
use crate::document::Ctx;
use crate::error::{ErrorKind, fmt_number};
use crate::raw::{RawSegment, S};
use crate::validate::{Lower, Quantity, Res, q};

const POSITION: Quantity = q("position along the deck", "m", Lower::NonNegative, 5.0e5);

/// The segments, checked to cover `[0, length]` in order without gaps or overlaps.
pub(super) fn segments(ctx: &Ctx, segs: S<Vec<S<RawSegment>>>, length: f64) -> Res<Vec<Segment>> {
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

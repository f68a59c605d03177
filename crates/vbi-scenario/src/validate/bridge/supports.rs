//! `bridge.bearing_stiffness` and `[[bridge.supports]]`.

use vbi::bridge::Support;

use crate::document::Ctx;
use crate::raw::RawBridge;
use crate::validate::{Lower, Quantity, Res, q};

const STIFFNESS: Quantity = q("support stiffness", "N/m", Lower::Positive, 1e15);
const ROTATIONAL: Quantity = q("rotational stiffness", "N·m/rad", Lower::Positive, 1e15);

/// The supports, left to right: one per span end.
pub(super) fn supports(ctx: &Ctx, raw: &RawBridge, n_spans: usize) -> Res<Vec<Support>> {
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

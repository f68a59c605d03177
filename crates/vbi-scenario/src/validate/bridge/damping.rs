//! `bridge.damping`: Rayleigh or modal ratios.

use std::ops::Range;

use vbi::bridge::DampingModel;

use crate::document::Ctx;
use crate::error::{ErrorKind, fmt_number};
use crate::raw::RawBridge;
use crate::validate::{Lower, Quantity, Res, q};

const RATIO: Quantity = q("damping ratio", "", Lower::NonNegative, 0.999_999);

/// The damping model of the first `modes` modes (default Rayleigh, 2 %).
pub(super) fn damping(ctx: &Ctx, raw: &RawBridge, modes: usize) -> Res<DampingModel> {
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

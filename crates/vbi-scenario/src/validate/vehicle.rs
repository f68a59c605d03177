//! `[vehicle]`: model, gravity and parameter overrides.

use vbi::vehicle::VehicleSpec;

use super::{Lower, Quantity, Res, q};
use crate::document::Ctx;
use crate::error::{ErrorKind, quoted_list, suggest};
use crate::raw::{RawVehicle, S};
use crate::vehicle_table::{ParameterKind, parameters_of};

const GRAVITY: Quantity = q("gravity", "m/s²", Lower::Positive, 100.0);

/// Default vehicle model.
pub(crate) const DEFAULT_MODEL: &str = "truck-5dof";

pub(crate) struct VehicleOut {
    pub spec: VehicleSpec,
    pub model: &'static str,
    pub gravity: f64,
    /// Overrides in name order, canonical names.
    pub parameters: Vec<(String, f64)>,
}

fn quantity_of(kind: ParameterKind) -> Quantity {
    let unit = kind.unit();
    match kind {
        ParameterKind::Mass => q("a mass", unit, Lower::Positive, 1e7),
        ParameterKind::Inertia => q("a pitch inertia", unit, Lower::Positive, 1e9),
        ParameterKind::Distance => q("a distance from the body centroid", unit, Lower::Positive, 100.0),
        ParameterKind::Stiffness => q("a stiffness", unit, Lower::Positive, 1e12),
        ParameterKind::Damping => q("a damping coefficient", unit, Lower::NonNegative, 1e10),
        ParameterKind::Force => q("a load", unit, Lower::Symmetric, 1e8),
    }
}

pub(crate) fn validate(ctx: &Ctx, raw: Option<S<RawVehicle>>) -> Res<VehicleOut> {
    let raw = raw.map(S::into_inner);
    let model_raw = raw.as_ref().and_then(|r| r.model.as_ref());
    let model: &'static str = ctx.word_or("vehicle.model", model_raw, &VehicleSpec::MODEL_NAMES, DEFAULT_MODEL)?;
    let gravity =
        ctx.num_or("vehicle.gravity", raw.as_ref().and_then(|r| r.gravity.as_ref()), vbi::STANDARD_GRAVITY, &GRAVITY)?;
    let allowed = parameters_of(model).unwrap_or(&[]);
    let names: Vec<&str> = allowed.iter().map(|(n, _)| *n).collect();
    let mut spec = VehicleSpec::with_defaults(model).ok_or_else(|| {
        ctx.error(ErrorKind::InvalidValue, "vehicle.model", None, format!("no defaults for model `{model}`"), "", None)
    })?;
    let mut parameters = Vec::new();
    if let Some(table) = raw.as_ref().and_then(|r| r.parameters.as_ref()) {
        for (name, value) in table.get_ref() {
            let n = name.get_ref().as_str();
            let path = format!("vehicle.parameters.{n}");
            let Some(&(canonical, kind)) = allowed.iter().find(|(a, _)| *a == n) else {
                let suggestion = suggest(n, names.iter().copied());
                let mut help = match suggestion {
                    Some(s) => format!("did you mean `{s}`? "),
                    None => String::new(),
                };
                help.push_str(&format!("parameters of \"{model}\": {}", quoted_list(&names)));
                return Err(ctx.error(
                    ErrorKind::UnknownKey,
                    &path,
                    Some(name.span()),
                    format!("unknown parameter `{path}` for vehicle model \"{model}\""),
                    match suggestion {
                        Some(s) => format!("unknown parameter; did you mean `{s}`?"),
                        None => "unknown parameter".to_string(),
                    },
                    Some(help),
                ));
            };
            let x = ctx.num(&path, value, &quantity_of(kind))?;
            spec.set_parameter(canonical, x)
                .map_err(|e| ctx.error(ErrorKind::InvalidValue, &path, Some(value.span()), e.to_string(), "", None))?;
            parameters.push((canonical.to_string(), x));
        }
    }
    Ok(VehicleOut { spec, model, gravity, parameters })
}

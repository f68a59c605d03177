//! `[vehicle]`: model, gravity and parameter overrides.

use vbi::vehicle::{ParameterKind, VehicleKind, VehicleSpec};

use std::ops::Range;

use vbi::model::{EntryState, LongitudinalForces};

use super::{Lower, Quantity, Res, Warnings, q};
use crate::document::Ctx;
use crate::error::{ErrorKind, quoted_list, suggest};
use crate::raw::{RawVehicle, S};
use crate::vehicle_table::MODELS;

const GRAVITY: Quantity = q("gravity", "m/s²", Lower::Positive, 100.0);
const SHARE: Quantity = q("the front axle's share of the longitudinal force", "", Lower::NonNegative, 1.0);

/// `vehicle.contact` words.
pub(crate) const CONTACTS: [&str; 2] = ["linear", "unilateral"];

/// `vehicle.entry_state` words.
pub(crate) const ENTRY_STATES: [&str; 2] = ["equilibrium", "stationary"];

/// Default vehicle model.
pub(crate) const DEFAULT_MODEL: VehicleKind = VehicleKind::Truck5Dof;

pub(crate) struct VehicleOut {
    pub spec: VehicleSpec,
    pub model: &'static str,
    pub gravity: f64,
    /// Overrides in name order, canonical names.
    pub parameters: Vec<(String, f64)>,
    /// Load transfer, slope terms and brake split (the surface offset is the bridge's).
    pub longitudinal: LongitudinalForces,
    /// `vehicle.entry_state`.
    pub entry: EntryState,
    /// Span of `vehicle.entry_state`, if given.
    pub entry_span: Option<Range<usize>>,
    /// `vehicle.contact`.
    pub contact: vbi::model::ContactModel,
    /// Span of `vehicle.contact`, if given.
    pub contact_span: Option<Range<usize>>,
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
        ParameterKind::Height => q("a height above the road", unit, Lower::Positive, 20.0),
    }
}

/// Whether load transfer is on by default for `model`: the models with a pitch DOF.
pub(crate) fn default_load_transfer(kind: VehicleKind) -> bool {
    matches!(kind, VehicleKind::Truck5Dof | VehicleKind::HalfCar)
}

pub(crate) fn validate(ctx: &Ctx, raw: Option<S<RawVehicle>>, warnings: &mut Warnings) -> Res<VehicleOut> {
    let raw = raw.map(S::into_inner);
    let model_raw = raw.as_ref().and_then(|r| r.model.as_ref());
    let kind = ctx.choice_or("vehicle.model", model_raw, &MODELS, DEFAULT_MODEL)?;
    let model = kind.name();
    let gravity =
        ctx.num_or("vehicle.gravity", raw.as_ref().and_then(|r| r.gravity.as_ref()), vbi::STANDARD_GRAVITY, &GRAVITY)?;
    let allowed = kind.parameters();
    let names: Vec<&str> = allowed.iter().map(|p| p.name).collect();
    let mut spec = kind.defaults();
    let mut parameters = Vec::new();
    if let Some(table) = raw.as_ref().and_then(|r| r.parameters.as_ref()) {
        for (name, value) in table.get_ref() {
            let n = name.get_ref().as_str();
            let path = format!("vehicle.parameters.{n}");
            let Some(info) = allowed.iter().find(|p| p.name == n) else {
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
            let x = ctx.num(&path, value, &quantity_of(info.kind))?;
            info.set(&mut spec, x);
            parameters.push((info.name.to_string(), x));
        }
    }
    let raw_ref = raw.as_ref();
    let load_transfer =
        raw_ref.and_then(|r| r.load_transfer.as_ref()).map(|b| *b.get_ref()).unwrap_or(default_load_transfer(kind));
    if let Some(flag) = raw_ref.and_then(|r| r.load_transfer.as_ref())
        && *flag.get_ref()
        && !default_load_transfer(kind)
    {
        warnings.push(
            ctx,
            "vehicle.load_transfer",
            Some(flag.span()),
            format!(
                "`vehicle.load_transfer` = true has no effect on \"{model}\": it has no pitch DOF, so no load moves"
            ),
            Some("load transfer acts through the body pitch of \"truck-5dof\" and \"half-car\"".into()),
        );
    }
    let slope_inertia = raw_ref.and_then(|r| r.slope_inertia.as_ref()).map(|b| *b.get_ref()).unwrap_or(false);
    let brake_front_share = match raw_ref.and_then(|r| r.brake_front_share.as_ref()) {
        Some(v) => {
            let share = ctx.num("vehicle.brake_front_share", v, &SHARE)?;
            if !matches!(kind, VehicleKind::Truck5Dof | VehicleKind::HalfCar) {
                return Err(ctx.conflict(
                    "vehicle.brake_front_share",
                    Some(v.span()),
                    format!("`vehicle.brake_front_share` needs a vehicle with two axles; \"{model}\" has one"),
                    "no second axle",
                    "leave it out: a single axle takes the whole longitudinal force".into(),
                ));
            }
            Some(share)
        }
        None => None,
    };
    let entry_raw = raw_ref.and_then(|r| r.entry_state.as_ref());
    let entry = match ctx.word_or("vehicle.entry_state", entry_raw, &ENTRY_STATES, "equilibrium")? {
        "stationary" => EntryState::Stationary,
        _ => EntryState::Equilibrium,
    };
    let contact_raw = raw_ref.and_then(|r| r.contact.as_ref());
    let contact = match ctx.word_or("vehicle.contact", contact_raw, &CONTACTS, "linear")? {
        "unilateral" => vbi::model::ContactModel::Unilateral,
        _ => vbi::model::ContactModel::Linear,
    };
    if contact == vbi::model::ContactModel::Unilateral && kind == VehicleKind::MovingForce {
        warnings.push(
            ctx,
            "vehicle.contact",
            contact_raw.map(|c| c.span()),
            "`vehicle.contact` = \"unilateral\" has no effect on a moving force: it has no tyre to leave the road"
                .into(),
            None,
        );
    }
    body_below_axles_warning(ctx, &spec, raw_ref, warnings);
    Ok(VehicleOut {
        spec,
        model,
        gravity,
        parameters,
        longitudinal: LongitudinalForces { load_transfer, slope_inertia, surface_offset: 0.0, brake_front_share },
        entry,
        entry_span: entry_raw.map(|e| e.span()),
        contact,
        contact_span: contact_raw.map(|c| c.span()),
    })
}

/// A body whose centre sits below an axle's is legal but unlikely (a warning names it).
fn body_below_axles_warning(ctx: &Ctx, spec: &VehicleSpec, raw: Option<&RawVehicle>, warnings: &mut Warnings) {
    let (body, axles): (&str, &[&str]) = match spec.kind() {
        VehicleKind::Truck5Dof | VehicleKind::HalfCar => ("hb", &["hf", "hr"]),
        VehicleKind::QuarterCar => ("hs", &["hu"]),
        _ => return,
    };
    let value = |name: &str| spec.parameters().iter().find(|p| p.name == name).and_then(|p| p.get(spec));
    let Some(hb) = value(body) else { return };
    for &axle in axles {
        let Some(ha) = value(axle) else { continue };
        if hb < ha {
            let span = raw
                .and_then(|r| r.parameters.as_ref())
                .and_then(|t| t.get_ref().iter().find(|(k, _)| k.get_ref() == body || k.get_ref() == axle))
                .map(|(_, v)| v.span());
            warnings.push(
                ctx,
                &format!("vehicle.parameters.{body}"),
                span,
                format!("the body's centre (`{body}` = {hb} m) sits below an axle (`{axle}` = {ha} m)"),
                Some("heights are of each mass's centre above the road, in m; check the values".into()),
            );
            return;
        }
    }
}

/// `vehicle.entry_state = "stationary"` needs a random road that starts in its own
/// stationary law (a smooth road is accepted: its stationary law is rest, the same as
/// equilibrium).
pub(crate) fn check_entry(
    ctx: &Ctx,
    entry: EntryState,
    span: Option<Range<usize>>,
    road: &crate::road::RoadSettings,
) -> Res<()> {
    use crate::road::{InitialState, RoadSettings};
    if entry != EntryState::Stationary {
        return Ok(());
    }
    match road {
        RoadSettings::Measured { .. } => Err(ctx.conflict(
            "vehicle.entry_state",
            span,
            "`vehicle.entry_state` = \"stationary\" needs a random road; a measured profile has no stationary law"
                .into(),
            "needs a random road",
            "use \"equilibrium\", or start the vehicle further up the approach (a negative `motion.start`) on a \
             profile that covers it"
                .into(),
        )),
        RoadSettings::Random(r) if r.road.initial == InitialState::Zero => Err(ctx.conflict(
            "vehicle.entry_state",
            span,
            "`vehicle.entry_state` = \"stationary\" contradicts `road.initial` = \"zero\": a vehicle in its \
             stationary state has driven over a stationary road"
                .into(),
            "conflicts with road.initial",
            "leave `road.initial` at \"stationary\", or use `entry_state = \"equilibrium\"`".into(),
        )),
        _ => Ok(()),
    }
}

/// `contact = "unilateral"` cannot go with `analysis = "covariance"` (a linear method).
pub(crate) fn check_contact(
    ctx: &Ctx,
    contact: vbi::model::ContactModel,
    span: Option<Range<usize>>,
    road: &crate::road::RoadSettings,
) -> Res<()> {
    use crate::road::{AnalysisMethod, RoadSettings};
    if contact == vbi::model::ContactModel::Unilateral
        && let RoadSettings::Random(r) = road
        && r.analysis == AnalysisMethod::Covariance
    {
        return Err(ctx.conflict(
            "vehicle.contact",
            span,
            "`vehicle.contact` = \"unilateral\" cannot be used with `road.analysis` = \"covariance\": covariance \
             propagation is linear and cannot represent a wheel leaving the road"
                .into(),
            "conflicts with road.analysis",
            "use Monte Carlo (`analysis = \"monte-carlo\"`, the default) for unilateral contact".into(),
        ));
    }
    Ok(())
}

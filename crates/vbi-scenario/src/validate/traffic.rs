//! `[[vehicles]]` and `[run]`: several vehicles (docs/traffic.md).
//!
//! Each entry is validated by the `[vehicle]` and `[motion]` validations, with its
//! keys named `vehicles[k].…` in the diagnostics (k counts the entries from 0, as in
//! the file). A `convoy = { count, spacing }` expands one entry into `count`
//! vehicles, one behind the other.

use toml::Spanned;
use vbi::model::{ContactModel, EntryState, LongitudinalForces};
use vbi::motion::{Motion, RunLength, SpeedLaw};
use vbi::traffic::Direction;
use vbi::vehicle::VehicleSpec;

use super::motion::{Travel, motion_along};
use super::{Lower, Quantity, Res, Warnings, q};
use crate::document::Ctx;
use crate::error::{ErrorKind, fmt_number};
use crate::raw::{RawMotion, RawRun, RawTrafficVehicle, RawVehicle, S};

const TIME: Quantity = q("time", "s", Lower::NonNegative, 1e5);
const DURATION: Quantity = q("duration", "s", Lower::Positive, 1e5);
const SPACING: Quantity = q("convoy spacing", "m", Lower::Positive, 1e4);
/// Most lanes.
const MAX_LANE: i64 = 100;
/// Most vehicles in one run (after convoys are expanded).
pub(crate) const MAX_VEHICLES: usize = 100;

/// One vehicle of `[[vehicles]]`, validated (a convoy gives several).
#[derive(Debug, Clone)]
pub struct TrafficEntrySpec {
    /// Name (`name`; default "vehicle k", k counting the vehicles from 1; a named
    /// convoy's vehicles are "name 1", "name 2", …).
    pub name: String,
    /// The vehicle model's scenario name (`model`, default "truck-5dof").
    pub model: String,
    /// The `parameters` overrides (name, value), sorted by name.
    pub parameters: Vec<(String, f64)>,
    /// The model with its overrides.
    pub spec: VehicleSpec,
    /// The speed law in the vehicle's travel coordinate u ([`vbi::traffic`]: u = x
    /// forward, u = L − x backward).
    pub motion: Motion,
    /// Lane (`lane`, ≥ 1, default 1).
    pub lane: u32,
    /// Direction (`motion.direction`, default forward).
    pub direction: Direction,
    /// Load transfer, slope terms and brake split of this vehicle.
    pub longitudinal: LongitudinalForces,
    /// Index of its `[[vehicles]]` entry (from 0).
    pub entry: usize,
}

pub(crate) struct TrafficOut {
    pub vehicles: Vec<TrafficEntrySpec>,
    pub run_length: RunLength,
    pub gravity: f64,
    pub contact: ContactModel,
    pub contact_span: Option<std::ops::Range<usize>>,
}

/// Validate `[[vehicles]]` (and `[run]`) on a deck of `deck_length` m.
pub(crate) fn validate(
    ctx: &Ctx,
    raw: S<Vec<S<RawTrafficVehicle>>>,
    run: Option<S<RawRun>>,
    deck_length: f64,
    warnings: &mut Warnings,
) -> Res<TrafficOut> {
    let list_span = raw.span();
    let entries = raw.into_inner();
    if entries.is_empty() {
        return Err(ctx.error(
            ErrorKind::InvalidValue,
            "vehicles",
            Some(list_span),
            "`vehicles` is empty: give at least one [[vehicles]] entry".to_string(),
            "no vehicle",
            None,
        ));
    }
    let run = run.map(S::into_inner);
    let free_vibration =
        ctx.num_or("run.free_vibration", run.as_ref().and_then(|r| r.free_vibration.as_ref()), 0.0, &TIME)?;
    // Absent: the default rule (vbi::motion::default_hold_after_stop), resolved by the model.
    let hold_after_stop =
        ctx.opt_num("run.hold_after_stop", run.as_ref().and_then(|r| r.hold_after_stop.as_ref()), &TIME)?;
    let duration_raw = run.as_ref().and_then(|r| r.duration.clone());
    let duration = ctx.opt_num("run.duration", duration_raw.as_ref(), &DURATION)?;
    let run_length = RunLength { free_vibration, hold_after_stop, duration };

    let mut vehicles: Vec<TrafficEntrySpec> = Vec::new();
    let mut shared: Option<(f64, ContactModel, Option<std::ops::Range<usize>>, usize)> = None;
    for (k, entry) in entries.into_iter().enumerate() {
        let prefix = format!("vehicles[{k}]");
        let entry_span = entry.span();
        let e = entry.into_inner();
        let scoped =
            ctx.renamed(vec![("motion".into(), format!("{prefix}.motion")), ("vehicle".into(), prefix.clone())]);
        if let Some(n) = &e.name {
            let v = n.get_ref();
            if v.trim().is_empty() || v.chars().count() > 100 || v.chars().any(char::is_control) || v.contains(':') {
                return Err(ctx.error(
                    ErrorKind::InvalidValue,
                    &format!("{prefix}.name"),
                    Some(n.span()),
                    format!("`{prefix}.name` = {v:?} is not allowed: a vehicle name has 1 to 100 printable characters, without `:`"),
                    "invalid name",
                    Some("the name labels the vehicle's columns and events, e.g. `name = \"truck A\"`".into()),
                ));
            }
        }
        let contact_span = e.contact.as_ref().map(|c| c.span());
        let raw_vehicle = RawVehicle {
            model: e.model,
            gravity: e.gravity,
            parameters: e.parameters,
            load_transfer: e.load_transfer,
            slope_inertia: e.slope_inertia,
            brake_front_share: e.brake_front_share,
            entry_state: e.entry_state,
            contact: e.contact,
        };
        let vehicle = super::vehicle::validate(&scoped, Some(Spanned::new(entry_span.clone(), raw_vehicle)), warnings)?;
        if vehicle.entry == EntryState::Stationary {
            return Err(ctx.error(
                ErrorKind::Conflict,
                &format!("{prefix}.entry_state"),
                vehicle.entry_span.clone(),
                format!(
                    "`{prefix}.entry_state` = \"stationary\" is not available with [[vehicles]]: every vehicle starts \
                     in static equilibrium"
                ),
                "not available with several vehicles",
                Some(
                    "remove it, and start the vehicles further back on the approach for a random steady state at entry"
                        .into(),
                ),
            ));
        }
        match &shared {
            None => shared = Some((vehicle.gravity, vehicle.contact, contact_span.clone(), k)),
            Some((gravity, contact, _, first)) => {
                if vehicle.contact != *contact {
                    return Err(ctx.conflict(
                        &format!("{prefix}.contact"),
                        contact_span.clone().or(Some(entry_span.clone())),
                        format!(
                            "`{prefix}.contact` = \"{}\" differs from `vehicles[{first}].contact` = \"{}\": one run has \
                             one tyre contact model",
                            vehicle.contact.name(),
                            contact.name()
                        ),
                        "differs from the first vehicle",
                        "give every vehicle the same `contact`".into(),
                    ));
                }
                if vehicle.gravity != *gravity {
                    return Err(ctx.conflict(
                        &format!("{prefix}.gravity"),
                        Some(entry_span.clone()),
                        format!(
                            "`{prefix}.gravity` = {} differs from `vehicles[{first}].gravity` = {}: one run has one gravity",
                            fmt_number(vehicle.gravity),
                            fmt_number(*gravity)
                        ),
                        "differs from the first vehicle",
                        "give every vehicle the same `gravity`, or none (9.81 m/s²)".into(),
                    ));
                }
            }
        }
        let lane = match &e.lane {
            Some(l) => ctx.int(&format!("{prefix}.lane"), l, 1, MAX_LANE, "lane")? as u32,
            None => 1,
        };
        let Some(raw_motion) = e.motion else {
            return Err(ctx.missing(
                &format!("{prefix}.motion"),
                Some(entry_span.clone()),
                format!("`{prefix}.motion` is required: at least `{prefix}.motion.initial_speed` (m/s)"),
                format!(
                    "add e.g. `motion = {{ initial_speed = 10.0 }}` to the entry (line {})",
                    ctx.line_of(entry_span.start)
                ),
            ));
        };
        let motion_span = raw_motion.span();
        let m = raw_motion.into_inner();
        for (key, value) in
            [("free_vibration", &m.free_vibration), ("hold_after_stop", &m.hold_after_stop), ("duration", &m.duration)]
        {
            if let Some(v) = value {
                return Err(ctx.error(
                    ErrorKind::InvalidValue,
                    &format!("{prefix}.motion.{key}"),
                    Some(v.span()),
                    format!(
                        "`{prefix}.motion.{key}` describes the run, not one vehicle: with [[vehicles]] it goes in [run]"
                    ),
                    "belongs in [run]",
                    Some(format!("write it as\n[run]\n{key} = {}", fmt_number(*v.get_ref()))),
                ));
            }
        }
        let direction = match &m.direction {
            None => Direction::Forward,
            Some(d) => match ctx.word(&format!("{prefix}.motion.direction"), d, &["forward", "backward"])? {
                "backward" => Direction::Backward,
                _ => Direction::Forward,
            },
        };
        let backward = direction == Direction::Backward;
        let travel = Travel { backward, default_start: if backward { deck_length } else { 0.0 } };
        let raw_motion = RawMotion {
            start: m.start,
            initial_speed: m.initial_speed,
            acceleration: m.acceleration,
            max_speed: m.max_speed,
            braking: m.braking,
            free_vibration: None,
            hold_after_stop: None,
            duration: duration_raw.clone(),
        };
        let (motion_x, _) = motion_along(&scoped, Some(Spanned::new(motion_span, raw_motion)), travel)?;
        let to_travel = |x: f64| if backward { deck_length - x } else { x };
        let law = match motion_x.law {
            SpeedLaw::Braking { position, deceleration, rise_time } => {
                SpeedLaw::Braking { position: to_travel(position), deceleration, rise_time }
            }
            other => other,
        };
        let motion = Motion { start: to_travel(motion_x.start), initial_speed: motion_x.initial_speed, law };

        let (count, spacing) = match &e.convoy {
            None => (1, 0.0),
            Some(c) => {
                let cspan = c.span();
                let c = c.get_ref();
                let count = match &c.count {
                    Some(n) => {
                        ctx.int(&format!("{prefix}.convoy.count"), n, 1, MAX_VEHICLES as i64, "vehicle count")? as usize
                    }
                    None => {
                        return Err(ctx.missing(
                            &format!("{prefix}.convoy.count"),
                            Some(cspan),
                            format!("`{prefix}.convoy.count` is required: the number of vehicles of the convoy"),
                            "e.g. `convoy = { count = 2, spacing = 15.0 }`".into(),
                        ));
                    }
                };
                let spacing = match &c.spacing {
                    Some(s) => ctx.num(&format!("{prefix}.convoy.spacing"), s, &SPACING)?,
                    None if count == 1 => 0.0,
                    None => {
                        return Err(ctx.missing(
                            &format!("{prefix}.convoy.spacing"),
                            Some(cspan),
                            format!(
                                "`{prefix}.convoy.spacing` is required: the distance from one front axle to the next, m"
                            ),
                            "e.g. `convoy = { count = 2, spacing = 15.0 }`".into(),
                        ));
                    }
                };
                if count > 1
                    && let Ok(model) = vehicle.spec.build()
                    && spacing < model.wheelbase() + vbi::traffic::MIN_GAP
                {
                    return Err(ctx.error(
                        ErrorKind::InvalidValue,
                        &format!("{prefix}.convoy.spacing"),
                        c.spacing.as_ref().map(|s| s.span()),
                        format!(
                            "`{prefix}.convoy.spacing` = {} m leaves less than {} m between one vehicle's last axle and \
                             the next one's front axle (the wheelbase is {} m): the vehicles would overlap",
                            fmt_number(spacing),
                            fmt_number(vbi::traffic::MIN_GAP),
                            fmt_number(model.wheelbase())
                        ),
                        "too close",
                        Some(format!("use a spacing of at least {} m", fmt_number(model.wheelbase() + vbi::traffic::MIN_GAP))),
                    ));
                }
                (count, spacing)
            }
        };
        for i in 0..count {
            let number = vehicles.len() + 1;
            let name = match (&e.name, count) {
                (Some(n), 1) => n.get_ref().clone(),
                (Some(n), _) => format!("{} {}", n.get_ref(), i + 1),
                (None, _) => format!("vehicle {number}"),
            };
            if let Some(other) = vehicles.iter().find(|v| v.name == name) {
                return Err(ctx.error(
                    ErrorKind::Conflict,
                    &format!("{prefix}.name"),
                    e.name.as_ref().map(|n| n.span()).or(Some(entry_span.clone())),
                    format!("two vehicles are named `{name}` (entries {} and {k}): names must differ", other.entry),
                    "duplicate name",
                    Some("give each entry its own `name`".into()),
                ));
            }
            let back = i as f64 * spacing;
            vehicles.push(TrafficEntrySpec {
                name,
                model: vehicle.model.to_string(),
                parameters: vehicle.parameters.clone(),
                spec: vehicle.spec.clone(),
                motion: Motion { start: motion.start - back, ..motion },
                lane,
                direction,
                longitudinal: vehicle.longitudinal,
                entry: k,
            });
        }
        if vehicles.len() > MAX_VEHICLES {
            return Err(ctx.error(
                ErrorKind::InvalidValue,
                &prefix,
                Some(entry_span.clone()),
                format!("[[vehicles]] gives more than {MAX_VEHICLES} vehicles"),
                "too many vehicles",
                None,
            ));
        }
        if let Some(w) = vehicles.iter().find(|w| w.lane == lane && w.direction != direction) {
            return Err(ctx.conflict(
                &format!("{prefix}.motion.direction"),
                m.direction.as_ref().map(|d| d.span()).or(Some(entry_span.clone())),
                format!(
                    "`{prefix}.motion.direction` = \"{}\": lane {lane} already has `{}` travelling {}, and a lane \
                     carries one direction",
                    direction.name(),
                    w.name,
                    w.direction.name()
                ),
                "other direction in the same lane",
                "put vehicles of the other direction in another `lane`".into(),
            ));
        }
    }
    let (gravity, contact, contact_span, _) = shared.unwrap_or((vbi::STANDARD_GRAVITY, ContactModel::Linear, None, 0));
    Ok(TrafficOut { vehicles, run_length, gravity, contact, contact_span })
}

//! `[motion]`, `[solver]` and `[output]`.

use vbi::model::{SolverSettings, StepKernel};
use vbi::motion::{Motion, RunLength, SpeedLaw};

use super::{Lower, Quantity, Res, Warnings, q};
use crate::document::Ctx;
use crate::error::{ErrorKind, fmt_number};
use crate::raw::{RawMotion, RawOutput, RawSolver, S};

const START: Quantity = q("start position", "m", Lower::Symmetric, 1e5);
const SPEED: Quantity = q("speed", "m/s", Lower::NonNegative, 200.0);
const MAX_SPEED: Quantity = q("speed cap", "m/s", Lower::Positive, 200.0);
const ACCELERATION: Quantity = q("acceleration", "m/s²", Lower::Symmetric, 50.0);
const BRAKE_POSITION: Quantity = q("braking position", "m", Lower::Symmetric, 1e5);
const DECELERATION: Quantity = q("deceleration", "m/s²", Lower::Positive, 50.0);
const RISE_TIME: Quantity = q("rise time", "s", Lower::NonNegative, 60.0);
const TIME: Quantity = q("time", "s", Lower::NonNegative, 1e5);
const DURATION: Quantity = q("duration", "s", Lower::Positive, 1e5);
const TIME_STEP: Quantity = q("time step", "s", Lower::Positive, 1.0)
    .because("a step above 1 s cannot follow any bridge vibration; the paper uses 0.005 s");
const BETA: Quantity = q("Newmark β", "", Lower::Positive, 10.0).because_low(
    "β = 0 (the explicit central-difference scheme) is not supported: the solver's implicit Newmark form \
     divides by β (its effective matrix would be singular at step 0); use a small β > 0 with a fine time step, \
     or the unconditionally stable β = 0.25",
);
const GAMMA: Quantity = q("Newmark γ", "", Lower::AtLeast(0.5), 10.0);

/// Braking deceleration when not given, m/s² (model notes §5).
pub(crate) const DEFAULT_DECELERATION: f64 = 5.0;
/// Braking rise time when not given, s (the middle of the paper's 0.6/0.3/0.0 s).
pub(crate) const DEFAULT_RISE_TIME: f64 = 0.3;
/// Most probes.
const MAX_PROBES: usize = 1000;

/// `[motion]` of the single-vehicle form.
pub(crate) fn motion(ctx: &Ctx, raw: Option<S<RawMotion>>) -> Res<(Motion, RunLength)> {
    motion_along(ctx, raw, Travel::FORWARD)
}

/// Which way a vehicle travels, for the validation of its motion.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Travel {
    /// The vehicle moves in −x (`vehicles[k].motion.direction = "backward"`).
    pub backward: bool,
    /// `start` when not given, m.
    pub default_start: f64,
}

impl Travel {
    pub const FORWARD: Travel = Travel { backward: false, default_start: 0.0 };
}

/// A motion table whose positions (`start`, `braking.position`) are x along the deck,
/// for a vehicle travelling as `travel` says; the result is in x too.
pub(crate) fn motion_along(ctx: &Ctx, raw: Option<S<RawMotion>>, travel: Travel) -> Res<(Motion, RunLength)> {
    let Some(raw) = raw else {
        return Err(ctx.missing(
            "motion",
            None,
            "the scenario has no [motion] table: at least `motion.initial_speed` (m/s) is required".into(),
            "add e.g.\n[motion]\ninitial_speed = 10.0".into(),
        ));
    };
    let span = raw.span();
    let raw = raw.into_inner();
    let start = ctx.num_or("motion.start", raw.start.as_ref(), travel.default_start, &START)?;
    let Some(v0) = &raw.initial_speed else {
        return Err(ctx.missing(
            "motion.initial_speed",
            Some(span),
            "`motion.initial_speed` is required: the speed at t = 0, m/s (≥ 0)".into(),
            "e.g. `initial_speed = 10.0` (36 km/h)".into(),
        ));
    };
    let initial_speed = ctx.num("motion.initial_speed", v0, &SPEED)?;
    let acceleration = ctx.opt_num("motion.acceleration", raw.acceleration.as_ref(), &ACCELERATION)?;
    let max_speed = ctx.opt_num("motion.max_speed", raw.max_speed.as_ref(), &MAX_SPEED)?;

    let law = match (&raw.braking, acceleration) {
        (Some(b), Some(_)) => {
            return Err(ctx.conflict(
                "motion.acceleration",
                raw.acceleration.as_ref().map(|a| a.span()),
                "`motion.acceleration` and `motion.braking` cannot both be given: a run has one speed law".into(),
                "conflicts with `motion.braking`",
                format!(
                    "keep `acceleration` for uniform acceleration from t = 0, or `braking` (line {}) for constant speed \
                     then braking",
                    ctx.line_of(b.span().start)
                ),
            ));
        }
        (Some(b), None) => {
            let bspan = b.span();
            let b = b.get_ref();
            if let Some(m) = &raw.max_speed {
                return Err(ctx.conflict(
                    "motion.max_speed",
                    Some(m.span()),
                    "`motion.max_speed` caps an acceleration; it has no meaning with `motion.braking`".into(),
                    "not used by braking",
                    "remove `max_speed`".into(),
                ));
            }
            let Some(p) = &b.position else {
                return Err(ctx.missing(
                    "motion.braking.position",
                    Some(bspan),
                    "`motion.braking.position` is required: the front-axle position where braking starts, m".into(),
                    "e.g. `braking = { position = 36.8, deceleration = 5.0, rise_time = 0.3 }`".into(),
                ));
            };
            let position = ctx.num("motion.braking.position", p, &BRAKE_POSITION)?;
            let deceleration = ctx.num_or(
                "motion.braking.deceleration",
                b.deceleration.as_ref(),
                DEFAULT_DECELERATION,
                &DECELERATION,
            )?;
            let rise_time =
                ctx.num_or("motion.braking.rise_time", b.rise_time.as_ref(), DEFAULT_RISE_TIME, &RISE_TIME)?;
            if initial_speed <= 0.0 {
                return Err(ctx.error(
                    ErrorKind::Conflict,
                    "motion.initial_speed",
                    Some(v0.span()),
                    "`motion.initial_speed` = 0 with `motion.braking`: a vehicle at rest never reaches the braking position"
                        .to_string(),
                    "must be > 0 to brake",
                    Some("give a positive `initial_speed` (m/s)".into()),
                ));
            }
            let behind = if travel.backward { position > start } else { position < start };
            if behind {
                return Err(ctx.conflict(
                    "motion.braking.position",
                    Some(p.span()),
                    format!(
                        "`motion.braking.position` = {} m is behind the start `motion.start` = {} m: braking would never \
                         begin",
                        fmt_number(position),
                        fmt_number(start)
                    ),
                    "behind the start",
                    if travel.backward {
                        "the vehicle moves in −x from `start` (direction = \"backward\"); put the braking position at \
                         a smaller x"
                            .into()
                    } else {
                        "the vehicle moves in +x from `start`; put the braking position ahead of it".into()
                    },
                ));
            }
            SpeedLaw::Braking { position, deceleration, rise_time }
        }
        (None, Some(a)) => {
            if let (Some(cap), Some(m)) = (max_speed, &raw.max_speed) {
                if a <= 0.0 {
                    return Err(ctx.conflict(
                        "motion.max_speed",
                        Some(m.span()),
                        format!(
                            "`motion.max_speed` caps a positive acceleration, but `motion.acceleration` = {}",
                            fmt_number(a)
                        ),
                        "no effect",
                        "remove `max_speed`, or give a positive `acceleration`".into(),
                    ));
                }
                if cap < initial_speed {
                    return Err(ctx.conflict(
                        "motion.max_speed",
                        Some(m.span()),
                        format!(
                            "`motion.max_speed` = {} m/s is below `motion.initial_speed` = {} m/s",
                            fmt_number(cap),
                            fmt_number(initial_speed)
                        ),
                        "below the initial speed",
                        "the cap must be at least the initial speed".into(),
                    ));
                }
            }
            SpeedLaw::Uniform { acceleration: a, max_speed }
        }
        (None, None) => {
            if let Some(m) = &raw.max_speed {
                return Err(ctx.conflict(
                    "motion.max_speed",
                    Some(m.span()),
                    "`motion.max_speed` caps an acceleration, but `motion.acceleration` is not given".into(),
                    "no acceleration to cap",
                    "give `acceleration` (m/s²), or remove `max_speed`".into(),
                ));
            }
            SpeedLaw::Constant
        }
    };

    let free_vibration = ctx.num_or("motion.free_vibration", raw.free_vibration.as_ref(), 0.0, &TIME)?;
    // Absent: the default rule (vbi::motion::default_hold_after_stop), resolved by the model.
    let hold_after_stop = ctx.opt_num("motion.hold_after_stop", raw.hold_after_stop.as_ref(), &TIME)?;
    let duration = ctx.opt_num("motion.duration", raw.duration.as_ref(), &DURATION)?;

    let moves = initial_speed > 0.0 || acceleration.is_some_and(|a| a > 0.0);
    if !moves && duration.is_none() {
        return Err(ctx.error(
            ErrorKind::Conflict,
            "motion.initial_speed",
            Some(v0.span()),
            format!(
                "`motion.initial_speed` = 0 {}: the vehicle never moves and the run would never end",
                match acceleration {
                    Some(a) => format!("with `motion.acceleration` = {}", fmt_number(a)),
                    None => "without an acceleration".to_string(),
                }
            ),
            "vehicle never moves",
            Some("give a positive `initial_speed` or `acceleration`, or a `duration` (s) for a parked vehicle".into()),
        ));
    }
    Ok((Motion { start, initial_speed, law }, RunLength { free_vibration, hold_after_stop, duration }))
}

/// The words of `solver.kernel`.
const KERNELS: [(&str, StepKernel); 3] =
    [("auto", StepKernel::Auto), ("dense", StepKernel::Dense), ("modal", StepKernel::Modal)];

pub(crate) fn solver(ctx: &Ctx, raw: Option<S<RawSolver>>, warnings: &mut Warnings) -> Res<SolverSettings> {
    let defaults = SolverSettings::default();
    let Some(raw) = raw else { return Ok(defaults) };
    let raw = raw.into_inner();
    let time_step = ctx.num_or("solver.time_step", raw.time_step.as_ref(), defaults.time_step, &TIME_STEP)?;
    if let Some(g) = &raw.gamma
        && g.get_ref().is_finite()
        && *g.get_ref() < 0.5
    {
        return Err(ctx.error(
            ErrorKind::InvalidValue,
            "solver.gamma",
            Some(g.span()),
            format!(
                "`solver.gamma` = {} is out of range: Newmark γ must be ≥ 0.5 (γ < 1/2 adds negative numerical \
                 damping and the solution grows without bound)",
                fmt_number(*g.get_ref())
            ),
            "must be ≥ 0.5",
            Some("use γ = 0.5 (the default, no numerical damping) or slightly more to damp high modes".into()),
        ));
    }
    let gamma = ctx.num_or("solver.gamma", raw.gamma.as_ref(), defaults.gamma, &GAMMA)?;
    let beta = ctx.num_or("solver.beta", raw.beta.as_ref(), defaults.beta, &BETA)?;
    let limit = 0.25 * (0.5 + gamma) * (0.5 + gamma);
    if beta < limit - 1e-12 {
        warnings.push(
            ctx,
            "solver.beta",
            raw.beta.as_ref().map(|b| b.span()),
            format!(
                "`solver.beta` = {} is below ¼(½ + γ)² = {}: Newmark is then only conditionally stable",
                fmt_number(beta),
                fmt_number(limit)
            ),
            Some("the time step must then resolve the highest kept bridge and vehicle frequencies; β = 0.25, γ = 0.5 is unconditionally stable".into()),
        );
    }
    let kernel = ctx.choice_or("solver.kernel", raw.kernel.as_ref(), &KERNELS, defaults.kernel)?;
    Ok(SolverSettings { time_step, beta, gamma, kernel })
}

pub(crate) fn probes(ctx: &Ctx, raw: Option<S<RawOutput>>, spans: &[f64], length: f64) -> Res<Vec<f64>> {
    let Some(list) = raw.and_then(|r| r.into_inner().probes) else {
        // Mid-span of each span.
        let mut start = 0.0;
        return Ok(spans
            .iter()
            .map(|&l| {
                let mid = start + 0.5 * l;
                start += l;
                mid
            })
            .collect());
    };
    let n = list.get_ref().len();
    if n == 0 || n > MAX_PROBES {
        return Err(ctx.error(
            ErrorKind::InvalidValue,
            "output.probes",
            Some(list.span()),
            format!("`output.probes` has {n} entries: give from 1 to {MAX_PROBES} positions along the deck (m)"),
            if n == 0 { "empty" } else { "too many probes" },
            Some("omit `probes` to record at mid-span of each span".into()),
        ));
    }
    let on_deck = q("probe position", "m", Lower::NonNegative, length);
    let mut out = Vec::with_capacity(n);
    for (k, p) in list.get_ref().iter().enumerate() {
        let path = format!("output.probes[{k}]");
        let x = *p.get_ref();
        if x.is_finite() && !(0.0..=length).contains(&x) {
            return Err(ctx.error(
                ErrorKind::InvalidValue,
                &path,
                Some(p.span()),
                format!(
                    "`{path}` = {} m is off the deck: probes must lie in [0, {}] m (the deck length is the sum of \
                     `bridge.spans`)",
                    fmt_number(x),
                    fmt_number(length)
                ),
                "off the deck",
                Some("x is measured from the left end of the deck".into()),
            ));
        }
        out.push(ctx.num(&path, p, &on_deck)?);
    }
    Ok(out)
}

//! The vehicle's state when the run starts (model notes §5b, docs/vehicle.md §4).
//!
//! - [`EntryState::Equilibrium`] (the default): the vehicle rests in static equilibrium
//!   on the road under its wheels, the bridge at rest.
//! - [`EntryState::Stationary`]: the vehicle arrives in the stationary random response
//!   of driving at the initial speed v0 on the rigid rough road, jointly with the road.
//!   The bridge is at rest, as it is for a vehicle that comes from the approach.
//!   - For the time-domain inputs with the Padé trailing wheels the road is a finite
//!     Markov filter whose state at t = 0 is fixed by the wheel inputs r(0). The joint
//!     law of (vehicle displacement, vehicle velocity, filter state) is the solution of
//!     the *discrete* Lyapunov equation `P = T·P·Tᵀ + G·Q·Gᵀ` of the very Newmark step
//!     the simulation takes (the vehicle alone on a rigid road, the filter's exact step
//!     over v0·dt), solved by doubling. Each sample draws its vehicle state from the
//!     conditional law given its own r(0), from a stream of its own (seed, sample), so
//!     the road values are those of an equilibrium start.
//!   - For the spatial input, and the exact trailing wheels, the road has no finite
//!     Markov state in the wheel inputs at t = 0: the vehicle makes a short **run-up**
//!     on the same random road, at constant speed v0 on a rigid road, before t = 0,
//!     and starts it from the stationary law of the road's **delay line**
//!     ([`crate::road::DelayLine`]): at steps of v0·dt the front wheel's input is the
//!     exactly discretized OU process, and a wheel l behind reads it l/(v0·dt) steps
//!     earlier (linear interpolation between the two nearest steps), so the state
//!     `[f_n, f_{n−1}, …]` of the front wheel's last ⌈l/(v0·dt)⌉ + 1 inputs is Markov.
//!     The joint law of the vehicle and that state is the same discrete Lyapunov
//!     solution as above ([`stationary_joint`]); each sample draws its vehicle state
//!     from it conditioned on the inputs the state fixes — the front wheel's input at
//!     the run-up's first point and each trailing wheel's inputs until it reaches the
//!     front wheel's starting point (the road between the axles, which the generated
//!     profile contains) — and the run-up then drives over exactly that stretch, one
//!     wheelbase (0.42 s, 84 steps for the paper's truck at 10 m/s). The law is exact
//!     for `trailing = "exact"` at constant speed, and for the spatial profile up to
//!     where the wheels fall between its grid points and how its slope gives the rate.
//!     Measured on Example 1 (truck, class C, 10 m/s; `entry_state.rs`): mean I at
//!     20 000 samples within 0.03 (spatial) and 0.08 (exact trailing) combined SE of the
//!     long run-up below, the entry covariance within 2.9 SE per entry (4000 samples),
//!     at 1.2× the CPU time of an equilibrium start (was 11×).
//!   - Where the road is not such a process (the spatial power-law spectrum, the tyre
//!     patch) or the delay line would exceed [`crate::road::inputs::MAX_DELAY_LINE`]
//!     states (a long vehicle at a crawl), the run-up starts from equilibrium and lasts
//!     until the covariance of the vehicle state at t = 0 is stationary to
//!     [`RUN_UP_TOLERANCE`]: the departure of the start from the stationary law decays
//!     as e^{−decay·t} in amplitude, so its covariance as e^{−2·decay·t}, and
//!     T = ln(1/tolerance)/(2·decay) with decay the smallest −Re λ of the vehicle on a
//!     rigid road (0.096 1/s for the paper's truck: T = 36 s, 360 m at 10 m/s).
//!   - A deterministic road (smooth) is its own stationary state: the start is the
//!     equilibrium one. A vehicle at rest (v0 = 0) likewise.

use nalgebra::DMatrix;
use rand::RngExt;
use rand_distr::StandardNormal;

use crate::error::VbiError;
use crate::model::{EntryState, Model};
use crate::road::inputs::lower_cholesky;
use crate::road::{DelayLine, EntryRoad, MarkovRoad, PreparedInputs, WheelInputGenerator, WheelSchedule, sample_rng};
use crate::solve::{NewmarkCoefficients, RigidRoadStep, StepPlan};

/// A run-up from equilibrium (no delay line) lasts until what is left of the
/// equilibrium start in the covariance of the vehicle state is this fraction of it:
/// e^{−2·decay·T} = 1e-3.
pub const RUN_UP_TOLERANCE: f64 = 1e-3;

/// Most time steps of a run-up.
pub const MAX_RUN_UP_STEPS: usize = 2_000_000;

/// Key mixed into the seed for the entry draws, so that they never share a stream with
/// the road's (seed, sample) stream.
const ENTRY_STREAM_KEY: u64 = 0x656e_7472_795f_7374;

/// A vehicle state that departs from the equilibrium start: the displacement's
/// departure from the equilibrium on r(0), and the velocity (vehicle DOFs only; the
/// bridge is at rest).
#[derive(Debug, Clone, PartialEq)]
pub struct EntryDeparture {
    /// Vehicle displacement minus the equilibrium displacement on r(0), m or rad.
    pub displacement: Vec<f64>,
    /// Vehicle velocity, m/s or rad/s.
    pub velocity: Vec<f64>,
}

/// How the entry state is obtained, shared by every sample of a run.
#[derive(Debug, Clone)]
pub struct Entry {
    kind: EntryKind,
}

#[derive(Debug, Clone)]
enum EntryKind {
    Equilibrium,
    Conditional(Conditional),
    RunUp(Box<RunUp>),
}

/// The stationary law conditioned on the wheel inputs at t = 0.
#[derive(Debug, Clone)]
struct Conditional {
    nv: usize,
    nw: usize,
    seed: u64,
    /// E[(δu, u̇) | r(0)] = mean·r(0), `2nv × nw` row-major.
    mean: Vec<f64>,
    /// Lower Cholesky factor of the conditional covariance, `2nv × 2nv`.
    factor: Vec<f64>,
    /// The joint stationary covariance of (u, u̇) (unconditional), `2nv × 2nv`, m², for
    /// checks.
    covariance: Vec<f64>,
}

/// A run-up on a rigid road before t = 0.
#[derive(Debug, Clone)]
struct RunUp {
    /// The run-up's points followed by the plan's: what the inputs are generated over.
    schedule: WheelSchedule,
    /// Run-up steps; the plan's point 0 is point `steps` of `schedule`.
    steps: usize,
    step: RigidRoadStep,
    /// Equilibrium displacement per unit r (vehicle rows), `nv × nw`.
    equilibrium: Vec<f64>,
    c: NewmarkCoefficients,
    /// The law the run-up starts from: the stationary law on the road's delay line
    /// conditioned on the wheel inputs it fixes (`None`: equilibrium).
    start: Option<WindowLaw>,
}

/// One sample's wheel inputs over the plan's points (elevation m, rate m/s;
/// `[point][wheel]`) and its departure from the equilibrium start (`None` for it).
pub type SampleInputs = (Vec<f64>, Vec<f64>, Option<EntryDeparture>);

impl Entry {
    /// The entry of `model` on `plan` under the road of `generator`.
    pub fn new(model: &Model, plan: &StepPlan, generator: &dyn WheelInputGenerator) -> Result<Entry, VbiError> {
        let v0 = plan.schedule.speed.first().copied().unwrap_or(0.0);
        if model.entry == EntryState::Equilibrium || plan.vehicle_dofs == 0 || v0 <= 0.0 {
            return Ok(Entry { kind: EntryKind::Equilibrium });
        }
        if model.traffic.is_some() {
            return Err(VbiError::Vehicle(
                "a stationary entry state is not available with several vehicles ([[vehicles]]): each vehicle \
                 starts in static equilibrium (entry_state = \"equilibrium\"); start them further back on the \
                 approach for a random steady state at entry"
                    .into(),
            ));
        }
        let kind = match generator.stationary_entry(&plan.schedule)? {
            EntryRoad::Deterministic => EntryKind::Equilibrium,
            EntryRoad::Markov(law) => EntryKind::Conditional(Conditional::of_road(model, plan, &law)?),
            EntryRoad::RunUp { delay_line } => {
                EntryKind::RunUp(Box::new(RunUp::new(model, plan, delay_line.as_ref())?))
            }
        };
        Ok(Entry { kind })
    }

    /// The equilibrium start.
    pub fn equilibrium() -> Entry {
        Entry { kind: EntryKind::Equilibrium }
    }

    /// True unless the start is the equilibrium one.
    pub fn is_random(&self) -> bool {
        !matches!(self.kind, EntryKind::Equilibrium)
    }

    /// Run-up steps before t = 0 (0 without a run-up).
    pub fn run_up_steps(&self) -> usize {
        match &self.kind {
            EntryKind::RunUp(r) => r.steps,
            _ => 0,
        }
    }

    /// Length of the run-up, m (0 without one).
    pub fn run_up_length(&self) -> f64 {
        match &self.kind {
            EntryKind::RunUp(r) => r.schedule.front_position[r.steps] - r.schedule.front_position[0],
            _ => 0.0,
        }
    }

    /// The joint stationary covariance of the vehicle's (displacement, velocity) at
    /// t = 0, `2·vehicle_dofs` square, row-major (the conditional-law entry only).
    pub fn stationary_covariance(&self) -> Option<&[f64]> {
        match &self.kind {
            EntryKind::Conditional(c) => Some(&c.covariance),
            _ => None,
        }
    }

    /// The schedule the wheel inputs are generated over: the plan's, or the run-up's
    /// points followed by the plan's.
    pub fn input_schedule<'a>(&'a self, plan: &'a StepPlan) -> &'a WheelSchedule {
        match &self.kind {
            EntryKind::RunUp(r) => &r.schedule,
            _ => &plan.schedule,
        }
    }

    /// Wheel inputs of sample `sample` over the plan's points, and its departure from
    /// the equilibrium start (`None` for the equilibrium start).
    pub fn sample(&self, plan: &StepPlan, inputs: &dyn PreparedInputs, sample: u64) -> Result<SampleInputs, VbiError> {
        let nw = plan.wheels();
        let total = self.input_schedule(plan).point_count() * nw;
        let (mut elevation, mut rate) = (vec![0.0; total], vec![0.0; total]);
        inputs.fill(sample, &mut elevation, &mut rate)?;
        let skip = self.run_up_steps() * nw;
        let mut departure =
            EntryDeparture { displacement: vec![0.0; plan.vehicle_dofs], velocity: vec![0.0; plan.vehicle_dofs] };
        let random = self.departures(&elevation, &rate, 1, 1, sample, |_, u, v| {
            departure.displacement.copy_from_slice(u);
            departure.velocity.copy_from_slice(v);
        });
        let main_e = elevation.split_off(skip);
        let main_r = rate.split_off(skip);
        Ok((main_e, main_r, random.then_some(departure)))
    }

    /// Departures of `count` samples `first..` whose inputs over [`Self::input_schedule`]
    /// are laid out `[point][wheel][lane]` with `stride` lanes; `visit(lane, δu, u̇)` is
    /// called for each. Returns false (and calls nothing) for the equilibrium start.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn departures(
        &self,
        elevation: &[f64],
        rate: &[f64],
        count: usize,
        stride: usize,
        first: u64,
        mut visit: impl FnMut(usize, &[f64], &[f64]),
    ) -> bool {
        match &self.kind {
            EntryKind::Equilibrium => false,
            EntryKind::Conditional(c) => {
                let n2 = 2 * c.nv;
                let (mut xi, mut y) = (vec![0.0; n2], vec![0.0; n2]);
                for lane in 0..count {
                    c.draw(&elevation[lane..], stride, first + lane as u64, &mut xi, &mut y);
                    visit(lane, &y[..c.nv], &y[c.nv..]);
                }
                true
            }
            EntryKind::RunUp(r) => {
                r.integrate(elevation, rate, count, stride, first, &mut visit);
                true
            }
        }
    }
}

impl Conditional {
    /// The stationary law of the vehicle on a rigid road jointly with the filter `law`,
    /// conditioned on the wheel inputs.
    fn of_road(model: &Model, plan: &StepPlan, law: &MarkovRoad) -> Result<Self, VbiError> {
        let step = plan.rigid_road_step(model)?;
        let d = law.transition.len().isqrt();
        let joint = stationary_joint(&step, &plan.coefficients, &law.transition, &law.noise, &law.output, d)?;
        Conditional::new(plan, &joint, &law.output, d, law.seed)
    }

    /// Draw the departure `y = (δu, u̇)` (`2nv`) of sample `sample` given its wheel
    /// inputs `elevation[j·stride]` (wheel j), with `xi` (`2nv`) as scratch.
    fn draw(&self, elevation: &[f64], stride: usize, sample: u64, xi: &mut [f64], y: &mut [f64]) {
        let n2 = 2 * self.nv;
        let mut rng = sample_rng(self.seed ^ ENTRY_STREAM_KEY, sample);
        for x in xi.iter_mut() {
            *x = rng.sample(StandardNormal);
        }
        for (i, out) in y.iter_mut().enumerate().take(n2) {
            let mut s = 0.0;
            for j in 0..self.nw {
                s += self.mean[i * self.nw + j] * elevation[j * stride];
            }
            for (k, x) in xi.iter().enumerate().take(i + 1) {
                s += self.factor[i * n2 + k] * x;
            }
            *out = s;
        }
    }

    /// From the joint stationary covariance of [u, u̇, ü, x] (`3nv + d` square).
    fn new(plan: &StepPlan, joint: &DMatrix<f64>, output: &[f64], d: usize, seed: u64) -> Result<Self, VbiError> {
        let nv = plan.vehicle_dofs;
        let nw = plan.wheels();
        let n2 = 2 * nv;
        let x0 = 3 * nv;
        // y = [u, u̇] (vehicle), x the filter state; Σ_yy, Σ_yx, Σ_xx.
        // The joint state is [u, u̇, ü, x]: y = (u, u̇) is its first 2nv entries.
        let syy = DMatrix::from_fn(n2, n2, |i, k| joint[(i, k)]);
        let syx = DMatrix::from_fn(n2, d, |i, m| joint[(i, x0 + m)]);
        let sxx = DMatrix::from_fn(d, d, |m, l| joint[(x0 + m, x0 + l)]);
        let sxx_inverse = sxx
            .clone()
            .try_inverse()
            .ok_or_else(|| VbiError::Road("the road filter's stationary covariance is singular".into()))?;
        let gain = &syx * &sxx_inverse;
        let conditional = &syy - &gain * syx.transpose();
        // x from r: every filter state is read off a wheel that sees it (x = G·r).
        let h = DMatrix::from_row_slice(nw, d, output);
        let g = h.clone().pseudo_inverse(1e-12).map_err(|e| VbiError::Road(format!("road output map: {e}")))?;
        // Departure: δu = u − E_v·r with E_v the equilibrium displacement per unit r.
        let equilibrium = DMatrix::from_fn(nv, nw, |i, j| plan.initial_from_elevation[i * nw + j]);
        let mut mean = &gain * &g;
        for i in 0..nv {
            for j in 0..nw {
                mean[(i, j)] -= equilibrium[(i, j)];
            }
        }
        let conditional_rows: Vec<f64> = (0..n2)
            .flat_map(|i| (0..n2).map(move |k| (i, k)))
            .map(|(i, k)| 0.5 * (conditional[(i, k)] + conditional[(k, i)]))
            .collect();
        let mut factor = vec![0.0; n2 * n2];
        lower_cholesky(&conditional_rows, n2, &mut factor);
        let mean_rows = (0..n2).flat_map(|i| (0..nw).map(move |j| (i, j))).map(|(i, j)| mean[(i, j)]).collect();
        let covariance = (0..n2).flat_map(|i| (0..n2).map(move |k| (i, k))).map(|(i, k)| syy[(i, k)]).collect();
        if [&mean, &conditional].iter().any(|m| m.iter().any(|v| !v.is_finite())) {
            return Err(VbiError::Road("the stationary entry law is not finite".into()));
        }
        Ok(Self { nv, nw, seed, mean: mean_rows, factor, covariance })
    }
}

/// The joint stationary covariance of `[u, u̇, ü, x]` (vehicle alone on a rigid road,
/// `3·nv + d` square) for the Newmark step `step` driven by the filter
/// `x₊ = F·x + ε` (ε ~ N(0, Q); `transition` = F, `noise` = Q, both `d × d`
/// row-major), with wheel inputs r = H·x (`output` = H, `wheels × d`) and rates
/// `ṙ₊ = H·(x₊ − x)/dt` (the time-domain generators' backward difference).
///
/// Solves `P = T·P·Tᵀ + W` by doubling (`P ← P + A·P·Aᵀ`, `A ← A²`), which converges
/// quadratically when every eigenvalue of T is inside the unit circle; an undamped
/// vehicle (eigenvalues on the circle) has no stationary law and gives an error.
pub fn stationary_joint(
    step: &RigidRoadStep,
    c: &NewmarkCoefficients,
    transition: &[f64],
    noise: &[f64],
    output: &[f64],
    d: usize,
) -> Result<DMatrix<f64>, VbiError> {
    let nv = step.dofs;
    let nw = step.wheels;
    let n = 3 * nv + d;
    let f = DMatrix::from_row_slice(d, d, transition);
    let q = DMatrix::from_row_slice(d, d, noise);
    let h = DMatrix::from_row_slice(nw, d, output);
    let we = DMatrix::from_row_slice(nv, nw, &step.from_elevation);
    let wr = DMatrix::from_row_slice(nv, nw, &step.from_elevation_rate);
    let wn = &we * &h + &wr * &h / c.dt;
    let filter_block = &wn * &f - &wr * &h / c.dt;
    let mut t = DMatrix::zeros(n, n);
    let mut g = DMatrix::zeros(n, d);
    let (u, v, a, x) = (0, nv, 2 * nv, 3 * nv);
    for i in 0..nv {
        for k in 0..nv {
            t[(u + i, u + k)] = step.from_displacement[i * nv + k];
            t[(u + i, v + k)] = step.from_velocity[i * nv + k];
            t[(u + i, a + k)] = step.from_acceleration[i * nv + k];
        }
        for m in 0..d {
            t[(u + i, x + m)] = filter_block[(i, m)];
            g[(u + i, m)] = wn[(i, m)];
        }
    }
    // ü₊ = a0·(u₊ − u) − a2·u̇ − a3·ü;  u̇₊ = u̇ + a6·ü + a7·ü₊.
    for i in 0..nv {
        for col in 0..n {
            t[(a + i, col)] = c.a0 * t[(u + i, col)];
        }
        t[(a + i, u + i)] -= c.a0;
        t[(a + i, v + i)] -= c.a2;
        t[(a + i, a + i)] -= c.a3;
        for m in 0..d {
            g[(a + i, m)] = c.a0 * g[(u + i, m)];
        }
        for col in 0..n {
            t[(v + i, col)] = c.a7 * t[(a + i, col)];
        }
        t[(v + i, v + i)] += 1.0;
        t[(v + i, a + i)] += c.a6;
        for m in 0..d {
            g[(v + i, m)] = c.a7 * g[(a + i, m)];
        }
    }
    for m in 0..d {
        for l in 0..d {
            t[(x + m, x + l)] = f[(m, l)];
        }
        g[(x + m, m)] = 1.0;
    }
    let mut p = &g * &q * g.transpose();
    let mut power = t;
    for _ in 0..64 {
        let next = &p + &power * &p * power.transpose();
        power = &power * &power;
        let change = (&next - &p).amax();
        p = next;
        if power.amax() < 1e-14 || change <= 1e-15 * p.amax() {
            if power.amax() > 1.0 {
                break;
            }
            p = (&p + p.transpose()) * 0.5;
            if p.iter().any(|v| !v.is_finite()) {
                break;
            }
            return Ok(p);
        }
    }
    Err(VbiError::Vehicle(
        "the vehicle has no stationary random state on a rigid road (its response does not decay: give the \
         suspension or the tyres some damping, or use entry_state = \"equilibrium\")"
            .into(),
    ))
}

impl RunUp {
    fn new(model: &Model, plan: &StepPlan, delay_line: Option<&DelayLine>) -> Result<Self, VbiError> {
        let step = plan.rigid_road_step(model)?;
        let nv = step.dofs;
        let nw = step.wheels;
        let decay = slowest_decay_rate(model)?;
        let dt = plan.coefficients.dt;
        let start = delay_line.map(|line| WindowLaw::new(plan, &step, line)).transpose()?;
        // From the delay line's law, the run-up only has to cover the inputs it is
        // conditioned on; from equilibrium, it lasts until the start is forgotten.
        let steps_f = match &start {
            Some(law) => law.window as f64,
            None => (-RUN_UP_TOLERANCE.ln() / (2.0 * decay) / dt).ceil(),
        };
        if !(steps_f.is_finite() && steps_f <= MAX_RUN_UP_STEPS as f64) {
            return Err(VbiError::TooLarge(format!(
                "the run-up of a stationary entry needs {steps_f:.3e} steps of {dt} s (the slowest vehicle \
                 transient decays at {decay:.3e} 1/s); the limit is {MAX_RUN_UP_STEPS}"
            )));
        }
        let steps = steps_f.max(1.0) as usize;
        let main = &plan.schedule;
        let v0 = main.speed[0];
        let entry_position = main.front_position[0];
        let points = steps + main.point_count();
        let mut schedule = WheelSchedule {
            time_step: dt,
            times: Vec::with_capacity(points),
            front_position: Vec::with_capacity(points),
            speed: Vec::with_capacity(points),
            acceleration: Vec::with_capacity(points),
            wheel_offsets: main.wheel_offsets.clone(),
            vehicles: Vec::new(),
            wheel_vehicle: Vec::new(),
        };
        for n in 0..steps {
            let back = (steps - n) as f64 * dt;
            schedule.times.push(-back);
            schedule.front_position.push(entry_position - v0 * back);
            schedule.speed.push(v0);
            schedule.acceleration.push(0.0);
        }
        schedule.times.extend_from_slice(&main.times);
        schedule.front_position.extend_from_slice(&main.front_position);
        schedule.speed.extend_from_slice(&main.speed);
        schedule.acceleration.extend_from_slice(&main.acceleration);
        let equilibrium = (0..nv)
            .flat_map(|i| (0..nw).map(move |j| (i, j)))
            .map(|(i, j)| plan.initial_from_elevation[i * nw + j])
            .collect();
        Ok(Self { schedule, steps, step, equilibrium, c: plan.coefficients, start })
    }

    /// Integrate `count` lanes from equilibrium at the run-up's first point to the
    /// plan's point 0 (inputs `[point][wheel][lane]`, `stride` lanes).
    fn integrate(
        &self,
        elevation: &[f64],
        rate: &[f64],
        count: usize,
        stride: usize,
        first: u64,
        visit: &mut impl FnMut(usize, &[f64], &[f64]),
    ) {
        let nv = self.step.dofs;
        let nw = self.step.wheels;
        let c = &self.c;
        let s = &self.step;
        let lanes = count;
        let at = |buffer: &[f64], n: usize, j: usize, lane: usize| buffer[(n * nw + j) * stride + lane];
        // [dof][lane]
        let mut u = vec![0.0; nv * lanes];
        let mut v = vec![0.0; nv * lanes];
        let mut a = vec![0.0; nv * lanes];
        let mut un = vec![0.0; nv * lanes];
        for i in 0..nv {
            for lane in 0..lanes {
                let mut x = 0.0;
                for j in 0..nw {
                    x += self.equilibrium[i * nw + j] * at(elevation, 0, j, lane);
                }
                u[i * lanes + lane] = x;
            }
        }
        if let Some(law) = &self.start {
            let (mut xi, mut y) = (vec![0.0; 2 * nv], vec![0.0; 2 * nv]);
            for lane in 0..lanes {
                law.draw(&elevation[lane..], stride, first + lane as u64, &mut xi, &mut y);
                for i in 0..nv {
                    u[i * lanes + lane] += y[i];
                    v[i * lanes + lane] = y[nv + i];
                }
            }
        }
        let accelerate = |u: &[f64], v: &[f64], n: usize, a: &mut [f64]| {
            for i in 0..nv {
                for lane in 0..lanes {
                    let mut x = 0.0;
                    for k in 0..nv {
                        x += s.acceleration_from_displacement[i * nv + k] * u[k * lanes + lane]
                            + s.acceleration_from_velocity[i * nv + k] * v[k * lanes + lane];
                    }
                    for j in 0..nw {
                        x += s.acceleration_from_elevation[i * nw + j] * at(elevation, n, j, lane)
                            + s.acceleration_from_rate[i * nw + j] * at(rate, n, j, lane);
                    }
                    a[i * lanes + lane] = x;
                }
            }
        };
        accelerate(&u, &v, 0, &mut a);
        for n in 1..=self.steps {
            for i in 0..nv {
                let row = &mut un[i * lanes..(i + 1) * lanes];
                row.fill(0.0);
                for k in 0..nv {
                    let (pu, pv, pa) =
                        (s.from_displacement[i * nv + k], s.from_velocity[i * nv + k], s.from_acceleration[i * nv + k]);
                    let (uk, vk, ak) = (
                        &u[k * lanes..(k + 1) * lanes],
                        &v[k * lanes..(k + 1) * lanes],
                        &a[k * lanes..(k + 1) * lanes],
                    );
                    for lane in 0..lanes {
                        row[lane] += pu * uk[lane] + pv * vk[lane] + pa * ak[lane];
                    }
                }
                for j in 0..nw {
                    let (we, wr) = (s.from_elevation[i * nw + j], s.from_elevation_rate[i * nw + j]);
                    let base = (n * nw + j) * stride;
                    for lane in 0..lanes {
                        row[lane] += we * elevation[base + lane] + wr * rate[base + lane];
                    }
                }
            }
            for idx in 0..nv * lanes {
                let an = c.a0 * (un[idx] - u[idx]) - c.a2 * v[idx] - c.a3 * a[idx];
                v[idx] += c.a6 * a[idx] + c.a7 * an;
                a[idx] = an;
                u[idx] = un[idx];
            }
        }
        // Departure from the equilibrium on the inputs at t = 0.
        let (mut du, mut dv) = (vec![0.0; nv], vec![0.0; nv]);
        for lane in 0..lanes {
            for i in 0..nv {
                let mut eq = 0.0;
                for j in 0..nw {
                    eq += self.equilibrium[i * nw + j] * at(elevation, self.steps, j, lane);
                }
                du[i] = u[i * lanes + lane] - eq;
                dv[i] = v[i * lanes + lane];
            }
            visit(lane, &du, &dv);
        }
    }
}

/// The stationary law of the vehicle's (δu, u̇) on a rigid road jointly with a road
/// [`DelayLine`], conditioned on the wheel inputs that the delay line's state fixes:
/// the front wheel's input at the first point, and each trailing wheel's inputs over
/// the points until it reaches where the front wheel was (the road between the axles).
#[derive(Debug, Clone)]
struct WindowLaw {
    nv: usize,
    /// Wheels in the input layout.
    wheels: usize,
    seed: u64,
    /// Points the observed inputs span (the run-up is at least this long, so that they
    /// are all at the constant speed v0).
    window: usize,
    /// The observed inputs, `(point, wheel)`.
    observed: Vec<(usize, usize)>,
    /// E[(δu, u̇) | z] = mean·z, `2nv × observed` row-major.
    mean: Vec<f64>,
    /// Lower Cholesky factor of the conditional covariance, `2nv × 2nv`.
    factor: Vec<f64>,
}

impl WindowLaw {
    fn new(plan: &StepPlan, step: &RigidRoadStep, line: &DelayLine) -> Result<Self, VbiError> {
        let nv = plan.vehicle_dofs;
        let nw = plan.wheels();
        let n2 = 2 * nv;
        let d = line.dimension;
        let mut transition = vec![0.0; d * d];
        transition[0] = line.front_transition;
        for i in 1..d {
            transition[i * d + i - 1] = 1.0;
        }
        let mut noise = vec![0.0; d * d];
        noise[0] = line.front_noise;
        let joint = stationary_joint(step, &plan.coefficients, &transition, &noise, &line.output, d)?;
        // Wheel j's input n points on is H_j shifted n states along the line, for as
        // long as it reads states that are already in it (n ≤ its first nonzero state).
        let mut observed = Vec::new();
        let mut rows: Vec<Vec<f64>> = Vec::new();
        for j in 0..nw {
            let h = &line.output[j * d..(j + 1) * d];
            let first = h.iter().position(|&w| w != 0.0).unwrap_or(0);
            for n in 0..=first {
                let mut row = vec![0.0; d];
                row[..d - n].copy_from_slice(&h[n..]);
                if n == 0 || !rows.contains(&row) {
                    observed.push((n, j));
                    rows.push(row);
                }
            }
        }
        let window = observed.iter().map(|&(n, _)| n + 1).max().unwrap_or(1);
        let nz = rows.len();
        let o = DMatrix::from_fn(nz, d, |k, m| rows[k][m]);
        let x0 = 3 * nv;
        let syy = DMatrix::from_fn(n2, n2, |i, k| joint[(i, k)]);
        let syx = DMatrix::from_fn(n2, d, |i, m| joint[(i, x0 + m)]);
        let sxx = DMatrix::from_fn(d, d, |m, l| joint[(x0 + m, x0 + l)]);
        let syz = &syx * o.transpose();
        let szz = &o * &sxx * o.transpose();
        let szz_inverse = szz
            .pseudo_inverse(1e-12 * sxx.amax())
            .map_err(|e| VbiError::Road(format!("the road inputs' stationary covariance: {e}")))?;
        let gain = &syz * &szz_inverse;
        let conditional = &syy - &gain * syz.transpose();
        // Departure: δu = u − E_v·r(0), r(0) the observed inputs at point 0.
        let mut mean = gain;
        for (k, &(n, j)) in observed.iter().enumerate() {
            if n == 0 {
                for i in 0..nv {
                    mean[(i, k)] -= plan.initial_from_elevation[i * nw + j];
                }
            }
        }
        let conditional_rows: Vec<f64> = (0..n2)
            .flat_map(|i| (0..n2).map(move |k| (i, k)))
            .map(|(i, k)| 0.5 * (conditional[(i, k)] + conditional[(k, i)]))
            .collect();
        let mut factor = vec![0.0; n2 * n2];
        lower_cholesky(&conditional_rows, n2, &mut factor);
        if mean.iter().chain(factor.iter()).any(|v| !v.is_finite()) {
            return Err(VbiError::Road("the stationary entry law is not finite".into()));
        }
        let mean = (0..n2).flat_map(|i| (0..nz).map(move |k| (i, k))).map(|(i, k)| mean[(i, k)]).collect();
        Ok(Self { nv, wheels: nw, seed: line.seed, window, observed, mean, factor })
    }

    /// Draw `y = (δu, u̇)` (`2nv`) of sample `sample` from its inputs `elevation`
    /// (`[point][wheel]` with `stride` lanes, from this sample's lane), with `xi`
    /// (`2nv`) as scratch.
    fn draw(&self, elevation: &[f64], stride: usize, sample: u64, xi: &mut [f64], y: &mut [f64]) {
        let n2 = 2 * self.nv;
        let mut rng = sample_rng(self.seed ^ ENTRY_STREAM_KEY, sample);
        for x in xi.iter_mut() {
            *x = rng.sample(StandardNormal);
        }
        let nz = self.observed.len();
        for (i, out) in y.iter_mut().enumerate().take(n2) {
            let mut s = 0.0;
            for (k, x) in xi.iter().enumerate().take(i + 1) {
                s += self.factor[i * n2 + k] * x;
            }
            *out = s;
        }
        let wheels = self.wheels;
        for (k, &(n, j)) in self.observed.iter().enumerate() {
            let z = elevation[(n * wheels + j) * stride];
            for (i, out) in y.iter_mut().enumerate().take(n2) {
                *out += self.mean[i * nz + k] * z;
            }
        }
    }
}

/// Smallest decay rate −Re λ over the eigenvalues λ of the vehicle standing on a rigid
/// road (first-order form), 1/s.
pub fn slowest_decay_rate(model: &Model) -> Result<f64, VbiError> {
    let vehicle = &model.vehicle;
    let nv = vehicle.dof_count();
    let mass_inverse = vehicle
        .mass
        .clone()
        .try_inverse()
        .ok_or_else(|| VbiError::NotPositiveDefinite { what: "vehicle mass matrix".into() })?;
    let stiffness = &vehicle.stiffness + vehicle.tyre_stiffness_matrix();
    let damping = &vehicle.damping + vehicle.tyre_damping_matrix();
    let mut first_order = DMatrix::zeros(2 * nv, 2 * nv);
    for i in 0..nv {
        first_order[(i, nv + i)] = 1.0;
    }
    let ku = -(&mass_inverse * stiffness);
    let cv = -(&mass_inverse * damping);
    for i in 0..nv {
        for k in 0..nv {
            first_order[(nv + i, k)] = ku[(i, k)];
            first_order[(nv + i, nv + k)] = cv[(i, k)];
        }
    }
    let decay = first_order.complex_eigenvalues().iter().map(|l| -l.re).fold(f64::INFINITY, f64::min);
    if !(decay.is_finite() && decay > 1e-9) {
        return Err(VbiError::Vehicle(format!(
            "the vehicle has no stationary random state on a rigid road (its slowest transient does not decay: \
             decay rate {}): give the suspension some damping, or use entry_state = \"equilibrium\"",
            if decay.is_finite() && decay > 0.0 { format!("{decay:.3e} 1/s") } else { "0 1/s".to_string() }
        )));
    }
    Ok(decay)
}

//! Road surfaces and what the wheels see (model notes §6).
//!
//! The coupled solver never evaluates a road itself: it receives, for every time step
//! and wheel, the elevation `r_j(t_n)` (m, positive up) and its rate `ṙ_j(t_n)` (m/s),
//! filled by a [`WheelInputGenerator`] over a shared [`WheelSchedule`]. Deterministic
//! profiles ([`RoadProfile`]: smooth, a bump, a measured profile) and the random models
//! (`spatial`, `nonstationary`, `stationary`) all implement that one interface, so a
//! Monte Carlo run only swaps the generator's sample index.

pub mod chacha;
pub mod classify;
pub mod config;
pub mod input_moments;
pub mod inputs;
pub mod profile;
mod spatial_plan;
pub mod spectral;
pub mod spectrum;
pub mod state_space;
mod time_domain;
pub mod traffic_inputs;

use rand::SeedableRng;

use crate::motion::Motion;
pub use chacha::ChaCha8;

/// The kinematics of every step, shared by all samples of a scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct WheelSchedule {
    /// Time step, s.
    pub time_step: f64,
    /// Times t_n = n·dt, s (n = 0..=steps).
    pub times: Vec<f64>,
    /// Front-axle position at each time, m.
    pub front_position: Vec<f64>,
    /// Speed at each time, m/s.
    pub speed: Vec<f64>,
    /// Acceleration at each time, m/s².
    pub acceleration: Vec<f64>,
    /// Distance of each wheel behind its vehicle's front axle, along its direction of
    /// travel, m (front = 0).
    pub wheel_offsets: Vec<f64>,
    /// Several vehicles ([`crate::traffic`]): each one's kinematics, vehicle 1 first.
    /// Empty for one vehicle, whose kinematics are `front_position`, `speed` and
    /// `acceleration` (with several, those are vehicle 1's).
    pub vehicles: Vec<VehicleTrack>,
    /// With several vehicles, the vehicle (index into `vehicles`) of each wheel; empty
    /// for one vehicle.
    pub wheel_vehicle: Vec<usize>,
}

/// One vehicle's kinematics at every time point of a [`WheelSchedule`].
#[derive(Debug, Clone, PartialEq)]
pub struct VehicleTrack {
    /// Front-axle position x along the deck, m.
    pub front_position: Vec<f64>,
    /// Distance coordinate along its direction of travel (its travel coordinate u,
    /// [`crate::traffic`]), m: non-decreasing.
    pub travelled: Vec<f64>,
    /// Speed along its direction of travel, m/s (≥ 0).
    pub speed: Vec<f64>,
    /// Acceleration along its direction of travel, m/s² (braking < 0).
    pub acceleration: Vec<f64>,
    /// Direction of travel.
    pub direction: crate::traffic::Direction,
    /// Lane (≥ 1).
    pub lane: u32,
}

impl WheelSchedule {
    /// The kinematics of `motion` at t_n = n·`time_step` (s), n = 0..=`steps`, for
    /// wheels `wheel_offsets` (m) behind the front axle.
    pub fn from_motion(motion: &Motion, wheel_offsets: Vec<f64>, time_step: f64, steps: usize) -> Self {
        let mut schedule = WheelSchedule {
            time_step,
            times: Vec::with_capacity(steps + 1),
            front_position: Vec::with_capacity(steps + 1),
            speed: Vec::with_capacity(steps + 1),
            acceleration: Vec::with_capacity(steps + 1),
            wheel_offsets,
            vehicles: Vec::new(),
            wheel_vehicle: Vec::new(),
        };
        for n in 0..=steps {
            let t = n as f64 * time_step;
            let k = motion.at(t);
            schedule.times.push(t);
            schedule.front_position.push(k.position);
            schedule.speed.push(k.speed);
            schedule.acceleration.push(k.acceleration);
        }
        schedule
    }

    /// Number of time points (steps + 1).
    pub fn point_count(&self) -> usize {
        self.times.len()
    }

    /// Number of wheels.
    pub fn wheel_count(&self) -> usize {
        self.wheel_offsets.len()
    }

    /// Position x of wheel `wheel` at time point `n`, m.
    pub fn wheel_position(&self, n: usize, wheel: usize) -> f64 {
        match self.wheel_vehicle.get(wheel) {
            None => self.front_position[n] - self.wheel_offsets[wheel],
            Some(&v) => {
                let track = &self.vehicles[v];
                track.front_position[n] - track.direction.sign() * self.wheel_offsets[wheel]
            }
        }
    }

    /// dx/dt of wheel `wheel` at time point `n`, m/s: the speed of its vehicle, negative
    /// for a backward vehicle.
    pub fn wheel_velocity(&self, n: usize, wheel: usize) -> f64 {
        match self.wheel_vehicle.get(wheel) {
            None => self.speed[n],
            Some(&v) => self.vehicles[v].direction.sign() * self.vehicles[v].speed[n],
        }
    }

    /// The vehicle of wheel `wheel` (0 with one vehicle).
    pub fn vehicle_of(&self, wheel: usize) -> usize {
        self.wheel_vehicle.get(wheel).copied().unwrap_or(0)
    }

    /// +1 if vehicle `vehicle` travels in +x, −1 if backward (+1 with one vehicle).
    pub fn vehicle_direction(&self, vehicle: usize) -> f64 {
        self.vehicles.get(vehicle).map_or(1.0, |t| t.direction.sign())
    }

    /// Number of vehicles (1 when `vehicles` is empty).
    pub fn vehicle_count(&self) -> usize {
        self.vehicles.len().max(1)
    }

    /// Acceleration of vehicle `vehicle` along its direction of travel at time point
    /// `n`, m/s².
    pub fn vehicle_acceleration(&self, n: usize, vehicle: usize) -> f64 {
        match self.vehicles.get(vehicle) {
            None => self.acceleration[n],
            Some(track) => track.acceleration[n],
        }
    }

    /// Smallest and largest x any wheel visits, m.
    pub fn path_extent(&self) -> (f64, f64) {
        if !self.vehicles.is_empty() {
            let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
            for n in 0..self.point_count() {
                for j in 0..self.wheel_count() {
                    let x = self.wheel_position(n, j);
                    lo = lo.min(x);
                    hi = hi.max(x);
                }
            }
            return (lo, hi);
        }
        let max_offset = self.wheel_offsets.iter().copied().fold(0.0, f64::max);
        let lo = self.front_position.iter().copied().fold(f64::INFINITY, f64::min) - max_offset;
        let hi = self.front_position.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        (lo, hi)
    }
}

/// Fills the wheel inputs of one sample.
pub trait WheelInputGenerator: Send + Sync {
    /// Fill `elevation[n * wheels + j]` (m, up) and `rate[n * wheels + j]` (m/s) for
    /// every time point `n` of `schedule` and wheel `j`, for sample `sample`. Both slices
    /// have length `schedule.point_count() * schedule.wheel_count()`. The result depends
    /// only on (`self`, `schedule`, `sample`).
    ///
    /// # Errors
    /// Whatever keeps the road from being built on `schedule` (an invalid road or
    /// schedule, buffers of the wrong length, a profile too long to build).
    fn generate(
        &self,
        schedule: &WheelSchedule,
        sample: u64,
        elevation: &mut [f64],
        rate: &mut [f64],
    ) -> Result<(), crate::VbiError>;

    /// True if different samples differ (a random road).
    fn is_random(&self) -> bool;

    /// Precompute what every sample on `schedule` shares (for the time-domain models:
    /// the exact per-step transition and noise factors). Filling a sample from the
    /// prepared form gives exactly what [`WheelInputGenerator::generate`] gives.
    ///
    /// # Errors
    /// As [`WheelInputGenerator::generate`]: a road that cannot be built on `schedule`
    /// is refused here, before any sample.
    fn prepare<'a>(&'a self, schedule: &'a WheelSchedule) -> Result<Box<dyn PreparedInputs + 'a>, crate::VbiError> {
        Ok(Box::new(Unprepared { generator: self, schedule }))
    }

    /// One line describing the road for reports.
    fn description(&self) -> String;

    /// How a vehicle arrives in its stationary state on this road (see
    /// [`crate::analysis::entry`]). The default, for deterministic roads, is
    /// [`EntryRoad::Deterministic`].
    fn stationary_entry(&self, schedule: &WheelSchedule) -> Result<EntryRoad, crate::VbiError> {
        let _ = schedule;
        Ok(EntryRoad::Deterministic)
    }
}

/// What the stationary entry state needs to know of a road.
#[derive(Debug, Clone, PartialEq)]
pub enum EntryRoad {
    /// A deterministic road: the stationary state of a vehicle at constant speed on it
    /// is taken as the equilibrium start.
    Deterministic,
    /// A finite filter whose state at t = 0 the wheel inputs determine: the vehicle's
    /// entry law is the filter's joint stationary law, exactly.
    Markov(MarkovRoad),
    /// No finite state (the spatial profile, exact trailing wheels): the vehicle makes
    /// a run-up on the road before t = 0.
    RunUp {
        /// The road as seen at the time steps of constant speed v0 (`None`: it is not
        /// such a process, e.g. the power-law spectrum or the tyre patch). The run-up
        /// then starts from its stationary law conditioned on the wheel inputs that
        /// law fixes, instead of from equilibrium.
        delay_line: Option<DelayLine>,
    },
}

/// The road as the wheels of a vehicle at constant speed v0 see it at steps of dt:
/// the front wheel's input is the Ornstein–Uhlenbeck process in the distance
/// travelled, exactly discretized over v0·dt (`f₊ = φ·f + ε`, Var ε =
/// `front_noise`), and a wheel l behind reads the front wheel's input l/(v0·dt) steps
/// earlier, interpolated linearly between the two nearest steps. Its state is the
/// front wheel's last `dimension` inputs `x = [f_n, f_{n−1}, …]` (a delay line), and
/// wheel j's input is `H_j·x`. Exact for the time-domain models with
/// `trailing = "exact"`, and for the spatial profile where the wheels sit on its grid.
#[derive(Debug, Clone, PartialEq)]
pub struct DelayLine {
    /// φ = exp(−Ω_c·v0·dt).
    pub front_transition: f64,
    /// Var ε = σ²·(1 − φ²), m².
    pub front_noise: f64,
    /// Number of states: one more than the longest delay in steps, rounded up.
    pub dimension: usize,
    /// H, `wheels × dimension` row-major.
    pub output: Vec<f64>,
    /// The road's seed.
    pub seed: u64,
}

/// A road filter `x₊ = F·x + ε` over one step at the initial speed, with wheel inputs
/// r = H·x.
#[derive(Debug, Clone, PartialEq)]
pub struct MarkovRoad {
    /// F, `d × d` row-major.
    pub transition: Vec<f64>,
    /// Cov(ε) = Q, `d × d` row-major, m².
    pub noise: Vec<f64>,
    /// H, `wheels × d` row-major.
    pub output: Vec<f64>,
    /// The road's seed.
    pub seed: u64,
}

/// Wheel inputs prepared for one schedule (see [`WheelInputGenerator::prepare`]).
pub trait PreparedInputs: Send + Sync {
    /// Fill sample `sample`, with the layout of [`WheelInputGenerator::generate`].
    fn fill(&self, sample: u64, elevation: &mut [f64], rate: &mut [f64]) -> Result<(), crate::VbiError>;

    /// Fill samples `first..first + count` into a block laid out structure-of-arrays:
    /// value `k` of sample `first + s` (in the layout of `fill`) goes to index
    /// `k·stride + s` (the Monte Carlo engine's layout; `count ≤ stride`). The values
    /// are exactly those of `fill`; lanes `count..stride` are left as they are. The
    /// default fills a scratch copy per sample and scatters it.
    fn fill_block(
        &self,
        first: u64,
        count: usize,
        elevation: &mut [f64],
        rate: &mut [f64],
        stride: usize,
    ) -> Result<(), crate::VbiError> {
        let size = elevation.len() / stride;
        let (mut e, mut r) = (vec![0.0; size], vec![0.0; size]);
        for lane in 0..count {
            self.fill(first + lane as u64, &mut e, &mut r)?;
            for k in 0..size {
                elevation[k * stride + lane] = e[k];
                rate[k * stride + lane] = r[k];
            }
        }
        Ok(())
    }
}

/// The default preparation: nothing is shared, each sample calls `generate`.
struct Unprepared<'a, G: ?Sized> {
    generator: &'a G,
    schedule: &'a WheelSchedule,
}

impl<G: WheelInputGenerator + ?Sized> PreparedInputs for Unprepared<'_, G> {
    fn fill(&self, sample: u64, elevation: &mut [f64], rate: &mut [f64]) -> Result<(), crate::VbiError> {
        self.generator.generate(self.schedule, sample, elevation, rate)
    }
}

/// A deterministic road elevation along x.
pub trait RoadProfile: Send + Sync {
    /// Elevation r(x), m, positive up.
    fn elevation(&self, x: f64) -> f64;
    /// Slope dr/dx at x.
    fn slope(&self, x: f64) -> f64;
}

/// A perfectly smooth road, r = 0.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct SmoothRoad;

impl RoadProfile for SmoothRoad {
    fn elevation(&self, _x: f64) -> f64 {
        0.0
    }
    fn slope(&self, _x: f64) -> f64 {
        0.0
    }
}

/// A single cosine bump (or dip, with a negative height).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CosineBump {
    /// Centre, m.
    pub center: f64,
    /// Base length, m (> 0).
    pub length: f64,
    /// Height at the centre, m (positive up).
    pub height: f64,
}

impl RoadProfile for CosineBump {
    fn elevation(&self, x: f64) -> f64 {
        let u = (x - self.center) / self.length;
        if u.abs() >= 0.5 { 0.0 } else { 0.5 * self.height * (1.0 + (2.0 * std::f64::consts::PI * u).cos()) }
    }
    fn slope(&self, x: f64) -> f64 {
        let u = (x - self.center) / self.length;
        if u.abs() >= 0.5 {
            0.0
        } else {
            -std::f64::consts::PI * self.height / self.length * (2.0 * std::f64::consts::PI * u).sin()
        }
    }
}

/// Wheel inputs from a deterministic profile: r_j = r(x_j), ṙ_j = r'(x_j)·ẋ_j. Every
/// lane of several vehicles drives over this one profile.
pub struct ProfileInputs<P: RoadProfile> {
    /// The profile.
    pub profile: P,
    /// Description for reports.
    pub label: String,
}

/// The inputs a deterministic profile gives every wheel of `schedule`:
/// r_j = r(x_j), ṙ_j = r'(x_j)·v, in the layout of [`WheelInputGenerator::generate`]
/// (buffers already checked).
pub(crate) fn sample_profile(
    profile: &(impl RoadProfile + ?Sized),
    schedule: &WheelSchedule,
    elevation: &mut [f64],
    rate: &mut [f64],
) {
    let wheels = schedule.wheel_count();
    for n in 0..schedule.point_count() {
        for j in 0..wheels {
            let x = schedule.wheel_position(n, j);
            elevation[n * wheels + j] = profile.elevation(x);
            rate[n * wheels + j] = profile.slope(x) * schedule.wheel_velocity(n, j);
        }
    }
}

impl<P: RoadProfile> WheelInputGenerator for ProfileInputs<P> {
    fn generate(
        &self,
        schedule: &WheelSchedule,
        _sample: u64,
        elevation: &mut [f64],
        rate: &mut [f64],
    ) -> Result<(), crate::VbiError> {
        inputs::check_buffers(schedule, elevation, rate)?;
        sample_profile(&self.profile, schedule, elevation, rate);
        Ok(())
    }
    fn is_random(&self) -> bool {
        false
    }
    fn description(&self) -> String {
        self.label.clone()
    }
}

/// The random stream of Monte Carlo sample `sample` under scenario seed `seed`.
///
/// ChaCha8 keyed by the seed, with the sample index as its stream number: streams of
/// different samples never overlap, and a sample's numbers do not depend on how many
/// threads run or in which order samples are evaluated. vbi's own [`ChaCha8`], the
/// same numbers as `rand_chacha::ChaCha8Rng::seed_from_u64(seed)` with
/// `set_stream(sample)`.
pub fn sample_rng(seed: u64, sample: u64) -> ChaCha8 {
    let mut rng = ChaCha8::seed_from_u64(seed);
    rng.set_stream(sample);
    rng
}

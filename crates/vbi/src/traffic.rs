//! Several vehicles on the deck at once: convoys, lanes and both directions (docs/traffic.md).
//!
//! A [`Traffic`] is a list of [`TrafficVehicle`]s, each with its own model, speed law,
//! lane and direction. The coupled solver sees them as one vehicle,
//! [`Traffic::combined`]: the block-diagonal union of their suspension matrices, with
//! every wheel in order (vehicle 1's first). Only the wheels' positions differ from
//! the single-vehicle case, and they come from the [`WheelSchedule`], which knows each
//! vehicle's kinematics ([`VehicleTrack`]).
//!
//! **Coordinates.** x is measured along the deck from its left end (0 … L). A forward
//! vehicle travels in +x; a backward one in −x. Each vehicle's speed law
//! ([`TrafficVehicle::motion`]) is written in its own *travel coordinate* u, measured
//! from the end of the deck it enters: u = x for a forward vehicle, u = L − x for a
//! backward one. So a backward vehicle is a forward vehicle on the mirrored deck, and
//! every rule of one vehicle (the end of the run, braking, the wheels' offsets behind
//! the front axle) holds for it unchanged.

use crate::error::{Subsystem, VbiError};
use crate::model::LongitudinalForces;
use crate::motion::{Motion, RunLength};
use crate::road::WheelSchedule;
use crate::vehicle::{MassPoint, VehicleModel, Wheel};
use nalgebra::DMatrix;

/// Direction of travel along the deck.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Hash)]
pub enum Direction {
    /// In +x, entering at x = 0 (the default).
    #[default]
    Forward,
    /// In −x, entering at x = L.
    Backward,
}

impl Direction {
    /// +1 forward, −1 backward: dx/du.
    pub fn sign(self) -> f64 {
        match self {
            Direction::Forward => 1.0,
            Direction::Backward => -1.0,
        }
    }

    /// Scenario name ("forward", "backward").
    pub fn name(self) -> &'static str {
        match self {
            Direction::Forward => "forward",
            Direction::Backward => "backward",
        }
    }
}

/// One vehicle of a [`Traffic`].
#[derive(Debug, Clone, PartialEq)]
pub struct TrafficVehicle {
    /// Display name (scenario default "vehicle k").
    pub name: String,
    /// The vehicle.
    pub vehicle: VehicleModel,
    /// Its speed law in its travel coordinate u (see the module docs): `start` is the
    /// front axle's u at t = 0, a braking position is a u too.
    pub motion: Motion,
    /// Lane, ≥ 1 (default 1). Vehicles in one lane drive over the same road; each lane
    /// has its own independent profile from the same spectrum.
    pub lane: u32,
    /// Direction of travel (default forward).
    pub direction: Direction,
    /// Load transfer, slope terms and brake split of this vehicle. Its
    /// `surface_offset` is not used: the deck's is [`crate::model::Model::longitudinal`].
    pub longitudinal: LongitudinalForces,
}

impl TrafficVehicle {
    /// x of a travel coordinate u on a deck of length `deck_length` m.
    pub fn deck_position(&self, u: f64, deck_length: f64) -> f64 {
        match self.direction {
            Direction::Forward => u,
            Direction::Backward => deck_length - u,
        }
    }
}

/// Where one vehicle's DOFs and wheels sit in the combined vehicle.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Placement {
    /// Its DOFs in the combined vehicle.
    pub dofs: std::ops::Range<usize>,
    /// Its wheels in the combined vehicle.
    pub wheels: std::ops::Range<usize>,
}

/// Every vehicle of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct Traffic {
    /// The vehicles, vehicle 1 first.
    pub vehicles: Vec<TrafficVehicle>,
}

impl Traffic {
    /// Where each vehicle's DOFs and wheels are in [`Self::combined`].
    pub fn placements(&self) -> Vec<Placement> {
        let (mut dof, mut wheel) = (0, 0);
        self.vehicles
            .iter()
            .map(|v| {
                let p =
                    Placement { dofs: dof..dof + v.vehicle.dof_count(), wheels: wheel..wheel + v.vehicle.wheels.len() };
                dof = p.dofs.end;
                wheel = p.wheels.end;
                p
            })
            .collect()
    }

    /// Check the vehicles: at least one, unique names, lanes ≥ 1, one direction per
    /// lane, each speed law valid.
    pub fn validate(&self) -> Result<(), VbiError> {
        if self.vehicles.is_empty() {
            return Err(VbiError::Vehicle("the traffic has no vehicle".into()));
        }
        for (k, v) in self.vehicles.iter().enumerate() {
            if v.lane == 0 {
                return Err(VbiError::invalid(Subsystem::Vehicle, format!("lane of `{}`", v.name), "≥ 1", 0.0));
            }
            if self.vehicles[..k].iter().any(|w| w.name == v.name) {
                return Err(VbiError::Vehicle(format!("two vehicles are named `{}`: names must differ", v.name)));
            }
            if let Some(w) = self.vehicles[..k].iter().find(|w| w.lane == v.lane && w.direction != v.direction) {
                return Err(VbiError::Vehicle(format!(
                    "lane {} has `{}` travelling {} and `{}` travelling {}: a lane carries one direction",
                    v.lane,
                    w.name,
                    w.direction.name(),
                    v.name,
                    v.direction.name()
                )));
            }
            v.motion.validate()?;
        }
        Ok(())
    }

    /// The vehicles as one: block-diagonal mass, damping and stiffness, every wheel in
    /// order (vehicle 1's first) with its DOF shifted, DOF and wheel names prefixed by
    /// the vehicle's name ("truck 1:body_bounce"), the masses with shifted DOFs. It has
    /// no pitch DOF of its own: the load transfer is per vehicle.
    pub fn combined(&self) -> VehicleModel {
        let placements = self.placements();
        let n: usize = self.vehicles.iter().map(|v| v.vehicle.dof_count()).sum();
        let (mut mass, mut damping, mut stiffness) = (DMatrix::zeros(n, n), DMatrix::zeros(n, n), DMatrix::zeros(n, n));
        let mut combined = VehicleModel {
            name: self.vehicles.iter().map(|v| v.vehicle.name.as_str()).collect::<Vec<_>>().join(" + "),
            dof_names: Vec::with_capacity(n),
            mass: DMatrix::zeros(0, 0),
            damping: DMatrix::zeros(0, 0),
            stiffness: DMatrix::zeros(0, 0),
            gravity_mass: Vec::with_capacity(n),
            wheels: Vec::new(),
            constant_loads: Vec::new(),
            masses: Vec::new(),
            pitch_dof: None,
        };
        let any_constant = self.vehicles.iter().any(|v| !v.vehicle.constant_loads.is_empty());
        for (v, p) in self.vehicles.iter().zip(&placements) {
            let model = &v.vehicle;
            let base = p.dofs.start;
            for r in 0..model.dof_count() {
                for c in 0..model.dof_count() {
                    mass[(base + r, base + c)] = model.mass[(r, c)];
                    damping[(base + r, base + c)] = model.damping[(r, c)];
                    stiffness[(base + r, base + c)] = model.stiffness[(r, c)];
                }
            }
            combined.dof_names.extend(model.dof_names.iter().map(|d| format!("{}:{d}", v.name)));
            combined.gravity_mass.extend_from_slice(&model.gravity_mass);
            combined.wheels.extend(model.wheels.iter().map(|w| Wheel {
                name: format!("{}:{}", v.name, w.name),
                dof: w.dof.map(|d| d + base),
                ..w.clone()
            }));
            if any_constant {
                combined
                    .constant_loads
                    .extend((0..model.wheels.len()).map(|j| model.constant_loads.get(j).copied().unwrap_or(0.0)));
            }
            combined.masses.extend(model.masses.iter().map(|m| MassPoint { dof: m.dof + base, ..m.clone() }));
        }
        combined.mass = mass;
        combined.damping = damping;
        combined.stiffness = stiffness;
        combined
    }

    /// Total simulated time, s: the longest of the vehicles' own run durations
    /// ([`crate::motion::run_duration`] in each one's travel coordinate: until its
    /// last axle has left the deck, plus free vibration, or `hold_after_stop` after it
    /// stops on the deck; `default_hold` s when `rules.hold_after_stop` is `None`), or
    /// `rules.duration`.
    pub fn run_duration(&self, deck_length: f64, rules: &RunLength, default_hold: f64) -> Result<f64, VbiError> {
        self.validate()?;
        let mut longest: f64 = 0.0;
        for v in &self.vehicles {
            let own = crate::motion::run_duration(&v.motion, deck_length, v.vehicle.wheelbase(), rules, default_hold)
                .map_err(|e| VbiError::Motion(format!("vehicle `{}`: {e}", v.name)))?;
            longest = longest.max(own);
        }
        Ok(rules.duration.unwrap_or(longest))
    }

    /// The kinematics of every vehicle at t_n = n·`time_step`, n = 0..=`steps`, on a
    /// deck of length `deck_length` m. The schedule's own `front_position`, `speed` and
    /// `acceleration` are vehicle 1's.
    pub fn schedule(&self, deck_length: f64, time_step: f64, steps: usize) -> WheelSchedule {
        let offsets: Vec<f64> = self.vehicles.iter().flat_map(|v| v.vehicle.wheels.iter().map(|w| w.offset)).collect();
        let mut tracks = Vec::with_capacity(self.vehicles.len());
        let mut wheel_vehicle = Vec::with_capacity(offsets.len());
        for (k, v) in self.vehicles.iter().enumerate() {
            let own = WheelSchedule::from_motion(&v.motion, Vec::new(), time_step, steps);
            tracks.push(crate::road::VehicleTrack {
                front_position: own.front_position.iter().map(|&u| v.deck_position(u, deck_length)).collect(),
                travelled: own.front_position,
                speed: own.speed,
                acceleration: own.acceleration,
                direction: v.direction,
                lane: v.lane,
            });
            wheel_vehicle.extend(std::iter::repeat_n(k, v.vehicle.wheels.len()));
        }
        let first = &tracks[0];
        WheelSchedule {
            time_step,
            times: (0..=steps).map(|n| n as f64 * time_step).collect(),
            front_position: first.front_position.clone(),
            speed: first.speed.clone(),
            acceleration: first.acceleration.clone(),
            wheel_offsets: offsets,
            vehicles: tracks,
            wheel_vehicle,
        }
    }
}

/// When two vehicles of one lane come closer than this gap (m, between the leader's
/// last axle and the follower's front axle), the run is refused: they would collide.
pub const MIN_GAP: f64 = 1.0;

/// Check that no follower in a lane comes within [`MIN_GAP`] of the vehicle ahead of
/// it, at any time point of `schedule` (the vehicles of `traffic` in order). The
/// vehicle ahead is the one whose front axle is nearest ahead at t = 0. Two vehicles of
/// one lane whose front axles start at the same place stand on each other: refused.
pub fn check_spacing(traffic: &Traffic, schedule: &WheelSchedule) -> Result<(), VbiError> {
    for (k, v) in traffic.vehicles.iter().enumerate() {
        let track = &schedule.vehicles[k];
        if let Some((_, other)) = traffic
            .vehicles
            .iter()
            .enumerate()
            .find(|(i, w)| *i < k && w.lane == v.lane && schedule.vehicles[*i].travelled[0] == track.travelled[0])
        {
            return Err(VbiError::Motion(format!(
                "in lane {}, `{}` and `{}` start at the same place (front axles 0 m apart at t = 0): \
                 the vehicles would collide; give one of them a different `motion.start` or another lane",
                v.lane, other.name, v.name
            )));
        }
        let ahead = traffic
            .vehicles
            .iter()
            .enumerate()
            .filter(|(i, w)| *i != k && w.lane == v.lane && schedule.vehicles[*i].travelled[0] > track.travelled[0])
            .min_by(|a, b| schedule.vehicles[a.0].travelled[0].total_cmp(&schedule.vehicles[b.0].travelled[0]));
        let Some((i, leader)) = ahead else { continue };
        let lead = &schedule.vehicles[i];
        let base = leader.vehicle.wheelbase();
        if let Some(n) =
            (0..track.travelled.len()).find(|&n| lead.travelled[n] - base - track.travelled[n] < MIN_GAP - 1e-9)
        {
            return Err(VbiError::Motion(format!(
                "in lane {}, `{}` comes within {MIN_GAP} m of `{}`'s last axle at t = {:.3} s (front axles {:.2} m \
                 apart): the vehicles would collide; start the follower further back or change the speed laws",
                v.lane,
                v.name,
                leader.name,
                schedule.times[n],
                lead.travelled[n] - track.travelled[n]
            )));
        }
    }
    Ok(())
}

/// When each vehicle is on the deck, and how many are on it at most.
#[derive(Debug, Clone, PartialEq)]
pub struct Occupancy {
    /// Per vehicle: the first and last time (s) at which one of its wheels is on the
    /// deck; `None` if it never is.
    pub on_deck: Vec<Option<(f64, f64)>>,
    /// Most vehicles with a wheel on the deck at one time point.
    pub most_on_deck: usize,
    /// The first time at which that many are, s.
    pub most_on_deck_time: f64,
}

/// The [`Occupancy`] of `schedule` on a deck of `deck_length` m (a wheel at x is on
/// the deck for 0 ≤ x ≤ L).
pub fn occupancy(schedule: &WheelSchedule, deck_length: f64) -> Occupancy {
    let vehicles = schedule.vehicle_count();
    let mut on_deck: Vec<Option<(f64, f64)>> = vec![None; vehicles];
    let (mut most, mut most_time) = (0, 0.0);
    let mut here = vec![false; vehicles];
    for n in 0..schedule.point_count() {
        here.fill(false);
        for j in 0..schedule.wheel_count() {
            if (0.0..=deck_length).contains(&schedule.wheel_position(n, j)) {
                here[schedule.vehicle_of(j)] = true;
            }
        }
        let t = schedule.times[n];
        for (v, &on) in here.iter().enumerate() {
            if on {
                on_deck[v] = Some(on_deck[v].map_or((t, t), |(a, _)| (a, t)));
            }
        }
        let count = here.iter().filter(|&&on| on).count();
        if count > most {
            most = count;
            most_time = t;
        }
    }
    Occupancy { on_deck, most_on_deck: most, most_on_deck_time: most_time }
}

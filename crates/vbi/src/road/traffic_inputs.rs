//! The random wheel inputs of several vehicles (docs/traffic.md §2).
//!
//! The wheels are split into *input groups*, each of which is one road process:
//!
//! - `spatial`, and the time-domain models with `trailing = "exact"`: one group per
//!   lane. Every wheel of the lane reads the lane's one profile (the time-domain
//!   followers replay the road that the lane's leader saw), so vehicles in one lane
//!   see the same road, correctly shifted.
//! - the time-domain models with the Padé trailing wheels: one group per vehicle, each
//!   with its own front-wheel filter, as the paper's model of one vehicle has it. Two
//!   vehicles in one lane then see independent roads: correct for different lanes only.
//!
//! Each group is computed in its travel coordinate (u, [`crate::traffic`]), in which
//! every vehicle drives forward, by the single-vehicle machinery, and draws from its
//! own seed: lane 1 (or vehicle 1) keeps the scenario seed, the others get
//! [`group_seed`]. The values are scattered into the run's wheel order.

use std::borrow::Cow;

use super::inputs::{InputModel, RandomRoad, TrailingWheels};
use super::{PreparedInputs, VehicleTrack, WheelSchedule};
use crate::error::VbiError;
use crate::traffic::Direction;

/// One road process and the wheels that read it.
pub(crate) struct InputGroup {
    /// The run's indices of the group's wheels, in the group's order.
    pub wheels: Vec<usize>,
    /// The group's schedule in its travel coordinate (every vehicle forward).
    pub schedule: WheelSchedule,
    /// The road with the group's seed.
    pub road: RandomRoad,
    /// The lane (lane groups) or the vehicle number (vehicle groups), from 1.
    pub key: u64,
}

/// The seed of input group `key` (lane or vehicle number, from 1) under scenario seed
/// `seed`: `seed` itself for key 1, else a SplitMix64 mix of the two, so that every
/// group draws an independent stream.
pub fn group_seed(seed: u64, key: u64) -> u64 {
    if key == 1 {
        return seed;
    }
    fn mix(mut z: u64) -> u64 {
        z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    mix(seed ^ mix(key))
}

/// True if `road` groups the wheels of several vehicles by lane (else by vehicle).
pub fn groups_by_lane(road: &RandomRoad) -> bool {
    road.model == InputModel::Spatial || road.trailing == TrailingWheels::Exact
}

/// The input groups of `road` over a schedule of several vehicles.
pub(crate) fn input_groups(road: &RandomRoad, schedule: &WheelSchedule) -> Vec<InputGroup> {
    let tracks = &schedule.vehicles;
    let mut members: Vec<(u64, Vec<usize>)> = Vec::new();
    for (k, track) in tracks.iter().enumerate() {
        let key = if groups_by_lane(road) { u64::from(track.lane) } else { k as u64 + 1 };
        match members.iter_mut().find(|(g, _)| *g == key) {
            Some((_, list)) => list.push(k),
            None => members.push((key, vec![k])),
        }
    }
    members
        .into_iter()
        .map(|(key, vehicles)| {
            let mut wheels = Vec::new();
            let mut offsets = Vec::new();
            let mut wheel_vehicle = Vec::new();
            for (local, &k) in vehicles.iter().enumerate() {
                for j in (0..schedule.wheel_count()).filter(|&j| schedule.vehicle_of(j) == k) {
                    wheels.push(j);
                    offsets.push(schedule.wheel_offsets[j]);
                    wheel_vehicle.push(local);
                }
            }
            let leader = vehicles
                .iter()
                .copied()
                .max_by(|&a, &b| tracks[a].travelled[0].total_cmp(&tracks[b].travelled[0]).then(b.cmp(&a)))
                .unwrap_or(vehicles[0]);
            let lead = &tracks[leader];
            let mut group_schedule = WheelSchedule {
                time_step: schedule.time_step,
                times: schedule.times.clone(),
                front_position: lead.travelled.clone(),
                speed: lead.speed.clone(),
                acceleration: lead.acceleration.clone(),
                wheel_offsets: offsets,
                vehicles: Vec::new(),
                wheel_vehicle: Vec::new(),
            };
            if vehicles.len() > 1 {
                group_schedule.vehicles = vehicles
                    .iter()
                    .map(|&k| VehicleTrack {
                        front_position: tracks[k].travelled.clone(),
                        direction: Direction::Forward,
                        ..tracks[k].clone()
                    })
                    .collect();
                group_schedule.wheel_vehicle = wheel_vehicle;
            }
            let mut group_road = road.clone();
            group_road.seed = group_seed(road.seed, key);
            InputGroup { wheels, schedule: group_schedule, road: group_road, key }
        })
        .collect()
}

/// The inputs of every group, prepared, scattered into the run's wheel order.
pub(crate) struct GroupedInputs<'a> {
    points: usize,
    wheels: usize,
    groups: Vec<(Vec<usize>, Box<dyn PreparedInputs + 'a>)>,
}

impl GroupedInputs<'_> {
    /// Prepare every input group of `road` on `schedule` (several vehicles).
    pub(crate) fn new(road: &RandomRoad, schedule: &WheelSchedule) -> Result<GroupedInputs<'static>, VbiError> {
        let mut groups: Vec<(Vec<usize>, Box<dyn PreparedInputs>)> = Vec::new();
        for group in input_groups(road, schedule) {
            let prepared: Box<dyn PreparedInputs> = match road.model {
                InputModel::Spatial => Box::new(group.road.spatial_plan(Cow::Owned(group.schedule))?),
                InputModel::Nonstationary | InputModel::Stationary => {
                    Box::new(group.road.time_domain_plan(&group.schedule)?)
                }
                InputModel::Smooth => return Err(VbiError::Road("a smooth road has no input groups".into())),
            };
            groups.push((group.wheels, prepared));
        }
        Ok(GroupedInputs { points: schedule.point_count(), wheels: schedule.wheel_count(), groups })
    }
}

impl PreparedInputs for GroupedInputs<'_> {
    fn fill(&self, sample: u64, elevation: &mut [f64], rate: &mut [f64]) -> Result<(), VbiError> {
        self.fill_block(sample, 1, elevation, rate, 1)
    }

    fn fill_block(
        &self,
        first: u64,
        count: usize,
        elevation: &mut [f64],
        rate: &mut [f64],
        stride: usize,
    ) -> Result<(), VbiError> {
        for (wheels, prepared) in &self.groups {
            let size = self.points * wheels.len() * count;
            let (mut e, mut r) = (vec![0.0; size], vec![0.0; size]);
            prepared.fill_block(first, count, &mut e, &mut r, count)?;
            for n in 0..self.points {
                for (local, &j) in wheels.iter().enumerate() {
                    let from = (n * wheels.len() + local) * count;
                    let to = (n * self.wheels + j) * stride;
                    elevation[to..to + count].copy_from_slice(&e[from..from + count]);
                    rate[to..to + count].copy_from_slice(&r[from..from + count]);
                }
            }
        }
        Ok(())
    }
}

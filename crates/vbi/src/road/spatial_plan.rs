//! The spatial wheel inputs prepared for one schedule: where each wheel reads the
//! gridded profile, worked out once, and the lane-parallel profile draws.

use std::borrow::Cow;

use super::ChaCha8;

use super::profile::{GriddedProfile, OuLayout};
use super::{PreparedInputs, WheelSchedule, sample_rng};
use crate::error::VbiError;

/// Largest block of profiles [`SpatialPlan::fill_block`] draws lane-parallel, bytes;
/// longer profiles (a very fine `grid_step`) are drawn one sample at a time.
pub(super) const LANE_PARALLEL_MAX_BYTES: usize = 64 << 20;

/// Where the spatial plan gets its profiles (the random road; kept as a trait so that
/// this module does not depend on the road's configuration).
pub(super) trait ProfileSource: Send + Sync {
    /// Sample `sample`'s profile along `schedule`'s path (road and schedule checked).
    fn profile(&self, schedule: &WheelSchedule, sample: u64) -> Result<GriddedProfile, VbiError>;
    /// The seed of the sample streams.
    fn seed(&self) -> u64;
}

/// What every sample of the spatial model shares on one schedule: the profile's grid
/// does not depend on the sample, so where each wheel reads it is worked out once.
pub(super) struct SpatialPlan<'a> {
    pub(super) road: Box<dyn ProfileSource + 'a>,
    pub(super) schedule: Cow<'a, WheelSchedule>,
    /// Grid step of the profile, m.
    pub(super) step: f64,
    /// Per `[point][wheel]`, as [`GriddedProfile`]'s `elevation` and `slope` read it.
    pub(super) taps: Vec<SpatialTap>,
    /// The shaped spectrum without a tyre patch: the grid on which a block's profiles
    /// are drawn lane-parallel (`None`: one profile at a time).
    pub(super) lanes_layout: Option<OuLayout>,
}

/// Where one wheel reads the profile at one time point.
#[derive(Debug, Clone, Copy)]
pub(super) enum SpatialTap {
    /// Inside segment `k` at local coordinate `u`; the rate is the slope times `speed`.
    Inside { k: usize, u: f64, speed: f64 },
    /// Outside the grid: the value of grid point `index`, rate 0.
    Edge { index: usize },
}

impl<'a> SpatialPlan<'a> {
    /// The taps of `schedule`'s wheels on the grid of `road`'s profiles (the road and
    /// the schedule must have been checked); `lanes_layout` is the grid on which a
    /// block's profiles are drawn lane-parallel, when there is one.
    pub(super) fn new(
        road: Box<dyn ProfileSource + 'a>,
        schedule: Cow<'a, WheelSchedule>,
        lanes_layout: Option<OuLayout>,
    ) -> Result<Self, VbiError> {
        let grid = road.profile(&schedule, 0)?;
        let last = grid.elevation.len().saturating_sub(1);
        let wheels = schedule.wheel_count();
        let mut taps = Vec::with_capacity(schedule.point_count() * wheels);
        for n in 0..schedule.point_count() {
            for j in 0..wheels {
                let x = schedule.wheel_position(n, j);
                taps.push(match grid.locate(x) {
                    Some((k, u)) => SpatialTap::Inside { k, u, speed: schedule.wheel_velocity(n, j) },
                    None => SpatialTap::Edge { index: if x < grid.start || x.is_nan() { 0 } else { last } },
                });
            }
        }
        if grid.elevation.is_empty() {
            return Err(VbiError::Road("the road profile has no points".into()));
        }
        Ok(Self { road, schedule, step: grid.step, taps, lanes_layout })
    }

    /// Read sample `sample`'s profile at every tap: `put(i, elevation, rate)`, with
    /// exactly the arithmetic of `GriddedProfile::elevation` and `slope` (times the
    /// speed). An error if the profile cannot be built.
    pub(super) fn read(&self, sample: u64, mut put: impl FnMut(usize, f64, f64)) -> Result<(), VbiError> {
        let profile = self.road.profile(&self.schedule, sample)?;
        let e = &profile.elevation;
        for (i, tap) in self.taps.iter().enumerate() {
            match *tap {
                SpatialTap::Inside { k, u, speed } => {
                    put(i, e[k] + u * (e[k + 1] - e[k]), (e[k + 1] - e[k]) / self.step * speed)
                }
                SpatialTap::Edge { index } => put(i, e[index], 0.0),
            }
        }
        Ok(())
    }
}

impl PreparedInputs for SpatialPlan<'_> {
    /// A block of one sample.
    fn fill(&self, sample: u64, elevation: &mut [f64], rate: &mut [f64]) -> Result<(), VbiError> {
        self.fill_block(sample, 1, elevation, rate, 1)
    }

    /// With the AVX2 and FMA twin where the CPU has them ([`crate::cpu::fill_block`]).
    fn fill_block(
        &self,
        first: u64,
        count: usize,
        elevation: &mut [f64],
        rate: &mut [f64],
        stride: usize,
    ) -> Result<(), VbiError> {
        crate::cpu::fill_block(self, first, count, elevation, rate, stride)
    }
}

impl crate::cpu::BlockFill for SpatialPlan<'_> {
    /// [`PreparedInputs::fill_block`], inlined into its callers (so that it is
    /// compiled for the CPU features of each).
    #[inline(always)]
    fn fill_block_with(
        &self,
        first: u64,
        count: usize,
        elevation: &mut [f64],
        rate: &mut [f64],
        stride: usize,
    ) -> Result<(), VbiError> {
        // Lane-parallel only while a block's profiles stay small (64 MB).
        let layout = self.lanes_layout.as_ref().filter(|l| l.points() * count * 8 <= LANE_PARALLEL_MAX_BYTES);
        let Some(layout) = layout else {
            for lane in 0..count {
                self.read(first + lane as u64, |i, e, r| {
                    elevation[i * stride + lane] = e;
                    rate[i * stride + lane] = r;
                })?;
            }
            return Ok(());
        };
        // The block's profiles, [grid point][lane], drawn as `read` draws them.
        let mut rngs: Vec<ChaCha8> = (0..count).map(|lane| sample_rng(self.road.seed(), first + lane as u64)).collect();
        let mut grid = vec![0.0; layout.points() * count];
        layout.generate_lanes(&mut grid, &mut rngs);
        let row = |k: usize| &grid[k * count..(k + 1) * count];
        for (i, tap) in self.taps.iter().enumerate() {
            let e_out = &mut elevation[i * stride..i * stride + count];
            let r_out = &mut rate[i * stride..i * stride + count];
            match *tap {
                SpatialTap::Inside { k, u, speed } => {
                    for (((e, r), a), b) in e_out.iter_mut().zip(r_out.iter_mut()).zip(row(k)).zip(row(k + 1)) {
                        *e = a + u * (b - a);
                        *r = (b - a) / self.step * speed;
                    }
                }
                SpatialTap::Edge { index } => {
                    e_out.copy_from_slice(row(index));
                    r_out.fill(0.0);
                }
            }
        }
        Ok(())
    }
}

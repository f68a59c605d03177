//! One object that owns "a scenario that is ready to run": the validated [`Model`], its
//! [`StepPlan`] (built from that model, so the two cannot disagree), the static
//! references of its probes, and the [`Road`].
//!
//! ```
//! use vbi::bridge::{Bridge, paper};
//! use vbi::motion::{Motion, SpeedLaw};
//! use vbi::model::Model;
//! use vbi::road::inputs::{InputModel, RandomRoad};
//! use vbi::road::spectrum::{RoadClass, RoadSpectrum};
//! use vbi::simulation::{MonteCarloOptions, Road, Simulation};
//! use vbi::vehicle::VehicleKind;
//!
//! // The paper's Example 1: a 30 m span on bearings, its truck at 10 m/s.
//! let bridge = Bridge::build(&paper::example1_spec(Some(1e9))).unwrap();
//! let truck = VehicleKind::Truck5Dof.defaults().build().unwrap();
//! let motion = Motion { start: 0.0, initial_speed: 10.0, law: SpeedLaw::Constant };
//! let model = Model::new(bridge, truck, motion, vec![15.0]);
//!
//! // A smooth road: one deterministic run.
//! let smooth = Simulation::new(model.clone(), Road::Smooth).unwrap();
//! let run = smooth.run(0).unwrap();
//! assert!(run.probes[0].impact_factor.abs() < 0.2);
//!
//! // A Poor (ISO C) road: 128 Monte Carlo samples.
//! let road = RandomRoad::new(RoadSpectrum::iso_class(RoadClass::C), InputModel::Nonstationary, 1);
//! let random = Simulation::new(model, Road::Random(road)).unwrap();
//! let mc = random.monte_carlo(128, &MonteCarloOptions::default()).unwrap();
//! assert!(mc.probes[0].impact_factor.mean > run.probes[0].impact_factor);
//! ```

use std::ops::ControlFlow;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use crate::analysis::covariance::{CovarianceResult, CovarianceSettings, propagate_covariance};
use crate::analysis::monte_carlo::{
    MonteCarloPart, merge_monte_carlo_parts, run_monte_carlo_cancellable, run_monte_carlo_part,
};
use crate::analysis::{MonteCarloResult, RunReport, StaticReference, probe_references, run_once};
use crate::error::VbiError;
use crate::model::Model;
use crate::road::inputs::RandomRoad;
use crate::road::{ProfileInputs, RoadProfile, SmoothRoad, WheelInputGenerator};
use crate::solve::StepPlan;

/// The road under the wheels, one way to say each.
#[derive(Clone)]
pub enum Road {
    /// A perfectly smooth road (one deterministic run).
    Smooth,
    /// A deterministic profile r(x), e.g. a measured one or a bump.
    Profile(Arc<dyn RoadProfile>),
    /// A random road and its wheel-input model.
    Random(RandomRoad),
}

impl std::fmt::Debug for Road {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Road::Smooth => write!(f, "Road::Smooth"),
            Road::Profile(_) => write!(f, "Road::Profile(..)"),
            Road::Random(r) => write!(f, "Road::Random({r:?})"),
        }
    }
}

/// Options of [`Simulation::monte_carlo`].
#[derive(Default)]
pub struct MonteCarloOptions<'a> {
    /// Called with the number of samples each finished block contributed; returning
    /// `ControlFlow::Break(())` cancels the run (it then ends with
    /// [`VbiError::Interrupted`] after the blocks in flight). `None`: no callback.
    pub progress: Option<&'a (dyn Fn(usize) -> ControlFlow<()> + Sync)>,
}

/// A scenario ready to run.
pub struct Simulation {
    model: Model,
    plan: StepPlan,
    references: Vec<StaticReference>,
    road: Road,
    generator: Box<dyn WheelInputGenerator>,
}

impl std::fmt::Debug for Simulation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Simulation").field("steps", &self.plan.steps()).field("road", &self.road).finish()
    }
}

impl Simulation {
    /// Build the step plan and the static references of `model`, on `road`. Errors:
    /// a run that does not end, a singular step, an invalid random road.
    pub fn new(model: Model, road: Road) -> Result<Simulation, VbiError> {
        let generator: Box<dyn WheelInputGenerator> = match &road {
            Road::Smooth => Box::new(ProfileInputs { profile: SmoothRoad, label: "smooth road".into() }),
            Road::Profile(p) => Box::new(ProfileInputs { profile: SharedProfile(p.clone()), label: "profile".into() }),
            Road::Random(r) => {
                r.validate()?;
                Box::new(r.clone())
            }
        };
        let plan = StepPlan::new(&model)?;
        let references = probe_references(&model);
        Ok(Simulation { model, plan, references, road, generator })
    }

    /// The model.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// The step plan (built from [`Self::model`]).
    pub fn plan(&self) -> &StepPlan {
        &self.plan
    }

    /// The static references of the probes (R_sm, moment).
    pub fn references(&self) -> &[StaticReference] {
        &self.references
    }

    /// The road.
    pub fn road(&self) -> &Road {
        &self.road
    }

    /// The road as a wheel-input generator.
    pub fn generator(&self) -> &dyn WheelInputGenerator {
        self.generator.as_ref()
    }

    /// Sample `sample` (its own random stream; any value on a deterministic road),
    /// with its full histories.
    pub fn run(&self, sample: u64) -> Result<RunReport, VbiError> {
        run_once(&self.model, &self.plan, &self.references, self.generator.as_ref(), sample, true)
    }

    /// [`Self::run`] without the histories (extremes, impact factors, lift-off and
    /// separations only): less memory and time for a long run.
    pub fn run_without_history(&self, sample: u64) -> Result<RunReport, VbiError> {
        run_once(&self.model, &self.plan, &self.references, self.generator.as_ref(), sample, false)
    }

    /// Samples 0..`samples` and their statistics. Results do not depend on the number
    /// of threads.
    pub fn monte_carlo(&self, samples: usize, options: &MonteCarloOptions<'_>) -> Result<MonteCarloResult, VbiError> {
        cancellable(options, |progress, cancelled| {
            run_monte_carlo_cancellable(
                &self.model,
                &self.plan,
                &self.references,
                self.generator.as_ref(),
                samples,
                progress,
                cancelled,
            )
        })
    }

    /// The signs of a unit mistake in the model and its road
    /// ([`crate::analysis::plausibility`]): the first frequency, the static deflection,
    /// a deterministic road's elevations under the wheels, the acceleration, the tyres'
    /// static deflection.
    pub fn plausibility(&self) -> Vec<crate::analysis::plausibility::Finding> {
        let schedule = &self.plan.schedule;
        let peak_elevation = match &self.road {
            Road::Profile(profile) => Some(
                (0..schedule.point_count())
                    .flat_map(|n| (0..schedule.wheel_count()).map(move |j| schedule.wheel_position(n, j)))
                    .map(|x| profile.elevation(x).abs())
                    .fold(0.0, f64::max),
            ),
            _ => None,
        };
        crate::analysis::plausibility::plausibility(&self.model, schedule, &self.references, peak_elevation)
    }

    /// Samples `range` of an N-sample Monte Carlo study (one part of a split study;
    /// see [`crate::analysis::monte_carlo::check_sample_range`] for the allowed ranges).
    /// [`Simulation::merge_parts`] turns parts that cover 0..N into the result of one
    /// N-sample run, bit for bit.
    pub fn monte_carlo_part(
        &self,
        samples: usize,
        range: std::ops::Range<usize>,
        options: &MonteCarloOptions<'_>,
    ) -> Result<MonteCarloPart, VbiError> {
        cancellable(options, |progress, cancelled| {
            run_monte_carlo_part(
                &self.model,
                &self.plan,
                &self.references,
                self.generator.as_ref(),
                samples,
                range,
                progress,
                cancelled,
            )
        })
    }

    /// Merge parts of one study (any order) into the result one run gives.
    pub fn merge_parts(&self, parts: Vec<MonteCarloPart>) -> Result<MonteCarloResult, VbiError> {
        merge_monte_carlo_parts(&self.plan, &self.references, parts)
    }

    /// The exact mean and covariance of the response (a random road only).
    pub fn covariance(&self, settings: &CovarianceSettings) -> Result<CovarianceResult, VbiError> {
        let Road::Random(road) = &self.road else {
            return Err(VbiError::Road("covariance propagation needs a random road".into()));
        };
        propagate_covariance(&self.model, &self.plan, &self.references, road, settings)
    }
}

/// A shared profile as a [`RoadProfile`].
struct SharedProfile(Arc<dyn RoadProfile>);

impl RoadProfile for SharedProfile {
    fn elevation(&self, x: f64) -> f64 {
        self.0.elevation(x)
    }
    fn slope(&self, x: f64) -> f64 {
        self.0.slope(x)
    }
}

/// Run `work` with a progress callback that forwards to `options.progress` and raises
/// the cancellation flag the engine checks once the callback answers `Break`.
fn cancellable<T>(options: &MonteCarloOptions<'_>, work: impl FnOnce(&(dyn Fn(usize) + Sync), &AtomicBool) -> T) -> T {
    let cancelled = AtomicBool::new(false);
    let progress = |n: usize| {
        if let Some(callback) = options.progress
            && callback(n).is_break()
        {
            cancelled.store(true, Ordering::Relaxed);
        }
    };
    work(&progress, &cancelled)
}

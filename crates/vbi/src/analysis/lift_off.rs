//! Lift-off over a study, and whether its impact factors are within the model's validity.
//!
//! With linear (bilateral) contact a tyre can pull the deck up: a negative contact force
//! is lift-off, outside the model's validity (docs/contact.md). One run that lifts off,
//! or a Monte Carlo study in which more than [`VALIDITY_SHARE`] of the samples lift off,
//! gives impact factors that are outside the model's validity. With unilateral contact
//! the separations are modelled, and the result stays valid.

use super::monte_carlo::MonteCarloResult;
use super::single::RunReport;

/// Largest share of samples that may lift off before a Monte Carlo result is marked
/// outside the model's validity (0.05 = 5 %).
pub const VALIDITY_SHARE: f64 = 0.05;

/// One sample's lift-off.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SampleLiftOff {
    /// Sample index.
    pub sample: u64,
    /// Its most negative contact force over wheels and time, N.
    pub min_contact_force: f64,
    /// Time points with a negative contact force of some wheel.
    pub points: usize,
    /// Those points × the time step, s.
    pub time: f64,
    /// First time with a negative contact force, s.
    pub first_time: f64,
}

/// Lift-off over the samples of a study (one run: one sample).
#[derive(Debug, Clone, PartialEq)]
pub struct LiftOffSummary {
    /// Samples in the study.
    pub samples: usize,
    /// Samples in which some wheel's contact force went negative (linear contact) or a
    /// wheel separated (unilateral contact).
    pub samples_with_lift_off: usize,
    /// `samples_with_lift_off / samples`.
    pub share: f64,
    /// The sample with the most negative contact force (linear contact; `None`: no
    /// lift-off).
    pub most_negative: Option<SampleLiftOff>,
    /// The sample with the longest time with a negative contact force.
    pub longest: Option<SampleLiftOff>,
    /// The earliest lift-off over all samples, s.
    pub first_time: Option<f64>,
    /// True with unilateral contact (separations are modelled, not a fault).
    pub unilateral: bool,
}

/// Whether a study's impact factors are within the model's validity, and why not.
#[derive(Debug, Clone, PartialEq)]
pub struct Validity {
    /// False when the linear contact model was used beyond its validity.
    pub valid: bool,
    /// Why not (`None` when valid).
    pub reason: Option<String>,
}

impl LiftOffSummary {
    /// The lift-off of a Monte Carlo run; `dt` is the time step, s.
    pub fn of_monte_carlo(mc: &MonteCarloResult, dt: f64) -> Self {
        let unilateral = mc.per_sample.first().is_some_and(|s| s.contact.is_some());
        let lifted = || mc.per_sample.iter().filter(|s| s.lifted_off && s.first_lift_off_time.is_some());
        let of = |s: &super::monte_carlo::SampleResult| SampleLiftOff {
            sample: s.index,
            min_contact_force: s.min_contact_force,
            points: s.lift_off_points,
            time: s.lift_off_points as f64 * dt,
            first_time: s.first_lift_off_time.unwrap_or(f64::NAN),
        };
        // Ties go to the lowest index (samples are in index order).
        let most_negative = lifted().fold(None::<&super::monte_carlo::SampleResult>, |best, s| match best {
            Some(b) if b.min_contact_force <= s.min_contact_force => Some(b),
            _ => Some(s),
        });
        let longest = lifted().fold(None::<&super::monte_carlo::SampleResult>, |best, s| match best {
            Some(b) if b.lift_off_points >= s.lift_off_points => Some(b),
            _ => Some(s),
        });
        let first_time = lifted().filter_map(|s| s.first_lift_off_time).reduce(f64::min);
        Self {
            samples: mc.samples,
            samples_with_lift_off: mc.lift_off_samples,
            share: mc.lift_off_samples as f64 / mc.samples.max(1) as f64,
            most_negative: most_negative.map(of),
            longest: longest.map(of),
            first_time,
            unilateral,
        }
    }

    /// The lift-off of one run (sample `sample`); `dt` is the time step, s.
    pub fn of_run(report: &RunReport, sample: u64, dt: f64) -> Self {
        let unilateral = report.contact.is_some();
        let lifted = match &report.contact {
            Some(c) => c.separations.iter().any(|&n| n > 0),
            None => !report.lift_off.is_empty(),
        };
        let one = (!report.lift_off.is_empty()).then(|| {
            let points = report.lift_off.iter().map(|e| e.steps).max().unwrap_or(0);
            SampleLiftOff {
                sample,
                min_contact_force: report.lift_off.iter().map(|e| e.min_force).fold(f64::INFINITY, f64::min),
                points,
                time: points as f64 * dt,
                first_time: report.lift_off.iter().map(|e| e.first_time).fold(f64::INFINITY, f64::min),
            }
        });
        Self {
            samples: 1,
            samples_with_lift_off: usize::from(lifted),
            share: if lifted { 1.0 } else { 0.0 },
            most_negative: one,
            longest: one,
            first_time: one.map(|o| o.first_time),
            unilateral,
        }
    }

    /// Whether the impact factors are within the model's validity: not with linear
    /// contact when the run lifts off (one run) or more than [`VALIDITY_SHARE`] of the
    /// samples do.
    pub fn validity(&self) -> Validity {
        let outside =
            !self.unilateral && self.samples_with_lift_off > 0 && (self.samples == 1 || self.share > VALIDITY_SHARE);
        if !outside {
            return Validity { valid: true, reason: None };
        }
        let what = if self.samples == 1 {
            "the run lifts off (a contact force went negative)".to_string()
        } else {
            format!(
                "lift-off in {} of {} samples ({:.1} %, more than {:.0} %)",
                self.samples_with_lift_off,
                self.samples,
                100.0 * self.share,
                100.0 * VALIDITY_SHARE
            )
        };
        Validity {
            valid: false,
            reason: Some(format!(
                "{what}: the linear contact model lets a tyre pull the deck, so the impact factor is outside the \
                 model's validity; use `vehicle.contact = \"unilateral\"`"
            )),
        }
    }
}

/// The reliability index β below which a contact force is negative with a probability
/// above [`VALIDITY_SHARE`] at that instant: Φ(−β) = 0.05 at β = 1.6449.
pub const VALIDITY_RELIABILITY_INDEX: f64 = 1.644_853_626_951_472_2;

/// The validity of a covariance propagation from each wheel's smallest reliability
/// index against lift-off (mean/std of its contact force over the run): below
/// [`VALIDITY_RELIABILITY_INDEX`], more than [`VALIDITY_SHARE`] of the roads lift off at
/// that instant (so at least as many over the run), and the result is outside the
/// linear contact model's validity.
pub fn covariance_validity(min_reliability_index: &[f64]) -> Validity {
    let worst = min_reliability_index.iter().copied().fold(f64::INFINITY, f64::min);
    if worst >= VALIDITY_RELIABILITY_INDEX || worst.is_nan() {
        return Validity { valid: true, reason: None };
    }
    Validity {
        valid: false,
        reason: Some(format!(
            "the smallest reliability index of a contact force, mean/std = {worst:.3}, is below {:.3}: more than \
             {:.0} % of roads lift off, the linear contact model lets a tyre pull the deck, so the impact factor is \
             outside the model's validity",
            VALIDITY_RELIABILITY_INDEX,
            100.0 * VALIDITY_SHARE
        )),
    }
}

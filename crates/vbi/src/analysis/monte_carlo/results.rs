//! What a Monte Carlo run returns: per-sample results, per-probe statistics and the
//! ensemble envelopes.

use super::super::reference::StaticReference;
use crate::solve::contact::ContactRecord;

/// Summary statistics of one quantity over the samples.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SummaryStats {
    /// Mean.
    pub mean: f64,
    /// Sample standard deviation (n − 1 in the denominator; 0 for one sample).
    pub std: f64,
    /// Standard error of the mean, std/√n.
    pub sem: f64,
    /// 5th percentile (linear interpolation between order statistics).
    pub p05: f64,
    /// Median.
    pub p50: f64,
    /// 95th percentile.
    pub p95: f64,
    /// Smallest value.
    pub min: f64,
    /// Largest value.
    pub max: f64,
}

impl SummaryStats {
    /// Statistics of `values` (in a fixed order, so the result is reproducible).
    pub fn of(values: &[f64]) -> SummaryStats {
        let n = values.len();
        if n == 0 {
            return SummaryStats {
                mean: f64::NAN,
                std: f64::NAN,
                sem: f64::NAN,
                p05: f64::NAN,
                p50: f64::NAN,
                p95: f64::NAN,
                min: f64::NAN,
                max: f64::NAN,
            };
        }
        let mean = values.iter().sum::<f64>() / n as f64;
        let var =
            if n > 1 { values.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / (n - 1) as f64 } else { 0.0 };
        let std = var.sqrt();
        let mut sorted = values.to_vec();
        sorted.sort_by(f64::total_cmp);
        let q = |p: f64| {
            let h = p * (n - 1) as f64;
            let lo = h.floor() as usize;
            let hi = (lo + 1).min(n - 1);
            sorted[lo] + (h - lo as f64) * (sorted[hi] - sorted[lo])
        };
        SummaryStats {
            mean,
            std,
            sem: std / (n as f64).sqrt(),
            p05: q(0.05),
            p50: q(0.5),
            p95: q(0.95),
            min: sorted[0],
            max: sorted[n - 1],
        }
    }
}

/// What one sample produced.
#[derive(Debug, Clone, PartialEq)]
pub struct SampleResult {
    /// Sample index (its random stream).
    pub index: u64,
    /// R_dm per probe, m.
    pub max_dynamic_deflection: Vec<f64>,
    /// Impact factor on deflection per probe.
    pub impact_factor: Vec<f64>,
    /// Impact factor on moment per probe.
    pub moment_impact_factor: Vec<f64>,
    /// True if any wheel's contact force went negative (linear contact), or any wheel
    /// separated (unilateral contact).
    pub lifted_off: bool,
    /// The most negative contact force of any wheel over the run, N (the linear
    /// contact force G + kt(h − z) + ct(ḣ − ż), negative where a tyre would pull the
    /// deck; +∞ when no wheel has a contact DOF).
    pub min_contact_force: f64,
    /// Time points at which some wheel's linear contact force was negative (× the time
    /// step: the time in flight).
    pub lift_off_points: usize,
    /// The first time a wheel's linear contact force was negative, s (`None`: never).
    pub first_lift_off_time: Option<f64>,
    /// What the unilateral contact did (`None` with linear contact).
    pub contact: Option<ContactRecord>,
}

/// Statistics at one probe.
#[derive(Debug, Clone, PartialEq)]
pub struct ProbeStatistics {
    /// Probe position, m.
    pub position: f64,
    /// Static reference.
    pub reference: StaticReference,
    /// R_dm over samples, m.
    pub max_dynamic_deflection: SummaryStats,
    /// I on deflection.
    pub impact_factor: SummaryStats,
    /// I on moment.
    pub moment_impact_factor: SummaryStats,
}

/// The result of a Monte Carlo run.
#[derive(Debug, Clone, PartialEq)]
pub struct MonteCarloResult {
    /// Number of samples.
    pub samples: usize,
    /// Per-sample results, in index order.
    pub per_sample: Vec<SampleResult>,
    /// Per-probe statistics.
    pub probes: Vec<ProbeStatistics>,
    /// Times of the envelope, s.
    pub time: Vec<f64>,
    /// Front-axle position at each time, m.
    pub front_position: Vec<f64>,
    /// Ensemble mean of the deflection, `[probe][time point]`, m (down).
    pub envelope_mean: Vec<Vec<f64>>,
    /// Ensemble standard deviation of the deflection (n − 1), `[probe][time point]`, m.
    pub envelope_std: Vec<Vec<f64>>,
    /// Number of samples in which a wheel lifted off (linear contact) or separated
    /// (unilateral contact).
    pub lift_off_samples: usize,
    /// Unilateral contact: the number of (step, pattern) maps that were built.
    pub contact_maps: usize,
}

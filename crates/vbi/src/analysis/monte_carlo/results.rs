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
    /// 99th percentile.
    pub p99: f64,
    /// Distribution-free 95 % confidence intervals of the fractiles p05, p50, p95 and
    /// p99 from order statistics ([`QuantileInterval::of`]).
    pub intervals: FractileIntervals,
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
                p99: f64::NAN,
                intervals: FractileIntervals::default(),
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
            p99: q(0.99),
            intervals: FractileIntervals {
                p05: QuantileInterval::of(&sorted, 0.05),
                p50: QuantileInterval::of(&sorted, 0.5),
                p95: QuantileInterval::of(&sorted, 0.95),
                p99: QuantileInterval::of(&sorted, 0.99),
            },
            min: sorted[0],
            max: sorted[n - 1],
        }
    }
}

/// Confidence level of [`QuantileInterval`]: 95 %.
pub const FRACTILE_CONFIDENCE: f64 = 0.95;

/// A distribution-free confidence interval [X₍ₗ₎, X₍ᵤ₎] of the p-fractile ξ_p from the
/// order statistics of n independent samples.
///
/// The number B of samples below ξ_p is Binomial(n, p), so for a continuous law
/// P(X₍ₗ₎ ≤ ξ_p < X₍ᵤ₎) = P(l ≤ B ≤ u − 1) exactly (David & Nagaraja, *Order
/// Statistics*, 3rd ed. 2003, §7.1). The ranks are the tightest equal-tailed pair: l is
/// the largest with P(B < l) ≤ 2.5 % and u the smallest with P(B ≥ u) ≤ 2.5 %, so the
/// coverage is at least 95 %. Where n is too small for a side (e.g. the upper side of
/// p99 with fewer than ~370 samples) that bound is `None`: unbounded.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct QuantileInterval {
    /// Lower bound X₍ₗ₎, or `None` (−∞).
    pub lower: Option<f64>,
    /// Upper bound X₍ᵤ₎, or `None` (+∞).
    pub upper: Option<f64>,
    /// The exact coverage P(l ≤ B ≤ u − 1) of the ranks used.
    pub coverage: f64,
    /// The 1-based ranks (l, u) (0 or n + 1 for an unbounded side).
    pub ranks: (usize, usize),
}

impl QuantileInterval {
    /// The interval of the `p`-fractile from `sorted` values (ascending, in a fixed
    /// order). Empty input gives an unbounded interval with coverage 0.
    pub fn of(sorted: &[f64], p: f64) -> QuantileInterval {
        let n = sorted.len();
        if n == 0 || !(p > 0.0 && p < 1.0) {
            return QuantileInterval::default();
        }
        let tail = 0.5 * (1.0 - FRACTILE_CONFIDENCE);
        let pmf = binomial_pmf(n, p);
        // below[k] = P(B < k) for k = 0..=n+1.
        let mut below = Vec::with_capacity(n + 2);
        let mut acc = 0.0;
        below.push(0.0);
        for value in &pmf {
            acc += value;
            below.push(acc.min(1.0));
        }
        // l: largest k in 1..=n with P(B < k) ≤ tail (0 if none).
        let lower_rank = (1..=n).rev().find(|&k| below[k] <= tail).unwrap_or(0);
        // u: smallest k in 1..=n with P(B ≥ k) = 1 − P(B < k) ≤ tail (n + 1 if none).
        let upper_rank = (1..=n).find(|&k| 1.0 - below[k] <= tail).unwrap_or(n + 1);
        let coverage = below[upper_rank.min(n + 1)] - below[lower_rank];
        QuantileInterval {
            lower: (lower_rank >= 1).then(|| sorted[lower_rank - 1]),
            upper: (upper_rank <= n).then(|| sorted[upper_rank - 1]),
            coverage,
            ranks: (lower_rank, upper_rank),
        }
    }
}

/// P(B = k), k = 0..=n, for B ~ Binomial(n, p), by the ratio recurrence in logarithms
/// (no factorials; the tails underflow to 0, harmlessly).
fn binomial_pmf(n: usize, p: f64) -> Vec<f64> {
    let ratio = (p / (1.0 - p)).ln();
    let mut log_pmf = n as f64 * (1.0 - p).ln();
    let mut pmf = Vec::with_capacity(n + 1);
    for k in 0..=n {
        pmf.push(log_pmf.exp());
        if k < n {
            log_pmf += ((n - k) as f64 / (k + 1) as f64).ln() + ratio;
        }
    }
    pmf
}

/// The 95 % intervals of the four reported fractiles.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FractileIntervals {
    /// Interval of p05.
    pub p05: QuantileInterval,
    /// Interval of p50.
    pub p50: QuantileInterval,
    /// Interval of p95.
    pub p95: QuantileInterval,
    /// Interval of p99.
    pub p99: QuantileInterval,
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

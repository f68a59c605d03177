//! The distribution of the maximum over a run from the exact time-varying second
//! moments of a Gaussian response and its rate.
//!
//! The covariance propagation gives, at every time point t, the mean and the covariance
//! of (X, Ẋ) for a response X (a deflection or a moment). Since the inputs are Gaussian
//! and the system is linear, X is a non-stationary Gaussian process, and the law of its
//! maximum over the run follows from the rate of its up-crossings of a level b:
//!
//! ```text
//! ν⁺(b, t) = ∫₀^∞ ẋ·f(b, ẋ; t) dẋ                                    (Rice 1944, Eq. 3.3-5)
//!          = φ(z)/σ · [σ_c·φ(m/σ_c) + m·Φ(m/σ_c)],
//! z = (b − μ)/σ,  m = μ̇ + c·(b − μ)/σ²,  σ_c² = σ̇ₓ² − c²/σ²,
//! ```
//!
//! with μ, σ the mean and std of X, μ̇, σ̇ₓ those of Ẋ and c = Cov(X, Ẋ); m and σ_c are
//! the mean and std of Ẋ given X = b (the non-stationary form of Rice's formula, e.g.
//! Lutes & Sarkani, *Random Vibrations*, 2004, Eq. 11.9). Two hazards are offered
//! ([`MaximumMethod`]):
//!
//! - **`rice-poisson`**: up-crossings form a Poisson process,
//!   P(max ≤ b) = P(X(0) ≤ b)·exp(−∫ν⁺ dt) (Rice; Cramér & Leadbetter 1967 §12);
//! - **`rice-markov`** (default): the two-state Markov hazard ν⁺(b, t)/P(X(t) ≤ b)
//!   (Vanmarcke 1975, J. Appl. Mech. 42:215, the "two-state Markov" assumption; Lutes &
//!   Sarkani 2004 §11.5): an up-crossing can only happen from below, so the rate is
//!   conditioned on being below.
//!
//! Both are then bounded by the exact pointwise bound P(max ≤ b) ≤ min_t P(X(t) ≤ b).
//!
//! **The mean-driven part is integrated exactly.** Where the deterministic mean moves
//! the process through the level (the moving load's influence line), the rate is a spike
//! φ(z)·(−ż) much narrower than a time step when σ is small. Writing
//! σ_c·φ(k) + m·Φ(k) = max(m, 0) + σ_c·[φ(k) − |k|·Φ(−|k|)], k = m/σ_c, and using
//! m = −σ·ż (exact, since σ̇ = c/σ), the first term integrates in closed form over a step
//! (Φ(z_n) − Φ(z_{n+1}) for Poisson, ln Φ(z_{n+1}) − ln Φ(z_n) for Markov, where z falls),
//! and only the smooth random-excursion term is integrated by the trapezoidal rule.
//! With the Markov hazard, a fully correlated process then gives exactly
//! P(max ≤ b) = P(X(t*) ≤ b) at the peak time t*: the deterministic limit.
//!
//! **Where it is poor** (measured figures in `docs/covariance.md`):
//! - neither hazard models the *clumping* of crossings of a narrow-band process
//!   (Vanmarcke's envelope correction needs the spectral moment λ₁, which the state
//!   covariance does not hold); both over-estimate the rate at high levels for a lightly
//!   damped response, so the upper fractiles are conservative;
//! - Poisson is poor at low levels: it counts every passage of the mean through the level
//!   as an independent event (bounded here by the pointwise law);
//! - the maximum over the discrete time points (what a simulation records) is below the
//!   continuous maximum; the difference shrinks with the time step.

use crate::error::{Subsystem, VbiError};

/// How the up-crossings are turned into a law of the maximum.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum MaximumMethod {
    /// Independent (Poisson) up-crossings, Rice's rate.
    Poisson,
    /// The two-state Markov hazard ν⁺/P(X ≤ b) (the default).
    #[default]
    Markov,
}

impl MaximumMethod {
    /// The name written to summary.json (`"rice-poisson"`, `"rice-markov"`).
    pub fn name(self) -> &'static str {
        match self {
            MaximumMethod::Poisson => "rice-poisson",
            MaximumMethod::Markov => "rice-markov",
        }
    }

    /// Every method with its name.
    pub const ALL: [MaximumMethod; 2] = [MaximumMethod::Poisson, MaximumMethod::Markov];
}

/// The exact second moments of a Gaussian process X and its rate Ẋ at the time points.
/// All slices have one entry per time point.
#[derive(Debug, Clone, Copy)]
pub struct ProcessMoments<'a> {
    /// Times, s, increasing.
    pub time: &'a [f64],
    /// E[X].
    pub mean: &'a [f64],
    /// std X (≥ 0).
    pub std: &'a [f64],
    /// E[Ẋ], per s.
    pub mean_rate: &'a [f64],
    /// std Ẋ, per s.
    pub std_rate: &'a [f64],
    /// Cov(X, Ẋ), per s.
    pub covariance_rate: &'a [f64],
}

/// Standard normal density.
fn normal_pdf(z: f64) -> f64 {
    const INV_SQRT_2PI: f64 = 0.398_942_280_401_432_7;
    INV_SQRT_2PI * (-0.5 * z * z).exp()
}

/// Standard normal distribution function, accurate in both tails (libm's erfc).
pub fn normal_cdf(z: f64) -> f64 {
    0.5 * libm::erfc(-z * std::f64::consts::FRAC_1_SQRT_2)
}

/// The quantities of one time point that do not depend on the level.
#[derive(Debug, Clone, Copy)]
struct Point {
    mean: f64,
    std: f64,
    mean_rate: f64,
    /// c/σ² (0 where σ = 0).
    regression: f64,
    /// std of Ẋ given X (σ_c).
    conditional_std: f64,
}

impl Point {
    fn at(m: &ProcessMoments<'_>, i: usize) -> Point {
        let std = m.std[i].max(0.0);
        let var = std * std;
        let (regression, conditional_var) = if var > 0.0 {
            let c = m.covariance_rate[i];
            (c / var, (m.std_rate[i] * m.std_rate[i] - c * c / var).max(0.0))
        } else {
            (0.0, 0.0)
        };
        Point { mean: m.mean[i], std, mean_rate: m.mean_rate[i], regression, conditional_std: conditional_var.sqrt() }
    }

    /// Standardized level z = (b − μ)/σ (±∞ where σ = 0).
    fn z(&self, level: f64) -> f64 {
        if self.std > 0.0 {
            (level - self.mean) / self.std
        } else if level >= self.mean {
            f64::INFINITY
        } else {
            f64::NEG_INFINITY
        }
    }

    /// z, Φ(z), ln Φ(z) and the random-excursion rate at a level, with one tail
    /// evaluation of Φ. Far above the mean (z > 9) the point contributes nothing
    /// (Φ(−9) = 1.1e-19) and the special functions are skipped.
    fn at_level(&self, level: f64) -> AtLevel {
        let z = self.z(level);
        if z > 9.0 {
            return AtLevel { z, cdf: 1.0, ln_cdf: 0.0, excursion: 0.0 };
        }
        if z == f64::NEG_INFINITY {
            return AtLevel { z, cdf: 0.0, ln_cdf: f64::NEG_INFINITY, excursion: 0.0 };
        }
        let tail = normal_cdf(-z.abs());
        let (cdf, ln_cdf) = if z > 0.0 { (1.0 - tail, (-tail).ln_1p()) } else { (tail, tail.ln()) };
        let (excursion, _) = self.excursion_rate(level);
        AtLevel { z, cdf, ln_cdf, excursion }
    }

    /// The random-excursion part of Rice's rate, φ(z)/σ·σ_c·[φ(k) − |k|Φ(−|k|)], and z.
    fn excursion_rate(&self, level: f64) -> (f64, f64) {
        let z = self.z(level);
        if !(self.std > 0.0 && self.conditional_std > 0.0 && z.is_finite()) {
            return (0.0, z);
        }
        let density = normal_pdf(z) / self.std;
        if density == 0.0 {
            return (0.0, z);
        }
        let m = self.mean_rate + self.regression * (level - self.mean);
        let k = (m / self.conditional_std).abs();
        let g = (normal_pdf(k) - k * normal_cdf(-k)).max(0.0);
        (density * self.conditional_std * g, z)
    }

    /// Rice's full up-crossing rate ν⁺(b, t).
    fn rice_rate(&self, level: f64) -> f64 {
        let (excursion, z) = self.excursion_rate(level);
        if !(self.std > 0.0 && z.is_finite()) {
            return 0.0;
        }
        let m = self.mean_rate + self.regression * (level - self.mean);
        excursion + normal_pdf(z) / self.std * m.max(0.0)
    }
}

/// What one time point gives at one level.
#[derive(Debug, Clone, Copy)]
struct AtLevel {
    z: f64,
    cdf: f64,
    ln_cdf: f64,
    excursion: f64,
}

/// Rice's up-crossing rate ν⁺(b) of a Gaussian process at one instant, per s, from the
/// mean and std of X and Ẋ and their covariance (module docs).
pub fn up_crossing_rate(level: f64, mean: f64, std: f64, mean_rate: f64, std_rate: f64, covariance_rate: f64) -> f64 {
    let moments = ProcessMoments {
        time: &[0.0],
        mean: &[mean],
        std: &[std],
        mean_rate: &[mean_rate],
        std_rate: &[std_rate],
        covariance_rate: &[covariance_rate],
    };
    Point::at(&moments, 0).rice_rate(level)
}

/// P(max over the run ≤ b) for a process, by one method. Cheap to evaluate repeatedly:
/// the level-free parts of every time point are computed once.
#[derive(Debug, Clone)]
pub struct MaximumLaw {
    points: Vec<Point>,
    time: Vec<f64>,
    method: MaximumMethod,
}

impl MaximumLaw {
    /// The law of the maximum of the process with these moments. Errors: slices of
    /// different lengths, no time point, or a non-finite moment.
    pub fn new(moments: &ProcessMoments<'_>, method: MaximumMethod) -> Result<MaximumLaw, VbiError> {
        let n = moments.time.len();
        let lengths = [
            moments.mean.len(),
            moments.std.len(),
            moments.mean_rate.len(),
            moments.std_rate.len(),
            moments.covariance_rate.len(),
        ];
        if n == 0 || lengths.iter().any(|&l| l != n) {
            return Err(VbiError::invalid(
                Subsystem::Road,
                "process moments",
                "one value of each moment per time point, at least one point",
                n as f64,
            ));
        }
        for i in 0..n {
            let values = [
                moments.time[i],
                moments.mean[i],
                moments.std[i],
                moments.mean_rate[i],
                moments.std_rate[i],
                moments.covariance_rate[i],
            ];
            if let Some(v) = values.iter().find(|v| !v.is_finite()) {
                return Err(VbiError::invalid(Subsystem::Road, "process moments", "finite", *v));
            }
        }
        Ok(MaximumLaw { points: (0..n).map(|i| Point::at(moments, i)).collect(), time: moments.time.to_vec(), method })
    }

    /// The method.
    pub fn method(&self) -> MaximumMethod {
        self.method
    }

    /// Largest mean over the run.
    pub fn max_mean(&self) -> f64 {
        self.points.iter().map(|p| p.mean).fold(f64::NEG_INFINITY, f64::max)
    }

    /// Largest std over the run.
    pub fn max_std(&self) -> f64 {
        self.points.iter().map(|p| p.std).fold(0.0, f64::max)
    }

    /// P(max over the run ≤ `level`).
    pub fn cdf(&self, level: f64) -> f64 {
        let markov = self.method == MaximumMethod::Markov;
        // ln P(max ≤ b): start below, then minus the integrated hazard.
        let first = self.points[0].at_level(level);
        let mut log_survival = first.ln_cdf;
        let mut pointwise_min = first.cdf;
        if first.cdf == 0.0 {
            return 0.0;
        }
        let hazard = |l: &AtLevel| if markov { l.excursion / l.cdf.max(f64::MIN_POSITIVE) } else { l.excursion };
        let mut previous = first;
        let mut h_prev = hazard(&first);
        for i in 1..self.points.len() {
            let here = self.points[i].at_level(level);
            if here.cdf == 0.0 {
                return 0.0;
            }
            let h = hazard(&here);
            let dt = self.time[i] - self.time[i - 1];
            log_survival -= 0.5 * (h + h_prev) * dt;
            if here.z < previous.z {
                // The mean-driven passage, integrated exactly over the step.
                log_survival -= if markov { previous.ln_cdf - here.ln_cdf } else { previous.cdf - here.cdf };
            }
            pointwise_min = pointwise_min.min(here.cdf);
            previous = here;
            h_prev = h;
        }
        log_survival.exp().min(pointwise_min).clamp(0.0, 1.0)
    }

    /// The level b with P(max ≤ b) = `probability` (0 < p < 1), to 1e-10 of the
    /// largest std. A process with no variance returns its largest mean.
    pub fn quantile(&self, probability: f64) -> f64 {
        let scale = self.max_std();
        if scale == 0.0 {
            return self.max_mean();
        }
        let (a, b) = self.bracket();
        self.solve(probability, (a, self.cdf(a)), (b, self.cdf(b)), 1e-10)
    }

    /// Levels that certainly bracket every fractile of interest: P(max ≤ top − 12σ) ≤
    /// Φ(−12), and above the pointwise envelope + 12σ the crossing rate is below φ(12).
    fn bracket(&self) -> (f64, f64) {
        let scale = self.max_std();
        let envelope = self.points.iter().map(|p| p.mean + p.std).fold(f64::NEG_INFINITY, f64::max);
        (self.max_mean() - 12.0 * scale, envelope + 12.0 * scale)
    }

    /// Solve P(max ≤ b) = p inside a bracket with known values, by Illinois false
    /// position with every third step a bisection (so the bracket at least halves every
    /// three steps), until the bracket is narrower than `relative_tolerance` of the
    /// largest std.
    fn solve(
        &self,
        probability: f64,
        (mut a, fa): (f64, f64),
        (mut b, fb): (f64, f64),
        relative_tolerance: f64,
    ) -> f64 {
        let (mut fa, mut fb) = (fa - probability, fb - probability);
        if fa >= 0.0 {
            return a;
        }
        if fb <= 0.0 {
            return b;
        }
        let tolerance = relative_tolerance * self.max_std();
        let mut side = 0;
        for step in 0..300 {
            if b - a < tolerance {
                break;
            }
            let mut c = if step % 3 == 2 { 0.5 * (a + b) } else { (a * fb - b * fa) / (fb - fa) };
            if !(c > a && c < b) {
                c = 0.5 * (a + b);
            }
            let fc = self.cdf(c) - probability;
            if fc == 0.0 {
                return c;
            }
            if fc < 0.0 {
                a = c;
                fa = fc;
                if side == -1 {
                    fb *= 0.5;
                }
                side = -1;
            } else {
                b = c;
                fb = fc;
                if side == 1 {
                    fa *= 0.5;
                }
                side = 1;
            }
        }
        // The bracket's end nearer the root by linear interpolation.
        (a * fb - b * fa) / (fb - fa)
    }

    /// The fractile `probability` from a table of P(max ≤ b) on increasing levels, refined
    /// inside the table's bracketing interval.
    fn quantile_in_table(&self, probability: f64, levels: &[f64], cdf: &[f64]) -> f64 {
        match cdf.iter().position(|&f| f >= probability) {
            Some(0) => self.quantile(probability),
            Some(i) => self.solve(probability, (levels[i - 1], cdf[i - 1]), (levels[i], cdf[i]), 1e-8),
            None => self.quantile(probability),
        }
    }
}

/// Fractiles and mean of the maximum, with its distribution function on a level grid.
#[derive(Debug, Clone, PartialEq)]
pub struct MaximumDistribution {
    /// The approximation used.
    pub method: MaximumMethod,
    /// Levels b, in the unit of the process, increasing; from P = 1e-4 to P = 1 − 1e-6.
    pub levels: Vec<f64>,
    /// P(max ≤ b) at each level.
    pub probability: Vec<f64>,
    /// 5 % fractile of the maximum.
    pub p05: f64,
    /// Median.
    pub p50: f64,
    /// 95 % fractile.
    pub p95: f64,
    /// 99 % fractile.
    pub p99: f64,
    /// Mean of the maximum, ∫ b dP over the grid.
    pub mean: f64,
}

/// Number of levels of [`MaximumDistribution::levels`].
pub const MAXIMUM_LEVELS: usize = 101;

/// The distribution of the maximum of a process (fractiles, mean, a 101-level table).
pub fn maximum_distribution(law: &MaximumLaw) -> MaximumDistribution {
    if law.max_std() == 0.0 {
        let top = law.max_mean();
        return MaximumDistribution {
            method: law.method(),
            levels: vec![top],
            probability: vec![1.0],
            p05: top,
            p50: top,
            p95: top,
            p99: top,
            mean: top,
        };
    }
    // The table's ends need no precision: 1e-3 of the largest std.
    let (a, b) = law.bracket();
    let (fa, fb) = (law.cdf(a), law.cdf(b));
    let (low, high) = (law.solve(1e-4, (a, fa), (b, fb), 1e-3), law.solve(1.0 - 1e-6, (a, fa), (b, fb), 1e-3));
    let levels: Vec<f64> =
        (0..MAXIMUM_LEVELS).map(|i| low + (high - low) * i as f64 / (MAXIMUM_LEVELS - 1) as f64).collect();
    let probability: Vec<f64> = levels.iter().map(|&b| law.cdf(b)).collect();
    let quantile = |p: f64| law.quantile_in_table(p, &levels, &probability);
    let (p05, p50, p95, p99) = (quantile(0.05), quantile(0.5), quantile(0.95), quantile(0.99));
    // E[max] = b₀ + ∫_{b₀} (1 − P) db (the mass below b₀ is 1e-4, above the top 1e-6).
    let mut mean = levels[0];
    for i in 1..levels.len() {
        mean += 0.5 * ((1.0 - probability[i]) + (1.0 - probability[i - 1])) * (levels[i] - levels[i - 1]);
    }
    MaximumDistribution { method: law.method(), levels, probability, p05, p50, p95, p99, mean }
}

/// The distribution of the impact factor I = max/reference − 1 from the distribution of
/// the maximum of the response in the sense of the static reference.
#[derive(Debug, Clone, PartialEq)]
pub struct ImpactFactorDistribution {
    /// The law of the maximum (in the unit of the response, in the sense of the
    /// reference: the negated moment where the static extreme moment is negative).
    pub maximum: MaximumDistribution,
    /// |static reference| (R_sm in m, or |M_s| in N·m).
    pub reference: f64,
    /// Fractiles and mean of I.
    pub p05: f64,
    /// Median of I.
    pub p50: f64,
    /// 95 % fractile of I.
    pub p95: f64,
    /// 99 % fractile of I.
    pub p99: f64,
    /// Mean of I.
    pub mean: f64,
}

impl ImpactFactorDistribution {
    /// I at a level of the maximum.
    pub fn impact_factor(&self, level: f64) -> f64 {
        if self.reference > 0.0 { level / self.reference - 1.0 } else { f64::NAN }
    }

    /// From the distribution of the maximum and the magnitude of the static reference.
    pub fn new(maximum: MaximumDistribution, reference: f64) -> Self {
        let i = |b: f64| if reference > 0.0 { b / reference - 1.0 } else { f64::NAN };
        ImpactFactorDistribution {
            p05: i(maximum.p05),
            p50: i(maximum.p50),
            p95: i(maximum.p95),
            p99: i(maximum.p99),
            mean: i(maximum.mean),
            reference,
            maximum,
        }
    }
}

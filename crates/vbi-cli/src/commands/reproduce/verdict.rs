//! Computed comparisons with the paper: every class a row of the report carries comes
//! from here, and every row of `comparisons.csv`.
//!
//! The paper's numbers are single, unstated realizations, so each is compared with the
//! spread a single realization has, not with the interval of our mean:
//! - A **value** is [`Class::Reproduced`] when it lies inside the p05–p95 of our single
//!   samples ([`VALUE_RULE`]).
//! - A **trend** is the least-squares slope b of our cell means against the parameter,
//!   with its SE from the cells' SEs. The paper's slope p comes from one realization per
//!   cell, so it scatters about the true slope with the SE `s₁` that a slope through
//!   single samples has (the cells' sample standard deviations in place of their SEs).
//!   The two agree when |b − p| ≤ 1.96·√(SE_b² + s₁²); the ratio b/p is reported with the
//!   interval (b ± 1.96·√(SE_b² + s₁²))/p ([`TREND_RULE`]). Agreement counts as reproduced
//!   only when our own interval excludes 0; otherwise the comparison is
//!   [`Class::Unresolved`].
//! - A comparison that is not reproduced is [`Class::ModellingChoice`] when the same
//!   rule is met under another choice the paper leaves open (the entry state, the contact
//!   model, …), named with both numbers; [`Class::PaperError`] when the model notes show
//!   the paper wrong there, with the section; [`Class::Unexplained`] otherwise.

use vbi::analysis::SummaryStats;

/// The rule for a value, as `comparisons.csv` states it.
pub const VALUE_RULE: &str = "value: the paper's single realization inside the p05–p95 of our single samples";

/// The rule for a trend, as `comparisons.csv` states it.
pub const TREND_RULE: &str = "trend: |b − p| ≤ 1.96·√(SE_b² + s1²), s1 the SE of a slope through single realizations, and our interval excludes 0";

/// The class of one comparison with the paper.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Class {
    /// Our numbers reproduce the paper's, under the rule of the comparison.
    Reproduced,
    /// The paper is wrong there; the model notes' section shows it.
    PaperError,
    /// It differs because of a choice the paper leaves open; another choice reproduces it.
    ModellingChoice,
    /// It differs, and no choice we know of explains it.
    Unexplained,
    /// Not resolved at this sample size.
    Unresolved,
}

impl Class {
    /// The word a table cell and `comparisons.csv` show.
    pub fn word(self) -> &'static str {
        match self {
            Class::Reproduced => "reproduced",
            Class::PaperError => "paper-error",
            Class::ModellingChoice => "modelling-choice",
            Class::Unexplained => "unexplained",
            Class::Unresolved => "unresolved",
        }
    }

    /// Every class, in the order the overview lists them.
    pub const ALL: [Class; 5] =
        [Class::Reproduced, Class::ModellingChoice, Class::PaperError, Class::Unexplained, Class::Unresolved];
}

/// One computed comparison with the paper: a row of `comparisons.csv`.
#[derive(Debug, Clone)]
pub struct Finding {
    /// What is compared: "Table 4, I against v0, non-stationary".
    pub comparison: String,
    pub class: Class,
    /// Our number with its interval, and under another choice where that decides the class.
    pub ours: String,
    /// The paper's number.
    pub paper: String,
    /// The rule applied, and for a paper error or a modelling choice, the reason.
    pub rule: String,
}

/// Another modelling choice's numbers for the same comparison: its name ("equilibrium
/// entry") and its statistics.
pub struct Alternative<'a, T> {
    pub choice: &'a str,
    pub result: T,
}

/// Whether `paper` lies inside the p05–p95 of `st`.
pub fn inside(st: &SummaryStats, paper: f64) -> bool {
    st.p05 <= paper && paper <= st.p95
}

/// The class of a single-realization value of the paper against our single samples `st`,
/// with the text of our numbers; `alternatives` are tried in order when ours do not
/// reproduce it, and `paper_error` (the model notes' section and why) decides next.
pub fn classify_value(
    st: &SummaryStats,
    paper: f64,
    alternatives: &[Alternative<&SummaryStats>],
    paper_error: Option<&str>,
) -> (Class, String, String) {
    let ours = format!("{:.3} ± {:.3} (p05–p95 {:.3}–{:.3})", st.mean, 1.96 * st.sem, st.p05, st.p95);
    if inside(st, paper) {
        return (Class::Reproduced, ours, VALUE_RULE.to_string());
    }
    for alt in alternatives {
        if inside(alt.result, paper) {
            return (
                Class::ModellingChoice,
                format!("{ours}; {}: p05–p95 {:.3}–{:.3}", alt.choice, alt.result.p05, alt.result.p95),
                format!("{VALUE_RULE}; met with the {}", alt.choice),
            );
        }
    }
    if let Some(reason) = paper_error {
        return (Class::PaperError, ours, format!("{VALUE_RULE}; {reason}"));
    }
    (Class::Unexplained, ours, VALUE_RULE.to_string())
}

/// A trend of ours against the paper's: our slope b (with its SE from the cell means),
/// the SE s₁ of a slope through single realizations, and the paper's slope p.
#[derive(Debug, Clone, Copy)]
pub struct TrendComparison {
    pub ours: Slope,
    pub single: f64,
    pub paper: f64,
}

impl TrendComparison {
    /// The trend of `cells` (means, SEs and standard deviations) against `x`, and the
    /// paper's values `paper` at the same `x`.
    pub fn of(x: &[f64], cells: &[&SummaryStats], paper: &[f64]) -> Self {
        let ours = slope_of(x, cells);
        let std: Vec<f64> = cells.iter().map(|c| c.std).collect();
        let single = slope(x, &vec![0.0; x.len()], &std).se;
        TrendComparison { ours, single, paper: paper_slope(x, paper) }
    }

    /// √(SE_b² + s₁²): the spread of b − p.
    pub fn combined(&self) -> f64 {
        self.ours.se.hypot(self.single)
    }

    /// |b − p| ≤ 1.96 combined.
    pub fn consistent(&self) -> bool {
        (self.ours.value - self.paper).abs() <= 1.96 * self.combined()
    }

    /// The ratio b/p and its interval (b ± 1.96 combined)/p, ordered; NaN for p = 0.
    pub fn ratio(&self) -> (f64, f64, f64) {
        let p = self.paper;
        if p == 0.0 {
            return (f64::NAN, f64::NAN, f64::NAN);
        }
        let (a, b) = ((self.ours.value - 1.96 * self.combined()) / p, (self.ours.value + 1.96 * self.combined()) / p);
        (self.ours.value / p, a.min(b), a.max(b))
    }

    /// The probability that a slope through one realization per cell comes out at least
    /// as far from 0 as the paper's, on the paper's side (normal law about b with SD s₁).
    pub fn chance_of_paper_slope(&self) -> f64 {
        let z = (self.paper - self.ours.value) / self.single;
        if self.paper >= 0.0 { 1.0 - normal_cdf(z) } else { normal_cdf(z) }
    }

    /// "+0.012, ratio 0.73 [0.10, 1.36]": the slope and its ratio to the paper's, briefly.
    pub fn brief(&self) -> String {
        let (r, lo, hi) = self.ratio();
        if r.is_finite() {
            format!("{:+.3}, ratio {r:.2} [{lo:.2}, {hi:.2}]", self.ours.value)
        } else {
            format!("{:+.3}", self.ours.value)
        }
    }

    /// "b = +0.012 [+0.004, +0.020], ratio to the paper's 0.73 [0.10, 1.36]".
    pub fn show(&self) -> String {
        let (r, lo, hi) = self.ratio();
        if r.is_finite() {
            format!("{}; ratio to the paper's {r:.2} [{lo:.2}, {hi:.2}]", self.ours.show())
        } else {
            self.ours.show()
        }
    }
}

/// The class of a trend, with the text of our numbers and the rule; `alternatives` are
/// the same trend under other choices, tried in order.
pub fn classify_trend(
    t: &TrendComparison,
    alternatives: &[Alternative<TrendComparison>],
    paper_error: Option<&str>,
) -> (Class, String, String) {
    let ours = t.show();
    if t.consistent() {
        return if t.ours.significant_sign().is_some() {
            (Class::Reproduced, ours, TREND_RULE.to_string())
        } else {
            (
                Class::Unresolved,
                ours,
                format!("{TREND_RULE}: |b − p| is within the spread, but our interval contains 0"),
            )
        };
    }
    for alt in alternatives {
        if alt.result.consistent() {
            return (
                Class::ModellingChoice,
                format!("{ours}; with the {}: {}", alt.choice, alt.result.show()),
                format!("{TREND_RULE}; met with the {}", alt.choice),
            );
        }
    }
    if let Some(reason) = paper_error {
        return (Class::PaperError, ours, format!("{TREND_RULE}; {reason}"));
    }
    if 1.96 * t.ours.se > 0.5 * (t.ours.value - t.paper).abs() {
        return (
            Class::Unresolved,
            ours,
            format!("{TREND_RULE}: not met, but our own interval is wider than half the gap"),
        );
    }
    (Class::Unexplained, ours, TREND_RULE.to_string())
}

/// The standard normal distribution function (Abramowitz & Stegun 7.1.26 erfc, |error| < 1.5e-7).
pub fn normal_cdf(z: f64) -> f64 {
    let x = z.abs() / std::f64::consts::SQRT_2;
    let t = 1.0 / (1.0 + 0.327_591_1 * x);
    let poly =
        t * (0.254_829_592 + t * (-0.284_496_736 + t * (1.421_413_741 + t * (-1.453_152_027 + t * 1.061_405_429))));
    let erfc = poly * (-x * x).exp();
    if z >= 0.0 { 1.0 - 0.5 * erfc } else { 0.5 * erfc }
}

/// A least-squares slope with its standard error.
#[derive(Debug, Clone, Copy)]
pub struct Slope {
    pub value: f64,
    pub se: f64,
}

impl Slope {
    /// Lower and upper ends of the 95 % interval.
    pub fn interval(&self) -> (f64, f64) {
        (self.value - 1.96 * self.se, self.value + 1.96 * self.se)
    }

    /// "+0.012 [+0.004, +0.020]".
    pub fn show(&self) -> String {
        let (lo, hi) = self.interval();
        format!("{:+.3} [{lo:+.3}, {hi:+.3}]", self.value)
    }

    /// Sign of the slope when its interval excludes 0.
    pub fn significant_sign(&self) -> Option<f64> {
        let (lo, hi) = self.interval();
        if lo > 0.0 {
            Some(1.0)
        } else if hi < 0.0 {
            Some(-1.0)
        } else {
            None
        }
    }
}

/// Least-squares slope of `y` against `x`; its standard error propagates the
/// independent errors `se` of the `y`: Var b = Σ (xᵢ − x̄)² σᵢ² / (Σ (xᵢ − x̄)²)².
pub fn slope(x: &[f64], y: &[f64], se: &[f64]) -> Slope {
    let n = x.len() as f64;
    let xm = x.iter().sum::<f64>() / n;
    let sxx: f64 = x.iter().map(|v| (v - xm).powi(2)).sum();
    let value = x.iter().zip(y).map(|(xi, yi)| (xi - xm) * yi).sum::<f64>() / sxx;
    let var = x.iter().zip(se).map(|(xi, s)| (xi - xm).powi(2) * s * s).sum::<f64>() / (sxx * sxx);
    Slope { value, se: var.sqrt() }
}

/// The slope of the cell means of `cells` against `x`.
pub fn slope_of(x: &[f64], cells: &[&SummaryStats]) -> Slope {
    let y: Vec<f64> = cells.iter().map(|c| c.mean).collect();
    let se: Vec<f64> = cells.iter().map(|c| c.sem).collect();
    slope(x, &y, &se)
}

/// The least-squares slope through the paper's values (no error: single realizations).
pub fn paper_slope(x: &[f64], y: &[f64]) -> f64 {
    slope(x, y, &vec![0.0; x.len()]).value
}

/// "yes (0.093–0.553)" / "no (…)": whether the paper's value lies inside our p05–p95.
pub fn value_cell(st: &SummaryStats, paper: f64) -> String {
    let word = if inside(st, paper) { "yes" } else { "no" };
    format!("{word} ({:.3}–{:.3})", st.p05, st.p95)
}

/// A difference of two independent means: (difference, combined SE).
pub fn difference(x: &SummaryStats, y: &SummaryStats) -> (f64, f64) {
    (x.mean - y.mean, x.sem.hypot(y.sem))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slope_and_its_error() {
        let s = slope(&[0.0, 1.0, 2.0], &[1.0, 2.0, 3.0], &[0.1, 0.1, 0.1]);
        assert!((s.value - 1.0).abs() < 1e-12);
        // Var b = (1 + 0 + 1)·0.01 / 2² = 0.005
        assert!((s.se - 0.005f64.sqrt()).abs() < 1e-12);
    }

    /// Statistics of n samples split evenly between mean ± std (sample std ≈ std, p05 and
    /// p95 at mean ∓ std).
    fn cell(mean: f64, std: f64, n: usize) -> SummaryStats {
        let values: Vec<f64> = (0..n).map(|i| if i % 2 == 0 { mean - std } else { mean + std }).collect();
        SummaryStats::of(&values)
    }

    /// Issue 27's reference numbers (Example 1, class C, non-stationary inputs, 4000 samples
    /// per cell, pooled over a = 2, 4, 6): the slope of mean I against v0 is −0.0091 from
    /// an equilibrium start and +0.0085 from the steady state, against the paper's +0.0165;
    /// one realization per cell shows a slope as large as the paper's with probability 0.02
    /// from equilibrium (0.44 from the steady state, against another slope). Cells with
    /// std 0.15 over v0 = 5, 10, 15 (three each) give s₁ = 0.15/√150 = 0.0122, so from
    /// equilibrium z = (0.0165 + 0.0091)/0.0122 = 2.09 and the chance is 0.018 (the issue's
    /// 0.02 to ±0.01); from the steady state z = 0.65 and the chance is 0.26 (±0.02).
    #[test]
    fn issue_27_speed_trend_by_value_and_entry_state() {
        let v0 = [5.0, 5.0, 5.0, 10.0, 10.0, 10.0, 15.0, 15.0, 15.0];
        let make = |slope: f64| -> Vec<SummaryStats> {
            v0.iter().map(|v| cell(0.3 + slope * (v - 10.0), 0.15, 4000)).collect()
        };
        let paper: Vec<f64> = v0.iter().map(|v| 0.3 + 0.0165 * (v - 10.0)).collect();
        let equilibrium = make(-0.0091);
        let steady = make(0.0085);
        let t_eq = TrendComparison::of(&v0, &equilibrium.iter().collect::<Vec<_>>(), &paper);
        let t_st = TrendComparison::of(&v0, &steady.iter().collect::<Vec<_>>(), &paper);
        assert!((t_eq.single / (0.15 / 150f64.sqrt()) - 1.0).abs() < 1e-3, "{}", t_eq.single);
        assert!(!t_eq.consistent(), "equilibrium: {}", t_eq.show());
        assert!(t_st.consistent(), "steady state: {}", t_st.show());
        assert!((t_eq.chance_of_paper_slope() - 0.02).abs() < 0.01, "{}", t_eq.chance_of_paper_slope());
        assert!((t_st.chance_of_paper_slope() - 0.26).abs() < 0.02, "{}", t_st.chance_of_paper_slope());
        let alternative = [Alternative { choice: "steady-state entry", result: t_st }];
        let (class, ours, _) = classify_trend(&t_eq, &alternative, None);
        assert_eq!(class, Class::ModellingChoice, "{ours}");
        assert_eq!(classify_trend(&t_st, &[], None).0, Class::Reproduced);
        assert_eq!(classify_trend(&t_eq, &[], Some("model notes §7")).0, Class::PaperError);
        assert_eq!(classify_trend(&t_eq, &[], None).0, Class::Unexplained);
        let (r, lo, hi) = t_st.ratio();
        assert!(lo < 1.0 && 1.0 < hi && (r - 0.0085 / 0.0165).abs() < 1e-9);
    }

    /// A value is reproduced inside the p05–p95, a modelling choice when only an
    /// alternative's p05–p95 holds it, unexplained otherwise.
    #[test]
    fn values_are_classed_by_the_spread_of_single_samples() {
        let ours = cell(0.2, 0.05, 400);
        let other = cell(0.5, 0.05, 400);
        assert_eq!(classify_value(&ours, 0.22, &[], None).0, Class::Reproduced);
        let alt = [Alternative { choice: "linear contact", result: &other }];
        assert_eq!(classify_value(&ours, 0.5, &alt, None).0, Class::ModellingChoice);
        assert_eq!(classify_value(&ours, 0.9, &alt, None).0, Class::Unexplained);
        assert!((normal_cdf(1.959_964) - 0.975).abs() < 1e-6 && (normal_cdf(-1.0) - 0.158_655).abs() < 1e-6);
    }
}

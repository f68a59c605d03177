//! Computed comparisons with the paper: every "matches" or "does not match" in the
//! report comes from here.
//!
//! - A *trend* is the least-squares slope of the cell means against the parameter, with
//!   a 95 % interval from the cells' standard errors (the cells are independent
//!   estimates). It matches the paper only when the interval excludes 0 and has the sign
//!   of the same least-squares slope through the paper's values.
//! - A *value* of the paper is a single realization, so it is compared with the spread of
//!   single samples: it matches when it lies inside our p05–p95, not inside the 95 %
//!   interval of the mean.

use vbi::analysis::SummaryStats;

/// The outcome of one comparison.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    /// Shown by the numbers.
    Matches,
    /// Contradicted by the numbers.
    Fails,
    /// Neither, at this sample count (the interval contains 0).
    Unresolved,
}

impl Verdict {
    /// The word a table cell shows.
    pub fn word(self) -> &'static str {
        match self {
            Verdict::Matches => "matches",
            Verdict::Fails => "fails",
            Verdict::Unresolved => "not resolved",
        }
    }
}

/// One computed statement for the overview.
pub struct Finding {
    pub verdict: Verdict,
    /// A clause with its numbers, e.g. "Table 4, I against a: −0.016 [−0.020, −0.012] per m/s² (paper +0.019)".
    pub text: String,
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

/// Whether our slope shows the paper's trend.
pub fn trend(ours: &Slope, paper: f64) -> Verdict {
    match ours.significant_sign() {
        None => Verdict::Unresolved,
        Some(sign) if sign * paper > 0.0 => Verdict::Matches,
        Some(_) => Verdict::Fails,
    }
}

/// Whether a paper's single-realization value lies inside the p05–p95 of our single samples.
pub fn value(st: &SummaryStats, paper: f64) -> Verdict {
    if st.p05 <= paper && paper <= st.p95 { Verdict::Matches } else { Verdict::Fails }
}

/// "yes (0.093–0.553)" / "no (…)": the value test for a table cell.
pub fn value_cell(st: &SummaryStats, paper: f64) -> String {
    let word = if value(st, paper) == Verdict::Matches { "yes" } else { "no" };
    format!("{word} ({:.3}–{:.3})", st.p05, st.p95)
}

/// A difference of two independent means: (difference, combined SE).
pub fn difference(x: &SummaryStats, y: &SummaryStats) -> (f64, f64) {
    (x.mean - y.mean, x.sem.hypot(y.sem))
}

/// "3 of 9" style counts of the verdicts in `v`.
pub fn count(v: &[Verdict], which: Verdict) -> usize {
    v.iter().filter(|&&x| x == which).count()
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
        assert_eq!(trend(&s, 0.5), Verdict::Matches);
        assert_eq!(trend(&s, -0.5), Verdict::Fails);
        let flat = slope(&[0.0, 1.0, 2.0], &[1.0, 1.01, 1.0], &[0.1, 0.1, 0.1]);
        assert_eq!(trend(&flat, 0.5), Verdict::Unresolved);
    }
}

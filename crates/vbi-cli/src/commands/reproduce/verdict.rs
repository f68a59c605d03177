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

/// Whether our slopes show the paper's trend, pooled and at every level of the other
/// parameters: `levels` holds (name, our slope at that level, the paper's slope there). A
/// pooled match fails when some level's slope is significant with the sign opposite to the
/// paper's at that level; the names of those levels are returned.
pub fn trend_at_every_level(pooled: &Slope, paper: f64, levels: &[(String, Slope, f64)]) -> (Verdict, Vec<String>) {
    let opposite: Vec<String> = levels
        .iter()
        .filter(|(_, ours, p)| ours.significant_sign().is_some_and(|s| s * p < 0.0))
        .map(|(name, ..)| name.clone())
        .collect();
    let v = match trend(pooled, paper) {
        Verdict::Matches if !opposite.is_empty() => Verdict::Fails,
        v => v,
    };
    (v, opposite)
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

    /// Issue 15: the report said the trend with acceleration matched the paper while its own
    /// Table 4 fell with a at v0 = 5 m/s (0.236 / 0.200 / 0.171 against the paper's 0.079 /
    /// 0.113 / 0.187): the pooled slope over the three speeds had the paper's sign. With the
    /// other two speeds rising steeply, the pooled slope still matches, and the verdict fails.
    #[test]
    fn issue_15_a_trend_against_the_paper_at_one_level_fails() {
        let a = [2.0, 4.0, 6.0];
        let se = [0.004; 3];
        let ours = [
            ("v0 = 5 m/s", [0.236, 0.200, 0.171], [0.079, 0.113, 0.187]),
            ("v0 = 10 m/s", [0.15, 0.30, 0.45], [0.145, 0.177, 0.215]),
            ("v0 = 15 m/s", [0.20, 0.35, 0.50], [0.228, 0.245, 0.303]),
        ];
        let (mut x, mut y, mut e, mut p) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        let mut levels = Vec::new();
        for (name, mean, paper) in ours {
            levels.push((name.to_string(), slope(&a, &mean, &se), paper_slope(&a, &paper)));
            x.extend(a);
            y.extend(mean);
            e.extend(se);
            p.extend(paper);
        }
        let pooled = slope(&x, &y, &e);
        assert_eq!(trend(&pooled, paper_slope(&x, &p)), Verdict::Matches, "the pooled slope alone matches");
        let (v, against) = trend_at_every_level(&pooled, paper_slope(&x, &p), &levels);
        assert_eq!(v, Verdict::Fails);
        assert_eq!(against, ["v0 = 5 m/s"]);
        // Without the contrary level the trend matches.
        let (v, against) = trend_at_every_level(&pooled, paper_slope(&x, &p), &levels[1..]);
        assert_eq!((v, against.len()), (Verdict::Matches, 0));
    }
}

//! sweep.csv and sweep.md: one row per cell of a sweep grid.

use vbi::analysis::MonteCarloResult;

/// The statistics of each probe in a sweep.csv row, in column order (each column is
/// named `<field>_<k>` for probe k = 1, 2, …).
pub const PROBE_COLUMNS: [&str; 9] = [
    "impact_factor_mean",
    "impact_factor_sem",
    "impact_factor_std",
    "impact_factor_p05",
    "impact_factor_p95",
    "moment_impact_factor_mean",
    "moment_impact_factor_sem",
    "max_dynamic_deflection_mean",
    "max_static_deflection",
];

/// The columns of each probe in a covariance sweep's sweep.csv (`<field>_<k>`):
/// the characteristic impact factor, the impact factor of the mean response
/// (max_t mean/R_sm − 1), the characteristic moment impact factor, the largest mean and
/// the largest standard deviation of the deflection (m), and R_sm (m).
pub const COVARIANCE_PROBE_COLUMNS: [&str; 8] = [
    "characteristic_impact_factor",
    "mean_response_impact_factor",
    "characteristic_moment_impact_factor",
    "max_mean_deflection",
    "max_std_deflection",
    "max_static_deflection",
    "impact_factor_p50",
    "impact_factor_p95",
];

/// sweep.csv and sweep.md being written, a row per cell.
#[derive(Debug, Clone)]
pub struct SweepTable {
    csv: String,
    markdown: String,
    /// Bytes of sweep.csv's header (its first line).
    csv_header: usize,
    /// Bytes of sweep.md's heading, note and table header (everything before the rows).
    markdown_header: usize,
}

impl SweepTable {
    /// The headers of a sweep of scenario `name` over the dotted key paths `axes`, with
    /// probes at `probes` (m).
    pub fn new(name: &str, axes: &[&str], probes: &[f64]) -> Self {
        let mut header: Vec<String> = axes.iter().map(|a| a.to_string()).collect();
        header.push("samples".into());
        for k in 1..=probes.len() {
            for field in PROBE_COLUMNS {
                header.push(format!("{field}_{k}"));
            }
        }
        header.push("lift_off_samples".into());
        header.push("valid".into());
        let csv = header.join(",") + "\n";
        let markdown = format!(
            "# Sweep of {}\n\nImpact factor I = R_dm/R_sm − 1 at each probe: Monte Carlo mean ± SE (standard error of the mean) (std). A cell in which more than 5 % of the samples lift off is outside the model's validity (marked).\n\n| {} | samples | {} | lift-off samples |\n|{}\n",
            name,
            axes.join(" | "),
            probes.iter().map(|x| format!("I at x = {x:.2} m")).collect::<Vec<_>>().join(" | "),
            "---|".repeat(axes.len() + probes.len() + 2)
        );
        Self::with_header(csv, markdown)
    }

    /// Add the row of one cell: its axis values as written, and its Monte Carlo result.
    pub fn push(&mut self, values: &[String], mc: &MonteCarloResult) {
        let mut row = values.to_vec();
        row.push(mc.samples.to_string());
        let mut md_row = values.to_vec();
        md_row.push(mc.samples.to_string());
        for p in &mc.probes {
            let s = &p.impact_factor;
            for x in [
                s.mean,
                s.sem,
                s.std,
                s.p05,
                s.p95,
                p.moment_impact_factor.mean,
                p.moment_impact_factor.sem,
                p.max_dynamic_deflection.mean,
                p.reference.max_deflection,
            ] {
                row.push(format!("{x:.6e}"));
            }
            md_row.push(format!("{:.4} ± {:.4} ({:.4})", s.mean, s.sem, s.std));
        }
        let valid = vbi::analysis::LiftOffSummary::of_monte_carlo(mc, 0.0).validity().valid;
        row.push(mc.lift_off_samples.to_string());
        row.push(valid.to_string());
        md_row.push(if valid {
            mc.lift_off_samples.to_string()
        } else {
            format!("{} (outside the model's validity)", mc.lift_off_samples)
        });
        self.csv.push_str(&(row.join(",") + "\n"));
        self.markdown.push_str(&format!("| {} |\n", md_row.join(" | ")));
    }

    /// The headers of a sweep whose cells propagate the covariance (`road.analysis =
    /// "covariance"`): per probe k the columns of [`COVARIANCE_PROBE_COLUMNS`], then
    /// `min_contact_reliability_index` (smallest mean/std of a contact force) and `valid`.
    pub fn covariance(name: &str, axes: &[&str], probes: &[f64], characteristic_k: f64) -> Self {
        let mut header: Vec<String> = axes.iter().map(|a| a.to_string()).collect();
        for k in 1..=probes.len() {
            for field in COVARIANCE_PROBE_COLUMNS {
                header.push(format!("{field}_{k}"));
            }
        }
        header.push("min_contact_reliability_index".into());
        header.push("valid".into());
        let csv = header.join(",") + "\n";
        let markdown = format!(
            "# Sweep of {}\n\nCovariance propagation (exact mean and covariance, no samples). Characteristic impact \
             factor (k = {}) at each probe = max_t(mean + k·std)/R_sm − 1, a pointwise envelope, not the \
             distribution of the maximum.\n\n| {} | {} | min reliability index | valid |\n|{}\n",
            name,
            characteristic_k,
            axes.join(" | "),
            probes.iter().map(|x| format!("characteristic I at x = {x:.2} m")).collect::<Vec<_>>().join(" | "),
            "---|".repeat(axes.len() + probes.len() + 2)
        );
        Self::with_header(csv, markdown)
    }

    /// Add the row of one covariance cell: its axis values, its result, the probes'
    /// static references and whether it is within the model's validity.
    pub fn push_covariance(
        &mut self,
        values: &[String],
        cov: &vbi::analysis::CovarianceResult,
        references: &[vbi::analysis::StaticReference],
        valid: bool,
    ) {
        let mut row = values.to_vec();
        let mut md_row = values.to_vec();
        for (p, r) in references.iter().enumerate() {
            let max_mean = cov.mean_deflection[p].iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let max_std = cov.std_deflection[p].iter().copied().fold(0.0, f64::max);
            for x in [
                cov.characteristic_impact_factor[p],
                vbi::analysis::impact_factor(max_mean, r.max_deflection),
                cov.characteristic_moment_impact_factor[p],
                max_mean,
                max_std,
                r.max_deflection,
                cov.impact_factor_distribution[p].p50,
                cov.impact_factor_distribution[p].p95,
            ] {
                row.push(format!("{x:.6e}"));
            }
            md_row.push(format!("{:.4}", cov.characteristic_impact_factor[p]));
        }
        let beta = cov.min_contact_reliability_index.iter().copied().fold(f64::INFINITY, f64::min);
        row.push(format!("{beta:.6e}"));
        row.push(valid.to_string());
        md_row.push(format!("{beta:.3}"));
        md_row.push(if valid { "yes".into() } else { "no (lift-off)".into() });
        self.csv.push_str(&(row.join(",") + "\n"));
        self.markdown.push_str(&format!("| {} |\n", md_row.join(" | ")));
    }

    fn with_header(csv: String, markdown: String) -> Self {
        Self { csv_header: csv.len(), markdown_header: markdown.len(), csv, markdown }
    }

    /// sweep.csv's rows so far, without its header: one line per cell.
    pub fn csv_rows(&self) -> &str {
        &self.csv[self.csv_header..]
    }

    /// sweep.md's table rows so far, without its heading and table header: one line per
    /// cell.
    pub fn markdown_rows(&self) -> &str {
        &self.markdown[self.markdown_header..]
    }

    /// Append the rows of `cells` cells from the tables of a sweep part (its CSV and
    /// markdown text, each with its header, as [`Self::csv`] and [`Self::markdown`] gave
    /// them). Both must start with this table's header (the same scenario, axes and
    /// probes) and hold exactly `cells` rows; the error says which table differs and how.
    /// Nothing is appended on error.
    pub fn append_part(&mut self, csv: &str, markdown: &str, cells: usize) -> Result<(), String> {
        let csv_rows = rows_after_header(csv, &self.csv[..self.csv_header], "CSV", cells)?;
        let markdown_rows = rows_after_header(markdown, &self.markdown[..self.markdown_header], "markdown", cells)?;
        self.csv.push_str(csv_rows);
        self.markdown.push_str(markdown_rows);
        Ok(())
    }

    /// sweep.csv so far.
    pub fn csv(&self) -> &str {
        &self.csv
    }

    /// sweep.md so far.
    pub fn markdown(&self) -> &str {
        &self.markdown
    }
}

/// The rows of `text` after `header`, checked to be `cells` lines.
fn rows_after_header<'a>(text: &'a str, header: &str, what: &str, cells: usize) -> Result<&'a str, String> {
    let rows = text
        .strip_prefix(header)
        .ok_or_else(|| format!("the {what} table does not have the header of this scenario's sweep"))?;
    let lines = rows.split_inclusive('\n').count();
    if lines != cells || !(rows.is_empty() || rows.ends_with('\n')) {
        return Err(format!("the {what} table holds {lines} row(s), expected {cells}"));
    }
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A part's table, appended to an empty table of the same sweep, gives the part's
    /// rows; another header or another row count is refused.
    #[test]
    fn part_rows_append_exactly() {
        let mut part = SweepTable::covariance("s", &["motion.initial_speed"], &[12.5], 1.645);
        part.csv.push_str("1,2\n3,4\n");
        part.markdown.push_str("| a |\n| b |\n");
        let mut whole = SweepTable::covariance("s", &["motion.initial_speed"], &[12.5], 1.645);
        assert!(whole.append_part(part.csv(), part.markdown(), 3).unwrap_err().contains("2 row(s), expected 3"));
        let other = SweepTable::covariance("t", &["motion.initial_speed"], &[12.5], 1.645);
        assert!(whole.append_part(part.csv(), other.markdown(), 2).unwrap_err().contains("markdown"));
        whole.append_part(part.csv(), part.markdown(), 2).unwrap();
        assert_eq!(whole.csv(), part.csv());
        assert_eq!(whole.markdown(), part.markdown());
        assert_eq!(whole.csv_rows(), "1,2\n3,4\n");
    }
}

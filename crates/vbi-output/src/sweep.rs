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

/// sweep.csv and sweep.md being written, a row per cell.
#[derive(Debug, Clone)]
pub struct SweepTable {
    csv: String,
    markdown: String,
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
        let csv = header.join(",") + "\n";
        let markdown = format!(
            "# Sweep of {}\n\nImpact factor I = R_dm/R_sm − 1 at each probe: Monte Carlo mean ± standard error (std).\n\n| {} | samples | {} | lift-off samples |\n|{}\n",
            name,
            axes.join(" | "),
            probes.iter().map(|x| format!("I at x = {x:.2} m")).collect::<Vec<_>>().join(" | "),
            "---|".repeat(axes.len() + probes.len() + 2)
        );
        Self { csv, markdown }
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
        row.push(mc.lift_off_samples.to_string());
        md_row.push(mc.lift_off_samples.to_string());
        self.csv.push_str(&(row.join(",") + "\n"));
        self.markdown.push_str(&format!("| {} |\n", md_row.join(" | ")));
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

//! Valid contact everywhere: how many of the report's random-road cells lift a wheel off
//! under the paper's always-in-contact model, and what unilateral tyres change there.

use vbi_plot::{Section, Table};

use super::{LIFT_OFF_LIMIT, Study, ci, table, verdict};
use crate::error::CliError;
use vbi_output::OutputDir;

/// Cells listed in the table, the largest lift-off share first.
const LISTED_CELLS: usize = 12;

/// Every random-road cell with lift-off under linear contact was rerun with unilateral
/// tyres (its primary result); this section sums them up.
pub(super) fn section(out: &mut OutputDir, study: &mut Study) -> Result<Section, CliError> {
    let mut cells = study.lift_cells.clone();
    cells.sort_by(|a, b| b.share.total_cmp(&a.share));
    let outside = cells.iter().filter(|c| c.share > LIFT_OFF_LIMIT).count();
    let mut rows = Vec::new();
    for cell in cells.iter().take(LISTED_CELLS) {
        let (d, se) = verdict::difference(&cell.unilateral, &cell.linear);
        rows.push(vec![
            cell.label.clone(),
            format!("{:.1} %", 100.0 * cell.share),
            super::marked(ci(&cell.linear), cell.share > LIFT_OFF_LIMIT),
            ci(&cell.unilateral),
            format!("{d:+.3}"),
            format!("{:+.1}", d / se),
            format!("{:.3}", cell.flight),
        ]);
    }
    let t = table(
        out,
        Table {
            id: "unilateral_contact".into(),
            caption: format!(
                "The {} of the report's {} random-road cells with the most lift-off under linear contact (of {} with any): mid-span impact factor, mean ± 95 % half-width, {} samples; linear contact (the paper's model) against unilateral tyres (the report's primary result), the same seed and road samples",
                rows.len(),
                study.random_cells,
                cells.len(),
                study.samples
            ),
            header: vec![
                "cell".into(),
                "samples with lift-off (linear)".into(),
                "linear contact".into(),
                "unilateral contact".into(),
                "unilateral − linear".into(),
                "difference (combined SE)".into(),
                "mean time in flight, worst wheel (s)".into(),
            ],
            rows,
        },
    )?;
    let measured = if cells.is_empty() {
        study.conclude(
            super::conclusions::Topic::Contact,
            "no wheel lifts off in any cell, so unilateral and linear contact agree".into(),
        );
        "No cell of this report lifted a wheel, so linear and unilateral contact give the same values everywhere."
            .to_string()
    } else {
        let differences: Vec<f64> = cells.iter().map(|c| c.unilateral.mean - c.linear.mean).collect();
        let z: Vec<f64> =
            cells.iter().map(|c| verdict::difference(&c.unilateral, &c.linear)).map(|(d, se)| d / se).collect();
        let fold = |v: &[f64]| v.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &x| (l.min(x), h.max(x)));
        let (d_lo, d_hi) = fold(&differences);
        let (z_lo, z_hi) = fold(&z);
        let significant = z.iter().filter(|v| v.abs() > 1.96).count();
        study.conclude(
            super::conclusions::Topic::Contact,
            format!(
                "where a wheel lifts off (in {} of the {} random-road cells), unilateral tyres change the mean I by {d_lo:+.3} to {d_hi:+.3} against the paper's always-in-contact model ({z_lo:+.1} to {z_hi:+.1} combined SE; table “unilateral contact”)",
                cells.len(),
                study.random_cells
            ),
        );
        format!(
            "<b>Measured:</b> a wheel lifted off under linear contact in {} of the report's {} random-road Monte Carlo cells, and in more than 5 % of the samples (outside the linear model's validity, †) in {outside}. In those {} cells unilateral − linear mean impact factor ranges from {d_lo:+.3} to {d_hi:+.3} ({z_lo:+.1} to {z_hi:+.1} combined SE); the difference exceeds 1.96 combined SE in {significant}. The combined SE treats the two estimates as independent, although both use the same road samples, so it overstates the uncertainty of the difference.",
            cells.len(),
            study.random_cells,
            cells.len()
        )
    };
    Ok(Section {
        heading: "Valid contact everywhere — wheels that leave the deck".into(),
        paragraphs: vec![
            "The paper's model keeps every tyre in contact: a wheel may pull the deck up, and a negative contact force (lift-off) puts the sample outside the model's validity. The report runs every random-road cell with unilateral tyres, P = max(0, G + k<sub>t</sub>(h − z) + c<sub>t</sub>(ḣ − ż)): a wheel whose force would go negative flies until it lands (docs/contact.md). Where no wheel lifts off the two models are the same, so each cell runs the linear model first and is rerun with unilateral tyres only when some sample lifts off; the linear value is kept beside the primary one for the comparison with the paper.".into(),
            measured,
        ],
        figures: Vec::new(),
        tables: vec![t],
    })
}

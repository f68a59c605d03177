//! Beyond the paper: unilateral tyre contact on the report's cells with the most
//! lift-off.

use vbi_plot::{Section, Table};

use super::{Study, ci, s, table, verdict};
use crate::error::CliError;
use vbi_output::OutputDir;
use vbi_output::summary::separation_summary;

/// Cells rerun with unilateral contact.
const WORST_CELLS: usize = 4;

/// The `WORST_CELLS` cells of the study with the largest lift-off share, rerun with
/// `vehicle.contact = "unilateral"` (same samples, same seed).
pub(super) fn section(out: &mut OutputDir, study: &mut Study) -> Result<Section, CliError> {
    let mut candidates = study.lift_cells.clone();
    candidates.sort_by(|a, b| b.share.total_cmp(&a.share));
    candidates.dedup_by(|a, b| a.label == b.label);
    let worst: Vec<_> = candidates.into_iter().filter(|c| c.share > 0.0).take(WORST_CELLS).collect();
    let mut rows = Vec::new();
    let mut z = Vec::new();
    let mut differences = Vec::new();
    for cell in &worst {
        let mut overrides = cell.overrides.clone();
        overrides.push(("vehicle.contact".into(), s("unilateral")));
        let unilateral = study.cell(&cell.example, overrides)?;
        let linear_stats = cell.impact_factor;
        let unilateral_stats = unilateral.mc.probes[0].impact_factor;
        let (d, se) = verdict::difference(&unilateral_stats, &linear_stats);
        z.push(d / se);
        differences.push(d);
        let separations = separation_summary(&unilateral.mc);
        let flight = separations.wheels.iter().map(|w| w.mean_time_off).fold(0.0, f64::max);
        rows.push(vec![
            cell.label.clone(),
            format!("{:.1} %", 100.0 * cell.share),
            ci(&linear_stats),
            ci(&unilateral_stats),
            format!("{d:+.3}"),
            format!("{:+.1}", d / se),
            format!("{:.4}", flight),
        ]);
    }
    let t = table(
        out,
        Table {
            id: "unilateral_contact".into(),
            caption: format!(
                "The report's {} cells with the most lift-off, rerun with unilateral tyres: mid-span impact factor, mean ± 95 % half-width, {} samples, the same seed",
                worst.len(),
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
    let measured = if z.is_empty() {
        "No cell of this report lifted a wheel, so there is nothing to compare.".to_string()
    } else {
        let fold = |v: &[f64]| v.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &x| (l.min(x), h.max(x)));
        let (d_lo, d_hi) = fold(&differences);
        let (z_lo, z_hi) = fold(&z);
        let significant = z.iter().filter(|v| v.abs() > 1.96).count();
        format!(
            "<b>Measured:</b> unilateral − linear mean impact factor ranges from {d_lo:+.3} to {d_hi:+.3} ({z_lo:+.1} to {z_hi:+.1} combined SE); the difference exceeds 1.96 combined SE in {significant} of {} cells. The combined SE treats the two estimates as independent, although both use the same seed and share their road samples, so it overstates the uncertainty of the difference.",
            z.len()
        )
    };
    Ok(Section {
        heading: "Beyond the paper — wheels that leave the deck".into(),
        paragraphs: vec![
            "The paper's model, and vbi's default, keeps every tyre in contact: a wheel may pull the deck up, and a negative contact force (lift-off) puts the sample outside the model's validity. With <code>vehicle.contact = \"unilateral\"</code> a tyre is a unilateral spring, P = max(0, G + k<sub>t</sub>(h − z) + c<sub>t</sub>(ḣ − ż)): a wheel whose force would go negative flies until it lands (docs/contact.md). The cells of this report with the largest share of lift-off samples are rerun with it.".into(),
            measured,
        ],
        figures: Vec::new(),
        tables: vec![t],
    })
}

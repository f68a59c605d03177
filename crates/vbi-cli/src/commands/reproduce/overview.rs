//! The report's overview: every computed comparison with the paper, counted.

use super::*;

pub(super) fn overview_section(out: &mut OutputDir, study: &Study, elapsed: f64) -> Result<Section, CliError> {
    let of = |v: Verdict| study.findings.iter().filter(|f| f.verdict == v).collect::<Vec<_>>();
    let (yes, no, open) = (of(Verdict::Matches), of(Verdict::Fails), of(Verdict::Unresolved));
    // "topic: numbers"
    let split = |f: &Finding| match f.text.split_once(": ") {
        Some((topic, numbers)) => (topic.to_string(), numbers.to_string()),
        None => (f.text.clone(), String::new()),
    };
    let names = |list: &[&Finding]| list.iter().map(|f| split(f).0).collect::<Vec<_>>().join("; ");
    let mut rows = Vec::new();
    for v in [Verdict::Fails, Verdict::Unresolved, Verdict::Matches] {
        for f in study.findings.iter().filter(|f| f.verdict == v) {
            let (topic, numbers) = split(f);
            rows.push(vec![topic, numbers, v.word().to_string()]);
        }
    }
    let t = table(
        out,
        Table {
            id: "findings".into(),
            caption: format!(
                "Every comparison with the paper in this report, computed from {} samples per cell: failures first",
                study.samples
            ),
            header: vec!["comparison".into(), "our numbers against the paper's".into(), "verdict".into()],
            rows,
        },
    )?;
    let mut paragraphs = vec![
        "Each study below stands beside the paper's figure or table number. Every random result is a Monte Carlo mean over independent road samples, with a 95 % confidence interval, shown as mean ± its half-width 1.96 SE (SE: the standard error of the mean). <b>How we compare with the paper:</b> its numbers are single, unstated realizations, so a value of the paper is reproduced when it lies inside the p05–p95 spread of our single samples (not inside the interval of the mean). A trend is reproduced when the least-squares slope of our cell means against the parameter has a 95 % interval (from the cells' standard errors) that excludes 0 and has the sign of the same slope through the paper's values, and no level of the other parameters shows a significant slope of the sign opposite to the paper's at that level; an interval containing 0 is \"not resolved\". Every \"matches\" or \"fails\" in this report is computed so.".into(),
        "<b>Three wheel-input models share one road PSD</b> (model notes §6): <i>stationary</i> (the paper's baseline: the speed in the input filter frozen at v<sub>0</sub>), <i>non-stationary</i> (the paper's covariance-equivalent Eq. 20 with the rear wheel through the Padé form of Eq. 24, with the corrected scaling), and <i>spatial</i> (our exact model: one road profile in space, sampled under every wheel). The truck carries load transfer (the inertial forces at each mass's height pitch the body: braking moves load to the front axle), on by default.".into(),
        format!(
            "<b>Computed against the paper</b> ({} comparisons, listed in the table below): {} match, {} fail, {} not resolved at {} samples per cell.",
            study.findings.len(),
            yes.len(),
            no.len(),
            open.len(),
            study.samples
        ),
    ];
    if !yes.is_empty() {
        paragraphs.push(format!("<b>What matches the paper:</b> {}.", names(&yes)));
    }
    if !no.is_empty() {
        paragraphs.push(format!("<b>What does not:</b> {}.", names(&no)));
    }
    if !open.is_empty() {
        paragraphs.push(format!("<b>Not resolved at {} samples:</b> {}.", study.samples, names(&open)));
    }
    paragraphs.push("Example 3's geometry is a documented stand-in (the paper's Fig. 11 is not available), so its numbers are comparable in trend only. Absolute deflections are compared through impact factors, which are dimensionless (model notes §7).".into());
    paragraphs.push(format!(
        "Run time {elapsed:.1} s, {} Monte Carlo cells of {} samples, {:.2e} sample-steps in all.",
        study.cells_run, study.samples, study.sample_steps
    ));
    Ok(Section { heading: "What this report shows".into(), paragraphs, figures: Vec::new(), tables: vec![t] })
}

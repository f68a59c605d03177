//! The report's account of its comparisons with the paper: the classes counted at the
//! top, and every comparison in `comparisons.csv` (the last section's table).

use super::*;

/// The section after the conclusions: how the paper is reproduced, counted by class,
/// with the comparisons that are not reproduced named by class.
pub(super) fn overview_section(study: &Study, elapsed: f64) -> Section {
    let of = |c: Class| study.findings.iter().filter(|f| f.class == c).collect::<Vec<_>>();
    let counts: Vec<String> = Class::ALL
        .iter()
        .map(|c| (c, of(*c).len()))
        .filter(|(_, n)| *n > 0)
        .map(|(c, n)| format!("{n} {}", c.word()))
        .collect();
    let mut paragraphs = vec![
        "Each study below stands beside the paper's figure or table number. Every random result is a Monte Carlo mean over independent road samples, with a 95 % confidence interval, shown as mean ± its half-width 1.96 SE (SE: the standard error of the mean). <b>Contact:</b> every random-road cell runs with unilateral tyres (a wheel that would pull the deck leaves it); where no wheel lifts off this equals the paper's always-in-contact model, and where one does the paper's linear-contact value follows in brackets, marked † when more than 5 % of its samples lift off. <b>Entry:</b> on random roads the truck enters in its random steady state unless a study says otherwise.".into(),
        format!(
            "<b>How we compare with the paper</b> (every comparison in the last section's table, and in <a class=\"file\" href=\"comparisons.csv\">comparisons.csv</a>): its numbers are single, unstated realizations, so a value of the paper is <i>reproduced</i> when it lies inside the p05–p95 spread of our single samples, and a trend when the ratio of our slope to the paper's has an interval, widened by the spread of a slope through one realization per cell, that contains 1 (and ours excludes 0). A comparison that is not reproduced is a <i>modelling-choice</i> when another choice the paper leaves open (the entry state, linear contact, load transfer) reproduces it, a <i>paper-error</i> when the model notes show the paper wrong there, <i>unresolved</i> when our own interval is too wide to tell, and <i>unexplained</i> otherwise. Of {} comparisons at {} samples per cell: {}.",
            study.findings.len(),
            study.samples,
            counts.join(", ")
        ),
    ];
    for class in [Class::ModellingChoice, Class::PaperError, Class::Unexplained, Class::Unresolved] {
        let list = of(class);
        if list.is_empty() {
            continue;
        }
        let names: Vec<String> = list.iter().take(8).map(|f| f.comparison.clone()).collect();
        let more = if list.len() > names.len() {
            format!(" and {} more (last section)", list.len() - names.len())
        } else {
            String::new()
        };
        paragraphs.push(format!("<b>{}</b> ({}): {}{more}.", class.word(), list.len(), names.join("; ")));
    }
    paragraphs.push("Example 3's geometry is a documented stand-in (the paper's Fig. 11 is not available), so its numbers are comparable in trend only. Absolute deflections are compared through impact factors, which are dimensionless (model notes §7).".into());
    let mut previous = 0.0;
    let per_section: Vec<String> = study
        .section_times
        .iter()
        .map(|(heading, done)| {
            let took = done - previous;
            previous = *done;
            // "Tables 2–4 — Example 1, …" → "Tables 2–4"; "Beyond the paper — several vehicles" → "several vehicles".
            let short = match heading.split_once(" — ") {
                Some(("Beyond the paper", rest)) => rest,
                Some((first, _)) => first,
                None => heading,
            };
            format!("{short} {took:.1} s")
        })
        .collect();
    paragraphs.push(format!(
        "Run time {elapsed:.1} s, {} Monte Carlo runs of {} samples, {:.2e} sample-steps in all (wall times, which vary from run to run: {}).",
        study.cells_run,
        study.samples,
        study.sample_steps,
        per_section.join("; ")
    ));
    Section {
        heading: "How this report compares with the paper".into(),
        paragraphs,
        figures: Vec::new(),
        tables: Vec::new(),
    }
}

/// The last section: every comparison with the paper, the table behind `comparisons.csv`
/// (columns `comparison, class, ours, paper, rule`).
pub(super) fn comparisons_section(out: &mut OutputDir, study: &Study) -> Result<Section, CliError> {
    let mut rows = Vec::new();
    for class in Class::ALL {
        for f in study.findings.iter().filter(|f| f.class == class) {
            rows.push(vec![
                f.comparison.clone(),
                class.word().to_string(),
                f.ours.clone(),
                f.paper.clone(),
                f.rule.clone(),
            ]);
        }
    }
    let t = table(
        out,
        Table {
            id: "comparisons".into(),
            caption: format!(
                "Every comparison with the paper in this report, computed from {} samples per cell, by class",
                study.samples
            ),
            header: vec!["comparison".into(), "class".into(), "ours".into(), "paper".into(), "rule".into()],
            rows,
        },
    )?;
    Ok(Section {
        heading: "Every comparison with the paper".into(),
        paragraphs: vec![
            "The classes and their rules are those of the section “How this report compares with the paper”.".into(),
        ],
        figures: Vec::new(),
        tables: vec![t],
    })
}

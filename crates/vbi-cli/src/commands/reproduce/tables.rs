//! Tables 2–4 (27 cells × the input models, with the paper's values and trends) and the
//! scaling question (Table 3 under both conventions).

use super::*;

/// One cell of Tables 2–4: (class index, v0, a, stationary, non-stationary), with the
/// paper's (stationary, non-stationary) values.
struct TableCell {
    class: usize,
    v0: f64,
    a: f64,
    ours: [SummaryStats; 2],
    paper: [f64; 2],
}

/// A trend of Tables 2–4 or 5 for the two time-domain models: the table row, and the
/// findings it records.
///
/// `levels` names the levels of the other parameters and lists each level's cells; the
/// last column gives the sign of the slope within each level (+ or − when its interval
/// excludes 0, 0 when not): ours, then the paper's. A pooled slope with the paper's sign
/// still fails when some level shows a significant slope of the sign opposite to the
/// paper's at that level (issue 15: Table 4's I fell with a at v0 = 5 m/s, where the
/// paper's rises, while the pooled slope matched).
#[allow(clippy::too_many_arguments)]
pub(super) fn trend_row(
    study: &mut Study,
    what: &str,
    road: &str,
    unit: &str,
    x: &[f64],
    ours: [Vec<&SummaryStats>; 2],
    paper: [Vec<f64>; 2],
    levels: (&str, &[(String, Vec<usize>)]),
) -> Vec<Vec<String>> {
    let mut rows = Vec::new();
    for (m, model) in ["stationary", "non-stationary"].iter().enumerate() {
        let slope = verdict::slope_of(x, &ours[m]);
        let p = verdict::paper_slope(x, &paper[m]);
        let (mut signs, mut paper_signs) = (String::new(), String::new());
        let mut by_level = Vec::new();
        for (name, cells) in levels.1 {
            let xs: Vec<f64> = cells.iter().map(|&i| x[i]).collect();
            let st: Vec<&SummaryStats> = cells.iter().map(|&i| ours[m][i]).collect();
            let level_slope = verdict::slope_of(&xs, &st);
            signs.push(match level_slope.significant_sign() {
                Some(s) if s > 0.0 => '+',
                Some(_) => '−',
                None => '0',
            });
            let ps = verdict::paper_slope(&xs, &cells.iter().map(|&i| paper[m][i]).collect::<Vec<_>>());
            paper_signs.push(if ps > 0.0 {
                '+'
            } else if ps < 0.0 {
                '−'
            } else {
                '0'
            });
            by_level.push((name.clone(), level_slope, ps));
        }
        let (v, opposite) = verdict::trend_at_every_level(&slope, p, &by_level);
        let against = if opposite.is_empty() {
            String::new()
        } else {
            format!("; the opposite sign to the paper's at {}", opposite.join(", "))
        };
        study.find(v, format!("{what}, {road}, {model}: slope {} {unit} (paper {p:+.3}){against}", slope.show()));
        rows.push(vec![
            format!("{what} ({unit})"),
            road.to_string(),
            model.to_string(),
            slope.show(),
            format!("{p:+.3}"),
            v.word().to_string(),
            format!("{}: {signs} (paper {paper_signs})", levels.0),
        ]);
    }
    rows
}

pub(super) fn trend_header(first: &str) -> Vec<String> {
    vec![
        first.into(),
        "road".into(),
        "model".into(),
        "our slope [95 %]".into(),
        "paper".into(),
        "verdict".into(),
        "sign at each level (+, −; 0: not resolved)".into(),
    ]
}

/// The cells of `items` grouped by `key`, in order of first appearance.
pub(super) fn levels_of<T>(
    items: &[T],
    key: &dyn Fn(&T) -> f64,
    name: &dyn Fn(f64) -> String,
) -> Vec<(String, Vec<usize>)> {
    let mut out: Vec<(f64, Vec<usize>)> = Vec::new();
    for (i, item) in items.iter().enumerate() {
        let k = key(item);
        match out.iter_mut().find(|(v, _)| *v == k) {
            Some((_, list)) => list.push(i),
            None => out.push((k, vec![i])),
        }
    }
    out.into_iter().map(|(k, list)| (name(k), list)).collect()
}

/// Tables 2–4: 27 cells × 3 models with the paper's values beside them.
pub(super) fn tables_2_4_section(
    out: &mut OutputDir,
    study: &mut Study,
) -> Result<(Section, Vec<[Cell; 2]>), CliError> {
    let mut tables = Vec::new();
    let mut table3 = Vec::new();
    let mut summary_rows = Vec::new();
    let mut lift = LiftOffTally::default();
    let mut all: Vec<TableCell> = Vec::new();
    for (class_index, (name, class, paper_stat, paper_non)) in PAPER_TABLES.into_iter().enumerate() {
        let mut rows = Vec::new();
        let mut outside = [Vec::new(), Vec::new()];
        for (vi, v0) in SPEEDS.iter().enumerate() {
            for (ai, a) in ACCELERATIONS.iter().enumerate() {
                let k = vi * 3 + ai;
                let base = [("motion.initial_speed", f(*v0)), ("motion.acceleration", f(*a)), ("road.class", s(class))];
                let run = |study: &mut Study, input: &str| {
                    let mut o = ov(&base);
                    o.push(("road.input".into(), s(input)));
                    study.cell("example1", o)
                };
                let stat = run(study, "stationary")?;
                let non = run(study, "nonstationary")?;
                let spat = run(study, "spatial")?;
                for c in [&stat, &non, &spat] {
                    lift.add(&c.mc, &format!("{class}, v0 = {v0} m/s, a = {a} m/s², {}", c.loaded.facts.input));
                }
                let (ss, sn) = (&stat.mc.probes[0].impact_factor, &non.mc.probes[0].impact_factor);
                for (m, (st, p)) in [(ss, paper_stat[k]), (sn, paper_non[k])].into_iter().enumerate() {
                    if verdict::value(st, p) != Verdict::Matches {
                        outside[m].push(format!("{v0}/{a}"));
                    }
                }
                all.push(TableCell {
                    class: class_index,
                    v0: *v0,
                    a: *a,
                    ours: [*ss, *sn],
                    paper: [paper_stat[k], paper_non[k]],
                });
                let mut row = vec![format!("{v0}"), format!("{a}")];
                row.extend(against_paper(&stat, paper_stat[k]));
                row.extend(against_paper(&non, paper_non[k]));
                row.push(spat.ci(0));
                rows.push(row);
                if class == "average" {
                    table3.push([stat, non]);
                }
            }
        }
        for (m, model) in ["stationary", "non-stationary"].iter().enumerate() {
            let v = if outside[m].is_empty() { Verdict::Matches } else { Verdict::Fails };
            let list = if outside[m].is_empty() {
                String::new()
            } else {
                format!("; outside at v0/a = {}", outside[m].join(", "))
            };
            study.find(v, format!("{name} {model} values: {} of 9 inside our p05–p95{list}", 9 - outside[m].len()));
        }
        summary_rows.push(vec![
            name.to_string(),
            class.to_string(),
            format!("{}/9", 9 - outside[0].len()),
            format!("{}/9", 9 - outside[1].len()),
        ]);
        tables.push(table(
            out,
            Table {
                id: name.to_lowercase().replace(' ', ""),
                caption: format!("{name}: impact factor at mid-span, Example 1, {class} road (ISO convention), Monte Carlo mean ± 95 % half-width, {} samples per cell; the paper's single-realization value, and whether it lies inside the p05–p95 of our single samples (shown in brackets)", study.samples),
                header: vec![
                    "v0 (m/s)".into(),
                    "a (m/s²)".into(),
                    "stationary".into(),
                    "paper stationary".into(),
                    "paper inside p05–p95?".into(),
                    "non-stationary".into(),
                    "paper non-stationary".into(),
                    "paper inside p05–p95?".into(),
                    "spatial (exact)".into(),
                ],
                rows,
            },
        )?);
    }
    tables.push(table(
        out,
        Table {
            id: "tables24_agreement".into(),
            caption: "How many of the paper's values lie inside the p05–p95 of our single samples".into(),
            header: vec!["table".into(), "road".into(), "stationary".into(), "non-stationary".into()],
            rows: summary_rows,
        },
    )?);

    // Trends: the grid is balanced, so the pooled slope against one parameter is the
    // average of the slopes at each level of the others.
    let mut trend_rows = Vec::new();
    fn pick<'a>(
        cells: &[&'a TableCell],
        x: &dyn Fn(&TableCell) -> f64,
    ) -> (Vec<f64>, [Vec<&'a SummaryStats>; 2], [Vec<f64>; 2]) {
        let xs: Vec<f64> = cells.iter().map(|c| x(c)).collect();
        let ours = [cells.iter().map(|c| &c.ours[0]).collect(), cells.iter().map(|c| &c.ours[1]).collect()];
        let paper = [cells.iter().map(|c| c.paper[0]).collect(), cells.iter().map(|c| c.paper[1]).collect()];
        (xs, ours, paper)
    }
    for (ci_, (name, class, ..)) in PAPER_TABLES.iter().enumerate() {
        let cells: Vec<&TableCell> = all.iter().filter(|c| c.class == ci_).collect();
        let road = format!("{name} ({class})");
        let by_v0 = levels_of(&cells, &|c| c.v0, &|k| format!("v0 = {k} m/s"));
        let by_a = levels_of(&cells, &|c| c.a, &|k| format!("a = {k} m/s²"));
        let (x, o, p) = pick(&cells, &|c| c.a);
        trend_rows.extend(trend_row(study, "I against a", &road, "per m/s²", &x, o, p, ("at v0 = 5, 10, 15", &by_v0)));
        let (x, o, p) = pick(&cells, &|c| c.v0);
        trend_rows.extend(trend_row(study, "I against v0", &road, "per m/s", &x, o, p, ("at a = 2, 4, 6", &by_a)));
    }
    let cells: Vec<&TableCell> = all.iter().collect();
    let by_cell = levels_of(&cells, &|c| c.v0 * 100.0 + c.a, &|k| {
        format!("v0 = {} m/s, a = {} m/s²", (k / 100.0).floor(), k % 100.0)
    });
    let (x, o, p) = pick(&cells, &|c| c.class as f64);
    trend_rows.extend(trend_row(
        study,
        "I against road class",
        "Tables 2–4",
        "per class",
        &x,
        o,
        p,
        ("at the 9 (v0, a)", &by_cell),
    ));
    tables.push(table(
        out,
        Table {
            id: "tables24_trends".into(),
            caption: "Trends of Tables 2–4: least-squares slope of the cell means against a (m/s²), v0 (m/s) or the road class (Good = 0, Average = 1, Poor = 2), pooled over the other parameters, with its 95 % interval from the cells' SEs; the same slope through the paper's values; \"matches\" when our interval excludes 0 with the paper's sign".into(),
            header: trend_header("trend"),
            rows: trend_rows,
        },
    )?);

    // Non-stationary − stationary, cell by cell, beside the paper's difference.
    let mut contrast_rows = Vec::new();
    for v0 in SPEEDS {
        for a in ACCELERATIONS {
            let mut row = vec![format!("{v0}"), format!("{a}")];
            for class in 0..PAPER_TABLES.len() {
                if let Some(c) = all.iter().find(|c| c.class == class && c.v0 == v0 && c.a == a) {
                    let (d, se) = verdict::difference(&c.ours[1], &c.ours[0]);
                    row.push(format!("{d:+.3} ± {:.3}", 1.96 * se));
                    row.push(format!("{:+.3}", c.paper[1] - c.paper[0]));
                }
            }
            contrast_rows.push(row);
        }
    }
    let mut contrast_header = vec!["v0 (m/s)".to_string(), "a (m/s²)".to_string()];
    for (name, class, ..) in PAPER_TABLES {
        contrast_header.push(format!("{name} ({class}): ours (95 %)"));
        contrast_header.push("paper".into());
    }
    tables.push(table(
        out,
        Table {
            id: "tables24_contrast".into(),
            caption: "Non-stationary − stationary mean impact factor in each cell of Tables 2–4 (± 95 % half-width, the two estimates treated as independent), beside the paper's difference".into(),
            header: contrast_header,
            rows: contrast_rows,
        },
    )?);

    // Non-stationary above stationary, cell by cell.
    let paper_above = all.iter().filter(|c| c.paper[1] > c.paper[0]).count();
    let (mut above, mut below) = (0, 0);
    for c in &all {
        let (d, se) = verdict::difference(&c.ours[1], &c.ours[0]);
        if d > 1.96 * se {
            above += 1;
        } else if d < -1.96 * se {
            below += 1;
        }
    }
    // Against the paper's ordering: any cell significantly the other way fails it.
    let v = if below > 0 {
        Verdict::Fails
    } else if above == paper_above {
        Verdict::Matches
    } else {
        Verdict::Unresolved
    };
    let contrast = format!(
        "non-stationary above stationary: the paper in {paper_above} of {n} cells, ours significantly above in {above}, significantly below in {below}, not resolved in {}",
        all.len() - above - below,
        n = all.len()
    );
    study.find(v, format!("Tables 2–4, {contrast}"));

    // The spread of single realizations on the Poor road.
    let mut half: Vec<f64> =
        all.iter().filter(|c| c.class == 2).flat_map(|c| c.ours.iter().map(|s| (s.p95 - s.p05) / 2.0)).collect();
    half.sort_by(f64::total_cmp);
    let median_half = half.get(half.len() / 2).copied().unwrap_or(f64::NAN);
    let count_trends =
        |v: Verdict| study.findings.iter().filter(|f| f.text.starts_with("I against") && f.verdict == v).count();
    let trend_counts =
        (count_trends(Verdict::Matches), count_trends(Verdict::Fails), count_trends(Verdict::Unresolved));
    let fails: Vec<String> = study
        .findings
        .iter()
        .filter(|f| f.text.starts_with("I against") && f.verdict == Verdict::Fails)
        .map(|f| f.text.clone())
        .collect();
    Ok((
        Section {
            heading: "Tables 2–4 — Example 1, acceleration".into(),
            paragraphs: vec![
                "Initial speeds 5, 10 and 15 m/s; accelerations 2, 4 and 6 m/s²; Good, Average and Poor roads (ISO A, B, C). Each cell is a Monte Carlo mean with its 95 % confidence interval, for the three input models; the paper's single-realization values sit beside ours, with whether they lie inside the p05–p95 of our single samples. The measured non-stationary − stationary differences are in a table of their own, after the trends.".into(),
                "The spatial model is exact; the non-stationary model has the same front-wheel law (model notes §6) and differs only through the rear wheel's Padé delay. The stationary model freezes the input filter at v0: for an accelerating vehicle it sees the road as if the vehicle kept its initial speed.".into(),
                format!(
                    "<b>Single realizations scatter widely:</b> on the Poor road the median half-width of our p05–p95 is ±{median_half:.3} in the impact factor, so a single realization, like each of the paper's values, locates the mean only to about that."
                ),
                format!(
                    "<b>Trends, computed</b> (last table of this section): of {} trends, {} match the paper's sign (pooled, and at no level of the other parameters against it), {} fail (the opposite pooled sign, or a level where ours is significantly against the paper's), {} are not resolved at {} samples.{} <b>Stationary against non-stationary:</b> {contrast}.",
                    trend_counts.0 + trend_counts.1 + trend_counts.2,
                    trend_counts.0,
                    trend_counts.1,
                    trend_counts.2,
                    study.samples,
                    if fails.is_empty() { String::new() } else { format!(" Failing: {}.", fails.join("; ")) }
                ),
                lift.sentence(),
            ],
            figures: Vec::new(),
            tables,
        },
        table3,
    ))
}

/// The scaling question: Table 3 under both conventions.
pub(super) fn scaling_section(out: &mut OutputDir, study: &mut Study, iso: &[[Cell; 2]]) -> Result<Section, CliError> {
    let mut rows = Vec::new();
    let mut k = 0;
    let iso_rms = iso.first().and_then(|c| c[0].loaded.facts.rms).unwrap_or(f64::NAN);
    let mut paper_rms = f64::NAN;
    let mut grid: Vec<(f64, f64, [SummaryStats; 2], [SummaryStats; 2])> = Vec::new();
    for v0 in SPEEDS {
        for a in ACCELERATIONS {
            let mut paper = Vec::new();
            for input in ["stationary", "nonstationary"] {
                let cell = study.cell(
                    "example1",
                    ov(&[
                        ("motion.initial_speed", f(v0)),
                        ("motion.acceleration", f(a)),
                        ("road.class", s("average")),
                        ("road.input", s(input)),
                        ("road.convention", s("paper")),
                    ]),
                )?;
                paper_rms = cell.loaded.facts.rms.unwrap_or(f64::NAN);
                paper.push(cell);
            }
            let (pt_stat, pt_non) = (PAPER_TABLES[1].2[k], PAPER_TABLES[1].3[k]);
            grid.push((
                v0,
                a,
                [iso[k][0].mc.probes[0].impact_factor, iso[k][1].mc.probes[0].impact_factor],
                [paper[0].mc.probes[0].impact_factor, paper[1].mc.probes[0].impact_factor],
            ));
            rows.push(vec![
                format!("{v0}"),
                format!("{a}"),
                iso[k][0].ci(0),
                paper[0].ci(0),
                format!("{pt_stat:.3}"),
                iso[k][1].ci(0),
                paper[1].ci(0),
                format!("{pt_non:.3}"),
            ]);
            k += 1;
        }
    }
    let t = table(
        out,
        Table {
            id: "scaling_table3".into(),
            caption: "Table 3 (Average road) under the ISO 8608 and the paper's roughness scaling".into(),
            header: vec![
                "v0 (m/s)".into(),
                "a (m/s²)".into(),
                "stationary, ISO".into(),
                "stationary, paper scaling".into(),
                "paper stationary".into(),
                "non-stationary, ISO".into(),
                "non-stationary, paper scaling".into(),
                "paper non-stationary".into(),
            ],
            rows,
        },
    )?;
    // Measured: how the scaling moves the means, and whether the trends keep their sign.
    let mut ratios = [Vec::new(), Vec::new()];
    for (_, _, iso_st, paper_st) in &grid {
        for m in 0..2 {
            ratios[m].push(paper_st[m].mean / iso_st[m].mean);
        }
    }
    let range = |v: &[f64]| v.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &x| (l.min(x), h.max(x)));
    let mut kept = Vec::new();
    for (m, model) in ["stationary", "non-stationary"].iter().enumerate() {
        for (name, x) in [("a", 1usize), ("v0", 0)] {
            let xs: Vec<f64> = grid.iter().map(|g| if x == 1 { g.1 } else { g.0 }).collect();
            let iso_slope = verdict::slope_of(&xs, &grid.iter().map(|g| &g.2[m]).collect::<Vec<_>>());
            let paper_slope = verdict::slope_of(&xs, &grid.iter().map(|g| &g.3[m]).collect::<Vec<_>>());
            let same = match (iso_slope.significant_sign(), paper_slope.significant_sign()) {
                (Some(a), Some(b)) if a == b => "same sign",
                (Some(_), Some(_)) => "opposite sign",
                _ => "sign not resolved",
            };
            kept.push(format!(
                "{model} against {name}: ISO {}, paper scaling {} ({same})",
                iso_slope.show(),
                paper_slope.show()
            ));
        }
    }
    let (s_lo, s_hi) = range(&ratios[0]);
    let (n_lo, n_hi) = range(&ratios[1]);
    let scaling_effect = format!(
        "<b>What the factor does, measured on Table 3:</b> under the paper's scaling the mean impact factors are {s_lo:.2}–{s_hi:.2}× their ISO values (stationary) and {n_lo:.2}–{n_hi:.2}× (non-stationary). The slopes of Table 3 under both scalings: {}. The absolute values — and the size of the stationary/non-stationary contrast — are those of a smoother road than the class named.",
        kept.join("; ")
    );
    let variance_ratio = (paper_rms / iso_rms).powi(2);
    study.find(
        if (0.9..=1.1).contains(&variance_ratio) { Verdict::Matches } else { Verdict::Fails },
        format!(
            "roughness scaling: the paper's Eqs. 15 and 20 give {variance_ratio:.3}× the ISO 8608 variance of the class it names (criterion: within 10 %)"
        ),
    );
    Ok(Section {
        heading: "The scaling question — ISO 8608 against the paper's convention".into(),
        paragraphs: vec![
            format!(
                "The paper writes the filter gain as n<sub>0</sub>·√G<sub>d</sub> with n<sub>0</sub> = 1/(2π) (its Eqs. 15 and 20). For the same class this gives {:.3}× the ISO 8608 variance: an Average road has RMS {:.2} mm under ISO but {:.2} mm under the paper's scaling ({:.2}× the RMS).",
                (paper_rms / iso_rms).powi(2),
                iso_rms * 1e3,
                paper_rms * 1e3,
                paper_rms / iso_rms
            ),
            scaling_effect,
            "Our default is ISO; `convention = \"paper\"` reproduces the paper's scaling.".into(),
        ],
        figures: Vec::new(),
        tables: vec![t],
    })
}

//! Tables 2–4 (27 cells × the input models, with the paper's values and trends) and the
//! scaling question (Table 3 under both conventions).

use super::*;

/// One cell of Tables 2–4: (class index, v0, a, stationary, non-stationary), with the
/// paper's (stationary, non-stationary) values, and the same two time-domain models from
/// an equilibrium start at the bridge entry.
struct TableCell {
    class: usize,
    v0: f64,
    a: f64,
    ours: [SummaryStats; 2],
    equilibrium: [SummaryStats; 2],
    /// The paper's own model: equilibrium entry, no load transfer, linear contact.
    paper_model: [SummaryStats; 2],
    paper: [f64; 2],
}

/// The two time-domain input models' statistics of a trend's cells, and under another
/// choice (its name and the same cells) where the report runs one.
pub(super) struct TrendCells<'a> {
    pub ours: [Vec<&'a SummaryStats>; 2],
    pub paper: [Vec<f64>; 2],
    pub alternatives: Vec<(&'a str, [Vec<&'a SummaryStats>; 2])>,
}

/// A trend of Tables 2–4 or 5 for the two time-domain models: the table rows, and the
/// findings they record, compared by value ([`verdict::TrendComparison`]: the slope's
/// ratio to the paper's, with an interval that allows for the spread of single
/// realizations).
///
/// `levels` names the levels of the other parameters and lists each level's cells; the
/// last column gives the sign of the slope within each level (+ or − when its interval
/// excludes 0, 0 when not): ours, then the paper's (issue 15: Table 4's I fell with a at
/// v0 = 5 m/s, where the paper's rises, while the pooled slope had the paper's sign).
#[allow(clippy::too_many_arguments)]
pub(super) fn trend_row(
    study: &mut Study,
    what: &str,
    road: &str,
    unit: &str,
    x: &[f64],
    cells: TrendCells,
    levels: (&str, &[(String, Vec<usize>)]),
) -> Vec<Vec<String>> {
    let mut rows = Vec::new();
    for (m, model) in ["stationary", "non-stationary"].iter().enumerate() {
        let trend = verdict::TrendComparison::of(x, &cells.ours[m], &cells.paper[m]);
        let (mut signs, mut paper_signs) = (String::new(), String::new());
        for (_, members) in levels.1 {
            let xs: Vec<f64> = members.iter().map(|&i| x[i]).collect();
            let st: Vec<&SummaryStats> = members.iter().map(|&i| cells.ours[m][i]).collect();
            signs.push(match verdict::slope_of(&xs, &st).significant_sign() {
                Some(s) if s > 0.0 => '+',
                Some(_) => '−',
                None => '0',
            });
            let ps = verdict::paper_slope(&xs, &members.iter().map(|&i| cells.paper[m][i]).collect::<Vec<_>>());
            paper_signs.push(if ps > 0.0 {
                '+'
            } else if ps < 0.0 {
                '−'
            } else {
                '0'
            });
        }
        let alternatives: Vec<verdict::Alternative<verdict::TrendComparison>> = cells
            .alternatives
            .iter()
            .map(|(choice, alt)| verdict::Alternative {
                choice,
                result: verdict::TrendComparison::of(x, &alt[m], &cells.paper[m]),
            })
            .collect();
        let (class, ours, rule) = verdict::classify_trend(&trend, &alternatives, None);
        study.find(
            &format!("{what}, {road}, {model} inputs ({unit})"),
            class,
            ours,
            format!("{:+.4}", trend.paper),
            &rule,
        );
        let alternative_text = if alternatives.is_empty() {
            "—".to_string()
        } else {
            alternatives.iter().map(|a| format!("{}: {}", a.choice, a.result.brief())).collect::<Vec<_>>().join("; ")
        };
        rows.push(vec![
            format!("{what} ({unit})"),
            road.to_string(),
            model.to_string(),
            trend.show(),
            format!("{:+.4}", trend.paper),
            format!("{:.2}", trend.chance_of_paper_slope()),
            class.word().to_string(),
            alternative_text,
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
        "our slope [95 %]; ratio to the paper's [interval with single-realization spread]".into(),
        "paper".into(),
        "chance of the paper's slope from one realization per cell".into(),
        "class".into(),
        "under the other choices".into(),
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
    let mut codes = None;
    for (class_index, (name, class, paper_stat, paper_non)) in PAPER_TABLES.into_iter().enumerate() {
        let mut rows = Vec::new();
        let mut outside = [Vec::new(), Vec::new()];
        for (vi, v0) in SPEEDS.iter().enumerate() {
            for (ai, a) in ACCELERATIONS.iter().enumerate() {
                let k = vi * 3 + ai;
                let base = [("motion.initial_speed", f(*v0)), ("motion.acceleration", f(*a)), ("road.class", s(class))];
                let with = |input: &str, entry: &str, paper_model: bool| {
                    let mut o = ov(&base);
                    o.push(("road.input".into(), s(input)));
                    o.push(("vehicle.entry_state".into(), s(entry)));
                    if paper_model {
                        o.push(("vehicle.load_transfer".into(), toml::Value::Boolean(false)));
                        o.push(("vehicle.contact".into(), s("linear")));
                    }
                    o
                };
                // The three input models from the steady-state entry; the two time-domain
                // ones from an equilibrium start at the entry (the choice the paper leaves
                // open that decides its speed trends, model notes §5b), and in the paper's
                // own model: equilibrium (its zero) start, no load transfer (its printed
                // Eq. 3), linear contact.
                let jobs = vec![
                    with("stationary", "stationary", false),
                    with("nonstationary", "stationary", false),
                    with("spatial", "stationary", false),
                    with("stationary", "equilibrium", false),
                    with("nonstationary", "equilibrium", false),
                    with("stationary", "equilibrium", true),
                    with("nonstationary", "equilibrium", true),
                ];
                let mut run = study.cells("example1", jobs)?.into_iter();
                let mut next = || run.next().expect("seven cells");
                let (stat, non, spat) = (next(), next(), next());
                let (stat_eq, non_eq) = (next(), next());
                let (stat_paper, non_paper) = (next(), next());
                for c in [&stat, &non, &spat] {
                    lift.add(c, &words::cell_label("example1", &ov(&base)));
                }
                let (ss, sn) = (&stat.mc.probes[0].impact_factor, &non.mc.probes[0].impact_factor);
                codes.get_or_insert_with(|| vbi_output::summary::code_impact_factors(&non.loaded.simulation));
                let mut row = vec![format!("{v0}"), format!("{a}")];
                for (m, (cell, eq, paper_model, p)) in
                    [(&stat, &stat_eq, &stat_paper, paper_stat[k]), (&non, &non_eq, &non_paper, paper_non[k])]
                        .into_iter()
                        .enumerate()
                {
                    let primary = &cell.mc.probes[0].impact_factor;
                    let mut alternatives = vec![
                        verdict::Alternative { choice: "equilibrium entry", result: &eq.mc.probes[0].impact_factor },
                        verdict::Alternative {
                            choice: "paper's model (equilibrium entry, no load transfer, linear contact)",
                            result: &paper_model.mc.probes[0].impact_factor,
                        },
                    ];
                    if let Some(l) = &cell.linear {
                        alternatives.push(verdict::Alternative {
                            choice: "linear contact (the paper's model)",
                            result: &l.probes[0].impact_factor,
                        });
                    }
                    let (class, ours, rule) = verdict::classify_value(primary, p, &alternatives, None);
                    if class != Class::Reproduced {
                        outside[m].push(format!("{v0}/{a}"));
                    }
                    let model = if m == 0 { "stationary" } else { "non-stationary" };
                    study.find(
                        &format!("{name}, v0 = {v0} m/s, a = {a} m/s², {model} inputs: I at mid-span"),
                        class,
                        ours,
                        format!("{p:.3}"),
                        &rule,
                    );
                    row.extend([
                        cell.ci(0),
                        format!("{p:.3}"),
                        format!("{} ({:.3}–{:.3})", class.word(), primary.p05, primary.p95),
                    ]);
                }
                all.push(TableCell {
                    class: class_index,
                    v0: *v0,
                    a: *a,
                    ours: [*ss, *sn],
                    equilibrium: [stat_eq.mc.probes[0].impact_factor, non_eq.mc.probes[0].impact_factor],
                    paper_model: [stat_paper.mc.probes[0].impact_factor, non_paper.mc.probes[0].impact_factor],
                    paper: [paper_stat[k], paper_non[k]],
                });
                row.push(spat.ci(0));
                rows.push(row);
                if class == "average" {
                    table3.push([stat, non]);
                }
            }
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
                caption: format!("{name}: impact factor at mid-span, Example 1, {} road (ISO convention), steady-state entry, Monte Carlo mean ± 95 % half-width, {} samples per cell (unilateral tyres where a wheel lifts off, the linear-contact mean in brackets); the paper's single-realization value and the comparison's class: reproduced when it lies inside the p05–p95 of our single samples, modelling-choice when it does under an equilibrium entry, in the paper's own model (equilibrium entry, no load transfer, linear contact) or with linear contact instead", words::road_class(class), study.samples),
                header: vec![
                    "v0 (m/s)".into(),
                    "a (m/s²)".into(),
                    "stationary".into(),
                    "paper stationary".into(),
                    "class (our p05–p95)".into(),
                    "non-stationary".into(),
                    "paper non-stationary".into(),
                    "class (our p05–p95)".into(),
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
        with_entry: bool,
    ) -> (Vec<f64>, TrendCells<'a>) {
        let xs: Vec<f64> = cells.iter().map(|c| x(c)).collect();
        let ours = [cells.iter().map(|c| &c.ours[0]).collect(), cells.iter().map(|c| &c.ours[1]).collect()];
        let paper = [cells.iter().map(|c| c.paper[0]).collect(), cells.iter().map(|c| c.paper[1]).collect()];
        let equilibrium =
            [cells.iter().map(|c| &c.equilibrium[0]).collect(), cells.iter().map(|c| &c.equilibrium[1]).collect()];
        let paper_model =
            [cells.iter().map(|c| &c.paper_model[0]).collect(), cells.iter().map(|c| &c.paper_model[1]).collect()];
        let alternatives = if with_entry {
            vec![
                ("equilibrium entry", equilibrium),
                ("paper's model (equilibrium entry, no load transfer)", paper_model),
            ]
        } else {
            Vec::new()
        };
        (xs, TrendCells { ours, paper, alternatives })
    }
    for (ci_, (name, class, ..)) in PAPER_TABLES.iter().enumerate() {
        let cells: Vec<&TableCell> = all.iter().filter(|c| c.class == ci_).collect();
        let road = format!("{name} ({})", words::road_class(class));
        let by_v0 = levels_of(&cells, &|c| c.v0, &|k| format!("v0 = {k} m/s"));
        let by_a = levels_of(&cells, &|c| c.a, &|k| format!("a = {k} m/s²"));
        let (x, t) = pick(&cells, &|c| c.a, true);
        trend_rows.extend(trend_row(study, "I against a", &road, "per m/s²", &x, t, ("at v0 = 5, 10, 15", &by_v0)));
        let (x, t) = pick(&cells, &|c| c.v0, true);
        trend_rows.extend(trend_row(study, "I against v0", &road, "per m/s", &x, t, ("at a = 2, 4, 6", &by_a)));
    }
    let cells: Vec<&TableCell> = all.iter().collect();
    let by_cell = levels_of(&cells, &|c| c.v0 * 100.0 + c.a, &|k| {
        format!("v0 = {} m/s, a = {} m/s²", (k / 100.0).floor(), k % 100.0)
    });
    let (x, t) = pick(&cells, &|c| c.class as f64, true);
    trend_rows.extend(trend_row(
        study,
        "I against road class",
        "Tables 2–4",
        "per class",
        &x,
        t,
        ("at the 9 (v0, a)", &by_cell),
    ));
    // The speed trend from each entry state, pooled over a, for the conclusions.
    for (ci_, (name, ..)) in PAPER_TABLES.iter().enumerate() {
        let cells: Vec<&TableCell> = all.iter().filter(|c| c.class == ci_).collect();
        let x: Vec<f64> = cells.iter().map(|c| c.v0).collect();
        let steady = verdict::TrendComparison::of(
            &x,
            &cells.iter().map(|c| &c.ours[1]).collect::<Vec<_>>(),
            &cells.iter().map(|c| c.paper[1]).collect::<Vec<_>>(),
        );
        let equilibrium = verdict::TrendComparison::of(
            &x,
            &cells.iter().map(|c| &c.equilibrium[1]).collect::<Vec<_>>(),
            &cells.iter().map(|c| c.paper[1]).collect::<Vec<_>>(),
        );
        study.speed_trends.push(SpeedTrend { table: name.to_string(), steady, equilibrium });
    }
    conclude_tables_2_4(study, &all, &codes);
    tables.push(table(
        out,
        Table {
            id: "tables24_trends".into(),
            caption: "Trends of Tables 2–4, compared by value: least-squares slope of the cell means against a (m/s²), v0 (m/s) or the road class (Good = 0, Average = 1, Poor = 2), pooled over the other parameters, with its 95 % interval from the cells' SEs; its ratio to the same slope through the paper's values, with an interval that adds the spread of a slope through one realization per cell (the paper's); the chance that one realization per cell gives a slope at least as large as the paper's; the class (reproduced when the interval of the ratio contains 1 and ours excludes 0; modelling-choice when that holds from an equilibrium entry, or in the paper's own model, instead)".into(),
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
    // Against the paper's ordering: any cell significantly the other way is against it.
    let v = if below > 0 {
        Class::Unexplained
    } else if above == paper_above {
        Class::Reproduced
    } else {
        Class::Unresolved
    };
    let contrast = format!(
        "non-stationary above stationary: the paper in {paper_above} of {n} cells, ours significantly above in {above}, significantly below in {below}, not resolved in {}",
        all.len() - above - below,
        n = all.len()
    );
    study.find(
        "Tables 2–4, non-stationary above stationary (cells)",
        v,
        format!(
            "significantly above in {above}, below in {below}, not resolved in {} of {}",
            all.len() - above - below,
            all.len()
        ),
        format!("above in {paper_above} of {}", all.len()),
        "cell by cell, the difference of the means beyond 1.96 combined SE",
    );

    // The spread of single realizations on the Poor road.
    let mut half: Vec<f64> =
        all.iter().filter(|c| c.class == 2).flat_map(|c| c.ours.iter().map(|s| (s.p95 - s.p05) / 2.0)).collect();
    half.sort_by(f64::total_cmp);
    let median_half = half.get(half.len() / 2).copied().unwrap_or(f64::NAN);
    let trend_findings: Vec<&Finding> =
        study.findings.iter().filter(|f| f.comparison.starts_with("I against")).collect();
    let trend_counts: Vec<String> = Class::ALL
        .iter()
        .map(|c| (c, trend_findings.iter().filter(|f| f.class == *c).count()))
        .filter(|(_, n)| *n > 0)
        .map(|(c, n)| format!("{n} {}", c.word()))
        .collect();
    let trend_total = trend_findings.len();
    Ok((
        Section {
            heading: "Tables 2–4 — Example 1, acceleration".into(),
            paragraphs: vec![
                "Initial speeds 5, 10 and 15 m/s; accelerations 2, 4 and 6 m/s²; Good, Average and Poor roads (ISO A, B, C). The truck enters the bridge in its random steady state (a vehicle that has driven over the rough approach). Each cell is a Monte Carlo mean with its 95 % confidence interval, for the three input models; the paper's single-realization values sit beside ours, with the class of each comparison. The two time-domain models are also run from an equilibrium start at the entry, the choice the paper leaves open that decides its speed trends. The measured non-stationary − stationary differences are in a table of their own, after the trends.".into(),
                "The spatial model is exact; the non-stationary model has the same front-wheel law (model notes §6) and differs only through the rear wheel's Padé delay. The stationary model freezes the input filter at v0: for an accelerating vehicle it sees the road as if the vehicle kept its initial speed.".into(),
                format!(
                    "<b>Single realizations scatter widely:</b> on the Poor road the median half-width of our p05–p95 is ±{median_half:.3} in the impact factor, so a single realization, like each of the paper's values, locates the mean only to about that."
                ),
                format!(
                    "<b>Trends, compared by value</b> (the trends table of this section): of {trend_total} trends, {}. The paper's slopes come from one realization per cell, so each is compared with our slope allowing for the spread a slope through single realizations has. <b>Stationary against non-stationary:</b> {contrast}.",
                    trend_counts.join(", ")
                ),
                lift.sentence(),
            ],
            figures: Vec::new(),
            tables,
        },
        table3,
    ))
}

/// "raises I by b [lo, hi]" / "lowers I by …" / "changes I by b [lo, hi], not resolved from 0".
fn effect(slope: &verdict::Slope, unit: &str) -> String {
    let (lo, hi) = slope.interval();
    let size =
        format!("{:.3} [{:.3}, {:.3}] {unit}", slope.value.abs(), lo.abs().min(hi.abs()), lo.abs().max(hi.abs()));
    match slope.significant_sign() {
        Some(s) if s > 0.0 => format!("raises I by {size}"),
        Some(_) => format!("lowers I by {size}"),
        None => format!("changes I by {:+.3} [{lo:+.3}, {hi:+.3}] {unit}, not resolved from 0", slope.value),
    }
}

/// The conclusions drawn from Tables 2–4: acceleration, speed (from both entry states),
/// road class, and the design codes' allowances against the computed p95.
fn conclude_tables_2_4(study: &mut Study, all: &[TableCell], codes: &Option<vbi::design_codes::CodeImpactFactors>) {
    use super::conclusions::Topic;
    let slope_over = |cells: &[&TableCell], x: &dyn Fn(&TableCell) -> f64| {
        let xs: Vec<f64> = cells.iter().map(|c| x(c)).collect();
        verdict::slope_of(&xs, &cells.iter().map(|c| &c.ours[1]).collect::<Vec<_>>())
    };
    let table_cells = |class: usize| all.iter().filter(|c| c.class == class).collect::<Vec<_>>();
    let (good, poor) = (table_cells(0), table_cells(2));
    let paper_a = verdict::paper_slope(
        &poor.iter().map(|c| c.a).collect::<Vec<_>>(),
        &poor.iter().map(|c| c.paper[1]).collect::<Vec<_>>(),
    );
    study.conclude(
        Topic::Acceleration,
        format!(
            "<b>Acceleration:</b> each m/s² of acceleration {} on the Poor road and {} on the Good road (Tables 4 and 2, non-stationary inputs, pooled over v0; the paper's slope on the Poor road is {paper_a:+.3}).",
            effect(&slope_over(&poor, &|c| c.a), "per m/s²"),
            effect(&slope_over(&good, &|c| c.a), "per m/s²")
        ),
    );
    if let Some(t) = study.speed_trends.iter().find(|t| t.table == "Table 4") {
        let same_sign = t.steady.ours.significant_sign() == t.equilibrium.ours.significant_sign();
        let (ratio, lo, hi) = t.steady.ratio();
        study.conclude(
            Topic::Speed,
            format!(
                "<b>Speed:</b> on the Poor road each m/s of entry speed {} when the truck enters in its steady state, and {} when it starts in equilibrium at the entry (Table 4, non-stationary inputs, pooled over a){}; the steady-state slope is {ratio:.2} [{lo:.2}, {hi:.2}] times the paper's {:+.4}, the interval allowing for the spread of its single realizations.",
                effect(&t.steady.ours, "per m/s"),
                effect(&t.equilibrium.ours, "per m/s"),
                if same_sign { "" } else { ": the entry state decides the sign of the speed trend" },
                t.steady.paper
            ),
        );
    }
    let class_slope = slope_over(&all.iter().collect::<Vec<_>>(), &|c| c.class as f64);
    study.conclude(
        Topic::RoadClass,
        format!(
            "<b>Road class:</b> each class rougher (Good → Average → Poor) {} (Tables 2–4, non-stationary inputs, pooled over v0 and a).",
            effect(&class_slope, "per class")
        ),
    );
    if let Some(codes) = codes {
        let worst = |class: usize| {
            all.iter()
                .filter(|c| c.class == class)
                .map(|c| (c.ours[1].p95, c.v0, c.a))
                .fold((f64::NEG_INFINITY, 0.0, 0.0), |w, x| if x.0 > w.0 { x } else { w })
        };
        let (p_poor, v_poor, a_poor) = worst(2);
        let (p_good, ..) = worst(0);
        let allowances = [
            ("AASHTO LRFD's IM", codes.aashto_lrfd),
            ("JTG D60-2015's μ", codes.jtg_d60_2015),
            ("CSA S6's DLA", codes.chbdc),
        ];
        let exceeded: Vec<&str> = allowances.iter().filter(|(_, v)| p_poor > *v).map(|(n, _)| *n).collect();
        study.conclude(
            Topic::DesignCodes,
            format!(
                "<b>Design codes:</b> the p95 of I over the samples reaches {p_poor:.2} on the Poor road (v0 = {v_poor} m/s, a = {a_poor} m/s²) and {p_good:.2} on the Good road (Tables 2–4, non-stationary inputs), against {}; on the Poor road it exceeds {} (the codes define their allowances differently: docs/design-codes.md).",
                allowances.iter().map(|(n, v)| format!("{n} = {v:.2}")).collect::<Vec<_>>().join(", "),
                if exceeded.is_empty() { "none of them".to_string() } else { exceeded.join(", ") }
            ),
        );
    }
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
                        // The same entry as the ISO cells of Table 3 beside them.
                        ("vehicle.entry_state", s("stationary")),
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
        "Roughness scaling: the variance of the class the paper names",
        if (0.9..=1.1).contains(&variance_ratio) { Class::Reproduced } else { Class::PaperError },
        format!("{variance_ratio:.3}× the ISO 8608 variance under the paper's Eqs. 15 and 20"),
        "the ISO 8608 class".into(),
        "within 10 % of the ISO variance; model notes §6: the paper's n0 = 1/(2π) and b = n0·√Gd give 0.128× the ISO variance",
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
            "Our default is ISO; <code>road.convention = \"paper\"</code> reproduces the paper's scaling.".into(),
        ],
        figures: Vec::new(),
        tables: vec![t],
    })
}

//! Example 1: Fig. 5 (bearing stiffness) and Figs. 6–7 (stationary against non-stationary).

use super::*;

/// Fig. 5: Example 1 at constant speed for the two bearing stiffnesses.
pub(super) fn fig5_section(out: &mut OutputDir, study: &mut Study) -> Result<Section, CliError> {
    let mut chart = Chart::new(
        "Fig. 5: Example 1, constant speed, smooth road",
        "front-axle position (m)",
        "mid-span deflection, down (mm)",
    );
    let mut rows = Vec::new();
    let mut k = 0;
    let (mut omega, mut r_dm) = (Vec::new(), Vec::new());
    for speed in [10.0, 20.0] {
        for (bearing, label) in [(1e9, "k = 1e9 N/m"), (1e8, "k = 1e8 N/m")] {
            let (loaded, report) = study.deterministic(
                "example1_smooth",
                ov(&[
                    ("motion.initial_speed", f(speed)),
                    ("motion.acceleration", f(0.0)),
                    ("bridge.bearing_stiffness", f(bearing)),
                ]),
            )?;
            let h = &report.history;
            chart.series.push(Series {
                label: format!("{label}, {speed} m/s"),
                x: h.front_position.clone(),
                y: mm(&h.deflection[0]),
                style: if speed < 15.0 { LineStyle::Solid } else { LineStyle::Dashed },
                color: Some(k % 2),
            });
            k += 1;
            let p = &report.probes[0];
            omega.push((bearing, loaded.simulation.model().bridge.angular_frequencies()[0]));
            r_dm.push(p.max_dynamic_deflection * 1e3);
            rows.push(vec![
                format!("{bearing:.0e}"),
                format!("{speed}"),
                format!("{:.3}", loaded.simulation.model().bridge.angular_frequencies()[0]),
                format!("{:.3}", p.reference.max_deflection * 1e3),
                format!("{:.3}", p.max_dynamic_deflection * 1e3),
                format!("{:.4}", p.impact_factor),
            ]);
        }
    }
    let pick = |b: f64| omega.iter().find(|(k, _)| *k == b).map(|(_, w)| *w).unwrap_or(f64::NAN);
    let (w_stiff, w_soft) = (pick(1e9), pick(1e8));
    let (lo, hi) = r_dm.iter().fold((f64::INFINITY, 0.0f64), |(l, h), &v| (l.min(v), h.max(v)));
    // Criterion: the mid-ranges agree within 25 %.
    let ratio = (lo + hi) / (PAPER_DEFLECTION.0 + PAPER_DEFLECTION.1);
    // Outside, the paper's printed deflections are about 10× below W·L³/48EI of its own
    // bridge and truck (model notes §7): the paper errs there, not the model.
    let deflection_verdict = if (0.8..=1.25).contains(&ratio) { Class::Reproduced } else { Class::PaperError };
    study.find(
        "Example 1, maximum mid-span deflection on the smooth road (mm)",
        deflection_verdict,
        format!("{lo:.2}–{hi:.2}, {:.1}–{:.1}× the paper's", lo / PAPER_DEFLECTION.1, hi / PAPER_DEFLECTION.0),
        format!("{:.2}–{:.2}", PAPER_DEFLECTION.0, PAPER_DEFLECTION.1),
        "mid-ranges within 25 %; model notes §7: W·L³/(48·EI) = 15.4 mm for the paper's own bridge and truck, about 10× its printed values",
    );
    let fig = figure(
        out,
        "fig5",
        "Fig. 5: Example 1 mid-span deflection at constant speed, two bearing stiffnesses",
        &chart,
    )?;
    let t = table(
        out,
        Table {
            id: "fig5_table".into(),
            caption: "Example 1, smooth road, constant speed: R_sm, R_dm and I".into(),
            header: vec![
                "bearing k (N/m)".into(),
                "speed (m/s)".into(),
                "ω1 (rad/s)".into(),
                "R_sm (mm)".into(),
                "R_dm (mm)".into(),
                "I".into(),
            ],
            rows,
        },
    )?;
    Ok(Section {
        heading: "Fig. 5 — Example 1, elastomeric bearings".into(),
        paragraphs: vec![format!(
            "Smooth road, the 5-DOF truck at constant speed. The soft bearings (1e8 N/m) lower ω1 from {w_stiff:.2} to {w_soft:.2} rad/s. The paper compares with Chen et al. (2002) but gives no bearing stiffness; 1e9 N/m is the model notes' default and 1e8 N/m the soft case. <b>Deflections:</b> our maximum dynamic deflections are {lo:.2}–{hi:.2} mm, {:.1}–{:.1}× the paper's printed 1.53–1.73 mm for Example 1; its static W·L³/48EI for its own bridge and truck is about 15.4 mm (model notes §7), so we compare impact factors. The paper's printed deflections against ours (criterion: mid-ranges within 25 %): <b>{}</b>.",
            lo / PAPER_DEFLECTION.1,
            hi / PAPER_DEFLECTION.0,
            deflection_verdict.word()
        )],
        figures: vec![fig],
        tables: vec![t],
    })
}

/// Figs. 6 and 7: stationary against non-stationary, Example 1 accelerating.
pub(super) fn fig67_section(out: &mut OutputDir, study: &mut Study) -> Result<(Section, ()), CliError> {
    let mut figures = Vec::new();
    let mut rows = Vec::new();
    // Largest |Monte Carlo − exact| of the mean and of the std (mm), and the largest exact std.
    let (mut dev_mean, mut dev_std, mut peak_std) = (0.0f64, 0.0f64, 0.0f64);
    let mut values: Vec<Class> = Vec::new();
    // The paper's maximum mid-span deflection with non-stationary inputs, mm (its text on
    // Figs. 6(a) and 7; none is given for Fig. 6(b)).
    for (id, caption, a, class, paper, paper_deflection) in [
        ("fig6a", "Fig. 6(a): Example 1, 10 m/s at 4 m/s², Average road", 4.0, "average", [0.127, 0.212], Some(1.53)),
        ("fig6b", "Fig. 6(b): Example 1, 10 m/s at 4 m/s², Poor road", 4.0, "poor", [0.213, 0.323], None),
        (
            "fig7",
            "Fig. 7: Example 1, 10 m/s at 6 m/s², Average road (paper values from Table 3)",
            6.0,
            "average",
            [0.195, 0.246],
            Some(1.73),
        ),
    ] {
        let mut cells = Vec::new();
        for input in ["stationary", "nonstationary"] {
            cells.push(study.cell_with_history(
                "example1",
                ov(&[
                    ("motion.initial_speed", f(10.0)),
                    ("motion.acceleration", f(a)),
                    ("road.class", s(class)),
                    ("road.input", s(input)),
                ]),
            )?);
        }
        let mut chart = deflection_chart(caption, &[("stationary", &cells[0]), ("non-stationary", &cells[1])], 0);
        // The exact covariance envelope beside the Monte Carlo one (mean ± std).
        for (k, (label, cell)) in [("stationary", &cells[0]), ("non-stationary", &cells[1])].iter().enumerate() {
            let cov = covariance_of(cell)?;
            let (m, sd) = (mm(&cov.mean_deflection[0]), mm(&cov.std_deflection[0]));
            // The covariance is that of the linear model: compare it with the linear samples.
            let linear = cell.linear_result();
            let (mc_m, mc_sd) = (mm(&linear.envelope_mean[0]), mm(&linear.envelope_std[0]));
            for (j, &x) in cell.mc.front_position.iter().enumerate() {
                let exact_m = interpolate(&cov.front_position, &m, x);
                let exact_sd = interpolate(&cov.front_position, &sd, x);
                if let (Some(em), Some(es)) = (exact_m, exact_sd) {
                    dev_mean = dev_mean.max((mc_m[j] - em).abs());
                    dev_std = dev_std.max((mc_sd[j] - es).abs());
                    peak_std = peak_std.max(es);
                }
            }
            if k == 0 {
                // Drawn for the non-stationary model only; both are measured above.
                continue;
            }
            for (sign, which) in [(1.0, "+"), (-1.0, "−")] {
                chart.series.push(Series {
                    label: if sign > 0.0 { format!("{label}: exact mean ± std") } else { String::new() },
                    x: cov.front_position.clone(),
                    y: m.iter().zip(&sd).map(|(a, b)| a + sign * b).collect(),
                    style: LineStyle::Dotted,
                    color: Some(k),
                });
                let _ = which;
            }
        }
        figures.push(figure(out, id, caption, &chart)?);
        let (st, non) = (&cells[0].mc.probes[0].impact_factor, &cells[1].mc.probes[0].impact_factor);
        let _ = (st, non);
        let mut classes = Vec::new();
        for (m, (label, p)) in [("stationary", paper[0]), ("non-stationary", paper[1])].into_iter().enumerate() {
            let (v, ours, rule) = super::classify_cell_value(&cells[m], 0, p);
            values.push(v);
            classes.push(v);
            study.find(
                &format!("{}, {label} inputs: I at mid-span", super::words::figure_label(id)),
                v,
                ours,
                format!("{p:.3}"),
                &rule,
            );
        }
        // One row per input model: the paper gives the non-stationary R_dm for Figs. 6(a) and 7.
        for (m, (label, p)) in [("stationary", paper[0]), ("non-stationary", paper[1])].into_iter().enumerate() {
            let cell = &cells[m];
            let st = &cell.mc.probes[0].impact_factor;
            let r = &cell.mc.probes[0].max_dynamic_deflection;
            let paper_r = if m == 1 { paper_deflection } else { None };
            rows.push(vec![
                super::words::figure_label(id),
                format!("{a}"),
                words::road_class(class),
                label.to_string(),
                cell.ci(0),
                format!("{p:.3}"),
                format!("{} ({:.3}–{:.3})", classes[m].word(), st.p05, st.p95),
                cell.first.as_ref().map(|r| format!("{:.3}", r.probes[0].impact_factor)).unwrap_or_default(),
                format!("{:.2} ± {:.2}", r.mean * 1e3, 1.96 * r.sem * 1e3),
                paper_r.map(|d| format!("{d:.2}")).unwrap_or_else(|| "not given".into()),
            ]);
        }
    }
    let std_error = 1.0 / (2.0 * study.samples as f64).sqrt();
    let t = table(
        out,
        Table {
            id: "fig67_table".into(),
            caption: "Figs. 6–7: impact factor at mid-span, Monte Carlo mean ± 95 % half-width, the paper's single-realization value and the comparison's class (reproduced when it lies inside the p05–p95 of our single samples, shown in brackets), and the sample drawn in the figure; the maximum mid-span deflection R_dm beside the paper's (which gives it for the non-stationary inputs of Figs. 6(a) and 7; its deflections are about 10× smaller than its stated bridge and truck imply, model notes §7)"
                .into(),
            header: vec![
                "figure".into(),
                "a (m/s²)".into(),
                "road".into(),
                "input".into(),
                "I".into(),
                "paper I".into(),
                "class (our p05–p95)".into(),
                "I, sample 0".into(),
                "R_dm (mm)".into(),
                "paper R_dm (mm)".into(),
            ],
            rows,
        },
    )?;
    Ok((
        Section {
            heading: "Figs. 6 and 7 — stationary against non-stationary inputs".into(),
            paragraphs: vec![
                "The paper's Fig. 6 reports I = 0.127 (stationary) and 0.212 (non-stationary) on the Average road and 0.213 and 0.323 on the Poor road, from one realization each. The solid lines are one sample of each model. The Monte Carlo mean ± one standard deviation over the samples, pointwise in time, is drawn as dashed edges for the stationary model and as a shaded band around its dashed mean for the non-stationary one, so that neither hides the other; the dotted lines are the non-stationary mean ± std computed exactly, without sampling, by propagating the covariance of the coupled system and its input filters (docs/covariance.md; linear contact). The black dotted line is the static deflection under the axle loads at the same positions, the crawl response whose peak is R_sm.".into(),
                format!(
                    "<b>Monte Carlo (linear contact) against exact, measured:</b> over the six curves the largest deviation of the Monte Carlo mean from the exact mean is {dev_mean:.3} mm and of the Monte Carlo std from the exact std {dev_std:.3} mm, that is {:.1} % and {:.1} % of the largest exact std ({peak_std:.2} mm). A std estimated from {} samples has a relative standard error of about 1/√(2n) = {:.1} %.",
                    100.0 * dev_mean / peak_std,
                    100.0 * dev_std / peak_std,
                    study.samples,
                    100.0 * std_error
                ),
                format!(
                    "<b>The paper's values:</b> {} of {} lie inside the p05–p95 of our single samples (table below).",
                    values.iter().filter(|v| **v == Class::Reproduced).count(),
                    values.len()
                ),
            ],
            figures,
            tables: vec![t],
        },
        (),
    ))
}

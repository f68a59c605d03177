//! Example 2: Figs. 9 and 10.

use super::*;

/// Figs. 9 and 10: Example 2.
pub(super) fn example2_section(out: &mut OutputDir, study: &mut Study) -> Result<Section, CliError> {
    let mut cells = Vec::new();
    for input in ["stationary", "nonstationary"] {
        cells.push(study.cell_with_history("example2", ov(&[("road.input", s(input))]))?);
    }
    let fig9a = figure(
        out,
        "fig9a",
        "Fig. 9(a): Example 2, deflection at mid first span (x = 10 m), 10 m/s at 4 m/s², Poor road",
        &deflection_chart(
            "Fig. 9(a): Example 2, mid first span (x = 10 m)",
            &[("stationary", &cells[0]), ("non-stationary", &cells[1])],
            0,
        ),
    )?;
    let fig9b = figure(
        out,
        "fig9b",
        "Fig. 9(b): Example 2, deflection at mid central span (x = 30 m)",
        &deflection_chart(
            "Fig. 9(b): Example 2, mid central span (x = 30 m)",
            &[("stationary", &cells[0]), ("non-stationary", &cells[1])],
            1,
        ),
    )?;
    let speeds = [2.5, 5.0, 7.5, 10.0, 12.5, 15.0, 17.5, 20.0];
    let mut chart = Chart::new(
        "Fig. 10: Example 2, central span, a = 4 m/s², Poor",
        "initial speed (m/s)",
        "impact factor I at x = 30 m",
    );
    let mut rows = Vec::new();
    let mut series = Vec::new();
    for (k, input) in ["stationary", "nonstationary", "spatial"].iter().enumerate() {
        let mut means = Vec::new();
        let mut lo = Vec::new();
        let mut hi = Vec::new();
        let mut linear = Vec::new();
        let jobs = speeds.iter().map(|v| ov(&[("road.input", s(input)), ("motion.initial_speed", f(*v))])).collect();
        let column = study.cells("example2", jobs)?;
        for ((i, v), c) in speeds.iter().enumerate().zip(column) {
            linear.push(linear_point(*v, &c, 1));
            let st = c.mc.probes[1].impact_factor;
            means.push(st.mean);
            lo.push(st.mean - 1.96 * st.sem);
            hi.push(st.mean + 1.96 * st.sem);
            if k == 0 {
                rows.push(vec![format!("{v}"), c.ci(1)]);
            } else {
                rows[i].push(c.ci(1));
            }
        }
        let name = if *input == "nonstationary" { "non-stationary" } else { input };
        // Unlabelled: the band shows as the swatch behind its mean's key.
        chart.bands.push(Band { label: String::new(), x: speeds.to_vec(), lower: lo, upper: hi, color: Some(k) });
        series.push(Series {
            label: format!("{name}: mean, 95 % interval shaded"),
            x: speeds.to_vec(),
            y: means,
            style: LineStyle::Solid,
            color: Some(k),
        });
        series.extend(invalid_linear_points(name, &linear, k));
    }
    chart.series = series;
    let fig10 = figure(out, "fig10", "Fig. 10: Example 2, impact factor of the central span against speed", &chart)?;
    let t = table(
        out,
        Table {
            id: "fig10_table".into(),
            caption: "Fig. 10 data: impact factor at mid central span, mean ± 95 % half-width".into(),
            header: vec!["v0 (m/s)".into(), "stationary".into(), "non-stationary".into(), "spatial".into()],
            rows,
        },
    )?;
    let omega = cells[0].loaded.simulation.model().bridge.angular_frequencies();
    let worst = omega.iter().zip(PAPER_EXAMPLE2_OMEGA).map(|(w, p)| ((w - p) / p).abs()).fold(0.0, f64::max);
    let shown = omega.iter().map(|w| format!("{w:.2}")).collect::<Vec<_>>().join(", ");
    // The paper prints one decimal: within 0.5 % is agreement to its precision.
    let v = if worst <= 0.005 { Class::Reproduced } else { Class::Unexplained };
    study.find(
        "Example 2, ω1–ω4 (rad/s)",
        v,
        format!("{shown} (largest difference {:.2} %)", 100.0 * worst),
        "38.9, 47.6, 75.3, 152.1".into(),
        "within 0.5 % (the paper prints one decimal)",
    );
    // The paper's single-realization maximum deflections of the first span (x = 10 m).
    let mut said = Vec::new();
    for (cell, label, paper) in [(&cells[0], "stationary", 0.96), (&cells[1], "non-stationary", 1.25)] {
        let st = &cell.mc.probes[0].max_dynamic_deflection;
        let (lo, hi) = (st.p05 * 1e3, st.p95 * 1e3);
        // Inside our spread is reproduced; outside, the paper's deflections are ~10× below
        // what its own parameters imply (model notes §7, shown for Example 1 in Fig. 5).
        // Several times ours is the scale error of Example 1's deflections (model notes §7).
        let times = st.mean * 1e3 / paper;
        let v = if lo <= paper && paper <= hi {
            Class::Reproduced
        } else if times > 3.0 {
            Class::PaperError
        } else {
            Class::Unexplained
        };
        study.find(
            &format!("Fig. 9(a), {label}: maximum deflection at x = 10 m (mm)"),
            v,
            format!("p05–p95 {lo:.2}–{hi:.2}, mean {times:.1}× the paper's"),
            format!("{paper:.2}"),
            if v == Class::PaperError {
                "value: inside our p05–p95; a mean more than 3× the paper's is the scale of model notes §7 (its printed deflections are about 10× below what its stated bridge and vehicle imply)"
            } else {
                super::verdict::VALUE_RULE
            },
        );
        said.push(format!(
            "{label}: the paper's {paper:.2} mm against our p05–p95 {lo:.2}–{hi:.2} mm, <b>{}</b>",
            v.word()
        ));
    }
    let deflection_text = format!(
        "The paper reports maximum deflections at mid first span of 0.96 mm (stationary) and 1.25 mm (non-stationary) from one realization each; {}.",
        said.join("; ")
    );
    Ok(Section {
        heading: "Figs. 9 and 10 — Example 2, three-span stepped beam".into(),
        paragraphs: vec![
            format!(
                "Three 20 m spans, EI = 1.96e9 N·m² (side) and 3.92e9 (centre), ρA = 1000 kg/m, 4 modes: ω = [{shown}] rad/s against the paper's 38.9, 47.6, 75.3, 152.1: largest difference {:.2} % (criterion 0.5 %, the paper's precision): <b>{}</b>. ",
                100.0 * worst,
                v.word()
            ),
            deflection_text,
        ],
        figures: vec![fig9a, fig9b, fig10],
        tables: vec![t],
    })
}

//! Writes a sample report from synthetic vbi-like CSV files, to look at the figures and the page.
//!
//! `cargo run -p vbi-plot --example sample_report -- [OUT_DIR]` (default `out/report`). The data are
//! made up (a static influence line with a decaying oscillation on top), not a simulation.

use std::fmt::Write as _;
use std::path::PathBuf;

use vbi_plot::{Chart, Figure, LineStyle, Report, Section, Series, Table, csvplot, write_chart_files, write_report};

/// Midspan-type deflection (m, down) at `x` of a simply supported span `l` under a load `p` at `s`.
fn static_deflection(x: f64, s: f64, l: f64, p: f64, ei: f64) -> f64 {
    if !(0.0..=l).contains(&s) {
        return 0.0;
    }
    let (a, b) = if s >= x { (x, l - s) } else { (l - x, s) };
    p * b * a * (l * l - b * b - a * a) / (6.0 * ei * l)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = PathBuf::from(std::env::args().nth(1).unwrap_or_else(|| "out/report".into()));
    std::fs::create_dir_all(&out)?;
    let (l, ei, p, v, d) = (30.0, 9.6e9, 3.0e5, 20.0, 4.0);
    let probes = [15.0, 7.5];

    // history.csv
    let mut history = String::from(
        "time,front_axle_position,speed,deflection_1,deflection_2,moment_1,moment_2,contact_force_1,contact_force_2,elevation_1,elevation_2,body_bounce\n",
    );
    let steps = ((l + d) / v / 0.005) as usize;
    for n in 0..=steps {
        let t = n as f64 * 0.005;
        let s = v * t;
        let mut row = format!("{t:.6},{s:.6},{v:.6}");
        for &x in &probes {
            let w = 0.5 * (static_deflection(x, s, l, p, ei) + static_deflection(x, s - d, l, p, ei));
            let dynamic = 0.0012 * (38.98 * t).sin() * (1.0 - (-t).exp());
            write!(row, ",{:.9e}", w + dynamic * (std::f64::consts::PI * x / l).sin())?;
        }
        for _ in &probes {
            row.push_str(",0");
        }
        for j in 0..2 {
            let f = 1.5e5 + 1.2e4 * (11.0 * t + j as f64).sin();
            write!(row, ",{f:.9e}")?;
        }
        row.push_str(",0,0,0\n");
        history.push_str(&row);
    }
    std::fs::write(out.join("history.csv"), history)?;

    // envelope.csv
    let mut envelope = String::from("time,mean_1,std_1,mean_2,std_2,front_axle_position\n");
    for n in 0..=steps {
        let t = n as f64 * 0.005;
        let s = v * t;
        write!(envelope, "{t:.6}")?;
        for &x in &probes {
            let m = 0.5 * (static_deflection(x, s, l, p, ei) + static_deflection(x, s - d, l, p, ei));
            write!(envelope, ",{:.9e},{:.9e}", m, 0.08 * m + 2e-4 * (1.0 - (-2.0 * t).exp()))?;
        }
        writeln!(envelope, ",{s:.6}")?;
    }
    std::fs::write(out.join("envelope.csv"), envelope)?;

    // sweep.csv: speed × road class
    let mut sweep = String::from("motion.speed,road.class,samples,impact_factor_mean_1,impact_factor_sem_1\n");
    let mut table = Table::new(
        "sweep_table",
        "Impact factor at midspan: Monte Carlo mean ± standard error (200 samples per cell).",
        vec!["Speed (m/s)".into(), "Road class".into(), "Samples".into(), "Impact factor (–)".into(), "SEM (–)".into()],
    );
    for (c, class) in ["A", "B", "C"].iter().enumerate() {
        for k in 0..7 {
            let speed = 10.0 + 5.0 * k as f64;
            let mean = 0.04 + 0.0015 * speed * (1.0 + c as f64) + 0.01 * (speed * 0.7).sin();
            let sem = 0.004 * (1.0 + c as f64);
            writeln!(sweep, "{speed},{class},200,{mean:.6e},{sem:.6e}")?;
            table.rows.push(vec![
                format!("{speed}"),
                class.to_string(),
                "200".into(),
                format!("{mean:.4}"),
                format!("{sem:.4}"),
            ]);
        }
    }
    std::fs::write(out.join("sweep.csv"), sweep)?;

    let written = csvplot::write_plots(&out)?;
    println!("wrote {} plot files", written.len());

    let charts = csvplot::plot_directory(&out)?;
    let mut figures = Vec::new();
    for (name, chart) in &charts {
        let caption = match name.as_str() {
            "deflection_history" => "Deflection at the two probes against the position of the front axle.",
            "contact_forces" => "Contact force of each wheel; the static share is 150 kN.",
            "deflection_envelope" => "Mean deflection over the samples, shaded ± 1 standard deviation.",
            _ => "Impact factor against speed; shaded: mean ± 1.96 standard errors.",
        };
        figures.push(Figure::from_chart(name.as_str(), caption, chart)?);
    }

    // A style sampler: every line style, a gap from NaN values, an empty chart.
    let xs: Vec<f64> = (0..200).map(|i| i as f64 * 0.05).collect();
    let mut styles = Chart::new("Line styles and a gap of non-finite values", "Time (s)", "Acceleration (m/s²)");
    for (i, style) in
        [LineStyle::Solid, LineStyle::Dashed, LineStyle::Dotted, LineStyle::Markers].into_iter().enumerate()
    {
        let y: Vec<f64> = xs
            .iter()
            .map(|&x| {
                if (4.0..5.0).contains(&x) && i == 0 { f64::NAN } else { (x + i as f64).sin() * (1.0 + 0.3 * i as f64) }
            })
            .collect();
        let (x, y) = if style == LineStyle::Markers {
            (xs.iter().step_by(8).copied().collect(), y.iter().step_by(8).copied().collect())
        } else {
            (xs.clone(), y)
        };
        styles.series.push(Series::new(format!("{style:?}"), x, y).with_style(style));
    }
    write_chart_files(&out, "styles", &styles)?;
    let empty = Chart::new("A chart without data", "Time (s)", "Force (kN)").with_series(Series::new(
        "nothing",
        vec![f64::NAN],
        vec![1.0],
    ));
    write_chart_files(&out, "empty", &empty)?;

    let mut results = Section::new("Deflection and contact forces")
        .with_paragraph("Synthetic data for a look at the figures: a 30 m span, a two-axle load of 2 × 150 kN at <em>v</em> = 20 m/s, probes at midspan and quarter span.");
    let mut sweep_section = Section::new("Speed sweep").with_paragraph("The impact factor <em>I</em> = <em>R</em><sub>dm</sub>/<em>R</em><sub>sm</sub> − 1 against speed, one curve per road class.");
    for f in figures {
        if f.id.starts_with("sweep") {
            sweep_section.figures.push(f);
        } else {
            results.figures.push(f);
        }
    }
    sweep_section.tables.push(table);
    let checks = Section::new("Style sampler")
        .with_paragraph("Every line style, a gap where the values are NaN, and an empty chart.")
        .with_figure(Figure::from_chart(
            "styles",
            "Line styles; the solid line has NaN values between 4 s and 5 s.",
            &styles,
        )?)
        .with_figure(Figure::from_chart("empty", "A chart whose only series has no finite point.", &empty)?)
        .with_table(
            Table::new(
                "frequencies",
                "Natural frequencies of the paper's Example 2 (our FE check vs the paper).",
                vec!["Mode".into(), "ω, FE (rad/s)".into(), "ω, paper (rad/s)".into()],
            )
            .with_row(vec!["1".into(), "38.98".into(), "38.9".into()])
            .with_row(vec!["2".into(), "47.63".into(), "47.6".into()])
            .with_row(vec!["3".into(), "75.24".into(), "75.3".into()])
            .with_row(vec!["4".into(), "152.10".into(), "NaN".into()]),
        );
    let report = Report {
        title: "vbi sample report".into(),
        subtitle: "Synthetic data · figures from vbi-plot".into(),
        sections: vec![results, sweep_section, checks],
    };
    let files = write_report(&report, &out)?;
    println!("wrote {}", files.last().map(|p| p.display().to_string()).unwrap_or_default());
    Ok(())
}

//! The standard figures from a vbi output directory: found by header names, in the right units,
//! missing files skipped, malformed files reported with file and line.

use std::path::Path;

use vbi_plot::csvplot::{plot_directory, write_plots};
use vbi_plot::{Chart, LineStyle, PlotError};

const HISTORY: &str = "\
time,front_axle_position,speed,deflection_1,deflection_2,moment_1,moment_2,contact_force_1,contact_force_2,elevation_1,elevation_2,seat
0.000000,0.000000,20.000000,0,0,0,0,1.500000000e5,1.400000000e5,0,0,0
0.005000,0.100000,20.000000,1.000000000e-4,5.000000000e-5,1.0e3,5.0e2,1.510000000e5,1.390000000e5,1.0e-3,0,1.0e-4
0.010000,0.200000,20.000000,2.000000000e-4,1.000000000e-4,2.0e3,1.0e3,1.520000000e5,1.380000000e5,2.0e-3,0,2.0e-4
";

const ENVELOPE: &str = "\
time,mean_1,std_1,mean_2,std_2,front_axle_position
0.000000,0,0,0,0,0.000000
0.005000,1.0e-3,2.0e-4,5.0e-4,1.0e-4,0.100000
0.010000,2.0e-3,4.0e-4,1.0e-3,2.0e-4,0.200000
";

// Rows deliberately out of speed order within each class.
const SWEEP: &str = "\
motion.speed,road.class,samples,impact_factor_mean_1,impact_factor_sem_1,impact_factor_std_1
20,A,100,0.08,0.005,0.05
10,A,100,0.05,0.004,0.04
10,B,100,0.07,0.006,0.06
20,B,100,0.11,0.007,0.07
";

fn write(dir: &Path, name: &str, text: &str) {
    std::fs::write(dir.join(name), text).expect("write");
}

fn names(charts: &[(String, Chart)]) -> Vec<&str> {
    charts.iter().map(|(n, _)| n.as_str()).collect()
}

fn close(a: &[f64], b: &[f64]) -> bool {
    // Unit conversions only (×1e3, ×1e-3): equal to rounding, 1e-12 relative.
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).abs() <= 1e-12 * y.abs().max(1.0))
}

#[test]
fn builds_the_standard_charts_in_display_units() {
    let dir = tempfile::tempdir().expect("tempdir");
    write(dir.path(), "history.csv", HISTORY);
    write(dir.path(), "envelope.csv", ENVELOPE);
    write(dir.path(), "sweep.csv", SWEEP);
    let charts = plot_directory(dir.path()).expect("plots");
    assert_eq!(
        names(&charts),
        ["deflection_history", "vehicle_position", "contact_forces", "deflection_envelope", "sweep_impact_factor_1"]
    );

    // Deflection: mm against time, one series per probe; the position in a panel of its own.
    let deflection = &charts[0].1;
    assert_eq!(deflection.x_label, "Time (s)");
    assert!(deflection.y_label.contains("mm"));
    assert_eq!(deflection.series.len(), 2);
    assert_eq!(deflection.series[0].label, "probe 1", "no summary.json: probes by number");
    assert!(close(&deflection.series[0].x, &[0.0, 0.005, 0.01]));
    assert!(close(&deflection.series[0].y, &[0.0, 0.1, 0.2]), "{:?}", deflection.series[0].y);
    assert!(close(&deflection.series[1].y, &[0.0, 0.05, 0.1]));

    let position = &charts[1].1;
    assert!(close(&position.series[0].y, &[0.0, 0.1, 0.2]));

    // Contact forces: kN against time.
    let forces = &charts[2].1;
    assert_eq!(forces.x_label, "Time (s)");
    assert!(forces.y_label.contains("kN"));
    assert!(close(&forces.series[0].x, &[0.0, 0.005, 0.01]));
    assert!(close(&forces.series[1].y, &[140.0, 139.0, 138.0]));

    // Envelope: mean (mm) with a ±1 std band per probe.
    let envelope = &charts[3].1;
    assert_eq!(envelope.series.len(), 2);
    assert_eq!(envelope.bands.len(), 2);
    assert!(close(&envelope.series[0].y, &[0.0, 1.0, 2.0]));
    assert!(close(&envelope.bands[0].lower, &[0.0, 0.8, 1.6]));
    assert!(close(&envelope.bands[0].upper, &[0.0, 1.2, 2.4]));

    // Sweep: one curve per road class, sorted by speed, band ±1.96 sem.
    let sweep = &charts[4].1;
    assert_eq!(sweep.x_label, "motion.speed (m/s)");
    assert_eq!(sweep.series.len(), 2);
    assert_eq!(sweep.series[0].label, "road.class = A");
    assert_eq!(sweep.series[1].label, "road.class = B");
    assert_eq!(sweep.series[0].style, LineStyle::LineMarkers);
    assert!(close(&sweep.series[0].x, &[10.0, 20.0]));
    assert!(close(&sweep.series[0].y, &[0.05, 0.08]));
    assert!(close(&sweep.bands[0].upper, &[0.05 + 1.96 * 0.004, 0.08 + 1.96 * 0.005]));
    assert!(close(&sweep.bands[1].lower, &[0.07 - 1.96 * 0.006, 0.11 - 1.96 * 0.007]));
    assert!(sweep.x_categories.is_empty());
}

#[test]
fn missing_files_are_skipped() {
    let dir = tempfile::tempdir().expect("tempdir");
    assert!(plot_directory(dir.path()).expect("empty dir").is_empty());
    write(dir.path(), "envelope.csv", ENVELOPE);
    assert_eq!(names(&plot_directory(dir.path()).expect("plots")), ["deflection_envelope"]);
}

#[test]
fn categorical_first_parameter_and_no_second() {
    let dir = tempfile::tempdir().expect("tempdir");
    write(dir.path(), "sweep.csv", "road.class,samples,impact_factor_mean_1\nA,10,0.05\nC,10,0.09\nB,10,0.07\n");
    let charts = plot_directory(dir.path()).expect("plots");
    let sweep = &charts[0].1;
    assert_eq!(sweep.x_categories, ["A", "C", "B"]);
    assert_eq!(sweep.series.len(), 1);
    assert!(sweep.bands.is_empty(), "no sem column, no band");
    assert!(close(&sweep.series[0].y, &[0.05, 0.09, 0.07]));
}

fn csv_error(result: Result<Vec<(String, Chart)>, PlotError>) -> (String, u64, String) {
    match result {
        Err(PlotError::Csv { file, line, message }) => {
            (file.file_name().unwrap().to_string_lossy().into_owned(), line, message)
        }
        other => panic!("expected a CSV error, got {other:?}"),
    }
}

#[test]
fn malformed_csv_names_the_file_and_line() {
    let dir = tempfile::tempdir().expect("tempdir");
    // Line 3 (the second data row) has a field too few.
    write(dir.path(), "history.csv", "time,front_axle_position,deflection_1\n0,0,0\n0.1,0.2\n");
    let (file, line, message) = csv_error(plot_directory(dir.path()));
    assert_eq!((file.as_str(), line), ("history.csv", 3), "{message}");

    // A word where a number belongs, on line 2.
    write(dir.path(), "history.csv", "time,front_axle_position,deflection_1\n0,0,oops\n");
    let err = plot_directory(dir.path()).unwrap_err();
    let text = err.to_string();
    assert!(text.contains("history.csv:2") && text.contains("oops"), "{text}");

    // Missing required column: reported on the header line.
    std::fs::remove_file(dir.path().join("history.csv")).unwrap();
    write(dir.path(), "sweep.csv", "motion.speed,impact_factor_mean_1\n10,0.1\n");
    let (file, line, message) = csv_error(plot_directory(dir.path()));
    assert_eq!((file.as_str(), line), ("sweep.csv", 1));
    assert!(message.contains("samples"), "{message}");
}

#[test]
fn write_plots_writes_svg_and_png_per_chart() {
    let dir = tempfile::tempdir().expect("tempdir");
    write(dir.path(), "history.csv", HISTORY);
    write(dir.path(), "sweep.csv", SWEEP);
    let written = write_plots(dir.path()).expect("write");
    let mut files: Vec<String> =
        written.iter().map(|p| p.file_name().unwrap().to_string_lossy().into_owned()).collect();
    files.sort();
    assert_eq!(
        files,
        [
            "contact_forces.png",
            "contact_forces.svg",
            "deflection_history.png",
            "deflection_history.svg",
            "sweep_impact_factor_1.png",
            "sweep_impact_factor_1.svg"
        ]
    );
    for path in &written {
        let bytes = std::fs::read(path).expect("read");
        if path.extension().is_some_and(|e| e == "png") {
            assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
        } else {
            roxmltree::Document::parse(std::str::from_utf8(&bytes).expect("utf8")).expect("svg is xml");
        }
    }
    let leftovers = std::fs::read_dir(dir.path())
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains(".tmp"))
        .count();
    assert_eq!(leftovers, 0, "temporary files left behind");
}

const SUMMARY: &str = r#"{"probes": [
  {"position": 12.5, "max_static_deflection": 0.0152, "impact_factor_stats": {"mean": 0.25, "p95": 0.5}},
  {"position": 30.0, "max_static_deflection": 0.0101}
]}"#;

/// Issue 15: the probes were labelled "probe 1…4"; with summary.json they are named by
/// their position, and R_sm is drawn beside the deflection.
#[test]
fn issue_15_probes_are_named_by_their_position() {
    let dir = tempfile::tempdir().expect("tempdir");
    write(dir.path(), "history.csv", HISTORY);
    write(dir.path(), "envelope.csv", ENVELOPE);
    write(dir.path(), "summary.json", SUMMARY);
    let charts = plot_directory(dir.path()).expect("plots");
    let deflection = &charts[0].1;
    let labels: Vec<&str> = deflection.series.iter().map(|s| s.label.as_str()).collect();
    assert_eq!(
        labels,
        ["x = 12.5 m", "x = 30 m", "R_sm (static maximum), x = 12.5 m", "R_sm (static maximum), x = 30 m"]
    );
    assert!(close(&deflection.series[2].y, &[15.2, 15.2]), "R_sm in mm");
    let envelope = &charts.iter().find(|(n, _)| n == "deflection_envelope").unwrap().1;
    assert_eq!(envelope.series[0].label, "x = 12.5 m: mean ± 1 std");
}

/// Issue 15: a vehicle that stops on the deck collapsed 2 s of vibration into a vertical
/// sliver, because deflection was plotted against position. It is plotted against time,
/// with the position in a second panel of the same figure.
#[test]
fn issue_15_a_vehicle_that_stops_keeps_its_vibration_on_a_time_axis() {
    let dir = tempfile::tempdir().expect("tempdir");
    let mut text = String::from("time,front_axle_position,deflection_1\n");
    for i in 0..=400 {
        let t = i as f64 * 0.005;
        let x = if t < 1.0 { 10.0 * t - 5.0 * t * t } else { 5.0 };
        text.push_str(&format!("{t},{x},{}\n", 1e-3 * (20.0 * t).sin()));
    }
    write(dir.path(), "history.csv", &text);
    let charts = plot_directory(dir.path()).expect("plots");
    let deflection = &charts[0].1;
    assert_eq!(deflection.x_label, "Time (s)");
    // The second after the stop spans half the x axis, not a sliver.
    let (lo, hi) = deflection.x_range.expect("the time range");
    assert!((hi - lo - 2.0).abs() < 1e-9);
    let figures = vbi_plot::csvplot::figures(charts);
    let (name, panels) = &figures[0];
    assert_eq!(name, "deflection_history");
    assert_eq!(panels.len(), 2, "deflection and position in one figure");
    assert_eq!(panels[1].y_label, "Front-axle position (m)");
    assert_eq!(panels[0].x_range, panels[1].x_range, "one time axis");
}

/// Issue 15: "A, stationary" and "C, spatial" were both blue. Up to 24 curves of a sweep no
/// two share colour and style: the 8 colours, then the same dashed, then dotted.
#[test]
fn issue_15_no_two_curves_of_a_sweep_look_alike() {
    let dir = tempfile::tempdir().expect("tempdir");
    let mut text =
        String::from("motion.initial_speed,road.class,road.input,samples,impact_factor_mean_1,impact_factor_sem_1\n");
    for v in [5, 10] {
        for class in ["A", "B", "C"] {
            for input in ["stationary", "nonstationary", "spatial"] {
                text.push_str(&format!("{v},{class},{input},10,0.1,0.01\n"));
            }
        }
    }
    write(dir.path(), "sweep.csv", &text);
    let charts = plot_directory(dir.path()).expect("plots");
    let sweep = &charts[0].1;
    assert_eq!(sweep.series.len(), 9);
    let looks: std::collections::HashSet<(Option<usize>, LineStyle)> =
        sweep.series.iter().map(|s| (s.color, s.style)).collect();
    assert_eq!(looks.len(), 9, "{looks:?}");
    assert_eq!(sweep.series[0].label, "A, stationary");
    assert_eq!(sweep.series[8].label, "C, spatial");
    assert_eq!(sweep.series[8].style, LineStyle::DashedMarkers);
    // Each band has the colour of its curve (and is drawn with an outline and a legend key).
    for (b, s) in sweep.bands.iter().zip(&sweep.series) {
        assert_eq!(b.color, s.color);
    }
    assert!(sweep.title.contains("by road.class, road.input"), "{}", sweep.title);
    assert_eq!(sweep.x_label, "motion.initial_speed (m/s)");
}

/// Issue 15: the sweep's x axis had no unit. Every parameter `[sweep]` accepts gets one.
#[test]
fn issue_15_every_sweepable_parameter_has_a_unit() {
    for (path, unit) in [
        ("motion.initial_speed", "(m/s)"),
        ("motion.acceleration", "(m/s²)"),
        ("motion.braking.position", "(m, front axle)"),
        ("motion.braking.rise_time", "(s)"),
        ("bridge.bearing_stiffness", "(N/m)"),
        ("road.class", "(ISO 8608 class)"),
        ("road.input", "(wheel-input model)"),
        ("road.convention", "(roughness scaling)"),
        ("road.trailing", "(trailing-wheel delay)"),
        ("vehicle.load_transfer", "(on/off)"),
        ("vehicle.entry_state", "(state at entry)"),
    ] {
        let dir = tempfile::tempdir().expect("tempdir");
        write(dir.path(), "sweep.csv", &format!("{path},samples,impact_factor_mean_1\n1,10,0.1\n2,10,0.2\n"));
        let charts = plot_directory(dir.path()).expect("plots");
        assert_eq!(charts[0].1.x_label, format!("{path} {unit}"));
    }
}

/// A histogram of I from samples.csv, its counts summing to the samples, with the mean and
/// p95 of summary.json marked.
#[test]
fn samples_give_a_histogram_of_the_impact_factor_with_mean_and_p95() {
    let dir = tempfile::tempdir().expect("tempdir");
    let mut text = String::from("sample,max_dynamic_deflection_1,impact_factor_1,moment_impact_factor_1,lifted_off\n");
    for i in 0..100 {
        text.push_str(&format!("{i},0.02,{},0.1,{}\n", 0.1 + 0.004 * i as f64, u8::from(i == 7)));
    }
    write(dir.path(), "samples.csv", &text);
    write(dir.path(), "summary.json", SUMMARY);
    let charts = plot_directory(dir.path()).expect("plots");
    assert_eq!(names(&charts), ["impact_factor_histogram_1"]);
    let h = &charts[0].1;
    assert!(h.title.contains("100 Monte Carlo samples") && h.title.contains("lift-off in 1"), "{}", h.title);
    assert!(h.x_label.contains("x = 12.5 m"));
    // Each bin is two points of the stepped band: their counts add up to the samples.
    let total: f64 = h.bands[0].upper.iter().step_by(2).sum();
    assert_eq!(total, 100.0);
    assert_eq!(h.series[0].label, "mean I = 0.250");
    assert_eq!(h.series[0].x, [0.25, 0.25]);
    assert_eq!(h.series[1].label, "p95 = 0.500");
}

/// The static influence line beside the dynamic deflection: a `static_deflection_k`
/// column is drawn as a dashed curve of its probe's colour, in mm, labelled as the crawl
/// response, and the dynamic curve then says that it is the dynamic one. Without the
/// column the chart is as before (the test above).
#[test]
fn static_deflection_is_drawn_dashed_beside_the_dynamic_one() {
    let dir = tempfile::tempdir().expect("tempdir");
    let text = "\
time,front_axle_position,deflection_1,static_deflection_1
0,0,0,0
0.1,2,1.0e-3,0.8e-3
0.2,4,2.5e-3,1.5e-3
";
    write(dir.path(), "history.csv", text);
    write(dir.path(), "summary.json", r#"{"probes": [{"position": 15.0, "max_static_deflection": 1.6e-3}]}"#);
    let charts = plot_directory(dir.path()).expect("plots");
    let deflection = &charts[0].1;
    let labels: Vec<&str> = deflection.series.iter().map(|s| s.label.as_str()).collect();
    assert_eq!(labels, ["dynamic, x = 15 m", "static (crawl), x = 15 m", "R_sm (static maximum), x = 15 m"]);
    let crawl = &deflection.series[1];
    assert_eq!(crawl.style, LineStyle::Dashed);
    assert_eq!(crawl.color, deflection.series[0].color);
    assert!(close(&crawl.y, &[0.0, 0.8, 1.5]), "{:?}", crawl.y);
}

/// A history of several vehicles ([[vehicles]], docs/traffic.md) draws every vehicle's
/// `position_k` in the position panel, one series each, with the file's values.
#[test]
fn several_vehicles_get_one_position_series_each() {
    let dir = tempfile::tempdir().expect("tempdir");
    write(
        dir.path(),
        "history.csv",
        "time,front_axle_position,speed,deflection_1,position_1,speed_1,position_2,speed_2\n\
         0.000000,0.000000,10.000000,0,0.000000,10.000000,80.000000,10.000000\n\
         0.005000,0.050000,10.000000,1.0e-4,0.050000,10.000000,79.950000,10.000000\n",
    );
    let charts = plot_directory(dir.path()).expect("charts");
    let (_, panel) = charts.iter().find(|(n, _)| n == "vehicle_position").expect("position panel");
    let labels: Vec<&str> = panel.series.iter().map(|s| s.label.as_str()).collect();
    assert_eq!(labels, ["vehicle 1, front axle", "vehicle 2, front axle"]);
    assert!(close(&panel.series[1].y, &[80.0, 79.95]), "{:?}", panel.series[1].y);
}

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
        ["deflection_history", "contact_forces", "deflection_envelope", "sweep_impact_factor_1"]
    );

    // Deflection: mm against the front-axle position, one series per probe.
    let deflection = &charts[0].1;
    assert_eq!(deflection.x_label, "Front-axle position (m)");
    assert!(deflection.y_label.contains("mm"));
    assert_eq!(deflection.series.len(), 2);
    assert!(close(&deflection.series[0].x, &[0.0, 0.1, 0.2]));
    assert!(close(&deflection.series[0].y, &[0.0, 0.1, 0.2]), "{:?}", deflection.series[0].y);
    assert!(close(&deflection.series[1].y, &[0.0, 0.05, 0.1]));

    // Contact forces: kN against time.
    let forces = &charts[1].1;
    assert_eq!(forces.x_label, "Time (s)");
    assert!(forces.y_label.contains("kN"));
    assert!(close(&forces.series[0].x, &[0.0, 0.005, 0.01]));
    assert!(close(&forces.series[1].y, &[140.0, 139.0, 138.0]));

    // Envelope: mean (mm) with a ±1 std band per probe.
    let envelope = &charts[2].1;
    assert_eq!(envelope.series.len(), 2);
    assert_eq!(envelope.bands.len(), 2);
    assert!(close(&envelope.series[0].y, &[0.0, 1.0, 2.0]));
    assert!(close(&envelope.bands[0].lower, &[0.0, 0.8, 1.6]));
    assert!(close(&envelope.bands[0].upper, &[0.0, 1.2, 2.4]));

    // Sweep: one curve per road class, sorted by speed, band ±1.96 sem.
    let sweep = &charts[3].1;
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

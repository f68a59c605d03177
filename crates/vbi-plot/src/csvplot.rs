//! The standard figures of a vbi output directory, built from its CSV files.
//!
//! Columns are found by their header names, so added or reordered columns do no harm:
//! - `history.csv` (`time`, `front_axle_position`, `deflection_k` in m positive down,
//!   `contact_force_j` in N, …) gives `deflection_history` (mm against the front-axle position)
//!   and `contact_forces` (kN against time);
//! - `envelope.csv` (`time`, `mean_k`, `std_k` in m) gives `deflection_envelope` (mean and a
//!   ±1 std band, mm, against time);
//! - `sweep.csv` (swept parameters, `samples`, `impact_factor_mean_k`, `impact_factor_sem_k`, …)
//!   gives `sweep_impact_factor_k` per probe: the mean with a band of ±1.96 standard errors
//!   against the first parameter, one curve per value of the other parameters.
//!
//! A missing file is skipped; a malformed one is an error that names the file and the line.

use std::path::{Path, PathBuf};

use crate::chart::{Band, Chart, LineStyle, Series};
use crate::error::PlotError;
use crate::fsio::write_chart_files;

/// A CSV file read into text cells, with the line number of each record.
struct CsvData {
    file: PathBuf,
    header: Vec<String>,
    rows: Vec<Vec<String>>,
    lines: Vec<u64>,
}

impl CsvData {
    fn error(&self, line: u64, message: impl Into<String>) -> PlotError {
        PlotError::Csv { file: self.file.clone(), line, message: message.into() }
    }

    fn index(&self, name: &str) -> Option<usize> {
        self.header.iter().position(|h| h == name)
    }

    /// The named column as numbers (an empty cell is NaN, and is skipped when plotted).
    fn numbers(&self, column: usize) -> Result<Vec<f64>, PlotError> {
        self.rows
            .iter()
            .zip(&self.lines)
            .map(|(row, &line)| {
                let text = row[column].trim();
                if text.is_empty() {
                    return Ok(f64::NAN);
                }
                text.parse::<f64>().map_err(|_| {
                    self.error(line, format!("column '{}': '{}' is not a number", self.header[column], text))
                })
            })
            .collect()
    }

    fn column(&self, name: &str) -> Result<Option<Vec<f64>>, PlotError> {
        self.index(name).map(|i| self.numbers(i)).transpose()
    }

    /// Columns named `<prefix><k>` with k = 1, 2, …, sorted by k.
    fn indexed(&self, prefix: &str) -> Vec<(usize, usize)> {
        let mut found: Vec<(usize, usize)> = self
            .header
            .iter()
            .enumerate()
            .filter_map(|(i, h)| {
                let k = h.strip_prefix(prefix)?;
                (!k.is_empty() && k.bytes().all(|b| b.is_ascii_digit())).then(|| k.parse().ok().map(|k| (k, i)))?
            })
            .collect();
        found.sort_unstable();
        found
    }
}

/// Largest CSV file [`read_csv`] reads (1 GiB); callers with a manifest pass the exact
/// sizes they expect to the `*_from` functions instead.
pub const CSV_LIMIT: u64 = 1 << 30;

/// Reads a CSV file with a header line; `Ok(None)` when it does not exist. Only a
/// regular file of at most [`CSV_LIMIT`] bytes is read (a FIFO or a device such as
/// `/dev/zero` is an error, and is not opened for reading).
fn read_csv(path: &Path) -> Result<Option<CsvData>, PlotError> {
    let io = |source| PlotError::Io { path: path.to_path_buf(), source };
    let meta = match std::fs::metadata(path) {
        Ok(m) => m,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(io(e)),
    };
    if !meta.is_file() {
        return Err(io(std::io::Error::new(std::io::ErrorKind::InvalidInput, "not a regular file")));
    }
    if meta.len() > CSV_LIMIT {
        return Err(io(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            format!("{} bytes, above the limit of {CSV_LIMIT} bytes", meta.len()),
        )));
    }
    let mut bytes = Vec::new();
    std::io::Read::read_to_end(
        &mut std::io::Read::take(std::fs::File::open(path).map_err(io)?, CSV_LIMIT + 1),
        &mut bytes,
    )
    .map_err(io)?;
    if bytes.len() as u64 > CSV_LIMIT {
        return Err(io(std::io::Error::new(std::io::ErrorKind::InvalidInput, "the file grew while it was read")));
    }
    parse_csv(path, &bytes).map(Some)
}

/// Parses the bytes of a CSV file with a header line (`path` names it in errors).
///
/// vbi writes every line with its line end, at least one data row, and numbers: so a
/// file whose last line has no line end (cut mid-way), a header alone, or a
/// non-number is reported with its line.
fn parse_csv(path: &Path, text: &[u8]) -> Result<CsvData, PlotError> {
    let csv_error = |e: csv::Error| {
        let line = e.position().map(|p| p.line()).unwrap_or(1);
        let message = match e.kind() {
            csv::ErrorKind::UnequalLengths { expected_len, len, .. } => {
                format!("{len} fields where the header has {expected_len}")
            }
            csv::ErrorKind::Utf8 { .. } => "the text is not valid UTF-8".to_string(),
            _ => e.to_string(),
        };
        PlotError::Csv { file: path.to_path_buf(), line, message }
    };
    let mut reader = csv::ReaderBuilder::new().has_headers(true).flexible(false).from_reader(text);
    let header: Vec<String> = reader.headers().map_err(csv_error)?.iter().map(|h| h.trim().to_string()).collect();
    if header.iter().all(String::is_empty) {
        return Err(PlotError::Csv { file: path.to_path_buf(), line: 1, message: "no header line".into() });
    }
    let mut rows = Vec::new();
    let mut lines = Vec::new();
    for record in reader.records() {
        let record = record.map_err(csv_error)?;
        lines.push(record.position().map(|p| p.line()).unwrap_or(0));
        rows.push(record.iter().map(str::to_string).collect());
    }
    if !text.ends_with(b"\n") {
        let line = text.iter().filter(|&&b| b == b'\n').count() as u64 + 1;
        return Err(PlotError::Csv {
            file: path.to_path_buf(),
            line,
            message: "the line is cut (no line end): the file is truncated".into(),
        });
    }
    if rows.is_empty() {
        return Err(PlotError::Csv { file: path.to_path_buf(), line: 1, message: "a header but no data rows".into() });
    }
    Ok(CsvData { file: path.to_path_buf(), header, rows, lines })
}

/// Refuse a column of which no value is finite (all NaN, say): nothing to draw, and
/// vbi never writes one.
fn require_finite(data: &CsvData, column: usize, values: &[f64]) -> Result<(), PlotError> {
    if values.iter().any(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(data.error(2, format!("column '{}' has no finite value", data.header[column])))
    }
}

fn scaled(values: &[f64], factor: f64) -> Vec<f64> {
    values.iter().map(|v| v * factor).collect()
}

/// Charts of `history.csv`: `deflection_history` and `contact_forces` (each only when its columns exist).
pub fn history_charts(path: &Path) -> Result<Vec<(String, Chart)>, PlotError> {
    let Some(data) = read_csv(path)? else { return Ok(Vec::new()) };
    history_from(&data)
}

fn history_from(data: &CsvData) -> Result<Vec<(String, Chart)>, PlotError> {
    let time = data.column("time")?;
    let position = data.column("front_axle_position")?;
    if time.is_none() && position.is_none() {
        return Err(data.error(1, "neither a 'time' nor a 'front_axle_position' column"));
    }
    let mut charts = Vec::new();

    let deflections = data.indexed("deflection_");
    if !deflections.is_empty() {
        let (x, x_label) = match (&position, &time) {
            (Some(p), _) => (p.clone(), "Front-axle position (m)"),
            (None, Some(t)) => (t.clone(), "Time (s)"),
            (None, None) => return Err(data.error(1, "neither a 'time' nor a 'front_axle_position' column")),
        };
        let mut chart =
            Chart::new("Bridge deflection under the moving vehicle", x_label, "Deflection (mm, positive down)");
        for (n, &(k, column)) in deflections.iter().enumerate() {
            let raw = data.numbers(column)?;
            require_finite(data, column, &raw)?;
            let y = scaled(&raw, 1e3);
            chart.series.push(Series::new(format!("probe {k}"), x.clone(), y).with_color(n));
        }
        charts.push(("deflection_history".to_string(), chart));
    }

    let forces = data.indexed("contact_force_");
    if !forces.is_empty() {
        let Some(t) = &time else {
            return Err(data.error(1, "contact_force columns but no 'time' column"));
        };
        let mut chart = Chart::new("Wheel–road contact forces", "Time (s)", "Contact force (kN)");
        for (n, &(j, column)) in forces.iter().enumerate() {
            let y = scaled(&data.numbers(column)?, 1e-3);
            chart.series.push(Series::new(format!("wheel {j}"), t.clone(), y).with_color(n));
        }
        charts.push(("contact_forces".to_string(), chart));
    }
    Ok(charts)
}

/// Chart of `envelope.csv`: `deflection_envelope`, the Monte Carlo mean and a ±1 std band per probe.
pub fn envelope_charts(path: &Path) -> Result<Vec<(String, Chart)>, PlotError> {
    let Some(data) = read_csv(path)? else { return Ok(Vec::new()) };
    envelope_from(&data)
}

fn envelope_from(data: &CsvData) -> Result<Vec<(String, Chart)>, PlotError> {
    let Some(time) = data.column("time")? else {
        return Err(data.error(1, "no 'time' column"));
    };
    let means = data.indexed("mean_");
    if means.is_empty() {
        return Err(data.error(1, "no 'mean_1' column"));
    }
    let mut chart =
        Chart::new("Deflection envelope: Monte Carlo mean ± 1 std", "Time (s)", "Deflection (mm, positive down)");
    for (n, &(k, mean_column)) in means.iter().enumerate() {
        let raw_mean = data.numbers(mean_column)?;
        require_finite(data, mean_column, &raw_mean)?;
        let mean = scaled(&raw_mean, 1e3);
        if let Some(std_column) = data.index(&format!("std_{k}")) {
            let raw_std = data.numbers(std_column)?;
            if let Some(r) = raw_std.iter().position(|&v| v < 0.0) {
                return Err(data.error(
                    data.lines[r],
                    format!("column 'std_{k}': {} is negative (a standard deviation is ≥ 0)", raw_std[r]),
                ));
            }
            let std = scaled(&raw_std, 1e3);
            chart.bands.push(Band::around(format!("probe {k}: ± 1 std"), time.clone(), &mean, &std).with_color(n));
        }
        chart.series.push(Series::new(format!("probe {k}: mean"), time.clone(), mean).with_color(n));
    }
    Ok(vec![("deflection_envelope".to_string(), chart)])
}

/// A readable axis label for a swept parameter path, with a unit when its last part names a
/// quantity whose SI unit is unambiguous; otherwise the path itself.
fn parameter_label(path: &str) -> String {
    let last = path.rsplit('.').next().unwrap_or(path).to_ascii_lowercase();
    let unit = if last.contains("speed") || last.contains("velocity") {
        Some("m/s")
    } else if last.contains("acceleration") || last.contains("deceleration") {
        Some("m/s²")
    } else if last.contains("mass") {
        Some("kg")
    } else if last.contains("stiffness") {
        Some("N/m")
    } else if last == "dt" || last.contains("time_step") {
        Some("s")
    } else if last.contains("length") || last.contains("span") {
        Some("m")
    } else {
        None
    };
    match unit {
        Some(u) => format!("{path} ({u})"),
        None => path.to_string(),
    }
}

/// Charts of `sweep.csv`: `sweep_impact_factor_k` for each probe k with an `impact_factor_mean_k` column.
pub fn sweep_charts(path: &Path) -> Result<Vec<(String, Chart)>, PlotError> {
    let Some(data) = read_csv(path)? else { return Ok(Vec::new()) };
    sweep_from(&data)
}

fn sweep_from(data: &CsvData) -> Result<Vec<(String, Chart)>, PlotError> {
    let Some(samples) = data.index("samples") else {
        return Err(data.error(1, "no 'samples' column (the swept parameters come before it)"));
    };
    let parameters = &data.header[..samples];

    // x: the first parameter, numeric when every value is, else categories in order of appearance.
    let mut categories: Vec<String> = Vec::new();
    let x: Vec<f64> = if parameters.is_empty() {
        (1..=data.rows.len()).map(|i| i as f64).collect()
    } else {
        let texts: Vec<&str> = data.rows.iter().map(|r| r[0].trim()).collect();
        let numbers: Option<Vec<f64>> = texts.iter().map(|t| t.parse::<f64>().ok().filter(|v| v.is_finite())).collect();
        match numbers {
            Some(v) => v,
            None => texts
                .iter()
                .map(|t| match categories.iter().position(|c| c == t) {
                    Some(i) => i as f64,
                    None => {
                        categories.push(t.to_string());
                        (categories.len() - 1) as f64
                    }
                })
                .collect(),
        }
    };
    let x_label = match parameters.first() {
        Some(p) => parameter_label(p),
        None => "Sweep cell (–)".to_string(),
    };
    // Groups: one curve per combination of the other parameters, in order of appearance.
    let group_of: Vec<String> = data
        .rows
        .iter()
        .map(|r| (1..samples).map(|i| format!("{} = {}", data.header[i], r[i].trim())).collect::<Vec<_>>().join(", "))
        .collect();
    let mut groups: Vec<String> = Vec::new();
    for g in &group_of {
        if !groups.contains(g) {
            groups.push(g.clone());
        }
    }

    let mut charts = Vec::new();
    for (k, mean_column) in data.indexed("impact_factor_mean_") {
        let mean = data.numbers(mean_column)?;
        require_finite(data, mean_column, &mean)?;
        let sem = match data.index(&format!("impact_factor_sem_{k}")) {
            Some(c) => {
                let sem = data.numbers(c)?;
                if let Some(r) = sem.iter().position(|&v| v < 0.0) {
                    return Err(
                        data.error(data.lines[r], format!("column 'impact_factor_sem_{k}': {} is negative", sem[r]))
                    );
                }
                Some(sem)
            }
            None => None,
        };
        let title = if sem.is_some() {
            format!("Impact factor at probe {k}: mean, shaded 95 % confidence interval")
        } else {
            format!("Impact factor at probe {k}: mean")
        };
        let mut chart = Chart::new(title, x_label.clone(), "Impact factor (–)").with_x_categories(categories.clone());
        for (n, group) in groups.iter().enumerate() {
            let mut rows: Vec<usize> = (0..data.rows.len()).filter(|&r| &group_of[r] == group).collect();
            rows.sort_by(|&a, &b| x[a].total_cmp(&x[b]));
            let gx: Vec<f64> = rows.iter().map(|&r| x[r]).collect();
            let gm: Vec<f64> = rows.iter().map(|&r| mean[r]).collect();
            if let Some(sem) = &sem {
                let half: Vec<f64> = rows.iter().map(|&r| 1.96 * sem[r]).collect();
                chart.bands.push(Band::around("", gx.clone(), &gm, &half).with_color(n));
            }
            let label = if group.is_empty() { "mean".to_string() } else { group.clone() };
            chart.series.push(Series::new(label, gx, gm).with_style(LineStyle::LineMarkers).with_color(n));
        }
        charts.push((format!("sweep_impact_factor_{k}"), chart));
    }
    Ok(charts)
}

/// The standard charts of whichever of `history.csv`, `envelope.csv` and `sweep.csv` exist in
/// `dir`, as (file stem, chart) pairs in that order.
pub fn plot_directory(dir: &Path) -> Result<Vec<(String, Chart)>, PlotError> {
    let mut charts = history_charts(&dir.join("history.csv"))?;
    charts.extend(envelope_charts(&dir.join("envelope.csv"))?);
    charts.extend(sweep_charts(&dir.join("sweep.csv"))?);
    Ok(charts)
}

/// The standard charts of CSV files already read: (path, bytes) pairs whose file names
/// are `history.csv`, `envelope.csv` or `sweep.csv` (others are ignored), in that order
/// of kinds. For a caller that has checked the files (e.g. against a manifest) and must
/// draw exactly the bytes it checked.
pub fn charts_from_sources(sources: &[(PathBuf, Vec<u8>)]) -> Result<Vec<(String, Chart)>, PlotError> {
    let mut charts = Vec::new();
    for (kind, build) in [
        ("history.csv", history_from as fn(&CsvData) -> Result<Vec<(String, Chart)>, PlotError>),
        ("envelope.csv", envelope_from),
        ("sweep.csv", sweep_from),
    ] {
        for (path, bytes) in sources.iter().filter(|(p, _)| p.file_name().is_some_and(|n| n == kind)) {
            charts.extend(build(&parse_csv(path, bytes)?)?);
        }
    }
    Ok(charts)
}

/// Writes `<name>.svg` and `<name>.png` into `dir` for each chart of [`charts_from_sources`];
/// returns the paths written.
pub fn write_plots_from(dir: &Path, sources: &[(PathBuf, Vec<u8>)]) -> Result<Vec<PathBuf>, PlotError> {
    let mut written = Vec::new();
    for (name, chart) in charts_from_sources(sources)? {
        written.extend(write_chart_files(dir, &name, &chart)?);
    }
    Ok(written)
}

/// Writes `<name>.svg` and `<name>.png` into `dir` for each chart of [`plot_directory`],
/// atomically; returns the paths written.
pub fn write_plots(dir: &Path) -> Result<Vec<PathBuf>, PlotError> {
    let mut written = Vec::new();
    for (name, chart) in plot_directory(dir)? {
        written.extend(write_chart_files(dir, &name, &chart)?);
    }
    Ok(written)
}

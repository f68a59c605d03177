//! The standard figures of a vbi output directory, built from its CSV files.
//!
//! Columns are found by their header names, so added or reordered columns do no harm:
//! - `history.csv` (`time`, `front_axle_position`, `deflection_k` in m positive down,
//!   `contact_force_j` in N, `static_deflection_k` in m, …) gives `deflection_history` (mm
//!   against time, with the static deflection at the same vehicle positions dashed and R_sm
//!   from summary.json as a dotted line), `vehicle_position` (the front axle's position against
//!   time: [`figures`] draws it as the second panel of `deflection_history`) and
//!   `contact_forces` (kN against time);
//! - `envelope.csv` (`time`, `mean_k`, `std_k` in m) gives `deflection_envelope` (mean and a
//!   ±1 std band, mm, against time);
//! - `sweep.csv` (swept parameters, `samples`, `impact_factor_mean_k`, `impact_factor_sem_k`, …)
//!   gives `sweep_impact_factor_k` per probe: the mean with a band of ±1.96 standard errors
//!   against the first parameter, one curve per value of the other parameters;
//! - `samples.csv` (`impact_factor_k` per Monte Carlo sample) gives `impact_factor_histogram_k`:
//!   the histogram of I with its mean and p95 marked.
//!
//! `summary.json`, when present, names each probe by its position ("x = 15 m", else "probe k")
//! and gives R_sm and the mean and p95 of I. Curves take the eight colours of the palette,
//! then the same colours dashed, then dotted ([`crate::curve_look`]), so no two look alike.
//!
//! A missing file is skipped; a malformed one is an error that names the file and the line.

use std::path::{Path, PathBuf};

use crate::chart::{Band, Chart, LineStyle, Series, curve_look};
use crate::error::PlotError;
use crate::fsio::{write_chart_files, write_grid_files};

/// What summary.json says about one probe (each field `None` when absent).
#[derive(Debug, Clone, Default, PartialEq)]
struct ProbeInfo {
    /// Position on the deck, m.
    position: Option<f64>,
    /// R_sm, the largest static deflection, m.
    max_static_deflection: Option<f64>,
    /// Mean and p95 of the impact factor over the samples.
    impact_factor_mean: Option<f64>,
    impact_factor_p95: Option<f64>,
}

/// The probes of summary.json, in order (empty without one).
#[derive(Debug, Clone, Default, PartialEq)]
struct Summary {
    probes: Vec<ProbeInfo>,
}

impl Summary {
    /// Reads the probes of summary.json; a file that is not JSON is an error.
    fn parse(path: &Path, bytes: &[u8]) -> Result<Summary, PlotError> {
        let value: serde_json::Value = serde_json::from_slice(bytes).map_err(|e| PlotError::Csv {
            file: path.to_path_buf(),
            line: e.line() as u64,
            message: e.to_string(),
        })?;
        let probes = value["probes"]
            .as_array()
            .map(|list| {
                list.iter()
                    .map(|p| ProbeInfo {
                        position: p["position"].as_f64(),
                        max_static_deflection: p["max_static_deflection"].as_f64(),
                        impact_factor_mean: p["impact_factor_stats"]["mean"].as_f64(),
                        impact_factor_p95: p["impact_factor_stats"]["p95"].as_f64(),
                    })
                    .collect()
            })
            .unwrap_or_default();
        Ok(Summary { probes })
    }

    fn probe(&self, k: usize) -> ProbeInfo {
        k.checked_sub(1).and_then(|i| self.probes.get(i)).cloned().unwrap_or_default()
    }

    /// "x = 12.5 m" for probe k (1-based) when its position is known, else "probe k".
    fn probe_name(&self, k: usize) -> String {
        match self.probe(k).position {
            Some(x) if x.is_finite() => format!("x = {x} m"),
            _ => format!("probe {k}"),
        }
    }
}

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
    match read_bounded(path)? {
        Some(bytes) => parse_csv(path, &bytes).map(Some),
        None => Ok(None),
    }
}

/// The bytes of a regular file of at most [`CSV_LIMIT`] bytes; `Ok(None)` when it does not exist.
fn read_bounded(path: &Path) -> Result<Option<Vec<u8>>, PlotError> {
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
    Ok(Some(bytes))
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

/// Charts of `history.csv`: `deflection_history`, `vehicle_position` and `contact_forces` (each
/// only when its columns exist).
pub fn history_charts(path: &Path) -> Result<Vec<(String, Chart)>, PlotError> {
    let Some(data) = read_csv(path)? else { return Ok(Vec::new()) };
    history_from(&data, &Summary::default())
}

fn history_from(data: &CsvData, summary: &Summary) -> Result<Vec<(String, Chart)>, PlotError> {
    let time = data.column("time")?;
    let position = data.column("front_axle_position")?;
    if time.is_none() && position.is_none() {
        return Err(data.error(1, "neither a 'time' nor a 'front_axle_position' column"));
    }
    let mut charts = Vec::new();

    // Against time: a vehicle that stops on the deck keeps vibrating where it stands, which
    // against its position would be one vertical sliver.
    let deflections = data.indexed("deflection_");
    if !deflections.is_empty() {
        let (x, x_label) = match (&time, &position) {
            (Some(t), _) => (t.clone(), "Time (s)"),
            (None, Some(p)) => (p.clone(), "Front-axle position (m)"),
            (None, None) => return Err(data.error(1, "neither a 'time' nor a 'front_axle_position' column")),
        };
        let span = finite_extent(&x);
        let mut chart = Chart::new(
            if data.indexed("position_").is_empty() {
                "Bridge deflection under the moving vehicle"
            } else {
                "Bridge deflection under the moving vehicles"
            },
            x_label,
            "Deflection (mm, positive down)",
        );
        for (n, &(k, column)) in deflections.iter().enumerate() {
            let raw = data.numbers(column)?;
            require_finite(data, column, &raw)?;
            let y = scaled(&raw, 1e3);
            let (color, style) = curve_look(n, LineStyle::Solid);
            // Beside its static counterpart the curve says that it is the dynamic one.
            let label = match data.index(&format!("static_deflection_{k}")) {
                Some(_) => format!("dynamic, {}", summary.probe_name(k)),
                None => summary.probe_name(k),
            };
            chart.series.push(Series::new(label, x.clone(), y).with_color(color).with_style(style));
        }
        // The static deflection under the static axle loads at the same vehicle positions
        // (the crawl response, history.csv's static_deflection_k), dashed in its probe's colour.
        for (n, &(k, _)) in deflections.iter().enumerate() {
            if let Some(column) = data.index(&format!("static_deflection_{k}")) {
                let raw = data.numbers(column)?;
                require_finite(data, column, &raw)?;
                let (color, _) = curve_look(n, LineStyle::Solid);
                chart.series.push(
                    Series::new(format!("static (crawl), {}", summary.probe_name(k)), x.clone(), scaled(&raw, 1e3))
                        .with_style(LineStyle::Dashed)
                        .with_color(color),
                );
            }
        }
        // R_sm of each probe, the largest static deflection, as a dotted line of its colour.
        for (n, &(k, _)) in deflections.iter().enumerate() {
            if let (Some(r), Some((a, b))) = (summary.probe(k).max_static_deflection, span) {
                let (color, _) = curve_look(n, LineStyle::Solid);
                chart.series.push(
                    Series::new(
                        format!("R_sm (static maximum), {}", summary.probe_name(k)),
                        vec![a, b],
                        vec![r * 1e3; 2],
                    )
                    .with_style(LineStyle::Dotted)
                    .with_color(color),
                );
            }
        }
        if let Some((a, b)) = span {
            chart = chart.with_x_range(a, b);
        }
        charts.push(("deflection_history".to_string(), chart));
        if let (Some(t), Some(p)) = (&time, &position) {
            // Several vehicles ([[vehicles]]): every vehicle's `position_k`.
            let vehicles = data.indexed("position_");
            let mut panel = Chart::new(
                if vehicles.is_empty() { "Vehicle position" } else { "Vehicle positions" },
                "Time (s)",
                "Front-axle position (m)",
            );
            if vehicles.is_empty() {
                panel = panel.with_series(Series::new("front axle", t.clone(), p.clone()).with_color(0));
            }
            for (n, &(k, column)) in vehicles.iter().enumerate() {
                let (color, style) = curve_look(n, LineStyle::Solid);
                let series = Series::new(format!("vehicle {k}, front axle"), t.clone(), data.numbers(column)?);
                panel.series.push(series.with_color(color).with_style(style));
            }
            if let Some((a, b)) = span {
                panel = panel.with_x_range(a, b);
            }
            panel.height = 300;
            charts.push(("vehicle_position".to_string(), panel));
        }
    }

    let forces = data.indexed("contact_force_");
    if !forces.is_empty() {
        let Some(t) = &time else {
            return Err(data.error(1, "contact_force columns but no 'time' column"));
        };
        let mut chart = Chart::new("Wheel–road contact forces", "Time (s)", "Contact force (kN)");
        for (n, &(j, column)) in forces.iter().enumerate() {
            let y = scaled(&data.numbers(column)?, 1e-3);
            let (color, style) = curve_look(n, LineStyle::Solid);
            chart.series.push(Series::new(format!("wheel {j}"), t.clone(), y).with_color(color).with_style(style));
        }
        charts.push(("contact_forces".to_string(), chart));
    }
    Ok(charts)
}

/// Chart of `envelope.csv`: `deflection_envelope`, the Monte Carlo mean and a ±1 std band per probe.
pub fn envelope_charts(path: &Path) -> Result<Vec<(String, Chart)>, PlotError> {
    let Some(data) = read_csv(path)? else { return Ok(Vec::new()) };
    envelope_from(&data, &Summary::default())
}

fn envelope_from(data: &CsvData, summary: &Summary) -> Result<Vec<(String, Chart)>, PlotError> {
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
        let (color, style) = curve_look(n, LineStyle::Solid);
        let name = summary.probe_name(k);
        let mut label = format!("{name}: mean");
        if let Some(std_column) = data.index(&format!("std_{k}")) {
            let raw_std = data.numbers(std_column)?;
            if let Some(r) = raw_std.iter().position(|&v| v < 0.0) {
                return Err(data.error(
                    data.lines[r],
                    format!("column 'std_{k}': {} is negative (a standard deviation is ≥ 0)", raw_std[r]),
                ));
            }
            let std = scaled(&raw_std, 1e3);
            // Unlabelled: the band shows as the swatch behind its mean's key.
            chart.bands.push(Band::around("", time.clone(), &mean, &std).with_color(color));
            label = format!("{name}: mean ± 1 std");
        }
        chart.series.push(Series::new(label, time.clone(), mean).with_color(color).with_style(style));
    }
    Ok(vec![("deflection_envelope".to_string(), chart)])
}

/// A readable axis label for a swept parameter path, with a unit when its last part names a
/// quantity whose SI unit is unambiguous; otherwise the path itself.
fn parameter_label(path: &str) -> String {
    // The parameters `[sweep]` accepts, by name (docs/scenario.md); others by their last part.
    let known = match path {
        "motion.initial_speed" => Some("m/s"),
        "motion.acceleration" => Some("m/s²"),
        "motion.braking.position" => Some("m, front axle"),
        "motion.braking.rise_time" => Some("s"),
        "bridge.bearing_stiffness" => Some("N/m"),
        "road.class" => Some("ISO 8608 class"),
        "road.input" => Some("wheel-input model"),
        "road.convention" => Some("roughness scaling"),
        "road.trailing" => Some("trailing-wheel delay"),
        "vehicle.load_transfer" => Some("on/off"),
        "vehicle.entry_state" => Some("state at entry"),
        _ => None,
    };
    if let Some(unit) = known {
        return format!("{path} ({unit})");
    }
    let last = path.rsplit('.').next().unwrap_or(path).to_ascii_lowercase();
    let unit = if last.contains("speed") || last.contains("velocity") {
        Some("m/s")
    } else if last.contains("acceleration") || last.contains("deceleration") {
        Some("m/s²")
    } else if last.contains("mass") {
        Some("kg")
    } else if last.contains("stiffness") {
        Some("N/m")
    } else if last == "dt" || last.contains("time_step") || last.ends_with("time") || last == "duration" {
        Some("s")
    } else if last.contains("length") || last.contains("span") || last.contains("position") || last.contains("offset") {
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
    sweep_from(&data, &Summary::default())
}

fn sweep_from(data: &CsvData, summary: &Summary) -> Result<Vec<(String, Chart)>, PlotError> {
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
    // Groups: one curve per combination of the other parameters, in order of appearance,
    // labelled "road.class = A" for one other parameter, and by the values alone ("A,
    // stationary") for more, whose names the title then gives.
    let others = &data.header[1.min(samples)..samples];
    let group_of: Vec<String> = data
        .rows
        .iter()
        .map(|r| {
            (1..samples)
                .map(|i| {
                    if others.len() > 1 {
                        r[i].trim().to_string()
                    } else {
                        format!("{} = {}", data.header[i], r[i].trim())
                    }
                })
                .collect::<Vec<_>>()
                .join(", ")
        })
        .collect();
    let curves = if others.len() > 1 { format!(", by {}", others.join(", ")) } else { String::new() };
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
        let at = match summary.probe(k).position {
            Some(_) => summary.probe_name(k),
            None => format!("probe {k}"),
        };
        let title = if sem.is_some() {
            format!("Impact factor at {at}: mean and 95 % interval (shaded){curves}")
        } else {
            format!("Impact factor at {at}: mean{curves}")
        };
        let mut chart = Chart::new(title, x_label.clone(), "Impact factor (–)").with_x_categories(categories.clone());
        for (n, group) in groups.iter().enumerate() {
            let mut rows: Vec<usize> = (0..data.rows.len()).filter(|&r| &group_of[r] == group).collect();
            rows.sort_by(|&a, &b| x[a].total_cmp(&x[b]));
            let gx: Vec<f64> = rows.iter().map(|&r| x[r]).collect();
            let gm: Vec<f64> = rows.iter().map(|&r| mean[r]).collect();
            let (color, style) = curve_look(n, LineStyle::LineMarkers);
            if let Some(sem) = &sem {
                // Unlabelled: drawn with an outline, and shown as the swatch behind its curve's key.
                let half: Vec<f64> = rows.iter().map(|&r| 1.96 * sem[r]).collect();
                chart.bands.push(Band::around("", gx.clone(), &gm, &half).with_color(color));
            }
            let label = if group.is_empty() { "mean".to_string() } else { group.clone() };
            chart.series.push(Series::new(label, gx, gm).with_style(style).with_color(color));
        }
        charts.push((format!("sweep_impact_factor_{k}"), chart));
    }
    Ok(charts)
}

/// Charts of `samples.csv`: `impact_factor_histogram_k` for each probe k with an
/// `impact_factor_k` column and at least two samples.
pub fn samples_charts(path: &Path) -> Result<Vec<(String, Chart)>, PlotError> {
    let Some(data) = read_csv(path)? else { return Ok(Vec::new()) };
    samples_from(&data, &Summary::default())
}

/// The p-quantile of sorted values, linear between order statistics.
fn quantile(sorted: &[f64], p: f64) -> f64 {
    let h = p * (sorted.len() - 1) as f64;
    let (i, f) = (h.floor() as usize, h - h.floor());
    if i + 1 < sorted.len() { sorted[i] + f * (sorted[i + 1] - sorted[i]) } else { sorted[i] }
}

fn samples_from(data: &CsvData, summary: &Summary) -> Result<Vec<(String, Chart)>, PlotError> {
    let lifted = match data.column("lifted_off")? {
        Some(v) => v.iter().filter(|&&x| x > 0.0).count(),
        None => 0,
    };
    let mut charts = Vec::new();
    for (k, column) in data.indexed("impact_factor_") {
        let raw = data.numbers(column)?;
        let mut values: Vec<f64> = raw.iter().copied().filter(|v| v.is_finite()).collect();
        if values.len() < 2 {
            continue;
        }
        values.sort_by(f64::total_cmp);
        let n = values.len();
        let info = summary.probe(k);
        let mean = info.impact_factor_mean.unwrap_or(values.iter().sum::<f64>() / n as f64);
        let p95 = info.impact_factor_p95.unwrap_or_else(|| quantile(&values, 0.95));
        let (lo, hi) = (values[0], values[n - 1]);
        // √n bins (8 to 40) over the range of the samples.
        let bins = ((n as f64).sqrt().ceil() as usize).clamp(8, 40);
        let width = if hi > lo { (hi - lo) / bins as f64 } else { (lo.abs() * 0.01).max(1e-3) };
        let mut counts = vec![0usize; bins];
        for v in &values {
            let b = (((v - lo) / width).floor() as usize).min(bins - 1);
            counts[b] += 1;
        }
        let (mut x, mut upper) = (Vec::with_capacity(2 * bins), Vec::with_capacity(2 * bins));
        for (b, &c) in counts.iter().enumerate() {
            let left = lo + b as f64 * width;
            x.extend([left, left + width]);
            upper.extend([c as f64, c as f64]);
        }
        let top = *counts.iter().max().unwrap_or(&1) as f64 * 1.08;
        let name = summary.probe_name(k);
        let mut title = format!("Impact factor at {name}: {n} Monte Carlo samples");
        if lifted > 0 {
            title.push_str(&format!(", lift-off in {lifted}"));
        }
        let chart = Chart::new(title, format!("Impact factor I at {name} (–)"), "Samples per bin")
            .with_band(
                Band::new(
                    format!("samples per bin of {}", crate::format_number(width, 2)),
                    x.clone(),
                    vec![0.0; x.len()],
                    upper,
                )
                .with_color(0),
            )
            .with_series(Series::new(format!("mean I = {mean:.3}"), vec![mean, mean], vec![0.0, top]).with_color(1))
            .with_series(
                Series::new(format!("p95 = {p95:.3}"), vec![p95, p95], vec![0.0, top])
                    .with_style(LineStyle::Dashed)
                    .with_color(6),
            )
            .with_y_range(0.0, top * 1.02);
        charts.push((format!("impact_factor_histogram_{k}"), chart));
    }
    Ok(charts)
}

/// The finite (min, max) of `values`, when it is a proper interval.
fn finite_extent(values: &[f64]) -> Option<(f64, f64)> {
    let finite = values.iter().copied().filter(|v| v.is_finite());
    let (lo, hi) = finite.fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| (l.min(v), h.max(v)));
    (lo < hi).then_some((lo, hi))
}

/// The standard charts of whichever of `history.csv`, `envelope.csv`, `sweep.csv` and
/// `samples.csv` exist in `dir` (with `summary.json` for the probes' names and R_sm), as
/// (file stem, chart) pairs in that order.
pub fn plot_directory(dir: &Path) -> Result<Vec<(String, Chart)>, PlotError> {
    let mut sources = Vec::new();
    for name in ["summary.json", "history.csv", "envelope.csv", "sweep.csv", "samples.csv"] {
        let path = dir.join(name);
        if let Some(bytes) = read_bounded(&path)? {
            sources.push((path, bytes));
        }
    }
    charts_from_sources(&sources)
}

/// The standard charts of files already read: (path, bytes) pairs whose file names are
/// `history.csv`, `envelope.csv`, `sweep.csv` or `samples.csv` (in that order of kinds), and
/// `summary.json` for the probes' positions and references (others are ignored). For a
/// caller that has checked the files (e.g. against a manifest) and must draw exactly the
/// bytes it checked.
pub fn charts_from_sources(sources: &[(PathBuf, Vec<u8>)]) -> Result<Vec<(String, Chart)>, PlotError> {
    let summary = match sources.iter().find(|(p, _)| p.file_name().is_some_and(|n| n == "summary.json")) {
        Some((path, bytes)) => Summary::parse(path, bytes)?,
        None => Summary::default(),
    };
    type Build = fn(&CsvData, &Summary) -> Result<Vec<(String, Chart)>, PlotError>;
    let mut charts = Vec::new();
    for (kind, build) in [
        ("history.csv", history_from as Build),
        ("envelope.csv", envelope_from),
        ("sweep.csv", sweep_from),
        ("samples.csv", samples_from),
    ] {
        for (path, bytes) in sources.iter().filter(|(p, _)| p.file_name().is_some_and(|n| n == kind)) {
            charts.extend(build(&parse_csv(path, bytes)?, &summary)?);
        }
    }
    Ok(charts)
}

/// The figures to write, as (file stem, panels): each chart on its own, except that
/// `vehicle_position` becomes the lower panel of `deflection_history` (one time axis).
pub fn figures(charts: Vec<(String, Chart)>) -> Vec<(String, Vec<Chart>)> {
    let position = charts.iter().position(|(n, _)| n == "vehicle_position");
    let has_history = charts.iter().any(|(n, _)| n == "deflection_history");
    let mut position_panel = None;
    let mut out: Vec<(String, Vec<Chart>)> = Vec::new();
    for (i, (name, chart)) in charts.into_iter().enumerate() {
        if Some(i) == position && has_history {
            position_panel = Some(chart);
        } else {
            out.push((name, vec![chart]));
        }
    }
    if let Some(panel) = position_panel
        && let Some((_, panels)) = out.iter_mut().find(|(n, _)| n == "deflection_history")
    {
        panels.push(panel);
    }
    out
}

fn write_figures(dir: &Path, charts: Vec<(String, Chart)>) -> Result<Vec<PathBuf>, PlotError> {
    let mut written = Vec::new();
    for (name, panels) in figures(charts) {
        if panels.len() == 1 {
            written.extend(write_chart_files(dir, &name, &panels[0])?);
        } else {
            written.extend(write_grid_files(dir, &name, &panels, 1)?);
        }
    }
    Ok(written)
}

/// Writes `<name>.svg` and `<name>.png` into `dir` for each figure of [`charts_from_sources`]
/// (see [`figures`]); returns the paths written.
pub fn write_plots_from(dir: &Path, sources: &[(PathBuf, Vec<u8>)]) -> Result<Vec<PathBuf>, PlotError> {
    write_figures(dir, charts_from_sources(sources)?)
}

/// Writes `<name>.svg` and `<name>.png` into `dir` for each figure of [`plot_directory`]
/// (see [`figures`]), atomically; returns the paths written.
pub fn write_plots(dir: &Path) -> Result<Vec<PathBuf>, PlotError> {
    write_figures(dir, plot_directory(dir)?)
}

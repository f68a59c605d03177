//! Drawing a [`Chart`] with plotters onto an SVG string or a PNG image.
//!
//! The chart is first turned into backend-independent geometry ([`Prepared`]: ranges, ticks,
//! finite line segments clipped to the axes, band polygons, the legend corner), then drawn by one
//! generic function, so SVG and PNG look the same.

use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::chart::{Chart, LineStyle, palette_color};
use crate::error::PlotError;
use crate::ticks::{format_tick, nice_ticks};

/// Font family under which the embedded DejaVu Sans is registered. The SVG backend writes this
/// string as the `font-family` attribute, so it is a CSS font list: viewers use DejaVu Sans when
/// they have it (the metrics the layout was computed with), else Verdana (close metrics), else any
/// sans-serif font.
const FAMILY: &str = "DejaVu Sans, Verdana, sans-serif";
/// Font sizes in plotters units (the SVG backend writes size/1.24 px; at 900×500 the axis labels
/// are 17 px and the tick labels 14.5 px).
const TITLE_SIZE: f64 = 26.0;
const AXIS_LABEL_SIZE: f64 = 21.0;
const TICK_SIZE: f64 = 18.0;
const LEGEND_SIZE: f64 = 18.0;
const NOTE_SIZE: f64 = 22.0;
/// Supersampling factor of PNG rendering.
const SUPERSAMPLE: u32 = 2;
/// Largest accepted image side, px (a PNG buffer holds 3 bytes per pixel).
const MAX_SIDE: u32 = 8000;

const GRID: RGBColor = RGBColor(0xE3, 0xE3, 0xE3);
const AXIS: RGBColor = RGBColor(0x55, 0x55, 0x55);
const TEXT: RGBColor = RGBColor(0x22, 0x22, 0x22);
const NOTE: RGBColor = RGBColor(0x77, 0x77, 0x77);
const LEGEND_BORDER: RGBColor = RGBColor(0xBB, 0xBB, 0xBB);

static FONT: OnceLock<Result<(), String>> = OnceLock::new();

/// Registers the embedded DejaVu Sans with plotters once (ab_glyph has no system fonts).
fn ensure_font() -> Result<(), PlotError> {
    FONT.get_or_init(|| {
        plotters::style::register_font(FAMILY, FontStyle::Normal, include_bytes!("../assets/DejaVuSans.ttf"))
            .map_err(|_| "the embedded font DejaVuSans.ttf could not be parsed".to_string())
    })
    .clone()
    .map_err(PlotError::Render)
}

fn render_err<E: std::fmt::Display>(e: E) -> PlotError {
    PlotError::Render(e.to_string())
}

/// Renders a chart as an SVG document (text in the viewer's sans-serif font).
pub fn render_svg(chart: &Chart) -> Result<String, PlotError> {
    render_grid_svg(std::slice::from_ref(chart), 1)
}

/// Renders a chart as PNG-encoded bytes of `chart.width × chart.height` pixels, 8-bit RGB.
pub fn render_png(chart: &Chart) -> Result<Vec<u8>, PlotError> {
    render_grid_png(std::slice::from_ref(chart), 1)
}

/// Renders charts as panels of one SVG, `columns` per row, in row-major order. Each panel is as
/// large as the largest chart. No charts give one empty panel with a note.
pub fn render_grid_svg(charts: &[Chart], columns: usize) -> Result<String, PlotError> {
    ensure_font()?;
    let (panels, size, cell) = grid_layout(charts, columns)?;
    let prepared = prepare_all(&panels, cell)?;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        draw_grid(&root, &panels, &prepared, columns, 1)?;
        root.present().map_err(render_err)?;
    }
    Ok(svg)
}

/// Renders charts as panels of one PNG image (see [`render_grid_svg`]).
pub fn render_grid_png(charts: &[Chart], columns: usize) -> Result<Vec<u8>, PlotError> {
    ensure_font()?;
    let (panels, size, cell) = grid_layout(charts, columns)?;
    let prepared = prepare_all(&panels, cell)?;
    // plotters draws bitmap lines without anti-aliasing: draw at twice the size and average
    // each 2×2 block (only for images of at most 4000 px per side, to bound the memory).
    let scale = if size.0 <= 4000 && size.1 <= 4000 { SUPERSAMPLE } else { 1 };
    let big = (size.0 * scale, size.1 * scale);
    let mut pixels = vec![0u8; big.0 as usize * big.1 as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut pixels, big).into_drawing_area();
        draw_grid(&root, &panels, &prepared, columns, scale)?;
        root.present().map_err(render_err)?;
    }
    let pixels = if scale == 1 { pixels } else { downsample(&pixels, size, scale) };
    encode_png(&pixels, size)
}

/// Averages each `scale × scale` block of an RGB image of `size × scale` pixels.
fn downsample(rgb: &[u8], size: (u32, u32), scale: u32) -> Vec<u8> {
    let (w, h, k) = (size.0 as usize, size.1 as usize, scale as usize);
    let big_w = w * k;
    let mut out = vec![0u8; w * h * 3];
    for y in 0..h {
        for x in 0..w {
            for c in 0..3 {
                let mut sum = 0u32;
                for dy in 0..k {
                    for dx in 0..k {
                        sum += rgb[((y * k + dy) * big_w + x * k + dx) * 3 + c] as u32;
                    }
                }
                out[(y * w + x) * 3 + c] = ((sum + (k * k / 2) as u32) / (k * k) as u32) as u8;
            }
        }
    }
    out
}

fn encode_png(rgb: &[u8], (width, height): (u32, u32)) -> Result<Vec<u8>, PlotError> {
    let mut bytes = Vec::new();
    {
        let mut encoder = png::Encoder::new(&mut bytes, width, height);
        encoder.set_color(png::ColorType::Rgb);
        encoder.set_depth(png::BitDepth::Eight);
        let mut writer = encoder.write_header().map_err(|e| PlotError::Png(e.to_string()))?;
        writer.write_image_data(rgb).map_err(|e| PlotError::Png(e.to_string()))?;
        writer.finish().map_err(|e| PlotError::Png(e.to_string()))?;
    }
    Ok(bytes)
}

/// The panels to draw, the total image size and the size of one cell.
type GridLayout = (Vec<Chart>, (u32, u32), (u32, u32));

fn grid_layout(charts: &[Chart], columns: usize) -> Result<GridLayout, PlotError> {
    let panels: Vec<Chart> = if charts.is_empty() { vec![Chart::default()] } else { charts.to_vec() };
    for chart in &panels {
        if chart.width == 0 || chart.height == 0 || chart.width > MAX_SIDE || chart.height > MAX_SIDE {
            return Err(PlotError::InvalidChart {
                chart: chart.title.clone(),
                reason: format!("size {}×{} px is outside 1..={MAX_SIDE} px", chart.width, chart.height),
            });
        }
    }
    let columns = columns.clamp(1, panels.len());
    let rows = panels.len().div_ceil(columns);
    let cell =
        (panels.iter().map(|c| c.width).max().unwrap_or(900), panels.iter().map(|c| c.height).max().unwrap_or(500));
    let size = (cell.0 * columns as u32, cell.1 * rows as u32);
    if size.0 > MAX_SIDE || size.1 > MAX_SIDE {
        return Err(PlotError::InvalidChart {
            chart: "grid".into(),
            reason: format!("grid of {}×{} px is larger than {MAX_SIDE} px per side", size.0, size.1),
        });
    }
    Ok((panels, size, cell))
}

fn prepare_all(panels: &[Chart], cell: (u32, u32)) -> Result<Vec<Prepared>, PlotError> {
    panels.iter().map(|c| prepare(c, cell)).collect()
}

fn draw_grid<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    panels: &[Chart],
    prepared: &[Prepared],
    columns: usize,
    scale: u32,
) -> Result<(), PlotError> {
    root.fill(&WHITE).map_err(render_err)?;
    let columns = columns.clamp(1, panels.len());
    let rows = panels.len().div_ceil(columns);
    let areas = root.split_evenly((rows, columns));
    for ((chart, prep), area) in panels.iter().zip(prepared).zip(areas.iter()) {
        draw_chart(area, chart, prep, scale)?;
    }
    Ok(())
}

/// A polyline or polygon in data coordinates.
type Points = Vec<(f64, f64)>;

struct PreparedSeries {
    label: String,
    style: LineStyle,
    color: RGBColor,
    /// Finite, clipped pieces of the line.
    segments: Vec<Points>,
    /// Finite points inside the axes (for markers).
    markers: Points,
}

struct PreparedBand {
    label: String,
    color: RGBColor,
    polygons: Vec<Points>,
}

/// Backend-independent geometry of one chart.
struct Prepared {
    /// x range (ascending).
    x: (f64, f64),
    /// y range (ascending; drawn reversed when the chart inverts y).
    y: (f64, f64),
    x_ticks: Vec<f64>,
    x_step: f64,
    y_ticks: Vec<f64>,
    y_step: f64,
    series: Vec<PreparedSeries>,
    bands: Vec<PreparedBand>,
    empty: bool,
    legend: SeriesLabelPosition,
    legend_entries: usize,
}

fn rgb((r, g, b): (u8, u8, u8)) -> RGBColor {
    RGBColor(r, g, b)
}

/// Approximate plotting-area size of a chart in a cell, px (the label areas and title removed).
fn plot_area_px(chart: &Chart, cell: (u32, u32)) -> (f64, f64) {
    let title = if chart.title.is_empty() { 0.0 } else { 40.0 };
    ((cell.0 as f64 - 120.0).max(50.0), (cell.1 as f64 - 90.0 - title).max(50.0))
}

fn prepare(chart: &Chart, cell: (u32, u32)) -> Result<Prepared, PlotError> {
    let invalid = |reason: String| PlotError::InvalidChart { chart: chart.title.clone(), reason };
    for s in &chart.series {
        if s.x.len() != s.y.len() {
            return Err(invalid(format!("series '{}' has {} x values but {} y values", s.label, s.x.len(), s.y.len())));
        }
    }
    for b in &chart.bands {
        if b.x.len() != b.lower.len() || b.x.len() != b.upper.len() {
            return Err(invalid(format!(
                "band '{}' has {} x, {} lower and {} upper values",
                b.label,
                b.x.len(),
                b.lower.len(),
                b.upper.len()
            )));
        }
    }
    let check_range = |name: &str, r: Option<(f64, f64)>| -> Result<Option<(f64, f64)>, PlotError> {
        match r {
            None => Ok(None),
            Some((a, b)) if a.is_finite() && b.is_finite() && a != b => Ok(Some((a.min(b), a.max(b)))),
            Some((a, b)) => Err(invalid(format!("{name} range ({a}, {b}) must be two different finite numbers"))),
        }
    };
    let user_x = check_range("x", chart.x_range)?;
    let user_y = check_range("y", chart.y_range)?;
    let empty = chart.is_empty();
    let categorical = !chart.x_categories.is_empty();
    let (plot_w, plot_h) = plot_area_px(chart, cell);

    // Data extents over finite points only.
    let mut xs = Extent::default();
    let mut ys = Extent::default();
    let mut markers_present = false;
    for s in &chart.series {
        markers_present |= matches!(s.style, LineStyle::Markers | LineStyle::LineMarkers);
        for (&x, &y) in s.x.iter().zip(&s.y) {
            if x.is_finite() && y.is_finite() {
                xs.add(x);
                ys.add(y);
            }
        }
    }
    for b in &chart.bands {
        for ((&x, &l), &u) in b.x.iter().zip(&b.lower).zip(&b.upper) {
            if x.is_finite() && l.is_finite() && u.is_finite() {
                xs.add(x);
                ys.add(l);
                ys.add(u);
            }
        }
    }

    let x = match user_x {
        Some(r) => r,
        None if categorical => (-0.5, chart.x_categories.len() as f64 - 0.5),
        None => xs.range(if markers_present { 0.05 } else { 0.0 }),
    };
    let mut y = match user_y {
        Some(r) => r,
        None => ys.range(0.05),
    };

    // Pieces of geometry, clipped to the axes.
    let mut series = Vec::with_capacity(chart.series.len());
    for (i, s) in chart.series.iter().enumerate() {
        let color = rgb(palette_color(s.color.unwrap_or(i)));
        let mut segments = Vec::new();
        for run in finite_runs(&s.x, &s.y) {
            let run = decimate(run, x, plot_w as usize);
            segments.extend(clip_polyline(&run, x, y));
        }
        let markers = if matches!(s.style, LineStyle::Markers | LineStyle::LineMarkers) {
            s.x.iter()
                .zip(&s.y)
                .map(|(&a, &b)| (a, b))
                .filter(|&(a, b)| a.is_finite() && b.is_finite() && inside((a, b), x, y))
                .collect()
        } else {
            Vec::new()
        };
        let label = if s.label.is_empty() || s.x.iter().zip(&s.y).any(|(a, b)| a.is_finite() && b.is_finite()) {
            s.label.clone()
        } else {
            format!("{} (no data)", s.label)
        };
        series.push(PreparedSeries { label, style: s.style, color, segments, markers });
    }
    let mut bands = Vec::with_capacity(chart.bands.len());
    for (i, b) in chart.bands.iter().enumerate() {
        let color = rgb(palette_color(b.color.unwrap_or(i)));
        let polygons = band_polygons(b.x.as_slice(), &b.lower, &b.upper, x, y, plot_w as usize);
        bands.push(PreparedBand { label: b.label.clone(), color, polygons });
    }

    // Legend: the corner that hides the least ink; with an automatic y range, make headroom
    // above the data when every corner is taken.
    let labels: Vec<&str> = series
        .iter()
        .map(|s| s.label.as_str())
        .chain(bands.iter().map(|b| b.label.as_str()))
        .filter(|l| !l.is_empty())
        .collect();
    let legend_entries = labels.len();
    let mut legend = SeriesLabelPosition::UpperRight;
    if legend_entries > 0 && !empty {
        let longest = labels.iter().map(|l| l.chars().count()).max().unwrap_or(0) as f64;
        let box_w = ((longest * 9.5 + 64.0) / plot_w).min(1.0);
        let box_h = ((legend_entries as f64 * 24.0 + 22.0) / plot_h).min(1.0);
        let samples = ink_samples(&series, &bands);
        let (best, count) = best_corner(&samples, x, y, chart.invert_y, box_w, box_h);
        legend = best.clone();
        if count > 0 && user_y.is_none() && box_h < 0.4 {
            // Stretch the far end of the y axis so the data fill only the part below the legend.
            let span = y.1 - y.0;
            let stretched = span / (1.0 - box_h - 0.02);
            if chart.invert_y {
                y.0 = y.1 - stretched;
            } else {
                y.1 = y.0 + stretched;
            }
            legend = if matches!(best, SeriesLabelPosition::UpperLeft | SeriesLabelPosition::LowerLeft) {
                SeriesLabelPosition::UpperLeft
            } else {
                SeriesLabelPosition::UpperRight
            };
        }
    }

    let x_target = ((plot_w / 95.0) as usize).clamp(3, 10);
    let y_target = ((plot_h / 65.0) as usize).clamp(3, 8);
    let (x_ticks, x_step) = if empty && user_x.is_none() {
        (Vec::new(), 0.0)
    } else if categorical {
        ((0..chart.x_categories.len()).map(|i| i as f64).filter(|v| *v >= x.0 && *v <= x.1).collect(), 1.0)
    } else {
        nice_ticks(x.0, x.1, x_target)
    };
    let (y_ticks, y_step) = if empty && user_y.is_none() { (Vec::new(), 0.0) } else { nice_ticks(y.0, y.1, y_target) };
    Ok(Prepared { x, y, x_ticks, x_step, y_ticks, y_step, series, bands, empty, legend, legend_entries })
}

/// Running min/max of finite values.
#[derive(Default)]
struct Extent {
    lo: f64,
    hi: f64,
    any: bool,
}

impl Extent {
    fn add(&mut self, v: f64) {
        if !self.any {
            (self.lo, self.hi, self.any) = (v, v, true);
        } else {
            self.lo = self.lo.min(v);
            self.hi = self.hi.max(v);
        }
    }

    /// The extent widened by `margin` of its span on each side; (0, 1) when empty; a single value
    /// v becomes v ± max(10 % of |v|, 1 when v = 0).
    fn range(&self, margin: f64) -> (f64, f64) {
        if !self.any {
            return (0.0, 1.0);
        }
        let span = self.hi - self.lo;
        if span > 0.0 && span.is_finite() {
            (self.lo - margin * span, self.hi + margin * span)
        } else {
            let half = if self.lo == 0.0 { 1.0 } else { 0.1 * self.lo.abs() };
            (self.lo - half, self.hi + half)
        }
    }
}

fn inside((px, py): (f64, f64), x: (f64, f64), y: (f64, f64)) -> bool {
    px >= x.0 && px <= x.1 && py >= y.0 && py <= y.1
}

/// Maximal runs of consecutive points where both coordinates are finite.
fn finite_runs(xs: &[f64], ys: &[f64]) -> Vec<Points> {
    let mut runs = Vec::new();
    let mut current = Vec::new();
    for (&x, &y) in xs.iter().zip(ys) {
        if x.is_finite() && y.is_finite() {
            current.push((x, y));
        } else if !current.is_empty() {
            runs.push(std::mem::take(&mut current));
        }
    }
    if !current.is_empty() {
        runs.push(current);
    }
    runs
}

/// For a run with non-decreasing x and many more points than pixels, keeps per pixel column the
/// first, lowest, highest and last point (in their order), so peaks survive; other runs unchanged.
fn decimate(run: Points, x: (f64, f64), columns: usize) -> Points {
    let columns = columns.max(10);
    if run.len() <= 4 * columns || run.windows(2).any(|w| w[1].0 < w[0].0) {
        return run;
    }
    let width = (x.1 - x.0) / columns as f64;
    let column = |px: f64| ((px - x.0) / width).floor() as i64;
    let mut out = Vec::with_capacity(4 * columns + 4);
    let mut start = 0;
    while start < run.len() {
        let c = column(run[start].0);
        let mut end = start + 1;
        while end < run.len() && column(run[end].0) == c {
            end += 1;
        }
        let bucket = &run[start..end];
        let (mut lo, mut hi) = (0, 0);
        for (i, p) in bucket.iter().enumerate() {
            if p.1 < bucket[lo].1 {
                lo = i;
            }
            if p.1 > bucket[hi].1 {
                hi = i;
            }
        }
        let mut keep = vec![0, lo, hi, bucket.len() - 1];
        keep.sort_unstable();
        keep.dedup();
        out.extend(keep.into_iter().map(|i| bucket[i]));
        start = end;
    }
    out
}

/// Clips a polyline to the box with Liang–Barsky, returning the visible pieces.
fn clip_polyline(points: &[(f64, f64)], x: (f64, f64), y: (f64, f64)) -> Vec<Points> {
    let mut pieces: Vec<Points> = Vec::new();
    let mut current: Points = Vec::new();
    if points.len() == 1 {
        if inside(points[0], x, y) {
            pieces.push(points.to_vec());
        }
        return pieces;
    }
    for w in points.windows(2) {
        match clip_segment(w[0], w[1], x, y) {
            Some((a, b)) => {
                if current.last() != Some(&a) {
                    if current.len() > 1 {
                        pieces.push(std::mem::take(&mut current));
                    }
                    current.clear();
                    current.push(a);
                }
                current.push(b);
            }
            None => {
                if current.len() > 1 {
                    pieces.push(std::mem::take(&mut current));
                }
                current.clear();
            }
        }
    }
    if current.len() > 1 {
        pieces.push(current);
    }
    pieces
}

fn clip_segment(p: (f64, f64), q: (f64, f64), x: (f64, f64), y: (f64, f64)) -> Option<((f64, f64), (f64, f64))> {
    let (dx, dy) = (q.0 - p.0, q.1 - p.1);
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (denominator, numerator) in [(-dx, p.0 - x.0), (dx, x.1 - p.0), (-dy, p.1 - y.0), (dy, y.1 - p.1)] {
        if denominator == 0.0 {
            if numerator < 0.0 {
                return None;
            }
        } else {
            let t = numerator / denominator;
            if denominator < 0.0 {
                t0 = t0.max(t);
            } else {
                t1 = t1.min(t);
            }
        }
    }
    if t0 > t1 {
        return None;
    }
    let at = |t: f64| {
        if t == 0.0 {
            p
        } else if t == 1.0 {
            q
        } else {
            (p.0 + t * dx, p.1 + t * dy)
        }
    };
    Some((at(t0), at(t1)))
}

/// Polygons of a band: each run of finite points inside the x range, the edges clamped to the
/// y range, upper edge forward and lower edge back. Long monotonic runs keep per pixel column
/// the lowest lower and the highest upper value.
fn band_polygons(
    xs: &[f64],
    lower: &[f64],
    upper: &[f64],
    x: (f64, f64),
    y: (f64, f64),
    columns: usize,
) -> Vec<Points> {
    let mut runs: Vec<Vec<(f64, f64, f64)>> = Vec::new();
    let mut current = Vec::new();
    for ((&px, &l), &u) in xs.iter().zip(lower).zip(upper) {
        if px.is_finite() && l.is_finite() && u.is_finite() && px >= x.0 && px <= x.1 {
            let (l, u) = (l.min(u), l.max(u));
            current.push((px, l.clamp(y.0, y.1), u.clamp(y.0, y.1)));
        } else if !current.is_empty() {
            runs.push(std::mem::take(&mut current));
        }
    }
    if !current.is_empty() {
        runs.push(current);
    }
    let columns = columns.max(10);
    runs.into_iter()
        .map(|run| {
            let run = if run.len() > 4 * columns && run.windows(2).all(|w| w[1].0 >= w[0].0) {
                let width = (x.1 - x.0) / columns as f64;
                let mut out: Vec<(f64, f64, f64)> = Vec::with_capacity(2 * columns + 2);
                let mut last_column = i64::MIN;
                for &(px, l, u) in &run {
                    let c = ((px - x.0) / width).floor() as i64;
                    match out.last_mut() {
                        Some(p) if c == last_column => {
                            p.1 = p.1.min(l);
                            p.2 = p.2.max(u);
                        }
                        _ => out.push((px, l, u)),
                    }
                    last_column = c;
                }
                if let (Some(last), Some(end)) = (out.last_mut(), run.last()) {
                    last.0 = end.0;
                }
                out
            } else {
                run
            };
            run.iter().map(|p| (p.0, p.2)).chain(run.iter().rev().map(|p| (p.0, p.1))).collect()
        })
        .filter(|p: &Points| p.len() >= 2)
        .collect()
}

/// Points standing for the ink of the chart: line vertices plus points between them, and a few
/// points across each band.
fn ink_samples(series: &[PreparedSeries], bands: &[PreparedBand]) -> Points {
    let mut out = Vec::new();
    for s in series {
        for seg in &s.segments {
            for w in seg.windows(2) {
                for k in 0..4 {
                    let t = k as f64 / 4.0;
                    out.push((w[0].0 + t * (w[1].0 - w[0].0), w[0].1 + t * (w[1].1 - w[0].1)));
                }
            }
            if let Some(p) = seg.last() {
                out.push(*p);
            }
        }
        out.extend(&s.markers);
    }
    for b in bands {
        for poly in &b.polygons {
            let n = poly.len() / 2;
            for i in 0..n {
                let (px, u) = poly[i];
                let l = poly[poly.len() - 1 - i].1;
                for k in 0..=4 {
                    out.push((px, l + (u - l) * k as f64 / 4.0));
                }
            }
        }
    }
    out
}

/// The corner (upper right, upper left, lower right, lower left, preferred in that order on ties)
/// whose legend box of `box_w × box_h` (fractions of the plot) covers the fewest samples.
fn best_corner(
    samples: &[(f64, f64)],
    x: (f64, f64),
    y: (f64, f64),
    invert_y: bool,
    box_w: f64,
    box_h: f64,
) -> (SeriesLabelPosition, usize) {
    let mut counts = [0usize; 4];
    for &(px, py) in samples {
        let u = (px - x.0) / (x.1 - x.0);
        let mut v = (py - y.0) / (y.1 - y.0);
        if invert_y {
            v = 1.0 - v;
        }
        let (right, left) = (u >= 1.0 - box_w, u <= box_w);
        let (top, bottom) = (v >= 1.0 - box_h, v <= box_h);
        counts[0] += usize::from(right && top);
        counts[1] += usize::from(left && top);
        counts[2] += usize::from(right && bottom);
        counts[3] += usize::from(left && bottom);
    }
    let positions = [
        SeriesLabelPosition::UpperRight,
        SeriesLabelPosition::UpperLeft,
        SeriesLabelPosition::LowerRight,
        SeriesLabelPosition::LowerLeft,
    ];
    let mut best = 0;
    for i in 1..4 {
        if counts[i] < counts[best] {
            best = i;
        }
    }
    (positions[best].clone(), counts[best])
}

/// A linear f64 axis from `from` to `to` (reversed when `from > to`) with our own tick values.
/// (plotters' `WithKeyPoints<RangedCoordf64>` cannot take a label formatter.)
struct TickedAxis {
    from: f64,
    to: f64,
    ticks: Vec<f64>,
}

impl Ranged for TickedAxis {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;

    fn map(&self, value: &f64, limit: (i32, i32)) -> i32 {
        let fraction = (value - self.from) / (self.to - self.from);
        let pixels = limit.0 as f64 + fraction * (limit.1 - limit.0) as f64;
        // Far-off values (clipped data never needs them) are kept inside i32.
        pixels.round().clamp(-1e6, 1e6) as i32
    }

    fn key_points<Hint: KeyPointHint>(&self, hint: Hint) -> Vec<f64> {
        if hint.weight().allow_light_points() { Vec::new() } else { self.ticks.clone() }
    }

    fn range(&self) -> std::ops::Range<f64> {
        self.from..self.to
    }
}

fn font(size: f64) -> TextStyle<'static> {
    (FAMILY, size).into_font().color(&TEXT)
}

fn draw_chart<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    chart: &Chart,
    prep: &Prepared,
    scale: u32,
) -> Result<(), PlotError> {
    // Every length below is in output pixels times `scale` (2 when a PNG is supersampled).
    let k = scale.max(1);
    let (ki, kf) = (k as i32, k as f64);
    let x_magnitude = prep.x.0.abs().max(prep.x.1.abs());
    let y_magnitude = prep.y.0.abs().max(prep.y.1.abs());
    let x_text = |v: &f64| -> String {
        if chart.x_categories.is_empty() {
            format_tick(*v, prep.x_step, x_magnitude)
        } else {
            let i = v.round();
            if i >= 0.0 && (i as usize) < chart.x_categories.len() {
                chart.x_categories[i as usize].clone()
            } else {
                String::new()
            }
        }
    };
    let y_text = |v: &f64| format_tick(*v, prep.y_step, y_magnitude);

    // Room for the y tick labels: the widest label as the embedded font measures it.
    let tick_font = font(TICK_SIZE * kf);
    let widest = prep
        .y_ticks
        .iter()
        .map(|v| area.estimate_text_size(&y_text(v), &tick_font).map(|(w, _)| w).unwrap_or(0))
        .max()
        .unwrap_or(0);
    let y_area = widest + 16 * k + if chart.y_label.is_empty() { 0 } else { (AXIS_LABEL_SIZE as u32 + 8) * k };
    let x_area =
        (TICK_SIZE as u32 + 12) * k + if chart.x_label.is_empty() { 0 } else { (AXIS_LABEL_SIZE as u32 + 4) * k };

    let mut builder = ChartBuilder::on(area);
    builder.margin_top(12 * k).margin_bottom(8 * k).margin_left(12 * k).margin_right(28 * k);
    if !chart.title.is_empty() {
        builder.caption(&chart.title, font(TITLE_SIZE * kf));
    }
    builder.x_label_area_size(x_area).y_label_area_size(y_area);
    let x_spec = TickedAxis { from: prep.x.0, to: prep.x.1, ticks: prep.x_ticks.clone() };
    let (from, to) = if chart.invert_y { (prep.y.1, prep.y.0) } else { (prep.y.0, prep.y.1) };
    let y_spec = TickedAxis { from, to, ticks: prep.y_ticks.clone() };
    let mut ctx = builder.build_cartesian_2d(x_spec, y_spec).map_err(render_err)?;

    ctx.configure_mesh()
        .x_desc(chart.x_label.as_str())
        .y_desc(chart.y_label.as_str())
        .axis_desc_style(font(AXIS_LABEL_SIZE * kf))
        .label_style(font(TICK_SIZE * kf))
        .x_label_formatter(&x_text)
        .y_label_formatter(&y_text)
        .x_labels(prep.x_ticks.len().max(1))
        .y_labels(prep.y_ticks.len().max(1))
        .set_all_tick_mark_size(5 * k)
        .bold_line_style(GRID.stroke_width(k))
        .light_line_style(TRANSPARENT)
        .axis_style(AXIS.stroke_width(k))
        .draw()
        .map_err(render_err)?;

    for band in &prep.bands {
        let fill = band.color.mix(0.22).filled();
        ctx.draw_series(band.polygons.iter().map(|p| Polygon::new(p.clone(), fill))).map_err(render_err)?;
    }
    for s in &prep.series {
        let line = s.color.stroke_width(2 * k);
        match s.style {
            LineStyle::Solid | LineStyle::LineMarkers => {
                ctx.draw_series(s.segments.iter().map(|seg| PathElement::new(seg.clone(), line)))
                    .map_err(render_err)?;
            }
            LineStyle::Dashed => {
                for seg in &s.segments {
                    ctx.draw_series(DashedLineSeries::new(seg.iter().copied(), 10 * ki, 6 * ki, line))
                        .map_err(render_err)?;
                }
            }
            LineStyle::Dotted => {
                for seg in &s.segments {
                    ctx.draw_series(DashedLineSeries::new(seg.iter().copied(), 2 * ki, 4 * ki, line))
                        .map_err(render_err)?;
                }
            }
            LineStyle::Markers => {}
        }
        if matches!(s.style, LineStyle::Markers | LineStyle::LineMarkers) {
            let fill = s.color.filled();
            ctx.draw_series(s.markers.iter().map(|&p| Circle::new(p, 4 * ki, fill))).map_err(render_err)?;
        }
    }

    // Legend entries: empty series that carry the label and the key glyph.
    if prep.legend_entries > 0 && !prep.empty {
        let path = move |color: RGBColor, a: i32, b: i32| {
            PathElement::new(vec![(a * ki, 0), (b * ki, 0)], color.stroke_width(2 * k))
        };
        for s in prep.series.iter().filter(|s| !s.label.is_empty()) {
            let color = s.color;
            let carrier = ctx.draw_series(std::iter::empty::<Circle<(f64, f64), i32>>()).map_err(render_err)?;
            carrier.label(s.label.as_str());
            match s.style {
                LineStyle::Solid => {
                    carrier.legend(move |(x, y)| EmptyElement::at((x, y)) + path(color, 0, 24));
                }
                LineStyle::Dashed => {
                    carrier.legend(move |(x, y)| EmptyElement::at((x, y)) + path(color, 0, 9) + path(color, 15, 24));
                }
                LineStyle::Dotted => {
                    carrier.legend(move |(x, y)| {
                        EmptyElement::at((x, y))
                            + path(color, 0, 2)
                            + path(color, 6, 8)
                            + path(color, 12, 14)
                            + path(color, 18, 20)
                            + path(color, 24, 26)
                    });
                }
                LineStyle::Markers => {
                    carrier.legend(move |(x, y)| {
                        EmptyElement::at((x, y)) + Circle::new((12 * ki, 0), 4 * ki, color.filled())
                    });
                }
                LineStyle::LineMarkers => {
                    carrier.legend(move |(x, y)| {
                        EmptyElement::at((x, y))
                            + path(color, 0, 24)
                            + Circle::new((12 * ki, 0), 4 * ki, color.filled())
                    });
                }
            }
        }
        for b in prep.bands.iter().filter(|b| !b.label.is_empty()) {
            let color = b.color;
            ctx.draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())
                .map_err(render_err)?
                .label(b.label.as_str())
                .legend(move |(x, y)| {
                    Rectangle::new([(x, y - 7 * ki), (x + 24 * ki, y + 7 * ki)], color.mix(0.3).filled())
                });
        }
        ctx.configure_series_labels()
            .position(prep.legend.clone())
            .margin(12 * k)
            .legend_area_size(32 * k)
            .label_font(font(LEGEND_SIZE * kf))
            .background_style(WHITE.mix(0.92))
            .border_style(LEGEND_BORDER.stroke_width(k))
            .draw()
            .map_err(render_err)?;
    }

    if prep.empty {
        let centre = ((prep.x.0 + prep.x.1) / 2.0, (prep.y.0 + prep.y.1) / 2.0);
        let style = (FAMILY, NOTE_SIZE * kf).into_font().color(&NOTE).pos(Pos::new(HPos::Center, VPos::Center));
        ctx.plotting_area().draw(&Text::new("No data to plot", centre, style)).map_err(render_err)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clipping_cuts_a_line_at_the_frame() {
        // A line from (−1, 0.5) to (2, 0.5) through the unit box keeps exactly x ∈ [0, 1].
        let pieces = clip_polyline(&[(-1.0, 0.5), (2.0, 0.5)], (0.0, 1.0), (0.0, 1.0));
        assert_eq!(pieces, vec![vec![(0.0, 0.5), (1.0, 0.5)]]);
        // A line that leaves and re-enters the box gives two pieces.
        let pieces = clip_polyline(&[(0.1, 0.5), (0.5, 2.0), (0.9, 0.5)], (0.0, 1.0), (0.0, 1.0));
        assert_eq!(pieces.len(), 2);
    }

    #[test]
    fn decimation_keeps_the_peak() {
        let run: Points =
            (0..100_000).map(|i| (i as f64, if i == 54_321 { 10.0 } else { (i as f64 * 0.01).sin() })).collect();
        let out = decimate(run, (0.0, 99_999.0), 500);
        assert!(out.len() <= 4 * 501, "{} points", out.len());
        assert!(out.contains(&(54_321.0, 10.0)));
    }

    #[test]
    fn non_finite_values_split_runs() {
        let runs = finite_runs(&[0.0, 1.0, 2.0, 3.0, 4.0], &[0.0, f64::NAN, 2.0, 3.0, f64::INFINITY]);
        assert_eq!(runs, vec![vec![(0.0, 0.0)], vec![(2.0, 2.0), (3.0, 3.0)]]);
    }
}

//! Backend-independent geometry of a chart: data ranges, ticks, finite line pieces clipped
//! to the axes, band polygons, and the axis type that carries our tick values.

use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint};
use plotters::prelude::*;

use super::draw::{MARGIN_BOTTOM, MARGIN_LEFT, MARGIN_RIGHT, MARGIN_TOP, font};
use super::legend::{self, CLEARANCE, INSET, Ink, LegendLayout, Placement, PxRect};
use super::{AXIS_LABEL_SIZE, TICK_SIZE, TITLE_SIZE};
use crate::chart::{Chart, LineStyle, palette_color};
use crate::error::PlotError;
use crate::ticks::{format_tick, nice_ticks};

/// A polyline or polygon in data coordinates.
pub(super) type Points = Vec<(f64, f64)>;

pub(super) struct PreparedSeries {
    pub(super) label: String,
    pub(super) style: LineStyle,
    pub(super) color: RGBColor,
    /// Finite, clipped pieces of the line.
    pub(super) segments: Vec<Points>,
    /// Finite points inside the axes (for markers).
    pub(super) markers: Points,
}

pub(super) struct PreparedBand {
    pub(super) label: String,
    pub(super) color: RGBColor,
    pub(super) polygons: Vec<Points>,
}

/// Backend-independent geometry of one chart.
pub(super) struct Prepared {
    /// x range (ascending).
    pub(super) x: (f64, f64),
    /// y range (ascending; drawn reversed when the chart inverts y).
    pub(super) y: (f64, f64),
    pub(super) x_ticks: Vec<f64>,
    pub(super) x_step: f64,
    pub(super) y_ticks: Vec<f64>,
    pub(super) y_step: f64,
    pub(super) series: Vec<PreparedSeries>,
    pub(super) bands: Vec<PreparedBand>,
    pub(super) empty: bool,
    /// The legend, when the chart has labelled data.
    pub(super) legend: Option<LegendLayout>,
    /// The plot's frame and the room around it, at scale 1.
    pub(super) frame: Frame,
    /// Pixels the cell grows by, at its bottom, to hold a legend below the plot (0 for a legend
    /// inside the plot): the plot keeps the size it has without a legend.
    pub(super) grow: u32,
}

/// Where the plot sits in its cell, at scale 1 (px): the frame that plotters will draw, the
/// label areas and the room kept below the x axis for a legend.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Frame {
    pub(crate) plot: PxRect,
    pub(crate) x_area: u32,
    pub(crate) y_area: u32,
    pub(crate) reserve: u32,
}

/// The frame of `chart` in a cell of `cell` px with these y ticks and `reserve` px kept below
/// the x axis label: the same arithmetic as plotters' `ChartBuilder` (margins, a caption of
/// text height + 2·min(height/2, 5), the label areas).
fn frame(chart: &Chart, cell: (u32, u32), y: (f64, f64), y_ticks: &[f64], y_step: f64, reserve: u32) -> Frame {
    let tick_font = font(TICK_SIZE);
    let magnitude = y.0.abs().max(y.1.abs());
    let widest = y_ticks
        .iter()
        .map(|v| tick_font.font.box_size(&format_tick(*v, y_step, magnitude)).map(|(w, _)| w).unwrap_or(0))
        .max()
        .unwrap_or(0);
    let y_area = widest + 16 + if chart.y_label.is_empty() { 0 } else { AXIS_LABEL_SIZE as u32 + 8 };
    let x_area = (TICK_SIZE as u32 + 12) + if chart.x_label.is_empty() { 0 } else { AXIS_LABEL_SIZE as u32 + 4 };
    let title = if chart.title.is_empty() {
        0
    } else {
        let h =
            font(title_size(chart, cell.0)).font.box_size(&chart.title).map(|(_, h)| h).unwrap_or(TITLE_SIZE as u32);
        h + 2 * (h / 2).min(5)
    };
    let plot = PxRect {
        x0: (MARGIN_LEFT + y_area) as f64,
        y0: (MARGIN_TOP + title) as f64,
        x1: cell.0.saturating_sub(MARGIN_RIGHT) as f64,
        y1: cell.1.saturating_sub(MARGIN_BOTTOM + reserve + x_area) as f64,
    };
    Frame { plot, x_area, y_area, reserve }
}

/// The title's font size: [`TITLE_SIZE`], smaller (down to 60 %) for a title wider than its cell.
pub(super) fn title_size(chart: &Chart, cell_width: u32) -> f64 {
    let room = cell_width.saturating_sub(24) as f64;
    let width = font(TITLE_SIZE).font.box_size(&chart.title).map(|(w, _)| w as f64).unwrap_or(0.0);
    if width > room && width > 0.0 { (TITLE_SIZE * room / width).max(0.6 * TITLE_SIZE).floor() } else { TITLE_SIZE }
}

/// A data point in pixels of the cell, for a plot frame and the axes' ranges.
pub(crate) fn to_px(p: (f64, f64), x: (f64, f64), y: (f64, f64), plot: PxRect, invert_y: bool) -> (f64, f64) {
    let u = (p.0 - x.0) / (x.1 - x.0);
    let mut v = (p.1 - y.0) / (y.1 - y.0);
    if invert_y {
        v = 1.0 - v;
    }
    (plot.x0 + u * plot.width(), plot.y1 - v * plot.height())
}

/// The ink of the series and bands in pixels.
pub(crate) fn ink(
    series: &[PreparedSeries],
    bands: &[PreparedBand],
    x: (f64, f64),
    y: (f64, f64),
    plot: PxRect,
    invert_y: bool,
) -> Ink {
    let map = |pts: &Points| pts.iter().map(|&p| to_px(p, x, y, plot, invert_y)).collect::<Points>();
    Ink {
        segments: series.iter().flat_map(|s| s.segments.iter().map(map)).collect(),
        markers: series.iter().flat_map(|s| map(&s.markers)).collect(),
        polygons: bands.iter().flat_map(|b| b.polygons.iter().map(map)).collect(),
    }
}

pub(super) fn rgb((r, g, b): (u8, u8, u8)) -> RGBColor {
    RGBColor(r, g, b)
}

/// Approximate plotting-area size of a chart in a cell, px (the label areas and title removed).
fn plot_area_px(chart: &Chart, cell: (u32, u32)) -> (f64, f64) {
    let title = if chart.title.is_empty() { 0.0 } else { 40.0 };
    ((cell.0 as f64 - 120.0).max(50.0), (cell.1 as f64 - 90.0 - title).max(50.0))
}

/// The geometry of `chart` drawn in a cell of `cell` px.
pub(super) fn prepare(chart: &Chart, cell: (u32, u32)) -> Result<Prepared, PlotError> {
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
        markers_present |= s.style.has_markers();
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
        let markers = if s.style.has_markers() {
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

    let x_target = ((plot_w / 95.0) as usize).clamp(3, 10);
    let y_target = ((plot_h / 55.0) as usize).clamp(3, 7);
    let (x_ticks, x_step) = if empty && user_x.is_none() {
        (Vec::new(), 0.0)
    } else if categorical {
        ((0..chart.x_categories.len()).map(|i| i as f64).filter(|v| *v >= x.0 && *v <= x.1).collect(), 1.0)
    } else {
        nice_ticks(x.0, x.1, x_target)
    };
    let y_ticks_of =
        |y: (f64, f64)| if empty && user_y.is_none() { (Vec::new(), 0.0) } else { nice_ticks(y.0, y.1, y_target) };
    let (mut y_ticks, mut y_step) = y_ticks_of(y);
    let mut fr = frame(chart, cell, y, &y_ticks, y_step, 0);

    // Legend: a free place inside the plot, found from the data's pixels; else headroom
    // above the data (automatic y only, for a legend of at most 35 % of the plot's height);
    // else a block of columns below the plot.
    let entries = if empty { Vec::new() } else { legend::entries(&series, &bands) };
    let mut legend = None;
    let mut grow = 0;
    if !entries.is_empty() {
        let cell_f = (cell.0 as f64, cell.1 as f64);
        let column_width = legend::column_width(&entries);
        let mut layout = LegendLayout { entries, columns: 1, column_width, placement: Placement::UpperRight };
        let found = legend::free_place(&layout, &ink(&series, &bands, x, y, fr.plot, chart.invert_y), fr.plot, cell_f);
        if let Some(p) = found {
            layout.placement = p;
        } else {
            let (_, h) = layout.size();
            let mut placed = false;
            if user_y.is_none() && h + 2.0 * INSET <= 0.35 * fr.plot.height() {
                let keep = (fr.plot.height() - h - INSET - 2.0 * CLEARANCE - 6.0) / fr.plot.height();
                let stretched = (y.1 - y.0) / keep;
                let y2 = if chart.invert_y { (y.1 - stretched, y.1) } else { (y.0, y.0 + stretched) };
                let (t2, s2) = y_ticks_of(y2);
                let fr2 = frame(chart, cell, y2, &t2, s2, 0);
                let ink2 = ink(&series, &bands, x, y2, fr2.plot, chart.invert_y);
                if let Some(p) = legend::free_place(&layout, &ink2, fr2.plot, cell_f) {
                    layout.placement = p;
                    (y, y_ticks, y_step, fr) = (y2, t2, s2, fr2);
                    placed = true;
                }
            }
            if !placed {
                let n = layout.entries.len();
                let room = (cell_f.0 - 2.0 * MARGIN_LEFT as f64 - 14.0).max(column_width);
                layout.columns = ((room / column_width).floor() as usize).clamp(1, n.min(4));
                layout.placement = Placement::Below;
                let reserve = (layout.size().1 + 6.0).ceil() as u32;
                fr = frame(chart, (cell.0, cell.1 + reserve), y, &y_ticks, y_step, reserve);
                grow = reserve;
            }
        }
        legend = Some(layout);
    }
    Ok(Prepared { x, y, x_ticks, x_step, y_ticks, y_step, series, bands, empty, legend, frame: fr, grow })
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

/// A linear f64 axis from `from` to `to` (reversed when `from > to`) with our own tick values.
/// (plotters' `WithKeyPoints<RangedCoordf64>` cannot take a label formatter.)
pub(super) struct TickedAxis {
    pub(super) from: f64,
    pub(super) to: f64,
    pub(super) ticks: Vec<f64>,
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

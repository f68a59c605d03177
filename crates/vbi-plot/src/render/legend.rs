//! The legend: where it goes (a free place inside the plot, found from the data's pixels,
//! else headroom above the data, else a block below the plot) and how it is drawn.
//!
//! Every length here is in output pixels at scale 1, relative to the chart's cell; the
//! drawing multiplies by the supersampling factor.

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::draw::font;
use super::geometry::{Points, PreparedBand, PreparedSeries};
use super::{LEGEND_BORDER, LEGEND_SIZE, render_err};
use crate::chart::LineStyle;
use crate::error::PlotError;

/// A rectangle in pixels: x grows to the right, y downwards.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct PxRect {
    pub(crate) x0: f64,
    pub(crate) y0: f64,
    pub(crate) x1: f64,
    pub(crate) y1: f64,
}

impl PxRect {
    pub(crate) fn width(&self) -> f64 {
        self.x1 - self.x0
    }

    pub(crate) fn height(&self) -> f64 {
        self.y1 - self.y0
    }

    pub(crate) fn expand(&self, d: f64) -> PxRect {
        PxRect { x0: self.x0 - d, y0: self.y0 - d, x1: self.x1 + d, y1: self.y1 + d }
    }

    pub(crate) fn contains(&self, (x, y): (f64, f64)) -> bool {
        x >= self.x0 && x <= self.x1 && y >= self.y0 && y <= self.y1
    }

    /// Whether the segment from `p` to `q` passes through the rectangle (Liang–Barsky).
    pub(crate) fn hits_segment(&self, p: (f64, f64), q: (f64, f64)) -> bool {
        let (dx, dy) = (q.0 - p.0, q.1 - p.1);
        let (mut t0, mut t1) = (0.0f64, 1.0f64);
        for (den, num) in [(-dx, p.0 - self.x0), (dx, self.x1 - p.0), (-dy, p.1 - self.y0), (dy, self.y1 - p.1)] {
            if den == 0.0 {
                if num < 0.0 {
                    return false;
                }
            } else {
                let t = num / den;
                if den < 0.0 {
                    t0 = t0.max(t);
                } else {
                    t1 = t1.min(t);
                }
            }
        }
        t0 <= t1
    }
}

/// What a legend entry's key shows.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Glyph {
    /// A line (with markers for the marker styles), over the shaded swatch of the band of
    /// the same colour when that band has no entry of its own.
    Line { color: RGBColor, style: LineStyle, swatch: bool },
    /// A band's shaded swatch with its outline.
    Swatch { color: RGBColor },
}

/// One entry: its key and its text.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct LegendEntry {
    pub(crate) label: String,
    pub(crate) glyph: Glyph,
}

/// Where the legend box sits.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Placement {
    UpperRight,
    UpperLeft,
    LowerRight,
    LowerLeft,
    UpperCentre,
    LowerCentre,
    /// Below the x axis label, outside the plot (the image grows to hold it).
    Below,
}

/// The inside places, in order of preference.
pub(crate) const INSIDE: [Placement; 6] = [
    Placement::UpperRight,
    Placement::UpperLeft,
    Placement::LowerRight,
    Placement::LowerLeft,
    Placement::UpperCentre,
    Placement::LowerCentre,
];

/// The legend's entries, their layout in columns and its place.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct LegendLayout {
    pub(crate) entries: Vec<LegendEntry>,
    pub(crate) columns: usize,
    pub(crate) column_width: f64,
    pub(crate) placement: Placement,
}

/// Height of one legend row, px.
pub(crate) const ROW: f64 = 22.0;
/// Padding inside the box, px.
const PAD: f64 = 7.0;
/// Length of a key, px.
const KEY: f64 = 28.0;
/// Gap between key and text, px.
const GAP: f64 = 8.0;
/// Distance from the plot's frame of a legend inside it, px.
pub(crate) const INSET: f64 = 10.0;
/// Room kept free around the legend box when it is checked against the data, px.
pub(crate) const CLEARANCE: f64 = 4.0;

impl LegendLayout {
    pub(crate) fn rows(&self) -> usize {
        self.entries.len().div_ceil(self.columns.max(1))
    }

    /// Width and height of the box, px.
    pub(crate) fn size(&self) -> (f64, f64) {
        (self.columns as f64 * self.column_width + 2.0 * PAD, self.rows() as f64 * ROW + 2.0 * PAD)
    }

    /// The box, for a plot frame `plot` in a cell of `cell` px.
    pub(crate) fn rect(&self, plot: PxRect, cell: (f64, f64)) -> PxRect {
        let (w, h) = self.size();
        let (left, right, centre) = (plot.x0 + INSET, plot.x1 - INSET - w, plot.x0 + (plot.width() - w) / 2.0);
        let (top, bottom) = (plot.y0 + INSET, plot.y1 - INSET - h);
        let (x0, y0) = match self.placement {
            Placement::UpperRight => (right, top),
            Placement::UpperLeft => (left, top),
            Placement::LowerRight => (right, bottom),
            Placement::LowerLeft => (left, bottom),
            Placement::UpperCentre => (centre, top),
            Placement::LowerCentre => (centre, bottom),
            Placement::Below => (centre.max(4.0), cell.1 - super::draw::MARGIN_BOTTOM as f64 - h),
        };
        PxRect { x0, y0, x1: x0 + w, y1: y0 + h }
    }
}

/// The entries of a chart: each labelled series, then each labelled band. A band without a
/// label shows as the swatch behind the key of the labelled series of its colour.
pub(crate) fn entries(series: &[PreparedSeries], bands: &[PreparedBand]) -> Vec<LegendEntry> {
    let mut out = Vec::new();
    // Unlabelled bands, each given to the first labelled series of its colour that has none yet.
    let mut unclaimed: Vec<RGBColor> =
        bands.iter().filter(|b| b.label.is_empty() && !b.polygons.is_empty()).map(|b| b.color).collect();
    for s in series.iter().filter(|s| !s.label.is_empty()) {
        let swatch = match unclaimed.iter().position(|&c| c == s.color) {
            Some(i) => {
                unclaimed.remove(i);
                true
            }
            None => false,
        };
        out.push(LegendEntry { label: s.label.clone(), glyph: Glyph::Line { color: s.color, style: s.style, swatch } });
    }
    for b in bands.iter().filter(|b| !b.label.is_empty()) {
        out.push(LegendEntry { label: b.label.clone(), glyph: Glyph::Swatch { color: b.color } });
    }
    out
}

/// Width of one column: the widest entry, px.
pub(crate) fn column_width(entries: &[LegendEntry]) -> f64 {
    let text = font(LEGEND_SIZE);
    entries
        .iter()
        .map(|e| {
            let w = text.font.box_size(&e.label).map(|(w, _)| w as f64).unwrap_or(e.label.chars().count() as f64 * 9.0);
            KEY + GAP + w + 14.0
        })
        .fold(0.0, f64::max)
}

/// The data's ink in pixels, for the checks: line pieces, marker discs and band polygons.
pub(crate) struct Ink {
    pub(crate) segments: Vec<Points>,
    pub(crate) markers: Points,
    pub(crate) polygons: Vec<Points>,
}

/// Radius of a marker disc, px.
pub(crate) const MARKER_RADIUS: f64 = 4.0;

impl Ink {
    /// Whether any ink falls inside `r`.
    pub(crate) fn covers(&self, r: PxRect) -> bool {
        if self
            .segments
            .iter()
            .any(|s| s.windows(2).any(|w| r.hits_segment(w[0], w[1])) || (s.len() == 1 && r.contains(s[0])))
        {
            return true;
        }
        let disc = r.expand(MARKER_RADIUS);
        if self.markers.iter().any(|&p| disc.contains(p)) {
            return true;
        }
        self.polygons.iter().any(|poly| {
            let n = poly.len();
            (0..n).any(|i| r.hits_segment(poly[i], poly[(i + 1) % n]))
                || inside_polygon(poly, ((r.x0 + r.x1) / 2.0, (r.y0 + r.y1) / 2.0))
        })
    }
}

/// Even-odd rule.
fn inside_polygon(poly: &[(f64, f64)], (x, y): (f64, f64)) -> bool {
    let mut inside = false;
    let n = poly.len();
    for i in 0..n {
        let (a, b) = (poly[i], poly[(i + n - 1) % n]);
        if (a.1 > y) != (b.1 > y) && x < (b.0 - a.0) * (y - a.1) / (b.1 - a.1) + a.0 {
            inside = !inside;
        }
    }
    inside
}

/// The first inside place (in [`INSIDE`] order) whose box, with [`CLEARANCE`], covers no ink.
pub(crate) fn free_place(layout: &LegendLayout, ink: &Ink, plot: PxRect, cell: (f64, f64)) -> Option<Placement> {
    INSIDE.into_iter().find(|&p| {
        let candidate = LegendLayout { placement: p, ..layout.clone() };
        let r = candidate.rect(plot, cell);
        r.x0 >= plot.x0 && r.x1 <= plot.x1 && r.y0 >= plot.y0 && r.y1 <= plot.y1 && !ink.covers(r.expand(CLEARANCE))
    })
}

/// Draws the legend box and its entries onto the cell `area`, in `rect` (scale-1 px);
/// lengths times `k`.
pub(super) fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    legend: &LegendLayout,
    rect: PxRect,
    k: u32,
) -> Result<(), PlotError> {
    let kf = k as f64;
    let px = |x: f64, y: f64| ((x * kf).round() as i32, (y * kf).round() as i32);
    area.draw(&Rectangle::new([px(rect.x0, rect.y0), px(rect.x1, rect.y1)], WHITE.mix(0.92).filled()))
        .map_err(render_err)?;
    area.draw(&Rectangle::new([px(rect.x0, rect.y0), px(rect.x1, rect.y1)], LEGEND_BORDER.stroke_width(k)))
        .map_err(render_err)?;
    let rows = legend.rows();
    let text = font(LEGEND_SIZE * kf).pos(Pos::new(HPos::Left, VPos::Center));
    for (i, entry) in legend.entries.iter().enumerate() {
        let (row, column) = if legend.columns <= 1 { (i, 0) } else { (i / legend.columns, i % legend.columns) };
        let _ = rows;
        let x = rect.x0 + PAD + 4.0 + column as f64 * legend.column_width;
        let y = rect.y0 + PAD + (row as f64 + 0.5) * ROW;
        let line = |color: RGBColor, a: f64, b: f64| {
            PathElement::new(vec![px(x + a, y), px(x + b, y)], color.stroke_width(2 * k))
        };
        match &entry.glyph {
            Glyph::Swatch { color } => {
                swatch(area, *color, px(x, y - 7.0), px(x + KEY, y + 7.0), k)?;
            }
            Glyph::Line { color, style, swatch: with_swatch } => {
                let color = *color;
                if *with_swatch {
                    swatch(area, color, px(x, y - 7.0), px(x + KEY, y + 7.0), k)?;
                }
                let pieces: Vec<(f64, f64)> = match style {
                    LineStyle::Solid | LineStyle::LineMarkers => vec![(0.0, KEY)],
                    LineStyle::Dashed => vec![(0.0, 10.0), (16.0, 26.0)],
                    LineStyle::Dotted => (0..6).map(|j| (j as f64 * 5.5, j as f64 * 5.5 + 2.0)).collect(),
                    // The marker sits in the middle: a dash on each side, apart from it.
                    LineStyle::DashedMarkers | LineStyle::DashedHollowMarkers => vec![(0.0, 6.0), (22.0, 28.0)],
                    LineStyle::DottedMarkers => vec![(0.0, 2.0), (4.5, 6.5), (21.5, 23.5), (26.0, 28.0)],
                    LineStyle::Markers | LineStyle::HollowMarkers => Vec::new(),
                };
                for (a, b) in pieces {
                    area.draw(&line(color, a, b)).map_err(render_err)?;
                }
                let centre = px(x + KEY / 2.0, y);
                let radius = (MARKER_RADIUS * kf) as i32;
                if style.is_hollow() {
                    area.draw(&Circle::new(centre, radius, WHITE.filled())).map_err(render_err)?;
                    area.draw(&Circle::new(centre, radius, color.stroke_width(2 * k))).map_err(render_err)?;
                } else if style.has_markers() {
                    area.draw(&Circle::new(centre, radius, color.filled())).map_err(render_err)?;
                }
            }
        }
        area.draw(&Text::new(entry.label.as_str(), px(x + KEY + GAP, y), text.clone())).map_err(render_err)?;
    }
    Ok(())
}

fn swatch<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    color: RGBColor,
    a: (i32, i32),
    b: (i32, i32),
    k: u32,
) -> Result<(), PlotError> {
    area.draw(&Rectangle::new([a, b], super::draw::band_fill(color).filled())).map_err(render_err)?;
    area.draw(&Rectangle::new([a, b], color.stroke_width(k))).map_err(render_err)?;
    Ok(())
}

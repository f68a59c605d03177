//! The legend: the corner where it hides the least data, and its entries.

use plotters::prelude::*;

use super::draw::{Axes, font};
use super::geometry::{Points, Prepared, PreparedBand, PreparedSeries};
use super::{LEGEND_BORDER, LEGEND_SIZE, render_err};
use crate::chart::LineStyle;
use crate::error::PlotError;

/// What the legend's placement needs to know of the chart.
pub(super) struct LegendRoom {
    /// Plotting-area size, px.
    pub plot: (f64, f64),
    /// The chart has no data (no legend then).
    pub empty: bool,
    /// The y range is automatic (so it may be stretched to make room).
    pub auto_y: bool,
    /// y is drawn downwards.
    pub invert_y: bool,
}

/// The legend's corner and its number of entries: the corner that hides the least ink;
/// with an automatic y range, `y` is stretched to make headroom above the data when every
/// corner is taken.
pub(super) fn place_legend(
    series: &[PreparedSeries],
    bands: &[PreparedBand],
    x: (f64, f64),
    y: &mut (f64, f64),
    room: LegendRoom,
) -> (SeriesLabelPosition, usize) {
    let labels: Vec<&str> = series
        .iter()
        .map(|s| s.label.as_str())
        .chain(bands.iter().map(|b| b.label.as_str()))
        .filter(|l| !l.is_empty())
        .collect();
    let legend_entries = labels.len();
    let mut legend = SeriesLabelPosition::UpperRight;
    if legend_entries > 0 && !room.empty {
        let longest = labels.iter().map(|l| l.chars().count()).max().unwrap_or(0) as f64;
        let box_w = ((longest * 9.5 + 64.0) / room.plot.0).min(1.0);
        let box_h = ((legend_entries as f64 * 24.0 + 22.0) / room.plot.1).min(1.0);
        let samples = ink_samples(series, bands);
        let (best, count) = best_corner(&samples, x, *y, room.invert_y, box_w, box_h);
        legend = best.clone();
        if count > 0 && room.auto_y && box_h < 0.4 {
            // Stretch the far end of the y axis so the data fill only the part below the legend.
            let span = y.1 - y.0;
            let stretched = span / (1.0 - box_h - 0.02);
            if room.invert_y {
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

    (legend, legend_entries)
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

/// Draws the legend: empty series that carry the label and the key glyph, then the box in
/// the prepared corner. Lengths are in output pixels times `k`.
pub(super) fn draw_legend<'a, DB: DrawingBackend + 'a>(
    ctx: &mut Axes<'a, DB>,
    prep: &Prepared,
    k: u32,
) -> Result<(), PlotError> {
    let (ki, kf) = (k as i32, k as f64);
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
                carrier
                    .legend(move |(x, y)| EmptyElement::at((x, y)) + Circle::new((12 * ki, 0), 4 * ki, color.filled()));
            }
            LineStyle::LineMarkers => {
                carrier.legend(move |(x, y)| {
                    EmptyElement::at((x, y)) + path(color, 0, 24) + Circle::new((12 * ki, 0), 4 * ki, color.filled())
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
    Ok(())
}

//! Drawing one prepared chart: axes, grid and tick labels, then the data, the legend and
//! the note of an empty chart.

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::geometry::{Prepared, TickedAxis};
use super::legend::{PxRect, draw_legend};
use super::{AXIS, AXIS_LABEL_SIZE, FAMILY, GRID, NOTE, NOTE_SIZE, TEXT, TICK_SIZE, render_err};
use crate::chart::{Chart, LineStyle};
use crate::error::PlotError;
use crate::ticks::format_tick;

/// Margins of a chart in its cell, px at scale 1.
pub(super) const MARGIN_TOP: u32 = 12;
pub(super) const MARGIN_BOTTOM: u32 = 8;
pub(super) const MARGIN_LEFT: u32 = 12;
pub(super) const MARGIN_RIGHT: u32 = 28;
/// Strength of a band's fill: its colour mixed with white in this proportion.
pub(super) const BAND_OPACITY: f64 = 0.22;

/// A band's fill: its colour mixed with white, opaque. Where bands overlap, the one drawn
/// last hides the others' fill instead of mixing with it, so no colour appears that the
/// legend does not show (issue 27: two translucent bands made a brown that no key had);
/// the hidden band's extent stays visible through its outline.
pub(super) fn band_fill(color: RGBColor) -> RGBColor {
    let tint = |c: u8| (255.0 - BAND_OPACITY * (255.0 - f64::from(c))).round() as u8;
    RGBColor(tint(color.0), tint(color.1), tint(color.2))
}

/// The area of a band's polygons, in the chart's data units: the bands are drawn widest first, so that a
/// narrower band lies on top of a wider one and is never hidden by it.
fn band_area(polygons: &[super::geometry::Points]) -> f64 {
    polygons
        .iter()
        .map(|p| {
            let twice: f64 = (0..p.len())
                .map(|i| {
                    let (a, b) = (p[i], p[(i + 1) % p.len()]);
                    a.0 * b.1 - b.0 * a.1
                })
                .sum();
            twice.abs() / 2.0
        })
        .sum()
}

/// Where the plot and its legend were drawn in the cell, px at scale 1.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Drawn {
    pub(crate) plot: PxRect,
    pub(crate) legend: Option<PxRect>,
}

/// The chart's coordinate system, as plotters builds it.
pub(super) type Axes<'a, DB> = ChartContext<'a, DB, Cartesian2d<TickedAxis, TickedAxis>>;

/// Text of `size` (plotters units) in the embedded font.
pub(super) fn font(size: f64) -> TextStyle<'static> {
    (FAMILY, size).into_font().color(&TEXT)
}

/// Draws one chart onto `area`: the axes and grid, the data, the legend, and the note of an
/// empty chart.
pub(super) fn draw_chart<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    chart: &Chart,
    prep: &Prepared,
    scale: u32,
) -> Result<Drawn, PlotError> {
    // Every length below is in output pixels times `scale` (2 when a PNG is supersampled).
    let k = scale.max(1);
    let kf = k as f64;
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

    let mut builder = ChartBuilder::on(area);
    builder
        .margin_top(MARGIN_TOP * k)
        .margin_bottom((MARGIN_BOTTOM + prep.frame.reserve) * k)
        .margin_left(MARGIN_LEFT * k)
        .margin_right(MARGIN_RIGHT * k);
    if !chart.title.is_empty() {
        builder.caption(&chart.title, font(super::geometry::title_size(chart, area.dim_in_pixel().0 / k) * kf));
    }
    builder.x_label_area_size(prep.frame.x_area * k).y_label_area_size(prep.frame.y_area * k);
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

    draw_data(&mut ctx, prep, k)?;

    // The frame as drawn, relative to the cell, at scale 1.
    let (xs, ys) = ctx.plotting_area().get_pixel_range();
    let (bx, by) = area.get_base_pixel();
    let plot = PxRect {
        x0: (xs.start - bx) as f64 / kf,
        y0: (ys.start - by) as f64 / kf,
        x1: (xs.end - bx) as f64 / kf,
        y1: (ys.end - by) as f64 / kf,
    };
    let (w, h) = area.dim_in_pixel();
    let mut legend_rect = None;
    if let Some(legend) = &prep.legend {
        let rect = legend.rect(plot, (w as f64 / kf, h as f64 / kf));
        draw_legend(area, legend, rect, k)?;
        legend_rect = Some(rect);
    }

    if prep.empty {
        draw_note(&ctx, prep, k)?;
    }
    Ok(Drawn { plot, legend: legend_rect })
}

/// Draws the bands, then the series' lines and markers. Lengths are in output pixels
/// times `k`.
fn draw_data<'a, DB: DrawingBackend + 'a>(ctx: &mut Axes<'a, DB>, prep: &Prepared, k: u32) -> Result<(), PlotError> {
    let ki = k as i32;
    let mut widest_first: Vec<_> = prep.bands.iter().map(|b| (band_area(&b.polygons), b)).collect();
    widest_first.sort_by(|a, b| b.0.total_cmp(&a.0));
    for (_, band) in widest_first {
        let fill = band_fill(band.color).filled();
        ctx.draw_series(band.polygons.iter().map(|p| Polygon::new(p.clone(), fill))).map_err(render_err)?;
    }
    // Each band's outline, over all fills: where bands overlap, each edge stays visible in
    // its own colour.
    for band in &prep.bands {
        let edge = band.color.mix(0.75).stroke_width(k);
        ctx.draw_series(band.polygons.iter().map(|p| {
            let mut closed = p.clone();
            if let Some(&first) = p.first() {
                closed.push(first);
            }
            PathElement::new(closed, edge)
        }))
        .map_err(render_err)?;
    }
    for s in &prep.series {
        let line = s.color.stroke_width(2 * k);
        match s.style {
            LineStyle::Solid | LineStyle::LineMarkers => {
                ctx.draw_series(s.segments.iter().map(|seg| PathElement::new(seg.clone(), line)))
                    .map_err(render_err)?;
            }
            LineStyle::Dashed | LineStyle::DashedMarkers | LineStyle::DashedHollowMarkers => {
                for seg in &s.segments {
                    ctx.draw_series(DashedLineSeries::new(seg.iter().copied(), 10 * ki, 6 * ki, line))
                        .map_err(render_err)?;
                }
            }
            LineStyle::Dotted | LineStyle::DottedMarkers => {
                for seg in &s.segments {
                    ctx.draw_series(DashedLineSeries::new(seg.iter().copied(), 2 * ki, 4 * ki, line))
                        .map_err(render_err)?;
                }
            }
            LineStyle::Markers | LineStyle::HollowMarkers => {}
        }
        if s.style.is_hollow() {
            let ring = s.color.stroke_width(2 * k);
            ctx.draw_series(s.markers.iter().map(|&p| Circle::new(p, 4 * ki, WHITE.filled()))).map_err(render_err)?;
            ctx.draw_series(s.markers.iter().map(|&p| Circle::new(p, 4 * ki, ring))).map_err(render_err)?;
        } else if s.style.has_markers() {
            let fill = s.color.filled();
            ctx.draw_series(s.markers.iter().map(|&p| Circle::new(p, 4 * ki, fill))).map_err(render_err)?;
        }
    }
    Ok(())
}

/// The "No data to plot" note in the middle of an empty chart.
fn draw_note<'a, DB: DrawingBackend + 'a>(ctx: &Axes<'a, DB>, prep: &Prepared, k: u32) -> Result<(), PlotError> {
    let kf = k as f64;
    let centre = ((prep.x.0 + prep.x.1) / 2.0, (prep.y.0 + prep.y.1) / 2.0);
    let style = (FAMILY, NOTE_SIZE * kf).into_font().color(&NOTE).pos(Pos::new(HPos::Center, VPos::Center));
    ctx.plotting_area().draw(&Text::new("No data to plot", centre, style)).map_err(render_err)?;
    Ok(())
}

//! Drawing one prepared chart: axes, grid and tick labels, then the data, the legend and
//! the note of an empty chart.

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::geometry::{Prepared, TickedAxis};
use super::legend::draw_legend;
use super::{AXIS, AXIS_LABEL_SIZE, FAMILY, GRID, NOTE, NOTE_SIZE, TEXT, TICK_SIZE, TITLE_SIZE, render_err};
use crate::chart::{Chart, LineStyle};
use crate::error::PlotError;
use crate::ticks::format_tick;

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
) -> Result<(), PlotError> {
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

    draw_data(&mut ctx, prep, k)?;

    if prep.legend_entries > 0 && !prep.empty {
        draw_legend(&mut ctx, prep, k)?;
    }

    if prep.empty {
        draw_note(&ctx, prep, k)?;
    }
    Ok(())
}

/// Draws the bands, then the series' lines and markers. Lengths are in output pixels
/// times `k`.
fn draw_data<'a, DB: DrawingBackend + 'a>(ctx: &mut Axes<'a, DB>, prep: &Prepared, k: u32) -> Result<(), PlotError> {
    let ki = k as i32;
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

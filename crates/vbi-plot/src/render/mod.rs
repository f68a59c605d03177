//! Drawing a [`Chart`] with plotters onto an SVG string or a PNG image.
//!
//! The chart is first turned into backend-independent geometry ([`Prepared`]: ranges, ticks,
//! finite line segments clipped to the axes, band polygons, the legend's place), then drawn by one
//! generic function, so SVG and PNG look the same.

//!
//! - `geometry`: the prepared geometry, its ranges, ticks, clipping and decimation, and the
//!   tick-labelled axis;
//! - `legend`: where the legend goes and how it is drawn;
//! - `draw`: one chart onto a drawing area (mesh, data, legend, note);
//! - `png`: supersampling and PNG encoding.

mod draw;
mod geometry;
mod legend;
mod png;

use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::prelude::*;

use self::draw::draw_chart;
use self::geometry::{Prepared, prepare};
use self::png::{downsample, encode_png};
use crate::chart::Chart;
use crate::error::PlotError;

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
        plotters::style::register_font(FAMILY, FontStyle::Normal, include_bytes!("../../assets/DejaVuSans.ttf"))
            .map_err(|_| "the embedded font DejaVuSans.ttf could not be parsed".to_string())
    })
    .clone()
    .map_err(PlotError::Render)
}

fn render_err<E: std::fmt::Display>(e: E) -> PlotError {
    PlotError::Render(e.to_string())
}

/// Renders a chart as an SVG document (text in the viewer's sans-serif font), `chart.width ×
/// chart.height` px, taller by the legend's height when the legend goes below the plot.
pub fn render_svg(chart: &Chart) -> Result<String, PlotError> {
    render_grid_svg(std::slice::from_ref(chart), 1)
}

/// Renders a chart as PNG-encoded bytes of `chart.width × chart.height` pixels, 8-bit RGB (taller
/// by the legend's height when the legend goes below the plot).
pub fn render_png(chart: &Chart) -> Result<Vec<u8>, PlotError> {
    render_grid_png(std::slice::from_ref(chart), 1)
}

/// Renders charts as panels of one SVG, `columns` per row, in row-major order. Each panel is as
/// large as the largest chart. No charts give one empty panel with a note.
pub fn render_grid_svg(charts: &[Chart], columns: usize) -> Result<String, PlotError> {
    ensure_font()?;
    let (panels, size, prepared) = laid_out(charts, columns)?;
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
    let (panels, size, prepared) = laid_out(charts, columns)?;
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

/// The panels, the image size and the panels' geometry.
type LaidOut = (Vec<Chart>, (u32, u32), Vec<Prepared>);

/// The panels, the image size and their geometry. A panel whose legend goes below its plot
/// makes every cell taller by the largest such legend; the other panels keep the extra room
/// below their x axis, so every plot keeps the height it has without a legend.
fn laid_out(charts: &[Chart], columns: usize) -> Result<LaidOut, PlotError> {
    let (panels, size, cell) = grid_layout(charts, columns)?;
    let mut prepared = prepare_all(&panels, cell)?;
    let grow = prepared.iter().map(|p| p.grow).max().unwrap_or(0);
    for p in &mut prepared {
        p.frame.reserve += grow - p.grow;
    }
    let rows = size.1 / cell.1.max(1);
    let size = (size.0, size.1 + rows * grow);
    if size.1 > MAX_SIDE {
        return Err(PlotError::InvalidChart {
            chart: panels.first().map(|c| c.title.clone()).unwrap_or_default(),
            reason: format!("{} px high with its legend, larger than {MAX_SIDE} px", size.1),
        });
    }
    Ok((panels, size, prepared))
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

#[cfg(test)]
mod tests {
    //! The legend against the data, measured in the pixels that are drawn (issue 15: legends
    //! hid the peak of Fig. 9(b), the six curves of Fig. 12 over braking positions 0–0.4 and
    //! the falling branches of Figs. 6 and 7).

    use super::draw::Drawn;
    use super::geometry::ink;
    use super::legend::Placement;
    use super::*;
    use crate::chart::{Band, LineStyle, Series};

    /// The geometry of one chart and where it was drawn (SVG, scale 1).
    fn drawn(chart: &Chart) -> (Prepared, Drawn, (u32, u32)) {
        ensure_font().unwrap();
        let (panels, size, prepared) = laid_out(std::slice::from_ref(chart), 1).unwrap();
        let mut svg = String::new();
        let drawn = {
            let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
            root.fill(&WHITE).unwrap();
            draw_chart(&root, &panels[0], &prepared[0], 1).unwrap()
        };
        (prepared.into_iter().next().unwrap(), drawn, size)
    }

    /// The legend lies inside the image and covers no plotted point, line, marker or band; the
    /// frame predicted for the placement is the one plotters drew. Returns the placement.
    fn assert_legend_clear(chart: &Chart) -> Placement {
        let (prep, drawn, size) = drawn(chart);
        assert_eq!(drawn.plot, prep.frame.plot, "{}: the frame drawn is not the one predicted", chart.title);
        let legend = drawn.legend.expect("a legend");
        let ink = ink(&prep.series, &prep.bands, prep.x, prep.y, drawn.plot, chart.invert_y);
        assert!(!ink.covers(legend), "{}: the legend {legend:?} covers data", chart.title);
        assert!(
            legend.x0 >= 0.0 && legend.y0 >= 0.0 && legend.x1 <= size.0 as f64 && legend.y1 <= size.1 as f64,
            "{}: legend {legend:?} outside the {size:?} image",
            chart.title
        );
        prep.legend.unwrap().placement
    }

    fn xs(n: usize, to: f64) -> Vec<f64> {
        (0..n).map(|i| to * i as f64 / (n - 1) as f64).collect()
    }

    /// Two deflection curves with a peak in the middle, bands around their means, and the
    /// report's four-entry legend, as in Fig. 9(b).
    fn peaked() -> Chart {
        let x = xs(800, 64.0);
        let mut chart = Chart::new("Fig. 9(b)-like", "front-axle position (m)", "deflection (mm)");
        for k in 0..2 {
            let mean: Vec<f64> = x.iter().map(|v| 8.0 * (-(v - 32.0f64).powi(2) / 120.0).exp() - 2.0).collect();
            let sample: Vec<f64> = x.iter().zip(&mean).map(|(v, m)| m + 0.8 * (v * (1.3 + k as f64)).sin()).collect();
            chart.bands.push(Band::around("", x.clone(), &mean, &vec![1.0; x.len()]).with_color(k));
            chart.series.push(
                Series::new(format!("model {k}: mean ± std, 400 samples"), x.clone(), mean)
                    .with_style(LineStyle::Dashed)
                    .with_color(k),
            );
            chart.series.push(Series::new(format!("model {k}: one sample"), x.clone(), sample).with_color(k));
        }
        chart
    }

    #[test]
    fn issue_15_the_legend_does_not_hide_the_peak_of_fig_9b() {
        assert_legend_clear(&peaked());
    }

    /// Six curves high on the left (braking positions 0–0.4) with their bands, as in Fig. 12.
    #[test]
    fn issue_15_the_legend_does_not_hide_the_curves_of_fig_12() {
        let x = xs(11, 1.0);
        let mut chart = Chart::new("Fig. 12-like", "braking position (/L)", "impact factor I");
        for k in 0..6 {
            let mean: Vec<f64> =
                x.iter().map(|v| 0.6 + (0.3 + 0.1 * k as f64) * (-(v - 0.25f64).powi(2) / 0.03).exp()).collect();
            chart.bands.push(Band::around("", x.clone(), &mean, &vec![0.06; x.len()]).with_color(k / 2));
            let style = if k % 2 == 0 { LineStyle::Dashed } else { LineStyle::Solid };
            chart.series.push(
                Series::new(format!("curve {k}, rise 0.{k} s"), x.clone(), mean).with_style(style).with_color(k / 2),
            );
        }
        assert_legend_clear(&chart);
    }

    /// Curves that fill the whole plot (rising and falling branches everywhere, as in Figs. 6
    /// and 7 with a fixed y range): no place inside is free, so the legend goes below.
    #[test]
    fn issue_15_a_plot_full_of_data_puts_the_legend_below_it() {
        let x = xs(2000, 34.0);
        let mut chart = Chart::new("Fig. 6-like", "front-axle position (m)", "deflection (mm)").with_y_range(-1.2, 1.2);
        for k in 0..3 {
            let y: Vec<f64> = x.iter().map(|v| (v * (3.0 + k as f64)).sin() * 1.15).collect();
            chart.series.push(Series::new(format!("curve {k}"), x.clone(), y).with_color(k));
        }
        assert_eq!(assert_legend_clear(&chart), Placement::Below);
        // The plot keeps the height it has without a legend; the image grows instead.
        let mut bare = chart.clone();
        for s in &mut bare.series {
            s.label.clear();
        }
        let (with, ..) = drawn(&chart);
        let (without, ..) = drawn(&bare);
        assert_eq!(with.frame.plot.height(), without.frame.plot.height());
        assert!(with.grow > 0);
    }

    #[test]
    fn the_legend_avoids_data_on_an_inverted_axis_and_with_markers() {
        let x = xs(30, 10.0);
        let y: Vec<f64> = x.iter().map(|v| (v * 0.7).sin() * 3.0).collect();
        let chart = Chart::new("markers", "x (m)", "y (mm)")
            .with_series(Series::new("points", x.clone(), y.clone()).with_style(LineStyle::Markers))
            .with_series(Series::new("line", x, y.iter().map(|v| -v).collect()).with_style(LineStyle::LineMarkers))
            .with_inverted_y(true);
        assert_legend_clear(&chart);
    }

    #[test]
    fn labelled_bands_get_entries_of_their_own() {
        let x = xs(50, 1.0);
        let chart = Chart::new("bands", "x", "y")
            .with_band(Band::new("first band", x.clone(), vec![0.0; 50], vec![1.0; 50]).with_color(0))
            .with_band(Band::new("second band", x.clone(), vec![0.5; 50], vec![1.5; 50]).with_color(1));
        let (prep, ..) = drawn(&chart);
        let labels: Vec<String> = prep.legend.unwrap().entries.iter().map(|e| e.label.clone()).collect();
        assert_eq!(labels, ["first band", "second band"]);
        assert_legend_clear(&chart);
    }
}

//! Drawing a [`Chart`] with plotters onto an SVG string or a PNG image.
//!
//! The chart is first turned into backend-independent geometry ([`Prepared`]: ranges, ticks,
//! finite line segments clipped to the axes, band polygons, the legend corner), then drawn by one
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

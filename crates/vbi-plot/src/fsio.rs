//! Writing output files atomically.

use std::path::{Path, PathBuf};

use crate::chart::Chart;
use crate::error::PlotError;
use crate::render::{render_grid_png, render_grid_svg, render_png, render_svg};

/// Writes `bytes` to `path` through a temporary file in the same directory and a rename, so a
/// reader never sees a half-written file.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), PlotError> {
    let io = |source| PlotError::Io { path: path.to_path_buf(), source };
    let name = path.file_name().ok_or_else(|| io(std::io::Error::other("not a file name")))?;
    let mut temp_name = std::ffi::OsString::from(".");
    temp_name.push(name);
    temp_name.push(format!(".tmp{}", std::process::id()));
    let temp = path.with_file_name(temp_name);
    if let Err(e) = std::fs::write(&temp, bytes) {
        let _ = std::fs::remove_file(&temp);
        return Err(PlotError::Io { path: temp, source: e });
    }
    std::fs::rename(&temp, path).map_err(|e| {
        let _ = std::fs::remove_file(&temp);
        io(e)
    })
}

/// Renders `chart` and writes `<dir>/<name>.svg` and `<dir>/<name>.png` atomically; returns both paths.
pub fn write_chart_files(dir: &Path, name: &str, chart: &Chart) -> Result<Vec<PathBuf>, PlotError> {
    let svg_path = dir.join(format!("{name}.svg"));
    let png_path = dir.join(format!("{name}.png"));
    write_atomic(&svg_path, render_svg(chart)?.as_bytes())?;
    write_atomic(&png_path, &render_png(chart)?)?;
    Ok(vec![svg_path, png_path])
}

/// Writes `<name>.svg` and `<name>.png` of charts drawn as panels, `columns` per row (see
/// [`crate::render_grid_svg`]), atomically; returns the paths written.
pub fn write_grid_files(dir: &Path, name: &str, charts: &[Chart], columns: usize) -> Result<Vec<PathBuf>, PlotError> {
    let svg_path = dir.join(format!("{name}.svg"));
    let png_path = dir.join(format!("{name}.png"));
    write_atomic(&svg_path, render_grid_svg(charts, columns)?.as_bytes())?;
    write_atomic(&png_path, &render_grid_png(charts, columns)?)?;
    Ok(vec![svg_path, png_path])
}

//! `vbi plot DIR`.

use std::path::Path;

use crate::error::CliError;

/// Draw the standard figures for the outputs found in `dir`.
pub fn plot(dir: &Path) -> Result<(), CliError> {
    if !dir.is_dir() {
        return Err(CliError::input(format!("`{}` is not a directory", dir.display())));
    }
    let written = vbi_plot::csvplot::write_plots(dir).map_err(|e| CliError::input(e.to_string()))?;
    if written.is_empty() {
        return Err(CliError::input(format!(
            "`{}` holds none of history.csv, envelope.csv, sweep.csv: nothing to plot",
            dir.display()
        )));
    }
    for p in written {
        println!("wrote {}", p.display());
    }
    Ok(())
}

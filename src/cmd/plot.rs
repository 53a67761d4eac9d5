//! `goalbabble plot DIR`: the figures and `index.html` of a result folder.

use std::path::Path;

use anyhow::{Context, Result};

use goalbabble_report as report;

/// Draws the figures of `dir` and writes its `index.html`; prints what it wrote unless `quiet`.
pub fn plot(dir: &Path, quiet: bool) -> Result<()> {
    let bar = super::progress::spinner("plot", quiet);
    bar.set_message(format!("drawing the figures of {}", dir.display()));
    let written = report::plot(dir).with_context(|| format!("plotting {}", dir.display()))?;
    bar.finish_and_clear();
    if !quiet {
        println!(
            "{} figures (PNG and SVG) and {} written",
            written.figures.len(),
            written.index.display()
        );
    }
    Ok(())
}

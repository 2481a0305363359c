//! Stage 9: the figures, drawn from the analysis' own in-memory results (the same
//! data results.h5, exponents.csv and rate_law.json hold; `shearperc figures`
//! reads those files to redraw them).

use super::{AtCritical, Fits, Grouped, Progress};
use crate::error::Result;
use crate::figures::{self, FigureData, FitInputs};
use crate::output::rate_law_json;
use std::path::{Path, PathBuf};

/// What the figure stage produced.
#[derive(Clone, Debug, Default)]
pub struct Drawn {
    /// PNG and SVG files, in figure order.
    pub files: Vec<PathBuf>,
    /// One line per figure drawn or skipped (summary.json).
    pub lines: Vec<String>,
}

/// The figures' data, as they would be read back from the files just written.
pub fn figure_data(grouped: &Grouped, fits: &Fits, critical: &AtCritical) -> FigureData {
    FigureData {
        groups: grouped.groups.clone(),
        snapshot: critical.snapshot.clone(),
        fits: FitInputs {
            exponents: fits.report.rows(),
            rate_law: fits
                .report
                .rate_law
                .clone()
                .filter(rate_law_json::is_complete),
            collapse: None,
        },
    }
}

/// Stage 9: draw into `out/figures`.
pub fn draw_stage(
    grouped: &Grouped,
    fits: &Fits,
    critical: &AtCritical,
    out: &Path,
    progress: &dyn Progress,
) -> Result<Drawn> {
    progress.stage("figures", None);
    let data = figure_data(grouped, fits, critical);
    let mut report = figures::draw_figures(&data, &out.join("figures"), &Default::default())?;
    if let Some(rigid) = grouped.rigid.as_ref().filter(|r| !r.is_empty()) {
        let fits = FitInputs {
            exponents: fits.rigid_rows.clone(),
            ..FitInputs::default()
        };
        report.push(
            "fig2_fss_rigid",
            figures::fss::fig2_fss_rigid(rigid, &fits, None, &out.join("figures")),
        )?;
    }
    Ok(Drawn {
        files: report
            .drawn
            .iter()
            .flat_map(|d| [d.png.clone(), d.svg.clone()])
            .collect(),
        lines: report.lines(),
    })
}

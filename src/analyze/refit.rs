//! `shearperc fit`: the fit stages again, on the groups and g(r) of an existing
//! results.h5, writing exponents.csv and rate_law.json.

use crate::error::Result;
use crate::output::commit::{rewrite_outputs, summary_value};
use crate::output::{exponents_csv, rate_law_json, results_h5};
use crate::reduce::fits::{fit_all, FitReport};
use crate::reduce::scaling::exponents::FitOptions;
use crate::reduce::scaling::power_law::RateLawOptions;
use std::path::{Path, PathBuf};

/// Write `exponents.csv` (when anything was fitted) and `rate_law.json` (when the
/// law was fitted) into `dir`.
pub fn write_fit_files(report: &FitReport, dir: &Path) -> Result<Vec<PathBuf>> {
    let mut written = Vec::new();
    if !report.fits.is_empty() {
        written.push(exponents_csv::write(
            &dir.join("exponents.csv"),
            &report.rows(),
        )?);
    }
    if let Some(law) = &report.rate_law {
        written.push(rate_law_json::write(&dir.join("rate_law.json"), law)?);
    }
    Ok(written)
}

/// Rerun only the fits from an existing results.h5 (its groups and g(r)), writing
/// exponents.csv and rate_law.json into `out`. g(r) stays at the f_c of the original
/// analysis. When `out` holds an analysis' summary.json, the two files are replaced
/// as the analysis commits its outputs (under its lock, staged, summary.json last),
/// and the summary's hashes of them, its `exponents`, `rate_law` and `fit_notes` are
/// those of the new fit.
pub fn refit(
    results_h5: &Path,
    out: &Path,
    options: &FitOptions,
    law: &RateLawOptions,
) -> Result<FitReport> {
    let groups = results_h5::read_groups(results_h5)?;
    let critical = results_h5::read_critical(results_h5)?;
    let mut report = fit_all(&groups, options);
    report.add_eta_from_gr(&critical);
    report.add_rate_law(law);
    crate::output::create_out_dir(out)?;
    let owned = [
        PathBuf::from("exponents.csv"),
        PathBuf::from("rate_law.json"),
    ];
    rewrite_outputs(
        out,
        &owned,
        |staging| write_fit_files(&report, staging),
        || {
            Ok(vec![
                ("fit_notes", summary_value(&report.notes)?),
                ("exponents", summary_value(&report.rows())?),
                ("rate_law", summary_value(&report.rate_law)?),
            ])
        },
    )?;
    Ok(report)
}

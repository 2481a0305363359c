//! REPORT.md's "Both threshold units" section (`shearperc report DIR --beside DIR2`):
//! the exponents of two analyses of the same runs, one with thresholds in force units
//! and one in units of each frame's mean contact force, side by side (issue 11: the
//! mean-force unit changes the ensemble, so at small sizes it is a second estimate with
//! its own drift; both are reported).

use crate::error::Result;
use crate::number::{fmt_known, fmt_value_error};
use crate::output::exponents_csv;
use crate::reduce::scaling::exponents::ExponentsRow;
use std::path::Path;

/// The cells rate | f_c | nu | nu without the smallest N | beta | gamma | gamma of
/// chi/(1 - P_max) | gamma of chi without isolated particles of a fit (3 decimals, f_c
/// 5; `–` where not estimated): the columns this section and the campaign report's
/// exponents table share.
pub(crate) fn fit_cells(r: &ExponentsRow) -> String {
    let pm = |v: f64, e: f64| fmt_value_error(v, e, 3);
    [
        crate::number::fmt_plain(r.rate),
        fmt_value_error(r.f_c, r.f_c_err, 5),
        pm(r.nu, r.nu_err),
        fmt_known(r.nu_without_smallest, 3),
        pm(r.beta, r.beta_err),
        pm(r.gamma, r.gamma_err),
        pm(r.gamma_stauffer, r.gamma_stauffer_err),
        pm(r.gamma_ns, r.gamma_ns_err),
    ]
    .join(" | ")
}

/// The section's text (a blank line first): one row per exponents.csv row of each
/// analysis, or a row saying the file is missing.
pub fn section(force_dir: &Path, mean_force_dir: &Path) -> Result<String> {
    let mut lines = vec![
        String::new(),
        "## Both threshold units".to_string(),
        String::new(),
        format!(
            "The same runs analyzed with thresholds in force units (the paper's, above) and in \
             units of each frame's mean contact force (`--threshold-unit mean-force`, {}).",
            mean_force_dir.join("REPORT.md").display()
        ),
        String::new(),
        "| unit | rate | f_c | nu | nu without smallest N | beta | gamma | gamma, chi/(1-P_max) \
         | gamma, chi without isolated particles | S (P_s, P_inf, chi) |"
            .to_string(),
        "|---|---|---|---|---|---|---|---|---|---|".to_string(),
    ];
    for (unit, dir) in [("force", force_dir), ("mean-force", mean_force_dir)] {
        let path = dir.join("exponents.csv");
        if !path.exists() {
            lines.push(format!(
                "| {unit} | no fits ({} missing) | | | | | | | | |",
                path.display()
            ));
            continue;
        }
        for r in exponents_csv::read(&path)? {
            lines.push(format!(
                "| {unit} | {} | {}, {}, {} |",
                fit_cells(&r),
                fmt_known(r.quality, 2),
                fmt_known(r.quality_p_inf, 2),
                fmt_known(r.quality_chi, 2),
            ));
        }
    }
    let mut text = lines.join("\n");
    text.push('\n');
    Ok(text)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_row_per_fit_and_a_row_for_a_missing_file() {
        let tmp = tempfile::tempdir().unwrap();
        let row = ExponentsRow {
            rate: 1e-3,
            f_c: 0.0123456,
            f_c_err: 0.0001,
            nu: 1.5,
            nu_err: 0.25,
            quality: 1.234,
            ..ExponentsRow::default()
        };
        exponents_csv::write(&tmp.path().join("exponents.csv"), &[row]).unwrap();
        let missing = tmp.path().join("none");
        let text = section(tmp.path(), &missing).unwrap();
        assert!(text.starts_with("\n## Both threshold units\n"), "{text}");
        assert!(
            text.contains("| force | 0.001 | 0.01235 ± 0.00010 | 1.500 ± 0.250 | – | – | – | – | – | 1.23, –, – |"),
            "{text}"
        );
        let gone = missing.join("exponents.csv");
        assert!(text.contains(&format!(
            "| mean-force | no fits ({} missing) |",
            gone.display()
        )));
        assert!(text.ends_with(" | | | | | | | | |\n"), "{text}");
    }
}

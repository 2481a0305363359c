//! systematics.json and SYSTEMATICS.md (`shearperc systematics`): the systematic-error
//! budget of every exponent and rate ([`crate::analyze::budget`] computes it), one
//! [`BudgetRow`] per exponent and rate.

use crate::error::{Error, Result};
use crate::output::write_atomic;
use crate::reduce::realizations::{RealizationCheck, HONEST_RATIO};
use serde::Serialize;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The axes, in the table's order.
pub const AXES: [&str; 4] = ["strain cut", "size window", "threshold unit", "estimator"];

/// One exponent at one rate, with its budget.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BudgetRow {
    /// Shear rate.
    pub rate: f64,
    /// `f_c`, `nu`, `beta`, `gamma` or `d_f`.
    pub exponent: String,
    /// The baseline's value.
    pub value: f64,
    /// Its statistical error: the bootstrap's, times the realization check's inflation.
    pub stat: f64,
    /// The bootstrap's error alone.
    pub stat_bootstrap: f64,
    /// The realization check of this exponent at this rate (None: too few realizations).
    pub realization_check: Option<RealizationCheck>,
    /// Per axis (`AXES`), the largest |alternative - value| (NaN: no alternative).
    pub by_axis: [f64; 4],
    /// Per axis, how many alternatives were compared.
    pub alternatives: [usize; 4],
    /// The quadrature sum of the axes with an alternative (NaN: none has one).
    pub syst: f64,
    /// Why the value is not to be read as it stands (gamma whose chi collapse fails,
    /// [`crate::reduce::scaling::exponents::CHI_COLLAPSE_PASSES`]), and what the
    /// realization check found ([`RealizationCheck::note`]); empty otherwise.
    pub note: String,
}

/// `value ± stat ± syst` with the digits of the larger error (`± –` for a systematic
/// error that nothing measured).
pub fn fmt_budget(value: f64, stat: f64, syst: f64) -> String {
    let e = stat.max(syst);
    if !(value.is_finite() && e.is_finite() && e > 0.0) {
        return crate::output::report_md::pm(value, stat);
    }
    let digits = crate::output::report_md::error_digits(e);
    if syst.is_finite() {
        format!("{value:.digits$} ± {stat:.digits$} ± {syst:.digits$}")
    } else {
        format!("{value:.digits$} ± {stat:.digits$} ± –")
    }
}

/// The budget as a markdown table: one row per rate and exponent.
pub fn budget_md(rows: &[BudgetRow]) -> String {
    let mut md = format!(
        "| rate | exponent | value ± stat ± syst | {} |\n|---|---|---|---|---|---|---|\n",
        AXES.join(" | ")
    );
    for r in rows {
        let axis = |k: usize| {
            if r.alternatives[k] == 0 {
                "–".to_string()
            } else {
                format!("{:.2e} ({})", r.by_axis[k], r.alternatives[k])
            }
        };
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} | {} | {} |",
            r.rate,
            r.exponent,
            if r.note.is_empty() {
                fmt_budget(r.value, r.stat, r.syst)
            } else {
                format!("{} ({})", fmt_budget(r.value, r.stat, r.syst), r.note)
            },
            axis(0),
            axis(1),
            axis(2),
            axis(3)
        );
    }
    md
}

/// Write `systematics.json` and `SYSTEMATICS.md` into `out`.
pub fn write(rows: &[BudgetRow], out: &Path) -> Result<Vec<PathBuf>> {
    crate::output::create_out_dir(out)?;
    let json = serde_json::to_string_pretty(rows)
        .map_err(|e| Error::Invalid(format!("systematics.json: {e}")))?;
    let md = format!(
        "# Systematic-error budget\n\nPer rate and exponent: the baseline's value, its statistical \
         (bootstrap) error, and the systematic error, the quadrature sum over the axes of the \
         largest |alternative - value| along each (the number of alternatives in brackets; \
         docs/scaling.md, \"The systematic-error budget\"). Where single realizations \
         fitted alone scatter more than {} times the errors they report, the statistical \
         error is that many times the bootstrap's (the note says so).\n\n{}",
        HONEST_RATIO.end(),
        budget_md(rows)
    );
    Ok(vec![
        write_atomic(&out.join("systematics.json"), json.as_bytes())?,
        write_atomic(&out.join("SYSTEMATICS.md"), md.as_bytes())?,
    ])
}

/// The budget table of a SYSTEMATICS.md (from its header row to the end), as the
/// slow-end report includes it.
pub fn read_table(path: &Path) -> Result<Vec<String>> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    let lines: Vec<String> = text
        .lines()
        .skip_while(|l| !l.starts_with("| rate | exponent"))
        .map(String::from)
        .collect();
    if lines.is_empty() {
        return Err(Error::Invalid(format!(
            "{}: no budget table (a line starting \"| rate | exponent\"); expected a \
             SYSTEMATICS.md written by shearperc systematics",
            path.display()
        )));
    }
    Ok(lines)
}

//! `shearperc systematics`: a systematic-error budget per exponent and rate (issue 27.2).
//!
//! A statistical error says how far the same analysis would move on new frames; it does
//! not say how far the exponent moves when a choice the analysis made is made otherwise.
//! Per rate, each exponent of a baseline analysis (its exponents.csv) is compared with
//! the same exponent under each other choice along four axes:
//! - **strain cut**: the same inputs analysed with another `--discard-strain` (the
//!   `--cut` analyses);
//! - **size window**: the baseline's curves refitted without the smallest size and on
//!   the largest three (read back from its results.h5, as `shearperc drift` does);
//! - **threshold unit**: the same inputs in another unit (the `--unit` analyses; f_c,
//!   whose value is in the unit, is left out of this axis);
//! - **estimator** (nu only): the transition width's nu of the baseline (summary.json
//!   `width_scaling`, the baseline's unit) against the collapse's.
//!
//! The rule (docs/scaling.md, "The systematic-error budget"): an axis' systematic error
//! is the largest |alternative - baseline| along it; the total is the quadrature sum of
//! the axes (they are different choices, taken as independent). Reported as
//! `value ± stat ± syst` with each axis' part beside it. An alternative that could not
//! be fitted (too few sizes, a failed fit) does not count; an axis with none is empty.

use crate::error::{Error, Result};
use crate::output::{exponents_csv, results_h5, summary_json, write_atomic};
use crate::reduce::fits::{fit_all, rate_groups};
use crate::reduce::scaling::exponents::{ExponentsRow, FitOptions};
use serde::Serialize;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// How to read an exponent and its error from a row.
type ValueOf = fn(&ExponentsRow) -> (f64, f64);

/// The exponents budgeted, with how to read them from a row; the last field says
/// whether a change of threshold unit leaves the value comparable.
const EXPONENTS: [(&str, ValueOf, bool); 5] = [
    ("f_c", |r| (r.f_c, r.f_c_err), false),
    ("nu", |r| (r.nu, r.nu_err), true),
    ("beta", |r| (r.beta, r.beta_err), true),
    ("gamma", |r| (r.gamma, r.gamma_err), true),
    ("d_f", |r| (r.d_f, r.d_f_err), true),
];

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
    /// Its statistical (bootstrap) error.
    pub stat: f64,
    /// Per axis ([`AXES`]), the largest |alternative - value| (NaN: no alternative).
    pub by_axis: [f64; 4],
    /// Per axis, how many alternatives were compared.
    pub alternatives: [usize; 4],
    /// The quadrature sum of the axes with an alternative.
    pub syst: f64,
    /// Why the value is not to be read as it stands (gamma whose chi collapse fails,
    /// [`crate::reduce::scaling::exponents::CHI_COLLAPSE_PASSES`]); empty otherwise.
    pub note: String,
}

/// An analysis directory's exponents.csv rows.
fn rows_of(dir: &Path) -> Result<Vec<ExponentsRow>> {
    let path = dir.join("exponents.csv");
    if !path.is_file() {
        return Err(Error::Invalid(format!(
            "{}: no exponents.csv; expected an analysis directory written by shearperc-analyze",
            dir.display()
        )));
    }
    exponents_csv::read(&path)
}

fn same_rate(a: f64, b: f64) -> bool {
    crate::group::same_rate(Some(a), Some(b))
}

/// The size-window alternatives of one baseline analysis: its curves refitted without
/// the smallest size and on the largest three sizes, per rate (rows with at least three
/// sizes each; sets equal to the baseline's own are skipped).
fn window_rows(dir: &Path, options: &FitOptions) -> Result<Vec<ExponentsRow>> {
    let groups = results_h5::read_groups(&dir.join("results.h5"))?;
    let mut out = Vec::new();
    for rg in rate_groups(&groups) {
        let mut sizes: Vec<usize> = rg.iter().map(|g| g.key.n_particles).collect();
        sizes.sort_unstable();
        sizes.dedup();
        let mut sets: Vec<Vec<usize>> = Vec::new();
        if sizes.len() > 3 {
            sets.push(sizes[1..].to_vec());
        }
        if sizes.len() > 4 {
            sets.push(sizes[sizes.len() - 3..].to_vec());
        }
        for set in sets {
            let subset: Vec<_> = rg
                .iter()
                .filter(|g| set.contains(&g.key.n_particles))
                .cloned()
                .collect();
            out.extend(fit_all(&subset, options).rows());
        }
    }
    Ok(out)
}

/// The baseline's transition-width nu per rate, in its own unit (summary.json).
fn width_nu(dir: &Path) -> Result<Vec<(f64, f64)>> {
    let summary = summary_json::SummaryFile::read(&dir.join("summary.json"))?;
    let key = match summary.threshold_unit() {
        crate::frame::thresholds::ThresholdUnit::Force => "force",
        crate::frame::thresholds::ThresholdUnit::MeanForce => "mean_force",
        crate::frame::thresholds::ThresholdUnit::Rank => "rank",
    };
    Ok(summary
        .width_scaling()
        .filter_map(|w| Some((w["rate"].as_f64()?, w[key]["nu"].as_f64()?)))
        .collect())
}

/// The budget of every exponent of every rate of the `baselines` (analysis
/// directories), against the `cuts` (other strain cuts) and `units` (other threshold
/// units) analyses, whose rows are matched by rate.
pub fn budget(
    baselines: &[PathBuf],
    cuts: &[PathBuf],
    units: &[PathBuf],
    options: &FitOptions,
) -> Result<Vec<BudgetRow>> {
    let read_all = |dirs: &[PathBuf]| -> Result<Vec<ExponentsRow>> {
        let mut rows = Vec::new();
        for d in dirs {
            rows.extend(rows_of(d)?);
        }
        Ok(rows)
    };
    let (cut_rows, unit_rows) = (read_all(cuts)?, read_all(units)?);
    let mut out = Vec::new();
    for dir in baselines {
        let windows = window_rows(dir, options)?;
        let widths = width_nu(dir)?;
        for base in rows_of(dir)? {
            for (name, get, across_units) in EXPONENTS {
                let (value, stat) = get(&base);
                if !value.is_finite() {
                    continue;
                }
                let at_rate = |rows: &[ExponentsRow]| -> Vec<f64> {
                    rows.iter()
                        .filter(|r| same_rate(r.rate, base.rate))
                        .map(|r| get(r).0)
                        .filter(|v| v.is_finite())
                        .collect()
                };
                let estimator: Vec<f64> = if name == "nu" {
                    widths
                        .iter()
                        .filter(|(r, nu)| same_rate(*r, base.rate) && nu.is_finite())
                        .map(|&(_, nu)| nu)
                        .collect()
                } else {
                    Vec::new()
                };
                let alternatives: [Vec<f64>; 4] = [
                    at_rate(&cut_rows),
                    at_rate(&windows),
                    if across_units {
                        at_rate(&unit_rows)
                    } else {
                        Vec::new()
                    },
                    estimator,
                ];
                let by_axis = alternatives.each_ref().map(|alt| {
                    alt.iter()
                        .map(|v| (v - value).abs())
                        .fold(f64::NAN, f64::max)
                });
                let syst = by_axis
                    .iter()
                    .filter(|d| d.is_finite())
                    .map(|d| d * d)
                    .sum::<f64>()
                    .sqrt();
                let note = if name == "gamma" {
                    crate::output::report_md::gamma_withheld(&base).unwrap_or_default()
                } else {
                    String::new()
                };
                out.push(BudgetRow {
                    rate: base.rate,
                    exponent: name.to_string(),
                    value,
                    stat,
                    by_axis,
                    alternatives: alternatives.each_ref().map(Vec::len),
                    syst,
                    note,
                });
            }
        }
    }
    out.sort_by(|a, b| b.rate.total_cmp(&a.rate));
    Ok(out)
}

/// `value ± stat ± syst` with the digits of the larger error.
pub fn fmt_budget(value: f64, stat: f64, syst: f64) -> String {
    let e = stat.max(syst);
    if !(value.is_finite() && e.is_finite() && e > 0.0) {
        return crate::output::report_md::pm(value, stat);
    }
    let digits = crate::output::report_md::error_digits(e);
    format!("{value:.digits$} ± {stat:.digits$} ± {syst:.digits$}")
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
pub fn write_budget(rows: &[BudgetRow], out: &Path) -> Result<Vec<PathBuf>> {
    crate::output::create_out_dir(out)?;
    let json = serde_json::to_string_pretty(rows)
        .map_err(|e| Error::Invalid(format!("systematics.json: {e}")))?;
    let md = format!(
        "# Systematic-error budget\n\nPer rate and exponent: the baseline's value, its statistical \
         (bootstrap) error, and the systematic error, the quadrature sum over the axes of the \
         largest |alternative - value| along each (the number of alternatives in brackets; \
         docs/scaling.md, \"The systematic-error budget\").\n\n{}",
        budget_md(rows)
    );
    Ok(vec![
        write_atomic(&out.join("systematics.json"), json.as_bytes())?,
        write_atomic(&out.join("SYSTEMATICS.md"), md.as_bytes())?,
    ])
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(rate: f64, nu: f64, beta: f64) -> ExponentsRow {
        ExponentsRow {
            rate,
            f_c: 0.5,
            f_c_err: 0.01,
            nu,
            nu_err: 0.05,
            beta,
            beta_err: 0.01,
            gamma: f64::NAN,
            d_f: f64::NAN,
            ..ExponentsRow::default()
        }
    }

    /// A budget by hand: the baseline nu = 1.3 with cuts at 1.4 and 1.25 (axis 0.1),
    /// a unit at 1.0 (axis 0.3); the quadrature sum 0.316; f_c has no unit axis.
    #[test]
    fn budget_by_hand() {
        let tmp = tempfile::tempdir().unwrap();
        let dir = |name: &str, rows: &[ExponentsRow]| {
            let d = tmp.path().join(name);
            std::fs::create_dir_all(&d).unwrap();
            exponents_csv::write(&d.join("exponents.csv"), rows).unwrap();
            d
        };
        let base = dir("base", &[row(1e-3, 1.3, 0.2)]);
        // an empty results.h5 (no groups: no window refits) and a summary without widths
        results_h5::write_results(&base.join("results.h5"), &[], &[], &[], |_| Ok(())).unwrap();
        std::fs::write(base.join("summary.json"), r#"{"threshold_unit": "force"}"#).unwrap();
        let cuts = [
            dir("cut1", &[row(1e-3, 1.4, 0.21)]),
            dir("cut3", &[row(1e-3, 1.25, 0.2), row(1e-4, 9.0, 9.0)]),
        ];
        let units = [dir("mf", &[row(1e-3, 1.0, 0.2)])];
        let rows = budget(&[base], &cuts, &units, &FitOptions::default()).unwrap();
        let nu = rows.iter().find(|r| r.exponent == "nu").unwrap();
        assert_eq!(nu.alternatives, [2, 0, 1, 0]);
        assert!((nu.by_axis[0] - 0.1).abs() < 1e-12 && (nu.by_axis[2] - 0.3).abs() < 1e-12);
        assert!((nu.syst - 0.1f64.hypot(0.3)).abs() < 1e-12);
        let f_c = rows.iter().find(|r| r.exponent == "f_c").unwrap();
        assert_eq!(f_c.alternatives[2], 0, "f_c is not compared across units");
        assert!(
            !rows.iter().any(|r| r.exponent == "gamma"),
            "NaN values are left out"
        );
        assert_eq!(fmt_budget(1.3, 0.05, 0.316), "1.30 ± 0.05 ± 0.32");
        let md = budget_md(&rows);
        assert!(md.contains("| 0.001 | nu | 1.30 ± 0.05 ± 0.32 |"), "{md}");
    }
}

//! `shearperc systematics`: a systematic-error budget per exponent and rate (issue 27.2).
//!
//! A statistical error says how far the same analysis would move on new frames; it does
//! not say how far the exponent moves when a choice the analysis made is made otherwise.
//! Per rate, each exponent of a baseline analysis (its exponents.csv) is compared with
//! the same exponent under each other choice along four axes:
//! - **strain cut**: the same inputs analyzed with another `--discard-strain` (the
//!   `--cut` analyses);
//! - **size window**: the baseline's curves refitted without the smallest size and on
//!   the largest three (read back from its results.h5, as `shearperc drift` does);
//! - **threshold unit**: the same inputs in another unit (the `--unit` analyses; f_c,
//!   whose value is in the unit, is left out of this axis);
//! - **estimator** (nu only): the transition width's nu of the baseline (summary.json
//!   `width_scaling`, the baseline's unit) against the collapse's.
//!
//! Then the **realization check** (issue 27.5,
//! [`crate::reduce::realizations::RealizationCheck`]): where analyses of single
//! realizations (`--realizations`: each realization, its own seeds, fitted alone over
//! the same sizes) number at least [`crate::reduce::realizations::MIN_REALIZATIONS`] at
//! a rate, the sample standard deviation of their values over the median of the errors
//! they report should lie in [`crate::reduce::realizations::HONEST_RATIO`]. Above it,
//! the statistical error is inflated by the measured ratio (the blocks of frames miss a
//! slow component, docs/scaling.md); below it, the error stands (conservative) and a note
//! says so. Realizations are not themselves the resampling unit: with four of them a
//! bootstrap's errors are 1.3-1.9 times too small and unstable on lattice replicas
//! (tests/error_bars.rs, `four_whole_runs_as_units_against_blocks`).
//!
//! The rule (docs/scaling.md, "The systematic-error budget"): an axis' systematic error
//! is the largest |alternative - baseline| along it; the total is the quadrature sum of
//! the axes (they are different choices, taken as independent). Reported as
//! `value ± stat ± syst` with each axis' part beside it. An alternative that could not
//! be fitted (too few sizes, a failed fit) does not count; an axis with none is empty.

use crate::error::{Error, Result};
use crate::output::systematics::BudgetRow;
use crate::output::{exponents_csv, results_h5, summary_json};
use crate::reduce::fits::{fit_all, rate_groups};
use crate::reduce::realizations::{RealizationCheck, ValueOf};
use crate::reduce::scaling::exponents::{ExponentsRow, FitOptions};
use std::path::{Path, PathBuf};

/// The analyses a budget compares (each an analysis directory of shearperc-analyze).
#[derive(Clone, Copy, Debug, Default)]
pub struct BudgetInputs<'a> {
    /// The baseline analyses (exponents.csv, results.h5, summary.json).
    pub baselines: &'a [PathBuf],
    /// The same inputs with another `--discard-strain`, matched by rate.
    pub cuts: &'a [PathBuf],
    /// The same inputs in another threshold unit, matched by rate.
    pub units: &'a [PathBuf],
    /// One realization each, over the sizes every realization of its rate has.
    pub realizations: &'a [PathBuf],
}

/// The single-realization fits at `rate` that share the most common size set (the
/// realizations of a rate are compared over the same sizes).
fn realizations_at(rows: &[ExponentsRow], rate: f64) -> Vec<&ExponentsRow> {
    let at: Vec<&ExponentsRow> = rows.iter().filter(|r| same_rate(r.rate, rate)).collect();
    let set = |r: &ExponentsRow| (r.n_sizes, r.n_min, r.n_max);
    let modal = at
        .iter()
        .map(|r| set(r))
        .max_by_key(|s| (at.iter().filter(|r| set(r) == *s).count(), *s));
    at.into_iter().filter(|r| Some(set(r)) == modal).collect()
}

/// The exponents budgeted, with how to read them from a row; the last field says
/// whether a change of threshold unit leaves the value comparable.
const EXPONENTS: [(&str, ValueOf, bool); 5] = [
    ("f_c", |r| (r.f_c, r.f_c_err), false),
    ("nu", |r| (r.nu, r.nu_err), true),
    ("beta", |r| (r.beta, r.beta_err), true),
    ("gamma", |r| (r.gamma, r.gamma_err), true),
    ("d_f", |r| (r.d_f, r.d_f_err), true),
];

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

/// Each axis' largest deviation of its alternatives from `value`, and their sum in
/// quadrature: NaN when no axis has an alternative (not a systematic error of zero).
fn systematic(value: f64, alternatives: &[Vec<f64>; 4]) -> ([f64; 4], f64) {
    let by_axis = alternatives.each_ref().map(|alt| {
        alt.iter()
            .map(|v| (v - value).abs())
            .fold(f64::NAN, f64::max)
    });
    let syst = by_axis
        .iter()
        .filter(|d| d.is_finite())
        .map(|d| d * d)
        .reduce(|a, b| a + b)
        .map_or(f64::NAN, f64::sqrt);
    (by_axis, syst)
}

/// Why gamma is withheld at this rate, if it is: its collapse fails, and the value read
/// instead, gamma/nu at f_c, carries its own realization check.
fn gamma_withheld(base: &ExponentsRow, realizations: &[&ExponentsRow]) -> Option<String> {
    let at_f_c = RealizationCheck::of(realizations, |r| {
        (r.gamma_over_nu_at_f_c, r.gamma_over_nu_at_f_c_err)
    });
    let scale = at_f_c.map_or(1.0, |c| c.inflation());
    crate::output::report_md::gamma_withheld_scaled(base, scale).map(|why| {
        match at_f_c.map(|c| c.note()).filter(|n| !n.is_empty()) {
            Some(n) => format!("{why}; gamma/nu at f_c: {n}"),
            None => why,
        }
    })
}

/// The budget of every exponent of every rate of the baselines, against the cuts (other
/// strain cuts) and units (other threshold units) analyses, whose rows are matched by
/// rate, with the realization check of the single-realization analyses.
pub fn budget(inputs: &BudgetInputs, options: &FitOptions) -> Result<Vec<BudgetRow>> {
    let read_all = |dirs: &[PathBuf]| -> Result<Vec<ExponentsRow>> {
        let mut rows = Vec::new();
        for d in dirs {
            rows.extend(rows_of(d)?);
        }
        Ok(rows)
    };
    let (cut_rows, unit_rows) = (read_all(inputs.cuts)?, read_all(inputs.units)?);
    let realization_rows = read_all(inputs.realizations)?;
    let mut out = Vec::new();
    for dir in inputs.baselines {
        let windows = window_rows(dir, options)?;
        let widths = width_nu(dir)?;
        for base in rows_of(dir)? {
            let realizations = realizations_at(&realization_rows, base.rate);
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
                let (by_axis, syst) = systematic(value, &alternatives);
                let check = RealizationCheck::of(&realizations, get);
                let withheld = (name == "gamma")
                    .then(|| gamma_withheld(&base, &realizations))
                    .flatten();
                let note = [withheld, check.map(|c| c.note())]
                    .into_iter()
                    .flatten()
                    .filter(|n| !n.is_empty())
                    .collect::<Vec<_>>()
                    .join("; ");
                out.push(BudgetRow {
                    rate: base.rate,
                    exponent: name.to_string(),
                    value,
                    stat: stat * check.map_or(1.0, |c| c.inflation()),
                    stat_bootstrap: stat,
                    realization_check: check,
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::output::systematics::{budget_md, fmt_budget};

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

    /// An analysis directory `root/name` holding only exponents.csv of `rows`.
    fn analysis_dir(root: &Path, name: &str, rows: &[ExponentsRow]) -> PathBuf {
        let d = root.join(name);
        std::fs::create_dir_all(&d).unwrap();
        exponents_csv::write(&d.join("exponents.csv"), rows).unwrap();
        d
    }

    /// A baseline of nu = 1.3, beta = 0.2 at 1e-3, with an empty results.h5 (no groups:
    /// no window refits) and a summary without widths.
    fn baseline(root: &Path) -> PathBuf {
        let base = analysis_dir(root, "base", &[row(1e-3, 1.3, 0.2)]);
        results_h5::write_results(&base.join("results.h5"), &[], &[], &[], |_| Ok(())).unwrap();
        std::fs::write(base.join("summary.json"), r#"{"threshold_unit": "force"}"#).unwrap();
        base
    }

    /// A budget by hand: the baseline nu = 1.3 with cuts at 1.4 and 1.25 (axis 0.1),
    /// a unit at 1.0 (axis 0.3); the quadrature sum 0.316; f_c has no unit axis.
    #[test]
    fn budget_by_hand() {
        let tmp = tempfile::tempdir().unwrap();
        let dir = |name: &str, rows: &[ExponentsRow]| analysis_dir(tmp.path(), name, rows);
        let base = baseline(tmp.path());
        let cuts = [
            dir("cut1", &[row(1e-3, 1.4, 0.21)]),
            dir("cut3", &[row(1e-3, 1.25, 0.2), row(1e-4, 9.0, 9.0)]),
        ];
        let units = [dir("mf", &[row(1e-3, 1.0, 0.2)])];
        let inputs = BudgetInputs {
            baselines: &[base],
            cuts: &cuts,
            units: &units,
            realizations: &[],
        };
        let rows = budget(&inputs, &FitOptions::default()).unwrap();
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

    /// The realization check by hand: values 1.0, 1.2, 1.4 (sd 0.2) with errors 0.05,
    /// 0.1, 0.2 (median 0.1) give a ratio of 2, so the error is doubled and a note says
    /// why; errors of 0.5 give 0.4, which stands (conservative) with a note; two
    /// realizations are no check.
    #[test]
    fn realization_check_by_hand() {
        let fits = |errors: [f64; 3]| -> Vec<ExponentsRow> {
            [1.0, 1.2, 1.4]
                .iter()
                .zip(errors)
                .map(|(&nu, e)| ExponentsRow {
                    nu_err: e,
                    n_sizes: 3,
                    n_min: 2048,
                    n_max: 8192,
                    ..row(1e-3, nu, 0.2)
                })
                .collect()
        };
        let nu = |r: &ExponentsRow| (r.nu, r.nu_err);
        let rows = fits([0.05, 0.1, 0.2]);
        let c = RealizationCheck::of(&rows.iter().collect::<Vec<_>>(), nu).unwrap();
        assert_eq!(c.realizations, 3);
        assert!((c.ratio - 2.0).abs() < 1e-12 && (c.inflation() - 2.0).abs() < 1e-12);
        assert!(
            c.note().starts_with("stat x 2.00: 3 realizations"),
            "{}",
            c.note()
        );
        let wide = fits([0.5; 3]);
        let c = RealizationCheck::of(&wide.iter().collect::<Vec<_>>(), nu).unwrap();
        assert!((c.ratio - 0.4).abs() < 1e-12 && c.inflation() == 1.0);
        assert!(c.note().ends_with("stat is conservative"), "{}", c.note());
        assert!(RealizationCheck::of(&rows.iter().take(2).collect::<Vec<_>>(), nu).is_none());
        // only the most common size set of a rate is compared
        let mut mixed = fits([0.05, 0.1, 0.2]);
        mixed.push(ExponentsRow {
            n_sizes: 4,
            n_max: 16384,
            ..row(1e-3, 9.0, 0.2)
        });
        mixed.push(row(1e-4, 9.0, 0.2));
        let at = realizations_at(&mixed, 1e-3);
        assert_eq!(at.len(), 3);
        assert!(at.iter().all(|r| r.n_max == 8192));
    }

    /// The budget inflates a statistical error whose realizations scatter more than
    /// 1.6 times it, and keeps the bootstrap's beside it.
    #[test]
    fn budget_inflates_what_the_realizations_contradict() {
        let tmp = tempfile::tempdir().unwrap();
        let dir = |name: &str, rows: &[ExponentsRow]| analysis_dir(tmp.path(), name, rows);
        let base = baseline(tmp.path());
        // nu: 1.0, 1.2, 1.4 with errors 0.1 (ratio 2); beta: equal values (ratio 0)
        let reals: Vec<PathBuf> = [1.0, 1.2, 1.4]
            .iter()
            .enumerate()
            .map(|(k, &nu)| {
                let r = ExponentsRow {
                    nu_err: 0.1,
                    ..row(1e-3, nu, 0.2)
                };
                dir(&format!("r{k:02}"), &[r])
            })
            .collect();
        let inputs = BudgetInputs {
            baselines: &[base],
            realizations: &reals,
            ..BudgetInputs::default()
        };
        let rows = budget(&inputs, &FitOptions::default()).unwrap();
        let nu = rows.iter().find(|r| r.exponent == "nu").unwrap();
        assert!((nu.stat_bootstrap - 0.05).abs() < 1e-12 && (nu.stat - 0.1).abs() < 1e-12);
        assert!(
            nu.note.contains("3 realizations scatter 2.00 times"),
            "{}",
            nu.note
        );
        let beta = rows.iter().find(|r| r.exponent == "beta").unwrap();
        assert_eq!(beta.stat, beta.stat_bootstrap);
        assert!(beta.note.ends_with("stat is conservative"), "{}", beta.note);
        let md = budget_md(&rows);
        assert!(
            md.contains("| 0.001 | nu | 1.30 ± 0.10 ± – (stat x 2.00"),
            "{md}"
        );
    }
}

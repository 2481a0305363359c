//! `shearperc drift`: the finite-size drift of the exponents, in plain sight.
//!
//! The scaling fits again, on subsets of each rate's sizes read back from an
//! analysis' results.h5 (so no dump is read): every window of `window` consecutive
//! sizes, and every tail "the sizes from N_min up" that keeps at least three sizes.
//! The tail from the smallest size is the analysis' own fit (the same groups, the same
//! bootstrap seeds, so the same numbers as its exponents.csv); the tail from the
//! second size is its `*_without_smallest` refit. Where nu, beta/nu, gamma/nu and f_c
//! go as the smallest sizes are dropped is what a fit over all sizes cannot say.
//!
//! Writes `drift.csv` (exponents.csv's columns, after `size_set` = `from` or `window`,
//! so `exponents_csv::parse` reads it too) and one figure per rate with at least one
//! set fitted (`fig_drift_rate<r>.png` and `.svg`).

use crate::error::Result;
use crate::figures::drift::{fig_drift, DriftPoint, SizeSet};
use crate::figures::Outcome;
use crate::output::{exponents_csv, results_h5, write_atomic};
use crate::reduce::curves::GroupCurves;
use crate::reduce::fits::{fit_all, rate_groups};
use crate::reduce::scaling::exponents::FitOptions;
use rayon::prelude::*;
use std::path::{Path, PathBuf};

/// The subsets of ascending distinct `sizes` that are fitted: every tail with at
/// least three sizes, then every window of `window` (>= 3) consecutive sizes that is
/// not already a tail.
pub fn size_sets(sizes: &[usize], window: usize) -> Vec<(SizeSet, Vec<usize>)> {
    let mut out = Vec::new();
    for k in 0..sizes.len() {
        if sizes.len() - k >= 3 {
            out.push((SizeSet::From, sizes[k..].to_vec()));
        }
    }
    if window >= 3 && window < sizes.len() {
        for k in 0..=sizes.len() - window {
            if k + window < sizes.len() {
                out.push((SizeSet::Window, sizes[k..k + window].to_vec()));
            }
        }
    }
    out
}

/// The fits of every size set of every rate group in `groups`, one list per rate
/// group (in the order of [`rate_groups`]), with the notes of the sets that could not
/// be fitted.
pub fn drift_fits(
    groups: &[GroupCurves],
    options: &FitOptions,
    window: usize,
) -> (Vec<Vec<DriftPoint>>, Vec<String>) {
    let mut jobs: Vec<(usize, SizeSet, Vec<GroupCurves>)> = Vec::new();
    let rates = rate_groups(groups);
    for (r, rg) in rates.iter().enumerate() {
        let mut sizes: Vec<usize> = rg.iter().map(|g| g.key.n_particles).collect();
        sizes.sort_unstable();
        sizes.dedup();
        for (set, chosen) in size_sets(&sizes, window) {
            let subset = rg
                .iter()
                .filter(|g| chosen.contains(&g.key.n_particles))
                .cloned()
                .collect();
            jobs.push((r, set, subset));
        }
    }
    let fitted: Vec<(usize, SizeSet, crate::reduce::fits::FitReport)> = jobs
        .par_iter()
        .map(|(r, set, subset)| (*r, *set, fit_all(subset, options)))
        .collect();
    let mut points: Vec<Vec<DriftPoint>> = rates.iter().map(|_| Vec::new()).collect();
    let mut notes = Vec::new();
    for (r, set, report) in fitted {
        notes.extend(
            report
                .notes
                .iter()
                .map(|n| format!("{}: {n}", set.as_str())),
        );
        points[r].extend(report.rows().into_iter().map(|row| DriftPoint { set, row }));
    }
    (points, notes)
}

/// drift.csv's text: `size_set` then exponents.csv's columns.
pub fn drift_csv(points: &[DriftPoint]) -> String {
    let rows: Vec<_> = points.iter().map(|p| p.row.clone()).collect();
    let text = exponents_csv::to_text(&rows);
    let mut lines = text.lines();
    let mut out = String::new();
    if let Some(header) = lines.next() {
        out.push_str("size_set,");
        out.push_str(header);
        out.push('\n');
    }
    for (line, p) in lines.zip(points) {
        out.push_str(p.set.as_str());
        out.push(',');
        out.push_str(line);
        out.push('\n');
    }
    out
}

/// What `drift` wrote.
#[derive(Debug)]
pub struct DriftOutcome {
    /// Every fitted size set.
    pub points: Vec<DriftPoint>,
    /// Size sets that could not be fitted, and why.
    pub notes: Vec<String>,
    /// Files written.
    pub files: Vec<PathBuf>,
    /// Figures skipped, and why.
    pub skipped: Vec<String>,
}

/// Fit every size set of the analysis in `results_h5` and write drift.csv and the
/// figures into `out`.
pub fn drift(
    results_h5: &Path,
    out: &Path,
    options: &FitOptions,
    window: usize,
) -> Result<DriftOutcome> {
    let groups = results_h5::read_groups(results_h5)?;
    let (per_rate, notes) = drift_fits(&groups, options, window);
    let points: Vec<DriftPoint> = per_rate.iter().flatten().cloned().collect();
    crate::output::create_out_dir(out)?;
    let mut files = vec![write_atomic(
        &out.join("drift.csv"),
        drift_csv(&points).as_bytes(),
    )?];
    let mut skipped = Vec::new();
    for of_rate in per_rate.iter().filter(|p| !p.is_empty()) {
        match fig_drift(of_rate, out)? {
            Outcome::Drawn { png, svg, .. } => files.extend([png, svg]),
            Outcome::Skipped(why) => skipped.push(format!("rate {}: {why}", of_rate[0].row.rate)),
        }
    }
    Ok(DriftOutcome {
        points,
        notes,
        files,
        skipped,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tails_then_windows_that_are_not_tails() {
        let sets = size_sets(&[1, 2, 3, 4, 5, 6], 3);
        let described: Vec<(&str, Vec<usize>)> =
            sets.iter().map(|(s, v)| (s.as_str(), v.clone())).collect();
        assert_eq!(
            described,
            vec![
                ("from", vec![1, 2, 3, 4, 5, 6]),
                ("from", vec![2, 3, 4, 5, 6]),
                ("from", vec![3, 4, 5, 6]),
                ("from", vec![4, 5, 6]),
                ("window", vec![1, 2, 3]),
                ("window", vec![2, 3, 4]),
                ("window", vec![3, 4, 5]),
            ]
        );
        // three sizes: one tail, no window; fewer: nothing
        assert_eq!(size_sets(&[1, 2, 3], 3).len(), 1);
        assert!(size_sets(&[1, 2], 3).is_empty());
        // a window as wide as the set is the first tail
        assert_eq!(size_sets(&[1, 2, 3, 4], 4).len(), 2);
    }
}

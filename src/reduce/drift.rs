//! The finite-size drift of the exponents: the scaling fits again on subsets of each
//! rate's sizes (every tail "the sizes from N_min up" that keeps at least three, and
//! every window of consecutive sizes), so that where the exponents go as the smallest
//! sizes are dropped is in plain sight. `shearperc drift` ([`crate::analyze::drift`])
//! reads the groups back from results.h5 and writes these fits (drift.csv,
//! [`crate::output::drift_csv`]) and their figure ([`crate::figures::drift`]).

use crate::reduce::curves::GroupCurves;
use crate::reduce::fits::{fit_all, rate_groups};
use crate::reduce::scaling::exponents::{ExponentsRow, FitOptions};
use rayon::prelude::*;

/// Which sizes a drift fit used.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SizeSet {
    /// Every size from N_min up.
    From,
    /// A window of consecutive sizes from N_min.
    Window,
}

impl SizeSet {
    /// As drift.csv spells it.
    pub fn as_str(self) -> &'static str {
        match self {
            SizeSet::From => "from",
            SizeSet::Window => "window",
        }
    }
}

/// One fit of a size set: its exponents.csv row (n_min, n_max, n_sizes say which
/// sizes) and the kind of set.
#[derive(Clone, Debug)]
pub struct DriftPoint {
    /// Tail or window.
    pub set: SizeSet,
    /// The fit.
    pub row: ExponentsRow,
}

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

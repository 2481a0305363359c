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
use crate::figures::drift::fig_drift;
use crate::figures::Outcome;
use crate::output::{drift_csv, results_h5, write_atomic};
use crate::reduce::drift::{drift_fits, DriftPoint};
use crate::reduce::scaling::exponents::FitOptions;
use std::path::{Path, PathBuf};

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
        drift_csv::to_text(&points).as_bytes(),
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

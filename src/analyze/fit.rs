//! Stages 5 and 7: the scaling fits on the groups' curves, then, after the
//! critical pass, eta from g(r), the nu(rate) law and the rigid clusters' fits.

use super::{AnalyzeOptions, AtCritical, Grouped, Progress};
use crate::reduce::fits::{self, FitReport};
use crate::reduce::scaling::exponents::ExponentsRow;

/// Everything the fits produced.
#[derive(Clone, Debug, Default)]
pub struct Fits {
    /// Fits of the connected clusters (exponents.csv, rate_law.json).
    pub report: FitReport,
    /// Rows of the rigid clusters' fits (exponents_rigid.csv); empty when none.
    pub rigid_rows: Vec<ExponentsRow>,
}

/// Stage 5: fit every rate group with at least three sizes (nothing with `--no-fit`).
pub fn fit_stage(
    grouped: &Grouped,
    options: &AnalyzeOptions,
    progress: &dyn Progress,
) -> FitReport {
    match &options.fit {
        Some(fo) => {
            progress.stage("scaling fits", None);
            fits::fit_all(&grouped.groups, fo)
        }
        None => FitReport::default(),
    }
}

/// Stage 7: what the fits need from the critical pass (eta from g(r) at f_c), the
/// rate law over the fitted groups, and the rigid clusters' own fits (their notes
/// prefixed `rigid: `).
pub fn finish_fits(
    mut report: FitReport,
    critical: &AtCritical,
    grouped: &Grouped,
    options: &AnalyzeOptions,
    progress: &dyn Progress,
) -> Fits {
    let Some(fo) = &options.fit else {
        return Fits {
            report,
            rigid_rows: Vec::new(),
        };
    };
    report.add_eta_from_gr(&critical.groups);
    report.add_rate_law(&options.rate_law);
    let mut rigid_rows = Vec::new();
    if let Some(rigid) = &grouped.rigid {
        progress.stage("rigid scaling fits", None);
        let rigid_fits = fits::fit_all(rigid, fo);
        rigid_rows = rigid_fits.rows();
        report
            .notes
            .extend(rigid_fits.notes.into_iter().map(|n| format!("rigid: {n}")));
    }
    Fits { report, rigid_rows }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn without_fits_nothing_is_added() {
        let options = AnalyzeOptions {
            fit: None,
            ..Default::default()
        };
        let grouped = Grouped {
            groups: Vec::new(),
            rigid: Some(Vec::new()),
            block_frames: Vec::new(),
            warnings: Vec::new(),
            start_up: Vec::new(),
            widths: Vec::new(),
            transitions: Vec::new(),
        };
        assert!(fit_stage(&grouped, &options, &super::super::Quiet)
            .fits
            .is_empty());
        let fits = finish_fits(
            FitReport::default(),
            &AtCritical::default(),
            &grouped,
            &options,
            &super::super::Quiet,
        );
        assert!(fits.report.notes.is_empty() && fits.rigid_rows.is_empty());
    }

    #[test]
    fn too_few_sizes_leave_a_note_and_no_rate_law() {
        let results: Vec<_> = [64, 256]
            .iter()
            .map(|&n| super::super::testing::result(&format!("r{n}"), n, &[Some(0.1)], 2))
            .collect();
        let grouped = Grouped {
            groups: crate::reduce::curves::group_runs(&results, &[0.1, 0.2], |_| 1),
            rigid: None,
            block_frames: vec![1, 1],
            warnings: Vec::new(),
            start_up: vec![None, None],
            widths: vec![None, None],
            transitions: vec![None, None],
        };
        let options = AnalyzeOptions::default();
        let report = fit_stage(&grouped, &options, &super::super::Quiet);
        assert!(report.fits.is_empty());
        let fits = finish_fits(
            report,
            &AtCritical::default(),
            &grouped,
            &options,
            &super::super::Quiet,
        );
        assert!(fits.report.rate_law.is_none());
        assert!(
            fits.report.notes[0].contains("at least three"),
            "{:?}",
            fits.report.notes
        );
    }
}

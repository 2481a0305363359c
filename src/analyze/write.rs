//! Stage 8: the output files, each through its owner in [`crate::output`]; and,
//! last of all, summary.json.

use super::{AnalyzeOptions, AtCritical, Fits, Grid, Grouped};
use crate::error::Result;
use crate::number::fmt_f64;
use crate::output::summary_json::{
    self, GroupSummary, IncompleteRun, OutputFile, RunSummary, Summary,
};
use crate::output::{curves_csv, exponents_csv, per_frame_csv, results_h5, write_atomic};
use crate::reduce::curves::GroupCurves;
use crate::reduce::runs::RunResult;
use std::collections::HashMap;
use std::path::PathBuf;

/// Stage 8: curves.csv, exponents.csv, rate_law.json, exponents_rigid.csv,
/// per_frame.csv (as asked) and results.h5, in that order.
pub fn write_outputs(
    results: &[RunResult],
    grid: &Grid,
    grouped: &Grouped,
    fits: &Fits,
    critical: &AtCritical,
    options: &AnalyzeOptions,
) -> Result<Vec<PathBuf>> {
    let out = &options.out;
    let mut written = vec![write_atomic(
        &out.join("curves.csv"),
        curves_csv::curves_csv(&grouped.groups, grouped.rigid.as_deref()).as_bytes(),
    )?];
    written.extend(super::write_fit_files(&fits.report, out)?);
    if !fits.rigid_rows.is_empty() {
        written.push(exponents_csv::write(
            &out.join("exponents_rigid.csv"),
            &fits.rigid_rows,
        )?);
    }
    if options.per_frame {
        let csv = per_frame_csv::per_frame_csv(results, &grid.thresholds);
        written.push(write_atomic(&out.join("per_frame.csv"), csv.as_bytes())?);
    }
    written.push(write_results_h5(
        results, grid, grouped, fits, critical, options,
    )?);
    Ok(written)
}

/// results.h5: groups with their runs' extras, then `/critical`, `/fits`,
/// `/rigid_groups`, `/snapshot`.
fn write_results_h5(
    results: &[RunResult],
    grid: &Grid,
    grouped: &Grouped,
    fits: &Fits,
    critical: &AtCritical,
    options: &AnalyzeOptions,
) -> Result<PathBuf> {
    let thresholds = grid
        .thresholds
        .iter()
        .map(|&t| fmt_f64(t))
        .collect::<Vec<_>>()
        .join(",");
    let metadata = [
        ("command", options.command.clone()),
        ("threshold_source", grid.source.as_str().to_string()),
        (
            "threshold_unit",
            options.threshold_unit.as_str().to_string(),
        ),
        ("thresholds", thresholds),
    ];
    results_h5::write_results(
        &options.out.join("results.h5"),
        &grouped.groups,
        &run_extras(&grouped.groups, results),
        &metadata,
        |file| {
            results_h5::write_critical(file, &critical.groups)?;
            results_h5::write_fits(file, &fits.report)?;
            if let Some(rigid) = &grouped.rigid {
                let root = file.create_group("rigid_groups")?;
                for (i, g) in rigid.iter().enumerate() {
                    results_h5::write_group(&root, &format!("g{i:03}"), g, &[])?;
                }
            }
            if let Some(s) = &critical.snapshot {
                results_h5::write_snapshot(file, s)?;
            }
            Ok(())
        },
    )
}

/// Per group, per grouped run, the extras of that run's result (matched by the
/// run directory the group records; the first result of a directory wins).
fn run_extras(groups: &[GroupCurves], results: &[RunResult]) -> Vec<Vec<results_h5::RunExtras>> {
    let mut by_dir: HashMap<String, &RunResult> = HashMap::new();
    for r in results {
        by_dir.entry(r.run.dir.display().to_string()).or_insert(r);
    }
    groups
        .iter()
        .map(|g| {
            g.runs
                .iter()
                .map(|rs| results_h5::RunExtras::from(by_dir[&rs.run]))
                .collect()
        })
        .collect()
}

/// What summary.json records about the analysis itself.
pub struct Provenance<'a> {
    /// The command line.
    pub command: &'a str,
    /// The threshold grid.
    pub grid: &'a Grid,
    /// Wall-clock seconds up to the figures.
    pub seconds: f64,
    /// One line per figure drawn or skipped.
    pub figures: Vec<String>,
    /// The runs that are not complete.
    pub incomplete: &'a [IncompleteRun],
    /// The output files summary.json vouches for.
    pub files: &'a [OutputFile],
}

/// Stage 10: summary.json, written last (its presence with `"complete": true`
/// marks a finished analysis of complete runs).
pub fn write_summary(
    provenance: Provenance,
    results: &[RunResult],
    grouped: &Grouped,
    fits: &Fits,
    critical: &AtCritical,
    options: &AnalyzeOptions,
) -> Result<PathBuf> {
    let pairs = super::group::quotient_pairs(grouped);
    let summary = Summary {
        complete: provenance.incomplete.is_empty(),
        allow_incomplete: options.allow_incomplete,
        incomplete_runs: provenance.incomplete,
        files: provenance.files,
        shearperc_version: env!("CARGO_PKG_VERSION"),
        command: provenance.command,
        threshold_source: provenance.grid.source.as_str(),
        threshold_unit: options.threshold_unit,
        thresholds: &provenance.grid.thresholds,
        groups: grouped
            .groups
            .iter()
            .zip(&grouped.start_up)
            .zip(&grouped.widths)
            .zip(&grouped.transitions)
            .map(|(((g, c), w), t)| GroupSummary {
                start_up: *c,
                transition_width: *w,
                transitions: *t,
                ..GroupSummary::of(g)
            })
            .collect(),
        runs: results
            .iter()
            .zip(&grouped.block_frames)
            .map(|(r, &b)| RunSummary::of(r, b))
            .collect(),
        warnings: &grouped.warnings,
        critical: &critical.groups,
        fit_notes: &fits.report.notes,
        exponents: fits.report.fits.iter().map(|f| &f.row).collect(),
        rate_law: fits.report.rate_law.as_ref(),
        width_scaling: super::group::width_scalings(grouped),
        quotient: pairs.nu,
        quotient_amplitudes: pairs.amplitudes,
        seconds: provenance.seconds,
        figures: provenance.figures,
        frames: results.iter().map(|r| r.frames.len()).sum(),
        contacts: results
            .iter()
            .flat_map(|r| r.bonds.iter())
            .map(|&b| b as u64)
            .sum(),
    };
    summary_json::write(&options.out.join("summary.json"), &summary)
}

#[cfg(test)]
mod tests {
    use super::super::testing::result;
    use super::*;

    #[test]
    fn extras_follow_the_groups_run_order() {
        let results = [
            result("a", 64, &[Some(0.1)], 1),
            result("b", 64, &[Some(0.2), None], 1),
        ];
        let mut groups = crate::reduce::curves::group_runs(&results, &[0.5], |_| 1);
        groups[0].runs.reverse();
        let extras = run_extras(&groups, &results);
        assert_eq!(extras.len(), 1);
        assert_eq!(extras[0][0].timesteps, vec![0, 100]);
        assert!(extras[0][0].first_spanning_force[1].is_nan());
        assert_eq!(extras[0][1].first_spanning_force, vec![0.1]);
    }
}

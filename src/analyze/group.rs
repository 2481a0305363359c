//! Stage 4: runs of the same ensemble (N, rate, phi, Kn) into groups with their
//! curves, resampled in blocks; the rigid-cluster twins with `--rigidity`; the
//! warnings of the sweep; the start-up checks and transition widths of each group.

use super::{AnalyzeOptions, Grid};
pub use crate::output::summary_json::IncompleteRun;
use crate::reduce::curves::GroupCurves;
use crate::reduce::runs::RunResult;
use crate::reduce::scaling::width::{
    transition_width, width_scaling, RunSpanningSeries, TransitionWidth, WidthScaling,
};

/// The groups of an analysis.
#[derive(Clone, Debug)]
pub struct Grouped {
    /// Groups of runs with their curves (sorted by rate, then N).
    pub groups: Vec<GroupCurves>,
    /// Rigid-cluster twins, index-aligned with `groups` (same runs, same blocks).
    pub rigid: Option<Vec<GroupCurves>>,
    /// Frames per resampling block, one per run result (in result order).
    pub block_frames: Vec<usize>,
    /// Warnings of the sweep (truncated last frames, incomplete runs, start-up
    /// transients), for summary.json.
    pub warnings: Vec<String>,
    /// Per group (index-aligned with `groups`), whether its first frames look like the
    /// rest ([`crate::reduce::steady_state::start_up_check`]).
    pub start_up: Vec<Option<crate::reduce::steady_state::StartUpCheck>>,
    /// Per group (index-aligned with `groups`), the spread of its frames' first
    /// spanning forces in both units ([`crate::reduce::scaling::width`]).
    pub widths: Vec<Option<TransitionWidth>>,
    /// Per group (index-aligned with `groups`), its frames' connected and rigid
    /// transitions ([`crate::reduce::transitions`]).
    pub transitions: Vec<Option<crate::reduce::transitions::Transitions>>,
}

/// Frames per resampling block of a run: from the integrated autocorrelation time of
/// its per-frame first spanning force (the frame's own critical threshold, which is
/// what P_s is built from), see [`crate::reduce::scaling::autocorrelation::block_length`].
/// Frames that never span count as the smallest threshold seen.
pub fn default_block_frames(run: &RunResult) -> usize {
    crate::reduce::scaling::autocorrelation::block_length(&run.first_spanning_series())
}

/// A group's transition width: the spread of its runs' first spanning forces
/// (and of their mean contact forces), with each run's block length.
fn group_width(
    g: &GroupCurves,
    runs: &[&RunResult],
    block_of: &dyn Fn(&RunResult) -> usize,
    options: &AnalyzeOptions,
) -> Option<TransitionWidth> {
    let frames: Vec<RunSpanningSeries> = runs
        .iter()
        .map(|r| RunSpanningSeries {
            first_spanning: &r.first_spanning_force,
            mean_force: &r.mean_force,
            block_frames: block_of(r),
            kept: r.data.first_spanning_kept.as_deref(),
        })
        .collect();
    transition_width(
        g.key.n_particles,
        &frames,
        options.threshold_unit,
        g.key.n_particles as u64,
    )
}

/// Stage 4: group the results.
pub fn group_stage(results: &[RunResult], grid: &Grid, options: &AnalyzeOptions) -> Grouped {
    let block_of = |r: &RunResult| {
        options
            .block_frames
            .unwrap_or_else(|| default_block_frames(r))
    };
    let in_unit = |mut groups: Vec<GroupCurves>| {
        for g in &mut groups {
            g.threshold_unit = options.threshold_unit;
        }
        groups
    };
    let groups = in_unit(crate::reduce::curves::group_runs(
        results,
        &grid.thresholds,
        block_of,
    ));
    let incomplete = incomplete_runs(results, options.max_frames);
    let rigid = options.rigidity.then(|| {
        in_unit(crate::reduce::curves::group_runs_of(
            results,
            &grid.thresholds,
            block_of,
            |r| &r.rigid_frames,
        ))
    });
    // each group's runs, matched once for both per-group checks
    let group_runs: Vec<Vec<&RunResult>> = groups
        .iter()
        .map(|g| crate::reduce::steady_state::runs_of(g, results))
        .collect();
    let start_up: Vec<_> = group_runs
        .iter()
        .map(|runs| crate::reduce::steady_state::start_up_check(runs))
        .collect();
    let widths = groups
        .iter()
        .zip(&group_runs)
        .map(|(g, runs)| group_width(g, runs, &block_of, options))
        .collect();
    let transitions = group_runs
        .iter()
        .map(|runs| {
            let runs: Vec<_> = runs.iter().map(|r| (&r.data, block_of(r))).collect();
            crate::reduce::transitions::transitions(&runs)
        })
        .collect();
    let transients = groups.iter().zip(&start_up).filter_map(|(g, c)| {
        c.as_ref()
            .and_then(|c| crate::reduce::steady_state::start_up_warning(g, c))
    });
    Grouped {
        block_frames: results.iter().map(block_of).collect(),
        warnings: truncation_warnings(results)
            .into_iter()
            .chain(incomplete_warnings(&incomplete))
            .chain(transients)
            .collect(),
        groups,
        rigid,
        start_up,
        widths,
        transitions,
    }
}

/// The indices of `grouped.groups` in each rate group, the rate groups in the order
/// of their first group.
fn rate_group_members(grouped: &Grouped) -> Vec<Vec<usize>> {
    let mut out: Vec<Vec<usize>> = Vec::new();
    for (k, g) in grouped.groups.iter().enumerate() {
        match out
            .iter_mut()
            .find(|m| grouped.groups[m[0]].key.same_rate_group(&g.key))
        {
            Some(members) => members.push(k),
            None => out.push(vec![k]),
        }
    }
    out
}

/// nu from the transition widths of each rate group with >= 3 sizes
/// ([`crate::reduce::scaling::width::width_scaling`]), in the groups' order.
pub fn width_scalings(grouped: &Grouped) -> Vec<WidthScaling> {
    rate_group_members(grouped)
        .iter()
        .filter_map(|members| {
            let widths: Vec<TransitionWidth> =
                members.iter().filter_map(|&k| grouped.widths[k]).collect();
            width_scaling(grouped.groups[members[0]].key.rate, &widths)
        })
        .collect()
}

/// nu and the amplitude exponents size pair by size pair in every rate group with >= 2
/// sizes ([`crate::reduce::scaling::quotient::pair_estimates`]), in the groups' order.
pub fn quotient_pairs(grouped: &Grouped) -> crate::reduce::scaling::quotient::PairEstimates {
    use crate::reduce::scaling::quotient::{pair_estimates, PairEstimates, QUOTIENT_REPLICATES};
    let mut all = PairEstimates::default();
    for members in rate_group_members(grouped) {
        let groups: Vec<&GroupCurves> = members.iter().map(|&k| &grouped.groups[k]).collect();
        let seed = groups[0].key.n_particles as u64;
        let pairs = pair_estimates(&groups, QUOTIENT_REPLICATES, seed);
        all.nu.extend(pairs.nu);
        all.amplitudes.extend(pairs.amplitudes);
    }
    all
}

/// Every run that is not complete, and why: fewer frames than its run.json plans
/// (unless `--max-frames` asked for fewer), no DONE marker where run.json names one,
/// or a last frame cut short (dropped from the analysis).
pub fn incomplete_runs(results: &[RunResult], max_frames: Option<usize>) -> Vec<IncompleteRun> {
    results
        .iter()
        .filter_map(|r| {
            let planned = r.run.config.as_ref().and_then(|c| c.configs);
            let wanted = planned.map(|p| max_frames.map_or(p, |m| p.min(m as u64)));
            let mut reasons = Vec::new();
            let written = r.frames.len() + r.discarded_frames + r.late_frames_dropped;
            if let Some(w) = wanted.filter(|&w| (written as u64) < w) {
                reasons.push(format!("{written} frames of the {w} that run.json plans"));
            }
            if r.run.done == Some(false) {
                reasons.push("no DONE marker (a run being written, killed or failed)".into());
            }
            if !r.truncations.is_empty() {
                reasons.push(format!(
                    "{} frame(s) cut short and dropped",
                    r.truncations.len()
                ));
            }
            (!reasons.is_empty()).then(|| IncompleteRun {
                run: r.run.dir.display().to_string(),
                frames: r.frames.len(),
                planned_frames: planned,
                done: r.run.done,
                truncated_frames: r.truncations.len(),
                reasons,
            })
        })
        .collect()
}

/// One warning per incomplete run.
fn incomplete_warnings(incomplete: &[IncompleteRun]) -> Vec<String> {
    incomplete
        .iter()
        .map(|r| format!("{}: incomplete: {}", r.run, r.reasons.join("; ")))
        .collect()
}

/// One warning per truncated last frame dropped from a dump.
fn truncation_warnings(results: &[RunResult]) -> Vec<String> {
    results
        .iter()
        .flat_map(|r| &r.truncations)
        .map(|t| {
            format!(
                "{}:{}: truncated last frame (timestep {}) dropped: {}",
                t.path.display(),
                t.line,
                t.timestep
                    .map(|v| v.to_string())
                    .unwrap_or_else(|| "?".into()),
                t.message
            )
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::super::{testing::result, GridSource};
    use super::*;
    use crate::frame::Truncation;

    fn grid() -> Grid {
        Grid {
            thresholds: vec![0.1, 0.2],
            source: GridSource::Given,
        }
    }

    #[test]
    fn runs_of_one_size_share_a_group() {
        let results = [
            result("a", 64, &[Some(0.1); 4], 2),
            result("b", 256, &[Some(0.1); 4], 2),
            result("c", 64, &[Some(0.1); 4], 2),
        ];
        let options = AnalyzeOptions {
            block_frames: Some(2),
            ..Default::default()
        };
        let grouped = group_stage(&results, &grid(), &options);
        let sizes: Vec<(usize, usize)> = grouped
            .groups
            .iter()
            .map(|g| (g.key.n_particles, g.runs.len()))
            .collect();
        assert_eq!(sizes, vec![(64, 2), (256, 1)]);
        assert_eq!(grouped.block_frames, vec![2, 2, 2]);
        assert!(grouped.rigid.is_none() && grouped.warnings.is_empty());
    }

    #[test]
    fn runs_short_of_their_plan_or_without_done_are_incomplete() {
        let mut r = result("a", 64, &[Some(0.1), Some(0.2)], 2);
        r.run.config = Some(crate::read::run_json::RunConfig {
            configs: Some(3),
            ..Default::default()
        });
        let grouped = group_stage(
            std::slice::from_ref(&r),
            &grid(),
            &AnalyzeOptions::default(),
        );
        assert_eq!(
            grouped.warnings,
            vec!["a: incomplete: 2 frames of the 3 that run.json plans"]
        );
        let incomplete = incomplete_runs(std::slice::from_ref(&r), None);
        assert_eq!(incomplete.len(), 1);
        assert_eq!(
            (incomplete[0].frames, incomplete[0].planned_frames),
            (2, Some(3))
        );
        let limited = AnalyzeOptions {
            max_frames: Some(2),
            ..Default::default()
        };
        let grouped = group_stage(std::slice::from_ref(&r), &grid(), &limited);
        assert!(grouped.warnings.is_empty());
        assert!(incomplete_runs(std::slice::from_ref(&r), Some(2)).is_empty());
        // every planned frame, but no DONE where run.json names one
        r.run.done = Some(false);
        let incomplete = incomplete_runs(std::slice::from_ref(&r), Some(2));
        assert_eq!(incomplete.len(), 1);
        assert!(incomplete[0].reasons[0].contains("no DONE"));
        r.run.done = Some(true);
        assert!(incomplete_runs(std::slice::from_ref(&r), Some(2)).is_empty());
    }

    #[test]
    fn truncated_frames_become_warnings() {
        let mut r = result("a", 64, &[None, Some(0.2)], 2);
        r.data.truncations.push(Truncation {
            path: "a/atoms.dump".into(),
            line: 12,
            timestep: None,
            message: "no ITEM: ATOMS".into(),
        });
        let options = AnalyzeOptions {
            rigidity: true,
            ..Default::default()
        };
        let grouped = group_stage(std::slice::from_ref(&r), &grid(), &options);
        assert_eq!(
            grouped.warnings,
            vec![
                "a/atoms.dump:12: truncated last frame (timestep ?) dropped: no ITEM: ATOMS",
                "a: incomplete: 1 frame(s) cut short and dropped"
            ]
        );
        assert_eq!(
            incomplete_runs(std::slice::from_ref(&r), None)[0].truncated_frames,
            1
        );
        assert_eq!(grouped.rigid.as_ref().map(Vec::len), Some(1));
        assert_eq!(grouped.block_frames, vec![default_block_frames(&r)]);
    }
}

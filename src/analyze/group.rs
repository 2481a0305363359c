//! Stage 4: runs of the same ensemble (N, rate, phi, Kn) into groups with their
//! curves, resampled in blocks; the rigid-cluster twins with `--rigidity`; the
//! warnings of the sweep.

use super::{AnalyzeOptions, Grid};
use crate::analysis::{self, RunResult};
use crate::curves::GroupCurves;

/// The groups of an analysis.
#[derive(Clone, Debug)]
pub struct Grouped {
    /// Groups of runs with their curves (sorted by rate, then N).
    pub groups: Vec<GroupCurves>,
    /// Rigid-cluster twins, index-aligned with `groups` (same runs, same blocks).
    pub rigid: Option<Vec<GroupCurves>>,
    /// Frames per resampling block, one per run result (in result order).
    pub block_frames: Vec<usize>,
    /// Warnings of the sweep (truncated last frames), for summary.json.
    pub warnings: Vec<String>,
}

/// Frames per resampling block of a run: from the integrated autocorrelation time of
/// its per-frame first spanning force (the frame's own critical threshold, which is
/// what P_s is built from), see [`crate::scaling::autocorrelation::block_length`].
/// Frames that never span count as the smallest threshold seen.
pub fn default_block_frames(run: &RunResult) -> usize {
    let floor = run
        .first_spanning_force
        .iter()
        .flatten()
        .copied()
        .fold(f64::INFINITY, f64::min);
    let series: Vec<f64> = run
        .first_spanning_force
        .iter()
        .map(|f| f.unwrap_or(if floor.is_finite() { floor } else { 0.0 }))
        .collect();
    crate::scaling::autocorrelation::block_length(&series)
}

/// Stage 4: group the results.
pub fn group_stage(results: &[RunResult], grid: &Grid, options: &AnalyzeOptions) -> Grouped {
    let block_of = |r: &RunResult| {
        options
            .block_frames
            .unwrap_or_else(|| default_block_frames(r))
    };
    let groups = analysis::group_runs(results, &grid.thresholds, block_of);
    let rigid = options
        .rigidity
        .then(|| analysis::group_runs_of(results, &grid.thresholds, block_of, |r| &r.rigid_frames));
    Grouped {
        groups,
        rigid,
        block_frames: results.iter().map(block_of).collect(),
        warnings: truncation_warnings(results),
    }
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

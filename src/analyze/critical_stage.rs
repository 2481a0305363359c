//! Stage 6: the second pass at f_c (M, g(r)) for every group, and the Fig. 1
//! snapshot. f_c is the fitted one where the group's rate group was fitted, else
//! the median first spanning force (P_s = 1/2). The pass itself is
//! [`crate::critical`]; this stage only chooses f_c and the snapshot, so the pass
//! can be replaced without touching the stages around it.

use super::{AnalyzeOptions, Grouped, Progress};
use crate::analysis::{PassOptions, RunResult};
use crate::critical::{self, GroupCritical, Snapshot};
use crate::curves::GroupCurves;
use crate::error::Result;
use crate::fits::FitReport;
use rayon::prelude::*;

/// What the critical pass produced.
#[derive(Clone, Debug, Default)]
pub struct AtCritical {
    /// One entry per group that has an f_c (same order as the groups).
    pub groups: Vec<GroupCritical>,
    /// The Fig. 1 frame, when any group has an f_c.
    pub snapshot: Option<Snapshot>,
}

/// Stage 6 (nothing with `--no-critical`).
pub fn critical_stage(
    results: &[RunResult],
    grouped: &Grouped,
    fits: &FitReport,
    options: &AnalyzeOptions,
    pass: &PassOptions,
    progress: &dyn Progress,
) -> Result<AtCritical> {
    let Some(copts) = &options.critical else {
        return Ok(AtCritical::default());
    };
    progress.stage("second pass at f_c (M, g(r))", None);
    let groups: Vec<GroupCritical> = grouped
        .groups
        .par_iter()
        .map(|g| {
            let members: Vec<&RunResult> = results
                .iter()
                .filter(|r| r.key.same_group(&g.key))
                .collect();
            match choose_f_c(g, &members, fits) {
                Some((f_c, source)) => {
                    critical::group_critical(&g.key, &members, f_c, source, pass, copts).map(Some)
                }
                None => Ok(None),
            }
        })
        .collect::<Result<Vec<_>>>()?
        .into_iter()
        .flatten()
        .collect();
    let snapshot = snapshot_of(results, &groups, pass)?;
    Ok(AtCritical { groups, snapshot })
}

/// f_c of a group and where it came from.
fn choose_f_c(
    group: &GroupCurves,
    members: &[&RunResult],
    fits: &FitReport,
) -> Option<(f64, &'static str)> {
    match fits.f_c_of(&group.key).filter(|f| f.is_finite()) {
        Some(f_c) => Some((f_c, "fit")),
        None => critical::median_first_spanning(members)
            .map(|f| (f, "median first spanning force (P_s = 1/2)")),
    }
}

/// The group Fig. 1 shows: the lowest rate, then N closest to the paper's 2048.
fn snapshot_group(critical: &[GroupCritical]) -> Option<&GroupCritical> {
    let order = |c: &GroupCritical| {
        (
            c.key.rate.unwrap_or(0.0),
            (c.key.n_particles as f64 / 2048.0).ln().abs(),
        )
    };
    critical.iter().min_by(|a, b| {
        order(a)
            .partial_cmp(&order(b))
            .unwrap_or(std::cmp::Ordering::Equal)
    })
}

/// Fig. 1 shows the first frame of the first run of [`snapshot_group`], at 0.9, 1.0
/// and 1.1 times that group's f_c (the paper's ratios).
fn snapshot_of(
    results: &[RunResult],
    critical: &[GroupCritical],
    pass: &PassOptions,
) -> Result<Option<Snapshot>> {
    let Some(c) = snapshot_group(critical) else {
        return Ok(None);
    };
    let Some(run) = results.iter().find(|r| r.key.same_group(&c.key)) else {
        return Ok(None);
    };
    let mut frames = run.run.frames(pass.pair_columns.as_ref())?;
    let Some(frame) = frames.next().transpose()? else {
        return Ok(None);
    };
    Ok(Some(Snapshot::of(
        &frame,
        c.key.clone(),
        [0.9 * c.f_c, c.f_c, 1.1 * c.f_c],
    )))
}

//! Stage 6: the critical observables at f_c (M, g(r)) for every group, read off the
//! sweep's records ([`crate::reduce::critical::group_critical`], no second pass over
//! the dumps), and the Fig. 1 snapshot. f_c is the fitted one where the group's
//! rate group was fitted, else the median first spanning force (P_s = 1/2).

use super::{AnalyzeOptions, Grid, Grouped, Progress, RunSource};
use crate::error::Result;
use crate::frame::pass::PassOptions;
use crate::read::dump::PairColumns;
use crate::reduce::critical::{GroupCritical, Snapshot};
use crate::reduce::curves::GroupCurves;
use crate::reduce::fits::FitReport;
use crate::reduce::runs::RunResult;

/// What the critical pass produced.
#[derive(Clone, Debug, Default)]
pub struct AtCritical {
    /// One entry per group that has an f_c (same order as the groups).
    pub groups: Vec<GroupCritical>,
    /// The Fig. 1 frame, when any group has an f_c.
    pub snapshot: Option<Snapshot>,
}

/// Stage 6 (nothing with `--no-critical`).
#[allow(clippy::too_many_arguments)]
pub fn critical_stage(
    results: &[RunResult],
    sources: &[RunSource],
    grouped: &Grouped,
    fits: &FitReport,
    grid: &Grid,
    options: &AnalyzeOptions,
    pass: &PassOptions,
    progress: &dyn Progress,
) -> Result<AtCritical> {
    let Some(copts) = &options.critical else {
        return Ok(AtCritical::default());
    };
    progress.stage("critical observables at f_c (M, g(r))", None);
    let groups: Vec<GroupCritical> = grouped
        .groups
        .iter()
        .filter_map(|g| {
            let members: Vec<&RunResult> = results
                .iter()
                .filter(|r| r.key.same_group(&g.key))
                .collect();
            let (f_c, source) = choose_f_c(g, &members, fits)?;
            crate::reduce::critical::group_critical(
                &g.key,
                &members,
                &grid.thresholds,
                f_c,
                source,
                copts,
            )
        })
        .collect();
    let snapshot = snapshot_of(
        results,
        sources,
        &groups,
        options.pair_columns.as_ref(),
        pass,
    )?;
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
        None => crate::reduce::critical::median_first_spanning(members)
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
/// A partial result holds that frame when N <= 2048; a run from dumps reads it.
fn snapshot_of(
    results: &[RunResult],
    sources: &[RunSource],
    critical: &[GroupCritical],
    columns: Option<&PairColumns>,
    pass: &PassOptions,
) -> Result<Option<Snapshot>> {
    let Some(c) = snapshot_group(critical) else {
        return Ok(None);
    };
    let Some(run) = results.iter().find(|r| r.key.same_group(&c.key)) else {
        return Ok(None);
    };
    let frame = match sources.iter().find(|s| s.dir() == run.run.dir) {
        Some(RunSource::Partial(p)) => match &p.first_frame {
            Some(frame) => frame.clone(),
            None => return Ok(None),
        },
        _ => match run.run.frames(columns)?.next().transpose()? {
            Some(frame) => frame,
            None => return Ok(None),
        },
    };
    Ok(Some(Snapshot::of(
        &frame,
        c.key.clone(),
        [0.9 * c.f_c, c.f_c, 1.1 * c.f_c],
        pass.threshold_unit,
    )))
}

#[cfg(test)]
mod tests {
    use super::super::testing::result;
    use super::*;
    use crate::group::GroupKey;

    fn at(n: usize, rate: f64) -> GroupCritical {
        GroupCritical {
            key: GroupKey {
                n_particles: n,
                rate: Some(rate),
                phi: None,
                kn: None,
            },
            f_c: 0.5,
            f_c_source: "fit".into(),
            frames: 1,
            m: 1.0,
            m_err: 0.0,
            largest_spanning: 1.0,
            r_edges: Vec::new(),
            r: Vec::new(),
            g: Vec::new(),
            g_err: Vec::new(),
            g_jackknife: Vec::new(),
            dg_df: Vec::new(),
            g_estimator: "exact".into(),
        }
    }

    #[test]
    fn snapshot_is_the_lowest_rate_nearest_2048() {
        let c = [
            at(1024, 1e-4),
            at(4096, 1e-5),
            at(2048, 1e-3),
            at(1024, 1e-5),
        ];
        let pick = snapshot_group(&c).unwrap();
        assert_eq!((pick.key.n_particles, pick.key.rate), (4096, Some(1e-5)));
        assert!(snapshot_group(&[]).is_none());
    }

    #[test]
    fn without_a_fit_f_c_is_the_median_first_spanning_force() {
        let r = result("a", 64, &[Some(0.3), Some(0.5), Some(0.4)], 1);
        let groups = crate::reduce::curves::group_runs(std::slice::from_ref(&r), &[0.5], |_| 1);
        let chosen = choose_f_c(&groups[0], &[&r], &FitReport::default());
        assert_eq!(
            chosen.map(|c| c.1),
            Some("median first spanning force (P_s = 1/2)")
        );
        let never = result("b", 64, &[None, None], 1);
        assert!(choose_f_c(&groups[0], &[&never], &FitReport::default()).is_none());
    }
}

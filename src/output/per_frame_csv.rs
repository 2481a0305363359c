//! `per_frame.csv` (`--per-frame`): one row per (run, frame, threshold) with the
//! frame's own observables (SPEC §4) before any averaging. The one writer.

use crate::number::fmt_f64;
use crate::reduce::runs::RunResult;

/// The columns of `per_frame.csv`.
pub const PER_FRAME_COLUMNS: &str = "run,n_particles,rate,timestep,f_t,wrap_x,wrap_y,wrap_both,largest,largest_wrap,chi_sum,first_spanning_force";

/// The columns added when the runs were analyzed with `--rigidity`, per frame (empty
/// where a frame has no value, or its partial predates the record): the first rigid
/// spanning force, the fraction of the frame's bonds kept there, and at the connected
/// first spanning force the spanning cluster's particles and the fractions of them in
/// its largest rigid cluster and in rigid clusters of >= 3 particles.
pub const RIGID_COLUMNS: &str = "rigid_first_spanning_force,rigid_first_spanning_kept_fraction,spanning_cluster_particles,spanning_cluster_largest_rigid_fraction,spanning_cluster_rigid_fraction";

/// The [`RIGID_COLUMNS`] cells of frame `f` of `r`, each led by a comma.
fn rigid_cells(r: &RunResult, f: usize) -> String {
    let at = |v: &Option<Vec<Option<f64>>>| {
        v.as_ref()
            .and_then(|v| v.get(f).copied().flatten())
            .map(fmt_f64)
            .unwrap_or_default()
    };
    let s = r
        .spanning_cluster_rigidity
        .as_ref()
        .and_then(|v| v.get(f).copied().flatten());
    format!(
        ",{},{},{},{},{}",
        at(&r.rigid_first_spanning_force),
        at(&r.rigid_first_spanning_kept),
        s.map(|s| s.particles.to_string()).unwrap_or_default(),
        s.map(|s| fmt_f64(s.largest_rigid_fraction))
            .unwrap_or_default(),
        s.map(|s| fmt_f64(s.rigid_fraction)).unwrap_or_default(),
    )
}

/// `per_frame.csv` text: one row per (run, frame, threshold); with rigid clusters, the
/// [`RIGID_COLUMNS`] too.
pub fn per_frame_csv(results: &[RunResult], thresholds: &[f64]) -> String {
    let rigid = results
        .iter()
        .any(|r| r.rigid_first_spanning_force.is_some());
    let mut out = String::from(PER_FRAME_COLUMNS);
    if rigid {
        out.push(',');
        out.push_str(RIGID_COLUMNS);
    }
    out.push('\n');
    for r in results {
        let run = r.run.dir.display().to_string();
        let rate = r.key.rate.map(fmt_f64).unwrap_or_default();
        for (f, obs) in r.frames.iter().enumerate() {
            let fs = r.first_spanning_force[f].map(fmt_f64).unwrap_or_default();
            let rigid_fs = if rigid {
                rigid_cells(r, f)
            } else {
                String::new()
            };
            for (k, &t) in thresholds.iter().enumerate() {
                out.push_str(&format!(
                    "{run},{},{rate},{},{},{},{},{},{},{},{},{fs}{rigid_fs}\n",
                    r.key.n_particles,
                    r.timesteps[f],
                    fmt_f64(t),
                    obs.wrap_x[k] as u8,
                    obs.wrap_y[k] as u8,
                    obs.wrap_both[k] as u8,
                    obs.largest[k],
                    obs.largest_wrap[k],
                    fmt_f64(obs.chi_sum[k])
                ));
            }
        }
    }
    out
}

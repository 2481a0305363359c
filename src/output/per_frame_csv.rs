//! `per_frame.csv` (`--per-frame`): one row per (run, frame, threshold) with the
//! frame's own observables (SPEC §4) before any averaging. The one writer.

use crate::number::fmt_f64;
use crate::reduce::runs::RunResult;

/// The columns of `per_frame.csv`.
pub const PER_FRAME_COLUMNS: &str = "run,n_particles,rate,timestep,f_t,wrap_x,wrap_y,wrap_both,largest,largest_wrap,chi_sum,first_spanning_force";

/// The column added when the runs were analyzed with `--rigidity`: the frame's first
/// rigid spanning force (empty: never spans).
pub const RIGID_FIRST_SPANNING_COLUMN: &str = "rigid_first_spanning_force";

/// `per_frame.csv` text: one row per (run, frame, threshold); with rigid clusters, one
/// more column, [`RIGID_FIRST_SPANNING_COLUMN`].
pub fn per_frame_csv(results: &[RunResult], thresholds: &[f64]) -> String {
    let rigid = results
        .iter()
        .any(|r| r.rigid_first_spanning_force.is_some());
    let mut out = String::from(PER_FRAME_COLUMNS);
    if rigid {
        out.push(',');
        out.push_str(RIGID_FIRST_SPANNING_COLUMN);
    }
    out.push('\n');
    for r in results {
        let run = r.run.dir.display().to_string();
        let rate = r.key.rate.map(fmt_f64).unwrap_or_default();
        for (f, obs) in r.frames.iter().enumerate() {
            let fs = r.first_spanning_force[f].map(fmt_f64).unwrap_or_default();
            let rigid_fs = match &r.rigid_first_spanning_force {
                Some(v) if rigid => format!(
                    ",{}",
                    v.get(f).copied().flatten().map(fmt_f64).unwrap_or_default()
                ),
                _ if rigid => ",".to_string(),
                _ => String::new(),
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

//! What is left of the runs under a root: atom-steps still to simulate, and the CPU
//! time and wall time that takes at the speed LAMMPS measured on the finished runs of
//! the same root (`Loop time of T on P procs for S steps with N atoms` in each run's
//! `log.lammps`: S N atom-steps in T P core-seconds). This is the whole-campaign ETA
//! that `shearperc check` prints (and `scripts/campaign.sh` after every run); the ETA
//! of one running run is [`super::progress`].
//!
//! Speed of a run still to do, in order of preference: the finished runs of the same
//! N and dt; of the same N; the nearest measured N scaled by the serial speed table
//! ([`super::params::measured_speed`]); the table itself. A measured speed includes
//! whatever shared the machine while it ran (nice, other jobs): an ETA for the same
//! conditions.

use super::check::{RunState, RunStatus};
use super::deck::RunDescription;
use super::params::measured_speed;
use super::progress::last_thermo_step;
use super::runner::read_description;
use crate::read::lammps_log::{measured_cost, MeasuredCost};
use std::path::Path;

/// What is left of the runs of one root.
#[derive(Clone, Debug, PartialEq)]
pub struct Remaining {
    /// Runs not yet done (planned, partial or running).
    pub runs_left: usize,
    /// Of them, running now.
    pub running: usize,
    /// Atom-steps still to simulate.
    pub atom_steps: f64,
    /// Core-seconds that takes at the speeds used.
    pub core_seconds: f64,
    /// Finished runs whose logs gave the measured speeds (none: every speed is the
    /// table's).
    pub measured_runs: usize,
    /// Frames written by every run (done or not), and planned.
    pub frames_written: u64,
    /// Frames planned, every run.
    pub frames_planned: u64,
}

struct Finished {
    n: u64,
    dt: f64,
    cost: MeasuredCost,
}

fn run_cost(dir: &Path) -> Option<MeasuredCost> {
    let text = std::fs::read_to_string(dir.join("log.lammps")).ok()?;
    let cost = measured_cost(&text);
    cost.speed().map(|_| cost)
}

/// Atom-steps still to do of one run: all of them for a planned run; from the last
/// thermo step for one under way (the relaxation counted done once shear began).
fn atom_steps_left(dir: &Path, d: &RunDescription, state: RunState) -> f64 {
    let n = d.params.n_particles as f64;
    let total = d.plan.total_steps() as f64;
    match state {
        RunState::Planned => n * total,
        RunState::Partial | RunState::Running => {
            let step = last_thermo_step(&dir.join("log.lammps")).unwrap_or(0);
            n * d.plan.last_frame_step.saturating_sub(step) as f64
        }
        RunState::Done | RunState::Pruned | RunState::Corrupt => 0.0,
    }
}

/// The speed for a run of `n` particles at `dt` (the table's only when nothing here
/// has finished).
fn speed_for(n: u64, dt: f64, finished: &[Finished]) -> f64 {
    let pooled = |keep: &dyn Fn(&Finished) -> bool| {
        let mut c = MeasuredCost::default();
        finished
            .iter()
            .filter(|f| keep(f))
            .for_each(|f| c.add(f.cost));
        c.speed()
    };
    if let Some(s) = pooled(&|f| f.n == n && f.dt == dt) {
        return s;
    }
    if let Some(s) = pooled(&|f| f.n == n) {
        return s;
    }
    let ln = |m: u64| (m as f64).ln();
    if let Some(near) = finished
        .iter()
        .min_by(|a, b| (ln(a.n) - ln(n)).abs().total_cmp(&(ln(b.n) - ln(n)).abs()))
    {
        let m = near.n;
        if let Some(s) = pooled(&|f| f.n == m) {
            return s * measured_speed(n) / measured_speed(m);
        }
    }
    measured_speed(n)
}

/// What is left of the runs whose states are `statuses`.
pub fn remaining(statuses: &[RunStatus]) -> Remaining {
    let mut finished = Vec::new();
    let mut left = Vec::new();
    for s in statuses {
        let Ok(d) = read_description(&s.dir) else {
            continue;
        };
        match s.state {
            RunState::Done | RunState::Pruned => {
                if let Some(cost) = run_cost(&s.dir) {
                    finished.push(Finished {
                        n: d.params.n_particles,
                        dt: d.params.dt,
                        cost,
                    });
                }
            }
            RunState::Planned | RunState::Partial | RunState::Running => {
                left.push((atom_steps_left(&s.dir, &d, s.state), d, s.state))
            }
            RunState::Corrupt => {}
        }
    }
    let mut r = Remaining {
        runs_left: left.len(),
        running: left
            .iter()
            .filter(|(_, _, s)| *s == RunState::Running)
            .count(),
        atom_steps: 0.0,
        core_seconds: 0.0,
        measured_runs: finished.len(),
        frames_written: statuses.iter().map(|s| s.frames).sum(),
        frames_planned: statuses.iter().map(|s| s.planned).sum(),
    };
    for (steps, d, _) in &left {
        r.atom_steps += steps;
        r.core_seconds += steps / speed_for(d.params.n_particles, d.params.dt, &finished);
    }
    r
}

impl Remaining {
    /// One line: what is left, its CPU time, and the wall time at `jobs` runs at once.
    pub fn line(&self, root: &Path, jobs: usize) -> String {
        let frames = format!(
            "{}/{} frames written",
            self.frames_written, self.frames_planned
        );
        if self.runs_left == 0 {
            return format!("{}: {frames}, nothing left to simulate", root.display());
        }
        let cpu = std::time::Duration::from_secs_f64(self.core_seconds);
        let wall = std::time::Duration::from_secs_f64(self.core_seconds / jobs.max(1) as f64);
        let source = match self.measured_runs {
            0 => "the serial speed table (docs/producer.md): no finished run here yet".into(),
            m => format!("the speed measured on {m} finished run(s) here"),
        };
        format!(
            "{}: {frames}; {} run(s) left ({} running): {:.3e} atom-steps, about {} of CPU at \
             {source}; ETA about {} at {} run(s) at a time",
            root.display(),
            self.runs_left,
            self.running,
            self.atom_steps,
            super::progress::duration_words(cpu),
            super::progress::duration_words(wall),
            jobs.max(1)
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn speed_prefers_the_same_size_and_dt_then_scales_the_nearest() {
        let f = |n, dt, steps: f64, secs| Finished {
            n,
            dt,
            cost: MeasuredCost {
                atom_steps: steps,
                core_seconds: secs,
            },
        };
        let done = [f(2048, 0.2, 4e9, 400.0), f(2048, 0.05, 1e9, 200.0)];
        assert_eq!(speed_for(2048, 0.2, &done), 1e7);
        assert_eq!(speed_for(2048, 0.1, &done), 5e9 / 600.0);
        let s = speed_for(8192, 0.2, &done);
        let want = 5e9 / 600.0 * measured_speed(8192) / measured_speed(2048);
        assert!((s - want).abs() < 1e-6 * want, "{s} {want}");
        assert_eq!(speed_for(8192, 0.2, &[]), measured_speed(8192));
    }
}

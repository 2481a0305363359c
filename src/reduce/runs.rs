//! Runs as the reducers take them: a run's [`RunResult`] (the run, its ensemble key,
//! and what the sweep computed), made by sweeping its frames ([`analyse_run`]), and
//! any other per-frame analysis streamed over a run's frames ([`for_each_frame`]).

use crate::error::Result;
use crate::frame::correlation::RadialBins;
use crate::frame::pass::{FrameAnalysis, PassOptions};
use crate::frame::sweep::{sweep_frames, RunData};
use crate::frame::Truncation;
use crate::group::GroupKey;
use crate::read::dump::Run;

/// What one run produced: the run, its ensemble key, and the computed [`RunData`]
/// (reachable directly through `Deref`, e.g. `result.frames`).
#[derive(Clone, Debug)]
pub struct RunResult {
    /// The run.
    pub run: Run,
    /// Its ensemble key.
    pub key: GroupKey,
    /// What the sweep computed (the part cached on disk for resuming).
    pub data: RunData,
}

impl std::ops::Deref for RunResult {
    type Target = RunData;
    fn deref(&self) -> &RunData {
        &self.data
    }
}

/// The ensemble key of a run: N, rate, phi, Kn from run.json, else N from the dump.
pub fn group_key(run: &Run, n_from_dump: usize) -> GroupKey {
    let c = run.config.clone().unwrap_or_default();
    GroupKey {
        n_particles: n_from_dump,
        rate: c.rate,
        phi: c.phi,
        kn: c.kn,
    }
}

impl RunResult {
    /// A result of `run` from its computed data (e.g. read back from the cache).
    pub fn new(run: &Run, data: RunData) -> RunResult {
        RunResult {
            run: run.clone(),
            key: group_key(run, data.n_particles),
            data,
        }
    }

    /// The per-frame first spanning force as a series for autocorrelation times (the
    /// frame's own critical threshold, what P_s is built from); frames that never
    /// span count as the smallest threshold seen.
    pub fn first_spanning_series(&self) -> Vec<f64> {
        let floor = self
            .first_spanning_force
            .iter()
            .flatten()
            .copied()
            .fold(f64::INFINITY, f64::min);
        let floor = if floor.is_finite() { floor } else { 0.0 };
        self.first_spanning_force
            .iter()
            .map(|f| f.unwrap_or(floor))
            .collect()
    }
}

/// Sweep every frame of one run.
pub fn analyse_run(
    run: &Run,
    thresholds: &[f64],
    options: &PassOptions,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<RunResult> {
    // g(r) bins from the first frame's cell (its area, so every frame's).
    let bins = match &options.pair_counts {
        Some(c) => run
            .frames(options.pair_columns.as_ref())?
            .next()
            .transpose()?
            .map(|frame| RadialBins::up_to_eta_window(&frame.cell, c.bins)),
        None => None,
    };
    let data = sweep_frames(
        run.frames(options.pair_columns.as_ref())?,
        &run.atoms,
        run.config.as_ref().and_then(|c| c.n_particles),
        thresholds,
        options,
        bins.as_ref(),
        progress,
    )?;
    Ok(RunResult::new(run, data))
}

/// Stream the frames of `run`, analysing each on the thread pool, in order, and
/// hand each output to `sink`. Returns the truncated frames dropped at the end.
pub fn for_each_frame<A: FrameAnalysis>(
    run: &Run,
    options: &PassOptions,
    analysis: &A,
    sink: impl FnMut(i64, A::Output),
) -> Result<Vec<Truncation>> {
    crate::frame::pass::stream(
        run.frames(options.pair_columns.as_ref())?,
        options,
        analysis,
        sink,
    )
}

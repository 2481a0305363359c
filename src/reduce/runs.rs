//! Runs as the reducers take them: a run's [`RunResult`] (the run, its ensemble key,
//! and what the sweep computed), made by sweeping its frames ([`analyze_run`]), and
//! any other per-frame analysis streamed over a run's frames ([`for_each_frame`]);
//! and what a sweep is ([`SweepSpec`]).

use crate::error::Result;
use crate::frame::correlation::{CriticalOptions, RadialBins};
use crate::frame::pass::{FrameAnalysis, PassOptions};
use crate::frame::sweep::{sweep_frames, RunData};
use crate::frame::thresholds::ThresholdUnit;
use crate::frame::Truncation;
use crate::group::GroupKey;
use crate::read::dump::{PairColumns, Run};
use serde::{Deserialize, Serialize};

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

/// Sweep every frame of one run (`columns`: the pair column roles given on the command
/// line, else run.json's, else the defaults).
pub fn analyze_run(
    run: &Run,
    columns: Option<&PairColumns>,
    thresholds: &[f64],
    options: &PassOptions,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<RunResult> {
    // g(r) bins from the first frame's cell (its area, so every frame's).
    let bins = match &options.pair_counts {
        Some(c) => run
            .frames(columns)?
            .next()
            .transpose()?
            .map(|frame| RadialBins::up_to_eta_window(&frame.cell, c.bins)),
        None => None,
    };
    let data = sweep_frames(
        run.frames(columns)?,
        &run.atoms,
        run.config.as_ref().and_then(|c| c.n_particles),
        thresholds,
        options,
        bins.as_ref(),
        progress,
    )?;
    Ok(RunResult::new(run, data))
}

/// Stream the frames of `run`, analyzing each on the thread pool, in order, and
/// hand each output to `sink`. Returns the truncated frames dropped at the end.
pub fn for_each_frame<A: FrameAnalysis>(
    run: &Run,
    columns: Option<&PairColumns>,
    options: &PassOptions,
    analysis: &A,
    sink: impl FnMut(i64, A::Output),
) -> Result<Vec<Truncation>> {
    crate::frame::pass::stream(run.frames(columns)?, options, analysis, sink)
}

/// What a run's sweep is: everything its result depends on besides the frames, that
/// is its threshold grid and its [`SweepSettings`]. The cache key hashes it, a partial
/// records it (its `options` attribute, as JSON: the grid's bits, then the settings'
/// keys at the same level) and partials merge only when theirs agree exactly
/// ([`SweepSpec::differences`]).
#[derive(Clone, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct SweepSpec {
    /// Threshold grid, ascending, as f64 bit patterns (exact comparison).
    pub thresholds: Vec<u64>,
    /// Everything else the sweep is run with.
    #[serde(flatten)]
    pub settings: SweepSettings,
}

/// A sweep's settings apart from its grid: known before the grid is (the pilot frames
/// that choose the grid are swept with them), and what a pass over the frames is run
/// with ([`SweepSettings::pass`]).
#[derive(Clone, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct SweepSettings {
    /// Unit of the thresholds.
    pub threshold_unit: ThresholdUnit,
    /// Pair column roles given on the command line, if any.
    pub pair_columns: Option<PairColumns>,
    /// Frame limit per run.
    pub max_frames: Option<usize>,
    /// Rigid clusters swept too.
    pub rigidity: bool,
    /// g(r) options (None: no pair counts).
    pub critical: Option<CriticalOptions>,
}

impl SweepSettings {
    /// The options of a pass that sweeps with these settings, `batch` frames at a time.
    pub fn pass(&self, batch: usize) -> PassOptions {
        PassOptions {
            rigidity: self.rigidity,
            max_frames: self.max_frames,
            batch,
            pair_counts: self.critical.clone(),
            threshold_unit: self.threshold_unit,
        }
    }
}

impl SweepSpec {
    /// The threshold grid.
    pub fn thresholds(&self) -> Vec<f64> {
        self.thresholds.iter().map(|&b| f64::from_bits(b)).collect()
    }

    /// Names of the options in which `self` and `other` differ.
    pub fn differences(&self, other: &SweepSpec) -> Vec<&'static str> {
        let mut d = Vec::new();
        if self.thresholds != other.thresholds {
            d.push("threshold grid");
        }
        if self.settings.threshold_unit != other.settings.threshold_unit {
            d.push("threshold unit");
        }
        if self.settings.pair_columns != other.settings.pair_columns {
            d.push("--pair-columns");
        }
        if self.settings.max_frames != other.settings.max_frames {
            d.push("--max-frames");
        }
        if self.settings.rigidity != other.settings.rigidity {
            d.push("--rigidity");
        }
        if self.settings.critical != other.settings.critical {
            d.push(
                "g(r) options (--no-critical, --gr-bins, --gr-references, --critical-block-frames)",
            );
        }
        d
    }
}

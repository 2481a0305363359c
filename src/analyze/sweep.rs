//! Stages 1 and 3: find the runs, then sweep every run's frames over the grid into
//! one [`RunResult`] per run (in parallel, resuming from `OUT/.cache`).

use super::{AnalyzeOptions, Grid, Progress};
use crate::error::{Error, Result};
use crate::frame::analysis::{self, PassOptions, RunResult};
use crate::output::{self, cache};
use crate::read::dump::{self, Run};
use rayon::prelude::*;

/// Where one run's sweep data come from. Every source yields the same
/// [`RunResult`], so the stages after the sweep do not know which it was.
///
/// Today a run is read from its dumps (or, when `OUT/.cache` has it, from the
/// cache). A per-run partial result file (issue 10) is one more variant here,
/// answered by reading that file instead of sweeping frames.
#[derive(Clone, Debug)]
pub enum RunSource {
    /// A run directory with atoms and pairs dumps.
    Dumps(Run),
}

/// Stage 1: the run directories below the inputs; creates the output directory
/// and checks that it is writable before any work is done.
pub fn discover_runs(options: &AnalyzeOptions) -> Result<Vec<Run>> {
    let runs = dump::discover(&options.inputs)?;
    std::fs::create_dir_all(&options.out).map_err(|e| Error::io(&options.out, e))?;
    output::probe_writable(&options.out)?;
    Ok(runs)
}

/// Stage 3: one result per source, in the order of `sources`.
pub fn sweep_stage(
    sources: &[RunSource],
    grid: &Grid,
    options: &AnalyzeOptions,
    pass: &PassOptions,
    progress: &dyn Progress,
) -> Result<Vec<RunResult>> {
    progress.stage("sweeping thresholds", None);
    sources
        .par_iter()
        .map(|source| match source {
            RunSource::Dumps(run) => sweep_run(run, grid, options, pass, progress),
        })
        .collect()
}

/// One run from its dumps, through the cache when `options.cache`.
fn sweep_run(
    run: &Run,
    grid: &Grid,
    options: &AnalyzeOptions,
    pass: &PassOptions,
    progress: &dyn Progress,
) -> Result<RunResult> {
    let advance = |n: u64| progress.advance(n);
    let key = cache::CacheKey {
        pair_columns: &options.pair_columns,
        max_frames: options.max_frames,
        rigidity: options.rigidity,
    };
    let entry = options
        .cache
        .then(|| cache::entry(&options.out.join(".cache"), run, &grid.thresholds, key));
    if let Some(cached) = entry.as_deref().and_then(cache::read) {
        advance(cached.frames.len() as u64);
        return Ok(RunResult::new(run, cached));
    }
    let result = analysis::analyse_run(run, &grid.thresholds, pass, &advance)?;
    if let Some(path) = &entry {
        cache::write(path, &result.data)?;
    }
    Ok(result)
}

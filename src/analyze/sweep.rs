//! Stages 1 and 3: find the runs, then sweep every run's frames over the grid into
//! one [`RunResult`] per run (in parallel, resuming from `OUT/.cache`).

use super::{AnalyzeOptions, Grid, Progress};
use crate::error::Result;
use crate::frame::pass::PassOptions;
use crate::output::cache;
use crate::output::partial::Partial;
use crate::read::dump::Run;
use crate::reduce::runs::RunResult;
use rayon::prelude::*;
use std::path::{Path, PathBuf};

/// Where one run's sweep data come from. Every source yields the same
/// [`RunResult`], so the stages after the sweep do not know which it was.
///
/// A run is read from its dumps (or, when `OUT/.cache` has it, from the cache), or
/// taken from its partial result file (`*.partial.h5`, [`crate::output::partial`]).
#[derive(Clone, Debug)]
pub enum RunSource {
    /// A run directory with atoms and pairs dumps.
    Dumps(Box<Run>),
    /// A partial result: the run's sweep data computed earlier.
    Partial(Box<Partial>),
}

impl RunSource {
    /// The run's directory (as recorded).
    pub fn dir(&self) -> &Path {
        match self {
            RunSource::Dumps(run) => &run.dir,
            RunSource::Partial(p) => &p.result.run.dir,
        }
    }

    /// The first frame, when the source holds it without reading dumps.
    pub fn stored_first_frame(&self) -> Option<&crate::frame::Frame> {
        match self {
            RunSource::Dumps(_) => None,
            RunSource::Partial(p) => p.first_frame.as_ref(),
        }
    }
}

/// Stage 3: one result per source, in the order of `sources` (sorted by run
/// directory, whatever their kind, so the order never depends on where a run's
/// data came from).
pub fn sweep_stage(
    sources: &[RunSource],
    grid: &Grid,
    options: &AnalyzeOptions,
    pass: &PassOptions,
    progress: &dyn Progress,
) -> Result<Vec<RunResult>> {
    progress.stage("sweeping thresholds", None);
    let swept: Vec<(RunResult, Option<PathBuf>)> = sources
        .par_iter()
        .map(|source| match source {
            RunSource::Dumps(run) => sweep_run(run, grid, options, pass, progress),
            RunSource::Partial(p) => {
                progress.advance(p.result.frames.len() as u64);
                Ok((p.result.clone(), None))
            }
        })
        .collect::<Result<_>>()?;
    if options.cache {
        let used: Vec<PathBuf> = swept.iter().filter_map(|(_, e)| e.clone()).collect();
        cache::clean(&options.out.join(".cache"), &used)?;
    }
    Ok(swept.into_iter().map(|(r, _)| r).collect())
}

/// One run from its dumps, through the cache when `options.cache` (with the cache
/// entry it used).
fn sweep_run(
    run: &Run,
    grid: &Grid,
    options: &AnalyzeOptions,
    pass: &PassOptions,
    progress: &dyn Progress,
) -> Result<(RunResult, Option<PathBuf>)> {
    let advance = |n: u64| progress.advance(n);
    let entry = match options.cache {
        true => Some(cache::entry(
            &options.out.join(".cache"),
            run,
            &options.sweep_spec(&grid.thresholds),
        )?),
        false => None,
    };
    if let Some(cached) = entry.as_deref().and_then(cache::read) {
        advance(cached.frames.len() as u64);
        return Ok((RunResult::new(run, cached), entry));
    }
    let result = crate::reduce::runs::analyze_run(
        run,
        options.pair_columns.as_ref(),
        &grid.thresholds,
        pass,
        &advance,
    )?;
    if let Some(path) = &entry {
        cache::write(path, &result.data)?;
    }
    Ok((result, entry))
}

//! `--partial FILE`: sweep the one run of the inputs and write its partial result
//! ([`crate::output::partial`]) instead of the analysis' files.

use super::{AnalyzeOptions, AnalyzeOutcome, Progress};
use crate::error::{Error, Result};

use crate::output::partial::{self, RunIdentity};
use crate::read::dump;
use std::path::Path;

/// Write the partial of the one run under `options.inputs` to `options.partial`.
pub fn write_partial(options: &AnalyzeOptions, progress: &dyn Progress) -> Result<AnalyzeOutcome> {
    let dest = options.partial.as_ref().expect("called with --partial");
    let runs = dump::discover(&options.inputs)?;
    let [run] = &runs[..] else {
        return Err(Error::Invalid(format!(
            "--partial analyses exactly one run directory; {} found under the inputs",
            runs.len()
        )));
    };
    let thresholds = check_partial_options(options, dest)?;
    if let Some(dir) = dest.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    }
    progress.stage("sweeping thresholds", None);
    let identity = RunIdentity::of(run)?;
    let pass = options.pass();
    let result = crate::reduce::runs::analyze_run(
        run,
        options.pair_columns.as_ref(),
        &thresholds,
        &pass,
        &|n| progress.advance(n),
    )?;
    let incomplete =
        super::group::incomplete_runs(std::slice::from_ref(&result), options.max_frames);
    if let Some(r) = incomplete.first().filter(|_| !options.allow_incomplete) {
        return Err(Error::input(
            &run.dir,
            format!(
                "incomplete run: {}; no partial written: let the run finish, or give --allow-incomplete (the partial records it, and a merge of it needs --allow-incomplete too)",
                r.reasons.join("; ")
            ),
        ));
    }
    let first_frame = if result.n_particles <= partial::SNAPSHOT_MAX_N {
        run.frames(options.pair_columns.as_ref())?
            .next()
            .transpose()?
    } else {
        None
    };
    // the content hash taken before the sweep is what the partial records (and what
    // prune checks the dumps against later); that the dumps were not written meanwhile
    // needs only their size, mtime and ends
    if !RunIdentity::unchanged_since(run, &identity)? {
        return Err(Error::input(
            &run.dir,
            "the dumps changed while they were analyzed (is the run still being written?)",
        ));
    }
    let written = partial::write(
        dest,
        &result,
        &options.sweep_spec(&thresholds),
        &identity,
        first_frame.as_ref(),
    )?;
    Ok(AnalyzeOutcome {
        groups: Vec::new(),
        runs: vec![result],
        written: vec![written],
        warnings: incomplete
            .iter()
            .map(|r| format!("{}: incomplete: {}", r.run, r.reasons.join("; ")))
            .collect(),
        critical: Vec::new(),
        fits: crate::reduce::fits::FitReport::default(),
    })
}

/// What a partial needs of the options: no strain cut (a partial keeps every frame; the
/// cuts are made when partials are merged), a threshold grid (every partial of a group
/// shares one), and a file name that analyses recognise. Returns the grid.
fn check_partial_options(options: &AnalyzeOptions, dest: &Path) -> Result<Vec<f64>> {
    if let Some(cut) = options.discard_strain {
        return Err(Error::Invalid(format!(
            "--partial with --discard-strain {cut}: a partial keeps every frame of its run; give --discard-strain when the partials are merged"
        )));
    }
    if let Some(cut) = options.max_strain {
        return Err(Error::Invalid(format!(
            "--partial with --max-strain {cut}: a partial keeps every frame of its run; give --max-strain when the partials are merged"
        )));
    }
    let thresholds = match &options.thresholds {
        Some(t) if !t.is_empty() => t.clone(),
        _ => {
            return Err(Error::Invalid(
                "--partial needs --thresholds: every partial of a group must share one grid (docs/partials.md says how to pick it)"
                    .into(),
            ))
        }
    };
    if !partial::is_partial_name(dest) {
        return Err(Error::Invalid(format!(
            "--partial {}: the file name must end in {}, so that analyses find it",
            dest.display(),
            partial::SUFFIX
        )));
    }
    Ok(thresholds)
}

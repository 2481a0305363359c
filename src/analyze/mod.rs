//! `shearperc-analyze` as a library call, one stage after another (see
//! `docs/architecture.md`):
//!
//! ```text
//! discover runs → choose grid → sweep runs → group → fit → critical → finish fits
//!               → write outputs → figures → summary.json
//! ```
//!
//! Each stage is a function with its own input and output types; [`analyze`] only
//! wires them. The binary parses arguments and shows progress.

mod across_rates;
mod critical_stage;
mod draw;
mod drift;
mod fit;
mod grid;
mod group;
mod inputs;
mod partial;
mod realizations;
mod refit;
mod sweep;
mod systematics;
mod write;

pub use across_rates::{combine_rates, AcrossRates};
pub use critical_stage::{critical_stage, AtCritical};
pub use draw::{draw_stage, figure_data, Drawn};
pub use drift::{drift, DriftOutcome};
pub use fit::{finish_fits, fit_stage, Fits};
pub use grid::{choose_grid, Grid, GridSource};
pub use group::{default_block_frames, group_stage, Grouped};
pub use inputs::{discover_inputs, Inputs};
pub use partial::write_partial;
pub use realizations::{
    plan as plan_realizations, realizations, RatePlan, RealizationsOptions, RealizationsOutcome,
};
pub use refit::{refit, write_fit_files};
pub use sweep::{sweep_stage, RunSource};
pub use systematics::{budget, BudgetInputs};
pub use write::{write_outputs, write_summary, Provenance};

use crate::error::Result;
use crate::frame::pass::PassOptions;
use crate::output::commit::{OutLock, StagedOutputs};
use crate::read::dump::PairColumns;
use crate::reduce::critical::GroupCritical;
use crate::reduce::curves::GroupCurves;
use crate::reduce::runs::{RunResult, SweepSettings, SweepSpec};
use std::path::PathBuf;
use std::time::Instant;

/// Options of one analysis.
#[derive(Clone, Debug)]
pub struct AnalyzeOptions {
    /// Run directories or trees of them.
    pub inputs: Vec<PathBuf>,
    /// Output directory (created).
    pub out: PathBuf,
    /// Threshold grid (ascending); None: chosen from pilot frames.
    pub thresholds: Option<Vec<f64>>,
    /// Points of an automatic grid.
    pub threshold_count: usize,
    /// Pilot frames per run for the automatic grid.
    pub pilot_frames: usize,
    /// Pair column roles from the command line.
    pub pair_columns: Option<PairColumns>,
    /// At most this many frames per run.
    pub max_frames: Option<usize>,
    /// Frames per resampling block (None: automatic).
    pub block_frames: Option<usize>,
    /// Write per-frame observables.
    pub per_frame: bool,
    /// The command line, for provenance.
    pub command: String,
    /// Run the scaling fits (rate groups with at least three sizes); None skips them.
    pub fit: Option<crate::reduce::scaling::exponents::FitOptions>,
    /// Options of the nu(rate) law.
    pub rate_law: crate::reduce::scaling::power_law::RateLawOptions,
    /// Also rigid clusters by the (2,3) pebble game: rigid_* columns in curves.csv,
    /// /rigid_groups in results.h5, and their fits in exponents_rigid.csv.
    pub rigidity: bool,
    /// Draw the figures into `out/figures` after the analysis.
    pub figures: bool,
    /// Cache finished runs in `out/.cache` and reuse them (resuming a killed analysis).
    pub cache: bool,
    /// The critical observables (M, g(r) at f_c, snapshot); None skips them.
    pub critical: Option<crate::frame::correlation::CriticalOptions>,
    /// Analyze the one run of the inputs into this partial result file and write
    /// nothing else ([`crate::output::partial`]).
    pub partial: Option<PathBuf>,
    /// Unit of the thresholds: absolute force (the paper's) or each frame's mean
    /// contact force. Partials of the other unit among the inputs are set aside.
    pub threshold_unit: crate::frame::thresholds::ThresholdUnit,
    /// Analyze incomplete runs (fewer frames than run.json plans, no DONE, frames
    /// cut short) without failing; summary.json still lists them and says
    /// `"complete": false`.
    pub allow_incomplete: bool,
    /// Drop every run's frames at a shear strain below this (the start-up transient
    /// beyond what the deck's `strain_discard` already skipped); None keeps them all.
    /// Partial results keep every frame; the cut is made when they are merged.
    pub discard_strain: Option<f64>,
    /// Drop every run's frames at a shear strain above this, so that every size is
    /// analyzed over one strain window; None keeps them all. Made when partials are
    /// merged, as the cut above.
    pub max_strain: Option<f64>,
}

impl Default for AnalyzeOptions {
    fn default() -> Self {
        AnalyzeOptions {
            inputs: Vec::new(),
            out: PathBuf::from("analysis"),
            thresholds: None,
            threshold_count: 64,
            pilot_frames: 20,
            pair_columns: None,
            max_frames: None,
            block_frames: None,
            per_frame: false,
            command: String::new(),
            cache: true,
            figures: true,
            rigidity: false,
            fit: Some(crate::reduce::scaling::exponents::FitOptions::default()),
            rate_law: crate::reduce::scaling::power_law::RateLawOptions::default(),
            critical: Some(crate::frame::correlation::CriticalOptions::default()),
            partial: None,
            threshold_unit: crate::frame::thresholds::ThresholdUnit::Force,
            allow_incomplete: false,
            discard_strain: None,
            max_strain: None,
        }
    }
}

impl AnalyzeOptions {
    /// The sweep these options ask for on `thresholds` (ascending): what every run's
    /// result, its cache entry and its partial depend on besides its frames.
    pub fn sweep_spec(&self, thresholds: &[f64]) -> SweepSpec {
        SweepSpec {
            thresholds: thresholds.iter().map(|t| t.to_bits()).collect(),
            settings: self.sweep_settings(),
        }
    }

    /// The sweep's settings apart from its grid.
    pub fn sweep_settings(&self) -> SweepSettings {
        SweepSettings {
            threshold_unit: self.threshold_unit,
            pair_columns: self.pair_columns.clone(),
            max_frames: self.max_frames,
            rigidity: self.rigidity,
            critical: self.critical.clone(),
        }
    }

    /// The options of a pass over the runs' frames (any grid: passes take theirs).
    pub fn pass(&self) -> PassOptions {
        self.sweep_settings()
            .pass(4 * rayon::current_num_threads().max(1))
    }
}

/// What an analysis produced.
#[derive(Debug)]
pub struct AnalyzeOutcome {
    /// Groups of runs with their curves.
    pub groups: Vec<GroupCurves>,
    /// Per-run results.
    pub runs: Vec<RunResult>,
    /// Files written.
    pub written: Vec<PathBuf>,
    /// Warnings (also in summary.json).
    pub warnings: Vec<String>,
    /// Critical-pass results per group (same order as `groups`).
    pub critical: Vec<GroupCritical>,
    /// The scaling fits.
    pub fits: crate::reduce::fits::FitReport,
}

/// Progress callbacks (a terminal bar in the binary; nothing in tests/CI).
pub trait Progress: Sync {
    /// A new stage with an optional total of frames.
    fn stage(&self, name: &str, total: Option<u64>);
    /// `n` more frames done.
    fn advance(&self, n: u64);
}

/// No progress output.
pub struct Quiet;

impl Progress for Quiet {
    fn stage(&self, _: &str, _: Option<u64>) {}
    fn advance(&self, _: u64) {}
}

/// Run the analysis and write `curves.csv`, `results.h5`, `summary.json` (and
/// `per_frame.csv`, `exponents*.csv`, `rate_law.json`, the figures as asked) into
/// `options.out`.
pub fn analyze(options: &AnalyzeOptions, progress: &dyn Progress) -> Result<AnalyzeOutcome> {
    let start = Instant::now();
    if options.partial.is_some() {
        return write_partial(options, progress);
    }
    let inputs = discover_inputs(options)?;
    let _lock = OutLock::take(&options.out)?;
    let options = &inputs.effective_options(options);
    let pass = options.pass();
    let grid = choose_grid(&inputs, options, &pass, progress)?;
    let sources = inputs.sources(options, &grid)?;
    let results = sweep_stage(&sources, &grid, options, &pass, progress)?;
    let results = crate::reduce::steady_state::discard_start_up(results, options.discard_strain)?;
    let results = crate::reduce::steady_state::drop_beyond_strain(results, options.max_strain)?;
    let mut grouped = group_stage(&results, &grid, options);
    let mut incomplete = group::incomplete_runs(&results, options.max_frames);
    let unswept = unswept_runs(&inputs);
    let not_swept = unswept.len();
    incomplete.extend(unswept);
    grouped
        .warnings
        .splice(0..0, inputs.warnings.iter().cloned());
    let fits = fit_stage(&grouped, options, progress);
    let critical = critical_stage(
        &results, &sources, &grouped, &fits, &grid, options, &pass, progress,
    )?;
    let fits = finish_fits(fits, &critical, &grouped, options, progress);
    let written = commit_outputs(
        &results,
        &grid,
        &grouped,
        &fits,
        &critical,
        &incomplete,
        options,
        start,
        progress,
    )?;
    if !incomplete.is_empty() && !options.allow_incomplete {
        return Err(incomplete_error(&incomplete, results.len() + not_swept));
    }
    Ok(AnalyzeOutcome {
        groups: grouped.groups,
        runs: results,
        written,
        warnings: grouped.warnings,
        critical: critical.groups,
        fits: fits.report,
    })
}

/// The inputs' runs that were not swept, each an incomplete run: planned but not
/// started, and pruned with none of their partials given.
fn unswept_runs(inputs: &Inputs) -> Vec<group::IncompleteRun> {
    let mut runs: Vec<group::IncompleteRun> = Vec::new();
    runs.extend(inputs.unstarted.iter().map(|dir| group::IncompleteRun {
        run: dir.display().to_string(),
        frames: 0,
        planned_frames: None,
        done: None,
        truncated_frames: 0,
        reasons: vec!["a run.json but no dumps yet (a run not started)".into()],
    }));
    let pruned = inputs.pruned_without_partial();
    runs.extend(pruned.iter().map(|(dir, record)| group::IncompleteRun {
        run: dir.display().to_string(),
        frames: 0,
        planned_frames: Some(record.frames),
        done: Some(true),
        truncated_frames: 0,
        reasons: vec![format!(
            "its dumps were deleted after partial result(s) {} were verified (DUMPS_DELETED); give one among the inputs{}",
            record.partials.join(", "),
            if inputs.partials.is_empty() {
                String::new()
            } else {
                " (the partials given are of other runs or another threshold unit)".to_string()
            }
        )],
    }));
    runs
}

/// Writes every output into OUT/.staging first, draws the figures there, then moves
/// them all in at once, summary.json last (with every file's hash); returns the files.
#[allow(clippy::too_many_arguments)]
fn commit_outputs(
    results: &[RunResult],
    grid: &Grid,
    grouped: &Grouped,
    fits: &Fits,
    critical: &AtCritical,
    incomplete: &[group::IncompleteRun],
    options: &AnalyzeOptions,
    start: Instant,
    progress: &dyn Progress,
) -> Result<Vec<PathBuf>> {
    let staged = StagedOutputs::begin(&options.out)?;
    let staged_options = AnalyzeOptions {
        out: staged.dir().to_path_buf(),
        ..options.clone()
    };
    let mut files = write_outputs(results, grid, grouped, fits, critical, &staged_options)?;
    let seconds = start.elapsed().as_secs_f64();
    let figures = match options.figures {
        true => draw_stage(grouped, fits, critical, staged.dir(), progress)?,
        false => Drawn::default(),
    };
    files.extend(figures.files);
    // the figure lines name where the files will be, not where they were staged
    let staging = staged.dir().display().to_string();
    let final_dir = options.out.display().to_string();
    let figure_lines = figures
        .lines
        .iter()
        .map(|l| l.replace(&staging, &final_dir))
        .collect();
    staged.commit(&files, |listed| {
        let provenance = Provenance {
            command: &options.command,
            grid,
            seconds,
            figures: figure_lines,
            incomplete,
            files: listed,
        };
        write_summary(provenance, results, grouped, fits, critical, options)
    })
}

/// The error of an analysis that met incomplete runs without `--allow-incomplete`.
fn incomplete_error(incomplete: &[group::IncompleteRun], runs: usize) -> crate::error::Error {
    let list: Vec<String> = incomplete
        .iter()
        .map(|r| format!("{} ({})", r.run, r.reasons.join("; ")))
        .collect();
    crate::error::Error::Invalid(format!(
        "{} of {runs} runs are incomplete: {}; the outputs were written with \"complete\": false in summary.json; let the runs finish, or give --allow-incomplete to analyze what they hold",
        incomplete.len(),
        list.join(", ")
    ))
}

/// Small in-memory run results for the stages' unit tests.
#[cfg(test)]
pub(crate) mod testing {
    use crate::frame::observables::FrameObservables;
    use crate::frame::sweep::RunData;
    use crate::read::dump::Run;
    use crate::reduce::runs::RunResult;
    use std::path::PathBuf;

    /// A run `dir` of `n` particles with one frame per first spanning force, on a
    /// grid of `thresholds` points.
    pub fn result(
        dir: &str,
        n: usize,
        first_spanning: &[Option<f64>],
        thresholds: usize,
    ) -> RunResult {
        let run = Run {
            dir: PathBuf::from(dir),
            atoms: PathBuf::from(dir).join("atoms.dump"),
            pairs: PathBuf::from(dir).join("pairs.dump"),
            config: None,
            run_json: String::new(),
            done: None,
        };
        let frames = first_spanning.len();
        let data = RunData {
            n_particles: n,
            timesteps: (0..frames as i64).map(|t| 100 * t).collect(),
            frames: vec![FrameObservables::with_len(thresholds); frames],
            first_spanning_force: first_spanning.to_vec(),
            bonds: vec![3; frames],
            mean_force: vec![0.5; frames],
            ..RunData::default()
        };
        RunResult::new(&run, data)
    }
}

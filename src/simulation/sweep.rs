//! Sweeps over (N, rate, realization): a grid file, one run directory per run, run
//! locally with bounded concurrency or submitted as SLURM job arrays ([`super::slurm`]:
//! one array per (N, rate), one task per realization, its walltime estimated from the
//! deck's speed, an analysis array after it and a merge job after all).
//!
//! Finished runs (DONE) are skipped; unfinished ones resume from their restart file,
//! so `make sweep` can simply be repeated after a crash or an expired walltime. A run's
//! seed depends only on its name (`N2048/rate1e-3/r00`), so any subset of the grid
//! (`--only`) gives every run the seed it has in the whole grid.

use super::deck::{write_run_dir, DeckError, DONE_FILE};
use super::params::measured_speed;
use super::plan::{
    analyzer_has_partial, analyzer_path, on_path, run_atom_steps, ParameterGrid, Scheduler,
    SweepOptions, SweepRun,
};
use crate::read::run_json;

use super::error::{Doing, Result, SimulationError};
use super::runner::{read_description, run_dir, Launcher, RunOutcome};
use std::collections::VecDeque;
use std::path::Path;
use std::process::Command;
use std::sync::Mutex;

/// Writes missing decks, then runs (local) or submits (SLURM) every unfinished run.
pub fn run_sweep(options: &SweepOptions) -> Result<()> {
    let grid = match &options.grid {
        Some(path) => ParameterGrid::from_file(path)?,
        None => ParameterGrid::default(),
    };
    let root = options.root.clone().unwrap_or_else(|| grid.root.clone());
    let runs = selected_runs(&grid, &root, options)?;
    let mut pending = Vec::new();
    for run in &runs {
        if prepare_run(run, &options.launcher.lmp)? {
            pending.push(run.clone());
        }
    }
    let core_hours = print_cost_estimate(&root, &runs, &pending, options)?;
    let slurm = match options.scheduler {
        Scheduler::Slurm => true,
        Scheduler::Local => false,
        Scheduler::Auto => on_path("sbatch"),
    };
    if !options.dry_run && !pending.is_empty() {
        confirm(core_hours, options, if slurm { "submit" } else { "run" })?;
    }
    if slurm {
        return super::slurm::submit_sweep(&root, &grid, &runs, &pending, options);
    }
    if options.dry_run {
        println!("dry run: decks written, nothing run");
        return Ok(());
    }
    let analyzer = options.analyzer.clone().unwrap_or_else(analyzer_path);
    run_local(
        &pending,
        &LocalAnalysis {
            analyzer: &analyzer,
            options: &grid.analysis_options(),
            delete_dumps: options.delete_dumps,
        },
        options.jobs,
        &options.launcher,
        &root,
    )
}

/// The grid's runs under `root` that the sweep asks for: all of them, or those `--only`
/// picks (an `--only` that matches no run is an error), each with `--ranks` MPI ranks
/// when given.
fn selected_runs(
    grid: &ParameterGrid,
    root: &Path,
    options: &SweepOptions,
) -> Result<Vec<SweepRun>> {
    let mut runs = grid.runs(root)?;
    if let Some(k) = options.ranks {
        for run in &mut runs {
            run.ranks = k.max(1);
        }
    }
    if !options.only.is_empty() {
        for only in &options.only {
            if !runs.iter().any(|r| only.matches(r)) {
                return Err(SimulationError::Invalid(format!(
                    "--only {only:?} matches no run of the grid"
                )));
            }
        }
        runs.retain(|r| options.only.iter().any(|o| o.matches(r)));
    }
    Ok(runs)
}

/// Prints how many runs the sweep has, how many are done, and the cost of the `pending`
/// ones (atom-steps, and core-hours at the given or measured speed); returns the
/// core-hours.
fn print_cost_estimate(
    root: &Path,
    runs: &[SweepRun],
    pending: &[SweepRun],
    options: &SweepOptions,
) -> Result<f64> {
    let speed_of = |n: u64| {
        options
            .atom_steps_per_second
            .unwrap_or_else(|| measured_speed(n))
    };
    let mut atom_steps = 0.0;
    let mut core_seconds = 0.0;
    for run in pending {
        let steps = run_atom_steps(&run.params)?;
        atom_steps += steps;
        core_seconds += steps / speed_of(run.params.n_particles);
    }
    let core_hours = core_seconds / 3600.0;
    let speed_note = match options.atom_steps_per_second {
        Some(s) => format!("{s:.2e} atom-steps/s per core"),
        None => "the measured serial speed at each N (docs/producer.md)".to_string(),
    };
    println!(
        "sweep {}: {} runs, {} done, {} to run: {:.3e} atom-steps, about {:.3e} core-hours at {speed_note}",
        root.display(),
        runs.len(),
        runs.len() - pending.len(),
        pending.len(),
        atom_steps,
        core_hours,
    );
    Ok(core_hours)
}

/// How `run_local` analyzes each finished run.
pub struct LocalAnalysis<'a> {
    /// `shearperc-analyze`.
    pub analyzer: &'a Path,
    /// Options of the per-run analyses and the merge.
    pub options: &'a [String],
    /// Delete a run's dumps once its partial is written and verified.
    pub delete_dumps: bool,
}

/// Asks before spending more than `confirm_above_core_hours` (the estimate is printed
/// first); `--yes` skips the question, and without a terminal it is an error.
fn confirm(core_hours: f64, options: &SweepOptions, verb: &str) -> Result<()> {
    use std::io::{BufRead, IsTerminal, Write};
    if options.yes || core_hours <= options.confirm_above_core_hours {
        return Ok(());
    }
    let question = format!(
        "this sweep would {verb} about {core_hours:.3e} core-hours (more than --confirm-above-core-hours {})",
        options.confirm_above_core_hours
    );
    if !std::io::stdin().is_terminal() {
        return Err(SimulationError::Invalid(format!("{question}; pass --yes (make sweep YES=1) to go ahead, or --only N=...,rate=... for a part of the grid")));
    }
    print!("{question}. Go ahead? [y/N] ");
    std::io::stdout().flush().ok();
    let mut answer = String::new();
    std::io::stdin()
        .lock()
        .read_line(&mut answer)
        .doing(|| "reading the answer from the terminal".into())?;
    if matches!(answer.trim(), "y" | "Y" | "yes") {
        Ok(())
    } else {
        Err(SimulationError::Invalid(
            "not confirmed: nothing submitted or run".into(),
        ))
    }
}

/// Writes the deck of a run if it has none; returns whether the run still has to run.
/// An existing deck written with other parameters is an error (never mix two grids).
fn prepare_run(run: &SweepRun, lmp: &str) -> Result<bool> {
    if run_json::exists(&run.dir) {
        let description = read_description(&run.dir)?;
        if description.params != run.params {
            return Err(SimulationError::Invalid(format!(
                "{} holds a run with other parameters than the sweep asks for (seed {} there, {} here); \
                 move it away or use another root",
                run.dir.display(),
                description.params.seed,
                run.params.seed
            )));
        }
        return Ok(!run.dir.join(DONE_FILE).exists());
    }
    match write_run_dir(&run.dir, &run.params, lmp, false) {
        Ok(_) => Ok(true),
        Err(e @ DeckError::RunExists { .. }) => Err(e.into()),
        Err(source) => Err(SimulationError::DeckWrite {
            dir: run.dir.clone(),
            source,
        }),
    }
}

/// Runs `runs` on this machine, `jobs` at a time; reports every failure at the end.
/// When this `shearperc-analyze` writes partial results, each finished run is analyzed
/// into `RUN/analysis.partial.h5` (then, with `delete_dumps`, its dumps deleted once
/// the partial is verified) and the root merged into `ROOT/analysis` at the end.
pub fn run_local(
    runs: &[SweepRun],
    analysis: &LocalAnalysis,
    jobs: usize,
    launcher: &Launcher,
    root: &Path,
) -> Result<()> {
    let partials = analyzer_has_partial(analysis.analyzer);
    let queue = Mutex::new(runs.iter().collect::<VecDeque<_>>());
    let failures = Mutex::new(Vec::new());
    let total = runs.len();
    let finished = Mutex::new(0usize);
    std::thread::scope(|scope| {
        for _ in 0..jobs.min(total.max(1)) {
            scope.spawn(|| loop {
                let Some(run) = queue.lock().expect("queue lock").pop_front() else {
                    break;
                };
                let started = std::time::Instant::now();
                let result = run_and_analyze(run, launcher, analysis, partials);
                let mut count = finished.lock().expect("count lock");
                *count += 1;
                let progress = format!("[{count}/{total}] {}", run.dir.display());
                if let Some(message) = report_run(&progress, result, started) {
                    eprintln!("{progress} FAILED: {message}");
                    failures
                        .lock()
                        .expect("failure lock")
                        .push(format!("{}: {message}", run.dir.display()));
                }
            });
        }
    });
    let failures = failures.into_inner().expect("failure lock");
    if !failures.is_empty() {
        return Err(SimulationError::Invalid(format!(
            "{} of {} runs failed (run the sweep again to resume them):\n{}",
            failures.len(),
            total,
            failures.join("\n")
        )));
    }
    if partials && total > 0 {
        merge_partials(analysis.analyzer, root, analysis.options)?;
    }
    Ok(())
}

/// Runs one run with its own number of ranks; when it finished and `partials`, analyses
/// it into its partial and then, with `delete_dumps`, deletes its dumps. The first
/// error of the three is the result.
fn run_and_analyze(
    run: &SweepRun,
    launcher: &Launcher,
    analysis: &LocalAnalysis,
    partials: bool,
) -> Result<RunOutcome> {
    let launcher = Launcher {
        ranks: run.ranks,
        ..launcher.clone()
    };
    let mut result = run_dir(&run.dir, &launcher).map_err(SimulationError::from);
    if partials && matches!(result, Ok(RunOutcome::Finished)) {
        if let Err(e) = analyze_partial(analysis.analyzer, &run.dir, analysis.options) {
            result = Err(e);
        } else if analysis.delete_dumps {
            if let Err(e) = super::prune::prune_run(&run.dir, &[], false) {
                result = Err(e);
            }
        }
    }
    result
}

/// Prints the progress line of a finished or already-DONE run (`progress` is
/// `[count/total] RUN`); returns why the run failed otherwise (busy elsewhere, or its
/// error).
fn report_run(
    progress: &str,
    result: Result<RunOutcome>,
    started: std::time::Instant,
) -> Option<String> {
    match result {
        Ok(RunOutcome::Finished) => {
            println!(
                "{progress} finished in {:.1} s",
                started.elapsed().as_secs_f64()
            );
            None
        }
        Ok(RunOutcome::AlreadyDone) => {
            println!("{progress} already DONE");
            None
        }
        Ok(RunOutcome::Busy { holder }) => Some(format!(
            "being run by another process ({holder}); not started here"
        )),
        Err(e) => Some(e.to_string()),
    }
}

/// `shearperc-analyze ROOT --out ROOT/analysis [options]`: merges the runs' partials.
fn merge_partials(analyzer: &Path, root: &Path, options: &[String]) -> Result<()> {
    let out = root.join("analysis");
    let args = [root.as_os_str(), "--out".as_ref(), out.as_os_str()];
    run_analyzer(analyzer, &args, options, || {
        format!("merging {} into {}", root.display(), out.display())
    })
}

/// `shearperc-analyze RUN --partial RUN/analysis.partial.h5 [options]`.
fn analyze_partial(analyzer: &Path, dir: &Path, options: &[String]) -> Result<()> {
    let partial = dir.join("analysis.partial.h5");
    let args = [dir.as_os_str(), "--partial".as_ref(), partial.as_os_str()];
    run_analyzer(analyzer, &args, options, || {
        format!("analyzing {}", dir.display())
    })
}

/// Run the analyzer on `args` then `options`; a failure says what it was `doing`.
fn run_analyzer(
    analyzer: &Path,
    args: &[&std::ffi::OsStr],
    options: &[String],
    doing: impl Fn() -> String,
) -> Result<()> {
    let status = Command::new(analyzer)
        .args(args)
        .args(options)
        .status()
        .doing(|| format!("running {}", analyzer.display()))?;
    if !status.success() {
        return Err(SimulationError::Invalid(format!(
            "{} failed ({status})",
            doing()
        )));
    }
    Ok(())
}

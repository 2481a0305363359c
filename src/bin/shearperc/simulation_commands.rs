//! Arguments and actions of the `shearperc` subcommands that make data
//! (`deck`, `run`, `sweep`, `check`); `src/bin/shearperc.rs` only dispatches to them.

use anyhow::Context;
use clap::Args;
use shearperc::simulation::check::{find_runs, format_statuses, run_status, RunState};
use shearperc::simulation::deck::write_run_dir;
use shearperc::simulation::params::RunParams;
use shearperc::simulation::plan::{Only, ParameterGrid, SweepOptions};
use shearperc::simulation::runner::{run_dir, LaunchKind, Launcher, RunOutcome};
use shearperc::simulation::slurm::{format_job_states, jobs_path};
use shearperc::simulation::sweep::run_sweep;
use std::path::PathBuf;

/// `shearperc deck`: write one run directory (in.lmp + run.json).
#[derive(Debug, Args)]
pub struct DeckArgs {
    #[command(flatten)]
    pub params: RunParams,
    /// Overwrite the deck of a directory that already holds a run.
    #[arg(long)]
    pub force: bool,
    /// LAMMPS executable (asked for its version, recorded in run.json).
    #[arg(long, default_value = "lmp")]
    pub lmp: String,
    /// Run directory to write.
    #[arg(long)]
    pub out: PathBuf,
}

impl DeckArgs {
    pub fn run(&self) -> anyhow::Result<()> {
        let description = write_run_dir(&self.out, &self.params, &self.lmp, self.force)?;
        let plan = &description.plan;
        println!(
            "wrote {}/in.lmp and run.json: N = {}, box {:.4} x {:.4}, {} frames every {} steps from step {} ({} steps in all)",
            self.out.display(),
            self.params.n_particles,
            plan.box_side,
            plan.box_side,
            plan.frames(),
            plan.steps_between,
            plan.first_frame_step,
            plan.total_steps()
        );
        if description.lammps_version.is_none() {
            eprintln!("warning: `{}` did not run; lammps_version is null in run.json (run scripts/setup.sh)", self.lmp);
        }
        Ok(())
    }
}

/// How LAMMPS is launched, shared by `run` and `sweep`.
#[derive(Debug, Args)]
pub struct LaunchArgs {
    /// LAMMPS executable.
    #[arg(long, default_value = "lmp")]
    pub lmp: String,
    /// MPI ranks per run [default: 1; for `sweep`, the grid file's "ranks"].
    #[arg(long)]
    pub ranks: Option<u32>,
    /// MPI launcher for ranks > 1 (space separated; `-np K` is appended).
    #[arg(
        long,
        default_value = "mpirun --allow-run-as-root",
        allow_hyphen_values = true
    )]
    pub mpirun: String,
    /// How `run` starts LAMMPS: auto (lmp itself for one rank, --mpirun for more),
    /// direct, mpirun, or srun (inside a SLURM allocation).
    #[arg(long, default_value = "auto")]
    pub launcher: LaunchKind,
    /// srun with its MPI plugin, for --launcher srun (`-n K` is appended).
    #[arg(long, default_value = "srun --mpi=pmix", allow_hyphen_values = true)]
    pub srun: String,
}

impl LaunchArgs {
    pub fn launcher(&self) -> Launcher {
        Launcher {
            lmp: self.lmp.clone(),
            ranks: self.ranks.unwrap_or(1).max(1),
            kind: self.launcher,
            mpirun: self.mpirun.split_whitespace().map(str::to_string).collect(),
            srun: self.srun.split_whitespace().map(str::to_string).collect(),
        }
    }
}

/// `shearperc run`: run or resume the decks in run directories.
#[derive(Debug, Args)]
pub struct RunArgs {
    /// Run directories (each with in.lmp and run.json).
    #[arg(required = true)]
    pub dirs: Vec<PathBuf>,
    #[command(flatten)]
    pub launch: LaunchArgs,
}

impl RunArgs {
    pub fn run(&self) -> anyhow::Result<()> {
        let launcher = self.launch.launcher();
        let mut busy = Vec::new();
        for dir in &self.dirs {
            let outcome =
                run_dir(dir, &launcher).with_context(|| format!("running {}", dir.display()))?;
            match outcome {
                RunOutcome::AlreadyDone => println!("{}: already DONE", dir.display()),
                RunOutcome::Finished => {
                    println!("{}: finished, frames checked, DONE written", dir.display())
                }
                RunOutcome::Busy { holder } => {
                    eprintln!(
                        "{}: being run by {holder}; this process exits without touching it",
                        dir.display()
                    );
                    busy.push(dir.display().to_string());
                }
            }
        }
        if !busy.is_empty() {
            anyhow::bail!(
                "{} run(s) locked by another process: {}",
                busy.len(),
                busy.join(", ")
            );
        }
        Ok(())
    }
}

/// `shearperc check`: the state of every run under a root, with frame counts.
#[derive(Debug, Args)]
pub struct CheckArgs {
    /// Root directories (every directory below holding a run.json is a run).
    #[arg(required = true)]
    pub roots: Vec<PathBuf>,
    /// Re-read the dumps of DONE runs even when their sizes match DONE's record.
    #[arg(long)]
    pub verify: bool,
    /// Runs at once, for the ETA of what is left (CPU time at the speed measured on
    /// the finished runs, over this).
    #[arg(long, default_value_t = 1)]
    pub jobs: usize,
}

impl CheckArgs {
    pub fn run(&self) -> anyhow::Result<()> {
        let mut corrupt = 0;
        for root in &self.roots {
            let statuses: Vec<_> = find_runs(root)
                .iter()
                .map(|dir| run_status(dir, self.verify))
                .collect();
            corrupt += statuses
                .iter()
                .filter(|s| s.state == RunState::Corrupt)
                .count();
            print!("{}", format_statuses(root, &statuses));
            println!(
                "{}",
                shearperc::simulation::remaining::remaining(&statuses).line(root, self.jobs)
            );
            if jobs_path(root).is_file() {
                print!("{}", format_job_states(root)?);
            }
        }
        if corrupt > 0 {
            anyhow::bail!("{corrupt} corrupt run(s): their dumps do not hold the planned frames");
        }
        Ok(())
    }
}

/// `shearperc prune`: delete finished runs' dumps once partial results are verified to
/// hold every frame of them (see [`shearperc::simulation::prune`]).
#[derive(Debug, Args)]
pub struct PruneArgs {
    /// Run directories or roots (every directory below holding a run.json is a run).
    #[arg(required = true)]
    pub roots: Vec<PathBuf>,
    /// Partial results, or directories holding them, that may stand for the runs
    /// (besides the partials inside each run directory), e.g. a campaign's results/.
    #[arg(long, num_args = 1..)]
    pub partials: Vec<PathBuf>,
    /// Verify and report what would be deleted, delete nothing.
    #[arg(long)]
    pub dry_run: bool,
}

impl PruneArgs {
    pub fn run(&self) -> anyhow::Result<()> {
        let (lines, kept) =
            shearperc::simulation::prune::prune_all(&self.roots, &self.partials, self.dry_run)?;
        for line in &lines {
            println!("{line}");
        }
        if kept > 0 {
            anyhow::bail!(
                "{kept} DONE run(s) kept: no verified partial result stands for them (see above)"
            );
        }
        Ok(())
    }
}

/// `shearperc sweep`: every (N, rate, realization) of a grid file.
#[derive(Debug, Args)]
pub struct SweepArgs {
    /// Grid file (JSON); without it, the paper's grid (SPEC §1).
    #[arg(long)]
    pub grid: Option<PathBuf>,
    /// Root of the run directories [default: the grid file's "root"].
    #[arg(long)]
    pub root: Option<PathBuf>,
    /// Runs at a time when running locally.
    #[arg(long, default_value_t = 2)]
    pub jobs: usize,
    /// Where to run: auto (SLURM if sbatch is on PATH), local, or slurm.
    #[arg(long, default_value = "auto")]
    pub scheduler: String,
    /// Write the decks (and SLURM scripts) but run or submit nothing.
    #[arg(long)]
    pub dry_run: bool,
    /// Print the state of every run (and of the jobs in ROOT/slurm/jobs.json) and exit.
    #[arg(long)]
    pub status: bool,
    /// Only these runs, e.g. --only N=2048,rate=1e-3 (keys N, rate, r; repeatable).
    /// Seeds depend on a run's name only, so a subset runs what the whole grid would.
    #[arg(long)]
    pub only: Vec<Only>,
    /// Go ahead without asking, also above --confirm-above-core-hours.
    #[arg(long, short = 'y')]
    pub yes: bool,
    /// Ask before running or submitting more core-hours than this (estimate printed first).
    #[arg(long = "confirm-above-core-hours", default_value_t = 100.0)]
    pub confirm_above_core_hours: f64,
    /// Speed assumed for SLURM walltimes and cost estimates, atom-steps per second per rank
    /// [default: the measured serial speed at each N].
    #[arg(long = "atom-steps-per-second")]
    pub atom_steps_per_second: Option<f64>,
    /// Longest walltime requested from SLURM, hours (longer runs requeue themselves).
    #[arg(long = "max-walltime-hours", default_value_t = 48.0)]
    pub max_walltime_hours: f64,
    /// Extra #SBATCH lines, e.g. --sbatch-option --partition=long or
    /// --sbatch-option=--partition=long (repeatable).
    #[arg(long = "sbatch-option", allow_hyphen_values = true)]
    pub sbatch_options: Vec<String>,
    /// How a SLURM task starts LAMMPS: auto (lmp itself for one rank; for more, srun
    /// with the MPI plugin lmp's MPI needs if SLURM offers it, else mpirun with the
    /// --mpirun flags), direct, srun or mpirun.
    #[arg(long = "slurm-launcher", default_value = "auto", value_parser = ["auto", "direct", "srun", "mpirun"])]
    pub slurm_launcher: String,
    /// shearperc-analyze for the per-run analysis and the merge [default: the one next to
    /// this shearperc].
    #[arg(long)]
    pub analyzer: Option<PathBuf>,
    /// Delete each run's dumps once its partial result (RUN/analysis.partial.h5) is
    /// written and verified to hold every frame (`shearperc prune`). Default: keep them
    /// (a later analysis with other options needs them).
    #[arg(long)]
    pub delete_dumps: bool,
    #[command(flatten)]
    pub launch: LaunchArgs,
}

impl SweepArgs {
    pub fn run(&self) -> anyhow::Result<()> {
        if self.status {
            let grid = match &self.grid {
                Some(path) => ParameterGrid::from_file(path)?,
                None => ParameterGrid::default(),
            };
            let root = self.root.clone().unwrap_or(grid.root);
            return CheckArgs {
                roots: vec![root],
                verify: false,
                jobs: self.jobs.max(1),
            }
            .run();
        }
        let options = SweepOptions {
            grid: self.grid.clone(),
            root: self.root.clone(),
            jobs: self.jobs.max(1),
            scheduler: self.scheduler.parse()?,
            dry_run: self.dry_run,
            atom_steps_per_second: self.atom_steps_per_second,
            max_walltime_hours: self.max_walltime_hours,
            sbatch_options: self.sbatch_options.clone(),
            slurm_launcher: self.slurm_launcher.clone(),
            ranks: self.launch.ranks,
            only: self.only.clone(),
            yes: self.yes,
            confirm_above_core_hours: self.confirm_above_core_hours,
            analyzer: self.analyzer.clone(),
            launcher: self.launch.launcher(),
            delete_dumps: self.delete_dumps,
        };
        run_sweep(&options).map_err(Into::into)
    }
}

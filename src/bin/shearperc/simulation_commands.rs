//! Arguments and actions of the `shearperc` subcommands that make data
//! (`deck`, `run`, `sweep`, `check`); `src/bin/shearperc.rs` only dispatches to them.

use anyhow::Context;
use clap::Args;
use shearperc::simulation::check::{find_runs, format_statuses, run_status, RunState};
use shearperc::simulation::deck::write_run_dir;
use shearperc::simulation::params::{Compression, RunParams, ATOM_COLUMNS_DEFAULT};
use shearperc::simulation::plan::{Only, ParameterGrid, SweepOptions};
use shearperc::simulation::runner::{run_dir, LaunchKind, Launcher, RunOutcome};
use shearperc::simulation::slurm::{format_job_states, jobs_path};
use shearperc::simulation::sweep::run_sweep;
use std::path::PathBuf;

/// `shearperc deck`: write one run directory (in.lmp + run.json).
#[derive(Debug, Args)]
pub struct DeckArgs {
    #[command(flatten)]
    pub params: RunParamsArgs,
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

/// The flags of one run (`shearperc deck`): [`RunParams`], whose fields these are.
#[derive(Debug, Args)]
pub struct RunParamsArgs {
    /// Number of disks N (even: half R = 0.5, half R = 0.7).
    #[arg(long = "n")]
    pub n_particles: u64,
    /// Packing fraction phi = sum(pi R^2) / (Lx Ly), in (0, 1).
    #[arg(long, default_value_t = 0.86)]
    pub phi: f64,
    /// Shear rate, 1/tau0.
    #[arg(long)]
    pub rate: f64,
    /// Seed of the random placement (LAMMPS `create_atoms random`; type 2 uses seed + 1).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Normal stiffness Kn, force per d0.
    #[arg(long, default_value_t = 1.0)]
    pub kn: f64,
    /// Normal damping gamma_n, 1/tau0 (force -M_eff gamma_n v_n).
    #[arg(long = "gamma-n", default_value_t = 1.0)]
    pub gamma_n: f64,
    /// Timestep, tau0 (stable below sqrt(m_small / (3 Kn)) = 0.512 for Kn = 1).
    #[arg(long, default_value_t = 0.05)]
    pub dt: f64,
    /// Strain sheared before the first frame (transient to steady state).
    #[arg(long = "strain-discard", default_value_t = 1.0)]
    pub strain_discard: f64,
    /// Strain between frames [default: 1/Ly, the top of the box moves one d0].
    #[arg(long = "strain-between")]
    pub strain_between: Option<f64>,
    /// Number of frames (configurations) sampled.
    #[arg(long, default_value_t = 100)]
    pub configs: u64,
    /// Compression of the dumps: none (`atoms.dump`), gzip (`.dump.gz`, frames
    /// compressed with `gzip -1` at each segment end) or zstd (`.dump.zst`, LAMMPS'
    /// `custom/zstd` and `local/zstd` at zstd's default level 3). `--gzip` is an alias
    /// of `--compression gzip`; run.json and grid files with `"gzip": true|false` read
    /// as gzip|none.
    #[arg(long, value_enum, default_value_t = CompressionArg::None, alias = "gzip",
          num_args = 0..=1, default_missing_value = "gzip")]
    pub compression: CompressionArg,
    /// Configurations between restart files [default: about ten minutes of wall time].
    #[arg(long = "restart-every")]
    pub restart_every: Option<u64>,
    /// Columns of the atoms dump (comma separated; id, radius, x, y required; type, vx,
    /// vy, mass optional).
    #[arg(long = "atom-columns", value_delimiter = ',',
          default_values_t = ATOM_COLUMNS_DEFAULT.iter().map(|s| s.to_string()))]
    pub atom_columns: Vec<String>,
}

/// `--compression`: the values of [`Compression`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum CompressionArg {
    /// Plain text (`atoms.dump`, `pairs.dump`).
    None,
    /// gzip (`.dump.gz`): frames written plain and compressed with `gzip -1` at every
    /// segment end (a multi-member gzip stream once concatenated).
    Gzip,
    /// zstd (`.dump.zst`): LAMMPS' `dump custom/zstd` and `local/zstd` (zstd level 3),
    /// one zstd frame per dump frame, concatenated into one stream.
    Zstd,
}

impl RunParamsArgs {
    /// The run these flags describe.
    pub fn to_params(&self) -> RunParams {
        RunParams {
            n_particles: self.n_particles,
            phi: self.phi,
            rate: self.rate,
            seed: self.seed,
            kn: self.kn,
            gamma_n: self.gamma_n,
            dt: self.dt,
            strain_discard: self.strain_discard,
            strain_between: self.strain_between,
            configs: self.configs,
            compression: match self.compression {
                CompressionArg::None => Compression::None,
                CompressionArg::Gzip => Compression::Gzip,
                CompressionArg::Zstd => Compression::Zstd,
            },
            restart_every: self.restart_every,
            atom_columns: self.atom_columns.clone(),
        }
    }
}

impl DeckArgs {
    pub fn run(&self) -> anyhow::Result<()> {
        let params = self.params.to_params();
        let description = write_run_dir(&self.out, &params, &self.lmp, self.force)?;
        let plan = &description.plan;
        println!(
            "wrote {}/in.lmp and run.json: N = {}, box {:.4} x {:.4}, {} frames every {} steps from step {} ({} steps in all)",
            self.out.display(),
            params.n_particles,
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

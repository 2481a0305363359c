//! SLURM side of a sweep: per (N, rate) a job array of simulation tasks, after it an
//! analysis array (task k starts when simulation task k has succeeded:
//! `--dependency=aftercorr`), and after all analysis arrays one merge job. Job ids go to
//! `ROOT/slurm/jobs.json`, logs to `ROOT/slurm/logs/NAME_%A_%a.out` (array job id and
//! task: a resubmission never overwrites the evidence of the last one).
//!
//! Every simulation task runs `shearperc run RUN` (absolute paths to this shearperc and
//! to lmp, resolved at submission), which takes the run's lock (a duplicate task exits at
//! once), resumes the deck, checks the frames against run.json and writes DONE. A task
//! is successful exactly when its run is DONE. At its walltime (`--signal=B:USR1@300`)
//! a task requeues itself with `scontrol requeue` and resumes from its last restart file.

use crate::simulation::error::{Doing, Result, SimulationError};
use crate::simulation::plan::{
    analyzer_has_partial, analyzer_path, estimate_walltime_seconds, find_on_path, shell_quote,
    slurm_time, ParameterGrid, SweepOptions, SweepRun,
};
use crate::simulation::runner::LaunchKind;
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Write as _;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;

mod jobs;
mod mpi;
mod sbatch;
mod script;
mod submit;

pub(crate) use jobs::*;
pub(crate) use sbatch::*;
pub(crate) use script::*;

// the public face of the SLURM side (the rest is the crate's)
pub use jobs::{jobs_path, read_jobs, JobRecord, JobsFile};
pub use mpi::{choose_launch, lmp_mpi, srun_mpi_types, LmpMpi, SlurmLaunch};
pub use sbatch::{format_job_states, job_states};
pub use script::REQUEUE_SIGNAL_SECONDS;
pub use submit::submit_sweep;

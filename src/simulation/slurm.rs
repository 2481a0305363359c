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

use super::plan::{
    analyzer_has_partial, analyzer_path, estimate_walltime_seconds, find_on_path, shell_quote,
    slurm_time, Grid, SweepOptions, SweepRun,
};
use super::runner::LaunchKind;
use anyhow::{bail, Context};
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Write as _;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;

/// Seconds before the walltime at which SLURM signals a simulation task to requeue.
pub const REQUEUE_SIGNAL_SECONDS: u64 = 300;

/// One submitted job, as recorded in `ROOT/slurm/jobs.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct JobRecord {
    /// "simulation", "analysis" or "merge".
    pub kind: String,
    /// Script name without `.sbatch`, e.g. `N2048_rate1e-3`.
    pub name: String,
    pub job_id: String,
    /// Array task indices (realizations), empty for the merge job.
    pub tasks: Vec<u64>,
    /// Run directories by task index.
    pub runs: BTreeMap<u64, PathBuf>,
    pub dependency: Option<String>,
    pub script: PathBuf,
    /// Unix time of the submission.
    pub submitted: u64,
}

/// `ROOT/slurm/jobs.json`: every job a sweep submitted, oldest first.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct JobsFile {
    pub jobs: Vec<JobRecord>,
}

pub fn jobs_path(root: &Path) -> PathBuf {
    root.join("slurm").join("jobs.json")
}

pub fn read_jobs(root: &Path) -> anyhow::Result<JobsFile> {
    let path = jobs_path(root);
    if !path.is_file() {
        return Ok(JobsFile::default());
    }
    let text = fs::read_to_string(&path).with_context(|| format!("reading {}", path.display()))?;
    serde_json::from_str(&text).with_context(|| format!("parsing {}", path.display()))
}

fn append_job(root: &Path, record: JobRecord) -> anyhow::Result<()> {
    let mut jobs = read_jobs(root)?;
    jobs.jobs.push(record);
    let path = jobs_path(root);
    let tmp = path.with_extension("json.tmp");
    fs::write(&tmp, serde_json::to_string_pretty(&jobs)? + "\n")
        .with_context(|| format!("writing {}", tmp.display()))?;
    fs::rename(&tmp, &path).with_context(|| format!("writing {}", path.display()))
}

fn unix_now() -> u64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_secs())
        .unwrap_or(0)
}

/// Which MPI this lmp was built with, from its `-h` banner.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LmpMpi {
    OpenMpi,
    Mpich,
    /// Built without MPI (LAMMPS' MPI STUBS): one rank only.
    Serial,
    /// An unknown MPI, or lmp did not run here.
    Other,
}

pub fn lmp_mpi(lmp: &Path) -> LmpMpi {
    let text = Command::new(lmp)
        .arg("-h")
        .output()
        .map(|o| String::from_utf8_lossy(&o.stdout).to_string())
        .unwrap_or_default();
    let mpi_line = text.lines().find(|l| l.starts_with("MPI v")).unwrap_or("");
    if mpi_line.contains("STUBS") {
        LmpMpi::Serial
    } else if mpi_line.contains("Open MPI") {
        LmpMpi::OpenMpi
    } else if mpi_line.contains("MPICH") || mpi_line.contains("Intel") {
        LmpMpi::Mpich
    } else {
        LmpMpi::Other
    }
}

/// MPI plugin types of this SLURM (`srun --mpi=list`), e.g. ["pmix", "none", "pmi2"].
pub fn srun_mpi_types() -> Vec<String> {
    let Ok(out) = Command::new("srun").arg("--mpi=list").output() else {
        return Vec::new();
    };
    // 22.05 prints the list on stderr, newer versions on stdout
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    text.lines()
        .map(|l| l.trim().trim_start_matches("srun:").trim())
        .filter(|l| {
            !l.is_empty()
                && !l.contains(' ')
                && !l.ends_with(':')
                && l.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
        })
        .map(str::to_string)
        .collect()
}

/// How the tasks of one group start LAMMPS, and why.
#[derive(Debug, Clone, PartialEq)]
pub struct SlurmLaunch {
    pub kind: LaunchKind,
    /// srun and its MPI flag when kind is Srun.
    pub srun: Vec<String>,
    pub why: String,
}

/// The launcher for `ranks` ranks: `requested` "auto" picks lmp itself for one rank;
/// for more, `srun --mpi=pmix` for an Open MPI lmp when SLURM offers pmix, `srun
/// --mpi=pmi2` for MPICH when it offers pmi2, else `mpirun` (the `--mpirun` flags), which
/// takes the hosts from the allocation. An explicit "srun" that cannot work is an error
/// here, before anything is submitted.
pub fn choose_launch(
    requested: &str,
    ranks: u32,
    mpi: LmpMpi,
    mpi_types: &[String],
) -> anyhow::Result<SlurmLaunch> {
    if mpi == LmpMpi::Serial && ranks > 1 {
        bail!(
            "{ranks} ranks asked for, but this lmp is built without MPI (MPI STUBS): it would run \
             {ranks} independent copies of the same run; use --ranks 1 (or ranks 1 in the grid) or an \
             MPI build of LAMMPS"
        );
    }
    let has = |t: &str| mpi_types.iter().any(|m| m == t);
    let srun_type = match mpi {
        LmpMpi::OpenMpi if has("pmix") => Some("pmix"),
        LmpMpi::Mpich if has("pmi2") => Some("pmi2"),
        LmpMpi::Other if ranks == 1 => Some("none"),
        _ => None,
    };
    let offered = if mpi_types.is_empty() {
        "none found (srun --mpi=list)".to_string()
    } else {
        mpi_types.join(", ")
    };
    let srun = |t: &str| SlurmLaunch {
        kind: LaunchKind::Srun,
        srun: vec!["srun".into(), format!("--mpi={t}")],
        why: format!("srun --mpi={t}: lmp's MPI is {mpi:?}, SLURM offers {offered}"),
    };
    match requested {
        "direct" => {
            if ranks > 1 {
                bail!("--slurm-launcher direct starts one rank, but a group has {ranks} ranks");
            }
            Ok(SlurmLaunch {
                kind: LaunchKind::Direct,
                srun: Vec::new(),
                why: "lmp itself (one rank)".into(),
            })
        }
        "mpirun" => Ok(SlurmLaunch {
            kind: LaunchKind::Mpirun,
            srun: Vec::new(),
            why: "mpirun inside the allocation (--slurm-launcher mpirun)".into(),
        }),
        "srun" => match srun_type {
            Some(t) => Ok(srun(t)),
            None => bail!(
                "--slurm-launcher srun cannot start this lmp: its MPI is {mpi:?} and SLURM's MPI \
                 plugins are {offered} (Open MPI needs pmix: on Debian `apt-get install libpmix-dev` on \
                 every node, or scripts/setup-slurm.sh; MPICH needs pmi2). Use --slurm-launcher mpirun \
                 (the default when srun cannot work)"
            ),
        },
        "auto" => {
            if ranks == 1 {
                return Ok(SlurmLaunch {
                    kind: LaunchKind::Direct,
                    srun: Vec::new(),
                    why: "lmp itself (one rank: no MPI launcher needed)".into(),
                });
            }
            Ok(match srun_type {
                Some(t) if t != "none" => srun(t),
                _ => SlurmLaunch {
                    kind: LaunchKind::Mpirun,
                    srun: Vec::new(),
                    why: format!(
                        "mpirun inside the allocation: lmp's MPI is {mpi:?} and SLURM offers {offered}, \
                         so srun cannot start it"
                    ),
                },
            })
        }
        other => bail!("--slurm-launcher {other:?}: expected auto, direct, srun or mpirun"),
    }
}

/// Array tasks of `jobs` that SLURM still has queued or running (`squeue`), as run
/// directories with the job that holds them.
fn queued_runs(jobs: &JobsFile) -> BTreeMap<PathBuf, String> {
    let mut queued = BTreeMap::new();
    let sims: Vec<&JobRecord> = jobs
        .jobs
        .iter()
        .filter(|j| j.kind == "simulation")
        .collect();
    if sims.is_empty() {
        return queued;
    }
    let Ok(out) = Command::new("squeue")
        .args(["-h", "-r", "-o", "%i|%T"])
        .output()
    else {
        return queued;
    };
    for line in String::from_utf8_lossy(&out.stdout).lines() {
        let Some((id, state)) = line.trim().split_once('|') else {
            continue;
        };
        let Some((array, task)) = id.split_once('_') else {
            continue;
        };
        let Ok(task) = task.parse::<u64>() else {
            continue;
        };
        for job in &sims {
            if job.job_id == array {
                if let Some(run) = job.runs.get(&task) {
                    queued.insert(run.clone(), format!("{id} {state}"));
                }
            }
        }
    }
    queued
}

/// Writes the job scripts of every (N, rate) group with unfinished runs and, unless
/// `--dry-run`, submits them with their analysis arrays and one merge job.
pub fn submit_sweep(
    root: &Path,
    grid: &Grid,
    runs: &[SweepRun],
    pending: &[SweepRun],
    options: &SweepOptions,
) -> anyhow::Result<()> {
    let slurm_dir = root.join("slurm");
    fs::create_dir_all(slurm_dir.join("logs"))
        .with_context(|| format!("creating {}", slurm_dir.display()))?;
    let cwd = std::env::current_dir().context("reading the working directory")?;
    let absolute = |p: &Path| {
        if p.is_absolute() {
            p.to_path_buf()
        } else {
            cwd.join(p)
        }
    };
    let shearperc = std::env::current_exe().context("locating this shearperc executable")?;
    // lmp by absolute path when this shell finds it (jobs may start without its PATH:
    // SBATCH_EXPORT=NONE); else by name, for a prologue that loads it (module load)
    let lmp = match find_on_path(&options.launcher.lmp) {
        Some(found) => absolute(&found),
        None if !grid.prologue.lines().is_empty() => {
            eprintln!(
                "note: `{}` is not on PATH here; the jobs look for it after the grid's prologue",
                options.launcher.lmp
            );
            PathBuf::from(&options.launcher.lmp)
        }
        None => bail!(
            "`{}` is not on PATH: SLURM tasks need LAMMPS (scripts/setup.sh, --lmp PATH, or a \
             `prologue` in the grid file that loads it, e.g. [\"module load lammps\"])",
            options.launcher.lmp
        ),
    };
    let analyzer = absolute(&options.analyzer.clone().unwrap_or_else(analyzer_path));
    let mpi = lmp_mpi(&lmp);
    let mpi_types = srun_mpi_types();
    // one submission at a time per root: a second `shearperc sweep` started at the same
    // moment waits here, then finds the first one's tasks in squeue and skips them
    let _submitting = if options.dry_run {
        None
    } else {
        Some(lock_file_blocking(&slurm_dir.join("submit.lock"))?)
    };
    let jobs = read_jobs(root)?;
    let queued = if options.dry_run {
        BTreeMap::new()
    } else {
        queued_runs(&jobs)
    };
    let mut skipped = Vec::new();
    let mut groups: Vec<(u64, f64)> = Vec::new();
    for run in runs {
        let key = (run.params.n_particles, run.params.rate);
        if !groups.contains(&key) {
            groups.push(key);
        }
    }
    let mut analysis_ids = Vec::new();
    let mut any_group = false;
    for (n, rate) in groups {
        let group: Vec<&SweepRun> = runs
            .iter()
            .filter(|r| r.params.n_particles == n && r.params.rate == rate)
            .collect();
        let mut todo = Vec::new();
        for run in &group {
            if !pending.contains(run) {
                continue;
            }
            if let Some(job) = queued.get(&absolute(&run.dir)) {
                skipped.push(format!("{} ({job})", run.dir.display()));
                continue;
            }
            if let Some(holder) = super::runner::lock_holder(&run.dir) {
                skipped.push(format!("{} (running: {holder})", run.dir.display()));
                continue;
            }
            todo.push(*run);
        }
        if todo.is_empty() {
            continue;
        }
        let ranks = todo[0].ranks;
        let launch = choose_launch(&options.slurm_launcher, ranks, mpi, &mpi_types)?;
        if launch.kind == LaunchKind::Mpirun {
            let mpirun = options
                .launcher
                .mpirun
                .first()
                .map(String::as_str)
                .unwrap_or("");
            if find_on_path(mpirun).is_none() && grid.prologue.lines().is_empty() {
                bail!(
                    "N = {n}: {ranks} ranks need an MPI launcher: {}, but `{mpirun}` is not on PATH \
                     (install openmpi-bin, pass --mpirun, or load it in the grid's prologue)",
                    launch.why
                );
            }
        }
        let speed = options
            .atom_steps_per_second
            .unwrap_or_else(|| super::params::measured_speed(n));
        let estimate = estimate_walltime_seconds(&group[0].params, speed, ranks)?;
        let cap = options.max_walltime_hours * 3600.0;
        if estimate > cap {
            eprintln!(
                "note: N = {n}, rate = {rate:e}: estimated {:.1} h exceeds --max-walltime-hours {}; \
                 each task requeues itself at the limit and resumes from its last restart file",
                estimate / 3600.0,
                options.max_walltime_hours
            );
        }
        let name = format!("N{n}_rate{rate:e}");
        let tasks: Vec<u64> = todo.iter().map(|r| r.realization).collect();
        let run_dirs: BTreeMap<u64, PathBuf> = group
            .iter()
            .map(|r| (r.realization, absolute(&r.dir)))
            .collect();
        let header = ScriptHeader {
            job_name: format!("shearperc-{name}"),
            tasks: tasks.clone(),
            ntasks: ranks,
            time: slurm_time(estimate.min(cap)),
            output: format!("{}/logs/{name}_%A_%a.out", absolute(&slurm_dir).display()),
            sbatch_options: options.sbatch_options.clone(),
        };
        let mut sim = header.render();
        let _ = writeln!(
            sim,
            "#SBATCH --signal=B:USR1@{REQUEUE_SIGNAL_SECONDS}\n\
             #SBATCH --open-mode=append\n\
             # N = {n}, rate = {rate:e}: one task per realization; {ranks} rank(s) started by {}",
            launch.why
        );
        let _ = writeln!(
            sim,
            "# walltime: {:.3e} atom-steps at {speed:.3e} atom-steps/s per rank x {ranks} rank(s), x1.5 + 10 min",
            super::plan::run_atom_steps(&group[0].params)?
        );
        body_start(&mut sim, &grid.prologue.lines(), &run_dirs);
        let mut run_cmd = vec![
            shell_quote(&shearperc.display().to_string()),
            "run".into(),
            "\"$run\"".into(),
            "--lmp".into(),
            shell_quote(&lmp.display().to_string()),
            "--ranks".into(),
            ranks.to_string(),
            "--launcher".into(),
            launch.kind.name().into(),
        ];
        match launch.kind {
            LaunchKind::Mpirun => {
                run_cmd.push("--mpirun".into());
                run_cmd.push(shell_quote(&options.launcher.mpirun.join(" ")));
            }
            LaunchKind::Srun => {
                run_cmd.push("--srun".into());
                run_cmd.push(shell_quote(&launch.srun.join(" ")));
            }
            _ => {}
        }
        let _ = writeln!(
            sim,
            "\
# At the walltime warning (--signal=B:USR1) an unfinished run requeues this task; the
# deck resumes from its last restart file.
requeue() {{
  if [ ! -e \"$run/DONE\" ]; then
    echo \"shearperc: walltime near: requeueing task ${{SLURM_ARRAY_JOB_ID}}_${{SLURM_ARRAY_TASK_ID}} (job $SLURM_JOB_ID) at $(date -u +%FT%TZ)\"
    scontrol requeue \"$SLURM_JOB_ID\"
  fi
}}
trap requeue USR1
# shearperc run: takes $run/lock (a duplicate task exits at once, status 1), resumes the
# deck, checks the frames against run.json and writes DONE; the task succeeds iff DONE.
{} &
child=$!
while true; do
  wait \"$child\"; status=$?
  kill -0 \"$child\" 2>/dev/null || break   # wait returned for the signal: wait again
done
exit \"$status\"",
            run_cmd.join(" ")
        );
        let sim_path = slurm_dir.join(format!("{name}.sbatch"));
        fs::write(&sim_path, &sim).with_context(|| format!("writing {}", sim_path.display()))?;

        // analysis array: task k after simulation task k
        let analysis_name = format!("analysis-{name}");
        let ana_path = write_analysis_script(
            &AnalysisScript {
                name: &analysis_name,
                n,
                rate,
                tasks: &tasks,
                time: slurm_time((estimate * 0.25).clamp(1800.0, cap.max(1800.0))),
                after_simulation: true,
            },
            &slurm_dir,
            &absolute(&slurm_dir),
            grid,
            &run_dirs,
            &analyzer,
            options,
        )?;
        any_group = true;
        if options.dry_run {
            println!(
                "wrote {} and {} (dry run: not submitted)",
                sim_path.display(),
                ana_path.display()
            );
            continue;
        }
        let runs_of = |tasks: &[u64]| {
            tasks
                .iter()
                .map(|k| (*k, run_dirs[k].clone()))
                .collect::<BTreeMap<_, _>>()
        };
        let sim_id = sbatch(&sim_path, None)?;
        append_job(
            root,
            JobRecord {
                kind: "simulation".into(),
                name: name.clone(),
                job_id: sim_id.clone(),
                tasks: tasks.clone(),
                runs: runs_of(&tasks),
                dependency: None,
                script: absolute(&sim_path),
                submitted: unix_now(),
            },
        )?;
        let dependency = format!("aftercorr:{sim_id}");
        let ana_id = sbatch(&ana_path, Some(&dependency))?;
        append_job(
            root,
            JobRecord {
                kind: "analysis".into(),
                name: analysis_name.clone(),
                job_id: ana_id.clone(),
                tasks: tasks.clone(),
                runs: runs_of(&tasks),
                dependency: Some(dependency),
                script: absolute(&ana_path),
                submitted: unix_now(),
            },
        )?;
        println!(
            "{name}: simulation array job {sim_id} (tasks {}), analysis array job {ana_id} after it; {}",
            tasks
                .iter()
                .map(u64::to_string)
                .collect::<Vec<_>>()
                .join(","),
            launch.why
        );
        analysis_ids.push(ana_id);
    }
    // DONE runs without a partial result (a broken chain, runs finished before the
    // analyzer had --partial): analysis tasks with nothing to wait for
    if analyzer_has_partial(&analyzer) {
        let mut groups_done: Vec<(u64, f64)> = Vec::new();
        for run in runs {
            let key = (run.params.n_particles, run.params.rate);
            if !groups_done.contains(&key) {
                groups_done.push(key);
            }
        }
        for (n, rate) in groups_done {
            let group: Vec<&SweepRun> = runs
                .iter()
                .filter(|r| r.params.n_particles == n && r.params.rate == rate)
                .collect();
            let tasks: Vec<u64> = group
                .iter()
                .filter(|r| {
                    r.dir.join(super::deck::DONE_FILE).is_file()
                        && !r.dir.join("analysis.partial.h5").is_file()
                })
                .map(|r| r.realization)
                .collect();
            if tasks.is_empty() {
                continue;
            }
            let run_dirs: BTreeMap<u64, PathBuf> = group
                .iter()
                .map(|r| (r.realization, absolute(&r.dir)))
                .collect();
            let name = format!("reanalysis-N{n}_rate{rate:e}");
            let path = write_analysis_script(
                &AnalysisScript {
                    name: &name,
                    n,
                    rate,
                    tasks: &tasks,
                    time: slurm_time((4.0 * 3600.0_f64).min(options.max_walltime_hours * 3600.0)),
                    after_simulation: false,
                },
                &slurm_dir,
                &absolute(&slurm_dir),
                grid,
                &run_dirs,
                &analyzer,
                options,
            )?;
            any_group = true;
            if options.dry_run {
                println!("wrote {} (dry run: not submitted)", path.display());
                continue;
            }
            let id = sbatch(&path, None)?;
            append_job(
                root,
                JobRecord {
                    kind: "analysis".into(),
                    name: name.clone(),
                    job_id: id.clone(),
                    tasks: tasks.clone(),
                    runs: tasks.iter().map(|k| (*k, run_dirs[k].clone())).collect(),
                    dependency: None,
                    script: absolute(&path),
                    submitted: unix_now(),
                },
            )?;
            println!(
                "{name}: analysis array job {id} for DONE runs without a partial result (tasks {})",
                tasks
                    .iter()
                    .map(u64::to_string)
                    .collect::<Vec<_>>()
                    .join(",")
            );
            analysis_ids.push(id);
        }
    }
    if !skipped.is_empty() {
        println!(
            "{} runs already queued or running, not submitted again:\n  {}",
            skipped.len(),
            skipped.join("\n  ")
        );
    }
    if !any_group {
        if !options.dry_run {
            println!("nothing submitted");
        }
        return Ok(());
    }
    // one merge job after every analysis array of this submission
    let merge_header = ScriptHeader {
        job_name: "shearperc-merge".into(),
        tasks: Vec::new(),
        ntasks: 1,
        time: slurm_time((4.0 * 3600.0_f64).min(cap_or(options))),
        output: format!("{}/logs/merge_%j.out", absolute(&slurm_dir).display()),
        sbatch_options: options.sbatch_options.clone(),
    };
    let mut merge = merge_header.render();
    let _ = writeln!(
        merge,
        "#SBATCH --kill-on-invalid-dep=yes\n# the grid's results directory from every run under the root, after all analysis tasks"
    );
    body_start(&mut merge, &grid.prologue.lines(), &BTreeMap::new());
    let out = absolute(&root.join("analysis"));
    let options_text: Vec<String> = grid
        .analysis_options()
        .iter()
        .map(|o| shell_quote(o))
        .collect();
    let _ = writeln!(
        merge,
        "exec {} {} --out {} {}",
        shell_quote(&analyzer.display().to_string()),
        shell_quote(&absolute(root).display().to_string()),
        shell_quote(&out.display().to_string()),
        options_text.join(" ")
    );
    let merge_path = slurm_dir.join("merge.sbatch");
    fs::write(&merge_path, &merge).with_context(|| format!("writing {}", merge_path.display()))?;
    if options.dry_run {
        println!(
            "wrote {} (dry run: not submitted; it would run after every analysis array)",
            merge_path.display()
        );
        return Ok(());
    }
    let dependency = format!("afterok:{}", analysis_ids.join(":"));
    let merge_id = sbatch(&merge_path, Some(&dependency))?;
    append_job(
        root,
        JobRecord {
            kind: "merge".into(),
            name: "merge".into(),
            job_id: merge_id.clone(),
            tasks: Vec::new(),
            runs: BTreeMap::new(),
            dependency: Some(dependency),
            script: absolute(&merge_path),
            submitted: unix_now(),
        },
    )?;
    println!(
        "merge job {merge_id} after analysis jobs {} writes {}; job ids in {}; `shearperc sweep --status` or `shearperc check {}` to follow",
        analysis_ids.join(", "),
        out.display(),
        jobs_path(root).display(),
        root.display()
    );
    Ok(())
}

/// What differs between the analysis arrays of one group.
struct AnalysisScript<'a> {
    name: &'a str,
    n: u64,
    rate: f64,
    tasks: &'a [u64],
    time: String,
    /// Task k waits for simulation task k (aftercorr), else it has nothing to wait for.
    after_simulation: bool,
}

/// Writes `slurm_dir/NAME.sbatch`: per task, `shearperc-analyze RUN --partial
/// RUN/analysis.partial.h5` with the grid's analysis options, for a DONE run only;
/// with `--delete-dumps`, then `shearperc prune RUN`.
#[allow(clippy::too_many_arguments)]
fn write_analysis_script(
    script: &AnalysisScript,
    slurm_dir: &Path,
    slurm_dir_absolute: &Path,
    grid: &Grid,
    run_dirs: &BTreeMap<u64, PathBuf>,
    analyzer: &Path,
    options: &SweepOptions,
) -> anyhow::Result<PathBuf> {
    let header = ScriptHeader {
        job_name: format!("shearperc-{}", script.name),
        tasks: script.tasks.to_vec(),
        ntasks: 1,
        time: script.time.clone(),
        output: format!(
            "{}/logs/{}_%A_%a.out",
            slurm_dir_absolute.display(),
            script.name
        ),
        sbatch_options: options.sbatch_options.clone(),
    };
    let mut ana = header.render();
    let _ = writeln!(
        ana,
        "#SBATCH --kill-on-invalid-dep=yes\n# per-run analysis of N = {}, rate = {:e}{}",
        script.n,
        script.rate,
        if script.after_simulation {
            ": task k starts after simulation task k succeeded (aftercorr)"
        } else {
            ": DONE runs without a partial result"
        }
    );
    body_start(&mut ana, &grid.prologue.lines(), run_dirs);
    let options_text: Vec<String> = grid
        .analysis_options()
        .iter()
        .map(|o| shell_quote(o))
        .collect();
    let analyzer_q = shell_quote(&analyzer.display().to_string());
    // with --delete-dumps the dumps go once the partial is written and verified
    let analyse = match options.delete_dumps {
        false => format!(
            "exec {analyzer_q} \"$run\" --partial \"$run/analysis.partial.h5\" {}",
            options_text.join(" ")
        ),
        true => {
            let shearperc =
                std::env::current_exe().context("locating this shearperc executable")?;
            format!(
                "{analyzer_q} \"$run\" --partial \"$run/analysis.partial.h5\" {} || exit $?\n  exec {} prune \"$run\"",
                options_text.join(" "),
                shell_quote(&shearperc.display().to_string())
            )
        }
    };
    let _ = writeln!(
        ana,
        "\
if [ ! -e \"$run/DONE\" ]; then echo \"shearperc: $run is not DONE: nothing to analyse\" >&2; exit 1; fi
if {analyzer_q} --help | grep -q -- --partial; then
  {analyse}
else
  echo \"shearperc: this shearperc-analyze cannot write partial results (no --partial); the merge job analyses the dumps\"
fi"
    );
    let path = slurm_dir.join(format!("{}.sbatch", script.name));
    fs::write(&path, &ana).with_context(|| format!("writing {}", path.display()))?;
    Ok(path)
}

/// An exclusive flock on `path`, waiting for it (released when the file is dropped).
fn lock_file_blocking(path: &Path) -> anyhow::Result<fs::File> {
    use std::os::fd::AsRawFd;
    let file = fs::OpenOptions::new()
        .create(true)
        .truncate(false)
        .write(true)
        .open(path)
        .with_context(|| format!("opening {}", path.display()))?;
    // SAFETY: flock on a descriptor this File owns; no memory is passed.
    if unsafe { libc::flock(file.as_raw_fd(), libc::LOCK_EX) } != 0 {
        return Err(std::io::Error::last_os_error())
            .with_context(|| format!("locking {}", path.display()));
    }
    Ok(file)
}

fn cap_or(options: &SweepOptions) -> f64 {
    options.max_walltime_hours * 3600.0
}

/// The `#SBATCH` lines every script starts with.
struct ScriptHeader {
    job_name: String,
    tasks: Vec<u64>,
    ntasks: u32,
    time: String,
    output: String,
    sbatch_options: Vec<String>,
}

impl ScriptHeader {
    fn render(&self) -> String {
        let mut s = String::from("#!/bin/bash\n# written by shearperc sweep\n");
        let _ = writeln!(s, "#SBATCH --job-name={}", self.job_name);
        if !self.tasks.is_empty() {
            let list: Vec<String> = self.tasks.iter().map(u64::to_string).collect();
            let _ = writeln!(s, "#SBATCH --array={}", list.join(","));
        }
        let _ = writeln!(s, "#SBATCH --ntasks={}", self.ntasks);
        let _ = writeln!(s, "#SBATCH --cpus-per-task=1");
        let _ = writeln!(s, "#SBATCH --time={}", self.time);
        let _ = writeln!(s, "#SBATCH --output={}", self.output);
        for option in &self.sbatch_options {
            let _ = writeln!(s, "#SBATCH {option}");
        }
        s
    }
}

/// `set -u`, the grid's prologue, and `run` = this task's run directory.
fn body_start(s: &mut String, prologue: &[String], runs: &BTreeMap<u64, PathBuf>) {
    let _ = writeln!(s, "set -uo pipefail");
    if !prologue.is_empty() {
        let _ = writeln!(s, "# prologue (the grid file's \"prologue\")");
        for line in prologue {
            let _ = writeln!(s, "{line}");
        }
    }
    if runs.is_empty() {
        return;
    }
    let _ = writeln!(s, "declare -A runs=(");
    for (k, dir) in runs {
        let _ = writeln!(s, "  [{k}]={}", shell_quote(&dir.display().to_string()));
    }
    let _ = writeln!(s, ")");
    let _ = writeln!(s, "run=\"${{runs[$SLURM_ARRAY_TASK_ID]}}\"");
    let _ = writeln!(
        s,
        "echo \"shearperc: $run: task ${{SLURM_ARRAY_JOB_ID}}_${{SLURM_ARRAY_TASK_ID}} (job $SLURM_JOB_ID) on $(hostname) at $(date -u +%FT%TZ)\""
    );
}

/// `sbatch --parsable [--dependency=DEP] SCRIPT`; the job id.
fn sbatch(script: &Path, dependency: Option<&str>) -> anyhow::Result<String> {
    let mut cmd = Command::new("sbatch");
    cmd.arg("--parsable");
    if let Some(dep) = dependency {
        cmd.arg(format!("--dependency={dep}"));
    }
    let out = cmd
        .arg(script)
        .output()
        .with_context(|| format!("running sbatch {}", script.display()))?;
    if !out.status.success() {
        bail!(
            "sbatch {} failed: {}",
            script.display(),
            String::from_utf8_lossy(&out.stderr).trim()
        );
    }
    let text = String::from_utf8_lossy(&out.stdout);
    let id = text
        .lines()
        .last()
        .unwrap_or("")
        .split(';')
        .next()
        .unwrap_or("")
        .trim()
        .to_string();
    if id.is_empty() || !id.chars().all(|c| c.is_ascii_digit()) {
        bail!(
            "sbatch {} printed no job id ({:?})",
            script.display(),
            text.trim()
        );
    }
    Ok(id)
}

/// State of every recorded job's tasks: from `sacct` when accounting works, else from
/// `scontrol show job` (jobs SLURM still remembers, MinJobAge).
pub fn job_states(jobs: &JobsFile) -> BTreeMap<String, String> {
    let mut states = BTreeMap::new();
    let ids: BTreeSet<&str> = jobs.jobs.iter().map(|j| j.job_id.as_str()).collect();
    if ids.is_empty() {
        return states;
    }
    let list = ids.iter().copied().collect::<Vec<_>>().join(",");
    if let Ok(out) = Command::new("sacct")
        .args(["-n", "-P", "-X", "-o", "JobID,State,ExitCode", "-j", &list])
        .output()
    {
        if out.status.success() {
            for line in String::from_utf8_lossy(&out.stdout).lines() {
                let fields: Vec<&str> = line.split('|').collect();
                if fields.len() >= 3 {
                    states.insert(
                        fields[0].to_string(),
                        format!("{} exit {}", fields[1], fields[2]),
                    );
                }
            }
            if !states.is_empty() {
                return states;
            }
        }
    }
    for id in ids {
        let Ok(out) = Command::new("scontrol")
            .args(["show", "job", "-o", id])
            .output()
        else {
            continue;
        };
        for line in String::from_utf8_lossy(&out.stdout).lines() {
            let field = |key: &str| {
                line.split_whitespace()
                    .find_map(|w| w.strip_prefix(key))
                    .unwrap_or("")
                    .to_string()
            };
            let job = field("JobId=");
            let task = field("ArrayTaskId=");
            let name = if field("ArrayJobId=").is_empty()
                || task.contains('[')
                || task.contains('-')
                || task.contains(',')
            {
                if task.is_empty() {
                    job.clone()
                } else {
                    format!("{}_[{}]", field("ArrayJobId="), task)
                }
            } else {
                format!("{}_{}", field("ArrayJobId="), task)
            };
            let mut state = format!("{} exit {}", field("JobState="), field("ExitCode="));
            let reason = field("Reason=");
            if !reason.is_empty() && reason != "None" {
                state.push_str(&format!(" ({reason})"));
            }
            states.insert(name, state);
        }
    }
    states
}

/// The job part of `shearperc sweep --status`: one line per recorded job with the
/// state of each of its tasks.
pub fn format_job_states(root: &Path) -> anyhow::Result<String> {
    let jobs = read_jobs(root)?;
    if jobs.jobs.is_empty() {
        return Ok(format!(
            "no jobs recorded in {}\n",
            jobs_path(root).display()
        ));
    }
    let states = job_states(&jobs);
    let mut text = String::new();
    for job in &jobs.jobs {
        let mine: Vec<String> = states
            .iter()
            .filter(|(id, _)| *id == &job.job_id || id.starts_with(&format!("{}_", job.job_id)))
            .map(|(id, state)| format!("{id} {state}"))
            .collect();
        let _ = writeln!(
            text,
            "{:<10} {:<24} job {:<8} {}",
            job.kind,
            job.name,
            job.job_id,
            if mine.is_empty() {
                "(unknown to SLURM now: finished long ago, see the logs and shearperc check)"
                    .to_string()
            } else {
                mine.join("; ")
            }
        );
    }
    Ok(text)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn types(t: &[&str]) -> Vec<String> {
        t.iter().map(|s| s.to_string()).collect()
    }

    #[test]
    fn the_default_launcher_works_on_debian_openmpi_with_or_without_pmix() {
        let one = choose_launch("auto", 1, LmpMpi::OpenMpi, &types(&["none"])).unwrap();
        assert_eq!(one.kind, LaunchKind::Direct);
        let pmix = choose_launch(
            "auto",
            4,
            LmpMpi::OpenMpi,
            &types(&["pmix", "none", "pmi2"]),
        )
        .unwrap();
        assert_eq!(pmix.kind, LaunchKind::Srun);
        assert_eq!(pmix.srun, vec!["srun", "--mpi=pmix"]);
        let no_pmix = choose_launch("auto", 4, LmpMpi::OpenMpi, &types(&["none", "pmi2"])).unwrap();
        assert_eq!(no_pmix.kind, LaunchKind::Mpirun);
        let mpich = choose_launch("auto", 2, LmpMpi::Mpich, &types(&["pmi2"])).unwrap();
        assert_eq!(mpich.srun, vec!["srun", "--mpi=pmi2"]);
        let err = choose_launch("srun", 4, LmpMpi::OpenMpi, &types(&["none"]))
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("libpmix-dev") && err.contains("mpirun"),
            "{err}"
        );
        assert!(choose_launch("direct", 2, LmpMpi::OpenMpi, &[]).is_err());
        let serial = choose_launch("auto", 2, LmpMpi::Serial, &types(&["pmix"]))
            .unwrap_err()
            .to_string();
        assert!(serial.contains("without MPI"), "{serial}");
        assert_eq!(
            choose_launch("auto", 1, LmpMpi::Serial, &[]).unwrap().kind,
            LaunchKind::Direct
        );
    }
}

//! Submitting a sweep: per (N, rate) a simulation array, its analysis array, and
//! one merge job after all.

use super::*;
use crate::lock::FileLock;
use crate::simulation::deck::DONE_FILE;
use crate::simulation::params::measured_speed;
use crate::simulation::plan::run_atom_steps;
use crate::simulation::runner::lock_holder;

/// Writes the job scripts of every (N, rate) group with unfinished runs and, unless
/// `--dry-run`, submits them with their analysis arrays and one merge job.
pub fn submit_sweep(
    root: &Path,
    grid: &ParameterGrid,
    runs: &[SweepRun],
    pending: &[SweepRun],
    options: &SweepOptions,
) -> Result<()> {
    let s = Submission::new(root, grid, options)?;
    let mpi = lmp_mpi(&s.lmp);
    let mpi_types = srun_mpi_types();
    let _submitting = s.take_submit_lock()?;
    let jobs = read_jobs(root)?;
    let queued = if options.dry_run {
        BTreeMap::new()
    } else {
        queued_runs(&jobs)
    };
    let mut skipped = Vec::new();
    let mut analysis_ids = Vec::new();
    let mut any_group = false;
    for (n, rate) in size_rate_groups(runs) {
        let group = group_of(runs, n, rate);
        let todo = s.runs_to_submit(&group, pending, &queued, &mut skipped);
        if todo.is_empty() {
            continue;
        }
        any_group = true;
        let launch = choose_launch(&options.slurm_launcher, todo[0].ranks, mpi, &mpi_types)?;
        analysis_ids.extend(s.submit_group(n, rate, &group, &todo, &launch)?);
    }
    if analyzer_has_partial(&s.analyzer) && s.submit_reanalyses(runs, &mut analysis_ids)? {
        any_group = true;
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
    s.submit_merge(&analysis_ids)
}

/// The (N, rate) groups of `runs`, in the order they first appear.
fn size_rate_groups(runs: &[SweepRun]) -> Vec<(u64, f64)> {
    let mut groups: Vec<(u64, f64)> = Vec::new();
    for run in runs {
        let key = (run.params.n_particles, run.params.rate);
        if !groups.contains(&key) {
            groups.push(key);
        }
    }
    groups
}

/// The runs of one (N, rate) group.
fn group_of(runs: &[SweepRun], n: u64, rate: f64) -> Vec<&SweepRun> {
    runs.iter()
        .filter(|r| r.params.n_particles == n && r.params.rate == rate)
        .collect()
}

/// Comma-separated task ids.
fn task_list(tasks: &[u64]) -> String {
    tasks
        .iter()
        .map(u64::to_string)
        .collect::<Vec<_>>()
        .join(",")
}

/// What every script and job of one submission shares: where things are, by absolute
/// path (jobs may start elsewhere and without this shell's PATH).
struct Submission<'a> {
    root: &'a Path,
    grid: &'a ParameterGrid,
    options: &'a SweepOptions,
    /// `ROOT/slurm` (as given).
    slurm_dir: PathBuf,
    cwd: PathBuf,
    shearperc: PathBuf,
    lmp: PathBuf,
    analyzer: PathBuf,
}

impl<'a> Submission<'a> {
    fn new(root: &'a Path, grid: &'a ParameterGrid, options: &'a SweepOptions) -> Result<Self> {
        let slurm_dir = root.join("slurm");
        fs::create_dir_all(slurm_dir.join("logs"))
            .doing(|| format!("creating {}", slurm_dir.display()))?;
        let cwd = std::env::current_dir().doing(|| "reading the working directory".into())?;
        let shearperc =
            std::env::current_exe().doing(|| "locating this shearperc executable".into())?;
        let mut s = Submission {
            root,
            grid,
            options,
            slurm_dir,
            cwd,
            shearperc,
            lmp: PathBuf::new(),
            analyzer: PathBuf::new(),
        };
        // lmp by absolute path when this shell finds it (jobs may start without its PATH:
        // SBATCH_EXPORT=NONE); else by name, for a prologue that loads it (module load)
        s.lmp = match find_on_path(&options.launcher.lmp) {
            Some(found) => s.absolute(&found),
            None if !grid.prologue.lines().is_empty() => {
                eprintln!(
                    "note: `{}` is not on PATH here; the jobs look for it after the grid's prologue",
                    options.launcher.lmp
                );
                PathBuf::from(&options.launcher.lmp)
            }
            None => {
                return Err(SimulationError::Invalid(format!(
                "`{}` is not on PATH: SLURM tasks need LAMMPS (scripts/setup.sh, --lmp PATH, or a \
                 `prologue` in the grid file that loads it, e.g. [\"module load lammps\"])",
                options.launcher.lmp
            )))
            }
        };
        s.analyzer = s.absolute(&options.analyzer.clone().unwrap_or_else(analyzer_path));
        Ok(s)
    }

    fn absolute(&self, p: &Path) -> PathBuf {
        if p.is_absolute() {
            p.to_path_buf()
        } else {
            self.cwd.join(p)
        }
    }

    /// Every realization's run directory of a group, by task id.
    fn run_dirs(&self, group: &[&SweepRun]) -> BTreeMap<u64, PathBuf> {
        group
            .iter()
            .map(|r| (r.realization, self.absolute(&r.dir)))
            .collect()
    }

    /// A script's #SBATCH header, its log `log` in `ROOT/slurm/logs/`.
    fn header(
        &self,
        job_name: String,
        tasks: Vec<u64>,
        ntasks: u32,
        time: String,
        log: &str,
    ) -> ScriptHeader {
        ScriptHeader {
            job_name,
            tasks,
            ntasks,
            time,
            output: format!("{}/logs/{log}", self.absolute(&self.slurm_dir).display()),
            sbatch_options: self.options.sbatch_options.clone(),
        }
    }

    /// The walltime cap, seconds (`--max-walltime-hours`).
    fn cap(&self) -> f64 {
        self.options.max_walltime_hours * 3600.0
    }

    /// `sbatch` one script and record the job in jobs.json; its job id.
    fn submit(
        &self,
        kind: &str,
        name: &str,
        script: &Path,
        tasks: &[u64],
        runs: BTreeMap<u64, PathBuf>,
        dependency: Option<String>,
    ) -> Result<String> {
        let job_id = sbatch(script, dependency.as_deref())?;
        append_job(
            self.root,
            JobRecord {
                kind: kind.into(),
                name: name.into(),
                job_id: job_id.clone(),
                tasks: tasks.to_vec(),
                runs,
                dependency,
                script: self.absolute(script),
                submitted: unix_now(),
            },
        )?;
        Ok(job_id)
    }

    /// Takes `ROOT/slurm/submit.lock`, waiting for it, unless `--dry-run`: one
    /// submission at a time per root, so a second `shearperc sweep` started at the same
    /// moment waits here, then finds the first one's tasks in squeue and skips them.
    fn take_submit_lock(&self) -> Result<Option<FileLock>> {
        if self.options.dry_run {
            return Ok(None);
        }
        let path = self.slurm_dir.join("submit.lock");
        Ok(Some(
            FileLock::take_waiting(&path).doing(|| format!("locking {}", path.display()))?,
        ))
    }

    /// The runs of a group still to submit: pending, not queued in SLURM (`queued`, by
    /// absolute run directory) and not running (its lock held). Each other pending run
    /// goes to `skipped`, with its job or the lock's holder.
    fn runs_to_submit<'r>(
        &self,
        group: &[&'r SweepRun],
        pending: &[SweepRun],
        queued: &BTreeMap<PathBuf, String>,
        skipped: &mut Vec<String>,
    ) -> Vec<&'r SweepRun> {
        let mut todo = Vec::new();
        for run in group {
            if !pending.contains(run) {
                continue;
            }
            if let Some(job) = queued.get(&self.absolute(&run.dir)) {
                skipped.push(format!("{} ({job})", run.dir.display()));
                continue;
            }
            if let Some(holder) = lock_holder(&run.dir) {
                skipped.push(format!("{} (running: {holder})", run.dir.display()));
                continue;
            }
            todo.push(*run);
        }
        todo
    }

    /// Reanalysis arrays, group by group, for DONE runs without a partial result (a
    /// broken chain, runs finished before the analyzer had --partial): analysis tasks
    /// with nothing to wait for. Their job ids go to `analysis_ids`; returns whether any
    /// script was written.
    fn submit_reanalyses(&self, runs: &[SweepRun], analysis_ids: &mut Vec<String>) -> Result<bool> {
        let mut any_group = false;
        for (n, rate) in size_rate_groups(runs) {
            match self.submit_reanalysis(n, rate, &group_of(runs, n, rate))? {
                Reanalysis::NothingToDo => {}
                Reanalysis::Written => any_group = true,
                Reanalysis::Submitted(id) => {
                    analysis_ids.push(id);
                    any_group = true;
                }
            }
        }
        Ok(any_group)
    }

    /// One group's simulation array and the analysis array after it (written, and
    /// submitted unless --dry-run); the analysis job id.
    fn submit_group(
        &self,
        n: u64,
        rate: f64,
        group: &[&SweepRun],
        todo: &[&SweepRun],
        launch: &SlurmLaunch,
    ) -> Result<Option<String>> {
        let options = self.options;
        let ranks = todo[0].ranks;
        self.check_mpirun(n, ranks, launch)?;
        let (speed, estimate) = self.walltime_estimate(n, rate, group, ranks)?;
        let name = format!("N{n}_rate{rate:e}");
        let tasks: Vec<u64> = todo.iter().map(|r| r.realization).collect();
        let run_dirs = self.run_dirs(group);
        let sim_path = self.simulation_script(
            &name, n, rate, group, &tasks, ranks, launch, speed, estimate, &run_dirs,
        )?;
        let analysis_name = format!("analysis-{name}");
        let ana_path =
            self.analysis_script(&analysis_name, n, rate, &tasks, estimate, &run_dirs)?;
        if options.dry_run {
            println!(
                "wrote {} and {} (dry run: not submitted)",
                sim_path.display(),
                ana_path.display()
            );
            return Ok(None);
        }
        let runs_of = || {
            tasks
                .iter()
                .map(|k| (*k, run_dirs[k].clone()))
                .collect::<BTreeMap<_, _>>()
        };
        let sim_id = self.submit("simulation", &name, &sim_path, &tasks, runs_of(), None)?;
        let dependency = format!("aftercorr:{sim_id}");
        let ana_id = self.submit(
            "analysis",
            &analysis_name,
            &ana_path,
            &tasks,
            runs_of(),
            Some(dependency),
        )?;
        println!(
            "{name}: simulation array job {sim_id} (tasks {}), analysis array job {ana_id} after it; {}",
            task_list(&tasks),
            launch.why
        );
        Ok(Some(ana_id))
    }

    /// With mpirun as the launcher, checks that `mpirun` (`--mpirun`) is on PATH here or
    /// may be after the grid's prologue; `ranks` ranks of N = `n` need it.
    fn check_mpirun(&self, n: u64, ranks: u32, launch: &SlurmLaunch) -> Result<()> {
        if launch.kind == LaunchKind::Mpirun {
            let mpirun = self
                .options
                .launcher
                .mpirun
                .first()
                .map(String::as_str)
                .unwrap_or("");
            if find_on_path(mpirun).is_none() && self.grid.prologue.lines().is_empty() {
                return Err(SimulationError::Invalid(format!(
                    "N = {n}: {ranks} ranks need an MPI launcher: {}, but `{mpirun}` is not on PATH \
                     (install openmpi-bin, pass --mpirun, or load it in the grid's prologue)",
                    launch.why
                )));
            }
        }
        Ok(())
    }

    /// The speed (atom-steps/s per rank: `--atom-steps-per-second` or the measured one at
    /// N) and a group's estimated walltime at it, seconds; notes when the estimate
    /// exceeds `--max-walltime-hours` (the tasks then requeue themselves).
    fn walltime_estimate(
        &self,
        n: u64,
        rate: f64,
        group: &[&SweepRun],
        ranks: u32,
    ) -> Result<(f64, f64)> {
        let speed = self
            .options
            .atom_steps_per_second
            .unwrap_or_else(|| measured_speed(n));
        let estimate = estimate_walltime_seconds(&group[0].params, speed, ranks)?;
        if estimate > self.cap() {
            eprintln!(
                "note: N = {n}, rate = {rate:e}: estimated {:.1} h exceeds --max-walltime-hours {}; \
                 each task requeues itself at the limit and resumes from its last restart file",
                estimate / 3600.0,
                self.options.max_walltime_hours
            );
        }
        Ok((speed, estimate))
    }

    /// The analysis array's script of one group, written to `ROOT/slurm/NAME.sbatch`:
    /// task k after simulation task k, a quarter of the simulation's `estimate` as its
    /// walltime (at least 30 min, at most the cap).
    fn analysis_script(
        &self,
        name: &str,
        n: u64,
        rate: f64,
        tasks: &[u64],
        estimate: f64,
        run_dirs: &BTreeMap<u64, PathBuf>,
    ) -> Result<PathBuf> {
        write_analysis_script(
            &AnalysisScript {
                name,
                n,
                rate,
                tasks,
                time: slurm_time((estimate * 0.25).clamp(1800.0, self.cap().max(1800.0))),
                after_simulation: true,
            },
            &self.slurm_dir,
            &self.absolute(&self.slurm_dir),
            self.grid,
            run_dirs,
            &self.analyzer,
            self.options,
        )
    }

    /// The simulation array's script of one group, written to `ROOT/slurm/NAME.sbatch`.
    #[allow(clippy::too_many_arguments)]
    fn simulation_script(
        &self,
        name: &str,
        n: u64,
        rate: f64,
        group: &[&SweepRun],
        tasks: &[u64],
        ranks: u32,
        launch: &SlurmLaunch,
        speed: f64,
        estimate: f64,
        run_dirs: &BTreeMap<u64, PathBuf>,
    ) -> Result<PathBuf> {
        let mut sim = self
            .header(
                format!("shearperc-{name}"),
                tasks.to_vec(),
                ranks,
                slurm_time(estimate.min(self.cap())),
                &format!("{name}_%A_%a.out"),
            )
            .render();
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
            run_atom_steps(&group[0].params)?
        );
        body_start(&mut sim, &self.grid.prologue.lines(), run_dirs);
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
            self.run_command(ranks, launch)
        );
        let sim_path = self.slurm_dir.join(format!("{name}.sbatch"));
        fs::write(&sim_path, &sim).doing(|| format!("writing {}", sim_path.display()))?;
        Ok(sim_path)
    }

    /// The `shearperc run "$run" ...` line of a simulation task.
    fn run_command(&self, ranks: u32, launch: &SlurmLaunch) -> String {
        let mut run_cmd = vec![
            shell_quote(&self.shearperc.display().to_string()),
            "run".into(),
            "\"$run\"".into(),
            "--lmp".into(),
            shell_quote(&self.lmp.display().to_string()),
            "--ranks".into(),
            ranks.to_string(),
            "--launcher".into(),
            launch.kind.name().into(),
        ];
        match launch.kind {
            LaunchKind::Mpirun => {
                run_cmd.push("--mpirun".into());
                run_cmd.push(shell_quote(&self.options.launcher.mpirun.join(" ")));
            }
            LaunchKind::Srun => {
                run_cmd.push("--srun".into());
                run_cmd.push(shell_quote(&launch.srun.join(" ")));
            }
            _ => {}
        }
        run_cmd.join(" ")
    }

    /// An analysis array for one group's DONE runs that have no partial result yet.
    fn submit_reanalysis(&self, n: u64, rate: f64, group: &[&SweepRun]) -> Result<Reanalysis> {
        let tasks: Vec<u64> = group
            .iter()
            .filter(|r| {
                r.dir.join(DONE_FILE).is_file() && !r.dir.join("analysis.partial.h5").is_file()
            })
            .map(|r| r.realization)
            .collect();
        if tasks.is_empty() {
            return Ok(Reanalysis::NothingToDo);
        }
        let run_dirs = self.run_dirs(group);
        let name = format!("reanalysis-N{n}_rate{rate:e}");
        let path = write_analysis_script(
            &AnalysisScript {
                name: &name,
                n,
                rate,
                tasks: &tasks,
                time: slurm_time((4.0 * 3600.0_f64).min(self.cap())),
                after_simulation: false,
            },
            &self.slurm_dir,
            &self.absolute(&self.slurm_dir),
            self.grid,
            &run_dirs,
            &self.analyzer,
            self.options,
        )?;
        if self.options.dry_run {
            println!("wrote {} (dry run: not submitted)", path.display());
            return Ok(Reanalysis::Written);
        }
        let runs = tasks.iter().map(|k| (*k, run_dirs[k].clone())).collect();
        let id = self.submit("analysis", &name, &path, &tasks, runs, None)?;
        println!(
            "{name}: analysis array job {id} for DONE runs without a partial result (tasks {})",
            task_list(&tasks)
        );
        Ok(Reanalysis::Submitted(id))
    }

    /// One merge job after every analysis array of this submission.
    fn submit_merge(&self, analysis_ids: &[String]) -> Result<()> {
        let root = self.root;
        let mut merge = self
            .header(
                "shearperc-merge".into(),
                Vec::new(),
                1,
                slurm_time((4.0 * 3600.0_f64).min(self.cap())),
                "merge_%j.out",
            )
            .render();
        let _ = writeln!(
            merge,
            "#SBATCH --kill-on-invalid-dep=yes\n# the grid's results directory from every run under the root, after all analysis tasks"
        );
        body_start(&mut merge, &self.grid.prologue.lines(), &BTreeMap::new());
        let out = self.absolute(&root.join("analysis"));
        let options_text: Vec<String> = self
            .grid
            .analysis_options()
            .iter()
            .map(|o| shell_quote(o))
            .collect();
        let _ = writeln!(
            merge,
            "exec {} {} --out {} {}",
            shell_quote(&self.analyzer.display().to_string()),
            shell_quote(&self.absolute(root).display().to_string()),
            shell_quote(&out.display().to_string()),
            options_text.join(" ")
        );
        let merge_path = self.slurm_dir.join("merge.sbatch");
        fs::write(&merge_path, &merge).doing(|| format!("writing {}", merge_path.display()))?;
        if self.options.dry_run {
            println!(
                "wrote {} (dry run: not submitted; it would run after every analysis array)",
                merge_path.display()
            );
            return Ok(());
        }
        let dependency = format!("afterok:{}", analysis_ids.join(":"));
        let merge_id = self.submit(
            "merge",
            "merge",
            &merge_path,
            &[],
            BTreeMap::new(),
            Some(dependency),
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
}

/// What [`Submission::submit_reanalysis`] did for one group.
enum Reanalysis {
    /// Every DONE run of the group has its partial result.
    NothingToDo,
    /// The script was written but not submitted (a dry run).
    Written,
    /// The array job was submitted, with this id.
    Submitted(String),
}

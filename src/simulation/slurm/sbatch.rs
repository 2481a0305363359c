//! Talking to SLURM: sbatch, squeue (what is still queued), sacct (job states).

use super::*;

/// Array tasks of `jobs` that SLURM still has queued or running (`squeue`), as run
/// directories with the job that holds them.
pub(crate) fn queued_runs(jobs: &JobsFile) -> BTreeMap<PathBuf, String> {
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

/// `sbatch --parsable [--dependency=DEP] SCRIPT`; the job id.
pub(crate) fn sbatch(script: &Path, dependency: Option<&str>) -> Result<String> {
    let mut cmd = Command::new("sbatch");
    cmd.arg("--parsable");
    if let Some(dep) = dependency {
        cmd.arg(format!("--dependency={dep}"));
    }
    let out = cmd
        .arg(script)
        .output()
        .doing(|| format!("running sbatch {}", script.display()))?;
    if !out.status.success() {
        return Err(SimulationError::Invalid(format!(
            "sbatch {} failed: {}",
            script.display(),
            String::from_utf8_lossy(&out.stderr).trim()
        )));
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
        return Err(SimulationError::Invalid(format!(
            "sbatch {} printed no job id ({:?})",
            script.display(),
            text.trim()
        )));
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
pub fn format_job_states(root: &Path) -> Result<String> {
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

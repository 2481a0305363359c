//! The job store `ROOT/slurm/jobs.json`: every submitted job with its tasks and runs.

use super::*;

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

pub fn read_jobs(root: &Path) -> Result<JobsFile> {
    let path = jobs_path(root);
    if !path.is_file() {
        return Ok(JobsFile::default());
    }
    let text = fs::read_to_string(&path).doing(|| format!("reading {}", path.display()))?;
    serde_json::from_str(&text).doing(|| format!("parsing {}", path.display()))
}

pub(crate) fn append_job(root: &Path, record: JobRecord) -> Result<()> {
    let mut jobs = read_jobs(root)?;
    jobs.jobs.push(record);
    let path = jobs_path(root);
    let tmp = path.with_extension("json.tmp");
    let json =
        serde_json::to_string_pretty(&jobs).doing(|| format!("encoding {}", path.display()))?;
    fs::write(&tmp, json + "\n").doing(|| format!("writing {}", tmp.display()))?;
    fs::rename(&tmp, &path).doing(|| format!("writing {}", path.display()))
}

pub(crate) fn unix_now() -> u64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_secs())
        .unwrap_or(0)
}

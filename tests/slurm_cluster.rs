//! `shearperc sweep` against a real SLURM (Debian's slurm-wlm 22.05 and munge): the test
//! installs them when missing (scripts/setup-slurm.sh), starts munged, slurmctld and
//! slurmd on this machine with a configuration in a temporary directory
//! (scripts/slurm-local-cluster.sh: one node with 4 CPUs on 2 cores), runs a tiny
//! sweep with the defaults a user gets, submits it again while it runs (twice at once,
//! and the script by hand), waits, and checks every run, the job records, the logs,
//! the analysis and merge jobs' order; then a task told its walltime is near requeues
//! itself and resumes; finally the daemons it started are gone.

mod common;

use shearperc::simulation::deck::RunDescription;
use shearperc::simulation::frames::frame_timesteps;
use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

/// The grid: two serial runs at N = 256 and two two-rank runs at N = 64 (srun with the
/// MPI plugin the default launcher picks); the prologue makes idle Open MPI ranks yield,
/// as 4 CPUs are 2 cores here.
const GRID: &str = r#"{
  "root": "runs",
  "n_particles": [64, 256],
  "rates": [1e-3],
  "realizations": 2,
  "strain_discard": 1.0,
  "strain_between": 0.5,
  "configs": 4,
  "gzip": false,
  "ranks": {"64": 2},
  "prologue": ["echo \"prologue ran with $(command -v lmp)\"", "export OMPI_MCA_mpi_yield_when_idle=1"]
}"#;

fn repo() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// The daemons of one test cluster; stopped (exactly those) on drop.
struct Cluster {
    dir: PathBuf,
    conf: PathBuf,
    stopped: bool,
}

impl Cluster {
    fn start(dir: &Path) -> Cluster {
        let out = Command::new("bash")
            .arg(repo().join("scripts/slurm-local-cluster.sh"))
            .arg("start")
            .arg(dir)
            .output()
            .expect("bash runs");
        assert!(
            out.status.success(),
            "the test cluster did not start: {}{}\n{}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr),
            logs_of(dir)
        );
        Cluster {
            dir: dir.to_path_buf(),
            conf: dir.join("slurm.conf"),
            stopped: false,
        }
    }

    fn pids(&self) -> Vec<u32> {
        ["munged", "slurmctld", "slurmd"]
            .iter()
            .filter_map(|d| fs::read_to_string(self.dir.join(format!("{d}.pid"))).ok())
            .filter_map(|p| p.trim().parse().ok())
            .collect()
    }

    fn stop(&mut self) {
        if !self.stopped {
            let _ = Command::new("bash")
                .arg(repo().join("scripts/slurm-local-cluster.sh"))
                .arg("stop")
                .arg(&self.dir)
                .status();
            self.stopped = true;
        }
    }

    /// A command with this cluster's SLURM_CONF.
    fn command(&self, program: impl AsRef<std::ffi::OsStr>) -> Command {
        let mut cmd = Command::new(program);
        cmd.env("SLURM_CONF", &self.conf);
        cmd
    }
}

impl Drop for Cluster {
    fn drop(&mut self) {
        self.stop();
    }
}

fn logs_of(dir: &Path) -> String {
    ["munged.log", "slurmctld.log", "slurmd.log"]
        .iter()
        .map(|f| {
            let text = fs::read_to_string(dir.join(f)).unwrap_or_default();
            let tail: Vec<&str> = text.lines().rev().take(40).collect();
            format!(
                "--- {f}\n{}",
                tail.into_iter().rev().collect::<Vec<_>>().join("\n")
            )
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// A run directory's files, for a failure message: which of DONE, the lock and the
/// dumps exist.
fn run_state(dir: &Path) -> String {
    let mut names: Vec<String> = fs::read_dir(dir)
        .map(|entries| {
            entries
                .filter_map(|e| e.ok())
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .collect()
        })
        .unwrap_or_default();
    names.sort();
    names.join(" ")
}

/// Every SLURM task's output (each a few lines), for a failure message.
fn task_logs(dir: &Path) -> String {
    let mut paths: Vec<PathBuf> = fs::read_dir(dir)
        .map(|entries| entries.filter_map(|e| e.ok()).map(|e| e.path()).collect())
        .unwrap_or_default();
    paths.sort();
    paths
        .iter()
        .map(|p| {
            format!(
                "--- {}\n{}",
                p.display(),
                fs::read_to_string(p).unwrap_or_default()
            )
        })
        .collect::<Vec<_>>()
        .join("\n")
}

fn text(out: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    )
}

/// `scontrol show job -o ID`: one map of fields per job or array task.
fn job_fields(cluster: &Cluster, id: &str) -> Vec<BTreeMap<String, String>> {
    let out = cluster
        .command("scontrol")
        .args(["show", "job", "-o", id])
        .output()
        .unwrap();
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(|line| {
            line.split_whitespace()
                .filter_map(|w| w.split_once('='))
                .map(|(k, v)| (k.to_string(), v.to_string()))
                .collect()
        })
        .collect()
}

fn pid_alive(pid: u32) -> bool {
    Path::new(&format!("/proc/{pid}")).exists()
        && !fs::read_to_string(format!("/proc/{pid}/stat"))
            .map(|s| s.contains(") Z "))
            .unwrap_or(true)
}

#[test]
fn a_sweep_on_a_real_slurm_submitted_twice_gives_every_run_its_planned_frames() {
    common::require_lmp();
    let setup = Command::new("bash")
        .arg(repo().join("scripts/setup-slurm.sh"))
        .output()
        .expect("bash runs");
    assert!(
        setup.status.success(),
        "scripts/setup-slurm.sh: {}",
        text(&setup)
    );
    let started = Instant::now();
    // under /tmp: munge's socket path must stay short
    let tmp = tempfile::Builder::new()
        .prefix("shearperc-slurm-")
        .tempdir_in("/tmp")
        .unwrap();
    let mut cluster = Cluster::start(&tmp.path().join("cluster"));
    let daemons = cluster.pids();
    assert_eq!(daemons.len(), 3, "munged, slurmctld and slurmd recorded");
    let work = tmp.path().join("work");
    fs::create_dir(&work).unwrap();
    fs::write(work.join("grid.json"), GRID).unwrap();
    let shearperc = env!("CARGO_BIN_EXE_shearperc");
    let sweep = |args: &[&str]| {
        cluster
            .command(shearperc)
            .arg("sweep")
            .args(["--grid", "grid.json"])
            .args(args)
            .current_dir(&work)
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .expect("shearperc runs")
    };

    let scontrol = |args: &[&str]| {
        let out = cluster.command("scontrol").args(args).output().unwrap();
        assert!(out.status.success(), "scontrol {args:?}: {}", text(&out));
    };
    // the partition takes jobs but starts none until the by-hand duplicate below is
    // queued and the original N = 256 tasks are set to run one at a time: else the
    // scheduler may start and end them before the test watches for their locks
    scontrol(&["update", "PartitionName=debug", "State=DOWN"]);

    // the defaults a user gets (sbatch on PATH: SLURM), submitted twice at once
    let first = sweep(&[]);
    let second = sweep(&[]);
    let (first, second) = (
        first.wait_with_output().unwrap(),
        second.wait_with_output().unwrap(),
    );
    assert!(first.status.success(), "{}", text(&first));
    assert!(second.status.success(), "{}", text(&second));
    let submissions = format!("{}\n{}", text(&first), text(&second));
    assert!(
        submissions.contains("srun --mpi=pmix"),
        "Open MPI lmp, SLURM with pmix: the 2-rank group uses srun --mpi=pmix\n{submissions}"
    );
    // and the script once more by hand, as a user resubmitting after a time-out would:
    // each duplicate task is held until the original task of its run holds the run's
    // lock, which is then kept (the original suspended) until the duplicate has met it
    let root = work.join("runs");
    let script = root.join("slurm/N256_rate1e-3.sbatch");
    let by_hand = cluster
        .command("sbatch")
        .args(["--parsable", "--hold"])
        .arg(&script)
        .current_dir(&work)
        .output()
        .unwrap();
    assert!(by_hand.status.success(), "{}", text(&by_hand));
    let duplicate_id = String::from_utf8_lossy(&by_hand.stdout).trim().to_string();
    let jobs: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(root.join("slurm/jobs.json")).unwrap()).unwrap();
    let original_id = jobs["jobs"]
        .as_array()
        .unwrap()
        .iter()
        .find(|j| j["name"] == "N256_rate1e-3")
        .unwrap()["job_id"]
        .as_str()
        .unwrap()
        .to_string();
    // the originals' r01 waits for r00's turn to end: one run at a time, so the test
    // sees each lock however the scheduler places the tasks
    scontrol(&["hold", &format!("{original_id}_1")]);
    scontrol(&["update", "PartitionName=debug", "State=UP"]);
    for k in 0..2u64 {
        let run = root.join(format!("N256/rate1e-3/r0{k}"));
        let (original, duplicate) = (format!("{original_id}_{k}"), format!("{duplicate_id}_{k}"));
        if k == 1 {
            scontrol(&["release", &original]);
        }
        while shearperc::simulation::runner::lock_holder(&run).is_none() {
            assert!(
                started.elapsed() < Duration::from_secs(240),
                "the original N = 256 task {original} never took its lock ({})\n{}\n{}",
                run_state(&run),
                logs_of(&cluster.dir),
                task_logs(&root.join("slurm/logs"))
            );
            std::thread::sleep(Duration::from_millis(50));
        }
        scontrol(&["suspend", &original]);
        scontrol(&["release", &duplicate]);
        loop {
            let tasks = job_fields(&cluster, &duplicate);
            if tasks.len() == 1 && ["FAILED", "COMPLETED"].contains(&tasks[0]["JobState"].as_str())
            {
                assert_eq!(
                    tasks[0]["JobState"], "FAILED",
                    "a duplicate task did nothing, and says so in its exit status: {tasks:?}"
                );
                break;
            }
            assert!(
                started.elapsed() < Duration::from_secs(300),
                "the duplicate task {duplicate} did not end: {tasks:?}"
            );
            std::thread::sleep(Duration::from_millis(200));
        }
        scontrol(&["resume", &original]);
    }

    // wait for the queue to drain (the merge job is last)
    wait_for_empty_queue(&cluster, started);

    // every run: DONE, exactly the planned frames, timesteps strictly increasing
    let runs = [
        "N64/rate1e-3/r00",
        "N64/rate1e-3/r01",
        "N256/rate1e-3/r00",
        "N256/rate1e-3/r01",
    ];
    for run in runs {
        let dir = root.join(run);
        assert!(dir.join("DONE").is_file(), "{run} is DONE");
        let description: RunDescription =
            serde_json::from_str(&fs::read_to_string(dir.join("run.json")).unwrap()).unwrap();
        let planned: Vec<u64> = description.plan.frame_steps().collect();
        assert_eq!(planned.len(), 4);
        for dump in ["atoms.dump", "pairs.dump"] {
            let steps = frame_timesteps(&dir.join(dump)).unwrap();
            assert_eq!(steps, planned, "{run}/{dump}: exactly the planned frames");
            assert!(steps.windows(2).all(|w| w[0] < w[1]));
        }
        let log = fs::read_to_string(dir.join("log.lammps")).unwrap();
        assert!(
            !log.contains("WARNING: Shell command"),
            "{run}: no mv/mkdir warnings"
        );
        if run.starts_with("N64") {
            assert!(log.contains("with 2 MPI tasks"), "{run} ran on 2 ranks");
        }
    }
    let check = Command::new(shearperc)
        .arg("check")
        .arg(&root)
        .output()
        .unwrap();
    assert!(
        text(&check)
            .contains("4 runs: 4 done, 0 pruned, 0 running, 0 partial, 0 planned, 0 corrupt"),
        "{}",
        text(&check)
    );

    // jobs.json: per group a simulation and an analysis array, then a merge job; the
    // second submission found everything queued or running and submitted nothing
    let jobs: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(root.join("slurm/jobs.json")).unwrap()).unwrap();
    let jobs = jobs["jobs"].as_array().unwrap().clone();
    let kinds: Vec<&str> = jobs.iter().map(|j| j["kind"].as_str().unwrap()).collect();
    assert_eq!(
        kinds,
        ["simulation", "analysis", "simulation", "analysis", "merge"],
        "the second submission waited for the first and submitted nothing"
    );
    assert!(
        submissions.contains("4 runs already queued or running, not submitted again"),
        "{submissions}"
    );
    // logs named NAME_%A_%a: the duplicate's tasks have logs of their own
    let logs = root.join("slurm/logs");
    let log_names: Vec<String> = fs::read_dir(&logs)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
        .collect();
    for task in 0..2 {
        let name = format!("N256_rate1e-3_{duplicate_id}_{task}.out");
        let log = fs::read_to_string(logs.join(&name))
            .unwrap_or_else(|_| panic!("{name} in {log_names:?}"));
        assert!(
            log.contains("being run by pid") && log.contains(&format!("array task {original_id}_")),
            "the duplicate task exits at once, naming the task that holds the run: {log}"
        );
    }
    let all_logs: String = log_names
        .iter()
        .map(|n| fs::read_to_string(logs.join(n)).unwrap())
        .collect();
    assert!(
        all_logs.matches("prologue ran with").count() >= 9,
        "the grid's prologue runs in every job: {all_logs}"
    );

    // the analysis tasks started after their simulation tasks ended, the merge after all
    let time = |fields: &BTreeMap<String, String>, key: &str| fields[key].clone();
    let first_submission = &jobs[..5];
    let mut analysis_ends = Vec::new();
    for pair in first_submission[..4].chunks(2) {
        let (sim, ana) = (&pair[0], &pair[1]);
        let sim_id = sim["job_id"].as_str().unwrap();
        assert_eq!(
            ana["dependency"].as_str().unwrap(),
            format!("aftercorr:{sim_id}")
        );
        let sims = job_fields(&cluster, sim_id);
        let anas = job_fields(&cluster, ana["job_id"].as_str().unwrap());
        assert_eq!(anas.len(), 2, "two analysis tasks: {anas:?}");
        for a in &anas {
            assert_eq!(a["JobState"], "COMPLETED", "{a:?}");
            let s = sims
                .iter()
                .find(|s| s["ArrayTaskId"] == a["ArrayTaskId"])
                .unwrap();
            assert_eq!(s["JobState"], "COMPLETED", "{s:?}");
            assert!(
                time(a, "StartTime") >= time(s, "EndTime"),
                "analysis task {} after its simulation task",
                a["ArrayTaskId"]
            );
            analysis_ends.push(time(a, "EndTime"));
        }
    }
    let merge = &first_submission[4];
    assert!(merge["dependency"]
        .as_str()
        .unwrap()
        .starts_with("afterok:"));
    let merge_fields = job_fields(&cluster, merge["job_id"].as_str().unwrap());
    assert_eq!(merge_fields[0]["JobState"], "COMPLETED", "{merge_fields:?}");
    assert!(analysis_ends
        .iter()
        .all(|end| time(&merge_fields[0], "StartTime") >= *end));
    assert!(
        root.join("analysis/curves.csv").is_file(),
        "the merge job wrote ROOT/analysis"
    );
    let analyzer = Path::new(shearperc).with_file_name("shearperc-analyze");
    let help = Command::new(&analyzer).arg("--help").output().unwrap();
    assert!(String::from_utf8_lossy(&help.stdout).contains("--partial"));
    for run in runs {
        assert!(
            root.join(run).join("analysis.partial.h5").is_file(),
            "{run}: the analysis task wrote its partial result"
        );
    }
    // The merge used the partials (their grid), not a second sweep of the dumps.
    let summary: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(root.join("analysis/summary.json")).unwrap())
            .unwrap();
    assert_eq!(summary["threshold_source"], "given", "{summary}");
    assert_eq!(summary["threshold_unit"], "mean-force", "{summary}");
    assert_eq!(summary["runs"].as_array().unwrap().len(), runs.len());

    // --status reads the scheduler; resubmitting a finished sweep submits nothing
    let status = cluster
        .command(shearperc)
        .args(["sweep", "--grid", "grid.json", "--status"])
        .current_dir(&work)
        .output()
        .unwrap();
    assert!(
        status.status.success() && text(&status).contains("COMPLETED"),
        "{}",
        text(&status)
    );
    let again = sweep(&[]).wait_with_output().unwrap();
    assert!(
        again.status.success() && text(&again).contains("4 done, 0 to run"),
        "{}",
        text(&again)
    );

    requeue_phase(&cluster, &work, started);

    cluster.stop();
    let deadline = Instant::now() + Duration::from_secs(15);
    while daemons.iter().any(|&p| pid_alive(p)) && Instant::now() < deadline {
        std::thread::sleep(Duration::from_millis(100));
    }
    assert!(
        daemons.iter().all(|&p| !pid_alive(p)),
        "the daemons this test started are stopped"
    );
    eprintln!(
        "real-SLURM sweep test: {:.0} s",
        started.elapsed().as_secs_f64()
    );
}

/// A task (submitted with SBATCH_EXPORT=NONE) told that its walltime is near (the USR1
/// that `--signal=B:USR1@300` sends, here sent by hand) requeues itself, and the requeued task resumes the run from its
/// restart file to exactly its planned frames; its analysis task waits for it.
fn requeue_phase(cluster: &Cluster, work: &Path, started: Instant) {
    let grid = r#"{"root": "requeued", "n_particles": [128], "rates": [1e-3], "realizations": 1,
                   "strain_discard": 1.0, "strain_between": 2.0, "configs": 6, "gzip": false,
                   "restart_every": 1}"#;
    fs::write(work.join("requeue.json"), grid).unwrap();
    // submitted as at sites that start jobs without the submitter's environment
    let out = cluster
        .command(env!("CARGO_BIN_EXE_shearperc"))
        .args(["sweep", "--grid", "requeue.json"])
        .env("SBATCH_EXPORT", "NONE")
        .current_dir(work)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", text(&out));
    let root = work.join("requeued");
    let run = root.join("N128/rate1e-3/r00");
    let jobs: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(root.join("slurm/jobs.json")).unwrap()).unwrap();
    let sim_id = jobs["jobs"][0]["job_id"].as_str().unwrap().to_string();
    let ana_id = jobs["jobs"][1]["job_id"].as_str().unwrap().to_string();
    while !run.join("frames").exists() {
        assert!(
            !run.join("DONE").exists(),
            "the run ended before it could be signalled"
        );
        assert!(started.elapsed() < Duration::from_secs(400), "no frames");
        std::thread::sleep(Duration::from_millis(20));
    }
    let signal = cluster
        .command("scancel")
        .args(["--signal=USR1", "--batch", &format!("{sim_id}_0")])
        .output()
        .unwrap();
    assert!(signal.status.success(), "{}", text(&signal));
    wait_for_empty_queue(cluster, started);
    let task = &job_fields(cluster, &sim_id)[0];
    assert_eq!(
        (task["JobState"].as_str(), task["Restarts"].as_str()),
        ("COMPLETED", "1"),
        "{task:?}"
    );
    let log =
        fs::read_to_string(root.join(format!("slurm/logs/N128_rate1e-3_{sim_id}_0.out"))).unwrap();
    assert!(
        log.contains("requeueing task")
            && log.contains("DUE TO JOB REQUEUE")
            && log.contains("DONE written"),
        "one log for both segments (--open-mode=append): {log}"
    );
    let description: RunDescription =
        serde_json::from_str(&fs::read_to_string(run.join("run.json")).unwrap()).unwrap();
    for dump in ["atoms.dump", "pairs.dump"] {
        assert_eq!(
            frame_timesteps(&run.join(dump)).unwrap(),
            description.plan.frame_steps().collect::<Vec<_>>()
        );
    }
    let lammps_log = fs::read_to_string(run.join("log.lammps")).unwrap();
    assert!(
        lammps_log.contains("Reading restart file"),
        "the requeued task resumed"
    );
    let analysis = &job_fields(cluster, &ana_id)[0];
    assert_eq!(analysis["JobState"], "COMPLETED");
    assert!(
        analysis["StartTime"] >= task["EndTime"],
        "{analysis:?} {task:?}"
    );
}

fn wait_for_empty_queue(cluster: &Cluster, started: Instant) {
    loop {
        let out = cluster
            .command("squeue")
            .args(["-h", "-o", "%i %T %r"])
            .output()
            .unwrap();
        let queue = String::from_utf8_lossy(&out.stdout).to_string();
        if out.status.success() && queue.trim().is_empty() {
            return;
        }
        assert!(
            started.elapsed() < Duration::from_secs(420),
            "queue not empty after 7 minutes:\n{queue}\n{}",
            logs_of(&cluster.dir)
        );
        std::thread::sleep(Duration::from_millis(500));
    }
}

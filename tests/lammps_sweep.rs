//! `shearperc sweep` end to end: the SLURM path with a fake `sbatch` on PATH (the
//! scripts' content and the submissions are checked, nothing is run; the real
//! scheduler is tests/slurm_cluster.rs), and the local path with real LAMMPS.

mod common;

use std::fs;
use std::os::unix::fs::PermissionsExt;
use std::path::Path;
use std::process::Output;

const GRID: &str = r#"{
  "root": "unused",
  "n_particles": [64],
  "rates": [1e-3, 5e-4],
  "realizations": 2,
  "strain_discard": 0.01,
  "strain_between": 0.01,
  "configs": 2,
  "gzip": false
}"#;

fn sweep(cwd: &Path, path_prefix: Option<&Path>, args: &[&str]) -> Output {
    let mut cmd = common::shearperc();
    cmd.arg("sweep").args(args).current_dir(cwd);
    if let Some(prefix) = path_prefix {
        let path = std::env::var("PATH").unwrap_or_default();
        cmd.env("PATH", format!("{}:{path}", prefix.display()));
    }
    cmd.output().expect("shearperc runs")
}

fn text(out: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    )
}

/// A stand-in `shearperc-analyze` that has `--partial` (as the lead's will): records its
/// arguments in `calls`, one line per call.
fn fake_analyzer(dir: &Path, calls: &Path) -> std::path::PathBuf {
    let path = dir.join("fake-analyze");
    fs::write(
        &path,
        format!(
            "#!/bin/sh\nif [ \"$1\" = --help ]; then echo '  --partial FILE'; exit 0; fi\necho \"$@\" >> {}\n",
            calls.display()
        ),
    )
    .unwrap();
    fs::set_permissions(&path, fs::Permissions::from_mode(0o755)).unwrap();
    path
}

#[test]
fn with_sbatch_on_path_the_sweep_writes_and_submits_one_array_per_group() {
    let tmp = tempfile::tempdir().unwrap();
    let bin = tmp.path().join("fakebin");
    fs::create_dir(&bin).unwrap();
    let calls = tmp.path().join("sbatch-calls.txt");
    let sbatch = bin.join("sbatch");
    // a fake sbatch: records its arguments, answers like `sbatch --parsable`
    fs::write(
        &sbatch,
        format!(
            "#!/bin/sh\necho \"$@\" >> {}\necho \"$(wc -l < {})\"\n",
            calls.display(),
            calls.display()
        ),
    )
    .unwrap();
    fs::set_permissions(&sbatch, fs::Permissions::from_mode(0o755)).unwrap();
    fs::write(
        tmp.path().join("grid.json"),
        GRID.replace(
            "\"gzip\": false",
            "\"gzip\": false, \"prologue\": [\"module load lammps\"], \"analysis\": [\"--threshold-unit\", \"mean-force\"]",
        ),
    )
    .unwrap();

    let out = sweep(
        tmp.path(),
        Some(&bin),
        &[
            "--grid",
            "grid.json",
            "--root",
            "runs",
            "--ranks",
            "4",
            "--sbatch-option",
            "--partition=long",
            "--sbatch-option=--qos=normal",
        ],
    );
    assert!(out.status.success(), "{}", text(&out));
    let submitted = fs::read_to_string(&calls).unwrap();
    let lines: Vec<&str> = submitted.lines().collect();
    assert_eq!(
        lines.len(),
        5,
        "per (N, rate) a simulation and an analysis array, then one merge: {submitted}"
    );
    assert!(
        lines[0].starts_with("--parsable ") && lines[0].ends_with("runs/slurm/N64_rate1e-3.sbatch")
    );
    assert!(
        lines[1].contains("--dependency=aftercorr:1 ")
            && lines[1].ends_with("analysis-N64_rate1e-3.sbatch")
    );
    assert!(lines[3].contains("--dependency=aftercorr:3 "));
    assert!(lines[4].contains("--dependency=afterok:2:4 ") && lines[4].ends_with("merge.sbatch"));
    let script_path = tmp.path().join("runs/slurm/N64_rate1e-3.sbatch");
    let script = fs::read_to_string(&script_path).unwrap();
    let root = tmp.path().join("runs");
    let logs = root.join("slurm/logs");
    for needle in [
        "#!/bin/bash".to_string(),
        "#SBATCH --array=0,1".to_string(),
        "#SBATCH --ntasks=4".to_string(),
        "#SBATCH --time=0-00:1".to_string(), // ten minutes plus seconds of estimated work
        "#SBATCH --job-name=shearperc-N64_rate1e-3".to_string(),
        format!("#SBATCH --output={}/N64_rate1e-3_%A_%a.out", logs.display()),
        "#SBATCH --partition=long".to_string(),
        "#SBATCH --qos=normal".to_string(),
        "#SBATCH --signal=B:USR1@300".to_string(),
        "module load lammps".to_string(),
        format!("  [0]={}", root.join("N64/rate1e-3/r00").display()),
        format!("  [1]={}", root.join("N64/rate1e-3/r01").display()),
        "run \"$run\" --lmp /".to_string(),
        // Open MPI lmp, no srun here: mpirun with the --mpirun flags
        "--ranks 4 --launcher mpirun --mpirun 'mpirun --allow-run-as-root'".to_string(),
        "scontrol requeue \"$SLURM_JOB_ID\"".to_string(),
    ] {
        assert!(
            script.contains(&needle),
            "script lacks {needle:?}:\n{script}"
        );
    }
    let analysis = fs::read_to_string(root.join("slurm/analysis-N64_rate1e-3.sbatch")).unwrap();
    assert!(
        analysis.contains("--partial \"$run/analysis.partial.h5\" --threshold-unit mean-force"),
        "{analysis}"
    );
    // the dumps are kept unless asked: no prune in the analysis task
    assert!(!analysis.contains(" prune "), "{analysis}");
    let merge = fs::read_to_string(root.join("slurm/merge.sbatch")).unwrap();
    assert!(
        merge.contains(&format!(
            "{} --out {}",
            root.display(),
            root.join("analysis").display()
        )),
        "{merge}"
    );
    let jobs: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(root.join("slurm/jobs.json")).unwrap()).unwrap();
    let kinds: Vec<&str> = jobs["jobs"]
        .as_array()
        .unwrap()
        .iter()
        .map(|j| j["kind"].as_str().unwrap())
        .collect();
    assert_eq!(
        kinds,
        ["simulation", "analysis", "simulation", "analysis", "merge"]
    );
    assert_eq!(jobs["jobs"][0]["job_id"], "1");
    assert!(
        root.join("N64/rate5e-4/r01/in.lmp").is_file(),
        "decks written for every run"
    );

    // a finished run drops out of its array; --only submits a subset
    fs::write(root.join("N64/rate1e-3/r01/DONE"), "").unwrap();
    let out = sweep(
        tmp.path(),
        Some(&bin),
        &[
            "--grid",
            "grid.json",
            "--root",
            "runs",
            "--only",
            "N=64,rate=1e-3",
        ],
    );
    assert!(out.status.success(), "{}", text(&out));
    assert!(
        text(&out).contains("2 runs, 1 done, 1 to run"),
        "{}",
        text(&out)
    );
    let script = fs::read_to_string(&script_path).unwrap();
    assert!(script.contains("#SBATCH --array=0\n"), "{script}");
    assert!(script.contains("--ranks 1 --launcher direct"), "{script}");
    // with an analyzer that writes partials, a DONE run without one gets an analysis
    // task that waits for nothing, and the merge waits for it too
    let analyzer = fake_analyzer(tmp.path(), &tmp.path().join("unused.txt"));
    let before = fs::read_to_string(&calls).unwrap().lines().count();
    let out = sweep(
        tmp.path(),
        Some(&bin),
        &[
            "--grid",
            "grid.json",
            "--root",
            "runs",
            "--only",
            "N=64,rate=1e-3",
            "--analyzer",
            analyzer.to_str().unwrap(),
        ],
    );
    assert!(out.status.success(), "{}", text(&out));
    let submitted = fs::read_to_string(&calls).unwrap();
    let new: Vec<&str> = submitted.lines().skip(before).collect();
    assert_eq!(new.len(), 4, "{new:?}");
    assert!(new[2].ends_with("reanalysis-N64_rate1e-3.sbatch") && !new[2].contains("--dependency"));
    let reanalysis = fs::read_to_string(root.join("slurm/reanalysis-N64_rate1e-3.sbatch")).unwrap();
    assert!(reanalysis.contains("#SBATCH --array=1\n"), "{reanalysis}");
    assert!(
        reanalysis.contains(&analyzer.display().to_string()),
        "{reanalysis}"
    );
    let (ana, reana) = (before + 2, before + 3);
    assert!(
        new[3].contains(&format!("--dependency=afterok:{ana}:{reana} ")),
        "{new:?}"
    );
    // an explicit srun that cannot start this lmp is refused before anything is submitted
    let before = fs::read_to_string(&calls).unwrap().lines().count();
    let out = sweep(
        tmp.path(),
        Some(&bin),
        &[
            "--grid",
            "grid.json",
            "--root",
            "runs",
            "--ranks",
            "2",
            "--slurm-launcher",
            "srun",
        ],
    );
    assert!(
        !out.status.success() && text(&out).contains("libpmix-dev"),
        "{}",
        text(&out)
    );
    assert_eq!(fs::read_to_string(&calls).unwrap().lines().count(), before);
    // --dry-run writes every script and submits nothing
    fs::remove_file(root.join("slurm/merge.sbatch")).unwrap();
    let out = sweep(
        tmp.path(),
        Some(&bin),
        &["--grid", "grid.json", "--root", "runs", "--dry-run"],
    );
    assert!(out.status.success(), "{}", text(&out));
    assert!(root.join("slurm/merge.sbatch").is_file(), "{}", text(&out));
    assert_eq!(fs::read_to_string(&calls).unwrap().lines().count(), before);
    // above the core-hour threshold nothing is submitted without --yes
    let out = sweep(
        tmp.path(),
        Some(&bin),
        &[
            "--grid",
            "grid.json",
            "--root",
            "runs",
            "--confirm-above-core-hours",
            "0",
        ],
    );
    assert!(
        !out.status.success() && text(&out).contains("core-hours") && text(&out).contains("--yes"),
        "{}",
        text(&out)
    );
    assert_eq!(fs::read_to_string(&calls).unwrap().lines().count(), before);
}

#[test]
fn local_sweep_runs_everything_once_and_refuses_a_changed_grid() {
    common::require_lmp();
    let tmp = tempfile::tempdir().unwrap();
    fs::write(tmp.path().join("grid.json"), GRID).unwrap();
    let analyses = tmp.path().join("analyses.txt");
    let analyzer = fake_analyzer(tmp.path(), &analyses);
    let args = [
        "--grid",
        "grid.json",
        "--root",
        "runs",
        "--scheduler",
        "local",
        "--jobs",
        "2",
        "--analyzer",
        analyzer.to_str().unwrap(),
    ];
    let out = sweep(tmp.path(), None, &args);
    assert!(out.status.success(), "{}", text(&out));
    // with an analyzer that writes partials: each finished run, then the merge
    let calls = fs::read_to_string(&analyses).unwrap();
    let lines: Vec<&str> = calls.lines().collect();
    assert_eq!(lines.len(), 5, "{calls}");
    // (the sweep file names no grid, so the default mean-force grid is passed)
    assert!(
        lines[..4].iter().all(|l| l.contains(" --partial ")
            && l.contains("analysis.partial.h5 ")
            && l.ends_with("--threshold-unit mean-force --thresholds lin:0.8:2.2:141")),
        "{calls}"
    );
    assert!(lines[4].contains("runs --out runs/analysis "), "{calls}");
    for run in [
        "N64/rate1e-3/r00",
        "N64/rate1e-3/r01",
        "N64/rate5e-4/r00",
        "N64/rate5e-4/r01",
    ] {
        let dir = tmp.path().join("runs").join(run);
        assert!(
            dir.join("DONE").is_file() && dir.join("atoms.dump").is_file(),
            "{run} finished"
        );
    }
    let again = sweep(tmp.path(), None, &args);
    assert!(
        again.status.success() && text(&again).contains("4 done, 0 to run"),
        "{}",
        text(&again)
    );
    fs::write(
        tmp.path().join("grid.json"),
        GRID.replace("\"configs\": 2", "\"configs\": 3"),
    )
    .unwrap();
    let changed = sweep(tmp.path(), None, &args);
    assert!(
        !changed.status.success() && text(&changed).contains("other parameters"),
        "{}",
        text(&changed)
    );
}

/// `--delete-dumps`, with the real analyzer and real LAMMPS: each run's partial is
/// written, verified and its dumps deleted; the merge runs on the partials alone; the
/// SLURM analysis task does the same (its script, with a fake sbatch).
#[test]
fn delete_dumps_keeps_the_partials_and_the_merge() {
    common::require_lmp();
    let tmp = tempfile::tempdir().unwrap();
    fs::write(
        tmp.path().join("grid.json"),
        GRID.replace("\"rates\": [1e-3, 5e-4]", "\"rates\": [1e-3]")
            .replace("\"configs\": 2", "\"configs\": 4"),
    )
    .unwrap();
    let analyzer = env!("CARGO_BIN_EXE_shearperc-analyze");
    let args = [
        "--grid",
        "grid.json",
        "--root",
        "runs",
        "--scheduler",
        "local",
        "--analyzer",
        analyzer,
        "--delete-dumps",
    ];
    let out = sweep(tmp.path(), None, &args);
    assert!(out.status.success(), "{}", text(&out));
    for run in ["N64/rate1e-3/r00", "N64/rate1e-3/r01"] {
        let dir = tmp.path().join("runs").join(run);
        assert!(dir.join("analysis.partial.h5").is_file(), "{run}");
        assert!(dir.join("DUMPS_DELETED").is_file(), "{run}");
        assert!(
            !dir.join("atoms.dump").exists() && !dir.join("pairs.dump").exists(),
            "{run}"
        );
    }
    let merged = tmp.path().join("runs/analysis/curves.csv");
    assert!(merged.is_file(), "{}", text(&out));
    let check = common::shearperc()
        .args(["check", "runs"])
        .current_dir(tmp.path())
        .output()
        .unwrap();
    assert!(
        text(&check).contains("2 runs: 0 done, 2 pruned"),
        "{}",
        text(&check)
    );
    // a second sweep finds both DONE and runs nothing
    let again = sweep(tmp.path(), None, &args);
    assert!(
        text(&again).contains("2 done, 0 to run"),
        "{}",
        text(&again)
    );

    // the SLURM analysis task: partial, then prune, only if the partial was written
    let bin = tmp.path().join("fakebin");
    fs::create_dir(&bin).unwrap();
    fs::write(bin.join("sbatch"), "#!/bin/sh\necho 1\n").unwrap();
    fs::set_permissions(bin.join("sbatch"), fs::Permissions::from_mode(0o755)).unwrap();
    let out = sweep(
        tmp.path(),
        Some(&bin),
        &[
            "--grid",
            "grid.json",
            "--root",
            "slurm-runs",
            "--dry-run",
            "--delete-dumps",
        ],
    );
    assert!(out.status.success(), "{}", text(&out));
    let script = fs::read_to_string(
        tmp.path()
            .join("slurm-runs/slurm/analysis-N64_rate1e-3.sbatch"),
    )
    .unwrap();
    assert!(
        script.contains("--partial \"$run/analysis.partial.h5\"")
            && script.contains(" || exit $?\n  exec ")
            && script.contains(" prune \"$run\""),
        "{script}"
    );
}

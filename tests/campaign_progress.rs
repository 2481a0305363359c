//! `scripts/campaign.sh` on a tiny grid of real LAMMPS runs (N = 64, 3 frames, two
//! realizations), run from start to end: every deck is written before the first run,
//! the whole campaign's ETA is printed at the start (from the speed table: nothing is
//! finished yet), after the first run (from the speed LAMMPS measured on it) and at the
//! end (nothing left), and each run's partials land in the results root.

mod common;

use std::process::Command;

#[test]
fn campaign_prints_the_whole_campaign_eta_after_every_run() {
    common::require_lmp();
    let tmp = tempfile::tempdir().unwrap();
    let runs = tmp.path().join("runs");
    let results = tmp.path().join("results");
    let grid = tmp.path().join("grid.json");
    std::fs::write(
        &grid,
        serde_json::json!({
            "runs_root": runs,
            "results_root": results,
            "phases": [{"rates": [1e-3], "n_particles": [64], "realizations": 2, "configs": 3}]
        })
        .to_string(),
    )
    .unwrap();
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let out = Command::new("bash")
        .arg(root.join("scripts/campaign.sh"))
        .args(["--grid", grid.to_str().unwrap(), "--jobs", "1"])
        .env("ANALYZE", env!("CARGO_BIN_EXE_shearperc-analyze"))
        .env("SHEARPERC", env!("CARGO_BIN_EXE_shearperc"))
        .current_dir(root)
        .output()
        .unwrap();
    let log = String::from_utf8_lossy(&out.stdout).to_string();
    assert!(
        out.status.success(),
        "{log}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let etas: Vec<&str> = log
        .lines()
        .filter(|l| l.contains("left") && l.starts_with("campaign: "))
        .collect();
    assert_eq!(etas.len(), 3, "{log}");
    assert!(
        etas[0].contains("2 run(s) left (0 running)") && etas[0].contains("serial speed table"),
        "{}",
        etas[0]
    );
    assert!(
        etas[1].contains("1 run(s) left (0 running)")
            && etas[1].contains("measured on 1 finished run(s) here")
            && etas[1].contains("ETA about"),
        "{}",
        etas[1]
    );
    assert!(
        etas[2].ends_with("6/6 frames written, nothing left to simulate"),
        "{}",
        etas[2]
    );
    // the first ETA came before any run was simulated, with both decks written
    let first_eta = log.find(etas[0]).unwrap();
    let first_run = log.find("simulated (").expect("a run simulated");
    assert!(first_eta < first_run, "{log}");
    for r in ["r00", "r01"] {
        let res = results.join("N64/rate1e-3").join(r);
        assert!(res.join("analysis.partial.h5").is_file(), "{r}: {log}");
    }
}

//! The decks on two LAMMPS builds (issue 31): Debian's (29 Sep 2021) and the current
//! stable from the Python package index (22 Jul 2025 update 4, installed by
//! `scripts/setup.sh --lammps current` into target/venv-lammps). The same deck runs
//! on both to the end, `shearperc run` checks their frames, and the physics agrees
//! within errors (not bytes: two builds integrate differently and the trajectories
//! part within a few strain units): each frame's mean contact force, coordination Z
//! and first spanning force f*, over frames after the start-up strain.

mod common;

use shearperc::frame::percolation::first_spanning_force;
use shearperc::frame::thresholds::ThresholdUnit;
use shearperc::read::dump::Run;
use shearperc::simulation::params::{Compression, RunParams};
use shearperc::simulation::runner::{run_dir, Launcher, RunOutcome};
use std::path::{Path, PathBuf};

fn current_lmp() -> Option<PathBuf> {
    common::project_tool(
        "venv-lammps/bin/lmp",
        |lmp| lmp.is_file(),
        "scripts/setup.sh --lammps current",
    )
}

/// Per frame: (mean force, Z, f*).
fn frame_physics(dir: &Path) -> Vec<(f64, f64, f64)> {
    let run = Run::open(dir).unwrap();
    let mut out = Vec::new();
    let mut frames = run.frames(None).unwrap();
    while let Some(frame) = frames.next().transpose().unwrap() {
        let (net, mean) = frame.network_in(ThresholdUnit::Force);
        let z = 2.0 * net.bonds.len() as f64 / frame.n_particles() as f64;
        out.push((mean, z, first_spanning_force(&net).unwrap_or(f64::NAN)));
    }
    out
}

/// Mean and its error over frames with the autocorrelation of the series.
fn mean_err(x: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let m = x.iter().sum::<f64>() / n;
    let var = x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (n - 1.0);
    let tau = shearperc::reduce::scaling::autocorrelation::integrated_autocorrelation_time(x);
    (m, (var * 2.0 * tau / n).sqrt())
}

#[test]
fn the_deck_runs_on_the_current_stable_with_the_same_physics() {
    common::require_lmp();
    let Some(current) = current_lmp() else { return };
    let tmp = tempfile::tempdir().unwrap();
    let params = RunParams {
        strain_discard: 0.5,
        configs: 80,
        compression: Compression::Gzip,
        ..RunParams::paper(512, 1e-3, 7)
    };
    let mut physics = Vec::new();
    for (name, lmp) in [
        ("debian", "lmp".to_string()),
        ("current", current.display().to_string()),
    ] {
        let dir = tmp.path().join(name);
        shearperc::simulation::deck::write_run_dir(&dir, &params, &lmp, false).unwrap();
        let launcher = Launcher {
            lmp: lmp.clone(),
            ..Launcher::default()
        };
        let outcome = run_dir(&dir, &launcher);
        assert!(
            matches!(outcome, Ok(RunOutcome::Finished)),
            "{name}: {outcome:?}\n{}",
            std::fs::read_to_string(dir.join("lmp.out")).unwrap_or_default()
        );
        assert!(
            dir.join("DONE").exists(),
            "{name}: frames checked, DONE written"
        );
        let log = std::fs::read_to_string(dir.join("log.lammps")).unwrap();
        assert!(!log.contains("WARNING"), "{name}: {log}");
        let p = frame_physics(&dir);
        assert_eq!(p.len(), 80, "{name}");
        physics.push(p);
    }
    let banner = |lmp: &str| {
        let o = std::process::Command::new(lmp).arg("-h").output().unwrap();
        String::from_utf8_lossy(&o.stdout)
            .lines()
            .find(|l| l.contains("Massively Parallel"))
            .unwrap_or("")
            .to_string()
    };
    assert!(banner("lmp").contains("29 Sep 2021"), "{}", banner("lmp"));
    assert!(banner(current.to_str().unwrap()).contains("22 Jul 2025"));
    for (k, what) in ["mean force", "Z", "first spanning force"]
        .iter()
        .enumerate()
    {
        let pick = |p: &[(f64, f64, f64)]| -> Vec<f64> {
            p.iter()
                .map(|f| [f.0, f.1, f.2][k])
                .filter(|v| v.is_finite())
                .collect()
        };
        let (a, ea) = mean_err(&pick(&physics[0]));
        let (b, eb) = mean_err(&pick(&physics[1]));
        let z = (a - b) / ea.hypot(eb);
        println!("{what}: Debian {a:.6} ± {ea:.2e}, current {b:.6} ± {eb:.2e}, {z:+.2} sigma");
        assert!(z.abs() < 4.0, "{what}: {a} ± {ea} against {b} ± {eb}");
        // and the comparison can fail: it would see a 10% shift
        assert!(
            0.1 * a > 4.0 * ea.hypot(eb),
            "{what}: errors too large to compare"
        );
    }
}

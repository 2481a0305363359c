//! A committed campaign run regenerates from its committed in.lmp with the same LAMMPS
//! build and one rank: the cheapest one (N = 2048, rate 1e-3), cut to its first
//! frames, gives exactly the per-frame observables its committed partial holds for
//! them (cluster sizes, wrapping, chi, first spanning forces, bond counts). The forces
//! themselves agree to ~1e-12 relative, not bit for bit: `fix deform` interpolates the
//! tilt over each `run` segment, so a run cut shorter rounds the tilt differently in
//! the last bits (the dumps differ in the 9th digit of a few fx, fy); the full deck,
//! with its own segments, is what reproduces the dumps exactly.

mod common;

use shearperc::reduce::runs::{analyze_run, SweepSettings};

use shearperc::output::partial;
use shearperc::read::dump::discover;
use std::path::Path;
use std::process::Command;

const FRAMES: usize = 4;

#[test]
fn cheapest_committed_run_regenerates_its_partial() {
    common::require_lmp();
    let committed =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("results/rate-law/N2048/rate1e-3/r00");
    let stored = partial::read(&committed.join("analysis.partial.h5")).unwrap();
    let deck = std::fs::read_to_string(committed.join("in.lmp")).unwrap();
    // The same deck, ending after FRAMES frames (the trajectory up to there is unchanged).
    let first = stored.result.timesteps[0];
    let step = stored.result.timesteps[1] - first;
    let last = first + step * (FRAMES as i64 - 1);
    let mut cut = String::new();
    for line in deck.lines() {
        let name = line.split_whitespace().nth(1);
        if line.starts_with("variable") && matches!(name, Some("last_frame" | "restart_every")) {
            cut.push_str(&format!("variable        {} equal {last}\n", name.unwrap()));
        } else {
            cut.push_str(line);
            cut.push('\n');
        }
    }
    assert!(
        cut.contains(&format!("last_frame equal {last}")),
        "the deck names last_frame"
    );
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("in.lmp"), cut).unwrap();
    std::fs::copy(committed.join("run.json"), dir.path().join("run.json")).unwrap();
    let out = Command::new("lmp")
        .args(["-log", "none", "-in", "in.lmp"])
        .current_dir(dir.path())
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stdout)
    );

    let runs = discover(&[dir.path().to_path_buf()]).unwrap();
    let pass = SweepSettings {
        max_frames: None,
        ..stored.options.settings.clone()
    }
    .pass(8);
    let again = analyze_run(
        &runs[0],
        stored.options.settings.pair_columns.as_ref(),
        &stored.thresholds(),
        &pass,
        &|_| {},
    )
    .unwrap();
    assert_eq!(again.timesteps, stored.result.timesteps[..FRAMES]);
    // Partials committed before chi_ns was measured lack it: compare what they hold.
    let again_frames: Vec<_> = again
        .frames
        .iter()
        .zip(&stored.result.frames)
        .map(|(a, s)| {
            let mut a = a.clone();
            if s.chi_ns_sum.is_empty() {
                a.chi_ns_sum.clear();
            }
            a
        })
        .collect();
    assert_eq!(again_frames, stored.result.frames[..FRAMES]);
    assert_eq!(
        again.first_spanning_force,
        stored.result.first_spanning_force[..FRAMES]
    );
    assert_eq!(again.bonds, stored.result.bonds[..FRAMES]);
    for (a, b) in again.mean_force.iter().zip(&stored.result.mean_force) {
        assert!((a - b).abs() <= 1e-11 * b.abs(), "mean force {a} vs {b}");
    }
}

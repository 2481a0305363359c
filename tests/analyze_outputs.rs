//! The analyzer's files hold what the fits and figures need, and read back equal.

mod common;

use shearperc::analyze::{analyze, AnalyzeOptions, Quiet};
use shearperc::output::results_h5;
use shearperc::read::dump::writer::{write_run, WriteOptions};
use shearperc::read::lattice::{lattice_frames, LatticeKind};

#[test]
fn results_h5_reads_back_what_the_analysis_computed() {
    let dir = tempfile::tempdir().unwrap();
    common::write_lattice_ensemble(dir.path(), &[(8, 1), (12, 2)], 2, 30, 1e-4);
    let out = dir.path().join("out");
    let options = AnalyzeOptions {
        inputs: vec![dir.path().to_path_buf()],
        out: out.clone(),
        per_frame: true,
        ..AnalyzeOptions::default()
    };
    let outcome = analyze(&options, &Quiet).unwrap();
    assert_eq!(outcome.groups.len(), 2);
    assert!(outcome.groups.iter().all(|g| g.runs.len() == 2));

    let h5 = out.join("results.h5");
    assert_eq!(results_h5::read_groups(&h5).unwrap(), outcome.groups);
    let critical = results_h5::read_critical(&h5).unwrap();
    assert_eq!(critical.len(), 2);
    for (c, o) in critical.iter().zip(&outcome.critical) {
        assert_eq!((c.f_c, c.m, c.frames), (o.f_c, o.m, o.frames));
        assert_eq!(c.g.len(), c.r.len());
        // The fit-free f_c (median first spanning force) sits near the exact 1/2.
        assert!((c.f_c - 0.5).abs() < 0.08, "f_c {}", c.f_c);
        // M lies between the largest spanning cluster mass and N.
        assert!(c.m >= c.largest_spanning && c.m <= c.key.n_particles as f64);
    }
    let snap = results_h5::read_snapshot(&h5).unwrap().expect("a snapshot");
    assert_eq!(snap.positions.len(), snap.key.n_particles);
    assert!(snap.thresholds[0] < snap.thresholds[1] && snap.thresholds[1] < snap.thresholds[2]);
    // Automatic grid: P_s rises from 0 to 1 across it for every group.
    let text = std::fs::read_to_string(out.join("curves.csv")).unwrap();
    let ps: Vec<f64> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(7).unwrap().parse().unwrap())
        .collect();
    assert!(ps.contains(&1.0) && ps.contains(&0.0));
    // per_frame.csv: header + runs x frames x thresholds rows.
    let rows = std::fs::read_to_string(out.join("per_frame.csv"))
        .unwrap()
        .lines()
        .count();
    // The automatic grid: 64 points over the pilot range and 30 over the largest
    // size's window (one rate here); per_frame.csv has a row per threshold.
    let grid = outcome.groups[0].thresholds.len();
    assert!(grid > 64 && grid <= 64 + 30, "{grid} thresholds");
    assert_eq!(rows, 1 + 4 * 30 * grid);
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["threshold_source"], "auto");
    assert_eq!(summary["frames"], 120);
}

/// A finished run is reused from OUT/.cache (so a killed analysis resumes), keyed by
/// content: a moved copy hits, a changed dump with the same size and mtime misses,
/// and entries no input uses are cleaned.
#[test]
fn finished_runs_are_resumed_from_the_cache_and_invalidated_by_changes() {
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("run");
    write_run(
        &run,
        &lattice_frames(LatticeKind::Square, 8, 10, 3),
        &WriteOptions::default(),
        serde_json::json!({}),
    )
    .unwrap();
    let out = dir.path().join("out");
    let options = AnalyzeOptions {
        inputs: vec![run.clone()],
        out: out.clone(),
        thresholds: Some(vec![0.4, 0.5, 0.6]),
        critical: None,
        ..AnalyzeOptions::default()
    };
    analyze(&options, &Quiet).unwrap();
    let first = std::fs::read_to_string(out.join("curves.csv")).unwrap();
    assert_eq!(std::fs::read_dir(out.join(".cache")).unwrap().count(), 1);

    let entry = || {
        let entries: Vec<_> = std::fs::read_dir(out.join(".cache"))
            .unwrap()
            .map(|e| e.unwrap().path())
            .collect();
        assert_eq!(entries.len(), 1, "{entries:?}");
        use std::os::unix::fs::MetadataExt;
        (
            entries[0].clone(),
            std::fs::metadata(&entries[0]).unwrap().ino(),
        )
    };
    let cached = entry();

    // The same dumps elsewhere, with new modification times: the same entry answers
    // (a miss would have rewritten it under a new inode).
    let moved = dir.path().join("moved");
    std::fs::create_dir_all(&moved).unwrap();
    for name in ["atoms.dump", "pairs.dump", "run.json"] {
        std::fs::copy(run.join(name), moved.join(name)).unwrap();
    }
    let moved_options = AnalyzeOptions {
        inputs: vec![moved.clone()],
        ..options.clone()
    };
    analyze(&moved_options, &Quiet).unwrap();
    assert_eq!(entry(), cached, "answered from the cache");
    let moved_curves = std::fs::read_to_string(out.join("curves.csv")).unwrap();
    assert_eq!(
        moved_curves.replace("moved", "run"),
        first.replace("moved", "run")
    );

    // Same size and modification time, other content: never the stale entry (issue 13).
    let atoms = run.join("atoms.dump");
    let meta = std::fs::metadata(&atoms).unwrap();
    std::fs::write(&atoms, vec![b'#'; meta.len() as usize]).unwrap();
    std::fs::File::options()
        .write(true)
        .open(&atoms)
        .unwrap()
        .set_modified(meta.modified().unwrap())
        .unwrap();
    assert!(
        analyze(&options, &Quiet).is_err(),
        "the changed dump is read, not the cache"
    );

    // Another grid: a new entry, and the one no input uses any more is removed.
    analyze(
        &AnalyzeOptions {
            thresholds: Some(vec![0.3, 0.7]),
            ..moved_options
        },
        &Quiet,
    )
    .unwrap();
    assert_ne!(entry().0, cached.0);
}

//! `shearperc prune` on a real LAMMPS run (data_small): the dumps go only when a
//! partial result holding every frame of exactly those dumps exists, the run stays
//! `pruned` with a record naming the partial, and the analysis of the pruned run
//! through its partial is byte-identical to the analysis of the dumps.

mod common;

use common::{copy_run, data_small};
use shearperc::analyze::{analyze, AnalyzeOptions, Quiet};
use shearperc::output::partial::{DumpsDeleted, DUMPS_DELETED_FILE};
use shearperc::simulation::check::{run_status, RunState};
use shearperc::simulation::prune::{prune_all, prune_run, read_candidates, PruneOutcome};
use std::path::Path;

use common::data_small_options as options;

fn partial_of(run: &Path, dest: &Path, max_frames: Option<usize>) {
    let o = AnalyzeOptions {
        partial: Some(dest.to_path_buf()),
        max_frames,
        ..options(vec![run.to_path_buf()], Path::new("unused"))
    };
    analyze(&o, &Quiet).unwrap();
}

fn dumps_in(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains(".dump"))
        .collect();
    names.sort();
    names
}

#[test]
fn dumps_are_deleted_only_for_a_verified_partial_and_the_analysis_is_unchanged() {
    let tmp = tempfile::tempdir().unwrap();
    let runs = tmp.path().join("runs");
    let run = runs.join("N256_rate1e-4");
    copy_run(&data_small("N256_rate1e-4"), &run);
    let files_before = dumps_in(&run);
    assert_eq!(files_before, ["atoms.dump.gz", "pairs.dump.gz"]);

    // the analysis of the dumps, to compare with the pruned run's below
    let direct = tmp.path().join("direct");
    analyze(&options(vec![runs.clone()], &direct), &Quiet).unwrap();

    // no partial at all: kept, with a message saying how to make one
    let (lines, kept) = prune_all(std::slice::from_ref(&runs), &[], false).unwrap();
    assert_eq!(kept, 1, "{lines:?}");
    assert!(
        lines[0].contains("no partial result stands for its dumps"),
        "{lines:?}"
    );
    assert_eq!(dumps_in(&run), files_before);

    // a partial of these dumps with 10 of the 30 frames, and a complete partial of
    // another run: neither stands for it, and the short one is named with the reason
    let others = tmp.path().join("others");
    partial_of(&run, &others.join("short.partial.h5"), Some(10));
    partial_of(
        &data_small("N256_rate1e-3"),
        &others.join("other.partial.h5"),
        None,
    );
    let (lines, kept) = prune_all(
        std::slice::from_ref(&runs),
        std::slice::from_ref(&others),
        false,
    )
    .unwrap();
    assert_eq!(kept, 1, "{lines:?}");
    assert!(
        lines[0].contains("short.partial.h5: holds 10 frames, the run has 30"),
        "{lines:?}"
    );
    assert!(!lines[0].contains("other.partial.h5"), "{lines:?}");
    assert_eq!(dumps_in(&run), files_before);
    assert_eq!(run_status(&run, false).state, RunState::Done);

    // a dry run with the complete partial deletes nothing
    let results = tmp.path().join("results");
    let full = results.join("N256_rate1e-4.partial.h5");
    partial_of(&run, &full, None);
    let candidates = read_candidates(&[results.clone(), others.clone()]).unwrap();
    let dry = prune_run(&run, &candidates, true).unwrap();
    assert!(matches!(dry, PruneOutcome::Pruned { .. }), "{dry:?}");
    assert_eq!(dumps_in(&run), files_before);
    assert!(!run.join(DUMPS_DELETED_FILE).exists());

    // the real thing: dumps gone, the record names the partial, the lock file made
    // for the deletion is gone again
    let bytes: u64 = files_before
        .iter()
        .map(|n| std::fs::metadata(run.join(n)).unwrap().len())
        .sum();
    let outcome = prune_run(&run, &candidates, false).unwrap();
    let full_abs = std::path::absolute(&full).unwrap();
    assert_eq!(
        outcome,
        PruneOutcome::Pruned {
            bytes,
            partials: vec![full_abs.clone()]
        }
    );
    assert!(dumps_in(&run).is_empty());
    assert!(!run.join("lock").exists());
    let record = DumpsDeleted::read(&run).unwrap().unwrap();
    assert_eq!(record.partials, [full_abs.display().to_string()]);
    assert_eq!((record.frames, record.bytes), (30, bytes));
    let status = run_status(&run, false);
    assert_eq!(status.state, RunState::Pruned, "{status:?}");
    assert_eq!(status.frames, 30);
    assert_eq!(
        prune_run(&run, &candidates, false).unwrap(),
        PruneOutcome::AlreadyPruned
    );

    // the pruned run alone: incomplete, naming the partial that stands for it
    let alone = tmp.path().join("alone");
    let err = analyze(&options(vec![runs.clone()], &alone), &Quiet)
        .unwrap_err()
        .to_string();
    assert!(err.contains("dumps of 1 run(s) were deleted"), "{err}");
    assert!(err.contains(&full_abs.display().to_string()), "{err}");

    // with its partial: the same curves as the dumps gave, byte for byte
    let merged = tmp.path().join("merged");
    analyze(
        &options(vec![runs.clone(), results.clone()], &merged),
        &Quiet,
    )
    .unwrap();
    assert_eq!(
        std::fs::read(direct.join("curves.csv")).unwrap(),
        std::fs::read(merged.join("curves.csv")).unwrap()
    );

    // beside another run's dumps but without its own partial: listed as incomplete
    let mixed = tmp.path().join("mixed-runs");
    copy_run(&data_small("N256_rate1e-3"), &mixed.join("N256_rate1e-3"));
    let err = analyze(
        &options(vec![runs.clone(), mixed.clone()], &tmp.path().join("mixed")),
        &Quiet,
    )
    .unwrap_err()
    .to_string();
    assert!(err.contains("1 of 2 runs are incomplete"), "{err}");
    assert!(
        err.contains("its dumps were deleted after partial result(s)"),
        "{err}"
    );
}

#[test]
fn a_deletion_cut_short_is_finished_and_a_foreign_file_is_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let run = tmp.path().join("run");
    copy_run(&data_small("N256_rate1e-4"), &run);
    partial_of(&run, &run.join("analysis.partial.h5"), None);
    let saved = tmp.path().join("pairs.dump.gz");
    std::fs::copy(run.join("pairs.dump.gz"), &saved).unwrap();
    // the partial inside the run directory is found without --partials
    assert!(matches!(
        prune_run(&run, &[], false).unwrap(),
        PruneOutcome::Pruned { .. }
    ));
    // as if the process had died between the record and the second deletion
    std::fs::copy(&saved, run.join("pairs.dump.gz")).unwrap();
    let size = std::fs::metadata(&saved).unwrap().len();
    assert_eq!(
        prune_run(&run, &[], false).unwrap(),
        PruneOutcome::Pruned {
            bytes: size,
            partials: vec![std::path::absolute(run.join("analysis.partial.h5")).unwrap()]
        }
    );
    assert!(dumps_in(&run).is_empty());
    // a file by that name that is not the recorded dump is not deleted
    std::fs::write(run.join("pairs.dump.gz"), b"something else").unwrap();
    let err = prune_run(&run, &[], false).unwrap_err().to_string();
    assert!(
        err.contains("is not the dump that DUMPS_DELETED records"),
        "{err}"
    );
    assert!(run.join("pairs.dump.gz").exists());
}

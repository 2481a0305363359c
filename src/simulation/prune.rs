//! `shearperc prune`: delete a finished run's dumps once partial results that stand
//! for them are verified, keeping the run directory (run.json, in.lmp, log, DONE) and
//! a `DUMPS_DELETED` record. At the paper's scale the dumps are ~5 GB per N = 65536
//! run and the partial a few MB, so a campaign that keeps only partials fits a disk.
//!
//! A partial stands for a run when, read back, it
//! - is complete (its writer finished; `partial::read` refuses anything else),
//! - was made from exactly these dumps: the xxh3-128 hash of every byte of each, which
//!   prune computes afresh from the dumps on disk before it deletes anything
//!   ([`RunIdentity::same_every_byte`]); a partial written before content hashes (size
//!   and the hashes of both ends only) never qualifies,
//! - holds every planned frame: its timesteps equal the plan's frame timesteps, so a
//!   partial made with `--max-frames` or of a run stopped early never qualifies.
//!
//! The run must be DONE, with dumps of the sizes DONE recorded, and nobody may hold its
//! lock. The record is written (atomically) before anything is deleted, so a deletion
//! cut short is finished by the next `prune`, and `shearperc check` reports the run as
//! `pruned`. The analyzer takes such a directory for the partials it names (a run
//! without them among the inputs is listed as incomplete, naming them).

use super::check::{find_runs, run_status, run_status_under_lock, RunState};
use super::deck::LOCK_FILE;
use super::error::{Doing, Result, SimulationError};
use super::runner::read_description;
use crate::lock::FileLock;
use crate::output::partial::{self, DumpsDeleted, FileIdentity, Partial, RunIdentity};
use crate::output::write_atomic;
use crate::read::dump::Run;
use std::path::{Path, PathBuf};

/// What `prune_run` did.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum PruneOutcome {
    /// Dumps deleted (or, with `dry_run`, verified and deletable): bytes freed.
    Pruned { bytes: u64, partials: Vec<PathBuf> },
    /// A DUMPS_DELETED record and no dumps left: nothing to do.
    AlreadyPruned,
}

/// A candidate partial, read once: the file and what reading it gave.
pub struct Candidate {
    pub path: PathBuf,
    pub read: crate::error::Result<Partial>,
}

/// Read every `*.partial.h5` under `paths` (files or directories, recursively).
pub fn read_candidates(paths: &[PathBuf]) -> Result<Vec<Candidate>> {
    let mut files = Vec::new();
    for path in paths {
        if path.is_file() {
            files.push(path.clone());
        } else if path.is_dir() {
            let tree = crate::read::dump::discover_tree(
                std::slice::from_ref(path),
                partial::is_partial_name,
            )?;
            files.extend(tree.files);
        } else {
            return Err(SimulationError::Invalid(format!("{}: no such file or directory (expected partial results or a directory holding them)", path.display())));
        }
    }
    files.sort();
    files.dedup();
    Ok(files
        .into_iter()
        .map(|path| Candidate {
            read: partial::read(&path),
            path,
        })
        .collect())
}

/// Why `partial` does not stand for a run with dumps `identity` and frame timesteps
/// `steps`; `None` when it does.
fn mismatch(partial: &Partial, identity: &RunIdentity, steps: &[i64]) -> Option<String> {
    if !partial.identity.has_content_hashes() {
        return Some(
            "written before partials recorded a hash of every byte of their dumps (it knows \
             only their sizes and the hashes of their first and last 64 KiB): it can still be \
             merged, but it cannot license deleting dumps; remake it with \
             `shearperc-analyze RUN --partial FILE`"
                .into(),
        );
    }
    if !partial.identity.same_every_byte(identity) {
        return Some(format!(
            "made from other dumps (their content hashes differ from these dumps'{})",
            if partial.identity.same_size_and_ends(identity) {
                ", though their sizes and both ends agree"
            } else {
                ""
            }
        ));
    }
    let got = &partial.result.data.timesteps;
    if got.as_slice() != steps {
        return Some(format!(
            "holds {} frames, the run has {} (made with --max-frames, or before the run ended?)",
            got.len(),
            steps.len()
        ));
    }
    None
}

/// Delete the dumps of the run in `dir` after checking that some of `candidates`
/// (plus the partials inside `dir`) stand for them; every verified partial is named in
/// the record. `dry_run`: verify only.
pub fn prune_run(dir: &Path, candidates: &[Candidate], dry_run: bool) -> Result<PruneOutcome> {
    if let Some(record) = DumpsDeleted::read(dir)? {
        let _lock = take_lock(dir)?;
        return finish_deletion(dir, &record, dry_run);
    }
    let lock = take_lock(dir)?;
    require_done(dir)?;
    let description = read_description(dir)?;
    let steps: Vec<i64> = description.plan.frame_steps().map(|s| s as i64).collect();
    let run = Run::open(dir)?;
    let identity = RunIdentity::of(&run)?;
    let verified = verified_partials(dir, candidates, &identity, &steps)?;
    let bytes = identity.atoms.size + identity.pairs.size;
    if dry_run {
        return Ok(PruneOutcome::Pruned {
            bytes,
            partials: verified,
        });
    }
    let record = DumpsDeleted {
        dumps: identity,
        partials: verified.iter().map(|p| p.display().to_string()).collect(),
        frames: steps.len() as u64,
        bytes,
        deleted_by: format!("shearperc {}", env!("CARGO_PKG_VERSION")),
        unix_time: std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map(|d| d.as_secs())
            .unwrap_or(0),
    };
    write_record(dir, &record)?;
    finish_deletion(dir, &record, false)?;
    drop(lock);
    Ok(PruneOutcome::Pruned {
        bytes,
        partials: verified,
    })
}

/// An error unless the run in `dir` (whose lock the caller holds) is DONE, naming its
/// state, frames and note.
fn require_done(dir: &Path) -> Result<()> {
    let status = run_status_under_lock(dir, false);
    if status.state != RunState::Done {
        return Err(SimulationError::Invalid(format!(
            "{}: {} ({}/{} frames){}; only a DONE run is pruned",
            dir.display(),
            status.state.name(),
            status.frames,
            status.planned,
            if status.note.is_empty() {
                String::new()
            } else {
                format!(": {}", status.note)
            }
        )));
    }
    Ok(())
}

/// The partials, among those inside `dir` and `candidates`, that stand for the run's
/// dumps `identity` with frame timesteps `steps`: absolute paths, sorted, each once.
/// None is an error that names the ones refused (every one inside the run, and those
/// made from these dumps).
fn verified_partials(
    dir: &Path,
    candidates: &[Candidate],
    identity: &RunIdentity,
    steps: &[i64],
) -> Result<Vec<PathBuf>> {
    let inside = read_candidates(&[dir.to_path_buf()])?;
    let mut verified = Vec::new();
    let mut refused = Vec::new();
    for c in inside.iter().chain(candidates) {
        match &c.read {
            Ok(p) => match mismatch(p, identity, steps) {
                None => verified.push(absolute(&c.path)),
                // a partial of another run among the candidates is no news; one of
                // these dumps that misses frames, or any inside the run, is
                Some(why)
                    if c.path.starts_with(dir)
                        || p.identity.same_content(identity)
                        || p.identity.same_size_and_ends(identity) =>
                {
                    refused.push(format!("{}: {why}", c.path.display()))
                }
                Some(_) => {}
            },
            Err(e) if c.path.starts_with(dir) => refused.push(e.to_string()),
            Err(_) => {}
        }
    }
    verified.sort();
    verified.dedup();
    if verified.is_empty() {
        return Err(SimulationError::Invalid(format!(
            "{}: no partial result stands for its dumps, so they are kept (make one with \
             `shearperc-analyze {} --partial FILE`, or name where they are with --partials){}",
            dir.display(),
            dir.display(),
            if refused.is_empty() {
                String::new()
            } else {
                format!("; checked and refused: {}", refused.join("; "))
            }
        )));
    }
    Ok(verified)
}

/// Write the DUMPS_DELETED record into `dir` (atomically), before any dump is deleted.
fn write_record(dir: &Path, record: &DumpsDeleted) -> Result<()> {
    let record_path = dir.join(partial::DUMPS_DELETED_FILE);
    let json = serde_json::to_string_pretty(record)
        .doing(|| format!("encoding {}", record_path.display()))?
        + "\n";
    write_atomic(&record_path, json.as_bytes())?;
    Ok(())
}

/// Delete what is left of the dumps a record names (a deletion cut short), each only
/// if it is still the file that was verified.
fn finish_deletion(dir: &Path, record: &DumpsDeleted, dry_run: bool) -> Result<PruneOutcome> {
    let mut left = Vec::new();
    for recorded in [&record.dumps.atoms, &record.dumps.pairs] {
        let name = Path::new(&recorded.path)
            .file_name()
            .map(PathBuf::from)
            .unwrap_or_default();
        let path = dir.join(name);
        if !path.is_file() {
            continue;
        }
        let found = FileIdentity::of(&path)?;
        let same = if recorded.content.is_some() {
            found.same_every_byte(recorded)
        } else {
            // a record written before content hashes: its own identity is all there is
            found.same_content(recorded)
        };
        if !same {
            return Err(SimulationError::Invalid(format!(
                "{}: {} is not the dump that DUMPS_DELETED records as deleted; move it away or remove the record",
                dir.display(),
                path.display()
            )));
        }
        left.push(path);
    }
    if left.is_empty() {
        return Ok(PruneOutcome::AlreadyPruned);
    }
    let mut bytes = 0;
    for path in left {
        bytes += std::fs::metadata(&path).map(|m| m.len()).unwrap_or(0);
        if !dry_run {
            std::fs::remove_file(&path).doing(|| format!("deleting {}", path.display()))?;
        }
    }
    Ok(PruneOutcome::Pruned {
        bytes,
        partials: record.partials.iter().map(PathBuf::from).collect(),
    })
}

/// The run's lock, so that no `shearperc run` starts on it meanwhile; a lock file
/// made here is removed again (a committed run directory is left as it was). Tried
/// for 5 s: a run that just finished may still have its lock held for a moment by a
/// child of `lmp` that inherited it (Open MPI's `orted` outlives `lmp` briefly).
fn take_lock(dir: &Path) -> Result<FileLock> {
    let path = dir.join(LOCK_FILE);
    let made_here = !path.exists();
    match FileLock::try_take(&path, 25, made_here)
        .doing(|| format!("locking {}", path.display()))?
    {
        Ok(lock) => Ok(lock),
        Err(holder) => Err(SimulationError::Invalid(format!(
            "{}: being run by {holder}; not pruned",
            dir.display()
        ))),
    }
}

fn absolute(path: &Path) -> PathBuf {
    std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf())
}

/// `shearperc prune` over run directories and roots: every run found is tried; the
/// lines to print and whether any DONE run had to be kept.
pub fn prune_all(
    roots: &[PathBuf],
    partials: &[PathBuf],
    dry_run: bool,
) -> Result<(Vec<String>, usize)> {
    let candidates = read_candidates(partials)?;
    let mut lines = Vec::new();
    let mut kept = 0;
    let mut freed = 0u64;
    let mut pruned = 0;
    for root in roots {
        let runs = find_runs(root);
        if runs.is_empty() {
            return Err(SimulationError::Invalid(format!(
                "{}: no run directories (holding run.json) there",
                root.display()
            )));
        }
        for dir in runs {
            // A cheap look without the lock sorts out runs that are not finished (kept,
            // and no error: a tree being simulated is pruned as its runs finish);
            // prune_run checks again under the run's lock, which is what decides.
            let state = run_status(&dir, false).state;
            if !matches!(state, RunState::Done | RunState::Pruned) {
                lines.push(format!("{}: {}, kept", dir.display(), state.name()));
                continue;
            }
            match prune_run(&dir, &candidates, dry_run) {
                Ok(PruneOutcome::AlreadyPruned) => {
                    lines.push(format!("{}: dumps already deleted", dir.display()))
                }
                Ok(PruneOutcome::Pruned { bytes, partials }) => {
                    pruned += 1;
                    freed += bytes;
                    lines.push(format!(
                        "{}: {} {:.1} MB of dumps; verified partial(s): {}",
                        dir.display(),
                        if dry_run { "would delete" } else { "deleted" },
                        bytes as f64 / 1e6,
                        partials
                            .iter()
                            .map(|p| p.display().to_string())
                            .collect::<Vec<_>>()
                            .join(", ")
                    ));
                }
                Err(e) => {
                    kept += 1;
                    lines.push(e.to_string());
                }
            }
        }
    }
    lines.push(format!(
        "{} {pruned} run(s)' dumps ({:.2} GB), kept {kept} DONE run(s) that no partial stands for",
        if dry_run { "would delete" } else { "deleted" },
        freed as f64 / 1e9
    ));
    Ok((lines, kept))
}

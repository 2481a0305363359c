//! `shearperc check ROOT`: the state of every run under a root, with its frame counts.
//!
//! - planned: a deck, nothing run yet;
//! - running: a process holds the run's lock (its record: pid, host, SLURM job);
//! - partial: stopped (killed, timed out) with a restart file or frames, resumable;
//! - done: DONE, and both dumps hold exactly the planned frames (DONE's record of the
//!   dumps' sizes is trusted when the sizes still match, else the dumps are re-read);
//! - corrupt: DONE or ASSEMBLED, but the dumps do not hold the planned frames;
//! - pruned: done, and its dumps deleted after partial results that hold every frame
//!   were verified (`shearperc prune`; the `DUMPS_DELETED` record names them).

use super::deck::{RunDescription, ASSEMBLED_FILE, DONE_FILE, RESTART_FILE};
use super::runner::{check_frames, lock_holder, read_description, read_done};
use crate::output::partial::{DumpsDeleted, DUMPS_DELETED_FILE};
use crate::read::run_json;
use std::fs;
use std::path::{Path, PathBuf};

/// State of one run directory.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RunState {
    Planned,
    Running,
    Partial,
    Done,
    Corrupt,
    Pruned,
}

impl RunState {
    pub fn name(self) -> &'static str {
        match self {
            RunState::Planned => "planned",
            RunState::Running => "running",
            RunState::Partial => "partial",
            RunState::Done => "done",
            RunState::Corrupt => "corrupt",
            RunState::Pruned => "pruned",
        }
    }
}

/// One line of `shearperc check`.
#[derive(Debug, Clone)]
pub struct RunStatus {
    pub dir: PathBuf,
    pub state: RunState,
    /// Frames on disk (per-frame files of an unfinished run, or frames of the dumps).
    pub frames: u64,
    pub planned: u64,
    /// Lock holder, or what is wrong with a corrupt run.
    pub note: String,
}

/// Frame files written so far by an unfinished run (`frames/atoms.<step>.dump[.gz]`,
/// one per step however often it was rewritten or compressed).
fn frame_files(dir: &Path) -> u64 {
    let mut steps: Vec<String> = fs::read_dir(dir.join("frames"))
        .map(|entries| {
            entries
                .filter_map(|e| e.ok())
                .filter_map(|e| {
                    let name = e.file_name().to_string_lossy().to_string();
                    let rest = name.strip_prefix("atoms.")?;
                    Some(rest.split('.').next()?.to_string())
                })
                .collect()
        })
        .unwrap_or_default();
    steps.sort();
    steps.dedup();
    steps.len() as u64
}

/// The state of one run directory. `verify`: re-read the dumps of DONE runs even when
/// DONE's record of their sizes matches.
pub fn run_status(dir: &Path, verify: bool) -> RunStatus {
    status_of(dir, verify, true)
}

/// [`run_status`] for a caller that holds the run's lock itself (so the lock says
/// nothing about another process).
pub fn run_status_under_lock(dir: &Path, verify: bool) -> RunStatus {
    status_of(dir, verify, false)
}

/// The state of one run directory; `probe_lock`: a held lock means another process is
/// running it.
fn status_of(dir: &Path, verify: bool, probe_lock: bool) -> RunStatus {
    let mut status = RunStatus {
        dir: dir.to_path_buf(),
        state: RunState::Planned,
        frames: 0,
        planned: 0,
        note: String::new(),
    };
    let description: RunDescription = match read_description(dir) {
        Ok(d) => d,
        Err(e) => {
            status.state = RunState::Corrupt;
            status.note = e.to_string();
            return status;
        }
    };
    status.planned = description.plan.frames();
    if let Some(holder) = lock_holder(dir).filter(|_| probe_lock) {
        status.state = RunState::Running;
        status.frames = frame_files(dir);
        status.note = holder;
        return status;
    }
    let done = dir.join(DONE_FILE).exists();
    if deletion_record_state(dir, done, &mut status) {
        return status;
    }
    if done || dir.join(ASSEMBLED_FILE).exists() {
        assembled_state(dir, &description, done, verify, &mut status);
        return status;
    }
    if dir.join(RESTART_FILE).exists() || dir.join("frames").exists() {
        status.state = RunState::Partial;
        status.frames = frame_files(dir);
    }
    status
}

/// Sets the state of a run that has a DUMPS_DELETED record, or whose record cannot be
/// read: pruned when it is also DONE, else corrupt. Returns whether it set one (false:
/// no record).
fn deletion_record_state(dir: &Path, done: bool, status: &mut RunStatus) -> bool {
    match DumpsDeleted::read(dir) {
        Ok(Some(record)) if done => {
            status.state = RunState::Pruned;
            status.frames = record.frames;
            status.note = format!("dumps deleted; kept as {}", record.partials.join(", "));
            true
        }
        Ok(Some(_)) => {
            status.state = RunState::Corrupt;
            status.note = format!("a {DUMPS_DELETED_FILE} record but no DONE");
            true
        }
        Ok(None) => false,
        Err(e) => {
            status.state = RunState::Corrupt;
            status.note = e.to_string();
            true
        }
    }
}

/// Sets the state of a DONE or ASSEMBLED run: done at once when DONE's record of the
/// dumps still matches (unless `verify`); else from re-reading the dumps: done,
/// partial (assembled and complete but not yet DONE) or corrupt (with the frames that
/// can be read).
fn assembled_state(
    dir: &Path,
    description: &RunDescription,
    done: bool,
    verify: bool,
    status: &mut RunStatus,
) {
    if done && !verify {
        if let Some(frames) = recorded_frames_if_unchanged(dir, status.planned) {
            status.state = RunState::Done;
            status.frames = frames;
            return;
        }
    }
    match check_frames(dir, description) {
        Ok(()) if done => {
            status.state = RunState::Done;
            status.frames = status.planned;
        }
        Ok(()) => {
            status.state = RunState::Partial;
            status.frames = status.planned;
            status.note =
                "assembled and complete, not yet DONE: `shearperc run` checks it and writes DONE"
                    .into();
        }
        Err(e) => {
            status.state = RunState::Corrupt;
            status.note = e.to_string();
            status.frames = super::frames::readable_frames(&dir.join(&description.files.atoms));
        }
    }
}

/// The frames DONE recorded, when every file it names still has the size it recorded
/// and the frames are the `planned` ones; `None` otherwise (or without a readable DONE).
fn recorded_frames_if_unchanged(dir: &Path, planned: u64) -> Option<u64> {
    let record = read_done(dir)?;
    let sizes_match = record
        .files
        .iter()
        .all(|(name, bytes)| fs::metadata(dir.join(name)).map(|m| m.len()).ok() == Some(*bytes));
    (sizes_match && record.frames == planned).then_some(record.frames)
}

/// Run directories (holding run.json) under `root`, sorted.
pub fn find_runs(root: &Path) -> Vec<PathBuf> {
    let mut found = Vec::new();
    let mut stack = vec![root.to_path_buf()];
    while let Some(dir) = stack.pop() {
        if run_json::exists(&dir) {
            found.push(dir);
            continue;
        }
        if let Ok(entries) = fs::read_dir(&dir) {
            for entry in entries.filter_map(|e| e.ok()) {
                if entry.file_type().map(|t| t.is_dir()).unwrap_or(false) {
                    stack.push(entry.path());
                }
            }
        }
    }
    found.sort();
    found
}

/// The table `shearperc check` prints, and the count per state.
pub fn format_statuses(root: &Path, statuses: &[RunStatus]) -> String {
    let mut text = String::new();
    for s in statuses {
        let name = s.dir.strip_prefix(root).unwrap_or(&s.dir).display();
        text.push_str(&format!(
            "{:<8} {:>6}/{:<6} {name}{}\n",
            s.state.name(),
            s.frames,
            s.planned,
            if s.note.is_empty() {
                String::new()
            } else {
                format!("  ({})", s.note)
            }
        ));
    }
    let count = |state| statuses.iter().filter(|s| s.state == state).count();
    text.push_str(&format!(
        "{}: {} runs: {} done, {} pruned, {} running, {} partial, {} planned, {} corrupt\n",
        root.display(),
        statuses.len(),
        count(RunState::Done),
        count(RunState::Pruned),
        count(RunState::Running),
        count(RunState::Partial),
        count(RunState::Planned),
        count(RunState::Corrupt),
    ));
    text
}

//! Running one run directory with LAMMPS: take the run's lock, start (or resume) the
//! deck, wait, check that both dumps hold exactly the frames run.json plans, and only
//! then write `DONE`.
//!
//! The lock is an exclusive `flock` on `RUN/lock`, taken without waiting and held for
//! the whole life of the run (LAMMPS inherits it, so it outlives a killed `shearperc`
//! while `lmp` still runs). A second `shearperc run` of the same directory (a resubmitted
//! SLURM task, a second local sweep) finds it taken and returns at once with
//! [`RunOutcome::Busy`], naming the holder recorded in the file (pid, host, SLURM job).

use super::deck::{RunDescription, ASSEMBLED_FILE, DONE_FILE, LOCK_FILE};
use super::frames::{frame_timesteps, FramesError};
use crate::read::run_json;
use serde::{Deserialize, Serialize};
use std::fs::{self, OpenOptions};
use std::io;
use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::str::FromStr;
use thiserror::Error;

/// How LAMMPS is started.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LaunchKind {
    /// `lmp` itself for one rank, the MPI launcher (`mpirun`) for more.
    Auto,
    /// `lmp` itself (one rank).
    Direct,
    /// `mpirun ... -np K lmp`.
    Mpirun,
    /// `srun ... -n K lmp` (inside a SLURM allocation; needs the MPI plugin, e.g.
    /// `--mpi=pmix`, that this lmp's MPI understands).
    Srun,
}

impl FromStr for LaunchKind {
    type Err = String;
    fn from_str(s: &str) -> Result<LaunchKind, String> {
        match s {
            "auto" => Ok(LaunchKind::Auto),
            "direct" => Ok(LaunchKind::Direct),
            "mpirun" => Ok(LaunchKind::Mpirun),
            "srun" => Ok(LaunchKind::Srun),
            other => Err(format!("{other:?}: expected auto, direct, mpirun or srun")),
        }
    }
}

impl LaunchKind {
    pub fn name(self) -> &'static str {
        match self {
            LaunchKind::Auto => "auto",
            LaunchKind::Direct => "direct",
            LaunchKind::Mpirun => "mpirun",
            LaunchKind::Srun => "srun",
        }
    }
}

/// How to start LAMMPS: serial `lmp`, `mpirun -np K lmp` or `srun -n K lmp`.
#[derive(Debug, Clone, PartialEq)]
pub struct Launcher {
    /// The LAMMPS executable.
    pub lmp: String,
    /// MPI ranks per run.
    pub ranks: u32,
    pub kind: LaunchKind,
    /// MPI launcher with its arguments before `-np`.
    pub mpirun: Vec<String>,
    /// srun with its arguments before `-n` (e.g. `srun --mpi=pmix`).
    pub srun: Vec<String>,
}

impl Default for Launcher {
    fn default() -> Launcher {
        Launcher {
            lmp: "lmp".into(),
            ranks: 1,
            kind: LaunchKind::Auto,
            mpirun: vec!["mpirun".into(), "--allow-run-as-root".into()],
            srun: vec!["srun".into(), "--mpi=pmix".into()],
        }
    }
}

impl Launcher {
    /// The command line that runs `in.lmp` in the current directory.
    pub fn command_line(&self) -> Vec<String> {
        let kind = match self.kind {
            LaunchKind::Auto if self.ranks > 1 => LaunchKind::Mpirun,
            LaunchKind::Auto => LaunchKind::Direct,
            k => k,
        };
        let mut cmd = Vec::new();
        match kind {
            LaunchKind::Mpirun => {
                cmd.extend(self.mpirun.iter().cloned());
                cmd.extend(["-np".to_string(), self.ranks.to_string()]);
            }
            LaunchKind::Srun => {
                cmd.extend(self.srun.iter().cloned());
                cmd.extend(["-n".to_string(), self.ranks.to_string()]);
            }
            LaunchKind::Direct | LaunchKind::Auto => {}
        }
        // LAMMPS runs in the run directory: a relative path to it (`--lmp
        // venv/bin/lmp`) is made absolute against ours; a bare name is looked up in PATH
        let lmp = if self.lmp.contains('/') {
            std::path::absolute(&self.lmp)
                .map(|p| p.display().to_string())
                .unwrap_or_else(|_| self.lmp.clone())
        } else {
            self.lmp.clone()
        };
        cmd.extend([
            lmp,
            "-log".into(),
            "none".into(),
            "-in".into(),
            "in.lmp".into(),
        ]);
        cmd
    }
}

#[derive(Debug, Error)]
pub enum RunError {
    #[error("{dir}: no in.lmp or run.json; write the deck first (shearperc deck --out {dir})")]
    NoDeck { dir: PathBuf },
    #[error("reading {path}: {source}")]
    Io { path: PathBuf, source: io::Error },
    #[error("{path}: not a run.json written by shearperc deck: {source}")]
    BadDescription {
        path: PathBuf,
        source: serde_json::Error,
    },
    #[error(
        "cannot start `{command}` in {dir}: {source}; is LAMMPS installed? run scripts/setup.sh"
    )]
    Spawn {
        command: String,
        dir: PathBuf,
        source: io::Error,
    },
    #[error("`{command}` failed in {dir} ({status}); see {dir}/log.lammps and {dir}/lmp.out; run it again to resume")]
    Failed {
        command: String,
        dir: PathBuf,
        status: String,
    },
    #[error(
        "{dir}: LAMMPS exited without writing ASSEMBLED; see {dir}/log.lammps and {dir}/lmp.out"
    )]
    NotFinished { dir: PathBuf },
    #[error("{dir}: `{lmp}` lacks styles the deck uses, so the run would fail when it reaches them: {}; install a LAMMPS with them (docs/producer.md, LAMMPS versions)", missing.join(", "))]
    MissingStyles {
        dir: PathBuf,
        lmp: String,
        missing: Vec<String>,
    },
    #[error("{dir}: --launcher direct runs one rank, but --ranks is {ranks}; use mpirun or srun")]
    DirectWithRanks { dir: PathBuf, ranks: u32 },
    #[error(transparent)]
    Frames(#[from] FramesError),
    #[error("{path}: holds {found} frames {first:?}..{last:?}, the plan has {expected} frames {plan_first}..{plan_last}")]
    WrongFrames {
        path: PathBuf,
        found: usize,
        first: Option<u64>,
        last: Option<u64>,
        expected: u64,
        plan_first: u64,
        plan_last: u64,
    },
}

/// What happened to a run directory.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum RunOutcome {
    /// DONE was already there.
    AlreadyDone,
    /// LAMMPS ran (fresh or resumed), or had assembled the dumps before, and the frames
    /// check out; DONE was written.
    Finished,
    /// Another process holds the run's lock (its record: pid, host, SLURM job); nothing
    /// was done.
    Busy { holder: String },
}

/// What `DONE` holds: the frames that were checked and the dumps they were read from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DoneRecord {
    pub frames: u64,
    pub first_step: u64,
    pub last_step: u64,
    pub steps_between: u64,
    /// Dump file name -> size in bytes when checked.
    pub files: std::collections::BTreeMap<String, u64>,
    pub checked_by: String,
    /// Who ran the last segment (pid, host, SLURM job and task).
    pub holder: String,
}

/// The held lock of a run directory (released on drop).
#[derive(Debug)]
pub struct RunLock {
    lock: crate::lock::FileLock,
    pub holder: String,
}

impl RunLock {
    /// Takes `dir/lock` without waiting; `Ok(Err(holder))` when another process holds it,
    /// with the record that process wrote into the file.
    pub fn try_take(dir: &Path) -> Result<Result<RunLock, String>, RunError> {
        let path = dir.join(LOCK_FILE);
        // a `shearperc check` probing the lock holds it for microseconds: try for a
        // second before concluding that another run holds it
        let taken = crate::lock::FileLock::try_take(&path, 5, false)
            .map_err(|source| RunError::Io { path, source })?;
        Ok(taken.map(|lock| RunLock {
            holder: lock.holder.clone(),
            lock,
        }))
    }

    /// Lets child processes inherit the lock (so it lasts while `lmp` lives).
    fn inheritable_fd(&self) -> i32 {
        self.lock.raw_fd()
    }
}

/// Is the run's lock held by some process right now (and by whom)?
pub fn lock_holder(dir: &Path) -> Option<String> {
    crate::lock::holder_of(&dir.join(LOCK_FILE))
}

/// Reads a run directory's `run.json`.
pub fn read_description(dir: &Path) -> Result<RunDescription, RunError> {
    let path = run_json::path(dir);
    let text = fs::read_to_string(&path).map_err(|source| RunError::Io {
        path: path.clone(),
        source,
    })?;
    run_json::parse_as(&text).map_err(|source| RunError::BadDescription { path, source })
}

/// Runs (or resumes) the deck in `dir` unless it is DONE or another process holds its
/// lock, then checks its frames against run.json and writes DONE. LAMMPS' screen output
/// is appended to `dir/lmp.out`. A run whose deck had already assembled its dumps is
/// only checked.
pub fn run_dir(dir: &Path, launcher: &Launcher) -> Result<RunOutcome, RunError> {
    if !dir.join("in.lmp").is_file() || !run_json::exists(dir) {
        return Err(RunError::NoDeck {
            dir: dir.to_path_buf(),
        });
    }
    if dir.join(DONE_FILE).exists() {
        return Ok(RunOutcome::AlreadyDone);
    }
    let lock = match RunLock::try_take(dir)? {
        Ok(lock) => lock,
        Err(holder) => return Ok(RunOutcome::Busy { holder }),
    };
    // checked again under the lock: a run that finished between the two looks is done
    if dir.join(DONE_FILE).exists() {
        return Ok(RunOutcome::AlreadyDone);
    }
    if launcher.kind == LaunchKind::Direct && launcher.ranks > 1 {
        return Err(RunError::DirectWithRanks {
            dir: dir.to_path_buf(),
            ranks: launcher.ranks,
        });
    }
    let description = read_description(dir)?;
    if !dir.join(ASSEMBLED_FILE).exists() {
        check_styles(dir, &launcher.lmp)?;
        run_lammps(dir, launcher, &lock, &description.plan)?;
    }
    if !dir.join(ASSEMBLED_FILE).exists() {
        return Err(RunError::NotFinished {
            dir: dir.to_path_buf(),
        });
    }
    check_frames(dir, &description)?;
    write_done(dir, &description, &lock.holder)?;
    drop(lock);
    Ok(RunOutcome::Finished)
}

/// Refuse to start a deck that uses a style `lmp` lacks (`lmp -h`, read once per
/// executable and process).
fn check_styles(dir: &Path, lmp: &str) -> Result<(), RunError> {
    static HELP: std::sync::Mutex<Vec<(String, String)>> = std::sync::Mutex::new(Vec::new());
    let help = {
        let mut cache = HELP.lock().unwrap_or_else(|e| e.into_inner());
        match cache.iter().find(|(l, _)| l == lmp) {
            Some((_, h)) => h.clone(),
            None => {
                let h = lammps_help(lmp).map_err(|source| RunError::Spawn {
                    command: format!("{lmp} -h"),
                    dir: dir.to_path_buf(),
                    source,
                })?;
                cache.push((lmp.to_string(), h.clone()));
                h
            }
        }
    };
    let deck_path = dir.join("in.lmp");
    let deck = fs::read_to_string(&deck_path).map_err(|source| RunError::Io {
        path: deck_path,
        source,
    })?;
    let missing = match super::styles::missing_styles(&deck, &help) {
        Ok(m) => m,
        Err(why) => {
            // a wrapper that does not pass -h on, or no answer: run without the check
            eprintln!(
                "warning: {}: cannot check the styles of `{lmp}` ({why}); running without the check",
                dir.display()
            );
            return Ok(());
        }
    };
    if missing.is_empty() {
        Ok(())
    } else {
        Err(RunError::MissingStyles {
            dir: dir.to_path_buf(),
            lmp: lmp.to_string(),
            missing,
        })
    }
}

/// The standard output of `lmp -h`, or empty when it does not end within 30 s (it
/// takes ~0.1 s; something else answers slower, and is killed).
fn lammps_help(lmp: &str) -> io::Result<String> {
    let mut child = Command::new(lmp)
        .arg("-h")
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()?;
    let mut stdout = child.stdout.take().expect("piped");
    let reader = std::thread::spawn(move || {
        let mut text = Vec::new();
        let _ = std::io::Read::read_to_end(&mut stdout, &mut text);
        text
    });
    let start = std::time::Instant::now();
    while child.try_wait()?.is_none() {
        if start.elapsed() > std::time::Duration::from_secs(30) {
            let _ = child.kill();
            let _ = child.wait();
            return Ok(String::new());
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    Ok(String::from_utf8_lossy(&reader.join().unwrap_or_default()).into_owned())
}

fn run_lammps(
    dir: &Path,
    launcher: &Launcher,
    lock: &RunLock,
    plan: &super::params::RunPlan,
) -> Result<(), RunError> {
    let out_path = dir.join("lmp.out");
    let open_err = |source| RunError::Io {
        path: out_path.clone(),
        source,
    };
    let out = OpenOptions::new()
        .create(true)
        .append(true)
        .open(&out_path)
        .map_err(open_err)?;
    let err = out.try_clone().map_err(open_err)?;
    let cmd = launcher.command_line();
    let command = cmd.join(" ");
    let lock_fd = lock.inheritable_fd();
    let mut child = Command::new(&cmd[0]);
    child
        .args(&cmd[1..])
        .current_dir(dir)
        .stdin(Stdio::null())
        .stdout(out)
        .stderr(err);
    // SAFETY: fcntl, setpgid and prctl are async-signal-safe and pass no memory. They
    // clear FD_CLOEXEC on the child's copy of the lock's descriptor, so the flock (shared
    // by the open file description) is held until lmp and this process have both exited;
    // put lmp (or the MPI launcher) in a process group of its own, which this process
    // signals when it is interrupted or terminated; and have the kernel send it SIGTERM
    // when this process dies in any way (SIGKILL included).
    unsafe {
        child.pre_exec(move || {
            if libc::fcntl(lock_fd, libc::F_SETFD, 0) == -1
                || libc::setpgid(0, 0) == -1
                || libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGTERM) == -1
            {
                return Err(io::Error::last_os_error());
            }
            Ok(())
        });
    }
    let mut running = child.spawn().map_err(|source| RunError::Spawn {
        command: command.clone(),
        dir: dir.to_path_buf(),
        source,
    })?;
    let _forward = ForwardSignals::to_group(running.id() as i32);
    // wait (looking every 0.2 s, so that short runs end at once), reporting progress
    // from the deck's thermo lines every 2 s
    let mut progress = super::progress::RunProgress::new(dir, plan);
    let mut polls = 0u64;
    let wait_err = |source| RunError::Spawn {
        command: command.clone(),
        dir: dir.to_path_buf(),
        source,
    };
    let status = loop {
        if let Some(status) = running.try_wait().map_err(wait_err)? {
            break status;
        }
        if polls % 10 == 0 {
            progress.update();
        }
        polls += 1;
        std::thread::sleep(std::time::Duration::from_millis(200));
    };
    drop(progress);
    if !status.success() {
        return Err(RunError::Failed {
            command,
            dir: dir.to_path_buf(),
            status: status.to_string(),
        });
    }
    Ok(())
}

/// The process groups that SIGINT and SIGTERM of this process are passed on to, one
/// slot per `lmp` running (0: free); a local sweep runs several from threads.
static CHILD_GROUPS: [std::sync::atomic::AtomicI32; 64] =
    [const { std::sync::atomic::AtomicI32::new(0) }; 64];

/// While alive, SIGINT and SIGTERM of this process first terminate the process group
/// of the `lmp` it runs (which a terminal's Ctrl-C no longer reaches, being in a group
/// of its own), then end this process as the signal would have.
struct ForwardSignals(Option<usize>);

extern "C" fn forward_and_die(signal: libc::c_int) {
    for slot in &CHILD_GROUPS {
        let group = slot.load(std::sync::atomic::Ordering::SeqCst);
        if group > 0 {
            // SAFETY: kill is async-signal-safe.
            unsafe { libc::kill(-group, libc::SIGTERM) };
        }
    }
    // SAFETY: signal and raise are async-signal-safe.
    unsafe {
        libc::signal(signal, libc::SIG_DFL);
        libc::raise(signal);
    }
}

impl ForwardSignals {
    fn to_group(group: i32) -> ForwardSignals {
        use std::sync::atomic::Ordering::SeqCst;
        let slot = CHILD_GROUPS
            .iter()
            .position(|s| s.compare_exchange(0, group, SeqCst, SeqCst).is_ok());
        let handler = forward_and_die as extern "C" fn(libc::c_int) as libc::sighandler_t;
        // SAFETY: installs a handler that only calls async-signal-safe functions (with
        // no group left it ends the process as the default disposition would).
        unsafe {
            libc::signal(libc::SIGINT, handler);
            libc::signal(libc::SIGTERM, handler);
        }
        ForwardSignals(slot)
    }
}

impl Drop for ForwardSignals {
    fn drop(&mut self) {
        if let Some(k) = self.0 {
            CHILD_GROUPS[k].store(0, std::sync::atomic::Ordering::SeqCst);
        }
    }
}

/// Writes `DONE` (as DONE.tmp, then renamed) with the checked frames.
fn write_done(dir: &Path, description: &RunDescription, holder: &str) -> Result<(), RunError> {
    let plan = &description.plan;
    let mut files = std::collections::BTreeMap::new();
    for name in [&description.files.atoms, &description.files.pairs] {
        let path = dir.join(name);
        let bytes = fs::metadata(&path)
            .map_err(|source| RunError::Io {
                path: path.clone(),
                source,
            })?
            .len();
        files.insert(name.clone(), bytes);
    }
    let record = DoneRecord {
        frames: plan.frames(),
        first_step: plan.first_frame_step,
        last_step: plan.last_frame_step,
        steps_between: plan.steps_between,
        files,
        checked_by: format!("shearperc {}", env!("CARGO_PKG_VERSION")),
        holder: holder.to_string(),
    };
    let tmp = dir.join(format!("{DONE_FILE}.tmp"));
    let text = serde_json::to_string_pretty(&record).expect("DONE record serializes") + "\n";
    fs::write(&tmp, text).map_err(|source| RunError::Io {
        path: tmp.clone(),
        source,
    })?;
    fs::rename(&tmp, dir.join(DONE_FILE)).map_err(|source| RunError::Io {
        path: dir.join(DONE_FILE),
        source,
    })
}

/// The record in a run's `DONE`, if it is one (DONE files of older decks hold text).
pub fn read_done(dir: &Path) -> Option<DoneRecord> {
    serde_json::from_str(&fs::read_to_string(dir.join(DONE_FILE)).ok()?).ok()
}

/// Checks that both dumps of a finished run hold exactly the planned frame timesteps.
pub fn check_frames(dir: &Path, description: &RunDescription) -> Result<(), RunError> {
    let plan = &description.plan;
    let expected: Vec<u64> = plan.frame_steps().collect();
    for name in [&description.files.atoms, &description.files.pairs] {
        let path = dir.join(name);
        let found = frame_timesteps(&path)?;
        if found != expected {
            return Err(RunError::WrongFrames {
                path,
                found: found.len(),
                first: found.first().copied(),
                last: found.last().copied(),
                expected: plan.frames(),
                plan_first: plan.first_frame_step,
                plan_last: plan.last_frame_step,
            });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn serial_and_mpi_command_lines() {
        let serial = Launcher::default();
        assert_eq!(serial.command_line().join(" "), "lmp -log none -in in.lmp");
        let srun = Launcher {
            ranks: 2,
            kind: LaunchKind::Srun,
            ..Launcher::default()
        };
        assert_eq!(
            srun.command_line().join(" "),
            "srun --mpi=pmix -n 2 lmp -log none -in in.lmp"
        );
        let mpi = Launcher {
            ranks: 4,
            ..Launcher::default()
        };
        assert_eq!(
            mpi.command_line().join(" "),
            "mpirun --allow-run-as-root -np 4 lmp -log none -in in.lmp"
        );
    }

    use crate::simulation::check::{run_status, RunState};
    use crate::simulation::deck::write_run_dir;
    use crate::simulation::params::RunParams;

    fn deck(dir: &Path) -> RunDescription {
        let params = RunParams {
            configs: 3,
            compression: crate::simulation::params::Compression::None,
            ..RunParams::paper(64, 1e-3, 5)
        };
        write_run_dir(dir, &params, "lmp-not-installed", false).unwrap()
    }

    fn write_dumps(dir: &Path, steps: &[u64]) {
        let frames: String = steps
            .iter()
            .map(|s| {
                format!(
                    "ITEM: TIMESTEP\n{s}\nITEM: NUMBER OF ATOMS\n1\nITEM: BOX BOUNDS pp pp pp\n\
                     0 1\n0 1\n0 1\nITEM: ATOMS id x y\n1 0 0\n"
                )
            })
            .collect();
        fs::write(dir.join("atoms.dump"), &frames).unwrap();
        fs::write(dir.join("pairs.dump"), &frames).unwrap();
    }

    #[test]
    fn a_second_runner_finds_the_run_locked_and_touches_nothing() {
        let dir = tempfile::tempdir().unwrap();
        deck(dir.path());
        assert_eq!(run_status(dir.path(), false).state, RunState::Planned);
        let held = RunLock::try_take(dir.path()).unwrap().expect("free lock");
        assert!(held
            .holder
            .starts_with(&format!("pid {}", std::process::id())));
        let holder = lock_holder(dir.path()).expect("the lock is seen as held");
        assert_eq!(holder, held.holder);
        let status = run_status(dir.path(), false);
        assert_eq!(
            (status.state, status.note.as_str()),
            (RunState::Running, held.holder.as_str())
        );
        // a fake lmp that would leave a trace if it ran
        let launcher = Launcher {
            lmp: "/bin/touch-never-run".into(),
            ..Launcher::default()
        };
        match run_dir(dir.path(), &launcher).unwrap() {
            RunOutcome::Busy { holder } => assert_eq!(holder, held.holder),
            other => panic!("expected Busy, got {other:?}"),
        }
        assert!(!dir.path().join("lmp.out").exists(), "nothing was started");
        drop(held);
        assert!(
            lock_holder(dir.path()).is_none(),
            "released with the process's file"
        );
    }

    #[test]
    fn done_is_written_only_after_the_frames_check() {
        let dir = tempfile::tempdir().unwrap();
        let description = deck(dir.path());
        let planned: Vec<u64> = description.plan.frame_steps().collect();
        // the deck assembled its dumps, but a frame is missing
        fs::write(dir.path().join(ASSEMBLED_FILE), "frames").unwrap();
        write_dumps(dir.path(), &planned[..2]);
        let err = run_dir(dir.path(), &Launcher::default()).unwrap_err();
        assert!(
            matches!(err, RunError::WrongFrames { found: 2, .. }),
            "{err}"
        );
        assert!(!dir.path().join(DONE_FILE).exists());
        let status = run_status(dir.path(), false);
        assert_eq!(
            (status.state, status.frames, status.planned),
            (RunState::Corrupt, 2, 3)
        );
        // a repeated frame is as wrong as a missing one
        write_dumps(dir.path(), &[planned[0], planned[1], planned[1]]);
        assert!(run_dir(dir.path(), &Launcher::default()).is_err());
        assert!(!dir.path().join(DONE_FILE).exists());
        // the planned frames: checked, then DONE with its record
        write_dumps(dir.path(), &planned);
        assert_eq!(
            run_dir(dir.path(), &Launcher::default()).unwrap(),
            RunOutcome::Finished
        );
        let record = read_done(dir.path()).expect("DONE holds its record");
        assert_eq!((record.frames, record.first_step), (3, planned[0]));
        assert_eq!(run_status(dir.path(), false).state, RunState::Done);
        // a dump changed after DONE is found by check
        write_dumps(dir.path(), &planned[..1]);
        assert_eq!(run_status(dir.path(), false).state, RunState::Corrupt);
    }

    /// A LAMMPS without GRANULAR (a fake `lmp` whose help lists no gran styles) is
    /// refused before it starts, naming the style and its package; nothing is run.
    #[test]
    fn a_lammps_without_the_decks_styles_is_refused_before_it_starts() {
        use std::os::unix::fs::PermissionsExt;
        let dir = tempfile::tempdir().unwrap();
        deck(dir.path());
        let fake = dir.path().join("fake-lmp");
        fs::write(
            &fake,
            "#!/bin/sh\nif [ \"$1\" = -h ]; then printf '* Atom styles:\\nsphere\\n* Pair styles:\\nlj/cut\\n* Fix styles\\ndeform enforce2d nve nve/limit viscous\\n* Compute styles:\\npair/local property/local\\n* Dump styles:\\ncustom local\\n'; exit 0; fi\ntouch ran\n",
        )
        .unwrap();
        fs::set_permissions(&fake, fs::Permissions::from_mode(0o755)).unwrap();
        let launcher = Launcher {
            lmp: fake.display().to_string(),
            kind: LaunchKind::Direct,
            ..Launcher::default()
        };
        let err = run_dir(dir.path(), &launcher).unwrap_err().to_string();
        assert!(
            err.contains("pair_style gran/hooke (package GRANULAR)"),
            "{err}"
        );
        assert!(!dir.path().join("ran").exists(), "the deck was started");
    }

    #[test]
    fn a_run_stopped_midway_is_partial_with_its_frame_files() {
        let dir = tempfile::tempdir().unwrap();
        deck(dir.path());
        fs::write(dir.path().join("restart.lmp"), "").unwrap();
        fs::create_dir(dir.path().join("frames")).unwrap();
        for f in [
            "atoms.000000000200.dump.gz",
            "atoms.000000000400.dump",
            "atoms.000000000400.dump.gz",
            "pairs.000000000200.dump.gz",
        ] {
            fs::write(dir.path().join("frames").join(f), "").unwrap();
        }
        let status = run_status(dir.path(), false);
        assert_eq!((status.state, status.frames), (RunState::Partial, 2));
    }

    #[test]
    fn a_directory_without_a_deck_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        let err = run_dir(dir.path(), &Launcher::default())
            .unwrap_err()
            .to_string();
        assert!(err.contains("no in.lmp"), "{err}");
    }
}

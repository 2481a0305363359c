//! Exclusive locks on a file (`flock`), taken without waiting (or, for a queue of
//! submissions, waiting: [`FileLock::take_waiting`]), with a record of the
//! holder (pid, host, SLURM job) written into the file so that a refused process can
//! name it. A run directory's `lock` (held by `shearperc run` and inherited by its
//! `lmp`) and an analysis' `OUT/.lock` are both one of these.

use std::fs::{self, File, OpenOptions};
use std::io::{self, Read, Seek, Write};
use std::os::fd::AsRawFd;
use std::os::unix::fs::MetadataExt;
use std::path::{Path, PathBuf};

/// A held lock (released when dropped).
#[derive(Debug)]
pub struct FileLock {
    file: File,
    path: PathBuf,
    /// The record written into the file: who holds the lock.
    pub holder: String,
    remove_on_drop: bool,
}

impl FileLock {
    /// Take the lock on `path` (created when missing) without waiting, trying
    /// `attempts` times 200 ms apart; `Ok(Err(holder))` when another process holds
    /// it, with the record that process wrote. With `remove_on_drop` the file is
    /// removed on release (so a directory is left as it was found); a process that
    /// opened it before the removal notices and locks the new file instead.
    pub fn try_take(
        path: &Path,
        attempts: u32,
        remove_on_drop: bool,
    ) -> io::Result<Result<FileLock, String>> {
        loop {
            let mut file = open_lock_file(path)?;
            let mut taken = false;
            for attempt in 0..attempts.max(1) {
                if attempt > 0 {
                    std::thread::sleep(std::time::Duration::from_millis(200));
                }
                if try_flock(&file, libc::LOCK_EX)? {
                    taken = true;
                    break;
                }
            }
            if !taken {
                let mut holder = String::new();
                let _ = file.read_to_string(&mut holder);
                let holder = holder.trim();
                return Ok(Err(if holder.is_empty() {
                    "another process (no record yet)".to_string()
                } else {
                    holder.to_string()
                }));
            }
            // the previous holder removed the file we opened and locked: lock the one
            // at `path` now
            if !is_file_at(&file, path) {
                continue;
            }
            let holder = write_holder_record(&mut file)?;
            return Ok(Ok(FileLock {
                file,
                path: path.to_path_buf(),
                holder,
                remove_on_drop,
            }));
        }
    }

    /// Take the lock on `path` (created when missing), waiting as long as another
    /// process holds it; the holder record is written as by [`FileLock::try_take`].
    pub fn take_waiting(path: &Path) -> io::Result<FileLock> {
        let mut file = open_lock_file(path)?;
        // SAFETY: flock on a descriptor this File owns; no memory is passed.
        if unsafe { libc::flock(file.as_raw_fd(), libc::LOCK_EX) } != 0 {
            return Err(io::Error::last_os_error());
        }
        let holder = write_holder_record(&mut file)?;
        Ok(FileLock {
            file,
            path: path.to_path_buf(),
            holder,
            remove_on_drop: false,
        })
    }

    /// The lock's descriptor (for a child process to inherit).
    pub fn raw_fd(&self) -> i32 {
        self.file.as_raw_fd()
    }
}

impl Drop for FileLock {
    fn drop(&mut self) {
        if self.remove_on_drop {
            // removed while still held; the lock goes with the descriptor just after
            let _ = fs::remove_file(&self.path);
        }
    }
}

/// The lock file at `path`, opened for reading the holder and writing its own record
/// (created when missing, never truncated before the lock is held).
fn open_lock_file(path: &Path) -> io::Result<File> {
    OpenOptions::new()
        .read(true)
        .write(true)
        .create(true)
        .truncate(false)
        .open(path)
}

/// Replace the record in a held lock file with this process's; the record.
fn write_holder_record(file: &mut File) -> io::Result<String> {
    let holder = holder_record();
    file.set_len(0)?;
    file.rewind()?;
    file.write_all(format!("{holder}\n").as_bytes())?;
    Ok(holder)
}

/// Whether `file` is the file at `path` (same device and inode).
fn is_file_at(file: &File, path: &Path) -> bool {
    match (file.metadata(), fs::metadata(path)) {
        (Ok(a), Ok(b)) => a.dev() == b.dev() && a.ino() == b.ino(),
        _ => false,
    }
}

/// Is the lock on `path` held by some process right now (and by whom)?
pub fn holder_of(path: &Path) -> Option<String> {
    let file = File::open(path).ok()?;
    match try_flock(&file, libc::LOCK_SH) {
        Ok(true) => None,
        _ => {
            let text = fs::read_to_string(path).unwrap_or_default();
            Some(text.trim().to_string())
        }
    }
}

/// `flock(fd, operation | LOCK_NB)`: Ok(false) when another open file holds a
/// conflicting lock. (std's File::try_lock is newer than this crate's rust-version.)
fn try_flock(file: &File, operation: i32) -> io::Result<bool> {
    // SAFETY: flock on a descriptor this File owns; no memory is passed.
    if unsafe { libc::flock(file.as_raw_fd(), operation | libc::LOCK_NB) } == 0 {
        return Ok(true);
    }
    let err = io::Error::last_os_error();
    if err.raw_os_error() == Some(libc::EWOULDBLOCK) {
        Ok(false)
    } else {
        Err(err)
    }
}

/// "pid 123 on host node7, SLURM job 4242 (array task 4240_3), since unix time ..."
fn holder_record() -> String {
    let host = fs::read_to_string("/proc/sys/kernel/hostname")
        .map(|h| h.trim().to_string())
        .unwrap_or_else(|_| "?".into());
    let mut record = format!("pid {} on host {host}", std::process::id());
    if let Ok(job) = std::env::var("SLURM_JOB_ID") {
        record.push_str(&format!(", SLURM job {job}"));
        if let (Ok(array), Ok(task)) = (
            std::env::var("SLURM_ARRAY_JOB_ID"),
            std::env::var("SLURM_ARRAY_TASK_ID"),
        ) {
            record.push_str(&format!(" (array task {array}_{task})"));
        }
    }
    let since = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_secs())
        .unwrap_or(0);
    record.push_str(&format!(", since unix time {since}"));
    record
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_second_taker_is_refused_with_the_holders_record() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join(".lock");
        let held = FileLock::try_take(&path, 1, true).unwrap().expect("free");
        assert!(held.holder.contains(&format!("pid {}", std::process::id())));
        let refused = FileLock::try_take(&path, 1, true).unwrap().unwrap_err();
        assert_eq!(refused, held.holder);
        assert_eq!(holder_of(&path).as_deref(), Some(held.holder.as_str()));
        drop(held);
        assert!(!path.exists(), "removed on release");
        assert!(holder_of(&path).is_none());
        let again = FileLock::try_take(&path, 1, false)
            .unwrap()
            .expect("free again");
        drop(again);
        assert!(path.exists(), "kept when asked");
    }
}

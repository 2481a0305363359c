//! Atomic writes: every file is written to a temporary name in the same directory
//! and renamed into place only when complete, so an interrupted or failed analysis
//! never leaves a file that looks finished.

use crate::error::{Error, Result};
use std::io::Write;
use std::path::{Path, PathBuf};

/// A file being written under a temporary name; [`Staged::commit`] renames it.
pub struct Staged {
    tmp: PathBuf,
    dest: PathBuf,
}

impl Staged {
    /// Stage `dest` (its directory must exist).
    pub fn new(dest: &Path) -> Staged {
        let name = dest
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let tmp = dest.with_file_name(format!(".{name}.partial-{}", std::process::id()));
        Staged {
            tmp,
            dest: dest.to_path_buf(),
        }
    }

    /// Where to write.
    pub fn path(&self) -> &Path {
        &self.tmp
    }

    /// Move into place.
    pub fn commit(self) -> Result<PathBuf> {
        std::fs::rename(&self.tmp, &self.dest).map_err(|e| Error::io(&self.dest, e))?;
        Ok(self.dest.clone())
    }
}

impl Drop for Staged {
    fn drop(&mut self) {
        // Left over only when not committed: remove the partial file.
        let _ = std::fs::remove_file(&self.tmp);
    }
}

/// Write `bytes` to `dest` atomically.
pub fn write_atomic(dest: &Path, bytes: &[u8]) -> Result<PathBuf> {
    let staged = Staged::new(dest);
    let mut f = std::fs::File::create(staged.path()).map_err(|e| Error::io(staged.path(), e))?;
    f.write_all(bytes)
        .and_then(|_| f.sync_all())
        .map_err(|e| Error::io(staged.path(), e))?;
    staged.commit()
}

/// Create an output directory (and its parents). A path that exists and is not a
/// directory is named as such, where the bare OS error would say only "File exists".
pub fn create_out_dir(dir: &Path) -> Result<()> {
    if dir.exists() && !dir.is_dir() {
        return Err(Error::Invalid(format!(
            "{}: the output path is a file, expected a directory (an earlier analysis' \
             directory, or a path that does not exist yet)",
            dir.display()
        )));
    }
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))
}

/// Fail early, naming `dir`, when a file cannot be created in it.
pub fn probe_writable(dir: &Path) -> Result<()> {
    let probe = dir.join(format!(".shearperc-write-test-{}", std::process::id()));
    std::fs::write(&probe, b"").map_err(|e| Error::io(dir, e))?;
    let _ = std::fs::remove_file(probe);
    Ok(())
}

//! An analysis' outputs committed as a whole. Every file is written into
//! `OUT/.staging/` first; only when all are there does [`StagedOutputs::commit`]
//! remove the old `summary.json`, remove the old outputs the analyzer owns, move the
//! new files into place, and write the new `summary.json` last, listing every file
//! it vouches for with its size and hash. So an analysis that fails before the
//! commit leaves the previous one untouched (its summary.json still matches its
//! files), and one killed during the commit leaves no summary.json at all.
//!
//! [`OutLock`] keeps two analyses from writing into one `OUT` at once.

use crate::error::{Error, Result};
use crate::lock::FileLock;
use crate::output::partial::fnv1a_file;
use crate::output::summary_json::OutputFile;
use std::path::{Path, PathBuf};

/// Name of the staging directory inside `OUT`.
pub const STAGING_DIR: &str = ".staging";
/// Name of the lock file inside `OUT` (removed when the analysis ends).
pub const LOCK_FILE: &str = ".lock";

/// Files the analyzer writes into `OUT` (besides summary.json), relative to `OUT`;
/// a commit removes the old ones the new analysis does not write again.
pub fn owned_outputs() -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = [
        "curves.csv",
        "exponents.csv",
        "exponents_rigid.csv",
        "rate_law.json",
        "per_frame.csv",
        "results.h5",
    ]
    .iter()
    .map(PathBuf::from)
    .collect();
    for name in crate::output::FIGURE_NAMES {
        for ext in ["png", "svg"] {
            files.push(Path::new("figures").join(format!("{name}.{ext}")));
        }
    }
    files
}

/// The lock on an output directory, held for a whole analysis.
#[derive(Debug)]
pub struct OutLock(#[allow(dead_code)] FileLock);

impl OutLock {
    /// Take `out/.lock`, or fail naming the process that holds it.
    pub fn take(out: &Path) -> Result<OutLock> {
        let path = out.join(LOCK_FILE);
        match FileLock::try_take(&path, 1, true).map_err(|e| Error::io(&path, e))? {
            Ok(lock) => Ok(OutLock(lock)),
            Err(holder) => Err(Error::input(
                out,
                format!(
                    "another analysis is writing into this output directory ({holder}; lock {}): wait for it, or give another --out",
                    path.display()
                ),
            )),
        }
    }
}

/// The staging directory of one analysis (removed when dropped uncommitted).
#[derive(Debug)]
pub struct StagedOutputs {
    out: PathBuf,
    dir: PathBuf,
}

impl StagedOutputs {
    /// Begin staging into `out/.staging` (what a killed analysis left there is
    /// removed; the caller holds the [`OutLock`]).
    pub fn begin(out: &Path) -> Result<StagedOutputs> {
        let dir = out.join(STAGING_DIR);
        if dir.exists() {
            std::fs::remove_dir_all(&dir).map_err(|e| Error::io(&dir, e))?;
        }
        std::fs::create_dir_all(&dir).map_err(|e| Error::io(&dir, e))?;
        Ok(StagedOutputs {
            out: out.to_path_buf(),
            dir,
        })
    }

    /// Where the outputs are written until the commit.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Move the staged `files` (paths inside [`StagedOutputs::dir`]) into `OUT`, then
    /// call `summary` with their list (sizes and hashes) to write summary.json.
    /// Returns the files' final paths.
    pub fn commit(
        self,
        files: &[PathBuf],
        summary: impl FnOnce(&[OutputFile]) -> Result<PathBuf>,
    ) -> Result<Vec<PathBuf>> {
        let relative: Vec<PathBuf> = files
            .iter()
            .map(|f| {
                f.strip_prefix(&self.dir)
                    .map(Path::to_path_buf)
                    .map_err(|_| Error::Invalid(format!("{} was not staged", f.display())))
            })
            .collect::<Result<_>>()?;
        // everything that can fail without touching the old analysis first
        let mut listed = Vec::new();
        for (staged, rel) in files.iter().zip(&relative) {
            let bytes = std::fs::metadata(staged)
                .map_err(|e| Error::io(staged, e))?
                .len();
            listed.push(OutputFile {
                path: rel.display().to_string(),
                bytes,
                fnv1a: format!("{:016x}", fnv1a_file(staged)?),
            });
            if let Some(parent) = self.out.join(rel).parent() {
                std::fs::create_dir_all(parent).map_err(|e| Error::io(parent, e))?;
            }
        }
        // from here on the old summary.json is gone until the new one is written
        let summary_path = self.out.join("summary.json");
        match std::fs::remove_file(&summary_path) {
            Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
                return Err(Error::io(&summary_path, e))
            }
            _ => {}
        }
        for old in owned_outputs() {
            if !relative.contains(&old) {
                let path = self.out.join(&old);
                match std::fs::remove_file(&path) {
                    Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
                        return Err(Error::io(&path, e))
                    }
                    _ => {}
                }
            }
        }
        let mut finals = Vec::new();
        for (staged, rel) in files.iter().zip(&relative) {
            let dest = self.out.join(rel);
            std::fs::rename(staged, &dest).map_err(|e| Error::io(&dest, e))?;
            finals.push(dest);
        }
        finals.push(summary(&listed)?);
        Ok(finals)
    }
}

impl Drop for StagedOutputs {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_commit_replaces_the_old_set_and_lists_the_new() {
        let out = tempfile::tempdir().unwrap();
        let out = out.path();
        std::fs::write(out.join("summary.json"), "old").unwrap();
        std::fs::write(out.join("exponents.csv"), "old").unwrap();
        std::fs::write(out.join("curves.csv"), "old").unwrap();
        std::fs::write(out.join("REPORT.md"), "not ours").unwrap();
        let staged = StagedOutputs::begin(out).unwrap();
        let curves = staged.dir().join("curves.csv");
        std::fs::write(&curves, "new").unwrap();
        let written = staged
            .commit(std::slice::from_ref(&curves), |files| {
                assert_eq!(files.len(), 1);
                assert_eq!(files[0].path, "curves.csv");
                assert_eq!(files[0].bytes, 3);
                assert_eq!(
                    files[0].fnv1a,
                    format!("{:016x}", crate::output::partial::fnv1a(b"new"))
                );
                assert!(!out.join("summary.json").exists(), "old summary gone first");
                crate::output::write_atomic(&out.join("summary.json"), b"new")
            })
            .unwrap();
        assert_eq!(written.len(), 2);
        assert_eq!(
            std::fs::read_to_string(out.join("curves.csv")).unwrap(),
            "new"
        );
        assert!(
            !out.join("exponents.csv").exists(),
            "old outputs not rewritten are removed"
        );
        assert!(
            out.join("REPORT.md").exists(),
            "files the analyzer does not own stay"
        );
        assert!(!out.join(STAGING_DIR).exists());
    }

    #[test]
    fn a_failed_analysis_leaves_the_old_set_and_no_staging() {
        let out = tempfile::tempdir().unwrap();
        let out = out.path();
        std::fs::write(out.join("summary.json"), "old").unwrap();
        {
            let staged = StagedOutputs::begin(out).unwrap();
            std::fs::write(staged.dir().join("curves.csv"), "new").unwrap();
        }
        assert_eq!(
            std::fs::read_to_string(out.join("summary.json")).unwrap(),
            "old"
        );
        assert!(!out.join("curves.csv").exists() && !out.join(STAGING_DIR).exists());
    }

    #[test]
    fn a_second_analysis_into_one_out_is_refused_naming_the_holder() {
        let out = tempfile::tempdir().unwrap();
        let held = OutLock::take(out.path()).unwrap();
        let e = OutLock::take(out.path()).unwrap_err().to_string();
        assert!(
            e.contains(&format!("pid {}", std::process::id())) && e.contains("another analysis"),
            "{e}"
        );
        drop(held);
        OutLock::take(out.path()).unwrap();
    }
}

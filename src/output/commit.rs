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
/// The file that marks `OUT/.staging` as made by shearperc (so that only such a
/// directory is ever removed).
pub const STAGING_MARKER: &str = ".shearperc-staging";

/// Refuse an output directory whose last commit was cut short: summary.json is missing
/// and the marked staging directory is still there, so its files may come from two
/// analyses. (`shearperc fit` and `figures` would otherwise draw from them.)
pub fn refuse_interrupted(out: &Path) -> Result<()> {
    if !out.join("summary.json").exists() && out.join(STAGING_DIR).join(STAGING_MARKER).is_file() {
        return Err(Error::input(
            out,
            format!(
                "an analysis was stopped while it moved its outputs in (summary.json is missing \
                 and {STAGING_DIR}/ is left), so the files here may come from two analyses: run \
                 shearperc-analyze into it again"
            ),
        ));
    }
    Ok(())
}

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
        if dir.symlink_metadata().is_ok() {
            // only a staging directory of ours (marked) is removed; anything else of
            // that name is the user's
            if !dir.join(STAGING_MARKER).is_file() {
                return Err(Error::input(
                    &dir,
                    format!(
                        "exists but was not made by shearperc (it has no {STAGING_MARKER}): \
                         move it away, since the analysis stages its outputs there"
                    ),
                ));
            }
            std::fs::remove_dir_all(&dir).map_err(|e| Error::io(&dir, e))?;
        }
        std::fs::create_dir_all(&dir).map_err(|e| Error::io(&dir, e))?;
        let marker = dir.join(STAGING_MARKER);
        std::fs::write(
            &marker,
            format!(
                "outputs staged by shearperc {} (pid {})\n",
                env!("CARGO_PKG_VERSION"),
                std::process::id()
            ),
        )
        .map_err(|e| Error::io(&marker, e))?;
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

/// `value` as pretty JSON at the depth of a top-level value of summary.json: every
/// line after the first indented by two spaces, as serde_json's pretty writer does
/// (JSON strings hold no raw newline), struct fields in their declared order.
pub fn summary_value<T: serde::Serialize + ?Sized>(value: &T) -> Result<String> {
    Ok(serde_json::to_string_pretty(value)
        .map_err(|e| Error::Invalid(format!("summary.json: {e}")))?
        .replace('\n', "\n  "))
}

/// The top-level entries of a summary.json in file order, each value as its text.
struct OrderedEntries(Vec<(String, Box<serde_json::value::RawValue>)>);

impl<'de> serde::Deserialize<'de> for OrderedEntries {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        struct Visit;
        impl<'de> serde::de::Visitor<'de> for Visit {
            type Value = OrderedEntries;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a JSON object")
            }
            fn visit_map<M: serde::de::MapAccess<'de>>(
                self,
                mut map: M,
            ) -> std::result::Result<OrderedEntries, M::Error> {
                let mut entries = Vec::new();
                while let Some(entry) = map.next_entry()? {
                    entries.push(entry);
                }
                Ok(OrderedEntries(entries))
            }
        }
        d.deserialize_map(Visit)
    }
}

/// A summary.json edited in place: keys keep their order and every value not
/// replaced keeps its text, so the file reads as the analyzer wrote it.
struct SummaryText {
    path: PathBuf,
    entries: Vec<(String, String)>,
}

impl SummaryText {
    fn read(path: &Path) -> Result<SummaryText> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        let OrderedEntries(raw) = serde_json::from_str(&text).map_err(|e| {
            Error::parse(path, e.line() as u64, format!("invalid summary.json: {e}"))
        })?;
        Ok(SummaryText {
            path: path.to_path_buf(),
            entries: raw
                .into_iter()
                .map(|(k, v)| (k, v.get().to_string()))
                .collect(),
        })
    }

    /// The value of `key`, parsed.
    fn get<T: serde::de::DeserializeOwned>(&self, key: &str) -> Result<Option<T>> {
        self.entries
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, v)| {
                serde_json::from_str(v)
                    .map_err(|e| Error::input(&self.path, format!("summary.json \"{key}\": {e}")))
            })
            .transpose()
    }

    /// Set `key` to `value` (in its place, or appended), spelled as the analyzer's
    /// writer spells it.
    fn set<T: serde::Serialize + ?Sized>(&mut self, key: &str, value: &T) -> Result<()> {
        let text = summary_value(value)?;
        match self.entries.iter_mut().find(|(k, _)| k == key) {
            Some((_, v)) => *v = text,
            None => self.entries.push((key.to_string(), text)),
        }
        Ok(())
    }

    fn text(&self) -> String {
        let body: Vec<String> = self
            .entries
            .iter()
            .map(|(k, v)| format!("  {}: {v}", serde_json::Value::from(k.as_str())))
            .collect();
        format!("{{\n{}\n}}", body.join(",\n"))
    }
}

/// Rewrite some outputs of a committed analysis (`shearperc fit`, `shearperc
/// figures`) as one step, the way an analysis commits its set: under `OUT/.lock`,
/// written into `OUT/.staging` by `write` (which returns the staged paths), then the
/// old summary.json removed, the files of `owned` (paths relative to `OUT`) that
/// `write` did not write again removed, the new ones moved in, and summary.json
/// written last with the sizes and hashes of these files replaced (the other files'
/// entries kept) and the keys `edit` returns set. Without a summary.json in `OUT`
/// (not an analysis directory) the files are moved in and no summary is written.
/// Returns the files' final paths.
pub fn rewrite_outputs(
    out: &Path,
    owned: &[PathBuf],
    write: impl FnOnce(&Path) -> Result<Vec<PathBuf>>,
    edit: impl FnOnce() -> Result<Vec<(&'static str, String)>>,
) -> Result<Vec<PathBuf>> {
    crate::output::create_out_dir(out)?;
    let _lock = OutLock::take(out)?;
    refuse_interrupted(out)?;
    let summary_path = out.join("summary.json");
    let summary = match summary_path.exists() {
        true => Some(SummaryText::read(&summary_path)?),
        false => None,
    };
    let staged = StagedOutputs::begin(out)?;
    let files = write(staged.dir())?;
    let edits = edit()?;
    let (listed, relative) = list_staged(out, &staged.dir, &files)?;
    let new_summary = match &summary {
        Some(old) => Some(updated_summary(old, owned, &listed, edits)?),
        None => None,
    };
    // from here on the old summary.json is gone until the new one is written
    if summary.is_some() {
        std::fs::remove_file(&summary_path).map_err(|e| Error::io(&summary_path, e))?;
    }
    let mut finals = move_in(out, owned, &files, &relative)?;
    if let Some(new) = new_summary {
        finals.push(crate::output::write_atomic(
            &summary_path,
            new.text().as_bytes(),
        )?);
    }
    Ok(finals)
}

/// The staged `files`' summary.json entries (path relative to the staging directory,
/// size, hash) and their paths relative to `OUT`, whose parent directories are made.
fn list_staged(
    out: &Path,
    staging: &Path,
    files: &[PathBuf],
) -> Result<(Vec<OutputFile>, Vec<PathBuf>)> {
    let mut listed = Vec::new();
    let mut relative = Vec::new();
    for f in files {
        let rel = f
            .strip_prefix(staging)
            .map(Path::to_path_buf)
            .map_err(|_| Error::Invalid(format!("{} was not staged", f.display())))?;
        let bytes = std::fs::metadata(f).map_err(|e| Error::io(f, e))?.len();
        listed.push(OutputFile {
            path: rel.display().to_string(),
            bytes,
            fnv1a: format!("{:016x}", fnv1a_file(f)?),
        });
        if let Some(parent) = out.join(&rel).parent() {
            std::fs::create_dir_all(parent).map_err(|e| Error::io(parent, e))?;
        }
        relative.push(rel);
    }
    Ok((listed, relative))
}

/// `old` summary.json with the `files` entries of `listed` replaced or appended (the
/// `owned` ones not written again dropped) and the keys of `edits` set.
fn updated_summary(
    old: &SummaryText,
    owned: &[PathBuf],
    listed: &[OutputFile],
    edits: Vec<(&'static str, String)>,
) -> Result<SummaryText> {
    let mut entries: Vec<OutputFile> = old.get("files")?.unwrap_or_default();
    let stale: Vec<String> = owned.iter().map(|p| p.display().to_string()).collect();
    // a replaced file keeps its place in the list; a new one is appended
    entries.retain(|e| !stale.contains(&e.path) || listed.iter().any(|f| f.path == e.path));
    for f in listed {
        match entries.iter_mut().find(|e| e.path == f.path) {
            Some(e) => *e = f.clone(),
            None => entries.push(f.clone()),
        }
    }
    let mut new = SummaryText {
        path: old.path.clone(),
        entries: old.entries.clone(),
    };
    new.set("files", &entries)?;
    for (key, text) in edits {
        match new.entries.iter_mut().find(|(k, _)| k == key) {
            Some((_, v)) => *v = text,
            None => new.entries.push((key.to_string(), text)),
        }
    }
    Ok(new)
}

/// Remove the `owned` files (relative to `out`) not written again, then move the
/// staged `files` to `out/relative`; their final paths.
fn move_in(
    out: &Path,
    owned: &[PathBuf],
    files: &[PathBuf],
    relative: &[PathBuf],
) -> Result<Vec<PathBuf>> {
    for old in owned {
        if !relative.contains(old) {
            let path = out.join(old);
            match std::fs::remove_file(&path) {
                Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
                    return Err(Error::io(&path, e))
                }
                _ => {}
            }
        }
    }
    let mut finals = Vec::new();
    for (staged_file, rel) in files.iter().zip(relative) {
        let dest = out.join(rel);
        std::fs::rename(staged_file, &dest).map_err(|e| Error::io(&dest, e))?;
        finals.push(dest);
    }
    Ok(finals)
}

impl Drop for StagedOutputs {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// summary.json edited in place reads back as serde_json's pretty writer would
    /// write the edited value: untouched values keep their text and the keys their
    /// order.
    #[test]
    fn summary_text_edits_keep_order_and_spelling() {
        #[derive(serde::Serialize)]
        struct S {
            zeta: u32,
            files: Vec<OutputFile>,
            alpha: Vec<f64>,
            nested: Option<Vec<Vec<u8>>>,
        }
        let file = |p: &str| OutputFile {
            path: p.into(),
            bytes: 3,
            fnv1a: "00ff".into(),
        };
        let mut s = S {
            zeta: 1,
            files: vec![file("a")],
            alpha: vec![0.1, 1e-5],
            nested: Some(vec![vec![1], vec![]]),
        };
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("summary.json");
        std::fs::write(&path, serde_json::to_string_pretty(&s).unwrap()).unwrap();
        let mut text = SummaryText::read(&path).unwrap();
        assert_eq!(text.text(), serde_json::to_string_pretty(&s).unwrap());
        s.files.push(file("b/c.svg"));
        s.nested = None;
        text.set("files", &s.files).unwrap();
        text.set("nested", &s.nested).unwrap();
        assert_eq!(text.text(), serde_json::to_string_pretty(&s).unwrap());
        assert_eq!(
            text.get::<Vec<OutputFile>>("files").unwrap().unwrap(),
            s.files
        );
    }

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

//! The per-run cache in `OUT/.cache/run-HASH.json`: a finished run's
//! [`RunData`] as JSON, so a killed analysis resumes with the runs it had done.
//! The file name is a hash of everything the result depends on; a cache file
//! that does not parse is ignored (the run is analyzed again).

use crate::error::{Error, Result};
use crate::frame::sweep::RunData;
use crate::output::partial::{fnv1a, RunIdentity};
use crate::output::write_atomic;
use crate::read::dump::Run;
use crate::reduce::runs::SweepSpec;
use std::path::{Path, PathBuf};

/// The cache file of a run in `dir`: a hash of the dumps' content identity (size and
/// the xxh3-128 hash of every byte, beside the hashes of their first and last 64 KiB:
/// [`RunIdentity`], the same identity a partial result records), run.json's bytes, the
/// sweep `spec` (grid and options). An edit anywhere in a dump, even one that keeps its size, both ends
/// and its modification time, gets a new entry. Neither paths nor
/// modification times enter: a copy that keeps both (`cp -p`, `rsync -a`) but changes
/// the content gets a new entry, and a moved run keeps its entry.
pub fn entry(dir: &Path, run: &Run, spec: &SweepSpec) -> Result<PathBuf> {
    let identity = RunIdentity::of(run)?;
    let run_json = run.run_json.as_bytes();
    let text = format!(
        "{}|{}|{}|{}|{}|{:016x}|{:?}|{:?}|{:?}|{}|{:?}|{}",
        env!("CARGO_PKG_VERSION"),
        identity.atoms.size,
        identity.atoms.head,
        identity.atoms.tail,
        format_args!(
            "{}:{}:{}:{:?}:{:?}",
            identity.pairs.size,
            identity.pairs.head,
            identity.pairs.tail,
            identity.atoms.content,
            identity.pairs.content
        ),
        fnv1a(run_json),
        spec.thresholds,
        spec.settings.pair_columns,
        spec.settings.critical,
        spec.settings.threshold_unit.as_str(),
        spec.settings.max_frames,
        spec.settings.rigidity,
    );
    Ok(dir.join(format!("{PREFIX}{:016x}.json", fnv1a(text.as_bytes()))))
}

/// Remove the entries in `dir` that none of `used` is: cache files of inputs this
/// analysis no longer has, or made with other grids or options.
pub fn clean(dir: &Path, used: &[PathBuf]) -> Result<usize> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Ok(0);
    };
    let mut removed = 0;
    for e in entries.filter_map(|e| e.ok()) {
        let path = e.path();
        let name = e.file_name().to_string_lossy().into_owned();
        if name.starts_with(PREFIX) && name.ends_with(".json") && !used.contains(&path) {
            std::fs::remove_file(&path).map_err(|e| Error::io(&path, e))?;
            removed += 1;
        }
    }
    Ok(removed)
}

/// File-name prefix of the cache entries.
const PREFIX: &str = "run-";

/// The cached data at `path`, if it exists and parses.
pub fn read(path: &Path) -> Option<RunData> {
    let bytes = std::fs::read(path).ok()?;
    serde_json::from_slice(&bytes).ok()
}

/// Store `data` at `path` (creating the cache directory).
pub fn write(path: &Path, data: &RunData) -> Result<PathBuf> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    }
    let json = serde_json::to_vec(data).map_err(|e| Error::Invalid(format!("cache: {e}")))?;
    write_atomic(path, &json)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_and_unreadable_entries() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join(".cache").join("run-0.json");
        let data = RunData::default();
        write(&path, &data).unwrap();
        assert!(read(&path).is_some());
        std::fs::write(&path, b"{not json").unwrap();
        assert!(read(&path).is_none());
    }

    /// The key follows the content, not paths or modification times (issue 13: an
    /// edit that kept size and mtime reused a stale entry); unused entries go.
    #[test]
    fn entries_are_keyed_by_content_and_cleaned() {
        use crate::read::dump::writer::{write_run, WriteOptions};
        use crate::read::lattice::{lattice_frames, LatticeKind};
        let root = tempfile::tempdir().unwrap();
        let make = |name: &str, seed: u64| {
            let dir = root.path().join(name);
            let frames = lattice_frames(LatticeKind::Square, 4, 2, seed);
            write_run(
                &dir,
                &frames,
                &WriteOptions::default(),
                serde_json::json!({}),
            )
            .unwrap();
            Run::open(&dir).unwrap()
        };
        let key = SweepSpec {
            thresholds: vec![0.5f64.to_bits()],
            settings: crate::reduce::runs::SweepSettings {
                threshold_unit: crate::frame::thresholds::ThresholdUnit::Force,
                pair_columns: None,
                max_frames: None,
                rigidity: false,
                critical: None,
            },
        };
        let cache = root.path().join(".cache");
        let a = make("a", 1);
        let moved = make("b", 1);
        let other = make("c", 2);
        let entry_a = entry(&cache, &a, &key).unwrap();
        assert_eq!(
            entry_a,
            entry(&cache, &moved, &key).unwrap(),
            "same content, same entry"
        );
        assert_ne!(entry_a, entry(&cache, &other, &key).unwrap());
        let other_grid = SweepSpec {
            thresholds: vec![0.25f64.to_bits()],
            ..key.clone()
        };
        assert_ne!(entry_a, entry(&cache, &a, &other_grid).unwrap());
        // same size and mtime, other content
        let atoms = std::fs::read(&a.atoms).unwrap();
        let mtime = std::fs::metadata(&a.atoms).unwrap().modified().unwrap();
        let mut edited = atoms.clone();
        let k = edited.len() - 3;
        edited[k] = if edited[k] == b'1' { b'2' } else { b'1' };
        std::fs::write(&a.atoms, &edited).unwrap();
        std::fs::File::options()
            .write(true)
            .open(&a.atoms)
            .unwrap()
            .set_modified(mtime)
            .unwrap();
        assert_ne!(entry_a, entry(&cache, &a, &key).unwrap());
        write(&entry_a, &RunData::default()).unwrap();
        let kept = entry(&cache, &other, &key).unwrap();
        write(&kept, &RunData::default()).unwrap();
        assert_eq!(clean(&cache, std::slice::from_ref(&kept)).unwrap(), 1);
        assert!(kept.is_file() && !entry_a.exists());
    }
}

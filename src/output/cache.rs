//! The per-run cache in `OUT/.cache/run-HASH.json`: a finished run's
//! [`RunData`] as JSON, so a killed analysis resumes with the runs it had done.
//! The file name is a hash of everything the result depends on; a cache file
//! that does not parse is ignored (the run is analysed again).

use crate::error::{Error, Result};
use crate::frame::analysis::RunData;
use crate::output::write_atomic;
use crate::read::dump::{PairColumns, Run};
use std::path::{Path, PathBuf};

/// What a run's result depends on besides its files and the threshold grid.
#[derive(Clone, Copy, Debug)]
pub struct CacheKey<'a> {
    /// Pair-column roles from the command line.
    pub pair_columns: &'a Option<PairColumns>,
    /// Frame limit per run.
    pub max_frames: Option<usize>,
    /// Whether rigid clusters were computed.
    pub rigidity: bool,
    /// The g(r) options (the pair counts are part of the cached data).
    pub critical: &'a Option<crate::frame::critical::CriticalOptions>,
    /// Unit of the thresholds.
    pub threshold_unit: crate::frame::ThresholdUnit,
}

/// The cache file of a run in `dir`: a hash of the dump files' paths, sizes and
/// modification times, run.json, the grid and `key`.
pub fn entry(dir: &Path, run: &Run, thresholds: &[f64], key: CacheKey) -> PathBuf {
    use std::hash::{Hash, Hasher};
    let mut h = std::collections::hash_map::DefaultHasher::new();
    env!("CARGO_PKG_VERSION").hash(&mut h);
    for p in [&run.atoms, &run.pairs, &run.dir.join("run.json")] {
        p.hash(&mut h);
        if let Ok(m) = std::fs::metadata(p) {
            m.len().hash(&mut h);
            m.modified()
                .ok()
                .and_then(|t| t.duration_since(std::time::UNIX_EPOCH).ok())
                .map(|d| d.as_nanos())
                .hash(&mut h);
        }
    }
    for t in thresholds {
        t.to_bits().hash(&mut h);
    }
    format!("{:?}", key.pair_columns).hash(&mut h);
    format!("{:?}", key.critical).hash(&mut h);
    key.threshold_unit.as_str().hash(&mut h);
    key.max_frames.hash(&mut h);
    key.rigidity.hash(&mut h);
    dir.join(format!("run-{:016x}.json", h.finish()))
}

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
}

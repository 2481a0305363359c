//! The identity of a run's dump files, as a partial records it: size, content hash, both ends' hashes and modification time; and the record a pruned run keeps (DUMPS_DELETED).

use crate::error::{Error, Result};
use crate::output::seal::{self};
use crate::read::dump::Run;
use serde::{Deserialize, Serialize};
use std::io::{Read, Seek, SeekFrom};
use std::path::Path;

/// Bytes hashed at each end of a dump file for its identity.
const IDENTITY_BYTES: u64 = 1 << 16;

/// One input file's identity: its content (size and the xxh3-128 hash of every byte),
/// plus its modification time and FNV-1a hashes of its first and last 64 KiB (the first
/// and last frame of a text dump, or the gzip members holding them), which is all that
/// partials written before the content hash record.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct FileIdentity {
    /// Path as given.
    pub path: String,
    /// Size, bytes.
    pub size: u64,
    /// Modification time, ns since the Unix epoch (0 when unknown).
    pub mtime_ns: u128,
    /// FNV-1a 64 of the first bytes, hex.
    pub head: String,
    /// FNV-1a 64 of the last bytes, hex.
    pub tail: String,
    /// xxh3-128 of every byte, hex (None in partials written before it existed: their
    /// dumps are identified by size and both ends only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub content: Option<String>,
}

impl FileIdentity {
    /// Identify `path` by its content: every byte hashed (one read of the file; about
    /// 0.3 s for the 1.2 GB of an N = 16384 run of 1000 frames from the page cache).
    pub fn of(path: &Path) -> Result<FileIdentity> {
        let mut id = FileIdentity::of_ends(path)?;
        let mut f = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
        id.content = Some(format!("{:032x}", seal::hash_from(&mut f, 0, path)?.0));
        Ok(id)
    }

    /// Size, modification time and both 64 KiB ends only (no content hash): what tells
    /// at once whether a file is still being written.
    pub fn of_ends(path: &Path) -> Result<FileIdentity> {
        let mut f = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
        let meta = f.metadata().map_err(|e| Error::io(path, e))?;
        let size = meta.len();
        let mtime_ns = meta
            .modified()
            .ok()
            .and_then(|t| t.duration_since(std::time::UNIX_EPOCH).ok())
            .map(|d| d.as_nanos())
            .unwrap_or(0);
        let mut read_at = |offset: u64| -> Result<String> {
            let mut buf = Vec::new();
            f.seek(SeekFrom::Start(offset))
                .and_then(|_| (&mut f).take(IDENTITY_BYTES).read_to_end(&mut buf))
                .map_err(|e| Error::io(path, e))?;
            Ok(format!("{:016x}", fnv1a(&buf)))
        };
        let head = read_at(0)?;
        let tail = read_at(size.saturating_sub(IDENTITY_BYTES))?;
        Ok(FileIdentity {
            path: path.display().to_string(),
            size,
            mtime_ns,
            head,
            tail,
            content: None,
        })
    }

    /// Neither written nor replaced since `earlier` was taken: the same size,
    /// modification time and ends (a file being written changes its size or mtime).
    pub fn unchanged_since(&self, earlier: &FileIdentity) -> bool {
        self.size == earlier.size
            && self.mtime_ns == earlier.mtime_ns
            && self.head == earlier.head
            && self.tail == earlier.tail
    }

    /// The same content, wherever it lives: size and content hash when both identities
    /// have one, else (an older partial's) size and the hashes of both ends.
    pub fn same_content(&self, other: &FileIdentity) -> bool {
        match (&self.content, &other.content) {
            (Some(a), Some(b)) => self.size == other.size && a == b,
            _ => self.size == other.size && self.head == other.head && self.tail == other.tail,
        }
    }

    /// The same content, checked on every byte: both identities carry a content hash
    /// and they agree. What licenses deleting a dump.
    pub fn same_every_byte(&self, other: &FileIdentity) -> bool {
        matches!((&self.content, &other.content), (Some(a), Some(b)) if a == b)
            && self.size == other.size
    }
}

/// FNV-1a, 64 bit: a stable hash (unlike std's `DefaultHasher`, which may change
/// between Rust releases) for file identities.
pub fn fnv1a(bytes: &[u8]) -> u64 {
    fnv1a_extend(FNV_OFFSET, bytes)
}

const FNV_OFFSET: u64 = 0xcbf2_9ce4_8422_2325;

/// Continue an FNV-1a 64 hash `h` over `bytes`.
fn fnv1a_extend(mut h: u64, bytes: &[u8]) -> u64 {
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    h
}

/// FNV-1a 64 of a whole file, read in blocks.
pub fn fnv1a_file(path: &Path) -> Result<u64> {
    let mut f = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    let mut h = FNV_OFFSET;
    let mut buf = vec![0u8; 1 << 16];
    loop {
        let n = f.read(&mut buf).map_err(|e| Error::io(path, e))?;
        if n == 0 {
            return Ok(h);
        }
        h = fnv1a_extend(h, &buf[..n]);
    }
}

/// The identity of a run's inputs: its two dumps.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct RunIdentity {
    /// The atoms dump.
    pub atoms: FileIdentity,
    /// The pairs dump.
    pub pairs: FileIdentity,
}

impl RunIdentity {
    /// Identify a run's dumps by their content ([`FileIdentity::of`]).
    pub fn of(run: &Run) -> Result<RunIdentity> {
        Ok(RunIdentity {
            atoms: FileIdentity::of(&run.atoms)?,
            pairs: FileIdentity::of(&run.pairs)?,
        })
    }

    /// Whether neither dump was written or replaced since `earlier`
    /// ([`FileIdentity::unchanged_since`]; no content is read).
    pub fn unchanged_since(run: &Run, earlier: &RunIdentity) -> Result<bool> {
        Ok(
            FileIdentity::of_ends(&run.atoms)?.unchanged_since(&earlier.atoms)
                && FileIdentity::of_ends(&run.pairs)?.unchanged_since(&earlier.pairs),
        )
    }

    /// The same dumps' content (see [`FileIdentity::same_content`]).
    pub fn same_content(&self, other: &RunIdentity) -> bool {
        self.atoms.same_content(&other.atoms) && self.pairs.same_content(&other.pairs)
    }

    /// The same sizes and the same hashes of both 64 KiB ends of both dumps (what
    /// older partials knew of their dumps): a partial of these dumps, or of others made
    /// to look like them.
    pub fn same_size_and_ends(&self, other: &RunIdentity) -> bool {
        [(&self.atoms, &other.atoms), (&self.pairs, &other.pairs)]
            .iter()
            .all(|(a, b)| a.size == b.size && a.head == b.head && a.tail == b.tail)
    }

    /// Both dumps checked on every byte (see [`FileIdentity::same_every_byte`]).
    pub fn same_every_byte(&self, other: &RunIdentity) -> bool {
        self.atoms.same_every_byte(&other.atoms) && self.pairs.same_every_byte(&other.pairs)
    }

    /// Whether this identity carries content hashes (partials written before them do not).
    pub fn has_content_hashes(&self) -> bool {
        self.atoms.content.is_some() && self.pairs.content.is_some()
    }
}

pub use crate::read::dump::run::DUMPS_DELETED_FILE;

/// What `DUMPS_DELETED` records (JSON): the deleted dumps as they were, and the
/// partial results that were checked to hold every one of their frames.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct DumpsDeleted {
    /// The atoms and pairs dumps, as identified before deletion.
    pub dumps: RunIdentity,
    /// The verified partial results, as absolute paths when they were checked.
    pub partials: Vec<String>,
    /// Frames of the run (every planned frame, checked in each partial).
    pub frames: u64,
    /// Bytes deleted.
    pub bytes: u64,
    /// Which program deleted them, and when (seconds since the Unix epoch).
    pub deleted_by: String,
    pub unix_time: u64,
}

impl DumpsDeleted {
    /// The record in `dir`, if there is one; an unreadable record is an error naming it.
    pub fn read(dir: &Path) -> Result<Option<DumpsDeleted>> {
        let path = dir.join(DUMPS_DELETED_FILE);
        let text = match std::fs::read_to_string(&path) {
            Ok(t) => t,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
            Err(e) => return Err(Error::io(&path, e)),
        };
        serde_json::from_str(&text)
            .map(Some)
            .map_err(|e| Error::input(&path, format!("not a readable DUMPS_DELETED record: {e}")))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fnv1a_reference_values() {
        // Published FNV-1a 64 test vectors.
        assert_eq!(fnv1a(b""), 0xcbf29ce484222325);
        assert_eq!(fnv1a(b"a"), 0xaf63dc4c8601ec8c);
        assert_eq!(fnv1a(b"foobar"), 0x85944171f73967e8);
    }
}

//! The seal of a partial result: a whole-file checksum in the HDF5 user block, checked
//! before libhdf5 parses a byte of the file.
//!
//! A partial is written with a 512-byte user block (HDF5 reserves the file's first bytes
//! for the application and puts its superblock after them, so h5py and every HDF5 tool
//! still read the file). When the HDF5 file is closed, the user block gets a short text
//! header: a magic line, the xxh3-128 hash of every byte after the user block, and that
//! length. A reader checks the header and the hash first; a flipped, truncated or
//! appended byte anywhere is then refused with a message naming the file, instead of
//! reaching libhdf5's parsers, which can crash or hang on damaged metadata (issue 28:
//! 77 SIGSEGV and 3 hangs in 8,799 byte flips of one unsealed partial).
//!
//! Partials written before the seal existed start with the HDF5 signature itself; they
//! are read unverified ([`Seal::Unsealed`]). A file that starts with neither is refused.

use crate::error::{Error, Result};
use std::io::{Read, Seek, SeekFrom, Write};
use std::path::Path;
use xxhash_rust::xxh3::Xxh3;

/// Size of the user block that holds the seal (HDF5: a power of two, at least 512).
pub const USER_BLOCK: u64 = 512;
/// First line of a seal.
const MAGIC: &str = "shearperc partial seal 1";
/// The HDF5 format signature, at offset 0 of a file without a user block.
const HDF5_SIGNATURE: &[u8; 8] = b"\x89HDF\r\n\x1a\n";

/// What the start of a partial said.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Seal {
    /// The seal's hash and length match the file.
    Verified { xxh3_128: String },
    /// No seal: a partial written before seals existed (the file starts with the HDF5
    /// signature). Read unverified.
    Unsealed,
}

/// xxh3-128 of bytes `from..` of `file`, and how many bytes that was (read in 1 MiB
/// blocks; also the content hash of a dump, `output::partial::FileIdentity`).
pub(crate) fn hash_from(file: &mut std::fs::File, from: u64, path: &Path) -> Result<(u128, u64)> {
    file.seek(SeekFrom::Start(from))
        .map_err(|e| Error::io(path, e))?;
    let mut hasher = Xxh3::new();
    let mut buf = vec![0u8; 1 << 20];
    let mut len = 0u64;
    loop {
        let n = file.read(&mut buf).map_err(|e| Error::io(path, e))?;
        if n == 0 {
            return Ok((hasher.digest128(), len));
        }
        hasher.update(&buf[..n]);
        len += n as u64;
    }
}

fn header(hash: u128, len: u64) -> Vec<u8> {
    let mut h = format!("{MAGIC}\nxxh3-128 {hash:032x}\nbytes {len}\n").into_bytes();
    h.resize(USER_BLOCK as usize, 0);
    h
}

/// Seal the closed HDF5 file at `path`, which was created with a [`USER_BLOCK`]-byte
/// user block: hash everything after it and write the header into it.
pub fn seal(path: &Path) -> Result<()> {
    let mut file = std::fs::OpenOptions::new()
        .read(true)
        .write(true)
        .open(path)
        .map_err(|e| Error::io(path, e))?;
    let (hash, len) = hash_from(&mut file, USER_BLOCK, path)?;
    file.seek(SeekFrom::Start(0))
        .and_then(|_| file.write_all(&header(hash, len)))
        .and_then(|_| file.sync_all())
        .map_err(|e| Error::io(path, e))
}

/// Check the seal of the partial at `path` before anything parses it.
pub fn verify(path: &Path) -> Result<Seal> {
    let mut file = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    let size = file.metadata().map_err(|e| Error::io(path, e))?.len();
    let mut block = vec![0u8; USER_BLOCK.min(size) as usize];
    file.read_exact(&mut block)
        .map_err(|e| Error::io(path, e))?;
    if block.starts_with(HDF5_SIGNATURE) {
        return Ok(Seal::Unsealed);
    }
    let refuse = |what: String| {
        Error::input(
            path,
            format!("{what}: the file was damaged or changed after it was written; remake it from its run (`shearperc-analyze RUN --partial FILE`)"),
        )
    };
    if !block.starts_with(MAGIC.as_bytes()) {
        return Err(Error::input(
            path,
            format!(
                "not a partial result: it starts with neither a shearperc seal (\"{MAGIC}\") nor the HDF5 signature"
            ),
        ));
    }
    if size < USER_BLOCK {
        return Err(refuse(format!(
            "{size} bytes, shorter than the seal's {USER_BLOCK}-byte block"
        )));
    }
    // The header is text up to the first NUL: three lines.
    let text_end = block.iter().position(|&b| b == 0).unwrap_or(block.len());
    let text = std::str::from_utf8(&block[..text_end])
        .map_err(|_| refuse("the seal is not text".into()))?;
    let mut lines = text.lines();
    let _magic = lines.next();
    let hash = lines
        .next()
        .and_then(|l| l.strip_prefix("xxh3-128 "))
        .filter(|h| h.len() == 32)
        .and_then(|h| u128::from_str_radix(h, 16).ok())
        .ok_or_else(|| refuse("the seal's hash line is not `xxh3-128 <32 hex digits>`".into()))?;
    let len = lines
        .next()
        .and_then(|l| l.strip_prefix("bytes "))
        .and_then(|n| n.parse::<u64>().ok())
        .ok_or_else(|| refuse("the seal's length line is not `bytes <count>`".into()))?;
    if block[text_end..].iter().any(|&b| b != 0) || lines.next().is_some() {
        return Err(refuse(
            "the seal's block holds more than its three lines".into(),
        ));
    }
    if size - USER_BLOCK != len {
        return Err(refuse(format!(
            "{} bytes after the seal, the seal says {len}",
            size - USER_BLOCK
        )));
    }
    let (found, _) = hash_from(&mut file, USER_BLOCK, path)?;
    if found != hash {
        return Err(refuse(format!(
            "checksum mismatch (the seal says xxh3-128 {hash:032x}, the file has {found:032x})"
        )));
    }
    Ok(Seal::Verified {
        xxh3_128: format!("{hash:032x}"),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sealed_file(dir: &Path, body: &[u8]) -> std::path::PathBuf {
        let path = dir.join("x.partial.h5");
        let mut bytes = vec![0u8; USER_BLOCK as usize];
        bytes.extend_from_slice(body);
        std::fs::write(&path, bytes).unwrap();
        seal(&path).unwrap();
        path
    }

    #[test]
    fn a_sealed_file_verifies_and_every_single_flip_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        let body: Vec<u8> = (0..3000u32).map(|i| (i * 7 % 251) as u8).collect();
        let path = sealed_file(dir.path(), &body);
        assert!(matches!(verify(&path).unwrap(), Seal::Verified { .. }));
        let good = std::fs::read(&path).unwrap();
        for k in (0..good.len()).step_by(37) {
            let mut bad = good.clone();
            bad[k] ^= 0x10;
            std::fs::write(&path, &bad).unwrap();
            let e = verify(&path).expect_err("a flipped byte must be refused");
            assert!(e.to_string().contains("x.partial.h5"), "{e}");
        }
    }

    #[test]
    fn truncated_and_extended_files_are_refused() {
        let dir = tempfile::tempdir().unwrap();
        let path = sealed_file(dir.path(), b"some hdf5 bytes");
        let good = std::fs::read(&path).unwrap();
        std::fs::write(&path, &good[..good.len() - 1]).unwrap();
        assert!(verify(&path)
            .unwrap_err()
            .to_string()
            .contains("bytes after the seal"));
        let mut longer = good.clone();
        longer.push(0);
        std::fs::write(&path, &longer).unwrap();
        assert!(verify(&path).is_err());
        std::fs::write(&path, &good[..100]).unwrap();
        assert!(verify(&path).is_err());
        std::fs::write(&path, b"").unwrap();
        assert!(verify(&path).is_err());
    }

    #[test]
    fn an_unsealed_hdf5_file_is_told_apart_from_a_foreign_one() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("old.partial.h5");
        let mut bytes = HDF5_SIGNATURE.to_vec();
        bytes.extend_from_slice(&[0; 100]);
        std::fs::write(&path, &bytes).unwrap();
        assert_eq!(verify(&path).unwrap(), Seal::Unsealed);
        std::fs::write(&path, b"PK\x03\x04 a zip file").unwrap();
        assert!(verify(&path).unwrap_err().to_string().contains("neither"));
    }
}

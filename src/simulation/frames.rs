//! Which frames a dump holds: the timesteps of a multi-frame LAMMPS text dump, plain or
//! gzipped (any number of gzip members). Used to check that a finished run holds exactly
//! its planned frames; reading the frames' contents is the `dump` module's job.

use flate2::read::MultiGzDecoder;
use std::fs::File;
use std::io::{self, BufRead, BufReader, Read};
use std::path::{Path, PathBuf};
use thiserror::Error;

#[derive(Debug, Error)]
pub enum FramesError {
    #[error("reading {path}: {source}")]
    Io { path: PathBuf, source: io::Error },
    #[error("{path}:{line}: expected a timestep after ITEM: TIMESTEP, found {found:?}")]
    BadTimestep {
        path: PathBuf,
        line: usize,
        found: String,
    },
}

/// Timesteps of the frames of `path`, in file order (gzip if the name ends in `.gz`,
/// zstd if in `.zst`).
pub fn frame_timesteps(path: &Path) -> Result<Vec<u64>, FramesError> {
    let io_err = |source| FramesError::Io {
        path: path.to_path_buf(),
        source,
    };
    let file = File::open(path).map_err(io_err)?;
    let reader: Box<dyn Read> = if path.extension().is_some_and(|e| e == "gz") {
        Box::new(MultiGzDecoder::new(file))
    } else if path.extension().is_some_and(|e| e == "zst") {
        Box::new(zstd::stream::read::Decoder::new(file).map_err(io_err)?)
    } else {
        Box::new(file)
    };
    let mut lines = BufReader::with_capacity(1 << 20, reader)
        .lines()
        .enumerate();
    let mut steps = Vec::new();
    while let Some((_, line)) = lines.next() {
        if line.map_err(io_err)?.starts_with("ITEM: TIMESTEP") {
            let (index, next) = lines.next().unwrap_or((0, Ok(String::new())));
            let next = next.map_err(io_err)?;
            let step = next.trim().parse().map_err(|_| FramesError::BadTimestep {
                path: path.to_path_buf(),
                line: index + 1,
                found: next.clone(),
            })?;
            steps.push(step);
        }
    }
    Ok(steps)
}

#[cfg(test)]
mod tests {
    use super::*;
    use flate2::write::GzEncoder;
    use std::io::Write;

    const FRAME: &str = "ITEM: TIMESTEP\n{}\nITEM: NUMBER OF ATOMS\n1\nITEM: ATOMS id x y\n1 0 0\n";

    #[test]
    fn reads_every_member_of_a_multi_member_gzip() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("atoms.dump.gz");
        let mut bytes = Vec::new();
        for step in [10, 20, 30] {
            let mut enc = GzEncoder::new(Vec::new(), flate2::Compression::fast());
            enc.write_all(FRAME.replace("{}", &step.to_string()).as_bytes())
                .unwrap();
            bytes.extend(enc.finish().unwrap());
        }
        std::fs::write(&path, bytes).unwrap();
        assert_eq!(frame_timesteps(&path).unwrap(), vec![10, 20, 30]);
    }

    #[test]
    fn a_truncated_frame_header_is_an_error() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("pairs.dump");
        std::fs::write(&path, "ITEM: TIMESTEP\n5\nITEM: TIMESTEP\nxx\n").unwrap();
        let err = frame_timesteps(&path).unwrap_err().to_string();
        assert!(err.contains("pairs.dump:4"), "{err}");
    }
}

//! Which frames a dump holds: the timesteps of a multi-frame LAMMPS text dump, plain,
//! gzipped (any number of gzip members) or zstd, read by [`crate::read::dump`]'s
//! reader. Used to check that a finished run holds exactly its planned frames, and to
//! count what a corrupt run still holds.

use crate::read::dump::reader::DumpReader;
use std::path::{Path, PathBuf};
use thiserror::Error;

#[derive(Debug, Error)]
pub enum FramesError {
    /// The dump cannot be opened or read, or a frame of it is malformed (the reader's
    /// error names the file and line).
    #[error(transparent)]
    Dump(#[from] crate::error::Error),
    /// The last frame was cut short: a finished run's dump holds only whole frames.
    #[error("{}:{line}: the last frame is cut short ({message})", path.display())]
    Truncated {
        path: PathBuf,
        line: u64,
        message: String,
    },
    /// A frame's timestep is negative (a run's frames are counted from step 0).
    #[error("{}:{line}: timestep {timestep}: expected a timestep >= 0", path.display())]
    NegativeTimestep {
        path: PathBuf,
        line: u64,
        timestep: i64,
    },
}

/// Timesteps of the frames of `path`, in file order (its compression told by its
/// magic bytes), every frame whole.
pub fn frame_timesteps(path: &Path) -> Result<Vec<u64>, FramesError> {
    let mut reader = DumpReader::open(path)?;
    let mut steps = Vec::new();
    while let Some(frame) = reader.next_frame()? {
        let step = u64::try_from(frame.timestep).map_err(|_| FramesError::NegativeTimestep {
            path: path.to_path_buf(),
            line: frame.first_line + 1,
            timestep: frame.timestep,
        })?;
        steps.push(step);
    }
    if let Some(t) = reader.truncation() {
        return Err(FramesError::Truncated {
            path: path.to_path_buf(),
            line: t.line,
            message: t.message.clone(),
        });
    }
    Ok(steps)
}

/// Whole frames of `path` before the first malformed one or the end (0 when it cannot
/// be opened): what a corrupt run still holds.
pub fn readable_frames(path: &Path) -> u64 {
    let Ok(mut reader) = DumpReader::open(path) else {
        return 0;
    };
    while let Ok(Some(_)) = reader.next_frame() {}
    reader.frames_read()
}

#[cfg(test)]
mod tests {
    use super::*;
    use flate2::write::GzEncoder;
    use std::io::Write;

    /// One whole frame of one atom at `step`.
    fn frame(step: i64) -> String {
        format!(
            "ITEM: TIMESTEP\n{step}\nITEM: NUMBER OF ATOMS\n1\nITEM: BOX BOUNDS pp pp pp\n\
             0 10\n0 10\n-0.5 0.5\nITEM: ATOMS id type x y\n1 1 0 0\n"
        )
    }

    #[test]
    fn reads_every_member_of_a_multi_member_gzip_and_zstd() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("atoms.dump.gz");
        let mut bytes = Vec::new();
        for step in [10, 20, 30] {
            let mut enc = GzEncoder::new(Vec::new(), flate2::Compression::fast());
            enc.write_all(frame(step).as_bytes()).unwrap();
            bytes.extend(enc.finish().unwrap());
        }
        std::fs::write(&path, bytes).unwrap();
        assert_eq!(frame_timesteps(&path).unwrap(), vec![10, 20, 30]);
        let text: String = [0, 5].map(frame).concat();
        let zst = dir.path().join("atoms.dump.zst");
        std::fs::write(&zst, zstd::encode_all(text.as_bytes(), 3).unwrap()).unwrap();
        assert_eq!(frame_timesteps(&zst).unwrap(), vec![0, 5]);
    }

    #[test]
    fn a_cut_short_or_malformed_frame_is_an_error_naming_its_line() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("pairs.dump");
        let whole = frame(5);
        std::fs::write(&path, format!("{whole}ITEM: TIMESTEP\nxx\n")).unwrap();
        let err = frame_timesteps(&path).unwrap_err().to_string();
        assert!(err.contains("pairs.dump:12: found 'xx'"), "{err}");
        assert_eq!(readable_frames(&path), 1);
        let cut = &frame(10)[..40];
        std::fs::write(&path, format!("{whole}{cut}")).unwrap();
        let err = frame_timesteps(&path).unwrap_err();
        assert!(
            matches!(err, FramesError::Truncated { line: 11, .. }),
            "{err}"
        );
        assert_eq!(readable_frames(&path), 1);
        std::fs::write(&path, frame(-3)).unwrap();
        let err = frame_timesteps(&path).unwrap_err().to_string();
        assert!(err.contains("pairs.dump:2: timestep -3"), "{err}");
        assert_eq!(readable_frames(&dir.path().join("none")), 0);
    }
}

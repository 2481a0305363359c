//! Per-run partial results (`*.partial.h5`): everything the analysis of a set of runs
//! needs from one run, so that runs can be analyzed one at a time (a SLURM analysis
//! task per run, a campaign that commits results instead of dumps) and merged later
//! with the same outputs, byte for byte, as one process reading every dump.
//!
//! A partial holds the run's [`RunData`](crate::frame::sweep::RunData) at full resolution (per frame and threshold:
//! wrap flags, largest and largest spanning cluster, chi sum; per frame: timestep,
//! first spanning force, bonds, mean force; size histograms; rigid twins; g(r) pair
//! counts per block at every threshold), the options and threshold grid it was made
//! with, the run's run.json, the identity of its dump files, and for N <= 2048 its
//! first frame (for Fig. 1). Layout and schema version: `docs/partials.md`.
//!
//! Safety: the file is written under a temporary name and renamed when complete, and
//! its `complete` attribute is written last; a reader refuses a file without it.

//!
//! One file a job: `identity.rs` (what a run's dumps were when swept), `write.rs` and
//! `read.rs` (the HDF5 layout both ways, the reader checking every dataset).

mod identity;
mod read;
mod write;

pub use identity::{
    fnv1a, fnv1a_file, DumpsDeleted, FileIdentity, RunIdentity, DUMPS_DELETED_FILE,
};
pub use read::read;
pub use write::write;

use crate::error::Error;
use crate::frame::Frame;
use crate::output::seal::Seal;
use crate::reduce::runs::{RunResult, SweepSpec};
use hdf5::types::VarLenUnicode;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// Schema name in the root attribute `schema`.
pub const SCHEMA: &str = "shearperc-partial";
/// Version of the layout; readers refuse other versions.
pub const SCHEMA_VERSION: u32 = 1;
/// File name suffix by which inputs are recognised as partials.
pub const SUFFIX: &str = ".partial.h5";
/// Runs up to this N keep their first frame (for the Fig. 1 snapshot).
pub const SNAPSHOT_MAX_N: usize = 2048;
/// A partial read back.
#[derive(Clone, Debug)]
pub struct Partial {
    /// The file.
    pub path: PathBuf,
    /// The run's result, as computed from its dumps.
    pub result: RunResult,
    /// The options it was made with.
    pub options: SweepSpec,
    /// Its dumps' identity.
    pub identity: RunIdentity,
    /// The first frame, for runs up to [`SNAPSHOT_MAX_N`].
    pub first_frame: Option<Frame>,
    /// What its seal said (a partial written before seals is read unverified).
    pub seal: Seal,
}

impl Partial {
    /// The threshold grid.
    pub fn thresholds(&self) -> Vec<f64> {
        self.options.thresholds()
    }
}

fn h5(path: &Path) -> impl Fn(hdf5::Error) -> Error + '_ {
    move |e| Error::input(path, format!("HDF5: {e}"))
}

fn set_str(loc: &hdf5::Location, name: &str, v: &str) -> hdf5::Result<()> {
    let s: VarLenUnicode = v.parse().map_err(|e| hdf5::Error::from(format!("{e:?}")))?;
    loc.new_attr::<VarLenUnicode>()
        .create(name)?
        .write_scalar(&s)
}

fn get_str(loc: &hdf5::Location, name: &str) -> hdf5::Result<String> {
    Ok(loc
        .attr(name)?
        .read_scalar::<VarLenUnicode>()?
        .as_str()
        .to_string())
}

fn json<T: Serialize>(v: &T) -> String {
    serde_json::to_string(v).expect("plain data serialises")
}

/// Is `path` named like a partial?
pub fn is_partial_name(path: &Path) -> bool {
    path.file_name()
        .and_then(|n| n.to_str())
        .is_some_and(|n| n.ends_with(SUFFIX) && !n.starts_with('.'))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn partial_names() {
        assert!(is_partial_name(Path::new("runs/a/analysis.partial.h5")));
        assert!(!is_partial_name(Path::new(
            "runs/a/.analysis.partial.h5.partial-12"
        )));
        assert!(!is_partial_name(Path::new("results.h5")));
    }
}

//! Reading LAMMPS text dumps (plain or gzip) into [`Frame`](crate::frame::Frame)s:
//! the reader layer of the pipeline (after MDAnalysis's readers).
//!
//! - [`reader`]: a streaming multi-frame reader yielding raw frames (nom headers);
//! - [`rows`]: the fast row scanner;
//! - [`frame`]: atoms + pairs raw frames to a `Frame`, columns found by name;
//! - [`run`]: run directories, `run.json`, and frames matched by timestep.

pub mod frame;
mod header;
pub mod reader;
pub mod rows;
pub mod run;
pub mod writer;

pub use frame::PairColumns;
pub use reader::{BoxBounds, DumpReader, RawFrame};
pub use run::{discover, discover_any, discover_tree, Run, RunFrames, Tree};

//! The read layer: sources of frames. LAMMPS text dumps, plain or gzipped
//! ([`dump`]), and synthetic lattices with a known answer ([`lattice`]). Each turns
//! its input into [`crate::frame::Frame`]s through [`crate::frame::FrameSource`].
//! Beside them, what a run wrote about itself: [`run_json`] and LAMMPS' log
//! ([`lammps_log`]: loop times and CPU use), and a campaign root's directory layout
//! ([`campaign_tree`]).

pub mod campaign_tree;
pub mod dump;
pub mod lammps_log;
pub mod lattice;
pub mod run_json;

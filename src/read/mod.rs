//! The read layer: sources of frames. LAMMPS text dumps, plain or gzipped
//! ([`dump`]), and synthetic lattices with a known answer ([`lattice`]). Each turns
//! its input into [`crate::frame::Frame`]s through [`crate::frame::FrameSource`].

pub mod dump;
pub mod lattice;
pub mod run_json;

//! # shearperc
//!
//! Force-network percolation of sheared 2D granular packings, after Dashti, Saberi,
//! Rahbari and Kurths, *Emergence of Rigidity Percolation in Flowing Granular Systems*.
//!
//! The layers, bottom up (see `docs/architecture.md`):
//! - [`cell`], [`number`], [`reference`], [`error`]: the periodic Lees-Edwards cell
//!   (owner of all image arithmetic), number spelling, reference exponents, errors;
//! - [`read`]: sources of frames (LAMMPS dumps, synthetic lattices);
//! - [`frame`]: one frame and its consumers (force network, percolation, rigidity,
//!   correlation, the critical pass), and the passes that run them over a source;
//! - [`reduce`]: curves per group, the finite-size-scaling fits;
//! - [`output`]: one module per file written or read back;
//! - [`figures`]: the paper's figures from in-memory results;
//! - [`analyze`]: `shearperc-analyze` as a sequence of stages;
//! - [`simulation`]: LAMMPS decks, runs and sweeps.
//!
//! Units: lengths in the small-particle diameter d0 = 1 ... (radii 0.5 and 0.7),
//! forces in Kn * d0, time in tau0 = gamma_n d0^2 / Kn.

pub mod analyze;
pub mod cell;
pub mod cli;
pub mod error;
pub mod figures;
pub mod frame;
pub mod group;
pub mod lock;
pub mod number;
pub mod output;
pub mod read;
pub mod reduce;
pub mod reference;
pub mod simulation;

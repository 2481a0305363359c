//! # shearperc
//!
//! Force-network percolation of sheared 2D granular packings, after Dashti, Saberi,
//! Rahbari and Kurths, *Emergence of Rigidity Percolation in Flowing Granular Systems*.
//!
//! The layers, bottom up (each imports only from below it; see `docs/architecture.md`):
//! - [`cell`], [`number`], [`mod@reference`], [`error`], [`lock`], [`group`]: the periodic
//!   Lees-Edwards cell (owner of all image arithmetic), number spelling, reference
//!   exponents, errors, file locks, ensemble keys and the one rate comparison;
//! - [`frame`]: one frame and what is computed on it (force network, percolation,
//!   rigidity, correlation, thresholds), the pass protocol over any frame source and the
//!   threshold sweep;
//! - [`read`]: sources of frames (LAMMPS dumps, synthetic lattices);
//! - [`reduce`]: runs swept and grouped into curves, the critical observables, the
//!   steady state, the finite-size-scaling fits;
//! - [`output`]: one module per file written or read back;
//! - [`figures`]: the paper's figures from in-memory results;
//! - [`simulation`]: LAMMPS decks, runs and sweeps (local or SLURM);
//! - [`analyze`]: `shearperc-analyze` as a sequence of stages.
//!
//! The binaries (`src/bin/`) hold every command-line argument (clap) and the exit code.
//!
//! Units: lengths in the small-particle diameter d0 = 1 ... (radii 0.5 and 0.7),
//! forces in Kn * d0, time in tau0 = gamma_n d0^2 / Kn.

pub mod analyze;
pub mod cell;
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

//! The simulation half of the pipeline: LAMMPS decks for sheared packings ([`deck`]:
//! the run's variables + `lammps_inputs/in.shear`; [`params`]), running them under a
//! per-run lock with resume and a frame check before DONE ([`runner`]), the state of
//! every run under a root ([`check`]) and what is left of them ([`remaining`]), and sweeps over (N, rate, realization) run
//! locally ([`sweep`], planned by [`plan`]) or as SLURM arrays with analysis and merge jobs ([`slurm`]).
//! [`prune`] deletes a finished run's dumps once verified partial results stand for
//! them. Sweeps, submissions and prunes fail with a [`SimulationError`] ([`error`]).
//! The arguments of `shearperc deck|run|sweep|check|prune` live in the binary.

pub mod check;
pub mod deck;
pub mod error;
pub mod frames;
pub mod params;
pub mod plan;
pub mod progress;
pub mod prune;
pub mod remaining;
pub mod runner;
pub mod slurm;
pub mod styles;
pub mod sweep;

pub use error::SimulationError;

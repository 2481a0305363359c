//! The simulation half of the pipeline: LAMMPS decks for sheared packings
//! ([`deck`], [`params`]), running them with resume ([`runner`]), and sweeps over
//! (N, rate, realization) run locally or on SLURM ([`sweep`]). [`cli`] holds the
//! `shearperc deck|run|sweep` argument structs so the binary stays thin.

pub mod check;
pub mod cli;
pub mod deck;
pub mod frames;
pub mod params;
pub mod runner;
pub mod slurm;
pub mod sweep;

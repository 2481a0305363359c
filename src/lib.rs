//! # shearperc
//!
//! Force-network percolation of sheared 2D granular packings, after Dashti, Saberi,
//! Rahbari and Kurths, *Emergence of Rigidity Percolation in Flowing Granular Systems*.
//!
//! The pipeline, one module per idea:
//! - [`cell`]: the periodic Lees-Edwards cell, owner of all image arithmetic;
//! - [`network`]: a frame's force network (contacts with force > 0 and their images);
//! - [`curves`]: per-frame observables reduced to P_s, P_inf, chi, ... per group;
//! - [`rigidity`]: rigid clusters by the (2,3) pebble game at every threshold.
//!
//! Units: lengths in the small-particle diameter d0 = 1 ... (radii 0.5 and 0.7),
//! forces in Kn * d0, time in tau0 = gamma_n d0^2 / Kn.

pub mod analysis;
pub mod cell;
pub mod cli;
pub mod correlation;
pub mod critical;
pub mod curves;
pub mod dump;
pub mod error;
pub mod figures;
pub mod fits;
pub mod frame;
pub mod lattice;
pub mod network;
pub mod partial;
pub mod percolation;
pub mod pipeline;
pub mod report;
pub mod rigidity;
pub mod scaling;
pub mod simulation;
pub mod storage;

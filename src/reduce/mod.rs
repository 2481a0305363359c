//! The reduce layer: per-frame observables into curves per group ([`curves`]), the
//! finite-size-scaling fits ([`scaling`]) and the fit stage over rate groups
//! ([`fits`]). Nothing here sees a file or a frame.

pub mod critical;
pub mod curves;
pub mod drift;
pub mod fits;
pub mod realizations;
pub mod runs;
pub mod scaling;
pub mod steady_state;
pub mod transitions;

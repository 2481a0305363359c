//! One configuration as the analyses see it: the cell, the particles by dense node
//! index (sorted by LAMMPS id), and the contacts with their normal forces.

pub mod correlation;
pub mod network;
pub mod observables;
pub mod pass;
pub mod percolation;
pub mod rigidity;
pub mod sweep;
pub mod thresholds;

use crate::cell::Cell;
use network::ForceNetwork;
use std::path::PathBuf;
use thresholds::ThresholdUnit;

/// A frame that ended early at the end of its source (a dump file cut short, e.g. by a
/// run still writing): the source drops it and says so.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Truncation {
    /// The file.
    pub path: PathBuf,
    /// Line of the truncated frame's `ITEM: TIMESTEP`.
    pub line: u64,
    /// Its timestep, if its header was complete.
    pub timestep: Option<i64>,
    /// What was missing.
    pub message: String,
}

/// A contact between nodes `i` and `j` with normal force `force` (on `i`, repulsive
/// > 0, damping included, in Kn * d0 units).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Contact {
    /// Node index of the first particle.
    pub i: u32,
    /// Node index of the second particle.
    pub j: u32,
    /// Normal force.
    pub force: f64,
}

/// One frame of a run.
#[derive(Clone, Debug)]
pub struct Frame {
    /// MD timestep.
    pub timestep: i64,
    /// The periodic cell at this timestep.
    pub cell: Cell,
    /// LAMMPS atom ids, ascending; node `k` is the particle with id `ids[k]`.
    pub ids: Vec<u64>,
    /// Positions (any periodic image), in d0 units.
    pub positions: Vec<[f64; 2]>,
    /// Radii when the dump has them.
    pub radii: Option<Vec<f64>>,
    /// Contacts, each touching pair once.
    pub contacts: Vec<Contact>,
}

impl Frame {
    /// Number of particles.
    pub fn n_particles(&self) -> usize {
        self.ids.len()
    }

    /// The force network (contacts with force > 0, minimum-image bond images).
    pub fn network(&self) -> ForceNetwork {
        ForceNetwork::from_contacts(
            &self.cell,
            &self.positions,
            self.contacts.iter().map(|c| (c.i, c.j, c.force)),
        )
    }

    /// The force network with forces in `unit`: absolute (Kn d0), or divided by this
    /// frame's mean force over its contacts with f > 0 (SPEC §4), and that mean (0 when
    /// no contact pushes).
    pub fn network_in(&self, unit: ThresholdUnit) -> (ForceNetwork, f64) {
        let mut net = self.network();
        let mean = if net.bonds.is_empty() {
            0.0
        } else {
            net.bonds.iter().map(|b| b.force).sum::<f64>() / net.bonds.len() as f64
        };
        match unit {
            ThresholdUnit::Force => {}
            // Dividing by a positive constant keeps the strongest-first order.
            ThresholdUnit::MeanForce if mean > 0.0 => {
                for b in &mut net.bonds {
                    b.force /= mean;
                }
            }
            ThresholdUnit::MeanForce => {}
            ThresholdUnit::Rank => to_rank_unit(&mut net),
        }
        (net, mean)
    }

    /// Packing fraction sum(pi R^2) / area, when radii are known.
    pub fn packing_fraction(&self) -> Option<f64> {
        let r = self.radii.as_ref()?;
        Some(r.iter().map(|r| std::f64::consts::PI * r * r).sum::<f64>() / self.cell.area())
    }
}

/// Replace each bond's force (the bonds sorted strongest first) by `1 - (k + 1)/B`, k
/// its 0-based rank and B the bonds; bonds tied in force share the rank of the first of
/// them, so that the order and the ties, hence every observable, are kept. A threshold
/// `t = 1 - q` then keeps the `floor(q B)` strongest bonds (and any tied with the
/// last): the rank unit's kept fraction q ([`ThresholdUnit::Rank`]).
pub fn to_rank_unit(net: &mut ForceNetwork) {
    let total = net.bonds.len() as f64;
    let mut rank = 0;
    let mut previous = f64::NAN;
    for (k, b) in net.bonds.iter_mut().enumerate() {
        if b.force != previous {
            rank = k;
            previous = b.force;
        }
        b.force = 1.0 - (rank + 1) as f64 / total;
    }
}

/// A stream of frames in file order, whatever the format (MDAnalysis's
/// `ReaderBase`): the LAMMPS text/gzip dumps implement it
/// ([`crate::read::dump::RunFrames`]); a zstd, binary or in-situ source is one more
/// implementation, and no analysis changes.
///
/// Reading is serial and cheap (`next_raw`); turning a raw frame into a [`Frame`]
/// is pure and runs on any thread, through the [`FrameSource::assembler`].
pub trait FrameSource {
    /// A frame read but not yet assembled.
    type Raw: Send + Sync;
    /// What assembles raw frames on worker threads.
    type Assembler: AssembleFrame<Self::Raw>;
    /// The next raw frame, or None at the end.
    fn next_raw(&mut self) -> crate::error::Result<Option<Self::Raw>>;
    /// An assembler for this source's raw frames.
    fn assembler(&self) -> Self::Assembler;
    /// Incomplete frames dropped at the end of the source.
    fn truncations(&self) -> Vec<Truncation>;
}

/// Turns a source's raw frame into a [`Frame`] (pure, any thread).
pub trait AssembleFrame<Raw>: Sync {
    /// Assemble one raw frame.
    fn assemble(&self, raw: &Raw) -> crate::error::Result<Frame>;
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frame::network::Bond;

    /// Ranks by hand: five bonds, two tied; the tied ones share the first one's rank.
    #[test]
    fn rank_unit_by_hand() {
        let bond = |force| Bond {
            i: 0,
            j: 1,
            image: [0, 0],
            force,
        };
        let mut net = ForceNetwork::from_bonds(
            2,
            vec![bond(0.2), bond(0.9), bond(0.5), bond(0.5), bond(0.1)],
        );
        to_rank_unit(&mut net);
        let ranks: Vec<f64> = net.bonds.iter().map(|b| b.force).collect();
        for (r, e) in ranks.iter().zip([0.8, 0.6, 0.6, 0.2, 0.0]) {
            assert!((r - e).abs() < 1e-12, "{ranks:?}");
        }
        // kept at t = 1 - q: the floor(q B) strongest, ties with the last included
        assert_eq!(net.bonds_at_or_above(1.0 - 0.8), 4);
        assert_eq!(net.bonds_at_or_above(1.0 - 0.6), 3);
        assert_eq!(net.bonds_at_or_above(1.0 - 0.4), 3);
        assert_eq!(net.bonds_at_or_above(1.0 - 0.2), 1);
        assert_eq!(net.bonds_at_or_above(1.0 - 1.0), 5);
        assert_eq!(net.bonds_at_or_above(1.0 - 0.1), 0);
    }
}

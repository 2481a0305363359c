//! Synthetic periodic bond lattices with independent U(0,1) "forces": exactly known
//! percolation problems (SPEC §6) to validate the whole analysis on.
//!
//! A bond is present at threshold `f_t` when its force `f >= f_t`, so the bond
//! occupation probability is `p = 1 - f_t`: square bond percolation has `f_c = 1/2`,
//! triangular bond percolation `f_c = 1 - 2 sin(pi/18)`.

use crate::cell::Cell;
use crate::frame::network::{Bond, ForceNetwork};
use rand::Rng;

/// Lattice geometry.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LatticeKind {
    /// L x L square lattice, unit spacing, cell a = (L, 0), b = (0, L); 2 L^2 bonds.
    Square,
    /// L x L triangular lattice, unit spacing, rhombic cell a = (L, 0),
    /// b = (L/2, L sqrt(3)/2) (tilt Lx/2); 3 L^2 bonds.
    Triangular,
}

/// One periodic L x L lattice: node positions, its cell, and its bonds (forces unset).
#[derive(Clone, Debug)]
pub struct Lattice {
    /// Geometry.
    pub kind: LatticeKind,
    /// Linear size (nodes per row).
    pub l: usize,
    /// The periodic cell.
    pub cell: Cell,
    /// Node positions, node `u + L v` at `u e_u + v e_v`.
    pub positions: Vec<[f64; 2]>,
    /// Bonds with their images; `force` is 0 until [`Lattice::with_random_forces`].
    pub bonds: Vec<Bond>,
}

impl Lattice {
    /// Build the lattice of linear size `l >= 3` (smaller tori have double bonds).
    pub fn new(kind: LatticeKind, l: usize) -> Lattice {
        assert!(l >= 3, "lattice size must be at least 3");
        let (e_v, steps): ([f64; 2], &[(i64, i64)]) = match kind {
            LatticeKind::Square => ([0.0, 1.0], &[(1, 0), (0, 1)]),
            LatticeKind::Triangular => ([0.5, 3f64.sqrt() / 2.0], &[(1, 0), (0, 1), (-1, 1)]),
        };
        let lf = l as f64;
        let cell = Cell::tilted([0.0, 0.0], lf, lf * e_v[1], lf * e_v[0]);
        let li = l as i64;
        let mut positions = Vec::with_capacity(l * l);
        for v in 0..l {
            for u in 0..l {
                positions.push([u as f64 + v as f64 * e_v[0], v as f64 * e_v[1]]);
            }
        }
        let mut bonds = Vec::with_capacity(steps.len() * l * l);
        for v in 0..li {
            for u in 0..li {
                for &(du, dv) in steps {
                    let (uu, vv) = (u + du, v + dv);
                    let j = uu.rem_euclid(li) + li * vv.rem_euclid(li);
                    bonds.push(Bond {
                        i: (u + li * v) as u32,
                        j: j as u32,
                        image: [uu.div_euclid(li), vv.div_euclid(li)],
                        force: 0.0,
                    });
                }
            }
        }
        Lattice {
            kind,
            l,
            cell,
            positions,
            bonds,
        }
    }

    /// Number of nodes L^2.
    pub fn n_nodes(&self) -> usize {
        self.positions.len()
    }

    /// A copy of the bonds with independent U(0,1) forces (never exactly 0).
    pub fn random_forces(&self, rng: &mut impl Rng) -> Vec<Bond> {
        self.bonds
            .iter()
            .map(|b| Bond {
                force: 1.0 - rng.random::<f64>(),
                ..*b
            })
            .collect()
    }

    /// One random realization as a force network.
    pub fn with_random_forces(&self, rng: &mut impl Rng) -> ForceNetwork {
        ForceNetwork::from_bonds(self.n_nodes(), self.random_forces(rng))
    }
}

/// Exact bond-percolation thresholds in force units (`f_c = 1 - p_c`).
pub fn critical_threshold(kind: LatticeKind) -> f64 {
    match kind {
        LatticeKind::Square => 0.5,
        LatticeKind::Triangular => 1.0 - 2.0 * (std::f64::consts::PI / 18.0).sin(),
    }
}

/// Frames of independent lattice realizations, as the dump writer takes them
/// (node k has id k + 1; contacts are the lattice bonds with their U(0,1) forces).
pub fn lattice_frames(
    kind: LatticeKind,
    l: usize,
    frames: usize,
    seed: u64,
) -> Vec<crate::frame::Frame> {
    use rand::SeedableRng;
    let lat = Lattice::new(kind, l);
    let mut rng = rand_pcg::Pcg64::seed_from_u64(seed);
    (0..frames)
        .map(|f| {
            let bonds = lat.random_forces(&mut rng);
            crate::frame::Frame {
                timestep: f as i64 * 100,
                cell: lat.cell,
                ids: (1..=lat.n_nodes() as u64).collect(),
                positions: lat.positions.clone(),
                radii: None,
                contacts: bonds
                    .iter()
                    .map(|b| crate::frame::Contact {
                        i: b.i,
                        j: b.j,
                        force: b.force,
                    })
                    .collect(),
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn images_agree_with_minimum_image_of_positions() {
        for kind in [LatticeKind::Square, LatticeKind::Triangular] {
            let lat = Lattice::new(kind, 5);
            assert_eq!(
                lat.bonds.len(),
                if kind == LatticeKind::Square { 50 } else { 75 }
            );
            for b in &lat.bonds {
                let (d, image) = lat
                    .cell
                    .separation(lat.positions[b.i as usize], lat.positions[b.j as usize]);
                assert_eq!(image, b.image, "{kind:?} bond {b:?}");
                assert!(((d[0] * d[0] + d[1] * d[1]).sqrt() - 1.0).abs() < 1e-9);
            }
        }
    }
}

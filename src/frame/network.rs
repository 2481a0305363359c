//! The force network of one frame (SPEC §2): nodes are all particles (rattlers are
//! isolated nodes), bonds are contacts with a positive normal force, each carrying
//! the lattice image that makes its bond vector the minimum image.

use crate::cell::{Cell, Image};

/// One contact of the force network.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bond {
    /// Node index of the first particle (0-based, dense; not the LAMMPS id).
    pub i: u32,
    /// Node index of the second particle.
    pub j: u32,
    /// Lattice image of `j` as seen from `i`: the bond vector is
    /// `r_j - r_i + image[0] a + image[1] b` (minimum image, in the frame's cell).
    pub image: Image,
    /// Normal contact force magnitude, repulsive > 0, in units of Kn * d0.
    pub force: f64,
}

/// The bonds of one frame, sorted strongest first (ties in input order), ready for a
/// threshold sweep that adds bonds from the strongest down (Newman-Ziff).
#[derive(Clone, Debug, Default)]
pub struct ForceNetwork {
    /// Number of nodes (particles).
    pub n_nodes: usize,
    /// Bonds with force > 0, sorted by decreasing force.
    pub bonds: Vec<Bond>,
}

impl ForceNetwork {
    /// Build from node positions (any image), contacts `(i, j, force)` by node index,
    /// and the frame's cell. Contacts with `force <= 0` are never bonds (SPEC §2).
    pub fn from_contacts(
        cell: &Cell,
        positions: &[[f64; 2]],
        contacts: impl IntoIterator<Item = (u32, u32, f64)>,
    ) -> ForceNetwork {
        let shortest_sq = cell.shortest_translation_sq();
        let mut bonds: Vec<Bond> = contacts
            .into_iter()
            .filter(|&(_, _, f)| f > 0.0)
            .map(|(i, j, force)| {
                let (pi, pj) = (positions[i as usize], positions[j as usize]);
                let (_, image) =
                    cell.minimum_image_short([pj[0] - pi[0], pj[1] - pi[1]], shortest_sq);
                Bond { i, j, image, force }
            })
            .collect();
        sort_strongest_first(&mut bonds);
        ForceNetwork {
            n_nodes: positions.len(),
            bonds,
        }
    }

    /// Build from bonds that already carry their images (lattices, tests).
    pub fn from_bonds(n_nodes: usize, mut bonds: Vec<Bond>) -> ForceNetwork {
        bonds.retain(|b| b.force > 0.0);
        sort_strongest_first(&mut bonds);
        ForceNetwork { n_nodes, bonds }
    }

    /// Number of bonds with force >= `threshold` (bonds are sorted, so this is a search).
    pub fn bonds_at_or_above(&self, threshold: f64) -> usize {
        self.bonds.partition_point(|b| b.force >= threshold)
    }

    /// The fraction of the bonds kept at `threshold` (those with force >= it): the
    /// bond occupation there.
    pub fn kept_fraction(&self, threshold: f64) -> f64 {
        self.bonds_at_or_above(threshold) as f64 / self.bonds.len() as f64
    }
}

/// Sort by decreasing force, ties in input order. The order among equal forces does
/// not change any observable (every bond with f >= f_t is added before a threshold is
/// measured), but a fixed one keeps every output byte-identical. NaN never reaches
/// here (the reader rejects it). A least-significant-digit radix sort of compact
/// (key, index) pairs, byte by byte and stable, skipping the bytes all keys share (the
/// exponent bytes of forces within a few decades): the same order as a comparison
/// sort of (key, index), in linear time.
fn sort_strongest_first(bonds: &mut Vec<Bond>) {
    let keys: Vec<(u64, u32)> = bonds
        .iter()
        .enumerate()
        .map(|(k, b)| (descending_key(b.force), k as u32))
        .collect();
    let keys = radix_sort_by_key(keys);
    let sorted: Vec<Bond> = keys.iter().map(|&(_, k)| bonds[k as usize]).collect();
    *bonds = sorted;
}

/// `items` sorted by their `u64` key, stably (equal keys keep their order).
fn radix_sort_by_key(mut items: Vec<(u64, u32)>) -> Vec<(u64, u32)> {
    let mut counts = [[0usize; 256]; 8];
    for &(key, _) in &items {
        for (byte, c) in counts.iter_mut().enumerate() {
            c[((key >> (8 * byte)) & 0xff) as usize] += 1;
        }
    }
    let mut scratch = vec![(0u64, 0u32); items.len()];
    for (byte, c) in counts.iter().enumerate() {
        // a byte every key shares leaves the order as it is
        if c.contains(&items.len()) {
            continue;
        }
        let mut start = [0usize; 256];
        let mut sum = 0;
        for (s, &n) in start.iter_mut().zip(c) {
            *s = sum;
            sum += n;
        }
        for &item in &items {
            let d = ((item.0 >> (8 * byte)) & 0xff) as usize;
            scratch[start[d]] = item;
            start[d] += 1;
        }
        std::mem::swap(&mut items, &mut scratch);
    }
    items
}

/// An integer key whose ascending order is the descending order of `f` (finite f).
fn descending_key(f: f64) -> u64 {
    let bits = f.to_bits();
    // Map to an order-preserving unsigned key, then invert.
    let ascending = if bits >> 63 == 1 {
        !bits
    } else {
        bits | (1 << 63)
    };
    !ascending
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sort_key_orders_by_decreasing_force() {
        let mut v = [0.5, -1.0, 3.0, 0.0, 1e-300, 2.5, -0.0];
        v.sort_by_key(|&f| descending_key(f));
        assert_eq!(v, [3.0, 2.5, 0.5, 1e-300, 0.0, -0.0, -1.0]);
    }

    /// The radix sort gives the order of a comparison sort of (key, index): by key,
    /// ties in input order; on keys that share bytes, that differ only in one byte, and
    /// on many ties.
    #[test]
    fn radix_sort_is_a_stable_sort_by_key() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_pcg::Pcg64::seed_from_u64(4);
        let cases: Vec<Vec<u64>> = vec![
            Vec::new(),
            vec![7],
            (0..1000).map(|_| rng.random::<u64>()).collect(),
            (0..1000)
                .map(|_| descending_key(rng.random::<f64>() * 0.02))
                .collect(),
            (0..1000)
                .map(|_| 0xabcd_0000_0000_0000 | rng.random_range(0..256u64) << 24)
                .collect(),
            (0..1000).map(|_| rng.random_range(0..5u64)).collect(),
        ];
        for keys in cases {
            let items: Vec<(u64, u32)> = keys
                .iter()
                .enumerate()
                .map(|(k, &key)| (key, k as u32))
                .collect();
            let mut expected = items.clone();
            expected.sort_unstable();
            assert_eq!(radix_sort_by_key(items), expected);
        }
    }

    #[test]
    fn non_positive_forces_are_not_bonds_and_images_are_minimum() {
        let cell = Cell::orthogonal([0.0, 0.0], 10.0, 10.0);
        let pos = [[0.2, 5.0], [9.8, 5.0], [5.0, 5.0]];
        let net =
            ForceNetwork::from_contacts(&cell, &pos, [(0, 1, 0.3), (0, 2, -0.1), (1, 2, 0.0)]);
        assert_eq!(net.bonds.len(), 1);
        // r_1 - r_0 = 9.6; the minimum image is -0.4, i.e. add -1 * a.
        assert_eq!(net.bonds[0].image, [-1, 0]);
        assert_eq!(net.bonds_at_or_above(0.3), 1);
        assert_eq!(net.bonds_at_or_above(0.31), 0);
    }
}

//! Connectivity percolation of a force network with wrapping clusters (SPEC §3, §4).
//!
//! Bonds are added strongest first (Newman-Ziff) into a union-find that keeps, for
//! each node, its lattice image offset from its root: embedding every cluster in the
//! plane, node `x` sits at `r_x + T(offset(x))` where `T(p, q) = p a + q b`. A bond
//! that closes a cycle inside one cluster returns to its start displaced by a
//! *winding* `w = (p, q) != 0`; the windings of a cluster span an integer lattice
//! of rank 0, 1 or 2 whose first vector and rank decide wrapping:
//!
//! - `wraps_y`: some winding has `q != 0`;
//! - `wraps_x`: two non-parallel windings, or a winding with `q = 0`;
//! - `wraps_both`: two non-parallel windings.
//!
//! A box flip (`b -> b - a`) maps `(p, q) -> (p + q, q)`: `q` and parallelism are
//! unchanged, so every flag is flip invariant. One pass over the sorted bonds gives
//! every requested threshold: the cost is `O(E α(N) + T)` per frame.

use crate::cell::Image;
use crate::frame::network::{Bond, ForceNetwork};
use crate::frame::observables::FrameObservables;

/// The winding lattice of one cluster, as much of it as wrapping needs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Windings {
    /// 0: the cluster is a tree on the torus (no winding); 1: all windings are
    /// parallel to `direction`; 2: two independent windings.
    pub rank: u8,
    /// The first winding found (meaningful when `rank >= 1`).
    pub direction: Image,
}

impl Windings {
    /// No winding yet (a cluster that does not wrap).
    pub fn none() -> Windings {
        Windings::default()
    }

    /// Rank of the winding lattice (number of independent windings, at most 2).
    pub fn rank(&self) -> u8 {
        self.rank
    }

    /// Include one more winding (a nonzero lattice vector).
    pub fn add(&mut self, w: Image) {
        if w == [0, 0] {
            return;
        }
        match self.rank {
            0 => {
                self.rank = 1;
                self.direction = w;
            }
            1 => {
                let d = self.direction;
                if d[0] as i128 * w[1] as i128 - d[1] as i128 * w[0] as i128 != 0 {
                    self.rank = 2;
                }
            }
            _ => {}
        }
    }

    /// Union of two clusters' winding lattices.
    pub fn merge(&mut self, other: &Windings) {
        if other.rank >= 1 {
            self.add(other.direction);
        }
        if other.rank == 2 {
            self.rank = 2;
        }
    }

    /// Some winding with `q != 0` (SPEC §3 wraps_y).
    pub fn wraps_y(&self) -> bool {
        self.rank == 2 || (self.rank == 1 && self.direction[1] != 0)
    }

    /// A pure-`a` winding or two independent ones (SPEC §3 wraps_x).
    pub fn wraps_x(&self) -> bool {
        self.rank == 2 || (self.rank == 1 && self.direction[1] == 0)
    }

    /// Two independent windings.
    pub fn wraps_both(&self) -> bool {
        self.rank == 2
    }

    /// A spanning cluster: wraps along x or y.
    pub fn spans(&self) -> bool {
        self.rank >= 1
    }
}

/// Union-find over nodes with image offsets and per-cluster windings.
#[derive(Clone, Debug)]
pub struct WrappingClusters {
    parent: Vec<u32>,
    /// Offset of a node from its parent (from its root after `find`).
    offset: Vec<[i32; 2]>,
    /// Cluster size, valid at roots.
    size: Vec<u32>,
    /// Cluster windings, valid at roots.
    windings: Vec<Windings>,
    /// Sum of s^2 over all clusters.
    sum_sq: u64,
    largest: u32,
    largest_spanning: u32,
    any_wraps_x: bool,
    any_wraps_y: bool,
    any_wraps_both: bool,
    /// Number of clusters with size in [2^k, 2^(k+1)), kept current on every merge.
    size_histogram: [u32; SIZE_BINS],
}

/// Log2 bins of the cluster-size histogram: bin k holds sizes in [2^k, 2^(k+1)).
pub const SIZE_BINS: usize = 32;

fn size_bin(s: u32) -> usize {
    (31 - s.leading_zeros()) as usize
}

impl WrappingClusters {
    /// `n` isolated nodes.
    pub fn new(n: usize) -> WrappingClusters {
        WrappingClusters {
            parent: (0..n as u32).collect(),
            offset: vec![[0, 0]; n],
            size: vec![1; n],
            windings: vec![Windings::default(); n],
            sum_sq: n as u64,
            largest: if n > 0 { 1 } else { 0 },
            largest_spanning: 0,
            any_wraps_x: false,
            any_wraps_y: false,
            any_wraps_both: false,
            size_histogram: {
                let mut h = [0u32; SIZE_BINS];
                h[0] = n as u32;
                h
            },
        }
    }

    /// Root of `x` and the offset of `x` from it, compressing the path.
    pub fn find(&mut self, x: u32) -> (u32, [i32; 2]) {
        // First pass: walk up to the root.
        let mut root = x;
        while self.parent[root as usize] != root {
            root = self.parent[root as usize];
        }
        // Second pass: accumulate offsets from the top down by recursion-free
        // re-walking; collect the path (short after compression).
        let mut path: [u32; 64] = [0; 64];
        let mut len = 0usize;
        let mut y = x;
        while y != root {
            if len == path.len() {
                // Extremely deep path (cannot happen with union by size: depth <= log2 N).
                break;
            }
            path[len] = y;
            len += 1;
            y = self.parent[y as usize];
        }
        // Walk the path from the node nearest the root downwards.
        let mut acc = [0i32, 0i32];
        for k in (0..len).rev() {
            let node = path[k] as usize;
            acc = [acc[0] + self.offset[node][0], acc[1] + self.offset[node][1]];
            self.offset[node] = acc;
            self.parent[node] = root;
        }
        (
            root,
            if len == 0 {
                [0, 0]
            } else {
                self.offset[x as usize]
            },
        )
    }

    /// Add one bond; returns true when it merged two clusters.
    pub fn add_bond(&mut self, bond: &Bond) -> bool {
        let (ri, oi) = self.find(bond.i);
        let (rj, oj) = self.find(bond.j);
        let s = [bond.image[0] as i32, bond.image[1] as i32];
        // Where the bond puts j, in the frame of i's root.
        let j_at = [oi[0] + s[0], oi[1] + s[1]];
        if ri == rj {
            let w = [(j_at[0] - oj[0]) as i64, (j_at[1] - oj[1]) as i64];
            if w != [0, 0] {
                let root = ri as usize;
                self.windings[root].add(w);
                self.note_root(ri);
            }
            return false;
        }
        let (big, small, small_offset) = if self.size[ri as usize] >= self.size[rj as usize] {
            // Attach rj under ri: j must land at j_at, it is at oj from rj.
            (ri, rj, [j_at[0] - oj[0], j_at[1] - oj[1]])
        } else {
            (rj, ri, [oj[0] - j_at[0], oj[1] - j_at[1]])
        };
        let (a, b) = (
            self.size[big as usize] as u64,
            self.size[small as usize] as u64,
        );
        self.parent[small as usize] = big;
        self.offset[small as usize] = small_offset;
        self.size[big as usize] += self.size[small as usize];
        let w_small = self.windings[small as usize];
        self.windings[big as usize].merge(&w_small);
        self.sum_sq += 2 * a * b;
        self.size_histogram[size_bin(a as u32)] -= 1;
        self.size_histogram[size_bin(b as u32)] -= 1;
        self.size_histogram[size_bin((a + b) as u32)] += 1;
        self.largest = self.largest.max(self.size[big as usize]);
        self.note_root(big);
        true
    }

    fn note_root(&mut self, root: u32) {
        let w = self.windings[root as usize];
        if w.spans() {
            self.largest_spanning = self.largest_spanning.max(self.size[root as usize]);
            self.any_wraps_x |= w.wraps_x();
            self.any_wraps_y |= w.wraps_y();
            self.any_wraps_both |= w.wraps_both();
        }
    }

    /// Size of the largest cluster.
    pub fn largest(&self) -> u32 {
        self.largest
    }

    /// Size of the largest spanning cluster (0 if none).
    pub fn largest_spanning(&self) -> u32 {
        self.largest_spanning
    }

    /// Sum of s^2 over all clusters except one largest.
    pub fn chi_sum(&self) -> f64 {
        (self.sum_sq - self.largest as u64 * self.largest as u64) as f64
    }

    /// Isolated nodes (clusters of one node).
    pub fn singletons(&self) -> u32 {
        self.size_histogram[0]
    }

    /// Sum of s^2 over all clusters of two or more nodes except one largest: [`Self::chi_sum`]
    /// without the isolated nodes, each of which adds 1 to it (issue 11: about half of
    /// all particles at f_c, a non-critical background of chi). 0 when no bond exists.
    pub fn chi_sum_without_singletons(&self) -> f64 {
        if self.largest >= 2 {
            self.chi_sum() - self.singletons() as f64
        } else {
            0.0
        }
    }

    /// Clusters per log2 size bin (see [`SIZE_BINS`]).
    pub fn size_histogram(&self) -> &[u32; SIZE_BINS] {
        &self.size_histogram
    }

    /// Some cluster wraps along x.
    pub fn wraps_x(&self) -> bool {
        self.any_wraps_x
    }

    /// Some cluster wraps along y.
    pub fn wraps_y(&self) -> bool {
        self.any_wraps_y
    }

    /// Some cluster wraps in two independent directions.
    pub fn wraps_both(&self) -> bool {
        self.any_wraps_both
    }

    /// Number of nodes.
    pub fn n_nodes(&self) -> usize {
        self.parent.len()
    }

    /// Final labelling: for every node its cluster root, its offset, and per root the
    /// size and windings.
    pub fn labels(&mut self) -> ClusterLabels {
        let n = self.n_nodes();
        let mut root = Vec::with_capacity(n);
        let mut offset = Vec::with_capacity(n);
        for x in 0..n as u32 {
            let (r, o) = self.find(x);
            root.push(r);
            offset.push(o);
        }
        ClusterLabels {
            root,
            offset,
            size: self.size.clone(),
            windings: self.windings.clone(),
        }
    }
}

/// Cluster membership of every node at one threshold.
#[derive(Clone, Debug)]
pub struct ClusterLabels {
    /// Root node of each node's cluster (a cluster's label).
    pub root: Vec<u32>,
    /// Image offset of each node in its cluster's embedding.
    pub offset: Vec<[i32; 2]>,
    /// Cluster size, valid at roots.
    pub size: Vec<u32>,
    /// Cluster windings, valid at roots.
    pub windings: Vec<Windings>,
}

impl ClusterLabels {
    /// Size of the cluster of node `x`.
    pub fn cluster_size(&self, x: usize) -> u32 {
        self.size[self.root[x] as usize]
    }

    /// Root of the largest cluster (smallest root label among ties).
    pub fn largest_root(&self) -> Option<u32> {
        let mut best: Option<u32> = None;
        for &r in &self.root {
            let better = match best {
                None => true,
                Some(b) => {
                    let (sr, sb) = (self.size[r as usize], self.size[b as usize]);
                    sr > sb || (sr == sb && r < b)
                }
            };
            if better {
                best = Some(r);
            }
        }
        best
    }
}

/// Observables of one frame at every threshold (ascending `thresholds`), in one
/// pass over the bonds from the strongest down. A bond exists at `f_t` when its
/// force `f >= f_t` (SPEC §2).
pub fn sweep(net: &ForceNetwork, thresholds: &[f64]) -> FrameObservables {
    sweep_with(net, thresholds, |_, _| {}).0
}

/// [`sweep`] and [`first_spanning`] in one pass (bonds below the lowest threshold are
/// added only until the network spans).
pub fn sweep_and_first_spanning(
    net: &ForceNetwork,
    thresholds: &[f64],
) -> (FrameObservables, Option<(f64, f64)>) {
    sweep_with(net, thresholds, |_, _| {})
}

/// [`sweep`], also adding each threshold's cluster-size histogram (log2 bins) into
/// `histograms[k]` (one row per threshold), and [`first_spanning`] found in the same
/// pass (bonds below the lowest threshold are added only until the network spans).
pub fn sweep_with_sizes(
    net: &ForceNetwork,
    thresholds: &[f64],
    histograms: &mut [[f64; SIZE_BINS]],
) -> (FrameObservables, Option<(f64, f64)>) {
    assert_eq!(histograms.len(), thresholds.len());
    sweep_with(net, thresholds, |k, c| {
        for (h, &v) in histograms[k].iter_mut().zip(c.size_histogram()) {
            *h += v as f64;
        }
    })
}

fn sweep_with(
    net: &ForceNetwork,
    thresholds: &[f64],
    mut at_threshold: impl FnMut(usize, &WrappingClusters),
) -> (FrameObservables, Option<(f64, f64)>) {
    debug_assert!(
        thresholds.windows(2).all(|w| w[0] <= w[1]),
        "thresholds must ascend"
    );
    let mut clusters = WrappingClusters::new(net.n_nodes);
    let mut obs = FrameObservables::with_len(thresholds.len());
    obs.chi_ns_sum = vec![0.0; thresholds.len()];
    let mut next = 0usize;
    let mut first: Option<f64> = None;
    let add = |clusters: &mut WrappingClusters, next: &mut usize, first: &mut Option<f64>| {
        let b = &net.bonds[*next];
        clusters.add_bond(b);
        *next += 1;
        if first.is_none() && (clusters.wraps_x() || clusters.wraps_y()) {
            *first = Some(b.force);
        }
    };
    for k in (0..thresholds.len()).rev() {
        let t = thresholds[k];
        while next < net.bonds.len() && net.bonds[next].force >= t {
            add(&mut clusters, &mut next, &mut first);
        }
        obs.wrap_x[k] = clusters.wraps_x();
        obs.wrap_y[k] = clusters.wraps_y();
        obs.wrap_both[k] = clusters.wraps_both();
        obs.largest[k] = clusters.largest();
        obs.largest_wrap[k] = clusters.largest_spanning();
        obs.chi_sum[k] = clusters.chi_sum();
        obs.chi_ns_sum[k] = clusters.chi_sum_without_singletons();
        at_threshold(k, &clusters);
    }
    while first.is_none() && next < net.bonds.len() {
        add(&mut clusters, &mut next, &mut first);
    }
    let first = first.map(|f| (f, net.kept_fraction(f)));
    (obs, first)
}

/// The force of the bond whose addition (strongest first) first makes some cluster
/// span: the frame spans exactly at thresholds `f_t <= first_spanning_force`, so
/// P_s(f_t) is the fraction of frames with `first_spanning_force >= f_t`.
/// None when the network never spans.
pub fn first_spanning_force(net: &ForceNetwork) -> Option<f64> {
    first_spanning(net).map(|(force, _)| force)
}

/// The first spanning force and the fraction of the network's bonds kept there: the
/// bonds with force >= it (ties with it included, as the inclusive threshold keeps
/// them) over all bonds, the frame's critical bond occupation (the rank unit's q*,
/// SPEC §4). None when the network never spans.
pub fn first_spanning(net: &ForceNetwork) -> Option<(f64, f64)> {
    let mut clusters = WrappingClusters::new(net.n_nodes);
    for b in &net.bonds {
        clusters.add_bond(b);
        if clusters.wraps_x() || clusters.wraps_y() {
            return Some((b.force, net.kept_fraction(b.force)));
        }
    }
    None
}

/// Clusters of the network at one threshold (bonds with force >= `threshold`).
pub fn clusters_at(net: &ForceNetwork, threshold: f64) -> ClusterLabels {
    let mut clusters = WrappingClusters::new(net.n_nodes);
    for b in net.bonds.iter().take_while(|b| b.force >= threshold) {
        clusters.add_bond(b);
    }
    clusters.labels()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cell::Cell;
    use crate::read::lattice::{Lattice, LatticeKind};
    use rand::SeedableRng;

    fn bond(i: u32, j: u32, image: Image, force: f64) -> Bond {
        Bond { i, j, image, force }
    }

    /// A 4-node ring around a 4 x 1 torus, by hand: the ring closes (wraps x) with its
    /// fourth bond; the third and fourth bonds carry the same force, so the inclusive
    /// threshold keeps both together: f* = 0.5, q* = 4/5 of the 5 bonds (one dangling
    /// bond weaker than f*, a non-pushing contact not a bond at all).
    #[test]
    fn kept_fraction_at_the_first_spanning_force_by_hand() {
        let e: Image = [0, 0];
        let wrap: Image = [1, 0];
        let bonds = vec![
            bond(0, 1, e, 0.9),
            bond(1, 2, e, 0.7),
            bond(2, 3, e, 0.5),
            bond(3, 0, wrap, 0.5),
            bond(0, 2, e, 0.1),
            bond(1, 3, e, -0.2),
        ];
        let net = ForceNetwork::from_bonds(4, bonds);
        let (f, q) = first_spanning(&net).unwrap();
        assert_eq!((f, q), (0.5, 0.8));
        assert_eq!(first_spanning_force(&net), Some(0.5));
    }

    /// q* is blind to any per-frame increasing change of the forces (a scale, a power),
    /// and on the square lattice with uniform forces it is 1 - f* up to the sampling of
    /// the forces, near q_c = 1/2.
    #[test]
    fn the_sweep_finds_the_first_spanning_force_of_the_plain_pass() {
        for (kind, l) in [(LatticeKind::Square, 24), (LatticeKind::Triangular, 16)] {
            let lattice = Lattice::new(kind, l);
            for seed in 0..8 {
                let net = lattice.with_random_forces(&mut rand_pcg::Pcg64::seed_from_u64(seed));
                let plain = first_spanning(&net);
                let (f, _) = plain.unwrap();
                // grids that hold f*, stop above it, lie below it, and none
                let holds: Vec<f64> = (0..=20).map(|k| k as f64 / 20.0).collect();
                let above = vec![f + 0.01, f + 0.2];
                let below = vec![f * 0.5, f * 0.9];
                for grid in [&holds, &above, &below, &Vec::new()] {
                    let mut h = vec![[0.0; SIZE_BINS]; grid.len()];
                    let (obs, first) = sweep_with_sizes(&net, grid, &mut h);
                    assert_eq!(first, plain, "{kind:?} seed {seed} grid {grid:?}");
                    assert_eq!(obs, sweep(&net, grid));
                }
            }
        }
    }

    #[test]
    fn kept_fraction_is_invariant_under_monotone_force_changes() {
        let lat = Lattice::new(LatticeKind::Square, 32);
        let mut rng = rand_pcg::Pcg64::seed_from_u64(16);
        let mut mean_q = 0.0;
        let frames = 60;
        for _ in 0..frames {
            let bonds = lat.random_forces(&mut rng);
            let n = lat.n_nodes();
            let net = ForceNetwork::from_bonds(n, bonds.clone());
            let (f, q) = first_spanning(&net).unwrap();
            for change in [
                |x: f64| 3.7 * x,
                |x: f64| x.powi(3) + 1e-3,
                |x: f64| (5.0 * x).exp(),
            ] {
                let other: Vec<Bond> = bonds
                    .iter()
                    .map(|b| Bond {
                        force: change(b.force),
                        ..*b
                    })
                    .collect();
                let (_, q2) = first_spanning(&ForceNetwork::from_bonds(n, other)).unwrap();
                assert_eq!(q, q2);
            }
            let c = net.bonds.len() as f64;
            assert!((q - (1.0 - f)).abs() < 4.0 / c.sqrt(), "q* {q}, f* {f}");
            mean_q += q / frames as f64;
        }
        assert!((mean_q - 0.5).abs() < 0.05, "mean q* {mean_q}");
    }

    /// 3x3 square torus: every bond gives one cluster wrapping both ways; only the
    /// horizontal bonds give three rings that wrap x but not y.
    #[test]
    fn three_by_three_torus_by_hand() {
        let lat = Lattice::new(LatticeKind::Square, 3);
        let all: Vec<Bond> = lat
            .bonds
            .iter()
            .map(|b| Bond { force: 1.0, ..*b })
            .collect();
        let obs = sweep(&ForceNetwork::from_bonds(9, all.clone()), &[0.5, 2.0]);
        assert_eq!(
            (obs.wrap_x[0], obs.wrap_y[0], obs.wrap_both[0]),
            (true, true, true)
        );
        assert_eq!(
            (obs.largest[0], obs.largest_wrap[0], obs.chi_sum[0]),
            (9, 9, 0.0)
        );
        // Above every force: 9 isolated nodes, chi_sum = 9 - 1.
        assert_eq!(
            (obs.largest[1], obs.largest_wrap[1], obs.chi_sum[1]),
            (1, 0, 8.0)
        );
        assert!(!obs.wrap_x[1] && !obs.wrap_y[1]);

        let horizontal: Vec<Bond> = all
            .iter()
            .filter(|b| (b.j as i64 - b.i as i64).rem_euclid(3) != 0)
            .copied()
            .collect();
        assert_eq!(horizontal.len(), 9);
        let obs = sweep(&ForceNetwork::from_bonds(9, horizontal), &[0.5]);
        assert_eq!(
            (obs.wrap_x[0], obs.wrap_y[0], obs.wrap_both[0]),
            (true, false, false)
        );
        assert_eq!(
            (obs.largest[0], obs.largest_wrap[0], obs.chi_sum[0]),
            (3, 3, 18.0)
        );
    }

    /// chi without isolated nodes, by hand: 6 nodes, bonds 0-1 (f = 3), 2-3 (2), 3-4 (1).
    #[test]
    fn chi_without_singletons_by_hand() {
        let bond = |i, j, force| Bond {
            i,
            j,
            image: [0, 0],
            force,
        };
        let net =
            ForceNetwork::from_bonds(6, vec![bond(0, 1, 3.0), bond(2, 3, 2.0), bond(3, 4, 1.0)]);
        let obs = sweep(&net, &[0.5, 1.5, 2.5, 4.0]);
        // f_t = 4: no bond, 6 isolated nodes: chi_sum = 6 - 1, nothing without them.
        // f_t = 2.5: {0,1} + 4 isolated: chi_sum = 4, all of it isolated nodes.
        // f_t = 1.5: {0,1}, {2,3}, 2 isolated: one pair is the largest, the other adds 4.
        // f_t = 0.5: {2,3,4} largest, {0,1} adds 4, node 5 adds 1 to chi_sum only.
        assert_eq!(obs.chi_sum, vec![5.0, 6.0, 4.0, 5.0]);
        assert_eq!(obs.chi_ns_sum, vec![4.0, 4.0, 0.0, 0.0]);
    }

    /// A chain along the diagonal of a square torus winds (1, 1): it wraps y, not x.
    #[test]
    fn diagonal_winding_wraps_y_only() {
        let cell = Cell::orthogonal([0.0, 0.0], 5.0, 5.0);
        let pos: Vec<[f64; 2]> = (0..5).map(|k| [k as f64 + 0.5, k as f64 + 0.5]).collect();
        let contacts = (0..5u32).map(|k| (k, (k + 1) % 5, 1.0));
        let net = ForceNetwork::from_contacts(&cell, &pos, contacts);
        let obs = sweep(&net, &[0.5]);
        assert_eq!(
            (obs.wrap_x[0], obs.wrap_y[0], obs.wrap_both[0]),
            (false, true, false)
        );
        let labels = clusters_at(&net, 0.5);
        let w = labels.windings[labels.root[0] as usize];
        assert_eq!(w.rank, 1);
        assert!(w.direction == [1, 1] || w.direction == [-1, -1]);
    }

    /// A chain that follows the tilted edge b closes only through the tilted y
    /// boundary: winding (0, 1), wraps y only; the flipped cell says the same.
    #[test]
    fn wraps_only_through_tilted_boundary_and_flip_invariant() {
        let cell = Cell::tilted([0.0, 0.0], 10.0, 10.0, 4.9);
        let pos: Vec<[f64; 2]> = (0..10)
            .map(|k| cell.absolute([0.1, 0.05 + 0.1 * k as f64]))
            .collect();
        let contacts: Vec<(u32, u32, f64)> = (0..10u32).map(|k| (k, (k + 1) % 10, 1.0)).collect();
        for c in [cell, cell.flipped(1)] {
            let net = ForceNetwork::from_contacts(&c, &pos, contacts.clone());
            let obs = sweep(&net, &[0.5]);
            assert_eq!((obs.wrap_x[0], obs.wrap_y[0]), (false, true), "cell {c:?}");
            assert_eq!(obs.largest_wrap[0], 10);
        }
        // In the unflipped cell the winding is exactly b.
        let net = ForceNetwork::from_contacts(&cell, &pos, contacts);
        let labels = clusters_at(&net, 0.5);
        let d = labels.windings[labels.root[0] as usize].direction;
        assert!(d == [0, 1] || d == [0, -1], "{d:?}");
    }

    #[test]
    fn windings_lattice_rules() {
        let mut w = Windings::default();
        w.add([2, 2]);
        w.add([-1, -1]);
        assert_eq!(w.rank, 1);
        assert!(w.wraps_y() && !w.wraps_x());
        w.add([1, 0]);
        assert!(w.wraps_both());
        let mut x = Windings::default();
        x.add([3, 0]);
        assert!(x.wraps_x() && !x.wraps_y());
    }

    /// The incremental histogram equals a recount from the labels.
    #[test]
    fn size_histogram_matches_a_recount() {
        let lat = Lattice::new(LatticeKind::Square, 16);
        let mut rng = rand_pcg::Pcg64::seed_from_u64(3);
        let net = lat.with_random_forces(&mut rng);
        let thresholds = [0.3, 0.5, 0.7];
        let mut h = vec![[0.0; SIZE_BINS]; 3];
        sweep_with_sizes(&net, &thresholds, &mut h);
        for (k, &t) in thresholds.iter().enumerate() {
            let labels = clusters_at(&net, t);
            let mut expect = [0.0; SIZE_BINS];
            for (x, &r) in labels.root.iter().enumerate() {
                if r as usize == x {
                    expect[size_bin(labels.size[x])] += 1.0;
                }
            }
            assert_eq!(h[k], expect, "threshold {t}");
        }
    }

    /// A tree on the torus has no winding even where it crosses the boundary.
    #[test]
    fn crossing_the_boundary_is_not_wrapping() {
        let b = vec![
            bond(0, 1, [1, 0], 1.0),
            bond(1, 2, [0, 0], 1.0),
            bond(2, 0, [-1, 0], 1.0),
        ];
        let obs = sweep(&ForceNetwork::from_bonds(3, b), &[0.0]);
        assert!(!obs.wrap_x[0] && !obs.wrap_y[0]);
        assert_eq!(obs.largest[0], 3);
    }

    /// Against the exactly known spanning probabilities of the square bond torus at
    /// p_c (Newman & Ziff 2000/2001, Pinson 1994): R_e = 0.690473725 (either),
    /// R_y = 0.521058290 ("wraps vertically"). Finite-size corrections at L = 32 are
    /// far below the statistical error of 4000 samples (sigma ~ 0.007).
    #[test]
    fn square_lattice_wrapping_probabilities_at_pc() {
        let lat = Lattice::new(LatticeKind::Square, 32);
        let mut rng = rand_pcg::Pcg64::seed_from_u64(7);
        let samples = 4000;
        let (mut either, mut vertical, mut horizontal) = (0.0, 0.0, 0.0);
        for _ in 0..samples {
            let obs = sweep(&lat.with_random_forces(&mut rng), &[0.5]);
            either += (obs.wrap_x[0] || obs.wrap_y[0]) as u8 as f64;
            vertical += obs.wrap_y[0] as u8 as f64;
            horizontal += obs.wrap_x[0] as u8 as f64;
        }
        let n = samples as f64;
        for (est, exact) in [(either / n, 0.690473725), (vertical / n, 0.521058290)] {
            let sigma = (exact * (1.0 - exact) / n).sqrt();
            assert!(
                (est - exact).abs() < 3.0 * sigma,
                "estimate {est} vs exact {exact} (sigma {sigma})"
            );
        }
        // SPEC §3: the asymmetric rules give R_x < R_y on the square torus.
        assert!(horizontal < vertical);
    }
}

//! Rigidity percolation of a force network: rigid clusters from the (2,3) pebble game
//! at every threshold of a sweep (SPEC §7 `--rigidity`).
//!
//! - [`pebble`]: the pebble game of Jacobs & Hendrickson (1997): independent and
//!   redundant bonds, floppy modes, and the nodes rigid with a fresh bond;
//! - [`incremental`]: rigid clusters kept current while bonds are added strongest first
//!   ([`RigidityState`]), with each node's image offset per rigid cluster;
//! - [`wrapping`]: windings of a cluster and the SPEC §3 wrapping rules.
//!
//! The pebble game runs on the network's graph with periodic bonds as ordinary edges,
//! as Jacobs-Thorpe and Javerzat-Notarmuzi do on the periodic triangular lattice: a
//! generic framework in the plane whose rigid clusters are then checked for windings.
//! Observables follow SPEC §4 with rigid clusters in place of connected ones: a rigid
//! cluster is a set of bonds, its size the number of its nodes, a bondless node is a
//! cluster of size 1, and a pivot node (in several rigid clusters) counts once in each
//! of them, as in Jacobs & Thorpe's cluster moments (docs/rigidity.md).

pub mod incremental;
pub mod pebble;
pub mod wrapping;

pub use incremental::{BondKind, PathStats, RigidCluster, RigidSnapshot, RigidityState};
pub use pebble::PebbleGame;
pub use wrapping::Windings;

use crate::frame::network::ForceNetwork;
use crate::frame::observables::FrameObservables;
use crate::frame::percolation::WrappingClusters;

/// One frame's rigid-cluster sweep: the observables at every threshold, the force at
/// which a rigid cluster first spans, and how rigid the spanning force cluster is.
pub struct RigidSweep {
    /// Observables at every threshold, in the shape of the connectivity sweep's.
    pub observables: FrameObservables,
    /// The force of the bond (strongest first) whose addition makes a rigid cluster
    /// span the cell for the first time: the frame's rigid f* (None: the whole network
    /// never does). A rigid cluster spans at `f_t` iff `f_t <= f*`.
    pub first_spanning_force: Option<f64>,
    /// The fraction of the frame's bonds kept at the rigid f* (its ties included, as
    /// the inclusive threshold keeps them): the rigid transition's bond occupation.
    /// The kept network's mean degree there is `2 q bonds / N`.
    pub first_spanning_kept: Option<f64>,
    /// The spanning force cluster at the connected f* and its rigid part (None: the
    /// network never spans).
    pub spanning_cluster: Option<SpanningClusterRigidity>,
}

/// How rigid the connected spanning cluster is at the frame's own connected first
/// spanning force f*, where the force chains first span (every bond with `f >= f*`
/// kept). A rigid cluster is a set of bonds; one bond alone is trivially rigid (two
/// particles at a fixed distance), so "rigid" below means a rigid cluster of at least
/// three particles. When several clusters span at once, they are taken together.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SpanningClusterRigidity {
    /// Particles of the spanning cluster(s).
    pub particles: u32,
    /// The fraction of those particles in the largest rigid cluster among them (a
    /// single bond, 2 particles, when none is larger); 1 when the spanning cluster is
    /// rigid as a whole.
    pub largest_rigid_fraction: f64,
    /// The fraction of those particles in some rigid cluster of at least 3 particles.
    pub rigid_fraction: f64,
}

impl SpanningClusterRigidity {
    /// The spanning cluster(s) of the bonds added to `connected` so far, measured
    /// against the rigid clusters of the same bonds in `rigid`.
    fn of(connected: &mut WrappingClusters, rigid: &RigidityState) -> SpanningClusterRigidity {
        let labels = connected.labels();
        let spanning: Vec<bool> = labels
            .root
            .iter()
            .map(|&r| labels.windings[r as usize].spans())
            .collect();
        let particles = spanning.iter().filter(|&&s| s).count() as u32;
        let mut in_rigid = vec![false; spanning.len()];
        let mut largest = 0u32;
        for c in rigid.clusters() {
            // a rigid cluster's bonds are connected: its nodes share one cluster
            if !spanning[c.nodes[0] as usize] {
                continue;
            }
            largest = largest.max(c.nodes.len() as u32);
            if c.nodes.len() >= 3 {
                for &n in &c.nodes {
                    in_rigid[n as usize] = true;
                }
            }
        }
        let rigid_particles = in_rigid.iter().filter(|&&r| r).count();
        SpanningClusterRigidity {
            particles,
            largest_rigid_fraction: largest as f64 / particles as f64,
            rigid_fraction: rigid_particles as f64 / particles as f64,
        }
    }
}

/// Rigid-cluster observables of one frame at every threshold (ascending, in the
/// network's force units), in the same shape as the connectivity sweep's: a bond is
/// present at `f_t` when its force is `>= f_t`. One pass over the bonds, strongest
/// first, with the connected clusters kept alongside to find the connected f* and
/// measure the spanning cluster there; when no rigid cluster spans at the lowest
/// threshold the pass goes on below it, only to find the rigid first spanning force.
pub fn rigid_sweep(net: &ForceNetwork, thresholds_ascending: &[f64]) -> RigidSweep {
    assert!(
        thresholds_ascending.windows(2).all(|w| w[0] <= w[1]),
        "thresholds must be ascending"
    );
    let mut pass = RigidPass {
        net,
        rigid: RigidityState::new(net.n_nodes),
        connected: WrappingClusters::new(net.n_nodes),
        next: 0,
        rigid_first: None,
        connected_first: None,
        spanning_cluster: None,
    };
    let mut obs = FrameObservables::with_len(thresholds_ascending.len());
    for (k, &threshold) in thresholds_ascending.iter().enumerate().rev() {
        pass.add_down_to(threshold);
        let s = pass.rigid.snapshot();
        obs.wrap_x[k] = s.wrap_x;
        obs.wrap_y[k] = s.wrap_y;
        obs.wrap_both[k] = s.wrap_both;
        obs.largest[k] = s.largest;
        obs.largest_wrap[k] = s.largest_wrap;
        obs.chi_sum[k] = s.chi_sum;
    }
    while !pass.rigid.spans() && pass.next < net.bonds.len() {
        pass.add_next();
    }
    // a rigid cluster spans only where a connected one does, so the connected f* is
    // passed by now; bonds tied with it may be left
    if let (Some(f), None) = (pass.connected_first, pass.spanning_cluster) {
        pass.add_down_to(f);
        pass.measure_spanning_cluster();
    }
    let first_spanning_kept = pass.rigid_first.map(|f| net.kept_fraction(f));
    RigidSweep {
        observables: obs,
        first_spanning_force: pass.rigid_first,
        first_spanning_kept,
        spanning_cluster: pass.spanning_cluster,
    }
}

/// The state of [`rigid_sweep`]'s pass: bonds `..next` (strongest first) added to both
/// the rigid and the connected clusters.
struct RigidPass<'a> {
    net: &'a ForceNetwork,
    rigid: RigidityState,
    connected: WrappingClusters,
    next: usize,
    rigid_first: Option<f64>,
    connected_first: Option<f64>,
    spanning_cluster: Option<SpanningClusterRigidity>,
}

impl RigidPass<'_> {
    /// Measure the spanning cluster of the bonds added so far against their rigid
    /// clusters (once: the connected clusters stop growing after it).
    fn measure_spanning_cluster(&mut self) {
        self.spanning_cluster = Some(SpanningClusterRigidity::of(
            &mut self.connected,
            &self.rigid,
        ));
    }

    /// Add every bond with force `>= floor` not added yet.
    fn add_down_to(&mut self, floor: f64) {
        while self.next < self.net.bonds.len() && self.net.bonds[self.next].force >= floor {
            self.add_next();
        }
    }

    /// Add the next bond; the spanning cluster is measured just before the first bond
    /// below the connected f*, when exactly the bonds kept there are in.
    fn add_next(&mut self) {
        let b = self.net.bonds[self.next];
        if let (Some(f), None) = (self.connected_first, self.spanning_cluster) {
            if b.force < f {
                self.measure_spanning_cluster();
            }
        }
        self.rigid.add_bond(b.i, b.j, b.image);
        self.next += 1;
        if self.rigid_first.is_none() && self.rigid.spans() {
            self.rigid_first = Some(b.force);
        }
        if self.connected_first.is_none() {
            self.connected.add_bond(&b);
            if self.connected.wraps_x() || self.connected.wraps_y() {
                self.connected_first = Some(b.force);
            }
        } else if self.spanning_cluster.is_none() {
            self.connected.add_bond(&b);
        }
    }
}

/// The number of bonds (strongest first) at which a rigid cluster first spans, or
/// `None` if the whole network never does. The spanning probability `P_s(f_t)` of an
/// ensemble is the fraction of frames whose `force` of that bond is `>= f_t`.
pub fn bonds_to_first_rigid_span(net: &ForceNetwork) -> Option<usize> {
    let mut state = RigidityState::new(net.n_nodes);
    for (k, b) in net.bonds.iter().enumerate() {
        state.add_bond(b.i, b.j, b.image);
        if state.spans() {
            return Some(k + 1);
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cell::Image;
    use crate::read::lattice::{Lattice, LatticeKind};
    use rand::SeedableRng;
    use rand_pcg::Pcg64;

    /// The body path and the plain pebble-game search give the same decomposition,
    /// bond after bond, on diluted triangular lattices (where bodies are large).
    #[test]
    fn body_path_agrees_with_plain_search_on_lattices() {
        for (l, seed) in [(6usize, 1u64), (8, 2), (12, 3)] {
            let lattice = Lattice::new(LatticeKind::Triangular, l);
            let net = lattice.with_random_forces(&mut Pcg64::seed_from_u64(seed));
            let mut fast = RigidityState::with_body_min_size(net.n_nodes, 3);
            let mut plain = RigidityState::with_body_min_size(net.n_nodes, u32::MAX);
            for (k, b) in net.bonds.iter().enumerate() {
                assert_eq!(
                    fast.add_bond(b.i, b.j, b.image),
                    plain.add_bond(b.i, b.j, b.image)
                );
                if k % 7 == 0 || k + 1 == net.bonds.len() {
                    let flags = |c: &RigidCluster| {
                        (
                            c.nodes.clone(),
                            c.bonds.clone(),
                            c.windings.wraps_x(),
                            c.windings.wraps_y(),
                            c.windings.rank(),
                        )
                    };
                    let f: Vec<_> = fast.clusters().iter().map(flags).collect();
                    let p: Vec<_> = plain.clusters().iter().map(flags).collect();
                    assert_eq!(f, p, "L {l} after {} bonds", k + 1);
                    assert_eq!(fast.snapshot(), plain.snapshot());
                }
            }
            let stats = fast.path_stats();
            assert!(
                stats.absorbed > 0 && stats.not_absorbed > 0,
                "both body outcomes exercised: {stats:?}"
            );
        }
    }

    #[test]
    fn full_triangular_lattice_is_one_rigid_cluster_wrapping_both_ways() {
        let l = 6;
        let lattice = Lattice::new(LatticeKind::Triangular, l);
        let net = lattice.with_random_forces(&mut Pcg64::seed_from_u64(9));
        let obs = rigid_sweep(&net, &[0.0]).observables;
        assert_eq!(obs.largest[0] as usize, l * l);
        assert_eq!(obs.largest_wrap[0] as usize, l * l);
        assert!(obs.wrap_x[0] && obs.wrap_y[0] && obs.wrap_both[0]);
        assert_eq!(obs.chi_sum[0], 0.0);
        let mut s = RigidityState::new(net.n_nodes);
        for b in &net.bonds {
            s.add_bond(b.i, b.j, b.image);
        }
        // 3 L^2 bonds, 2 L^2 - 3 independent: L^2 + 3 redundant, 3 floppy modes.
        assert_eq!((s.floppy_modes(), s.redundant_bonds()), (3, l * l + 3));
    }

    /// Connected clusters with windings by union-find with image offsets: the reference
    /// the rigid clusters are compared with (each rigid cluster lies inside one).
    struct Connectivity {
        parent: Vec<u32>,
        /// Offset of a node relative to its parent.
        offset: Vec<Image>,
        size: Vec<u32>,
        windings: Vec<Windings>,
    }

    impl Connectivity {
        fn new(n: usize) -> Connectivity {
            Connectivity {
                parent: (0..n as u32).collect(),
                offset: vec![[0, 0]; n],
                size: vec![1; n],
                windings: vec![Windings::none(); n],
            }
        }

        fn find(&mut self, x: u32) -> (u32, Image) {
            let p = self.parent[x as usize];
            if p == x {
                return (x, [0, 0]);
            }
            let (root, op) = self.find(p);
            let o = self.offset[x as usize];
            let total = [o[0] + op[0], o[1] + op[1]];
            self.parent[x as usize] = root;
            self.offset[x as usize] = total;
            (root, total)
        }

        fn add(&mut self, i: u32, j: u32, image: Image) {
            let (ri, oi) = self.find(i);
            let (rj, oj) = self.find(j);
            if ri == rj {
                self.windings[ri as usize]
                    .add([oi[0] + image[0] - oj[0], oi[1] + image[1] - oj[1]]);
                return;
            }
            let (big, small, shift) = if self.size[ri as usize] >= self.size[rj as usize] {
                // offset of rj relative to ri: o_j' = o_i + image - o_j
                (ri, rj, [oi[0] + image[0] - oj[0], oi[1] + image[1] - oj[1]])
            } else {
                (rj, ri, [oj[0] - image[0] - oi[0], oj[1] - image[1] - oi[1]])
            };
            self.parent[small as usize] = big;
            self.offset[small as usize] = shift;
            self.size[big as usize] += self.size[small as usize];
            let w = self.windings[small as usize];
            self.windings[big as usize].merge(&w);
        }
    }

    /// Rigid clusters are never larger than connected ones, and a spanning rigid
    /// cluster lies in a spanning connected cluster.
    #[test]
    fn rigid_clusters_never_exceed_connected_ones() {
        let l = 24;
        let lattice = Lattice::new(LatticeKind::Triangular, l);
        let thresholds: Vec<f64> = (0..=20).map(|k| k as f64 / 20.0).collect();
        for seed in 0..4 {
            let net = lattice.with_random_forces(&mut Pcg64::seed_from_u64(100 + seed));
            let rigid = rigid_sweep(&net, &thresholds).observables;
            for (k, &t) in thresholds.iter().enumerate() {
                let mut conn = Connectivity::new(net.n_nodes);
                for b in net.bonds.iter().take_while(|b| b.force >= t) {
                    conn.add(b.i, b.j, b.image);
                }
                let roots: Vec<u32> = (0..net.n_nodes as u32)
                    .filter(|&x| conn.parent[x as usize] == x)
                    .collect();
                let largest = roots.iter().map(|&r| conn.size[r as usize]).max().unwrap();
                let spans = roots.iter().any(|&r| conn.windings[r as usize].spans());
                assert!(
                    rigid.largest[k] <= largest,
                    "f_t {t}: rigid {} > connected {largest}",
                    rigid.largest[k]
                );
                assert!(rigid.largest_wrap[k] <= largest);
                if rigid.wrap_x[k] || rigid.wrap_y[k] {
                    assert!(
                        spans,
                        "f_t {t}: a rigid cluster spans but no connected one does"
                    );
                }
            }
            // Not vacuous: at low thresholds the rigid cluster spans, at high ones it is small.
            assert!(rigid.wrap_both[0] && rigid.largest[0] as usize == net.n_nodes);
            assert!(rigid.largest[20] == 1);
        }
    }

    /// The bond fractions `p_span` at which a rigid cluster first spans (wraps x or y),
    /// for `samples` diluted L x L triangular lattices. Their empirical distribution
    /// function is the spanning probability P_s(p) of the canonical (fixed bond
    /// number) ensemble, Newman-Ziff style.
    fn spanning_fractions(l: usize, samples: usize, seed: u64) -> Vec<f64> {
        let lattice = Lattice::new(LatticeKind::Triangular, l);
        let mut rng = Pcg64::seed_from_u64(seed);
        let total = lattice.bonds.len() as f64;
        let mut p: Vec<f64> = (0..samples)
            .map(|_| {
                let net = lattice.with_random_forces(&mut rng);
                bonds_to_first_rigid_span(&net).expect("the full lattice spans") as f64 / total
            })
            .collect();
        p.sort_by(f64::total_cmp);
        p
    }

    fn mean_and_error(p: &[f64]) -> (f64, f64) {
        let n = p.len() as f64;
        let mean = p.iter().sum::<f64>() / n;
        let var = p.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / (n - 1.0);
        (mean, (var / n).sqrt())
    }

    /// Fraction of sorted samples `<= x`: the spanning probability at bond fraction x.
    fn spanning_probability(sorted: &[f64], x: f64) -> f64 {
        sorted.partition_point(|&v| v <= x) as f64 / sorted.len() as f64
    }

    /// Where P_s of the smaller system (`small`, broader) crosses that of the larger
    /// one: on a fine grid between the extremes of their difference, the first sign
    /// change, linearly interpolated.
    fn crossing(small: &[f64], large: &[f64]) -> f64 {
        let (lo, hi) = (
            small[0].min(large[0]),
            small[small.len() - 1].max(large[large.len() - 1]),
        );
        let grid: Vec<f64> = (0..=4000)
            .map(|k| lo + (hi - lo) * k as f64 / 4000.0)
            .collect();
        let d: Vec<f64> = grid
            .iter()
            .map(|&x| spanning_probability(small, x) - spanning_probability(large, x))
            .collect();
        let argmax = (0..d.len()).max_by(|&a, &b| d[a].total_cmp(&d[b])).unwrap();
        let argmin = (0..d.len()).min_by(|&a, &b| d[a].total_cmp(&d[b])).unwrap();
        for k in argmax..argmin.max(argmax) {
            if d[k] > 0.0 && d[k + 1] <= 0.0 {
                return grid[k] + (grid[k + 1] - grid[k]) * d[k] / (d[k] - d[k + 1]);
            }
        }
        f64::NAN
    }

    /// Crossing estimate and its bootstrap standard error (resampling realizations).
    fn crossing_with_error(small: &[f64], large: &[f64], seed: u64) -> (f64, f64) {
        use rand::Rng;
        let estimate = crossing(small, large);
        let mut rng = Pcg64::seed_from_u64(seed);
        let mut resample = |v: &[f64]| {
            let mut r: Vec<f64> = (0..v.len())
                .map(|_| v[rng.random_range(0..v.len())])
                .collect();
            r.sort_by(f64::total_cmp);
            r
        };
        let boots: Vec<f64> = (0..200)
            .map(|_| crossing(&resample(small), &resample(large)))
            .filter(|x| x.is_finite())
            .collect();
        (
            estimate,
            mean_and_error(&boots).1 * (boots.len() as f64).sqrt(),
        )
    }

    /// The bond-diluted triangular lattice's rigidity threshold, p_c = 0.66027
    /// (Javerzat-Notarmuzi; Jacobs-Thorpe 0.6602(4)), from the crossing of P_s for
    /// L = 32 and 64. Tolerance 0.004: three bootstrap errors of this sample (about
    /// 0.0013 each) plus the offset of this pair's crossing from p_c measured with
    /// 2.5x the samples (-0.0005 +- 0.0009, docs/rigidity.md). Connectivity percolation
    /// would give 0.347; a rigid cluster that never spans gives no crossing at all.
    #[test]
    fn triangular_rigidity_threshold_from_spanning_crossing() {
        let small = spanning_fractions(32, 1200, 32);
        let large = spanning_fractions(64, 500, 64);
        let (pc, err) = crossing_with_error(&small, &large, 3);
        assert!(
            err < 0.002,
            "bootstrap error {err} too large for the tolerance"
        );
        assert!((pc - 0.66027).abs() < 0.004, "p_c {pc} +- {err}");
        // Finite tori span early: the mean spanning fraction is below p_c and rises with L.
        let (m32, m64) = (mean_and_error(&small).0, mean_and_error(&large).0);
        assert!(m32 < m64 && m64 < pc, "means {m32} {m64}, crossing {pc}");
    }

    /// SPEC §3: the rigid wrapping observables do not change when the Lees-Edwards box
    /// flips. The same contacts are imaged in the triangular lattice's cell (tilt L/2)
    /// and in its flipped description (tilt -L/2), where minimum images differ.
    #[test]
    fn rigid_wrapping_is_invariant_under_box_flips() {
        use crate::frame::network::ForceNetwork;
        use rand::Rng;
        let lattice = Lattice::new(LatticeKind::Triangular, 10);
        let mut rng = Pcg64::seed_from_u64(77);
        let contacts: Vec<(u32, u32, f64)> = lattice
            .bonds
            .iter()
            .map(|b| (b.i, b.j, 1.0 - rng.random::<f64>()))
            .collect();
        let thresholds: Vec<f64> = (0..=40).map(|k| k as f64 / 40.0).collect();
        let sweep = |cell: &crate::cell::Cell| {
            let net =
                ForceNetwork::from_contacts(cell, &lattice.positions, contacts.iter().copied());
            rigid_sweep(&net, &thresholds).observables
        };
        let original = sweep(&lattice.cell);
        let flipped_cell = lattice.cell.flipped(1);
        let images_differ = contacts.iter().any(|&(i, j, _)| {
            let (pi, pj) = (lattice.positions[i as usize], lattice.positions[j as usize]);
            lattice.cell.separation(pi, pj).1 != flipped_cell.separation(pi, pj).1
        });
        assert!(
            images_differ,
            "the flip must change some images for the test to mean anything"
        );
        assert_eq!(sweep(&flipped_cell), original);
        assert!(original.wrap_x.iter().any(|&w| w) && original.wrap_y.iter().any(|&w| w));
    }

    /// Thresholds are inclusive (f >= f_t) and the sweep reads each one off one pass.
    #[test]
    fn sweep_thresholds_are_inclusive() {
        use crate::frame::network::{Bond, ForceNetwork};
        let bond = |i, j, force| Bond {
            i,
            j,
            image: [0, 0],
            force,
        };
        let net =
            ForceNetwork::from_bonds(4, vec![bond(0, 1, 0.5), bond(1, 2, 0.3), bond(2, 0, 0.7)]);
        let obs = rigid_sweep(&net, &[0.3, 0.5, 0.7, 0.71]).observables;
        assert_eq!(obs.largest, [3, 2, 2, 1]);
        // chi without one largest: {0,1,2} {3}: 9 + 1 - 9; {0,1} {0,2} {3}: 4 + 4 + 1 - 4;
        // {0,2} {1} {3}: 4 + 1 + 1 - 4; four single nodes: 4 - 1.
        assert_eq!(obs.chi_sum, [1.0, 5.0, 2.0, 3.0]);
        assert!(obs.wrap_x.iter().all(|&w| !w));
    }

    /// The sweep's first rigid spanning force is the force of the bond at which the
    /// plain bond-by-bond search first spans, whether that lies inside the grid or
    /// below its lowest threshold; and the rigid wrap flags turn on exactly at it.
    #[test]
    fn sweep_reports_the_first_rigid_spanning_force() {
        let lattice = Lattice::new(LatticeKind::Triangular, 12);
        for seed in 0..6 {
            let net = lattice.with_random_forces(&mut Pcg64::seed_from_u64(500 + seed));
            let k = bonds_to_first_rigid_span(&net).expect("the full lattice spans");
            let expected = net.bonds[k - 1].force;
            // a grid that holds the transition, and one that stops above it
            let inside: Vec<f64> = (0..=20).map(|k| k as f64 / 20.0).collect();
            let above: Vec<f64> = (0..=5).map(|j| expected + 0.01 + j as f64 * 0.05).collect();
            for grid in [&inside, &above] {
                let sweep = rigid_sweep(&net, grid);
                assert_eq!(sweep.first_spanning_force, Some(expected), "seed {seed}");
                for (t, &f_t) in grid.iter().enumerate() {
                    let spans = sweep.observables.largest_wrap[t] > 0;
                    assert_eq!(spans, f_t <= expected, "seed {seed}, f_t {f_t}");
                }
            }
        }
        // a network that never spans rigidly: a single triangle
        let bond = |i, j, force| crate::frame::network::Bond {
            i,
            j,
            image: [0, 0],
            force,
        };
        let net =
            ForceNetwork::from_bonds(3, vec![bond(0, 1, 0.5), bond(1, 2, 0.3), bond(2, 0, 0.7)]);
        assert_eq!(rigid_sweep(&net, &[0.4]).first_spanning_force, None);
    }

    /// A network small enough to check by hand: a ring of 4 particles winding once
    /// along x with a triangle on one of its bonds, and apart from it a rigid pair of
    /// triangles (4 particles) that does not span. At the connected f* (0.6, the bond
    /// that closes the ring) the spanning cluster is {0..4}; its rigid part is the
    /// triangle {0, 1, 4} (the ring with the triangle has 6 bonds, 2 * 5 - 3 = 7 would
    /// be needed for it to be rigid), so 3 of its 5 particles. The larger rigid cluster
    /// outside it does not count. No rigid cluster ever spans.
    #[test]
    fn spanning_cluster_rigidity_by_hand() {
        use crate::frame::network::{Bond, ForceNetwork};
        let bond = |i, j, image, force| Bond { i, j, image, force };
        let net = ForceNetwork::from_bonds(
            9,
            vec![
                bond(0, 1, [0, 0], 0.9),
                bond(1, 2, [0, 0], 0.8),
                bond(2, 3, [0, 0], 0.85),
                bond(3, 0, [1, 0], 0.6),
                bond(0, 4, [0, 0], 0.95),
                bond(1, 4, [0, 0], 0.7),
                bond(5, 6, [0, 0], 0.99),
                bond(6, 7, [0, 0], 0.99),
                bond(7, 5, [0, 0], 0.99),
                bond(5, 8, [0, 0], 0.98),
                bond(6, 8, [0, 0], 0.98),
                bond(2, 5, [0, 0], 0.5),
            ],
        );
        for grid in [&[0.1, 0.65, 0.9][..], &[][..], &[0.6][..]] {
            let sweep = rigid_sweep(&net, grid);
            let s = sweep.spanning_cluster.expect("the ring spans");
            assert_eq!(s.particles, 5, "grid {grid:?}");
            assert_eq!(s.largest_rigid_fraction, 3.0 / 5.0);
            assert_eq!(s.rigid_fraction, 3.0 / 5.0);
            assert_eq!(sweep.first_spanning_force, None);
            assert_eq!(sweep.first_spanning_kept, None);
        }
        // without the ring's closing bond nothing spans
        let open = ForceNetwork::from_bonds(
            9,
            net.bonds
                .iter()
                .copied()
                .filter(|b| b.image == [0, 0])
                .collect(),
        );
        assert_eq!(rigid_sweep(&open, &[0.5]).spanning_cluster, None);
    }

    /// The spanning cluster is the one the connectivity sweep sees at the connected f*
    /// (its size is `largest_wrap` there, as computed by the plain union-find); on the
    /// full triangular lattice with equal forces every bond comes in at once, and the
    /// spanning cluster is the whole lattice, rigid as a whole.
    #[test]
    fn spanning_cluster_is_the_connected_one_at_its_first_spanning_force() {
        let lattice = Lattice::new(LatticeKind::Triangular, 12);
        for seed in 0..6 {
            let net = lattice.with_random_forces(&mut Pcg64::seed_from_u64(700 + seed));
            let f = crate::frame::percolation::first_spanning_force(&net).unwrap();
            let connected = crate::frame::percolation::sweep(&net, &[f]);
            let s = rigid_sweep(&net, &[0.2, 0.5]).spanning_cluster.unwrap();
            assert_eq!(s.particles, connected.largest_wrap[0], "seed {seed}");
            assert!(s.largest_rigid_fraction <= 1.0 && s.rigid_fraction <= 1.0);
            assert!(s.rigid_fraction >= s.largest_rigid_fraction || s.rigid_fraction == 0.0);
        }
        let mut net = lattice.with_random_forces(&mut Pcg64::seed_from_u64(1));
        net.bonds.iter_mut().for_each(|b| b.force = 0.5);
        let sweep = rigid_sweep(&net, &[0.1]);
        let s = sweep.spanning_cluster.unwrap();
        assert_eq!(s.particles as usize, 144);
        assert_eq!((s.largest_rigid_fraction, s.rigid_fraction), (1.0, 1.0));
        assert_eq!(sweep.first_spanning_force, Some(0.5));
        assert_eq!(sweep.first_spanning_kept, Some(1.0));
    }

    /// Measurement for docs/rigidity.md: p_c(L) for L = 16 ... 128 (minutes of CPU).
    /// Reported: the mean spanning fraction per L and the crossing of P_s(L), P_s(2L).
    #[test]
    #[ignore]
    fn triangular_rigidity_threshold_up_to_l128() {
        let sizes = [(16usize, 4000usize), (32, 2000), (64, 1000), (128, 600)];
        let mut samples = Vec::new();
        for (l, count) in sizes {
            let start = std::time::Instant::now();
            let p = spanning_fractions(l, count, 2024 + l as u64);
            let (mean, err) = mean_and_error(&p);
            println!(
                "L {l:4} samples {count:5} mean p_span {mean:.5} +- {err:.5}  ({:.1} s)",
                start.elapsed().as_secs_f64()
            );
            samples.push(p);
        }
        let mut last = (0.0, 0.0);
        for k in 1..sizes.len() {
            let (pc, err) = crossing_with_error(&samples[k - 1], &samples[k], 7 + k as u64);
            println!(
                "crossing P_s(L={}) = P_s(L={}): p_c {pc:.5} +- {err:.5}",
                sizes[k - 1].0,
                sizes[k].0
            );
            last = (pc, err);
        }
        assert!(
            (last.0 - 0.6603).abs() < 0.002,
            "crossing of L = 64 and 128: p_c {} +- {}",
            last.0,
            last.1
        );
    }
}

//! Rigid clusters kept current while bonds are added one at a time (strongest first),
//! so that every threshold of a sweep is read off one pass, as Newman-Ziff do for
//! connectivity and Javerzat & Notarmuzi (arXiv 2507.00741) for rigidity.
//!
//! Facts of 2D generic rigidity the bookkeeping rests on:
//! - two distinct rigid clusters share at most one node (a pivot), so each bond lies in
//!   exactly one rigid cluster and two nodes share at most one cluster;
//! - a redundant bond `(u, v)` joins nodes that are already mutually rigid, i.e. the one
//!   cluster containing both: it changes no cluster's nodes ("overconstraining"), only
//!   perhaps its windings;
//! - an independent bond `e` leaves every cluster alone except that it creates the
//!   cluster `C` of the nodes rigid with `e` (found by the pebble game), which absorbs
//!   every old cluster with a bond inside `C` (two nodes in `C`). A cluster sharing one
//!   node with `C` keeps it as a pivot.
//!
//! Each node keeps, per rigid cluster it belongs to, its image offset `o` in that
//! cluster's unwrapped coordinates: a bond `i -> j` with image `m` inside the cluster
//! should satisfy `o_j = o_i + m`, and a mismatch `o_i + m - o_j != 0` is the winding
//! of a cycle (SPEC §3).
//!
//! Cost per bond. A redundant bond is recognised from the clusters alone (its ends share
//! one), with no pebble search. An independent bond is covered from the end outside
//! the larger cluster; its cluster is found either by treating the largest cluster
//! touching it (and the largest of all) as a body — three pebbles pinned on the body,
//! which is then rigid as a whole and never searched — or, away from large clusters,
//! by the plain search. Merges relabel the smaller side only (the largest old cluster
//! keeps its id and offsets), `O(N log N)` in total. The remaining costs (pebble
//! searches to re-pin, searches that must pass through a large cluster the body path
//! did not try) have no useful worst-case bound (`O(N)` per bond, `O(N^2)` per pass);
//! measured work of a pass (search visits + relabels) grows as N^1.3 rising to N^1.55 on
//! the triangular lattice up to N = 262144 (docs/rigidity.md), not the N^1.02 of
//! Javerzat-Notarmuzi.

use super::pebble::{PebbleGame, Prior};
use super::wrapping::Windings;
use crate::cell::Image;

const NO_CLUSTER: u32 = u32::MAX;

/// Clusters of at least this many nodes are treated as bodies (see
/// [`RigidityState::with_body_min_size`]).
pub const BODY_MIN_SIZE: u32 = 8;

/// Whether a bond added to the network constrains a new degree of freedom.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BondKind {
    /// Removes one floppy mode.
    Independent,
    /// Overconstrains a rigid region; floppy modes unchanged.
    Redundant,
}

/// One rigid cluster as reported to callers (a copy, for inspection and tests).
#[derive(Clone, Debug, PartialEq)]
pub struct RigidCluster {
    /// Its nodes, sorted.
    pub nodes: Vec<u32>,
    /// Indices (insertion order) of its bonds, sorted.
    pub bonds: Vec<usize>,
    /// Its windings.
    pub windings: Windings,
}

/// The rigid-cluster observables of SPEC §4 at the current bond set.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RigidSnapshot {
    /// Some rigid cluster wraps along x.
    pub wrap_x: bool,
    /// Some rigid cluster wraps along y.
    pub wrap_y: bool,
    /// Some rigid cluster wraps along both.
    pub wrap_both: bool,
    /// Nodes in the largest rigid cluster (1 when there are no bonds but some nodes).
    pub largest: u32,
    /// Nodes in the largest spanning rigid cluster, 0 when none spans.
    pub largest_wrap: u32,
    /// Sum of s^2 over rigid clusters (bondless nodes count as clusters of size 1)
    /// except one largest; a pivot node counts in each of its clusters.
    pub chi_sum: f64,
}

#[derive(Clone, Copy, Debug)]
struct StoredBond {
    i: u32,
    j: u32,
    image: Image,
    cluster: u32,
}

#[derive(Clone, Copy, Debug)]
struct Membership {
    cluster: u32,
    offset: Image,
}

#[derive(Clone, Copy, Debug)]
struct ClusterRecord {
    size: u32,
    alive: bool,
    windings: Windings,
    /// Two of its nodes where its three spare pebbles were last gathered (pinning
    /// there again is then free).
    pins: [u32; 2],
}

/// Rigid-cluster decomposition of a growing network (the incremental (2,3) pebble game).
#[derive(Clone, Debug)]
pub struct RigidityState {
    game: PebbleGame,
    bonds: Vec<StoredBond>,
    /// Per node, the indices of all its bonds (independent and redundant).
    node_bonds: Vec<Vec<u32>>,
    /// Per node, the rigid clusters it belongs to with its offset in each.
    membership: Vec<Vec<Membership>>,
    clusters: Vec<ClusterRecord>,
    redundant: usize,
    bondless_nodes: usize,
    alive_clusters: usize,
    /// Sum over alive clusters of size^2, plus one per bondless node.
    sum_sq: u128,
    largest: u32,
    largest_wrap: u32,
    any_wrap_x: bool,
    any_wrap_y: bool,
    any_wrap_both: bool,
    // Scratch for building a new cluster.
    component: Vec<u32>,
    node_offset: Vec<Image>,
    node_mark: Vec<u32>,
    bond_mark: Vec<u32>,
    mark: u32,
    /// Clusters of at least this many nodes are treated as bodies ([`BODY_MIN_SIZE`]).
    body_min_size: u32,
    stats: PathStats,
    /// Id of the largest cluster (`NO_CLUSTER` while there are no bonds).
    largest_id: u32,
}

/// How the independent bonds so far were handled (for cost analysis and tests).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct PathStats {
    /// Plain pebble-game search of the bond's cluster, no body involved.
    pub plain: usize,
    /// The bond is a rigid cluster of its own, known without a search.
    pub own_cluster: usize,
    /// Body path: the bond rigidified nodes onto a large cluster.
    pub absorbed: usize,
    /// Body tests where the large cluster was not absorbed.
    pub not_absorbed: usize,
    /// Nodes written into clusters (new cluster sizes or nodes joining a body).
    pub nodes_relabelled: usize,
    /// Nodes found by the searches of the body path (the bond's ends and the joining nodes).
    pub region_nodes: usize,
    /// Nodes of the clusters found by plain searches.
    pub plain_cluster_nodes: usize,
}

impl RigidityState {
    /// `n_nodes` nodes, no bonds: every node is a rigid cluster of size 1.
    pub fn new(n_nodes: usize) -> RigidityState {
        RigidityState {
            game: PebbleGame::new(n_nodes),
            bonds: Vec::new(),
            node_bonds: vec![Vec::new(); n_nodes],
            membership: vec![Vec::new(); n_nodes],
            clusters: Vec::new(),
            redundant: 0,
            bondless_nodes: n_nodes,
            alive_clusters: 0,
            sum_sq: n_nodes as u128,
            largest: (n_nodes > 0) as u32,
            largest_wrap: 0,
            any_wrap_x: false,
            any_wrap_y: false,
            any_wrap_both: false,
            component: Vec::new(),
            node_offset: vec![[0, 0]; n_nodes],
            node_mark: vec![0; n_nodes],
            bond_mark: Vec::new(),
            mark: 0,
            body_min_size: BODY_MIN_SIZE,
            stats: PathStats::default(),
            largest_id: NO_CLUSTER,
        }
    }

    /// The same, treating clusters of at least `body_min_size` nodes as bodies
    /// (`u32::MAX`: never, the plain pebble-game search for every bond). The
    /// decomposition does not depend on it, only the cost; tests compare the paths.
    pub fn with_body_min_size(n_nodes: usize, body_min_size: u32) -> RigidityState {
        RigidityState {
            body_min_size: body_min_size.max(2),
            ..RigidityState::new(n_nodes)
        }
    }

    /// Number of nodes.
    pub fn n_nodes(&self) -> usize {
        self.membership.len()
    }

    /// Number of bonds added.
    pub fn n_bonds(&self) -> usize {
        self.bonds.len()
    }

    /// Independent bonds (rank of the rigidity matrix at generic positions).
    pub fn independent_bonds(&self) -> usize {
        self.game.independent_bonds()
    }

    /// Redundant (overconstraining) bonds.
    pub fn redundant_bonds(&self) -> usize {
        self.redundant
    }

    /// Floppy modes `2 N - independent`, including the 3 rigid-body motions of the
    /// generic planar framework (see [`PebbleGame::floppy_modes`]).
    pub fn floppy_modes(&self) -> usize {
        self.game.floppy_modes()
    }

    /// Number of rigid clusters, bondless nodes included (each is a cluster of one).
    pub fn n_rigid_clusters(&self) -> usize {
        self.alive_clusters + self.bondless_nodes
    }

    /// The rigid-cluster id of bond `b` (stable until the cluster is absorbed).
    pub fn cluster_of_bond(&self, b: usize) -> u32 {
        self.bonds[b].cluster
    }

    /// How the independent bonds were handled so far.
    pub fn path_stats(&self) -> PathStats {
        self.stats
    }

    /// Nodes visited by the pebble game's searches so far (see
    /// [`PebbleGame::search_steps`]); with [`PathStats::nodes_relabelled`] a
    /// machine-independent measure of the pass's cost.
    pub fn search_steps(&self) -> u64 {
        self.game.search_steps()
    }

    /// Some rigid cluster spans (wraps along x or y).
    pub fn spans(&self) -> bool {
        self.largest_wrap > 0
    }

    /// The SPEC §4 observables of the current rigid clusters.
    pub fn snapshot(&self) -> RigidSnapshot {
        let largest = self.largest as u128;
        RigidSnapshot {
            wrap_x: self.any_wrap_x,
            wrap_y: self.any_wrap_y,
            wrap_both: self.any_wrap_both,
            largest: self.largest,
            largest_wrap: self.largest_wrap,
            chi_sum: (self.sum_sq - largest * largest) as f64,
        }
    }

    /// All rigid clusters with bonds (bondless nodes omitted), sorted by their smallest bond.
    pub fn clusters(&self) -> Vec<RigidCluster> {
        let mut by_id: Vec<Option<RigidCluster>> = vec![None; self.clusters.len()];
        for (b, bond) in self.bonds.iter().enumerate() {
            let c = by_id[bond.cluster as usize].get_or_insert_with(|| RigidCluster {
                nodes: Vec::new(),
                bonds: Vec::new(),
                windings: self.clusters[bond.cluster as usize].windings,
            });
            c.bonds.push(b);
        }
        for (n, members) in self.membership.iter().enumerate() {
            for m in members {
                by_id[m.cluster as usize]
                    .as_mut()
                    .expect("member of a cluster with bonds")
                    .nodes
                    .push(n as u32);
            }
        }
        let mut out: Vec<RigidCluster> = by_id.into_iter().flatten().collect();
        out.sort_by_key(|c| c.bonds[0]);
        out
    }

    /// Add the bond `r_j - r_i + image . (a, b)` between nodes `i != j`.
    pub fn add_bond(&mut self, i: u32, j: u32, image: Image) -> BondKind {
        assert!(
            i != j,
            "bond from node {i} to itself: the cell is smaller than a contact"
        );
        let b = self.bonds.len() as u32;
        for n in [i, j] {
            if self.node_bonds[n as usize].is_empty() {
                self.bondless_nodes -= 1;
                self.sum_sq -= 1;
            }
            self.node_bonds[n as usize].push(b);
        }
        self.bonds.push(StoredBond {
            i,
            j,
            image,
            cluster: NO_CLUSTER,
        });
        self.bond_mark.push(0);
        // Two nodes of one rigid cluster are mutually rigid: the bond is redundant and
        // needs no pebble search (which would fail only after exploring the cluster).
        if let Some(shared) = self.shared_cluster(i, j) {
            self.redundant += 1;
            self.join_existing(b, shared);
            BondKind::Redundant
        } else if self.body_min_size == u32::MAX {
            // Plain mode: the full four-pebble test, cross-checking the cluster logic.
            assert!(
                self.game.insert(i, j),
                "a redundant bond joins two nodes of one rigid cluster"
            );
            self.new_cluster_from(b);
            BondKind::Independent
        } else {
            // Independent, since no cluster holds both ends: cover it from the end
            // outside the larger cluster, where free pebbles are near.
            let prefer = self
                .largest_cluster_at(i, j)
                .map_or(i, |(_, _, other)| other);
            self.game.insert_independent(i, j, prefer);
            self.new_cluster_from(b);
            BondKind::Independent
        }
    }

    /// The rigid cluster holding both `i` and `j` (at most one exists), with their offsets.
    fn shared_cluster(&self, i: u32, j: u32) -> Option<(u32, Image, Image)> {
        self.membership[i as usize].iter().find_map(|mi| {
            self.membership[j as usize]
                .iter()
                .find(|mj| mj.cluster == mi.cluster)
                .map(|mj| (mi.cluster, mi.offset, mj.offset))
        })
    }

    fn next_mark(&mut self) -> u32 {
        self.mark = self.mark.wrapping_add(1);
        if self.mark == 0 {
            self.node_mark.iter_mut().for_each(|m| *m = 0);
            self.bond_mark.iter_mut().for_each(|m| *m = 0);
            self.mark = 1;
        }
        self.mark
    }

    /// A redundant bond: file it in the one cluster holding both ends.
    fn join_existing(&mut self, b: u32, (c, oi, oj): (u32, Image, Image)) {
        let StoredBond { image, .. } = self.bonds[b as usize];
        self.bonds[b as usize].cluster = c;
        let winding = [oi[0] + image[0] - oj[0], oi[1] + image[1] - oj[1]];
        self.clusters[c as usize].windings.add(winding);
        self.note_cluster(c);
    }

    /// An independent bond: build the cluster of the nodes rigid with it.
    ///
    /// Large clusters (at least `body_min_size` nodes) are treated as bodies. With three
    /// pebbles pinned on two nodes of such a cluster `g`, all of `g` is rigid with the
    /// pins, so whether the bond's ends outside `g` are rigid with `g` is a search that
    /// never enters `g` ([`RigidityState::absorbs_body`]). If they are, `g` is absorbed
    /// and only the nodes joining it are searched. If not, and an end `u` lies in `g`,
    /// the new cluster meets `g` only at `u`, so `u`'s bonds in it lie in `u`'s other old
    /// clusters: with none, the bond is a cluster of its own; else the new cluster holds
    /// one of them whole, and each is tried as a body (the rest of `g` known floppy).
    /// Only a bond touching no large cluster gets the plain pebble-game search.
    fn new_cluster_from(&mut self, b: u32) {
        let StoredBond { i, j, .. } = self.bonds[b as usize];
        // A rigid cluster of three or more nodes gives each of its nodes two bonds in it,
        // which for an end must lie in its old clusters: an end without any (a node that
        // had no bond) leaves the bond a cluster of its own.
        if self.membership[i as usize].is_empty() || self.membership[j as usize].is_empty() {
            self.stats.own_cluster += 1;
            self.build_new_cluster(b, vec![i, j]);
            return;
        }
        // Bodies to try: the largest cluster of all (a bond may rigidify things onto it
        // without touching it; trying it first keeps the relabelling small into large),
        // then the largest at the bond's ends.
        let mut candidates = [self.largest_id, NO_CLUSTER];
        if let Some((g, _, _)) = self.largest_cluster_at(i, j) {
            if g != candidates[0] {
                candidates[1] = g;
            }
        }
        for g in candidates {
            if g == NO_CLUSTER
                || !self.clusters[g as usize].alive
                || self.clusters[g as usize].size < self.body_min_size
            {
                continue;
            }
            if self.absorbs_body(g, b, None) {
                self.stats.absorbed += 1;
                return;
            }
            self.stats.not_absorbed += 1;
            let Some(end) = [i, j]
                .into_iter()
                .find(|&n| self.in_cluster(n, g).is_some())
            else {
                continue;
            };
            let others: Vec<u32> = self.membership[end as usize]
                .iter()
                .map(|m| m.cluster)
                .filter(|&c| c != g)
                .collect();
            for body in others {
                if self.absorbs_body(body, b, Some((g, end))) {
                    self.stats.absorbed += 1;
                    return;
                }
                self.stats.not_absorbed += 1;
            }
            self.stats.own_cluster += 1;
            self.build_new_cluster(b, vec![i, j]);
            return;
        }
        // The body tests may have moved the pebbles: put three back on the bond's ends.
        self.game.pin_three(i, j);
        let mut component = std::mem::take(&mut self.component);
        component.clear();
        self.stats.plain += 1;
        self.game.rigid_component(i, j, &mut component);
        self.stats.plain_cluster_nodes += component.len();
        self.build_new_cluster(b, component);
    }

    /// File the nodes `component` (rigid with the fresh bond `b`, its ends first) as one
    /// cluster: the largest old cluster inside keeps its id, the others join it.
    fn build_new_cluster(&mut self, b: u32, component: Vec<u32>) {
        let StoredBond { i, j, image, .. } = self.bonds[b as usize];
        // Small into large: the largest old cluster inside the new one keeps its id and
        // offsets; the other nodes join it.
        if let Some(keep) = self.largest_cluster_within(&component) {
            let joining: Vec<u32> = component
                .iter()
                .copied()
                .filter(|&n| self.in_cluster(n, keep).is_none())
                .collect();
            self.clusters[keep as usize].pins = [i, j];
            self.component = component;
            self.absorb_into(keep, &joining, b);
            return;
        }
        // No old cluster inside: every other bond of a cluster of three or more nodes
        // would lie in one, so the cluster is the bond alone (no winding: a second bond
        // between the same nodes would be redundant).
        debug_assert_eq!(
            component.len(),
            2,
            "a cluster without old clusters inside is one bond"
        );
        let c = self.clusters.len() as u32;
        self.clusters.push(ClusterRecord {
            size: 2,
            alive: true,
            windings: Windings::none(),
            pins: [i, j],
        });
        self.alive_clusters += 1;
        self.bonds[b as usize].cluster = c;
        self.membership[i as usize].push(Membership {
            cluster: c,
            offset: [0, 0],
        });
        self.membership[j as usize].push(Membership {
            cluster: c,
            offset: image,
        });
        self.stats.nodes_relabelled += 2;
        self.sum_sq += 4;
        self.component = component;
        self.note_cluster(c);
    }

    /// The other end of bond `bb` seen from its end `x`, and the bond's image from `x`.
    fn across(&self, bb: u32, x: u32) -> (u32, Image) {
        let bond = self.bonds[bb as usize];
        if bond.i == x {
            (bond.j, bond.image)
        } else {
            (bond.i, [-bond.image[0], -bond.image[1]])
        }
    }

    /// Mark cluster `old` absorbed (if it is a cluster and still alive).
    fn retire(&mut self, old: u32) {
        if old != NO_CLUSTER && self.clusters[old as usize].alive {
            let record = &mut self.clusters[old as usize];
            record.alive = false;
            self.sum_sq -= (record.size as u128) * (record.size as u128);
            self.alive_clusters -= 1;
        }
    }

    /// The largest alive cluster containing `i` or `j`, with its node among the two first.
    fn largest_cluster_at(&self, i: u32, j: u32) -> Option<(u32, u32, u32)> {
        let mut best: Option<(u32, u32, u32)> = None;
        for (n, other) in [(i, j), (j, i)] {
            for m in &self.membership[n as usize] {
                let size = self.clusters[m.cluster as usize].size;
                if best.is_none_or(|(c, _, _)| self.clusters[c as usize].size < size) {
                    best = Some((m.cluster, n, other));
                }
            }
        }
        best
    }

    fn in_cluster(&self, n: u32, c: u32) -> Option<Image> {
        self.membership[n as usize]
            .iter()
            .find(|m| m.cluster == c)
            .map(|m| m.offset)
    }

    /// The largest old cluster with at least two nodes among `component` (it lies
    /// inside it), if any.
    fn largest_cluster_within(&self, component: &[u32]) -> Option<u32> {
        let mut ids: Vec<u32> = component
            .iter()
            .flat_map(|&n| self.membership[n as usize].iter().map(|m| m.cluster))
            .collect();
        ids.sort_unstable();
        ids.windows(2)
            .filter(|w| w[0] == w[1])
            .map(|w| w[0])
            .max_by_key(|&c| self.clusters[c as usize].size)
    }

    /// The body path of [`RigidityState::new_cluster_from`] for the fresh independent
    /// bond `b` (at least one end outside the cluster `g`): if the bond makes its ends
    /// rigid with `g`, join every node that became rigid with `g` and return true;
    /// otherwise change nothing but the pebbles' places and return false. `floppy`
    /// `(f, shared)`: the nodes of cluster `f` other than `shared` are known not to be
    /// in the bond's cluster.
    fn absorbs_body(&mut self, g: u32, b: u32, floppy: Option<(u32, u32)>) -> bool {
        let StoredBond { i, j, .. } = self.bonds[b as usize];
        let [p, q] = self.clusters[g as usize].pins;
        self.game.pin_three(p, q);
        self.game.begin_classification();
        let membership = &self.membership;
        let in_g = |n: u32| membership[n as usize].iter().any(|m| m.cluster == g);
        let prior = |n: u32| {
            if in_g(n) {
                Prior::Rigid
            } else if floppy.is_some_and(|(f, shared)| {
                n != shared && membership[n as usize].iter().any(|m| m.cluster == f)
            }) {
                Prior::Floppy
            } else {
                Prior::Unknown
            }
        };
        let mut scratch = std::mem::take(&mut self.component);
        scratch.clear();
        for end in [i, j] {
            if !in_g(end) && !self.game.is_rigid_with_pins(end, &prior, &mut scratch) {
                self.component = scratch;
                return false;
            }
        }
        // g lies in the bond's cluster. Every other node joining it has a directed path
        // through joining nodes to an outside end (a set of them without one would hold
        // two bonds per node into itself and g, more than Laman allows before the
        // bond), so growing backwards from the ends with the same pins finds them all.
        self.game.grow_rigid_set(&prior, &mut scratch, 0);
        let joining: Vec<u32> = scratch.iter().copied().filter(|&n| !in_g(n)).collect();
        self.stats.region_nodes += scratch.len();
        self.component = scratch;
        self.absorb_into(g, &joining, b);
        true
    }

    /// Join the nodes `joining` (rigid with cluster `g` once bond `b` is in) to `g`,
    /// retiring the clusters whose bonds now lie inside it.
    fn absorb_into(&mut self, g: u32, joining: &[u32], b: u32) {
        let in_joining = self.next_mark();
        let placed = self.next_mark();
        let tree = self.next_mark();
        let done = self.next_mark();
        for &n in joining {
            self.node_mark[n as usize] = in_joining;
        }
        // Offsets in g's frame: g's nodes keep theirs; joining nodes are placed along a
        // spanning forest grown from bonds into g.
        let mut queue: Vec<u32> = Vec::with_capacity(joining.len());
        for &s in joining {
            if self.node_mark[s as usize] != in_joining {
                continue;
            }
            let anchor = self.node_bonds[s as usize].iter().find_map(|&bb| {
                let (y, image_sy) = self.across(bb, s);
                self.in_cluster(y, g)
                    .map(|oy| (bb, [oy[0] - image_sy[0], oy[1] - image_sy[1]]))
            });
            let Some((bb, offset)) = anchor else { continue };
            self.bond_mark[bb as usize] = tree;
            self.node_offset[s as usize] = offset;
            self.node_mark[s as usize] = placed;
            queue.push(s);
            let mut head = queue.len() - 1;
            while head < queue.len() {
                let x = queue[head];
                head += 1;
                for k in 0..self.node_bonds[x as usize].len() {
                    let bb = self.node_bonds[x as usize][k];
                    let (y, image) = self.across(bb, x);
                    if self.node_mark[y as usize] == in_joining {
                        let ox = self.node_offset[x as usize];
                        self.node_offset[y as usize] = [ox[0] + image[0], ox[1] + image[1]];
                        self.node_mark[y as usize] = placed;
                        self.bond_mark[bb as usize] = tree;
                        queue.push(y);
                    }
                }
            }
        }
        debug_assert_eq!(
            queue.len(),
            joining.len(),
            "every joining node is connected to the body"
        );
        // Every bond with a joining end and the other end in the new cluster: windings
        // off the tree, old clusters retired, relabelled to g.
        let mut windings = self.clusters[g as usize].windings;
        let mut touched_pivots: Vec<u32> = Vec::new();
        for &x in joining {
            for k in 0..self.node_bonds[x as usize].len() {
                let bb = self.node_bonds[x as usize][k];
                if self.bond_mark[bb as usize] == done {
                    continue;
                }
                let (y, image) = self.across(bb, x);
                let oy = if self.node_mark[y as usize] == placed {
                    self.node_offset[y as usize]
                } else if let Some(o) = self.in_cluster(y, g) {
                    touched_pivots.push(y);
                    o
                } else {
                    continue; // outside the new cluster
                };
                if self.bond_mark[bb as usize] != tree {
                    let ox = self.node_offset[x as usize];
                    windings.add([ox[0] + image[0] - oy[0], ox[1] + image[1] - oy[1]]);
                }
                self.bond_mark[bb as usize] = done;
                let old = self.bonds[bb as usize].cluster;
                debug_assert_ne!(old, g, "a bond of g with an end outside g");
                self.retire(old);
                self.bonds[bb as usize].cluster = g;
            }
        }
        debug_assert_eq!(self.bonds[b as usize].cluster, g);
        for &n in joining {
            let offset = self.node_offset[n as usize];
            let clusters = &self.clusters;
            let members = &mut self.membership[n as usize];
            members.retain(|m| clusters[m.cluster as usize].alive);
            members.push(Membership { cluster: g, offset });
        }
        for &n in &touched_pivots {
            let clusters = &self.clusters;
            self.membership[n as usize].retain(|m| clusters[m.cluster as usize].alive);
        }
        self.stats.nodes_relabelled += joining.len();
        let record = &mut self.clusters[g as usize];
        let old_size = record.size as u128;
        record.size += joining.len() as u32;
        record.windings = windings;
        let new_size = record.size as u128;
        self.sum_sq = self.sum_sq - old_size * old_size + new_size * new_size;
        self.note_cluster(g);
    }

    /// Update the running maxima and wrap flags after cluster `c` grew or gained a winding.
    fn note_cluster(&mut self, c: u32) {
        let record = self.clusters[c as usize];
        if record.size >= self.largest {
            self.largest = record.size;
            self.largest_id = c;
        }
        let w = record.windings;
        if w.spans() {
            self.largest_wrap = self.largest_wrap.max(record.size);
        }
        self.any_wrap_x |= w.wraps_x();
        self.any_wrap_y |= w.wraps_y();
        self.any_wrap_both |= w.wraps_both();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn build(n: usize, bonds: &[(u32, u32)]) -> RigidityState {
        let mut s = RigidityState::new(n);
        for &(i, j) in bonds {
            s.add_bond(i, j, [0, 0]);
        }
        s
    }

    fn node_sets(s: &RigidityState) -> Vec<Vec<u32>> {
        let mut sets: Vec<Vec<u32>> = s.clusters().into_iter().map(|c| c.nodes).collect();
        sets.sort();
        sets
    }

    #[test]
    fn triangle_is_one_rigid_cluster() {
        let s = build(3, &[(0, 1), (1, 2), (2, 0)]);
        assert_eq!(node_sets(&s), [vec![0, 1, 2]]);
        assert_eq!(
            (s.independent_bonds(), s.redundant_bonds(), s.floppy_modes()),
            (3, 0, 3)
        );
        let snap = s.snapshot();
        assert_eq!((snap.largest, snap.chi_sum), (3, 0.0));
    }

    #[test]
    fn two_triangles_sharing_a_vertex_are_two_clusters() {
        let s = build(5, &[(0, 1), (1, 2), (2, 0), (2, 3), (3, 4), (4, 2)]);
        assert_eq!(node_sets(&s), [vec![0, 1, 2], vec![2, 3, 4]]);
        // 10 degrees of freedom - 6 bonds: the hinge at node 2 plus 3 rigid-body modes.
        assert_eq!(s.floppy_modes(), 4);
        // The pivot counts in both clusters: 3^2 + 3^2, minus one largest.
        assert_eq!(s.snapshot().chi_sum, 9.0);
    }

    #[test]
    fn square_is_floppy_and_a_diagonal_makes_it_rigid() {
        let mut s = build(4, &[(0, 1), (1, 2), (2, 3), (3, 0)]);
        assert_eq!(
            node_sets(&s),
            [vec![0, 1], vec![0, 3], vec![1, 2], vec![2, 3]]
        );
        assert_eq!(s.floppy_modes(), 4);
        assert_eq!(s.snapshot().largest, 2);
        assert_eq!(s.add_bond(0, 2, [0, 0]), BondKind::Independent);
        assert_eq!(node_sets(&s), [vec![0, 1, 2, 3]]);
        assert_eq!(s.cluster_of_bond(0), s.cluster_of_bond(4));
        assert_eq!(s.floppy_modes(), 3);
        // The other diagonal overconstrains it: K4 has one redundant bond.
        assert_eq!(s.add_bond(1, 3, [0, 0]), BondKind::Redundant);
        assert_eq!((s.independent_bonds(), s.redundant_bonds()), (5, 1));
        assert_eq!(node_sets(&s), [vec![0, 1, 2, 3]]);
    }

    #[test]
    fn bondless_nodes_are_clusters_of_one() {
        let s = build(5, &[(0, 1)]);
        assert_eq!(s.n_rigid_clusters(), 4);
        let snap = s.snapshot();
        assert_eq!((snap.largest, snap.largest_wrap), (2, 0));
        assert_eq!(snap.chi_sum, 3.0);
    }

    /// A rigid cluster can rigidify several old ones at once, far from the new bond:
    /// two triangles joined by two bars are floppy (3 + 3 + 2 bars... one mode); a third
    /// bar makes all six nodes one cluster.
    #[test]
    fn bar_between_bodies_rigidifies_them_together() {
        let mut s = build(
            6,
            &[
                (0, 1),
                (1, 2),
                (2, 0),
                (3, 4),
                (4, 5),
                (5, 3),
                (0, 3),
                (1, 4),
            ],
        );
        assert_eq!(s.clusters().len(), 4);
        assert_eq!(s.add_bond(2, 5, [0, 0]), BondKind::Independent);
        assert_eq!(node_sets(&s), [vec![0, 1, 2, 3, 4, 5]]);
        assert_eq!(s.floppy_modes(), 3);
    }

    /// A triangulated ring around the torus in x wraps x only; one more ring of
    /// triangles across the seam in y makes it wrap both ways.
    #[test]
    fn windings_of_a_rigid_ring() {
        // Strip of 2 x 3 nodes, periodic along a with length 3: nodes (u, v), u in 0..3.
        let id = |u: i64, v: i64| (u.rem_euclid(3) + 3 * v) as u32;
        let img = |u: i64| [u.div_euclid(3), 0];
        let mut s = RigidityState::new(6);
        for u in 0..3 {
            s.add_bond(id(u, 0), id(u + 1, 0), img(u + 1));
            s.add_bond(id(u, 1), id(u + 1, 1), img(u + 1));
            s.add_bond(id(u, 0), id(u, 1), [0, 0]);
            s.add_bond(id(u + 1, 0), id(u, 1), [-img(u + 1)[0], 0]);
        }
        let clusters = s.clusters();
        assert_eq!(clusters.len(), 1);
        let w = clusters[0].windings;
        assert!(w.wraps_x() && !w.wraps_y());
        let snap = s.snapshot();
        assert!(snap.wrap_x && !snap.wrap_y && !snap.wrap_both);
        assert_eq!(snap.largest_wrap, 6);
        // Close the strip along b: bond (u, 1) -> (u, 0) with image (0, 1).
        s.add_bond(id(0, 1), id(0, 0), [0, 1]);
        let snap = s.snapshot();
        assert!(snap.wrap_x && snap.wrap_y && snap.wrap_both);
    }

    // ----- property tests against the rigidity matrix at generic positions -----

    /// Rank of the rigidity matrix of `bonds` at `positions` (Gaussian elimination with
    /// partial pivoting; generic random positions keep it well conditioned).
    fn rigidity_rank(positions: &[[f64; 2]], bonds: &[(u32, u32)]) -> usize {
        let cols = 2 * positions.len();
        let mut rows: Vec<Vec<f64>> = bonds
            .iter()
            .map(|&(i, j)| {
                let (ri, rj) = (positions[i as usize], positions[j as usize]);
                let mut row = vec![0.0; cols];
                row[2 * i as usize] = ri[0] - rj[0];
                row[2 * i as usize + 1] = ri[1] - rj[1];
                row[2 * j as usize] = rj[0] - ri[0];
                row[2 * j as usize + 1] = rj[1] - ri[1];
                row
            })
            .collect();
        let mut rank = 0;
        for col in 0..cols {
            let pivot = (rank..rows.len())
                .max_by(|&a, &b| rows[a][col].abs().total_cmp(&rows[b][col].abs()));
            let Some(p) = pivot else { break };
            if rows[p][col].abs() < 1e-9 {
                continue;
            }
            rows.swap(rank, p);
            let pivot_row = rows[rank].clone();
            for (r, row) in rows.iter_mut().enumerate() {
                if r != rank {
                    let f = row[col] / pivot_row[col];
                    if f != 0.0 {
                        for (x, y) in row[col..].iter_mut().zip(&pivot_row[col..]) {
                            *x -= f * y;
                        }
                    }
                }
            }
            rank += 1;
        }
        rank
    }

    /// Are the nodes `set` mutually rigid in the framework (adding every bar among them
    /// leaves the rank unchanged)?
    fn mutually_rigid(positions: &[[f64; 2]], bonds: &[(u32, u32)], set: &[u32]) -> bool {
        let mut more = bonds.to_vec();
        for (a, &x) in set.iter().enumerate() {
            for &y in &set[a + 1..] {
                more.push((x, y));
            }
        }
        rigidity_rank(positions, &more) == rigidity_rank(positions, bonds)
    }

    fn check_against_rigidity_matrix(
        n: usize,
        bonds: &[(u32, u32)],
        positions: &[[f64; 2]],
        body_min_size: u32,
    ) {
        let mut s = RigidityState::with_body_min_size(n, body_min_size);
        for (k, &(i, j)) in bonds.iter().enumerate() {
            let kind = s.add_bond(i, j, [0, 0]);
            let prefix = &bonds[..=k];
            let rank = rigidity_rank(positions, prefix);
            assert_eq!(s.independent_bonds(), rank, "bonds {prefix:?}");
            assert_eq!(
                kind == BondKind::Independent,
                rank > rigidity_rank(positions, &bonds[..k])
            );
            assert_eq!(s.floppy_modes(), 2 * n - rank);
            let clusters = s.clusters();
            let mut owner = vec![usize::MAX; prefix.len()];
            let mut sizes = Vec::new();
            for (c, cluster) in clusters.iter().enumerate() {
                for &b in &cluster.bonds {
                    assert_eq!(owner[b], usize::MAX, "bond {b} in two clusters");
                    owner[b] = c;
                }
                let mut ends: Vec<u32> = cluster
                    .bonds
                    .iter()
                    .flat_map(|&b| [prefix[b].0, prefix[b].1])
                    .collect();
                ends.sort();
                ends.dedup();
                assert_eq!(ends, cluster.nodes, "nodes are the ends of the bonds");
                assert!(
                    mutually_rigid(positions, prefix, &cluster.nodes),
                    "cluster {cluster:?} of {prefix:?} is not rigid"
                );
                // Maximal: no other node is rigid with the cluster.
                let (a, b) = prefix[cluster.bonds[0]];
                for w in 0..n as u32 {
                    if !cluster.nodes.contains(&w) {
                        assert!(
                            !mutually_rigid(positions, prefix, &[a, b, w]),
                            "node {w} is rigid with {cluster:?} in {prefix:?}"
                        );
                    }
                }
                sizes.push(cluster.nodes.len() as f64);
            }
            assert!(
                owner.iter().all(|&o| o != usize::MAX),
                "every bond in a cluster"
            );
            // Observables from the listed clusters.
            let bondless = (0..n as u32)
                .filter(|&w| !prefix.iter().any(|&(i, j)| i == w || j == w))
                .count();
            sizes.extend(std::iter::repeat_n(1.0, bondless));
            let largest = sizes.iter().cloned().fold(0.0, f64::max);
            let sum_sq: f64 = sizes.iter().map(|x| x * x).sum();
            let snap = s.snapshot();
            assert_eq!(snap.largest as f64, largest);
            assert_eq!(snap.chi_sum, sum_sq - largest * largest);
            assert_eq!(s.n_rigid_clusters(), sizes.len());
        }
    }

    fn graph_and_positions() -> impl Strategy<Value = (usize, Vec<(u32, u32)>, Vec<[f64; 2]>)> {
        (3usize..=10).prop_flat_map(|n| {
            let bond = (0..n as u32, 0..n as u32).prop_filter("distinct ends", |(i, j)| i != j);
            (
                Just(n),
                prop::collection::vec(bond, 1..=2 * n + 3),
                prop::collection::vec([0.0f64..1.0, 0.0f64..1.0], n),
            )
        })
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(300))]
        #[test]
        fn independent_bonds_equal_rigidity_rank((n, bonds, positions) in graph_and_positions(), body_min_size in prop::sample::select(vec![2u32, 3, 4, u32::MAX])) {
            check_against_rigidity_matrix(n, &bonds, &positions, body_min_size);
        }
    }

    /// Windings recomputed from scratch for one cluster: breadth first over its bonds.
    fn fresh_windings(bonds: &[(u32, u32, Image)], cluster: &RigidCluster) -> Windings {
        let mut offset: std::collections::HashMap<u32, Image> = std::collections::HashMap::new();
        let mut w = Windings::none();
        offset.insert(cluster.nodes[0], [0, 0]);
        let mut pending: Vec<usize> = cluster.bonds.clone();
        while !pending.is_empty() {
            let before = pending.len();
            pending.retain(|&b| {
                let (i, j, m) = bonds[b];
                match (offset.get(&i).copied(), offset.get(&j).copied()) {
                    (Some(oi), Some(oj)) => {
                        w.add([oi[0] + m[0] - oj[0], oi[1] + m[1] - oj[1]]);
                        false
                    }
                    (Some(oi), None) => {
                        offset.insert(j, [oi[0] + m[0], oi[1] + m[1]]);
                        false
                    }
                    (None, Some(oj)) => {
                        offset.insert(i, [oj[0] - m[0], oj[1] - m[1]]);
                        false
                    }
                    (None, None) => true,
                }
            });
            assert!(pending.len() < before, "cluster bonds are connected");
        }
        w
    }

    fn torus_graph() -> impl Strategy<Value = (usize, Vec<(u32, u32, Image)>)> {
        (3usize..=7).prop_flat_map(|n| {
            let bond = (0..n as u32, 0..n as u32, -1i64..=1, -1i64..=1)
                .prop_filter("distinct ends", |b| b.0 != b.1)
                .prop_map(|(i, j, p, q)| (i, j, [p, q]));
            (Just(n), prop::collection::vec(bond, 1..=3 * n))
        })
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(300))]
        /// Windings kept through merges and redundant bonds equal a fresh recount, and
        /// the wrap flags are invariant under box flips and under moving a node to
        /// another image (a gauge change of the bond images).
        #[test]
        fn windings_survive_merges_flips_and_gauge((n, bonds) in torus_graph(), flips in -2i64..=2, node in 0u32..3, shift in (-2i64..=2, -2i64..=2), body_min_size in prop::sample::select(vec![2u32, 3, u32::MAX])) {
            let run = |bonds: &[(u32, u32, Image)]| {
                let mut s = RigidityState::with_body_min_size(n, body_min_size);
                for &(i, j, m) in bonds {
                    s.add_bond(i, j, m);
                }
                s
            };
            let s = run(&bonds);
            let flags = |w: &Windings| (w.wraps_x(), w.wraps_y(), w.wraps_both());
            let clusters = s.clusters();
            for c in &clusters {
                prop_assert_eq!(flags(&c.windings), flags(&fresh_windings(&bonds, c)));
            }
            let flipped: Vec<_> = bonds.iter().map(|&(i, j, m)| (i, j, crate::cell::Cell::image_in_flipped(m, flips))).collect();
            let gauged: Vec<_> = bonds
                .iter()
                .map(|&(i, j, m)| {
                    let mut m = m;
                    if i == node { m = [m[0] + shift.0, m[1] + shift.1]; }
                    if j == node { m = [m[0] - shift.0, m[1] - shift.1]; }
                    (i, j, m)
                })
                .collect();
            for other in [run(&flipped), run(&gauged)] {
                let oc = other.clusters();
                prop_assert_eq!(oc.len(), clusters.len());
                for (a, b) in clusters.iter().zip(&oc) {
                    prop_assert_eq!(&a.nodes, &b.nodes);
                    prop_assert_eq!(flags(&a.windings), flags(&b.windings));
                }
                prop_assert_eq!(other.snapshot(), s.snapshot());
            }
        }
    }
}

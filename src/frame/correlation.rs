//! Pair connectedness g(r) at one threshold (SPEC §4): among particle pairs at
//! minimum-image distance r, the fraction that belong to the same cluster. At f_c
//! it decays as g(r) ~ r^{-(d - 2 + eta)}.
//!
//! Two estimators over the same radial bins:
//! - exact: every pair, O(N^2) per frame (the default up to 4096 particles);
//! - sampled: K reference particles drawn uniformly without replacement, each
//!   paired with every other particle, O(K N). Both numerator and denominator are
//!   unbiased for (K/N) times the exact counts, so their ratio converges to the
//!   exact g(r) with a bias O(1/K); its error bar comes from the spread over frames.

use crate::cell::neighbours::{DiskGrid, NeighbourGrid};
use crate::cell::Cell;
use crate::frame::network::ForceNetwork;
use crate::frame::percolation::ClusterLabels;
use rand::seq::index::sample;
use rand::Rng;
use serde::{Deserialize, Serialize};

/// Radial bins: log-spaced edges from `r_min` to `r_max` (d0 units).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RadialBins {
    /// Bin edges, ascending, `count + 1` of them.
    pub edges: Vec<f64>,
}

impl RadialBins {
    /// `count` log-spaced bins on `[r_min, r_max)`.
    pub fn log(r_min: f64, r_max: f64, count: usize) -> RadialBins {
        let (a, b) = (r_min.ln(), r_max.ln());
        RadialBins {
            edges: (0..=count)
                .map(|k| (a + (b - a) * k as f64 / count as f64).exp())
                .collect(),
        }
    }

    /// Bins for a cell: from one small-particle diameter to half the shortest lattice
    /// translation (beyond it the minimum image is ambiguous).
    pub fn for_cell(cell: &Cell, count: usize) -> RadialBins {
        RadialBins::log(1.0, 0.5 * cell.shortest_translation_sq().sqrt(), count)
    }

    /// Bins for the eta fit: from one small-particle diameter to L/8, L = sqrt(cell
    /// area) (the box side of a square cell; the area does not change under shear, so
    /// every frame and every run of a group gets the same bins). The fit window is
    /// [2, L/8] (docs/scaling.md); pairs farther apart are never counted.
    pub fn up_to_eta_window(cell: &Cell, count: usize) -> RadialBins {
        RadialBins::log(1.0, cell.area().sqrt() / 8.0, count)
    }

    /// Number of bins.
    pub fn len(&self) -> usize {
        self.edges.len() - 1
    }

    /// True when there is no bin.
    pub fn is_empty(&self) -> bool {
        self.edges.len() < 2
    }

    /// Geometric bin centres.
    pub fn centres(&self) -> Vec<f64> {
        self.edges
            .windows(2)
            .map(|w| (w[0] * w[1]).sqrt())
            .collect()
    }

    fn bin(&self, r: f64) -> Option<usize> {
        // Written so that a NaN distance falls in no bin.
        if !(r >= self.edges[0] && r < self.edges[self.edges.len() - 1]) {
            return None;
        }
        Some(self.edges.partition_point(|&e| e <= r) - 1)
    }
}

/// [`RadialBins::bin`] through a table over uniform cells of r at least as fine as
/// the narrowest bin, so that a distance needs a table read and one or two edge
/// comparisons instead of a binary search; the same bin, bit for bit (the edges decide).
struct BinLookup<'a> {
    edges: &'a [f64],
    lo: f64,
    /// Table cells per unit of r.
    scale: f64,
    /// The bin of each table cell's lower end.
    first_bin: Vec<u32>,
}

impl<'a> BinLookup<'a> {
    fn new(bins: &'a RadialBins) -> BinLookup<'a> {
        let edges = &bins.edges[..];
        let (lo, hi) = (edges[0], edges[edges.len() - 1]);
        let narrowest = edges
            .windows(2)
            .map(|w| w[1] - w[0])
            .fold(f64::INFINITY, f64::min);
        let cells = ((2.0 * (hi - lo) / narrowest).ceil() as usize).clamp(1, 1 << 16);
        let scale = cells as f64 / (hi - lo);
        let first_bin = (0..cells)
            .map(|c| {
                let r = lo + c as f64 / scale;
                (edges.partition_point(|&e| e <= r).max(1) - 1).min(edges.len() - 2) as u32
            })
            .collect();
        BinLookup {
            edges,
            lo,
            scale,
            first_bin,
        }
    }

    fn bin(&self, r: f64) -> Option<usize> {
        let e = self.edges;
        if !(r >= e[0] && r < e[e.len() - 1]) {
            return None;
        }
        let c = (((r - self.lo) * self.scale) as usize).min(self.first_bin.len() - 1);
        let mut b = self.first_bin[c] as usize;
        while b > 0 && e[b] > r {
            b -= 1;
        }
        // r < the last edge, so this stops at the last bin at the latest
        while e[b + 1] <= r {
            b += 1;
        }
        Some(b)
    }
}

/// [`BinLookup::bin`] of `r_sq.sqrt()`, bit for bit, from the squared distance: a table
/// over uniform cells of r^2 answers for the cells that lie inside one bin with a margin
/// (1e-9 relative in r, far above the rounding of the cell index and the square root)
/// without the square root and the edge comparisons; the few cells that hold an edge,
/// and distances outside the table, go to [`BinLookup::bin`].
struct SquaredBinLookup<'a> {
    exact: BinLookup<'a>,
    lo_sq: f64,
    /// Table cells per unit of r^2.
    scale: f64,
    /// The bin of every r^2 in each table cell, or `SPLIT` when a cell holds an edge.
    table: Vec<u32>,
}

/// A [`SquaredBinLookup`] table cell that holds a bin edge (or lies outside the bins).
const SPLIT: u32 = u32::MAX;

impl<'a> SquaredBinLookup<'a> {
    /// Table cells: the bins' edges split at most `bins + 1` of them.
    const CELLS: usize = 2048;

    /// The table of `bins` over squared distances in `[lo_sq, hi_sq]`.
    fn new(bins: &'a RadialBins, lo_sq: f64, hi_sq: f64) -> SquaredBinLookup<'a> {
        let cells = Self::CELLS;
        let scale = cells as f64 / (hi_sq - lo_sq);
        let table = if scale.is_finite() && scale > 0.0 {
            (0..cells)
                .map(|c| {
                    let s0 = lo_sq + c as f64 / scale;
                    let s1 = lo_sq + (c + 1) as f64 / scale;
                    let below = bins.bin(s0.max(0.0).sqrt() * (1.0 - 1e-9));
                    let above = bins.bin(s1.sqrt() * (1.0 + 1e-9));
                    match (below, above) {
                        (Some(a), Some(b)) if a == b => a as u32,
                        _ => SPLIT,
                    }
                })
                .collect()
        } else {
            Vec::new()
        };
        SquaredBinLookup {
            exact: BinLookup::new(bins),
            lo_sq,
            scale,
            table,
        }
    }

    /// The bin of distance `r_sq.sqrt()` ([`RadialBins::bin`]).
    fn bin(&self, r_sq: f64) -> Option<usize> {
        let c = (r_sq - self.lo_sq) * self.scale;
        // false for NaN and outside the table
        if c >= 0.0 && c < self.table.len() as f64 {
            // an i32 cast is cheaper than a usize one, and c < CELLS
            let b = self.table[c as i32 as usize];
            if b != SPLIT {
                return Some(b as usize);
            }
        }
        self.exact.bin(r_sq.sqrt())
    }
}

/// Pair counts of one frame (or sums over frames).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PairCounts {
    /// Pairs per bin.
    pub pairs: Vec<f64>,
    /// Pairs in the same cluster per bin.
    pub connected: Vec<f64>,
}

impl PairCounts {
    /// Zero counts for `n` bins.
    pub fn zeros(n: usize) -> PairCounts {
        PairCounts {
            pairs: vec![0.0; n],
            connected: vec![0.0; n],
        }
    }

    /// Add another set of counts.
    pub fn add(&mut self, other: &PairCounts) {
        for (a, b) in self.pairs.iter_mut().zip(&other.pairs) {
            *a += b;
        }
        for (a, b) in self.connected.iter_mut().zip(&other.connected) {
            *a += b;
        }
    }

    /// g per bin (NaN where a bin holds no pair).
    pub fn g(&self) -> Vec<f64> {
        self.pairs
            .iter()
            .zip(&self.connected)
            .map(|(&p, &c)| if p > 0.0 { c / p } else { f64::NAN })
            .collect()
    }
}

fn count_from(
    i: usize,
    js: impl Iterator<Item = usize>,
    cell: &Cell,
    pos: &[[f64; 2]],
    labels: &ClusterLabels,
    bins: &RadialBins,
    out: &mut PairCounts,
) {
    for j in js {
        if j == i {
            continue;
        }
        if let Some(b) = bins.bin(cell.distance(pos[i], pos[j])) {
            out.pairs[b] += 1.0;
            if labels.root[i] == labels.root[j] {
                out.connected[b] += 1.0;
            }
        }
    }
}

/// Exact counts over all N(N-1)/2 pairs.
pub fn exact(
    cell: &Cell,
    positions: &[[f64; 2]],
    labels: &ClusterLabels,
    bins: &RadialBins,
) -> PairCounts {
    let mut out = PairCounts::zeros(bins.len());
    for i in 0..positions.len() {
        count_from(
            i,
            i + 1..positions.len(),
            cell,
            positions,
            labels,
            bins,
            &mut out,
        );
    }
    out
}

/// Sampled counts: `k` reference particles, each with all others.
pub fn sampled(
    cell: &Cell,
    positions: &[[f64; 2]],
    labels: &ClusterLabels,
    bins: &RadialBins,
    k: usize,
    rng: &mut impl Rng,
) -> PairCounts {
    let n = positions.len();
    let mut out = PairCounts::zeros(bins.len());
    for i in sample(rng, n, k.min(n)) {
        count_from(i, 0..n, cell, positions, labels, bins, &mut out);
    }
    out
}

/// g(r) with one unit (a block of frames) left out, once per unit: the jackknife
/// replicates of g(r) (empty with fewer than two units). A fit to g(r), such as eta's
/// slope, refitted on each replicate gets an error that knows the bins are correlated
/// (the same frames fill every bin), which the per-bin errors of [`mean_and_error`]
/// do not.
pub fn leave_one_out(units: &[PairCounts]) -> Vec<Vec<f64>> {
    if units.len() < 2 {
        return Vec::new();
    }
    let n_bins = units[0].pairs.len();
    let mut total = PairCounts::zeros(n_bins);
    for u in units {
        total.add(u);
    }
    units
        .iter()
        .map(|u| {
            (0..n_bins)
                .map(|b| {
                    let pairs = total.pairs[b] - u.pairs[b];
                    if pairs > 0.0 {
                        (total.connected[b] - u.connected[b]) / pairs
                    } else {
                        f64::NAN
                    }
                })
                .collect()
        })
        .collect()
}

/// Mean g(r) and its standard error from per-frame (or per-block) counts: the
/// ratio of sums, with the cluster-sampling error of a ratio estimator.
pub fn mean_and_error(units: &[PairCounts]) -> (Vec<f64>, Vec<f64>) {
    let n_bins = units.first().map(|u| u.pairs.len()).unwrap_or(0);
    let mut total = PairCounts::zeros(n_bins);
    for u in units {
        total.add(u);
    }
    let g = total.g();
    let n = units.len() as f64;
    let err = (0..n_bins)
        .map(|b| {
            if units.len() < 2 || total.pairs[b] == 0.0 {
                return f64::NAN;
            }
            let mean_pairs = total.pairs[b] / n;
            let s: f64 = units
                .iter()
                .map(|u| (u.connected[b] - g[b] * u.pairs[b]).powi(2))
                .sum();
            (s / (n * (n - 1.0))).sqrt() / mean_pairs
        })
        .collect();
    (g, err)
}

/// When two particles join one cluster as the threshold is lowered: a union-find over
/// the bonds taken strongest first (the order of [`ForceNetwork::bonds`]), by rank and
/// without path compression, so that every tree is at most log2(N) deep and each node
/// keeps the force of the bond that linked it under its parent. Along any path to a
/// root those link forces decrease, so two particles are in one cluster at threshold
/// f_t exactly when f_t <= the smaller link force just below their lowest common
/// ancestor: [`MergeForest::merge_force`].
pub struct MergeForest {
    parent: Vec<u32>,
    rank: Vec<u8>,
    link_force: Vec<f64>,
    /// Scratch: position of a node on the current reference's ancestor chain + 1.
    chain_mark: Vec<u32>,
    chain: Vec<u32>,
    /// What [`MergeForest::merge_rank`] reads of each node, in one place
    /// ([`MergeForest::rank_links`]; empty before).
    nodes: Vec<RankNode>,
    /// The number of thresholds of [`MergeForest::rank_links`].
    n_thresholds: u32,
    /// References set so far (+1), the stamp of the memo entries.
    reference_count: u32,
}

/// A node of the [`MergeForest`] as [`MergeForest::merge_rank`] walks it.
#[derive(Clone, Copy)]
struct RankNode {
    /// Scratch: `(stamp << 32) | answer`, the stamp being the reference count at which
    /// the answer was set. The answer is a threshold count, `NEVER`, or, with the
    /// `CHAIN` bit, for the nodes of the reference's ancestor chain, the link count of
    /// the chain node just below.
    memo: u64,
    parent: u32,
    /// The link force as a count of thresholds at or below it.
    link: u32,
}

/// Memo answer of a node that is in another cluster than the reference at every
/// threshold.
const NEVER: u32 = 0x7fff_ffff;
/// Memo flag of the reference's ancestor chain.
const CHAIN: u32 = 0x8000_0000;

impl MergeForest {
    /// Build from a network (bonds strongest first, forces > 0).
    pub fn new(net: &ForceNetwork) -> MergeForest {
        MergeForest::from_bonds(net, |_| true)
    }

    /// [`MergeForest::new`] for thresholds at and above `lowest` only: the bonds weaker
    /// than `lowest` are left out. A pair's `MergeForest::merge_rank` on thresholds at
    /// or above `lowest` is the same as with every bond, except that pairs joined only through
    /// those weaker bonds, in one cluster at none of the thresholds (a count of 0), are
    /// reported as never joined. The trees are smaller and shallower.
    pub fn above(net: &ForceNetwork, lowest: f64) -> MergeForest {
        MergeForest::from_bonds(net, |f| lowest <= f)
    }

    /// The forest of the bonds whose force passes `keep`, strongest first. The roots
    /// are found through a second, path-halved parent array that links the same roots
    /// as the forest (so it has the same roots) but stays flat.
    fn from_bonds(net: &ForceNetwork, keep: impl Fn(f64) -> bool) -> MergeForest {
        let n = net.n_nodes;
        let mut f = MergeForest {
            parent: (0..n as u32).collect(),
            rank: vec![0; n],
            link_force: vec![f64::NAN; n],
            chain_mark: vec![0; n],
            chain: Vec::new(),
            nodes: Vec::new(),
            n_thresholds: 0,
            reference_count: 0,
        };
        let mut flat: Vec<u32> = f.parent.clone();
        let find = |flat: &mut Vec<u32>, mut x: u32| -> u32 {
            while flat[x as usize] != x {
                let g = flat[flat[x as usize] as usize];
                flat[x as usize] = g;
                x = g;
            }
            x
        };
        for b in &net.bonds {
            if !keep(b.force) {
                continue;
            }
            let (ri, rj) = (find(&mut flat, b.i), find(&mut flat, b.j));
            if ri == rj {
                continue;
            }
            let (child, parent) = if f.rank[ri as usize] < f.rank[rj as usize] {
                (ri, rj)
            } else {
                (rj, ri)
            };
            f.parent[child as usize] = parent;
            flat[child as usize] = parent;
            f.link_force[child as usize] = b.force;
            if f.rank[child as usize] == f.rank[parent as usize] {
                f.rank[parent as usize] += 1;
            }
        }
        f
    }

    /// Make `i` the reference of the following [`MergeForest::merge_force`] and
    /// `MergeForest::merge_rank` calls.
    pub fn set_reference(&mut self, i: u32) {
        self.reference_count += 1;
        if self.reference_count == u32::MAX {
            // stamps wrap: forget every memo entry
            for node in &mut self.nodes {
                node.memo = 0;
            }
            self.reference_count = 1;
        }
        for &c in &self.chain {
            self.chain_mark[c as usize] = 0;
        }
        self.chain.clear();
        let stamp = (self.reference_count as u64) << 32;
        let ranked = !self.nodes.is_empty();
        let mut below = self.n_thresholds;
        let mut x = i;
        loop {
            self.chain.push(x);
            self.chain_mark[x as usize] = self.chain.len() as u32;
            if ranked {
                let node = &mut self.nodes[x as usize];
                node.memo = stamp | (CHAIN | below) as u64;
                below = node.link;
            }
            if self.parent[x as usize] == x {
                break;
            }
            x = self.parent[x as usize];
        }
    }

    /// The highest threshold at which `j` and the reference are in one cluster (None:
    /// never, they are in different clusters even at f_t -> 0+).
    pub fn merge_force(&self, j: u32) -> Option<f64> {
        self.merge_min(j, &self.link_force, f64::INFINITY)
    }

    /// The number of the thresholds of [`MergeForest::rank_links`] (ascending) at or
    /// below [`MergeForest::merge_force`]: `j` and the reference are in one cluster at
    /// exactly the first that many of them (None: at none). The same as
    /// `thresholds.partition_point(|&t| t <= merge_force)`, from link ranks computed
    /// once per frame, since that count is monotonic in the force and so commutes with
    /// the minimum. Call [`MergeForest::rank_links`] before the reference is set.
    ///
    /// Memoised per reference: every node on `j`'s path up to the reference's chain has
    /// the same lowest common ancestor with the reference, and the same node just below
    /// it, hence the same answer; nearby candidates share most of their paths, so each
    /// node is walked once per reference instead of once per candidate below it.
    fn merge_rank(&mut self, j: u32) -> Option<u32> {
        let stamp = self.reference_count;
        let tag = (stamp as u64) << 32;
        let mut x = j;
        // the link count of the last node walked (none yet: every threshold)
        let mut below_j = self.n_thresholds;
        let (answer, last) = loop {
            let node = self.nodes[x as usize];
            let entry = node.memo;
            if (entry >> 32) as u32 == stamp {
                let v = entry as u32;
                // a chain node: x is the common ancestor; the walked node just below
                // it and the reference's chain node just below it give the two links
                let r = if v & CHAIN != 0 {
                    (v & !CHAIN).min(below_j)
                } else {
                    v
                };
                break (r, x);
            }
            if node.parent == x {
                // a root off the reference's chain
                self.nodes[x as usize].memo = tag | NEVER as u64;
                break (NEVER, x);
            }
            below_j = node.link;
            x = node.parent;
        };
        // the walked nodes (not the one that answered) share the answer
        let mut w = j;
        while w != last {
            let node = &mut self.nodes[w as usize];
            node.memo = tag | answer as u64;
            w = node.parent;
        }
        (answer != NEVER).then_some(answer)
    }

    /// Rank every node's link force as a count of `thresholds` (ascending) at or below
    /// it, for [`MergeForest::merge_rank`].
    fn rank_links(&mut self, thresholds: &[f64]) {
        self.n_thresholds = (thresholds.len() as u32).min(NEVER - 1);
        self.nodes = self
            .parent
            .iter()
            .zip(&self.link_force)
            .map(|(&parent, &f)| RankNode {
                memo: 0,
                parent,
                link: thresholds.partition_point(|&t| t <= f) as u32,
            })
            .collect();
    }

    /// The minimum of `values` over the links just below the common ancestor of `j` and
    /// the reference (`top` when a side has no such link).
    fn merge_min<T: Copy + PartialOrd>(&self, j: u32, values: &[T], top: T) -> Option<T> {
        let mut x = j;
        // The value of the last node on j's side below the common ancestor.
        let mut below_j = top;
        loop {
            let mark = self.chain_mark[x as usize];
            if mark > 0 {
                // Common ancestor at chain position mark - 1; the reference's side
                // contributes the value of the chain node just below it.
                let below_i = if mark >= 2 {
                    values[self.chain[mark as usize - 2] as usize]
                } else {
                    top
                };
                return Some(if below_j < below_i { below_j } else { below_i });
            }
            let p = self.parent[x as usize];
            if p == x {
                return None;
            }
            below_j = values[x as usize];
            x = p;
        }
    }
}

/// Pair counts of one frame (or a sum over frames) at every threshold of a grid at
/// once, for pairs up to the last radial bin: `connected[k * bins + b]` counts the
/// pairs of bin b that are in one cluster at threshold `thresholds[k]`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ThresholdPairCounts {
    /// Pairs per radial bin (the same at every threshold).
    pub pairs: Vec<f64>,
    /// Connected pairs, threshold-major: `[k][b]` flattened.
    pub connected: Vec<f64>,
}

impl ThresholdPairCounts {
    /// Reverse the order of the thresholds (threshold-major rows of the connected
    /// counts; the rank unit's sweep runs over 1 - q).
    pub fn reverse_thresholds(&mut self) {
        let bins = self.pairs.len();
        if bins == 0 {
            return;
        }
        let rows: Vec<&[f64]> = self.connected.chunks(bins).rev().collect();
        self.connected = rows.concat();
    }

    /// Zero counts for `n_thresholds` x `n_bins`.
    pub fn zeros(n_thresholds: usize, n_bins: usize) -> ThresholdPairCounts {
        ThresholdPairCounts {
            pairs: vec![0.0; n_bins],
            connected: vec![0.0; n_thresholds * n_bins],
        }
    }

    /// Add another set of counts (same shape).
    pub fn add(&mut self, other: &ThresholdPairCounts) {
        for (a, b) in self.pairs.iter_mut().zip(&other.pairs) {
            *a += b;
        }
        for (a, b) in self.connected.iter_mut().zip(&other.connected) {
            *a += b;
        }
    }

    /// The counts at threshold `f`, linear in f between the two grid thresholds around
    /// it (None outside the grid).
    pub fn at(&self, thresholds: &[f64], f: f64) -> Option<PairCounts> {
        let n_bins = self.pairs.len();
        let (k, w) = interpolation_weight(thresholds, f)?;
        let row = |k: usize| &self.connected[k * n_bins..(k + 1) * n_bins];
        let connected = if w == 0.0 {
            row(k).to_vec()
        } else {
            row(k)
                .iter()
                .zip(row(k + 1))
                .map(|(a, b)| (1.0 - w) * a + w * b)
                .collect()
        };
        Some(PairCounts {
            pairs: self.pairs.clone(),
            connected,
        })
    }
}

/// For `f` inside the ascending grid `t`: the index k with `t[k] <= f <= t[k + 1]` and the
/// weight w of t[k + 1] in the linear interpolation (w = 0 at a grid point).
pub fn interpolation_weight(t: &[f64], f: f64) -> Option<(usize, f64)> {
    if t.is_empty() || !f.is_finite() || f < t[0] || f > t[t.len() - 1] {
        return None;
    }
    let k = t.partition_point(|&x| x <= f).saturating_sub(1);
    if k + 1 >= t.len() || t[k] == f {
        return Some((k, 0.0));
    }
    Some((k, (f - t[k]) / (t[k + 1] - t[k])))
}

/// g(r) counts at every threshold of `thresholds` (ascending) in one pass: the pairs of
/// `references` particles (all of them when `references >= N`, drawn without
/// replacement otherwise) with every other particle closer than the last bin edge.
/// Candidates come from a grid over fractional coordinates (`DiskGrid`: per row of
/// narrow grid cells, the run of cells the disk of radius r_max can reach), distances
/// are minimum-image; whether a pair is connected at each threshold follows from its
/// `MergeForest::merge_rank`. Cost O(K N (r_max / L)^2 log N) per frame,
/// independent of the number of thresholds.
pub fn pair_counts_at_thresholds(
    cell: &Cell,
    positions: &[[f64; 2]],
    net: &ForceNetwork,
    bins: &RadialBins,
    thresholds: &[f64],
    references: usize,
    rng: &mut impl Rng,
) -> ThresholdPairCounts {
    pair_counts_with(
        cell,
        positions,
        net,
        bins,
        thresholds,
        references,
        rng,
        Search::Fastest,
    )
}

/// The reference particles of g(r): all `n` when `references >= n`, else `references`
/// of them drawn without replacement.
fn reference_particles(n: usize, references: usize, rng: &mut impl Rng) -> Vec<usize> {
    if references >= n {
        (0..n).collect()
    } else {
        sample(rng, n, references).into_vec()
    }
}

/// How [`pair_counts_with`] finds the candidates of a reference.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Search {
    /// [`DiskGrid`] where it gives exactly the same separations as [`NeighbourGrid`]
    /// (see [`pair_counts_with`]), [`NeighbourGrid`] elsewhere.
    Fastest,
    /// [`NeighbourGrid`] always (the search before [`DiskGrid`]; tests compare them).
    #[cfg(test)]
    Neighbours,
}

/// [`pair_counts_at_thresholds`] with the candidates from `search`: the same counts, bit
/// for bit, whichever the search. The disk grid is used only where the neighbour grid
/// takes each candidate's separation from its lattice translation (more than 4 of its
/// cells along a and b, and r_max under half the shortest lattice translation, so that
/// a separation shorter than r_max is the unique minimum image): both then compute
/// `r_j - r_i + p a + q b` for the same (p, q) with the same arithmetic.
#[allow(clippy::too_many_arguments)]
fn pair_counts_with(
    cell: &Cell,
    positions: &[[f64; 2]],
    net: &ForceNetwork,
    bins: &RadialBins,
    thresholds: &[f64],
    references: usize,
    rng: &mut impl Rng,
    search: Search,
) -> ThresholdPairCounts {
    let n = positions.len();
    let n_bins = bins.len();
    let n_thresholds = thresholds.len();
    let mut out = ThresholdPairCounts::zeros(n_thresholds, n_bins);
    if n < 2 || n_bins == 0 {
        return out;
    }
    let r_max = bins.edges[n_bins];
    let (r_min_sq, r_max_sq) = (bins.edges[0] * bins.edges[0], r_max * r_max);
    let (lo_sq, hi_sq) = (r_min_sq * (1.0 - 1e-12), r_max_sq * (1.0 + 1e-12));
    let shortest_sq = cell.shortest_translation_sq();
    // Pairs joined only below the lowest threshold count at no threshold, so the bonds
    // below it need not be in the forest.
    let mut forest = match thresholds.first() {
        Some(&lowest) => MergeForest::above(net, lowest),
        None => MergeForest::new(net),
    };
    forest.rank_links(thresholds);
    // Pairs that join at a threshold index: connected at t_k for every k < p where p =
    // number of grid thresholds <= the merge force.
    let mut joined = vec![0.0; (n_thresholds + 1) * n_bins];
    let refs = reference_particles(n, references, rng);
    // With one image per visited grid cell and the search radius under half the
    // shortest translation, each candidate's translation comes from the grid and its
    // separation needs no rounding; it is the same arithmetic (and bits) as the
    // minimum image's fast path, which finds the same translation.
    let short = 4.0 * r_max_sq * (1.0 + 1e-9) < shortest_sq;
    let single_images = short && NeighbourGrid::would_visit_single_images(cell, r_max);
    let disk = match search {
        Search::Fastest if single_images => DiskGrid::new(cell, positions, r_max),
        _ => None,
    };
    let lookup = SquaredBinLookup::new(bins, lo_sq, hi_sq);
    // A reference's candidates inside [r_min, r_max]: (particle, squared distance).
    let mut inside: Vec<(u32, f64)> = Vec::new();
    // Scratch: the squared separations of one run of the disk grid.
    let mut run_sq: Vec<f64> = Vec::new();
    let neighbours = disk
        .is_none()
        .then(|| NeighbourGrid::new(cell, positions, r_max));
    for i in refs {
        let pi = positions[i];
        inside.clear();
        if let Some(grid) = &disk {
            disk_candidates(grid, i, pi, cell, (lo_sq, hi_sq), &mut run_sq, &mut inside);
        } else if let Some(grid) = &neighbours {
            let images = if single_images && grid.visits_single_images() {
                Images::FromGrid
            } else {
                Images::Minimum { shortest_sq }
            };
            grid_candidates(grid, i, pi, cell, images, (lo_sq, hi_sq), &mut inside);
        }
        forest.set_reference(i as u32);
        for &(j, r_sq) in &inside {
            if j as usize == i {
                continue;
            }
            let Some(b) = lookup.bin(r_sq) else {
                continue;
            };
            out.pairs[b] += 1.0;
            if let Some(p) = forest.merge_rank(j) {
                joined[p as usize * n_bins + b] += 1.0;
            }
        }
    }
    connected_from_joined(&joined, n_bins, &mut out.connected);
    out
}

/// connected[k][b] = the pairs of bin b that join at a threshold index p > k: suffix
/// sums over p of `joined` ((thresholds + 1) x bins, row p = the pairs that join there).
fn connected_from_joined(joined: &[f64], n_bins: usize, connected: &mut [f64]) {
    let n_thresholds = connected.len() / n_bins.max(1);
    let mut running = vec![0.0; n_bins];
    for p in (1..=n_thresholds).rev() {
        for b in 0..n_bins {
            running[b] += joined[p * n_bins + b];
            connected[(p - 1) * n_bins + b] = running[b];
        }
    }
}

/// Reference `i`'s (at `pi`) candidates from the disk grid whose squared separation lies in
/// `window` (the bins' [r_min^2, r_max^2], widened by 1e-12), pushed to `inside` as
/// (particle, squared separation). Each separation is `r_j - r_i + p a + q b` for the
/// cell translation (p, q) the grid gives; `run_sq` is scratch.
fn disk_candidates(
    grid: &DiskGrid,
    i: usize,
    pi: [f64; 2],
    cell: &Cell,
    (lo_sq, hi_sq): (f64, f64),
    run_sq: &mut Vec<f64>,
    inside: &mut Vec<(u32, f64)>,
) {
    grid.for_each_run(i, |run, base| {
        // The squared separations of the run first, in a loop without branches
        // (which the compiler vectorises), then the ones inside the bins.
        let m = run.index.len();
        if run_sq.len() < m {
            run_sq.resize(m, 0.0);
        }
        let coordinates = run.x.iter().zip(run.y);
        let wraps = run.wrap_a.iter().zip(run.wrap_b);
        for (out, ((&x, &y), (&wa, &wb))) in run_sq[..m].iter_mut().zip(coordinates.zip(wraps)) {
            // wrapping: no overflow check in the loop (huge coordinates give far
            // separations either way)
            let (p, q) = (
                base[0].wrapping_sub(wa) as f64,
                base[1].wrapping_sub(wb) as f64,
            );
            let d = cell.translated([x - pi[0], y - pi[1]], p, q);
            *out = d[0] * d[0] + d[1] * d[1];
        }
        for (&r_sq, &j) in run_sq[..m].iter().zip(run.index) {
            // Most candidates lie outside the bins: skip them before the bin lookup
            // (which decides the rest exactly).
            if r_sq >= lo_sq && r_sq <= hi_sq {
                inside.push((j, r_sq));
            }
        }
    });
}

/// How [`grid_candidates`] takes a candidate's separation.
#[derive(Clone, Copy)]
enum Images {
    /// The grid visits one image per cell: the separation is the raw difference plus the
    /// grid's lattice translation.
    FromGrid,
    /// The minimum image, with the cell's squared shortest translation (computed once by
    /// the caller).
    Minimum { shortest_sq: f64 },
}

/// Reference `i`'s (at `pi`) candidates from the neighbour grid whose squared separation lies
/// in `window`, pushed to `inside`, each separation taken as `images` says.
fn grid_candidates(
    grid: &NeighbourGrid,
    i: usize,
    pi: [f64; 2],
    cell: &Cell,
    images: Images,
    (lo_sq, hi_sq): (f64, f64),
    inside: &mut Vec<(u32, f64)>,
) {
    grid.for_each_near(i, |pj, j, t| {
        let raw = [pj[0] - pi[0], pj[1] - pi[1]];
        let d = match images {
            Images::FromGrid => cell.translated(raw, t[0] as f64, t[1] as f64),
            Images::Minimum { shortest_sq } => cell.minimum_image_short(raw, shortest_sq).0,
        };
        let r_sq = d[0] * d[0] + d[1] * d[1];
        if r_sq >= lo_sq && r_sq <= hi_sq {
            inside.push((j, r_sq));
        }
    });
}

/// Options of the critical observables. M comes from the sweep's own per-frame
/// largest-cluster sizes; g(r) from pair counts that the sweep records at every grid
/// threshold ([`crate::frame::correlation::pair_counts_at_thresholds`]); both are read off at
/// f_c by linear interpolation between the two grid thresholds around it.
#[derive(Clone, Debug, PartialEq, Eq, Hash, Serialize, serde::Deserialize)]
pub struct CriticalOptions {
    /// Every particle is a g(r) reference up to this N; `references` sampled above.
    pub exact_max_n: usize,
    /// Reference particles per frame for the sampled g(r).
    pub references: usize,
    /// Radial bins of g(r), log-spaced on [1, L/8] (L = sqrt(cell area)), the eta fit
    /// window [2, L/8] inside them.
    pub bins: usize,
    /// Frames per block for the error bars of M and g(r).
    pub block_frames: usize,
    /// Seed of the reference sampling (per frame: seed ^ timestep).
    pub seed: u64,
}

impl Default for CriticalOptions {
    fn default() -> Self {
        CriticalOptions {
            exact_max_n: 512,
            references: 128,
            bins: 16,
            block_frames: 10,
            seed: 0x5eed,
        }
    }
}

/// The g(r) pair counts of one run at every threshold of the grid, in blocks of
/// consecutive frames (what the critical observables of a group need from a run).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RunPairCounts {
    /// The radial bins (from the run's first frame: [1, L/8]).
    pub bins: RadialBins,
    /// Frames per block (the last block may hold fewer).
    pub block_frames: usize,
    /// Reference particles per frame (= N when every particle is one).
    pub references: usize,
    /// Block sums in frame order.
    pub blocks: Vec<ThresholdPairCounts>,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn leave_one_out_is_g_of_the_other_units() {
        let units = [
            PairCounts {
                pairs: vec![4.0, 2.0],
                connected: vec![1.0, 2.0],
            },
            PairCounts {
                pairs: vec![6.0, 0.0],
                connected: vec![3.0, 0.0],
            },
            PairCounts {
                pairs: vec![2.0, 2.0],
                connected: vec![2.0, 1.0],
            },
        ];
        let rows = leave_one_out(&units);
        assert_eq!(rows.len(), 3);
        for (k, row) in rows.iter().enumerate() {
            let others: Vec<PairCounts> = (0..3)
                .filter(|&j| j != k)
                .map(|j| units[j].clone())
                .collect();
            let (g, _) = mean_and_error(&others);
            assert_eq!(row, &g, "left out {k}");
        }
        assert!(leave_one_out(&units[..1]).is_empty());
    }
    use crate::frame::percolation::clusters_at;
    use crate::read::lattice::{critical_threshold, Lattice, LatticeKind};
    use rand::SeedableRng;

    /// The sampled estimator agrees with the exact one within its error bars.
    #[test]
    fn sampled_agrees_with_exact() {
        let lat = Lattice::new(LatticeKind::Square, 32);
        let bins = RadialBins::for_cell(&lat.cell, 8);
        let mut rng = rand_pcg::Pcg64::seed_from_u64(5);
        let (mut ex, mut sa) = (Vec::new(), Vec::new());
        for _ in 0..60 {
            let net = lat.with_random_forces(&mut rng);
            let labels = clusters_at(&net, critical_threshold(LatticeKind::Square));
            ex.push(exact(&lat.cell, &lat.positions, &labels, &bins));
            sa.push(sampled(
                &lat.cell,
                &lat.positions,
                &labels,
                &bins,
                64,
                &mut rng,
            ));
        }
        let (g_exact, _) = mean_and_error(&ex);
        let (g_sampled, err) = mean_and_error(&sa);
        for b in 0..bins.len() {
            assert!(
                (g_exact[b] - g_sampled[b]).abs() < 4.0 * err[b],
                "bin {b}: exact {} sampled {} +- {}",
                g_exact[b],
                g_sampled[b],
                err[b]
            );
        }
        // Pair connectedness decays with distance at p_c.
        assert!(g_exact[0] > g_exact[bins.len() - 1]);
    }

    /// Hand check: two clusters {0,1} and {2}; pairs at distances 1, 2, 3.
    #[test]
    fn tiny_chain_by_hand() {
        use crate::frame::network::{Bond, ForceNetwork};
        let cell = Cell::orthogonal([0.0, 0.0], 100.0, 100.0);
        let pos = [[0.0, 0.0], [1.0, 0.0], [3.0, 0.0]];
        let net = ForceNetwork::from_bonds(
            3,
            vec![Bond {
                i: 0,
                j: 1,
                image: [0, 0],
                force: 1.0,
            }],
        );
        let labels = clusters_at(&net, 0.5);
        let bins = RadialBins {
            edges: vec![0.5, 1.5, 2.5, 3.5],
        };
        let c = exact(&cell, &pos, &labels, &bins);
        assert_eq!(c.pairs, vec![1.0, 1.0, 1.0]);
        assert_eq!(c.connected, vec![1.0, 0.0, 0.0]);
    }

    /// The merge force says exactly when two particles share a cluster: at random
    /// thresholds it agrees with a fresh clustering for every pair of a lattice.
    #[test]
    fn merge_force_agrees_with_clustering_at_every_threshold() {
        let lat = Lattice::new(LatticeKind::Square, 12);
        let mut rng = rand_pcg::Pcg64::seed_from_u64(11);
        for _ in 0..5 {
            let net = lat.with_random_forces(&mut rng);
            let mut forest = MergeForest::new(&net);
            let grid = [0.1, 0.3, 0.45, 0.5, 0.5001, 0.9];
            forest.rank_links(&grid);
            // without the bonds below the grid: the same counts, except 0 for None
            let mut above = MergeForest::above(&net, grid[0]);
            above.rank_links(&grid);
            for i in 0..net.n_nodes {
                forest.set_reference(i as u32);
                above.set_reference(i as u32);
                // candidates in two orders, so that memo entries from either side serve
                for j in (0..net.n_nodes).chain((0..net.n_nodes).rev()) {
                    let from_force = forest
                        .merge_force(j as u32)
                        .map(|f| grid.partition_point(|&t| t <= f) as u32);
                    assert_eq!(forest.merge_rank(j as u32), from_force);
                    let nonzero = from_force.filter(|&p| p > 0);
                    assert_eq!(above.merge_rank(j as u32).filter(|&p| p > 0), nonzero);
                    assert_ne!(above.merge_rank(j as u32), Some(0));
                }
            }
            for t in [0.05, 0.3, 0.45, 0.5, 0.55, 0.7, 0.95] {
                let labels = clusters_at(&net, t);
                for i in 0..net.n_nodes {
                    forest.set_reference(i as u32);
                    for j in 0..net.n_nodes {
                        let joined = forest.merge_force(j as u32).is_some_and(|f| t <= f);
                        let same = labels.root[i] == labels.root[j];
                        assert_eq!(joined, same, "i {i} j {j} t {t}");
                    }
                }
            }
        }
    }

    /// With every particle a reference, the counts at each grid threshold are twice the
    /// exact all-pairs counts (each pair is seen from both ends) within the bins.
    #[test]
    fn counts_at_thresholds_equal_exact_counts() {
        let lat = Lattice::new(LatticeKind::Square, 24);
        let bins = RadialBins::up_to_eta_window(&lat.cell, 4);
        let mut rng = rand_pcg::Pcg64::seed_from_u64(3);
        let thresholds = [0.2, 0.45, 0.5, 0.55, 0.8];
        for _ in 0..3 {
            let net = lat.with_random_forces(&mut rng);
            let all = pair_counts_at_thresholds(
                &lat.cell,
                &lat.positions,
                &net,
                &bins,
                &thresholds,
                usize::MAX,
                &mut rng,
            );
            for &t in &thresholds {
                let exact = exact(&lat.cell, &lat.positions, &clusters_at(&net, t), &bins);
                let doubled: Vec<f64> = exact.pairs.iter().map(|p| 2.0 * p).collect();
                assert_eq!(all.pairs, doubled);
                let at = all.at(&thresholds, t).expect("a grid point");
                let doubled: Vec<f64> = exact.connected.iter().map(|c| 2.0 * c).collect();
                assert_eq!(at.connected, doubled, "threshold {t}");
            }
        }
    }

    /// The band search finds pairs across the periodic y boundary of a sheared cell:
    /// two particles 1.5 apart through the boundary, in a tilted cell.
    #[test]
    fn pairs_across_the_sheared_boundary_are_found() {
        use crate::frame::network::{Bond, ForceNetwork};
        let cell = Cell::tilted([0.0, 0.0], 40.0, 40.0, 13.0);
        // j sits 1.5 below i through the y boundary: r_j = r_i + (0, 1.5) - b.
        let ri = [20.0, 39.5];
        let rj = [20.0 + 0.0 - 13.0 + 0.0, 39.5 + 1.5 - 40.0];
        let net = ForceNetwork::from_bonds(
            2,
            vec![Bond {
                i: 0,
                j: 1,
                image: [0, 1],
                force: 1.0,
            }],
        );
        let bins = RadialBins::up_to_eta_window(&cell, 3);
        let counts = pair_counts_at_thresholds(
            &cell,
            &[ri, rj],
            &net,
            &bins,
            &[0.5, 2.0],
            2,
            &mut rand_pcg::Pcg64::seed_from_u64(1),
        );
        assert_eq!(counts.pairs.iter().sum::<f64>(), 2.0);
        let at = counts.at(&[0.5, 2.0], 0.5).unwrap();
        assert_eq!(at.connected.iter().sum::<f64>(), 2.0);
        let at = counts.at(&[0.5, 2.0], 2.0).unwrap();
        assert_eq!(at.connected.iter().sum::<f64>(), 0.0);
    }

    /// The grid search finds exactly the pairs an all-pairs count finds, for random
    /// particles in tilted cells from a few to many grid cells per side (grids too small
    /// for 5 x 5 neighbours visit every cell once).
    #[test]
    fn grid_search_finds_every_pair_in_tilted_cells() {
        use crate::frame::network::ForceNetwork;
        let mut rng = rand_pcg::Pcg64::seed_from_u64(17);
        for (l, n, tilt) in [
            (6.0, 40, 0.3),
            (13.0, 150, -0.5),
            (30.0, 600, 0.45),
            (40.0, 900, 0.0),
            (47.0, 1200, -0.21),
        ] {
            let cell = Cell::tilted([-3.0, 2.0], l, 0.8 * l, tilt * l);
            let positions: Vec<[f64; 2]> = (0..n)
                .map(|_| {
                    // Some outside the cell: the grid wraps them.
                    cell.absolute([rng.random::<f64>() * 1.4 - 0.2, rng.random::<f64>()])
                })
                .collect();
            let net = ForceNetwork::from_bonds(n, Vec::new());
            let labels = clusters_at(&net, 0.5);
            for bins in [
                RadialBins::up_to_eta_window(&cell, 5),
                RadialBins::log(1.0, 0.45 * l, 4),
            ] {
                let exact = exact(&cell, &positions, &labels, &bins);
                let all = pair_counts_at_thresholds(
                    &cell,
                    &positions,
                    &net,
                    &bins,
                    &[0.5],
                    usize::MAX,
                    &mut rng,
                );
                let doubled: Vec<f64> = exact.pairs.iter().map(|p| 2.0 * p).collect();
                assert_eq!(all.pairs, doubled, "L {l} n {n} tilt {tilt}");
            }
        }
    }

    /// The disk grid's counts are the neighbour grid's, bit for bit, in tilted cells at
    /// every threshold, with all particles and with sampled references, on networks of
    /// random bonds (forces across and outside the threshold grid).
    #[test]
    fn disk_search_counts_what_the_neighbour_search_counts() {
        use crate::frame::network::{Bond, ForceNetwork};
        let mut rng = rand_pcg::Pcg64::seed_from_u64(2025);
        let thresholds = [0.2, 0.35, 0.5, 0.65, 0.8];
        for (l, n, tilt, aspect) in [
            (40.0, 900, 0.0, 1.0),
            (40.0, 900, 0.5, 1.0),
            (36.0, 700, -0.5, 0.8),
            (48.0, 1200, 0.31, 1.2),
            (64.0, 2000, -0.07, 1.0),
        ] {
            let cell = Cell::tilted([1.5, -2.0], l, aspect * l, tilt * l);
            let positions: Vec<[f64; 2]> = (0..n)
                .map(|_| {
                    cell.absolute([
                        rng.random::<f64>() * 1.2 - 0.1,
                        rng.random::<f64>() * 1.2 - 0.1,
                    ])
                })
                .collect();
            let bonds: Vec<Bond> = (0..3 * n)
                .map(|_| Bond {
                    i: rng.random_range(0..n as u32),
                    j: rng.random_range(0..n as u32),
                    image: [0, 0],
                    force: rng.random::<f64>(),
                })
                .collect();
            let net = ForceNetwork::from_bonds(n, bonds);
            let bins = RadialBins::up_to_eta_window(&cell, 6);
            let r_max = bins.edges[bins.len()];
            assert!(
                NeighbourGrid::would_visit_single_images(&cell, r_max),
                "L {l}"
            );
            assert!(DiskGrid::new(&cell, &positions, r_max).is_some(), "L {l}");
            for references in [usize::MAX, 64] {
                let counts = |search| {
                    let mut rng = rand_pcg::Pcg64::seed_from_u64(l as u64);
                    pair_counts_with(
                        &cell,
                        &positions,
                        &net,
                        &bins,
                        &thresholds,
                        references,
                        &mut rng,
                        search,
                    )
                };
                let disk = counts(Search::Fastest);
                assert_eq!(disk, counts(Search::Neighbours), "L {l} tilt {tilt}");
                assert!(disk.pairs.iter().sum::<f64>() > 0.0);
                assert!(disk.connected.iter().sum::<f64>() > 0.0);
            }
        }
    }

    #[test]
    fn interpolation_weights() {
        let t = [1.0, 2.0, 4.0];
        assert_eq!(interpolation_weight(&t, 1.0), Some((0, 0.0)));
        assert_eq!(interpolation_weight(&t, 3.0), Some((1, 0.5)));
        assert_eq!(interpolation_weight(&t, 4.0), Some((2, 0.0)));
        assert_eq!(interpolation_weight(&t, 0.5), None);
        assert_eq!(interpolation_weight(&t, f64::NAN), None);
    }

    /// Bin sets (r_min, r_max, bins) the two lookup tables are checked on: the analysis'
    /// shape, a single bin, many wide bins, and r_min below 1.
    const LOOKUP_CASES: [(f64, f64, usize); 4] = [
        (1.0, 20.0, 16),
        (1.0, 2.0, 1),
        (1.0, 400.0, 40),
        (0.5, 3.0, 7),
    ];

    /// The table lookup gives the binary search's bin for every distance, at the edges
    /// and one ulp either side of them included.
    #[test]
    fn bin_lookup_equals_the_binary_search() {
        let mut rng = rand_pcg::Pcg64::seed_from_u64(3);
        for (lo, hi, count) in LOOKUP_CASES {
            let bins = RadialBins::log(lo, hi, count);
            let lookup = BinLookup::new(&bins);
            let mut rs: Vec<f64> = Vec::new();
            for &e in &bins.edges {
                rs.extend([e, e.next_up(), e.next_down()]);
            }
            rs.extend((0..20_000).map(|_| rng.random_range(0.0..hi * 1.1)));
            rs.extend([0.0, -1.0, f64::NAN, f64::INFINITY, hi * 2.0]);
            for r in rs {
                assert_eq!(
                    lookup.bin(r),
                    bins.bin(r),
                    "r = {r:e}, bins {lo}..{hi} x {count}"
                );
            }
        }
    }

    /// The squared-distance table gives the bin of the square root for every squared
    /// distance: at the squared edges and a few ulps either side, at the table's ends,
    /// and at random.
    #[test]
    fn squared_bin_lookup_equals_the_bin_of_the_square_root() {
        let mut rng = rand_pcg::Pcg64::seed_from_u64(12);
        for (lo, hi, count) in LOOKUP_CASES {
            let bins = RadialBins::log(lo, hi, count);
            let (lo_sq, hi_sq) = (lo * lo * (1.0 - 1e-12), hi * hi * (1.0 + 1e-12));
            let lookup = SquaredBinLookup::new(&bins, lo_sq, hi_sq);
            assert_eq!(lookup.table.len(), SquaredBinLookup::CELLS);
            let split = lookup.table.iter().filter(|&&b| b == SPLIT).count();
            assert!(
                split <= 2 * (count + 1),
                "{split} split cells of {count} bins"
            );
            let mut sq: Vec<f64> = vec![lo_sq, hi_sq, 0.0, -1.0, f64::NAN, f64::INFINITY];
            for &e in &bins.edges {
                let mut x = e * e;
                for _ in 0..4 {
                    x = x.next_down();
                }
                for _ in 0..9 {
                    sq.push(x);
                    x = x.next_up();
                }
                // the square of each float next to the edge
                sq.extend([e.next_down(), e, e.next_up()].map(|r| r * r));
            }
            sq.extend((0..50_000).map(|_| rng.random_range(0.0..hi_sq * 1.1)));
            for x in sq {
                assert_eq!(
                    lookup.bin(x),
                    bins.bin(x.sqrt()),
                    "r^2 = {x:e}, bins {lo}..{hi}"
                );
            }
        }
    }

    #[test]
    fn nan_distance_falls_in_no_bin() {
        let bins = RadialBins::log(1.0, 8.0, 3);
        assert_eq!(bins.bin(f64::NAN), None);
        assert_eq!(bins.bin(f64::INFINITY), None);
    }
}

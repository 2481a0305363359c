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

use crate::cell::Cell;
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
        if r < self.edges[0] || r >= self.edges[self.edges.len() - 1] {
            return None;
        }
        Some(self.edges.partition_point(|&e| e <= r) - 1)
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

#[cfg(test)]
mod tests {
    use super::*;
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
}

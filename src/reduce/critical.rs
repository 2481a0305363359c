//! The second pass at the critical threshold of each group: the mass M of the
//! incipient spanning cluster (M = ⟨largest⟩ at f_c, SPEC §4), the pair
//! connectedness g(r), and one snapshot below, at and above f_c for Fig. 1.

use crate::cell::Cell;
use crate::error::Result;
use crate::frame::correlation::{self, PairCounts, RadialBins, ThresholdPairCounts};
use crate::frame::correlation::{CriticalOptions, RunPairCounts};
use crate::frame::network::Bond;
use crate::frame::pass::{FrameAnalysis, PassOptions};
use crate::frame::percolation::clusters_at;
use crate::frame::thresholds::ThresholdUnit;
use crate::frame::Frame;
use crate::group::GroupKey;
use crate::read::dump::PairColumns;
use crate::reduce::runs::for_each_frame;
use crate::reduce::runs::RunResult;
use rand::SeedableRng;
use serde::Serialize;

/// Critical-point observables of one group.
#[derive(Clone, Debug, Serialize)]
pub struct GroupCritical {
    /// The group.
    pub key: GroupKey,
    /// Threshold used as f_c.
    pub f_c: f64,
    /// Where f_c came from ("fit", "median first spanning force", "given").
    pub f_c_source: String,
    /// Frames analyzed.
    pub frames: usize,
    /// M = ⟨largest⟩ at f_c, and its standard error.
    pub m: f64,
    /// Standard error of M (over blocks of frames).
    pub m_err: f64,
    /// ⟨largest spanning⟩ at f_c.
    pub largest_spanning: f64,
    /// Bin edges of g(r).
    pub r_edges: Vec<f64>,
    /// Geometric bin centres.
    pub r: Vec<f64>,
    /// g(r).
    pub g: Vec<f64>,
    /// Standard error of g(r).
    pub g_err: Vec<f64>,
    /// g(r) with one block of frames left out, one row per block (empty when fewer
    /// than two blocks, or read from a results.h5 written before it was kept): the
    /// jackknife replicates that give eta from g(r) its error.
    pub g_jackknife: Vec<Vec<f64>>,
    /// dg/df_t at f_c per bin (per unit of threshold), from the two grid thresholds
    /// around f_c, between which g(r) is linear in f_t: how far g(r), and so eta, move
    /// when f_c moves, which gives eta its share of f_c's error. Empty when not known
    /// (the pass over the dumps at exactly f_c; results.h5 from before it was kept).
    pub dg_df: Vec<f64>,
    /// "exact" or "sampled K references".
    pub g_estimator: String,
}

/// One frame's network at three thresholds, for Fig. 1.
#[derive(Clone, Debug)]
pub struct Snapshot {
    /// The group.
    pub key: GroupKey,
    /// Timestep of the frame.
    pub timestep: i64,
    /// Cell.
    pub cell: Cell,
    /// Node positions.
    pub positions: Vec<[f64; 2]>,
    /// Radii (0.5 where unknown).
    pub radii: Vec<f64>,
    /// Bonds (force > 0) with their images.
    pub bonds: Vec<Bond>,
    /// f_t below, at and above f_c, in `unit`.
    pub thresholds: [f64; 3],
    /// Unit of `thresholds`.
    pub unit: ThresholdUnit,
    /// At each threshold, the bond force from which bonds are kept (a bond with
    /// `force < kept_from[k]` is diluted): the threshold itself in the force units,
    /// and in the rank unit the absolute force of the weakest kept bond (infinite when
    /// none is kept), the bonds then carrying their absolute forces (Kn d0).
    pub kept_from: [f64; 3],
    /// Cluster root of each node at each threshold.
    pub roots: [Vec<u32>; 3],
    /// Root of the largest cluster at each threshold.
    pub largest_root: [u32; 3],
}

impl Snapshot {
    /// Build from a frame at `thresholds` (in `unit`; the bonds keep that unit, but
    /// for the rank unit, whose values are not forces: they keep their absolute forces).
    pub fn of(frame: &Frame, key: GroupKey, thresholds: [f64; 3], unit: ThresholdUnit) -> Snapshot {
        let (net, _) = frame.network_in(unit);
        let mut roots: [Vec<u32>; 3] = Default::default();
        let mut largest_root = [0u32; 3];
        let mut kept_from = thresholds;
        // the rank unit orders the bonds as the absolute network does
        let absolute = (unit == ThresholdUnit::Rank).then(|| frame.network());
        for (k, &t) in thresholds.iter().enumerate() {
            let sweep = unit.sweep_threshold(t);
            let labels = clusters_at(&net, sweep);
            largest_root[k] = labels.largest_root().unwrap_or(0);
            roots[k] = labels.root;
            if let Some(a) = &absolute {
                kept_from[k] = match net.bonds_at_or_above(sweep) {
                    0 => f64::INFINITY,
                    kept => a.bonds[kept - 1].force,
                };
            }
        }
        Snapshot {
            key,
            timestep: frame.timestep,
            cell: frame.cell,
            positions: frame.positions.clone(),
            radii: frame
                .radii
                .clone()
                .unwrap_or_else(|| vec![0.5; frame.n_particles()]),
            bonds: absolute.map_or(net.bonds, |a| a.bonds),
            thresholds,
            unit,
            kept_from,
            roots,
            largest_root,
        }
    }
}

struct AtThreshold<'a> {
    f_c: f64,
    options: &'a CriticalOptions,
    bins: &'a RadialBins,
    unit: crate::frame::thresholds::ThresholdUnit,
}

impl FrameAnalysis for AtThreshold<'_> {
    type Output = (u32, u32, PairCounts);
    fn analyze(&self, frame: &Frame) -> Result<Self::Output> {
        let (net, _) = frame.network_in(self.unit);
        let labels = clusters_at(&net, self.unit.sweep_threshold(self.f_c));
        let mut largest = 0;
        let mut largest_spanning = 0;
        for (x, &r) in labels.root.iter().enumerate() {
            if r as usize == x {
                let s = labels.size[x];
                largest = largest.max(s);
                if labels.windings[x].spans() {
                    largest_spanning = largest_spanning.max(s);
                }
            }
        }
        let counts = if frame.n_particles() <= self.options.exact_max_n {
            correlation::exact(&frame.cell, &frame.positions, &labels, self.bins)
        } else {
            let mut rng = rand_pcg::Pcg64::seed_from_u64(self.options.seed ^ frame.timestep as u64);
            correlation::sampled(
                &frame.cell,
                &frame.positions,
                &labels,
                self.bins,
                self.options.references,
                &mut rng,
            )
        };
        Ok((largest, largest_spanning, counts))
    }
}

/// The critical observables of one group at `f_c` from its runs' sweep results alone
/// (no second pass over the dumps): M = ⟨largest⟩ and ⟨largest spanning⟩ from the
/// per-frame sizes at the grid thresholds around f_c, g(r) from the recorded pair
/// counts. None when f_c lies outside the grid or no run recorded pair counts.
pub fn group_critical(
    key: &GroupKey,
    runs: &[&RunResult],
    thresholds: &[f64],
    f_c: f64,
    f_c_source: &str,
    options: &CriticalOptions,
) -> Option<GroupCritical> {
    let (k, w) = correlation::interpolation_weight(thresholds, f_c)?;
    let at = |v: &[u32]| {
        let lo = v[k] as f64;
        if w == 0.0 {
            lo
        } else {
            (1.0 - w) * lo + w * v[k + 1] as f64
        }
    };
    let mut largest = Vec::new();
    let mut spanning = Vec::new();
    let mut counts: Vec<PairCounts> = Vec::new();
    // every block's counts at every grid threshold, summed: g's slope with the threshold
    let mut total: Option<ThresholdPairCounts> = None;
    let mut bins: Option<&RunPairCounts> = None;
    for r in runs {
        for f in &r.frames {
            largest.push(at(&f.largest));
            spanning.push(at(&f.largest_wrap));
        }
        if let Some(pc) = &r.pair_counts {
            let first = *bins.get_or_insert(pc);
            if first.bins.len() == pc.bins.len() {
                counts.extend(pc.blocks.iter().filter_map(|b| b.at(thresholds, f_c)));
                for b in &pc.blocks {
                    match &mut total {
                        Some(t) => t.add(b),
                        None => total = Some(b.clone()),
                    }
                }
            }
        }
    }
    let pc = bins?;
    let estimator = if pc.references >= key.n_particles {
        "all pairs within L/8, interpolated between grid thresholds".into()
    } else {
        format!(
            "{} sampled references, pairs within L/8, interpolated between grid thresholds",
            pc.references
        )
    };
    let per_frame = PerFrameAtCritical {
        largest,
        spanning,
        counts,
    };
    let mut critical = per_frame.reduce(
        key,
        f_c,
        f_c_source,
        &pc.bins,
        options.block_frames,
        estimator,
    );
    // between the grid thresholds around f_c (the last two when f_c is the last one)
    let k_lo = k.min(thresholds.len().saturating_sub(2));
    let g_at = |k: usize| {
        let t = total.as_ref()?;
        Some(t.at(thresholds, *thresholds.get(k)?)?.g())
    };
    if let (Some(lo), Some(hi)) = (g_at(k_lo), g_at(k_lo + 1)) {
        let dt = thresholds[k_lo + 1] - thresholds[k_lo];
        critical.dg_df = lo.iter().zip(&hi).map(|(a, b)| (b - a) / dt).collect();
    }
    Some(critical)
}

/// Per frame at f_c: the largest and the largest spanning cluster; g(r) counts per block.
struct PerFrameAtCritical {
    largest: Vec<f64>,
    spanning: Vec<f64>,
    counts: Vec<PairCounts>,
}

impl PerFrameAtCritical {
    /// Means and block errors of a group's critical observables.
    fn reduce(
        self,
        key: &GroupKey,
        f_c: f64,
        f_c_source: &str,
        bins: &RadialBins,
        block_frames: usize,
        g_estimator: String,
    ) -> GroupCritical {
        let (g, g_err) = correlation::mean_and_error(&self.counts);
        let g_jackknife = correlation::leave_one_out(&self.counts);
        let (m, m_err) = mean_and_block_error(&self.largest, block_frames);
        let n = self.largest.len();
        GroupCritical {
            key: key.clone(),
            f_c,
            f_c_source: f_c_source.to_string(),
            frames: n,
            m,
            m_err,
            largest_spanning: self.spanning.iter().sum::<f64>() / n.max(1) as f64,
            r: bins.centres(),
            r_edges: bins.edges.clone(),
            g,
            g_err,
            g_jackknife,
            dg_df: Vec::new(),
            g_estimator,
        }
    }
}

/// The reference estimator of the same observables: a second pass over the dumps at
/// exactly f_c (clusters at f_c, M and ⟨largest spanning⟩ per frame, g(r) over all
/// pairs up to N = `exact_max_n`, sampled references above) on the first
/// `frames_per_run` frames of each of `runs`, the runs of one group (its key is the
/// first run's). Kept to validate [`group_critical`].
pub fn group_critical_from_dumps(
    runs: &[&RunResult],
    f_c: f64,
    f_c_source: &str,
    columns: Option<&PairColumns>,
    pass: &PassOptions,
    options: &CriticalOptions,
    frames_per_run: usize,
) -> Result<GroupCritical> {
    let first = runs.first().expect("a group has at least one run");
    let key = &first.key;
    // Bins from the first frame's cell of the first run (the cell area is fixed by N, phi).
    let mut frames = first.run.frames(columns)?;
    let cell = match frames.next() {
        Some(f) => f?.cell,
        None => {
            return Err(crate::error::Error::input(
                &first.run.atoms,
                "no frame for the critical pass",
            ))
        }
    };
    let bins = RadialBins::up_to_eta_window(&cell, options.bins);
    let analysis = AtThreshold {
        f_c,
        options,
        bins: &bins,
        unit: pass.threshold_unit,
    };
    let pass = PassOptions {
        max_frames: Some(frames_per_run),
        ..pass.clone()
    };
    let mut largest = Vec::new();
    let mut spanning = Vec::new();
    let mut counts: Vec<PairCounts> = Vec::new();
    for r in runs {
        let mut block = PairCounts::zeros(bins.len());
        let mut in_block = 0usize;
        for_each_frame(&r.run, columns, &pass, &analysis, |_, (l, s, c)| {
            largest.push(l as f64);
            spanning.push(s as f64);
            block.add(&c);
            in_block += 1;
            if in_block == options.block_frames.max(1) {
                counts.push(std::mem::replace(&mut block, PairCounts::zeros(bins.len())));
                in_block = 0;
            }
        })?;
        if in_block > 0 {
            counts.push(block);
        }
    }
    let estimator = if key.n_particles <= options.exact_max_n {
        "exact".into()
    } else {
        format!("sampled {} references", options.references)
    };
    let per_frame = PerFrameAtCritical {
        largest,
        spanning,
        counts,
    };
    Ok(per_frame.reduce(key, f_c, f_c_source, &bins, options.block_frames, estimator))
}

/// Mean of a series and the standard error from the means of consecutive blocks.
pub fn mean_and_block_error(series: &[f64], block: usize) -> (f64, f64) {
    let n = series.len();
    if n == 0 {
        return (f64::NAN, f64::NAN);
    }
    let mean = series.iter().sum::<f64>() / n as f64;
    let block_means: Vec<f64> = series
        .chunks(block.max(1))
        .map(|c| c.iter().sum::<f64>() / c.len() as f64)
        .collect();
    let b = block_means.len() as f64;
    if block_means.len() < 2 {
        return (mean, f64::NAN);
    }
    let var = block_means.iter().map(|m| (m - mean).powi(2)).sum::<f64>() / (b - 1.0);
    (mean, (var / b).sqrt())
}

/// The median of the groups' first spanning forces: the threshold where P_s = 1/2,
/// a fit-free estimate of f_c for one size.
pub fn median_first_spanning(runs: &[&RunResult]) -> Option<f64> {
    let mut v: Vec<f64> = runs
        .iter()
        .flat_map(|r| r.first_spanning_force.iter().flatten().copied())
        .collect();
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let m = v.len() / 2;
    Some(if v.len() % 2 == 1 {
        v[m]
    } else {
        0.5 * (v[m - 1] + v[m])
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn block_error_of_a_constant_is_zero() {
        let (m, e) = mean_and_block_error(&[2.0; 10], 2);
        assert_eq!((m, e), (2.0, 0.0));
        let (_, e) = mean_and_block_error(&[1.0, 3.0, 1.0, 3.0], 1);
        assert!((e - (4.0f64 / 3.0 / 4.0).sqrt()).abs() < 1e-12);
    }
}

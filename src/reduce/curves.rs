//! Reducing per-frame observables into percolation curves (SPEC §4).
//!
//! The unit of resampling is a *block* of consecutive frames of one run: its sums
//! over frames are sufficient statistics for the group means and for the bootstrap
//! over runs (several realizations) or over blocks (one realization). Nothing here
//! sees a file.

use crate::frame::observables::FrameObservables;
use crate::group::GroupKey;
use crate::reduce::runs::RunResult;
use serde::{Deserialize, Serialize};

/// Sums over a set of frames, per threshold. Counts are stored as f64 so that sums
/// of sums stay exact for any realistic number of frames (< 2^53).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ThresholdSums {
    /// Number of frames summed.
    pub frames: u64,
    /// Frames with wrap_x or wrap_y.
    pub wrap_any: Vec<f64>,
    /// Frames with wrap_x.
    pub wrap_x: Vec<f64>,
    /// Frames with wrap_y.
    pub wrap_y: Vec<f64>,
    /// Frames with a cluster wrapping both ways.
    pub wrap_both: Vec<f64>,
    /// Sum of the largest cluster size.
    pub largest: Vec<f64>,
    /// Sum of the largest spanning cluster size.
    pub largest_wrap: Vec<f64>,
    /// Sum of chi_sum.
    pub chi_sum: Vec<f64>,
    /// Sum of chi_ns_sum; empty unless every summed frame has it.
    #[serde(default)]
    pub chi_ns_sum: Vec<f64>,
    /// Frames whose first spanning force is >= each threshold of the group's own
    /// exact-P_s grid ([`GroupCurves::spanning_grid`]): the exact P_s, at any
    /// resolution, of the summed frames. Empty when the frames' first spanning forces
    /// are not known (then P_s exists on the threshold grid only).
    #[serde(default)]
    pub spans_exact: Vec<f64>,
}

impl ThresholdSums {
    /// Zero sums for `n` thresholds.
    pub fn zeros(n: usize) -> ThresholdSums {
        ThresholdSums {
            frames: 0,
            wrap_any: vec![0.0; n],
            wrap_x: vec![0.0; n],
            wrap_y: vec![0.0; n],
            wrap_both: vec![0.0; n],
            largest: vec![0.0; n],
            largest_wrap: vec![0.0; n],
            chi_sum: vec![0.0; n],
            chi_ns_sum: Vec::new(),
            spans_exact: Vec::new(),
        }
    }

    /// Number of thresholds.
    pub fn len(&self) -> usize {
        self.largest.len()
    }

    /// True when there are no thresholds.
    pub fn is_empty(&self) -> bool {
        self.largest.is_empty()
    }

    /// Add one frame.
    pub fn add_frame(&mut self, f: &FrameObservables) {
        assert_eq!(f.len(), self.len(), "threshold grids differ");
        self.chi_ns_sum = merge_known(
            std::mem::take(&mut self.chi_ns_sum),
            self.frames,
            &f.chi_ns_sum,
            self.len(),
            1.0,
        );
        self.frames += 1;
        for k in 0..self.len() {
            let (x, y) = (f.wrap_x[k], f.wrap_y[k]);
            self.wrap_any[k] += (x || y) as u8 as f64;
            self.wrap_x[k] += x as u8 as f64;
            self.wrap_y[k] += y as u8 as f64;
            self.wrap_both[k] += f.wrap_both[k] as u8 as f64;
            self.largest[k] += f.largest[k] as f64;
            self.largest_wrap[k] += f.largest_wrap[k] as f64;
            self.chi_sum[k] += f.chi_sum[k];
        }
    }

    /// Add `weight` copies of another set of sums (weight is a bootstrap multiplicity).
    pub fn add_scaled(&mut self, other: &ThresholdSums, weight: f64) {
        assert_eq!(other.len(), self.len(), "threshold grids differ");
        self.chi_ns_sum = merge_known(
            std::mem::take(&mut self.chi_ns_sum),
            self.frames,
            &other.chi_ns_sum,
            self.len(),
            weight,
        );
        self.frames += (other.frames as f64 * weight).round() as u64;
        if self.spans_exact.is_empty() {
            self.spans_exact = vec![0.0; other.spans_exact.len()];
        }
        assert_eq!(
            self.spans_exact.len(),
            other.spans_exact.len(),
            "exact-P_s grids differ"
        );
        let pairs = [
            (&mut self.wrap_any, &other.wrap_any),
            (&mut self.wrap_x, &other.wrap_x),
            (&mut self.wrap_y, &other.wrap_y),
            (&mut self.wrap_both, &other.wrap_both),
            (&mut self.largest, &other.largest),
            (&mut self.largest_wrap, &other.largest_wrap),
            (&mut self.chi_sum, &other.chi_sum),
            (&mut self.spans_exact, &other.spans_exact),
        ];
        for (mine, theirs) in pairs {
            for (m, t) in mine.iter_mut().zip(theirs) {
                *m += weight * t;
            }
        }
    }

    /// True when the sums hold chi without singletons.
    pub fn knows_chi_ns(&self) -> bool {
        !self.is_empty() && self.chi_ns_sum.len() == self.len()
    }

    /// Means over the summed frames, normalised by `n_particles` as SPEC §4 says.
    pub fn means(&self, n_particles: usize) -> Curves {
        let f = self.frames.max(1) as f64;
        let n = n_particles as f64;
        let avg = |v: &Vec<f64>, scale: f64| v.iter().map(|x| x / (f * scale)).collect();
        Curves {
            p_s: avg(&self.wrap_any, 1.0),
            r_x: avg(&self.wrap_x, 1.0),
            r_y: avg(&self.wrap_y, 1.0),
            r_both: avg(&self.wrap_both, 1.0),
            p_inf: avg(&self.largest_wrap, n),
            p_max: avg(&self.largest, n),
            chi: avg(&self.chi_sum, n),
            chi_ns: if self.knows_chi_ns() {
                avg(&self.chi_ns_sum, n)
            } else {
                vec![f64::NAN; self.len()]
            },
        }
    }
}

/// A sum that exists only when every summand has it: `mine` (the sum over
/// `frames_so_far` frames) plus `weight` x `theirs`. Starts from `theirs` when nothing
/// has been summed yet; empty (not known) as soon as one side lacks it.
fn merge_known(
    mut mine: Vec<f64>,
    frames_so_far: u64,
    theirs: &[f64],
    len: usize,
    weight: f64,
) -> Vec<f64> {
    if theirs.len() != len || (mine.len() != len && frames_so_far > 0) {
        return Vec::new();
    }
    if mine.len() != len {
        mine = vec![0.0; len];
    }
    for (m, t) in mine.iter_mut().zip(theirs) {
        *m += weight * t;
    }
    mine
}

/// Frame-weighted mean per frame of one summed observable over resampling units, and
/// its standard error ([`ratio_estimate`] with the units' frame counts as
/// denominators). `sums` picks the per-threshold sums of a unit; the results are per
/// frame, before any normalisation by N. Both are 0 when there are no frames.
pub fn ratio_mean_and_error(
    units: &[ThresholdSums],
    sums: impl Fn(&ThresholdSums) -> &[f64],
) -> (Vec<f64>, Vec<f64>) {
    let t = units.first().map_or(0, |u| sums(u).len());
    let frames: f64 = units.iter().map(|u| u.frames as f64).sum();
    if frames == 0.0 {
        return (vec![0.0; t], vec![0.0; t]);
    }
    ratio_estimate(units, t, |u, i| sums(u)[i], |u, _| u.frames as f64)
}

/// The ratio estimator over `k` independent resampling units, per point `i < len`:
/// `m = sum_u A_u / sum_u B_u` for numerators `A_u` and denominators `B_u`, with the
/// usual standard error `se^2 = k/(k-1) sum_u (A_u - m B_u)^2 / (sum_u B_u)^2`
/// (0 when `k < 2`). Where the denominators sum to <= 0 the mean is NaN, its error 0.
pub fn ratio_estimate(
    units: &[ThresholdSums],
    len: usize,
    numerator: impl Fn(&ThresholdSums, usize) -> f64,
    denominator: impl Fn(&ThresholdSums, usize) -> f64,
) -> (Vec<f64>, Vec<f64>) {
    let k = units.len() as f64;
    let mut mean = vec![0.0; len];
    let mut err = vec![0.0; len];
    for i in 0..len {
        let total: f64 = units.iter().map(|u| numerator(u, i)).sum();
        let below: f64 = units.iter().map(|u| denominator(u, i)).sum();
        if below <= 0.0 {
            mean[i] = f64::NAN;
            continue;
        }
        let m = total / below;
        mean[i] = m;
        if k >= 2.0 {
            let ss: f64 = units
                .iter()
                .map(|u| {
                    let d = numerator(u, i) - m * denominator(u, i);
                    d * d
                })
                .sum();
            err[i] = (ss * k / (k - 1.0)).sqrt() / below;
        }
    }
    (mean, err)
}

/// Group-averaged percolation curves on a threshold grid (SPEC §4).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Curves {
    /// P_s = <wrap_x or wrap_y>.
    pub p_s: Vec<f64>,
    /// R_x = <wrap_x>.
    pub r_x: Vec<f64>,
    /// R_y = <wrap_y>.
    pub r_y: Vec<f64>,
    /// R_both = <wrap_x and wrap_y> of one cluster.
    pub r_both: Vec<f64>,
    /// P_inf = <largest_wrap> / N.
    pub p_inf: Vec<f64>,
    /// P_max = ⟨largest⟩ / N.
    pub p_max: Vec<f64>,
    /// chi = <chi_sum> / N.
    pub chi: Vec<f64>,
    /// chi without isolated nodes, <chi_ns_sum> / N (NaN where not measured).
    #[serde(default)]
    pub chi_ns: Vec<f64>,
}

/// Which observable of [`Curves`] a fit or figure uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Observable {
    /// Spanning probability P_s.
    SpanningProbability,
    /// Percolation strength P_inf.
    PercolationStrength,
    /// Largest-cluster fraction P_max.
    LargestFraction,
    /// Mean cluster size chi.
    Susceptibility,
    /// Mean cluster size without isolated nodes, chi_ns.
    SusceptibilityWithoutSingletons,
}

impl Curves {
    /// Every series with the name results.h5's `/curves` group (and the Python
    /// module) gives it, in that order.
    pub fn named(&self) -> [(&'static str, &[f64]); 8] {
        [
            ("P_s", &self.p_s),
            ("R_x", &self.r_x),
            ("R_y", &self.r_y),
            ("R_both", &self.r_both),
            ("P_inf", &self.p_inf),
            ("P_max", &self.p_max),
            ("chi", &self.chi),
            ("chi_ns", &self.chi_ns),
        ]
    }

    /// The series of one observable.
    pub fn get(&self, o: Observable) -> &[f64] {
        match o {
            Observable::SpanningProbability => &self.p_s,
            Observable::PercolationStrength => &self.p_inf,
            Observable::LargestFraction => &self.p_max,
            Observable::Susceptibility => &self.chi,
            Observable::SusceptibilityWithoutSingletons => &self.chi_ns,
        }
    }
}

/// Sums of one run (realization), kept as consecutive blocks of frames.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct RunSums {
    /// Run directory as given (for provenance).
    pub run: String,
    /// Frames per block (the last block may hold fewer).
    pub block_frames: usize,
    /// Block sums in frame order.
    pub blocks: Vec<ThresholdSums>,
    /// First spanning force of every frame, in frame order (None: the frame never
    /// spans); empty when not known. P_s(f_t) of a set of frames is exactly the
    /// fraction with first spanning force >= f_t ([`crate::frame::percolation::first_spanning_force`]).
    #[serde(default)]
    pub first_spanning: Vec<Option<f64>>,
}

impl RunSums {
    /// Sums over all blocks of the run.
    pub fn total(&self, n_thresholds: usize) -> ThresholdSums {
        let mut t = ThresholdSums::zeros(n_thresholds);
        for b in &self.blocks {
            t.add_scaled(b, 1.0);
        }
        t
    }

    /// Split per-frame observables (in frame order) into blocks of `block_frames`.
    pub fn from_frames(
        run: String,
        frames: &[FrameObservables],
        block_frames: usize,
        n_thresholds: usize,
    ) -> RunSums {
        let block_frames = block_frames.max(1);
        let blocks = frames
            .chunks(block_frames)
            .map(|chunk| {
                let mut s = ThresholdSums::zeros(n_thresholds);
                for f in chunk {
                    s.add_frame(f);
                }
                s
            })
            .collect();
        RunSums {
            run,
            block_frames,
            blocks,
            first_spanning: Vec::new(),
        }
    }

    /// The same sums with the frames' first spanning forces (frame order, one per frame).
    pub fn with_first_spanning(mut self, forces: Vec<Option<f64>>) -> RunSums {
        self.first_spanning = forces;
        self
    }

    /// True when every frame's first spanning force is known.
    fn knows_first_spanning(&self) -> bool {
        let frames: u64 = self.blocks.iter().map(|b| b.frames).sum();
        !self.first_spanning.is_empty() && self.first_spanning.len() as u64 == frames
    }

    /// The first spanning forces of each block (blocks hold consecutive frames); none
    /// when they are not known.
    pub fn first_spanning_blocks(&self) -> Vec<&[Option<f64>]> {
        if !self.knows_first_spanning() {
            return Vec::new();
        }
        self.first_spanning_by_block()
    }

    /// The first spanning forces of each block (blocks hold consecutive frames).
    fn first_spanning_by_block(&self) -> Vec<&[Option<f64>]> {
        let mut start = 0;
        self.blocks
            .iter()
            .map(|b| {
                let end = start + b.frames as usize;
                let part = &self.first_spanning[start..end];
                start = end;
                part
            })
            .collect()
    }
}

/// Points of the exact-P_s grid of a group ([`GroupCurves::spanning_grid`]).
pub const EXACT_SPANNING_POINTS: usize = 61;

/// Frames of `forces` that span at each threshold of `grid`: those whose first
/// spanning force is >= the threshold, or, when frames span above it
/// (`spans_above`: the rank unit, whose q* is the kept fraction), <= it.
pub fn spanning_counts(forces: &[Option<f64>], grid: &[f64], spans_above: bool) -> Vec<f64> {
    let mut f: Vec<f64> = forces.iter().flatten().copied().collect();
    f.sort_by(f64::total_cmp);
    grid.iter()
        .map(|&t| {
            if spans_above {
                f.partition_point(|&x| x <= t) as f64
            } else {
                (f.len() - f.partition_point(|&x| x < t)) as f64
            }
        })
        .collect()
}

/// All runs of one group on one threshold grid.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GroupCurves {
    /// What the runs share.
    pub key: GroupKey,
    /// Threshold grid f_t (ascending), in Kn * d0 units.
    pub thresholds: Vec<f64>,
    /// Runs of the group.
    pub runs: Vec<RunSums>,
    /// Unit of the thresholds (in the rank unit frames span above their first
    /// spanning threshold, P_s rising with q:
    /// [`crate::frame::thresholds::ThresholdUnit::spans_above`]).
    #[serde(default)]
    pub threshold_unit: crate::frame::thresholds::ThresholdUnit,
}

impl GroupCurves {
    /// Sums over every frame of every run.
    pub fn total(&self) -> ThresholdSums {
        let mut t = ThresholdSums::zeros(self.thresholds.len());
        for r in &self.runs {
            for b in &r.blocks {
                t.add_scaled(b, 1.0);
            }
        }
        t
    }

    /// Group means.
    pub fn means(&self) -> Curves {
        self.total().means(self.key.n_particles)
    }

    /// Number of frames in the group.
    pub fn frames(&self) -> u64 {
        self.runs
            .iter()
            .flat_map(|r| &r.blocks)
            .map(|b| b.frames)
            .sum()
    }

    /// Standard errors of the group means from the spread of the resampling units
    /// ([`ratio_mean_and_error`]); zero when there is a single unit, since nothing then
    /// measures the spread.
    pub fn errors(&self) -> Curves {
        let units = self.resampling_units();
        let n = self.key.n_particles as f64;
        let se = |sums: fn(&ThresholdSums) -> &[f64], norm: f64| -> Vec<f64> {
            ratio_mean_and_error(&units, sums)
                .1
                .into_iter()
                .map(|e| e / norm)
                .collect()
        };
        Curves {
            p_s: se(|u| &u.wrap_any, 1.0),
            r_x: se(|u| &u.wrap_x, 1.0),
            r_y: se(|u| &u.wrap_y, 1.0),
            r_both: se(|u| &u.wrap_both, 1.0),
            p_inf: se(|u| &u.largest_wrap, n),
            p_max: se(|u| &u.largest, n),
            chi: se(|u| &u.chi_sum, n),
            chi_ns: if units.iter().all(ThresholdSums::knows_chi_ns) {
                se(|u| &u.chi_ns_sum, n)
            } else {
                vec![f64::NAN; self.thresholds.len()]
            },
        }
    }

    /// The resampling units of a bootstrap (SPEC §4): whole runs when there are at
    /// least [`MIN_RUN_UNITS`] (realizations are independent), else the blocks of
    /// every run pooled (each block at least 2 tau_int frames long, see
    /// [`crate::reduce::scaling::autocorrelation::block_length`]). With few runs,
    /// whole runs are too few units for a bootstrap: on ten replicas of a square-lattice
    /// ensemble with 3 runs a size, run units gave error bars 2.9x (f_c) and 3.4x (nu)
    /// smaller than the replicas' spread (tests/error_bars.rs).
    ///
    /// When every frame's first spanning force is known, each unit also carries its
    /// exact P_s counts on [`GroupCurves::spanning_grid`] (`spans_exact`).
    pub fn resampling_units(&self) -> Vec<ThresholdSums> {
        let n = self.thresholds.len();
        let grid = self.spanning_grid();
        let with_exact = |mut unit: ThresholdSums, forces: &[Option<f64>]| {
            if let Some(g) = &grid {
                unit.spans_exact = spanning_counts(forces, g, self.threshold_unit.spans_above());
            }
            unit
        };
        if self.runs.len() >= MIN_RUN_UNITS {
            self.runs
                .iter()
                .map(|r| with_exact(r.total(n), &r.first_spanning))
                .collect()
        } else {
            self.runs
                .iter()
                .flat_map(|r| {
                    let forces = if grid.is_some() {
                        r.first_spanning_by_block()
                    } else {
                        vec![&[][..]; r.blocks.len()]
                    };
                    r.blocks
                        .iter()
                        .zip(forces)
                        .map(|(b, f)| with_exact(b.clone(), f))
                        .collect::<Vec<_>>()
                })
                .collect()
        }
    }

    /// The thresholds of the exact P_s of this size: [`EXACT_SPANNING_POINTS`] evenly
    /// spaced from the 1st to the 99th percentile of its frames' first spanning forces,
    /// so the transition of every size is resolved however narrow it is (issue 11: a
    /// shared grid left 4-5 points of N = 2048 inside P_s in [0.1, 0.9]). None when a
    /// run lacks its frames' first spanning forces or they do not spread.
    pub fn spanning_grid(&self) -> Option<Vec<f64>> {
        if self.runs.is_empty() || !self.runs.iter().all(RunSums::knows_first_spanning) {
            return None;
        }
        let mut f: Vec<f64> = self
            .runs
            .iter()
            .flat_map(|r| r.first_spanning.iter().flatten().copied())
            .collect();
        if f.len() < 2 {
            return None;
        }
        f.sort_by(f64::total_cmp);
        let last = (f.len() - 1) as f64;
        let lo = f[(0.01 * last).floor() as usize];
        let hi = f[(0.99 * last).ceil() as usize];
        (hi > lo).then(|| crate::frame::thresholds::linspace(lo, hi, EXACT_SPANNING_POINTS))
    }
}

/// Fewest runs (realizations) of a group for the bootstrap to resample whole runs;
/// with fewer, it resamples the runs' blocks pooled.
pub const MIN_RUN_UNITS: usize = 10;

/// Group run results by key (order: N ascending, then rate), blocks of
/// `block_frames(run)` frames.
pub fn group_runs(
    results: &[RunResult],
    thresholds: &[f64],
    block_frames: impl Fn(&RunResult) -> usize,
) -> Vec<GroupCurves> {
    group_frames(results, thresholds, block_frames, |r| &r.frames, true)
}

/// [`group_runs`] over any other per-frame observables of the runs (e.g. the rigid
/// ones), without the first spanning forces (which belong to the connected clusters).
pub fn group_runs_of(
    results: &[RunResult],
    thresholds: &[f64],
    block_frames: impl Fn(&RunResult) -> usize,
    frames_of: impl Fn(&RunResult) -> &[FrameObservables],
) -> Vec<GroupCurves> {
    group_frames(results, thresholds, block_frames, frames_of, false)
}

fn group_frames(
    results: &[RunResult],
    thresholds: &[f64],
    block_frames: impl Fn(&RunResult) -> usize,
    frames_of: impl Fn(&RunResult) -> &[FrameObservables],
    first_spanning: bool,
) -> Vec<GroupCurves> {
    let mut groups: Vec<GroupCurves> = Vec::new();
    for r in results {
        let mut sums = RunSums::from_frames(
            r.run.dir.display().to_string(),
            frames_of(r),
            block_frames(r),
            thresholds.len(),
        );
        if first_spanning {
            sums = sums.with_first_spanning(r.first_spanning_force.clone());
        }
        match groups.iter_mut().find(|g| g.key.same_group(&r.key)) {
            Some(g) => g.runs.push(sums),
            None => groups.push(GroupCurves {
                key: r.key.clone(),
                thresholds: thresholds.to_vec(),
                runs: vec![sums],
                threshold_unit: Default::default(),
            }),
        }
    }
    groups.sort_by(|a, b| {
        (a.key.rate.unwrap_or(f64::NAN), a.key.n_particles)
            .partial_cmp(&(b.key.rate.unwrap_or(f64::NAN), b.key.n_particles))
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    groups
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame(wx: bool, wy: bool, largest: u32, lw: u32, chi: f64) -> FrameObservables {
        FrameObservables {
            wrap_x: vec![wx],
            wrap_y: vec![wy],
            wrap_both: vec![wx && wy],
            largest: vec![largest],
            largest_wrap: vec![lw],
            chi_sum: vec![chi],
            chi_ns_sum: Vec::new(),
        }
    }

    #[test]
    fn means_follow_spec_section_4() {
        let frames = [
            frame(true, false, 10, 10, 4.0),
            frame(false, false, 6, 0, 8.0),
        ];
        let run = RunSums::from_frames("r".into(), &frames, 1, 1);
        assert_eq!(run.blocks.len(), 2);
        let c = run.total(1).means(20);
        assert_eq!(c.p_s, vec![0.5]);
        assert_eq!(c.r_x, vec![0.5]);
        assert_eq!(c.r_y, vec![0.0]);
        assert_eq!(c.p_inf, vec![10.0 / 2.0 / 20.0]);
        assert_eq!(c.p_max, vec![16.0 / 2.0 / 20.0]);
        assert_eq!(c.chi, vec![12.0 / 2.0 / 20.0]);
    }

    /// The exact P_s of a set of frames, on the threshold grid itself, is the swept
    /// wrapping count: both say "the frame spans at f_t", one from the sweep's
    /// clusters and one from the frame's first spanning force.
    #[test]
    fn exact_spanning_counts_are_the_swept_wrapping_counts_on_the_grid() {
        use crate::frame::percolation::{first_spanning_force, sweep};
        use crate::read::lattice::{Lattice, LatticeKind};
        use rand::SeedableRng;
        let lattice = Lattice::new(LatticeKind::Square, 8);
        let grid = crate::frame::thresholds::linspace(0.3, 0.7, 21);
        let mut rng = rand_pcg::Pcg64::seed_from_u64(3);
        let nets: Vec<_> = (0..60)
            .map(|_| lattice.with_random_forces(&mut rng))
            .collect();
        let frames: Vec<_> = nets.iter().map(|n| sweep(n, &grid)).collect();
        let forces: Vec<_> = nets.iter().map(first_spanning_force).collect();
        let run = RunSums::from_frames("r".into(), &frames, 7, grid.len())
            .with_first_spanning(forces.clone());
        let swept = run.total(grid.len()).wrap_any;
        assert!(swept.iter().any(|&c| c > 0.0 && c < 60.0), "{swept:?}");
        assert_eq!(spanning_counts(&forces, &grid, false), swept);

        // each pooled block carries the exact counts of its own frames
        let group = GroupCurves {
            key: GroupKey {
                n_particles: 64,
                rate: None,
                phi: None,
                kn: None,
            },
            thresholds: grid.clone(),
            threshold_unit: Default::default(),
            runs: vec![run],
        };
        let exact_grid = group.spanning_grid().expect("first spanning forces known");
        assert_eq!(exact_grid.len(), EXACT_SPANNING_POINTS);
        let units = group.resampling_units();
        assert_eq!(units.len(), 9);
        for (k, u) in units.iter().enumerate() {
            let own = &forces[7 * k..(7 * k + 7).min(60)];
            assert_eq!(u.spans_exact, spanning_counts(own, &exact_grid, false));
        }
        // the exact P_s falls from ~0.99 to ~0.01 across its grid
        let mut all = units[0].clone();
        for u in &units[1..] {
            all.add_scaled(u, 1.0);
        }
        let first = all.spans_exact[0] / 60.0;
        let last = all.spans_exact[EXACT_SPANNING_POINTS - 1] / 60.0;
        assert!(first >= 0.98 && last <= 0.02, "{first} {last}");
    }

    #[test]
    fn without_first_spanning_forces_there_is_no_exact_grid() {
        let frames = [
            frame(true, false, 10, 10, 4.0),
            frame(false, false, 6, 0, 8.0),
        ];
        let group = GroupCurves {
            key: GroupKey {
                n_particles: 20,
                rate: None,
                phi: None,
                kn: None,
            },
            thresholds: vec![0.1],
            threshold_unit: Default::default(),
            runs: vec![RunSums::from_frames("r".into(), &frames, 1, 1)],
        };
        assert!(group.spanning_grid().is_none());
        assert!(group
            .resampling_units()
            .iter()
            .all(|u| u.spans_exact.is_empty()));
        // a run whose forces do not cover its frames is not trusted either
        let mut partial = group.clone();
        partial.runs[0].first_spanning = vec![Some(0.2)];
        assert!(partial.spanning_grid().is_none());
    }
}

//! Reducing per-frame observables into percolation curves (SPEC §4).
//!
//! The unit of resampling is a *block* of consecutive frames of one run: its sums
//! over frames are sufficient statistics for the group means and for the bootstrap
//! over runs (several realizations) or over blocks (one realization). Nothing here
//! sees a file.

use serde::{Deserialize, Serialize};

/// Observables of one frame at every threshold of the grid (SPEC §4), index-aligned
/// with the threshold grid.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct FrameObservables {
    /// Some cluster wraps along x (SPEC §3).
    pub wrap_x: Vec<bool>,
    /// Some cluster wraps along y.
    pub wrap_y: Vec<bool>,
    /// Some single cluster wraps along both x and y.
    pub wrap_both: Vec<bool>,
    /// Size (nodes) of the largest cluster.
    pub largest: Vec<u32>,
    /// Size of the largest spanning cluster, 0 if none spans.
    pub largest_wrap: Vec<u32>,
    /// Sum of s^2 over all clusters except one largest.
    pub chi_sum: Vec<f64>,
}

impl FrameObservables {
    /// Empty observables for `n` thresholds.
    pub fn with_len(n: usize) -> FrameObservables {
        FrameObservables {
            wrap_x: vec![false; n],
            wrap_y: vec![false; n],
            wrap_both: vec![false; n],
            largest: vec![0; n],
            largest_wrap: vec![0; n],
            chi_sum: vec![0.0; n],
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
}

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
        self.frames += (other.frames as f64 * weight).round() as u64;
        let pairs = [
            (&mut self.wrap_any, &other.wrap_any),
            (&mut self.wrap_x, &other.wrap_x),
            (&mut self.wrap_y, &other.wrap_y),
            (&mut self.wrap_both, &other.wrap_both),
            (&mut self.largest, &other.largest),
            (&mut self.largest_wrap, &other.largest_wrap),
            (&mut self.chi_sum, &other.chi_sum),
        ];
        for (mine, theirs) in pairs {
            for (m, t) in mine.iter_mut().zip(theirs) {
                *m += weight * t;
            }
        }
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
        }
    }
}

/// Frame-weighted mean per frame of one summed observable over resampling units, and
/// its standard error: the ratio estimator `m = sum_u S_u / sum_u n_u` with the usual
/// error over `k` independent units, `se^2 = k/(k-1) sum_u (S_u - m n_u)^2 / (sum_u n_u)^2`
/// (0 when `k < 2`). `sums` picks the per-threshold sums of a unit; the results are
/// per frame, before any normalisation by N.
pub fn ratio_mean_and_error(
    units: &[ThresholdSums],
    sums: impl Fn(&ThresholdSums) -> &[f64],
) -> (Vec<f64>, Vec<f64>) {
    let t = units.first().map_or(0, |u| u.len());
    let frames: f64 = units.iter().map(|u| u.frames as f64).sum();
    let mut mean = vec![0.0; t];
    let mut err = vec![0.0; t];
    if frames == 0.0 {
        return (mean, err);
    }
    for u in units {
        for (m, s) in mean.iter_mut().zip(sums(u)) {
            *m += s;
        }
    }
    for m in mean.iter_mut() {
        *m /= frames;
    }
    let k = units.len() as f64;
    if k >= 2.0 {
        for u in units {
            let n = u.frames as f64;
            for ((e, s), m) in err.iter_mut().zip(sums(u)).zip(&mean) {
                let d = s - m * n;
                *e += d * d;
            }
        }
        for e in err.iter_mut() {
            *e = (*e * k / (k - 1.0)).sqrt() / frames;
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
    /// P_max = <largest> / N.
    pub p_max: Vec<f64>,
    /// chi = <chi_sum> / N.
    pub chi: Vec<f64>,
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
}

impl Curves {
    /// The series of one observable.
    pub fn get(&self, o: Observable) -> &[f64] {
        match o {
            Observable::SpanningProbability => &self.p_s,
            Observable::PercolationStrength => &self.p_inf,
            Observable::LargestFraction => &self.p_max,
            Observable::Susceptibility => &self.chi,
        }
    }
}

/// The key of an ensemble: runs with equal keys are realizations of one system.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GroupKey {
    /// Number of particles N.
    pub n_particles: usize,
    /// Shear rate in 1/tau0, when known (from run.json).
    pub rate: Option<f64>,
    /// Packing fraction, when known.
    pub phi: Option<f64>,
    /// Normal stiffness Kn, when known.
    pub kn: Option<f64>,
}

impl GroupKey {
    /// Keys compare equal when N matches exactly and the floats agree to 1e-9 relative.
    pub fn same_group(&self, other: &GroupKey) -> bool {
        fn close(a: Option<f64>, b: Option<f64>) -> bool {
            match (a, b) {
                (None, None) => true,
                (Some(x), Some(y)) => (x - y).abs() <= 1e-9 * x.abs().max(y.abs()),
                _ => false,
            }
        }
        self.n_particles == other.n_particles
            && close(self.rate, other.rate)
            && close(self.phi, other.phi)
            && close(self.kn, other.kn)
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
        }
    }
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
        }
    }

    /// The resampling units of a bootstrap (SPEC §4): whole runs when there are at
    /// least [`MIN_RUN_UNITS`] (realizations are independent), else the blocks of
    /// every run pooled (each block at least 2 tau_int frames long, see
    /// [`crate::reduce::scaling::autocorrelation::block_length`]). With few runs,
    /// whole runs are too few units for a bootstrap: on ten replicas of a square-lattice
    /// ensemble with 3 runs a size, run units gave error bars 2.9x (f_c) and 3.4x (nu)
    /// smaller than the replicas' spread (tests/error_bars.rs).
    pub fn resampling_units(&self) -> Vec<ThresholdSums> {
        let n = self.thresholds.len();
        if self.runs.len() >= MIN_RUN_UNITS {
            self.runs.iter().map(|r| r.total(n)).collect()
        } else {
            self.runs
                .iter()
                .flat_map(|r| r.blocks.iter().cloned())
                .collect()
        }
    }
}

/// Fewest runs (realizations) of a group for the bootstrap to resample whole runs;
/// with fewer, it resamples the runs' blocks pooled.
pub const MIN_RUN_UNITS: usize = 10;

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
}

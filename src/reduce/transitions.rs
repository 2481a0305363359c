//! The two percolation points of every frame side by side: where the force chains first
//! span (the connected first spanning force f*) and where a rigid cluster first spans
//! (the rigid f*), with the mean degree of the kept network at each and how much of the
//! spanning force cluster is rigid at the connected f*. Distributions over a group's
//! frames, with the mean's error from blocks of frames (the group's resampling blocks),
//! so that correlated frames are not counted as independent.

use crate::frame::sweep::RunData;
use serde::{Deserialize, Serialize};

/// The distribution of one per-frame quantity over a group's frames.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Spread {
    /// Frames with a value.
    pub frames: usize,
    /// Mean over those frames.
    pub mean: f64,
    /// Error of the mean: the standard deviation of block means over sqrt(blocks),
    /// each run cut into blocks of its resampling block length (NaN with < 2 blocks).
    pub mean_err: f64,
    /// Median.
    pub median: f64,
    /// 16th and 84th percentiles (the central 68% of the frames).
    pub p16: f64,
    /// 84th percentile.
    pub p84: f64,
}

impl Spread {
    /// The spread of `runs`' values (per run: its values in frame order, None where a
    /// frame has none, and its block length in frames). None without any value.
    pub fn of(runs: &[(Vec<Option<f64>>, usize)]) -> Option<Spread> {
        let mut all = Vec::new();
        let mut block_means = Vec::new();
        for (values, block) in runs {
            for chunk in values.chunks((*block).max(1)) {
                let present: Vec<f64> = chunk.iter().flatten().copied().collect();
                if !present.is_empty() {
                    block_means.push(present.iter().sum::<f64>() / present.len() as f64);
                }
                all.extend(present);
            }
        }
        if all.is_empty() {
            return None;
        }
        let n = all.len() as f64;
        let mean = all.iter().sum::<f64>() / n;
        let b = block_means.len() as f64;
        let mean_err = if block_means.len() >= 2 {
            let m = block_means.iter().sum::<f64>() / b;
            let var = block_means.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (b - 1.0);
            (var / b).sqrt()
        } else {
            f64::NAN
        };
        all.sort_by(f64::total_cmp);
        Some(Spread {
            frames: all.len(),
            mean,
            mean_err,
            median: quantile(&all, 0.5),
            p16: quantile(&all, 0.16),
            p84: quantile(&all, 0.84),
        })
    }
}

/// The `q` quantile of sorted values, linearly interpolated between order statistics.
fn quantile(sorted: &[f64], q: f64) -> f64 {
    let x = q * (sorted.len() - 1) as f64;
    let (lo, hi) = (x.floor() as usize, x.ceil() as usize);
    sorted[lo] + (x - lo as f64) * (sorted[hi] - sorted[lo])
}

/// One transition of a group's frames.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct TransitionPoint {
    /// Each frame's first spanning force, in the analysis' threshold unit.
    pub first_spanning_force: Spread,
    /// Frames that never span.
    pub never_spans: usize,
    /// Each frame's mean degree there, `z = 2 (bonds kept) / N`, over all N particles
    /// (those left without a kept bond included). Maxwell counting: a 2D network of
    /// frictionless discs is rigid as a whole only from z = 4 (isostatic). None for
    /// partials written before the kept fraction was recorded.
    pub mean_degree: Option<Spread>,
}

/// The spanning force cluster at each frame's connected f*, against its rigid part.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SpanningCluster {
    /// Its share of all particles (each frame's P_inf at its own f*).
    pub particle_fraction: Spread,
    /// The fraction of its particles in its largest rigid cluster (1: rigid as a whole).
    pub largest_rigid_fraction: Spread,
    /// The fraction of its particles in rigid clusters of >= 3 particles.
    pub rigid_fraction: Spread,
}

/// A group's two transitions, frame by frame.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Transitions {
    /// Where the force chains first span.
    pub connected: TransitionPoint,
    /// Where a rigid cluster first spans (None: the runs were not analyzed with
    /// `--rigidity`, or predate the rigid f*).
    pub rigid: Option<TransitionPoint>,
    /// The spanning force cluster's rigid part (None: not recorded).
    pub spanning_cluster: Option<SpanningCluster>,
}

/// The transitions of one group's runs, each given with its block length in frames.
/// None when no frame spans.
pub fn transitions(runs: &[(&RunData, usize)]) -> Option<Transitions> {
    let series = |f: &dyn Fn(&RunData) -> Option<Vec<Option<f64>>>| -> Option<Vec<(Vec<Option<f64>>, usize)>> {
        runs.iter().map(|(r, b)| f(r).map(|v| (v, *b))).collect()
    };
    let degree = |r: &RunData, kept: &[Option<f64>]| -> Vec<Option<f64>> {
        kept.iter()
            .zip(&r.bonds)
            .map(|(q, &b)| q.map(|q| 2.0 * q * b as f64 / r.n_particles as f64))
            .collect()
    };
    let never = |f: &dyn Fn(&RunData) -> Option<&Vec<Option<f64>>>| -> usize {
        runs.iter()
            .filter_map(|(r, _)| f(r))
            .map(|v| v.iter().filter(|x| x.is_none()).count())
            .sum()
    };
    let connected = TransitionPoint {
        first_spanning_force: Spread::of(&series(&|r| Some(r.first_spanning_force.clone()))?)?,
        never_spans: never(&|r| Some(&r.first_spanning_force)),
        mean_degree: series(&|r| r.first_spanning_kept.as_ref().map(|q| degree(r, q)))
            .and_then(|s| Spread::of(&s)),
    };
    let rigid = series(&|r| r.rigid_first_spanning_force.clone())
        .and_then(|s| Spread::of(&s))
        .map(|first_spanning_force| TransitionPoint {
            first_spanning_force,
            never_spans: never(&|r| r.rigid_first_spanning_force.as_ref()),
            mean_degree: series(&|r| r.rigid_first_spanning_kept.as_ref().map(|q| degree(r, q)))
                .and_then(|s| Spread::of(&s)),
        });
    let cluster =
        |f: &dyn Fn(&RunData, &crate::frame::rigidity::SpanningClusterRigidity) -> f64| {
            series(&|r| {
                r.spanning_cluster_rigidity
                    .as_ref()
                    .map(|v| v.iter().map(|s| s.as_ref().map(|s| f(r, s))).collect())
            })
            .and_then(|s| Spread::of(&s))
        };
    let spanning_cluster = (|| {
        Some(SpanningCluster {
            particle_fraction: cluster(&|r, s| s.particles as f64 / r.n_particles as f64)?,
            largest_rigid_fraction: cluster(&|_, s| s.largest_rigid_fraction)?,
            rigid_fraction: cluster(&|_, s| s.rigid_fraction)?,
        })
    })();
    Some(Transitions {
        connected,
        rigid,
        spanning_cluster,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Quantiles, mean and the blocked error of a small sample, by hand.
    #[test]
    fn spread_by_hand() {
        // two runs of blocks of 2: block means 1.5, 3.5 and 6 (the None left out)
        let runs = vec![
            (vec![Some(1.0), Some(2.0), Some(3.0), Some(4.0)], 2),
            (vec![Some(6.0), None], 2),
        ];
        let s = Spread::of(&runs).unwrap();
        assert_eq!(s.frames, 5);
        assert_eq!(s.mean, 16.0 / 5.0);
        assert_eq!(s.median, 3.0);
        // sorted 1 2 3 4 6: 0.16 * 4 = 0.64 -> 1.64; 0.84 * 4 = 3.36 -> 4 + 0.36 * 2
        assert!((s.p16 - 1.64).abs() < 1e-12 && (s.p84 - 4.72).abs() < 1e-12);
        let m = (1.5 + 3.5 + 6.0) / 3.0;
        let var = ((1.5f64 - m).powi(2) + (3.5f64 - m).powi(2) + (6.0f64 - m).powi(2)) / 2.0;
        assert!((s.mean_err - (var / 3.0).sqrt()).abs() < 1e-12);
        assert_eq!(Spread::of(&[(vec![None, None], 1)]), None);
        assert!(Spread::of(&[(vec![Some(1.0)], 5)])
            .unwrap()
            .mean_err
            .is_nan());
    }

    /// The mean degree at f* is 2 q* bonds / N, frame by frame; runs without the rigid
    /// records give no rigid transition, and frames that never span are counted.
    #[test]
    fn mean_degree_and_never_spanning_frames() {
        let run = RunData {
            n_particles: 10,
            first_spanning_force: vec![Some(0.5), None, Some(0.7)],
            first_spanning_kept: Some(vec![Some(0.25), None, Some(0.5)]),
            bonds: vec![20, 18, 10],
            ..RunData::default()
        };
        let t = transitions(&[(&run, 1)]).unwrap();
        assert_eq!(t.connected.never_spans, 1);
        assert_eq!(t.connected.first_spanning_force.frames, 2);
        // z = 2 * 0.25 * 20 / 10 = 1 and 2 * 0.5 * 10 / 10 = 1
        let z = t.connected.mean_degree.unwrap();
        assert_eq!((z.mean, z.frames), (1.0, 2));
        assert_eq!((t.rigid, t.spanning_cluster), (None, None));
        let never = RunData {
            first_spanning_force: vec![None],
            ..RunData::default()
        };
        assert_eq!(transitions(&[(&never, 1)]), None);
    }
}

//! Stage 2: the threshold grid, given on the command line or chosen around the
//! transition from the first spanning forces of a few pilot frames per run.
//!
//! The automatic grid is one grid for every group (so curves of all sizes share their
//! f_t), made of two parts: `--threshold-count` points over the whole range of the
//! pilot's first spanning forces f*, which the smallest size's wide transition sets,
//! and, per rate (per ensemble without N), [`DENSE_POINTS`] more over the central
//! 90% of the largest size's pilot f*. P_s(f_t) is the fraction of frames with f* >= f_t,
//! so that window holds the largest size's P_s in about [0.05, 0.95]; its P_inf and
//! chi collapses get at least 20 points there instead of the 4-5 an even grid left.

use super::{AnalyzeOptions, Inputs, Progress};
use crate::error::{Error, Result};
use crate::frame::pass::{FrameAnalysis, PassOptions, RunAnalysis};
use crate::frame::percolation;
use crate::frame::Frame;
use crate::frame::Truncation;
use crate::read::dump::Run;
use rayon::prelude::*;

/// Where the grid came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GridSource {
    /// `--thresholds`.
    Given,
    /// Chosen from pilot frames.
    Auto,
    /// The grid of the partial results among the inputs.
    Partials,
}

impl GridSource {
    /// As summary.json and results.h5 spell it.
    pub fn as_str(self) -> &'static str {
        match self {
            GridSource::Given => "given",
            GridSource::Auto => "auto",
            GridSource::Partials => "partial results",
        }
    }
}

/// The thresholds f_t every run is swept on (ascending).
#[derive(Clone, Debug, PartialEq)]
pub struct Grid {
    /// Thresholds, ascending.
    pub thresholds: Vec<f64>,
    /// Where they came from.
    pub source: GridSource,
}

/// Stage 2: the grid of `options`, else that of the partial results among the
/// inputs (which every run must then share), else one chosen from pilot frames.
pub fn choose_grid(
    inputs: &Inputs,
    options: &AnalyzeOptions,
    pass: &PassOptions,
    progress: &dyn Progress,
) -> Result<Grid> {
    let runs = &inputs.runs;
    match (&options.thresholds, inputs.partials.first()) {
        (Some(t), _) if !t.is_empty() => Ok(Grid {
            thresholds: t.clone(),
            source: GridSource::Given,
        }),
        (Some(_), _) => Err(Error::Invalid("--thresholds is empty".into())),
        (None, Some(p)) => Ok(Grid {
            thresholds: p.thresholds(),
            source: GridSource::Partials,
        }),
        (None, None) => {
            progress.stage("choosing thresholds from pilot frames", None);
            let pilot = pilot_forces(runs, options, pass)?;
            let all: Vec<_> = pilot
                .iter()
                .flat_map(|p| p.forces.iter().copied())
                .collect();
            let mut thresholds = grid_from_pilot(&all, options.threshold_count, options.rigidity)?;
            thresholds.extend(dense_windows(&pilot, DENSE_POINTS));
            thresholds.sort_by(f64::total_cmp);
            thresholds.dedup();
            Ok(Grid {
                thresholds,
                source: GridSource::Auto,
            })
        }
    }
}

/// Points added over the central 90% of the largest size's pilot first spanning
/// forces, per rate.
pub const DENSE_POINTS: usize = 30;

/// Per pilot frame: the first spanning force of connected and (with --rigidity)
/// of rigid clusters.
struct FirstSpanning {
    rigidity: bool,
    unit: crate::frame::thresholds::ThresholdUnit,
}

impl FrameAnalysis for FirstSpanning {
    /// (connected, rigid, N)
    type Output = (Option<f64>, Option<f64>, usize);
    fn analyze(&self, frame: &Frame) -> Result<Self::Output> {
        let (net, _) = frame.network_in(self.unit);
        let rigid = if self.rigidity {
            crate::frame::rigidity::bonds_to_first_rigid_span(&net).map(|k| net.bonds[k - 1].force)
        } else {
            None
        };
        // in the user's unit (q = 1 - the sweep's threshold in the rank unit)
        let user = |t: Option<f64>| t.map(|t| self.unit.user_threshold(t));
        Ok((
            user(percolation::first_spanning_force(&net)),
            user(rigid),
            frame.ids.len(),
        ))
    }
}

/// The pilot frames of one run, collected in order.
struct Pilot {
    rigidity: bool,
    unit: crate::frame::thresholds::ThresholdUnit,
    forces: Vec<(Option<f64>, Option<f64>)>,
    n_particles: usize,
}

/// One run's pilot: its ensemble (N from the dump) and the first spanning forces
/// (connected, rigid) of its pilot frames.
struct RunPilot {
    key: crate::group::GroupKey,
    forces: Vec<(Option<f64>, Option<f64>)>,
}

impl RunAnalysis for Pilot {
    type PerFrame = FirstSpanning;
    /// (N, the first spanning forces of each frame)
    type Output = (usize, Vec<(Option<f64>, Option<f64>)>);
    fn prepare(&mut self) -> FirstSpanning {
        FirstSpanning {
            rigidity: self.rigidity,
            unit: self.unit,
        }
    }
    fn accumulate(&mut self, _: i64, (connected, rigid, n): (Option<f64>, Option<f64>, usize)) {
        self.forces.push((connected, rigid));
        self.n_particles = n;
    }
    fn conclude(self, _: Vec<Truncation>) -> Result<Self::Output> {
        Ok((self.n_particles, self.forces))
    }
}

/// First spanning forces (connected, rigid) of the first pilot frames of every run.
fn pilot_forces(
    runs: &[Run],
    options: &AnalyzeOptions,
    pass: &PassOptions,
) -> Result<Vec<RunPilot>> {
    let pilot = PassOptions {
        max_frames: Some(options.pilot_frames.max(1)),
        ..pass.clone()
    };
    runs.par_iter()
        .map(|run| {
            let analysis = Pilot {
                rigidity: options.rigidity,
                unit: options.threshold_unit,
                forces: Vec::new(),
                n_particles: 0,
            };
            let (n, forces) = crate::frame::pass::run_analysis(
                run.frames(options.pair_columns.as_ref())?,
                &pilot,
                analysis,
            )?;
            Ok(RunPilot {
                key: crate::reduce::runs::group_key(run, n),
                forces,
            })
        })
        .collect()
}

/// Per rate (runs whose keys agree but for N): `points` thresholds evenly over the
/// 5th to 95th percentile of the largest size's pilot first spanning forces.
fn dense_windows(pilot: &[RunPilot], points: usize) -> Vec<f64> {
    let mut out = Vec::new();
    for rate in crate::group::by_rate_group(pilot, |p| &p.key) {
        let largest = rate.iter().map(|q| q.key.n_particles).max().unwrap_or(0);
        let mut f: Vec<f64> = rate
            .iter()
            .filter(|q| q.key.n_particles == largest)
            .flat_map(|q| q.forces.iter().filter_map(|x| x.0))
            .filter(|x| x.is_finite())
            .collect();
        if f.len() < 2 {
            continue;
        }
        f.sort_by(f64::total_cmp);
        let (lo, hi) = (quantile(&f, 0.05), quantile(&f, 0.95));
        if hi > lo {
            out.extend(crate::frame::thresholds::linspace(lo, hi, points.max(2)));
        }
    }
    out
}

/// The `q` quantile of sorted `x` (linear between order statistics).
fn quantile(x: &[f64], q: f64) -> f64 {
    let h = q * (x.len() - 1) as f64;
    let (k, t) = (h.floor() as usize, h - h.floor());
    match x.get(k + 1) {
        Some(&next) => x[k] + t * (next - x[k]),
        None => x[k],
    }
}

/// `count` points around the connected transition and, with `rigidity`, half as
/// many more around the rigid one (which lies elsewhere, at lower f_t).
fn grid_from_pilot(
    pilot: &[(Option<f64>, Option<f64>)],
    count: usize,
    rigidity: bool,
) -> Result<Vec<f64>> {
    let connected: Vec<f64> = pilot.iter().filter_map(|p| p.0).collect();
    let mut grid = crate::frame::thresholds::grid_from_first_spanning(&connected, count)?;
    if rigidity {
        let rigid: Vec<f64> = pilot.iter().filter_map(|p| p.1).collect();
        if !rigid.is_empty() {
            grid.extend(crate::frame::thresholds::grid_from_first_spanning(
                &rigid,
                count.div_ceil(2),
            )?);
            grid.sort_by(f64::total_cmp);
            grid.dedup();
        }
    }
    Ok(grid)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn given_grid_is_kept_and_empty_refused() {
        let mut options = AnalyzeOptions {
            thresholds: Some(vec![0.1, 0.2]),
            ..Default::default()
        };
        let pass = options.pass();
        let grid = choose_grid(&Inputs::default(), &options, &pass, &super::super::Quiet).unwrap();
        assert_eq!(grid.thresholds, vec![0.1, 0.2]);
        assert_eq!(grid.source.as_str(), "given");
        options.thresholds = Some(Vec::new());
        assert!(choose_grid(&Inputs::default(), &options, &pass, &super::super::Quiet).is_err());
    }

    fn run_pilot(n: usize, rate: f64, forces: &[f64]) -> RunPilot {
        RunPilot {
            key: crate::group::GroupKey {
                n_particles: n,
                rate: Some(rate),
                phi: None,
                kn: None,
            },
            forces: forces.iter().map(|&f| (Some(f), None)).collect(),
        }
    }

    /// Each rate's largest size gets its own points over its narrow transition: at
    /// least 20 inside the central 80% of its first spanning forces (P_s in
    /// [0.1, 0.9]), where the even grid over all sizes has a handful.
    #[test]
    fn the_largest_size_of_each_rate_gets_a_dense_window() {
        // small: f* spread over [1, 3]; large: over [1.9, 2.1]; another rate at [5, 5.2]
        let spread = |a: f64, b: f64| {
            (0..40)
                .map(|k| a + (b - a) * k as f64 / 39.0)
                .collect::<Vec<_>>()
        };
        let pilot = [
            run_pilot(256, 1e-3, &spread(1.0, 3.0)),
            run_pilot(4096, 1e-3, &spread(1.9, 2.1)),
            run_pilot(4096, 1e-3, &spread(1.92, 2.08)),
            run_pilot(1024, 1e-4, &spread(4.0, 6.0)),
            run_pilot(8192, 1e-4, &spread(5.0, 5.2)),
        ];
        let all: Vec<_> = pilot
            .iter()
            .flat_map(|p| p.forces.iter().copied())
            .collect();
        let even = grid_from_pilot(&all, 64, false).unwrap();
        let dense = dense_windows(&pilot, DENSE_POINTS);
        assert_eq!(dense.len(), 2 * DENSE_POINTS);
        for (large, a, b) in [(&pilot[1..3], 1.9, 2.1), (&pilot[4..5], 5.0, 5.2)] {
            let mut f: Vec<f64> = large
                .iter()
                .flat_map(|p| p.forces.iter().filter_map(|x| x.0))
                .collect();
            f.sort_by(f64::total_cmp);
            let (q10, q90) = (quantile(&f, 0.1), quantile(&f, 0.9));
            let inside = |g: &[f64]| g.iter().filter(|&&t| t >= q10 && t <= q90).count();
            assert!(inside(&even) <= 6, "the even grid alone: {}", inside(&even));
            assert!(inside(&dense) >= 20, "{}", inside(&dense));
            assert!(
                dense
                    .iter()
                    .filter(|&&t| t >= a - 0.01 && t <= b + 0.01)
                    .count()
                    >= DENSE_POINTS
            );
        }
        assert!(dense_windows(&[run_pilot(64, 1e-3, &[1.0])], 30).is_empty());
    }

    #[test]
    fn rigid_points_join_the_connected_ones() {
        let pilot = [
            (Some(1.0), Some(0.2)),
            (Some(2.0), Some(0.4)),
            (Some(1.5), None),
        ];
        let connected = grid_from_pilot(&pilot, 5, false).unwrap();
        assert_eq!(connected, vec![0.5, 1.0, 1.5, 2.0, 2.5]);
        let both = grid_from_pilot(&pilot, 5, true).unwrap();
        assert!(both.len() > connected.len());
        assert!(both.windows(2).all(|w| w[0] < w[1]));
        assert!(connected.iter().all(|t| both.contains(t)));
    }
}

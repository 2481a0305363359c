//! Stage 2: the threshold grid, given on the command line or chosen around the
//! transition from the first spanning forces of a few pilot frames per run.

use super::{AnalyzeOptions, Inputs, Progress};
use crate::error::{Error, Result};
use crate::frame::analysis::{self, FrameAnalysis, PassOptions, RunAnalysis};
use crate::frame::percolation;
use crate::frame::Frame;
use crate::read::dump::{Run, Truncation};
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
            Ok(Grid {
                thresholds: grid_from_pilot(&pilot, options.threshold_count, options.rigidity)?,
                source: GridSource::Auto,
            })
        }
    }
}

/// Per pilot frame: the first spanning force of connected and (with --rigidity)
/// of rigid clusters.
struct FirstSpanning {
    rigidity: bool,
    unit: crate::frame::ThresholdUnit,
}

impl FrameAnalysis for FirstSpanning {
    type Output = (Option<f64>, Option<f64>);
    fn analyse(&self, frame: &Frame) -> Result<Self::Output> {
        let (net, _) = frame.network_in(self.unit);
        let rigid = if self.rigidity {
            crate::frame::rigidity::bonds_to_first_rigid_span(&net).map(|k| net.bonds[k - 1].force)
        } else {
            None
        };
        Ok((percolation::first_spanning_force(&net), rigid))
    }
}

/// The pilot frames of one run, collected in order.
struct Pilot {
    rigidity: bool,
    unit: crate::frame::ThresholdUnit,
    forces: Vec<(Option<f64>, Option<f64>)>,
}

impl RunAnalysis for Pilot {
    type PerFrame = FirstSpanning;
    type Output = Vec<(Option<f64>, Option<f64>)>;
    fn prepare(&mut self) -> FirstSpanning {
        FirstSpanning {
            rigidity: self.rigidity,
            unit: self.unit,
        }
    }
    fn accumulate(&mut self, _: i64, forces: (Option<f64>, Option<f64>)) {
        self.forces.push(forces);
    }
    fn conclude(self, _: Vec<Truncation>) -> Result<Self::Output> {
        Ok(self.forces)
    }
}

/// First spanning forces (connected, rigid) of the first pilot frames of every run.
fn pilot_forces(
    runs: &[Run],
    options: &AnalyzeOptions,
    pass: &PassOptions,
) -> Result<Vec<(Option<f64>, Option<f64>)>> {
    let pilot = PassOptions {
        max_frames: Some(options.pilot_frames.max(1)),
        ..pass.clone()
    };
    let per_run: Vec<Vec<_>> = runs
        .par_iter()
        .map(|run| {
            let analysis = Pilot {
                rigidity: options.rigidity,
                unit: options.threshold_unit,
                forces: Vec::new(),
            };
            analysis::run_analysis(run.frames(pilot.pair_columns.as_ref())?, &pilot, analysis)
        })
        .collect::<Result<_>>()?;
    Ok(per_run.into_iter().flatten().collect())
}

/// `count` points around the connected transition and, with `rigidity`, half as
/// many more around the rigid one (which lies elsewhere, at lower f_t).
fn grid_from_pilot(
    pilot: &[(Option<f64>, Option<f64>)],
    count: usize,
    rigidity: bool,
) -> Result<Vec<f64>> {
    let connected: Vec<f64> = pilot.iter().filter_map(|p| p.0).collect();
    let mut grid = analysis::grid_from_first_spanning(&connected, count)?;
    if rigidity {
        let rigid: Vec<f64> = pilot.iter().filter_map(|p| p.1).collect();
        if !rigid.is_empty() {
            grid.extend(analysis::grid_from_first_spanning(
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

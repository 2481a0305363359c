//! The steady state of a run: whether a group's first frames look like the rest (the
//! start-up check), and dropping each run's start-up transient (`--discard-strain S`,
//! stage 3b of `shearperc-analyze`), the frames sheared less than a total strain S
//! since the shear began.
//!
//! The decks already discard `strain_discard` (run.json, 1.0 in the campaign) before
//! the first frame. On the campaign's rate-1e-3 runs that is not enough for the
//! largest systems: over the first frames of N = 65536 the first spanning force
//! scatters 1.6-1.8 times as much as later and its mean is 2.9% higher, decaying by
//! a strain of ~1.8; N = 32768 shows it up to ~1.2; N <= 16384 shows none
//! (docs/steady-state.md). The transient narrows the large sizes' transitions less
//! than steady shear does and so biases nu upwards. The cut is applied per frame
//! from its timestep (strain = rate x dt x timestep, run.json's `timestep_origin`),
//! so partial results (which keep every frame) and dumps give the same analysis.

use crate::error::{Error, Result};
use crate::reduce::curves::GroupCurves;
use crate::reduce::runs::RunResult;
use serde::Serialize;

/// Fraction of each run's (kept) frames that the start-up check calls early.
pub const EARLY_FRACTION: f64 = 0.1;
/// Runs with fewer frames are left out of the start-up check.
const MIN_FRAMES: usize = 50;

/// Do a group's first frames look like the rest? The early frames (the first 10% of
/// every run) against the late ones (the rest): the root-mean-square deviation of the
/// first spanning force from the late frames' mean of the same run, over the late
/// frames' own standard deviation. A steady state gives 1 within `limit`; a
/// start-up transient (a wider or shifted transition) gives more.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct StartUpCheck {
    /// Early frames, summed over the runs checked.
    pub early_frames: usize,
    /// rms deviation of the early frames / sd of the late ones (pooled over runs).
    pub deviation_ratio: f64,
    /// Mean of the early frames minus that of the late ones, in late sds (pooled).
    pub mean_shift: f64,
    /// `1 + 3 sqrt(tau / early_frames)`: three standard errors of a steady state's
    /// ratio, with tau the runs' mean integrated autocorrelation time (frames).
    pub limit: f64,
}

impl StartUpCheck {
    /// Whether the early frames deviate more than a steady state's would.
    pub fn transient(&self) -> bool {
        self.deviation_ratio > self.limit
    }
}

/// The start-up check of `runs` (None when no run has `MIN_FRAMES` frames).
pub fn start_up_check(runs: &[&RunResult]) -> Option<StartUpCheck> {
    let (mut early_sq, mut early_dev, mut late_sq) = (0.0, 0.0, 0.0);
    let (mut n_early, mut n_late, mut tau) = (0usize, 0usize, 0.0);
    let mut checked = 0usize;
    for r in runs {
        let x = r.first_spanning_series();
        if x.len() < MIN_FRAMES {
            continue;
        }
        let k = ((EARLY_FRACTION * x.len() as f64).round() as usize).max(1);
        let late = &x[k..];
        let mean = late.iter().sum::<f64>() / late.len() as f64;
        late_sq += late.iter().map(|v| (v - mean).powi(2)).sum::<f64>();
        early_sq += x[..k].iter().map(|v| (v - mean).powi(2)).sum::<f64>();
        early_dev += x[..k].iter().map(|v| v - mean).sum::<f64>();
        n_early += k;
        n_late += late.len() - 1;
        tau += crate::reduce::scaling::autocorrelation::integrated_autocorrelation_time(
            &r.first_spanning_series(),
        );
        checked += 1;
    }
    if checked == 0 || late_sq <= 0.0 {
        return None;
    }
    let late_sd = (late_sq / n_late as f64).sqrt();
    let tau = tau / checked as f64;
    Some(StartUpCheck {
        early_frames: n_early,
        deviation_ratio: (early_sq / n_early as f64).sqrt() / late_sd,
        mean_shift: early_dev / n_early as f64 / late_sd,
        limit: 1.0 + 3.0 * (tau.max(0.5) / n_early as f64).sqrt(),
    })
}

/// The run results a group was built from (matched by the run directory the group
/// records).
pub fn runs_of<'a>(g: &GroupCurves, results: &'a [RunResult]) -> Vec<&'a RunResult> {
    results
        .iter()
        .filter(|r| {
            let dir = r.run.dir.display().to_string();
            g.runs.iter().any(|s| s.run == dir)
        })
        .collect()
}

/// The warning for a group whose early frames deviate (None when they do not).
pub fn start_up_warning(g: &GroupCurves, check: &StartUpCheck) -> Option<String> {
    check.transient().then(|| {
        format!(
            "N = {}, rate {}: over the first {:.0}% of the frames ({} in {} run(s)) the first spanning \
             force deviates {:.2}x as much as over the rest (mean shift {:+.2} sd; a steady state \
             stays below {:.2}): a start-up transient? --discard-strain S drops the frames sheared \
             less than S (docs/steady-state.md)",
            g.key.n_particles,
            g.key.rate.map_or("?".to_string(), |r| r.to_string()),
            100.0 * EARLY_FRACTION,
            check.early_frames,
            g.runs.len(),
            check.deviation_ratio,
            check.mean_shift,
            check.limit
        )
    })
}

/// The strain of the shear at every frame of `run` (rate x dt x timestep), or an
/// error naming the run when run.json does not give the rate and dt.
fn frame_strains(run: &RunResult) -> Result<Vec<f64>> {
    let config = run.run.config.as_ref();
    let rate = config.and_then(|c| c.rate);
    let dt = config.and_then(|c| c.dt);
    match (rate, dt) {
        (Some(rate), Some(dt)) => Ok(run
            .timesteps
            .iter()
            .map(|&t| rate * dt * t as f64)
            .collect()),
        _ => Err(Error::Input {
            path: run.run.dir.clone(),
            message: "--discard-strain and --max-strain need the shear rate and dt of the \
                      run (run.json's `rate` and `dt`), to know each frame's strain"
                .into(),
        }),
    }
}

/// Which end of a run a strain cut takes frames from.
#[derive(Clone, Copy)]
enum RunEnd {
    /// The leading frames, below the cut (`--discard-strain`).
    Start,
    /// The trailing frames, above the cut (`--max-strain`).
    End,
}

/// Drop, from every run, the frames beyond `cut` at one `end`; a run left without
/// frames is an error naming it and the strains its frames span.
fn cut_runs(mut results: Vec<RunResult>, cut: f64, end: RunEnd) -> Result<Vec<RunResult>> {
    let flag = match end {
        RunEnd::Start => "--discard-strain",
        RunEnd::End => "--max-strain",
    };
    for run in &mut results {
        let strains = frame_strains(run)?;
        let k = match end {
            RunEnd::Start => strains.iter().take_while(|&&s| s < cut).count(),
            RunEnd::End => strains.iter().rev().take_while(|&&s| s > cut).count(),
        };
        if k == strains.len() && k > 0 {
            return Err(Error::Input {
                path: run.run.dir.clone(),
                message: format!(
                    "{flag} {cut} leaves no frame: its {} frames span strain {:.3}-{:.3}",
                    strains.len(),
                    strains[0],
                    strains[k - 1]
                ),
            });
        }
        match end {
            RunEnd::Start => run.data.drop_leading_frames(k),
            RunEnd::End => run.data.drop_trailing_frames(k),
        }
    }
    Ok(results)
}

/// Drop, from every run, the leading frames at a strain below `discard_strain`
/// (`--discard-strain`; nothing when it is None). A run left without frames is an
/// error naming it and the strains its frames span.
pub fn discard_start_up(
    results: Vec<RunResult>,
    discard_strain: Option<f64>,
) -> Result<Vec<RunResult>> {
    let Some(cut) = discard_strain else {
        return Ok(results);
    };
    if !(cut.is_finite() && cut >= 0.0) {
        return Err(Error::Invalid(format!(
            "--discard-strain {cut}: expected a strain >= 0"
        )));
    }
    cut_runs(results, cut, RunEnd::Start)
}

/// Drop, from every run, the trailing frames at a strain above `max_strain`
/// (`--max-strain`; nothing when it is None), after [`discard_start_up`]: with both,
/// every size is analyzed over the same strain window (the largest sizes' runs are the
/// shortest in strain). A run left without frames is an error naming it.
pub fn drop_beyond_strain(
    results: Vec<RunResult>,
    max_strain: Option<f64>,
) -> Result<Vec<RunResult>> {
    let Some(cut) = max_strain else {
        return Ok(results);
    };
    if !(cut.is_finite() && cut > 0.0) {
        return Err(Error::Invalid(format!(
            "--max-strain {cut}: expected a strain > 0"
        )));
    }
    cut_runs(results, cut, RunEnd::End)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frame::correlation::RunPairCounts;
    use crate::frame::correlation::ThresholdPairCounts;
    use crate::frame::observables::FrameObservables;
    use crate::frame::sweep::RunData;
    use crate::read::dump::Run;
    use crate::read::run_json::RunConfig;
    use crate::reduce::runs::RunResult;

    /// A run of `n` frames every 100 timesteps from timestep 1000, rate 1e-3, dt 0.05
    /// (strain 0.05 + 0.005 k at frame k), with g(r) blocks of 4 frames.
    fn run(n: usize) -> RunResult {
        let config = RunConfig {
            rate: Some(1e-3),
            dt: Some(0.05),
            configs: Some(n as u64),
            ..RunConfig::default()
        };
        let run = Run {
            dir: "runs/N16/rate1e-3/r00".into(),
            atoms: "atoms.dump".into(),
            pairs: "pairs.dump".into(),
            config: Some(config),
            run_json: String::new(),
            done: Some(true),
        };
        let frames: Vec<FrameObservables> = (0..n)
            .map(|k| FrameObservables {
                largest: vec![k as u32],
                ..FrameObservables::default()
            })
            .collect();
        let blocks = (0..n.div_ceil(4))
            .map(|b| ThresholdPairCounts {
                pairs: vec![b as f64],
                connected: vec![b as f64],
            })
            .collect();
        let data = RunData {
            n_particles: 16,
            timesteps: (0..n as i64).map(|k| 1000 + 100 * k).collect(),
            first_spanning_force: (0..n).map(|k| Some(k as f64)).collect(),
            bonds: (0..n as u32).collect(),
            mean_force: (0..n).map(|k| k as f64).collect(),
            frames,
            pair_counts: Some(RunPairCounts {
                bins: crate::frame::correlation::RadialBins::log(1.0, 2.0, 1),
                block_frames: 4,
                references: 16,
                blocks,
            }),
            ..RunData::default()
        };
        RunResult::new(&run, data)
    }

    /// A run whose first spanning forces are `series`.
    fn with_series(series: &[f64]) -> RunResult {
        let mut r = run(series.len());
        r.data.first_spanning_force = series.iter().map(|&f| Some(f)).collect();
        r
    }

    fn noise(n: usize, seed: u64) -> Vec<f64> {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_pcg::Pcg64::seed_from_u64(seed);
        (0..n).map(|_| rng.random::<f64>() - 0.5).collect()
    }

    #[test]
    fn a_steady_series_passes_the_start_up_check_and_a_transient_fails_it() {
        let steady: Vec<RunResult> = (0..4).map(|s| with_series(&noise(1000, s))).collect();
        let c = start_up_check(&steady.iter().collect::<Vec<_>>()).unwrap();
        assert_eq!(c.early_frames, 400);
        assert!(!c.transient(), "{c:?}");
        assert!((c.deviation_ratio - 1.0).abs() < 0.15, "{c:?}");
        // the first 100 frames of every run twice as wide: ratio ~2
        let wide: Vec<RunResult> = (0..4)
            .map(|s| {
                let mut x = noise(1000, 10 + s);
                x[..100].iter_mut().for_each(|v| *v *= 2.0);
                with_series(&x)
            })
            .collect();
        let c = start_up_check(&wide.iter().collect::<Vec<_>>()).unwrap();
        assert!(
            c.transient() && (c.deviation_ratio - 2.0).abs() < 0.25,
            "{c:?}"
        );
        // shifted by one late sd (0.29 for U(-1/2, 1/2)): ratio sqrt(1 + 1) and shift +1
        let shifted: Vec<RunResult> = (0..4)
            .map(|s| {
                let mut x = noise(1000, 20 + s);
                x[..100].iter_mut().for_each(|v| *v += 12f64.sqrt().recip());
                with_series(&x)
            })
            .collect();
        let c = start_up_check(&shifted.iter().collect::<Vec<_>>()).unwrap();
        assert!(c.transient(), "{c:?}");
        assert!((c.mean_shift - 1.0).abs() < 0.15, "{c:?}");
        // too short to check
        assert!(start_up_check(&[&with_series(&noise(20, 1))]).is_none());
    }

    #[test]
    fn frames_below_the_strain_are_dropped_everywhere() {
        // strain of frame k: 1e-3 * 0.05 * (1000 + 100 k) = 0.05 + 0.005 k; a cut at
        // 0.075 drops frames 0-4 (0.050 ... 0.070) and keeps frame 5 (0.075) on.
        let out = discard_start_up(vec![run(12)], Some(0.075)).unwrap();
        let r = &out[0];
        assert_eq!(r.discarded_frames, 5);
        assert_eq!(r.timesteps.first(), Some(&1500));
        assert_eq!(r.frames.len(), 7);
        assert_eq!(r.frames[0].largest, vec![5]);
        assert_eq!(r.first_spanning_force[0], Some(5.0));
        assert_eq!(r.bonds[0], 5);
        assert_eq!(r.mean_force[0], 5.0);
        // blocks of 4 frames: 0-3 and 4-7 hold dropped frames, 8-11 is the first whole one
        let blocks = &r.pair_counts.as_ref().unwrap().blocks;
        assert_eq!(blocks.len(), 1);
        assert_eq!(blocks[0].pairs, vec![2.0]);
    }

    #[test]
    fn no_cut_and_a_cut_before_the_first_frame_change_nothing() {
        for cut in [None, Some(0.0), Some(0.05)] {
            let out = discard_start_up(vec![run(8)], cut).unwrap();
            assert_eq!(out[0].discarded_frames, 0, "{cut:?}");
            assert_eq!(out[0].frames.len(), 8);
            assert_eq!(out[0].pair_counts.as_ref().unwrap().blocks.len(), 2);
        }
    }

    #[test]
    fn a_cut_past_every_frame_or_without_rate_is_an_error_naming_the_run() {
        let err = discard_start_up(vec![run(8)], Some(10.0))
            .unwrap_err()
            .to_string();
        assert!(err.contains("runs/N16/rate1e-3/r00"), "{err}");
        assert!(err.contains("leaves no frame"), "{err}");
        let mut no_rate = run(8);
        no_rate.run.config.as_mut().unwrap().rate = None;
        let err = discard_start_up(vec![no_rate], Some(0.06))
            .unwrap_err()
            .to_string();
        assert!(err.contains("rate") && err.contains("r00"), "{err}");
        assert!(discard_start_up(vec![run(8)], Some(-1.0)).is_err());
    }

    /// A strain window [0.075, 0.1]: frames 0-4 go as the start-up, frame 11 (0.105) as
    /// beyond the window, 5-10 stay; every g(r) block holds a dropped frame, so none is
    /// left. A window past every frame is an error; one beyond the last changes nothing.
    #[test]
    fn frames_beyond_the_max_strain_are_dropped_everywhere() {
        let out = discard_start_up(vec![run(12)], Some(0.075)).unwrap();
        let out = drop_beyond_strain(out, Some(0.1)).unwrap();
        let r = &out[0];
        assert_eq!((r.discarded_frames, r.late_frames_dropped), (5, 1));
        assert_eq!(
            r.timesteps,
            (5..11).map(|k| 1000 + 100 * k).collect::<Vec<i64>>()
        );
        assert_eq!(r.frames.len(), 6);
        assert_eq!(r.frames[5].largest, vec![10]);
        assert_eq!(r.first_spanning_force.len(), 6);
        assert_eq!((r.bonds.len(), r.mean_force.len()), (6, 6));
        assert!(r.pair_counts.as_ref().unwrap().blocks.is_empty());
        // no leading cut: blocks 0-3 and 4-7 are whole inside frames 0-10
        let out = drop_beyond_strain(vec![run(12)], Some(0.1)).unwrap();
        let blocks = &out[0].pair_counts.as_ref().unwrap().blocks;
        assert_eq!(
            blocks.iter().map(|b| b.pairs[0]).collect::<Vec<_>>(),
            [0.0, 1.0]
        );
        let out = drop_beyond_strain(vec![run(12)], Some(0.2)).unwrap();
        assert_eq!((out[0].frames.len(), out[0].late_frames_dropped), (12, 0));
        let err = drop_beyond_strain(vec![run(8)], Some(0.01))
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("r00") && err.contains("leaves no frame"),
            "{err}"
        );
        assert!(drop_beyond_strain(vec![run(8)], Some(0.0)).is_err());
    }
}

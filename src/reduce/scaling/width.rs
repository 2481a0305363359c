//! The width of the percolation transition, without a collapse: nu from how the
//! spread of each frame's critical threshold shrinks with N, in both threshold units,
//! and the part of that spread that is the frame's global stress.
//!
//! Each frame first spans at its own force f* (the threshold where its network first
//! wraps; P_s(f_t) is the fraction of frames with f* >= f_t). Its spread over frames
//! is the width of the transition, which finite-size scaling says shrinks as
//! `sd(f*) ~ N^{-1/(d nu)}` (d = 2, N particles). So a straight line through
//! `ln(sd/mean)` against `ln N` gives nu from the frames alone (Stauffer & Aharony,
//! ch. 4; the P_s collapse uses the same frames but fits the whole curve).
//!
//! The same frames in units of their own mean contact force ⟨f⟩ (SPEC §4) give
//! `f*/<f>`. The frame's ⟨f⟩ is its global stress level, an average over ~2N
//! contacts, so its spread shrinks as `N^{-1/2}` (central limit), faster than the
//! transition's when nu > 1; since f* follows the stress (they are correlated), the
//! absolute-force width carries a stress part that fades faster with N than the rest.
//! Dividing by ⟨f⟩ removes it. [`TransitionWidth`] gives the three widths and the
//! correlation per size, [`WidthScaling`] the slopes, so the two units' nu can be read
//! against each other and against the N^{-1/2} of the stress (docs/scaling.md,
//! "Threshold units and the width of the transition").
//!
//! Errors: a bootstrap over blocks of consecutive frames pooled across the size's runs
//! (the blocks the curves' bootstrap uses), then a weighted straight line in log-log.

use super::bootstrap::draw_indices;
use super::DIMENSION;
use crate::frame::thresholds::ThresholdUnit;
use rand::SeedableRng;
use rand_pcg::Pcg64;
use serde::{Deserialize, Serialize};

/// One run's frames for the width: each frame's first spanning force in the analysis'
/// threshold unit (None: the frame never spans), its mean contact force (Kn d0), and
/// the run's resampling block length in frames.
#[derive(Clone, Copy, Debug)]
pub struct RunSpanningSeries<'a> {
    /// Per frame, the first spanning force in the analysis' unit.
    pub first_spanning: &'a [Option<f64>],
    /// Per frame, the mean force over its contacts with f > 0 (Kn d0).
    pub mean_force: &'a [f64],
    /// Frames per resampling block.
    pub block_frames: usize,
    /// Per frame, the fraction of its bonds kept at the first spanning force, its q*
    /// (None: not recorded, partials from before it was).
    pub kept: Option<&'a [Option<f64>]>,
}

/// The transition width of one size, from every frame that spans.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct TransitionWidth {
    /// Particles per frame.
    pub n_particles: usize,
    /// Frames that span at some threshold (the ones used).
    pub frames: usize,
    /// Frames that never span (left out).
    pub never_spanned: usize,
    /// Mean first spanning force, Kn d0.
    pub mean_first_spanning: f64,
    /// sd(f*) / mean(f*), absolute forces.
    pub width_force: f64,
    /// Bootstrap error of `width_force`.
    pub width_force_err: f64,
    /// sd(f*/⟨f⟩) / mean(f*/⟨f⟩), in units of each frame's mean force.
    pub width_mean_force: f64,
    /// Bootstrap error of `width_mean_force`.
    pub width_mean_force_err: f64,
    /// sd(⟨f⟩) / mean(⟨f⟩): the frames' global stress spread.
    pub width_of_mean_force: f64,
    /// Bootstrap error of `width_of_mean_force`.
    pub width_of_mean_force_err: f64,
    /// Pearson correlation of f* with ⟨f⟩ over the frames.
    pub correlation: f64,
    /// sd(q*) / mean(q*), q* the fraction of the frame's bonds kept at f* (the rank
    /// unit's width, blind to every per-frame monotone change of the forces); NaN when
    /// some run did not record q*.
    #[serde(default = "nan")]
    pub width_rank: f64,
    /// Bootstrap error of `width_rank`.
    #[serde(default = "nan")]
    pub width_rank_err: f64,
}

fn nan() -> f64 {
    f64::NAN
}

/// Relative widths and correlation of samples (f*, <f>, q*).
#[derive(Clone, Copy, Debug)]
struct Widths {
    force: f64,
    mean_force: f64,
    of_mean: f64,
    correlation: f64,
    mean_first: f64,
    rank: f64,
}

/// One frame's (f*, <f>, q*).
type Sample = (f64, f64, f64);

fn widths(samples: &[Sample]) -> Widths {
    let n = samples.len() as f64;
    let mean = |f: &dyn Fn(&Sample) -> f64| samples.iter().map(f).sum::<f64>() / n;
    let var = |f: &dyn Fn(&Sample) -> f64, m: f64| {
        samples.iter().map(|p| (f(p) - m).powi(2)).sum::<f64>() / n
    };
    let (mf, mm) = (mean(&|p| p.0), mean(&|p| p.1));
    let (mr, mq) = (mean(&|p| p.0 / p.1), mean(&|p| p.2));
    let (vf, vm, vr, vq) = (
        var(&|p| p.0, mf),
        var(&|p| p.1, mm),
        var(&|p| p.0 / p.1, mr),
        var(&|p| p.2, mq),
    );
    let rank = vq.sqrt() / mq;
    let cov = samples.iter().map(|p| (p.0 - mf) * (p.1 - mm)).sum::<f64>() / n;
    Widths {
        force: vf.sqrt() / mf,
        mean_force: vr.sqrt() / mr,
        of_mean: vm.sqrt() / mm,
        correlation: if vf > 0.0 && vm > 0.0 {
            cov / (vf * vm).sqrt()
        } else {
            f64::NAN
        },
        mean_first: mf,
        rank,
    }
}

/// Bootstrap replicates of the widths.
pub const WIDTH_REPLICATES: usize = 400;

/// The width of one size from its runs, whose first spanning forces are in `unit`
/// (the width itself is always of the absolute forces, of f / ⟨f⟩ and of the kept
/// fraction q*). None with fewer than 4 spanning frames or a frame whose ⟨f⟩ is not
/// positive. In the rank unit, whose f* (a kept fraction) does not give back the
/// absolute force, only the rank width and the stress spread are known (the others
/// NaN).
pub fn transition_width(
    n_particles: usize,
    runs: &[RunSpanningSeries],
    unit: ThresholdUnit,
    seed: u64,
) -> Option<TransitionWidth> {
    let mut blocks: Vec<Vec<Sample>> = Vec::new();
    let mut never_spanned = 0;
    for run in runs {
        let mut samples = Vec::with_capacity(run.first_spanning.len());
        for (k, (f, &m)) in run.first_spanning.iter().zip(run.mean_force).enumerate() {
            let q = run
                .kept
                .and_then(|kept| kept.get(k).copied().flatten())
                .unwrap_or(f64::NAN);
            match f {
                None => never_spanned += 1,
                Some(_) if m.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) => return None,
                Some(f) => samples.push(match unit {
                    ThresholdUnit::Force => (*f, m, q),
                    ThresholdUnit::MeanForce => (f * m, m, q),
                    ThresholdUnit::Rank => (f64::NAN, m, *f),
                }),
            }
        }
        let b = run.block_frames.max(1);
        blocks.extend(samples.chunks(b).map(<[_]>::to_vec));
    }
    let all: Vec<Sample> = blocks.iter().flatten().copied().collect();
    if all.len() < 4 {
        return None;
    }
    let full = widths(&all);
    let mut rng = Pcg64::seed_from_u64(seed);
    let reps: Vec<Widths> = (0..WIDTH_REPLICATES)
        .map(|_| {
            let drawn: Vec<Sample> = draw_indices(blocks.len(), &mut rng)
                .into_iter()
                .flat_map(|i| blocks[i].iter().copied())
                .collect();
            widths(&drawn)
        })
        .collect();
    let sd = |f: &dyn Fn(&Widths) -> f64| {
        let v: Vec<f64> = reps.iter().map(f).collect();
        let m = v.iter().sum::<f64>() / v.len() as f64;
        (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (v.len() - 1) as f64).sqrt()
    };
    Some(TransitionWidth {
        n_particles,
        frames: all.len(),
        never_spanned,
        mean_first_spanning: full.mean_first,
        width_force: full.force,
        width_force_err: sd(&|w| w.force),
        width_mean_force: full.mean_force,
        width_mean_force_err: sd(&|w| w.mean_force),
        width_of_mean_force: full.of_mean,
        width_of_mean_force_err: sd(&|w| w.of_mean),
        correlation: full.correlation,
        width_rank: full.rank,
        width_rank_err: sd(&|w| w.rank),
    })
}

/// A power law `w = A N^slope` through one width per size.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct WidthLaw {
    /// d ln w / d ln N.
    pub slope: f64,
    /// Its error (weighted least squares in ln w, errors err/w).
    pub slope_err: f64,
    /// nu = -1 / (d slope) (NaN unless the width shrinks).
    pub nu: f64,
    /// Its error.
    pub nu_err: f64,
    /// chi^2 / dof of the line.
    pub chi2_per_dof: f64,
}

/// The widths of one rate group against N.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct WidthScaling {
    /// Shear rate, if known.
    pub rate: Option<f64>,
    /// The sizes, ascending.
    pub n_particles: Vec<usize>,
    /// sd(f*)/mean(f*) in absolute forces.
    pub force: WidthLaw,
    /// sd(f*/⟨f⟩)/mean in units of each frame's mean force.
    pub mean_force: WidthLaw,
    /// The frames' stress spread sd(⟨f⟩)/mean(⟨f⟩); the central limit gives slope -1/2.
    pub of_mean_force: WidthLaw,
    /// sd(q*)/mean(q*) of the kept fraction at f*, the rank unit (NaN where q* was not
    /// recorded).
    #[serde(default = "WidthLaw::unknown")]
    pub rank: WidthLaw,
}

impl WidthLaw {
    /// No law (too few usable widths).
    pub fn unknown() -> WidthLaw {
        let nan = f64::NAN;
        WidthLaw {
            slope: nan,
            slope_err: nan,
            nu: nan,
            nu_err: nan,
            chi2_per_dof: nan,
        }
    }
}

/// Weighted straight line through (ln N, ln w) with errors err/w.
pub fn width_law(points: &[(usize, f64, f64)]) -> WidthLaw {
    let (mut sw, mut sx, mut sy, mut sxx, mut sxy) = (0.0, 0.0, 0.0, 0.0, 0.0);
    let pts: Vec<(f64, f64, f64)> = points
        .iter()
        .filter(|(_, w, e)| *w > 0.0 && *e > 0.0)
        .map(|&(n, w, e)| ((n as f64).ln(), w.ln(), (w / e).powi(2)))
        .collect();
    for &(x, y, wt) in &pts {
        sw += wt;
        sx += wt * x;
        sy += wt * y;
        sxx += wt * x * x;
        sxy += wt * x * y;
    }
    let det = sw * sxx - sx * sx;
    if pts.len() < 2 || det <= 0.0 {
        return WidthLaw::unknown();
    }
    let slope = (sw * sxy - sx * sy) / det;
    let intercept = (sxx * sy - sx * sxy) / det;
    let slope_err = (sw / det).sqrt();
    let chi2: f64 = pts
        .iter()
        .map(|&(x, y, wt)| wt * (y - intercept - slope * x).powi(2))
        .sum();
    let (nu, nu_err) = if slope < 0.0 {
        (
            -1.0 / (DIMENSION * slope),
            slope_err / (DIMENSION * slope * slope),
        )
    } else {
        (f64::NAN, f64::NAN)
    };
    WidthLaw {
        slope,
        slope_err,
        nu,
        nu_err,
        chi2_per_dof: if pts.len() > 2 {
            chi2 / (pts.len() - 2) as f64
        } else {
            f64::NAN
        },
    }
}

/// The width laws of one rate group (None with fewer than 3 sizes).
pub fn width_scaling(rate: Option<f64>, widths: &[TransitionWidth]) -> Option<WidthScaling> {
    let mut w = widths.to_vec();
    w.sort_by_key(|w| w.n_particles);
    if w.len() < 3 {
        return None;
    }
    let law = |f: &dyn Fn(&TransitionWidth) -> (f64, f64)| {
        width_law(
            &w.iter()
                .map(|t| {
                    let (v, e) = f(t);
                    (t.n_particles, v, e)
                })
                .collect::<Vec<_>>(),
        )
    };
    Some(WidthScaling {
        rate,
        n_particles: w.iter().map(|t| t.n_particles).collect(),
        force: law(&|t| (t.width_force, t.width_force_err)),
        mean_force: law(&|t| (t.width_mean_force, t.width_mean_force_err)),
        of_mean_force: law(&|t| (t.width_of_mean_force, t.width_of_mean_force_err)),
        rank: law(&|t| (t.width_rank, t.width_rank_err)),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run<'a>(f: &'a [Option<f64>], m: &'a [f64], b: usize) -> RunSpanningSeries<'a> {
        RunSpanningSeries {
            first_spanning: f,
            mean_force: m,
            block_frames: b,
            kept: None,
        }
    }

    /// Four frames worked by hand: f* = 1, 3, 1, 3 (mean 2, sd 1), <f> = 1, 1, 2, 2
    /// (mean 1.5, sd 0.5), f*/<f> = 1, 3, 0.5, 1.5 (mean 1.5, sd sqrt(0.875)), and f*
    /// uncorrelated with <f>; a frame that never spans is counted and left out.
    #[test]
    fn widths_of_four_frames_by_hand() {
        let f = [Some(1.0), Some(3.0), None, Some(1.0), Some(3.0)];
        let m = [1.0, 1.0, 7.0, 2.0, 2.0];
        let w = transition_width(64, &[run(&f, &m, 1)], ThresholdUnit::Force, 1).unwrap();
        assert_eq!((w.frames, w.never_spanned), (4, 1));
        assert!((w.mean_first_spanning - 2.0).abs() < 1e-12);
        assert!((w.width_force - 0.5).abs() < 1e-12);
        assert!((w.width_of_mean_force - 1.0 / 3.0).abs() < 1e-12);
        assert!((w.width_mean_force - 0.875f64.sqrt() / 1.5).abs() < 1e-12);
        assert!(w.correlation.abs() < 1e-12);
        assert!(w.width_force_err > 0.0);
    }

    /// The same frames given in mean-force units (f*/<f>) give the same widths.
    #[test]
    fn both_units_of_the_input_give_the_same_widths() {
        let m = [0.9, 1.1, 1.3, 0.7, 1.0, 1.2];
        let f_abs = [1.2, 1.5, 1.6, 1.0, 1.4, 1.3];
        let abs: Vec<Option<f64>> = f_abs.iter().map(|&f| Some(f)).collect();
        let rel: Vec<Option<f64>> = f_abs.iter().zip(&m).map(|(f, m)| Some(f / m)).collect();
        let a = transition_width(100, &[run(&abs, &m, 2)], ThresholdUnit::Force, 3).unwrap();
        let b = transition_width(100, &[run(&rel, &m, 2)], ThresholdUnit::MeanForce, 3).unwrap();
        for (x, y) in [
            (a.width_force, b.width_force),
            (a.width_mean_force, b.width_mean_force),
            (a.width_of_mean_force, b.width_of_mean_force),
            (a.correlation, b.correlation),
            (a.width_force_err, b.width_force_err),
        ] {
            assert!((x - y).abs() < 1e-12, "{x} vs {y}");
        }
    }

    /// Exact power laws give their exponents back, with chi^2 = 0.
    #[test]
    fn a_planted_power_law_gives_its_nu() {
        let w = |n: usize, nu: f64| 0.3 * (n as f64).powf(-1.0 / (2.0 * nu));
        let widths: Vec<TransitionWidth> = [1024, 2048, 4096, 8192]
            .iter()
            .map(|&n| TransitionWidth {
                n_particles: n,
                frames: 100,
                never_spanned: 0,
                mean_first_spanning: 1.0,
                width_force: w(n, 1.8),
                width_force_err: 0.02 * w(n, 1.8),
                width_mean_force: w(n, 2.2),
                width_mean_force_err: 0.02 * w(n, 2.2),
                width_of_mean_force: 0.5 / (n as f64).sqrt(),
                width_of_mean_force_err: 0.01 / (n as f64).sqrt(),
                correlation: 0.5,
                width_rank: w(n, 1.3),
                width_rank_err: 0.02 * w(n, 1.3),
            })
            .rev()
            .collect();
        let s = width_scaling(Some(1e-3), &widths).unwrap();
        assert_eq!(s.n_particles, vec![1024, 2048, 4096, 8192]);
        assert!((s.force.nu - 1.8).abs() < 1e-9, "{:?}", s.force);
        assert!((s.mean_force.nu - 2.2).abs() < 1e-9);
        assert!((s.of_mean_force.slope + 0.5).abs() < 1e-9);
        assert!((s.rank.nu - 1.3).abs() < 1e-9);
        assert!(s.force.chi2_per_dof < 1e-12);
        // 2% errors on each width: the slope's error is that over the lever arm
        assert!(s.force.slope_err > 0.0 && s.force.nu_err > 0.0);
        assert!(width_scaling(None, &widths[..2]).is_none());
    }

    /// Widths whose frames follow a common stress level: f* = c <f> + noise. Dividing
    /// by <f> removes the stress part, so the mean-force width is the noise's alone.
    #[test]
    fn the_mean_force_unit_removes_the_stress_part() {
        let mut rng = Pcg64::seed_from_u64(11);
        use rand::Rng;
        let m: Vec<f64> = (0..4000)
            .map(|_| 1.0 + 0.05 * (rng.random::<f64>() - 0.5))
            .collect();
        let f: Vec<Option<f64>> = m
            .iter()
            .map(|&m| Some(1.4 * m + 0.01 * (rng.random::<f64>() - 0.5)))
            .collect();
        let w = transition_width(1000, &[run(&f, &m, 5)], ThresholdUnit::Force, 2).unwrap();
        assert!(w.correlation > 0.95, "{}", w.correlation);
        assert!(w.width_mean_force < 0.25 * w.width_force, "{w:?}");
    }
}

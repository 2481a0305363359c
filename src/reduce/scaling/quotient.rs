//! A third estimator of nu, with no collapse: size pair by size pair (the quotient
//! method of Ballesteros et al., and the spread of the frames' critical thresholds).
//!
//! Two sizes N1 < N2 of one rate group give, from their curves alone:
//! - for each spanning probability P (P_s, R_x, R_y, R_both), the threshold f_x where
//!   the two curves cross, and the ratio of their slopes there: finite-size scaling,
//!   `P = G(N^{1/(d nu)} (f_t - f_c))`, makes `dP/df_t` at a common argument scale as
//!   `N^{1/(d nu)}`, so `nu = ln(N2/N1) / (d ln(s2/s1))` (d = 2);
//! - from the frames' first spanning thresholds f* (P_s(f_t) is their survival
//!   function), the spread between the 16th and 84th percentiles, which shrinks as
//!   `N^{-1/(d nu)}`: `nu = ln(N2/N1) / (d ln(w1/w2))`.
//!
//! A nu that drifts with N shows pair by pair, where the collapse and the width fit one
//! nu to every size at once.
//!
//! The same pairs give the amplitude exponents without a collapse ([`PairAmplitude`]):
//! `chi ~ N^{gamma/(d nu)}` and `P_inf ~ N^{-beta/(d nu)}` at a common scaling argument, so
//! `gamma/nu = d ln(chi2/chi1) / ln(N2/N1)` from the chi peaks (their heights, a
//! parabola through each peak's three grid points) and from chi at the P_s crossing, and
//! `beta/nu = -d ln(P_inf2/P_inf1) / ln(N2/N1)` at the P_s crossing. A collapse fits one
//! exponent to every size; when these drift with N it cannot pass (issue 27.5).
//!
//! The slopes are those of a straight line fitted to each size's curve within half that
//! size's own central width (its 25-75% points) of the crossing, so the two windows
//! scale with N as the curves do and a curvature bias cancels in the ratio; at least 3
//! grid points each (the 3 nearest otherwise). Errors: a bootstrap over each size's
//! resampling units (runs or blocks of frames, [`GroupCurves::resampling_units`]) and,
//! for the percentiles, over blocks of frames pooled across the runs; half the central
//! 68% of the replicates (a ratio of slopes near 1 sends a few replicates' nu far off).
//!
//! Checked on square-lattice bond percolation (nu = 4/3) in the unit tests.

use super::bootstrap::{draw, draw_indices};
use super::DIMENSION;
use crate::reduce::curves::{Curves, GroupCurves, ThresholdSums};
use rand::SeedableRng;
use rand_pcg::Pcg64;
use serde::{Deserialize, Serialize};

/// Bootstrap replicates of each pair's estimates.
pub const QUOTIENT_REPLICATES: usize = 200;

/// One spanning probability's curve of a size.
type Curve = fn(&Curves) -> &[f64];

/// The spanning probabilities whose crossings are used, with their curves.
const OBSERVABLES: [(&str, Curve); 4] = [
    ("P_s", |c| &c.p_s),
    ("R_x", |c| &c.r_x),
    ("R_y", |c| &c.r_y),
    ("R_both", |c| &c.r_both),
];

/// nu from one observable of one pair of sizes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PairNu {
    /// Shear rate of the group (None: unknown).
    pub rate: Option<f64>,
    /// The smaller size N1.
    pub n_small: usize,
    /// The larger size N2.
    pub n_large: usize,
    /// What was compared: `P_s`, `R_x`, `R_y`, `R_both` (crossings and slopes), or
    /// `f*_spread` (the 16-84% spread of the first spanning thresholds).
    pub observable: String,
    /// Where the curves cross (NaN for the spread), in the analysis' threshold unit.
    pub crossing: f64,
    /// Bootstrap error of `crossing`.
    pub crossing_err: f64,
    /// nu from this pair.
    pub nu: f64,
    /// Bootstrap error of `nu`.
    pub nu_err: f64,
}

/// An amplitude exponent (gamma/nu or beta/nu) from one pair of sizes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PairAmplitude {
    /// Shear rate of the group (None: unknown).
    pub rate: Option<f64>,
    /// The smaller size N1.
    pub n_small: usize,
    /// The larger size N2.
    pub n_large: usize,
    /// `gamma/nu` or `beta/nu`.
    pub exponent: String,
    /// Where it is read: `chi peak`, `chi at P_s crossing` or `P_inf at P_s crossing`.
    pub observable: String,
    /// The exponent from this pair.
    pub value: f64,
    /// Bootstrap error of `value` (half the central 68% of the replicates).
    pub value_err: f64,
}

/// Every pair estimate of one analysis: nu ([`PairNu`]) and the amplitude exponents
/// ([`PairAmplitude`]).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PairEstimates {
    /// nu from each crossing observable and from the spread of f*.
    pub nu: Vec<PairNu>,
    /// gamma/nu and beta/nu from the chi peaks and at the P_s crossing.
    pub amplitudes: Vec<PairAmplitude>,
}

/// The height of a curve's interior maximum: the vertex of the parabola through the
/// highest grid point and its two neighbours; None when the maximum is at an end of the
/// grid or not finite.
fn peak_height(grid: &[f64], y: &[f64]) -> Option<f64> {
    let k = (0..y.len())
        .filter(|&k| y[k].is_finite())
        .max_by(|&i, &j| y[i].total_cmp(&y[j]))?;
    if k == 0 || k + 1 >= y.len() || !(y[k - 1].is_finite() && y[k + 1].is_finite()) {
        return None;
    }
    let (x0, x1, x2) = (grid[k - 1], grid[k], grid[k + 1]);
    let (y0, y1, y2) = (y[k - 1], y[k], y[k + 1]);
    // Newton form: y = y0 + b (x - x0) + c (x - x0)(x - x1)
    let b = (y1 - y0) / (x1 - x0);
    let c = ((y2 - y1) / (x2 - x1) - b) / (x2 - x0);
    if c >= 0.0 {
        return Some(y1);
    }
    let x = 0.5 * (x0 + x1 - b / c);
    Some(y0 + b * (x - x0) + c * (x - x0) * (x - x1))
}

/// The amplitude exponents of one pair of curves (N1, N2 with N2/N1 = `ratio`), in the
/// order of [`AMPLITUDES`]; NaN where a curve has no interior peak or P_s no crossing.
fn amplitudes(grid: &[f64], c: &[Curves; 2], ratio: f64) -> [f64; 3] {
    let exponent = |y1: f64, y2: f64, sign: f64| {
        let v = sign * DIMENSION * (y2 / y1).ln() / ratio.ln();
        if y1 > 0.0 && y2 > 0.0 && v.is_finite() {
            v
        } else {
            f64::NAN
        }
    };
    let peak = match (peak_height(grid, &c[0].chi), peak_height(grid, &c[1].chi)) {
        (Some(a), Some(b)) => exponent(a, b, 1.0),
        _ => f64::NAN,
    };
    let Some(x) = crossing(grid, &c[0].p_s, &c[1].p_s) else {
        return [peak, f64::NAN, f64::NAN];
    };
    let at = |get: fn(&Curves) -> &[f64], k: usize| {
        super::interpolate(grid, get(&c[k]), x).unwrap_or(f64::NAN)
    };
    [
        peak,
        exponent(at(|c| &c.chi, 0), at(|c| &c.chi, 1), 1.0),
        exponent(at(|c| &c.p_inf, 0), at(|c| &c.p_inf, 1), -1.0),
    ]
}

/// (exponent, observable) of each entry of [`amplitudes`].
const AMPLITUDES: [(&str, &str); 3] = [
    ("gamma/nu", "chi peak"),
    ("gamma/nu", "chi at P_s crossing"),
    ("beta/nu", "P_inf at P_s crossing"),
];

/// Where `a - b` changes sign on `grid` (linear interpolation), choosing among several
/// the one where the curves are nearest 1/2; None when they never cross.
fn crossing(grid: &[f64], a: &[f64], b: &[f64]) -> Option<f64> {
    let mut best: Option<(f64, f64)> = None;
    for k in 0..grid.len().saturating_sub(1) {
        let (d0, d1) = (a[k] - b[k], a[k + 1] - b[k + 1]);
        if !(d0.is_finite() && d1.is_finite()) || d0 == d1 || d0 * d1 > 0.0 {
            continue;
        }
        if d0 == 0.0 && d1 == 0.0 {
            continue;
        }
        let w = d0 / (d0 - d1);
        let x = grid[k] + w * (grid[k + 1] - grid[k]);
        let p = 0.5 * (a[k] + b[k] + w * (a[k + 1] - a[k] + b[k + 1] - b[k]));
        let off = (p - 0.5).abs();
        if best.is_none_or(|(_, o)| off < o) {
            best = Some((x, off));
        }
    }
    best.map(|(x, _)| x)
}

/// The thresholds where a monotone curve `p` (rising or falling) passes `level`,
/// linearly interpolated; None when it does not.
fn level_crossing(grid: &[f64], p: &[f64], level: f64) -> Option<f64> {
    let flat = vec![level; p.len()];
    crossing(grid, p, &flat)
}

/// Slope of `p` at `x`: a straight line through the grid points within `h` of `x` (at
/// least the 3 nearest).
fn slope_at(grid: &[f64], p: &[f64], x: f64, h: f64) -> f64 {
    let mut near: Vec<usize> = (0..grid.len())
        .filter(|&k| p[k].is_finite() && (grid[k] - x).abs() <= h)
        .collect();
    if near.len() < 3 {
        let mut by_distance: Vec<usize> = (0..grid.len()).filter(|&k| p[k].is_finite()).collect();
        by_distance.sort_by(|&i, &j| (grid[i] - x).abs().total_cmp(&(grid[j] - x).abs()));
        near = by_distance.into_iter().take(3).collect();
    }
    let n = near.len() as f64;
    if n < 2.0 {
        return f64::NAN;
    }
    let mx = near.iter().map(|&k| grid[k]).sum::<f64>() / n;
    let my = near.iter().map(|&k| p[k]).sum::<f64>() / n;
    let sxx: f64 = near.iter().map(|&k| (grid[k] - mx).powi(2)).sum();
    let sxy: f64 = near.iter().map(|&k| (grid[k] - mx) * (p[k] - my)).sum();
    sxy / sxx
}

/// nu from the slopes of the two sizes' curves `a` (N1) and `b` (N2) at their crossing,
/// and the crossing; None when they do not cross or a slope vanishes.
fn quotient(grid: &[f64], a: &[f64], b: &[f64], ratio: f64) -> Option<(f64, f64)> {
    let x = crossing(grid, a, b)?;
    let half_width = |p: &[f64]| -> Option<f64> {
        let (lo, hi) = (
            level_crossing(grid, p, 0.25)?,
            level_crossing(grid, p, 0.75)?,
        );
        Some(0.5 * (hi - lo).abs())
    };
    let (ha, hb) = (half_width(a)?, half_width(b)?);
    let (sa, sb) = (
        slope_at(grid, a, x, ha).abs(),
        slope_at(grid, b, x, hb).abs(),
    );
    let nu = ratio.ln() / (DIMENSION * (sb / sa).ln());
    (sa > 0.0 && sb > 0.0 && nu.is_finite()).then_some((x, nu))
}

/// The 16-84% spread of the first spanning thresholds (frames that never span left
/// out); NaN with fewer than 4.
fn spread(f: &mut [f64]) -> f64 {
    if f.len() < 4 {
        return f64::NAN;
    }
    f.sort_by(f64::total_cmp);
    let at = |q: f64| {
        let x = q * (f.len() - 1) as f64;
        let (k, w) = (x.floor() as usize, x - x.floor());
        f[k] + w * (f[(k + 1).min(f.len() - 1)] - f[k])
    };
    at(0.84) - at(0.16)
}

/// The bootstrap error of a replicate set: half its central 68% interval, robust to
/// the few replicates in which a slope ratio near 1 sends nu far off (a standard
/// deviation would be theirs); replicates without a value (the curves did not cross)
/// count as outside on both sides. NaN with fewer than 10 values.
fn spread_error(v: &[f64]) -> f64 {
    let mut finite: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
    if finite.len() < 10 {
        return f64::NAN;
    }
    finite.sort_by(f64::total_cmp);
    let missing = (v.len() - finite.len()) as f64 / 2.0;
    let at = |q: f64| {
        let k = (q * v.len() as f64 - missing)
            .round()
            .clamp(0.0, (finite.len() - 1) as f64);
        finite[k as usize]
    };
    0.5 * (at(0.84) - at(0.16))
}

/// Every consecutive pair of sizes of one rate group (`groups` of one rate, on one
/// threshold grid; any order): nu from each crossing observable and from the spread of
/// the first spanning thresholds, and the amplitude exponents, with bootstrap errors.
/// Pairs whose curves do not cross on the grid (or whose chi has no interior peak) give
/// no entry for that observable.
pub fn pair_estimates(groups: &[&GroupCurves], replicates: usize, seed: u64) -> PairEstimates {
    let mut sizes: Vec<&GroupCurves> = groups.to_vec();
    sizes.sort_by_key(|g| g.key.n_particles);
    let mut out = Vec::new();
    let mut amplitude_rows = Vec::new();
    for (i, pair) in sizes.windows(2).enumerate() {
        let (small, large) = (pair[0], pair[1]);
        if small.thresholds != large.thresholds || small.key.n_particles == large.key.n_particles {
            continue;
        }
        let ratio = large.key.n_particles as f64 / small.key.n_particles as f64;
        let units = [small.resampling_units(), large.resampling_units()];
        let mut rng = Pcg64::seed_from_u64(seed ^ (i as u64).wrapping_mul(0x9e37_79b9));
        let curves = |s: &[ThresholdSums; 2]| {
            [
                s[0].means(small.key.n_particles),
                s[1].means(large.key.n_particles),
            ]
        };
        let full = curves(&[small.total(), large.total()]);
        let reps: Vec<[Curves; 2]> = (0..replicates)
            .map(|_| curves(&[draw(&units[0], &mut rng), draw(&units[1], &mut rng)]))
            .collect();
        let pair = Pair {
            small,
            large,
            ratio,
            full: &full,
            reps: &reps,
        };
        out.extend(pair.crossing_nus());
        amplitude_rows.extend(pair.amplitudes());
        out.extend(pair.spread_nu(replicates, &mut rng));
    }
    PairEstimates {
        nu: out,
        amplitudes: amplitude_rows,
    }
}

/// One pair of consecutive sizes: their curves on the full data and on each bootstrap
/// replicate.
struct Pair<'a> {
    small: &'a GroupCurves,
    large: &'a GroupCurves,
    /// N_large / N_small.
    ratio: f64,
    full: &'a [Curves; 2],
    reps: &'a [[Curves; 2]],
}

impl Pair<'_> {
    fn nu_row(&self, observable: &str, crossing: (f64, f64), nu: (f64, f64)) -> PairNu {
        PairNu {
            rate: self.small.key.rate,
            n_small: self.small.key.n_particles,
            n_large: self.large.key.n_particles,
            observable: observable.to_string(),
            crossing: crossing.0,
            crossing_err: crossing.1,
            nu: nu.0,
            nu_err: nu.1,
        }
    }

    /// nu from the crossing and the slope quotient of each crossing observable.
    fn crossing_nus(&self) -> Vec<PairNu> {
        let (grid, ratio, full, reps) = (&self.small.thresholds, self.ratio, self.full, self.reps);
        let mut out = Vec::new();
        for (name, get) in OBSERVABLES {
            let Some((x, nu)) = quotient(grid, get(&full[0]), get(&full[1]), ratio) else {
                continue;
            };
            let (xs, nus): (Vec<f64>, Vec<f64>) = reps
                .iter()
                .map(|c| {
                    quotient(grid, get(&c[0]), get(&c[1]), ratio).unwrap_or((f64::NAN, f64::NAN))
                })
                .unzip();
            out.push(self.nu_row(name, (x, spread_error(&xs)), (nu, spread_error(&nus))));
        }
        out
    }

    /// gamma/nu and beta/nu from the amplitudes of chi and P_inf.
    fn amplitudes(&self) -> Vec<PairAmplitude> {
        let (grid, ratio, full, reps) = (&self.small.thresholds, self.ratio, self.full, self.reps);
        let mut rows = Vec::new();
        let values = amplitudes(grid, full, ratio);
        let replicated: Vec<[f64; 3]> = reps.iter().map(|c| amplitudes(grid, c, ratio)).collect();
        for (k, (exponent, observable)) in AMPLITUDES.iter().enumerate() {
            if !values[k].is_finite() {
                continue;
            }
            let column: Vec<f64> = replicated.iter().map(|v| v[k]).collect();
            rows.push(PairAmplitude {
                rate: self.small.key.rate,
                n_small: self.small.key.n_particles,
                n_large: self.large.key.n_particles,
                exponent: exponent.to_string(),
                observable: observable.to_string(),
                value: values[k],
                value_err: spread_error(&column),
            });
        }
        rows
    }

    /// nu from the spread of the first spanning thresholds, from blocks of frames
    /// pooled over each size's runs, resampled by block.
    fn spread_nu(&self, replicates: usize, rng: &mut Pcg64) -> Option<PairNu> {
        let ratio = self.ratio;
        let blocks = |g: &GroupCurves| -> Vec<Vec<f64>> {
            g.runs
                .iter()
                .flat_map(|r| r.first_spanning_blocks())
                .map(|b| b.iter().flatten().copied().collect())
                .collect()
        };
        let (bs, bl) = (blocks(self.small), blocks(self.large));
        let nu_of = |ws: f64, wl: f64| ratio.ln() / (DIMENSION * (ws / wl).ln());
        let pooled = |b: &[Vec<f64>]| -> Vec<f64> { b.iter().flatten().copied().collect() };
        let nu = nu_of(spread(&mut pooled(&bs)), spread(&mut pooled(&bl)));
        if !nu.is_finite() {
            return None;
        }
        let nus: Vec<f64> = (0..replicates)
            .map(|_| {
                let mut draw_from = |b: &[Vec<f64>]| -> Vec<f64> {
                    draw_indices(b.len(), rng)
                        .into_iter()
                        .flat_map(|k| b[k].iter().copied())
                        .collect()
                };
                nu_of(spread(&mut draw_from(&bs)), spread(&mut draw_from(&bl)))
            })
            .collect();
        Some(self.nu_row("f*_spread", (f64::NAN, f64::NAN), (nu, spread_error(&nus))))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::read::lattice::{lattice_frames, LatticeKind};

    /// Crossings and slopes by hand: two straight lines through (0, 1) and (1, 0) and
    /// (0, 0.75) and (1, 0.25) cross at 1/2; slopes 1 and 1/2 with N2/N1 = 4 give
    /// nu = ln 4 / (2 ln 2) = 1.
    #[test]
    fn crossing_and_quotient_by_hand() {
        let grid: Vec<f64> = (0..=10).map(|k| k as f64 / 10.0).collect();
        let a: Vec<f64> = grid.iter().map(|x| 0.75 - 0.5 * x).collect();
        let b: Vec<f64> = grid.iter().map(|x| 1.0 - x).collect();
        assert!((crossing(&grid, &a, &b).unwrap() - 0.5).abs() < 1e-12);
        let (x, nu) = quotient(&grid, &a, &b, 4.0).unwrap();
        assert!(
            (x - 0.5).abs() < 1e-12 && (nu - 1.0).abs() < 1e-12,
            "{x} {nu}"
        );
        // parallel curves never cross
        let c: Vec<f64> = a.iter().map(|v| v + 0.1).collect();
        assert!(crossing(&grid, &a, &c).is_none());
        let mut f = vec![1.0, 2.0, 3.0, 4.0, 5.0];
        assert!((spread(&mut f) - (4.36 - 1.64)).abs() < 1e-12);
        // a peak by hand: 1 - (x - 0.33)^2 peaks at 1 between grid points; a maximum at
        // an end of the grid is no peak
        let parabola: Vec<f64> = grid.iter().map(|x| 1.0 - (x - 0.33) * (x - 0.33)).collect();
        assert!((peak_height(&grid, &parabola).unwrap() - 1.0).abs() < 1e-12);
        assert!(peak_height(&grid, &b).is_none());
        assert!((super::super::interpolate(&grid, &b, 0.25).unwrap() - 0.75).abs() < 1e-12);
        // chi peaks of heights 1 and 2 for N2/N1 = 4: gamma/nu = 2 ln 2 / ln 4 = 1
        let curves = |scale: f64| Curves {
            chi: parabola.iter().map(|y| scale * y).collect(),
            p_s: b.clone(),
            ..Curves::default()
        };
        let [peak, ..] = amplitudes(&grid, &[curves(1.0), curves(2.0)], 4.0);
        assert!((peak - 1.0).abs() < 1e-12, "{peak}");
    }

    /// A size pair's group of square lattices, one run of `frames` frames of seed `seed`.
    fn square_group(l: usize, frames: usize, seed: u64, grid: &[f64]) -> GroupCurves {
        use crate::frame::percolation::{first_spanning_force, sweep};
        let nets: Vec<_> = lattice_frames(LatticeKind::Square, l, frames, seed)
            .iter()
            .map(|f| f.network())
            .collect();
        let obs: Vec<_> = nets.iter().map(|n| sweep(n, grid)).collect();
        let forces: Vec<_> = nets.iter().map(first_spanning_force).collect();
        GroupCurves {
            key: crate::group::GroupKey {
                n_particles: l * l,
                rate: None,
                phi: None,
                kn: None,
            },
            thresholds: grid.to_vec(),
            threshold_unit: Default::default(),
            runs: vec![crate::reduce::curves::RunSums::from_frames(
                format!("L{l} seed {seed}"),
                &obs,
                20,
                grid.len(),
            )
            .with_first_spanning(forces)],
        }
    }

    /// The error bars are honest: over 12 independent replicas of a pair (L = 16 and
    /// 32), the scatter of each observable's nu (half its central 68%, as the errors are
    /// measured) is about the median quoted error (their ratio within [0.5, 2]; measured
    /// 1.21 P_s, 1.58 R_x, 1.13 R_y, 1.20 spread of f*, and 2.3 for R_both, allowed 3),
    /// and the same for the amplitude exponents, which also give the lattice's own.
    #[test]
    fn pair_errors_match_the_scatter_of_replicas() {
        let grid = crate::frame::thresholds::linspace(0.3, 0.7, 81);
        let replicas: Vec<PairEstimates> = (0..12u64)
            .map(|r| {
                let (a, b) = (
                    square_group(16, 400, 1000 + r, &grid),
                    square_group(32, 200, 2000 + r, &grid),
                );
                pair_estimates(&[&a, &b], 100, r)
            })
            .collect();
        for name in ["P_s", "R_x", "R_y", "R_both", "f*_spread"] {
            let (nus, errs): (Vec<f64>, Vec<f64>) = replicas
                .iter()
                .filter_map(|p| p.nu.iter().find(|e| e.observable == name))
                .map(|e| (e.nu, e.nu_err))
                .unzip();
            assert!(nus.len() >= 10, "{name}: {} replicas crossed", nus.len());
            // the replicas' own scatter measured as the errors are (half the central 68%)
            let m = nus.iter().sum::<f64>() / nus.len() as f64;
            let sd = spread_error(&nus);
            let mut e = errs.clone();
            e.sort_by(f64::total_cmp);
            let median = e[e.len() / 2];
            eprintln!("{name}: replicas' nu {m:.3}, scatter {sd:.3}, median error {median:.3}");
            // R_both's crossing at these sizes is off (its nu 1.63 against 4/3) and its
            // error 2.3x too small (docs/scaling.md): bounded, reported as a cross-check
            let allowed = if name == "R_both" {
                0.5..=3.0
            } else {
                0.5..=2.0
            };
            assert!(
                allowed.contains(&(sd / median)),
                "{name}: sd {sd} against median error {median}"
            );
        }
        // The amplitude exponents: honest or conservative errors, and the replicas' mean
        // at the exact 43/24 and 5/48 within 3 standard errors plus 0.05, the pair's
        // finite-size offset (the chi peaks' local gamma/nu of single long runs measured
        // 1.71 for L = 16 -> 32, 1.78 for 32 -> 64, 1.86(8) for 64 -> 128). Measured:
        // chi peak 1.749, scatter/error 0.046/0.067; chi at the P_s crossing 1.715,
        // 0.102/0.198 (the crossing's own uncertainty makes it conservative); beta/nu at
        // the crossing 0.107, 0.031/0.027.
        for ((exponent, name), exact) in
            AMPLITUDES
                .into_iter()
                .zip([43.0 / 24.0, 43.0 / 24.0, 5.0 / 48.0])
        {
            let (values, errs): (Vec<f64>, Vec<f64>) = replicas
                .iter()
                .filter_map(|p| p.amplitudes.iter().find(|e| e.observable == name))
                .map(|e| (e.value, e.value_err))
                .unzip();
            assert!(values.len() >= 10, "{name}: {} replicas", values.len());
            let m = values.iter().sum::<f64>() / values.len() as f64;
            let sd = spread_error(&values);
            let mut e = errs.clone();
            e.sort_by(f64::total_cmp);
            let median = e[e.len() / 2];
            eprintln!(
                "{exponent}, {name}: replicas' {m:.3}, scatter {sd:.3}, median error {median:.3}"
            );
            assert!(
                (0.4..=2.0).contains(&(sd / median)),
                "{name}: sd {sd} against median error {median}"
            );
            let standard_error = sd / (values.len() as f64).sqrt();
            assert!(
                (m - exact).abs() < 3.0 * standard_error + 0.05,
                "{name}: replicas' mean {m} against {exact}"
            );
        }
    }

    /// Square-lattice bond percolation, L = 24 and 48 (nu = 4/3, p_c = 1/2): every
    /// crossing within 3 errors of f_c = 1/2 (plus the offset 0.01 of a torus' P_s
    /// crossing at these sizes) and every nu within 3 errors of 4/3.
    #[test]
    fn square_lattice_pairs_give_its_nu() {
        let grid = crate::frame::thresholds::linspace(0.35, 0.65, 61);
        let group = |l: usize, frames: usize| square_group(l, frames, 40 + l as u64, &grid);
        let (small, large) = (group(24, 800), group(48, 400));
        let estimates = pair_estimates(&[&large, &small], 100, 7);
        for a in &estimates.amplitudes {
            eprintln!("{a:?}");
        }
        let pairs = estimates.nu;
        let names: Vec<&str> = pairs.iter().map(|p| p.observable.as_str()).collect();
        assert_eq!(names, ["P_s", "R_x", "R_y", "R_both", "f*_spread"]);
        for p in &pairs {
            eprintln!("{p:?}");
            assert_eq!((p.n_small, p.n_large), (576, 2304));
            assert!(p.nu_err > 0.0 && p.nu_err < 0.5, "{p:?}");
            assert!((p.nu - 4.0 / 3.0).abs() < 3.0 * p.nu_err, "{p:?}");
            if p.crossing.is_finite() {
                assert!(
                    (p.crossing - 0.5).abs() < 3.0 * p.crossing_err + 0.01,
                    "{p:?}"
                );
            }
        }
    }
}

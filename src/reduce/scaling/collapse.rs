//! Data collapse and its quality (SPEC §5).
//!
//! Quality: Houdayer & Hartmann, Phys. Rev. B 70, 014418 (2004), refining Kawashima &
//! Ito (1993). Every point j of size i, scaled to `(x_ij, y_ij, dy_ij)`, is compared
//! with a master curve built from the *other* sizes only: from each other size i' the
//! two points bracketing `x_ij` (`x_{i'k} <= x_ij <= x_{i'k+1}`) enter a weighted
//! (1/dy^2) straight-line fit, which gives the master value `Y_ij` and its variance
//! `dY_ij^2`. Then
//!
//! `S = (1 / N_over) sum_{ij in window} (y_ij - Y_ij)^2 / (dy_ij^2 + dY_ij^2)`,
//!
//! N_over being the number of points that had at least one other size bracketing them.
//! S ~ 1 for a collapse consistent with the errors. The quality's own error estimate
//! ("curvature"): along each fitted parameter, half the width of the interval where
//! `S <= S_min + 1` (Houdayer-Hartmann's convention), others held at the optimum.
//!
//! Window (which points are scored; all points may serve the master curve):
//! [`Window::SpanningBand`] (default `lo = 0.1, hi = 0.9`) scores the points whose
//! *own* P_s lies in `[lo, hi]`. Since P_s = G1(x), this is the scaling-variable window
//! `G1^{-1}(hi) <= x <= G1^{-1}(lo)`, stated without knowing f_c or nu, so it does not
//! move while the minimiser does and it carries over to the P_inf and chi collapses
//! (same size, same threshold). [`Window::ScalingVariable`] gives `x_min <= x <= x_max`
//! directly (Melchert's autoScale convention; the window then moves with f_c, nu).

use super::{ScalingError, SizeSeries, DIMENSION};
use argmin::core::{CostFunction, Error as ArgminError, Executor, State};
use argmin::solver::neldermead::NelderMead;
use serde::{Deserialize, Serialize};

/// Which points of a collapse are scored.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum Window {
    /// Points whose own P_s lies in `[lo, hi]`.
    SpanningBand {
        /// Lower P_s bound.
        lo: f64,
        /// Upper P_s bound.
        hi: f64,
    },
    /// Points whose scaling variable `x = N^{1/(d nu)} (f_t - f_c)` lies in `[x_min, x_max]`.
    ScalingVariable {
        /// Lower bound of x.
        x_min: f64,
        /// Upper bound of x.
        x_max: f64,
    },
}

impl Default for Window {
    fn default() -> Window {
        Window::SpanningBand { lo: 0.1, hi: 0.9 }
    }
}

impl Window {
    fn contains(&self, x: f64, p_s: f64) -> bool {
        match *self {
            Window::SpanningBand { lo, hi } => (lo..=hi).contains(&p_s),
            Window::ScalingVariable { x_min, x_max } => (x_min..=x_max).contains(&x),
        }
    }
}

/// Collapse parameters: `x = N^{1/(d nu)} (f_t - f_c)`, `y -> y N^{-kappa/d}`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct CollapseParams {
    /// Critical threshold.
    #[serde(deserialize_with = "super::nan_from_null")]
    pub f_c: f64,
    /// Correlation-length exponent.
    #[serde(deserialize_with = "super::nan_from_null")]
    pub nu: f64,
    /// Exponent ratio of the observable's amplitude: 0 (P_s), -beta/nu (P_inf), gamma/nu (chi).
    #[serde(deserialize_with = "super::nan_from_null")]
    pub kappa: f64,
}

/// The value of the quality function and how many points it scored.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Quality {
    /// S (NaN when no point could be scored).
    pub s: f64,
    /// Points scored (N_over).
    pub n_over: usize,
}

/// Scaled copy of one size.
struct Scaled {
    x: Vec<f64>,
    y: Vec<f64>,
    dy: Vec<f64>,
    /// `1 / dy^2`, the point's weight in the master curves of the other sizes (computed
    /// once per point instead of once per point it serves).
    weight: Vec<f64>,
}

fn scale(series: &[SizeSeries], p: CollapseParams) -> Vec<Scaled> {
    series
        .iter()
        .map(|s| {
            let bx = s.n_particles.powf(1.0 / (DIMENSION * p.nu));
            let by = s.n_particles.powf(-p.kappa / DIMENSION);
            let dy: Vec<f64> = s.dy.iter().map(|e| by * e).collect();
            Scaled {
                x: s.f_t.iter().map(|f| bx * (f - p.f_c)).collect(),
                y: s.y.iter().map(|y| by * y).collect(),
                weight: dy.iter().map(|d| 1.0 / (d * d)).collect(),
                dy,
            }
        })
        .collect()
}

/// Master value and variance at `x0` from the bracketing points of every size but `own`.
///
/// `cursors[i]` is where the search for `x0` in size i starts: the first index whose
/// x is not below the previous `x0` asked for. One size's points are scored in
/// ascending x, so each cursor only moves forward and the bracketing pairs of all the
/// points of a size are found in one walk over the others (instead of a binary search
/// per point, which was most of the fits' time). The cursor gives the same index as
/// `partition_point(|v| v < x0)` on ascending x; a smaller `x0` than before restarts it.
fn master_point(
    scaled: &[Scaled],
    own: usize,
    x0: f64,
    cursors: &mut [usize],
) -> Option<(f64, f64)> {
    let (mut k, mut kx, mut kxx, mut ky, mut kxy) = (0.0, 0.0, 0.0, 0.0, 0.0);
    let mut used = 0;
    for (i, s) in scaled.iter().enumerate() {
        if i == own || s.x.len() < 2 || x0 < s.x[0] || x0 > s.x[s.x.len() - 1] {
            continue;
        }
        let cursor = &mut cursors[i];
        if *cursor > 0 && s.x[*cursor - 1] >= x0 {
            *cursor = 0;
        }
        while *cursor < s.x.len() && s.x[*cursor] < x0 {
            *cursor += 1;
        }
        let hi = (*cursor).clamp(1, s.x.len() - 1);
        for j in [hi - 1, hi] {
            let w = s.weight[j];
            if !w.is_finite() {
                continue;
            }
            k += w;
            kx += w * s.x[j];
            kxx += w * s.x[j] * s.x[j];
            ky += w * s.y[j];
            kxy += w * s.x[j] * s.y[j];
            used += 1;
        }
    }
    if used < 2 {
        return None;
    }
    let delta = k * kxx - kx * kx;
    if delta.abs() <= f64::EPSILON * k * kxx {
        // All bracketing points at one x: the master value is their weighted mean.
        return Some((ky / k, 1.0 / k));
    }
    let y = (kxx * ky - kx * kxy) / delta + x0 * (k * kxy - kx * ky) / delta;
    let var = (kxx - 2.0 * x0 * kx + x0 * x0 * k) / delta;
    Some((y, var.max(0.0)))
}

/// Houdayer-Hartmann quality of the collapse of `series` under `p`, scoring the
/// points in `window`.
pub fn quality(series: &[SizeSeries], p: CollapseParams, window: Window) -> Quality {
    let scaled = scale(series, p);
    let mut sum = 0.0;
    let mut n_over = 0;
    let mut cursors = vec![0; scaled.len()];
    for (i, (s, orig)) in scaled.iter().zip(series).enumerate() {
        cursors.fill(0);
        for j in 0..s.x.len() {
            if !window.contains(s.x[j], orig.p_s[j]) {
                continue;
            }
            if let Some((y_master, var_master)) = master_point(&scaled, i, s.x[j], &mut cursors) {
                let var = s.dy[j] * s.dy[j] + var_master;
                if var > 0.0 && var.is_finite() {
                    let d = s.y[j] - y_master;
                    sum += d * d / var;
                    n_over += 1;
                }
            }
        }
    }
    Quality {
        s: if n_over > 0 {
            sum / n_over as f64
        } else {
            f64::NAN
        },
        n_over,
    }
}

/// Points in the window for the given parameters (the maximum N_over could be).
fn window_points(series: &[SizeSeries], p: CollapseParams, window: Window) -> usize {
    let scaled = scale(series, p);
    scaled
        .iter()
        .zip(series)
        .map(|(s, o)| {
            (0..s.x.len())
                .filter(|&j| window.contains(s.x[j], o.p_s[j]))
                .count()
        })
        .sum()
}

/// Which parameters a collapse fits; the others stay at their starting values.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Free {
    /// f_c and nu (P_s collapse, kappa fixed at 0).
    CriticalPointAndNu,
    /// kappa only (P_inf, chi at a given f_c, nu).
    AmplitudeExponent,
}

/// Result of one collapse.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct CollapseFit {
    /// Best parameters.
    pub params: CollapseParams,
    /// S at the optimum.
    #[serde(deserialize_with = "super::nan_from_null")]
    pub quality: f64,
    /// Points scored at the optimum.
    pub n_over: usize,
    /// Half-widths of `S <= S_min + 1` along f_c, nu, kappa (NaN for fixed parameters
    /// or when S never rises by 1 within the search range).
    #[serde(deserialize_with = "super::nan_from_null")]
    pub width_f_c: f64,
    /// See `width_f_c`.
    #[serde(deserialize_with = "super::nan_from_null")]
    pub width_nu: f64,
    /// See `width_f_c`.
    #[serde(deserialize_with = "super::nan_from_null")]
    pub width_kappa: f64,
}

/// A collapse is only trusted when at least this fraction of the windowed points
/// were scored (else the minimiser could "collapse" curves by pulling them apart).
const MIN_OVERLAP: f64 = 0.5;

struct Cost<'a> {
    series: &'a [SizeSeries],
    window: Window,
    start: CollapseParams,
    free: Free,
    windowed: usize,
}

impl Cost<'_> {
    fn params(&self, v: &[f64]) -> CollapseParams {
        match self.free {
            Free::CriticalPointAndNu => CollapseParams {
                f_c: v[0],
                nu: v[1],
                ..self.start
            },
            Free::AmplitudeExponent => CollapseParams {
                kappa: v[0],
                ..self.start
            },
        }
    }

    fn eval(&self, p: CollapseParams) -> f64 {
        if !(p.nu > 0.05 && p.nu < 50.0) {
            return 1e300;
        }
        let q = quality(self.series, p, self.window);
        let windowed = match self.window {
            Window::SpanningBand { .. } => self.windowed,
            Window::ScalingVariable { .. } => window_points(self.series, p, self.window),
        };
        if q.s.is_nan() || (q.n_over as f64) < MIN_OVERLAP * windowed as f64 || q.n_over < 3 {
            return 1e300;
        }
        q.s
    }
}

impl CostFunction for Cost<'_> {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, v: &Vec<f64>) -> Result<f64, ArgminError> {
        Ok(self.eval(self.params(v)))
    }
}

fn nelder_mead(cost: Cost<'_>, simplex: Vec<Vec<f64>>) -> Result<(Vec<f64>, f64), ScalingError> {
    let fail = |e: ArgminError| ScalingError::FitFailed {
        what: "Nelder-Mead",
        why: e.to_string(),
    };
    let solver = NelderMead::new(simplex)
        .with_sd_tolerance(1e-10)
        .map_err(fail)?;
    let res = Executor::new(cost, solver)
        .configure(|s| s.max_iters(600))
        .run()
        .map_err(fail)?;
    let best = res
        .state()
        .get_best_param()
        .cloned()
        .ok_or(ScalingError::FitFailed {
            what: "Nelder-Mead",
            why: "no parameters evaluated".into(),
        })?;
    Ok((best, res.state().get_best_cost()))
}

/// Fit a collapse: `start` gives the fixed parameters and the starting point, `step`
/// the initial simplex size of each free parameter (f_c, nu) or (kappa).
///
/// The start matters (S has local minima where curves barely overlap): callers pass
/// f_c from the crossings and a nu from [`scan_nu`]; bootstrap replicates start from
/// the full-data optimum.
pub fn fit(
    series: &[SizeSeries],
    window: Window,
    free: Free,
    start: CollapseParams,
    step: &[f64],
) -> Result<CollapseFit, ScalingError> {
    if series.len() < 2 {
        return Err(ScalingError::TooFewSizes {
            needed: 2,
            found: series.len(),
        });
    }
    let windowed = window_points(series, start, window);
    let cost = Cost {
        series,
        window,
        start,
        free,
        windowed,
    };
    let v0: Vec<f64> = match free {
        Free::CriticalPointAndNu => vec![start.f_c, start.nu],
        Free::AmplitudeExponent => vec![start.kappa],
    };
    let mut simplex = vec![v0.clone()];
    for (k, s) in step.iter().enumerate().take(v0.len()) {
        let mut v = v0.clone();
        v[k] += s;
        simplex.push(v);
    }
    // Two restarts from the previous optimum guard against a collapsed simplex.
    let (mut best, mut best_cost) = nelder_mead(cost, simplex)?;
    for shrink in [0.3, 0.1] {
        let mut simplex = vec![best.clone()];
        for (k, s) in step.iter().enumerate().take(v0.len()) {
            let mut v = best.clone();
            v[k] += s * shrink;
            simplex.push(v);
        }
        let cost = Cost {
            series,
            window,
            start,
            free,
            windowed,
        };
        let (b, c) = nelder_mead(cost, simplex)?;
        if c <= best_cost {
            best = b;
            best_cost = c;
        }
    }
    if best_cost >= 1e299 {
        return Err(ScalingError::FitFailed {
            what: "collapse",
            why: "the scaled curves do not overlap for any parameters tried".into(),
        });
    }
    let cost = Cost {
        series,
        window,
        start,
        free,
        windowed,
    };
    let params = cost.params(&best);
    let q = quality(series, params, window);
    Ok(CollapseFit {
        params,
        quality: q.s,
        n_over: q.n_over,
        width_f_c: f64::NAN,
        width_nu: f64::NAN,
        width_kappa: f64::NAN,
    })
}

/// [`fit`], then the quality's own error estimate: half-widths of `S <= S_min + 1`
/// along each free parameter (the others held at the optimum).
pub fn fit_with_widths(
    series: &[SizeSeries],
    window: Window,
    free: Free,
    start: CollapseParams,
    step: &[f64],
) -> Result<CollapseFit, ScalingError> {
    let mut out = fit(series, window, free, start, step)?;
    let windowed = window_points(series, out.params, window);
    let cost = Cost {
        series,
        window,
        start: out.params,
        free,
        windowed,
    };
    let best: Vec<f64> = match free {
        Free::CriticalPointAndNu => vec![out.params.f_c, out.params.nu],
        Free::AmplitudeExponent => vec![out.params.kappa],
    };
    let s0 = cost.eval(out.params);
    let width = |k: usize| -> f64 {
        let f = |d: f64| {
            let mut v = best.clone();
            v[k] += d;
            cost.eval(cost.params(&v))
        };
        let scale = step[k].abs().max(1e-12);
        let up = rise_distance(&f, s0, scale);
        let down = rise_distance(&|d| f(-d), s0, scale);
        0.5 * (up + down)
    };
    match free {
        Free::CriticalPointAndNu => {
            out.width_f_c = width(0);
            out.width_nu = width(1);
        }
        Free::AmplitudeExponent => out.width_kappa = width(0),
    }
    Ok(out)
}

/// Distance d > 0 at which `f(d)` first reaches `s0 + 1` (bracketed by doubling from
/// `scale / 64`, then bisection); NaN when it does not within `64 scale`.
fn rise_distance(f: &dyn Fn(f64) -> f64, s0: f64, scale: f64) -> f64 {
    let target = s0 + 1.0;
    let mut lo = 0.0;
    let mut hi = scale / 64.0;
    while f(hi) < target {
        lo = hi;
        hi *= 2.0;
        if hi > 64.0 * scale {
            return f64::NAN;
        }
    }
    for _ in 0..40 {
        let mid = 0.5 * (lo + hi);
        if f(mid) < target {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// Best nu on a logarithmic grid `nu_min..nu_max` (`points` values) at fixed f_c and
/// kappa: the starting point for [`fit`].
pub fn scan_nu(
    series: &[SizeSeries],
    window: Window,
    f_c: f64,
    kappa: f64,
    nu_range: (f64, f64),
    points: usize,
) -> f64 {
    let (a, b) = (nu_range.0.ln(), nu_range.1.ln());
    let cost = Cost {
        series,
        window,
        start: CollapseParams {
            f_c,
            nu: 1.0,
            kappa,
        },
        free: Free::CriticalPointAndNu,
        windowed: window_points(
            series,
            CollapseParams {
                f_c,
                nu: 1.0,
                kappa,
            },
            window,
        ),
    };
    (0..points)
        .map(|k| (a + (b - a) * k as f64 / (points.max(2) - 1) as f64).exp())
        .map(|nu| (nu, cost.eval(CollapseParams { f_c, nu, kappa })))
        .min_by(|x, y| x.1.total_cmp(&y.1))
        .map_or(1.0, |(nu, _)| nu)
}

/// Best kappa on a linear grid at fixed f_c, nu: the starting point of an amplitude fit.
pub fn scan_kappa(
    series: &[SizeSeries],
    window: Window,
    f_c: f64,
    nu: f64,
    range: (f64, f64),
    points: usize,
) -> f64 {
    let start = CollapseParams {
        f_c,
        nu,
        kappa: 0.0,
    };
    let cost = Cost {
        series,
        window,
        start,
        free: Free::AmplitudeExponent,
        windowed: window_points(series, start, window),
    };
    (0..points)
        .map(|k| range.0 + (range.1 - range.0) * k as f64 / (points.max(2) - 1) as f64)
        .map(|kappa| (kappa, cost.eval(CollapseParams { kappa, ..start })))
        .min_by(|x, y| x.1.total_cmp(&y.1))
        .map_or(0.0, |(k, _)| k)
}

/// Where the P_s curves of two sizes cross: the sign change of their difference
/// nearest to where their mean is 1/2, among thresholds where both are inside
/// `[band.0, band.1]` (outside it the difference is noise around 0 or 1). The second
/// curve is interpolated linearly on the first's grid. `None` when they do not cross.
pub fn crossing(a: &SizeSeries, b: &SizeSeries, band: (f64, f64)) -> Option<f64> {
    let mut pts: Vec<(f64, f64, f64)> = Vec::new(); // (f, diff, mean)
    for (k, &f) in a.f_t.iter().enumerate() {
        if let Some(yb) = super::interpolate(&b.f_t, &b.p_s, f) {
            let ya = a.p_s[k];
            if (band.0..=band.1).contains(&ya) && (band.0..=band.1).contains(&yb) {
                pts.push((f, ya - yb, 0.5 * (ya + yb)));
            }
        }
    }
    let mut best: Option<(f64, f64)> = None; // (|mean - 1/2|, f)
    for w in pts.windows(2) {
        let ((f1, d1, m1), (f2, d2, m2)) = (w[0], w[1]);
        if d1 == 0.0 || d1.signum() != d2.signum() {
            let t = if d1 == d2 { 0.0 } else { d1 / (d1 - d2) };
            let f = f1 + t * (f2 - f1);
            let off = (m1 + t * (m2 - m1) - 0.5).abs();
            if best.is_none_or(|(o, _)| off < o) {
                best = Some((off, f));
            }
        }
    }
    best.map(|(_, f)| f)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reduce::scaling::power_law::gaussian;
    use rand::SeedableRng;
    use rand_pcg::Pcg64;

    /// Planted P_s = G1(x) = (1 - tanh(x)) / 2 with binomial-sized Gaussian noise.
    pub(crate) fn planted_spanning(
        f_c: f64,
        nu: f64,
        sizes: &[f64],
        frames: f64,
        seed: u64,
    ) -> Vec<SizeSeries> {
        let mut rng = Pcg64::seed_from_u64(seed);
        sizes
            .iter()
            .map(|&n| {
                let f_t: Vec<f64> = (0..81).map(|k| f_c - 0.2 + 0.4 * k as f64 / 80.0).collect();
                let mut y = Vec::new();
                let mut dy = Vec::new();
                for f in &f_t {
                    let x = n.powf(1.0 / (2.0 * nu)) * (f - f_c);
                    let p = 0.5 * (1.0 - x.tanh());
                    let e = (p * (1.0 - p) / frames).sqrt().max(1.0 / frames);
                    y.push(p + e * gaussian(&mut rng));
                    dy.push(e);
                }
                SizeSeries {
                    n_particles: n,
                    f_t,
                    p_s: y.clone(),
                    y,
                    dy,
                }
            })
            .collect()
    }

    /// The master point from the walking cursors equals the one from a binary search
    /// per query, whether the queries come in ascending x (as `quality` asks them),
    /// descending, or shuffled, and for queries on grid points (ties) and off them.
    #[test]
    fn cursor_walk_brackets_like_a_binary_search_in_any_query_order() {
        let s = planted_spanning(0.3, 1.5, &[256.0, 1024.0, 4096.0, 16384.0], 1e3, 5);
        let p = CollapseParams {
            f_c: 0.31,
            nu: 1.4,
            kappa: 0.1,
        };
        let scaled = scale(&s, p);
        let binary = |own: usize, x0: f64| {
            // master_point with fresh cursors per query: the cursor starts at 0 and
            // walks to partition_point, the binary search's answer.
            let mut fresh = vec![0; scaled.len()];
            let r = master_point(&scaled, own, x0, &mut fresh);
            for (i, t) in scaled.iter().enumerate() {
                if i != own && t.x.len() >= 2 && x0 >= t.x[0] && x0 <= t.x[t.x.len() - 1] {
                    assert_eq!(fresh[i], t.x.partition_point(|&v| v < x0));
                }
            }
            r
        };
        let mut rng = Pcg64::seed_from_u64(9);
        for own in 0..scaled.len() {
            let mut queries: Vec<f64> = scaled[own].x.clone();
            queries.extend(scaled[(own + 1) % scaled.len()].x.iter().map(|x| x + 1e-3));
            queries.sort_by(f64::total_cmp);
            let ascending = queries.clone();
            let descending: Vec<f64> = queries.iter().rev().copied().collect();
            let mut shuffled = queries.clone();
            for k in (1..shuffled.len()).rev() {
                let r = (gaussian(&mut rng).abs() * 1e6) as usize % (k + 1);
                shuffled.swap(k, r);
            }
            for order in [ascending, descending, shuffled] {
                let mut cursors = vec![0; scaled.len()];
                for &x0 in &order {
                    let walked = master_point(&scaled, own, x0, &mut cursors);
                    assert_eq!(walked, binary(own, x0), "own {own} x0 {x0}");
                }
            }
        }
    }

    #[test]
    fn exact_collapse_has_zero_quality_and_wrong_nu_does_not() {
        let s = planted_spanning(0.3, 1.5, &[256.0, 1024.0, 4096.0], 1e12, 1);
        let good = quality(
            &s,
            CollapseParams {
                f_c: 0.3,
                nu: 1.5,
                kappa: 0.0,
            },
            Window::default(),
        );
        let bad = quality(
            &s,
            CollapseParams {
                f_c: 0.3,
                nu: 1.0,
                kappa: 0.0,
            },
            Window::default(),
        );
        assert!(good.n_over > 20);
        // Linear interpolation of tanh leaves a small residual; noise is ~1e-6.
        assert!(good.s < 1e-2 * bad.s, "{good:?} {bad:?}");
    }

    #[test]
    fn recovers_planted_f_c_and_nu_within_width() {
        let (f_c, nu) = (0.3, 1.5);
        let s = planted_spanning(f_c, nu, &[1024.0, 4096.0, 16384.0, 65536.0], 1e4, 2);
        let start_nu = scan_nu(&s, Window::default(), 0.29, 0.0, (0.5, 4.0), 30);
        let fit = fit_with_widths(
            &s,
            Window::default(),
            Free::CriticalPointAndNu,
            CollapseParams {
                f_c: 0.29,
                nu: start_nu,
                kappa: 0.0,
            },
            &[0.01, 0.1],
        )
        .unwrap();
        assert!(fit.quality < 3.0, "{fit:?}");
        assert!(
            (fit.params.f_c - f_c).abs() < 3.0 * fit.width_f_c.max(1e-4),
            "{fit:?}"
        );
        assert!((fit.params.nu - nu).abs() < 3.0 * fit.width_nu, "{fit:?}");
        assert!((fit.params.nu - nu).abs() < 0.05 * nu, "{fit:?}");
    }

    #[test]
    fn scaling_variable_window_recovers_planted_nu_and_amplitude() {
        let (f_c, nu) = (0.6, 1.0);
        let s = planted_spanning(f_c, nu, &[1024.0, 4096.0, 16384.0], 1e4, 4);
        let window = Window::ScalingVariable {
            x_min: -1.5,
            x_max: 1.5,
        };
        let fit = fit_with_widths(
            &s,
            window,
            Free::CriticalPointAndNu,
            CollapseParams {
                f_c: 0.61,
                nu: 1.3,
                kappa: 0.0,
            },
            &[0.01, 0.1],
        )
        .unwrap();
        assert!(
            (fit.params.nu - nu).abs() < (3.0 * fit.width_nu).min(0.05 * nu),
            "{fit:?}"
        );
        assert!(
            (fit.params.f_c - f_c).abs() < 3.0 * fit.width_f_c,
            "{fit:?}"
        );
        // Amplitude: y = N^{kappa/d} G(x) with kappa = 0.4; the fit must undo it.
        let amp: Vec<SizeSeries> = s
            .iter()
            .map(|t| {
                let a = t.n_particles.powf(0.4 / DIMENSION);
                SizeSeries {
                    y: t.y.iter().map(|v| a * (v + 0.1)).collect(),
                    dy: t.dy.iter().map(|e| a * e).collect(),
                    ..t.clone()
                }
            })
            .collect();
        let k0 = scan_kappa(&amp, Window::default(), f_c, nu, (-1.0, 1.0), 41);
        let kfit = fit_with_widths(
            &amp,
            Window::default(),
            Free::AmplitudeExponent,
            CollapseParams { f_c, nu, kappa: k0 },
            &[0.05],
        )
        .unwrap();
        assert!(
            (kfit.params.kappa - 0.4).abs() < 3.0 * kfit.width_kappa && kfit.width_kappa < 0.02,
            "{kfit:?}"
        );
    }

    #[test]
    fn crossing_of_planted_curves_is_f_c() {
        let s = planted_spanning(0.3, 1.5, &[1024.0, 4096.0], 1e12, 3);
        let f = crossing(&s[0], &s[1], (0.05, 0.95)).unwrap();
        assert!((f - 0.3).abs() < 1e-3, "{f}");
    }
}

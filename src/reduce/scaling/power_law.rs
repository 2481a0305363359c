//! The nu(rate) law (SPEC §5, paper Eq. 4 and Fig. 5):
//! `nu - nu_RP = a x^b` with the reduced rate `x = (rate - rc) / rc`, for rate > rc,
//! by weighted least squares (weights 1/nu_err^2); rc fixed (default 1e-5) or fitted.
//! Then `gamma - gamma_RP = a' x^b` with b fixed at the nu fit's value (a' linear).
//!
//! Errors two ways: from the covariance `(J^T W J)^{-1}` at the optimum (the given
//! errors taken at face value), and from a parametric bootstrap (every point redrawn
//! from a Gaussian with its error, both fits redone; a' then also carries b's
//! uncertainty). Paper: a = 0.027(4), b = 0.73(4), a' = 0.046(5).

use super::{mean_and_std, ScalingError};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;
use serde::{Deserialize, Serialize};

/// nu_RP of Jacobs & Thorpe (SPEC §6), from [`crate::reference`].
pub const NU_RP: f64 = crate::reference::rigidity_percolation::NU.0;
/// gamma_RP from hyperscaling (paper), from [`crate::reference`].
pub const GAMMA_RP: f64 = crate::reference::rigidity_percolation::GAMMA.0;

/// Exponents of one rate group, as the law uses them.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct RatePoint {
    /// Shear rate in 1/tau0.
    #[serde(deserialize_with = "super::nan_from_null")]
    pub rate: f64,
    /// nu and its error.
    #[serde(deserialize_with = "super::nan_from_null")]
    pub nu: f64,
    /// See `nu`.
    #[serde(deserialize_with = "super::nan_from_null")]
    pub nu_err: f64,
    /// gamma and its error (NaN when not measured).
    #[serde(deserialize_with = "super::nan_from_null")]
    pub gamma: f64,
    /// See `gamma`.
    #[serde(deserialize_with = "super::nan_from_null")]
    pub gamma_err: f64,
}

impl From<&super::exponents::ExponentsRow> for RatePoint {
    /// The rate, nu and gamma of one exponents.csv row.
    fn from(row: &super::exponents::ExponentsRow) -> RatePoint {
        RatePoint {
            rate: row.rate,
            nu: row.nu,
            nu_err: row.nu_err,
            gamma: row.gamma,
            gamma_err: row.gamma_err,
        }
    }
}

/// Options of the rate-law fit.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct RateLawOptions {
    /// Crossover rate rc (the starting value when `fit_rc`).
    #[serde(deserialize_with = "super::nan_from_null")]
    pub rc: f64,
    /// Fit rc too (it must stay below the smallest rate used).
    pub fit_rc: bool,
    /// Baselines.
    #[serde(deserialize_with = "super::nan_from_null")]
    pub nu_rp: f64,
    /// See `nu_rp`.
    #[serde(deserialize_with = "super::nan_from_null")]
    pub gamma_rp: f64,
    /// Parametric bootstrap replicates.
    pub bootstrap: usize,
    /// Seed of the bootstrap.
    pub seed: u64,
}

impl Default for RateLawOptions {
    fn default() -> RateLawOptions {
        RateLawOptions {
            rc: 1e-5,
            fit_rc: false,
            nu_rp: NU_RP,
            gamma_rp: GAMMA_RP,
            bootstrap: 1000,
            seed: 1,
        }
    }
}

/// The fitted law: what `rate_law.json` holds ([`crate::output::rate_law_json`]).
/// Keys missing from a file read back take [`RateLaw::default`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct RateLaw {
    /// Amplitude a of nu - nu_RP.
    #[serde(deserialize_with = "super::nan_from_null")]
    pub a: f64,
    /// Error of a from the covariance.
    #[serde(deserialize_with = "super::nan_from_null")]
    pub a_err: f64,
    /// Exponent b.
    #[serde(deserialize_with = "super::nan_from_null")]
    pub b: f64,
    /// Error of b from the covariance.
    #[serde(deserialize_with = "super::nan_from_null")]
    pub b_err: f64,
    /// Amplitude a' of gamma - gamma_RP (b fixed); NaN with no gamma points.
    #[serde(deserialize_with = "super::nan_from_null", alias = "a'")]
    pub a_prime: f64,
    /// Error of a' from the covariance at fixed b.
    #[serde(deserialize_with = "super::nan_from_null", alias = "a'_err")]
    pub a_prime_err: f64,
    /// Bootstrap errors of a, b, a' (a' including b's uncertainty).
    #[serde(deserialize_with = "super::nan_from_null")]
    pub a_err_bootstrap: f64,
    /// See `a_err_bootstrap`.
    #[serde(deserialize_with = "super::nan_from_null")]
    pub b_err_bootstrap: f64,
    /// See `a_err_bootstrap`.
    #[serde(deserialize_with = "super::nan_from_null")]
    pub a_prime_err_bootstrap: f64,
    /// Crossover rate used (fitted or fixed).
    #[serde(deserialize_with = "super::nan_from_null")]
    pub rc: f64,
    /// Its error (0 when fixed).
    #[serde(deserialize_with = "super::nan_from_null")]
    pub rc_err: f64,
    /// Whether rc was fitted.
    pub rc_fitted: bool,
    /// Baselines used.
    #[serde(deserialize_with = "super::nan_from_null")]
    pub nu_rp: f64,
    /// See `nu_rp`.
    #[serde(deserialize_with = "super::nan_from_null")]
    pub gamma_rp: f64,
    /// chi^2 per degree of freedom of the nu fit and of the gamma fit.
    #[serde(deserialize_with = "super::nan_from_null")]
    pub chi2_per_dof: f64,
    /// See `chi2_per_dof`.
    #[serde(deserialize_with = "super::nan_from_null")]
    pub chi2_per_dof_gamma: f64,
    /// eta implied by the two laws, 2 - a'/a (paper: 0.30).
    #[serde(deserialize_with = "super::nan_from_null")]
    pub eta_implied: f64,
    /// Bootstrap replicates done.
    pub bootstrap_replicates: usize,
    /// Covariance of a and b from `(J^T W J)^{-1}`, and their correlation: a and b of a
    /// power law through few points are strongly anticorrelated, so a joint test, not
    /// two separate sigmas, says whether another law agrees.
    #[serde(deserialize_with = "super::nan_from_null")]
    pub cov_ab: f64,
    /// See `cov_ab`.
    #[serde(deserialize_with = "super::nan_from_null")]
    pub corr_ab: f64,
    /// chi^2 of the nu fit and its degrees of freedom (points - parameters).
    #[serde(deserialize_with = "super::nan_from_null")]
    pub chi2: f64,
    /// See `chi2`.
    pub dof: usize,
    /// The paper's law (a = 0.027, b = 0.73, rc = 1e-5, our baseline) against our nu
    /// points: chi^2 over every point (no parameter fitted: dof = points) and the
    /// probability of a chi^2 at least this large if it were true.
    #[serde(deserialize_with = "super::nan_from_null")]
    pub paper_chi2: f64,
    /// See `paper_chi2`.
    #[serde(deserialize_with = "super::nan_from_null")]
    pub paper_p_value: f64,
    /// The joint test of the paper's (a, b) against our fit: delta chi^2 = chi^2(paper)
    /// - chi^2(best), which is chi^2 with 2 degrees of freedom (3 with rc fitted) when
    ///   our errors are right (outside the 68% joint region of (a, b) above 2.30, the 95%
    ///   above 5.99), and its p-value.
    #[serde(deserialize_with = "super::nan_from_null")]
    pub paper_delta_chi2: f64,
    /// See `paper_delta_chi2`.
    #[serde(deserialize_with = "super::nan_from_null")]
    pub paper_delta_p_value: f64,
    /// The paper's gamma law (a' = 0.046, b = 0.73) against our gamma points: chi^2
    /// (dof = gamma points) and its p-value.
    #[serde(deserialize_with = "super::nan_from_null")]
    pub paper_chi2_gamma: f64,
    /// See `paper_chi2_gamma`.
    #[serde(deserialize_with = "super::nan_from_null")]
    pub paper_p_value_gamma: f64,
    /// The law with its baseline free, nu = nu0 + a x^b (at least 4 points): does the
    /// data itself fix nu0 = nu_RP? Values and covariance errors; NaN when not fitted.
    #[serde(deserialize_with = "super::nan_from_null")]
    pub nu0_free: f64,
    /// See `nu0_free`.
    #[serde(deserialize_with = "super::nan_from_null")]
    pub nu0_free_err: f64,
    /// See `nu0_free`.
    #[serde(deserialize_with = "super::nan_from_null")]
    pub a_free: f64,
    /// See `nu0_free`.
    #[serde(deserialize_with = "super::nan_from_null")]
    pub a_free_err: f64,
    /// See `nu0_free`.
    #[serde(deserialize_with = "super::nan_from_null")]
    pub b_free: f64,
    /// See `nu0_free`.
    #[serde(deserialize_with = "super::nan_from_null")]
    pub b_free_err: f64,
    /// chi^2 per degree of freedom of the free-baseline fit.
    #[serde(deserialize_with = "super::nan_from_null")]
    pub chi2_per_dof_free: f64,
    /// The points used (rate > rc, finite nu with positive error).
    pub points: Vec<RatePoint>,
}

impl Default for RateLaw {
    /// Nothing known (NaN), the RP baselines, no points.
    fn default() -> RateLaw {
        let nan = f64::NAN;
        RateLaw {
            a: nan,
            a_err: nan,
            b: nan,
            b_err: nan,
            a_prime: nan,
            a_prime_err: nan,
            a_err_bootstrap: nan,
            b_err_bootstrap: nan,
            a_prime_err_bootstrap: nan,
            rc: nan,
            rc_err: nan,
            rc_fitted: false,
            nu_rp: NU_RP,
            gamma_rp: GAMMA_RP,
            chi2_per_dof: nan,
            chi2_per_dof_gamma: nan,
            eta_implied: nan,
            bootstrap_replicates: 0,
            cov_ab: nan,
            corr_ab: nan,
            chi2: nan,
            dof: 0,
            paper_chi2: nan,
            paper_p_value: nan,
            paper_delta_chi2: nan,
            paper_delta_p_value: nan,
            paper_chi2_gamma: nan,
            paper_p_value_gamma: nan,
            nu0_free: nan,
            nu0_free_err: nan,
            a_free: nan,
            a_free_err: nan,
            b_free: nan,
            b_free_err: nan,
            chi2_per_dof_free: nan,
            points: Vec::new(),
        }
    }
}

pub(super) fn reduced(rate: f64, rc: f64) -> f64 {
    (rate - rc) / rc
}

/// Best a for fixed b, rc (linear least squares) and the chi^2.
fn profile_a(pts: &[(f64, f64, f64)], b: f64, rc: f64) -> (f64, f64) {
    let (mut num, mut den) = (0.0, 0.0);
    for &(rate, y, e) in pts {
        let w = 1.0 / (e * e);
        let xb = reduced(rate, rc).powf(b);
        num += w * y * xb;
        den += w * xb * xb;
    }
    let a = if den > 0.0 { num / den } else { f64::NAN };
    let chi2 = pts
        .iter()
        .map(|&(rate, y, e)| ((y - a * reduced(rate, rc).powf(b)) / e).powi(2))
        .sum::<f64>();
    (a, chi2)
}

/// Golden-section minimum of `f` on `[lo, hi]`.
pub(super) fn golden(f: &dyn Fn(f64) -> f64, mut lo: f64, mut hi: f64) -> f64 {
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let mut c = hi - g * (hi - lo);
    let mut d = lo + g * (hi - lo);
    let (mut fc, mut fd) = (f(c), f(d));
    for _ in 0..200 {
        if fc < fd {
            hi = d;
            d = c;
            fd = fc;
            c = hi - g * (hi - lo);
            fc = f(c);
        } else {
            lo = c;
            c = d;
            fc = fd;
            d = lo + g * (hi - lo);
            fd = f(d);
        }
        if (hi - lo).abs() < 1e-12 * (1.0 + lo.abs()) {
            break;
        }
    }
    0.5 * (lo + hi)
}

/// Minimum of `f` over `grid` (ascending), refined by golden section between the
/// grid neighbours of the best grid point.
pub(super) fn grid_then_golden(f: &dyn Fn(f64) -> f64, grid: &[f64]) -> f64 {
    let k = (0..grid.len())
        .min_by(|&i, &j| f(grid[i]).total_cmp(&f(grid[j])))
        .unwrap_or(0);
    golden(
        f,
        grid[k.saturating_sub(1)],
        grid[(k + 1).min(grid.len() - 1)],
    )
}

/// Best b on [0.01, 5] (grid, then golden section) at fixed rc.
fn best_b(pts: &[(f64, f64, f64)], rc: f64) -> f64 {
    let grid: Vec<f64> = (0..=100).map(|k| 0.01 + 4.99 * k as f64 / 100.0).collect();
    grid_then_golden(&|b| profile_a(pts, b, rc).1, &grid)
}

/// (a, b, rc) minimising chi^2; rc on a log scale below `0.999 min rate` when fitted.
fn fit_params(pts: &[(f64, f64, f64)], rc0: f64, fit_rc: bool) -> (f64, f64, f64) {
    let rc = if fit_rc {
        let r_max = 0.999 * pts.iter().map(|p| p.0).fold(f64::INFINITY, f64::min);
        let chi = |lrc: f64| {
            let rc = lrc.exp();
            profile_a(pts, best_b(pts, rc), rc).1
        };
        let (lo, hi) = ((r_max * 1e-3).ln(), r_max.ln());
        let grid: Vec<f64> = (0..=40).map(|k| lo + (hi - lo) * k as f64 / 40.0).collect();
        grid_then_golden(&chi, &grid).exp()
    } else {
        rc0
    };
    let b = best_b(pts, rc);
    (profile_a(pts, b, rc).0, b, rc)
}

/// Inverse of a small symmetric positive matrix (Gauss-Jordan); None when singular.
pub(super) fn invert(m: &[Vec<f64>]) -> Option<Vec<Vec<f64>>> {
    let n = m.len();
    let mut a: Vec<Vec<f64>> = m.to_vec();
    let mut inv: Vec<Vec<f64>> = (0..n)
        .map(|i| (0..n).map(|j| (i == j) as u8 as f64).collect())
        .collect();
    for c in 0..n {
        let p = (c..n).max_by(|&i, &j| a[i][c].abs().total_cmp(&a[j][c].abs()))?;
        if a[p][c].abs() < 1e-300 {
            return None;
        }
        a.swap(c, p);
        inv.swap(c, p);
        let d = a[c][c];
        for j in 0..n {
            a[c][j] /= d;
            inv[c][j] /= d;
        }
        for r in 0..n {
            if r != c {
                let f = a[r][c];
                for j in 0..n {
                    a[r][j] -= f * a[c][j];
                    inv[r][j] -= f * inv[c][j];
                }
            }
        }
    }
    Some(inv)
}

/// Covariance (J^T W J)^{-1} of (a, b[, rc]) for the model a x^b.
fn covariance(
    pts: &[(f64, f64, f64)],
    a: f64,
    b: f64,
    rc: f64,
    fit_rc: bool,
) -> Option<Vec<Vec<f64>>> {
    let np = if fit_rc { 3 } else { 2 };
    let mut jtj = vec![vec![0.0; np]; np];
    for &(rate, _, e) in pts {
        let x = reduced(rate, rc);
        let xb = x.powf(b);
        let mut g = vec![xb, a * xb * x.ln()];
        if fit_rc {
            g.push(a * b * x.powf(b - 1.0) * (-rate / (rc * rc)));
        }
        let w = 1.0 / (e * e);
        for i in 0..np {
            for j in 0..np {
                jtj[i][j] += w * g[i] * g[j];
            }
        }
    }
    invert(&jtj)
}

/// chi^2 of the law a x^b (rc fixed) against `pts`.
fn chi2_of(pts: &[(f64, f64, f64)], a: f64, b: f64, rc: f64) -> f64 {
    pts.iter()
        .map(|&(rate, y, e)| ((y - a * reduced(rate, rc).powf(b)) / e).powi(2))
        .sum()
}

/// The law with a free baseline, y = c + a x^b, where y = nu - nu_RP: (c, a) by linear
/// least squares at each b, b by profile; returns (c, a, b, chi^2, covariance of
/// (c, a, b)). Needs at least 4 points.
fn fit_free_baseline(pts: &[(f64, f64, f64)], rc: f64) -> Option<([f64; 3], f64, Vec<Vec<f64>>)> {
    if pts.len() < 4 {
        return None;
    }
    let linear = |b: f64| weighted_line(pts, |rate| reduced(rate, rc).powf(b), 1e-300);
    let grid: Vec<f64> = (0..=100).map(|k| 0.01 + 4.99 * k as f64 / 100.0).collect();
    let b = grid_then_golden(&|b| linear(b).map_or(f64::INFINITY, |l| l.2), &grid);
    let (c, a, chi2) = linear(b)?;
    let mut jtj = vec![vec![0.0; 3]; 3];
    for &(rate, _, e) in pts {
        let x = reduced(rate, rc);
        let xb = x.powf(b);
        let g = [1.0, xb, a * xb * x.ln()];
        let w = 1.0 / (e * e);
        for i in 0..3 {
            for j in 0..3 {
                jtj[i][j] += w * g[i] * g[j];
            }
        }
    }
    Some(([c, a, b], chi2, invert(&jtj)?))
}

/// The weighted least-squares line `y = c + a u(rate)` through `(rate, y, error)`
/// points (weights 1/error^2), by its normal equations: `(c, a, chi^2)`; None when
/// the determinant is at most `singular` (u constant over the points).
pub(super) fn weighted_line(
    pts: &[(f64, f64, f64)],
    u: impl Fn(f64) -> f64,
    singular: f64,
) -> Option<(f64, f64, f64)> {
    let (mut s, mut su, mut suu, mut sy, mut suy) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for &(rate, y, e) in pts {
        let (w, u) = (1.0 / (e * e), u(rate));
        s += w;
        su += w * u;
        suu += w * u * u;
        sy += w * y;
        suy += w * u * y;
    }
    let det = s * suu - su * su;
    if det.abs() <= singular {
        return None;
    }
    let a = (s * suy - su * sy) / det;
    let c = (suu * sy - su * suy) / det;
    let chi2 = pts
        .iter()
        .map(|&(rate, y, e)| ((y - c - a * u(rate)) / e).powi(2))
        .sum();
    Some((c, a, chi2))
}

/// P(X >= x) for X chi^2-distributed with `dof` degrees of freedom: the regularised
/// upper incomplete gamma function Q(dof/2, x/2), by its series below s + 1 and its
/// continued fraction (Lentz) above (Numerical Recipes, 6.2).
pub fn chi2_survival(x: f64, dof: usize) -> f64 {
    if !(x.is_finite() && x >= 0.0) || dof == 0 {
        return f64::NAN;
    }
    let s = dof as f64 / 2.0;
    let z = x / 2.0;
    if z == 0.0 {
        return 1.0;
    }
    let ln_prefix = s * z.ln() - z - ln_gamma(s);
    if z < s + 1.0 {
        // lower series: P = e^-z z^s / Gamma(s+1) sum z^n / ((s+1)...(s+n))
        let (mut term, mut sum, mut k) = (1.0 / s, 1.0 / s, s);
        for _ in 0..1000 {
            k += 1.0;
            term *= z / k;
            sum += term;
            if term.abs() < sum.abs() * 1e-16 {
                break;
            }
        }
        (1.0 - sum * ln_prefix.exp()).max(0.0)
    } else {
        let tiny = 1e-300;
        let mut b = z + 1.0 - s;
        let mut c = 1.0 / tiny;
        let mut d = 1.0 / b;
        let mut h = d;
        for i in 1..1000 {
            let an = -(i as f64) * (i as f64 - s);
            b += 2.0;
            d = an * d + b;
            if d.abs() < tiny {
                d = tiny;
            }
            c = b + an / c;
            if c.abs() < tiny {
                c = tiny;
            }
            d = 1.0 / d;
            let delta = d * c;
            h *= delta;
            if (delta - 1.0).abs() < 1e-16 {
                break;
            }
        }
        (ln_prefix.exp() * h).min(1.0)
    }
}

/// ln Gamma(x) for x > 0 (Lanczos, g = 7, 9 terms: ~1e-15 relative).
fn ln_gamma(x: f64) -> f64 {
    const G: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if x < 0.5 {
        // reflection
        let pi = std::f64::consts::PI;
        return (pi / (pi * x).sin()).ln() - ln_gamma(1.0 - x);
    }
    let x = x - 1.0;
    let mut a = G[0];
    let t = x + 7.5;
    for (i, g) in G.iter().enumerate().skip(1) {
        a += g / (x + i as f64);
    }
    0.5 * (2.0 * std::f64::consts::PI).ln() + (x + 0.5) * t.ln() - t + a.ln()
}

/// a' at fixed b, rc: (a', its covariance error, chi^2).
fn fit_a_prime(pts: &[(f64, f64, f64)], b: f64, rc: f64) -> (f64, f64, f64) {
    let (a, chi2) = profile_a(pts, b, rc);
    let den: f64 = pts
        .iter()
        .map(|&(r, _, e)| reduced(r, rc).powf(2.0 * b) / (e * e))
        .sum();
    (a, (1.0 / den).sqrt(), chi2)
}

/// Reduced points of the law, `(rate, value - baseline, error)`.
type LawPoints = Vec<(f64, f64, f64)>;

/// The points the law is fitted on (rate > rc, finite nu with an error), and their nu
/// and gamma (where gamma has an error) reduced by the RP baselines.
fn law_points(
    points: &[RatePoint],
    opts: &RateLawOptions,
) -> Result<(Vec<RatePoint>, LawPoints, LawPoints), ScalingError> {
    let used: Vec<RatePoint> = points
        .iter()
        .copied()
        .filter(|p| p.rate > opts.rc && p.nu.is_finite() && p.nu_err > 0.0)
        .collect();
    let needed = if opts.fit_rc { 4 } else { 3 };
    if used.len() < needed {
        return Err(ScalingError::FitFailed {
            what: "rate law",
            why: format!(
                "{} rates above rc with nu errors, {needed} needed",
                used.len()
            ),
        });
    }
    let nu_pts: LawPoints = used
        .iter()
        .map(|p| (p.rate, p.nu - opts.nu_rp, p.nu_err))
        .collect();
    let gamma_pts: LawPoints = used
        .iter()
        .filter(|p| p.gamma.is_finite() && p.gamma_err > 0.0)
        .map(|p| (p.rate, p.gamma - opts.gamma_rp, p.gamma_err))
        .collect();
    Ok((used, nu_pts, gamma_pts))
}

/// The parametric bootstrap of the law: each point redrawn from a normal of its error,
/// refitted; the replicates' a, b and a'.
fn bootstrap_law(
    nu_pts: &[(f64, f64, f64)],
    gamma_pts: &[(f64, f64, f64)],
    opts: &RateLawOptions,
) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let mut rng = Pcg64::seed_from_u64(opts.seed);
    let mut boots = (Vec::new(), Vec::new(), Vec::new());
    for _ in 0..opts.bootstrap {
        let redraw = |pts: &[(f64, f64, f64)], rng: &mut Pcg64| -> Vec<(f64, f64, f64)> {
            pts.iter()
                .map(|&(r, y, e)| (r, y + e * gaussian(rng), e))
                .collect()
        };
        let nu_r = redraw(nu_pts, &mut rng);
        let (ab, bb, rcb) = fit_params(&nu_r, opts.rc, opts.fit_rc);
        boots.0.push(ab);
        boots.1.push(bb);
        if !gamma_pts.is_empty() {
            let g_r = redraw(gamma_pts, &mut rng);
            boots.2.push(fit_a_prime(&g_r, bb, rcb).0);
        }
    }
    boots
}

/// Fit the nu(rate) and gamma(rate) laws on the points with rate > `opts.rc` and
/// finite nu, nu_err > 0: at least three (four when rc is fitted). A fitted rc ranges
/// over `(1e-3, 0.999) x` the smallest rate used.
pub fn fit_rate_law(points: &[RatePoint], opts: &RateLawOptions) -> Result<RateLaw, ScalingError> {
    let (used, nu_pts, gamma_pts) = law_points(points, opts)?;
    let (a, b, rc) = fit_params(&nu_pts, opts.rc, opts.fit_rc);
    let chi2 = profile_a(&nu_pts, b, rc).1;
    let np = if opts.fit_rc { 3.0 } else { 2.0 };
    let cov = covariance(&nu_pts, a, b, rc, opts.fit_rc);
    let se = |i: usize| cov.as_ref().map_or(f64::NAN, |c| c[i][i].max(0.0).sqrt());
    let (a_prime, a_prime_err, chi2_g) = if gamma_pts.is_empty() {
        (f64::NAN, f64::NAN, f64::NAN)
    } else {
        fit_a_prime(&gamma_pts, b, rc)
    };

    let boots = bootstrap_law(&nu_pts, &gamma_pts, opts);
    let dof = nu_pts.len().saturating_sub(np as usize);
    let cov_ab = cov.as_ref().map_or(f64::NAN, |c| c[0][1]);
    // the paper's law at its rc (1e-5, our default) and our baselines
    let (pa, pb, pa_prime) = (
        crate::reference::paper::A,
        crate::reference::paper::B,
        crate::reference::paper::A_PRIME,
    );
    let prc = crate::reference::paper::RC;
    let paper_chi2 = chi2_of(&nu_pts, pa, pb, prc);
    let paper_delta = (paper_chi2 - chi2).max(0.0);
    let paper_chi2_gamma = if gamma_pts.is_empty() {
        f64::NAN
    } else {
        chi2_of(&gamma_pts, pa_prime, pb, prc)
    };
    let free = fit_free_baseline(&nu_pts, rc);
    let free_se = |i: usize| {
        free.as_ref()
            .map_or(f64::NAN, |f| f.2[i][i].max(0.0).sqrt())
    };
    Ok(RateLaw {
        cov_ab,
        corr_ab: cov_ab / (se(0) * se(1)),
        chi2,
        dof,
        paper_chi2,
        paper_p_value: chi2_survival(paper_chi2, nu_pts.len()),
        paper_delta_chi2: paper_delta,
        paper_delta_p_value: chi2_survival(paper_delta, np as usize),
        paper_chi2_gamma,
        paper_p_value_gamma: chi2_survival(paper_chi2_gamma, gamma_pts.len()),
        nu0_free: free.as_ref().map_or(f64::NAN, |f| opts.nu_rp + f.0[0]),
        nu0_free_err: free_se(0),
        a_free: free.as_ref().map_or(f64::NAN, |f| f.0[1]),
        a_free_err: free_se(1),
        b_free: free.as_ref().map_or(f64::NAN, |f| f.0[2]),
        b_free_err: free_se(2),
        chi2_per_dof_free: free
            .as_ref()
            .map_or(f64::NAN, |f| f.1 / (nu_pts.len() as f64 - 3.0).max(1.0)),
        a,
        a_err: se(0),
        b,
        b_err: se(1),
        a_prime,
        a_prime_err,
        a_err_bootstrap: mean_and_std(&boots.0).1,
        b_err_bootstrap: mean_and_std(&boots.1).1,
        a_prime_err_bootstrap: mean_and_std(&boots.2).1,
        rc,
        rc_err: if opts.fit_rc { se(2) } else { 0.0 },
        rc_fitted: opts.fit_rc,
        nu_rp: opts.nu_rp,
        gamma_rp: opts.gamma_rp,
        chi2_per_dof: chi2 / (nu_pts.len() as f64 - np).max(1.0),
        chi2_per_dof_gamma: chi2_g / (gamma_pts.len() as f64 - 1.0).max(1.0),
        eta_implied: 2.0 - a_prime / a,
        bootstrap_replicates: opts.bootstrap,
        points: used,
    })
}

/// Standard normal deviate (Box-Muller).
pub(crate) fn gaussian(rng: &mut impl Rng) -> f64 {
    let u1: f64 = 1.0 - rng.random::<f64>();
    let u2: f64 = rng.random::<f64>();
    (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn planted(
        a: f64,
        b: f64,
        a_prime: f64,
        rc: f64,
        rates: &[f64],
        err: f64,
        seed: u64,
    ) -> Vec<RatePoint> {
        let mut rng = Pcg64::seed_from_u64(seed);
        rates
            .iter()
            .map(|&rate| {
                let x = (rate - rc) / rc;
                RatePoint {
                    rate,
                    nu: NU_RP + a * x.powf(b) + err * gaussian(&mut rng),
                    nu_err: err,
                    gamma: GAMMA_RP + a_prime * x.powf(b) + err * gaussian(&mut rng),
                    gamma_err: err,
                }
            })
            .collect()
    }

    const PAPER_RATES: [f64; 11] = [
        1e-6, 2e-6, 5e-6, 1e-5, 2e-5, 5e-5, 1e-4, 2e-4, 4e-4, 5e-4, 1e-3,
    ];

    #[test]
    fn chi2_survival_matches_tabulated_values() {
        // 95% points of the chi^2 table, and closed forms: e^{-x/2} for 2 dof,
        // e^{-x/2} (1 + x/2) for 4 dof, erfc(sqrt(x/2)) for 1 dof
        for (x, k, p) in [
            (3.841_458_820_694_124, 1, 0.05),
            (5.991_464_547_107_979, 2, 0.05),
            (9.487_729_036_781_154, 4, 0.05),
            (2.0, 2, (-1.0f64).exp()),
            (1.0, 1, 0.317_310_507_862_914_1),
            (51.0, 4, (-25.5f64).exp() * 26.5),
            // 3 dof: erfc(sqrt(x/2)) + sqrt(2x/pi) e^{-x/2}, below and above s + 1
            (0.3, 3, 0.960_028_480_306_877_5),
            (12.0, 3, 0.007_383_160_505_359_771),
            (0.0, 3, 1.0),
        ] {
            let q = chi2_survival(x, k);
            assert!(
                (q - p).abs() <= 1e-9 * p.max(1e-3),
                "Q({x}, {k}) = {q}, expected {p}"
            );
        }
        assert!(chi2_survival(f64::NAN, 2).is_nan());
    }

    /// On points planted on the paper's law (Gaussian errors), the paper's law passes
    /// the absolute and the joint test, a and b come out anticorrelated, and the free
    /// baseline finds nu_RP; on points of another law with the same errors it fails.
    #[test]
    fn the_papers_law_is_tested_jointly_and_the_baseline_can_be_freed() {
        let rates = [2e-5, 5e-5, 1e-4, 2e-4, 4e-4, 1e-3];
        let mut p_values = Vec::new();
        let mut deltas = Vec::new();
        for seed in 0..40 {
            let pts = planted(0.027, 0.73, 0.046, 1e-5, &rates, 0.01, seed);
            let law = fit_rate_law(
                &pts,
                &RateLawOptions {
                    bootstrap: 0,
                    ..Default::default()
                },
            )
            .unwrap();
            assert_eq!(law.dof, 4);
            assert!(law.corr_ab < -0.9, "corr {}", law.corr_ab);
            assert!((law.cov_ab / (law.a_err * law.b_err) - law.corr_ab).abs() < 1e-12);
            p_values.push(law.paper_p_value);
            deltas.push(law.paper_delta_chi2);
            assert!(law.paper_chi2 >= law.chi2);
            assert!(
                (law.nu0_free - NU_RP).abs() < 4.0 * law.nu0_free_err,
                "nu0 {} ± {}",
                law.nu0_free,
                law.nu0_free_err
            );
        }
        // a true law: p-values spread over (0, 1) (mean 1/2), delta chi^2 averages 2 (2 dof)
        let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
        assert!(
            (mean(&p_values) - 0.5).abs() < 0.15,
            "mean p {}",
            mean(&p_values)
        );
        assert!(
            (mean(&deltas) - 2.0).abs() < 1.0,
            "mean delta chi2 {}",
            mean(&deltas)
        );
        // another law, exactly (no noise): the paper's is refused, ours fits exactly
        let pts = planted(0.06, 0.6, 0.1, 1e-5, &rates, 0.0, 1)
            .into_iter()
            .map(|p| RatePoint {
                nu_err: 0.01,
                gamma_err: 0.01,
                ..p
            })
            .collect::<Vec<_>>();
        let law = fit_rate_law(
            &pts,
            &RateLawOptions {
                bootstrap: 0,
                ..Default::default()
            },
        )
        .unwrap();
        assert!(law.chi2 < 1e-6, "chi2 {}", law.chi2);
        assert!(law.paper_p_value < 1e-6 && law.paper_delta_p_value < 1e-6);
        assert!(law.paper_p_value_gamma < 1e-6);
        assert!(
            (law.a_free - 0.06).abs() < 1e-4 && (law.b_free - 0.6).abs() < 1e-3,
            "{} {}",
            law.a_free,
            law.b_free
        );
        assert!((law.nu0_free - NU_RP).abs() < 1e-4);
    }

    #[test]
    fn recovers_planted_law_with_rc_fixed() {
        let mut pulls = Vec::new();
        for seed in 0..20 {
            let pts = planted(0.027, 0.73, 0.046, 1e-5, &PAPER_RATES, 0.01, seed);
            let law = fit_rate_law(
                &pts,
                &RateLawOptions {
                    bootstrap: 200,
                    seed,
                    ..Default::default()
                },
            )
            .unwrap();
            assert_eq!(law.points.len(), 7, "rates <= rc are not used");
            for (v, e, want) in [
                (law.a, law.a_err, 0.027),
                (law.b, law.b_err, 0.73),
                (law.a_prime, law.a_prime_err_bootstrap, 0.046),
            ] {
                assert!(
                    (v - want).abs() < 4.0 * e,
                    "seed {seed}: {v} +- {e} vs {want}"
                );
                pulls.push((v - want) / e);
            }
            assert!(
                (law.a_err_bootstrap / law.a_err - 1.0).abs() < 0.5,
                "{law:?}"
            );
        }
        // The covariance errors are honest: the pulls have unit spread, not much less.
        let (_, sd) = mean_and_std(&pulls);
        assert!(sd > 0.6 && sd < 1.5, "pull spread {sd}");
    }

    #[test]
    fn fits_rc_when_asked() {
        let rates: Vec<f64> = (0..20).map(|k| 3e-5 * 1.3f64.powi(k)).collect();
        let pts = planted(0.05, 0.6, 0.08, 2e-5, &rates, 0.002, 3);
        let law = fit_rate_law(
            &pts,
            &RateLawOptions {
                fit_rc: true,
                bootstrap: 50,
                ..Default::default()
            },
        )
        .unwrap();
        assert!((law.rc - 2e-5).abs() < 4.0 * law.rc_err, "{law:?}");
        assert!((law.b - 0.6).abs() < 4.0 * law.b_err, "{law:?}");
    }

    #[test]
    fn rate_law_json_has_the_documented_keys() {
        let pts = planted(0.027, 0.73, 0.046, 1e-5, &PAPER_RATES, 0.01, 9);
        let law = fit_rate_law(
            &pts,
            &RateLawOptions {
                bootstrap: 20,
                ..Default::default()
            },
        )
        .unwrap();
        let json: serde_json::Value = serde_json::to_value(&law).unwrap();
        for key in [
            "a",
            "a_err",
            "b",
            "b_err",
            "a_prime",
            "a_prime_err",
            "rc",
            "nu_rp",
            "gamma_rp",
            "points",
        ] {
            assert!(json.get(key).is_some(), "rate_law.json lacks {key}");
        }
        assert_eq!(json["nu_rp"], 1.21);
        let back: RateLaw = serde_json::from_value(json).unwrap();
        assert_eq!(back, law);
    }

    #[test]
    fn too_few_rates_is_an_error() {
        let pts = planted(0.027, 0.73, 0.046, 1e-5, &[1e-6, 2e-5, 5e-5], 0.01, 0);
        assert!(fit_rate_law(&pts, &RateLawOptions::default()).is_err());
    }
}

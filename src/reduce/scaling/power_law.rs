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
            points: Vec::new(),
        }
    }
}

fn reduced(rate: f64, rc: f64) -> f64 {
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
fn golden(f: &dyn Fn(f64) -> f64, mut lo: f64, mut hi: f64) -> f64 {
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
fn grid_then_golden(f: &dyn Fn(f64) -> f64, grid: &[f64]) -> f64 {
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
fn invert(m: &[Vec<f64>]) -> Option<Vec<Vec<f64>>> {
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

/// a' at fixed b, rc: (a', its covariance error, chi^2).
fn fit_a_prime(pts: &[(f64, f64, f64)], b: f64, rc: f64) -> (f64, f64, f64) {
    let (a, chi2) = profile_a(pts, b, rc);
    let den: f64 = pts
        .iter()
        .map(|&(r, _, e)| reduced(r, rc).powf(2.0 * b) / (e * e))
        .sum();
    (a, (1.0 / den).sqrt(), chi2)
}

/// Fit the nu(rate) and gamma(rate) laws on the points with rate > `opts.rc` and
/// finite nu, nu_err > 0: at least three (four when rc is fitted). A fitted rc ranges
/// over `(1e-3, 0.999) x` the smallest rate used.
pub fn fit_rate_law(points: &[RatePoint], opts: &RateLawOptions) -> Result<RateLaw, ScalingError> {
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
    let nu_pts: Vec<(f64, f64, f64)> = used
        .iter()
        .map(|p| (p.rate, p.nu - opts.nu_rp, p.nu_err))
        .collect();
    let gamma_pts: Vec<(f64, f64, f64)> = used
        .iter()
        .filter(|p| p.gamma.is_finite() && p.gamma_err > 0.0)
        .map(|p| (p.rate, p.gamma - opts.gamma_rp, p.gamma_err))
        .collect();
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

    let mut rng = Pcg64::seed_from_u64(opts.seed);
    let mut boots = (Vec::new(), Vec::new(), Vec::new());
    for _ in 0..opts.bootstrap {
        let redraw = |pts: &[(f64, f64, f64)], rng: &mut Pcg64| -> Vec<(f64, f64, f64)> {
            pts.iter()
                .map(|&(r, y, e)| (r, y + e * gaussian(rng), e))
                .collect()
        };
        let nu_r = redraw(&nu_pts, &mut rng);
        let (ab, bb, rcb) = fit_params(&nu_r, opts.rc, opts.fit_rc);
        boots.0.push(ab);
        boots.1.push(bb);
        if !gamma_pts.is_empty() {
            let g_r = redraw(&gamma_pts, &mut rng);
            boots.2.push(fit_a_prime(&g_r, bb, rcb).0);
        }
    }
    Ok(RateLaw {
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

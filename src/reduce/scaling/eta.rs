//! eta from the pair connectedness at f_c (SPEC §5): g(r) ~ r^{-(d - 2 + eta)}, a
//! weighted straight-line fit of ln g against ln r inside a window `[r_min, r_max]`
//! (default: from 2 spacings to a quarter of the box, where g is neither lattice-scale
//! nor wrapped; the caller picks it in its own length units).

use super::{ScalingError, DIMENSION};
use serde::{Deserialize, Serialize};

/// Weighted straight-line fit `y = intercept + slope x`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct LineFit {
    /// Slope.
    #[serde(deserialize_with = "super::nan_from_null")]
    pub slope: f64,
    /// Its standard error from the covariance of the given errors.
    #[serde(deserialize_with = "super::nan_from_null")]
    pub slope_err: f64,
    /// Intercept.
    #[serde(deserialize_with = "super::nan_from_null")]
    pub intercept: f64,
    /// Its standard error.
    #[serde(deserialize_with = "super::nan_from_null")]
    pub intercept_err: f64,
    /// chi^2 per degree of freedom (NaN with two points).
    #[serde(deserialize_with = "super::nan_from_null")]
    pub chi2_per_dof: f64,
    /// Points used.
    pub points: usize,
}

/// Weighted least squares line through `(x, y)` with standard errors `err`
/// (non-positive or non-finite errors drop the point).
pub fn weighted_line(x: &[f64], y: &[f64], err: &[f64]) -> Result<LineFit, ScalingError> {
    let (mut s, mut sx, mut sy, mut sxx, mut sxy) = (0.0, 0.0, 0.0, 0.0, 0.0);
    let mut used = Vec::new();
    for k in 0..x.len().min(y.len()).min(err.len()) {
        let w = 1.0 / (err[k] * err[k]);
        if !(w.is_finite() && w > 0.0 && x[k].is_finite() && y[k].is_finite()) {
            continue;
        }
        s += w;
        sx += w * x[k];
        sy += w * y[k];
        sxx += w * x[k] * x[k];
        sxy += w * x[k] * y[k];
        used.push((x[k], y[k], w));
    }
    let delta = s * sxx - sx * sx;
    if used.len() < 2 || delta <= 0.0 {
        return Err(ScalingError::FitFailed {
            what: "line fit",
            why: format!("{} usable points", used.len()),
        });
    }
    let slope = (s * sxy - sx * sy) / delta;
    let intercept = (sxx * sy - sx * sxy) / delta;
    let chi2: f64 = used
        .iter()
        .map(|&(xi, yi, w)| w * (yi - intercept - slope * xi).powi(2))
        .sum();
    let dof = used.len() as f64 - 2.0;
    Ok(LineFit {
        slope,
        slope_err: (s / delta).sqrt(),
        intercept,
        intercept_err: (sxx / delta).sqrt(),
        chi2_per_dof: if dof > 0.0 { chi2 / dof } else { f64::NAN },
        points: used.len(),
    })
}

/// eta from g(r) at f_c.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct EtaFit {
    /// eta = -slope - (d - 2).
    #[serde(deserialize_with = "super::nan_from_null")]
    pub eta: f64,
    /// Standard error from the fit covariance, inflated by sqrt(chi^2/dof) when that
    /// exceeds 1 (the points are then more scattered than their errors say).
    #[serde(deserialize_with = "super::nan_from_null")]
    pub eta_err: f64,
    /// The underlying log-log fit.
    pub line: LineFit,
    /// Fit window used.
    #[serde(deserialize_with = "super::nan_from_null")]
    pub r_min: f64,
    /// Fit window used.
    #[serde(deserialize_with = "super::nan_from_null")]
    pub r_max: f64,
}

/// Fit g(r) ~ r^{-(d-2+eta)} on `r_min <= r <= r_max`; `err` are standard errors of g
/// (propagated to ln g as err / g). Points with g <= 0 are dropped.
pub fn fit_eta(
    r: &[f64],
    g: &[f64],
    err: &[f64],
    r_min: f64,
    r_max: f64,
) -> Result<EtaFit, ScalingError> {
    let mut lx = Vec::new();
    let mut ly = Vec::new();
    let mut le = Vec::new();
    for k in 0..r.len().min(g.len()).min(err.len()) {
        if r[k] >= r_min && r[k] <= r_max && r[k] > 0.0 && g[k] > 0.0 {
            lx.push(r[k].ln());
            ly.push(g[k].ln());
            le.push(err[k] / g[k]);
        }
    }
    let line = weighted_line(&lx, &ly, &le)?;
    let inflate = if line.chi2_per_dof.is_finite() {
        line.chi2_per_dof.max(1.0).sqrt()
    } else {
        1.0
    };
    Ok(EtaFit {
        eta: -line.slope - (DIMENSION - 2.0),
        eta_err: line.slope_err * inflate,
        line,
        r_min,
        r_max,
    })
}

/// Fewest jackknife replicates (blocks of frames) for [`with_jackknife_error`] to
/// replace the fit's error: with fewer the jackknife's own error is large (it is an
/// estimate from n - 1 degrees of freedom).
pub const MIN_JACKKNIFE_BLOCKS: usize = 8;

/// `fit` with its error replaced by the jackknife error over `replicates` (g(r) with
/// one block of frames left out each, [`crate::frame::correlation::leave_one_out`]),
/// each fitted with the same window and point weights:
/// `err^2 = (n - 1) / n * sum_k (eta_k - mean eta_k)^2`.
///
/// The fit's own error treats the g(r) bins as independent, but every bin is filled
/// by the same frames, so their noise can be correlated along r and the slope's error
/// underestimated; the jackknife refits see the correlation. On the campaign's runs it
/// barely changed eta's error: the larger missing part was f_c's ([`with_f_c_error`]).
/// With fewer than [`MIN_JACKKNIFE_BLOCKS`] replicates that fit, `fit` is returned
/// unchanged.
pub fn with_jackknife_error(
    fit: EtaFit,
    r: &[f64],
    replicates: &[Vec<f64>],
    err: &[f64],
) -> EtaFit {
    let etas: Vec<f64> = replicates
        .iter()
        .filter_map(|g| fit_eta(r, g, err, fit.r_min, fit.r_max).ok())
        .map(|f| f.eta)
        .filter(|e| e.is_finite())
        .collect();
    if etas.len() < MIN_JACKKNIFE_BLOCKS {
        return fit;
    }
    let n = etas.len() as f64;
    let mean = etas.iter().sum::<f64>() / n;
    let var = (n - 1.0) / n * etas.iter().map(|e| (e - mean).powi(2)).sum::<f64>();
    EtaFit {
        eta_err: var.sqrt(),
        ..fit
    }
}

/// `fit` with f_c's error added in quadrature: g(r) at f_c -+ `f_c_err` (from
/// `dg_df`, g's slope with the threshold there) refitted with the same window and
/// weights, `err^2 = fit.err^2 + ((eta(f_c + e) - eta(f_c - e)) / 2)^2`.
///
/// eta is g(r)'s slope at the fitted f_c, and that slope changes quickly with the
/// threshold (above f_c g(r) falls off faster, below slower), so an error in f_c is
/// an error in eta. Without `dg_df` or a finite `f_c_err`, `fit` is returned unchanged.
pub fn with_f_c_error(
    fit: EtaFit,
    r: &[f64],
    g: &[f64],
    dg_df: &[f64],
    err: &[f64],
    f_c_err: f64,
) -> EtaFit {
    if dg_df.len() != g.len() || !f_c_err.is_finite() {
        return fit;
    }
    let shifted = |sign: f64| -> Option<f64> {
        let moved: Vec<f64> = g
            .iter()
            .zip(dg_df)
            .map(|(v, d)| v + sign * d * f_c_err)
            .collect();
        fit_eta(r, &moved, err, fit.r_min, fit.r_max)
            .ok()
            .map(|f| f.eta)
    };
    match (shifted(1.0), shifted(-1.0)) {
        (Some(up), Some(down)) if up.is_finite() && down.is_finite() => EtaFit {
            eta_err: fit.eta_err.hypot(0.5 * (up - down)),
            ..fit
        },
        _ => fit,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frame::correlation::{leave_one_out, PairCounts};
    use crate::reduce::scaling::power_law::gaussian;
    use rand::SeedableRng;
    use rand_pcg::Pcg64;

    /// Blocks whose g(r) is a power law with its own exponent (eta + delta_k, delta_k
    /// Gaussian with sd s) and tiny independent noise per bin: the bins of one block
    /// move together, as in a real frame. The pooled eta then scatters by about
    /// s / sqrt(B) between repetitions; the jackknife error says so, the fit's
    /// covariance error (which only sees the per-bin noise) is far smaller.
    #[test]
    fn jackknife_error_sees_correlated_bins_that_the_fit_error_misses() {
        let (eta, s, blocks) = (0.25, 0.2, 200);
        let r: Vec<f64> = (0..40).map(|k| 2.0 * 1.08f64.powi(k)).collect();
        let mut rng = Pcg64::seed_from_u64(11);
        let mut pooled = Vec::new();
        let mut jackknife = Vec::new();
        let mut covariance = Vec::new();
        for _ in 0..40 {
            let units: Vec<PairCounts> = (0..blocks)
                .map(|_| {
                    let e = eta + s * gaussian(&mut rng);
                    let pairs: Vec<f64> = r.iter().map(|x| 1e4 * x).collect();
                    let connected = r
                        .iter()
                        .zip(&pairs)
                        .map(|(x, p)| p * x.powf(-e) * (1.0 + 1e-4 * gaussian(&mut rng)))
                        .collect();
                    PairCounts { pairs, connected }
                })
                .collect();
            let (g, g_err) = crate::frame::correlation::mean_and_error(&units);
            let fit = fit_eta(&r, &g, &g_err, 2.0, 100.0).unwrap();
            let jack = with_jackknife_error(fit, &r, &leave_one_out(&units), &g_err);
            pooled.push(fit.eta);
            covariance.push(fit.eta_err);
            jackknife.push(jack.eta_err);
            assert_eq!(jack.eta, fit.eta);
        }
        let mean = pooled.iter().sum::<f64>() / pooled.len() as f64;
        let sd = (pooled.iter().map(|e| (e - mean).powi(2)).sum::<f64>()
            / (pooled.len() - 1) as f64)
            .sqrt();
        let median = |v: &mut Vec<f64>| {
            v.sort_by(f64::total_cmp);
            v[v.len() / 2]
        };
        let (jack, cov) = (median(&mut jackknife), median(&mut covariance));
        let expected = s / (blocks as f64).sqrt();
        assert!(
            (sd / expected - 1.0).abs() < 0.3,
            "sd {sd} expected {expected}"
        );
        assert!((jack / sd - 1.0).abs() < 0.3, "jackknife {jack} sd {sd}");
        assert!(cov < 0.5 * sd, "covariance {cov} sd {sd}");
    }

    /// g(r) = r^-(eta + a (f - f_c)) near f_c: an error e in f_c moves eta by a e,
    /// which adds in quadrature to the fit's error.
    #[test]
    fn f_c_error_moves_eta_by_its_slope_with_the_threshold() {
        let (eta, a, e) = (0.25, 10.0, 0.002);
        let r: Vec<f64> = (0..30).map(|k| 2.0 * 1.1f64.powi(k)).collect();
        let g_at = |f: f64| -> Vec<f64> { r.iter().map(|x| x.powf(-(eta + a * f))).collect() };
        let g = g_at(0.0);
        let h = 1e-4;
        let dg_df: Vec<f64> = g_at(h)
            .iter()
            .zip(g_at(-h))
            .map(|(p, m)| (p - m) / (2.0 * h))
            .collect();
        let err: Vec<f64> = g.iter().map(|v| 1e-3 * v).collect();
        let fit = fit_eta(&r, &g, &err, 1.0, 100.0).unwrap();
        let with = with_f_c_error(fit, &r, &g, &dg_df, &err, e);
        let expected = fit.eta_err.hypot(a * e);
        assert!(
            (with.eta_err / expected - 1.0).abs() < 0.02,
            "{with:?} {expected}"
        );
        assert_eq!(with.eta, fit.eta);
        assert_eq!(with_f_c_error(fit, &r, &g, &[], &err, e), fit);
        assert_eq!(with_f_c_error(fit, &r, &g, &dg_df, &err, f64::NAN), fit);
    }

    #[test]
    fn jackknife_needs_enough_blocks() {
        let r = [2.0, 4.0, 8.0];
        let g = [0.5, 0.4, 0.3];
        let err = [0.01, 0.01, 0.01];
        let fit = fit_eta(&r, &g, &err, 1.0, 10.0).unwrap();
        let few: Vec<Vec<f64>> = (0..MIN_JACKKNIFE_BLOCKS - 1)
            .map(|k| g.iter().map(|v| v * (1.0 + 0.1 * k as f64)).collect())
            .collect();
        assert_eq!(with_jackknife_error(fit, &r, &few, &err), fit);
    }

    #[test]
    fn recovers_planted_eta_and_respects_window() {
        let eta = 5.0 / 24.0;
        let r: Vec<f64> = (1..200).map(|k| k as f64 * 0.5).collect();
        // Inside [2, 40] a pure power law with 1% errors and deterministic +-1% wiggle;
        // outside, a different law the window must exclude.
        let g: Vec<f64> = r
            .iter()
            .enumerate()
            .map(|(k, &x)| {
                let wiggle = if k % 2 == 0 { 1.01 } else { 0.99 };
                if (2.0..=40.0).contains(&x) {
                    0.8 * x.powf(-eta) * wiggle
                } else {
                    5.0 * x.powf(-1.5)
                }
            })
            .collect();
        let err: Vec<f64> = g.iter().map(|v| 0.01 * v).collect();
        let fit = fit_eta(&r, &g, &err, 2.0, 40.0).unwrap();
        assert!(
            (fit.eta - eta).abs() < 3.0 * fit.eta_err && fit.eta_err < 0.01,
            "{fit:?}"
        );
        let wide = fit_eta(&r, &g, &err, 0.5, 99.5).unwrap();
        assert!((wide.eta - eta).abs() > 0.05, "{wide:?}");
    }
}

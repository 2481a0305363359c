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

#[cfg(test)]
mod tests {
    use super::*;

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

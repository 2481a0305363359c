//! Finite-size scaling of percolation curves (SPEC §5): from the curves of one rate
//! group (several sizes N) to f_c, nu, beta, gamma, eta and d_f with bootstrap errors,
//! and from the exponents of several rates to the nu(rate) law.
//!
//! Reducers only: nothing here sees a file. The pieces, one per module:
//! - [`collapse`]: the Houdayer-Hartmann collapse quality and its minimiser;
//! - [`bootstrap`]: resampling of runs / blocks ([`GroupCurves::resampling_units`]);
//! - [`autocorrelation`]: integrated autocorrelation time and the block length of a run;
//! - [`eta`]: the pair-connectedness fit g(r) ~ r^-(d-2+eta);
//! - [`power_law`]: the nu(rate) and gamma(rate) laws (`rate_law.json`);
//! - [`exponents`]: the per-rate-group driver producing one `exponents.csv` row;
//! - [`lattice_validation`]: square-lattice bond percolation through all of it (SPEC §6);
//! - [`width`]: nu from the spread of each frame's first spanning force, in both units;
//! - [`quotient`]: nu size pair by size pair, from the slopes at the crossings and the
//!   spread of the first spanning thresholds (no collapse).
//!
//! Choices, validation numbers and the accuracy table: `docs/scaling.md`.
//!
//! Conventions. The scaling variable is `x = N^{1/(d nu)} (f_t - f_c)` with d = 2
//! and N the number of particles (L^2 on a lattice), so x decreases from the
//! percolating side (small f_t) to the non-percolating one. An observable is scaled as
//! `y N^{-kappa/d}` with kappa = 0 for P_s, -beta/nu for P_inf and gamma/nu for chi.

pub mod accuracy;
pub mod autocorrelation;
pub mod bootstrap;
pub mod collapse;
pub mod crossover;
pub mod eta;
pub mod exponents;
pub mod lattice_validation;
pub mod power_law;
pub mod quotient;
pub mod width;

use crate::reduce::curves::{
    ratio_estimate, ratio_mean_and_error, GroupCurves, Observable, ThresholdSums,
};
use serde::{Deserialize, Serialize};

/// Spatial dimension of the systems this crate analyses.
pub const DIMENSION: f64 = 2.0;

/// Errors of the scaling analysis: what was being fitted and why it could not be.
#[derive(Debug, thiserror::Error)]
pub enum ScalingError {
    /// Fewer sizes than a collapse needs.
    #[error(
        "a finite-size-scaling collapse needs at least {needed} sizes N, this group has {found}"
    )]
    TooFewSizes {
        /// Sizes needed.
        needed: usize,
        /// Sizes present.
        found: usize,
    },
    /// The groups handed to one fit disagree on something they must share.
    #[error("inconsistent input: {0}")]
    Inconsistent(String),
    /// A fit found no usable optimum (e.g. the curves never overlap after scaling).
    #[error("{what} failed: {why}")]
    FitFailed {
        /// Which fit.
        what: &'static str,
        /// Why.
        why: String,
    },
}

/// The curve of one observable for one size: the data points a collapse scales.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SizeSeries {
    /// Number of particles N (L^2 on a lattice).
    pub n_particles: f64,
    /// Thresholds f_t, ascending.
    pub f_t: Vec<f64>,
    /// Observable values at each threshold.
    pub y: Vec<f64>,
    /// Standard errors of `y` (from the resampling units, see [`observable_series`]).
    pub dy: Vec<f64>,
    /// P_s of the same size at each threshold (defines the default collapse window).
    pub p_s: Vec<f64>,
}

/// Per-unit sums of one observable and its normalisation (1 for P_s, N for the
/// cluster-size observables, SPEC §4).
fn sums_of(s: &ThresholdSums, observable: Observable) -> &[f64] {
    match observable {
        Observable::SpanningProbability => &s.wrap_any,
        Observable::PercolationStrength => &s.largest_wrap,
        Observable::LargestFraction => &s.largest,
        Observable::Susceptibility => &s.chi_sum,
        Observable::SusceptibilityWithoutSingletons => &s.chi_ns_sum,
    }
}

fn normalisation(observable: Observable, n_particles: usize) -> f64 {
    match observable {
        Observable::SpanningProbability => 1.0,
        _ => n_particles as f64,
    }
}

/// Group mean and standard error of one observable from resampling units
/// (each unit a [`ThresholdSums`]: a run, or a block of one run).
///
/// The mean is the ratio estimator `sum_u S_u / sum_u n_u`; its standard error is the
/// usual one of a ratio over `k` independent units,
/// `se^2 = k/(k-1) sum_u (S_u - mean n_u)^2 / (sum_u n_u)^2`.
/// For the spanning probability the error is floored at `1 / frames` so that
/// points where every frame spans (or none does) keep a finite weight.
pub fn mean_and_error(
    units: &[ThresholdSums],
    observable: Observable,
    n_particles: usize,
) -> (Vec<f64>, Vec<f64>) {
    let (mut mean, mut err) = ratio_mean_and_error(units, |u| sums_of(u, observable));
    let frames: f64 = units.iter().map(|u| u.frames as f64).sum();
    if frames == 0.0 {
        return (mean, err);
    }
    let norm = normalisation(observable, n_particles);
    let floor = if observable == Observable::SpanningProbability {
        1.0 / frames
    } else {
        0.0
    };
    for (m, e) in mean.iter_mut().zip(err.iter_mut()) {
        *m /= norm;
        *e = (*e / norm).max(floor);
    }
    (mean, err)
}

/// The series of one observable of one size, with errors from the group's resampling
/// units ([`GroupCurves::resampling_units`]).
pub fn observable_series(group: &GroupCurves, observable: Observable) -> SizeSeries {
    let units = group.resampling_units();
    series_from_units(group, &units, observable)
}

/// Like [`observable_series`] for a given set of units (a bootstrap replicate).
pub fn series_from_units(
    group: &GroupCurves,
    units: &[ThresholdSums],
    observable: Observable,
) -> SizeSeries {
    let n = group.key.n_particles;
    let (y, dy) = mean_and_error(units, observable, n);
    let (p_s, _) = mean_and_error(units, Observable::SpanningProbability, n);
    SizeSeries {
        n_particles: n as f64,
        f_t: group.thresholds.clone(),
        y,
        dy,
        p_s,
    }
}

/// Stauffer's normalisation of the mean cluster size, chi_S = ⟨chi_sum⟩ / (N - ⟨largest⟩)
/// = chi / (1 - P_max): the second moment over the clusters other than the largest,
/// per site outside it (Stauffer & Aharony). Per threshold, from one set of sums.
pub fn stauffer_means(t: &ThresholdSums, n_particles: usize) -> Vec<f64> {
    let sites = t.frames as f64 * n_particles as f64;
    t.chi_sum
        .iter()
        .zip(&t.largest)
        .map(|(c, l)| {
            if sites > *l {
                c / (sites - l)
            } else {
                f64::NAN
            }
        })
        .collect()
}

/// The series of chi_S = chi / (1 - P_max) of one size with errors from the resampling
/// units: the ratio estimator ([`ratio_estimate`]) of `C_u = chi_sum_u` over
/// `D_u = frames_u N - largest_u`.
pub fn stauffer_series(group: &GroupCurves, units: &[ThresholdSums]) -> SizeSeries {
    let n = group.key.n_particles;
    let (y, dy) = ratio_estimate(
        units,
        group.thresholds.len(),
        |u, i| u.chi_sum[i],
        |u, i| u.frames as f64 * n as f64 - u.largest[i],
    );
    SizeSeries {
        y,
        dy,
        ..series_from_units(group, units, Observable::SpanningProbability)
    }
}

/// The spanning probability of one size as the fits use it: exact, on the size's own
/// grid ([`GroupCurves::spanning_grid`]), when the units carry their exact counts
/// (`spans_exact`); else on the threshold grid. Errors as [`mean_and_error`]'s, with
/// the same floor of 1 / frames.
pub fn spanning_series(group: &GroupCurves, units: &[ThresholdSums]) -> SizeSeries {
    let exact = units.first().map_or(0, |u| u.spans_exact.len());
    match group.spanning_grid() {
        Some(grid) if exact > 0 && grid.len() == exact => {
            let (y, dy) = ratio_mean_and_error(units, |u| &u.spans_exact);
            let frames: f64 = units.iter().map(|u| u.frames as f64).sum();
            let dy = dy.into_iter().map(|e| e.max(1.0 / frames)).collect();
            SizeSeries {
                n_particles: group.key.n_particles as f64,
                f_t: grid,
                p_s: y.clone(),
                y,
                dy,
            }
        }
        _ => series_from_units(group, units, Observable::SpanningProbability),
    }
}

/// serde: JSON has no NaN (serde_json writes it as `null`); read `null` back as NaN so
/// that fits with missing values round-trip through JSON.
pub(crate) fn nan_from_null<'de, D: serde::Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
}

/// [`nan_from_null`] for vectors.
pub(crate) fn nans_from_nulls<'de, D: serde::Deserializer<'de>>(
    d: D,
) -> Result<Vec<f64>, D::Error> {
    Ok(Vec::<Option<f64>>::deserialize(d)?
        .into_iter()
        .map(|v| v.unwrap_or(f64::NAN))
        .collect())
}

/// Linear interpolation of `y(x)` at `x0` on ascending `x`; `None` outside the range.
pub fn interpolate(x: &[f64], y: &[f64], x0: f64) -> Option<f64> {
    if x.is_empty() || x0 < x[0] || x0 > x[x.len() - 1] {
        return None;
    }
    let k = x.partition_point(|&v| v <= x0);
    if k == x.len() {
        return Some(y[x.len() - 1]);
    }
    if k == 0 {
        return Some(y[0]);
    }
    let (x1, x2, y1, y2) = (x[k - 1], x[k], y[k - 1], y[k]);
    if x2 == x1 {
        return Some(y1);
    }
    Some(y1 + (y2 - y1) * (x0 - x1) / (x2 - x1))
}

/// Sample mean and standard deviation (n - 1) of the finite values; NaN when fewer than two.
pub fn mean_and_std(values: &[f64]) -> (f64, f64) {
    let v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
    if v.len() < 2 {
        return (v.first().copied().unwrap_or(f64::NAN), f64::NAN);
    }
    let n = v.len() as f64;
    let m = v.iter().sum::<f64>() / n;
    let var = v.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / (n - 1.0);
    (m, var.sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ratio_error_matches_binomial_for_independent_units() {
        // 400 units of 1 frame each, 100 of which span: p = 1/4, se = sqrt(p(1-p)/n).
        let units: Vec<ThresholdSums> = (0..400)
            .map(|i| {
                let mut s = ThresholdSums::zeros(1);
                s.frames = 1;
                s.wrap_any[0] = (i % 4 == 0) as u8 as f64;
                s
            })
            .collect();
        let (m, e) = mean_and_error(&units, Observable::SpanningProbability, 10);
        assert!((m[0] - 0.25).abs() < 1e-12);
        let want = (0.25f64 * 0.75 / 400.0).sqrt();
        assert!((e[0] - want).abs() < 0.01 * want, "{} vs {want}", e[0]);
    }

    #[test]
    fn interpolation_is_linear_and_bounded() {
        let x = [0.0, 1.0, 3.0];
        let y = [0.0, 2.0, 0.0];
        assert_eq!(interpolate(&x, &y, 0.5), Some(1.0));
        assert_eq!(interpolate(&x, &y, 2.0), Some(1.0));
        assert_eq!(interpolate(&x, &y, 3.0), Some(0.0));
        assert_eq!(interpolate(&x, &y, 3.5), None);
    }
}

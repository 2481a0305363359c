//! How the fits of independent realizations scatter against the errors they report.
//!
//! Each realization of a (rate, sizes) set (its own seeds, so its own packings and
//! trajectories) fitted alone gives a value x_r of an exponent with a bootstrap error
//! e_r (SPEC §4: blocks of 4 tau_int frames). If those errors are honest, the values
//! scatter by about that much: their sample standard deviation sd is about the median
//! error, and chi^2/dof = sum_r (x_r - x_w)^2 / e_r^2 / (R - 1) about the weighted mean
//! x_w (weights 1/e_r^2) falls inside its 5-95% range for R - 1 degrees of freedom 90% of
//! the time. Used by the realization table (`shearperc realizations`) and by the
//! systematic-error budget's check ([`RealizationCheck`]).

use crate::reduce::scaling::exponents::ExponentsRow;
use serde::Serialize;
use std::ops::RangeInclusive;

/// How to read a fitted quantity and its error from a row.
pub type ValueOf = fn(&ExponentsRow) -> (f64, f64);

/// The 5% and 95% quantiles of chi^2 for 1-7 degrees of freedom (standard tables).
const CHI2_5_95: [(f64, f64); 7] = [
    (0.00393, 3.841),
    (0.1026, 5.991),
    (0.3518, 7.815),
    (0.7107, 9.488),
    (1.145, 11.07),
    (1.635, 12.59),
    (2.167, 14.07),
];

/// The 5-95% range of chi^2/dof for `dof` degrees of freedom (None outside 1-7, the
/// table's reach: 2-8 realizations).
pub fn chi2_per_dof_range(dof: usize) -> Option<(f64, f64)> {
    let (lo, hi) = *CHI2_5_95.get(dof.checked_sub(1)?)?;
    Some((lo / dof as f64, hi / dof as f64))
}

/// One quantity's values and errors over the realizations that have both (finite,
/// error > 0), and how they scatter.
#[derive(Clone, Debug, PartialEq)]
pub struct Spread {
    /// The values, in the realizations' order.
    pub values: Vec<f64>,
    /// Their errors, in the same order.
    pub errors: Vec<f64>,
    /// The values' sample standard deviation (R - 1 in the denominator).
    pub sd: f64,
    /// The median of the errors (the mean of the middle two for an even count).
    pub median_error: f64,
    /// chi^2 about the weighted mean, over R - 1 degrees of freedom.
    pub chi2_per_dof: f64,
}

impl Spread {
    /// The spread of `(value, error)` pairs; pairs without a finite value and a finite
    /// positive error are left out, and None is returned when fewer than two are left.
    pub fn of(pairs: impl IntoIterator<Item = (f64, f64)>) -> Option<Spread> {
        let (values, errors): (Vec<f64>, Vec<f64>) = pairs
            .into_iter()
            .filter(|(v, e)| v.is_finite() && e.is_finite() && *e > 0.0)
            .unzip();
        if values.len() < 2 {
            return None;
        }
        let (_, sd) = crate::reduce::scaling::mean_and_std(&values);
        let mut sorted = errors.clone();
        sorted.sort_by(f64::total_cmp);
        let m = sorted.len();
        let median_error = if m % 2 == 1 {
            sorted[m / 2]
        } else {
            0.5 * (sorted[m / 2 - 1] + sorted[m / 2])
        };
        let weights: Vec<f64> = errors.iter().map(|e| 1.0 / (e * e)).collect();
        let weighted_sum = values.iter().zip(&weights).fold(0.0, |a, (v, w)| a + w * v);
        let mean = weighted_sum / weights.iter().fold(0.0, |a, w| a + w);
        let chi2 = values
            .iter()
            .zip(&errors)
            .fold(0.0, |a, (v, e)| a + (v - mean) * (v - mean) / (e * e));
        Some(Spread {
            chi2_per_dof: chi2 / (m - 1) as f64,
            values,
            errors,
            sd,
            median_error,
        })
    }

    /// Realizations counted.
    pub fn len(&self) -> usize {
        self.values.len()
    }

    /// Never true: a spread has at least two realizations.
    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }

    /// sd over the median error: about 1 when the errors are honest.
    pub fn ratio(&self) -> f64 {
        self.sd / self.median_error
    }

    /// The error of the mean of the realizations, sd / sqrt(R).
    pub fn error_of_mean(&self) -> f64 {
        self.sd / (self.len() as f64).sqrt()
    }
}

/// Fewest single-realization fits of a rate for the realization check.
pub const MIN_REALIZATIONS: usize = 3;

/// The range of sd / median error that passes the realization check (issue 27.5; a true
/// error gives about 1, and with 3-4 realizations the sd itself is uncertain by ~40%).
pub const HONEST_RATIO: RangeInclusive<f64> = 0.6..=1.6;

/// How single realizations' fits of one quantity scatter against their errors.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct RealizationCheck {
    /// Realizations with a finite value and error.
    pub realizations: usize,
    /// Their values' sample standard deviation over the median of their errors.
    pub ratio: f64,
}

impl RealizationCheck {
    /// The check of `get` over `rows` (one rate's single-realization fits); None with
    /// fewer than [`MIN_REALIZATIONS`] finite values.
    pub fn of(rows: &[&ExponentsRow], get: ValueOf) -> Option<RealizationCheck> {
        let spread = Spread::of(rows.iter().map(|r| get(r)))?;
        (spread.len() >= MIN_REALIZATIONS).then(|| RealizationCheck {
            realizations: spread.len(),
            ratio: spread.ratio(),
        })
    }

    /// The factor the statistical error is multiplied by: the ratio above
    /// [`HONEST_RATIO`], else 1.
    pub fn inflation(&self) -> f64 {
        if self.ratio > *HONEST_RATIO.end() {
            self.ratio
        } else {
            1.0
        }
    }

    /// What a reader is told, empty when the check passes.
    pub fn note(&self) -> String {
        if self.ratio > *HONEST_RATIO.end() {
            format!(
                "stat x {:.2}: {} realizations scatter {:.2} times their errors",
                self.ratio, self.realizations, self.ratio
            )
        } else if self.ratio < *HONEST_RATIO.start() {
            format!(
                "{} realizations scatter {:.2} times their errors: stat is conservative",
                self.realizations, self.ratio
            )
        } else {
            String::new()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Values 1, 2, 4 with errors 1, 1, 2: sd = sqrt(7/3), median error 1, weighted
    /// mean (1 + 2 + 1)/(1 + 1 + 1/4) = 16/9, chi^2 = (7/9)^2 + (2/9)^2 + (20/9)^2/4 = 153/81
    /// over 2 degrees of freedom.
    #[test]
    fn spread_by_hand() {
        let s = Spread::of([
            (1.0, 1.0),
            (2.0, 1.0),
            (f64::NAN, 1.0),
            (4.0, 2.0),
            (3.0, 0.0),
        ])
        .unwrap();
        assert_eq!(s.values, [1.0, 2.0, 4.0]);
        assert!((s.sd - (7.0f64 / 3.0).sqrt()).abs() < 1e-12);
        assert_eq!(s.median_error, 1.0);
        assert!((s.chi2_per_dof - 153.0 / 81.0 / 2.0).abs() < 1e-12);
        assert!((s.error_of_mean() - (7.0f64 / 9.0).sqrt()).abs() < 1e-12);
        let even = Spread::of([(1.0, 1.0), (2.0, 3.0)]).unwrap();
        assert_eq!(even.median_error, 2.0);
        assert!(Spread::of([(1.0, 1.0), (2.0, f64::INFINITY)]).is_none());
    }

    #[test]
    fn chi2_range_covers_the_table_only() {
        assert_eq!(chi2_per_dof_range(0), None);
        assert_eq!(chi2_per_dof_range(1), Some((0.00393, 3.841)));
        let (lo, hi) = chi2_per_dof_range(3).unwrap();
        assert!((lo - 0.3518 / 3.0).abs() < 1e-15 && (hi - 7.815 / 3.0).abs() < 1e-15);
        assert_eq!(chi2_per_dof_range(8), None);
    }
}

//! The fit stage of an analysis: groups → rate groups (same rate, phi, Kn) → the
//! finite-size-scaling fits of each rate group with at least three sizes
//! ([`crate::reduce::scaling`]), eta from g(r) at the fitted f_c, and the nu(rate) law when at
//! least three rates lie above rc.

use crate::group::same_rate;
use crate::group::GroupKey;
use crate::reduce::critical::GroupCritical;
use crate::reduce::curves::GroupCurves;
use crate::reduce::scaling::eta::{fit_eta, with_f_c_error, with_jackknife_error};
use crate::reduce::scaling::exponents::{fit_rate_group, FitOptions, RateGroupFit};
use crate::reduce::scaling::power_law::{fit_rate_law, RateLaw, RateLawOptions, RatePoint};
use rayon::prelude::*;

/// What the fit stage produced.
#[derive(Clone, Debug, Default)]
pub struct FitReport {
    /// One fit per rate group with at least three sizes.
    pub fits: Vec<RateGroupFit>,
    /// The nu(rate) law, when the data allow it.
    pub rate_law: Option<RateLaw>,
    /// Why something was not fitted (also in summary.json).
    pub notes: Vec<String>,
}

/// Window of the g(r) power-law fit, in units of the largest bin edge R (L/8, see
/// [`crate::frame::correlation::RadialBins::up_to_eta_window`]): r in [2 d0, R] = [2, L/8],
/// above the contact scale and well below the periodic images. On the square lattice at L = 256 this
/// window gives eta = 0.2008(9) (exact 5/24 = 0.2083); windows reaching L/4 give
/// 0.190-0.196 (docs/scaling.md).
pub const ETA_WINDOW_FRACTION: f64 = 1.0;

/// Partition groups into rate groups: same rate, phi and Kn, any N.
pub fn rate_groups(groups: &[GroupCurves]) -> Vec<Vec<GroupCurves>> {
    crate::group::by_rate_group(groups, |g| &g.key)
        .into_iter()
        .map(|rg| rg.into_iter().cloned().collect())
        .collect()
}

fn describe(key: &GroupKey) -> String {
    match key.rate {
        Some(r) => format!("rate {r}"),
        None => "runs without a rate".into(),
    }
}

/// Fit every rate group that has at least three sizes.
pub fn fit_all(groups: &[GroupCurves], options: &FitOptions) -> FitReport {
    let results: Vec<std::result::Result<RateGroupFit, String>> = rate_groups(groups)
        .par_iter()
        .map(|rg| {
            let sizes: Vec<usize> = rg.iter().map(|g| g.key.n_particles).collect();
            if rg.len() < 3 {
                return Err(format!(
                    "{}: sizes {sizes:?}, the scaling fits need at least three",
                    describe(&rg[0].key)
                ));
            }
            fit_rate_group(rg, options)
                .map_err(|e| format!("{}: fit failed: {e}", describe(&rg[0].key)))
        })
        .collect();
    let mut report = FitReport::default();
    for r in results {
        match r {
            Ok(fit) => report.fits.push(fit),
            Err(note) => report.notes.push(note),
        }
    }
    report
        .fits
        .sort_by(|a, b| a.row.rate.total_cmp(&b.row.rate));
    report
}

impl FitReport {
    /// The fitted f_c that applies to a group, if its rate group was fitted.
    pub fn f_c_of(&self, key: &GroupKey) -> Option<f64> {
        self.fits
            .iter()
            .find(|f| {
                f.n_particles.contains(&key.n_particles) && same_rate(Some(f.row.rate), key.rate)
            })
            .map(|f| f.row.f_c)
    }

    /// Fill eta_gr of each fit from g(r) of its largest size at the fitted f_c.
    pub fn add_eta_from_gr(&mut self, critical: &[GroupCritical]) {
        for fit in &mut self.fits {
            let largest = fit.n_particles.iter().copied().max().unwrap_or(0);
            let Some(c) = critical.iter().find(|c| {
                c.key.n_particles == largest && same_rate(Some(fit.row.rate), c.key.rate)
            }) else {
                continue;
            };
            let r_max = c.r_edges.last().copied().unwrap_or(0.0) * ETA_WINDOW_FRACTION;
            match fit_eta(&c.r, &c.g, &c.g_err, 2.0, r_max) {
                Ok(eta) => {
                    // the blocks' scatter, then f_c's error carried through g(r)
                    let eta = with_jackknife_error(eta, &c.r, &c.g_jackknife, &c.g_err);
                    let f_c_err = fit.row.f_c_err;
                    fit.set_eta_gr(&with_f_c_error(
                        eta, &c.r, &c.g, &c.dg_df, &c.g_err, f_c_err,
                    ))
                }
                Err(e) => self.notes.push(format!(
                    "rate {}: eta from g(r) not fitted: {e}",
                    fit.row.rate
                )),
            }
        }
    }

    /// Fit the nu(rate) law over the fitted rate groups when at least three rates lie
    /// above rc.
    pub fn add_rate_law(&mut self, options: &RateLawOptions) {
        let points: Vec<RatePoint> = self
            .fits
            .iter()
            .map(|f| RatePoint::from(&f.row))
            .filter(|p| p.rate.is_finite())
            .collect();
        let above = points.iter().filter(|p| p.rate > options.rc).count();
        if above < 3 {
            self.notes.push(format!(
                "rate law not fitted: {above} fitted rate(s) above rc = {}, it needs three",
                options.rc
            ));
            return;
        }
        match fit_rate_law(&points, options) {
            Ok(law) => self.rate_law = Some(law),
            Err(e) => self.notes.push(format!("rate law fit failed: {e}")),
        }
    }

    /// The exponents.csv rows, one per fitted rate group.
    pub fn rows(&self) -> Vec<crate::reduce::scaling::exponents::ExponentsRow> {
        self.fits.iter().map(|f| f.row.clone()).collect()
    }
}

//! The per-rate-group driver: every size of one rate group in, one `exponents.csv`
//! row (SPEC §7) and the fits' details out.
//!
//! Order of the fits (SPEC §5), all redone on every bootstrap replicate:
//! 1. P_s crossings of consecutive sizes (cross-check, and the start of f_c);
//! 2. P_s collapse for f_c and nu (start nu from a log-grid scan);
//! 3. P_inf collapse for kappa = -beta/nu and chi collapse for kappa = gamma/nu at
//!    that f_c, nu; beta = (beta/nu) nu, gamma = (gamma/nu) nu per replicate;
//! 4. M = `<largest>` at f_c per size (P_max interpolated linearly in f_t, times N),
//!    d_f from the weighted fit ln M = (d_f / d) ln N + c;
//! 5. eta_beta = 2 beta/nu, eta_gamma = 2 - gamma/nu, eta_df = 2 + d - 2 d_f; eta_gr
//!    from the lead's g(r) via [`RateGroupFit::set_eta_gr`].
//!
//! Errors: the standard deviation of the bootstrap replicates ([`super::bootstrap`]);
//! replicates keep the full-data point errors and window (only the means move) and
//! start their minimisers at the full-data optimum.

use super::bootstrap::Resampler;
use super::collapse::{self, CollapseFit, CollapseParams, Free, Window};
use super::eta::{weighted_line, EtaFit};
use super::{interpolate, mean_and_std, series_from_units, ScalingError, SizeSeries, DIMENSION};
use crate::reduce::curves::{GroupCurves, Observable, ThresholdSums};
use rand::SeedableRng;
use rand_pcg::Pcg64;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Options of the per-group fits.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct FitOptions {
    /// Which points the collapses score (default: own P_s in [0.1, 0.9]).
    pub window: Window,
    /// Window of the P_inf and chi collapses (default: the same as `window`).
    pub amplitude_window: Option<Window>,
    /// Bootstrap replicates (default 200).
    pub bootstrap: usize,
    /// Seed; replicate k uses `seed + k`, so results do not depend on thread count.
    pub seed: u64,
    /// nu range of the starting scan (log grid of 40 points; default 0.3..6).
    pub nu_range: (f64, f64),
    /// P_s band in which crossings are searched (default 0.05..0.95).
    pub crossing_band: (f64, f64),
}

impl Default for FitOptions {
    fn default() -> FitOptions {
        FitOptions {
            window: Window::default(),
            amplitude_window: None,
            bootstrap: 200,
            seed: 1,
            nu_range: (0.3, 6.0),
            crossing_band: (0.05, 0.95),
        }
    }
}

/// Point estimates of one fit of the whole chain (full data or one replicate).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Estimates {
    /// P_s collapse.
    pub spanning: CollapseFit,
    /// P_inf collapse (kappa = -beta/nu).
    pub strength: CollapseFit,
    /// chi collapse (kappa = gamma/nu).
    pub susceptibility: CollapseFit,
    /// Collapse of chi_S = chi / (1 - P_max), Stauffer's normalisation (kappa = gamma/nu).
    pub susceptibility_stauffer: CollapseFit,
    /// Crossings of consecutive sizes (NaN where two curves do not cross).
    #[serde(deserialize_with = "super::nans_from_nulls")]
    pub crossings: Vec<f64>,
    /// M = `<largest>` at f_c per size.
    #[serde(deserialize_with = "super::nans_from_nulls")]
    pub mass: Vec<f64>,
    /// d_f from M ~ N^{d_f/d}.
    #[serde(deserialize_with = "super::nan_from_null")]
    pub d_f: f64,
    /// Cross-checks: beta/nu from P_inf(f_c) ~ N^{-beta/(d nu)} and gamma/nu from
    /// chi(f_c) ~ N^{gamma/(d nu)} (on the square lattice their finite-size
    /// corrections are smaller than the collapses', see docs/scaling.md).
    #[serde(deserialize_with = "super::nan_from_null")]
    pub beta_over_nu_at_f_c: f64,
    /// See `beta_over_nu_at_f_c`.
    #[serde(deserialize_with = "super::nan_from_null")]
    pub gamma_over_nu_at_f_c: f64,
    /// gamma/nu from chi_S(f_c) ~ N^{gamma/(d nu)}.
    #[serde(deserialize_with = "super::nan_from_null")]
    pub gamma_over_nu_stauffer_at_f_c: f64,
    /// Collapse of chi_ns, chi without isolated nodes (kappa = gamma/nu); None when a
    /// size's runs did not measure it.
    #[serde(default)]
    pub susceptibility_ns: Option<CollapseFit>,
    /// gamma/nu from chi_ns(f_c) ~ N^{gamma/(d nu)}.
    #[serde(deserialize_with = "super::nan_from_null", default = "nan")]
    pub gamma_over_nu_ns_at_f_c: f64,
}

impl Estimates {
    /// beta/nu.
    pub fn beta_over_nu(&self) -> f64 {
        -self.strength.params.kappa
    }
    /// gamma/nu.
    pub fn gamma_over_nu(&self) -> f64 {
        self.susceptibility.params.kappa
    }
    /// Mean of the crossings that exist.
    pub fn crossing_mean(&self) -> f64 {
        mean_and_std(&self.crossings).0
    }
    /// The scalar quantities reported, by name (the bootstrap spreads are taken on these).
    fn scalars(&self) -> [f64; 16] {
        let (nu, bn, gn) = (
            self.spanning.params.nu,
            self.beta_over_nu(),
            self.gamma_over_nu(),
        );
        [
            self.spanning.params.f_c,
            nu,
            bn,
            gn,
            bn * nu,
            gn * nu,
            self.d_f,
            self.crossing_mean(),
            self.beta_over_nu_at_f_c,
            self.gamma_over_nu_at_f_c,
            self.susceptibility_stauffer.params.kappa,
            self.gamma_over_nu_stauffer_at_f_c,
            self.susceptibility_stauffer.params.kappa * nu,
            self.gamma_over_nu_ns(),
            self.gamma_over_nu_ns_at_f_c,
            self.gamma_over_nu_ns() * nu,
        ]
    }

    /// gamma/nu from the chi_ns collapse (NaN without one).
    pub fn gamma_over_nu_ns(&self) -> f64 {
        self.susceptibility_ns
            .as_ref()
            .map_or(f64::NAN, |c| c.params.kappa)
    }
}

/// The largest chi-collapse quality S (Houdayer-Hartmann, about 1 for a collapse
/// within errors) at which gamma is reported from the collapse (issue 27.5). On the
/// known-answer square lattices S_chi is 0.3-1.4; the campaign's chi collapses give
/// 12.9 (1e-3), 4.0 (4e-4), 3.4 (2e-4), 2.2 (1e-4) and 1.8 (1e-5). Above it REPORT.md
/// gives gamma/nu at f_c (one threshold, no collapse) instead, with the reason;
/// exponents.csv keeps every value.
pub const CHI_COLLAPSE_PASSES: f64 = 3.0;

impl ExponentsRow {
    /// Does the chi collapse pass ([`CHI_COLLAPSE_PASSES`]), so that gamma may be read
    /// from it?
    pub fn gamma_collapse_passes(&self) -> bool {
        self.quality_chi.is_finite() && self.quality_chi <= CHI_COLLAPSE_PASSES
    }
}

/// One `exponents.csv` row (SPEC §7 columns first, then extras). Missing values are
/// NaN in memory and empty in the CSV.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ExponentsRow {
    /// Shear rate (NaN when unknown, e.g. a lattice).
    #[serde(deserialize_with = "super::nan_from_null")]
    pub rate: f64,
    /// Critical threshold from the P_s collapse, and its bootstrap error.
    #[serde(deserialize_with = "super::nan_from_null")]
    pub f_c: f64,
    /// See `f_c`.
    #[serde(deserialize_with = "super::nan_from_null")]
    pub f_c_err: f64,
    /// nu from the P_s collapse.
    #[serde(deserialize_with = "super::nan_from_null")]
    pub nu: f64,
    /// See `nu`.
    #[serde(deserialize_with = "super::nan_from_null")]
    pub nu_err: f64,
    /// beta = (beta/nu) nu.
    #[serde(deserialize_with = "super::nan_from_null")]
    pub beta: f64,
    /// See `beta`.
    #[serde(deserialize_with = "super::nan_from_null")]
    pub beta_err: f64,
    /// gamma = (gamma/nu) nu.
    #[serde(deserialize_with = "super::nan_from_null")]
    pub gamma: f64,
    /// See `gamma`.
    #[serde(deserialize_with = "super::nan_from_null")]
    pub gamma_err: f64,
    /// eta from the g(r) slope at f_c (NaN until [`RateGroupFit::set_eta_gr`]).
    #[serde(deserialize_with = "super::nan_from_null")]
    pub eta_gr: f64,
    /// See `eta_gr`.
    #[serde(deserialize_with = "super::nan_from_null")]
    pub eta_gr_err: f64,
    /// eta = 2 beta/nu.
    #[serde(deserialize_with = "super::nan_from_null")]
    pub eta_beta: f64,
    /// eta = 2 - gamma/nu.
    #[serde(deserialize_with = "super::nan_from_null")]
    pub eta_gamma: f64,
    /// Fractal dimension from M ~ N^{d_f/2}.
    #[serde(deserialize_with = "super::nan_from_null")]
    pub d_f: f64,
    /// See `d_f`.
    #[serde(deserialize_with = "super::nan_from_null")]
    pub d_f_err: f64,
    /// Houdayer-Hartmann S at the P_s optimum (~1 for a collapse within errors).
    #[serde(deserialize_with = "super::nan_from_null")]
    pub quality: f64,
    /// Extras: beta/nu and gamma/nu with errors.
    #[serde(deserialize_with = "super::nan_from_null")]
    pub beta_over_nu: f64,
    /// See `beta_over_nu`.
    #[serde(deserialize_with = "super::nan_from_null")]
    pub beta_over_nu_err: f64,
    /// See `beta_over_nu`.
    #[serde(deserialize_with = "super::nan_from_null")]
    pub gamma_over_nu: f64,
    /// See `beta_over_nu`.
    #[serde(deserialize_with = "super::nan_from_null")]
    pub gamma_over_nu_err: f64,
    /// Errors of eta_beta and eta_gamma.
    #[serde(deserialize_with = "super::nan_from_null")]
    pub eta_beta_err: f64,
    /// See `eta_beta_err`.
    #[serde(deserialize_with = "super::nan_from_null")]
    pub eta_gamma_err: f64,
    /// Hyperscaling eta = 2 + d - 2 d_f, and its error.
    #[serde(deserialize_with = "super::nan_from_null")]
    pub eta_df: f64,
    /// See `eta_df`.
    #[serde(deserialize_with = "super::nan_from_null")]
    pub eta_df_err: f64,
    /// Mean P_s crossing of consecutive sizes, and its bootstrap error.
    #[serde(deserialize_with = "super::nan_from_null")]
    pub f_c_crossing: f64,
    /// See `f_c_crossing`.
    #[serde(deserialize_with = "super::nan_from_null")]
    pub f_c_crossing_err: f64,
    /// beta/nu from P_inf at f_c, and its error (cross-check of the collapse).
    #[serde(deserialize_with = "super::nan_from_null")]
    pub beta_over_nu_at_f_c: f64,
    /// See `beta_over_nu_at_f_c`.
    #[serde(deserialize_with = "super::nan_from_null")]
    pub beta_over_nu_at_f_c_err: f64,
    /// gamma/nu from chi at f_c, and its error.
    #[serde(deserialize_with = "super::nan_from_null")]
    pub gamma_over_nu_at_f_c: f64,
    /// See `gamma_over_nu_at_f_c`.
    #[serde(deserialize_with = "super::nan_from_null")]
    pub gamma_over_nu_at_f_c_err: f64,
    /// Quality-curvature half-widths (S = S_min + 1) of f_c, nu, beta/nu, gamma/nu.
    #[serde(deserialize_with = "super::nan_from_null")]
    pub f_c_width: f64,
    /// See `f_c_width`.
    #[serde(deserialize_with = "super::nan_from_null")]
    pub nu_width: f64,
    /// See `f_c_width`.
    #[serde(deserialize_with = "super::nan_from_null")]
    pub beta_over_nu_width: f64,
    /// See `f_c_width`.
    #[serde(deserialize_with = "super::nan_from_null")]
    pub gamma_over_nu_width: f64,
    /// S at the P_inf and chi optima.
    #[serde(deserialize_with = "super::nan_from_null")]
    pub quality_p_inf: f64,
    /// See `quality_p_inf`.
    #[serde(deserialize_with = "super::nan_from_null")]
    pub quality_chi: f64,
    /// Sizes used, smallest and largest N.
    pub n_sizes: usize,
    /// See `n_sizes`.
    pub n_min: usize,
    /// See `n_sizes`.
    pub n_max: usize,
    /// Fewest resampling units of any size, and bootstrap replicates that succeeded.
    pub resampling_units: usize,
    /// See `resampling_units`.
    pub bootstrap_replicates: usize,
    /// Finite-size drift: f_c, nu, beta/nu, gamma/nu, d_f refitted without the
    /// smallest size (NaN with fewer than 4 sizes). A difference from the full fit
    /// larger than the errors means corrections to scaling matter at these sizes.
    #[serde(deserialize_with = "super::nan_from_null")]
    pub f_c_without_smallest: f64,
    /// See `f_c_without_smallest`.
    #[serde(deserialize_with = "super::nan_from_null")]
    pub nu_without_smallest: f64,
    /// See `f_c_without_smallest`.
    #[serde(deserialize_with = "super::nan_from_null")]
    pub beta_over_nu_without_smallest: f64,
    /// See `f_c_without_smallest`.
    #[serde(deserialize_with = "super::nan_from_null")]
    pub gamma_over_nu_without_smallest: f64,
    /// See `f_c_without_smallest`.
    #[serde(deserialize_with = "super::nan_from_null")]
    pub d_f_without_smallest: f64,
    /// gamma from the collapse of chi_S = chi / (1 - P_max) (Stauffer's normalisation),
    /// beside `gamma` from SPEC's chi; and its error.
    #[serde(deserialize_with = "super::nan_from_null", default = "nan")]
    pub gamma_stauffer: f64,
    /// See `gamma_stauffer`.
    #[serde(deserialize_with = "super::nan_from_null", default = "nan")]
    pub gamma_stauffer_err: f64,
    /// gamma/nu from the chi_S collapse.
    #[serde(deserialize_with = "super::nan_from_null", default = "nan")]
    pub gamma_over_nu_stauffer: f64,
    /// See `gamma_over_nu_stauffer`.
    #[serde(deserialize_with = "super::nan_from_null", default = "nan")]
    pub gamma_over_nu_stauffer_err: f64,
    /// gamma/nu from chi_S(f_c) ~ N^{gamma/(d nu)}.
    #[serde(deserialize_with = "super::nan_from_null", default = "nan")]
    pub gamma_over_nu_stauffer_at_f_c: f64,
    /// See `gamma_over_nu_stauffer_at_f_c`.
    #[serde(deserialize_with = "super::nan_from_null", default = "nan")]
    pub gamma_over_nu_stauffer_at_f_c_err: f64,
    /// Collapse quality of chi_S.
    #[serde(deserialize_with = "super::nan_from_null", default = "nan")]
    pub quality_chi_stauffer: f64,
    /// gamma from the collapse of chi_ns, chi without isolated nodes (each adds 1 to
    /// chi: a non-critical background); NaN when a size's runs did not measure chi_ns.
    #[serde(deserialize_with = "super::nan_from_null", default = "nan")]
    pub gamma_ns: f64,
    /// See `gamma_ns`.
    #[serde(deserialize_with = "super::nan_from_null", default = "nan")]
    pub gamma_ns_err: f64,
    /// gamma/nu from the chi_ns collapse.
    #[serde(deserialize_with = "super::nan_from_null", default = "nan")]
    pub gamma_over_nu_ns: f64,
    /// See `gamma_over_nu_ns`.
    #[serde(deserialize_with = "super::nan_from_null", default = "nan")]
    pub gamma_over_nu_ns_err: f64,
    /// gamma/nu from chi_ns(f_c) ~ N^{gamma/(d nu)}.
    #[serde(deserialize_with = "super::nan_from_null", default = "nan")]
    pub gamma_over_nu_ns_at_f_c: f64,
    /// See `gamma_over_nu_ns_at_f_c`.
    #[serde(deserialize_with = "super::nan_from_null", default = "nan")]
    pub gamma_over_nu_ns_at_f_c_err: f64,
    /// Collapse quality of chi_ns.
    #[serde(deserialize_with = "super::nan_from_null", default = "nan")]
    pub quality_chi_ns: f64,
}

fn nan() -> f64 {
    f64::NAN
}

/// Everything one rate group's fits produced: the row plus the details for results.h5.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RateGroupFit {
    /// The exponents.csv row.
    pub row: ExponentsRow,
    /// Sizes N, ascending.
    pub n_particles: Vec<usize>,
    /// Full-data estimates (collapses with their curvature widths).
    pub estimates: Estimates,
    /// Bootstrap errors of M per size.
    #[serde(deserialize_with = "super::nans_from_nulls")]
    pub mass_err: Vec<f64>,
    /// Bootstrap errors of each crossing.
    #[serde(deserialize_with = "super::nans_from_nulls")]
    pub crossings_err: Vec<f64>,
    /// Options used.
    pub options: FitOptions,
}

impl RateGroupFit {
    /// Fill eta_gr from a g(r) fit at f_c.
    pub fn set_eta_gr(&mut self, fit: &EtaFit) {
        self.row.eta_gr = fit.eta;
        self.row.eta_gr_err = fit.eta_err;
    }
}

/// Thresholds of the largest size where its P_s is inside `band`: their spread sets
/// the initial simplex step of f_c.
fn transition_width(s: &SizeSeries, band: (f64, f64)) -> f64 {
    let inside: Vec<f64> = s
        .f_t
        .iter()
        .zip(&s.p_s)
        .filter(|(_, p)| (band.0..=band.1).contains(*p))
        .map(|(f, _)| *f)
        .collect();
    match (inside.first(), inside.last()) {
        (Some(a), Some(b)) if b > a => b - a,
        _ => {
            let span = s.f_t.last().unwrap_or(&1.0) - s.f_t.first().unwrap_or(&0.0);
            0.05 * span.max(1e-12)
        }
    }
}

/// Threshold where the P_s of `s` is nearest 1/2.
fn half_point(s: &SizeSeries) -> f64 {
    s.f_t
        .iter()
        .zip(&s.p_s)
        .min_by(|a, b| (a.1 - 0.5).abs().total_cmp(&(b.1 - 0.5).abs()))
        .map_or(f64::NAN, |(f, _)| *f)
}

/// The four series (P_s, P_inf, chi, P_max) of every size.
#[derive(Clone, Debug)]
struct GroupSeries {
    spanning: Vec<SizeSeries>,
    strength: Vec<SizeSeries>,
    susceptibility: Vec<SizeSeries>,
    stauffer: Vec<SizeSeries>,
    /// chi_ns of every size; None when some size did not measure it.
    without_singletons: Option<Vec<SizeSeries>>,
    largest: Vec<SizeSeries>,
}

impl GroupSeries {
    /// The same series without the smallest size (the finite-size drift).
    fn without_smallest(&self) -> GroupSeries {
        GroupSeries {
            spanning: self.spanning[1..].to_vec(),
            strength: self.strength[1..].to_vec(),
            susceptibility: self.susceptibility[1..].to_vec(),
            stauffer: self.stauffer[1..].to_vec(),
            without_singletons: self.without_singletons.as_ref().map(|s| s[1..].to_vec()),
            largest: self.largest[1..].to_vec(),
        }
    }

    /// The series of every size, from the resampling units the bootstrap draws from
    /// (computed once per size: each carries its exact P_s counts).
    fn of(groups: &[GroupCurves], resampler: &Resampler) -> GroupSeries {
        let each = |series: &dyn Fn(&GroupCurves, &[ThresholdSums]) -> SizeSeries| {
            groups
                .iter()
                .enumerate()
                .map(|(i, g)| series(g, resampler.units(i)))
                .collect::<Vec<_>>()
        };
        let get = |o| each(&|g, u| series_from_units(g, u, o));
        let chi_ns_known =
            (0..groups.len()).all(|i| resampler.units(i).iter().all(ThresholdSums::knows_chi_ns));
        GroupSeries {
            spanning: each(&super::spanning_series),
            strength: get(Observable::PercolationStrength),
            susceptibility: get(Observable::Susceptibility),
            stauffer: each(&super::stauffer_series),
            without_singletons: chi_ns_known
                .then(|| get(Observable::SusceptibilityWithoutSingletons)),
            largest: get(Observable::LargestFraction),
        }
    }

    /// The same series with the means of a replicate (errors and P_s window kept).
    fn with_means(&self, totals: &[ThresholdSums]) -> GroupSeries {
        let redo = |series: &[SizeSeries], o: Observable| -> Vec<SizeSeries> {
            series
                .iter()
                .zip(totals)
                .map(|(s, t)| {
                    let c = t.means(s.n_particles as usize);
                    SizeSeries {
                        y: c.get(o).to_vec(),
                        ..s.clone()
                    }
                })
                .collect()
        };
        GroupSeries {
            spanning: self
                .spanning
                .iter()
                .zip(totals)
                .map(|(s, t)| {
                    if t.spans_exact.len() == s.f_t.len() {
                        let frames = t.frames.max(1) as f64;
                        SizeSeries {
                            y: t.spans_exact.iter().map(|c| c / frames).collect(),
                            ..s.clone()
                        }
                    } else {
                        SizeSeries {
                            y: t.means(s.n_particles as usize).p_s,
                            ..s.clone()
                        }
                    }
                })
                .collect(),
            strength: redo(&self.strength, Observable::PercolationStrength),
            susceptibility: redo(&self.susceptibility, Observable::Susceptibility),
            stauffer: self
                .stauffer
                .iter()
                .zip(totals)
                .map(|(s, t)| SizeSeries {
                    y: super::stauffer_means(t, s.n_particles as usize),
                    ..s.clone()
                })
                .collect(),
            without_singletons: self
                .without_singletons
                .as_ref()
                .map(|s| redo(s, Observable::SusceptibilityWithoutSingletons)),
            largest: redo(&self.largest, Observable::LargestFraction),
        }
    }
}

/// Values of an observable at `f_c` per size (interpolated linearly in f_t; times N
/// when `times_n`, so that cluster fractions become masses) and `d` times the slope of
/// the weighted fit of ln(value) against ln N: the exponent of `value ~ N^{exponent/d}`.
fn at_critical_point(series: &[SizeSeries], f_c: f64, times_n: bool) -> (Vec<f64>, f64) {
    let factor = |s: &SizeSeries| if times_n { s.n_particles } else { 1.0 };
    let value: Vec<f64> = series
        .iter()
        .map(|s| interpolate(&s.f_t, &s.y, f_c).map_or(f64::NAN, |p| p * factor(s)))
        .collect();
    let err: Vec<f64> = series
        .iter()
        .map(|s| interpolate(&s.f_t, &s.dy, f_c).map_or(f64::NAN, |e| e * factor(s)))
        .collect();
    let ln_n: Vec<f64> = series.iter().map(|s| s.n_particles.ln()).collect();
    let ln_v: Vec<f64> = value.iter().map(|m| m.ln()).collect();
    let ln_err: Vec<f64> = value
        .iter()
        .zip(&err)
        .map(|(m, e)| (e / m).max(1e-6))
        .collect();
    let exponent = weighted_line(&ln_n, &ln_v, &ln_err).map_or(f64::NAN, |l| DIMENSION * l.slope);
    (value, exponent)
}

/// Where the P_s curves of consecutive sizes cross (on each replicate's own P_s, its
/// `y`), NaN where a pair does not.
fn pair_crossings(sp: &[SizeSeries], band: (f64, f64)) -> Vec<f64> {
    sp.windows(2)
        .map(|w| {
            let a = SizeSeries {
                p_s: w[0].y.clone(),
                ..w[0].clone()
            };
            let b = SizeSeries {
                p_s: w[1].y.clone(),
                ..w[1].clone()
            };
            collapse::crossing(&a, &b, band).unwrap_or(f64::NAN)
        })
        .collect()
}

/// The collapse's starting point on the full data: f_c at the mean crossing (else the
/// largest size's half point), nu from a scan there.
fn first_guess(sp: &[SizeSeries], crossings: &[f64], opts: &FitOptions) -> CollapseParams {
    let largest = sp.last().expect("at least three sizes");
    let (cm, _) = mean_and_std(crossings);
    let f0 = if cm.is_finite() {
        cm
    } else {
        half_point(largest)
    };
    let nu0 = collapse::scan_nu(sp, opts.window, f0, 0.0, opts.nu_range, 40);
    CollapseParams {
        f_c: f0,
        nu: nu0,
        kappa: 0.0,
    }
}

/// Run the chain of fits once. `start` (the full-data estimates) skips the scans.
fn estimate(
    gs: &GroupSeries,
    opts: &FitOptions,
    start: Option<&Estimates>,
    widths: bool,
) -> Result<Estimates, ScalingError> {
    let sp = &gs.spanning;
    let crossings = pair_crossings(sp, opts.crossing_band);
    let largest = sp.last().expect("at least three sizes");
    let f_step = 0.5 * transition_width(largest, (0.1, 0.9));
    let run = if widths {
        collapse::fit_with_widths
    } else {
        collapse::fit
    };

    let p0 = match start {
        Some(e) => e.spanning.params,
        None => first_guess(sp, &crossings, opts),
    };
    let spanning = run(
        sp,
        opts.window,
        Free::CriticalPointAndNu,
        p0,
        &[f_step, 0.1 * p0.nu],
    )?;
    let (f_c, nu) = (spanning.params.f_c, spanning.params.nu);

    let collapses = amplitude_collapses(gs, opts, start, run, (f_c, nu))?;
    let gamma_over_nu_ns_at_f_c = gs
        .without_singletons
        .as_ref()
        .map_or(f64::NAN, |series| at_critical_point(series, f_c, false).1);

    let (mass, d_f) = at_critical_point(&gs.largest, f_c, true);
    let (_, minus_beta_over_nu) = at_critical_point(&gs.strength, f_c, false);
    let (_, gamma_over_nu) = at_critical_point(&gs.susceptibility, f_c, false);
    let (_, gamma_over_nu_stauffer) = at_critical_point(&gs.stauffer, f_c, false);
    Ok(Estimates {
        spanning,
        strength: collapses.strength,
        susceptibility: collapses.susceptibility,
        susceptibility_stauffer: collapses.susceptibility_stauffer,
        crossings,
        mass,
        d_f,
        beta_over_nu_at_f_c: -minus_beta_over_nu,
        gamma_over_nu_at_f_c: gamma_over_nu,
        gamma_over_nu_stauffer_at_f_c: gamma_over_nu_stauffer,
        susceptibility_ns: collapses.susceptibility_ns,
        gamma_over_nu_ns_at_f_c,
    })
}

/// The amplitude collapses at the P_s collapse's critical point.
struct AmplitudeCollapses {
    strength: CollapseFit,
    susceptibility: CollapseFit,
    susceptibility_stauffer: CollapseFit,
    susceptibility_ns: Option<CollapseFit>,
}

/// A collapse fit (`collapse::fit`, or `collapse::fit_with_widths` for the full data).
type CollapseRun =
    fn(&[SizeSeries], Window, Free, CollapseParams, &[f64]) -> Result<CollapseFit, ScalingError>;

/// The amplitude exponents kappa of P_inf (-beta/nu), chi, chi_S (gamma/nu) and chi
/// without isolated nodes, each collapsed at the P_s fit's (f_c, nu) from a kappa
/// scan (or, for a replicate, from the full data's kappa). chi_ns that fails to
/// collapse is left out, not the whole fit.
fn amplitude_collapses(
    gs: &GroupSeries,
    opts: &FitOptions,
    start: Option<&Estimates>,
    run: CollapseRun,
    (f_c, nu): (f64, f64),
) -> Result<AmplitudeCollapses, ScalingError> {
    let amplitude = |series: &[SizeSeries], range: (f64, f64), previous: Option<f64>| {
        let window = opts.amplitude_window.unwrap_or(opts.window);
        let k0 =
            previous.unwrap_or_else(|| collapse::scan_kappa(series, window, f_c, nu, range, 61));
        run(
            series,
            window,
            Free::AmplitudeExponent,
            CollapseParams { f_c, nu, kappa: k0 },
            &[0.05],
        )
    };
    let strength = amplitude(
        &gs.strength,
        (-1.5, 0.5),
        start.map(|e| e.strength.params.kappa),
    )?;
    let susceptibility = amplitude(
        &gs.susceptibility,
        (0.0, 3.0),
        start.map(|e| e.susceptibility.params.kappa),
    )?;
    let susceptibility_stauffer = amplitude(
        &gs.stauffer,
        (0.0, 3.0),
        start.map(|e| e.susceptibility_stauffer.params.kappa),
    )?;
    let susceptibility_ns = gs.without_singletons.as_ref().and_then(|series| {
        amplitude(
            series,
            (0.0, 3.0),
            start.and_then(|e| e.susceptibility_ns.as_ref().map(|c| c.params.kappa)),
        )
        .ok()
    });
    Ok(AmplitudeCollapses {
        strength,
        susceptibility,
        susceptibility_stauffer,
        susceptibility_ns,
    })
}

/// The sizes N of `groups` (sorted by N): at least three, all distinct, and all of one
/// rate, phi and Kn.
fn distinct_sizes_of_one_group(groups: &[GroupCurves]) -> Result<Vec<usize>, ScalingError> {
    let sizes: Vec<usize> = groups.iter().map(|g| g.key.n_particles).collect();
    if sizes.windows(2).any(|w| w[0] == w[1]) {
        return Err(ScalingError::Inconsistent(format!(
            "two groups with the same N in one rate group: {sizes:?}"
        )));
    }
    if groups.len() < 3 {
        return Err(ScalingError::TooFewSizes {
            needed: 3,
            found: groups.len(),
        });
    }
    let k0 = &groups[0].key;
    for g in &groups[1..] {
        let same = crate::group::GroupKey {
            n_particles: k0.n_particles,
            ..g.key.clone()
        };
        if !same.same_group(k0) {
            return Err(ScalingError::Inconsistent(format!(
                "rate/phi/kn differ: {:?} vs {:?}",
                k0, g.key
            )));
        }
    }
    Ok(sizes)
}

/// The row of exponents.csv: the full-data estimates, their errors (the sd over the
/// bootstrap replicates, by [`Estimates::scalars`] index) and the fit without the
/// smallest size (`drift`, NaN with fewer than four sizes).
fn exponents_row(
    rate: f64,
    full: &Estimates,
    replicates: &[Estimates],
    drift: &[f64; 16],
    sizes: &[usize],
    resampling_units: usize,
) -> ExponentsRow {
    let spread = |i: usize| {
        mean_and_std(
            &replicates
                .iter()
                .map(|e| e.scalars()[i])
                .collect::<Vec<_>>(),
        )
        .1
    };
    let eta_df_of = |d_f: f64| 2.0 + DIMENSION - 2.0 * d_f;
    let (f_c, nu) = (full.spanning.params.f_c, full.spanning.params.nu);
    let (bn, gn) = (full.beta_over_nu(), full.gamma_over_nu());
    ExponentsRow {
        rate,
        f_c,
        f_c_err: spread(0),
        nu,
        nu_err: spread(1),
        beta: bn * nu,
        beta_err: spread(4),
        gamma: gn * nu,
        gamma_err: spread(5),
        eta_gr: f64::NAN,
        eta_gr_err: f64::NAN,
        eta_beta: 2.0 * bn,
        eta_gamma: 2.0 - gn,
        d_f: full.d_f,
        d_f_err: spread(6),
        quality: full.spanning.quality,
        beta_over_nu: bn,
        beta_over_nu_err: spread(2),
        gamma_over_nu: gn,
        gamma_over_nu_err: spread(3),
        eta_beta_err: 2.0 * spread(2),
        eta_gamma_err: spread(3),
        eta_df: eta_df_of(full.d_f),
        eta_df_err: 2.0 * spread(6),
        f_c_crossing: full.crossing_mean(),
        f_c_crossing_err: spread(7),
        beta_over_nu_at_f_c: full.beta_over_nu_at_f_c,
        beta_over_nu_at_f_c_err: spread(8),
        gamma_over_nu_at_f_c: full.gamma_over_nu_at_f_c,
        gamma_over_nu_at_f_c_err: spread(9),
        f_c_width: full.spanning.width_f_c,
        nu_width: full.spanning.width_nu,
        beta_over_nu_width: full.strength.width_kappa,
        gamma_over_nu_width: full.susceptibility.width_kappa,
        quality_p_inf: full.strength.quality,
        quality_chi: full.susceptibility.quality,
        n_sizes: sizes.len(),
        n_min: sizes[0],
        n_max: sizes[sizes.len() - 1],
        resampling_units,
        bootstrap_replicates: replicates.len(),
        f_c_without_smallest: drift[0],
        nu_without_smallest: drift[1],
        beta_over_nu_without_smallest: drift[2],
        gamma_over_nu_without_smallest: drift[3],
        d_f_without_smallest: drift[6],
        gamma_stauffer: full.susceptibility_stauffer.params.kappa * nu,
        gamma_stauffer_err: spread(12),
        gamma_over_nu_stauffer: full.susceptibility_stauffer.params.kappa,
        gamma_over_nu_stauffer_err: spread(10),
        gamma_over_nu_stauffer_at_f_c: full.gamma_over_nu_stauffer_at_f_c,
        gamma_over_nu_stauffer_at_f_c_err: spread(11),
        quality_chi_stauffer: full.susceptibility_stauffer.quality,
        gamma_ns: full.gamma_over_nu_ns() * nu,
        gamma_ns_err: spread(15),
        gamma_over_nu_ns: full.gamma_over_nu_ns(),
        gamma_over_nu_ns_err: spread(13),
        gamma_over_nu_ns_at_f_c: full.gamma_over_nu_ns_at_f_c,
        gamma_over_nu_ns_at_f_c_err: spread(14),
        quality_chi_ns: full
            .susceptibility_ns
            .as_ref()
            .map_or(f64::NAN, |c| c.quality),
    }
}

/// The sd over the replicates of each of the first `n` entries of a per-size estimate.
fn per_size_spread(
    replicates: &[Estimates],
    f: &dyn Fn(&Estimates) -> &Vec<f64>,
    n: usize,
) -> Vec<f64> {
    (0..n)
        .map(|j| mean_and_std(&replicates.iter().map(|e| f(e)[j]).collect::<Vec<_>>()).1)
        .collect()
}

/// Fit one rate group: `groups` are the sizes (at least three distinct N, same rate,
/// phi, Kn), in any order.
pub fn fit_rate_group(
    groups: &[GroupCurves],
    opts: &FitOptions,
) -> Result<RateGroupFit, ScalingError> {
    let mut groups: Vec<GroupCurves> = groups.to_vec();
    groups.sort_by_key(|g| g.key.n_particles);
    let sizes = distinct_sizes_of_one_group(&groups)?;
    let k0 = &groups[0].key;
    let resampler = Resampler::new(&groups);
    if let Some(g) = groups.iter().find(|g| g.resampling_units().len() < 2) {
        return Err(ScalingError::Inconsistent(format!(
            "size N = {} has {} resampling unit(s): errors need several runs, or one run split into blocks \
             (RunSums::from_frames with autocorrelation::block_length)",
            g.key.n_particles,
            g.resampling_units().len()
        )));
    }
    let gs = GroupSeries::of(&groups, &resampler);
    let full = estimate(&gs, opts, None, true)?;
    let replicates: Vec<Estimates> = (0..opts.bootstrap)
        .into_par_iter()
        .filter_map(|k| {
            let mut rng = Pcg64::seed_from_u64(opts.seed.wrapping_add(k as u64));
            let totals = resampler.replicate(&mut rng);
            estimate(&gs.with_means(&totals), opts, Some(&full), false).ok()
        })
        .collect();
    let drift = if groups.len() >= 4 {
        estimate(&gs.without_smallest(), opts, Some(&full), false)
            .map_or([f64::NAN; 16], |e| e.scalars())
    } else {
        [f64::NAN; 16]
    };
    let row = exponents_row(
        k0.rate.unwrap_or(f64::NAN),
        &full,
        &replicates,
        &drift,
        &sizes,
        resampler.min_units(),
    );
    Ok(RateGroupFit {
        row,
        n_particles: sizes.clone(),
        mass_err: per_size_spread(&replicates, &|e| &e.mass, sizes.len()),
        crossings_err: per_size_spread(&replicates, &|e| &e.crossings, sizes.len() - 1),
        estimates: full,
        options: *opts,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::group::GroupKey;
    use crate::reduce::curves::RunSums;
    use crate::reduce::scaling::power_law::gaussian;

    /// A planted rate group: P_s = G1(x), P_inf = N^{-bn/d} G2(x), chi = N^{gn/d} G3(x),
    /// P_max = N^{-bn/d} G4(x), x = N^{1/(d nu)} (f - f_c); each of `runs` runs of
    /// `frames` frames carries Gaussian noise of binomial size (P_s) or `rel` relative.
    fn planted_group(
        n: usize,
        f_c: f64,
        nu: f64,
        bn: f64,
        gn: f64,
        runs: usize,
        seed: u64,
    ) -> GroupCurves {
        let (frames, rel) = (100.0, 0.05);
        let thresholds: Vec<f64> = (0..201)
            .map(|k| f_c - 0.1 + 0.2 * k as f64 / 200.0)
            .collect();
        let nf = n as f64;
        let mut rng = Pcg64::seed_from_u64(seed);
        let runs = (0..runs)
            .map(|r| {
                let mut s = ThresholdSums::zeros(thresholds.len());
                s.frames = frames as u64;
                for (k, f) in thresholds.iter().enumerate() {
                    let x = nf.powf(1.0 / (DIMENSION * nu)) * (f - f_c);
                    let p = 0.5 * (1.0 - (1.5 * x).tanh());
                    let g2 = 1.0 / (1.0 + (3.0 * x).exp());
                    let g3 = 0.05 * (-(x - 0.3) * (x - 0.3)).exp();
                    let g4 = 0.3 + g2;
                    let noisy = |v: f64, rng: &mut Pcg64| v * (1.0 + rel * gaussian(rng));
                    let ps = frames * p + (frames * p * (1.0 - p)).sqrt() * gaussian(&mut rng);
                    s.wrap_any[k] = ps.clamp(0.0, frames);
                    s.largest_wrap[k] =
                        frames * nf * noisy(nf.powf(-bn / DIMENSION) * g2, &mut rng);
                    s.chi_sum[k] = frames * nf * noisy(nf.powf(gn / DIMENSION) * g3, &mut rng);
                    s.largest[k] = frames * nf * noisy(nf.powf(-bn / DIMENSION) * g4, &mut rng);
                }
                RunSums {
                    run: format!("planted {n} {r}"),
                    block_frames: frames as usize,
                    blocks: vec![s],
                    first_spanning: Vec::new(),
                }
            })
            .collect();
        GroupCurves {
            key: GroupKey {
                n_particles: n,
                rate: Some(1e-4),
                phi: Some(0.86),
                kn: Some(1.0),
            },
            thresholds,
            threshold_unit: Default::default(),
            runs,
        }
    }

    #[test]
    fn recovers_planted_exponents_within_bootstrap_errors() {
        // Rigidity-percolation-like values (SPEC §6), paper sizes.
        let (f_c, nu, bn, gn) = (0.42, 1.21, 0.18 / 1.21, 2.06 / 1.21);
        let groups: Vec<GroupCurves> = [2048, 4096, 8192, 16384, 32768]
            .iter()
            .enumerate()
            .map(|(i, &n)| planted_group(n, f_c, nu, bn, gn, 40, 11 + i as u64))
            .collect();
        let fit = fit_rate_group(
            &groups,
            &FitOptions {
                bootstrap: 100,
                ..Default::default()
            },
        )
        .unwrap();
        let r = &fit.row;
        assert_eq!(
            (r.n_sizes, r.n_min, r.n_max, r.resampling_units),
            (5, 2048, 32768, 40)
        );
        assert!(r.bootstrap_replicates >= 95, "{r:?}");
        assert_eq!(r.rate, 1e-4);
        let d_f = DIMENSION - bn; // M ~ N^{1 - bn/d} = N^{d_f/d}
        for (name, v, e, want) in [
            ("f_c", r.f_c, r.f_c_err, f_c),
            ("f_c crossing", r.f_c_crossing, r.f_c_crossing_err, f_c),
            ("nu", r.nu, r.nu_err, nu),
            ("beta/nu", r.beta_over_nu, r.beta_over_nu_err, bn),
            ("gamma/nu", r.gamma_over_nu, r.gamma_over_nu_err, gn),
            ("beta", r.beta, r.beta_err, 0.18),
            ("gamma", r.gamma, r.gamma_err, 2.06),
            ("d_f", r.d_f, r.d_f_err, d_f),
            (
                "beta/nu at f_c",
                r.beta_over_nu_at_f_c,
                r.beta_over_nu_at_f_c_err,
                bn,
            ),
            (
                "gamma/nu at f_c",
                r.gamma_over_nu_at_f_c,
                r.gamma_over_nu_at_f_c_err,
                gn,
            ),
        ] {
            assert!(
                e > 0.0 && e < 0.1 * want.abs(),
                "{name}: error {e} not informative"
            );
            assert!(
                (v - want).abs() < 3.0 * e,
                "{name}: {v} +- {e} vs planted {want}"
            );
        }
        assert!((r.eta_beta - 2.0 * bn).abs() < 3.0 * r.eta_beta_err);
        assert!((r.eta_df - (2.0 + DIMENSION - 2.0 * d_f)).abs() < 3.0 * r.eta_df_err);
        assert!(r.quality > 0.2 && r.quality < 3.0, "S = {}", r.quality);
        assert!(r.nu_width.is_finite() && r.f_c_width.is_finite());
        // No corrections to scaling were planted: dropping the smallest size moves
        // nothing beyond the (larger) statistical error of four sizes.
        for (name, v, e, want) in [
            ("nu", r.nu_without_smallest, r.nu_err, nu),
            (
                "gamma/nu",
                r.gamma_over_nu_without_smallest,
                r.gamma_over_nu_err,
                gn,
            ),
            ("d_f", r.d_f_without_smallest, r.d_f_err, d_f),
        ] {
            assert!(
                (v - want).abs() < 6.0 * e,
                "{name} without smallest: {v} vs {want} (+- {e})"
            );
        }
        // The details round-trip through JSON (results.h5 / fits.json), NaN included.
        let mut with_nan = fit.clone();
        with_nan.estimates.crossings[0] = f64::NAN;
        let json = serde_json::to_string(&with_nan).unwrap();
        let back: RateGroupFit = serde_json::from_str(&json).unwrap();
        assert!(back.row.eta_gr.is_nan() && back.estimates.crossings[0].is_nan());
        assert_eq!(back.row.values()[..9], with_nan.row.values()[..9]);
    }

    #[test]
    fn a_size_without_resampling_units_is_refused() {
        let mut groups: Vec<GroupCurves> = [1024, 4096, 16384]
            .iter()
            .map(|&n| planted_group(n, 0.4, 1.3, 0.1, 1.8, 5, 1))
            .collect();
        groups[1].runs.truncate(1);
        let err = fit_rate_group(&groups, &FitOptions::default()).unwrap_err();
        assert!(err.to_string().contains("N = 4096"), "{err}");
    }

    #[test]
    fn fewer_than_three_sizes_is_refused() {
        let groups: Vec<GroupCurves> = [1024, 4096]
            .iter()
            .map(|&n| planted_group(n, 0.4, 1.3, 0.1, 1.8, 5, 1))
            .collect();
        assert!(matches!(
            fit_rate_group(&groups, &FitOptions::default()),
            Err(ScalingError::TooFewSizes { .. })
        ));
    }
}

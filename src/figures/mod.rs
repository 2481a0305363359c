//! The paper's five figures (SPEC §7), drawn with plotters as PNG and SVG:
//!
//! - `fig1_snapshots`: one frame's force network below, at and above f_c ([`snapshot`]);
//! - `fig2_fss`: P_s, P_inf, chi against f_t for each N, with the collapses as insets ([`fss`]);
//! - `fig3_exponents`: nu, beta, gamma against the shear rate ([`exponents`]);
//! - `fig4_eta`: eta direct, from hyperscaling, and 2(2 - d_f) against the rate;
//! - `fig5_rate_law`: nu - nu_RP and gamma - gamma_RP against the reduced rate;
//! - `fig_drift`: nu, beta/nu, gamma/nu fitted on subsets of one rate's sizes, against
//!   the smallest N of the subset ([`drift`]; `shearperc drift`).
//!
//! Figures 1-2 come from `results.h5` alone; Figs 3-5 and the insets of Fig. 2
//! need the scaling fits, passed in as the plain structs [`ExponentsRow`],
//! [`RateLaw`] and [`Collapse`] (this module never fits anything). A figure whose
//! data are missing is skipped, and [`FigureReport::skipped`] says why.
//! Units: forces in Kn·d0, lengths in d0, rates in 1/tau0.

pub mod drift;
pub mod eta;
pub mod exponents;
pub mod fss;
pub mod rate_law;
pub mod snapshot;
pub(crate) mod style;
pub mod widths;

use crate::error::Result;
use crate::reduce::critical::Snapshot;
use crate::reduce::curves::GroupCurves;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

pub use crate::reduce::scaling::exponents::ExponentsRow;
pub use crate::reduce::scaling::power_law::RateLaw;
pub use crate::reference::{random_percolation, rigidity_percolation as rp};

/// Parameters of the Fig. 2 collapses: x = N^(1/(2 nu)) (f_t - f_c) and
/// y = P_s, P_inf N^(beta/(2 nu)), chi N^(-gamma/(2 nu)). Errors (NaN when
/// unknown) are only printed in the insets.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Collapse {
    /// Critical threshold (Kn·d0).
    pub f_c: f64,
    /// nu.
    pub nu: f64,
    /// Error of nu.
    #[serde(default = "nan")]
    pub nu_err: f64,
    /// beta.
    pub beta: f64,
    /// Error of beta.
    #[serde(default = "nan")]
    pub beta_err: f64,
    /// gamma.
    pub gamma: f64,
    /// Error of gamma.
    #[serde(default = "nan")]
    pub gamma_err: f64,
}

fn nan() -> f64 {
    f64::NAN
}

impl From<&ExponentsRow> for Collapse {
    fn from(p: &ExponentsRow) -> Collapse {
        Collapse {
            f_c: p.f_c,
            nu: p.nu,
            nu_err: p.nu_err,
            beta: p.beta,
            beta_err: p.beta_err,
            gamma: p.gamma,
            gamma_err: p.gamma_err,
        }
    }
}

/// Fit results the figures draw, filled by the caller from the scaling fits.
#[derive(Clone, Debug, Default)]
pub struct FitInputs {
    /// One point per rate group (Figs 3-5); empty: Figs 3-5 are skipped.
    pub exponents: Vec<ExponentsRow>,
    /// The rate law (Fig. 5); None: Fig. 5 is skipped.
    pub rate_law: Option<RateLaw>,
    /// Collapse of the Fig. 2 rate group. None: taken from the exponent point with
    /// that rate, if any; otherwise Fig. 2 is drawn without insets.
    pub collapse: Option<Collapse>,
}

impl FitInputs {
    /// Read the fit outputs the analyzer writes beside results.h5 (SPEC §7):
    /// `dir/exponents.csv` ([`crate::output::exponents_csv`]) and `dir/rate_law.json`
    /// ([`crate::output::rate_law_json`]). A missing file gives no points / no rate
    /// law; a rate law without `rc` is left out (Fig. 5 needs it).
    pub fn read(dir: &Path) -> Result<FitInputs> {
        Ok(FitInputs {
            exponents: crate::output::exponents_csv::read(&dir.join("exponents.csv"))?,
            rate_law: crate::output::rate_law_json::read(&dir.join("rate_law.json")),
            collapse: None,
        })
    }
}

/// Choices that are not data.
#[derive(Clone, Debug, Default)]
pub struct FigureOptions {
    /// Rate group of Fig. 2 (1/tau0); None: the lowest known rate.
    pub fig2_rate: Option<f64>,
}

/// Everything the figures draw, already read.
#[derive(Clone, Debug, Default)]
pub struct FigureData {
    /// Percolation curves per group (`/groups` of results.h5).
    pub groups: Vec<GroupCurves>,
    /// The Fig. 1 frame (`/snapshot`).
    pub snapshot: Option<Snapshot>,
    /// Fit results.
    pub fits: FitInputs,
}

/// A figure written as PNG and SVG.
#[derive(Clone, Debug, Serialize)]
pub struct DrawnFigure {
    /// Base name (`fig1_snapshots`, ...).
    pub name: String,
    /// The PNG file.
    pub png: PathBuf,
    /// The SVG file.
    pub svg: PathBuf,
    /// What the figure shows, in one line (e.g. which rate group).
    pub note: String,
}

/// A figure not drawn, and why.
#[derive(Clone, Debug, Serialize)]
pub struct SkippedFigure {
    /// Base name.
    pub name: String,
    /// Which data were missing.
    pub reason: String,
}

/// What [`draw_figures`] did.
#[derive(Clone, Debug, Default, Serialize)]
pub struct FigureReport {
    /// Figures written.
    pub drawn: Vec<DrawnFigure>,
    /// Figures skipped for lack of data.
    pub skipped: Vec<SkippedFigure>,
}

impl FigureReport {
    /// One line per figure, for logs and REPORT.md.
    pub fn lines(&self) -> Vec<String> {
        let mut out: Vec<String> = self
            .drawn
            .iter()
            .map(|d| format!("{}: drawn ({}) -> {}", d.name, d.note, d.png.display()))
            .collect();
        out.extend(
            self.skipped
                .iter()
                .map(|s| format!("{}: skipped, {}", s.name, s.reason)),
        );
        out
    }

    /// Record one figure's outcome under `name`.
    pub fn push(&mut self, name: &str, outcome: Result<Outcome>) -> Result<()> {
        match outcome? {
            Outcome::Drawn { png, svg, note } => self.drawn.push(DrawnFigure {
                name: name.into(),
                png,
                svg,
                note,
            }),
            Outcome::Skipped(reason) => self.skipped.push(SkippedFigure {
                name: name.into(),
                reason,
            }),
        }
        Ok(())
    }
}

/// Result of one figure function.
#[derive(Clone, Debug)]
pub enum Outcome {
    /// Written.
    Drawn {
        /// PNG path.
        png: PathBuf,
        /// SVG path.
        svg: PathBuf,
        /// What it shows.
        note: String,
    },
    /// Not drawn, with the reason.
    Skipped(String),
}

/// Base names of the figures (SPEC §7), in order.
pub use crate::output::FIGURE_NAMES;

/// Draw every figure the data allow into `out_dir` (created if needed).
/// Errors are I/O or drawing failures; missing data only skip a figure.
pub fn draw_figures(
    data: &FigureData,
    out_dir: &Path,
    options: &FigureOptions,
) -> Result<FigureReport> {
    // Fig. 1 (every link of a frame: the largest by far) beside the others, on the
    // thread pool; the report keeps the figures' order.
    let (fig1, others) = rayon::join(
        || match &data.snapshot {
            Some(s) => snapshot::fig1_snapshots(s, out_dir),
            None => Ok(Outcome::Skipped("results.h5 holds no /snapshot".into())),
        },
        || {
            [
                fss::fig2_fss(&data.groups, &data.fits, options.fig2_rate, out_dir),
                exponents::fig3_exponents(&data.fits.exponents, out_dir),
                eta::fig4_eta(&data.fits.exponents, out_dir),
                rate_law::fig5_rate_law(&data.fits.exponents, data.fits.rate_law.as_ref(), out_dir),
            ]
        },
    );
    let mut report = FigureReport::default();
    for (name, outcome) in FIGURE_NAMES.iter().zip(std::iter::once(fig1).chain(others)) {
        report.push(name, outcome)?;
    }
    Ok(report)
}

/// Read `results.h5` (curves and snapshot) and draw every figure the data and
/// `fits` allow into `out_dir`: what the analyzer calls after the fits, and
/// what `shearperc figures results.h5` calls.
pub fn draw_from_results(
    results_h5: &Path,
    fits: &FitInputs,
    out_dir: &Path,
    options: &FigureOptions,
) -> Result<FigureReport> {
    let data = FigureData {
        groups: crate::output::results_h5::read_groups(results_h5)?,
        snapshot: crate::output::results_h5::read_snapshot(results_h5)?,
        fits: fits.clone(),
    };
    draw_figures(&data, out_dir, options)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fit_files_read_back() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("exponents.csv"), "rate,nu\n1e-5,1.21\n").unwrap();
        std::fs::write(
            dir.path().join("rate_law.json"),
            r#"{"rc": 1e-5, "a": 0.027, "a_err": 0.004, "b": 0.73, "b_err": 0.04, "a'": 0.046, "a'_err": 0.005}"#,
        )
        .unwrap();
        let f = FitInputs::read(dir.path()).unwrap();
        assert_eq!(f.exponents.len(), 1);
        let law = f.rate_law.unwrap();
        assert_eq!(
            (law.a_prime, law.a_prime_err, law.nu_rp),
            (0.046, 0.005, 1.21)
        );
        let none = FitInputs::read(&dir.path().join("absent")).unwrap();
        assert!(none.exponents.is_empty() && none.rate_law.is_none());
    }
}

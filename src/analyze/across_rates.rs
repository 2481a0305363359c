//! `shearperc rate-law`: the nu(rate) law across several analyses. Each analysis holds
//! one threshold grid, and with absolute thresholds every rate has its own (the
//! campaign's per-rate grids), so a study of many rates is analysed rate by rate and
//! combined here: the analyses' exponents.csv rows into one exponents.csv, the law
//! fitted over them (SPEC §5, three rates above rc or more), and Figs. 3-5 drawn from
//! them beside the paper's law.

use crate::error::{Error, Result};
use crate::figures::exponents::{fig3_exponents, fig4_eta, fig5_rate_law};
use crate::figures::Outcome;
use crate::output::{exponents_csv, rate_law_json};
use crate::reduce::scaling::exponents::ExponentsRow;
use crate::reduce::scaling::power_law::{fit_rate_law, RateLaw, RateLawOptions, RatePoint};
use std::path::{Path, PathBuf};

/// What the combination produced.
#[derive(Debug)]
pub struct AcrossRates {
    /// Every analysis' rows, sorted by rate.
    pub rows: Vec<ExponentsRow>,
    /// The law, when fitted.
    pub law: Option<RateLaw>,
    /// Why the law was not fitted, or figure notes.
    pub notes: Vec<String>,
}

/// Read each analysis directory's exponents.csv, fit the law, and write
/// `out/exponents.csv`, `out/rate_law.json` (when fitted) and `out/figures/fig3-5`.
/// Two analyses with a row at the same rate are refused (which one would be meant?).
pub fn combine_rates(
    analyses: &[PathBuf],
    out: &Path,
    options: &RateLawOptions,
) -> Result<AcrossRates> {
    let mut rows: Vec<(ExponentsRow, PathBuf)> = Vec::new();
    for dir in analyses {
        let path = dir.join("exponents.csv");
        if !path.exists() {
            return Err(Error::input(
                &path,
                "no exponents.csv: is this an analysis directory of shearperc-analyze with three or more sizes?",
            ));
        }
        for row in exponents_csv::read(&path)? {
            if let Some((_, other)) = rows.iter().find(|(r, _)| same_rate(r.rate, row.rate)) {
                return Err(Error::input(
                    &path,
                    format!(
                        "rate {} is fitted here and in {} too: give each rate once",
                        row.rate,
                        other.join("exponents.csv").display()
                    ),
                ));
            }
            rows.push((row, dir.clone()));
        }
    }
    let mut rows: Vec<ExponentsRow> = rows.into_iter().map(|(r, _)| r).collect();
    rows.sort_by(|a, b| a.rate.total_cmp(&b.rate));
    let mut notes = Vec::new();
    let points: Vec<RatePoint> = rows
        .iter()
        .map(RatePoint::from)
        .filter(|p| p.rate.is_finite())
        .collect();
    let above = points.iter().filter(|p| p.rate > options.rc).count();
    let law = if above < 3 {
        notes.push(format!(
            "rate law not fitted: {above} fitted rate(s) above rc = {}, it needs three",
            options.rc
        ));
        None
    } else {
        match fit_rate_law(&points, options) {
            Ok(law) => Some(law),
            Err(e) => {
                notes.push(format!("rate law fit failed: {e}"));
                None
            }
        }
    };
    crate::output::create_out_dir(out)?;
    exponents_csv::write(&out.join("exponents.csv"), &rows)?;
    let law_path = out.join("rate_law.json");
    match &law {
        Some(l) => {
            rate_law_json::write(&law_path, l)?;
        }
        // A law file from an earlier combination must not outlive the rows it fitted.
        None => match std::fs::remove_file(&law_path) {
            Ok(()) => {}
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
            Err(e) => return Err(Error::io(&law_path, e)),
        },
    }
    let figures = out.join("figures");
    std::fs::create_dir_all(&figures).map_err(|e| Error::io(&figures, e))?;
    for (name, outcome) in [
        ("fig3_exponents", fig3_exponents(&rows, &figures)?),
        ("fig4_eta", fig4_eta(&rows, &figures)?),
        (
            "fig5_rate_law",
            fig5_rate_law(&rows, law.as_ref(), &figures)?,
        ),
    ] {
        notes.push(match outcome {
            Outcome::Drawn { png, note, .. } => {
                format!("{name}: drawn ({note}) -> {}", png.display())
            }
            Outcome::Skipped(why) => format!("{name}: skipped ({why})"),
        });
    }
    Ok(AcrossRates { rows, law, notes })
}

fn same_rate(a: f64, b: f64) -> bool {
    (a.is_nan() && b.is_nan()) || (a - b).abs() <= 1e-9 * a.abs().max(b.abs())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn analysis(dir: &Path, rate: f64, nu: f64) -> PathBuf {
        let d = dir.join(format!("rate{rate}"));
        std::fs::create_dir_all(&d).unwrap();
        let row = ExponentsRow {
            rate,
            nu,
            nu_err: 0.05,
            gamma: 2.06 + 1.7 * (nu - 1.21),
            gamma_err: 0.1,
            ..ExponentsRow::default()
        };
        exponents_csv::write(&d.join("exponents.csv"), &[row]).unwrap();
        d
    }

    #[test]
    fn three_rates_give_the_law_and_a_repeated_rate_is_refused() {
        let tmp = tempfile::tempdir().unwrap();
        // nu - 1.21 = 0.027 x^0.73 exactly at three rates.
        let dirs: Vec<PathBuf> = [1e-4, 4e-4, 1e-3]
            .iter()
            .map(|&r| {
                let x: f64 = (r - 1e-5) / 1e-5;
                analysis(tmp.path(), r, 1.21 + 0.027 * x.powf(0.73))
            })
            .collect();
        let out = tmp.path().join("all");
        let c = combine_rates(&dirs, &out, &RateLawOptions::default()).unwrap();
        assert_eq!(c.rows.len(), 3);
        let law = c.law.expect("fitted");
        assert!(
            (law.b - 0.73).abs() < 1e-3 && (law.a - 0.027).abs() < 1e-4,
            "{law:?}"
        );
        assert!(out.join("rate_law.json").exists());
        assert!(out.join("figures/fig5_rate_law.png").exists());

        let again = [dirs[0].clone(), dirs[0].clone()];
        let e = combine_rates(&again, &out, &RateLawOptions::default()).unwrap_err();
        assert!(e.to_string().contains("give each rate once"), "{e}");

        let c = combine_rates(&dirs[..1], &out, &RateLawOptions::default()).unwrap();
        assert!(c.law.is_none() && !out.join("rate_law.json").exists());
        assert!(c.notes[0].contains("needs three"), "{:?}", c.notes);
    }
}

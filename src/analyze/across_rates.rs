//! `shearperc rate-law`: the nu(rate) law across several analyses. Each analysis holds
//! one threshold grid, and with absolute thresholds every rate has its own (the
//! campaign's per-rate grids), so a study of many rates is analyzed rate by rate and
//! combined here: the analyses' exponents.csv rows into one exponents.csv, the law
//! fitted over them (SPEC §5, three rates above rc or more), and Figs. 3-5 drawn from
//! them beside the paper's law. The same law is also fitted through nu from the width
//! of each rate's transition (summary.json `width_scaling`), in both threshold units:
//! a nu(rate) that needs no collapse (`rate_law_widths.json`).

use crate::error::{Error, Result};
use crate::figures::eta::fig4_eta;
use crate::figures::exponents::fig3_exponents;
use crate::figures::rate_law::fig5_rate_law;
use crate::figures::widths::{fig_widths, RateWidths, WidthSeries};
use crate::figures::Outcome;
use crate::group::same_rate;
use crate::output::rate_law_json::{self, WidthLaws};
use crate::output::summary_json::SummaryFile;
use crate::output::{exponents_csv, write_atomic};
use crate::reduce::scaling::crossover::{fit_crossover, CrossoverLaw, MIN_RATES};
use crate::reduce::scaling::exponents::ExponentsRow;
use crate::reduce::scaling::power_law::{fit_rate_law, RateLaw, RateLawOptions, RatePoint};
use std::path::{Path, PathBuf};

/// What the combination produced.
#[derive(Debug)]
pub struct AcrossRates {
    /// Every analysis' rows, sorted by rate.
    pub rows: Vec<ExponentsRow>,
    /// Every analysis' rigid-cluster rows (exponents_rigid.csv), sorted by rate.
    pub rigid_rows: Vec<ExponentsRow>,
    /// The law, when fitted.
    pub law: Option<RateLaw>,
    /// The law through the transition widths' nu, in both units.
    pub width_laws: WidthLaws,
    /// The crossover with rc and nu0 free, over every fitted rate (None: fewer than
    /// [`crate::reduce::scaling::crossover::MIN_RATES`] rates, or a singular fit).
    pub crossover: Option<CrossoverLaw>,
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
    let (rows, unfitted) = read_rows(analyses)?;
    let rigid_rows = read_rigid_rows(analyses)?;
    let mut notes: Vec<String> = unfitted
        .iter()
        .map(|d| {
            format!(
                "{d}: no exponents.csv (fewer than three sizes), its transitions and widths only"
            )
        })
        .collect();
    let (law, crossover) = fit_laws(&rows, options, &mut notes);
    let mut summaries = read_summaries(analyses)?;
    let widths = rate_widths(&summaries);
    let width_laws = fit_width_laws(&widths, options, &mut notes);
    crate::output::create_out_dir(out)?;
    write_tables(
        out,
        &rows,
        &rigid_rows,
        &width_laws,
        crossover.as_ref(),
        law.as_ref(),
    )?;
    draw_figures(out, &rows, law.as_ref(), &widths, &mut notes)?;
    summaries.sort_by(|a, b| {
        let rate = |s: &SummaryFile| {
            s.groups()
                .find_map(|g| g["rate"].as_f64())
                .unwrap_or(f64::NAN)
        };
        rate(a).total_cmp(&rate(b))
    });
    let report = crate::output::report_across_rates::build(
        &crate::output::report_across_rates::AcrossRatesReport {
            rows: &rows,
            rigid_rows: &rigid_rows,
            law: law.as_ref(),
            crossover: crossover.as_ref(),
            summaries: &summaries,
            notes: &notes,
        },
    );
    write_atomic(&out.join("REPORT.md"), report.as_bytes())?;
    Ok(AcrossRates {
        rows,
        rigid_rows,
        law,
        width_laws,
        crossover,
        notes,
    })
}

/// Every analysis' exponents.csv rows, by rate, each rate from one analysis only; and
/// the analyses without one (fewer than three sizes) that still have a summary.json.
fn read_rows(analyses: &[PathBuf]) -> Result<(Vec<ExponentsRow>, Vec<String>)> {
    let mut rows: Vec<(ExponentsRow, PathBuf)> = Vec::new();
    let mut unfitted = Vec::new();
    for dir in analyses {
        let path = dir.join("exponents.csv");
        if !path.exists() {
            // an analysis of fewer than three sizes still has its frames' transitions
            // and widths to show
            if dir.join("summary.json").exists() {
                unfitted.push(dir.display().to_string());
                continue;
            }
            return Err(Error::input(
                &path,
                "no exponents.csv and no summary.json: is this an analysis directory of shearperc-analyze?",
            ));
        }
        for row in exponents_csv::read(&path)? {
            if let Some((_, other)) = rows
                .iter()
                .find(|(r, _)| same_rate(Some(r.rate), Some(row.rate)))
            {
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
    Ok((rows, unfitted))
}

/// The rigid clusters' fits of the same analyses, where made, by rate.
fn read_rigid_rows(analyses: &[PathBuf]) -> Result<Vec<ExponentsRow>> {
    let mut rigid_rows: Vec<ExponentsRow> = Vec::new();
    for dir in analyses {
        let path = dir.join("exponents_rigid.csv");
        if path.exists() {
            rigid_rows.extend(exponents_csv::read(&path)?);
        }
    }
    rigid_rows.sort_by(|a, b| a.rate.total_cmp(&b.rate));
    Ok(rigid_rows)
}

/// Every analysis' summary.json, read once, in the order given.
fn read_summaries(analyses: &[PathBuf]) -> Result<Vec<SummaryFile>> {
    let mut summaries = Vec::new();
    for dir in analyses {
        let path = dir.join("summary.json");
        if path.exists() {
            summaries.push(SummaryFile::read(&path)?);
        }
    }
    Ok(summaries)
}

/// The rate law (rc fixed; needs three rates above it) and the crossover (rc free),
/// each with a note when it is not fitted.
fn fit_laws(
    rows: &[ExponentsRow],
    options: &RateLawOptions,
    notes: &mut Vec<String>,
) -> (Option<RateLaw>, Option<CrossoverLaw>) {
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
    let crossover = fit_crossover(
        &points
            .iter()
            .map(|p| (p.rate, p.nu, p.nu_err))
            .collect::<Vec<_>>(),
    );
    if crossover.is_none() {
        notes.push(format!(
            "crossover (rc and nu0 free) not fitted: {} fitted rate(s), it needs {MIN_RATES}",
            points.len()
        ));
    }
    (law, crossover)
}

/// exponents.csv, exponents_rigid.csv, rate_law_widths.json, rate_law_crossover.json
/// and rate_law.json; a file whose content is absent this time is removed, so that
/// none from an earlier combination outlives the rows it came from.
fn write_tables(
    out: &Path,
    rows: &[ExponentsRow],
    rigid_rows: &[ExponentsRow],
    width_laws: &WidthLaws,
    crossover: Option<&CrossoverLaw>,
    law: Option<&RateLaw>,
) -> Result<()> {
    exponents_csv::write(&out.join("exponents.csv"), rows)?;
    let rigid_path = out.join("exponents_rigid.csv");
    if rigid_rows.is_empty() {
        remove_if_present(&rigid_path)?;
    } else {
        exponents_csv::write(&rigid_path, rigid_rows)?;
    }
    let widths_path = out.join("rate_law_widths.json");
    if width_laws.force_points.is_empty() {
        remove_if_present(&widths_path)?;
    } else {
        rate_law_json::write_widths(&widths_path, width_laws)?;
    }
    let crossover_path = out.join("rate_law_crossover.json");
    match crossover {
        Some(c) => {
            rate_law_json::write_crossover(&crossover_path, c)?;
        }
        None => remove_if_present(&crossover_path)?,
    }
    let law_path = out.join("rate_law.json");
    match law {
        Some(l) => {
            rate_law_json::write(&law_path, l)?;
        }
        None => remove_if_present(&law_path)?,
    }
    Ok(())
}

/// Figs. 3-5 and the widths figure into `out/figures`, each with a note of what it drew
/// or why it was skipped.
fn draw_figures(
    out: &Path,
    rows: &[ExponentsRow],
    law: Option<&RateLaw>,
    widths: &[RateWidths],
    notes: &mut Vec<String>,
) -> Result<()> {
    let figures = out.join("figures");
    std::fs::create_dir_all(&figures).map_err(|e| Error::io(&figures, e))?;
    for (name, outcome) in [
        ("fig3_exponents", fig3_exponents(rows, &figures)?),
        ("fig4_eta", fig4_eta(rows, &figures)?),
        ("fig5_rate_law", fig5_rate_law(rows, law, &figures)?),
        ("fig_widths", fig_widths(widths, &figures)?),
    ] {
        notes.push(match outcome {
            Outcome::Drawn { png, note, .. } => {
                format!("{name}: drawn ({note}) -> {}", png.display())
            }
            Outcome::Skipped(why) => format!("{name}: skipped ({why})"),
        });
    }
    Ok(())
}

fn remove_if_present(path: &Path) -> Result<()> {
    match std::fs::remove_file(path) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(()),
        Err(e) => Err(Error::io(path, e)),
    }
}

/// The transition widths of every analysis' summary.json that has them (none from an
/// analysis without summary.json or from older summaries), one entry per rate, by
/// rate: each size's width (`groups[].transition_width`) and the fitted line
/// (`width_scaling`) in both units. A null (a width that did not shrink) reads as NaN
/// and is left out of the fits.
fn rate_widths(summaries: &[SummaryFile]) -> Vec<RateWidths> {
    let mut out: Vec<RateWidths> = Vec::new();
    for summary in summaries {
        for w in summary.width_scaling() {
            let Some(rate) = w["rate"].as_f64() else {
                continue;
            };
            if out.iter().any(|o| same_rate(Some(o.rate), Some(rate))) {
                continue;
            }
            let widths: Vec<&serde_json::Value> = summary
                .groups()
                .filter(|g| {
                    g["rate"]
                        .as_f64()
                        .is_some_and(|r| same_rate(Some(r), Some(rate)))
                })
                .map(|g| &g["transition_width"])
                .filter(|t| t.is_object())
                .collect();
            let series = |unit: &str, key: &str| {
                let get = |k: &str| w[unit][k].as_f64().unwrap_or(f64::NAN);
                let number = |t: &serde_json::Value, k: &str| t[k].as_f64().unwrap_or(f64::NAN);
                // a unit the analysis could not measure (NaN) has no points
                let mut points: Vec<(f64, f64, f64)> = widths
                    .iter()
                    .map(|t| {
                        (
                            number(t, "n_particles"),
                            number(t, key),
                            number(t, &format!("{key}_err")),
                        )
                    })
                    .filter(|p| p.1.is_finite())
                    .collect();
                points.sort_by(|a, b| a.0.total_cmp(&b.0));
                WidthSeries {
                    points,
                    slope: get("slope"),
                    nu: (get("nu"), get("nu_err")),
                }
            };
            out.push(RateWidths {
                rate,
                force: series("force", "width_force"),
                mean_force: series("mean_force", "width_mean_force"),
                rank: series("rank", "width_rank"),
            });
        }
    }
    out.sort_by(|a, b| a.rate.total_cmp(&b.rate));
    out
}

/// The law through the widths' nu in each unit; a note when a unit's fit fails (fewer
/// than three rates above rc with a finite nu).
fn fit_width_laws(
    widths: &[RateWidths],
    options: &RateLawOptions,
    notes: &mut Vec<String>,
) -> WidthLaws {
    let mut fit = |unit: &str, pts: &[(f64, f64, f64)]| -> Option<RateLaw> {
        if pts.is_empty() {
            return None;
        }
        let rate_points: Vec<RatePoint> = pts
            .iter()
            .map(|&(rate, nu, nu_err)| RatePoint {
                rate,
                nu,
                nu_err,
                gamma: f64::NAN,
                gamma_err: f64::NAN,
            })
            .collect();
        fit_rate_law(&rate_points, options)
            .map_err(|e| notes.push(format!("rate law through the {unit} widths' nu: {e}")))
            .ok()
    };
    let force_points: Vec<(f64, f64, f64)> = widths
        .iter()
        .map(|w| (w.rate, w.force.nu.0, w.force.nu.1))
        .collect();
    let mean_force_points: Vec<(f64, f64, f64)> = widths
        .iter()
        .map(|w| (w.rate, w.mean_force.nu.0, w.mean_force.nu.1))
        .collect();
    WidthLaws {
        force: fit("absolute-force", &force_points),
        mean_force: fit("mean-force", &mean_force_points),
        force_points,
        mean_force_points,
    }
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

    /// summary.json's `width_scaling` of one rate: the mean-force width nu on the
    /// paper's law, the absolute-force one given (null: a width that did not shrink).
    fn widths(dir: &Path, rate: f64, force_nu: Option<f64>) {
        let x: f64 = (rate - 1e-5) / 1e-5;
        let law = |nu: Option<f64>| {
            serde_json::json!({"slope": nu.map(|n| -0.5 / n), "slope_err": 0.01,
                "nu": nu, "nu_err": 0.04, "chi2_per_dof": 1.0})
        };
        let summary = serde_json::json!({"width_scaling": [{
            "rate": rate, "n_particles": [2048, 4096, 8192],
            "force": law(force_nu),
            "mean_force": law(Some(1.21 + 0.027 * x.powf(0.73))),
            "of_mean_force": law(None),
        }]});
        std::fs::write(dir.join("summary.json"), summary.to_string()).unwrap();
    }

    #[test]
    fn the_law_through_the_widths_nu_in_each_unit_and_too_few_rates_noted() {
        let tmp = tempfile::tempdir().unwrap();
        let rates = [1e-4, 4e-4, 1e-3];
        let dirs: Vec<PathBuf> = rates
            .iter()
            .zip([Some(1.3), None, Some(1.9)])
            .map(|(&r, force_nu)| {
                let d = analysis(tmp.path(), r, 1.5);
                widths(&d, r, force_nu);
                d
            })
            .collect();
        let out = tmp.path().join("all");
        let c = combine_rates(&dirs, &out, &RateLawOptions::default()).unwrap();
        let law = c.width_laws.mean_force.as_ref().expect("three rates");
        assert!(
            (law.b - 0.73).abs() < 1e-3 && (law.a - 0.027).abs() < 1e-4,
            "{law:?}"
        );
        assert_eq!(c.width_laws.mean_force_points.len(), 3);
        assert!(c.width_laws.mean_force_points[0].0 == 1e-4);
        // the null width nu is left out: two rates cannot fit a and b
        assert!(c.width_laws.force.is_none());
        assert!(
            c.notes.iter().any(|n| n.contains("absolute-force widths")),
            "{:?}",
            c.notes
        );
        let written: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(out.join("rate_law_widths.json")).unwrap(),
        )
        .unwrap();
        assert!((written["mean_force"]["b"].as_f64().unwrap() - 0.73).abs() < 1e-3);
        assert!(written["force"].is_null());

        // without summaries there are no width points, and no stale file
        for d in &dirs {
            std::fs::remove_file(d.join("summary.json")).unwrap();
        }
        let c = combine_rates(&dirs, &out, &RateLawOptions::default()).unwrap();
        assert!(c.width_laws.force_points.is_empty());
        assert!(!out.join("rate_law_widths.json").exists());
    }
}

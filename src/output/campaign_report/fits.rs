//! The campaign report's sections from the fits: the exponents in both units, the
//! transition widths, the finite-size drift, the per-rate verdicts, and the rate law
//! on every size and on the common ones.

use super::{
    by_rate, file_lines, json_f64, json_text, paper_law_cell, rate_cell, rows, Analyses, UNITS,
};
use crate::error::{Error, Result};
use crate::number::{fmt_general, fmt_known, fmt_value_error};
use crate::output::{drift_csv, rate_law_json};
use crate::reduce::scaling::power_law::RateLaw;
use serde_json::Value;
use std::path::Path;

/// `v ± e` at 3 decimals (`–` when not known).
fn pm(v: f64, e: f64) -> String {
    fmt_value_error(v, e, 3)
}

fn push_all(lines: &mut Vec<String>, text: &[&str]) {
    lines.extend(text.iter().map(|s| s.to_string()));
}

/// Every rate's exponents in both threshold units beside the paper's law.
pub(super) fn exponents_section(lines: &mut Vec<String>, analyses: &Analyses) {
    push_all(lines, &["", "## Exponents in both threshold units", "",
        "| unit | rate | f_c | nu | nu without smallest N | beta | gamma | gamma, chi/(1-P_max) | gamma, chi without isolated particles | eta g(r) | eta = 2 beta/nu | eta = 2 - gamma/nu | d_f | quality S (P_s) | paper's law nu / gamma |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]);
    for (unit, rows) in analyses.units() {
        for r in rows {
            let flag = if r.quality > 2.0 { " (S > 2)" } else { "" };
            lines.push(format!(
                "| {unit} | {} | {} | {} | {} | {} | {}{flag} | {} |",
                crate::output::report_both_units::fit_cells(r),
                pm(r.eta_gr, r.eta_gr_err),
                pm(r.eta_beta, r.eta_beta_err),
                pm(r.eta_gamma, r.eta_gamma_err),
                pm(r.d_f, r.d_f_err),
                fmt_known(r.quality, 2),
                paper_law_cell(r.rate),
            ));
        }
    }
    push_all(lines, &["", "Error bars: a bootstrap over blocks of 4 tau_int frames pooled across each size's runs",
        "(SPEC §4; on lattice replicas these error bars match the replicas' spread: tests/error_bars.rs).",
        "They are statistical only: the drift when the smallest N is dropped is the finite-size",
        "systematic, and it is larger. Per rate and unit, reports with figures and verdicts:",
        "force/rate*/REPORT.md, mean-force/rate*/REPORT.md. One analysis holds one threshold",
        "grid, so rates are analyzed one at a time and combined by `shearperc rate-law`."]);
}

/// The realization check (realizations.md, when written) and the independent
/// collapse check (collapse_check.md, which the reproduction always writes).
pub(super) fn checks_sections(lines: &mut Vec<String>, out: &Path) -> Result<()> {
    let spread = out.join("realizations.md");
    if spread.exists() {
        lines.extend(file_lines(&spread)?);
    }
    push_all(lines, &["", "## The collapses recomputed independently (scripts/collapse_check.py)", "",
        "From each rate's curves.csv alone, with the Python standard library: at the reported f_c",
        "and nu, the kappa minimising the Houdayer-Hartmann quality S of P_inf (-beta/nu) and chi",
        "(gamma/nu), beside the analysis' own; then the same minimum with f_c or nu moved by its",
        "reported error. The reproduction stops if any exponent differs by more than 0.002.", ""]);
    lines.extend(file_lines(&out.join("collapse_check.md"))?);
    Ok(())
}

/// A width law's nu ± error (`–` when not fitted).
fn width_nu(w: &Value) -> String {
    if w["nu"].is_null() {
        "–".into()
    } else {
        format!("{:.2} ± {:.2}", json_f64(&w["nu"]), json_f64(&w["nu_err"]))
    }
}

/// `a = ... ± ..., b = ... ± ...` of a law, or "not fitted".
fn law_ab(l: Option<&RateLaw>) -> String {
    match l {
        Some(l) => format!(
            "a = {} ± {}, b = {:.2} ± {:.2}",
            fmt_general(l.a, 3),
            fmt_general(l.a_err, 2),
            l.b,
            l.b_err
        ),
        None => "not fitted".into(),
    }
}

/// The transition width's nu against the collapse's, per rate and unit, and the
/// law through the width nu (force/all-rates/rate_law_widths.json).
pub(super) fn width_section(
    lines: &mut Vec<String>,
    out: &Path,
    analyses: &Analyses,
) -> Result<()> {
    push_all(lines, &["", "## The width of the transition: nu without a collapse, and the two units", "",
        "Per size, the spread of the frames' first spanning forces f* over their mean, in absolute",
        "force and in units of each frame's mean contact force <f>, with the spread of <f> itself",
        "(summary.json `groups[].transition_width`); per rate, nu = -1/(2 slope) of ln(width)",
        "against ln N (`width_scaling`), beside the P_s collapse's nu from the same frames. The",
        "stress <f> spreads as N^{-1/2}; f* follows it, so the absolute-force width holds a part",
        "that shrinks like nu = 1 would, which the mean-force unit removes (docs/scaling.md,",
        "\"Threshold units and the width of the transition\").", "",
        "| rate | sizes | nu, width, force | nu, collapse, force | nu, width, mean-force | nu, collapse, mean-force | slope of sd(<f>) | corr(f*, <f>), smallest / largest N | width force / mean-force, largest N |",
        "|---|---|---|---|---|---|---|---|---|"]);
    width_rows(lines, out, analyses)?;
    width_law_line(lines, out)
}

/// One row per rate's width law (summary.json `width_scaling`) with the collapses' nu.
fn width_rows(lines: &mut Vec<String>, out: &Path, analyses: &Analyses) -> Result<()> {
    let collapse = &analyses.fits;
    for s in analyses.summaries() {
        for ws in s.width_scaling() {
            let rate = json_f64(&ws["rate"]);
            let nu = |k: usize| {
                collapse[k]
                    .iter()
                    .find(|r| r.rate == rate)
                    .map_or("–".into(), |r| pm(r.nu, r.nu_err))
            };
            let mut groups: Vec<&Value> = s
                .groups()
                .filter(|g| g["rate"].as_f64() == ws["rate"].as_f64())
                .filter(|g| g.get("transition_width").is_some_and(truthy))
                .collect();
            groups.sort_by(|a, b| {
                json_f64(&a["n_particles"]).total_cmp(&json_f64(&b["n_particles"]))
            });
            let (Some(lo), Some(hi)) = (groups.first(), groups.last()) else {
                return Err(Error::Invalid(format!(
                    "{}: width_scaling at rate {rate} but no group of that rate has a transition_width",
                    out.join("force").display()
                )));
            };
            let (lo, hi) = (&lo["transition_width"], &hi["transition_width"]);
            let sizes = ws["n_particles"]
                .as_array()
                .map(Vec::as_slice)
                .unwrap_or(&[]);
            let size = |v: Option<&Value>| v.map_or("".into(), json_text);
            lines.push(format!(
                "| {} | {}-{} | {} | {} | {} | {} | {:.2} | {:.2} / {:.2} | {:.4} / {:.4} |",
                json_text(&ws["rate"]),
                size(sizes.first()),
                size(sizes.last()),
                width_nu(&ws["force"]),
                nu(0),
                width_nu(&ws["mean_force"]),
                nu(1),
                json_f64(&ws["of_mean_force"]["slope"]),
                json_f64(&lo["correlation"]),
                json_f64(&hi["correlation"]),
                json_f64(&hi["width_force"]),
                json_f64(&hi["width_mean_force"]),
            ));
        }
    }
    Ok(())
}

/// The law nu - 1.21 = a x^b through the width nu (force/all-rates/rate_law_widths.json,
/// when `shearperc rate-law` fitted it) beside the mean-force collapses' law.
fn width_law_line(lines: &mut Vec<String>, out: &Path) -> Result<()> {
    let widths_law = out
        .join("force")
        .join("all-rates")
        .join("rate_law_widths.json");
    if widths_law.exists() {
        let (force_law, mean_force_law) = rate_law_json::read_width_laws(&widths_law)?;
        let collapse_law = rate_law_json::read(
            &out.join("mean-force")
                .join("all-rates")
                .join("rate_law.json"),
        );
        lines.push(String::new());
        lines.push(format!(
            "The law nu - 1.21 = a x^b through these width nu (`shearperc rate-law`, \
             force/all-rates/rate_law_widths.json; no collapse, no gamma): absolute force {}; \
             mean-force {}. The P_s collapses' law in mean-force units: {}; the paper's \
             a = 0.027 ± 0.004, b = 0.73 ± 0.04.",
            law_ab(force_law.as_ref()),
            law_ab(mean_force_law.as_ref()),
            law_ab(collapse_law.as_ref()),
        ));
    }
    Ok(())
}

/// Whether a JSON value holds something (not null, false, 0, "" or empty).
fn truthy(v: &Value) -> bool {
    match v {
        Value::Null => false,
        Value::Bool(b) => *b,
        Value::Number(n) => n.as_f64() != Some(0.0),
        Value::String(s) => !s.is_empty(),
        Value::Array(a) => !a.is_empty(),
        Value::Object(o) => !o.is_empty(),
    }
}

/// The fits on tails and windows of each rate's sizes (UNIT/rate*/drift/drift.csv).
pub(super) fn drift_section(lines: &mut Vec<String>, out: &Path) -> Result<()> {
    push_all(
        lines,
        &[
            "",
            "## Finite-size drift: the fits on subsets of each rate's sizes (`shearperc drift`)",
            "",
            "Tails (all sizes from N_min up) and windows of three consecutive sizes; the paper's",
            "law gives nu = 1.98 at 1e-3 and 1.60 at 4e-4, RP 1.21, random percolation 4/3.",
            "",
            "| unit | rate | sizes | N | f_c | nu | beta/nu | gamma/nu | S (P_s, P_inf, chi) |",
            "|---|---|---|---|---|---|---|---|---|",
        ],
    );
    for unit in UNITS {
        for p in by_rate(&out.join(unit), "drift/drift.csv")? {
            for point in drift_csv::read(&p)? {
                let (r, kind) = (&point.row, point.set.as_str());
                lines.push(format!(
                    "| {unit} | {} | {kind} | {}-{} ({}) | {} | {} | {} | {} | {}, {}, {} |",
                    rate_cell(r),
                    r.n_min,
                    r.n_max,
                    r.n_sizes,
                    fmt_value_error(r.f_c, r.f_c_err, 5),
                    pm(r.nu, r.nu_err),
                    pm(r.beta_over_nu, r.beta_over_nu_err),
                    pm(r.gamma_over_nu, r.gamma_over_nu_err),
                    fmt_known(r.quality, 1),
                    fmt_known(r.quality_p_inf, 1),
                    fmt_known(r.quality_chi, 1),
                ));
            }
        }
    }
    push_all(
        lines,
        &["", "Figures: UNIT/rate*/drift/fig_drift_rate*.png.", ""],
    );
    Ok(())
}

/// The verdict lines of each rate's REPORT.md (`- rate ...` after its `Verdicts:`).
pub(super) fn verdicts_section(lines: &mut Vec<String>, out: &Path) -> Result<()> {
    push_all(lines, &["", "## Verdicts (from each rate's REPORT.md)", ""]);
    for unit in UNITS {
        for rep in by_rate(&out.join(unit), "REPORT.md")? {
            let text = file_lines(&rep)?;
            let Some(start) = text.iter().position(|l| l.ends_with("Verdicts:")) else {
                continue;
            };
            for l in &text[start + 1..] {
                if let Some(rest) = l.strip_prefix("- ") {
                    if rest.starts_with("rate") {
                        lines.push(format!("- {unit}, {rest}"));
                    }
                } else if !l.trim().is_empty() {
                    break;
                }
            }
        }
    }
    Ok(())
}

/// A p-value to two significant digits (`–` when not computed).
fn p_value(v: f64) -> String {
    if v.is_nan() {
        "–".into()
    } else {
        fmt_general(v, 2)
    }
}

/// The rate law across every rate (UNIT/all-rates/rate_law.json), per unit.
pub(super) fn rate_law_section(lines: &mut Vec<String>, out: &Path, analyses: &Analyses) {
    push_all(lines, &["", "## The rate law across rates", ""]);
    for (unit, fitted) in analyses.units() {
        let law = rate_law_json::read(&out.join(unit).join("all-rates").join("rate_law.json"));
        match law {
            Some(l) => law_lines(lines, unit, &l),
            None => lines.push(format!(
                "- {unit}: not fitted: {} fitted rate(s), the law needs three above rc.",
                fitted.len()
            )),
        }
        lines.push(format!("  Figures: {unit}/all-rates/figures/fig3_exponents.png, fig4_eta.png, fig5_rate_law.png (our points beside the paper's law)."));
    }
}

/// One unit's law: a, b, a'; the tests against the paper's law; the free baseline.
fn law_lines(lines: &mut Vec<String>, unit: &str, l: &RateLaw) {
    lines.push(format!(
        "- {unit}: nu - 1.21 = a x^b with a = {} ± {}, b = {:.3} ± {:.3}; a' = {} (paper: a = 0.027(4), b = 0.73(4), a' = 0.046(5)).",
        fmt_general(l.a, 3),
        fmt_general(l.a_err, 3),
        l.b,
        l.b_err,
        fmt_general(l.a_prime, 3)
    ));
    if !l.corr_ab.is_nan() {
        let gamma = if l.paper_chi2_gamma.is_nan() {
            String::new()
        } else {
            format!(
                "; its gamma law: chi² = {:.1}, p = {}",
                l.paper_chi2_gamma,
                p_value(l.paper_p_value_gamma)
            )
        };
        lines.push(format!(
            "  corr(a, b) = {:.2}; chi² = {:.2} on {} dof. The paper's law against our {} points: chi² = {:.1}, p = {}; jointly, Δchi² = {:.1} on 2 dof (95% joint region: below 5.99), p = {}{gamma}.",
            l.corr_ab,
            l.chi2,
            l.dof,
            l.points.len(),
            l.paper_chi2,
            p_value(l.paper_p_value),
            l.paper_delta_chi2,
            p_value(l.paper_delta_p_value),
        ));
        if !l.nu0_free.is_nan() {
            lines.push(format!(
                "  With the baseline free (nu = nu0 + a x^b): nu0 = {:.2} ± {:.2}, a = {} ± {}, b = {:.2} ± {:.2}, chi²/dof = {:.2}.",
                l.nu0_free,
                l.nu0_free_err,
                fmt_general(l.a_free, 3),
                fmt_general(l.a_free_err, 2),
                l.b_free,
                l.b_free_err,
                l.chi2_per_dof_free
            ));
        }
    }
}

/// The same fits with every rate restricted to the sizes all rates share.
pub(super) fn common_section(lines: &mut Vec<String>, out: &Path, common: &[String]) -> Result<()> {
    if common.is_empty() {
        return Ok(());
    }
    lines.push(String::new());
    lines.push(format!(
        "## The rate law on the sizes every rate has ({})",
        common.join(", ")
    ));
    push_all(
        lines,
        &[
            "",
            "The same fits with each rate restricted to these sizes, so that every rate's nu",
            "carries the same finite-size bias (out/rate-law/UNIT/common/).",
            "",
            "| unit | rate | nu | beta | gamma | paper's law nu / gamma |",
            "|---|---|---|---|---|---|",
        ],
    );
    for unit in UNITS {
        for r in rows(&out.join(unit).join("common"))? {
            lines.push(format!(
                "| {unit} | {} | {} | {} | {} | {} |",
                rate_cell(&r),
                pm(r.nu, r.nu_err),
                pm(r.beta, r.beta_err),
                pm(r.gamma, r.gamma_err),
                paper_law_cell(r.rate)
            ));
        }
    }
    lines.push(String::new());
    for unit in UNITS {
        let path = out
            .join(unit)
            .join("common")
            .join("all-rates")
            .join("rate_law.json");
        lines.push(match rate_law_json::read(&path) {
            Some(l) => format!(
                "- {unit}: nu - 1.21 = a x^b with a = {} ± {}, b = {:.3} ± {:.3} (chi^2/dof {:.2}); Fig. 5: {unit}/common/all-rates/figures/fig5_rate_law.png.",
                fmt_general(l.a, 3),
                fmt_general(l.a_err, 3),
                l.b,
                l.b_err,
                l.chi2_per_dof
            ),
            None => format!("- {unit}: not fitted (fewer than three rates above rc on these sizes)."),
        });
    }
    Ok(())
}

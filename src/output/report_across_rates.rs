//! `REPORT.md` of `shearperc rate-law`: the exponents of every rate side by side, for
//! force chains and (where fitted) rigid clusters; the frames' two transitions at every
//! rate; the crossover with rc free; the rate law at the paper's rc. Everything comes
//! from the files the combination wrote and from the analyses' own summary.json.

use crate::output::report_md::{law_tests, pm, transitions_table};
use crate::output::summary_json::SummaryFile;
use crate::reduce::scaling::crossover::CrossoverLaw;
use crate::reduce::scaling::exponents::ExponentsRow;
use crate::reduce::scaling::power_law::RateLaw;
use crate::reference::rigidity_percolation as rp;
use std::fmt::Write as _;

/// What the report is built from.
pub struct AcrossRatesReport<'a> {
    /// Force-chain exponents, one row per rate.
    pub rows: &'a [ExponentsRow],
    /// Rigid-cluster exponents, one row per rate fitted (may be empty).
    pub rigid_rows: &'a [ExponentsRow],
    /// The law at the paper's rc and nu0 = nu_RP.
    pub law: Option<&'a RateLaw>,
    /// The crossover with rc and nu0 free.
    pub crossover: Option<&'a CrossoverLaw>,
    /// Every analysis' summary.json (for the transitions), in rate order.
    pub summaries: &'a [SummaryFile],
    /// Notes of the combination (fits not made, figures drawn or skipped).
    pub notes: &'a [String],
}

fn exponents_table(md: &mut String, rows: &[ExponentsRow]) {
    let _ = writeln!(
        md,
        "| rate | f_c | nu | beta | gamma | d_f | sizes |\n|---|---|---|---|---|---|---|"
    );
    for r in rows {
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} | {} | {}–{} ({}) |",
            r.rate,
            pm(r.f_c, r.f_c_err),
            pm(r.nu, r.nu_err),
            pm(r.beta, r.beta_err),
            super::report_md::gamma_cell(r),
            pm(r.d_f, r.d_f_err),
            r.n_min,
            r.n_max,
            r.n_sizes
        );
    }
}

/// The crossover fitted with nu0, a, b and rc free, or why it was not.
fn crossover_section(md: &mut String, r: &AcrossRatesReport) {
    let _ = writeln!(md, "\n## The crossover, rc and nu0 free\n");
    match r.crossover {
        Some(c) => {
            let _ = writeln!(
                md,
                "nu = nu0 + a ((rate − rc)/rc)^b above rc, nu0 below, fitted to {} rates ({} \
                 below the fitted rc): nu0 = {}, a = {}, b = {}, rc = {}; chi² = {:.2} with {} \
                 degree(s) of freedom. Correlations: nu0–rc {:.2}, a–b {:.2}, b–rc {:.2}. The \
                 paper: nu0 = 1.21, a = 0.027(4), b = 0.73(4), rc = 1e-5.",
                c.points.len(),
                c.below_rc,
                pm(c.nu0, c.nu0_err),
                pm(c.a, c.a_err),
                pm(c.b, c.b_err),
                pm(c.rc, c.rc_err),
                c.chi2,
                c.dof,
                c.correlation[0][3],
                c.correlation[1][2],
                c.correlation[2][3]
            );
        }
        None => {
            let _ = writeln!(
                md,
                "Not fitted: it needs {} fitted rates (four parameters and one degree of \
                 freedom); {} are.",
                crate::reduce::scaling::crossover::MIN_RATES,
                r.rows.len()
            );
        }
    }
}

/// A written report's sections (every line after its title), each heading one level
/// down (`## ` to `### `): the slow-end report's section of one threshold unit.
pub fn read_sections(path: &std::path::Path) -> crate::error::Result<Vec<String>> {
    let text = std::fs::read_to_string(path).map_err(|e| crate::error::Error::io(path, e))?;
    Ok(text
        .lines()
        .skip(1)
        .map(|l| match l.strip_prefix("## ") {
            Some(rest) => format!("### {rest}"),
            None => l.to_string(),
        })
        .collect())
}

/// The report's markdown.
pub fn build(r: &AcrossRatesReport) -> String {
    let mut md = String::new();
    let unit = r
        .summaries
        .first()
        .map_or("force", |s| s.threshold_unit().as_str());
    let _ = writeln!(md, "# shearperc across rates ({unit} unit)\n");
    let _ = writeln!(
        md,
        "## Force chains: exponents at every fitted rate\n\nConnectivity percolation of the \
         kept force network, finite-size scaling of P_s, P_inf and chi (bootstrap errors). \
         Rigidity percolation: nu = {} ± {}, beta = {} ± {}, gamma = {} ± {}.\n",
        rp::NU.0,
        rp::NU.1,
        rp::BETA.0,
        rp::BETA.1,
        rp::GAMMA.0,
        rp::GAMMA.1
    );
    exponents_table(&mut md, r.rows);
    if !r.rigid_rows.is_empty() {
        let _ = writeln!(
            md,
            "\n## Rigid clusters: exponents at every fitted rate\n\nThe same fits on the rigid \
             clusters of the same frames (pebble game, `--rigidity`).\n"
        );
        exponents_table(&mut md, r.rigid_rows);
    }
    let groups: Vec<&serde_json::Value> = r.summaries.iter().flat_map(|s| s.groups()).collect();
    transitions_table(&mut md, unit, &groups);
    crossover_section(&mut md, r);
    let _ = writeln!(md, "\n## The rate law at the paper's rc, nu0 = 1.21\n");
    match r.law {
        Some(l) => {
            let _ = writeln!(
                md,
                "nu − 1.21 = a x^b: a = {}, b = {} (paper: a = 0.027(4), b = 0.73(4)).\n\n{}",
                pm(l.a, l.a_err),
                pm(l.b, l.b_err),
                law_tests(l)
            );
        }
        None => {
            let _ = writeln!(md, "Not fitted: it needs three fitted rates above rc.");
        }
    }
    if !r.notes.is_empty() {
        let _ = writeln!(md, "\n## Notes\n");
        for n in r.notes {
            let _ = writeln!(md, "- {n}");
        }
    }
    md
}

#[cfg(test)]
mod tests {
    use super::*;

    /// With nothing fitted the report says so rather than printing numbers.
    #[test]
    fn empty_combination_says_what_is_missing() {
        let md = build(&AcrossRatesReport {
            rows: &[],
            rigid_rows: &[],
            law: None,
            crossover: None,
            summaries: &[],
            notes: &[],
        });
        assert!(md.contains("## The crossover, rc and nu0 free\n\nNot fitted: it needs 5"));
        assert!(md.contains("Not fitted: it needs three fitted rates above rc."));
        assert!(!md.contains("## Rigid clusters"));
    }
}

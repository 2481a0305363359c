//! `REPORT.md` of an analysis: our exponents with errors beside the paper's values,
//! the rate law when fitted, the figures, what was analysed and how long it took,
//! and (when a speed-vs-error table is given) how the errors shrink with effort.
//! Everything is read from the analysis' own files, never typed in.

use crate::error::Result;
use crate::output::summary_json::SummaryFile;
use crate::output::{exponents_csv, rate_law_json, write_atomic};
use crate::reference::{paper, rigidity_percolation as rp};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

fn pm(v: f64, e: f64) -> String {
    if !v.is_finite() {
        return "–".into();
    }
    if e.is_finite() && e > 0.0 {
        let digits = (-(e.log10().floor()) as i32 + 1).clamp(1, 8) as usize;
        format!("{v:.digits$} ± {e:.digits$}")
    } else {
        format!("{v:.4}")
    }
}

/// Build REPORT.md from an analysis directory (`summary.json`, `exponents.csv`,
/// `rate_law.json`, `figures/`), plus an optional speed-vs-error table (Markdown).
pub fn build(dir: &Path, accuracy_table: Option<&str>) -> Result<String> {
    let summary = SummaryFile::read(&dir.join("summary.json"))?;
    let rows = exponents_csv::read(&dir.join("exponents.csv"))?;
    let law = rate_law_json::read(&dir.join("rate_law.json"));

    let mut md = String::new();
    let _ = writeln!(md, "# shearperc report\n");
    let _ = writeln!(
        md,
        "Analysis in `{}`: {} frames, {} contacts, {:.1} s of analysis (`{}`).\n",
        dir.display(),
        summary.frames(),
        summary.contacts(),
        summary.seconds(),
        summary.command()
    );
    let _ = writeln!(
        md,
        "## Ensembles\n\n| N | rate | runs | frames |\n|---|---|---|---|"
    );
    for g in summary.groups() {
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} |",
            g["n_particles"], g["rate"], g["runs"], g["frames"]
        );
    }
    let _ = writeln!(
        md,
        "\n## Exponents (finite-size scaling, bootstrap errors)\n"
    );
    if rows.is_empty() {
        let _ = writeln!(md, "No rate group has the three sizes the fits need.\n");
    } else {
        let _ = writeln!(md, "| rate | f_c | nu | beta | gamma | eta from g(r) | eta = 2 beta/nu | eta = 2 - gamma/nu | d_f | sizes |");
        let _ = writeln!(md, "|---|---|---|---|---|---|---|---|---|---|");
        for r in &rows {
            let _ = writeln!(
                md,
                "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {}–{} ({}) |",
                r.rate,
                pm(r.f_c, r.f_c_err),
                pm(r.nu, r.nu_err),
                pm(r.beta, r.beta_err),
                pm(r.gamma, r.gamma_err),
                pm(r.eta_gr, r.eta_gr_err),
                pm(r.eta_beta, r.eta_beta_err),
                pm(r.eta_gamma, r.eta_gamma_err),
                pm(r.d_f, r.d_f_err),
                r.n_min,
                r.n_max,
                r.n_sizes
            );
        }
        let _ = writeln!(md, "\n### Beside the paper\n\n| rate | nu (ours) | nu (paper's law) | gamma (ours) | gamma (paper's law) |\n|---|---|---|---|---|");
        for r in &rows {
            let (nu_p, gamma_p) = paper::law_at(r.rate);
            let _ = writeln!(
                md,
                "| {} | {} | {nu_p:.3} | {} | {gamma_p:.3} |",
                r.rate,
                pm(r.nu, r.nu_err),
                pm(r.gamma, r.gamma_err)
            );
        }
        let _ = writeln!(md, "\nThe paper's law: nu − {} = {} x^{}, gamma − {} = {} x^{}, x = (rate − rc)/rc, rc = {}.", rp::NU.0, paper::A, paper::B, rp::GAMMA.0, paper::A_PRIME, paper::B, paper::RC);
        let fmt_ref = |v: &[(&str, f64, f64)]| {
            v.iter()
                .map(|(n, x, e)| format!("{n} = {x} ± {e}"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        let _ = writeln!(md, "The paper at rate 1e-6: {}. Rigidity percolation: {}. Random percolation: nu = 4/3, beta = 5/36, gamma = 43/18, eta = 5/24, d_f = 91/48.", fmt_ref(&paper::AT_1E6), fmt_ref(&rp::TABLE));
    }
    let _ = writeln!(md, "\n## Rate law\n");
    match &law {
        Some(l) => {
            let _ = writeln!(md, "nu − nu_RP = a x^b: a = {}, b = {}; gamma − gamma_RP = a' x^b: a' = {} (paper: a = 0.027(4), b = 0.73(4), a' = 0.046(5)).",
                pm(l.a, l.a_err), pm(l.b, l.b_err), pm(l.a_prime, l.a_prime_err));
        }
        None => {
            let _ = writeln!(
                md,
                "Not fitted: it needs fitted exponents at three or more rates above rc."
            );
        }
    }
    let notes = summary.fit_notes();
    if !notes.is_empty() {
        let _ = writeln!(md, "\nFit notes:\n");
        for n in notes {
            let _ = writeln!(md, "- {n}");
        }
    }
    let _ = writeln!(md, "\n## Figures\n");
    for f in summary.figures() {
        let _ = writeln!(md, "- {f}");
    }
    for name in crate::figures::FIGURE_NAMES {
        if dir.join("figures").join(format!("{name}.png")).exists() {
            let _ = writeln!(md, "\n![{name}](figures/{name}.png)");
        }
    }
    let warnings = summary.warnings();
    if !warnings.is_empty() {
        let _ = writeln!(md, "\n## Warnings\n");
        for x in warnings {
            let _ = writeln!(md, "- {x}");
        }
    }
    if let Some(table) = accuracy_table {
        let _ = writeln!(md, "\n## Speed against error\n\n{table}");
    }
    Ok(md)
}

/// Build REPORT.md for `dir` and write it to `dir/REPORT.md`.
pub fn write(dir: &Path, accuracy_table: Option<&str>) -> Result<PathBuf> {
    let md = build(dir, accuracy_table)?;
    write_atomic(&dir.join("REPORT.md"), md.as_bytes())
}

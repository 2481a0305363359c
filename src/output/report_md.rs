//! `REPORT.md` of an analysis: our exponents with errors beside the paper's values,
//! the rate law when fitted, the figures, what was analyzed and how long it took,
//! and (when a speed-vs-error table is given) how the errors shrink with effort.
//! Everything is read from the analysis' own files, never typed in.

use crate::error::Result;
use crate::output::summary_json::SummaryFile;
use crate::output::{exponents_csv, rate_law_json, write_atomic};
use crate::reduce::scaling::exponents::ExponentsRow;
use crate::reference::{paper, rigidity_percolation as rp};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Why a row's gamma is not to be read from its collapse: the chi collapse fails
/// ([`crate::reduce::scaling::exponents::CHI_COLLAPSE_PASSES`]), with gamma/nu at f_c
/// (one threshold, no collapse) in its place; None where it passes or gamma is unknown.
pub(crate) fn gamma_withheld(r: &ExponentsRow) -> Option<String> {
    gamma_withheld_scaled(r, 1.0)
}

/// [`gamma_withheld`] with gamma/nu at f_c's error multiplied by `scale` (the
/// realization check's inflation, [`crate::reduce::realizations::RealizationCheck`]).
pub(crate) fn gamma_withheld_scaled(r: &ExponentsRow, scale: f64) -> Option<String> {
    if r.gamma_collapse_passes() || !r.gamma.is_finite() {
        return None;
    }
    Some(format!(
        "chi collapse S = {:.1} > {} (gamma/nu at f_c = {})",
        r.quality_chi,
        crate::reduce::scaling::exponents::CHI_COLLAPSE_PASSES,
        pm(r.gamma_over_nu_at_f_c, scale * r.gamma_over_nu_at_f_c_err)
    ))
}

/// gamma of a row as REPORT.md gives it: from the collapse where the chi collapse
/// passes, else the reason ([`gamma_withheld`]).
pub(crate) fn gamma_cell(r: &ExponentsRow) -> String {
    match gamma_withheld(r) {
        None => pm(r.gamma, r.gamma_err),
        Some(why) => format!("not reported: {why}"),
    }
}

/// Decimals that print an error `e > 0` to two significant digits (1 to 8).
pub(crate) fn error_digits(e: f64) -> usize {
    (-(e.log10().floor()) as i32 + 1).clamp(1, 8) as usize
}

pub(crate) fn pm(v: f64, e: f64) -> String {
    if !v.is_finite() {
        return "–".into();
    }
    if e.is_finite() && e > 0.0 {
        let digits = error_digits(e);
        format!("{v:.digits$} ± {e:.digits$}")
    } else {
        format!("{v:.4}")
    }
}

/// `lo–hi` (or one value) of a list, with at most 2 decimals; `–` when empty.
fn range_text(v: &[f64]) -> String {
    let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if !lo.is_finite() {
        return "–".into();
    }
    let f = |x: f64| {
        if x.fract() == 0.0 {
            format!("{x:.0}")
        } else {
            format!("{x:.2}")
        }
    };
    if lo == hi {
        f(lo)
    } else {
        format!("{}–{}", f(lo), f(hi))
    }
}

/// A difference and how many errors it is: `+0.12 (2.3 σ)`.
fn sigmas(d: f64, e: f64) -> String {
    if !d.is_finite() {
        return "–".into();
    }
    if e.is_finite() && e > 0.0 {
        format!("{d:+.3} ({:.1} σ)", d.abs() / e)
    } else {
        format!("{d:+.3}")
    }
}

/// Collapse quality above which a collapse is not one within errors (S ~ 1 is).
pub const POOR_COLLAPSE: f64 = 2.0;

/// A difference is a disagreement beyond this many combined errors.
pub const DISAGREE_SIGMAS: f64 = 3.0;

fn quality_text(s: f64) -> String {
    if !s.is_finite() {
        "–".into()
    } else if s > POOR_COLLAPSE {
        format!("**{s:.2}** (> {POOR_COLLAPSE})")
    } else {
        format!("{s:.2}")
    }
}

/// One line per rate group: can these sizes resolve the exponents? From the drift
/// when the smallest size is dropped, the collapse qualities, and the cross-checks
/// of beta/nu and gamma/nu fitted at f_c against the collapses.
pub fn verdict(r: &ExponentsRow) -> String {
    let mut parts = Vec::new();
    let drift = r.nu_without_smallest - r.nu;
    if !drift.is_finite() {
        parts.push(format!(
            "nu's finite-size drift is not measured ({} sizes; dropping one leaves too few)",
            r.n_sizes
        ));
    } else if r.nu_err > 0.0 && drift.abs() > DISAGREE_SIGMAS * r.nu_err {
        parts.push(format!(
            "sizes too small to resolve nu: dropping N = {} moves it by {drift:+.2} ({:.1} σ > {DISAGREE_SIGMAS} σ)",
            r.n_min,
            drift.abs() / r.nu_err
        ));
    } else {
        parts.push(format!(
            "nu stable within errors when N = {} is dropped ({drift:+.2}, {:.1} σ)",
            r.n_min,
            drift.abs() / r.nu_err
        ));
    }
    for (name, s) in [
        ("P_s", r.quality),
        ("P_inf", r.quality_p_inf),
        ("chi", r.quality_chi),
    ] {
        if s.is_finite() && s > POOR_COLLAPSE {
            parts.push(format!(
                "the {name} collapse is not within errors (S = {s:.1})"
            ));
        }
    }
    for (name, a, ae, b, be) in [
        (
            "beta/nu",
            r.beta_over_nu,
            r.beta_over_nu_err,
            r.beta_over_nu_at_f_c,
            r.beta_over_nu_at_f_c_err,
        ),
        (
            "gamma/nu",
            r.gamma_over_nu,
            r.gamma_over_nu_err,
            r.gamma_over_nu_at_f_c,
            r.gamma_over_nu_at_f_c_err,
        ),
    ] {
        let e = (ae * ae + be * be).sqrt();
        if (a - b).is_finite() && e > 0.0 && (a - b).abs() > DISAGREE_SIGMAS * e {
            parts.push(format!(
                "{name} from the collapse ({a:.3}) and from the fit at f_c ({b:.3}) disagree ({:.1} σ)",
                (a - b).abs() / e
            ));
        }
    }
    parts.join("; ")
}

/// Finite-size drift, collapse quality and cross-checks per rate group, and verdicts.
fn drift_section(md: &mut String, rows: &[ExponentsRow]) {
    let _ = writeln!(
        md,
        "\n### Finite-size drift, collapse quality and cross-checks\n"
    );
    let _ = writeln!(md, "| rate | nu | nu without smallest N | beta/nu (collapse) | beta/nu at f_c | gamma/nu (collapse) | gamma/nu at f_c | S (P_s) | S (P_inf) | S (chi) |");
    let _ = writeln!(md, "|---|---|---|---|---|---|---|---|---|---|");
    for r in rows {
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            r.rate,
            pm(r.nu, r.nu_err),
            if r.nu_without_smallest.is_finite() {
                format!("{:.3}", r.nu_without_smallest)
            } else {
                "–".into()
            },
            pm(r.beta_over_nu, r.beta_over_nu_err),
            pm(r.beta_over_nu_at_f_c, r.beta_over_nu_at_f_c_err),
            pm(r.gamma_over_nu, r.gamma_over_nu_err),
            pm(r.gamma_over_nu_at_f_c, r.gamma_over_nu_at_f_c_err),
            quality_text(r.quality),
            quality_text(r.quality_p_inf),
            quality_text(r.quality_chi),
        );
    }
    let _ = writeln!(
        md,
        "\nchi is SPEC's (sum of s² over all clusters but the largest, per particle; isolated \
         particles add 1 each, a non-critical background). gamma from chi/(1 − P_max) uses \
         Stauffer's normalisation per site outside the largest cluster; gamma from chi \
         without isolated particles (chi_ns) drops that background (empty where the runs \
         were analyzed before chi_ns was measured). Collapse quality S of chi/(1 − P_max) \
         and of chi_ns: {}.",
        rows.iter()
            .map(|r| format!(
                "rate {}: S = {} and {}",
                r.rate,
                quality_text(r.quality_chi_stauffer),
                quality_text(r.quality_chi_ns)
            ))
            .collect::<Vec<_>>()
            .join(", ")
    );
    let _ = writeln!(
        md,
        "\nS is the collapse quality (Houdayer-Hartmann): about 1 for a collapse within errors. \
         Verdicts:\n"
    );
    for r in rows {
        let _ = writeln!(md, "- rate {}: {}.", r.rate, verdict(r));
    }
}

/// The (rate, N1, N2) of every pair entry of a summary list, in first-seen order.
fn pair_keys(entries: &[&serde_json::Value]) -> Vec<(String, u64, u64)> {
    let mut keys: Vec<(String, u64, u64)> = Vec::new();
    for p in entries {
        let key = pair_key(p);
        if !keys.contains(&key) {
            keys.push(key);
        }
    }
    keys
}

fn pair_key(p: &serde_json::Value) -> (String, u64, u64) {
    (
        p["rate"]
            .as_f64()
            .map_or("–".to_string(), |r| r.to_string()),
        p["n_small"].as_u64().unwrap_or(0),
        p["n_large"].as_u64().unwrap_or(0),
    )
}

/// The entry of `entries` for `observable` of the pair `key`.
fn find_pair<'a>(
    entries: &[&'a serde_json::Value],
    observable: &str,
    key: &(String, u64, u64),
) -> Option<&'a serde_json::Value> {
    entries
        .iter()
        .find(|p| p["observable"] == observable && pair_key(p) == *key)
        .copied()
}

/// One markdown row per size pair of `entries`: the rate, the pair, `lead` of the pair,
/// then one cell per observable, `cell` of the entry whose `observable` it is ("–" if
/// none).
fn pair_table(
    md: &mut String,
    entries: &[&serde_json::Value],
    observables: &[&str],
    cell: impl Fn(&serde_json::Value) -> String,
    lead: impl Fn(&(String, u64, u64)) -> String,
) {
    for key in pair_keys(entries) {
        let cells: Vec<String> = observables
            .iter()
            .map(|o| find_pair(entries, o, &key).map_or("–".to_string(), &cell))
            .collect();
        let (rate, n1, n2) = &key;
        let _ = writeln!(
            md,
            "| {rate} | {n1} → {n2} | {}{} |",
            lead(&key),
            cells.join(" | ")
        );
    }
}

fn number(p: &serde_json::Value, k: &str) -> f64 {
    p[k].as_f64().unwrap_or(f64::NAN)
}

/// nu size pair by size pair (summary.json `quotient`): one row per pair, one column
/// per observable.
fn quotient_section(md: &mut String, summary: &SummaryFile) {
    let pairs: Vec<&serde_json::Value> = summary.quotient().collect();
    if pairs.is_empty() {
        return;
    }
    let _ = writeln!(
        md,
        "\n### nu pair by pair (no collapse)\n\n\
         | rate | N1 → N2 | crossing of P_s | nu, P_s | nu, R_x | nu, R_y | nu, R_both | nu, spread of f* |\n|---|---|---|---|---|---|---|---|"
    );
    pair_table(
        md,
        &pairs,
        &["P_s", "R_x", "R_y", "R_both", "f*_spread"],
        |p| pm(number(p, "nu"), number(p, "nu_err")),
        |key| {
            find_pair(&pairs, "P_s", key).map_or("– | ".to_string(), |p| {
                format!(
                    "{} | ",
                    pm(number(p, "crossing"), number(p, "crossing_err"))
                )
            })
        },
    );
    let _ = writeln!(
        md,
        "\nFrom each pair of consecutive sizes alone: where their curves cross, the ratio of \
         their slopes there is (N2/N1)^(1/(2 nu)) (the quotient method), and the 16-84% spread \
         of the frames' first spanning thresholds shrinks by the same factor. A nu that drifts \
         with N shows here, where the collapse fits one nu to every size. Errors: half the \
         bootstrap's central 68%; on square-lattice replicas (L = 16, 32) they match the \
         replicas' scatter within 1.6x except R_both's, 2.3x too small, whose crossing is also \
         biased at small sizes: a cross-check only (docs/scaling.md, \"nu pair by pair\")."
    );
}

/// gamma/nu and beta/nu size pair by size pair (summary.json `quotient_amplitudes`).
fn amplitude_section(md: &mut String, summary: &SummaryFile, rows: &[ExponentsRow]) {
    let pairs: Vec<&serde_json::Value> = summary.quotient_amplitudes().collect();
    if pairs.is_empty() {
        return;
    }
    let _ = writeln!(
        md,
        "\n### gamma/nu and beta/nu pair by pair (no collapse)\n\n\
         | rate | N1 → N2 | gamma/nu, chi peaks | gamma/nu, chi at the P_s crossing | beta/nu, P_inf at the P_s crossing |\n|---|---|---|---|---|"
    );
    pair_table(
        md,
        &pairs,
        &["chi peak", "chi at P_s crossing", "P_inf at P_s crossing"],
        |p| pm(number(p, "value"), number(p, "value_err")),
        |_| String::new(),
    );
    let collapses: Vec<String> = rows
        .iter()
        .map(|r| {
            format!(
                "{}: gamma/nu {} (S = {:.1}), beta/nu {} (S = {:.1})",
                r.rate,
                pm(r.gamma_over_nu, r.gamma_over_nu_err),
                r.quality_chi,
                pm(r.beta_over_nu, r.beta_over_nu_err),
                r.quality_p_inf
            )
        })
        .collect();
    let _ = writeln!(
        md,
        "\nFrom each pair alone: chi ~ N^(gamma/(2 nu)) and P_inf ~ N^(-beta/(2 nu)) at a common \
         scaling argument, read at the heights of the two chi peaks and at the crossing of the \
         two P_s curves. The collapses fit one exponent to every size ({}); where the pairs \
         drift beyond their errors no single exponent collapses them, and S says so. Errors: \
         half the bootstrap's central 68%; on square-lattice replicas (L = 16, 32) the chi \
         peaks' scatter is 0.7 times its error, chi at the crossing 0.5 (conservative), P_inf \
         1.15, and the pairs give 43/24 and 5/48 to within the pair's finite-size offset \
         (docs/scaling.md, \"gamma/nu pair by pair\").",
        if collapses.is_empty() {
            "none fitted".to_string()
        } else {
            collapses.join("; ")
        }
    );
}

fn width_section(md: &mut String, summary: &SummaryFile, rows: &[ExponentsRow]) {
    let laws: Vec<&serde_json::Value> = summary.width_scaling().collect();
    if laws.is_empty() {
        return;
    }
    let _ = writeln!(
        md,
        "\n### nu from the width of the transition (no collapse)\n\n\
         | rate | sizes | nu, width, force | nu, width, mean-force | nu, width, rank | nu, P_s collapse ({}) | slope of sd(<f>) against N |\n|---|---|---|---|---|---|---|",
        summary.threshold_unit().as_str()
    );
    let law = |l: &serde_json::Value| {
        pm(
            l["nu"].as_f64().unwrap_or(f64::NAN),
            l["nu_err"].as_f64().unwrap_or(f64::NAN),
        )
    };
    for w in laws {
        let rate = w["rate"].as_f64();
        let sizes: Vec<u64> = w["n_particles"]
            .as_array()
            .into_iter()
            .flatten()
            .filter_map(|n| n.as_u64())
            .collect();
        let collapse = rows
            .iter()
            .find(|r| rate.is_some() && crate::group::same_rate(Some(r.rate), rate))
            .map_or("–".to_string(), |r| pm(r.nu, r.nu_err));
        let _ = writeln!(
            md,
            "| {} | {}–{} ({}) | {} | {} | {} | {} | {:.2} |",
            rate.map_or("–".to_string(), |r| r.to_string()),
            sizes.first().copied().unwrap_or(0),
            sizes.last().copied().unwrap_or(0),
            sizes.len(),
            law(&w["force"]),
            law(&w["mean_force"]),
            law(&w["rank"]),
            collapse,
            w["of_mean_force"]["slope"].as_f64().unwrap_or(f64::NAN)
        );
    }
    let _ = writeln!(
        md,
        "\nThe spread of the frames' first spanning forces shrinks as N^(-1/(2 nu)); fitted in \
         absolute force, in units of each frame's mean force <f>, and as the fraction q* of the \
         frame's contacts kept there (the rank unit, blind to every per-frame monotone change \
         of the forces; NaN where the partials predate q*). The frames' <f> spreads as \
         N^(-1/2) and the first spanning force follows it, so the absolute-force width holds a \
         part that shrinks as nu = 1 would, which the mean-force unit removes \
         (docs/scaling.md, \"Threshold units and the width of the transition\")."
    );
}

/// The frames' two transitions (summary.json's `transitions` of every group), when any
/// group has them: where force chains and where rigid clusters first span, the kept
/// network's mean degree at each, and the spanning force cluster's rigid part.
fn transitions_section(md: &mut String, summary: &SummaryFile) {
    let groups: Vec<&serde_json::Value> = summary.groups().collect();
    transitions_table(md, summary.threshold_unit().as_str(), &groups);
}

/// The table of [`transitions_section`] for summary.json `groups` of one threshold
/// `unit` (those without `transitions` left out; nothing when none has them).
pub(crate) fn transitions_table(md: &mut String, unit: &str, groups: &[&serde_json::Value]) {
    let groups: Vec<&serde_json::Value> = groups
        .iter()
        .copied()
        .filter(|g| {
            let t = &g["transitions"];
            // the first spanning force alone is in the groups table's analyses already
            t["rigid"].is_object() || t["connected"]["mean_degree"].is_object()
        })
        .collect();
    if groups.is_empty() {
        return;
    }
    let _ = writeln!(
        md,
        "\n## Force chains and rigid clusters, frame by frame\n\n\
         Each frame's own transitions ({unit} unit): the first spanning force f* of the force \
         chains (connected clusters) and of the rigid clusters (pebble game), the mean degree \
         z = 2 (bonds kept) / N of the kept network at each, and, at the force chains' f*, the \
         spanning cluster's share of the particles and how much of it is rigid (its largest \
         rigid cluster; all its rigid clusters of 3 or more particles). Means over the frames, \
         errors from blocks of the resampling length. A 2D network of frictionless discs is \
         rigid as a whole only from z = 4.\n\n\
         | N | rate | frames (never span: chains, rigid) | f*, chains | z at f* | f*, rigid | z at rigid f* | rigid f* / f* | spanning cluster / N | its largest rigid cluster | in rigid clusters |\n\
         |---|---|---|---|---|---|---|---|---|---|---|"
    );
    let spread = |v: &serde_json::Value| {
        pm(
            v["mean"].as_f64().unwrap_or(f64::NAN),
            v["mean_err"].as_f64().unwrap_or(f64::NAN),
        )
    };
    for g in groups {
        let t = &g["transitions"];
        let (c, r, s) = (&t["connected"], &t["rigid"], &t["spanning_cluster"]);
        let mean = |v: &serde_json::Value| v["first_spanning_force"]["mean"].as_f64();
        let ratio = match (mean(r), mean(c)) {
            (Some(r), Some(c)) if c > 0.0 => format!("{:.3}", r / c),
            _ => "–".into(),
        };
        let never = |v: &serde_json::Value| {
            v["never_spans"]
                .as_u64()
                .map_or("–".into(), |n| n.to_string())
        };
        let _ = writeln!(
            md,
            "| {} | {} | {} ({}, {}) | {} | {} | {} | {} | {ratio} | {} | {} | {} |",
            g["n_particles"],
            g["rate"],
            g["frames"],
            never(c),
            never(r),
            spread(&c["first_spanning_force"]),
            spread(&c["mean_degree"]),
            spread(&r["first_spanning_force"]),
            spread(&r["mean_degree"]),
            spread(&s["particle_fraction"]),
            spread(&s["largest_rigid_fraction"]),
            spread(&s["rigid_fraction"]),
        );
    }
}

/// What exponents_rigid.csv says of the rigid clusters' f_c, beside connectivity's.
fn rigid_note(dir: &Path) -> String {
    let rigid = exponents_csv::read(&dir.join("exponents_rigid.csv")).unwrap_or_default();
    let parts: Vec<String> = rigid
        .iter()
        .filter(|r| r.f_c.is_finite())
        .map(|r| format!("rate {}: rigid f_c = {}", r.rate, pm(r.f_c, r.f_c_err)))
        .collect();
    if parts.is_empty() {
        String::new()
    } else {
        format!(" ({})", parts.join(", "))
    }
}

/// The rate law's joint statistics in words: how a and b correlate, the fit's chi^2,
/// the paper's law tested against our points (alone and jointly against our best fit),
/// and the fit with the baseline nu0 left free.
pub fn law_tests(l: &crate::reduce::scaling::power_law::RateLaw) -> String {
    let p = |v: f64| {
        if v.is_finite() {
            format!("{v:.2e}")
        } else {
            "–".into()
        }
    };
    let mut out = format!(
        "a and b correlate: corr(a, b) = {:.2} (cov {:.3e}); chi² = {:.2} on {} dof. The paper's law against our {} points: chi² = {:.1}, p = {}; jointly against our best fit, Δchi² = {:.1} on 2 dof (outside our 68% / 95% joint region above 2.30 / 5.99), p = {}.",
        l.corr_ab,
        l.cov_ab,
        l.chi2,
        l.dof,
        l.points.len(),
        l.paper_chi2,
        p(l.paper_p_value),
        l.paper_delta_chi2,
        p(l.paper_delta_p_value)
    );
    if l.paper_chi2_gamma.is_finite() {
        out += &format!(
            " Its gamma law (a' = 0.046): chi² = {:.1}, p = {}.",
            l.paper_chi2_gamma,
            p(l.paper_p_value_gamma)
        );
    }
    if l.nu0_free.is_finite() {
        out += &format!(
            " With the baseline free, nu = nu0 + a x^b: nu0 = {}, a = {}, b = {}, chi²/dof = {:.2}.",
            pm(l.nu0_free, l.nu0_free_err),
            pm(l.a_free, l.a_free_err),
            pm(l.b_free, l.b_free_err),
            l.chi2_per_dof_free
        );
    } else {
        out += " The baseline is not fitted free (it needs four rates above rc).";
    }
    out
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
    ensembles_section(&mut md, &summary);
    transitions_section(&mut md, &summary);
    exponents_section(&mut md, dir, &summary, &rows);
    rate_law_section(&mut md, &summary, law.as_ref());
    figures_section(&mut md, dir, &summary);
    if let Some(table) = accuracy_table {
        let _ = writeln!(md, "\n## Speed against error\n\n{table}");
    }
    Ok(md)
}

/// The groups: runs, frames, tau_int and the resampling units.
fn ensembles_section(md: &mut String, summary: &SummaryFile) {
    let _ = writeln!(
        md,
        "## Ensembles\n\n| N | rate | runs | frames | tau_int (frames) | block (frames) | resampling units |\n|---|---|---|---|---|---|---|"
    );
    for g in summary.groups() {
        let runs: Vec<&serde_json::Value> = summary
            .runs()
            .filter(|r| r["n_particles"] == g["n_particles"] && r["rate"] == g["rate"])
            .collect();
        let of_runs = |key: &str| {
            let v: Vec<f64> = runs.iter().filter_map(|r| r[key].as_f64()).collect();
            range_text(&v)
        };
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} | {} | {} |",
            g["n_particles"],
            g["rate"],
            g["runs"],
            g["frames"],
            of_runs("tau_int"),
            of_runs("block_frames"),
            g["resampling_units"]
        );
    }
    let _ = writeln!(
        md,
        "\ntau_int is the integrated autocorrelation time of each frame's first spanning force \
         (1/2 for independent frames; range over the runs). Errors come from a bootstrap over \
         the resampling units: whole runs when a group has 10 or more, else blocks of 4 tau_int \
         frames pooled across its runs (SPEC §4)."
    );
}

/// The exponents per rate, their drift, widths, pair-by-pair quotients and
/// amplitudes, and the comparison with the paper.
fn exponents_section(md: &mut String, dir: &Path, summary: &SummaryFile, rows: &[ExponentsRow]) {
    let _ = writeln!(
        md,
        "\n## Exponents (finite-size scaling, bootstrap errors)\n"
    );
    if rows.is_empty() {
        let _ = writeln!(md, "No rate group has the three sizes the fits need.\n");
    } else {
        let _ = writeln!(md, "| rate | f_c | nu | beta | gamma | gamma from chi/(1 − P_max) | gamma from chi without isolated particles | eta from g(r) | eta = 2 beta/nu | eta = 2 - gamma/nu | d_f | sizes |");
        let _ = writeln!(md, "|---|---|---|---|---|---|---|---|---|---|---|---|");
        for r in rows {
            let _ = writeln!(
                md,
                "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {}–{} ({}) |",
                r.rate,
                pm(r.f_c, r.f_c_err),
                pm(r.nu, r.nu_err),
                pm(r.beta, r.beta_err),
                gamma_cell(r),
                pm(r.gamma_stauffer, r.gamma_stauffer_err),
                pm(r.gamma_ns, r.gamma_ns_err),
                pm(r.eta_gr, r.eta_gr_err),
                pm(r.eta_beta, r.eta_beta_err),
                pm(r.eta_gamma, r.eta_gamma_err),
                pm(r.d_f, r.d_f_err),
                r.n_min,
                r.n_max,
                r.n_sizes
            );
        }
        drift_section(md, rows);
        width_section(md, summary, rows);
        quotient_section(md, summary);
        amplitude_section(md, summary, rows);
        let _ = writeln!(md, "\n### Beside the paper\n\n| rate | nu (ours) | nu (paper's law) | ours − paper | gamma (ours) | gamma (paper's law) | ours − paper |\n|---|---|---|---|---|---|---|");
        for r in rows {
            let (nu_p, gamma_p) = paper::law_at(r.rate);
            let _ = writeln!(
                md,
                "| {} | {} | {nu_p:.3} | {} | {} | {gamma_p:.3} | {} |",
                r.rate,
                pm(r.nu, r.nu_err),
                sigmas(r.nu - nu_p, r.nu_err),
                gamma_cell(r),
                if r.gamma_collapse_passes() {
                    sigmas(r.gamma - gamma_p, r.gamma_err)
                } else {
                    "–".to_string()
                }
            );
        }
        let _ = writeln!(
            md,
            "\nWhat is compared: the paper fits its exponents to connectivity percolation of the \
             force network (a contact is kept when its force exceeds f_t) and, in its own \
             discussion, calls them rigidity-percolation-like. That is what these columns measure. \
             Rigid clusters (`--rigidity`, pebble game) percolate at a much smaller f_t, where \
             the network is far denser; their fits, when run, are in exponents_rigid.csv{}.",
            rigid_note(dir)
        );
        let _ = writeln!(md, "\nThe paper's law: nu − {} = {} x^{}, gamma − {} = {} x^{}, x = (rate − rc)/rc, rc = {}.", rp::NU.0, paper::A, paper::B, rp::GAMMA.0, paper::A_PRIME, paper::B, paper::RC);
        let fmt_ref = |v: &[(&str, f64, f64)]| {
            v.iter()
                .map(|(n, x, e)| format!("{n} = {x} ± {e}"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        let _ = writeln!(md, "The paper at rate 1e-6: {}. Rigidity percolation: {}. Random percolation: nu = 4/3, beta = 5/36, gamma = 43/18, eta = 5/24, d_f = 91/48.", fmt_ref(&paper::AT_1E6), fmt_ref(&rp::TABLE));
    }
}

/// The rate law through the rates, and the fits' notes.
fn rate_law_section(
    md: &mut String,
    summary: &SummaryFile,
    law: Option<&crate::reduce::scaling::power_law::RateLaw>,
) {
    let _ = writeln!(md, "\n## Rate law\n");
    match law {
        Some(l) => {
            let _ = writeln!(md, "nu − nu_RP = a x^b: a = {}, b = {}; gamma − gamma_RP = a' x^b: a' = {} (paper: a = 0.027(4), b = 0.73(4), a' = 0.046(5)).",
                pm(l.a, l.a_err), pm(l.b, l.b_err), pm(l.a_prime, l.a_prime_err));
            let _ = writeln!(md, "\n{}", law_tests(l));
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
}

/// The figures drawn, embedded, and the analysis' warnings.
fn figures_section(md: &mut String, dir: &Path, summary: &SummaryFile) {
    let _ = writeln!(md, "\n## Figures\n");
    for f in summary.figures() {
        let _ = writeln!(md, "- {f}");
    }
    for name in crate::output::FIGURE_NAMES
        .iter()
        .copied()
        .chain(["fig2_fss_rigid"])
    {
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
}

/// Build REPORT.md for `dir` and write it to `dir/REPORT.md`; with `beside`, an
/// analysis of the same runs in the other threshold unit, the two units' exponents
/// side by side last ([`super::report_both_units`]).
pub fn write(dir: &Path, accuracy_table: Option<&str>, beside: Option<&Path>) -> Result<PathBuf> {
    let mut md = build(dir, accuracy_table)?;
    if let Some(other) = beside {
        md += &super::report_both_units::section(dir, other)?;
    }
    write_atomic(&dir.join("REPORT.md"), md.as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// gamma is given where the chi collapse passes, else why not and gamma/nu at f_c.
    #[test]
    fn gamma_only_where_the_chi_collapse_passes() {
        let row = |s: f64| ExponentsRow {
            gamma: 2.86,
            gamma_err: 0.07,
            quality_chi: s,
            gamma_over_nu_at_f_c: 1.539,
            gamma_over_nu_at_f_c_err: 0.024,
            ..ExponentsRow::default()
        };
        assert_eq!(gamma_cell(&row(2.2)), "2.860 ± 0.070");
        assert_eq!(
            gamma_cell(&row(12.9)),
            "not reported: chi collapse S = 12.9 > 3 (gamma/nu at f_c = 1.539 ± 0.024)"
        );
    }

    fn row(nu: f64, nu_err: f64, without: f64) -> ExponentsRow {
        ExponentsRow {
            rate: 1e-3,
            nu,
            nu_err,
            nu_without_smallest: without,
            n_sizes: 4,
            n_min: 2048,
            quality: 1.1,
            quality_p_inf: 1.0,
            quality_chi: 1.0,
            ..ExponentsRow::default()
        }
    }

    #[test]
    fn verdict_flags_a_drift_beyond_three_sigma() {
        let v = verdict(&row(0.89, 0.056, 1.39));
        assert!(v.starts_with("sizes too small to resolve nu"), "{v}");
        assert!(v.contains("+0.50") && v.contains("8.9 σ"), "{v}");
        let v = verdict(&row(1.30, 0.1, 1.35));
        assert!(v.starts_with("nu stable"), "{v}");
        let v = verdict(&row(1.30, 0.1, f64::NAN));
        assert!(v.contains("not measured"), "{v}");
    }

    #[test]
    fn verdict_flags_poor_collapses_and_disagreeing_cross_checks() {
        let mut r = row(1.3, 0.1, 1.32);
        r.quality_chi = 11.0;
        r.beta_over_nu = 0.41;
        r.beta_over_nu_err = 0.02;
        r.beta_over_nu_at_f_c = 0.29;
        r.beta_over_nu_at_f_c_err = 0.02;
        let v = verdict(&r);
        assert!(
            v.contains("chi collapse is not within errors (S = 11.0)"),
            "{v}"
        );
        assert!(v.contains("beta/nu from the collapse (0.410) and from the fit at f_c (0.290) disagree (4.2 σ)"), "{v}");
        assert!(!v.contains("P_s collapse"), "{v}");
    }

    #[test]
    fn ranges_and_sigmas_read_plainly() {
        assert_eq!(range_text(&[3.0, 5.0, 4.0]), "3–5");
        assert_eq!(range_text(&[0.5]), "0.50");
        assert_eq!(range_text(&[]), "–");
        assert_eq!(sigmas(0.2, 0.1), "+0.200 (2.0 σ)");
    }
}

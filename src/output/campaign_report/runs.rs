//! The campaign report's sections from the analyses' summary.json and curves.csv:
//! the groups, the start-up transient, and the force scale against the rate.

use super::{by_rate, json_f64, json_text, rate_cell, Analyses, CampaignReport};
use crate::error::Result;
use crate::number::{fmt_general, fmt_known, fmt_value_error};
use crate::output::summary_json::SummaryFile;
use crate::output::{exponents_csv, results_h5};
use crate::reduce::scaling::exponents::ExponentsRow;
use serde_json::Value;
use std::path::Path;

/// A group's (N, rate) as summary.json writes it: the printed values, and the
/// numbers they compare by.
#[derive(Clone, Debug)]
struct SummaryGroupKey<'a> {
    n: &'a Value,
    rate: &'a Value,
}

impl SummaryGroupKey<'_> {
    fn of(v: &Value) -> SummaryGroupKey<'_> {
        SummaryGroupKey {
            n: &v["n_particles"],
            rate: &v["rate"],
        }
    }

    fn same(&self, other: &SummaryGroupKey) -> bool {
        self.n.as_f64() == other.n.as_f64() && self.rate.as_f64() == other.rate.as_f64()
    }
}

/// The runs of `summary` in the group `key`.
fn group_runs<'a>(summary: &'a SummaryFile, key: &SummaryGroupKey) -> Vec<&'a Value> {
    summary
        .runs()
        .filter(|r| SummaryGroupKey::of(r).same(key))
        .collect()
}

/// The opening counts and the groups table: runs, frames kept, tau_int, effectively
/// independent frames (sum over runs of frames / 2 tau_int) and the resampling blocks.
pub(super) fn groups_section(lines: &mut Vec<String>, analyses: &Analyses) {
    let runs: usize = analyses.summaries().map(|s| s.runs().count()).sum();
    let frames: u64 = analyses
        .summaries()
        .filter_map(|s| s.frames().as_u64())
        .sum();
    lines.push(format!(
        "Runs: {runs}; frames kept (after the start-up cut below): {frames}. Groups:"
    ));
    lines.push(String::new());
    lines.push("| N | rate | runs | frames kept | tau_int of the first spanning force (frames) | effectively independent frames | resampling block (frames) | resampling units |".into());
    lines.push("|---|---|---|---|---|---|---|---|".into());
    for summary in analyses.summaries() {
        for g in summary.groups() {
            let runs = group_runs(summary, &SummaryGroupKey::of(g));
            let mut blocks: Vec<u64> = runs
                .iter()
                .filter_map(|r| r["block_frames"].as_u64())
                .collect();
            blocks.sort_unstable();
            blocks.dedup();
            let taus: Vec<f64> = runs.iter().filter_map(|r| r["tau_int"].as_f64()).collect();
            let tau = if taus.is_empty() {
                "–".to_string()
            } else {
                let lo = taus.iter().copied().fold(f64::INFINITY, f64::min);
                let hi = taus.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                format!("{lo:.2}–{hi:.2}")
            };
            // sum over the runs of frames / (2 tau_int): issue 14 asks for >= 500 per (N, rate)
            let independent = if taus.len() == runs.len() {
                let sum = runs
                    .iter()
                    .map(|r| json_f64(&r["frames"]) / (2.0 * json_f64(&r["tau_int"])))
                    .fold(0.0, |s, x| s + x);
                format!("{sum:.0}")
            } else {
                "–".into()
            };
            let blocks: Vec<String> = blocks.iter().map(u64::to_string).collect();
            let units = g.get("resampling_units").map_or("–".into(), json_text);
            lines.push(format!(
                "| {} | {} | {} | {} | {tau} | {independent} | {} | {units} |",
                json_text(&g["n_particles"]),
                json_text(&g["rate"]),
                json_text(&g["runs"]),
                json_text(&g["frames"]),
                blocks.join(", ")
            ));
        }
    }
}

/// A start-up check's two cells: the early/late deviation against its limit (flagged
/// when above it) and the mean shift; `–` without a check.
fn start_up_cells(check: Option<&Value>) -> (String, String) {
    match check {
        Some(c) if c.as_object().is_some_and(|o| !o.is_empty()) => {
            let (ratio, limit) = (json_f64(&c["deviation_ratio"]), json_f64(&c["limit"]));
            let flag = if ratio > limit { " **transient**" } else { "" };
            (
                format!("{ratio:.2} ({limit:.2}){flag}"),
                format!("{:+.2}", json_f64(&c["mean_shift"])),
            )
        }
        _ => ("–".into(), "–".into()),
    }
}

const START_UP_TEXT: [&str; 5] = [
    "The decks discard a strain of 1 before the first frame. Per group, the first 10% of",
    "every run's frames against the rest (`start_up` in summary.json): the rms deviation of",
    "the first spanning force from the later frames' mean over their sd, and the mean shift",
    "in those sds; a steady state stays below the limit (three standard errors). Without",
    "the cut (out/rate-law/uncut/) and with it (every analysis below); docs/steady-state.md.",
];

/// The start-up transient per group, without the strain cut (OUT/uncut/) and with it,
/// then what the cut does to nu.
pub(super) fn start_up_section(
    lines: &mut Vec<String>,
    r: &CampaignReport,
    analyses: &Analyses,
) -> Result<()> {
    lines.push(String::new());
    lines.push(format!(
        "## The start-up transient: frames sheared less than a strain of {} are left out",
        r.discard_strain
    ));
    lines.push(String::new());
    lines.extend(START_UP_TEXT.iter().map(|s| s.to_string()));
    lines.push(String::new());
    lines.push("| N | rate | frames left out by the cut | early/late deviation, all frames (limit) | mean shift | with the cut (limit) | mean shift |".into());
    lines.push("|---|---|---|---|---|---|---|".into());
    let uncut = super::read_summaries(r.out, "uncut")?;
    let uncut_check = |key: &SummaryGroupKey| {
        uncut
            .iter()
            .flat_map(|s| s.groups())
            .filter(|g| SummaryGroupKey::of(g).same(key))
            .last()
            .and_then(|g| g.get("start_up"))
    };
    for summary in analyses.summaries() {
        let mut groups: Vec<&Value> = summary.groups().collect();
        groups.sort_by(|a, b| {
            let (ka, kb) = (SummaryGroupKey::of(a), SummaryGroupKey::of(b));
            json_f64(kb.rate)
                .total_cmp(&json_f64(ka.rate))
                .then(json_f64(ka.n).total_cmp(&json_f64(kb.n)))
        });
        for g in groups {
            let key = SummaryGroupKey::of(g);
            let dropped: u64 = group_runs(summary, &key)
                .iter()
                .filter_map(|r| r["discarded_frames"].as_u64())
                .sum();
            let (a, sa) = start_up_cells(uncut_check(&key));
            let (b, sb) = start_up_cells(g.get("start_up"));
            lines.push(format!(
                "| {} | {} | {dropped} | {a} | {sa} | {b} | {sb} |",
                json_text(key.n),
                json_text(key.rate)
            ));
        }
    }
    cut_effect_table(lines, r.out, &analyses.fits[0])
}

/// nu with every frame and with the cut (the force unit's fits, `cut`), with and
/// without the smallest size.
fn cut_effect_table(lines: &mut Vec<String>, out: &Path, cut: &[ExponentsRow]) -> Result<()> {
    lines.push(String::new());
    lines.push("What the cut does to nu (force units, every rate's sizes; the uncut fits in out/rate-law/uncut/):".into());
    lines.push(String::new());
    lines.push("| rate | nu, all frames | nu without smallest N, all frames | nu, with the cut | nu without smallest N, with the cut |".into());
    lines.push("|---|---|---|---|---|".into());
    for p in by_rate(&out.join("uncut"), "exponents.csv")? {
        for u in exponents_csv::read(&p)? {
            let Some(c) = cut.iter().find(|c| rate_cell(c) == rate_cell(&u)) else {
                continue;
            };
            lines.push(format!(
                "| {} | {} | {} | {} | {} |",
                rate_cell(&u),
                fmt_value_error(u.nu, u.nu_err, 3),
                fmt_known(u.nu_without_smallest, 3),
                fmt_value_error(c.nu, c.nu_err, 3),
                fmt_known(c.nu_without_smallest, 3),
            ));
        }
    }
    Ok(())
}

/// The threshold where the P_s of N = 2048 crosses 1/2, linear between grid points
/// (NaN when it never does or the analysis has no such group), from its results.h5:
/// the same P_s(f_t) as its curves.csv, which is written from these curves.
fn half_crossing(results: &Path) -> Result<f64> {
    let groups = results_h5::read_groups(results)?;
    let Some(g) = groups.iter().find(|g| g.key.n_particles == 2048) else {
        return Ok(f64::NAN);
    };
    let p_s = g.means().p_s;
    let mut ps: Vec<(f64, f64)> = g.thresholds.iter().copied().zip(p_s).collect();
    ps.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    Ok(ps
        .windows(2)
        .find(|w| w[0].1 >= 0.5 && 0.5 > w[1].1)
        .map_or(f64::NAN, |w| {
            let ((t0, p0), (t1, p1)) = (w[0], w[1]);
            t0 + (0.5 - p0) * (t1 - t0) / (p1 - p0)
        }))
}

/// At N = 2048, the size every rate has: f* where P_s = 1/2, the frames' mean contact
/// force <f>, their ratio, and the fitted f_c where the rate has one (issue 14).
pub(super) fn force_scale_section(lines: &mut Vec<String>, analyses: &Analyses) -> Result<()> {
    let mut table = Vec::new();
    for (dir, summary) in &analyses.force {
        let runs: Vec<&Value> = summary
            .runs()
            .filter(|r| r["n_particles"].as_u64() == Some(2048))
            .collect();
        let Some(first) = runs.first() else {
            continue;
        };
        let frames: u64 = runs.iter().filter_map(|r| r["frames"].as_u64()).sum();
        let weighted = runs
            .iter()
            .map(|r| json_f64(&r["mean_force"]) * json_f64(&r["frames"]))
            .fold(0.0, |s, x| s + x);
        let mean_f = weighted / frames as f64;
        let half = half_crossing(&dir.join("results.h5"))?;
        let fc = exponents_csv::read(&dir.join("exponents.csv"))?
            .last()
            .map_or("–".into(), |r| fmt_value_error(r.f_c, r.f_c_err, 5));
        table.push(format!(
            "| {} | {frames} | {} | {} | {} | {fc} |",
            fmt_general(json_f64(&first["rate"]), 6),
            crate::number::fmt_decimals(half, 5),
            crate::number::fmt_decimals(mean_f, 5),
            crate::number::fmt_decimals(half / mean_f, 3),
        ));
    }
    if table.is_empty() {
        return Ok(());
    }
    lines.extend(
        [
            "",
            "## The force scale against the rate (N = 2048)",
            "",
            "f*(2048): the threshold where P_s = 1/2 at N = 2048 (linear between grid points);",
            "<f>: the mean contact force over the frames; f_c: the finite-size-scaling fit where",
            "the rate has >= 3 sizes. The paper gives f_c = 0.01084 at rate 1e-6 (Fig. 1 caption).",
            "",
            "| rate | frames | f*(2048) (Kn d0) | <f> (Kn d0) | f*(2048) / <f> | f_c (fit, all sizes) |",
            "|---|---|---|---|---|---|",
        ]
        .map(String::from),
    );
    lines.extend(table);
    Ok(())
}

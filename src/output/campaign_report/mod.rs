//! The campaign's REPORT.md (`make reproduce-rate-law`, `shearperc campaign-report`):
//! every rate of a campaign analyzed from its committed partials, in one Markdown
//! file beside the per-rate reports ([`super::report_md`]) and the across-rates one
//! ([`super::report_across_rates`]).
//!
//! It reads what `scripts/reproduce_rate_law.sh` wrote under OUT — per rate and
//! threshold unit an analysis (`UNIT/rateR/`: summary.json, exponents.csv, results.h5,
//! drift/drift.csv, REPORT.md), the uncut analyses (`uncut/rateR/`), the laws across
//! rates (`UNIT/all-rates/`, `UNIT/common/`), the realization check
//! (`realizations.md`) and the independent collapse check (`collapse_check.md`) — and
//! the campaign's runs themselves (RESULTS/N*/rate*/r*/: run.json and log.lammps.gz)
//! for what they cost. Sections, in order:
//! - `runs.rs`: the groups (runs, frames, tau_int, resampling blocks), the start-up
//!   transient with and without the strain cut, and the force scale against the rate;
//! - `fits.rs`: the exponents in both units, the transition widths, the finite-size
//!   drift, the per-rate verdicts, and the rate law on all and on the common sizes;
//! - `cost.rs`: the CPU-hours of every run, from LAMMPS' own loop times.
//!
//! Numbers are spelled by [`crate::number`]; a value that is not known prints `–`.

mod cost;
mod fits;
mod runs;
pub mod slow_end;

use cost::gunzip_text;

use crate::error::{Error, Result};
use crate::output::exponents_csv;
use crate::output::summary_json::SummaryFile;
use crate::output::write_atomic;
use crate::reduce::scaling::exponents::ExponentsRow;
use std::path::{Path, PathBuf};

/// The threshold units the campaign is analyzed in, in the report's order.
const UNITS: [&str; 2] = ["force", "mean-force"];

/// What the report is built from.
#[derive(Clone, Debug)]
pub struct CampaignReport<'a> {
    /// What `scripts/reproduce_rate_law.sh` wrote (out/rate-law).
    pub out: &'a Path,
    /// The committed partials (results/rate-law), for the runs' cost.
    pub results: &'a Path,
    /// The sizes every rate with three or more sizes shares (`N2048`, ...), whose
    /// analyses are in OUT/UNIT/common/; empty when there are none.
    pub common: &'a [String],
    /// The start-up strain cut, as given on the command line.
    pub discard_strain: &'a str,
}

/// The report's text.
pub fn build(r: &CampaignReport) -> Result<String> {
    let mut lines = vec![
        "# The rate law from our own simulations (committed partial results)".to_string(),
        String::new(),
    ];
    let analyses = Analyses::read(r.out)?;
    runs::groups_section(&mut lines, &analyses);
    runs::start_up_section(&mut lines, r, &analyses)?;
    fits::exponents_section(&mut lines, &analyses);
    fits::checks_sections(&mut lines, r.out)?;
    fits::width_section(&mut lines, r.out, &analyses)?;
    fits::drift_section(&mut lines, r.out)?;
    fits::verdicts_section(&mut lines, r.out)?;
    fits::rate_law_section(&mut lines, r.out, &analyses);
    fits::common_section(&mut lines, r.out, r.common)?;
    runs::force_scale_section(&mut lines, &analyses)?;
    cost::cost_section(&mut lines, r.results)?;
    let mut text = lines.join("\n");
    text.push('\n');
    Ok(text)
}

/// Build the report and write it to OUT/REPORT.md atomically.
pub fn write(r: &CampaignReport) -> Result<PathBuf> {
    let text = build(r)?;
    write_atomic(&r.out.join("REPORT.md"), text.as_bytes())
}

/// The rate of a `rateR` directory name (`rate1e-3` -> 0.001).
fn rate_of_name(name: &str) -> Option<f64> {
    let r = name.strip_prefix("rate")?;
    let digits = !r.is_empty() && r.chars().all(|c| c.is_ascii_digit() || ".e+-".contains(c));
    digits.then(|| r.parse().ok()).flatten()
}

/// The rate of the last `rateR` component of a path.
fn rate_of_path(path: &Path) -> Option<f64> {
    path.components()
        .filter_map(|c| rate_of_name(&c.as_os_str().to_string_lossy()))
        .next_back()
}

/// `dir/rate*/file` that exist, fastest rate first (1e-3, 4e-4, ...).
fn by_rate(dir: &Path, file: &str) -> Result<Vec<PathBuf>> {
    let mut found: Vec<(f64, PathBuf)> = Vec::new();
    for (_, rate_dir) in crate::read::campaign_tree::subdirs(dir, "rate")? {
        let path = rate_dir.join(file);
        if path.exists() {
            if let Some(rate) = rate_of_path(&path) {
                found.push((rate, path));
            }
        }
    }
    found.sort_by(|a, b| b.0.total_cmp(&a.0));
    Ok(found.into_iter().map(|(_, p)| p).collect())
}

/// What most sections read of the per-rate analyses, read once: every rate's
/// force-unit summary.json beside its directory (fastest rate first), and the
/// exponents.csv rows of both units ([`UNITS`] order).
struct Analyses {
    force: Vec<(PathBuf, SummaryFile)>,
    fits: [Vec<ExponentsRow>; 2],
}

impl Analyses {
    fn read(out: &Path) -> Result<Analyses> {
        let force = by_rate(&out.join("force"), "summary.json")?
            .into_iter()
            .map(|p| {
                let summary = SummaryFile::read(&p)?;
                let dir = p.parent().unwrap_or(Path::new(".")).to_path_buf();
                Ok((dir, summary))
            })
            .collect::<Result<_>>()?;
        let fits = [rows(&out.join(UNITS[0]))?, rows(&out.join(UNITS[1]))?];
        Ok(Analyses { force, fits })
    }

    /// The force-unit summaries, fastest rate first.
    fn summaries(&self) -> impl Iterator<Item = &SummaryFile> {
        self.force.iter().map(|(_, s)| s)
    }

    /// Each unit's fits, in [`UNITS`] order.
    fn units(&self) -> impl Iterator<Item = (&'static str, &[ExponentsRow])> {
        UNITS.into_iter().zip(self.fits.iter().map(Vec::as_slice))
    }
}

/// Every rate's summary.json of one unit, fastest rate first.
fn read_summaries(out: &Path, unit: &str) -> Result<Vec<SummaryFile>> {
    by_rate(&out.join(unit), "summary.json")?
        .iter()
        .map(|p| SummaryFile::read(p))
        .collect()
}

/// The exponents.csv rows of every `dir/rate*/`, fastest rate first.
fn rows(dir: &Path) -> Result<Vec<ExponentsRow>> {
    let mut rows = Vec::new();
    for p in by_rate(dir, "exponents.csv")? {
        rows.extend(exponents_csv::read(&p)?);
    }
    Ok(rows)
}

/// A rate as exponents.csv spells it (so equal rates compare equal as text).
fn rate_cell(r: &ExponentsRow) -> String {
    crate::number::fmt_plain(r.rate)
}

/// A JSON value as the report prints it: integers as integers, other numbers in
/// [`crate::number::fmt_short`], strings as they are, null as `None`.
fn json_text(v: &serde_json::Value) -> String {
    match v {
        serde_json::Value::Number(n) if n.is_f64() => {
            crate::number::fmt_short(n.as_f64().unwrap_or(f64::NAN))
        }
        serde_json::Value::Number(n) => n.to_string(),
        serde_json::Value::String(s) => s.clone(),
        serde_json::Value::Null => "None".into(),
        serde_json::Value::Bool(b) => if *b { "True" } else { "False" }.into(),
        other => other.to_string(),
    }
}

/// A JSON number (NaN when absent or null).
fn json_f64(v: &serde_json::Value) -> f64 {
    v.as_f64().unwrap_or(f64::NAN)
}

/// A text file's lines (without its trailing newlines).
fn file_lines(path: &Path) -> Result<Vec<String>> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    Ok(text
        .trim_end_matches('\n')
        .lines()
        .map(String::from)
        .collect())
}

/// The paper's law at `rate`: `base + a ((rate - rc)/rc)^0.73` above rc = 1e-5, the
/// rigidity-percolation `base` below.
fn paper_law(rate: f64, a: f64, base: f64) -> f64 {
    let (b, rc) = (0.73, 1e-5);
    if rate > rc {
        base + a * ((rate - rc) / rc).powf(b)
    } else {
        base
    }
}

/// "nu / gamma" of the paper's laws at `rate` (a = 0.027, nu_RP = 1.21; a' = 0.046,
/// gamma_RP = 2.06).
fn paper_law_cell(rate: f64) -> String {
    format!(
        "{:.2} / {:.2}",
        paper_law(rate, 0.027, 1.21),
        paper_law(rate, 0.046, 2.06)
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rates_of_names_and_paths() {
        assert_eq!(rate_of_name("rate1e-3"), Some(1e-3));
        assert_eq!(rate_of_name("rate4e-4"), Some(4e-4));
        assert_eq!(rate_of_name("rates"), None);
        assert_eq!(rate_of_name("rate"), None);
        let p = Path::new("out/force/common/rate2e-4/drift/drift.csv");
        assert_eq!(rate_of_path(p), Some(2e-4));
    }

    #[test]
    fn json_values_print_as_written() {
        let v: serde_json::Value =
            serde_json::from_str(r#"[2048, 0.001, 1e-05, "x", null, 4.0]"#).unwrap();
        let printed: Vec<String> = v.as_array().unwrap().iter().map(json_text).collect();
        assert_eq!(printed, ["2048", "0.001", "1e-05", "x", "None", "4.0"]);
    }

    #[test]
    fn the_paper_law_holds_its_baseline_below_rc() {
        assert_eq!(paper_law(1e-6, 0.027, 1.21), 1.21);
        // 1e-3: x = 99, 1.21 + 0.027 * 99^0.73 = 1.98 (the paper's nu at 1e-3)
        assert_eq!(format!("{:.2}", paper_law(1e-3, 0.027, 1.21)), "1.98");
    }
}

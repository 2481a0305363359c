//! The slow end's REPORT.md (`make reproduce-slow-end`, `shearperc slow-end-report`):
//! force chains and rigid clusters in the same frames, from the committed partials of
//! the slow-end campaign and the fast end's.
//!
//! It reads what `scripts/reproduce_slow_end.sh` wrote under OUT — per threshold unit the
//! report across every rate (`UNIT/all-rates/REPORT.md`, [`crate::output::report_across_rates`]),
//! the systematic-error budget (`systematics/SYSTEMATICS.md`,
//! [`crate::output::systematics`]), the realization table behind the budget's
//! realization check when written (`realizations.md`,
//! [`crate::output::realizations_md`]) and the figures — and the
//! slow-end runs' logs (SLOW/N*/rate*/r*/log.lammps.gz) for what they cost. The rank
//! unit is in the report when the reproduction analyzed it (OUT/rank/).

use super::gunzip_text;
use crate::error::{Error, Result};
use crate::output::write_atomic;
use crate::read::campaign_tree::{rate_names, subdirs};
use crate::read::lammps_log::loop_segments;
use std::path::{Path, PathBuf};

/// What the report is built from.
#[derive(Clone, Debug)]
pub struct SlowEndReport<'a> {
    /// What `scripts/reproduce_slow_end.sh` wrote (out/slow-end).
    pub out: &'a Path,
    /// The slow-end campaign's committed runs (results/slow-end).
    pub slow: &'a Path,
    /// The fast end's (results/rate-law), as the report names it.
    pub fast: &'a Path,
    /// The start-up strain cut, as given on the command line.
    pub discard_strain: &'a str,
}

/// The threshold units of the report, in its order: force and mean-force, and rank
/// when OUT/rank/ exists.
fn units(out: &Path) -> Vec<&'static str> {
    let mut units = vec!["force", "mean-force"];
    if out.join("rank").is_dir() {
        units.push("rank");
    }
    units
}

/// One (N, rate) group of the slow end: its runs with a log, their CPU-seconds (loop
/// seconds x ranks x CPU use) and their loop seconds x ranks.
struct GroupCost {
    n: String,
    rate: String,
    runs: usize,
    cpu_seconds: f64,
    core_seconds: f64,
}

/// Every SLOW/N*/rate*/ group's cost, slowest rate first, then by N.
fn group_costs(slow: &Path) -> Result<Vec<GroupCost>> {
    let mut groups = Vec::new();
    for (n_name, n_dir) in subdirs(slow, "N")? {
        for (rate_name, rate_dir) in subdirs(&n_dir, "rate")? {
            let (mut runs, mut cpu_seconds, mut core_seconds) = (0, 0.0, 0.0);
            for (_, run) in subdirs(&rate_dir, "r")? {
                let log = run.join("log.lammps.gz");
                if !log.is_file() {
                    continue;
                }
                runs += 1;
                for s in loop_segments(&gunzip_text(&log)?) {
                    cpu_seconds += s.cpu_seconds();
                    core_seconds += s.wall_rank_seconds();
                }
                // the sums carried from run to run at millisecond resolution
                cpu_seconds = (cpu_seconds * 1000.0).round() / 1000.0;
                core_seconds = (core_seconds * 1000.0).round() / 1000.0;
            }
            groups.push(GroupCost {
                n: n_name["N".len()..].to_string(),
                rate: rate_name["rate".len()..].to_string(),
                runs,
                cpu_seconds,
                core_seconds,
            });
        }
    }
    let key = |g: &GroupCost| {
        (
            g.rate.parse::<f64>().unwrap_or(f64::NAN),
            g.n.parse::<u64>().unwrap_or(0),
        )
    };
    groups.sort_by(|a, b| {
        let (ka, kb) = (key(a), key(b));
        ka.0.total_cmp(&kb.0).then(ka.1.cmp(&kb.1))
    });
    Ok(groups)
}

/// The cost table and its total.
fn cost_section(lines: &mut Vec<String>, slow: &Path) -> Result<()> {
    lines.extend(
        [
            "## What the slow-end runs cost",
            "",
            "From each run's log (log.lammps.gz), summed over its \"Loop time of T on P procs\" segments:",
            "CPU-hours = T x P x the \"C% CPU use\" LAMMPS prints after each loop, what the simulation used;",
            "wall-hours x ranks = T x P, what it held of the machine (more when the runs shared the cores",
            "with other work, as under `nice` beside builds). The campaign report counts both alike.",
            "",
            "| N | rate | runs | CPU-hours | wall-hours x ranks |",
            "|---|---|---|---|---|",
        ]
        .map(String::from),
    );
    let (mut cpu, mut core) = (0.0, 0.0);
    for g in group_costs(slow)? {
        lines.push(format!(
            "| {} | {} | {} | {:.2} | {:.2} |",
            g.n,
            g.rate,
            g.runs,
            g.cpu_seconds / 3600.0,
            g.core_seconds / 3600.0
        ));
        cpu += g.cpu_seconds;
        core += g.core_seconds;
    }
    lines.push(String::new());
    lines.push(format!(
        "In all: {:.2} CPU-hours ({:.2} wall-hours x ranks).",
        cpu / 3600.0,
        core / 3600.0
    ));
    Ok(())
}

/// The per-unit sections: each unit's report across rates, its headings one level down.
fn unit_sections(lines: &mut Vec<String>, out: &Path) -> Result<()> {
    for unit in units(out) {
        lines.extend([
            String::new(),
            format!("## In the {unit} unit"),
            String::new(),
        ]);
        if unit == "rank" {
            let rates: String = rate_names(&out.join("rank"))?
                .iter()
                .map(|r| format!("{r} "))
                .collect();
            lines.push(format!(
                "Only the slow-end rates whose every run has its rank partial: {rates}(q_c is a \
                 kept fraction; P_s rises with it)."
            ));
            lines.push(String::new());
        }
        let report = out.join(unit).join("all-rates").join("REPORT.md");
        lines.extend(crate::output::report_across_rates::read_sections(&report)?);
    }
    Ok(())
}

/// The budget table, after what it holds.
fn budget_section(lines: &mut Vec<String>, out: &Path) -> Result<()> {
    lines.extend(
        [
            "",
            "## The systematic-error budget (force unit)",
            "",
            "Every exponent as value ± stat ± syst: the statistical (bootstrap) error, then the",
            "largest change along each of four choices (strain cut 1 or 3 against 2; the size",
            "window without the smallest size and the largest three; the mean-force and rank",
            "units; the transition width's nu against the collapse's), summed in quadrature.",
            "Where the rate's realizations, each fitted alone over the same sizes, scatter more",
            "than 1.6 times the errors they report, stat is the bootstrap's error times that",
            "factor (the note gives it; below 0.6 the error stands and the note says so).",
            "",
        ]
        .map(String::from),
    );
    let budget = out.join("systematics").join("SYSTEMATICS.md");
    lines.extend(crate::output::systematics::read_table(&budget)?);
    Ok(())
}

/// Where the figures are, and the four shown inline when they exist.
fn figures_section(lines: &mut Vec<String>, out: &Path, slowest: &str) {
    lines.extend(
        [
            "",
            "## Figures",
            "",
            &format!(
                "- Figs. 1-2 at the slowest rate, {slowest}: `force/rate{slowest}/figures/` and \
                 `mean-force/rate{slowest}/figures/`"
            ),
            "- Fig. 3 across every rate with the rigidity-percolation band, and Figs. 4-5: \
             `force/all-rates/figures/`, `mean-force/all-rates/figures/`",
            "- Fig. 2 of the rigid clusters of the same frames at every slow rate: \
             `force/rate*/figures/fig2_fss_rigid.png`",
        ]
        .map(|l| l.to_string()),
    );
    let at_slowest = format!("force/rate{slowest}/figures");
    for rel in [
        format!("{at_slowest}/fig1_snapshots.png"),
        format!("{at_slowest}/fig2_fss.png"),
        format!("{at_slowest}/fig2_fss_rigid.png"),
        "force/all-rates/figures/fig3_exponents.png".to_string(),
    ] {
        if out.join(&rel).is_file() {
            let name = rel.rsplit('/').next().unwrap_or(&rel);
            lines.push(String::new());
            lines.push(format!("![{name}]({rel})"));
        }
    }
}

/// The report's text.
pub fn build(r: &SlowEndReport) -> Result<String> {
    // the campaign's rates are its rate*/ directories (each rate's threshold grids)
    let slowest = rate_names(r.slow)?
        .into_iter()
        .filter_map(|name| Some((name.parse::<f64>().ok()?, name)))
        .min_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(_, name)| name)
        .ok_or_else(|| {
            Error::Invalid(format!(
                "{}: no rate*/ directory; expected the slow-end campaign's committed partials",
                r.slow.display()
            ))
        })?;
    let mut lines = vec![
        "# The slow end: force chains and rigid clusters in the same frames".to_string(),
        String::new(),
        format!(
            "From the committed partials in `{}` (every run with rigid clusters) and `{}`;",
            r.slow.display(),
            r.fast.display()
        ),
        format!(
            "frames sheared less than a strain of {} left out. Written by",
            r.discard_strain
        ),
        "`scripts/reproduce_slow_end.sh`; numbers from the files below, none typed in.".into(),
        String::new(),
    ];
    cost_section(&mut lines, r.slow)?;
    unit_sections(&mut lines, r.out)?;
    budget_section(&mut lines, r.out)?;
    // the realizations' spread behind the budget's realization check, when written
    let spread = r.out.join("realizations.md");
    if spread.exists() {
        lines.extend(super::file_lines(&spread)?);
    }
    figures_section(&mut lines, r.out, &slowest);
    let mut text = lines.join("\n");
    text.push('\n');
    Ok(text)
}

/// Build the report and write it to OUT/REPORT.md atomically.
pub fn write(r: &SlowEndReport) -> Result<PathBuf> {
    let text = build(r)?;
    write_atomic(&r.out.join("REPORT.md"), text.as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Write;

    fn write(path: &Path, text: &str) {
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(path, text).unwrap();
    }

    fn log(path: &Path, text: &str) {
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        let mut gz = flate2::write::GzEncoder::new(
            std::fs::File::create(path).unwrap(),
            flate2::Compression::fast(),
        );
        gz.write_all(text.as_bytes()).unwrap();
        gz.finish().unwrap();
    }

    /// Two rates of N = 2048, every loop at 50% CPU use: 1e-6 (two runs, 1800 s on 2 ranks
    /// each: 2.00 wall-hours x ranks, 1.00 CPU-hours) listed before 1e-5 (one run, 900 s
    /// on 1 rank and 0.0004 s more: 0.25 and 0.125 hours, printed 0.12); the units'
    /// reports enter one heading level down; the budget from its header row; the
    /// figures at the slowest rate, 1e-6.
    #[test]
    fn a_report_by_hand() {
        let tmp = tempfile::tempdir().unwrap();
        let (slow, out) = (tmp.path().join("slow"), tmp.path().join("out"));
        let loop_line = |t: &str, p: u32| {
            format!("Loop time of {t} on {p} procs for 10 steps with 5 atoms\n\n50.0% CPU use with {p} MPI tasks\n")
        };
        for r in ["r00", "r01"] {
            log(
                &slow.join(format!("N2048/rate1e-6/{r}/log.lammps.gz")),
                &loop_line("1800", 2),
            );
        }
        let two_segments = loop_line("900", 1) + &loop_line("0.0004", 1);
        log(
            &slow.join("N2048/rate1e-5/r00/log.lammps.gz"),
            &two_segments,
        );
        for rate in ["rate1e-5", "rate1e-6"] {
            std::fs::create_dir_all(slow.join(rate)).unwrap();
        }
        for unit in ["force", "mean-force"] {
            let report = format!("# across rates ({unit})\n\n## Exponents\n\n| a |\n### kept\n");
            write(&out.join(unit).join("all-rates/REPORT.md"), &report);
        }
        write(
            &out.join("systematics/SYSTEMATICS.md"),
            "# Budget\n\nintro\n\n| rate | exponent | x |\n|---|---|---|\n| 1e-6 | nu | 1 |\n",
        );
        write(&out.join("force/rate1e-6/figures/fig2_fss.png"), "png");
        let r = SlowEndReport {
            out: &out,
            slow: &slow,
            fast: Path::new("results/rate-law"),
            discard_strain: "2",
        };
        let text = build(&r).unwrap();
        let costs = "| N | rate | runs | CPU-hours | wall-hours x ranks |\n|---|---|---|---|---|\n\
                     | 2048 | 1e-6 | 2 | 1.00 | 2.00 |\n| 2048 | 1e-5 | 1 | 0.12 | 0.25 |\n\n\
                     In all: 1.12 CPU-hours (2.25 wall-hours x ranks).\n";
        assert!(text.contains(costs), "{text}");
        // the line after the title (blank) comes along
        assert!(
            text.contains("## In the mean-force unit\n\n\n### Exponents\n\n| a |\n### kept\n"),
            "{text}"
        );
        assert!(!text.contains("## In the rank unit"), "{text}");
        assert!(
            text.contains("\n| rate | exponent | x |\n|---|---|---|\n| 1e-6 | nu | 1 |\n"),
            "{text}"
        );
        assert!(
            text.contains("- Figs. 1-2 at the slowest rate, 1e-6:"),
            "{text}"
        );
        assert!(
            text.ends_with("\n\n![fig2_fss.png](force/rate1e-6/figures/fig2_fss.png)\n"),
            "{text}"
        );
        // no budget: an error naming the file
        std::fs::remove_file(out.join("systematics/SYSTEMATICS.md")).unwrap();
        let e = build(&r).unwrap_err().to_string();
        assert!(e.contains("SYSTEMATICS.md"), "{e}");
    }
}

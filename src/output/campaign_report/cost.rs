//! What the campaign's LAMMPS runs cost, from their committed logs (log.lammps.gz):
//! per segment LAMMPS prints `Loop time of T on P procs` (wall) and `C% CPU use`, so
//! CPU = T x P x C / 100 ([`crate::read::lammps_log`]). Runs committed before their
//! logs were (earlier sessions) have their atom-steps only, exact from run.json.

use crate::error::{Error, Result};
use crate::number::fmt_scientific;
use crate::read::lammps_log::loop_segments;
use crate::read::run_json::PlannedSteps;
use std::io::Read;
use std::path::{Path, PathBuf};

/// The run directories RESULTS/N*/rate*/r*/ that hold a run.json, in the byte order
/// of their paths.
fn run_dirs(results: &Path) -> Result<Vec<PathBuf>> {
    let mut dirs = crate::read::campaign_tree::run_dirs(results)?;
    dirs.retain(|d| crate::read::run_json::exists(d));
    Ok(dirs)
}

/// The text of a gzipped log (invalid UTF-8 replaced).
pub(super) fn gunzip_text(path: &Path) -> Result<String> {
    let file = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    let mut bytes = Vec::new();
    flate2::read::MultiGzDecoder::new(file)
        .read_to_end(&mut bytes)
        .map_err(|e| Error::io(path, e))?;
    Ok(String::from_utf8_lossy(&bytes).into_owned())
}

/// The cost table of every run, then the measured speed and what the runs without a
/// log would have cost at it.
pub(super) fn cost_section(lines: &mut Vec<String>, results: &Path) -> Result<()> {
    let mut rows = Vec::new();
    let (mut measured_cpu, mut measured_atom_steps, mut unmeasured_atom_steps) = (0.0, 0.0, 0.0);
    for dir in run_dirs(results)? {
        let atom_steps = PlannedSteps::read(&dir)?.atom_steps() as f64;
        let name = dir
            .strip_prefix(results)
            .unwrap_or(&dir)
            .display()
            .to_string();
        let log = dir.join("log.lammps.gz");
        let segments = if log.exists() {
            loop_segments(&gunzip_text(&log)?)
        } else {
            Vec::new()
        };
        if segments.is_empty() {
            unmeasured_atom_steps += atom_steps;
            rows.push(format!(
                "| {name} | {} | not measured (no log committed) | – | – |",
                fmt_scientific(atom_steps, 3)
            ));
            continue;
        }
        let cpu = segments
            .iter()
            .map(|s| s.cpu_seconds())
            .fold(0.0, |a, x| a + x)
            / 3600.0;
        let wall_ranks = segments
            .iter()
            .map(|s| s.wall_rank_seconds())
            .fold(0.0, |a, x| a + x)
            / 3600.0;
        let mut ranks: Vec<u32> = segments.iter().map(|s| s.procs).collect();
        ranks.sort_unstable();
        ranks.dedup();
        let ranks: Vec<String> = ranks.iter().map(u32::to_string).collect();
        measured_cpu += cpu;
        measured_atom_steps += atom_steps;
        rows.push(format!(
            "| {name} | {} | {cpu:.3} | {wall_ranks:.3} | {} |",
            fmt_scientific(atom_steps, 3),
            ranks.join(", ")
        ));
    }
    lines.extend(
        [
            "",
            "## What the campaign cost (LAMMPS, measured from the committed logs)",
            "",
            "CPU-hours = sum over segments of LAMMPS' loop time x ranks x its CPU use; wall x ranks",
            "is larger on a shared machine. Runs committed before their logs were have only their",
            "atom-steps (N x all MD steps, exact from run.json).",
            "",
            "| run | atom-steps | CPU-hours | wall-hours x ranks | ranks |",
            "|---|---|---|---|---|",
        ]
        .map(String::from),
    );
    lines.extend(rows);
    if measured_atom_steps > 0.0 {
        let per = measured_cpu / measured_atom_steps;
        lines.push(String::new());
        lines.push(format!(
            "Measured: {measured_cpu:.2} CPU-hours for {} atom-steps ({} atom-steps per \
             CPU-second). The runs without a log hold {} atom-steps: about {:.1} CPU-hours \
             at that speed (an estimate, not a measurement).",
            fmt_scientific(measured_atom_steps, 3),
            fmt_scientific(1.0 / (per * 3600.0), 3),
            fmt_scientific(unmeasured_atom_steps, 3),
            unmeasured_atom_steps * per
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Write;

    fn run(root: &Path, name: &str, n: u64, steps: u64, log: Option<&str>) {
        let dir = root.join(name);
        std::fs::create_dir_all(&dir).unwrap();
        let json = format!(
            r#"{{"n_particles": {n}, "plan": {{"last_frame_step": {steps}, "relax_limited_steps": 0}}}}"#
        );
        std::fs::write(dir.join("run.json"), json).unwrap();
        if let Some(log) = log {
            let file = std::fs::File::create(dir.join("log.lammps.gz")).unwrap();
            let mut gz = flate2::write::GzEncoder::new(file, flate2::Compression::fast());
            gz.write_all(log.as_bytes()).unwrap();
            gz.finish().unwrap();
        }
    }

    /// 36 s on 2 ranks at 50% CPU is 0.010 CPU-hours (0.020 wall-hours x ranks) for
    /// 10 x 100 atom-steps; the run without a log holds 10 x 300 and costs 3x that.
    #[test]
    fn cost_from_loop_times_and_cpu_use() {
        let tmp = tempfile::tempdir().unwrap();
        let log = "Loop time of 36 on 2 procs for 100 steps with 10 atoms\n\n50.0% CPU use with 2 MPI tasks\n";
        run(tmp.path(), "N10/rate1e-3/r00", 10, 100, Some(log));
        run(tmp.path(), "N10/rate1e-3/r01", 10, 300, None);
        std::fs::create_dir_all(tmp.path().join("N10/rate1e-3/r02")).unwrap(); // no run.json
        let mut lines = Vec::new();
        cost_section(&mut lines, tmp.path()).unwrap();
        let text = lines.join("\n");
        assert!(
            text.contains("| N10/rate1e-3/r00 | 1.000e+03 | 0.010 | 0.020 | 2 |"),
            "{text}"
        );
        assert!(
            text.contains("| N10/rate1e-3/r01 | 3.000e+03 | not measured"),
            "{text}"
        );
        assert!(!text.contains("r02"), "{text}");
        assert!(
            text.contains("Measured: 0.01 CPU-hours for 1.000e+03 atom-steps (2.778e+01 atom-steps per CPU-second). The runs without a log hold 3.000e+03 atom-steps: about 0.0 CPU-hours"),
            "{text}"
        );
    }
}

//! `summary.json`: what an analysis did (provenance, grid, groups, runs, warnings,
//! the critical pass, fit notes, exponents, the rate law, timing, figures). Written
//! last: its presence with `"complete": true` marks a finished analysis. The one
//! writer ([`Summary`]) and the one reader ([`SummaryFile`], for REPORT.md).

use crate::error::{Error, Result};
use crate::frame::Truncation;
use crate::output::write_atomic;
use crate::reduce::critical::GroupCritical;
use crate::reduce::curves::GroupCurves;
use crate::reduce::runs::RunResult;
use crate::reduce::scaling::exponents::ExponentsRow;
use crate::reduce::scaling::power_law::RateLaw;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// The schema of `summary.json`, in key order.
#[derive(Serialize)]
pub struct Summary<'a> {
    /// True when the analysis finished and every run it used is complete (no run in
    /// `incomplete_runs`); the file is written only when the analysis finished.
    pub complete: bool,
    /// Whether `--allow-incomplete` let incomplete runs into the analysis.
    pub allow_incomplete: bool,
    /// The runs that are not complete, with their frame counts and why.
    pub incomplete_runs: &'a [IncompleteRun],
    /// Every output file this summary vouches for (paths relative to its
    /// directory), with its size and hash; written with them as one set.
    pub files: &'a [OutputFile],

    /// Version of the crate that wrote it.
    pub shearperc_version: &'a str,
    /// The command line.
    pub command: &'a str,
    /// `given` or `auto` (from pilot frames).
    pub threshold_source: &'a str,
    /// `force` (absolute f_t, Kn d0) or `mean-force` (f_t / each frame's mean force).
    pub threshold_unit: crate::frame::thresholds::ThresholdUnit,
    /// The threshold grid.
    pub thresholds: &'a [f64],
    /// One entry per group of runs.
    pub groups: Vec<GroupSummary>,
    /// One entry per run.
    pub runs: Vec<RunSummary>,
    /// Warnings (truncated frames, ...).
    pub warnings: &'a [String],
    /// The second pass at f_c, per group.
    pub critical: &'a [GroupCritical],
    /// Why something was not fitted.
    pub fit_notes: &'a [String],
    /// The exponents.csv rows.
    pub exponents: Vec<&'a ExponentsRow>,
    /// The rate law, when fitted.
    pub rate_law: Option<&'a RateLaw>,
    /// Per rate group with >= 3 sizes, nu from the transition widths in both units.
    pub width_scaling: Vec<crate::reduce::scaling::width::WidthScaling>,
    /// Per pair of consecutive sizes of each rate group, nu without a collapse (the
    /// quotient method at the crossings of P_s, R_x, R_y, R_both; the spread of f*).
    pub quotient: Vec<crate::reduce::scaling::quotient::PairNu>,
    /// The same pairs' gamma/nu (chi peaks, chi at the P_s crossing) and beta/nu (P_inf
    /// at the P_s crossing), without a collapse.
    pub quotient_amplitudes: Vec<crate::reduce::scaling::quotient::PairAmplitude>,
    /// Wall-clock seconds of the analysis before the figures.
    pub seconds: f64,
    /// One line per figure drawn or skipped.
    pub figures: Vec<String>,
    /// Frames analyzed, over all runs.
    pub frames: usize,
    /// Contacts (bonds with force > 0) over all frames.
    pub contacts: u64,
}

/// A run that is not complete: fewer frames than run.json plans, no DONE marker
/// where run.json names one, or frames cut short.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct IncompleteRun {
    /// Run directory.
    pub run: String,
    /// Frames analyzed.
    pub frames: usize,
    /// Frames run.json plans (`configs`), if it says.
    pub planned_frames: Option<u64>,
    /// Whether the DONE marker exists (None: run.json names none, or a partial
    /// result that did not record it).
    pub done: Option<bool>,
    /// Frames cut short at the end of a dump and dropped.
    pub truncated_frames: usize,
    /// Why the run is incomplete, one line each.
    pub reasons: Vec<String>,
}

/// An output file that summary.json vouches for.
#[derive(Clone, Debug, PartialEq, Serialize, serde::Deserialize)]
pub struct OutputFile {
    /// Path relative to the output directory.
    pub path: String,
    /// Size, bytes.
    pub bytes: u64,
    /// FNV-1a 64 of the whole file, hex.
    pub fnv1a: String,
}

/// One group of runs (same N, rate, phi, Kn).
#[derive(Serialize)]
pub struct GroupSummary {
    /// Particles.
    pub n_particles: usize,
    /// Shear rate, if known.
    pub rate: Option<f64>,
    /// Packing fraction, if known.
    pub phi: Option<f64>,
    /// Normal stiffness, if known.
    pub kn: Option<f64>,
    /// Runs in the group.
    pub runs: usize,
    /// Frames in the group.
    pub frames: u64,
    /// Resampling units of the bootstrap (whole runs with >= 10 runs, else their
    /// blocks pooled; SPEC §4).
    pub resampling_units: usize,
    /// Whether the group's first frames look like the rest (None: runs too short).
    pub start_up: Option<crate::reduce::steady_state::StartUpCheck>,
    /// The spread of the frames' first spanning forces, both units (None: too few).
    pub transition_width: Option<crate::reduce::scaling::width::TransitionWidth>,
    /// The frames' connected and rigid first spanning forces, the mean degree at each,
    /// and the spanning force cluster's rigid part (None: no frame spans).
    pub transitions: Option<crate::reduce::transitions::Transitions>,
}

impl GroupSummary {
    /// The summary of one group's curves.
    pub fn of(g: &GroupCurves) -> GroupSummary {
        GroupSummary {
            n_particles: g.key.n_particles,
            rate: g.key.rate,
            phi: g.key.phi,
            kn: g.key.kn,
            runs: g.runs.len(),
            frames: g.frames(),
            resampling_units: g.resampling_units().len(),
            start_up: None,
            transition_width: None,
            transitions: None,
        }
    }
}

/// A frame-count summary of one run.
#[derive(Clone, Debug, Serialize)]
pub struct RunSummary {
    /// Run directory.
    pub run: String,
    /// Particles.
    pub n_particles: usize,
    /// Shear rate, if known.
    pub rate: Option<f64>,
    /// Frames analyzed.
    pub frames: usize,
    /// Leading frames dropped as the start-up transient (`--discard-strain`).
    pub discarded_frames: usize,
    /// Trailing frames dropped as sheared beyond `--max-strain`.
    pub late_frames_dropped: usize,
    /// Frames run.json plans (`configs`), if it says.
    pub planned_frames: Option<u64>,
    /// Whether the DONE marker exists (None: run.json names none, or a partial
    /// result that did not record it).
    pub done: Option<bool>,
    /// First and last timestep.
    pub timesteps: Option<(i64, i64)>,
    /// Mean number of bonds per frame.
    pub mean_bonds: f64,
    /// Mean bond force over frames.
    pub mean_force: f64,
    /// Integrated autocorrelation time of the per-frame first spanning force, in
    /// frames (1/2 for independent frames).
    pub tau_int: f64,
    /// Frames per block used for the errors.
    pub block_frames: usize,
    /// Dropped truncated frames.
    pub truncations: Vec<Truncation>,
}

impl RunSummary {
    /// The summary of one run's result, resampled in blocks of `block_frames`.
    pub fn of(r: &RunResult, block_frames: usize) -> RunSummary {
        let n = r.frames.len();
        RunSummary {
            run: r.run.dir.display().to_string(),
            n_particles: r.key.n_particles,
            rate: r.key.rate,
            frames: n,
            discarded_frames: r.discarded_frames,
            late_frames_dropped: r.late_frames_dropped,
            planned_frames: r.run.config.as_ref().and_then(|c| c.configs),
            done: r.run.done,
            timesteps: r
                .timesteps
                .first()
                .zip(r.timesteps.last())
                .map(|(a, b)| (*a, *b)),
            mean_bonds: r.bonds.iter().map(|&b| b as f64).sum::<f64>() / n.max(1) as f64,
            mean_force: r.mean_force.iter().sum::<f64>() / n.max(1) as f64,
            tau_int: crate::reduce::scaling::autocorrelation::integrated_autocorrelation_time(
                &r.first_spanning_series(),
            ),
            block_frames,
            truncations: r.truncations.clone(),
        }
    }
}

/// Write `summary` to `path` atomically (pretty JSON).
pub fn write(path: &Path, summary: &Summary) -> Result<PathBuf> {
    let json = serde_json::to_string_pretty(summary)
        .map_err(|e| Error::Invalid(format!("summary.json: {e}")))?;
    write_atomic(path, json.as_bytes())
}

/// A `summary.json` read back, with the keys REPORT.md uses. Values are kept as
/// JSON so that a report prints them as the file spells them.
pub struct SummaryFile(serde_json::Value);

impl SummaryFile {
    /// Read `path`.
    pub fn read(path: &Path) -> Result<SummaryFile> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        serde_json::from_str(&text)
            .map(SummaryFile)
            .map_err(|e| Error::input(path, format!("not JSON: {e}")))
    }

    /// Frames analyzed, as written.
    pub fn frames(&self) -> &serde_json::Value {
        &self.0["frames"]
    }

    /// Contacts over all frames, as written.
    pub fn contacts(&self) -> &serde_json::Value {
        &self.0["contacts"]
    }

    /// Wall-clock seconds (NaN when absent).
    pub fn seconds(&self) -> f64 {
        self.0["seconds"].as_f64().unwrap_or(f64::NAN)
    }

    /// The threshold unit of the analysis (force when absent: older summaries).
    pub fn threshold_unit(&self) -> crate::frame::thresholds::ThresholdUnit {
        self.0["threshold_unit"]
            .as_str()
            .and_then(|s| s.parse().ok())
            .unwrap_or_default()
    }

    /// The command line ("" when absent).
    pub fn command(&self) -> &str {
        self.0["command"].as_str().unwrap_or("")
    }

    /// The groups' entries (keys of [`GroupSummary`]).
    pub fn groups(&self) -> impl Iterator<Item = &serde_json::Value> {
        self.0["groups"].as_array().into_iter().flatten()
    }

    /// The runs' entries (keys of [`RunSummary`]).
    pub fn runs(&self) -> impl Iterator<Item = &serde_json::Value> {
        self.0["runs"].as_array().into_iter().flatten()
    }

    /// The transition-width laws of the rate groups (keys of
    /// [`crate::reduce::scaling::width::WidthScaling`]; none in older summaries).
    pub fn width_scaling(&self) -> impl Iterator<Item = &serde_json::Value> {
        self.0["width_scaling"].as_array().into_iter().flatten()
    }

    /// The size pairs' nu without a collapse (keys of
    /// [`crate::reduce::scaling::quotient::PairNu`]; none in older summaries).
    pub fn quotient(&self) -> impl Iterator<Item = &serde_json::Value> {
        self.0["quotient"].as_array().into_iter().flatten()
    }

    /// The pair-by-pair amplitude exponents (`quotient_amplitudes`,
    /// [`crate::reduce::scaling::quotient::PairAmplitude`]; none in older summaries).
    pub fn quotient_amplitudes(&self) -> impl Iterator<Item = &serde_json::Value> {
        self.0["quotient_amplitudes"]
            .as_array()
            .into_iter()
            .flatten()
    }

    /// Fit notes.
    pub fn fit_notes(&self) -> Vec<&str> {
        self.strings("fit_notes")
    }

    /// One line per figure.
    pub fn figures(&self) -> Vec<&str> {
        self.strings("figures")
    }

    /// Warnings.
    pub fn warnings(&self) -> Vec<&str> {
        self.strings("warnings")
    }

    fn strings(&self, key: &str) -> Vec<&str> {
        self.0[key]
            .as_array()
            .into_iter()
            .flatten()
            .map(|v| v.as_str().unwrap_or(""))
            .collect()
    }
}

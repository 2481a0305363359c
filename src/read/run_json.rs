//! `run.json`: what a run directory says about its run (SPEC §7). This module owns the
//! file: its name, its text, and the keys the analysis reads ([`RunConfig`], SPEC §7's
//! contract: the parameters, the pairs dump's column map, the DONE marker's name).
//!
//! One file, one schema in two nested views. Runs made by other tools carry a
//! run.json written by hand, with only the keys of the contract, so every key of
//! [`RunConfig`] is optional. The deck generator writes the producer's whole record,
//! `simulation::deck::RunDescription`, whose top-level keys are these same keys
//! (n_particles, phi, rate, seed, kn, gamma_n, dt, configs, columns, files) plus the
//! plan, the box and the LAMMPS version; it reads that record back with [`parse_as`].
//! A test in `simulation/deck.rs` reads every deck's run.json through [`RunConfig`] and
//! checks that it agrees with the record.

use crate::error::{Error, Result};
use crate::read::dump::PairColumns;
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The file's name in a run directory.
pub const FILE_NAME: &str = "run.json";

/// `dir`'s run.json.
pub fn path(dir: &Path) -> PathBuf {
    dir.join(FILE_NAME)
}

/// Does `dir` hold a run.json (a run, planned or made)?
pub fn exists(dir: &Path) -> bool {
    path(dir).is_file()
}

/// The text of `dir`'s run.json; `None` when there is none.
pub fn read_text(dir: &Path) -> std::io::Result<Option<String>> {
    match std::fs::read_to_string(path(dir)) {
        Ok(text) => Ok(Some(text)),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
        Err(e) => Err(e),
    }
}

/// The text parsed as `T` (every reader of run.json goes through here).
pub fn parse_as<T: DeserializeOwned>(text: &str) -> serde_json::Result<T> {
    serde_json::from_str(text)
}

/// The parameters of a run as the deck generator writes them to `run.json`
/// (other keys are kept in `extra`).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct RunConfig {
    /// Number of particles.
    pub n_particles: Option<usize>,
    /// Packing fraction.
    pub phi: Option<f64>,
    /// Shear rate in 1/tau0.
    pub rate: Option<f64>,
    /// Random seed of the packing.
    pub seed: Option<u64>,
    /// Normal stiffness.
    pub kn: Option<f64>,
    /// Normal damping.
    pub gamma_n: Option<f64>,
    /// Time step in tau0.
    pub dt: Option<f64>,
    /// Configurations (frames) the deck plans.
    #[serde(default)]
    pub configs: Option<u64>,
    /// Column maps of the dumps.
    #[serde(default)]
    pub columns: Option<ColumnMaps>,
    /// File names of the run (the deck generator's `files`).
    #[serde(default)]
    pub files: Option<RunFiles>,
}

/// `files` of run.json: the names the deck gives the run's files.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct RunFiles {
    /// The marker `shearperc run` writes once both dumps hold every planned frame.
    #[serde(default)]
    pub done: Option<String>,
}

/// A run.json number: its key, value, the test it must pass, and what is expected.
type RangeCheck = (&'static str, Option<f64>, fn(f64) -> bool, &'static str);

impl RunConfig {
    /// `dir`'s run.json, parsed and checked ([`RunConfig::parse`]); `None` when there is
    /// none.
    pub fn read(dir: &Path) -> Result<Option<RunConfig>> {
        Ok(RunConfig::read_with_text(dir)?.map(|(config, _)| config))
    }

    /// [`RunConfig::read`], with the text it was parsed from: what a partial records
    /// and the cache key hashes, so that a run.json edited after a sweep is seen as a
    /// different run (read once, when the run is opened).
    pub fn read_with_text(dir: &Path) -> Result<Option<(RunConfig, String)>> {
        let json = path(dir);
        match read_text(dir).map_err(|e| Error::io(&json, e))? {
            Some(text) => Ok(Some((RunConfig::parse(&json, &text)?, text))),
            None => Ok(None),
        }
    }

    /// Parse the text of `path` (a run.json), refusing numbers no run can have
    /// (a negative or non-finite rate, a packing fraction outside (0, 1), a
    /// stiffness, damping or time step that is not positive).
    pub fn parse(path: &Path, text: &str) -> Result<RunConfig> {
        let config: RunConfig = parse_as(text)
            .map_err(|e| Error::parse(path, e.line() as u64, format!("invalid run.json: {e}")))?;
        let checks: [RangeCheck; 5] = [
            (
                "rate",
                config.rate,
                |v| v >= 0.0,
                "a shear rate >= 0 (1/tau0)",
            ),
            (
                "phi",
                config.phi,
                |v| v > 0.0 && v < 1.0,
                "a packing fraction between 0 and 1",
            ),
            ("kn", config.kn, |v| v > 0.0, "a normal stiffness > 0"),
            (
                "gamma_n",
                config.gamma_n,
                |v| v >= 0.0,
                "a normal damping >= 0",
            ),
            ("dt", config.dt, |v| v > 0.0, "a time step > 0 (tau0)"),
        ];
        for (key, value, ok, expected) in checks {
            if let Some(v) = value.filter(|&v| !(v.is_finite() && ok(v))) {
                return Err(Error::parse(
                    path,
                    key_line(text, key),
                    format!("\"{key}\": {v}: expected {expected}"),
                ));
            }
        }
        Ok(config)
    }
}

/// What a run's plan simulates, from its run.json: N and the plan's steps (the deck
/// generator's `plan`; a run.json written by hand has none, and plans 0 steps).
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
pub struct PlannedSteps {
    /// Number of particles.
    pub n_particles: u64,
    /// The steps of the plan.
    #[serde(default)]
    pub plan: PlanSteps,
}

/// The step counts of run.json's `plan`.
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(default)]
pub struct PlanSteps {
    /// Timestep of the last frame (shear runs from step 0 to it).
    pub last_frame_step: u64,
    /// Steps of the first relaxation stage before shear (displacements limited).
    pub relax_limited_steps: u64,
    /// Steps of the second, damped relaxation stage.
    pub relax_damped_steps: u64,
}

impl PlannedSteps {
    /// `dir`'s run.json read for its plan.
    pub fn read(dir: &Path) -> Result<PlannedSteps> {
        let json = path(dir);
        let text = std::fs::read_to_string(&json).map_err(|e| Error::io(&json, e))?;
        parse_as(&text)
            .map_err(|e| Error::parse(&json, e.line() as u64, format!("invalid run.json: {e}")))
    }

    /// Atom-steps of the whole run: N x (relaxation + shear steps).
    pub fn atom_steps(&self) -> u64 {
        let p = &self.plan;
        self.n_particles * (p.last_frame_step + p.relax_limited_steps + p.relax_damped_steps)
    }
}

/// 1-based line of the first `"key":` in a JSON text (1 when absent).
fn key_line(text: &str, key: &str) -> u64 {
    let quoted = format!("\"{key}\"");
    text.lines()
        .position(|l| l.contains(&quoted))
        .map_or(1, |k| k as u64 + 1)
}

/// `columns` of run.json.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ColumnMaps {
    /// Roles of the pairs dump's columns.
    pub pairs: Option<PairColumns>,
}

#[cfg(test)]
mod tests {
    use super::*;

    /// run.json numbers no run can have are refused naming the key and its line
    /// (issue 13: `rate < 0` was accepted).
    #[test]
    fn impossible_run_json_numbers_are_refused() {
        let path = Path::new("r/run.json");
        let ok = RunConfig::parse(path, "{\n  \"rate\": 0.001,\n  \"phi\": 0.86\n}").unwrap();
        assert_eq!(ok.rate, Some(0.001));
        for (text, fragment) in [
            (
                "{\n  \"phi\": 0.86,\n  \"rate\": -1e-3\n}",
                "r/run.json:3: \"rate\": -0.001",
            ),
            ("{\"phi\": 1.5}", "packing fraction"),
            ("{\"dt\": 0}", "time step > 0"),
            ("{\"kn\": -1}", "stiffness"),
        ] {
            let e = RunConfig::parse(path, text).unwrap_err().to_string();
            assert!(e.contains(fragment), "{text}: {e}");
        }
    }
}

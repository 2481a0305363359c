//! The LAMMPS deck of one run (`in.lmp`) and its description (`run.json`).
//!
//! The deck is `lammps_inputs/in.shear` (the one source of the LAMMPS input, runnable by
//! hand with `-var` parameters); a run's `in.lmp` is that text preceded by the run's
//! values ([`render_deck`]). One deck does the whole run and resumes itself: started
//! again in a directory holding `restart.lmp` it reads it and continues; holding
//! `ASSEMBLED` it quits. Frames are written one file per frame into `frames/` (so a kill
//! can only spoil a frame the resumed run rewrites), and concatenated in timestep order
//! into `atoms.dump[.gz]` and `pairs.dump[.gz]` when the last frame is written;
//! `ASSEMBLED` is written after that. `DONE` is written by `shearperc run`
//! ([`super::runner`]) once both dumps hold exactly the planned frames.

use super::params::{
    plan, Compression, ParamError, RunParams, RunPlan, RADIUS_LARGE, RADIUS_SMALL,
};
use crate::read::run_json;
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::fs;
use std::io;
use std::path::{Path, PathBuf};
use std::process::Command;
use thiserror::Error;

/// Pairs-dump columns in the order the deck writes them, with the role of each
/// (this LAMMPS has no `dump_modify colname`, so the header shows the compute names).
pub const PAIR_COLUMNS: &[(&str, &str)] = &[
    ("id1", "c_prl[1]"),
    ("id2", "c_prl[2]"),
    ("dist", "c_pl[1]"),
    ("force", "c_pl[2]"),
    ("fx", "c_pl[3]"),
    ("fy", "c_pl[4]"),
];

/// Name of the marker written by `shearperc run` after it checked a finished run's frames
/// against run.json (JSON: frames, timesteps, the dumps' sizes).
pub const DONE_FILE: &str = "DONE";
/// Name of the marker the deck writes after concatenating the frames (not yet checked).
pub const ASSEMBLED_FILE: &str = "ASSEMBLED";
/// Name of the lock file a running `shearperc run` holds (flock) for its whole life.
pub const LOCK_FILE: &str = "lock";
/// Name of the restart file (replaced atomically: written as `restart.tmp`, then renamed).
pub const RESTART_FILE: &str = "restart.lmp";
/// Printf format of floats in the dumps: 9 significant digits resolve overlaps of 1e-6 d0
/// in a box of side 300 d0 (LAMMPS' default `%g` keeps only 6).
pub const DUMP_FLOAT_FORMAT: &str = "%.9g";

/// Failure to write a run directory.
#[derive(Debug, Error)]
pub enum DeckError {
    #[error(transparent)]
    Param(#[from] ParamError),
    #[error("cannot write run directory {path}: {source}")]
    NotWritable { path: PathBuf, source: io::Error },
    #[error("{path} is not a directory")]
    NotADirectory { path: PathBuf },
    #[error("{path} already holds a run ({found}); choose another --out or pass --force to overwrite its deck")]
    RunExists { path: PathBuf, found: String },
    #[error("writing {path}: {source}")]
    Io { path: PathBuf, source: io::Error },
}

/// File names a run leaves behind.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunFileNames {
    pub atoms: String,
    pub pairs: String,
    pub log: String,
    pub restart: String,
    pub done: String,
    /// Written by the deck after the dumps are assembled (absent in run.json files
    /// written before it existed).
    #[serde(default = "assembled_name")]
    pub assembled: String,
}

fn assembled_name() -> String {
    ASSEMBLED_FILE.into()
}

impl RunFileNames {
    pub fn new(compression: Compression) -> RunFileNames {
        let ext = compression.dump_ext();
        RunFileNames {
            atoms: format!("atoms{ext}"),
            pairs: format!("pairs{ext}"),
            log: "log.lammps".into(),
            restart: RESTART_FILE.into(),
            done: DONE_FILE.into(),
            assembled: ASSEMBLED_FILE.into(),
        }
    }
}

/// Column names of both dumps (SPEC §7 `columns`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Columns {
    /// Atoms-dump columns in file order.
    pub atoms: Vec<String>,
    /// Role -> column name of the pairs dump (id1, id2, dist, force, fx, fy).
    pub pairs: serde_json::Map<String, serde_json::Value>,
    /// Pairs-dump column names in file order.
    pub pairs_order: Vec<String>,
}

/// Contents of `run.json`: the parameters (top-level keys as SPEC §7), the derived plan,
/// the files and columns, and the LAMMPS that will run the deck.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunDescription {
    #[serde(flatten)]
    pub params: RunParams,
    pub radii: [f64; 2],
    pub box_lx: f64,
    pub box_ly: f64,
    pub plan: RunPlan,
    pub files: RunFileNames,
    pub columns: Columns,
    /// Banner of the `lmp` found when the deck was written, `None` if none was found.
    pub lammps_version: Option<String>,
    pub generator: String,
    /// How to read timesteps: counted from the start of shear, strain = rate * dt * step.
    pub timestep_origin: String,
}

impl RunDescription {
    pub fn new(
        params: &RunParams,
        plan: &RunPlan,
        lammps_version: Option<String>,
    ) -> RunDescription {
        let pairs = PAIR_COLUMNS
            .iter()
            .map(|(role, name)| (role.to_string(), serde_json::Value::from(*name)))
            .collect();
        RunDescription {
            params: params.clone(),
            radii: [RADIUS_SMALL, RADIUS_LARGE],
            box_lx: plan.box_side,
            box_ly: plan.box_side,
            plan: plan.clone(),
            files: RunFileNames::new(params.compression),
            columns: Columns {
                atoms: params.atom_columns.clone(),
                pairs,
                pairs_order: PAIR_COLUMNS.iter().map(|(_, n)| n.to_string()).collect(),
            },
            lammps_version,
            generator: format!("shearperc {}", env!("CARGO_PKG_VERSION")),
            timestep_origin:
                "timestep 0 = start of shear; strain of a frame = rate * dt * timestep".into(),
        }
    }
}

/// The LAMMPS banner version of `lmp` (e.g. "29 Sep 2021 - Update 2"), if it runs.
pub fn lammps_version(lmp: &str) -> Option<String> {
    let out = Command::new(lmp).arg("-h").output().ok()?;
    let text = String::from_utf8_lossy(&out.stdout);
    text.lines().find_map(|l| {
        l.split_once("Massively Parallel Simulator - ")
            .map(|(_, v)| v.trim().to_string())
    })
}

/// Writes `in.lmp` and `run.json` into `dir` after validating everything; on any error
/// nothing has been written. An existing run (deck, restart, frames or DONE) in `dir` is
/// refused unless `force`.
pub fn write_run_dir(
    dir: &Path,
    params: &RunParams,
    lmp: &str,
    force: bool,
) -> Result<RunDescription, DeckError> {
    let plan = plan(params)?;
    check_directory(dir, force)?;
    let description = RunDescription::new(params, &plan, lammps_version(lmp));
    fs::create_dir_all(dir).map_err(|source| DeckError::NotWritable {
        path: dir.to_path_buf(),
        source,
    })?;
    write_file(&dir.join("in.lmp"), &render_deck(params, &plan))?;
    let json = serde_json::to_string_pretty(&description).expect("run description serializes");
    write_file(&run_json::path(dir), &(json + "\n"))?;
    Ok(description)
}

fn write_file(path: &Path, text: &str) -> Result<(), DeckError> {
    fs::write(path, text).map_err(|source| DeckError::Io {
        path: path.to_path_buf(),
        source,
    })
}

/// Refuses a directory that cannot be written or that already holds a run.
fn check_directory(dir: &Path, force: bool) -> Result<(), DeckError> {
    if dir.exists() {
        if !dir.is_dir() {
            return Err(DeckError::NotADirectory {
                path: dir.to_path_buf(),
            });
        }
        if !force {
            let found: Vec<&str> = ["in.lmp", RESTART_FILE, "frames", ASSEMBLED_FILE, DONE_FILE]
                .into_iter()
                .filter(|f| dir.join(f).exists())
                .collect();
            if !found.is_empty() {
                return Err(DeckError::RunExists {
                    path: dir.to_path_buf(),
                    found: found.join(", "),
                });
            }
        }
        probe_writable(dir)
    } else {
        // The nearest existing ancestor must be a writable directory.
        let mut ancestor = dir.parent();
        while let Some(a) = ancestor {
            if a.as_os_str().is_empty() {
                return probe_writable(Path::new("."));
            }
            if a.exists() {
                if !a.is_dir() {
                    return Err(DeckError::NotADirectory {
                        path: a.to_path_buf(),
                    });
                }
                return probe_writable(a);
            }
            ancestor = a.parent();
        }
        Ok(())
    }
}

/// Checks write permission by creating and removing a probe file.
fn probe_writable(dir: &Path) -> Result<(), DeckError> {
    let probe = dir.join(format!(".shearperc-write-probe-{}", std::process::id()));
    fs::write(&probe, b"").map_err(|source| DeckError::NotWritable {
        path: dir.to_path_buf(),
        source,
    })?;
    let _ = fs::remove_file(&probe);
    Ok(())
}

/// The deck template, `lammps_inputs/in.shear`: the one source of the LAMMPS input. A
/// run's `in.lmp` is this text verbatim, preceded by the run's parameters.
pub const DECK_TEMPLATE: &str = include_str!("../../lammps_inputs/in.shear");

/// The `-var` parameters of [`DECK_TEMPLATE`] for one run, in the template's order, as
/// (name, value, comment). `lmp -var NAME VALUE ... -in lammps_inputs/in.shear` with
/// these runs the same deck as the run's `in.lmp`.
pub fn deck_variables(p: &RunParams, plan: &RunPlan) -> Vec<DeckVariable> {
    let mut variables = system_variables(p, plan);
    variables.extend(schedule_variables(p, plan));
    variables.extend(dump_variables(p));
    variables.extend(relaxation_variables(plan));
    variables
}

/// One `-var` parameter of the deck: (name, value, comment).
pub type DeckVariable = (&'static str, String, String);

/// The packing (N, phi, seed), the shear rate, the contact law (Kn, gamma_n) and the
/// time step.
fn system_variables(p: &RunParams, plan: &RunPlan) -> Vec<DeckVariable> {
    vec![
        ("n", p.n_particles.to_string(), "number of disks N".into()),
        (
            "phi",
            p.phi.to_string(),
            format!("packing fraction (box side {} d0)", plan.box_side),
        ),
        ("rate", p.rate.to_string(), "shear rate [1/tau0]".into()),
        (
            "seed",
            p.seed.to_string(),
            "random placement (type 2 uses seed+1)".into(),
        ),
        (
            "kn",
            p.kn.to_string(),
            "normal stiffness Kn [force/d0]".into(),
        ),
        (
            "gamma_n",
            p.gamma_n.to_string(),
            "normal damping gamma_n [1/tau0]".into(),
        ),
        (
            "dt",
            p.dt.to_string(),
            format!("timestep [tau0]; stability limit {:.4}", plan.dt_limit),
        ),
    ]
}

/// When frames and restart files are written: the strain sheared before the first
/// frame and between frames, the number of frames, the frames between restart files.
fn schedule_variables(p: &RunParams, plan: &RunPlan) -> Vec<DeckVariable> {
    let restart_frames = plan.restart_every_steps / plan.steps_between;
    vec![
        (
            "strain_discard",
            p.strain_discard.to_string(),
            "strain sheared before the first frame".into(),
        ),
        (
            "strain_between",
            p.strain_between.map_or("0".to_string(), |s| s.to_string()),
            format!(
                "strain between frames ({}: {} steps, strain {})",
                if p.strain_between.is_none() {
                    "0 = 1/Ly"
                } else {
                    "as asked"
                },
                plan.steps_between,
                plan.strain_between
            ),
        ),
        (
            "configs",
            p.configs.to_string(),
            format!(
                "frames, steps {}..{}",
                plan.first_frame_step, plan.last_frame_step
            ),
        ),
        (
            "restart_every",
            restart_frames.to_string(),
            format!(
                "frames between restart files ({} steps)",
                plan.restart_every_steps
            ),
        ),
    ]
}

/// What the dumps hold and how: gzipped or not, and the atoms dump's columns.
fn dump_variables(p: &RunParams) -> Vec<DeckVariable> {
    vec![
        (
            "gzip",
            u8::from(p.compression == Compression::Gzip).to_string(),
            "1: gzipped dumps".into(),
        ),
        (
            "atom_columns",
            format!("\"{}\"", p.atom_columns.join(" ")),
            "atoms-dump columns".into(),
        ),
    ]
}

/// The steps of the two relaxations before shearing: capped-displacement overlap
/// removal, then damped relaxation.
fn relaxation_variables(plan: &RunPlan) -> Vec<DeckVariable> {
    vec![
        (
            "relax_limited_steps",
            plan.relax_limited_steps.to_string(),
            "capped-displacement overlap removal".into(),
        ),
        (
            "relax_damped_steps",
            plan.relax_damped_steps.to_string(),
            "damped relaxation".into(),
        ),
    ]
}

/// The lines of [`DECK_TEMPLATE`] a zstd run writes otherwise: its dumps through
/// LAMMPS' `custom/zstd` and `local/zstd` (zstd level 3, in the time step loop) into
/// `frames/*.dump.zst`, which the template's finish concatenates like any other
/// extension. The template itself stays as it is, so that the decks of plain and
/// gzip runs are byte for byte those written before zstd was offered.
pub const ZSTD_EDITS: &[(&str, &str)] = &[
    (
        "variable        dump_ext string .dump\n",
        "variable        dump_ext string .dump.zst\n",
    ),
    (
        "dump            atoms all custom ${steps_between} frames/atoms.*.dump ${atom_columns}\n",
        "dump            atoms all custom/zstd ${steps_between} frames/atoms.*.dump.zst ${atom_columns}\n",
    ),
    (
        "dump            pairs all local ${steps_between} frames/pairs.*.dump c_prl",
        "dump            pairs all local/zstd ${steps_between} frames/pairs.*.dump.zst c_prl",
    ),
];

/// The template text of a run: [`DECK_TEMPLATE`] verbatim, or with [`ZSTD_EDITS`]
/// for zstd (each edited text occurs exactly once in the template: a unit test).
pub fn deck_template(compression: Compression) -> String {
    let mut t = DECK_TEMPLATE.to_string();
    if compression == Compression::Zstd {
        for (from, to) in ZSTD_EDITS {
            t = t.replacen(from, to, 1);
        }
    }
    t
}

/// The deck text: a header naming the run, the run's values of the template's
/// variables (`index` variables: the first definition wins over the template's
/// defaults), then [`DECK_TEMPLATE`] verbatim (for zstd, with [`ZSTD_EDITS`]).
pub fn render_deck(p: &RunParams, plan: &RunPlan) -> String {
    let mut d = String::new();
    let w = &mut d;
    let _ = writeln!(
        w,
        "\
# =============================================================================
# One run of lammps_inputs/in.shear, written by shearperc {version}; run.json holds
# every parameter, the step plan and the dump column map.
#
# Run:     lmp -log none -in in.lmp        (or mpirun -np K lmp -log none -in in.lmp)
#          `shearperc run .` does the same under a lock, then checks the frames
#          against run.json and writes DONE.
# The same run by hand from the template:
#          lmp -log none {vars} -in lammps_inputs/in.shear
# =============================================================================",
        version = env!("CARGO_PKG_VERSION"),
        vars = deck_variables(p, plan)
            .iter()
            .map(|(name, value, _)| format!("-var {name} {}", value.replace('"', "'")))
            .collect::<Vec<_>>()
            .join(" "),
    );
    for (name, value, comment) in deck_variables(p, plan) {
        let _ = writeln!(w, "variable        {name} index {value:<24} # {comment}");
    }
    if p.compression == Compression::Zstd {
        let _ = writeln!(
            w,
            "\n# ---- lammps_inputs/in.shear, verbatim but for its dump lines, which write zstd\n\
             # (custom/zstd, local/zstd into frames/*.dump.zst; dump_ext .dump.zst): the template\n\
             # run by hand writes plain or gzip dumps only ---------------------------------------"
        );
    } else {
        let _ = writeln!(
            w,
            "\n# ---- lammps_inputs/in.shear, verbatim ------------------------------------------"
        );
    }
    d.push_str(&deck_template(p.compression));
    d
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params() -> RunParams {
        RunParams {
            configs: 4,
            ..RunParams::paper(128, 1e-3, 5)
        }
    }

    fn entries(dir: &Path) -> usize {
        fs::read_dir(dir).map(|d| d.count()).unwrap_or(0)
    }

    #[test]
    fn bad_parameters_write_nothing() {
        let root = tempfile::tempdir().unwrap();
        let out = root.path().join("run");
        let bad = RunParams {
            phi: 1.2,
            ..params()
        };
        let err = write_run_dir(&out, &bad, "lmp-not-installed", false).unwrap_err();
        assert!(err.to_string().contains("--phi 1.2"), "{err}");
        assert!(!out.exists());
        assert_eq!(entries(root.path()), 0);
    }

    #[test]
    fn a_directory_that_cannot_exist_is_refused_before_writing() {
        let root = tempfile::tempdir().unwrap();
        let file = root.path().join("plain-file");
        fs::write(&file, "x").unwrap();
        let err =
            write_run_dir(&file.join("run"), &params(), "lmp-not-installed", false).unwrap_err();
        assert!(matches!(err, DeckError::NotADirectory { .. }), "{err}");
        assert!(err.to_string().contains("plain-file"), "{err}");
        // /proc refuses new files even to root
        let err = write_run_dir(
            Path::new("/proc/shearperc-test-run"),
            &params(),
            "lmp-not-installed",
            false,
        )
        .unwrap_err();
        assert!(
            err.to_string().contains("cannot write run directory /proc"),
            "{err}"
        );
        assert_eq!(entries(root.path()), 1);
    }

    #[test]
    fn an_existing_run_is_not_overwritten_without_force() {
        let root = tempfile::tempdir().unwrap();
        let out = root.path().join("run");
        write_run_dir(&out, &params(), "lmp-not-installed", false).unwrap();
        let err = write_run_dir(&out, &params(), "lmp-not-installed", false).unwrap_err();
        assert!(
            err.to_string().contains("already holds a run (in.lmp)"),
            "{err}"
        );
        assert!(write_run_dir(&out, &params(), "lmp-not-installed", true).is_ok());
    }

    #[test]
    fn every_variable_the_deck_sets_is_a_parameter_of_the_template() {
        let p = params();
        let plan = plan(&p).unwrap();
        for (name, _, _) in deck_variables(&p, &plan) {
            let declared = format!("\nvariable        {name} index ");
            assert!(
                DECK_TEMPLATE.contains(&declared),
                "lammps_inputs/in.shear has no parameter {name}"
            );
        }
        assert!(
            DECK_TEMPLATE.contains(&format!(
                "index {}  ",
                crate::simulation::params::RELAX_LIMITED_STEPS
            )) && DECK_TEMPLATE.contains(&format!(
                "index {}  ",
                crate::simulation::params::RELAX_DAMPED_STEPS
            )),
            "the template's relaxation defaults are the plan's"
        );
    }

    /// run.json is one schema in two views: what the analysis reads of a deck's
    /// run.json (`read::run_json::RunConfig`, SPEC §7) agrees key for key with the
    /// producer's record it was written from, for every compression.
    #[test]
    fn the_analysis_reads_what_the_deck_wrote() {
        use crate::read::run_json::{self, RunConfig};
        let root = tempfile::tempdir().unwrap();
        for compression in [Compression::None, Compression::Gzip, Compression::Zstd] {
            let out = root.path().join(format!("{compression:?}"));
            let p = RunParams {
                compression,
                ..params()
            };
            let written = write_run_dir(&out, &p, "lmp-not-installed", false).unwrap();
            let record: RunDescription =
                run_json::parse_as(&run_json::read_text(&out).unwrap().unwrap()).unwrap();
            assert_eq!(record, written);
            let seen = RunConfig::read(&out).unwrap().unwrap();
            assert_eq!(seen.n_particles, Some(p.n_particles as usize));
            assert_eq!(seen.phi, Some(p.phi));
            assert_eq!(seen.rate, Some(p.rate));
            assert_eq!(seen.seed, Some(p.seed));
            assert_eq!(seen.kn, Some(p.kn));
            assert_eq!(seen.gamma_n, Some(p.gamma_n));
            assert_eq!(seen.dt, Some(p.dt));
            assert_eq!(seen.configs, Some(p.configs));
            assert_eq!(seen.files.unwrap().done, Some(record.files.done.clone()));
            let pairs = seen.columns.unwrap().pairs.unwrap();
            let name = |role: &str| record.columns.pairs[role].as_str().unwrap().to_string();
            assert_eq!(
                (pairs.id1.clone(), pairs.id2.clone(), pairs.force.clone()),
                (name("id1"), name("id2"), name("force"))
            );
        }
    }

    #[test]
    fn run_json_has_the_spec_keys_and_the_deck_its_physics() {
        let root = tempfile::tempdir().unwrap();
        let out = root.path().join("run");
        let mut p = params();
        p.compression = Compression::Gzip;
        write_run_dir(&out, &p, "lmp-not-installed", false).unwrap();
        let json: serde_json::Value =
            serde_json::from_str(&fs::read_to_string(out.join("run.json")).unwrap()).unwrap();
        for key in ["n_particles", "phi", "rate", "seed", "kn", "gamma_n", "dt"] {
            assert!(
                json[key].is_number(),
                "run.json key {key} must be a number: {json}"
            );
        }
        assert_eq!(json["columns"]["pairs"]["id1"], "c_prl[1]");
        assert_eq!(json["columns"]["pairs"]["id2"], "c_prl[2]");
        assert_eq!(json["columns"]["pairs"]["force"], "c_pl[2]");
        assert_eq!(json["files"]["atoms"], "atoms.dump.gz");
        let deck = fs::read_to_string(out.join("in.lmp")).unwrap();
        for line in [
            "set             type * density/disc 1.0",
            "pair_style      gran/hooke ${kn} 0.0 ${gamma_n} 0.0 0.0 0",
            "comm_modify     vel yes",
            "fix             shear all deform 1 xy erate ${rate} remap v flip yes units box",
            "fix             plane all enforce2d",
            "compute         pl all pair/local dist force fx fy cutoff radius",
            "compute         prl all property/local patom1 patom2 cutoff radius",
            "dump            atoms all custom ${steps_between} frames/atoms.*.dump ${atom_columns}",
            "variable        atom_columns index \"id type radius x y\"",
            "variable        gzip index 1 ",
            "variable        n index 128 ",
            "if \"${gzip}\" then \"shell gzip -1 -f frames/*.dump 2>/dev/null || true\"",
            "shell           cat frames/pairs.*${dump_ext} > pairs${dump_ext}",
            "shell           /bin/mv -f restart.tmp restart.lmp",
        ] {
            assert!(deck.contains(line), "deck lacks {line:?}");
        }
    }

    /// zstd is offered through the deck: each edited template text occurs exactly once,
    /// and the deck of a zstd run differs from the plain run's only in those lines and
    /// the header note; plain and gzip decks hold the template verbatim.
    #[test]
    fn zstd_decks_edit_only_the_dump_lines() {
        for (from, to) in ZSTD_EDITS {
            assert_eq!(DECK_TEMPLATE.matches(from).count(), 1, "{from:?}");
            assert!(!DECK_TEMPLATE.contains(to), "{to:?}");
        }
        let p = |compression| RunParams {
            compression,
            ..params()
        };
        let plan = plan(&p(Compression::None)).unwrap();
        let plain = render_deck(&p(Compression::None), &plan);
        let zstd = render_deck(&p(Compression::Zstd), &plan);
        assert!(plain.ends_with(DECK_TEMPLATE));
        assert!(render_deck(&p(Compression::Gzip), &plan).ends_with(DECK_TEMPLATE));
        assert!(zstd.ends_with(&deck_template(Compression::Zstd)));
        let (pl, zl): (Vec<&str>, Vec<&str>) = (plain.lines().collect(), zstd.lines().collect());
        let changed: Vec<&str> = zl.iter().filter(|l| !pl.contains(l)).copied().collect();
        assert_eq!(changed.len(), ZSTD_EDITS.len() + 3, "{changed:#?}");
        for line in ["custom/zstd", "local/zstd", "dump_ext string .dump.zst"] {
            assert!(changed.iter().any(|l| l.contains(line)), "{line}");
        }
        assert_eq!(RunFileNames::new(Compression::Zstd).pairs, "pairs.dump.zst");
    }

    /// run.json files written before `compression` existed (`"gzip": true|false`) read
    /// as gzip|none and give the deck they gave; the new key reads too.
    #[test]
    fn old_gzip_run_json_reads_as_compression() {
        let root = tempfile::tempdir().unwrap();
        for (compression, old_key) in [
            (Compression::Gzip, "\"gzip\": true"),
            (Compression::None, "\"gzip\": false"),
        ] {
            let out = root.path().join(format!("{compression:?}"));
            let p = RunParams {
                compression,
                ..params()
            };
            write_run_dir(&out, &p, "lmp-not-installed", false).unwrap();
            let text = fs::read_to_string(out.join("run.json")).unwrap();
            let new_key = format!(
                "\"compression\": \"{}\"",
                format!("{compression:?}").to_lowercase()
            );
            assert!(text.contains(&new_key), "{text}");
            let old = text.replace(&new_key, old_key);
            let read: RunDescription = serde_json::from_str(&old).unwrap();
            assert_eq!(read.params, p);
            // both the plan made again from the parameters and run.json's stored plan
            // render the deck that was written: floats read back to the same bits
            // (serde_json's float_roundtrip; without it box_side ...479 read as ...48)
            let deck = fs::read_to_string(out.join("in.lmp")).unwrap();
            assert_eq!(read.plan, plan(&read.params).unwrap());
            assert_eq!(
                render_deck(&read.params, &plan(&read.params).unwrap()),
                deck
            );
            assert_eq!(render_deck(&read.params, &read.plan), deck);
        }
        let bad = serde_json::from_str::<RunParams>(
            r#"{"n_particles": 64, "rate": 1e-3, "phi": 0.86, "seed": 1, "kn": 1, "gamma_n": 1,
                "dt": 0.05, "strain_discard": 1, "strain_between": null, "configs": 3,
                "compression": "lz4", "restart_every": null, "atom_columns": ["id"]}"#,
        )
        .unwrap_err()
        .to_string();
        assert!(bad.contains("\"zstd\""), "{bad}");
    }
}

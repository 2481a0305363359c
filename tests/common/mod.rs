//! Helpers of the integration tests: run a binary, read a CSV column, find `lmp`, write and run a deck, and read
//! its dumps with a minimal multi-frame text-dump parser (the project's own reader
//! lives in `src/dump/`; these tests check the producer against LAMMPS independently).
#![allow(dead_code)]

use flate2::read::MultiGzDecoder;
use shearperc::cell::Cell;
use shearperc::simulation::deck::{write_run_dir, RunDescription};
use shearperc::simulation::params::RunParams;
use std::io::Read;
use std::path::Path;
use std::process::Command;

/// `shearperc-analyze` as Cargo built it for these tests.
pub fn analyzer() -> Command {
    Command::new(env!("CARGO_BIN_EXE_shearperc-analyze"))
}

/// `shearperc` as Cargo built it for these tests.
pub fn shearperc() -> Command {
    Command::new(env!("CARGO_BIN_EXE_shearperc"))
}

/// Run one of the project's scripts (`scripts/NAME`) with bash from the project's root,
/// with `ANALYZE` and `SHEARPERC` set to the binaries Cargo built for these tests; fail
/// with its stderr unless it succeeds.
pub fn run_script(name: &str, args: &[&Path]) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let run = Command::new("bash")
        .arg(root.join("scripts").join(name))
        .args(args)
        .env("ANALYZE", env!("CARGO_BIN_EXE_shearperc-analyze"))
        .env("SHEARPERC", env!("CARGO_BIN_EXE_shearperc"))
        .current_dir(root)
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "scripts/{name}: {}",
        String::from_utf8_lossy(&run.stderr)
    );
}

/// Run one of the crate's binaries (or any tool) and fail with its stderr unless it succeeds.
pub fn run_tool(bin: &str, args: &[&str]) {
    let out = Command::new(bin).args(args).output().unwrap();
    assert!(
        out.status.success(),
        "{bin} {args:?}:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// `shearperc-analyze RUNS --out OUT --threshold-unit UNIT --thresholds GRID` with 100
/// bootstrap replicates, no figures and no critical observables, plus `extra`: the
/// known-answer lattice analyses.
pub fn analyze_lattices(runs: &Path, out: &Path, unit: &str, grid: &str, extra: &[&str]) {
    let mut args = vec![
        runs.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--threshold-unit",
        unit,
        "--thresholds",
        grid,
        "--bootstrap",
        "100",
        "--no-figures",
        "--no-critical",
        "-q",
    ];
    args.extend_from_slice(extra);
    run_tool(env!("CARGO_BIN_EXE_shearperc-analyze"), &args);
}

/// The value of column `name` in the first data row of a CSV text (exponents.csv).
pub fn first_row_column(csv: &str, name: &str) -> f64 {
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let row: Vec<&str> = lines.next().unwrap().split(',').collect();
    let k = header
        .iter()
        .position(|h| *h == name)
        .unwrap_or_else(|| panic!("no column {name} in {header:?}"));
    row[k].parse().unwrap()
}

/// Fails (never skips) when LAMMPS is missing: CI installs it with scripts/setup.sh.
pub fn require_lmp() {
    let found = Command::new("lmp")
        .arg("-h")
        .output()
        .map(|o| o.status.success())
        .unwrap_or(false);
    assert!(
        found,
        "LAMMPS (`lmp`) is not on PATH: run scripts/setup.sh (apt-get install lammps) first"
    );
}

/// Writes the deck of `params` into `dir` and runs it to the end with serial `lmp`.
pub fn run_deck(dir: &Path, params: &RunParams) -> RunDescription {
    require_lmp();
    let description = write_run_dir(dir, params, "lmp", false).expect("valid test deck");
    // As `shearperc run` does: LAMMPS, then the frames checked and DONE written (the
    // analyzer calls a run without DONE incomplete).
    let outcome = shearperc::simulation::runner::run_dir(
        dir,
        &shearperc::simulation::runner::Launcher::default(),
    );
    if let Err(e) = outcome {
        let log = std::fs::read_to_string(dir.join("lmp.out")).unwrap_or_default();
        let tail: Vec<&str> = log.lines().rev().take(20).collect();
        panic!("lmp failed in {}: {e}\n{}", dir.display(), tail.join("\n"));
    }
    description
}

/// One frame of a LAMMPS text dump (atoms or local).
#[derive(Debug, Clone)]
pub struct Frame {
    pub timestep: u64,
    pub cell: Cell,
    pub columns: Vec<String>,
    pub rows: Vec<Vec<f64>>,
}

impl Frame {
    pub fn column(&self, name: &str) -> usize {
        self.columns
            .iter()
            .position(|c| c == name)
            .unwrap_or_else(|| panic!("no column {name} in {:?}", self.columns))
    }

    pub fn values(&self, name: &str) -> Vec<f64> {
        let c = self.column(name);
        self.rows.iter().map(|r| r[c]).collect()
    }
}

/// Reads every frame of a dump (gzip when the name ends in .gz).
pub fn read_dump(path: &Path) -> Vec<Frame> {
    let mut text = String::new();
    let mut file = std::fs::File::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    if path.extension().is_some_and(|e| e == "gz") {
        MultiGzDecoder::new(file)
            .read_to_string(&mut text)
            .expect("gzip dump");
    } else {
        file.read_to_string(&mut text).expect("text dump");
    }
    let mut lines = text.lines();
    let mut frames = Vec::new();
    while let Some(line) = lines.next() {
        assert_eq!(
            line,
            "ITEM: TIMESTEP",
            "{}: frame must start with ITEM: TIMESTEP",
            path.display()
        );
        let timestep = lines.next().unwrap().trim().parse().unwrap();
        let count_item = lines.next().unwrap();
        assert!(count_item.starts_with("ITEM: NUMBER OF"), "{count_item}");
        let count: usize = lines.next().unwrap().trim().parse().unwrap();
        let box_item = lines.next().unwrap();
        assert!(
            box_item.starts_with("ITEM: BOX BOUNDS xy xz yz"),
            "triclinic box expected: {box_item}"
        );
        let b: Vec<Vec<f64>> = (0..3).map(|_| numbers(lines.next())).collect();
        let xy = b[0][2];
        // bounds of a triclinic box enclose the tilted cell: xlo_bound = xlo + min(0, xy)
        let xlo = b[0][0] - xy.min(0.0);
        let xhi = b[0][1] - xy.max(0.0);
        let cell = Cell::tilted([xlo, b[1][0]], xhi - xlo, b[1][1] - b[1][0], xy);
        let header = lines.next().unwrap();
        let columns: Vec<String> = header
            .split_whitespace()
            .skip(2)
            .map(str::to_string)
            .collect();
        let rows = (0..count).map(|_| numbers(lines.next())).collect();
        frames.push(Frame {
            timestep,
            cell,
            columns,
            rows,
        });
    }
    frames
}

/// The numbers of one dump line.
fn numbers(line: Option<&str>) -> Vec<f64> {
    let line = line.expect("dump ends inside a frame");
    line.split_whitespace()
        .map(|v| v.parse().expect("a number"))
        .collect()
}

/// Square-lattice runs (a known answer) written as dumps under `root/L{l}/r{rep}`: for
/// each `(l, seed)`, `realizations` runs of `frames` frames, with `rate` in run.json so
/// that they form one rate group.
pub fn write_lattice_ensemble(
    root: &Path,
    sizes: &[(usize, u64)],
    realizations: u64,
    frames: usize,
    rate: f64,
) {
    use shearperc::read::dump::writer::{write_run, WriteOptions};
    use shearperc::read::lattice::{lattice_frames, LatticeKind};
    for &(l, seed) in sizes {
        for rep in 0..realizations {
            let frames = lattice_frames(LatticeKind::Square, l, frames, seed * 10 + rep);
            let params =
                serde_json::json!({"n_particles": l * l, "rate": rate, "phi": 0.86, "kn": 1.0});
            write_run(
                &root.join(format!("L{l}/r{rep}")),
                &frames,
                &WriteOptions::default(),
                params,
            )
            .unwrap();
        }
    }
}

/// A run of data_small/ (real LAMMPS output committed with the repository).
#[allow(dead_code)]
pub fn data_small(name: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("data_small")
        .join(name)
}

/// Copy the files of run directory `from` into `to` (made if missing).
#[allow(dead_code)]
pub fn copy_run(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for entry in std::fs::read_dir(from).unwrap() {
        let path = entry.unwrap().path();
        if path.is_file() {
            std::fs::copy(&path, to.join(path.file_name().unwrap())).unwrap();
        }
    }
}

/// Threshold grid of the data_small integrity and prune tests.
#[allow(dead_code)]
pub const DATA_SMALL_GRID: &str = "lin:0.005:0.03:32";

/// Analysis options for `inputs` into `out` on [`DATA_SMALL_GRID`], without cache or
/// figures.
#[allow(dead_code)]
pub fn data_small_options(
    inputs: Vec<std::path::PathBuf>,
    out: &Path,
) -> shearperc::analyze::AnalyzeOptions {
    shearperc::analyze::AnalyzeOptions {
        inputs,
        out: out.to_path_buf(),
        thresholds: Some(shearperc::frame::thresholds::parse_thresholds(DATA_SMALL_GRID).unwrap()),
        cache: false,
        figures: false,
        ..Default::default()
    }
}

/// `target/<venv>/bin/<program>` of the project (made by scripts/setup.sh) when
/// `usable` says it works; else None with a note, and a failure in CI, where setup
/// must have made it (`installs`: what to run).
pub fn project_tool(
    venv_program: &str,
    usable: impl Fn(&Path) -> bool,
    installs: &str,
) -> Option<std::path::PathBuf> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("target")
        .join(venv_program);
    if usable(&path) {
        return Some(path);
    }
    assert!(
        std::env::var_os("CI").is_none(),
        "target/{venv_program} is missing or lacks what the test needs: {installs} installs it"
    );
    eprintln!("skipped: target/{venv_program} is missing or incomplete ({installs})");
    None
}

/// The project's Python (target/py) when it imports every module of `modules`
/// ("numpy, networkx").
pub fn project_python(modules: &str) -> Option<std::path::PathBuf> {
    project_tool(
        "py/bin/python",
        |py| {
            Command::new(py)
                .args(["-c", &format!("import {modules}")])
                .output()
                .is_ok_and(|o| o.status.success())
        },
        "scripts/setup.sh",
    )
}

//! What a sweep over (N, rate, realization) is, before anything runs: its grid file
//! (sizes, rates, realizations, ranks, prologue lines, the analysis options), one run
//! per grid point with a seed that depends only on its name (`N2048/rate1e-3/r00`), so
//! any subset of the grid (`--only`) gives every run the seed it has in the whole grid;
//! its estimated cost and walltime; and the options and tools ([`SweepOptions`], the
//! analyzer on the PATH) that [`super::sweep`] and [`super::slurm`] both take.

use super::error::{Doing, Result, SimulationError};
use super::params::{plan, RunParams, ATOM_COLUMNS_DEFAULT};
use super::runner::Launcher;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::str::FromStr;

/// MPI ranks per run: one number for every N, or a map from N to ranks (N not in the
/// map: 1), e.g. `{"32768": 4, "65536": 8}`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Ranks {
    All(u32),
    PerN(BTreeMap<String, u32>),
}

impl Default for Ranks {
    fn default() -> Ranks {
        Ranks::All(1)
    }
}

impl Ranks {
    pub fn for_n(&self, n: u64) -> u32 {
        match self {
            Ranks::All(k) => (*k).max(1),
            Ranks::PerN(map) => map.get(&n.to_string()).copied().unwrap_or(1).max(1),
        }
    }
}

/// Lines of the job scripts' body run before LAMMPS (`module load lammps`, exports):
/// one string or a list of lines.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Lines {
    One(String),
    Many(Vec<String>),
}

impl Default for Lines {
    fn default() -> Lines {
        Lines::Many(Vec::new())
    }
}

impl Lines {
    pub fn lines(&self) -> Vec<String> {
        match self {
            Lines::One(s) => s.lines().map(str::to_string).collect(),
            Lines::Many(v) => v.clone(),
        }
    }
}

/// A sweep file. Every field has the paper's value as default (SPEC §1), so `{}` is the
/// paper's grid.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ParameterGrid {
    /// Free text, ignored.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub comment: Option<String>,
    /// Root directory of the run directories (relative to the working directory).
    pub root: PathBuf,
    pub n_particles: Vec<u64>,
    pub rates: Vec<f64>,
    /// Independent realizations per (N, rate).
    pub realizations: u64,
    /// Offset of the seeds: a run's seed is 1 + 2 * ((cksum(name) + seed_base) mod 2^29)
    /// ([`run_seed`]); 0 gives the seeds of scripts/campaign.sh.
    pub seed_base: u64,
    pub phi: f64,
    pub kn: f64,
    pub gamma_n: f64,
    pub dt: f64,
    pub strain_discard: f64,
    pub strain_between: Option<f64>,
    pub configs: u64,
    /// Dump compression: "none", "gzip" or "zstd" (`"gzip": true|false` also reads).
    #[serde(
        alias = "gzip",
        deserialize_with = "super::params::compression_or_gzip_flag"
    )]
    pub compression: super::params::Compression,
    pub restart_every: Option<u64>,
    /// MPI ranks per run (one number, or per N).
    pub ranks: Ranks,
    /// Lines run in every SLURM job script before the work (modules, environment).
    pub prologue: Lines,
    /// Options of `shearperc-analyze` for the per-run analysis and the merge
    /// (e.g. `["--threshold-unit", "mean-force"]`).
    pub analysis: Vec<String>,
}

impl Default for ParameterGrid {
    /// The paper's grid (SPEC §1), with the paper's run parameters of [`RunParams::paper`].
    fn default() -> ParameterGrid {
        let paper = RunParams::paper(2048, 1e-3, 1);
        ParameterGrid {
            comment: None,
            root: PathBuf::from("runs/paper"),
            n_particles: vec![2048, 4096, 8192, 16384, 32768, 65536],
            rates: vec![
                1e-6, 2e-6, 5e-6, 1e-5, 2e-5, 5e-5, 1e-4, 2e-4, 4e-4, 5e-4, 1e-3,
            ],
            realizations: 10,
            seed_base: 0,
            phi: paper.phi,
            kn: paper.kn,
            gamma_n: paper.gamma_n,
            dt: paper.dt,
            strain_discard: paper.strain_discard,
            strain_between: paper.strain_between,
            configs: paper.configs,
            compression: paper.compression,
            restart_every: paper.restart_every,
            ranks: Ranks::default(),
            prologue: Lines::default(),
            analysis: Vec::new(),
        }
    }
}

/// One run of a sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepRun {
    pub dir: PathBuf,
    pub params: RunParams,
    pub realization: u64,
    /// MPI ranks of this run.
    pub ranks: u32,
}

/// The POSIX `cksum` CRC of `data` (what `printf %s DATA | cksum` prints first):
/// CRC-32 with polynomial 0x04C11DB7, most significant bit first, over the data and
/// then its length (least significant byte first, as few bytes as needed), complemented.
pub fn posix_cksum(data: &[u8]) -> u32 {
    fn feed(crc: u32, byte: u8) -> u32 {
        let mut crc = crc ^ ((byte as u32) << 24);
        for _ in 0..8 {
            crc = if crc & 0x8000_0000 != 0 {
                (crc << 1) ^ 0x04C1_1DB7
            } else {
                crc << 1
            };
        }
        crc
    }
    let mut crc = data.iter().fold(0u32, |crc, &b| feed(crc, b));
    let mut len = data.len() as u64;
    while len > 0 {
        crc = feed(crc, (len & 0xff) as u8);
        len >>= 8;
    }
    !crc
}

/// Seed of the run named `name` (`N2048/rate1e-3/r00`): 1 + 2 * ((cksum(name) +
/// seed_base) mod 2^29). Odd and below 2^30, so seed and seed + 1 (the deck's two
/// `create_atoms`) are valid LAMMPS seeds and no run's seed + 1 is another's seed;
/// it depends on the name only, not on which other runs a grid lists.
pub fn run_seed(name: &str, seed_base: u64) -> u64 {
    1 + 2 * ((posix_cksum(name.as_bytes()) as u64 + seed_base) % (1 << 29))
}

/// A subset of the grid: `N=2048,rate=1e-3` (keys N, rate, r; each optional).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Only {
    pub n: Option<u64>,
    pub rate: Option<f64>,
    pub realization: Option<u64>,
}

impl FromStr for Only {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Only, String> {
        let mut only = Only::default();
        for part in s.split(',').filter(|p| !p.trim().is_empty()) {
            let (key, value) = part
                .split_once('=')
                .ok_or_else(|| format!("{part:?}: expected KEY=VALUE (N=2048,rate=1e-3,r=0)"))?;
            let value = value.trim();
            let bad = |what: &str| format!("{part:?}: {value:?} is not {what}");
            match key.trim() {
                "N" | "n" => {
                    only.n = Some(value.parse().map_err(|_| bad("a number of particles"))?)
                }
                "rate" => only.rate = Some(value.parse().map_err(|_| bad("a rate"))?),
                "r" | "realization" => {
                    only.realization = Some(value.parse().map_err(|_| bad("a realization index"))?)
                }
                other => return Err(format!("{other:?}: unknown key (N, rate or r)")),
            }
        }
        Ok(only)
    }
}

impl Only {
    pub fn matches(&self, run: &SweepRun) -> bool {
        self.n.is_none_or(|n| n == run.params.n_particles)
            && self.rate.is_none_or(|r| r == run.params.rate)
            && self.realization.is_none_or(|k| k == run.realization)
    }
}

impl ParameterGrid {
    /// Reads a grid file (JSON).
    pub fn from_file(path: &Path) -> Result<ParameterGrid> {
        let text =
            fs::read_to_string(path).doing(|| format!("reading sweep file {}", path.display()))?;
        serde_json::from_str(&text).doing(|| {
            format!(
                "parsing sweep file {} (JSON, keys as in sweeps/paper.json)",
                path.display()
            )
        })
    }

    /// Every run, grouped by (N, rate), realizations in order; all parameters validated.
    pub fn runs(&self, root: &Path) -> Result<Vec<SweepRun>> {
        if self.n_particles.is_empty() || self.rates.is_empty() || self.realizations == 0 {
            return Err(SimulationError::Invalid(
                "the sweep grid is empty: it needs n_particles, rates and realizations >= 1".into(),
            ));
        }
        let mut runs = Vec::new();
        for &n in &self.n_particles {
            for &rate in &self.rates {
                for realization in 0..self.realizations {
                    let name = run_name(n, rate, realization);
                    let params = RunParams {
                        n_particles: n,
                        phi: self.phi,
                        rate,
                        seed: run_seed(&name.to_string_lossy(), self.seed_base),
                        kn: self.kn,
                        gamma_n: self.gamma_n,
                        dt: self.dt,
                        strain_discard: self.strain_discard,
                        strain_between: self.strain_between,
                        configs: self.configs,
                        compression: self.compression,
                        restart_every: self.restart_every,
                        atom_columns: ATOM_COLUMNS_DEFAULT.iter().map(|s| s.to_string()).collect(),
                    };
                    plan(&params).map_err(|source| SimulationError::GridRun {
                        run: format!("sweep run N = {n}, rate = {rate}, realization {realization}"),
                        source,
                    })?;
                    runs.push(SweepRun {
                        dir: root.join(name),
                        params,
                        realization,
                        ranks: self.ranks.for_n(n),
                    });
                }
            }
        }
        Ok(runs)
    }
}

/// Relative directory of a run: `N2048/rate1e-3/r00`.
pub fn run_name(n: u64, rate: f64, realization: u64) -> PathBuf {
    PathBuf::from(format!("N{n}"))
        .join(format!("rate{rate:e}"))
        .join(format!("r{realization:02}"))
}

/// Where runs go.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scheduler {
    /// SLURM if `sbatch` is on PATH, else local.
    Auto,
    Local,
    Slurm,
}

impl FromStr for Scheduler {
    type Err = SimulationError;
    fn from_str(s: &str) -> Result<Scheduler> {
        match s {
            "auto" => Ok(Scheduler::Auto),
            "local" => Ok(Scheduler::Local),
            "slurm" => Ok(Scheduler::Slurm),
            other => Err(SimulationError::Invalid(format!(
                "--scheduler {other:?}: expected auto, local or slurm"
            ))),
        }
    }
}

/// Options of one sweep.
#[derive(Debug, Clone)]
pub struct SweepOptions {
    pub grid: Option<PathBuf>,
    pub root: Option<PathBuf>,
    pub jobs: usize,
    pub scheduler: Scheduler,
    pub dry_run: bool,
    pub atom_steps_per_second: Option<f64>,
    pub max_walltime_hours: f64,
    pub sbatch_options: Vec<String>,
    /// How a SLURM task starts LAMMPS: "auto", "direct", "srun" or "mpirun".
    pub slurm_launcher: String,
    /// Ranks for every run, replacing the grid's `ranks`.
    pub ranks: Option<u32>,
    pub only: Vec<Only>,
    /// Submit or run without asking even above `confirm_above_core_hours`.
    pub yes: bool,
    pub confirm_above_core_hours: f64,
    /// `shearperc-analyze` for the analysis and merge [default: next to this executable].
    pub analyzer: Option<PathBuf>,
    pub launcher: Launcher,
    /// Delete each run's dumps once its partial result is written and verified
    /// (`shearperc prune`); the default keeps them.
    pub delete_dumps: bool,
}

/// Is `program` an executable file on PATH?
pub fn on_path(program: &str) -> bool {
    find_on_path(program).is_some()
}

/// The first executable `program` on PATH (or `program` itself if it has a slash).
pub fn find_on_path(program: &str) -> Option<PathBuf> {
    if program.contains('/') {
        let p = PathBuf::from(program);
        return p.is_file().then_some(p);
    }
    std::env::var_os("PATH").and_then(|paths| {
        std::env::split_paths(&paths)
            .map(|dir| dir.join(program))
            .find(|p| p.is_file())
    })
}

/// `shearperc-analyze` next to this executable, else on PATH.
pub fn analyzer_path() -> PathBuf {
    std::env::current_exe()
        .ok()
        .and_then(|exe| exe.parent().map(|d| d.join("shearperc-analyze")))
        .filter(|p| p.is_file())
        .or_else(|| find_on_path("shearperc-analyze"))
        .unwrap_or_else(|| PathBuf::from("shearperc-analyze"))
}

/// Does this `shearperc-analyze` write per-run partial results (`--partial`)?
pub fn analyzer_has_partial(analyzer: &Path) -> bool {
    Command::new(analyzer)
        .arg("--help")
        .output()
        .map(|o| String::from_utf8_lossy(&o.stdout).contains("--partial"))
        .unwrap_or(false)
}

/// The threshold grid of the per-run analyses when the sweep file names none: in
/// units of each frame's mean contact force, where one grid serves every rate (our
/// runs put f_c / ⟨f⟩ at 1.35-1.45 for rates 1e-4 to 1e-3, N = 256-16384).
pub const DEFAULT_ANALYSIS_GRID: [&str; 4] = [
    "--threshold-unit",
    "mean-force",
    "--thresholds",
    "lin:0.8:2.2:141",
];

impl ParameterGrid {
    /// Options of the per-run analyses and the merge: the sweep file's `analysis`,
    /// with [`DEFAULT_ANALYSIS_GRID`] when it gives no `--thresholds` (every partial
    /// of a group must share one grid, so the analysis tasks cannot choose their own).
    pub fn analysis_options(&self) -> Vec<String> {
        let mut options = self.analysis.clone();
        if !options
            .iter()
            .any(|o| o == "--thresholds" || o.starts_with("--thresholds="))
        {
            let given_unit = options
                .iter()
                .any(|o| o == "--threshold-unit" || o.starts_with("--threshold-unit="));
            let default = if given_unit {
                &DEFAULT_ANALYSIS_GRID[2..]
            } else {
                &DEFAULT_ANALYSIS_GRID[..]
            };
            options.extend(default.iter().map(|s| s.to_string()));
        }
        options
    }
}

/// Atom-steps of one run (N times all its timesteps, relaxation included).
pub fn run_atom_steps(params: &RunParams) -> Result<f64> {
    Ok(params.n_particles as f64 * plan(params)?.total_steps() as f64)
}

/// Estimated wall seconds of one run: atom-steps over the speed of `ranks` ranks (75%
/// parallel efficiency beyond one rank), times 1.5 for slower nodes, plus 10 minutes.
pub fn estimate_walltime_seconds(params: &RunParams, speed: f64, ranks: u32) -> Result<f64> {
    let atom_steps = run_atom_steps(params)?;
    let efficiency = if ranks > 1 { 0.75 } else { 1.0 };
    Ok(atom_steps / (speed * ranks as f64 * efficiency) * 1.5 + 600.0)
}

/// SLURM's D-HH:MM:SS.
pub fn slurm_time(seconds: f64) -> String {
    let total = seconds.ceil() as u64;
    let (days, rest) = (total / 86400, total % 86400);
    format!(
        "{}-{:02}:{:02}:{:02}",
        days,
        rest / 3600,
        (rest % 3600) / 60,
        rest % 60
    )
}

pub fn shell_quote(s: &str) -> String {
    if s.chars()
        .all(|c| c.is_ascii_alphanumeric() || "/._-+=:".contains(c))
    {
        s.to_string()
    } else {
        format!("'{}'", s.replace('\'', "'\\''"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_grid_is_the_papers() {
        let grid: ParameterGrid = serde_json::from_str("{}").unwrap();
        assert_eq!(grid, ParameterGrid::default());
        let runs = grid.runs(Path::new("runs")).unwrap();
        assert_eq!(runs.len(), 6 * 11 * 10);
        let seeds: std::collections::HashSet<u64> = runs.iter().map(|r| r.params.seed).collect();
        assert_eq!(seeds.len(), runs.len(), "every run has its own seed");
        assert_eq!(runs[0].dir, Path::new("runs/N2048/rate1e-6/r00"));
    }

    #[test]
    fn unknown_grid_keys_are_rejected() {
        assert!(serde_json::from_str::<ParameterGrid>("{\"rate\": [1e-3]}").is_err());
    }

    #[test]
    fn invalid_grid_parameters_name_the_run() {
        let grid = ParameterGrid {
            n_particles: vec![101],
            ..ParameterGrid::default()
        };
        let err = grid.runs(Path::new("r")).unwrap_err().to_string();
        assert!(err.contains("N = 101") && err.contains("even"), "{err}");
    }

    #[test]
    fn posix_cksum_matches_the_cksum_command() {
        for name in [
            "",
            "a",
            "N2048/rate1e-3/r00",
            "N65536/rate2.5e-4/r09",
            &"x".repeat(300),
        ] {
            let mut child = Command::new("cksum")
                .stdin(std::process::Stdio::piped())
                .stdout(std::process::Stdio::piped())
                .spawn()
                .expect("cksum (coreutils) runs");
            use std::io::Write;
            child
                .stdin
                .take()
                .unwrap()
                .write_all(name.as_bytes())
                .unwrap();
            let out = child.wait_with_output().unwrap();
            let text = String::from_utf8(out.stdout).unwrap();
            let expected: u32 = text.split_whitespace().next().unwrap().parse().unwrap();
            assert_eq!(posix_cksum(name.as_bytes()), expected, "{name:?}");
        }
    }

    #[test]
    fn seeds_depend_on_the_run_name_only() {
        // the formula of scripts/campaign.sh: printf %s N2048/rate1e-3/r00 | cksum
        let crc = posix_cksum(b"N2048/rate1e-3/r00") as u64;
        assert_eq!(run_seed("N2048/rate1e-3/r00", 0), 1 + 2 * (crc % (1 << 29)));
        let whole = ParameterGrid::default().runs(Path::new("runs")).unwrap();
        let part = ParameterGrid {
            n_particles: vec![8192],
            rates: vec![1e-4, 1e-3],
            realizations: 3,
            ..ParameterGrid::default()
        }
        .runs(Path::new("runs"))
        .unwrap();
        for run in &part {
            let same = whole.iter().find(|r| r.dir == run.dir).unwrap();
            assert_eq!(same.params.seed, run.params.seed, "{}", run.dir.display());
        }
        let seeds: std::collections::HashSet<u64> = whole
            .iter()
            .flat_map(|r| [r.params.seed, r.params.seed + 1])
            .collect();
        assert_eq!(
            seeds.len(),
            2 * whole.len(),
            "seed and seed + 1 distinct over the grid"
        );
        let offset = ParameterGrid {
            seed_base: 7,
            ..ParameterGrid::default()
        };
        assert_ne!(
            offset.runs(Path::new("runs")).unwrap()[0].params.seed,
            whole[0].params.seed
        );
    }

    #[test]
    fn only_selects_by_n_rate_and_realization() {
        let only: Only = "N=2048,rate=1e-3".parse().unwrap();
        let runs = ParameterGrid::default().runs(Path::new("runs")).unwrap();
        let picked: Vec<_> = runs.iter().filter(|r| only.matches(r)).collect();
        assert_eq!(picked.len(), 10);
        assert!(picked
            .iter()
            .all(|r| r.params.n_particles == 2048 && r.params.rate == 1e-3));
        let one: Only = "rate=5e-4,r=3".parse().unwrap();
        assert_eq!(runs.iter().filter(|r| one.matches(r)).count(), 6);
        assert!("N=abc"
            .parse::<Only>()
            .unwrap_err()
            .contains("not a number"));
        assert!("size=3"
            .parse::<Only>()
            .unwrap_err()
            .contains("unknown key"));
    }

    #[test]
    fn ranks_per_n_and_prologue_from_the_grid_file() {
        let grid: ParameterGrid = serde_json::from_str(
            r#"{"n_particles": [2048, 65536], "rates": [1e-3], "realizations": 1,
                "ranks": {"65536": 8}, "prologue": "module load lammps\nexport OMP_NUM_THREADS=1"}"#,
        )
        .unwrap();
        let runs = grid.runs(Path::new("r")).unwrap();
        assert_eq!((runs[0].ranks, runs[1].ranks), (1, 8));
        assert_eq!(
            grid.prologue.lines(),
            vec!["module load lammps", "export OMP_NUM_THREADS=1"]
        );
        let all: ParameterGrid =
            serde_json::from_str(r#"{"ranks": 4, "prologue": ["a", "b"]}"#).unwrap();
        assert_eq!(all.ranks.for_n(123), 4);
        assert_eq!(all.prologue.lines(), vec!["a", "b"]);
    }

    #[test]
    fn slurm_time_format() {
        assert_eq!(slurm_time(59.2), "0-00:01:00");
        assert_eq!(slurm_time(90061.0), "1-01:01:01");
    }
}

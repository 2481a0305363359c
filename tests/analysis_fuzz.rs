//! Mutation fuzzing of the whole analysis (issue 13): a run from the committed corpus
//! (`tests/fuzz_corpus/analysis/`: the first frames of a data_small run and two
//! `shearperc lattice` runs) has its dumps or run.json mutated (bytes flipped, lines
//! cut, repeated or swapped, numbers replaced by absurd ones, the file cut short) and
//! is analyzed end to end with varied options (given or automatic grid, critical
//! observables, rigidity, figures, a partial and its merge). Every analysis must
//! return Ok or a clean Err, never panic.
//!
//! `cargo test --release --test analysis_fuzz` runs the seeds, every regression case
//! in `regressions/` and a fixed number of mutations (a few seconds). The long run:
//!
//! ```text
//! FUZZ_SECONDS=1800 RAYON_NUM_THREADS=1 nice -n 19 \
//!     cargo test --release --test analysis_fuzz -- --ignored --nocapture
//! ```
//!
//! It stops at the first panic (or an analysis that takes longer than
//! `FUZZ_HANG_SECONDS`, default 120), leaving the case in `regressions/` (replayed by
//! the bounded test from then on), and prints the executions at the end.

use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;
use shearperc::analyze::{analyze, AnalyzeOptions, Quiet};
use std::path::{Path, PathBuf};

const SEEDS: [&str; 3] = ["data_small_N256", "lattice_square", "lattice_triangular"];
const FILES: [&str; 3] = ["atoms.dump", "pairs.dump", "run.json"];
const ABSURD: &[&str] = &[
    "nan",
    "-inf",
    "inf",
    "3.1e400",
    "1e308",
    "-1e308",
    "-1",
    "0",
    "1e-300",
    "1e18",
    "9223372036854775807",
    "18446744073709551616",
    "2147483648",
    "4611686018427387904",
    "-0",
    "",
    "x",
    "0x10",
    "1,5",
];

fn corpus() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fuzz_corpus/analysis")
}

/// One fuzz case: a seed run, its mutated files and the options, all from `seed`.
struct Case {
    seed: u64,
    base: &'static str,
    files: Vec<(&'static str, Vec<u8>)>,
    thresholds: Option<Vec<f64>>,
    critical: bool,
    rigidity: bool,
    figures: bool,
    partial: bool,
    max_frames: Option<usize>,
}

fn mutate(bytes: &mut Vec<u8>, rng: &mut Pcg64) {
    let len = bytes.len();
    if len == 0 {
        bytes.extend_from_slice(ABSURD[rng.random_range(0..ABSURD.len())].as_bytes());
        return;
    }
    let at = rng.random_range(0..len);
    let line_start = |b: &[u8], k: usize| {
        b[..k]
            .iter()
            .rposition(|&c| c == b'\n')
            .map_or(0, |p| p + 1)
    };
    let line_end = |b: &[u8], k: usize| {
        b[k..]
            .iter()
            .position(|&c| c == b'\n')
            .map_or(b.len(), |p| k + p + 1)
    };
    match rng.random_range(0..8) {
        0 => bytes[at] = rng.random(),
        1 => {
            // a whole line removed
            let (a, b) = (line_start(bytes, at), line_end(bytes, at));
            bytes.drain(a..b);
        }
        2 => {
            // a line repeated
            let (a, b) = (line_start(bytes, at), line_end(bytes, at));
            let line = bytes[a..b].to_vec();
            bytes.splice(b..b, line);
        }
        3 => {
            // a number replaced by an absurd one
            let is_num = |c: u8| c.is_ascii_digit() || b".-+eE".contains(&c);
            let mut a = at;
            while a > 0 && is_num(bytes[a - 1]) {
                a -= 1;
            }
            let mut b = at;
            while b < len && is_num(bytes[b]) {
                b += 1;
            }
            let word = ABSURD[rng.random_range(0..ABSURD.len())]
                .as_bytes()
                .to_vec();
            bytes.splice(a..b, word);
        }
        4 => bytes.truncate(at),
        5 => {
            // an extra field at the end of a line
            let b = line_end(bytes, at);
            let k = if b > 0 && bytes[b - 1] == b'\n' {
                b - 1
            } else {
                b
            };
            bytes.splice(k..k, b" 7".iter().copied());
        }
        6 => {
            // two lines swapped
            let (a1, b1) = (line_start(bytes, at), line_end(bytes, at));
            if b1 < len {
                let b2 = line_end(bytes, b1);
                let first = bytes[a1..b1].to_vec();
                let second = bytes[b1..b2].to_vec();
                bytes.splice(a1..b2, second.into_iter().chain(first));
            }
        }
        _ => {
            // a range of bytes repeated
            let b = (at + rng.random_range(1..256)).min(len);
            let piece = bytes[at..b].to_vec();
            bytes.splice(b..b, piece);
        }
    }
}

impl Case {
    /// The case of `seed`; `mutations == 0` gives the seed run unchanged.
    fn new(seed: u64, mutations: usize) -> Case {
        let mut rng = Pcg64::seed_from_u64(seed);
        let base = SEEDS[rng.random_range(0..SEEDS.len())];
        let mut files: Vec<(&'static str, Vec<u8>)> = FILES
            .iter()
            .filter_map(|&f| {
                std::fs::read(corpus().join(base).join(f))
                    .ok()
                    .map(|b| (f, b))
            })
            .collect();
        for _ in 0..mutations {
            let k = match rng.random_range(0..10) {
                0..=3 => 0,
                4..=8 => 1,
                _ => files.len() - 1,
            };
            let k = k.min(files.len() - 1);
            mutate(&mut files[k].1, &mut rng);
        }
        let thresholds = match rng.random_range(0..3) {
            0 => None,
            1 => Some(vec![0.005, 0.01, 0.02, 0.3, 0.5, 0.7]),
            _ => Some((1..=12).map(|k| k as f64 / 12.0).collect()),
        };
        Case {
            seed,
            base,
            files,
            thresholds,
            critical: rng.random_bool(0.7),
            rigidity: rng.random_bool(0.2),
            figures: rng.random_bool(0.15),
            partial: rng.random_bool(0.15),
            max_frames: rng.random_bool(0.2).then(|| rng.random_range(1..4)),
        }
    }

    /// Write the run into `dir` (its DONE marker too, when the seed has one).
    fn write(&self, dir: &Path) {
        std::fs::create_dir_all(dir).unwrap();
        for (name, bytes) in &self.files {
            std::fs::write(dir.join(name), bytes).unwrap();
        }
        if corpus().join(self.base).join("DONE").is_file() {
            std::fs::write(dir.join("DONE"), "").unwrap();
        }
    }

    fn options(&self, run: &Path, out: &Path) -> AnalyzeOptions {
        AnalyzeOptions {
            inputs: vec![run.to_path_buf()],
            out: out.to_path_buf(),
            thresholds: self.thresholds.clone(),
            max_frames: self.max_frames,
            rigidity: self.rigidity,
            figures: self.figures,
            critical: self.critical.then(Default::default),
            fit: None,
            allow_incomplete: true,
            ..AnalyzeOptions::default()
        }
    }

    /// Analyze the case in a fresh directory: Ok(analysis result) or Err(panic message).
    fn run(&self, scratch: &Path) -> Result<Result<(), String>, String> {
        let run = scratch.join("run");
        let _ = std::fs::remove_dir_all(scratch);
        self.write(&run);
        let out = scratch.join("out");
        let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            let options = self.options(&run, &out);
            if self.partial {
                let partial = scratch.join("p").join("run.partial.h5");
                let made = analyze(
                    &AnalyzeOptions {
                        partial: Some(partial.clone()),
                        thresholds: Some(
                            self.thresholds
                                .clone()
                                .unwrap_or_else(|| vec![0.01, 0.3, 0.6]),
                        ),
                        ..options.clone()
                    },
                    &Quiet,
                );
                if made.is_ok() {
                    let merged = AnalyzeOptions {
                        inputs: vec![partial],
                        thresholds: None,
                        ..options
                    };
                    return analyze(&merged, &Quiet)
                        .map(|_| ())
                        .map_err(|e| e.to_string());
                }
                return made.map(|_| ()).map_err(|e| e.to_string());
            }
            analyze(&options, &Quiet)
                .map(|_| ())
                .map_err(|e| e.to_string())
        }));
        result.map_err(|p| {
            p.downcast_ref::<String>()
                .cloned()
                .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_else(|| "panic".into())
        })
    }

    /// Keep the case in `regressions/` (its files and its seed).
    fn save(&self, why: &str) -> PathBuf {
        let dir = corpus()
            .join("regressions")
            .join(format!("seed-{:016x}", self.seed));
        self.write(&dir);
        std::fs::write(dir.join("case.txt"), format!("seed {}\n{why}\n", self.seed)).unwrap();
        dir
    }
}

/// The seed of a saved regression case (its `case.txt`).
fn regression_seeds() -> Vec<(PathBuf, u64)> {
    let Ok(entries) = std::fs::read_dir(corpus().join("regressions")) else {
        return Vec::new();
    };
    let mut seeds: Vec<(PathBuf, u64)> = entries
        .filter_map(|e| e.ok())
        .filter_map(|e| {
            let text = std::fs::read_to_string(e.path().join("case.txt")).ok()?;
            let seed = text.lines().next()?.strip_prefix("seed ")?.parse().ok()?;
            Some((e.path(), seed))
        })
        .collect();
    seeds.sort();
    seeds
}

/// A saved case replayed from its files (not regenerated: the generator may change).
fn replay(dir: &Path, seed: u64, scratch: &Path) -> Result<Result<(), String>, String> {
    let mut case = Case::new(seed, 0);
    case.files = FILES
        .iter()
        .filter_map(|&f| std::fs::read(dir.join(f)).ok().map(|b| (f, b)))
        .collect();
    case.run(scratch)
}

fn mutations_of(seed: u64) -> usize {
    1 + (seed % 4) as usize
}

/// The seeds analyze cleanly, every saved regression case and a fixed number of
/// mutated cases end in Ok or a clean error, never a panic.
#[test]
fn analysis_never_panics_on_mutated_runs() {
    let scratch = tempfile::tempdir().unwrap();
    for (k, base) in SEEDS.iter().enumerate() {
        let mut case = Case::new(0, 0);
        while case.base != *base {
            case = Case::new(case.seed + 1, 0);
        }
        case.critical = true;
        case.figures = k == 0;
        let result = case.run(&scratch.path().join("seed")).expect("no panic");
        assert!(result.is_ok(), "seed run {base}: {result:?}");
    }
    for (dir, seed) in regression_seeds() {
        let result = replay(&dir, seed, &scratch.path().join("regression"));
        assert!(result.is_ok(), "{}: panicked: {result:?}", dir.display());
    }
    for seed in 1..=60u64 {
        let case = Case::new(seed, mutations_of(seed));
        if let Err(panic) = case.run(&scratch.path().join("case")) {
            let dir = case.save(&panic);
            panic!("seed {seed} panicked ({panic}); kept in {}", dir.display());
        }
    }
}

/// The long run: `FUZZ_SECONDS` (default 60) of mutated cases from a random start.
#[test]
#[ignore]
fn fuzz_the_analysis_for_a_while() {
    let seconds: u64 = std::env::var("FUZZ_SECONDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(60);
    let hang: u64 = std::env::var("FUZZ_HANG_SECONDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(120);
    let start_seed: u64 = std::env::var("FUZZ_START_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| {
            std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map_or(1, |d| d.as_nanos() as u64)
        });
    let scratch = tempfile::tempdir().unwrap();
    let started = std::time::Instant::now();
    // the watchdog: an analysis running longer than `hang` seconds is kept as a hang
    let current = std::sync::Arc::new(std::sync::Mutex::new((0u64, std::time::Instant::now())));
    {
        let current = current.clone();
        std::thread::spawn(move || loop {
            std::thread::sleep(std::time::Duration::from_secs(5));
            let (seed, since) = *current.lock().unwrap();
            if since.elapsed().as_secs() > hang {
                let dir = Case::new(seed, mutations_of(seed)).save("hang");
                eprintln!(
                    "seed {seed}: analysis still running after {hang} s; kept in {}",
                    dir.display()
                );
                std::process::exit(1);
            }
        });
    }
    let (mut executions, mut ok, mut errors) = (0u64, 0u64, 0u64);
    let mut seed = start_seed;
    while started.elapsed().as_secs() < seconds {
        *current.lock().unwrap() = (seed, std::time::Instant::now());
        let case = Case::new(seed, mutations_of(seed));
        match case.run(&scratch.path().join("case")) {
            Ok(Ok(())) => ok += 1,
            Ok(Err(_)) => errors += 1,
            Err(panic) => {
                let dir = case.save(&panic);
                panic!(
                    "seed {seed} panicked after {executions} executions ({panic}); kept in {}",
                    dir.display()
                );
            }
        }
        executions += 1;
        seed = seed.wrapping_add(1);
        if executions % 500 == 0 {
            eprintln!(
                "{executions} executions ({ok} ok, {errors} clean errors) in {:.0} s",
                started.elapsed().as_secs_f64()
            );
        }
    }
    eprintln!(
        "fuzz: {executions} executions ({ok} ok, {errors} clean errors, 0 panics) in {:.0} s from seed {start_seed}",
        started.elapsed().as_secs_f64()
    );
}

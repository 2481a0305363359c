//! Analyzer throughput (issue 3, item 8): MB/s and contacts/s on plain and gzip dumps,
//! 1 and 2 threads, beside `wc -l` and `gzip -dc | wc -l` on the same files, and
//! against the straightforward scipy baseline (`scripts/scipy_baseline.py`) on the
//! same frames, asserting identical curves. Prints a Markdown table.
//!
//! `cargo bench --bench analyze -- RUN_DIR...` (default: target/bench-data/*, made by
//! `make bench-data`). Each run directory may hold plain or gz dumps; the other
//! variant is made in target/bench-work.

use shearperc::analyze::{analyze, AnalyzeOptions, Quiet};
use shearperc::frame::analysis::parse_thresholds;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

fn best_of<T>(reps: usize, mut f: impl FnMut() -> T) -> (f64, T) {
    let mut best = f64::INFINITY;
    let mut last = None;
    for _ in 0..reps {
        let t = Instant::now();
        let v = f();
        best = best.min(t.elapsed().as_secs_f64());
        last = Some(v);
    }
    (best, last.expect("reps >= 1"))
}

fn sh(cmd: &str) -> f64 {
    let (t, status) = best_of(3, || {
        Command::new("sh")
            .arg("-c")
            .arg(cmd)
            .output()
            .expect("sh runs")
    });
    assert!(status.status.success(), "{cmd} failed");
    t
}

/// Run a shell command to completion, panicking when it fails.
fn run_sh(cmd: &str) {
    let ok = Command::new("sh")
        .arg("-c")
        .arg(cmd)
        .status()
        .is_ok_and(|s| s.success());
    assert!(ok, "{cmd} failed");
}

fn dump_path(dir: &Path, stem: &str) -> Option<PathBuf> {
    [format!("{stem}.dump"), format!("{stem}.dump.gz")]
        .iter()
        .map(|n| dir.join(n))
        .find(|p| p.exists())
}

/// Make `work/plain` and `work/gz` variants of a run.
fn variants(run: &Path, work: &Path) -> (PathBuf, PathBuf) {
    let (plain, gz) = (work.join("plain"), work.join("gz"));
    for d in [&plain, &gz] {
        std::fs::create_dir_all(d).unwrap();
        if run.join("run.json").exists() {
            std::fs::copy(run.join("run.json"), d.join("run.json")).unwrap();
        }
    }
    for stem in ["atoms", "pairs"] {
        let src =
            dump_path(run, stem).unwrap_or_else(|| panic!("{}: no {stem} dump", run.display()));
        let gz_src = src.extension().is_some_and(|e| e == "gz");
        let (p, g) = (
            plain.join(format!("{stem}.dump")),
            gz.join(format!("{stem}.dump.gz")),
        );
        if !p.exists() {
            let cmd = if gz_src {
                format!("gzip -dc '{}' > '{}'", src.display(), p.display())
            } else {
                format!("cp '{}' '{}'", src.display(), p.display())
            };
            run_sh(&cmd);
        }
        if !g.exists() {
            // Level 1, as LAMMPS' dump */gz writes by default (dump_modify compression_level 1... 9).
            let cmd = format!("gzip -1 -c '{}' > '{}'", p.display(), g.display());
            run_sh(&cmd);
        }
    }
    (plain, gz)
}

fn bytes(dir: &Path) -> u64 {
    ["atoms", "pairs"]
        .iter()
        .map(|s| std::fs::metadata(dump_path(dir, s).unwrap()).unwrap().len())
        .sum()
}

fn main() {
    let mut runs: Vec<PathBuf> = std::env::args()
        .skip(1)
        .filter(|a| !a.starts_with("--"))
        .map(PathBuf::from)
        .collect();
    if runs.is_empty() {
        let root = Path::new("target/bench-data");
        if let Ok(rd) = std::fs::read_dir(root) {
            runs = rd
                .filter_map(|e| e.ok())
                .map(|e| e.path())
                .filter(|p| p.is_dir())
                .collect();
            runs.sort();
        }
    }
    if runs.is_empty() {
        eprintln!("no benchmark runs: `make bench-data` makes target/bench-data/, or pass run directories");
        return;
    }
    let scipy_frames: usize = std::env::var("SHEARPERC_BENCH_SCIPY_FRAMES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(3);
    println!("| run | N | frames | contacts | format | MB | wc-l / gzip-dc\\|wc-l (s) | ours 1 thr (s) | MB/s | contacts/s | ours 2 thr (s) | MB/s | ratio to wc (2 thr) |");
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    let mut scipy_rows = Vec::new();
    for run in &runs {
        let name = run.file_name().unwrap().to_string_lossy().into_owned();
        let work = Path::new("target/bench-work").join(&name);
        let (plain, gz) = variants(run, &work);
        // A fixed grid of 64 thresholds around the transition, from a pilot analysis.
        let pilot = analyze(
            &AnalyzeOptions {
                inputs: vec![plain.clone()],
                out: work.join("pilot"),
                max_frames: Some(20),
                critical: None,
                cache: false,
                figures: false,
                fit: None,
                ..Default::default()
            },
            &Quiet,
        )
        .unwrap();
        let grid = pilot.groups[0].thresholds.clone();
        for (format, dir) in [("plain", &plain), ("gz", &gz)] {
            let mb = bytes(dir) as f64 / 1e6;
            let text_cmd = if format == "plain" {
                format!(
                    "wc -l '{}' '{}' > /dev/null",
                    dir.join("atoms.dump").display(),
                    dir.join("pairs.dump").display()
                )
            } else {
                format!(
                    "gzip -dc '{}' '{}' | wc -l > /dev/null",
                    dir.join("atoms.dump.gz").display(),
                    dir.join("pairs.dump.gz").display()
                )
            };
            let t_ref = sh(&text_cmd);
            let mut cells = Vec::new();
            let mut frames = 0;
            let mut contacts = 0u64;
            let mut n = 0;
            let mut t2 = 0.0;
            for threads in [1usize, 2] {
                let pool = rayon::ThreadPoolBuilder::new()
                    .num_threads(threads)
                    .build()
                    .unwrap();
                let opts = AnalyzeOptions {
                    inputs: vec![dir.clone()],
                    out: work.join(format!("out-{format}-{threads}")),
                    thresholds: Some(grid.clone()),
                    critical: None,
                    cache: false,
                    figures: false,
                    fit: None,
                    ..Default::default()
                };
                let (t, outcome) = best_of(3, || pool.install(|| analyze(&opts, &Quiet).unwrap()));
                frames = outcome.runs[0].frames.len();
                contacts = outcome.runs[0].bonds.iter().map(|&b| b as u64).sum();
                n = outcome.groups[0].key.n_particles;
                cells.push(format!("{t:.3} | {:.0}", mb / t));
                if threads == 1 {
                    cells[0].push_str(&format!(" | {:.2e}", contacts as f64 / t));
                }
                t2 = t;
            }
            println!("| {name} | {n} | {frames} | {contacts} | {format} | {mb:.1} | {t_ref:.3} | {} | {} | {:.2} |", cells[0], cells[1], t2 / t_ref);
        }
        // scipy baseline on the first frames, numbers asserted identical.
        let k = scipy_frames;
        let spec = grid
            .iter()
            .map(|t| format!("{t:?}"))
            .collect::<Vec<_>>()
            .join(",");
        let start = Instant::now();
        let py = Command::new("python3")
            .args(["scripts/scipy_baseline.py"])
            .arg(&plain)
            .args(["--thresholds", &spec, "--max-frames", &k.to_string()])
            .output();
        let Ok(py) = py.map(|o| (o.status.success(), o)).and_then(|(ok, o)| {
            if ok {
                Ok(o)
            } else {
                Err(std::io::Error::other(
                    String::from_utf8_lossy(&o.stderr).into_owned(),
                ))
            }
        }) else {
            eprintln!("scipy baseline did not run for {name} (numpy/scipy installed? `pip install numpy scipy`)");
            continue;
        };
        let t_py = start.elapsed().as_secs_f64();
        let opts = AnalyzeOptions {
            inputs: vec![plain.clone()],
            out: work.join("out-scipy-check"),
            thresholds: Some(parse_thresholds(&spec).unwrap()),
            max_frames: Some(k),
            critical: None,
            cache: false,
            figures: false,
            fit: None,
            ..Default::default()
        };
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap();
        let (t_ours, outcome) = best_of(3, || pool.install(|| analyze(&opts, &Quiet).unwrap()));
        let m = outcome.groups[0].means();
        let text = String::from_utf8_lossy(&py.stdout);
        for (row, line) in text.lines().skip(1).enumerate() {
            let v: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
            let ours = [
                m.p_s[row],
                m.r_x[row],
                m.r_y[row],
                m.r_both[row],
                m.p_inf[row],
                m.p_max[row],
                m.chi[row],
            ];
            for (c, (&a, &b)) in ours.iter().zip(&v[2..]).enumerate() {
                assert!(
                    (a - b).abs() <= 1e-12 * a.abs().max(1.0),
                    "{name}: threshold {row}, column {c}: ours {a}, scipy {b}"
                );
            }
        }
        scipy_rows.push(format!(
            "| {name} | {k} | {} | {t_py:.2} | {t_ours:.4} | {:.0}x | identical |",
            grid.len(),
            t_py / t_ours
        ));
    }
    println!(
        "\n| run | frames | thresholds | scipy (s) | ours 1 thread (s) | speed-up | numbers |"
    );
    println!("|---|---|---|---|---|---|---|");
    for r in scipy_rows {
        println!("{r}");
    }
}

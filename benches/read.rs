//! Reading alone (issue 10 D): how fast the reader layer turns dumps into frames, beside
//! `wc -l`, `gzip -dc | wc -l` and `zstd -dc | wc -l` on the same files, in one run.
//! Three passes per run directory, best of 3 wall seconds each:
//! - **raw**: the dump readers only (frame headers, row counting, decompression), serial;
//! - **frames, 1 / 2 threads**: raw frames assembled into [`Frame`]s (rows scanned,
//!   ids checked and matched, boxes checked), as every analysis receives them, with no
//!   analysis after it. The analyzer's whole sweep is `benches/analyze.rs` and
//!   `scripts/bench_read.sh`.
//!
//! `cargo bench --bench read -- RUN_DIR...` (default: every run directory below
//! target/bench-work, e.g. `WORK/n16384/{plain,gz,zst}` as `scripts/bench_read_data.py`
//! cuts them from campaign runs). Prints a Markdown table.

use shearperc::error::Result;
use shearperc::frame::pass::{run_analysis, FrameAnalysis, PassOptions, RunAnalysis};
use shearperc::frame::Frame;
use shearperc::frame::Truncation;
use shearperc::read::dump::{discover, Run};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

fn best_of(reps: usize, mut f: impl FnMut()) -> f64 {
    (0..reps)
        .map(|_| {
            let t = Instant::now();
            f();
            t.elapsed().as_secs_f64()
        })
        .fold(f64::INFINITY, f64::min)
}

/// Contacts per frame: the cheapest analysis that still needs every frame assembled.
struct Contacts;
impl FrameAnalysis for Contacts {
    type Output = usize;
    fn analyze(&self, frame: &Frame) -> Result<usize> {
        Ok(frame.contacts.len())
    }
}

struct Count(usize, usize);
impl RunAnalysis for Count {
    type PerFrame = Contacts;
    type Output = (usize, usize);
    fn prepare(&mut self) -> Contacts {
        Contacts
    }
    fn accumulate(&mut self, _: i64, contacts: usize) {
        self.0 += 1;
        self.1 += contacts;
    }
    fn conclude(self, _: Vec<Truncation>) -> Result<(usize, usize)> {
        Ok((self.0, self.1))
    }
}

/// (frames, contacts) of `run`, assembled on a pool of `threads`.
fn frames(run: &Run, threads: usize) -> (usize, usize) {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("a thread pool");
    pool.install(|| {
        let options = PassOptions {
            batch: 4 * threads,
            ..PassOptions::default()
        };
        run_analysis(run.frames(None).expect("dumps open"), &options, Count(0, 0))
            .expect("the run reads")
    })
}

/// Raw frames only, serial.
fn raw(run: &Run) -> usize {
    let mut f = run.frames(None).expect("dumps open");
    let mut n = 0;
    while f.next_raw().expect("the run reads").is_some() {
        n += 1;
    }
    n
}

fn main() {
    let mut dirs: Vec<PathBuf> = std::env::args()
        .skip(1)
        .filter(|a| !a.starts_with("--"))
        .map(PathBuf::from)
        .collect();
    if dirs.is_empty() {
        dirs.push(PathBuf::from("target/bench-work"));
    }
    let runs = match discover(&dirs) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("{e}\n(`scripts/bench_read_data.py` cuts benchmark runs from campaign runs)");
            std::process::exit(2);
        }
    };
    println!("| run | MB | frames | contacts | reference (s) | raw (s) | frames 1 thr (s) | MB/s | contacts/s | frames 2 thr (s) | MB/s | ratio raw / ref | ratio 1 thr / ref | ratio 2 thr / ref |");
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    for run in &runs {
        let (a, p) = (run.atoms.display(), run.pairs.display());
        let mb = [&run.atoms, &run.pairs]
            .iter()
            .map(|f| std::fs::metadata(f).map_or(0, |m| m.len()))
            .sum::<u64>() as f64
            / 1e6;
        let reference = match run.atoms.extension().and_then(|e| e.to_str()) {
            Some("gz") => format!("gzip -dc '{a}' '{p}' | wc -l > /dev/null"),
            Some("zst") => format!("zstd -q -dc '{a}' '{p}' | wc -l > /dev/null"),
            _ => format!("wc -l '{a}' '{p}' > /dev/null"),
        };
        let t_ref = best_of(3, || {
            let ok = Command::new("sh")
                .arg("-c")
                .arg(&reference)
                .status()
                .is_ok_and(|s| s.success());
            assert!(ok, "{reference} failed");
        });
        let t_raw = best_of(3, || {
            raw(run);
        });
        let mut counted = (0, 0);
        let t1 = best_of(3, || counted = frames(run, 1));
        let t2 = best_of(3, || {
            frames(run, 2);
        });
        let (n_frames, contacts) = counted;
        println!(
            "| {} | {mb:.1} | {n_frames} | {contacts} | {t_ref:.3} | {t_raw:.3} | {t1:.3} | {:.0} | {:.2e} | {t2:.3} | {:.0} | {:.1} | {:.1} | {:.1} |",
            name(&run.dir),
            mb / t1,
            contacts as f64 / t1,
            mb / t2,
            t_raw / t_ref,
            t1 / t_ref,
            t2 / t_ref
        );
    }
}

/// The last two components of a run directory (e.g. `n16384/zst`).
fn name(dir: &Path) -> String {
    let parts: Vec<_> = dir.iter().map(|s| s.to_string_lossy()).collect();
    parts[parts.len().saturating_sub(2)..].join("/")
}

//! Mutation fuzzing of partial results (issue 28), beside the dump fuzz: one N = 256
//! partial of a real LAMMPS run (data_small) is damaged — bytes flipped, cut, appended;
//! datasets and attributes edited by libhdf5 (the seal then no longer matches); datasets
//! and attributes edited and re-sealed (so only the validation stands between them and
//! the merge) — and each case is merged by `shearperc-analyze` and checked by `shearperc
//! prune --dry-run` in a child process with a time limit. A case fails when a child dies
//! of a signal, panics, hangs, or exits 0 with a curves.csv that differs from the
//! undamaged file's; a refusal must name the partial. The one exception: a re-sealed
//! edit to values that a valid partial could hold (a reversed array within every bound,
//! an emptied run_json: a run without one) is another valid partial, which no check can
//! tell from the original; such cases must only be survived, and are counted apart.
//!
//! `cargo test` runs a fixed sample of cases (a few seconds). The long run:
//! `SHEARPERC_FUZZ_SECONDS=1800 [SHEARPERC_FUZZ_SEED=N] cargo test --release --test
//! partial_fuzz -- --ignored --nocapture` prints a table of outcomes per mutation kind
//! (SHEARPERC_FUZZ_BINARIES=DIR fuzzes the binaries in DIR, e.g. a frozen copy or an
//! older build, with SHEARPERC_FUZZ_RAW_ONLY=1 for one that writes unsealed partials).

use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

const GRID: &str = "lin:0.005:0.03:32";
/// A child slower than this hangs (the undamaged merge takes ~0.1 s).
const CHILD_LIMIT: Duration = Duration::from_secs(30);

fn data_small(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("data_small")
        .join(name)
}

/// What a child process did.
#[derive(Debug)]
enum Exit {
    Code(i32, String),
    Signal(i32, String),
    Hang,
}

fn child(bin: &str, args: &[&std::ffi::OsStr]) -> Exit {
    use std::os::unix::process::ExitStatusExt;
    let mut child = Command::new(bin)
        .args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let start = Instant::now();
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            let mut stderr = String::new();
            use std::io::Read;
            child
                .stderr
                .take()
                .unwrap()
                .read_to_string(&mut stderr)
                .unwrap();
            return match status.code() {
                Some(c) => Exit::Code(c, stderr),
                None => Exit::Signal(status.signal().unwrap_or(0), stderr),
            };
        }
        if start.elapsed() > CHILD_LIMIT {
            let _ = child.kill();
            let _ = child.wait();
            return Exit::Hang;
        }
        std::thread::sleep(Duration::from_millis(3));
    }
}

/// The mutation kinds.
const KINDS: [&str; 7] = [
    "byte flip",
    "truncation",
    "append",
    "dataset edit (unsealed)",
    "attribute edit (unsealed)",
    "dataset edit (re-sealed)",
    "attribute edit (re-sealed)",
];

/// Datasets of the partial with their element type, for the edits.
const DATASETS: &[(&str, char)] = &[
    ("thresholds", 'f'),
    ("timesteps", 'i'),
    ("first_spanning_force", 'f'),
    ("first_spanning_kept_fraction", 'f'),
    ("bonds", 'u'),
    ("mean_force", 'f'),
    ("size_histogram", 'f'),
    ("frames/wrap_x", 'b'),
    ("frames/wrap_y", 'b'),
    ("frames/wrap_both", 'b'),
    ("frames/largest", 'u'),
    ("frames/largest_wrap", 'u'),
    ("frames/chi_sum", 'f'),
    ("frames/chi_ns_sum", 'f'),
    ("pair_counts/r_edges", 'f'),
    ("pair_counts/pairs", 'f'),
    ("pair_counts/connected", 'f'),
    ("first_frame/cell", 'f'),
    ("first_frame/ids", 'U'),
    ("first_frame/positions", 'f'),
    ("first_frame/radii", 'f'),
    ("first_frame/contact_nodes", 'u'),
    ("first_frame/contact_forces", 'f'),
];

const ABSURD_F: &[f64] = &[
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    -1.0,
    1e300,
    -0.0,
    4.0e9,
];
const ABSURD_U: &[u64] = &[u32::MAX as u64, 257, 1 << 40, 2];

/// Edit one dataset: a new shape (shorter, longer, another rank), absurd values, or
/// the order reversed. Returns the description and whether the edit must be refused:
/// a new shape always; new values may happen to be ones a valid partial could hold (a
/// re-sealed partial with plausible other numbers is another valid partial, which no
/// check can tell from the original), so those need only be survived.
fn edit_dataset(path: &Path, rng: &mut Pcg64) -> (String, bool) {
    let (name, ty) = DATASETS[rng.random_range(0..DATASETS.len())];
    let f = hdf5::File::open_rw(path).unwrap();
    let Ok(ds) = f.dataset(name) else {
        return (format!("{name}: absent"), true);
    };
    let shape = ds.shape();
    let n: usize = shape.iter().product();
    let how = rng.random_range(0..4);
    let new_shape: Vec<usize> = match how {
        0 => shape.iter().map(|&s| s.saturating_sub(1 + s / 2)).collect(),
        1 => shape
            .iter()
            .map(|&s| s + 1 + rng.random_range(0..3))
            .collect(),
        2 => vec![n + 1],
        _ => shape.clone(),
    };
    let m: usize = new_shape.iter().product();
    let what = format!("{name}: shape {shape:?} -> {new_shape:?}, edit {how}");
    f.unlink(name).unwrap();
    macro_rules! put {
        ($t:ty, $vals:expr) => {{
            let arr = ndarray::ArrayD::from_shape_vec(new_shape.clone(), $vals).unwrap();
            f.new_dataset_builder()
                .with_data(&arr)
                .create(name)
                .unwrap();
        }};
    }
    match ty {
        'f' => {
            let old: Vec<f64> = ds.read_raw().unwrap();
            let mut v: Vec<f64> = (0..m).map(|i| old.get(i).copied().unwrap_or(1.0)).collect();
            if how == 3 && m > 0 {
                if rng.random_bool(0.5) {
                    v.reverse();
                    // a constant array reversed is itself: make it plainly wrong
                    if v.windows(2).all(|w| w[0] == w[1]) {
                        v[0] = f64::NAN;
                    }
                } else {
                    let k = rng.random_range(0..m);
                    v[k] = ABSURD_F[rng.random_range(0..ABSURD_F.len())];
                }
            }
            put!(f64, v)
        }
        'i' => {
            let old: Vec<i64> = ds.read_raw().unwrap();
            let mut v: Vec<i64> = (0..m).map(|i| old.get(i).copied().unwrap_or(0)).collect();
            if how == 3 && m > 1 {
                v.reverse();
            }
            put!(i64, v)
        }
        'U' => {
            let old: Vec<u64> = ds.read_raw().unwrap();
            put!(
                u64,
                (0..m).map(|i| old.get(i).copied().unwrap_or(0)).collect()
            )
        }
        'b' => {
            let old: Vec<u8> = ds.read_raw().unwrap();
            let mut v: Vec<u8> = (0..m).map(|i| old.get(i).copied().unwrap_or(0)).collect();
            if how == 3 && m > 0 {
                v[rng.random_range(0..m)] = 2 + rng.random_range(0..250u8);
            }
            put!(u8, v)
        }
        _ => {
            let old: Vec<u32> = ds.read_raw().unwrap();
            let mut v: Vec<u32> = (0..m).map(|i| old.get(i).copied().unwrap_or(0)).collect();
            if how == 3 && m > 0 {
                let k = rng.random_range(0..m);
                v[k] = ABSURD_U[rng.random_range(0..ABSURD_U.len())] as u32;
                if v[k] == 2 {
                    v[k] = u32::MAX;
                }
            }
            put!(u32, v)
        }
    }
    f.close().unwrap();
    (what, new_shape != shape)
}

/// Edit one root attribute to garbage of its kind (text cut or replaced, numbers
/// absurd, the `complete` mark cleared). Returns the description and whether the edit
/// must be refused: all but the paths as given (`run`, `atoms`, `pairs`), which do not
/// enter the numbers, and an emptied `run_json` (a partial of dumps without run.json).
fn edit_attribute(path: &Path, rng: &mut Pcg64) -> (String, bool) {
    use hdf5::types::VarLenUnicode;
    let f = hdf5::File::open_rw(path).unwrap();
    let strings = [
        "schema",
        "options",
        "identity",
        "truncations",
        "run_json",
        "run",
        "atoms",
        "pairs",
    ];
    let what;
    let strict;
    if rng.random_bool(0.7) {
        let name = strings[rng.random_range(0..strings.len())];
        let old = f
            .attr(name)
            .unwrap()
            .read_scalar::<VarLenUnicode>()
            .unwrap()
            .as_str()
            .to_string();
        let new = match rng.random_range(0..3) {
            0 => old[..old.len() / 2].to_string(),
            1 => String::new(),
            _ => old.replace(':', ";"),
        };
        what = format!("{name}: {} -> {} bytes", old.len(), new.len());
        strict =
            !(["run", "atoms", "pairs"].contains(&name) || (name == "run_json" && new.is_empty()));
        f.delete_attr(name).unwrap();
        let v: VarLenUnicode = new.parse().unwrap();
        f.new_attr::<VarLenUnicode>()
            .create(name)
            .unwrap()
            .write_scalar(&v)
            .unwrap();
    } else {
        let (name, v) = match rng.random_range(0..4) {
            0 => ("n_particles", 0u64),
            1 => ("n_particles", 1u64 << 63),
            2 => ("schema_version", 99),
            _ => ("complete", 0),
        };
        what = format!("{name} = {v}");
        strict = true;
        f.delete_attr(name).unwrap();
        match name {
            "n_particles" => f
                .new_attr::<u64>()
                .create(name)
                .unwrap()
                .write_scalar(&v)
                .unwrap(),
            "schema_version" => f
                .new_attr::<u32>()
                .create(name)
                .unwrap()
                .write_scalar(&(v as u32))
                .unwrap(),
            _ => f
                .new_attr::<u8>()
                .create(name)
                .unwrap()
                .write_scalar(&(v as u8))
                .unwrap(),
        }
    }
    f.close().unwrap();
    (what, strict)
}

/// Make case `kind` from the good file into `path`; returns a description and whether
/// the case must be refused (or leave the numbers as they were).
fn mutate(good: &[u8], path: &Path, kind: usize, rng: &mut Pcg64) -> (String, bool) {
    match kind {
        0 => {
            let mut b = good.to_vec();
            let at = rng.random_range(0..b.len());
            let x = rng.random_range(1..=255u8);
            b[at] ^= x;
            std::fs::write(path, b).unwrap();
            (format!("byte {at} ^= {x:#04x}"), true)
        }
        1 => {
            let len = rng.random_range(0..good.len());
            std::fs::write(path, &good[..len]).unwrap();
            (format!("cut to {len} of {} bytes", good.len()), true)
        }
        2 => {
            let mut b = good.to_vec();
            let extra: Vec<u8> = (0..rng.random_range(1..600))
                .map(|_| rng.random())
                .collect();
            b.extend_from_slice(&extra);
            std::fs::write(path, b).unwrap();
            (format!("{} bytes appended", extra.len()), true)
        }
        3 | 5 => {
            std::fs::write(path, good).unwrap();
            let (what, strict) = edit_dataset(path, rng);
            if kind == 5 {
                shearperc::output::seal::seal(path).unwrap();
                return (what, strict);
            }
            // not re-sealed: the seal no longer matches, so it must be refused
            (what, true)
        }
        _ => {
            std::fs::write(path, good).unwrap();
            let (what, strict) = edit_attribute(path, rng);
            if kind == 6 {
                shearperc::output::seal::seal(path).unwrap();
                return (what, strict);
            }
            (what, true)
        }
    }
}

#[derive(Default, Clone)]
struct Tally {
    cases: u64,
    refused: u64,
    identical: u64,
    /// Exit 0 with other numbers, for a re-sealed edit to values a valid partial holds.
    plausible: u64,
    failures: Vec<String>,
}

/// Fuzz for `cases` cases or `seconds`, whichever ends first; returns the tallies.
fn fuzz(seed: u64, cases: u64, seconds: f64) -> Vec<Tally> {
    // SHEARPERC_FUZZ_BINARIES=DIR: fuzz the binaries in DIR instead (a frozen copy for
    // a long run, or an older build for a before/after table); SHEARPERC_FUZZ_RAW_ONLY:
    // only the raw kinds (a build that writes unsealed partials cannot be re-sealed)
    let other = std::env::var("SHEARPERC_FUZZ_BINARIES").ok();
    let bin = |name: &str, built: &'static str| -> String {
        other
            .as_ref()
            .map_or(built.to_string(), |d| format!("{d}/{name}"))
    };
    let analyze = &bin("shearperc-analyze", env!("CARGO_BIN_EXE_shearperc-analyze"));
    let shearperc = &bin("shearperc", env!("CARGO_BIN_EXE_shearperc"));
    let kinds = if std::env::var_os("SHEARPERC_FUZZ_RAW_ONLY").is_some() {
        5
    } else {
        KINDS.len()
    };
    let tmp = tempfile::tempdir().unwrap();
    let run = tmp.path().join("run");
    std::fs::create_dir_all(&run).unwrap();
    for e in std::fs::read_dir(data_small("N256_rate1e-4")).unwrap() {
        let p = e.unwrap().path();
        std::fs::copy(&p, run.join(p.file_name().unwrap())).unwrap();
    }
    let good_path = tmp.path().join("good.partial.h5");
    let o = Command::new(analyze)
        .args([
            run.as_os_str(),
            "--thresholds".as_ref(),
            GRID.as_ref(),
            "--partial".as_ref(),
        ])
        .arg(&good_path)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let good = std::fs::read(&good_path).unwrap();
    let reference = tmp.path().join("reference");
    let merge = |input: &Path, out: &Path| {
        child(
            analyze,
            &[
                input.as_os_str(),
                "--out".as_ref(),
                out.as_os_str(),
                "--no-figures".as_ref(),
                "--no-cache".as_ref(),
                "--quiet".as_ref(),
            ],
        )
    };
    assert!(matches!(merge(&good_path, &reference), Exit::Code(0, _)));
    let reference_curves = std::fs::read(reference.join("curves.csv")).unwrap();

    let mut rng = Pcg64::seed_from_u64(seed);
    let mut tallies = vec![Tally::default(); KINDS.len()];
    let start = Instant::now();
    let case_dir = tmp.path().join("case");
    for i in 0..cases {
        if start.elapsed().as_secs_f64() > seconds {
            break;
        }
        let _ = std::fs::remove_dir_all(&case_dir);
        std::fs::create_dir_all(&case_dir).unwrap();
        let path = case_dir.join("x.partial.h5");
        let kind = (i % kinds as u64) as usize;
        let (what, strict) = mutate(&good, &path, kind, &mut rng);
        let t = &mut tallies[kind];
        t.cases += 1;
        let out = case_dir.join("out");
        let mut fail = |why: String| {
            t.failures
                .push(format!("case {i} ({}: {what}): {why}", KINDS[kind]))
        };
        let merged = merge(&path, &out);
        match &merged {
            Exit::Signal(s, e) => fail(format!("merge killed by signal {s}: {e}")),
            Exit::Hang => fail("merge hung".into()),
            Exit::Code(0, _) => match std::fs::read(out.join("curves.csv")) {
                Ok(c) if c == reference_curves => {}
                _ if !strict => {}
                _ => fail("merge exited 0 with other curves".into()),
            },
            Exit::Code(c, e) if e.contains("panicked") || *c == 101 => {
                fail(format!("merge panicked: {e}"))
            }
            Exit::Code(_, e) if !e.contains("x.partial.h5") => {
                fail(format!("refusal names no file: {e}"))
            }
            Exit::Code(_, _) => {}
        }
        let pruned = child(
            shearperc,
            &[
                "prune".as_ref(),
                run.as_os_str(),
                "--partials".as_ref(),
                path.as_os_str(),
                "--dry-run".as_ref(),
            ],
        );
        match &pruned {
            Exit::Signal(s, e) => fail(format!("prune killed by signal {s}: {e}")),
            Exit::Hang => fail("prune hung".into()),
            Exit::Code(c, e) if e.contains("panicked") || *c == 101 => {
                fail(format!("prune panicked: {e}"))
            }
            _ => {}
        }
        match merged {
            Exit::Code(0, _) => {
                if std::fs::read(out.join("curves.csv")).is_ok_and(|c| c == reference_curves) {
                    t.identical += 1
                } else {
                    t.plausible += 1
                }
            }
            Exit::Code(_, _) => t.refused += 1,
            _ => {}
        }
    }
    tallies
}

fn report(tallies: &[Tally]) -> String {
    let mut s = String::from(
        "| mutation | cases | refused | exit 0, identical | exit 0, other numbers (re-sealed plausible values) | failures |\n|---|---|---|---|---|---|\n",
    );
    for (k, t) in KINDS.iter().zip(tallies) {
        s.push_str(&format!(
            "| {k} | {} | {} | {} | {} | {} |\n",
            t.cases,
            t.refused,
            t.identical,
            t.plausible,
            t.failures.len()
        ));
    }
    for t in tallies {
        for f in t.failures.iter().take(5) {
            s.push_str(&format!("FAIL {f}\n"));
        }
    }
    s
}

#[test]
fn damaged_partials_are_refused_or_harmless() {
    let tallies = fuzz(28, 140, f64::INFINITY);
    let text = report(&tallies);
    println!("{text}");
    assert!(tallies.iter().all(|t| t.failures.is_empty()), "{text}");
    // every raw damage (flips, cuts, appends, libhdf5 edits without a new seal) is seen
    for t in &tallies[..5] {
        assert_eq!(t.refused + t.identical, t.cases);
    }
    assert!(tallies[0].refused >= 19, "{text}");
}

#[test]
#[ignore = "the long fuzz: SHEARPERC_FUZZ_SECONDS (default 60) and SHEARPERC_FUZZ_SEED"]
fn long_fuzz() {
    let seconds: f64 = std::env::var("SHEARPERC_FUZZ_SECONDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(60.0);
    let seed: u64 = std::env::var("SHEARPERC_FUZZ_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| std::process::id() as u64);
    let start = Instant::now();
    let tallies = fuzz(seed, u64::MAX, seconds);
    let text = report(&tallies);
    println!(
        "partial fuzz, seed {seed}, {:.0} s:\n{text}",
        start.elapsed().as_secs_f64()
    );
    assert!(tallies.iter().all(|t| t.failures.is_empty()), "{text}");
}

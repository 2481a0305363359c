//! Bad input gets a clear error naming the file, the line and what was expected,
//! and a failed analysis leaves no output that looks complete (issue 3, item 6).

mod common;

use shearperc::analyze::{analyze, AnalyzeOptions, Quiet};
use shearperc::read::dump::writer::{frame_text, write_run, WriteOptions};
use shearperc::read::lattice::{lattice_frames, LatticeKind};
use std::path::{Path, PathBuf};

/// A run with two good frames in plain text; returns (dir, atoms text, pairs text).
fn good_run(root: &Path, name: &str) -> (PathBuf, String, String) {
    let frames = lattice_frames(LatticeKind::Square, 4, 2, 1);
    let dir = root.join(name);
    write_run(
        &dir,
        &frames,
        &WriteOptions::default(),
        serde_json::json!({"n_particles": 16}),
    )
    .unwrap();
    let atoms = std::fs::read_to_string(dir.join("atoms.dump")).unwrap();
    let pairs = std::fs::read_to_string(dir.join("pairs.dump")).unwrap();
    (dir, atoms, pairs)
}

fn options(dir: &Path, out: &Path) -> AnalyzeOptions {
    AnalyzeOptions {
        inputs: vec![dir.to_path_buf()],
        out: out.to_path_buf(),
        thresholds: Some(vec![0.25, 0.5, 0.75]),
        ..AnalyzeOptions::default()
    }
}

fn run_analysis(dir: &Path, out: &Path) -> Result<shearperc::analyze::AnalyzeOutcome, String> {
    analyze(&options(dir, out), &Quiet).map_err(|e| e.to_string())
}

/// Run on a broken copy; the error must contain every fragment, and no output file
/// may exist afterwards.
fn expect_error(name: &str, file: &str, edit: impl Fn(&str) -> String, fragments: &[&str]) {
    let root = tempfile::tempdir().unwrap();
    let (dir, atoms, pairs) = good_run(root.path(), name);
    let original = if file == "atoms.dump" { atoms } else { pairs };
    std::fs::write(dir.join(file), edit(&original)).unwrap();
    let out = root.path().join("out");
    let err = run_analysis(&dir, &out).expect_err(&format!("{name}: analysis should fail"));
    for f in fragments {
        assert!(err.contains(f), "{name}: error '{err}' lacks '{f}'");
    }
    for product in ["curves.csv", "results.h5", "summary.json"] {
        assert!(
            !out.join(product).exists(),
            "{name}: {product} left behind after a failure"
        );
    }
    if out.exists() {
        let leftovers: Vec<_> = std::fs::read_dir(&out).unwrap().collect();
        assert!(
            leftovers.is_empty(),
            "{name}: partial files left: {leftovers:?}"
        );
    }
}

/// Line number (1-based) of the first line of `text` containing `needle`, after `skip` lines.
fn line_of(text: &str, needle: &str, skip: usize) -> usize {
    text.lines()
        .enumerate()
        .skip(skip)
        .find(|(_, l)| l.contains(needle))
        .map(|(k, _)| k + 1)
        .unwrap()
}

#[test]
fn unknown_columns_are_named() {
    expect_error(
        "atoms-no-x",
        "atoms.dump",
        |t| t.replace("ITEM: ATOMS id type x y", "ITEM: ATOMS id type px py"),
        &["atoms.dump:9:", "no positions", "px py"],
    );
    expect_error(
        "pairs-no-force",
        "pairs.dump",
        |t| t.replace("c_pl[2]", "c_pl[9]"),
        &[
            "pairs.dump:9:",
            "no column 'c_pl[2]' for force",
            "--pair-columns",
        ],
    );
}

#[test]
fn pair_id_absent_from_atoms() {
    let root = tempfile::tempdir().unwrap();
    let (_, _, pairs) = good_run(root.path(), "probe");
    let line = line_of(&pairs, "ENTRIES c_prl", 0) + 1;
    let first_row = pairs.lines().nth(line - 1).unwrap().to_string();
    let bad_row = format!("99{}", &first_row[first_row.find(' ').unwrap()..]);
    expect_error(
        "absent-id",
        "pairs.dump",
        move |t| t.replacen(&first_row, &bad_row, 1),
        &[
            &format!("pairs.dump:{line}:"),
            "atom id 99 is not in the atoms dump",
        ],
    );
}

#[test]
fn non_periodic_and_3d_boxes() {
    expect_error(
        "fixed-y",
        "atoms.dump",
        |t| t.replacen("pp pp pp", "pp fm pp", 1),
        &["atoms.dump:5:", "not periodic along y", "'fm'"],
    );
    expect_error(
        "3d-tilt",
        "atoms.dump",
        |t| t.replacen("-0.5 0.5 0\n", "-0.5 0.5 0.3\n", 1),
        &["atoms.dump:5:", "3D"],
    );
    expect_error(
        "nan-box",
        "atoms.dump",
        |t| t.replacen("0.0 4.0 0.0\n", "0.0 4.0 nan\n", 1),
        &["atoms.dump:6:", "finite numbers"],
    );
}

#[test]
fn nan_forces() {
    let root = tempfile::tempdir().unwrap();
    let (_, _, pairs) = good_run(root.path(), "probe");
    let line = line_of(&pairs, "ITEM: ENTRIES", 0) + 3;
    let row = pairs.lines().nth(line - 1).unwrap().to_string();
    let cut = row.rfind(' ').unwrap();
    let bad = format!("{} nan", &row[..cut]);
    expect_error(
        "nan",
        "pairs.dump",
        move |t| t.replacen(&row, &bad, 1),
        &[
            &format!("pairs.dump:{line}:"),
            "force is 'NaN', expected a finite number",
        ],
    );
}

#[test]
fn mismatched_timesteps() {
    expect_error(
        "timesteps",
        "pairs.dump",
        |t| t.replacen("ITEM: TIMESTEP\n100\n", "ITEM: TIMESTEP\n150\n", 1),
        &[
            "frames do not match",
            "atoms.dump:",
            "timestep 100",
            "timestep 150",
        ],
    );
}

#[test]
fn corrupt_gzip_and_empty_files() {
    let root = tempfile::tempdir().unwrap();
    let frames = lattice_frames(LatticeKind::Square, 8, 40, 1);
    let dir = root.path().join("gz");
    write_run(
        &dir,
        &frames,
        &WriteOptions {
            gzip: true,
            ..Default::default()
        },
        serde_json::json!({}),
    )
    .unwrap();
    let path = dir.join("atoms.dump.gz");
    let mut bytes = std::fs::read(&path).unwrap();
    let mid = bytes.len() / 2;
    for b in &mut bytes[mid..mid + 64] {
        *b ^= 0x5a;
    }
    std::fs::write(&path, bytes).unwrap();
    let err = run_analysis(&dir, &root.path().join("out-gz")).unwrap_err();
    assert!(
        err.contains("atoms.dump.gz") && err.contains("gzip"),
        "{err}"
    );

    expect_error(
        "empty",
        "atoms.dump",
        |_| String::new(),
        &["atoms.dump", "empty file"],
    );
}

#[test]
fn truncated_last_frame_is_dropped_with_a_warning_in_summary() {
    let root = tempfile::tempdir().unwrap();
    let (dir, atoms, _) = good_run(root.path(), "trunc");
    std::fs::write(dir.join("atoms.dump"), &atoms[..atoms.len() - 10]).unwrap();
    let out = root.path().join("out");
    // a frame cut short makes the run incomplete: the analysis fails, and its
    // summary.json says so
    let err = run_analysis(&dir, &out).unwrap_err();
    assert!(
        err.contains("1 of 1 runs are incomplete") && err.contains("--allow-incomplete"),
        "{err}"
    );
    let summary = read_summary(&out);
    assert_eq!(summary["complete"], false);
    assert_eq!(summary["incomplete_runs"][0]["truncated_frames"], 1);
    assert_eq!(summary["incomplete_runs"][0]["frames"], 1);
    let outcome = analyze(
        &AnalyzeOptions {
            allow_incomplete: true,
            ..options(&dir, &out)
        },
        &Quiet,
    )
    .unwrap();
    assert_eq!(outcome.runs[0].frames.len(), 1);
    let summary = read_summary(&out);
    assert_eq!(summary["complete"], false);
    assert_eq!(summary["allow_incomplete"], true);
    let w = summary["warnings"][0].as_str().unwrap();
    assert!(
        w.contains("atoms.dump:26:")
            && w.contains("15 of 16 rows")
            && w.contains("truncated")
            && w.contains("timestep 100"),
        "{w}"
    );
    assert_eq!(summary["runs"][0]["truncations"][0]["timestep"], 100);
}

fn read_summary(out: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap()
}

/// Runs with fewer frames than run.json plans, or without the DONE marker run.json
/// names, are listed as incomplete and fail the analysis (CLI: non-zero exit) unless
/// `--allow-incomplete`; a complete run with DONE gives `"complete": true` (issue 13).
#[test]
fn runs_short_of_their_plan_or_without_done_are_incomplete() {
    let root = tempfile::tempdir().unwrap();
    let (dir, _, _) = good_run(root.path(), "short");
    let plan = |configs: u64| {
        std::fs::write(
            dir.join("run.json"),
            format!(
                r#"{{"n_particles": 16, "configs": {configs}, "files": {{"done": "DONE"}},
                "columns": {{"pairs": {{"id1": "c_prl[1]", "id2": "c_prl[2]", "force": "c_pl[2]"}}}}}}"#
            ),
        )
        .unwrap()
    };
    let cli = |out: &str, extra: &[&str]| {
        common::analyzer()
            .arg(&dir)
            .args(["--thresholds", "0.25,0.5,0.75", "--no-figures", "--out"])
            .arg(root.path().join(out))
            .args(extra)
            .output()
            .unwrap()
    };
    // every planned frame and DONE: complete
    plan(2);
    std::fs::write(dir.join("DONE"), "").unwrap();
    let ok = cli("o1", &[]);
    assert!(
        ok.status.success(),
        "{}",
        String::from_utf8_lossy(&ok.stderr)
    );
    assert_eq!(read_summary(&root.path().join("o1"))["complete"], true);
    // more frames planned than written
    plan(5);
    let short = cli("o2", &[]);
    let stderr = String::from_utf8_lossy(&short.stderr);
    assert_eq!(short.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("2 frames of the 5 that run.json plans"),
        "{stderr}"
    );
    let summary = read_summary(&root.path().join("o2"));
    assert_eq!(summary["complete"], false);
    assert_eq!(summary["incomplete_runs"][0]["frames"], 2);
    assert_eq!(summary["incomplete_runs"][0]["planned_frames"], 5);
    // all frames, no DONE
    plan(2);
    std::fs::remove_file(dir.join("DONE")).unwrap();
    let undone = cli("o3", &[]);
    let stderr = String::from_utf8_lossy(&undone.stderr);
    assert!(
        !undone.status.success() && stderr.contains("no DONE"),
        "{stderr}"
    );
    assert_eq!(
        read_summary(&root.path().join("o3"))["incomplete_runs"][0]["done"],
        false
    );
    let allowed = cli("o4", &["--allow-incomplete"]);
    assert!(allowed.status.success());
    let summary = read_summary(&root.path().join("o4"));
    assert_eq!(summary["complete"], false);
    assert_eq!(summary["runs"][0]["done"], false);
}

#[test]
fn missing_partner_dump_and_non_increasing_timesteps() {
    let root = tempfile::tempdir().unwrap();
    let (dir, _, _) = good_run(root.path(), "lonely");
    std::fs::remove_file(dir.join("pairs.dump")).unwrap();
    let err = run_analysis(&dir, &root.path().join("o")).unwrap_err();
    assert!(err.contains("no pairs.dump"), "{err}");

    let frames = lattice_frames(LatticeKind::Square, 4, 1, 1);
    let (a, p) = frame_text(&frames[0], &WriteOptions::default());
    let dir = root.path().join("twice");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("atoms.dump"), format!("{a}{a}")).unwrap();
    std::fs::write(dir.join("pairs.dump"), format!("{p}{p}")).unwrap();
    std::fs::write(
        dir.join("run.json"),
        r#"{"columns": {"pairs": {"id1": "c_prl[1]", "id2": "c_prl[2]", "force": "c_pl[2]"}}}"#,
    )
    .unwrap();
    let err = run_analysis(&dir, &root.path().join("o2")).unwrap_err();
    // 4x4 lattice: 9 header lines + 16 rows, so the second frame starts at line 26.
    assert!(
        err.contains("does not increase") && err.contains("atoms.dump:26:"),
        "{err}"
    );
}

#[test]
fn cli_reports_errors_and_exits_nonzero() {
    let root = tempfile::tempdir().unwrap();
    let (dir, atoms, _) = good_run(root.path(), "cli");
    std::fs::write(
        dir.join("atoms.dump"),
        atoms.replacen(
            "ITEM: NUMBER OF ATOMS\n16",
            "ITEM: NUMBER OF ATOMS\nsixteen",
            1,
        ),
    )
    .unwrap();
    let out = common::analyzer()
        .arg(&dir)
        .arg("--out")
        .arg(root.path().join("o"))
        .output()
        .unwrap();
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("atoms.dump:4:")
            && stderr.contains("sixteen")
            && stderr.contains("row count"),
        "{stderr}"
    );
}

/// User errors print `error: ...` naming the file and exit 2, never a backtrace, even
/// with RUST_BACKTRACE=1 in the environment (issue 13).
#[test]
fn cli_errors_print_no_backtrace() {
    let root = tempfile::tempdir().unwrap();
    let (dir, atoms, _) = good_run(root.path(), "bt");
    std::fs::write(
        dir.join("atoms.dump"),
        atoms.replacen("ITEM: NUMBER OF ATOMS\n16", "ITEM: NUMBER OF ATOMS\nx", 1),
    )
    .unwrap();
    let missing = root.path().join("no-such-results.h5");
    let runs = [
        (
            env!("CARGO_BIN_EXE_shearperc-analyze"),
            vec![
                dir.clone().into_os_string(),
                "--out".into(),
                root.path().join("o").into_os_string(),
            ],
            "atoms.dump:4:",
        ),
        (
            env!("CARGO_BIN_EXE_shearperc"),
            vec!["fit".into(), missing.clone().into_os_string()],
            "no-such-results.h5",
        ),
    ];
    for (binary, args, names) in runs {
        let out = std::process::Command::new(binary)
            .args(&args)
            .env("RUST_BACKTRACE", "1")
            .env("RUST_LIB_BACKTRACE", "1")
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{binary}: {stderr}");
        assert!(
            stderr.starts_with("error: ") && stderr.contains(names),
            "{binary}: {stderr}"
        );
        assert!(
            !stderr.contains("backtrace") && !stderr.contains("Backtrace"),
            "{binary}: {stderr}"
        );
    }
}

/// Sizes from the command line are bounded before anything is allocated or spawned,
/// and negative thresholds are values, not flags (issue 13).
#[test]
fn cli_refuses_absurd_sizes() {
    let root = tempfile::tempdir().unwrap();
    let (dir, _, _) = good_run(root.path(), "sizes");
    let cases: [(&[&str], &str); 4] = [
        (&["--gr-bins", "0"], "--gr-bins 0"),
        (&["--threads", "100000"], "--threads 100000"),
        (&["--thresholds", "lin:0:1:1000000000"], "limit of 100000"),
        (&["--threshold-count", "0"], "--threshold-count 0"),
    ];
    for (flags, expected) in cases {
        let out = common::analyzer()
            .arg(&dir)
            .arg("--out")
            .arg(root.path().join("o"))
            .args(flags)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{flags:?}: {stderr}");
        assert!(stderr.contains(expected), "{flags:?}: {stderr}");
        assert!(!root.path().join("o").join("curves.csv").exists());
    }
    // `-5,-1` reaches the threshold parser (and passes it) instead of being a flag
    let out = common::analyzer()
        .arg(&dir)
        .arg("--out")
        .arg(root.path().join("neg"))
        .args(["--thresholds", "-5,-1", "--no-figures", "--no-critical"])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("unexpected argument"), "{stderr}");
}

/// Non-finite or overflowing positions and box bounds are file:line errors naming
/// the value, with or without the critical pass (issue 13: they used to panic in g(r),
/// or exit 0 with changed curves under --no-critical).
#[test]
fn non_finite_positions_and_boxes() {
    let root = tempfile::tempdir().unwrap();
    let (_, atoms, _) = good_run(root.path(), "probe");
    let line = line_of(&atoms, "ITEM: ATOMS", 0) + 2;
    let row = atoms.lines().nth(line - 1).unwrap().to_string();
    let fields: Vec<&str> = row.split(' ').collect();
    for value in ["nan", "inf", "3.1e400", "1e308"] {
        let mut bad = fields.clone();
        bad[2] = value;
        let bad = bad.join(" ");
        let row = row.clone();
        expect_error(
            value,
            "atoms.dump",
            move |t| t.replacen(&row, &bad, 1),
            &[&format!("atoms.dump:{line}:"), "position", value],
        );
    }
    let bounds = line_of(&atoms, "ITEM: BOX BOUNDS", 0) + 1;
    let xline = atoms.lines().nth(bounds - 1).unwrap().to_string();
    for bad in ["0 inf", "0 nan", "4 0", "-inf 4"] {
        let xline = xline.clone();
        let bad = bad.to_string();
        expect_error(
            &bad.clone(),
            "atoms.dump",
            move |t| t.replacen(&xline, &bad, 1),
            &[&format!("atoms.dump:{bounds}:"), "box"],
        );
    }
}

/// A re-analysis into an existing --out that fails after curves.csv (here: moving
/// results.h5 into place fails, because a directory now stands at its name) leaves
/// no summary.json claiming completeness beside the mix; one that succeeds lists
/// every file it vouches for with its size and hash (issue 13).
#[test]
fn a_failed_reanalysis_leaves_no_summary_beside_a_mix() {
    let root = tempfile::tempdir().unwrap();
    let (dir, _, _) = good_run(root.path(), "again");
    let out = root.path().join("out");
    run_analysis(&dir, &out).unwrap();
    let summary = read_summary(&out);
    assert_eq!(summary["complete"], true);
    let files = summary["files"].as_array().unwrap();
    assert!(!files.is_empty());
    for f in files {
        let path = out.join(f["path"].as_str().unwrap());
        let bytes = std::fs::read(&path).unwrap();
        assert_eq!(f["bytes"], bytes.len() as u64, "{}", path.display());
        assert_eq!(
            f["fnv1a"],
            format!("{:016x}", shearperc::output::partial::fnv1a(&bytes)),
            "{}",
            path.display()
        );
    }
    std::fs::remove_file(out.join("results.h5")).unwrap();
    std::fs::create_dir_all(out.join("results.h5").join("in-the-way")).unwrap();
    let old_curves = std::fs::read(out.join("curves.csv")).unwrap();
    let err = analyze(
        &AnalyzeOptions {
            thresholds: Some(vec![0.1, 0.9]),
            ..options(&dir, &out)
        },
        &Quiet,
    )
    .unwrap_err()
    .to_string();
    assert!(err.contains("results.h5"), "{err}");
    assert_ne!(
        std::fs::read(out.join("curves.csv")).unwrap(),
        old_curves,
        "new curves.csv moved in"
    );
    assert!(
        !out.join("summary.json").exists(),
        "no summary.json beside a mix"
    );
    assert!(!out.join(".staging").exists() && !out.join(".lock").exists());
}

/// Two roles mapped to one pair column, and a run holding both a plain and a gzipped
/// dump, are refused instead of analyzed (issue 13: P_s = 0 everywhere; the plain
/// dump used without a word).
#[test]
fn ambiguous_columns_and_dumps_are_refused() {
    let root = tempfile::tempdir().unwrap();
    let (dir, _, _) = good_run(root.path(), "ambiguous");
    let out = common::analyzer()
        .arg(&dir)
        .args([
            "--pair-columns",
            "id1=c_prl[2],id2=c_prl[2],force=c_pl[2]",
            "--out",
        ])
        .arg(root.path().join("o"))
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && stderr.contains("three different columns"),
        "{stderr}"
    );
    std::fs::write(dir.join("atoms.dump.gz"), b"").unwrap();
    let err = run_analysis(&dir, &root.path().join("o2")).unwrap_err();
    assert!(err.contains("both atoms.dump and atoms.dump.gz"), "{err}");
}

/// A middle row of a dump with a field more (or less) than the column line names is
/// an error naming the file, the row's line and both counts (issue 13: only the first
/// and last rows were counted, so a middle row's extra field was read silently).
#[test]
fn a_middle_row_with_a_field_more_or_less_is_refused() {
    let root = tempfile::tempdir().unwrap();
    let (_, atoms, pairs) = good_run(root.path(), "probe");
    for (file, text, header) in [
        ("pairs.dump", pairs, "ITEM: ENTRIES"),
        ("atoms.dump", atoms, "ITEM: ATOMS"),
    ] {
        let header_line = line_of(&text, header, 0);
        let columns = text
            .lines()
            .nth(header_line - 1)
            .unwrap()
            .split_whitespace()
            .count()
            - 2;
        // the second frame's second row: neither a frame's first nor its last
        let line = line_of(&text, header, header_line) + 2;
        let row = text.lines().nth(line - 1).unwrap().to_string();
        let longer = format!("{} 7", row.trim_end());
        let shorter = row.trim_end()[..row.trim_end().rfind(' ').unwrap()].to_string();
        for (name, bad, found) in [
            ("more", longer, columns + 1),
            ("less", shorter, columns - 1),
        ] {
            let (row, bad) = (row.clone(), bad.clone());
            let nth = text.lines().take(line - 1).filter(|l| **l == row).count();
            expect_error(
                &format!("{file}-{name}"),
                file,
                move |t| {
                    let mut lines: Vec<&str> = t.lines().collect();
                    assert_eq!(lines[line - 1], row, "nth {nth}");
                    lines[line - 1] = &bad;
                    lines.join("\n") + "\n"
                },
                &[
                    &format!("{file}:{line}:"),
                    &format!("row has {found} fields"),
                    &format!("the header names {columns} columns"),
                ],
            );
        }
    }
}

/// The atoms and pairs dumps of one frame must give the same box (to 1e-9 relative):
/// a frame whose two boxes disagree is refused naming both files, the timestep and
/// both boxes; a difference in the last digits is not a disagreement.
#[test]
fn atoms_and_pairs_boxes_must_agree() {
    let root = tempfile::tempdir().unwrap();
    let (_, _, pairs) = good_run(root.path(), "probe");
    // the second frame's first box line: "lo hi tilt"
    let second = line_of(&pairs, "ITEM: TIMESTEP", 1);
    let line = line_of(&pairs, "ITEM: BOX BOUNDS", second) + 1;
    let timestep = pairs.lines().nth(second).unwrap().trim().to_string();
    let original = pairs.lines().nth(line - 1).unwrap().to_string();
    let v: Vec<f64> = original
        .split_whitespace()
        .map(|x| x.parse().unwrap())
        .collect();
    let with_hi = |hi: f64| format!("{} {} {}", v[0], hi, v[2]);
    let edit = |bad: String| {
        let original = original.clone();
        move |t: &str| {
            let mut lines: Vec<&str> = t.lines().collect();
            assert_eq!(lines[line - 1], original);
            lines[line - 1] = &bad;
            lines.join("\n") + "\n"
        }
    };
    expect_error(
        "boxes-disagree",
        "pairs.dump",
        edit(with_hi(v[1] * (1.0 + 1e-6))),
        &[
            &format!("pairs.dump:{}:", line - 1),
            &format!("timestep {timestep}"),
            "atoms.dump:",
            "disagree",
            &format!("x [{}, {}]", v[0], v[1] * (1.0 + 1e-6)),
            &format!("x [{}, {}]", v[0], v[1]),
        ],
    );
    // within the tolerance: the analysis runs
    let dir = root.path().join("probe");
    std::fs::write(
        dir.join("pairs.dump"),
        edit(with_hi(v[1] * (1.0 + 1e-12)))(&pairs),
    )
    .unwrap();
    run_analysis(&dir, &root.path().join("out-close")).unwrap();
}

/// The "unclear messages" of issue 13, each now naming what was wrong.
#[test]
fn unclear_messages_now_name_what_was_wrong() {
    // A wrong row count in the first frame: the next frame's header is not where the
    // count puts it, and the message names the count and the line that gave it.
    for (name, delta) in [("count-low", -1i64), ("count-high", 1)] {
        let edit = move |t: &str| {
            let mut lines: Vec<String> = t.lines().map(str::to_string).collect();
            let k = lines
                .iter()
                .position(|l| l.starts_with("ITEM: NUMBER OF"))
                .unwrap();
            let n: i64 = lines[k + 1].trim().parse().unwrap();
            lines[k + 1] = (n + delta).to_string();
            lines.join("\n") + "\n"
        };
        let root = tempfile::tempdir().unwrap();
        let (_, _, pairs) = good_run(root.path(), "probe");
        let k = line_of(&pairs, "ITEM: NUMBER OF", 0);
        let n: i64 = pairs.lines().nth(k).unwrap().trim().parse().unwrap();
        // one row short: the next header is late, named with the count's line; one row
        // over: the next header is read as a row, named with the count
        let said = match delta {
            -1 => format!("after the {} rows that line {} announced", n + delta, k + 1),
            _ => format!("a frame header, as row {0} of the {0} rows", n + delta),
        };
        expect_error(
            name,
            "pairs.dump",
            edit,
            &["pairs.dump:", &said, "count wrong"],
        );
    }
    // Old-Mac line ends: the whole file is one line.
    expect_error(
        "cr-only",
        "atoms.dump",
        |t| t.replace('\n', "\r"),
        &["atoms.dump:1:", "carriage return", "CR alone"],
    );
    // An id above 2^53 is printed as the integer it is, not rounded in e notation.
    expect_error(
        "id-2-62",
        "atoms.dump",
        |t| {
            let k = line_of(t, "ITEM: ATOMS", 0);
            let mut lines: Vec<String> = t.lines().map(str::to_string).collect();
            let rest: Vec<&str> = lines[k].split_whitespace().skip(1).collect();
            lines[k] = format!("4611686018427387904 {}", rest.join(" "));
            lines.join("\n") + "\n"
        },
        &["atoms.dump:", "4611686018427387904 is above 2^53"],
    );
}

#[test]
fn a_gzip_corrupt_from_its_start_names_line_one_and_an_output_file_is_named() {
    let root = tempfile::tempdir().unwrap();
    let frames = lattice_frames(LatticeKind::Square, 8, 4, 1);
    let dir = root.path().join("gz");
    let gz = WriteOptions {
        gzip: true,
        ..Default::default()
    };
    write_run(&dir, &frames, &gz, serde_json::json!({})).unwrap();
    let path = dir.join("pairs.dump.gz");
    let mut bytes = std::fs::read(&path).unwrap();
    // past the 10-byte gzip header: the first deflate block is damaged
    for b in &mut bytes[12..60] {
        *b ^= 0x5a;
    }
    std::fs::write(&path, bytes).unwrap();
    let err = run_analysis(&dir, &root.path().join("out")).unwrap_err();
    assert!(
        err.contains("pairs.dump.gz")
            && err.contains("read failed at line 1:")
            && err.contains("gzip"),
        "{err}"
    );
    assert!(!err.contains("after line 0"), "{err}");

    // --out naming an existing file
    let (good, _, _) = good_run(root.path(), "good");
    let file = root.path().join("a-file");
    std::fs::write(&file, b"").unwrap();
    let err = run_analysis(&good, &file).unwrap_err();
    assert!(
        err.contains("a-file") && err.contains("is a file, expected a directory"),
        "{err}"
    );
}

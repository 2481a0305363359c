//! `--threshold-unit rank` (issue 27: a force-scale-free unit). The threshold is q, the
//! fraction of each frame's bonds kept, the strongest first, so the unit is blind to
//! any monotone change of a frame's forces and P_s rises with q. Known answers:
//! - square-lattice bond percolation, q_c = p_c = 1/2 exactly;
//! - the same frames with a per-frame force scale log-uniform on [1/2, 2]
//!   (`shearperc lattice --scale-spread 2`) and with a per-frame change of the
//!   distribution's shape, u -> u^a with a log-uniform on [1/2, 2] (`--shape-spread 2`):
//!   with the same seeds every rank-unit curve must be the same number for number, while
//!   in force units (scale, shape) and in mean-force units (shape) they differ;
//! - the rigidity threshold of the bond-diluted triangular lattice, p_c = 0.6602
//!   (Jacobs & Thorpe 1995), where rigid P_s of two sizes cross in q.

mod common;
use common::{first_row_column as column, run_tool as run};
use std::path::Path;

const SIZES: [usize; 4] = [16, 24, 32, 48];
const FRAMES: usize = 300;

fn lattice(out: &Path, kind: &str, l: usize, frames: usize, seed: usize, warp: [&str; 2]) {
    run(
        env!("CARGO_BIN_EXE_shearperc"),
        &[
            "lattice",
            "--kind",
            kind,
            "--l",
            &l.to_string(),
            "--frames",
            &frames.to_string(),
            "--seed",
            &seed.to_string(),
            "--scale-spread",
            warp[0],
            "--shape-spread",
            warp[1],
            "--rate",
            "1e-3",
            "--out",
            out.to_str().unwrap(),
        ],
    );
}

fn square_lattices(root: &Path, warp: [&str; 2]) {
    for l in SIZES {
        lattice(
            &root.join(format!("L{l}")),
            "square",
            l,
            FRAMES,
            2000 + l,
            warp,
        );
    }
}

fn analyze(runs: &Path, out: &Path, unit: &str, grid: &str, extra: &[&str]) -> (String, String) {
    common::analyze_lattices(runs, out, unit, grid, extra);
    let read = |name: &str| std::fs::read_to_string(out.join(name)).unwrap_or_default();
    (read("curves.csv"), read("exponents.csv"))
}

/// Column `name` of every row of `csv` whose n_particles is `n`.
fn curve(csv: &str, n: usize, name: &str) -> Vec<f64> {
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let at = |h: &str| header.iter().position(|&c| c == h).unwrap();
    let (kn, kc) = (at("n_particles"), at(name));
    csv.lines()
        .skip(1)
        .map(|r| r.split(',').collect::<Vec<_>>())
        .filter(|r| r[kn] == n.to_string())
        .map(|r| r[kc].parse().unwrap())
        .collect()
}

#[test]
fn rank_unit_is_blind_to_the_force_scale_and_shape_and_finds_the_exact_threshold() {
    let dir = tempfile::tempdir().unwrap();
    let root = |name: &str| dir.path().join(name);
    square_lattices(&root("plain"), ["1", "1"]);
    square_lattices(&root("scaled"), ["2", "1"]);
    square_lattices(&root("shaped"), ["1", "2"]);
    let grid = "lin:0.35:0.65:61";
    let (curves_plain, exponents) = analyze(&root("plain"), &root("a"), "rank", grid, &[]);
    for warped in ["scaled", "shaped"] {
        let (curves, _) = analyze(
            &root(warped),
            &root(&format!("a-{warped}")),
            "rank",
            grid,
            &[],
        );
        assert_eq!(
            curves_plain, curves,
            "rank-unit curves moved with the {warped} forces"
        );
    }
    // the other units see the changes: force both, mean-force the shape
    let force_grid = "lin:0.2:0.8:61";
    for (unit, warped) in [
        ("force", "scaled"),
        ("force", "shaped"),
        ("mean-force", "shaped"),
    ] {
        let (a, _) = analyze(
            &root("plain"),
            &root(&format!("{unit}-p")),
            unit,
            force_grid,
            &[],
        );
        let (b, _) = analyze(
            &root(warped),
            &root(&format!("{unit}-{warped}")),
            unit,
            force_grid,
            &[],
        );
        assert_ne!(a, b, "{unit} curves blind to the {warped} forces");
    }
    // P_s rises with q: near 0 at the grid's low end, near 1 at its high end
    let p_s = curve(&curves_plain, 16 * 16, "P_s");
    let (low, high) = (p_s[0], p_s[p_s.len() - 1]);
    assert!(
        low < 0.05 && high > 0.95,
        "P_s from {low} to {high} over L=16's rows"
    );
    assert!(
        p_s.windows(2).all(|w| w[1] >= w[0]),
        "P_s not rising: {p_s:?}"
    );
    let (f_c, f_c_err) = (column(&exponents, "f_c"), column(&exponents, "f_c_err"));
    eprintln!("rank unit: q_c = {f_c} +- {f_c_err} (exact 1/2)");
    assert!(f_c_err > 0.0 && f_c_err < 0.01, "q_c error {f_c_err}");
    assert!(
        (f_c - 0.5).abs() < 3.0 * f_c_err,
        "q_c = {f_c} +- {f_c_err}, exact 1/2"
    );
}

/// The rigid clusters in the rank unit: on the triangular lattice rigid P_s of L = 24
/// and 48 rise with q and cross near the rigidity threshold 0.6602. Tolerance 0.015:
/// the crossing's offset at these sizes (below 0.005, docs/rigidity.md: L = 32/64 cross
/// at p_c - 0.0005) plus three binomial errors of the crossing with these frames
/// (about 0.003 each). Each frame's rigid first spanning q is 1 minus the sweep's
/// threshold there, and so equals the kept fraction recorded beside it (U(0,1) forces
/// have no ties).
#[test]
fn rank_unit_rigid_clusters_cross_at_the_rigidity_threshold() {
    let dir = tempfile::tempdir().unwrap();
    for (l, frames) in [(24, 400), (48, 150)] {
        lattice(
            &dir.path().join(format!("L{l}")),
            "triangular",
            l,
            frames,
            70 + l,
            ["1", "1"],
        );
    }
    let out = dir.path().join("out");
    let (curves, _) = analyze(
        dir.path(),
        &out,
        "rank",
        "lin:0.6:0.72:49",
        &["--rigidity", "--per-frame", "--no-fit"],
    );
    let q: Vec<f64> = curve(&curves, 24 * 24, "f_t");
    let (small, large) = (
        curve(&curves, 24 * 24, "rigid_P_s"),
        curve(&curves, 48 * 48, "rigid_P_s"),
    );
    assert!(small[0] < 0.2 && small[small.len() - 1] > 0.8, "{small:?}");
    // the last grid point where the smaller size spans more often than the larger
    let k = (0..q.len() - 1)
        .rev()
        .find(|&k| small[k] > large[k])
        .expect("no crossing");
    let (d0, d1) = (small[k] - large[k], small[k + 1] - large[k + 1]);
    let crossing = q[k] + (q[k + 1] - q[k]) * d0 / (d0 - d1);
    eprintln!("rank unit: rigid P_s of L = 24 and 48 cross at q = {crossing} (0.6602)");
    assert!((crossing - 0.6602).abs() < 0.015, "crossing {crossing}");
    let per_frame = std::fs::read_to_string(out.join("per_frame.csv")).unwrap();
    let first = |name: &str| -> Vec<String> {
        let header: Vec<&str> = per_frame.lines().next().unwrap().split(',').collect();
        let k = header.iter().position(|&h| h == name).unwrap();
        per_frame
            .lines()
            .skip(1)
            .map(|r| r.split(',').nth(k).unwrap().to_string())
            .collect()
    };
    let (q_star, kept) = (
        first("rigid_first_spanning_force"),
        first("rigid_first_spanning_kept_fraction"),
    );
    let mut compared = 0;
    for (a, b) in q_star.iter().zip(&kept) {
        if let (Ok(a), Ok(b)) = (a.parse::<f64>(), b.parse::<f64>()) {
            assert!((a - b).abs() < 1e-12, "rigid q* {a} vs kept fraction {b}");
            compared += 1;
        }
    }
    assert!(compared > 400, "{compared} frames span rigidly");
}

/// Rank-unit partials merge into the same curves.csv and exponents.csv, byte for byte,
/// as the dumps analyzed in one process (SPEC §7), and are read back with the rank
/// unit's direction (a higher q keeps more bonds, the frames span from q* up). Both
/// without the critical observables (`analyze` passes --no-critical).
#[test]
fn rank_unit_partials_merge_into_the_same_results() {
    let dir = tempfile::tempdir().unwrap();
    let runs = dir.path().join("runs");
    square_lattices(&runs, ["2", "2"]);
    let grid = "lin:0.4:0.6:21";
    let direct = analyze(
        &runs,
        &dir.path().join("direct"),
        "rank",
        grid,
        &["--rigidity"],
    );
    let partials = dir.path().join("partials");
    for l in SIZES {
        let p = partials.join(format!("L{l}.partial.h5"));
        run(
            env!("CARGO_BIN_EXE_shearperc-analyze"),
            &[
                runs.join(format!("L{l}")).to_str().unwrap(),
                "--partial",
                p.to_str().unwrap(),
                "--threshold-unit",
                "rank",
                "--thresholds",
                grid,
                "--rigidity",
                "--no-critical",
                "-q",
            ],
        );
    }
    let merged = analyze(
        &partials,
        &dir.path().join("merged"),
        "rank",
        grid,
        &["--rigidity"],
    );
    assert!(!direct.0.is_empty() && !direct.1.is_empty());
    assert_eq!(
        direct, merged,
        "partials and dumps disagree in the rank unit"
    );
}

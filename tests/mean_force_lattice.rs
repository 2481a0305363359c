//! `--threshold-unit mean-force` on lattices whose force scale fluctuates per frame
//! (issue 11): square-lattice bond percolation with U(0,1) forces times a per-frame
//! scale s_k, log-uniform on [1/2, 2] (`shearperc lattice --scale-spread 2`).
//!
//! In force units frame k percolates near s_k / 2, so the per-frame first-spanning
//! forces spread as widely as the scales do at every L. Divided by the frame's mean
//! force (s_k times the mean of its U(0,1) draws, 1/2 as L -> infinity) the scale
//! cancels and the threshold is exactly 1 (`critical_threshold_mean_force`): the fitted
//! f_c must find it, and the first-spanning forces must narrow as L grows.

use shearperc::read::lattice::{critical_threshold_mean_force, LatticeKind};
use std::collections::BTreeMap;
use std::path::Path;

const SIZES: [usize; 4] = [16, 24, 32, 48];
const RUNS_PER_SIZE: usize = 2;
const FRAMES_PER_RUN: usize = 200;
const SPREAD: &str = "2";

mod common;
use common::{first_row_column as column, run_tool as run};

/// Per-frame first-spanning forces by N, from per_frame.csv (one value per run and
/// timestep; the file repeats it on every threshold row).
fn first_spanning_by_size(per_frame: &str) -> BTreeMap<usize, Vec<f64>> {
    let mut lines = per_frame.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let at = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (run, n, ts, fs) = (
        at("run"),
        at("n_particles"),
        at("timestep"),
        at("first_spanning_force"),
    );
    let mut frames: BTreeMap<(String, i64), (usize, f64)> = BTreeMap::new();
    for line in lines {
        let v: Vec<&str> = line.split(',').collect();
        // A lattice with forces > 0 always spans once every bond is in.
        let force: f64 = v[fs].parse().expect("every frame spans");
        frames.insert(
            (v[run].to_string(), v[ts].parse().unwrap()),
            (v[n].parse().unwrap(), force),
        );
    }
    let mut by_size: BTreeMap<usize, Vec<f64>> = BTreeMap::new();
    for (n, force) in frames.into_values() {
        by_size.entry(n).or_default().push(force);
    }
    by_size
}

/// Mean and standard deviation.
fn mean_sd(x: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let mean = x.iter().sum::<f64>() / n;
    let var = x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0);
    (mean, var.sqrt())
}

/// Analyze `runs` in `unit` on `grid`; exponents.csv and per_frame.csv texts.
fn analyze(runs: &Path, out: &Path, unit: &str, grid: &str) -> (String, String) {
    common::analyze_lattices(runs, out, unit, grid, &["--per-frame"]);
    let read = |name: &str| {
        std::fs::read_to_string(out.join(name))
            .unwrap_or_else(|e| panic!("{unit}: {name} not written: {e}"))
    };
    (read("exponents.csv"), read("per_frame.csv"))
}

#[test]
fn mean_force_unit_recovers_f_c_one_when_the_force_scale_fluctuates() {
    let dir = tempfile::tempdir().unwrap();
    let runs = dir.path().join("runs");
    for l in SIZES {
        for rep in 0..RUNS_PER_SIZE {
            let out = runs.join(format!("L{l}/r{rep}"));
            run(
                env!("CARGO_BIN_EXE_shearperc"),
                &[
                    "lattice",
                    "--l",
                    &l.to_string(),
                    "--frames",
                    &FRAMES_PER_RUN.to_string(),
                    "--seed",
                    &(1000 + l * 10 + rep).to_string(),
                    "--scale-spread",
                    SPREAD,
                    "--rate",
                    "1e-3",
                    "--out",
                    out.to_str().unwrap(),
                ],
            );
        }
    }
    let params: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(runs.join("L16/r0/run.json")).unwrap())
            .unwrap();
    assert_eq!(params["scale_spread"], 2.0, "{params}");

    let exact = critical_threshold_mean_force(LatticeKind::Square);
    let (mf_exponents, mf_per_frame) = analyze(
        &runs,
        &dir.path().join("mean-force"),
        "mean-force",
        "lin:0.8:1.2:41",
    );
    let (f_exponents, f_per_frame) =
        analyze(&runs, &dir.path().join("force"), "force", "lin:0.1:1.3:61");
    let (f_c, f_c_err) = (
        column(&mf_exponents, "f_c"),
        column(&mf_exponents, "f_c_err"),
    );
    let (nu, nu_err) = (column(&mf_exponents, "nu"), column(&mf_exponents, "nu_err"));
    eprintln!(
        "mean-force: f_c = {f_c} +- {f_c_err}, nu = {nu} +- {nu_err}; force: f_c = {} +- {}, nu = {} +- {}",
        column(&f_exponents, "f_c"),
        column(&f_exponents, "f_c_err"),
        column(&f_exponents, "nu"),
        column(&f_exponents, "nu_err"),
    );
    assert!(
        f_c_err > 0.0 && f_c_err < 0.02,
        "f_c error {f_c_err} not a usable error bar"
    );
    assert!(
        (f_c - exact).abs() < 3.0 * f_c_err,
        "mean-force f_c = {f_c} +- {f_c_err}, exact {exact}"
    );
    assert!(nu.is_finite() && nu_err > 0.0, "nu = {nu} +- {nu_err}");

    let mf = first_spanning_by_size(&mf_per_frame);
    let force = first_spanning_by_size(&f_per_frame);
    let expected_frames = RUNS_PER_SIZE * FRAMES_PER_RUN;
    let mut mf_spread = Vec::new();
    for l in SIZES {
        let n = l * l;
        let (m_mf, sd_mf) = mean_sd(&mf[&n]);
        let (m_f, sd_f) = mean_sd(&force[&n]);
        assert_eq!(mf[&n].len(), expected_frames);
        assert_eq!(force[&n].len(), expected_frames);
        let (rel_mf, rel_f) = (sd_mf / m_mf, sd_f / m_f);
        eprintln!(
            "L = {l}: first spanning, mean-force {m_mf:.4} sd {sd_mf:.4} (rel {rel_mf:.3}); force {m_f:.4} sd {sd_f:.4} (rel {rel_f:.3})"
        );
        // The scales alone spread ln s uniformly over [-ln 2, ln 2] (relative sd 0.39);
        // normalised, only the finite-size width of the transition is left.
        assert!(
            rel_f > 3.0 * rel_mf,
            "L = {l}: relative spread of first-spanning forces {rel_f} in force units, {rel_mf} in mean-force units"
        );
        mf_spread.push(rel_mf);
        if l == SIZES[SIZES.len() - 1] {
            let sem = sd_mf / (mf[&n].len() as f64).sqrt();
            eprintln!("L = {l}: mean first spanning {m_mf:.4} +- {sem:.4} (mean-force units)");
            assert!(
                (m_mf - exact).abs() < 0.05,
                "L = {l}: mean first-spanning force {m_mf} +- {sem} in mean-force units, exact threshold {exact}"
            );
        }
    }
    // The transition sharpens with L in mean-force units (width ~ L^{-1/nu}).
    assert!(
        mf_spread[SIZES.len() - 1] < 0.8 * mf_spread[0],
        "mean-force relative spreads by L {SIZES:?}: {mf_spread:?}"
    );

    // The width estimator (summary.json width_scaling) on the same frames: in mean-force
    // units the width shrinks as N^{-1/(2 nu)} with random percolation's nu = 4/3; in
    // force units it is the scales' spread, which does not shrink, and the frames'
    // mean force carries that same spread (f* follows <f>: correlation near 1).
    let summary: serde_json::Value = serde_json::from_slice(
        &std::fs::read(dir.path().join("force").join("summary.json")).unwrap(),
    )
    .unwrap();
    let scaling = &summary["width_scaling"][0];
    eprintln!("width scaling: {scaling}");
    let (nu_w, nu_w_err) = (
        scaling["mean_force"]["nu"].as_f64().unwrap(),
        scaling["mean_force"]["nu_err"].as_f64().unwrap(),
    );
    assert!(
        (nu_w - 4.0 / 3.0).abs() < 3.0 * nu_w_err + 0.1,
        "width nu {nu_w} +- {nu_w_err} in mean-force units, exact 4/3"
    );
    for key in ["force", "of_mean_force"] {
        let slope = scaling[key]["slope"].as_f64().unwrap();
        assert!(
            slope.abs() < 0.05,
            "{key}: width ~ N^{slope}, expected flat"
        );
    }
    for g in summary["groups"].as_array().unwrap() {
        let c = g["transition_width"]["correlation"].as_f64().unwrap();
        assert!(c > 0.9, "N = {}: corr(f*, <f>) = {c}", g["n_particles"]);
    }
}

#[test]
fn scale_spreads_below_one_are_refused_without_writing_a_run() {
    let dir = tempfile::tempdir().unwrap();
    for spread in ["0.5", "nan", "-1"] {
        let out = dir.path().join(format!("run{spread}"));
        let result = common::shearperc()
            .args(["lattice", "--l", "4", "--frames", "2"])
            .arg(format!("--scale-spread={spread}"))
            .args(["--out", out.to_str().unwrap()])
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&result.stderr);
        assert_eq!(
            result.status.code(),
            Some(2),
            "--scale-spread {spread}: {stderr}"
        );
        assert!(stderr.contains("--scale-spread"), "{stderr}");
        assert!(
            !out.exists(),
            "--scale-spread {spread} wrote {}",
            out.display()
        );
    }
}

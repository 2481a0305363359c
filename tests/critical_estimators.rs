//! The critical observables read off the sweep (M from per-frame sizes at the grid
//! thresholds around f_c, g(r) from pair counts recorded at every threshold) agree
//! within their error bars with a second pass over the dumps at exactly f_c.

use shearperc::reduce::runs::analyze_run;

use shearperc::frame::correlation::CriticalOptions;
use shearperc::frame::pass::PassOptions;
use shearperc::read::dump::discover;
use shearperc::reduce::critical::{
    group_critical, group_critical_from_dumps, median_first_spanning,
};
use std::path::{Path, PathBuf};

fn check(run_dir: &Path, thresholds: &[f64]) {
    let options = CriticalOptions::default();
    let pass = PassOptions {
        batch: 8,
        pair_counts: Some(options.clone()),
        ..PassOptions::default()
    };
    let runs = discover(&[run_dir.to_path_buf()]).unwrap();
    let result = analyze_run(&runs[0], None, thresholds, &pass, &|_| {}).unwrap();
    let members = vec![&result];
    let f_c = median_first_spanning(&members).expect("frames span");
    let swept = group_critical(&result.key, &members, thresholds, f_c, "median", &options)
        .expect("f_c inside the grid");
    let exact =
        group_critical_from_dumps(&members, f_c, "median", None, &pass, &options, 10_000).unwrap();
    // g's slope with the threshold: g(r) at the two grid thresholds around f_c, each
    // read off the sweep on its own, and g(f_c) on the straight line between them
    let k = thresholds.partition_point(|&t| t <= f_c) - 1;
    let at = |t: f64| {
        group_critical(&result.key, &members, thresholds, t, "given", &options)
            .unwrap()
            .g
    };
    let (lo, hi) = (at(thresholds[k]), at(thresholds[k + 1]));
    let dt = thresholds[k + 1] - thresholds[k];
    assert_eq!(swept.dg_df.len(), swept.g.len());
    for b in 0..swept.g.len() {
        if swept.g[b].is_nan() {
            continue;
        }
        let slope = (hi[b] - lo[b]) / dt;
        assert!((swept.dg_df[b] - slope).abs() <= 1e-9 * slope.abs().max(1.0));
        let line = lo[b] + slope * (f_c - thresholds[k]);
        assert!((swept.g[b] - line).abs() <= 1e-9, "{} {line}", swept.g[b]);
    }
    assert_eq!(swept.frames, exact.frames);
    assert_eq!(swept.r_edges, exact.r_edges);
    let sigma = (swept.m_err.powi(2) + exact.m_err.powi(2)).sqrt();
    assert!(
        (swept.m - exact.m).abs() < 3.0 * sigma,
        "{}: M {} +- {} from the sweep, {} +- {} at f_c exactly",
        run_dir.display(),
        swept.m,
        swept.m_err,
        exact.m,
        exact.m_err
    );
    let mut compared = 0;
    for b in 0..swept.g.len() {
        let (a, e) = (swept.g[b], exact.g[b]);
        if a.is_nan() || e.is_nan() {
            continue;
        }
        let s = (swept.g_err[b].powi(2) + exact.g_err[b].powi(2)).sqrt();
        assert!(
            (a - e).abs() < 3.0 * s + 1e-12,
            "{}: g(r = {:.2}) = {a} +- {} from the sweep, {e} +- {} at f_c exactly",
            run_dir.display(),
            swept.r[b],
            swept.g_err[b],
            exact.g_err[b]
        );
        compared += 1;
    }
    assert!(
        compared >= swept.g.len() / 2,
        "only {compared} bins compared"
    );
}

/// Real LAMMPS frames (data_small, N = 512: every particle a reference in both).
#[test]
fn sweep_estimators_agree_with_a_pass_at_f_c_on_lammps_frames() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("data_small");
    let grid = shearperc::frame::thresholds::parse_thresholds("lin:0.005:0.03:64").unwrap();
    for run in ["N512_rate1e-3", "N256_rate1e-4"] {
        check(&root.join(run), &grid);
    }
}

/// A square lattice of N = 1600 (sampled references in both estimators).
#[test]
fn sweep_estimators_agree_with_a_pass_at_f_c_on_a_lattice() {
    let dir = tempfile::tempdir().unwrap();
    let run: PathBuf = dir.path().join("L40");
    let frames = shearperc::read::lattice::lattice_frames(
        shearperc::read::lattice::LatticeKind::Square,
        40,
        60,
        7,
    );
    shearperc::read::dump::writer::write_run(
        &run,
        &frames,
        &shearperc::read::dump::writer::WriteOptions::default(),
        serde_json::json!({"n_particles": 1600, "rate": 1e-4}),
    )
    .unwrap();
    let grid = shearperc::frame::thresholds::linspace(0.3, 0.7, 41);
    check(&run, &grid);
}

//! Real parts, really used: a tiny deck run by real LAMMPS is analyzed end to end, and
//! so are the committed real runs in data_small/.

mod common;

use shearperc::analyze::{analyze, AnalyzeOptions, Quiet};
use shearperc::simulation::params::{Compression, RunParams};
use std::path::PathBuf;

fn check_curves(outcome: &shearperc::analyze::AnalyzeOutcome) {
    for g in &outcome.groups {
        let m = g.means();
        // P_s, P_max fall as the threshold rises (fewer bonds); P_inf <= P_max.
        for k in 1..g.thresholds.len() {
            assert!(
                m.p_s[k] <= m.p_s[k - 1] && m.p_max[k] <= m.p_max[k - 1],
                "{:?}",
                g.key
            );
        }
        for k in 0..g.thresholds.len() {
            assert!(m.p_inf[k] <= m.p_max[k] + 1e-15);
            assert!(m.r_both[k] <= m.r_x[k].min(m.r_y[k]) + 1e-15);
            assert!(m.p_s[k] >= m.r_x[k].max(m.r_y[k]) - 1e-15);
        }
        assert_eq!(
            m.p_s[0], 1.0,
            "the automatic grid starts where every frame spans"
        );
        assert_eq!(*m.p_s.last().unwrap(), 0.0, "and ends where none does");
    }
}

#[test]
fn a_tiny_lammps_run_is_analysed_without_flags() {
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("N128");
    let params = RunParams {
        strain_discard: 0.05,
        strain_between: Some(0.01),
        configs: 6,
        compression: Compression::Gzip,
        ..RunParams::paper(128, 1e-3, 3)
    };
    common::run_deck(&run, &params);
    let out = dir.path().join("out");
    let outcome = analyze(
        &AnalyzeOptions {
            inputs: vec![dir.path().to_path_buf()],
            out: out.clone(),
            ..Default::default()
        },
        &Quiet,
    )
    .unwrap();
    assert_eq!(outcome.runs.len(), 1);
    let r = &outcome.runs[0];
    assert_eq!(r.frames.len(), 6, "every planned frame is analyzed");
    assert_eq!(r.key.n_particles, 128);
    assert_eq!(r.key.rate, Some(1e-3));
    // A jammed packing at phi = 0.86: about two contacts per particle carry force.
    let mean_bonds = r.bonds.iter().map(|&b| b as f64).sum::<f64>() / 6.0;
    assert!(
        mean_bonds > 128.0 && mean_bonds < 3.0 * 128.0,
        "mean bonds {mean_bonds}"
    );
    check_curves(&outcome);
    assert!(out.join("results.h5").exists() && out.join("summary.json").exists());
}

#[test]
fn data_small_is_analysed_end_to_end() {
    let data = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("data_small");
    let dir = tempfile::tempdir().unwrap();
    let outcome = analyze(
        &AnalyzeOptions {
            inputs: vec![data.clone()],
            out: dir.path().to_path_buf(),
            ..Default::default()
        },
        &Quiet,
    )
    .unwrap();
    // One group per committed run, with all the frames its run.json planned.
    let runs = shearperc::read::dump::discover(&[data]).unwrap();
    assert_eq!(outcome.groups.len(), runs.len());
    for r in &outcome.runs {
        let text = std::fs::read_to_string(r.run.dir.join("run.json")).unwrap();
        let json: serde_json::Value = serde_json::from_str(&text).unwrap();
        assert_eq!(
            r.frames.len() as u64,
            json["configs"].as_u64().unwrap(),
            "{}",
            r.run.dir.display()
        );
        assert!(r.truncations.is_empty());
    }
    check_curves(&outcome);
    // The fit-free f_c of every group lies inside its grid, and M inside [largest spanning, N].
    for c in &outcome.critical {
        assert!(c.f_c > 0.0 && c.m >= c.largest_spanning && c.m <= c.key.n_particles as f64);
        assert!(c
            .g
            .iter()
            .zip(&c.r)
            .all(|(g, _)| g.is_nan() || (0.0..=1.0).contains(g)));
    }
}

/// `--rigidity` on the real granular runs: rigid clusters are subsets of connected
/// ones, so every rigid observable is at most its connectivity twin.
#[test]
fn rigid_curves_never_exceed_connectivity_curves_on_data_small() {
    let data = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("data_small");
    let dir = tempfile::tempdir().unwrap();
    let options = AnalyzeOptions {
        inputs: vec![data],
        out: dir.path().to_path_buf(),
        rigidity: true,
        figures: false,
        critical: None,
        max_frames: Some(20),
        ..Default::default()
    };
    analyze(&options, &Quiet).unwrap();
    let text = std::fs::read_to_string(dir.path().join("curves.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| {
        header
            .iter()
            .position(|h| *h == name)
            .unwrap_or_else(|| panic!("no column {name}"))
    };
    let mut rigid_spans = 0;
    for line in lines {
        let v: Vec<f64> = line
            .split(',')
            .map(|x| x.parse().unwrap_or(f64::NAN))
            .collect();
        for (rigid, conn) in [
            ("rigid_P_s", "P_s"),
            ("rigid_P_inf", "P_inf"),
            ("rigid_P_max", "P_max"),
        ] {
            assert!(
                v[col(rigid)] <= v[col(conn)] + 1e-12,
                "{rigid} {} > {conn} {}",
                v[col(rigid)],
                v[col(conn)]
            );
        }
        if v[col("rigid_P_s")] > 0.0 {
            rigid_spans += 1;
        }
    }
    assert!(
        rigid_spans > 0,
        "the jammed packings have spanning rigid clusters at low thresholds"
    );
}

//! Invariances that must leave every number unchanged (issue 3, item 7): the same
//! frames written with shuffled rows, swapped pair ids, relabelled ids, a flipped
//! cell, gzip or zstd analyze to identical curves.

use shearperc::analyze::{analyze, AnalyzeOptions, Quiet};
use shearperc::read::dump::writer::{write_run, WriteOptions};
use shearperc::read::lattice::{lattice_frames, LatticeKind};
use std::path::Path;

fn curves_of(run: &Path, out: &Path) -> String {
    let options = AnalyzeOptions {
        inputs: vec![run.to_path_buf()],
        out: out.to_path_buf(),
        thresholds: Some(shearperc::frame::thresholds::linspace(0.3, 0.8, 26)),
        ..AnalyzeOptions::default()
    };
    analyze(&options, &Quiet).expect("analysis succeeds");
    std::fs::read_to_string(out.join("curves.csv")).unwrap()
}

#[test]
fn writing_variants_leave_every_number_unchanged() {
    let dir = tempfile::tempdir().unwrap();
    // Triangular lattice: its cell is tilted by Lx/2, so a flip is a real change of description.
    for (kind, l) in [(LatticeKind::Triangular, 12), (LatticeKind::Square, 16)] {
        let frames = lattice_frames(kind, l, 12, 42);
        let n = frames[0].n_particles();
        let params = serde_json::json!({"n_particles": n, "rate": 1e-3});
        let base = dir.path().join(format!("{kind:?}-base"));
        write_run(&base, &frames, &WriteOptions::default(), params.clone()).unwrap();
        let reference = curves_of(&base, &dir.path().join(format!("{kind:?}-out-base")));
        assert!(reference.lines().count() == 27, "26 thresholds + header");

        // A relabelling to sparse, permuted ids.
        let mut relabel: Vec<u64> = (0..n as u64).map(|k| 1000 + 7 * k).collect();
        relabel.reverse();
        let variants: Vec<(&str, WriteOptions)> = vec![
            (
                "gzip",
                WriteOptions {
                    gzip: true,
                    ..Default::default()
                },
            ),
            (
                "zstd",
                WriteOptions {
                    zstd: true,
                    ..Default::default()
                },
            ),
            (
                "zstd-flipped+1-shuffled",
                WriteOptions {
                    zstd: true,
                    flips: 1,
                    shuffle_seed: Some(5),
                    ..Default::default()
                },
            ),
            (
                "shuffled",
                WriteOptions {
                    shuffle_seed: Some(9),
                    ..Default::default()
                },
            ),
            (
                "swapped",
                WriteOptions {
                    swap_pair_ids: true,
                    ..Default::default()
                },
            ),
            (
                "relabelled",
                WriteOptions {
                    relabel: Some(relabel),
                    shuffle_seed: Some(3),
                    ..Default::default()
                },
            ),
            (
                "flipped+1",
                WriteOptions {
                    flips: 1,
                    ..Default::default()
                },
            ),
            (
                "flipped-1",
                WriteOptions {
                    flips: -1,
                    gzip: true,
                    ..Default::default()
                },
            ),
        ];
        for (name, opts) in variants {
            let run = dir.path().join(format!("{kind:?}-{name}"));
            write_run(&run, &frames, &opts, params.clone()).unwrap();
            let got = curves_of(&run, &dir.path().join(format!("{kind:?}-out-{name}")));
            assert_eq!(
                got, reference,
                "{kind:?}: variant {name} changed the curves"
            );
        }
    }
}

/// The whole dump path against an exactly known number: P_s at p_c of the square
/// bond torus is Newman-Ziff/Pinson's R_e = 0.690473725.
#[test]
fn square_lattice_dumps_give_exact_spanning_probability() {
    let dir = tempfile::tempdir().unwrap();
    let frames = lattice_frames(LatticeKind::Square, 24, 1500, 2024);
    let run = dir.path().join("square24");
    write_run(
        &run,
        &frames,
        &WriteOptions {
            gzip: true,
            ..Default::default()
        },
        serde_json::json!({"n_particles": 576}),
    )
    .unwrap();
    let out = dir.path().join("out");
    let options = AnalyzeOptions {
        inputs: vec![run],
        out: out.clone(),
        thresholds: Some(vec![0.5]),
        ..AnalyzeOptions::default()
    };
    let outcome = analyze(&options, &Quiet).unwrap();
    let m = outcome.groups[0].means();
    let exact = 0.690473725;
    let sigma = (exact * (1.0 - exact) / 1500.0f64).sqrt();
    assert!(
        (m.p_s[0] - exact).abs() < 3.0 * sigma,
        "P_s(1/2) = {} vs {exact} +- {sigma}",
        m.p_s[0]
    );
    let exact_y = 0.521058290;
    let sigma_y = (exact_y * (1.0 - exact_y) / 1500.0f64).sqrt();
    assert!(
        (m.r_y[0] - exact_y).abs() < 3.0 * sigma_y,
        "R_y(1/2) = {}",
        m.r_y[0]
    );
    // curves.csv parses back to the same numbers (round-trip precision).
    let text = std::fs::read_to_string(out.join("curves.csv")).unwrap();
    let row: Vec<&str> = text.lines().nth(1).unwrap().split(',').collect();
    assert_eq!(row[7].parse::<f64>().unwrap().to_bits(), m.p_s[0].to_bits());
}

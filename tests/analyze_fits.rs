//! The fit stage end to end through the command-line tools: lattice runs at four sizes
//! (`shearperc lattice`) analyzed by `shearperc-analyze` give one exponents.csv row with
//! f_c near the exact 1/2, and `shearperc fit results.h5` reproduces it exactly.

use std::path::Path;

mod common;
use common::{first_row_column as column, run_tool as run};

#[test]
fn lattice_sizes_give_exponents_and_the_refit_matches() {
    let dir = tempfile::tempdir().unwrap();
    let root = dir.path();
    for l in [8, 12, 16, 24] {
        for rep in 0..2 {
            let out = root.join(format!("runs/L{l}/r{rep}"));
            let seed = (l * 10 + rep).to_string();
            run(
                env!("CARGO_BIN_EXE_shearperc"),
                &[
                    "lattice",
                    "--l",
                    &l.to_string(),
                    "--frames",
                    "300",
                    "--seed",
                    &seed,
                    "--rate",
                    "1e-3",
                    "--out",
                    out.to_str().unwrap(),
                ],
            );
        }
    }
    let out = root.join("out");
    run(
        env!("CARGO_BIN_EXE_shearperc-analyze"),
        &[
            root.join("runs").to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--bootstrap",
            "40",
            "-q",
        ],
    );
    let csv = std::fs::read_to_string(out.join("exponents.csv"))
        .expect("exponents.csv written for a rate group with four sizes");
    assert_eq!(csv.lines().count(), 2, "one rate group");
    let (f_c, f_c_err) = (column(&csv, "f_c"), column(&csv, "f_c_err"));
    assert!(
        (f_c - 0.5).abs() < 0.02 && f_c_err > 0.0,
        "f_c = {f_c} +- {f_c_err}"
    );
    assert!(column(&csv, "nu").is_finite() && column(&csv, "nu_err") > 0.0);
    // Critical pass ran at the fitted f_c.
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert!(summary["critical"]
        .as_array()
        .unwrap()
        .iter()
        .all(|c| c["f_c_source"] == "fit"));

    // The refit from results.h5 alone gives the same file (same seeds).
    let refit = root.join("refit");
    run(
        env!("CARGO_BIN_EXE_shearperc"),
        &[
            "fit",
            out.join("results.h5").to_str().unwrap(),
            "--out",
            refit.to_str().unwrap(),
            "--bootstrap",
            "40",
        ],
    );
    assert_eq!(
        std::fs::read_to_string(refit.join("exponents.csv")).unwrap(),
        csv
    );
    assert!(
        !Path::new(&refit.join("rate_law.json")).exists(),
        "one rate: no rate law"
    );

    // REPORT.md carries the fitted numbers, read from the files.
    run(
        env!("CARGO_BIN_EXE_shearperc"),
        &["report", out.to_str().unwrap()],
    );
    let report = std::fs::read_to_string(out.join("REPORT.md")).unwrap();
    assert!(
        report.contains("## Exponents") && report.contains("| 576 | 0.001 | 2 | 600 |"),
        "{report}"
    );
    let nu = column(&csv, "nu");
    assert!(
        report.contains(&format!("{nu:.3}")),
        "REPORT.md lacks nu = {nu}:\n{report}"
    );
    assert!(report.contains("Not fitted: it needs fitted exponents at three or more rates"));

    // `fit` and `figures` into the analysis directory itself: summary.json still
    // vouches for every file it lists (issue 13: its hashes went stale).
    verify_summary_hashes(&out);
    let before = std::fs::read_to_string(out.join("summary.json")).unwrap();
    run(
        env!("CARGO_BIN_EXE_shearperc"),
        &[
            "fit",
            out.join("results.h5").to_str().unwrap(),
            "--bootstrap",
            "17",
        ],
    );
    let refitted = std::fs::read_to_string(out.join("exponents.csv")).unwrap();
    assert_ne!(refitted, csv, "another bootstrap, other errors");
    verify_summary_hashes(&out);
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(
        summary["exponents"][0]["nu_err"].as_f64().unwrap(),
        column(&refitted, "nu_err"),
        "summary.json holds the new fit"
    );
    // every other entry as the analysis wrote it, in its order
    let after = std::fs::read_to_string(out.join("summary.json")).unwrap();
    let keys = |t: &str| -> Vec<String> {
        t.lines()
            .filter(|l| l.starts_with("  \""))
            .map(|l| l[..l.find(':').unwrap()].to_string())
            .collect()
    };
    assert_eq!(keys(&before), keys(&after));
    for key in ["\"groups\"", "\"runs\"", "\"critical\"", "\"thresholds\""] {
        let part = |t: &str| {
            let start = t.find(&format!("  {key}:")).unwrap();
            let end = start + t[start..].find("\n  \"").unwrap();
            t[start..end].to_string()
        };
        assert_eq!(part(&before), part(&after), "{key}");
    }
    std::fs::remove_file(out.join("figures/fig2_fss.svg")).unwrap();
    run(
        env!("CARGO_BIN_EXE_shearperc"),
        &["figures", out.join("results.h5").to_str().unwrap()],
    );
    assert!(out.join("figures/fig2_fss.svg").exists());
    assert!(!out.join(".staging").exists() && !out.join(".lock").exists());
    verify_summary_hashes(&out);
}

/// FNV-1a 64 of `bytes` (written here again: the check must not borrow the code it
/// checks).
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ b as u64).wrapping_mul(0x0100_0000_01b3)
    })
}

/// Every file summary.json lists exists with its listed size and hash, and every
/// output file in the directory is listed.
fn verify_summary_hashes(out: &Path) {
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let files = summary["files"].as_array().unwrap();
    for f in files {
        let path = out.join(f["path"].as_str().unwrap());
        let bytes = std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        assert_eq!(
            bytes.len() as u64,
            f["bytes"].as_u64().unwrap(),
            "{}",
            path.display()
        );
        assert_eq!(
            format!("{:016x}", fnv1a(&bytes)),
            f["fnv1a"].as_str().unwrap(),
            "{}",
            path.display()
        );
    }
    let listed: Vec<&str> = files.iter().map(|f| f["path"].as_str().unwrap()).collect();
    for name in [
        "exponents.csv",
        "curves.csv",
        "results.h5",
        "figures/fig2_fss.svg",
    ] {
        if out.join(name).exists() {
            assert!(listed.contains(&name), "{name} not listed in summary.json");
        }
    }
}

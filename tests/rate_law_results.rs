//! The committed campaign results (results/rate-law: partials, no dumps) merge into
//! curves and exponents in both threshold units, the way `make reproduce-rate-law` does.

use shearperc::analyze::{analyze, AnalyzeOptions, Quiet};
use shearperc::frame::ThresholdUnit;
use std::path::Path;

#[test]
fn committed_partials_merge_in_both_units() {
    let results = Path::new(env!("CARGO_MANIFEST_DIR")).join("results/rate-law");
    // One analysis holds one threshold grid, and each rate has its own: merge per rate.
    let inputs: Vec<_> = ["N2048", "N4096", "N8192", "N16384"]
        .iter()
        .map(|n| results.join(n).join("rate1e-3"))
        .collect();
    let dir = tempfile::tempdir().unwrap();
    for unit in [ThresholdUnit::Force, ThresholdUnit::MeanForce] {
        let out = dir.path().join(unit.as_str());
        let outcome = analyze(
            &AnalyzeOptions {
                inputs: inputs.clone(),
                out: out.clone(),
                threshold_unit: unit,
                figures: false,
                ..AnalyzeOptions::default()
            },
            &Quiet,
        )
        .unwrap();
        // Every committed run of this unit, at least three sizes at rate 1e-3.
        assert!(outcome.runs.len() >= 9, "{} runs", outcome.runs.len());
        let sizes = outcome
            .groups
            .iter()
            .filter(|g| g.key.rate == Some(1e-3))
            .count();
        assert!(sizes >= 3, "{sizes} sizes at rate 1e-3");
        let fit = outcome
            .fits
            .fits
            .iter()
            .find(|f| f.row.rate == 1e-3)
            .expect("rate 1e-3 fitted");
        assert!(
            fit.row.nu.is_finite() && fit.row.nu > 0.5,
            "nu {}",
            fit.row.nu
        );
        assert!(out.join("exponents.csv").is_file());
        let summary: serde_json::Value =
            serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
        assert_eq!(summary["threshold_unit"], unit.as_str());
        assert_eq!(summary["threshold_source"], "partial results");
    }
}

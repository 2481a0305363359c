//! The standard-library diagnostic scripts on inputs whose answer is known.

use std::fmt::Write as _;
use std::path::Path;

/// scripts/batch_means.py on a per_frame.csv whose two series are AR(1) with phi = 0.8
/// (tau_int = (1 + phi) / (2 (1 - phi)) = 4.5 frames): Sokal's tau_int and the batch
/// means at long blocks recover it; at blocks of 5 frames the batch means fall short
/// (the block means are correlated), which is what the script is there to show.
#[test]
fn batch_means_recovers_the_correlation_time_of_an_ar1_series() {
    let phi: f64 = 0.8;
    let exact = (1.0 + phi) / (2.0 * (1.0 - phi));
    let frames = 20_000;
    // a fixed-seed xorshift for uniform noise (tau_int depends only on phi)
    let mut state: u64 = 0x9E37_79B9_7F4A_7C15;
    let mut uniform = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    let (mut first, mut chi) = (0.0, 0.0);
    let mut csv = String::from(
        "run,n_particles,rate,timestep,f_t,wrap_x,wrap_y,wrap_both,largest,largest_wrap,chi_sum,first_spanning_force\n",
    );
    for frame in 0..frames {
        first = phi * first + uniform();
        chi = phi * chi + uniform();
        // two thresholds: one always spanning (outside the band), one spanning half the
        // frames (inside it), which carries the chi series
        for (f_t, wrap, chi_sum) in [(0.1, 1, 0.0), (0.2, frame % 2, 1000.0 + 100.0 * chi)] {
            writeln!(
                csv,
                "run0,100,0.001,{frame},{f_t},{wrap},{wrap},{wrap},1,1,{chi_sum},{}",
                0.15 + 0.01 * first
            )
            .unwrap();
        }
    }
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("per_frame.csv");
    std::fs::write(&path, csv).unwrap();
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/batch_means.py");
    let out = std::process::Command::new("python3")
        .arg(script)
        .arg(&path)
        .args(["5", "200"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let table = String::from_utf8_lossy(&out.stdout);
    let rows: Vec<Vec<f64>> = table
        .lines()
        .filter(|l| l.starts_with("| run0 "))
        .map(|l| {
            l.split('|')
                .map(str::trim)
                .skip(5)
                .filter_map(|c| c.parse().ok())
                .collect()
        })
        .collect();
    assert_eq!(rows.len(), 2, "two series expected\n{table}");
    for row in &rows {
        let (tau, short, long) = (row[0], row[1], row[2]);
        assert!(
            (tau - exact).abs() < 0.15 * exact,
            "tau_int {tau} vs {exact}\n{table}"
        );
        assert!(
            (long - exact).abs() < 0.3 * exact,
            "tau_B(200) {long} vs {exact}\n{table}"
        );
        assert!(
            short < 0.8 * exact,
            "tau_B(5) {short} should fall short of {exact}\n{table}"
        );
    }
}

//! `make reproduce-slow-end` (scripts/reproduce_slow_end.sh) on the committed partials
//! (results/slow-end with rigid clusters, results/rate-law): its REPORT.md holds the
//! cost, both transitions frame by frame and the combination across rates, and the
//! quantities that do not depend on the threshold unit agree between the two units.

mod common;

use std::collections::HashMap;
use std::path::Path;

/// The rows of the "frame by frame" table of one unit's section, keyed by (N, rate).
fn transition_rows(section: &str) -> HashMap<(String, String), Vec<String>> {
    section
        .lines()
        .skip_while(|l| !l.starts_with("### Force chains and rigid clusters, frame by frame"))
        .skip_while(|l| !l.starts_with("|---"))
        .skip(1)
        .take_while(|l| l.starts_with('|'))
        .map(|l| {
            let cells: Vec<String> = l.split('|').map(|c| c.trim().to_string()).collect();
            ((cells[1].clone(), cells[2].clone()), cells)
        })
        .collect()
}

/// The mean of a `mean ± error` cell.
/// Whether two cells print the same mean. Each is rounded to the digits of its own
/// error, and the errors differ between units (their block lengths do), so they agree
/// within half a unit of the coarser one's last digit: 0.00774 and 0.007745 agree,
/// 0.00774 and 0.00776 do not.
fn same_mean(a: &str, b: &str) -> bool {
    let decimals = |cell: &str| {
        let v = cell.split('±').next().unwrap().trim();
        v.split_once('.').map_or(0, |(_, d)| d.len()) as i32
    };
    let half_unit = 0.5 * 10f64.powi(-decimals(a).min(decimals(b)));
    (mean(a) - mean(b)).abs() <= half_unit * (1.0 + 1e-9)
}

fn mean(cell: &str) -> f64 {
    cell.split('±')
        .next()
        .unwrap()
        .trim()
        .parse()
        .unwrap_or(f64::NAN)
}

#[test]
fn reproduce_slow_end_writes_its_report_from_the_committed_partials() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("slow-end");
    common::run_script(
        "reproduce_slow_end.sh",
        &[
            &root.join("results/slow-end"),
            &root.join("results/rate-law"),
            &out,
        ],
    );
    let report = std::fs::read_to_string(out.join("REPORT.md")).unwrap();
    for section in [
        "## What the slow-end runs cost",
        "## In the force unit",
        "## In the mean-force unit",
        "### Force chains: exponents at every fitted rate",
        "### The crossover, rc and nu0 free",
        "### The rate law at the paper's rc, nu0 = 1.21",
    ] {
        assert!(report.contains(section), "no {section:?} in\n{report}");
    }
    // the systematic-error budget: every fitted rate's nu as value ± stat ± syst, with
    // the strain-cut and threshold-unit axes measured (two cuts, at least one unit)
    let budget = report
        .split_once("## The systematic-error budget (force unit)")
        .unwrap_or_else(|| panic!("no budget in\n{report}"))
        .1;
    for rate in ["0.001", "0.0001", "0.00001"] {
        let row = budget
            .lines()
            .find(|l| l.starts_with(&format!("| {rate} | nu |")))
            .unwrap_or_else(|| panic!("no nu at {rate} in\n{budget}"));
        let cells: Vec<&str> = row.split('|').map(str::trim).collect();
        assert_eq!(cells[3].matches('±').count(), 2, "{row}");
        assert!(
            cells[4].ends_with("(2)") && !cells[6].starts_with('–'),
            "{row}"
        );
    }
    // the realization check (issue 27.5): at every fast rate (4 realizations over the
    // same sizes) each exponent is checked, and a stat error is the bootstrap's times
    // the ratio exactly where the ratio is above 1.6, with a note saying so
    let rows: Vec<serde_json::Value> =
        serde_json::from_slice(&std::fs::read(out.join("systematics/systematics.json")).unwrap())
            .unwrap();
    let mut inflated = 0;
    for r in &rows {
        let rate = r["rate"].as_f64().unwrap();
        let check = &r["realization_check"];
        if rate >= 1e-4 {
            assert_eq!(check["realizations"], 4, "{r}");
        }
        let (stat, boot) = (
            r["stat"].as_f64().unwrap(),
            r["stat_bootstrap"].as_f64().unwrap(),
        );
        match check["ratio"].as_f64() {
            Some(ratio) if ratio > 1.6 => {
                inflated += 1;
                assert!((stat - boot * ratio).abs() < 1e-12 * stat, "{r}");
                assert!(r["note"].as_str().unwrap().contains("stat x"), "{r}");
            }
            _ => assert_eq!(stat, boot, "{r}"),
        }
    }
    assert!(inflated > 0, "no quantity inflated: {rows:?}");
    // the spread behind that check, in the report: the four realizations of 1e-5 fitted
    // alone over N = 2048-8192, nu's values and their sd against the median error
    let spread = report
        .split_once("## Error bars against the spread of the realizations")
        .unwrap_or_else(|| panic!("no realization spread in\n{report}"))
        .1;
    let nu = spread
        .lines()
        .find(|l| l.starts_with("| force | 1e-05 | 2048-8192 (3) |") && l.contains("| nu |"))
        .unwrap_or_else(|| panic!("no nu at 1e-5 in\n{spread}"));
    let cells: Vec<&str> = nu.split('|').map(str::trim).collect();
    assert_eq!(cells[4], "4", "{nu}");
    assert_eq!(cells[6].split(", ").count(), 4, "{nu}");
    // the cost: every committed slow-end run's log counted
    let runs = std::fs::read_dir(root.join("results/slow-end"))
        .unwrap()
        .flatten()
        .filter(|n| n.file_name().to_string_lossy().starts_with('N'))
        .flat_map(|n| std::fs::read_dir(n.path()).unwrap().flatten())
        .flat_map(|r| std::fs::read_dir(r.path()).unwrap().flatten())
        .filter(|r| r.path().join("log.lammps.gz").is_file())
        .count();
    let counted: usize = report
        .lines()
        .skip_while(|l| !l.starts_with("## What the slow-end runs cost"))
        .skip_while(|l| !l.starts_with("|---"))
        .skip(1)
        .take_while(|l| l.starts_with('|'))
        .map(|l| {
            l.split('|')
                .nth(3)
                .unwrap()
                .trim()
                .parse::<usize>()
                .unwrap()
        })
        .sum();
    assert_eq!(counted, runs, "{report}");
    let (force, mean_force) = report.split_once("## In the mean-force unit").unwrap();
    let (f_rows, m_rows) = (transition_rows(force), transition_rows(mean_force));
    // the rank unit, at the rates whose every run has its rank partial (all committed
    // slow-end runs since issue 27): the same per-frame degrees and spanning clusters,
    // the rigid clusters spanning at a larger kept fraction q than the force chains
    let (_, rank) = report
        .split_once("## In the rank unit")
        .unwrap_or_else(|| panic!("no rank section in\n{report}"));
    let r_rows = transition_rows(rank);
    assert!(!r_rows.is_empty(), "no rank-unit transitions\n{report}");
    for (key, r) in &r_rows {
        let f = &f_rows[key];
        for column in [5, 7, 9, 10, 11] {
            assert!(
                same_mean(&f[column], &r[column]),
                "rank {key:?} column {column}: {} against {}",
                f[column],
                r[column]
            );
        }
        let (q_chains, q_rigid) = (mean(&r[4]), mean(&r[6]));
        assert!(
            0.0 < q_chains && q_chains < q_rigid && q_rigid < 1.0,
            "{key:?}: {r:?}"
        );
    }
    let slow: Vec<_> = f_rows.iter().filter(|(_, c)| c[6] != "–").collect();
    assert!(!slow.is_empty(), "no group with rigid clusters\n{report}");
    for (key, f) in slow {
        let m = &m_rows[key];
        // the kept fractions, hence the mean degrees, and the spanning cluster are
        // blind to each frame's force scale: the same means in both units
        for column in [5, 7, 9, 10, 11] {
            assert!(
                same_mean(&f[column], &m[column]),
                "{key:?} column {column}: {} against {}",
                f[column],
                m[column]
            );
        }
        let (z_chains, z_rigid) = (mean(&f[5]), mean(&f[7]));
        assert!(z_chains > 0.0 && z_chains < z_rigid, "{key:?}: {f:?}");
        // rigid clusters span later (lower f_t) than the force chains
        assert!(mean(&f[6]) < mean(&f[4]), "{key:?}: {f:?}");
        for column in [9, 10, 11] {
            let x = mean(&f[column]);
            assert!((0.0..=1.0).contains(&x), "{key:?} column {column}: {x}");
        }
    }
    // Fig. 3 across the rates, and the slowest slow rate's Figs. 1-2
    assert!(out
        .join("force/all-rates/figures/fig3_exponents.png")
        .is_file());
    assert!(report.contains("![fig2_fss.png]"), "{report}");
    // and the rigid clusters' own Fig. 2 of the same frames
    assert!(report.contains("![fig2_fss_rigid.png]"), "{report}");

    // per_frame.csv carries the same per-frame records: the mean of each frame's
    // spanning cluster / N over the per-frame rows is the summary's, and every rigid
    // fraction is a fraction
    let n2048 = tmp.path().join("n2048");
    common::run_tool(
        env!("CARGO_BIN_EXE_shearperc-analyze"),
        &[
            root.join("results/slow-end/N2048/rate1e-5")
                .to_str()
                .unwrap(),
            "--rigidity",
            "--per-frame",
            "--no-figures",
            "--no-fit",
            "-q",
            "--out",
            n2048.to_str().unwrap(),
        ],
    );
    let csv = std::fs::read_to_string(n2048.join("per_frame.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let at = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (run, ts, particles, largest, rigid) = (
        at("run"),
        at("timestep"),
        at("spanning_cluster_particles"),
        at("spanning_cluster_largest_rigid_fraction"),
        at("spanning_cluster_rigid_fraction"),
    );
    let mut frames = std::collections::BTreeMap::new();
    for line in lines {
        let v: Vec<&str> = line.split(',').collect();
        let key = (v[run].to_string(), v[ts].to_string());
        let p: f64 = v[particles].parse().unwrap();
        for column in [largest, rigid] {
            let x: f64 = v[column].parse().unwrap();
            assert!((0.0..=1.0).contains(&x), "{line}");
        }
        frames.insert(key, p / 2048.0);
    }
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(n2048.join("summary.json")).unwrap()).unwrap();
    let expected = summary["groups"][0]["transitions"]["spanning_cluster"]["particle_fraction"]
        ["mean"]
        .as_f64()
        .unwrap();
    let mean = frames.values().sum::<f64>() / frames.len() as f64;
    assert!((mean - expected).abs() < 1e-12, "{mean} vs {expected}");
}

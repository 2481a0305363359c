//! The committed campaign results (results/rate-law: partials, no dumps) merge into
//! curves and exponents in both threshold units, the way `make reproduce-rate-law` does.

mod common;

use shearperc::analyze::{analyze, AnalyzeOptions, Quiet};
use shearperc::frame::thresholds::ThresholdUnit;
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
        // the transition width, a second estimator of nu from the same frames: it agrees
        // with the P_s collapse within 3 combined sigmas in the analysis' own unit, and
        // the frames' stress spread shrinks as N^{-1/2} (the central limit)
        let scaling = summary["width_scaling"]
            .as_array()
            .unwrap()
            .iter()
            .find(|w| w["rate"] == 1e-3)
            .expect("width scaling at rate 1e-3");
        let own = &scaling[match unit {
            ThresholdUnit::Force => "force",
            ThresholdUnit::MeanForce => "mean_force",
            ThresholdUnit::Rank => "rank",
        }];
        let (nu, err) = (own["nu"].as_f64().unwrap(), own["nu_err"].as_f64().unwrap());
        assert!(
            (nu - fit.row.nu).abs() < 3.0 * err.hypot(fit.row.nu_err),
            "{unit:?}: width nu {nu}({err}) vs collapse {}({})",
            fit.row.nu,
            fit.row.nu_err
        );
        let stress = scaling["of_mean_force"]["slope"].as_f64().unwrap();
        assert!((stress + 0.5).abs() < 0.1, "sd(<f>) ~ N^{stress}");
        // and `shearperc report` shows them beside the collapse
        let report = shearperc::output::report_md::build(&out, None).unwrap();
        let section = report
            .split("### nu from the width of the transition")
            .nth(1)
            .unwrap_or_else(|| panic!("no width section in\n{report}"));
        assert!(section.contains("| 0.001 | 2048–"), "{section}");
        // the third estimator, pair by pair (issue 27.3): every consecutive pair of sizes
        // at 1e-3 crosses inside the grid and gives a finite nu from P_s and from the
        // spread of f*, whose mean over the pairs is within 0.5 of the width fit's nu (the
        // same spread, pair by pair; at 1e-3 the pairs drift from 1.2 to 2.5)
        let pairs: Vec<&serde_json::Value> = summary["quotient"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|p| p["rate"] == 1e-3)
            .collect();
        let of = |name: &str| -> Vec<&serde_json::Value> {
            pairs
                .iter()
                .copied()
                .filter(|p| p["observable"] == name)
                .collect()
        };
        assert_eq!(of("P_s").len(), sizes - 1, "{pairs:?}");
        let grid = summary["thresholds"].as_array().unwrap();
        let (lo, hi) = (
            grid[0].as_f64().unwrap(),
            grid[grid.len() - 1].as_f64().unwrap(),
        );
        for p in of("P_s") {
            let x = p["crossing"].as_f64().unwrap();
            assert!(lo < x && x < hi && p["nu"].as_f64().unwrap() > 0.5, "{p}");
        }
        let spread = of("f*_spread");
        assert_eq!(spread.len(), sizes - 1);
        let mean_nu = spread
            .iter()
            .map(|p| p["nu"].as_f64().unwrap())
            .sum::<f64>()
            / spread.len() as f64;
        let width_nu = own["nu"].as_f64().unwrap();
        assert!(
            (mean_nu - width_nu).abs() < 0.5,
            "pairs {mean_nu}, width {width_nu}"
        );
        assert!(
            report.contains("### nu pair by pair (no collapse)"),
            "{report}"
        );
    }
    // both units' analyses measure the same widths (the frames are the same; only the
    // block lengths, hence the errors, differ)
    let widths = |unit: &str| -> Vec<serde_json::Value> {
        let s: serde_json::Value = serde_json::from_slice(
            &std::fs::read(dir.path().join(unit).join("summary.json")).unwrap(),
        )
        .unwrap();
        s["groups"]
            .as_array()
            .unwrap()
            .iter()
            .map(|g| g["transition_width"].clone())
            .collect()
    };
    let (force, mean_force) = (widths("force"), widths("mean-force"));
    assert_eq!(force.len(), mean_force.len());
    for (a, b) in force.iter().zip(&mean_force) {
        for key in [
            "width_force",
            "width_mean_force",
            "width_of_mean_force",
            "correlation",
        ] {
            let (x, y) = (a[key].as_f64().unwrap(), b[key].as_f64().unwrap());
            assert!((x - y).abs() < 1e-9 * x.abs(), "{key}: {x} vs {y}");
        }
    }
}

/// `shearperc drift` on the committed rate-1e-3 results: the tail from the smallest
/// size is the analysis' own fit (the same groups and bootstrap seeds) and the tail
/// from the next size agrees with its refit without the smallest within a quarter of
/// the fit's error, every window of three
/// consecutive sizes is there, and the figure is drawn.
#[test]
fn drift_tails_reproduce_the_full_fit_and_its_refit_without_the_smallest() {
    let results = Path::new(env!("CARGO_MANIFEST_DIR")).join("results/rate-law");
    let mut inputs: Vec<_> = std::fs::read_dir(&results)
        .unwrap()
        .map(|e| e.unwrap().path().join("rate1e-3"))
        .filter(|p| p.is_dir())
        .collect();
    inputs.sort();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("merged");
    let outcome = analyze(
        &AnalyzeOptions {
            inputs,
            out: out.clone(),
            figures: false,
            ..AnalyzeOptions::default()
        },
        &Quiet,
    )
    .unwrap();
    let full = &outcome
        .fits
        .fits
        .iter()
        .find(|f| f.row.rate == 1e-3)
        .unwrap()
        .row;
    let mut sizes: Vec<usize> = outcome.groups.iter().map(|g| g.key.n_particles).collect();
    sizes.sort_unstable();
    let drift_dir = dir.path().join("drift");
    let status = common::shearperc()
        .arg("drift")
        .arg(&out)
        .arg("--out")
        .arg(&drift_dir)
        .status()
        .unwrap();
    assert!(status.success());
    let text = std::fs::read_to_string(drift_dir.join("drift.csv")).unwrap();
    let rows = shearperc::output::exponents_csv::parse(&text).unwrap();
    let sets: Vec<&str> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap())
        .collect();
    let tail = |n: usize| {
        rows.iter()
            .zip(&sets)
            .find(|(r, s)| **s == "from" && r.n_min == n)
            .map(|(r, _)| r)
            .unwrap()
    };
    let all = tail(sizes[0]);
    assert_eq!(
        (all.nu, all.f_c, all.n_sizes),
        (full.nu, full.f_c, sizes.len())
    );
    if sizes.len() >= 4 {
        // The analysis' refit without the smallest size starts its minimiser from the
        // full fit, drift from scratch. The collapse minimum is flat, so the two land
        // at slightly different points of it: with four sizes 5e-7 apart in nu, with
        // the six committed at 1e-3 0.009 (0.08 of nu's error) and 0.03 f_c errors
        // apart. They must agree well inside the fit's own error.
        let without = tail(sizes[1]);
        assert!(
            (without.nu - full.nu_without_smallest).abs() <= 0.25 * without.nu_err,
            "{} {} +- {}",
            without.nu,
            full.nu_without_smallest,
            without.nu_err
        );
        assert!(
            (without.f_c - full.f_c_without_smallest).abs() <= 0.25 * without.f_c_err,
            "{} {} +- {}",
            without.f_c,
            full.f_c_without_smallest,
            without.f_c_err
        );
        let windows = sets.iter().filter(|s| **s == "window").count();
        assert_eq!(windows, sizes.len() - 3, "{sets:?}");
    }
    assert!(drift_dir.join("fig_drift_rate1e-3.png").is_file());
}

/// `make reproduce-rate-law` itself (scripts/reproduce_rate_law.sh) on the committed
/// partials: its REPORT.md holds every section the issue asks for, with numbers.
#[test]
fn reproduce_rate_law_writes_its_report_from_the_committed_partials() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("rate-law");
    common::run_script(
        "reproduce_rate_law.sh",
        &[&root.join("results/rate-law"), &out],
    );
    let report = std::fs::read_to_string(out.join("REPORT.md")).unwrap();
    for section in [
        "## The start-up transient",
        "## Exponents in both threshold units",
        "## Error bars against the spread of the realizations",
        "## Finite-size drift",
        "## The rate law across rates",
        "## The force scale against the rate (N = 2048)",
        "## The collapses recomputed independently",
        "## The width of the transition",
        "## What the campaign cost",
    ] {
        assert!(report.contains(section), "no {section:?} in\n{report}");
    }
    // the groups table gives each (N, rate) its effectively independent frames,
    // sum over runs of frames / (2 tau_int): fewer than the frames kept, more than none
    let group = report
        .lines()
        .find(|l| l.starts_with("| 2048 | 0.001 |"))
        .unwrap_or_else(|| panic!("no group row of N = 2048 at 1e-3\n{report}"));
    let cells: Vec<&str> = group.split('|').map(str::trim).collect();
    let (kept, independent): (f64, f64) = (cells[4].parse().unwrap(), cells[6].parse().unwrap());
    assert!(independent > 0.0 && independent < kept, "{group}");
    // the start-up check: N = 65536 at 1e-3 shows the transient with every frame kept,
    // and not once the frames sheared less than the cut are left out
    let row = report
        .lines()
        .skip_while(|l| !l.starts_with("## The start-up transient"))
        .find(|l| l.starts_with("| 65536 | 0.001 |"))
        .unwrap_or_else(|| panic!("no start-up row of N = 65536\n{report}"));
    let cells: Vec<&str> = row.split('|').map(str::trim).collect();
    assert!(
        cells[3].parse::<u64>().unwrap() > 0,
        "no frames left out: {row}"
    );
    assert!(cells[4].contains("**transient**"), "{row}");
    assert!(!cells[6].contains("**transient**"), "{row}");
    // scripts/collapse_check.py recomputed both collapses of every fitted rate in both
    // units (the script stops the reproduction on a mismatch; here: every row is there)
    let checked = report
        .lines()
        .filter(|l| {
            l.contains("/rate") && (l.contains("| beta/nu |") || l.contains("| gamma/nu |"))
        })
        .count();
    assert!(
        checked >= 16,
        "{checked} collapse checks (4 rates x 2 units x 2)\n{report}"
    );
    assert!(!report.contains("**differs**"), "{report}");
    // rate 1e-3 has four realizations: each fitted alone, nu's spread against its errors
    assert!(
        report
            .lines()
            .any(|l| l.starts_with("| force | 0.001 |") && l.contains("| nu |")),
        "no realization spread of nu at 1e-3\n{report}"
    );
    // eta three ways (g(r), 2 beta/nu and 2 - gamma/nu) beside each other per rate
    for column in [
        "| eta g(r) |",
        "| eta = 2 beta/nu |",
        "| eta = 2 - gamma/nu |",
    ] {
        assert!(report.contains(column), "no {column:?} in\n{report}");
    }
    // three rates above rc are committed: the law is fitted in both units
    for unit in ["force", "mean-force"] {
        assert!(
            report.contains(&format!("- {unit}: nu - 1.21 = a x^b with a = ")),
            "{unit}: law not fitted\n{report}"
        );
        for figure in ["fig5_rate_law.png", "fig_widths.png"] {
            assert!(out
                .join(unit)
                .join("all-rates/figures")
                .join(figure)
                .is_file());
        }
    }
    // and through the transition widths' nu, without a collapse, in both units
    assert!(
        report.contains("The law nu - 1.21 = a x^b through these width nu")
            && !report.contains("mean-force not fitted"),
        "no width law\n{report}"
    );
    let widths: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(out.join("force/all-rates/rate_law_widths.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(widths["mean_force_points"].as_array().unwrap().len(), 4);
    assert!(widths["mean_force"]["b"].as_f64().unwrap() > 0.0);
    // the cost comes from the committed LAMMPS logs, in CPU-hours
    let measured = report
        .lines()
        .find(|l| l.starts_with("Measured: "))
        .unwrap_or_else(|| panic!("no measured cost in\n{report}"));
    let cpu_hours: f64 = measured["Measured: ".len()..]
        .split_whitespace()
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert!(cpu_hours > 1.0, "{measured}");

    // `make reproduce-small`'s last step puts this on top of the small sweep's report
    // (scripts/paper_first.sh): Figs. 1-5 and the exponents beside the paper's first,
    // the small sweep's own report after, whole
    let small = tmp.path().join("small");
    std::fs::create_dir_all(&small).unwrap();
    let body = "# shearperc report\n\nthe small sweep's own numbers\n";
    std::fs::write(small.join("REPORT.md"), body).unwrap();
    common::run_script("paper_first.sh", &[&small.join("REPORT.md"), &out]);
    let combined = std::fs::read_to_string(small.join("REPORT.md")).unwrap();
    let (top, rest) = combined.split_once("# Your small fresh sweep").unwrap();
    assert_eq!(rest, "\n\nthe small sweep's own numbers\n");
    for fig in [
        "fig1_snapshots",
        "fig2_fss",
        "fig3_exponents",
        "fig4_eta",
        "fig5_rate_law",
    ] {
        let link = top
            .lines()
            .find(|l| l.starts_with(&format!("![{fig}](")))
            .unwrap_or_else(|| panic!("no {fig} in\n{top}"));
        let path = &link[fig.len() + 4..link.len() - 1];
        assert!(small.join(path).is_file(), "{link}: no file");
    }
    for unit in ["mean-force", "force"] {
        assert!(
            top.contains(&format!("## The campaign, {unit} unit")),
            "{top}"
        );
    }
    assert!(
        top.contains("| 0.001 |") && top.contains("(paper: a = 0.027(4), b = 0.73(4))"),
        "{top}"
    );

    // the collapse check fails when an exponent is not where the collapse puts it:
    // rate 2e-4's curves with gamma/nu moved by 0.01 in its exponents.csv
    let tampered = tmp.path().join("tampered");
    std::fs::create_dir_all(&tampered).unwrap();
    let fitted = out.join("force/rate2e-4");
    std::fs::copy(fitted.join("curves.csv"), tampered.join("curves.csv")).unwrap();
    let exponents = std::fs::read_to_string(fitted.join("exponents.csv")).unwrap();
    let mut lines = exponents.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let column = header.iter().position(|h| *h == "gamma_over_nu").unwrap();
    let mut row: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    row[column] = (row[column].parse::<f64>().unwrap() + 0.01).to_string();
    std::fs::write(
        tampered.join("exponents.csv"),
        format!("{}\n{}\n", header.join(","), row.join(",")),
    )
    .unwrap();
    let check = std::process::Command::new("python3")
        .arg(root.join("scripts/collapse_check.py"))
        .arg(&tampered)
        .output()
        .unwrap();
    assert!(!check.status.success(), "a moved gamma/nu passed the check");
    let table = String::from_utf8_lossy(&check.stdout);
    let flagged: Vec<&str> = table
        .lines()
        .filter(|l| l.contains("**differs**"))
        .collect();
    assert_eq!(flagged.len(), 1, "{table}");
    assert!(flagged[0].contains("| gamma/nu |"), "{table}");
}

/// Why the chi collapse fails at 1e-3 (issue 27.5), on the committed partials (force
/// unit, every size N = 2048-65536): pair by pair, the chi peaks' gamma/nu is not one
/// number (chi^2/dof of the five pairs about their weighted mean measured 15.8, with
/// N = 16384's peak low against both neighbours: 8192 -> 16384 gives 1.40(7), 16384 ->
/// 32768 2.09(7)). Analyzing every size over one strain window (2 to 4.3, what N = 65536
/// covers) halves the collapse's S (12.9 -> 6.2) but keeps the dip at N = 16384.
#[test]
fn the_chi_collapse_at_1e3_fails_pair_by_pair() {
    let results = Path::new(env!("CARGO_MANIFEST_DIR")).join("results/rate-law");
    let inputs: Vec<_> = ["N2048", "N4096", "N8192", "N16384", "N32768", "N65536"]
        .iter()
        .map(|n| results.join(n).join("rate1e-3"))
        .collect();
    let dir = tempfile::tempdir().unwrap();
    let run = |name: &str, max_strain: Option<f64>| {
        let out = dir.path().join(name);
        let outcome = analyze(
            &AnalyzeOptions {
                inputs: inputs.clone(),
                out: out.clone(),
                figures: false,
                discard_strain: Some(2.0),
                max_strain,
                ..AnalyzeOptions::default()
            },
            &Quiet,
        )
        .unwrap();
        let summary: serde_json::Value =
            serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
        let peaks: Vec<(u64, f64, f64)> = summary["quotient_amplitudes"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|p| p["observable"] == "chi peak")
            .map(|p| {
                (
                    p["n_small"].as_u64().unwrap(),
                    p["value"].as_f64().unwrap(),
                    p["value_err"].as_f64().unwrap(),
                )
            })
            .collect();
        let s_chi = outcome.fits.fits[0].row.quality_chi;
        (peaks, s_chi)
    };
    let chi2_per_dof = |peaks: &[(u64, f64, f64)]| {
        let w: Vec<f64> = peaks.iter().map(|p| p.2.powi(-2)).collect();
        let mean = peaks.iter().zip(&w).map(|(p, w)| p.1 * w).sum::<f64>() / w.iter().sum::<f64>();
        let chi2: f64 = peaks
            .iter()
            .zip(&w)
            .map(|(p, w)| (p.1 - mean).powi(2) * w)
            .sum();
        chi2 / (peaks.len() - 1) as f64
    };
    let dip = |peaks: &[(u64, f64, f64)]| {
        let at = |n: u64| peaks.iter().find(|p| p.0 == n).copied().unwrap();
        let (below, above) = (at(8192), at(16384));
        (above.1 - below.1) / below.2.hypot(above.2)
    };
    let (all, s_all) = run("cut2", None);
    let (window, s_window) = run("window", Some(4.3));
    eprintln!("strain >= 2: {all:?} S {s_all}; strain 2-4.3: {window:?} S {s_window}");
    assert_eq!(all.len(), 5, "every consecutive pair has two chi peaks");
    assert!(chi2_per_dof(&all) > 4.0, "{all:?}");
    assert!(s_window < 0.7 * s_all, "S {s_all} -> {s_window}");
    assert!(dip(&all) > 3.0 && dip(&window) > 3.0, "{all:?} {window:?}");
}

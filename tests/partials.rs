//! Per-run partial results: analyzing runs one at a time and merging the partials
//! gives the same files as one analysis of all the dumps; partials that do not belong
//! together are refused naming both files.

mod common;

use shearperc::analyze::{analyze, AnalyzeOptions, Quiet};
use shearperc::frame::thresholds::parse_thresholds;
use std::path::{Path, PathBuf};

const GRID: &str = "lin:0.005:0.03:64";

fn options(inputs: Vec<PathBuf>, out: &Path, grid: &str) -> AnalyzeOptions {
    AnalyzeOptions {
        inputs,
        out: out.to_path_buf(),
        thresholds: Some(parse_thresholds(grid).unwrap()),
        cache: false,
        ..AnalyzeOptions::default()
    }
}

fn partial_of(run: &Path, dest: &Path, grid: &str) {
    let o = AnalyzeOptions {
        partial: Some(dest.to_path_buf()),
        figures: false,
        ..options(vec![run.to_path_buf()], Path::new("unused"), grid)
    };
    analyze(&o, &Quiet).unwrap();
    assert!(dest.is_file());
}

fn read(p: &Path) -> Vec<u8> {
    std::fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

fn data_small_runs() -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("data_small");
    let mut runs: Vec<PathBuf> = std::fs::read_dir(&root)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.join("run.json").is_file())
        .collect();
    runs.sort();
    runs
}

/// Real LAMMPS runs (data_small): curves.csv, the figures and the per-run summaries
/// are byte-identical whether the dumps are analyzed together or as merged partials.
#[test]
fn merged_partials_of_real_runs_equal_one_analysis() {
    let dir = tempfile::tempdir().unwrap();
    let runs = data_small_runs();
    assert_eq!(runs.len(), 3);
    for r in &runs {
        let name = r.file_name().unwrap().to_string_lossy().into_owned();
        partial_of(
            r,
            &dir.path().join(format!("parts/{name}.partial.h5")),
            GRID,
        );
    }
    let single = dir.path().join("single");
    analyze(&options(runs.clone(), &single, GRID), &Quiet).unwrap();
    let merged = dir.path().join("merged");
    // No --thresholds: the grid comes from the partials.
    let o = AnalyzeOptions {
        thresholds: None,
        ..options(vec![dir.path().join("parts")], &merged, GRID)
    };
    analyze(&o, &Quiet).unwrap();
    for f in [
        "curves.csv",
        "figures/fig1_snapshots.png",
        "figures/fig1_snapshots.svg",
        "figures/fig2_fss.png",
        "figures/fig2_fss.svg",
    ] {
        assert!(
            read(&single.join(f)) == read(&merged.join(f)),
            "{f} differs between one analysis and merged partials"
        );
    }
    let summary = |d: &Path| -> serde_json::Value {
        serde_json::from_slice(&read(&d.join("summary.json"))).unwrap()
    };
    let (a, b) = (summary(&single), summary(&merged));
    for key in [
        "runs",
        "groups",
        "critical",
        "thresholds",
        "frames",
        "contacts",
    ] {
        assert_eq!(a[key], b[key], "summary.json {key}");
    }
    assert_eq!(a["runs"].as_array().unwrap().len(), 3);
    assert_eq!(b["threshold_source"], "partial results");
}

/// Lattice runs of three sizes, so the fits run: exponents.csv is identical too, and
/// run directories mix freely with partials.
#[test]
fn merged_partials_give_identical_exponents() {
    let dir = tempfile::tempdir().unwrap();
    let runs_root = dir.path().join("runs");
    common::write_lattice_ensemble(&runs_root, &[(8, 1), (12, 2), (16, 3)], 2, 40, 1e-4);
    let grid = "lin:0.3:0.7:41";
    let single = dir.path().join("single");
    analyze(
        &AnalyzeOptions {
            figures: false,
            ..options(vec![runs_root.clone()], &single, grid)
        },
        &Quiet,
    )
    .unwrap();
    // Partials for the L = 8 and 12 runs; the L = 16 runs stay dumps.
    let mut inputs = Vec::new();
    for l in [8, 12, 16] {
        for rep in 0..2 {
            let run = runs_root.join(format!("L{l}/r{rep}"));
            if l == 16 {
                inputs.push(run);
            } else {
                let p = dir.path().join(format!("parts/L{l}_r{rep}.partial.h5"));
                partial_of(&run, &p, grid);
                inputs.push(p);
            }
        }
    }
    let merged = dir.path().join("merged");
    analyze(
        &AnalyzeOptions {
            figures: false,
            ..options(inputs, &merged, grid)
        },
        &Quiet,
    )
    .unwrap();
    let exponents = read(&single.join("exponents.csv"));
    assert!(exponents.len() > 100, "exponents.csv was written");
    assert_eq!(exponents, read(&merged.join("exponents.csv")));
    assert_eq!(
        read(&single.join("curves.csv")),
        read(&merged.join("curves.csv"))
    );
}

fn error_of(o: &AnalyzeOptions) -> String {
    analyze(o, &Quiet).expect_err("refused").to_string()
}

#[test]
fn partials_that_do_not_belong_together_are_refused_naming_both() {
    let dir = tempfile::tempdir().unwrap();
    let runs = data_small_runs();
    let a = dir.path().join("a.partial.h5");
    let b = dir.path().join("b.partial.h5");
    partial_of(&runs[0], &a, GRID);
    partial_of(&runs[1], &b, "lin:0.005:0.03:32");
    let out = dir.path().join("out");
    let e = error_of(&AnalyzeOptions {
        thresholds: None,
        ..options(vec![a.clone(), b.clone()], &out, GRID)
    });
    assert!(
        e.contains("a.partial.h5") && e.contains("b.partial.h5"),
        "{e}"
    );
    assert!(e.contains("different options or thresholds"), "{e}");
    assert!(e.contains("threshold grid"), "names what differs: {e}");

    // The same run twice: as two partials, and as a partial beside its dumps.
    let a2 = dir.path().join("again/a.partial.h5");
    partial_of(&runs[0], &a2, GRID);
    let e = error_of(&AnalyzeOptions {
        thresholds: None,
        ..options(vec![a.clone(), a2], &out, GRID)
    });
    assert!(e.contains("same run"), "{e}");
    let e = error_of(&options(vec![a.clone(), runs[0].clone()], &out, GRID));
    assert!(e.contains("same run") && e.contains("a.partial.h5"), "{e}");

    // A grid other than the partials'.
    let e = error_of(&options(vec![a.clone()], &out, "lin:0.005:0.03:10"));
    assert!(
        e.contains("a.partial.h5") && e.contains("another threshold grid"),
        "{e}"
    );

    // --partial needs a grid, one run, and a name analyses will find.
    let e = error_of(&AnalyzeOptions {
        partial: Some(dir.path().join("c.partial.h5")),
        thresholds: None,
        ..options(vec![runs[0].clone()], &out, GRID)
    });
    assert!(e.contains("--thresholds"), "{e}");
    let e = error_of(&AnalyzeOptions {
        partial: Some(dir.path().join("c.partial.h5")),
        ..options(runs.clone(), &out, GRID)
    });
    assert!(e.contains("exactly one run"), "{e}");
    let e = error_of(&AnalyzeOptions {
        partial: Some(dir.path().join("c.h5")),
        ..options(vec![runs[0].clone()], &out, GRID)
    });
    assert!(e.contains(".partial.h5"), "{e}");
}

/// A partial whose writer died is never taken for a finished one: the temporary file
/// is not found as an input, and a file without the closing mark is refused.
#[test]
fn unfinished_partials_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let runs = data_small_runs();
    let good = dir.path().join("good.partial.h5");
    partial_of(&runs[0], &good, GRID);
    // What a killed writer leaves: the staged name, ignored by discovery.
    std::fs::copy(&good, dir.path().join(".x.partial.h5.partial-999")).unwrap();
    // A file under a partial's name that never got its closing mark.
    let cut = dir.path().join("cut/cut.partial.h5");
    std::fs::create_dir_all(cut.parent().unwrap()).unwrap();
    {
        let f = hdf5::File::create(&cut).unwrap();
        let s: hdf5::types::VarLenUnicode = shearperc::output::partial::SCHEMA.parse().unwrap();
        f.new_attr::<hdf5::types::VarLenUnicode>()
            .create("schema")
            .unwrap()
            .write_scalar(&s)
            .unwrap();
        f.new_attr::<u32>()
            .create("schema_version")
            .unwrap()
            .write_scalar(&shearperc::output::partial::SCHEMA_VERSION)
            .unwrap();
    }
    let e = shearperc::output::partial::read(&cut)
        .expect_err("refused")
        .to_string();
    assert!(
        e.contains("unfinished") && e.contains("cut.partial.h5"),
        "{e}"
    );
    let out = dir.path().join("out");
    let e = error_of(&AnalyzeOptions {
        thresholds: None,
        ..options(vec![dir.path().to_path_buf()], &out, GRID)
    });
    assert!(e.contains("unfinished"), "{e}");
    // Without the cut file the directory merges (the staged leftover is not an input).
    std::fs::remove_file(&cut).unwrap();
    let outcome = analyze(
        &AnalyzeOptions {
            thresholds: None,
            figures: false,
            ..options(vec![dir.path().to_path_buf()], &out, GRID)
        },
        &Quiet,
    )
    .unwrap();
    assert_eq!(outcome.runs.len(), 1);
}

/// A partial of an incomplete run (here: a copy of a data_small run without its
/// DONE) is written only with --allow-incomplete, records it, and a merge of it
/// fails unless --allow-incomplete, listing the run in summary.json (issue 13).
#[test]
fn incompleteness_is_carried_through_partials() {
    let dir = tempfile::tempdir().unwrap();
    let source = &data_small_runs()[0];
    let run = dir.path().join("undone");
    std::fs::create_dir_all(&run).unwrap();
    for name in ["atoms.dump.gz", "pairs.dump.gz", "run.json"] {
        std::fs::copy(source.join(name), run.join(name)).unwrap();
    }
    let dest = dir.path().join("p/undone.partial.h5");
    let e = error_of(&AnalyzeOptions {
        partial: Some(dest.clone()),
        figures: false,
        ..options(vec![run.clone()], Path::new("unused"), GRID)
    });
    assert!(
        e.contains("no DONE") && e.contains("--allow-incomplete"),
        "{e}"
    );
    assert!(
        !dest.exists(),
        "no partial of an incomplete run without the flag"
    );
    analyze(
        &AnalyzeOptions {
            partial: Some(dest.clone()),
            figures: false,
            allow_incomplete: true,
            ..options(vec![run.clone()], Path::new("unused"), GRID)
        },
        &Quiet,
    )
    .unwrap();
    let stored = shearperc::output::partial::read(&dest).unwrap();
    assert_eq!(stored.result.run.done, Some(false));
    // the merge, from the partial alone (the run's dumps removed)
    std::fs::remove_dir_all(&run).unwrap();
    let out = dir.path().join("merged");
    let merge = AnalyzeOptions {
        thresholds: None,
        figures: false,
        ..options(vec![dest.clone()], &out, GRID)
    };
    let e = error_of(&merge);
    assert!(e.contains("incomplete") && e.contains("no DONE"), "{e}");
    let summary: serde_json::Value =
        serde_json::from_slice(&read(&out.join("summary.json"))).unwrap();
    assert_eq!(summary["complete"], false);
    assert_eq!(summary["incomplete_runs"][0]["done"], false);
    assert_eq!(summary["incomplete_runs"][0]["frames"], 50);
    analyze(
        &AnalyzeOptions {
            allow_incomplete: true,
            ..merge
        },
        &Quiet,
    )
    .unwrap();
}

/// `--discard-strain`: real runs (data_small) analyzed from their dumps and from
/// merged partials give the same curves and summaries; the frames kept are exactly
/// those at strain >= S (from each frame's timestep), and P_s at every threshold is
/// the mean over just those frames of the full analysis' per-frame wrap flags.
#[test]
fn the_start_up_cut_is_the_same_from_dumps_and_from_partials() {
    const CUT: f64 = 2.0;
    let dir = tempfile::tempdir().unwrap();
    let runs = data_small_runs();
    for r in &runs {
        let name = r.file_name().unwrap().to_string_lossy().into_owned();
        partial_of(
            r,
            &dir.path().join(format!("parts/{name}.partial.h5")),
            GRID,
        );
    }
    let cut = |o: AnalyzeOptions| AnalyzeOptions {
        discard_strain: Some(CUT),
        figures: false,
        ..o
    };
    let single = dir.path().join("single");
    analyze(&cut(options(runs.clone(), &single, GRID)), &Quiet).unwrap();
    let merged = dir.path().join("merged");
    analyze(
        &cut(options(vec![dir.path().join("parts")], &merged, GRID)),
        &Quiet,
    )
    .unwrap();
    assert!(read(&single.join("curves.csv")) == read(&merged.join("curves.csv")));
    let summary = |d: &Path| -> serde_json::Value {
        serde_json::from_slice(&read(&d.join("summary.json"))).unwrap()
    };
    let (a, b) = (summary(&single), summary(&merged));
    assert_eq!(a["runs"], b["runs"]);
    assert_eq!(a["critical"], b["critical"]);

    // every frame of the full analysis, with its strain from run.json's rate and dt
    let full = dir.path().join("full");
    let o = AnalyzeOptions {
        per_frame: true,
        figures: false,
        ..options(runs.clone(), &full, GRID)
    };
    analyze(&o, &Quiet).unwrap();
    let per_frame = String::from_utf8(read(&full.join("per_frame.csv"))).unwrap();
    let mut kept_frames =
        std::collections::BTreeMap::<String, std::collections::BTreeSet<i64>>::new();
    // (run, f_t) -> (frames kept, frames kept that span)
    let mut spans = std::collections::BTreeMap::<(String, String), (u32, u32)>::new();
    for run in a["runs"].as_array().unwrap() {
        let dir = run["run"].as_str().unwrap();
        let config: serde_json::Value =
            serde_json::from_slice(&read(&Path::new(dir).join("run.json"))).unwrap();
        let (rate, dt) = (
            config["rate"].as_f64().unwrap(),
            config["dt"].as_f64().unwrap(),
        );
        let planned = config["configs"].as_u64().unwrap();
        let (frames, dropped) = (
            run["frames"].as_u64().unwrap(),
            run["discarded_frames"].as_u64().unwrap(),
        );
        assert_eq!(frames + dropped, planned, "{dir}");
        assert!(
            dropped > 0 && frames > 0,
            "{dir}: {dropped} dropped, {frames} kept"
        );
        for line in per_frame
            .lines()
            .skip(1)
            .filter(|l| l.starts_with(&format!("{dir},")))
        {
            let c: Vec<&str> = line.split(',').collect();
            let timestep: i64 = c[3].parse().unwrap();
            if rate * dt * timestep as f64 >= CUT {
                kept_frames
                    .entry(dir.to_string())
                    .or_default()
                    .insert(timestep);
                let e = spans
                    .entry((dir.to_string(), c[4].to_string()))
                    .or_default();
                e.0 += 1;
                e.1 += u32::from(c[5] == "1" || c[6] == "1");
            }
        }
        assert_eq!(
            kept_frames[dir].len() as u64,
            frames,
            "{dir}: frames at strain >= {CUT}"
        );
        assert_eq!(
            run["timesteps"][0].as_i64().unwrap(),
            *kept_frames[dir].first().unwrap(),
            "{dir}: first frame kept"
        );
    }
    // each data_small run is its own group (its own N or rate): P_s of the group is
    // the mean over the frames kept
    let curves = String::from_utf8(read(&single.join("curves.csv"))).unwrap();
    let header: Vec<&str> = curves.lines().next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let mut checked = 0;
    for line in curves.lines().skip(1) {
        let c: Vec<&str> = line.split(',').collect();
        let (n, rate, f_t) = (c[col("n_particles")], c[col("rate")], c[col("f_t")]);
        let run = runs
            .iter()
            .map(|r| r.display().to_string())
            .find(|r| {
                let config: serde_json::Value =
                    serde_json::from_slice(&read(&Path::new(r).join("run.json"))).unwrap();
                config["n_particles"].as_u64() == n.parse::<u64>().ok()
                    && config["rate"].as_f64() == rate.parse::<f64>().ok()
            })
            .unwrap();
        let (frames, spanning) = spans[&(run, f_t.to_string())];
        let p_s: f64 = c[col("P_s")].parse().unwrap();
        assert!(
            (p_s - spanning as f64 / frames as f64).abs() < 1e-12,
            "N {n} rate {rate} f_t {f_t}: P_s {p_s} against {spanning}/{frames}"
        );
        checked += 1;
    }
    assert!(checked > 100, "{checked} curve points checked");
}

//! `shearperc network` on a real LAMMPS run (data_small), checked by a tool that is not
//! ours: networkx reads the GraphML, finds the connected components of the kept bonds,
//! and they must be exactly our clusters (labels, sizes, the largest), with the kept
//! bonds exactly the contacts with f >= f_t; and the number of bonds and the largest
//! cluster agree with the analysis' per-frame observables at the same threshold.
//! networkx comes from scripts/setup.sh (target/py).

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn python() -> Option<PathBuf> {
    common::project_python("networkx")
}

const CHECK: &str = r#"
import sys, networkx as nx
g = nx.read_graphml(sys.argv[1])
t = float(sys.argv[2])
assert all(d["force"] >= t for _, _, d in g.edges(data=True)), "an edge below the threshold"
comps = sorted(nx.connected_components(g), key=len, reverse=True)
# every component is one of our clusters, with our label and size
for c in comps:
    labels = {g.nodes[n]["cluster"] for n in c}
    sizes = {g.nodes[n]["cluster_size"] for n in c}
    assert len(labels) == 1 and sizes == {len(c)}, (labels, sizes, len(c))
assert len({g.nodes[next(iter(c))]["cluster"] for c in comps}) == len(comps)
largest = [n for n, d in g.nodes(data=True) if d["largest"]]
assert len(largest) == len(comps[0]), (len(largest), len(comps[0]))
print(g.number_of_nodes(), g.number_of_edges(), len(comps[0]), len(comps))
"#;

#[test]
fn networkx_finds_our_clusters_in_the_exported_graphml() {
    let Some(py) = python() else { return };
    let tmp = tempfile::tempdir().unwrap();
    let run = root().join("data_small/N256_rate1e-4");
    let threshold = 0.012;
    let frame = 3;
    let graphml = tmp.path().join("frame.graphml");
    let o = common::shearperc()
        .args([
            "network",
            run.to_str().unwrap(),
            "--frame",
            &frame.to_string(),
        ])
        .args(["--threshold", &threshold.to_string(), "--out"])
        .arg(&graphml)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = Command::new(&py)
        .args(["-c", CHECK])
        .arg(&graphml)
        .arg(threshold.to_string())
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "networkx: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let out = String::from_utf8(o.stdout).unwrap();
    let v: Vec<usize> = out.split_whitespace().map(|x| x.parse().unwrap()).collect();
    let (nodes, edges, largest) = (v[0], v[1], v[2]);
    assert_eq!(nodes, 256);

    // the analysis at the same threshold, frame by frame: the same largest cluster
    let per_frame = analysed_row(&run, threshold, frame, tmp.path());
    assert_eq!(per_frame.0, largest as u64, "largest cluster");
    // and the edges are the frame's contacts with f >= f_t, counted from the dump text
    assert_eq!(edges, contacts_at_or_above(&run, frame, threshold));
}

/// (largest, largest_wrap) of frame `frame` at `threshold` from `--per-frame`.
fn analysed_row(run: &Path, threshold: f64, frame: usize, tmp: &Path) -> (u64, u64) {
    let out = tmp.join("analysis");
    let o = common::analyzer()
        .arg(run)
        .args([
            "--out",
            out.to_str().unwrap(),
            "--thresholds",
            &threshold.to_string(),
        ])
        .args([
            "--per-frame",
            "--no-fit",
            "--no-critical",
            "--no-figures",
            "--no-cache",
            "--quiet",
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(out.join("per_frame.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let row: Vec<&str> = lines.nth(frame).unwrap().split(',').collect();
    (
        row[col("largest")].parse().unwrap(),
        row[col("largest_wrap")].parse().unwrap(),
    )
}

/// Contacts of frame `frame` with force >= `threshold`, read from the pairs dump's text
/// (force is its 4th column, c_pl[2]).
fn contacts_at_or_above(run: &Path, frame: usize, threshold: f64) -> usize {
    use std::io::Read;
    let mut text = String::new();
    flate2::read::MultiGzDecoder::new(std::fs::File::open(run.join("pairs.dump.gz")).unwrap())
        .read_to_string(&mut text)
        .unwrap();
    let block = text.split("ITEM: TIMESTEP").nth(frame + 1).unwrap();
    block
        .lines()
        .skip_while(|l| !l.starts_with("ITEM: ENTRIES"))
        .skip(1)
        .filter(|l| {
            l.split_whitespace()
                .nth(3)
                .is_some_and(|f| f.parse::<f64>().unwrap() >= threshold)
        })
        .count()
}

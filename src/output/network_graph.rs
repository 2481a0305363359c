//! One frame's force network at one threshold as a graph file for network tools
//! (`shearperc network`): GraphML (Gephi, networkx `read_graphml`, igraph), DOT
//! (Graphviz, written by petgraph's `Dot`), or node-link JSON (networkx
//! `node_link_graph`, d3).
//!
//! Nodes are every particle (SPEC §2: rattlers are isolated nodes) with its LAMMPS id,
//! position, radius, the label of its cluster at the threshold, and whether that
//! cluster is the largest and whether it spans (wraps x or y, SPEC §3). Edges are the
//! kept bonds (f >= f_t in the chosen unit) with the contact force (absolute, Kn d0;
//! also in the threshold's unit) and the lattice translation (image) of the bond: the
//! bond vector is `r_j - r_i + image[0] a + image[1] b`, so a tool that sums images
//! around a cycle finds its winding. The graph is petgraph's `UnGraph`.

use crate::frame::percolation::{clusters_at, ClusterLabels};
use crate::frame::thresholds::ThresholdUnit;
use crate::frame::Frame;
use petgraph::graph::UnGraph;
use petgraph::visit::EdgeRef;
use serde::Serialize;

/// A particle of the exported network.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Particle {
    /// LAMMPS atom id.
    pub lammps_id: u64,
    /// Position (d0), as dumped.
    pub x: f64,
    pub y: f64,
    /// Radius (d0); NaN when the dump has none.
    pub radius: f64,
    /// The cluster's label: the smallest node index in it (stable under nothing but
    /// this frame and threshold).
    pub cluster: u32,
    /// Nodes in that cluster.
    pub cluster_size: u32,
    /// In the largest cluster (the one of smallest label among equal sizes).
    pub largest: bool,
    /// In a cluster that wraps along x or y.
    pub spanning: bool,
}

/// A kept bond.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Link {
    /// Normal contact force, Kn d0.
    pub force: f64,
    /// The force in the threshold's unit (f / the frame's mean force for mean-force;
    /// for rank, the kept fraction q from which the bond is kept, (k + 1)/B for the
    /// k-th strongest of B bonds).
    pub force_in_unit: f64,
    /// Lattice translation of the far end (in cell vectors a, b).
    pub image_a: i64,
    pub image_b: i64,
}

/// The graph of one frame at one threshold, and what the export says about it.
pub struct FrameGraph {
    pub graph: UnGraph<Particle, Link>,
    /// Timestep of the frame.
    pub timestep: i64,
    /// The threshold and its unit.
    pub threshold: f64,
    pub unit: ThresholdUnit,
    /// The frame's mean contact force (Kn d0).
    pub mean_force: f64,
}

/// Build the graph of `frame` at `threshold` (in `unit`).
pub fn frame_graph(frame: &Frame, threshold: f64, unit: ThresholdUnit) -> FrameGraph {
    let (net, mean_force) = frame.network_in(unit);
    let sweep = unit.sweep_threshold(threshold);
    let labels: ClusterLabels = clusters_at(&net, sweep);
    let n = frame.n_particles();
    // a cluster's label is its smallest node index
    let mut smallest = vec![u32::MAX; n];
    for (x, &r) in labels.root.iter().enumerate() {
        smallest[r as usize] = smallest[r as usize].min(x as u32);
    }
    let largest = labels.largest_root();
    let mut graph: UnGraph<Particle, Link> = UnGraph::with_capacity(n, net.bonds.len());
    for x in 0..n {
        let r = labels.root[x] as usize;
        graph.add_node(Particle {
            lammps_id: frame.ids[x],
            x: frame.positions[x][0],
            y: frame.positions[x][1],
            radius: frame.radii.as_ref().map_or(f64::NAN, |r| r[x]),
            cluster: smallest[r],
            cluster_size: labels.size[r],
            largest: Some(r as u32) == largest,
            spanning: labels.windings[r].spans(),
        });
    }
    let scale = if unit == ThresholdUnit::MeanForce && mean_force > 0.0 {
        mean_force
    } else {
        1.0
    };
    // a rank does not give the force back: the absolute network, in the same order
    let absolute = (unit == ThresholdUnit::Rank).then(|| frame.network());
    for (k, b) in net
        .bonds
        .iter()
        .enumerate()
        .take_while(|(_, b)| b.force >= sweep)
    {
        graph.add_edge(
            petgraph::graph::NodeIndex::new(b.i as usize),
            petgraph::graph::NodeIndex::new(b.j as usize),
            Link {
                force: absolute
                    .as_ref()
                    .map_or(b.force * scale, |a| a.bonds[k].force),
                force_in_unit: unit.user_threshold(b.force),
                image_a: b.image[0],
                image_b: b.image[1],
            },
        );
    }
    FrameGraph {
        graph,
        timestep: frame.timestep,
        threshold,
        unit,
        mean_force,
    }
}

/// Frame `index` (0-based, in file order) of the run in `dir`, as a graph at
/// `threshold` in `unit`: the whole of `shearperc network`.
pub fn export_frame(
    dir: &std::path::Path,
    index: usize,
    threshold: f64,
    unit: ThresholdUnit,
) -> crate::error::Result<FrameGraph> {
    use crate::error::Error;
    if !threshold.is_finite() {
        return Err(Error::Invalid(format!(
            "--threshold {threshold}: expected a finite number"
        )));
    }
    let run = crate::read::dump::Run::open(dir)?;
    let mut frames = run.frames(None)?;
    let mut seen = 0usize;
    while let Some(frame) = frames.next().transpose()? {
        if seen == index {
            return Ok(frame_graph(&frame, threshold, unit));
        }
        seen += 1;
    }
    Err(Error::input(
        dir,
        format!(
            "--frame {index}: the run has {seen} frames (0 to {})",
            seen.saturating_sub(1)
        ),
    ))
}

/// Graph file formats.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GraphFormat {
    GraphMl,
    Dot,
    Json,
}

impl GraphFormat {
    /// The format a file name asks for by its extension (.graphml, .dot/.gv, .json).
    pub fn of_path(path: &std::path::Path) -> Option<GraphFormat> {
        match path.extension()?.to_str()? {
            "graphml" => Some(GraphFormat::GraphMl),
            "dot" | "gv" => Some(GraphFormat::Dot),
            "json" => Some(GraphFormat::Json),
            _ => None,
        }
    }
}

impl std::str::FromStr for GraphFormat {
    type Err = String;
    fn from_str(s: &str) -> Result<GraphFormat, String> {
        match s {
            "graphml" => Ok(GraphFormat::GraphMl),
            "dot" => Ok(GraphFormat::Dot),
            "json" => Ok(GraphFormat::Json),
            other => Err(format!("--format {other:?}: expected graphml, dot or json")),
        }
    }
}

fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// Finite numbers as Rust prints them (shortest round trip); NaN as "NaN" (which
/// GraphML readers parse as a double).
fn num(v: f64) -> String {
    crate::number::fmt_f64(v)
}

impl FrameGraph {
    /// The file text in `format`.
    pub fn to_text(&self, format: GraphFormat) -> String {
        match format {
            GraphFormat::GraphMl => self.graphml(),
            GraphFormat::Dot => self.dot(),
            GraphFormat::Json => self.node_link_json(),
        }
    }

    fn description(&self) -> String {
        format!(
            "shearperc force network: timestep {}, bonds with f >= {} ({} unit), mean contact force {}",
            self.timestep,
            num(self.threshold),
            self.unit.as_str(),
            num(self.mean_force)
        )
    }

    fn graphml(&self) -> String {
        let mut s = String::from(
            "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<graphml xmlns=\"http://graphml.graphdrawing.org/xmlns\">\n",
        );
        for (id, for_, ty) in [
            ("lammps_id", "node", "long"),
            ("x", "node", "double"),
            ("y", "node", "double"),
            ("radius", "node", "double"),
            ("cluster", "node", "long"),
            ("cluster_size", "node", "long"),
            ("largest", "node", "boolean"),
            ("spanning", "node", "boolean"),
            ("force", "edge", "double"),
            ("force_in_unit", "edge", "double"),
            ("image_a", "edge", "long"),
            ("image_b", "edge", "long"),
        ] {
            s += &format!(
                "  <key id=\"{id}\" for=\"{for_}\" attr.name=\"{id}\" attr.type=\"{ty}\"/>\n"
            );
        }
        s += &format!(
            "  <graph id=\"frame\" edgedefault=\"undirected\">\n    <desc>{}</desc>\n",
            xml_escape(&self.description())
        );
        for (k, p) in self.graph.node_weights().enumerate() {
            s += &format!(
                "    <node id=\"n{k}\"><data key=\"lammps_id\">{}</data><data key=\"x\">{}</data><data key=\"y\">{}</data><data key=\"radius\">{}</data><data key=\"cluster\">{}</data><data key=\"cluster_size\">{}</data><data key=\"largest\">{}</data><data key=\"spanning\">{}</data></node>\n",
                p.lammps_id, num(p.x), num(p.y), num(p.radius), p.cluster, p.cluster_size, p.largest, p.spanning
            );
        }
        for e in self.graph.edge_references() {
            let l = e.weight();
            s += &format!(
                "    <edge source=\"n{}\" target=\"n{}\"><data key=\"force\">{}</data><data key=\"force_in_unit\">{}</data><data key=\"image_a\">{}</data><data key=\"image_b\">{}</data></edge>\n",
                e.source().index(), e.target().index(), num(l.force), num(l.force_in_unit), l.image_a, l.image_b
            );
        }
        s + "  </graph>\n</graphml>\n"
    }

    fn dot(&self) -> String {
        use petgraph::dot::{Config, Dot};
        let dot = Dot::with_attr_getters(
            &self.graph,
            &[Config::NodeNoLabel, Config::EdgeNoLabel],
            &|_, e| {
                let l = e.weight();
                format!(
                    "force={} force_in_unit={} image_a={} image_b={}",
                    num(l.force),
                    num(l.force_in_unit),
                    l.image_a,
                    l.image_b
                )
            },
            &|_, (_, p)| {
                format!(
                    "lammps_id={} pos=\"{},{}\" radius={} cluster={} cluster_size={} largest={} spanning={}",
                    p.lammps_id,
                    num(p.x),
                    num(p.y),
                    num(p.radius),
                    p.cluster,
                    p.cluster_size,
                    p.largest,
                    p.spanning
                )
            },
        );
        format!("// {}\n{dot:?}", self.description())
    }

    fn node_link_json(&self) -> String {
        #[derive(Serialize)]
        struct NodeOut<'a> {
            id: usize,
            #[serde(flatten)]
            particle: &'a Particle,
        }
        #[derive(Serialize)]
        struct LinkOut<'a> {
            source: usize,
            target: usize,
            #[serde(flatten)]
            link: &'a Link,
        }
        #[derive(Serialize)]
        struct Graph<'a> {
            directed: bool,
            multigraph: bool,
            graph: serde_json::Value,
            nodes: Vec<NodeOut<'a>>,
            links: Vec<LinkOut<'a>>,
        }
        let nodes = self
            .graph
            .node_weights()
            .enumerate()
            .map(|(id, particle)| NodeOut { id, particle })
            .collect();
        let links = self
            .graph
            .edge_references()
            .map(|e| LinkOut {
                source: e.source().index(),
                target: e.target().index(),
                link: e.weight(),
            })
            .collect();
        let g = Graph {
            directed: false,
            // two contacts of the same pair through different images would be two edges
            multigraph: true,
            graph: serde_json::json!({
                "description": self.description(),
                "timestep": self.timestep,
                "threshold": self.threshold,
                "threshold_unit": self.unit.as_str(),
                "mean_force": self.mean_force,
            }),
            nodes,
            links,
        };
        // NaN (no radius) is not JSON: serde_json writes null
        serde_json::to_string_pretty(&g).expect("plain data serialises") + "\n"
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cell::Cell;
    use crate::frame::Contact;

    /// Three disks in a row across a periodic box of side 3: 0-1 and 1-2 touch inside,
    /// 2-0 through the boundary; at a threshold between the forces the ring is cut.
    fn ring(forces: [f64; 3]) -> Frame {
        Frame {
            timestep: 7,
            cell: Cell::tilted([0.0, 0.0], 3.0, 3.0, 0.0),
            ids: vec![10, 11, 12],
            positions: vec![[0.5, 1.0], [1.5, 1.0], [2.5, 1.0]],
            radii: Some(vec![0.5, 0.5, 0.5]),
            contacts: vec![
                Contact {
                    i: 0,
                    j: 1,
                    force: forces[0],
                },
                Contact {
                    i: 1,
                    j: 2,
                    force: forces[1],
                },
                Contact {
                    i: 2,
                    j: 0,
                    force: forces[2],
                },
            ],
        }
    }

    #[test]
    fn a_ring_around_the_box_spans_and_a_cut_one_does_not() {
        let g = frame_graph(&ring([0.3, 0.2, 0.1]), 0.05, ThresholdUnit::Force);
        assert_eq!((g.graph.node_count(), g.graph.edge_count()), (3, 3));
        assert!(g
            .graph
            .node_weights()
            .all(|p| p.spanning && p.largest && p.cluster == 0 && p.cluster_size == 3));
        // the boundary bond carries the translation that closes the ring
        let images: i64 = g.graph.edge_weights().map(|l| l.image_a.abs()).sum();
        assert_eq!(images, 1);
        let cut = frame_graph(&ring([0.3, 0.2, 0.1]), 0.15, ThresholdUnit::Force);
        assert_eq!(cut.graph.edge_count(), 2);
        assert!(cut
            .graph
            .node_weights()
            .all(|p| !p.spanning && p.cluster_size == 3));
        // mean-force unit: f / <f> = f / 0.2
        let m = frame_graph(&ring([0.3, 0.2, 0.1]), 1.2, ThresholdUnit::MeanForce);
        assert_eq!(m.graph.edge_count(), 1);
        let l = m.graph.edge_weights().next().unwrap();
        assert!((l.force - 0.3).abs() < 1e-15 && (l.force_in_unit - 1.5).abs() < 1e-12);
        let isolated = m
            .graph
            .node_weights()
            .filter(|p| p.cluster_size == 1)
            .count();
        assert_eq!(isolated, 1);
    }

    #[test]
    fn every_format_names_every_node_and_edge() {
        let g = frame_graph(&ring([0.3, 0.2, 0.1]), 0.15, ThresholdUnit::Force);
        let ml = g.to_text(GraphFormat::GraphMl);
        assert_eq!(ml.matches("<node ").count(), 3);
        assert_eq!(ml.matches("<edge ").count(), 2);
        let dot = g.to_text(GraphFormat::Dot);
        assert!(
            dot.contains("graph {") && dot.matches(" -- ").count() == 2,
            "{dot}"
        );
        let json: serde_json::Value = serde_json::from_str(&g.to_text(GraphFormat::Json)).unwrap();
        assert_eq!(json["nodes"].as_array().unwrap().len(), 3);
        assert_eq!(json["links"].as_array().unwrap().len(), 2);
        assert_eq!(json["nodes"][0]["id"], 0);
        assert_eq!(json["nodes"][0]["lammps_id"], 10);
        assert_eq!(json["nodes"][1]["id"], 1);
    }
}

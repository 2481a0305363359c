//! Speed of the incremental rigid-cluster sweep on bond-diluted triangular lattices.
//!
//! `cargo bench --bench rigidity [-- SIZES REALIZATIONS]` prints, per linear size L, the
//! time of a full pass (all 3 L^2 bonds, strongest first, rigid clusters kept current),
//! bonds per second, the time up to the first spanning rigid cluster, the local
//! exponent of time against N = L^2, and the same for a machine-independent work count
//! (nodes visited by the pebble game's searches plus nodes relabelled), which the load
//! of a shared machine does not disturb.

use rand::SeedableRng;
use rand_pcg::Pcg64;
use shearperc::frame::rigidity::RigidityState;
use shearperc::read::lattice::{Lattice, LatticeKind};
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| !a.starts_with("--"))
        .collect();
    let sizes: Vec<usize> = args
        .first()
        .map(|s| {
            s.split(',')
                .map(|x| x.parse().expect("sizes: comma-separated L"))
                .collect()
        })
        .unwrap_or_else(|| vec![16, 32, 64, 128, 256]);
    let realizations: usize = args
        .get(1)
        .map(|s| s.parse().expect("realizations"))
        .unwrap_or(5);
    println!("# incremental rigid clusters, bond-diluted triangular lattice, {realizations} realizations per L");
    println!(
        "{:>5} {:>8} {:>9} {:>12} {:>12} {:>12} {:>9} {:>11} {:>11}",
        "L", "N", "bonds", "full_s", "bonds/s", "to_span_s", "slope", "work/bond", "work_slope"
    );
    let mut previous: Option<(f64, f64, f64)> = None;
    for &l in &sizes {
        let lattice = Lattice::new(LatticeKind::Triangular, l);
        let mut rng = Pcg64::seed_from_u64(7 + l as u64);
        let (mut full, mut to_span, mut work) = (0.0, 0.0, 0.0);
        let mut stats = None;
        for _ in 0..realizations {
            let net = lattice.with_random_forces(&mut rng);
            let start = Instant::now();
            let mut state = RigidityState::new(net.n_nodes);
            let mut spanned = false;
            for b in &net.bonds {
                state.add_bond(b.i, b.j, b.image);
                if !spanned && state.spans() {
                    spanned = true;
                    to_span += start.elapsed().as_secs_f64();
                }
            }
            full += start.elapsed().as_secs_f64();
            // Machine-independent cost: search visits plus nodes relabelled.
            work += (state.search_steps() + state.path_stats().nodes_relabelled as u64) as f64;
            assert_eq!(state.floppy_modes(), 3, "the full lattice is rigid");
            if l == *sizes.last().unwrap() {
                stats = Some(state.path_stats());
            }
        }
        let (n, bonds) = (lattice.n_nodes() as f64, lattice.bonds.len() as f64);
        let r = realizations as f64;
        let (full, to_span, work) = (full / r, to_span / r, work / r);
        let slope = previous.map(|(pn, pt, _)| (full / pt).ln() / (n / pn).ln());
        let work_slope = previous.map(|(pn, _, pw)| (work / pw).ln() / (n / pn).ln());
        let fmt = |s: Option<f64>| s.map(|s| format!("{s:.3}")).unwrap_or_else(|| "-".into());
        println!(
            "{:>5} {:>8} {:>9} {:>12.4e} {:>12.4e} {:>12.4e} {:>9} {:>11.1} {:>11}",
            l,
            n,
            bonds,
            full,
            bonds / full,
            to_span,
            fmt(slope),
            work / bonds,
            fmt(work_slope)
        );
        previous = Some((n, full, work));
        if let Some(stats) = stats {
            println!("# paths of the independent bonds at L = {l} (last realization): {stats:?}");
        }
    }
}

//! The generated deck run by real LAMMPS on tiny systems: the physics of its output
//! (packing fraction, 1:1 radii, masses pi R^2, each contact once, forces from the
//! spring-dashpot law, tilt through flips) and exact frames after kills.

mod common;

use common::{read_dump, require_lmp, run_deck, Frame};
use shearperc::simulation::params::{Compression, RunParams};
use shearperc::simulation::runner::{run_dir, Launcher};
use std::collections::{HashMap, HashSet};
use std::f64::consts::PI;
use std::path::Path;
use std::process::Command;
use std::time::{Duration, Instant};

fn tiny(n: u64, rate: f64) -> RunParams {
    RunParams {
        strain_discard: 0.05,
        strain_between: Some(0.01),
        configs: 3,
        compression: Compression::None,
        atom_columns: ["id", "type", "radius", "x", "y", "vx", "vy", "mass"]
            .map(String::from)
            .to_vec(),
        ..RunParams::paper(n, rate, 11)
    }
}

struct Particle {
    radius: f64,
    r: [f64; 2],
    v: [f64; 2],
    mass: f64,
}

fn particles(frame: &Frame) -> HashMap<u64, Particle> {
    let (id, radius, x, y) = (
        frame.column("id"),
        frame.column("radius"),
        frame.column("x"),
        frame.column("y"),
    );
    let (vx, vy, mass) = (frame.column("vx"), frame.column("vy"), frame.column("mass"));
    frame
        .rows
        .iter()
        .map(|row| {
            (
                row[id] as u64,
                Particle {
                    radius: row[radius],
                    r: [row[x], row[y]],
                    v: [row[vx], row[vy]],
                    mass: row[mass],
                },
            )
        })
        .collect()
}

#[test]
fn tiny_run_has_the_papers_packing_contacts_and_forces() {
    let dir = tempfile::tempdir().unwrap();
    let params = tiny(96, 1e-3);
    let description = run_deck(dir.path(), &params);
    let atoms = read_dump(&dir.path().join("atoms.dump"));
    let pairs = read_dump(&dir.path().join("pairs.dump"));
    let steps: Vec<u64> = description.plan.frame_steps().collect();
    assert_eq!(atoms.iter().map(|f| f.timestep).collect::<Vec<_>>(), steps);
    assert_eq!(pairs.iter().map(|f| f.timestep).collect::<Vec<_>>(), steps);
    // run.json's column map is what the dumps really hold
    assert_eq!(atoms[0].columns, description.columns.atoms);
    assert_eq!(pairs[0].columns, description.columns.pairs_order);
    let role = |r: &str| description.columns.pairs[r].as_str().unwrap().to_string();
    let (c_id1, c_id2, c_dist, c_force, c_fx, c_fy) = (
        pairs[0].column(&role("id1")),
        pairs[0].column(&role("id2")),
        pairs[0].column(&role("dist")),
        pairs[0].column(&role("force")),
        pairs[0].column(&role("fx")),
        pairs[0].column(&role("fy")),
    );
    let (kn, gamma_n, rate, dt) = (params.kn, params.gamma_n, params.rate, params.dt);
    let mut forces_checked = 0;
    let mut across_boundary = 0;
    for (af, pf) in atoms.iter().zip(&pairs) {
        let cell = af.cell;
        let ps = particles(af);
        // ids 1..N sorted; exactly N/2 of each radius, type 1 small; m = pi R^2
        let ids = af.values("id");
        assert_eq!(
            ids,
            (1..=96).map(|i| i as f64).collect::<Vec<_>>(),
            "atoms sorted by id"
        );
        let small = ps.values().filter(|p| p.radius == 0.5).count();
        let large = ps.values().filter(|p| p.radius == 0.7).count();
        assert_eq!((small, large), (48, 48), "1:1 mixture of R = 0.5 and 0.7");
        for row in &af.rows {
            let (t, r) = (row[af.column("type")], row[af.column("radius")]);
            assert_eq!(r, if t == 1.0 { 0.5 } else { 0.7 });
        }
        for p in ps.values() {
            assert!(
                (p.mass - PI * p.radius * p.radius).abs() < 1e-7 * p.mass,
                "mass {} at R {}",
                p.mass,
                p.radius
            );
        }
        let disk_area: f64 = ps.values().map(|p| PI * p.radius * p.radius).sum();
        let phi = disk_area / cell.area();
        assert!((phi - 0.86).abs() < 1e-9, "phi = {phi}");
        // every contact once
        let mut listed = HashSet::new();
        for row in &pf.rows {
            let (i, j) = (row[c_id1] as u64, row[c_id2] as u64);
            assert_ne!(i, j);
            assert!(
                listed.insert((i.min(j), i.max(j))),
                "pair ({i}, {j}) listed twice at step {}",
                pf.timestep
            );
        }
        assert!(
            listed.len() > 96,
            "a jammed packing has more than one contact per disk: {}",
            listed.len()
        );
        // every overlap in the positions is listed, and only overlaps are. Images across y
        // are placed by LAMMPS with the previous step's tilt: off by rate*Ly*dt in x.
        let tolerance = rate * cell.ly * dt * 1.01 + 1e-7;
        for (&i, pi_) in &ps {
            for (&j, pj) in &ps {
                if i >= j {
                    continue;
                }
                let overlap = pi_.radius + pj.radius - cell.distance(pi_.r, pj.r);
                if overlap > tolerance {
                    assert!(
                        listed.contains(&(i, j)),
                        "overlap {overlap} of ({i}, {j}) missing at step {}",
                        af.timestep
                    );
                }
                if listed.contains(&(i, j)) {
                    assert!(
                        overlap > -tolerance,
                        "listed pair ({i}, {j}) does not touch: overlap {overlap}"
                    );
                }
            }
        }
        // forces: F = Kn xi - M_eff gamma_n (v_i - v_j).n_ij, n_ij from j to i. Exact where
        // both disks are owned atoms in the same image. Through a ghost image LAMMPS uses
        // the ghost's velocity of the last communication, half a step old (v(t - dt/2)),
        // and, across y, v_x + rate*Ly (remap v): agreement to 1e-4 there (docs/producer.md).
        for row in &pf.rows {
            let (i, j) = (row[c_id1] as u64, row[c_id2] as u64);
            let (p, q) = (&ps[&i], &ps[&j]);
            let (d, image) = cell.separation(p.r, q.r);
            let r = (d[0] * d[0] + d[1] * d[1]).sqrt();
            let n = [-d[0] / r, -d[1] / r];
            let overlap = p.radius + q.radius - r;
            let vj_x = q.v[0] + image[1] as f64 * rate * cell.ly;
            let v_n = (p.v[0] - vj_x) * n[0] + (p.v[1] - q.v[1]) * n[1];
            let m_eff = p.mass * q.mass / (p.mass + q.mass);
            let force = kn * overlap - m_eff * gamma_n * v_n;
            let (tolerance, lag) = if image == [0, 0] {
                (1e-6, 1e-6)
            } else {
                (1e-4, 2.0 * rate * cell.ly * dt)
            };
            if image != [0, 0] {
                across_boundary += 1;
            }
            assert!(
                (row[c_dist] - r).abs() < lag,
                "dist of ({i}, {j}) {} vs {r}",
                row[c_dist]
            );
            let tolerance = tolerance + kn * lag * (image[1] != 0) as i32 as f64;
            assert!(
                (row[c_force] - force).abs() < tolerance,
                "force of ({i}, {j}), image {image:?}, step {}: dumped {} vs {force}",
                pf.timestep,
                row[c_force]
            );
            let dumped_fx_fy = [row[c_fx], row[c_fy]];
            let along_n = [row[c_force] * n[0], row[c_force] * n[1]];
            assert!(
                (dumped_fx_fy[0] - along_n[0]).abs() < 1e-6 + lag
                    && (dumped_fx_fy[1] - along_n[1]).abs() < 1e-6 + lag
            );
            forces_checked += (image == [0, 0]) as usize;
        }
    }
    assert!(
        forces_checked > 100,
        "only {forces_checked} interior forces checked"
    );
    assert!(
        across_boundary > 0,
        "no contact across a periodic boundary was exercised"
    );
}

#[test]
fn tilt_follows_rate_t_ly_through_two_flips() {
    let dir = tempfile::tempdir().unwrap();
    // rate 0.02, 50 steps (strain 0.05) between frames, strain 0 .. 1.95: flips at 0.5 and 1.5
    let params = RunParams {
        strain_discard: 0.0,
        strain_between: Some(0.05),
        configs: 40,
        ..tiny(64, 0.02)
    };
    let description = run_deck(dir.path(), &params);
    let atoms = read_dump(&dir.path().join("atoms.dump"));
    assert_eq!(atoms.len(), 40);
    let per_step = params.rate * params.dt * description.box_ly;
    let mut flips_seen = Vec::new();
    for f in &atoms {
        let c = f.cell;
        assert!(
            (c.ly - description.box_ly).abs() < 1e-12 && (c.lx - description.box_lx).abs() < 1e-12
        );
        let unflipped = params.rate * params.dt * f.timestep as f64 * c.ly;
        let flips = ((unflipped - c.xy) / c.lx).round();
        assert!(
            (unflipped - flips * c.lx - c.xy).abs() < 2.0 * per_step,
            "step {}: tilt {} vs rate*t*Ly = {unflipped} minus {flips} Lx",
            f.timestep,
            c.xy
        );
        assert!(
            c.xy.abs() <= 0.5 * c.lx + 2.0 * per_step,
            "tilt {} beyond Lx/2",
            c.xy
        );
        flips_seen.push(flips as i64);
    }
    assert!(
        flips_seen.windows(2).all(|w| w[1] >= w[0]),
        "flips are monotone: {flips_seen:?}"
    );
    assert_eq!(
        *flips_seen.last().unwrap(),
        2,
        "two flips by strain 1.95: {flips_seen:?}"
    );
    assert!(
        atoms.iter().any(|f| f.cell.xy < 0.0),
        "a flipped (negative) tilt was dumped"
    );
}

fn frames_written(dir: &Path) -> usize {
    std::fs::read_dir(dir.join("frames"))
        .map(|d| {
            d.filter_map(Result::ok)
                .filter(|e| e.file_name().to_string_lossy().starts_with("atoms."))
                .count()
        })
        .unwrap_or(0)
}

/// Starts the deck and SIGKILLs LAMMPS as soon as `ready(dir)` holds.
fn kill_when(dir: &Path, what: &str, ready: impl Fn(&Path) -> bool) {
    let mut child = Command::new("lmp")
        .args(["-log", "none", "-in", "in.lmp"])
        .current_dir(dir)
        .stdout(std::process::Stdio::null())
        .spawn()
        .expect("lmp starts");
    let start = Instant::now();
    while !ready(dir) {
        assert!(
            child.try_wait().unwrap().is_none(),
            "lmp ended before it could be killed {what}"
        );
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "no progress in 60 s"
        );
        std::thread::sleep(Duration::from_millis(1));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(
        !dir.join("ASSEMBLED").exists(),
        "the run finished before the kill {what}"
    );
}

#[test]
fn a_killed_run_resumes_with_exactly_its_frames() {
    require_lmp();
    let dir = tempfile::tempdir().unwrap();
    let params = RunParams {
        n_particles: 256,
        compression: Compression::Gzip,
        strain_discard: 0.2,
        strain_between: Some(0.02),
        configs: 60,
        restart_every: Some(1),
        atom_columns: ["id", "type", "radius", "x", "y"]
            .map(String::from)
            .to_vec(),
        ..tiny(256, 1e-3)
    };
    let description =
        shearperc::simulation::deck::write_run_dir(dir.path(), &params, "lmp", false).unwrap();
    // during the discarded strain (after the restart at the start of shear), then twice
    // while sampling
    kill_when(dir.path(), "while discarding", |d| {
        d.join("restart.lmp").exists()
    });
    assert!(
        !dir.path().join("frames").exists(),
        "the first kill came after the discarded strain"
    );
    kill_when(dir.path(), "after 5 frames", |d| frames_written(d) >= 5);
    kill_when(dir.path(), "after 25 frames", |d| frames_written(d) >= 25);
    // the runner resumes and checks both dumps against the plan (no gaps, no duplicates)
    run_dir(dir.path(), &Launcher::default())
        .expect("resumed run finishes with its planned frames");
    let atoms = read_dump(&dir.path().join("atoms.dump.gz"));
    let steps: Vec<u64> = atoms.iter().map(|f| f.timestep).collect();
    assert_eq!(steps, description.plan.frame_steps().collect::<Vec<_>>());
    assert!(
        atoms.iter().all(|f| f.rows.len() == 256),
        "every frame complete"
    );
    let pairs = read_dump(&dir.path().join("pairs.dump.gz"));
    assert_eq!(pairs.len(), 60);
    let log = std::fs::read_to_string(dir.path().join("log.lammps")).unwrap();
    assert_eq!(
        log.matches("Reading restart file").count(),
        3,
        "log.lammps keeps every resumed segment"
    );
    assert!(
        log.contains("Created triclinic box"),
        "log.lammps keeps the first segment"
    );
    assert!(
        !log.contains("WARNING: Shell command"),
        "no mv/mkdir warnings when resuming: {}",
        log.lines()
            .filter(|l| l.contains("WARNING"))
            .collect::<Vec<_>>()
            .join("\n")
    );
    assert!(
        dir.path().join("DONE").is_file(),
        "DONE after the frames were checked"
    );
    assert!(
        !dir.path().join("frames").exists(),
        "per-frame files removed after assembly"
    );
}

#[test]
fn two_mpi_ranks_give_the_planned_frames_and_each_contact_once() {
    require_lmp();
    let dir = tempfile::tempdir().unwrap();
    let params = RunParams {
        strain_between: Some(0.02),
        configs: 4,
        ..tiny(128, 1e-3)
    };
    shearperc::simulation::deck::write_run_dir(dir.path(), &params, "lmp", false).unwrap();
    let launcher = Launcher {
        ranks: 2,
        mpirun: ["mpirun", "--allow-run-as-root", "--oversubscribe"]
            .map(String::from)
            .to_vec(),
        ..Launcher::default()
    };
    run_dir(dir.path(), &launcher)
        .expect("the deck runs under mpirun -np 2 with its planned frames");
    let log = std::fs::read_to_string(dir.path().join("log.lammps")).unwrap();
    assert!(log.contains("with 2 MPI tasks"), "ran on 2 ranks");
    // every rank used to run the built-in `shell mv` of restart.tmp: warnings from the
    // ranks that lost the race, and a rename possibly before rank 0 finished writing
    let screen = std::fs::read_to_string(dir.path().join("lmp.out")).unwrap();
    assert!(
        !log.contains("WARNING: Shell command") && !screen.contains("WARNING: Shell command"),
        "no shell warnings under MPI:\n{screen}"
    );
    let atoms = read_dump(&dir.path().join("atoms.dump"));
    let pairs = read_dump(&dir.path().join("pairs.dump"));
    for (af, pf) in atoms.iter().zip(&pairs) {
        assert_eq!(
            af.values("id"),
            (1..=128).map(|i| i as f64).collect::<Vec<_>>(),
            "sorted by id across ranks"
        );
        let ps = particles(af);
        let (c1, c2) = (pf.column("c_prl[1]"), pf.column("c_prl[2]"));
        let mut listed = HashSet::new();
        for row in &pf.rows {
            let (i, j) = (row[c1] as u64, row[c2] as u64);
            assert!(
                listed.insert((i.min(j), i.max(j))),
                "({i}, {j}) twice under MPI"
            );
        }
        let tolerance = params.rate * af.cell.ly * params.dt * 1.01 + 1e-7;
        let mut overlapping = 0;
        for (&i, p) in &ps {
            for (&j, q) in &ps {
                if i < j && p.radius + q.radius - af.cell.distance(p.r, q.r) > tolerance {
                    assert!(
                        listed.contains(&(i, j)),
                        "overlapping ({i}, {j}) missing under MPI"
                    );
                    overlapping += 1;
                }
            }
        }
        assert!(overlapping > 100, "{overlapping} overlapping pairs");
    }
}

#[test]
fn a_single_frame_run_writes_its_frame() {
    require_lmp();
    let dir = tempfile::tempdir().unwrap();
    let params = RunParams {
        configs: 1,
        ..tiny(64, 1e-3)
    };
    shearperc::simulation::deck::write_run_dir(dir.path(), &params, "lmp", false).unwrap();
    run_dir(dir.path(), &Launcher::default())
        .expect("one frame at the end of the discarded strain");
    let atoms = read_dump(&dir.path().join("atoms.dump"));
    assert_eq!(atoms.len(), 1);
    assert_eq!(
        atoms[0].timestep, 1000,
        "strain 0.05 at rate 1e-3, dt 0.05, frames 200 steps apart"
    );
}

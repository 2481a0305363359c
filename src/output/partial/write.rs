//! Writing a partial: the HDF5 layout of docs/partials.md, its `complete` mark last.

use super::{h5, json, set_str, RunIdentity, SCHEMA, SCHEMA_VERSION};
use crate::error::Result;
use crate::frame::correlation::RunPairCounts;
use crate::frame::observables::FrameObservables;
use crate::frame::percolation::SIZE_BINS;
use crate::frame::sweep::RunData;
use crate::frame::Frame;
use crate::output::seal;
use crate::output::Staged;
use crate::reduce::runs::{RunResult, SweepSpec};
use ndarray::{Array1, Array2};
use std::path::{Path, PathBuf};

/// Write a compressed dataset (shuffle + deflate: the per-frame flags and sizes
/// compress to a few bytes per value).
fn put<'a, T: hdf5::H5Type + 'a, D: ndarray::Dimension>(
    g: &hdf5::Group,
    name: &str,
    data: impl Into<ndarray::ArrayView<'a, T, D>>,
) -> hdf5::Result<()> {
    let view = data.into();
    if view.is_empty() {
        g.new_dataset_builder().with_data(view).create(name)?;
    } else {
        g.new_dataset_builder()
            .shuffle()
            .deflate(6)
            .with_data(view)
            .create(name)?;
    }
    Ok(())
}

/// A per-frame series as a dataset: NaN where a frame has no value (never spans).
fn nan_for_none(v: &[Option<f64>]) -> Array1<f64> {
    v.iter().map(|f| f.unwrap_or(f64::NAN)).collect()
}

fn write_observables(g: &hdf5::Group, frames: &[FrameObservables], k: usize) -> hdf5::Result<()> {
    let f = frames.len();
    let flags = |pick: fn(&FrameObservables) -> &Vec<bool>| {
        Array2::from_shape_fn((f, k), |(i, t)| pick(&frames[i])[t] as u8)
    };
    put(g, "wrap_x", &flags(|o| &o.wrap_x))?;
    put(g, "wrap_y", &flags(|o| &o.wrap_y))?;
    put(g, "wrap_both", &flags(|o| &o.wrap_both))?;
    put(
        g,
        "largest",
        &Array2::from_shape_fn((f, k), |(i, t)| frames[i].largest[t]),
    )?;
    put(
        g,
        "largest_wrap",
        &Array2::from_shape_fn((f, k), |(i, t)| frames[i].largest_wrap[t]),
    )?;
    put(
        g,
        "chi_sum",
        &Array2::from_shape_fn((f, k), |(i, t)| frames[i].chi_sum[t]),
    )?;
    // Optional (added after schema version 1 was fixed; older partials lack it and
    // their groups then have no chi_ns): only when every frame measured it.
    if f > 0 && frames.iter().all(|o| o.chi_ns_sum.len() == k) {
        put(
            g,
            "chi_ns_sum",
            &Array2::from_shape_fn((f, k), |(i, t)| frames[i].chi_ns_sum[t]),
        )?;
    }
    Ok(())
}

/// Write the partial of one analyzed run to `dest` (atomically: a killed writer
/// leaves no file under `dest`).
pub fn write(
    dest: &Path,
    result: &RunResult,
    options: &SweepSpec,
    identity: &RunIdentity,
    first_frame: Option<&Frame>,
) -> Result<PathBuf> {
    let staged = Staged::new(dest);
    write_file(staged.path(), result, options, identity, first_frame).map_err(h5(dest))?;
    // sealed before it takes its name: a file under `dest` is always whole and sealed
    seal::seal(staged.path())?;
    staged.commit()
}

fn write_file(
    path: &Path,
    r: &RunResult,
    options: &SweepSpec,
    identity: &RunIdentity,
    first_frame: Option<&Frame>,
) -> hdf5::Result<()> {
    // the first bytes are left to the seal (output::seal), HDF5's superblock follows
    let file = hdf5::File::with_options()
        .with_fcpl(|p| p.userblock(seal::USER_BLOCK))
        .create(path)?;
    let d: &RunData = &r.data;
    let k = options.thresholds.len();
    write_provenance(&file, r, options, identity)?;
    write_per_frame(&file, d, options)?;
    write_observables(&file.create_group("frames")?, &d.frames, k)?;
    if options.settings.rigidity {
        write_rigid(&file.create_group("rigid_frames")?, d, k)?;
    }
    if let Some(pc) = &d.pair_counts {
        write_pair_counts(&file.create_group("pair_counts")?, pc, k)?;
    }
    if let Some(frame) = first_frame {
        write_first_frame(&file.create_group("first_frame")?, frame)?;
    }
    // Last: the mark of a finished file.
    file.new_attr::<u8>()
        .create("complete")?
        .write_scalar(&1u8)?;
    file.close()?;
    Ok(())
}

/// The root attributes: schema, versions, the run's paths and run.json, the sweep's
/// spec, the dumps' identity, truncations, DONE and N.
fn write_provenance(
    file: &hdf5::File,
    r: &RunResult,
    options: &SweepSpec,
    identity: &RunIdentity,
) -> hdf5::Result<()> {
    let d: &RunData = &r.data;
    set_str(file, "schema", SCHEMA)?;
    file.new_attr::<u32>()
        .create("schema_version")?
        .write_scalar(&SCHEMA_VERSION)?;
    set_str(file, "shearperc_version", env!("CARGO_PKG_VERSION"))?;
    set_str(file, "run", &r.run.dir.display().to_string())?;
    set_str(file, "atoms", &r.run.atoms.display().to_string())?;
    set_str(file, "pairs", &r.run.pairs.display().to_string())?;
    set_str(file, "run_json", &r.run.run_json)?;
    set_str(file, "options", &json(options))?;
    set_str(file, "identity", &json(identity))?;
    set_str(file, "truncations", &json(&d.truncations))?;
    if let Some(done) = r.run.done {
        // whether the run's DONE marker existed when it was swept (absent: run.json
        // names none, or a partial written before this attribute)
        file.new_attr::<u8>()
            .create("done")?
            .write_scalar(&(done as u8))?;
    }
    file.new_attr::<u64>()
        .create("n_particles")?
        .write_scalar(&(d.n_particles as u64))?;
    Ok(())
}

/// The root datasets: the grid, and each frame's timestep, f*, bonds, mean force and
/// cluster-size histogram.
fn write_per_frame(file: &hdf5::File, d: &RunData, options: &SweepSpec) -> hdf5::Result<()> {
    let thresholds: Vec<f64> = options
        .thresholds
        .iter()
        .map(|&b| f64::from_bits(b))
        .collect();
    put(file, "thresholds", &Array1::from(thresholds))?;
    put(file, "timesteps", &Array1::from(d.timesteps.clone()))?;
    put(
        file,
        "first_spanning_force",
        &nan_for_none(&d.first_spanning_force),
    )?;
    if let Some(kept) = &d.first_spanning_kept {
        put(file, "first_spanning_kept_fraction", &nan_for_none(kept))?;
    }
    put(file, "bonds", &Array1::from(d.bonds.clone()))?;
    put(file, "mean_force", &Array1::from(d.mean_force.clone()))?;
    let hist = Array2::from_shape_fn((d.size_histogram.len(), SIZE_BINS), |(t, b)| {
        d.size_histogram[t][b]
    });
    put(file, "size_histogram", &hist)?;
    Ok(())
}

/// `rigid_frames/`: the rigid clusters' observables, their f* and what of each frame's
/// spanning cluster is rigid.
fn write_rigid(rigid: &hdf5::Group, d: &RunData, k: usize) -> hdf5::Result<()> {
    write_observables(rigid, &d.rigid_frames, k)?;
    if let Some(f) = &d.rigid_first_spanning_force {
        put(rigid, "first_spanning_force", &nan_for_none(f))?;
    }
    if let Some(q) = &d.rigid_first_spanning_kept {
        put(rigid, "first_spanning_kept_fraction", &nan_for_none(q))?;
    }
    if let Some(s) = &d.spanning_cluster_rigidity {
        let particles = Array1::from_iter(s.iter().map(|s| s.map_or(0, |s| s.particles)));
        put(rigid, "spanning_cluster_particles", &particles)?;
        let largest: Vec<_> = s
            .iter()
            .map(|s| s.map(|s| s.largest_rigid_fraction))
            .collect();
        put(
            rigid,
            "spanning_cluster_largest_rigid_fraction",
            &nan_for_none(&largest),
        )?;
        let rigid_part: Vec<_> = s.iter().map(|s| s.map(|s| s.rigid_fraction)).collect();
        put(
            rigid,
            "spanning_cluster_rigid_fraction",
            &nan_for_none(&rigid_part),
        )?;
    }
    Ok(())
}

/// `pair_counts/`: the g(r) pair counts per block of frames.
fn write_pair_counts(g: &hdf5::Group, pc: &RunPairCounts, k: usize) -> hdf5::Result<()> {
    g.new_attr::<u64>()
        .create("block_frames")?
        .write_scalar(&(pc.block_frames as u64))?;
    g.new_attr::<u64>()
        .create("references")?
        .write_scalar(&(pc.references as u64))?;
    put(g, "r_edges", &Array1::from(pc.bins.edges.clone()))?;
    let nb = pc.bins.len();
    let pairs = Array2::from_shape_fn((pc.blocks.len(), nb), |(i, b)| pc.blocks[i].pairs[b]);
    let connected = Array2::from_shape_fn((pc.blocks.len(), k * nb), |(i, c)| {
        pc.blocks[i].connected[c]
    });
    put(g, "pairs", &pairs)?;
    put(g, "connected", &connected)?;
    Ok(())
}

/// `first_frame/`: the cell, particles and contacts of the run's first frame (Fig. 1's
/// snapshot).
fn write_first_frame(g: &hdf5::Group, frame: &Frame) -> hdf5::Result<()> {
    g.new_attr::<i64>()
        .create("timestep")?
        .write_scalar(&frame.timestep)?;
    let c = &frame.cell;
    put(
        g,
        "cell",
        &Array1::from(vec![c.origin[0], c.origin[1], c.lx, c.ly, c.xy]),
    )?;
    put(g, "ids", &Array1::from(frame.ids.clone()))?;
    let n = frame.positions.len();
    put(
        g,
        "positions",
        &Array2::from_shape_fn((n, 2), |(i, a)| frame.positions[i][a]),
    )?;
    if let Some(radii) = &frame.radii {
        put(g, "radii", &Array1::from(radii.clone()))?;
    }
    let m = frame.contacts.len();
    put(
        g,
        "contact_nodes",
        &Array2::from_shape_fn((m, 2), |(i, a)| {
            if a == 0 {
                frame.contacts[i].i
            } else {
                frame.contacts[i].j
            }
        }),
    )?;
    let forces: Vec<f64> = frame.contacts.iter().map(|c| c.force).collect();
    put(g, "contact_forces", &Array1::from(forces))?;
    Ok(())
}

//! `results.h5`: everything the fits and figures need (layout in
//! `docs/results-h5.md`): `/groups` (curves and per-run block sums), `/critical`,
//! `/fits`, `/rate_law`, `/rigid_groups`, `/snapshot`. The one writer and the one
//! reader of the file; written under a temporary name and renamed when complete.

use crate::error::{Error, Result};
use crate::frame::thresholds::ThresholdUnit;
use crate::group::GroupKey;
use crate::output::Staged;
use crate::reduce::curves::{GroupCurves, RunSums, ThresholdSums};
use hdf5::types::VarLenUnicode;
use std::path::{Path, PathBuf};

/// Open a finished results file for reading. Our files are complete before they are
/// renamed into place, so HDF5's advisory file lock adds nothing; without it a reader
/// never fails with "unable to lock file" while another handle is being released.
pub fn open_finished(path: &Path) -> hdf5::Result<hdf5::File> {
    hdf5::File::with_options()
        .with_fapl(|fapl| fapl.file_locking(false))
        .open(path)
}

fn h5err(path: &Path) -> impl Fn(hdf5::Error) -> Error + '_ {
    move |e| Error::input(path, format!("HDF5: {e}"))
}

fn attr_f64(loc: &hdf5::Location, name: &str, v: f64) -> hdf5::Result<()> {
    loc.new_attr::<f64>().create(name)?.write_scalar(&v)
}

fn attr_str(loc: &hdf5::Location, name: &str, v: &str) -> hdf5::Result<()> {
    let s: VarLenUnicode = v.parse().map_err(|e| hdf5::Error::from(format!("{e:?}")))?;
    loc.new_attr::<VarLenUnicode>()
        .create(name)?
        .write_scalar(&s)
}

fn read_attr_f64(loc: &hdf5::Location, name: &str) -> Option<f64> {
    loc.attr(name)
        .ok()
        .and_then(|a| a.read_scalar::<f64>().ok())
        .filter(|v| !v.is_nan())
}

/// The `threshold_unit` attribute of `loc` (files without it: the force unit).
fn read_unit(loc: &hdf5::Location, path: &Path) -> Result<ThresholdUnit> {
    match read_attr_str(loc, "threshold_unit") {
        None => Ok(ThresholdUnit::Force),
        Some(u) => u.parse().map_err(|m: String| Error::input(path, &m)),
    }
}

fn read_attr_str(loc: &hdf5::Location, name: &str) -> Option<String> {
    loc.attr(name)
        .ok()
        .and_then(|a| a.read_scalar::<VarLenUnicode>().ok())
        .map(|s| s.as_str().to_string())
}

/// The per-threshold sum arrays of [`ThresholdSums`], by dataset name.
const SUM_NAMES: [&str; 7] = [
    "wrap_any",
    "wrap_x",
    "wrap_y",
    "wrap_both",
    "largest",
    "largest_wrap",
    "chi_sum",
];

fn sum_arrays(s: &ThresholdSums) -> [&Vec<f64>; 7] {
    [
        &s.wrap_any,
        &s.wrap_x,
        &s.wrap_y,
        &s.wrap_both,
        &s.largest,
        &s.largest_wrap,
        &s.chi_sum,
    ]
}

/// Per-run extras stored beside the block sums.
#[derive(Clone, Debug, Default)]
pub struct RunExtras {
    /// Timesteps of the frames.
    pub timesteps: Vec<i64>,
    /// First spanning force per frame (NaN: never spans).
    pub first_spanning_force: Vec<f64>,
    /// Mean bond force per frame.
    pub mean_force: Vec<f64>,
    /// Bonds per frame.
    pub bonds: Vec<u32>,
    /// Clusters per log2 size bin per threshold, summed over the run's frames.
    pub size_histogram: Vec<[f64; crate::frame::percolation::SIZE_BINS]>,
}

impl From<&crate::reduce::runs::RunResult> for RunExtras {
    fn from(r: &crate::reduce::runs::RunResult) -> RunExtras {
        RunExtras {
            timesteps: r.timesteps.clone(),
            first_spanning_force: r
                .first_spanning_force
                .iter()
                .map(|f| f.unwrap_or(f64::NAN))
                .collect(),
            mean_force: r.mean_force.clone(),
            bonds: r.bonds.clone(),
            size_histogram: r.size_histogram.clone(),
        }
    }
}

/// Write one group into `parent/name`.
pub fn write_group(
    parent: &hdf5::Group,
    name: &str,
    g: &GroupCurves,
    extras: &[RunExtras],
) -> hdf5::Result<()> {
    let grp = parent.create_group(name)?;
    attr_f64(&grp, "n_particles", g.key.n_particles as f64)?;
    attr_f64(&grp, "rate", g.key.rate.unwrap_or(f64::NAN))?;
    attr_f64(&grp, "phi", g.key.phi.unwrap_or(f64::NAN))?;
    attr_f64(&grp, "kn", g.key.kn.unwrap_or(f64::NAN))?;
    grp.new_dataset_builder()
        .with_data(&g.thresholds[..])
        .create("thresholds")?;
    let m = g.means();
    let e = g.errors();
    let curves = grp.create_group("curves")?;
    for ((n, v), (_, ve)) in m.named().into_iter().zip(e.named()) {
        curves.new_dataset_builder().with_data(v).create(n)?;
        curves
            .new_dataset_builder()
            .with_data(ve)
            .create(format!("{n}_err").as_str())?;
    }
    let runs = grp.create_group("runs")?;
    for (r_idx, run) in g.runs.iter().enumerate() {
        let rg = runs.create_group(&format!("r{r_idx:04}"))?;
        attr_str(&rg, "run", &run.run)?;
        attr_f64(&rg, "block_frames", run.block_frames as f64)?;
        let nb = run.blocks.len();
        let nt = g.thresholds.len();
        let frames: Vec<u64> = run.blocks.iter().map(|b| b.frames).collect();
        rg.new_dataset_builder()
            .with_data(&frames[..])
            .create("block_frame_counts")?;
        let blocks = rg.create_group("blocks")?;
        for (k, name) in SUM_NAMES.iter().enumerate() {
            let mut a = ndarray::Array2::<f64>::zeros((nb, nt));
            for (b, s) in run.blocks.iter().enumerate() {
                for (t, v) in sum_arrays(s)[k].iter().enumerate() {
                    a[[b, t]] = *v;
                }
            }
            blocks.new_dataset_builder().with_data(&a).create(*name)?;
        }
        if run.blocks.iter().all(ThresholdSums::knows_chi_ns) {
            let a = ndarray::Array2::from_shape_fn((nb, nt), |(b, t)| run.blocks[b].chi_ns_sum[t]);
            blocks
                .new_dataset_builder()
                .with_data(&a)
                .create("chi_ns_sum")?;
        }
        if let Some(x) = extras.get(r_idx) {
            rg.new_dataset_builder()
                .with_data(&x.timesteps[..])
                .create("timesteps")?;
            rg.new_dataset_builder()
                .with_data(&x.first_spanning_force[..])
                .create("first_spanning_force")?;
            rg.new_dataset_builder()
                .with_data(&x.mean_force[..])
                .create("mean_force")?;
            rg.new_dataset_builder()
                .with_data(&x.bonds[..])
                .create("bonds")?;
        }
    }
    Ok(())
}

/// Write the critical-pass results under `/critical/gNNN` (same order as groups).
pub fn write_critical(
    file: &hdf5::File,
    critical: &[crate::reduce::critical::GroupCritical],
) -> hdf5::Result<()> {
    let root = file.create_group("critical")?;
    for (i, c) in critical.iter().enumerate() {
        let g = root.create_group(&format!("g{i:03}"))?;
        attr_f64(&g, "n_particles", c.key.n_particles as f64)?;
        attr_f64(&g, "rate", c.key.rate.unwrap_or(f64::NAN))?;
        attr_f64(&g, "f_c", c.f_c)?;
        attr_str(&g, "f_c_source", &c.f_c_source)?;
        attr_f64(&g, "frames", c.frames as f64)?;
        attr_f64(&g, "M", c.m)?;
        attr_f64(&g, "M_err", c.m_err)?;
        attr_f64(&g, "largest_spanning", c.largest_spanning)?;
        attr_str(&g, "g_estimator", &c.g_estimator)?;
        g.new_dataset_builder()
            .with_data(&c.r_edges[..])
            .create("r_edges")?;
        g.new_dataset_builder().with_data(&c.r[..]).create("r")?;
        g.new_dataset_builder().with_data(&c.g[..]).create("g")?;
        g.new_dataset_builder()
            .with_data(&c.g_err[..])
            .create("g_err")?;
        if !c.dg_df.is_empty() {
            g.new_dataset_builder()
                .with_data(&c.dg_df[..])
                .create("dg_df")?;
        }
        if let Some(first) = c.g_jackknife.first() {
            let rows =
                ndarray::Array2::from_shape_fn((c.g_jackknife.len(), first.len()), |(k, b)| {
                    c.g_jackknife[k].get(b).copied().unwrap_or(f64::NAN)
                });
            g.new_dataset_builder()
                .with_data(&rows)
                .create("g_jackknife")?;
        }
    }
    Ok(())
}

/// Write a Fig. 1 snapshot under `/snapshot`.
pub fn write_snapshot(
    file: &hdf5::File,
    s: &crate::reduce::critical::Snapshot,
) -> hdf5::Result<()> {
    let g = file.create_group("snapshot")?;
    attr_f64(&g, "n_particles", s.key.n_particles as f64)?;
    attr_f64(&g, "rate", s.key.rate.unwrap_or(f64::NAN))?;
    attr_f64(&g, "timestep", s.timestep as f64)?;
    let cell = [
        s.cell.origin[0],
        s.cell.origin[1],
        s.cell.lx,
        s.cell.ly,
        s.cell.xy,
    ];
    g.new_dataset_builder()
        .with_data(&cell[..])
        .create("cell")?;
    let pos = ndarray::Array2::from_shape_fn((s.positions.len(), 2), |(i, k)| s.positions[i][k]);
    g.new_dataset_builder()
        .with_data(&pos)
        .create("positions")?;
    g.new_dataset_builder()
        .with_data(&s.radii[..])
        .create("radii")?;
    let ij = ndarray::Array2::from_shape_fn((s.bonds.len(), 2), |(b, k)| {
        if k == 0 {
            s.bonds[b].i
        } else {
            s.bonds[b].j
        }
    });
    let img = ndarray::Array2::from_shape_fn((s.bonds.len(), 2), |(b, k)| s.bonds[b].image[k]);
    let force: Vec<f64> = s.bonds.iter().map(|b| b.force).collect();
    g.new_dataset_builder()
        .with_data(&ij)
        .create("bond_nodes")?;
    g.new_dataset_builder()
        .with_data(&img)
        .create("bond_images")?;
    g.new_dataset_builder()
        .with_data(&force[..])
        .create("bond_force")?;
    g.new_dataset_builder()
        .with_data(&s.thresholds[..])
        .create("thresholds")?;
    g.new_dataset_builder()
        .with_data(&s.kept_from[..])
        .create("kept_from")?;
    attr_str(&g, "threshold_unit", s.unit.as_str())?;
    let roots = ndarray::Array2::from_shape_fn((3, s.positions.len()), |(k, i)| s.roots[k][i]);
    g.new_dataset_builder()
        .with_data(&roots)
        .create("cluster_root")?;
    g.new_dataset_builder()
        .with_data(&s.largest_root[..])
        .create("largest_root")?;
    Ok(())
}

/// The fits' details: `/fits/fNNN` (attribute `json`, the whole
/// [`crate::reduce::scaling::exponents::RateGroupFit`], and `rate`) and `/rate_law`
/// (attribute `json`).
pub fn write_fits(file: &hdf5::File, report: &crate::reduce::fits::FitReport) -> hdf5::Result<()> {
    let root = file.create_group("fits")?;
    for (i, f) in report.fits.iter().enumerate() {
        let g = root.create_group(&format!("f{i:03}"))?;
        attr_str(&g, "json", &to_json(f)?)?;
        attr_f64(&g, "rate", f.row.rate)?;
    }
    if let Some(law) = &report.rate_law {
        let g = file.create_group("rate_law")?;
        attr_str(&g, "json", &to_json(law)?)?;
    }
    Ok(())
}

/// Compact JSON of a serializable value, as an HDF5 error on failure.
fn to_json<T: serde::Serialize>(v: &T) -> hdf5::Result<String> {
    serde_json::to_string(v).map_err(|e| hdf5::Error::from(e.to_string()))
}

/// Read every group of `results.h5` back (the sufficient statistics for the fits).
pub fn read_groups(path: &Path) -> Result<Vec<GroupCurves>> {
    let e = h5err(path);
    let file = open_finished(path).map_err(&e)?;
    let groups = file.group("groups").map_err(&e)?;
    let threshold_unit = read_unit(&file, path)?;
    let mut names = groups.member_names().map_err(&e)?;
    names.sort();
    let mut out = Vec::new();
    for name in names {
        let grp = groups.group(&name).map_err(&e)?;
        let key = GroupKey {
            n_particles: read_attr_f64(&grp, "n_particles").unwrap_or(0.0) as usize,
            rate: read_attr_f64(&grp, "rate"),
            phi: read_attr_f64(&grp, "phi"),
            kn: read_attr_f64(&grp, "kn"),
        };
        let thresholds: Vec<f64> = grp
            .dataset("thresholds")
            .and_then(|d| d.read_raw())
            .map_err(&e)?;
        let runs_grp = grp.group("runs").map_err(&e)?;
        let mut run_names = runs_grp.member_names().map_err(&e)?;
        run_names.sort();
        let mut runs = Vec::new();
        for rn in run_names {
            let rg = runs_grp.group(&rn).map_err(&e)?;
            runs.push(read_run_sums(path, &rg, &rn, thresholds.len())?);
        }
        out.push(GroupCurves {
            key,
            thresholds,
            runs,
            threshold_unit,
        });
    }
    Ok(out)
}

/// One run's group of results.h5 (`groups/NAME/runs/RN`) back: its block sums at
/// `thresholds` grid points, the optional chi without isolated nodes, and each frame's
/// first spanning force.
fn read_run_sums(path: &Path, rg: &hdf5::Group, rn: &str, thresholds: usize) -> Result<RunSums> {
    let e = h5err(path);
    let counts: Vec<u64> = rg
        .dataset("block_frame_counts")
        .and_then(|d| d.read_raw())
        .map_err(&e)?;
    let blocks_grp = rg.group("blocks").map_err(&e)?;
    let mut blocks: Vec<ThresholdSums> = counts
        .iter()
        .map(|&c| {
            let mut s = ThresholdSums::zeros(thresholds);
            s.frames = c;
            s
        })
        .collect();
    for (k, name) in SUM_NAMES.iter().enumerate() {
        let a: ndarray::Array2<f64> = blocks_grp
            .dataset(name)
            .and_then(|d| d.read_2d())
            .map_err(&e)?;
        for (b, s) in blocks.iter_mut().enumerate() {
            let target = match k {
                0 => &mut s.wrap_any,
                1 => &mut s.wrap_x,
                2 => &mut s.wrap_y,
                3 => &mut s.wrap_both,
                4 => &mut s.largest,
                5 => &mut s.largest_wrap,
                _ => &mut s.chi_sum,
            };
            target.copy_from_slice(a.row(b).as_slice().unwrap_or(&a.row(b).to_vec()));
        }
    }
    // Optional: chi without isolated nodes (absent in older files).
    if let Ok(d) = blocks_grp.dataset("chi_ns_sum") {
        let a: ndarray::Array2<f64> = d.read_2d().map_err(&e)?;
        for (b, s) in blocks.iter_mut().enumerate() {
            s.chi_ns_sum = a.row(b).to_vec();
        }
    }
    // Each frame's first spanning force (NaN: never spans), for the exact P_s.
    let first_spanning: Vec<Option<f64>> = rg
        .dataset("first_spanning_force")
        .and_then(|d| d.read_raw::<f64>())
        .map(|v| v.into_iter().map(|f| (!f.is_nan()).then_some(f)).collect())
        .unwrap_or_default();
    Ok(RunSums {
        run: read_attr_str(rg, "run").unwrap_or(rn.to_string()),
        block_frames: read_attr_f64(rg, "block_frames").unwrap_or(1.0) as usize,
        blocks,
        first_spanning,
    })
}

/// Read `/critical` back (empty when the file has none).
pub fn read_critical(path: &Path) -> Result<Vec<crate::reduce::critical::GroupCritical>> {
    let e = h5err(path);
    let file = open_finished(path).map_err(&e)?;
    let Ok(root) = file.group("critical") else {
        return Ok(Vec::new());
    };
    let mut names = root.member_names().map_err(&e)?;
    names.sort();
    let mut out = Vec::new();
    for name in names {
        let g = root.group(&name).map_err(&e)?;
        let v =
            |n: &str| -> Result<Vec<f64>> { g.dataset(n).and_then(|d| d.read_raw()).map_err(&e) };
        out.push(crate::reduce::critical::GroupCritical {
            key: GroupKey {
                n_particles: read_attr_f64(&g, "n_particles").unwrap_or(0.0) as usize,
                rate: read_attr_f64(&g, "rate"),
                phi: None,
                kn: None,
            },
            f_c: read_attr_f64(&g, "f_c").unwrap_or(f64::NAN),
            f_c_source: read_attr_str(&g, "f_c_source").unwrap_or_default(),
            frames: read_attr_f64(&g, "frames").unwrap_or(0.0) as usize,
            m: read_attr_f64(&g, "M").unwrap_or(f64::NAN),
            m_err: read_attr_f64(&g, "M_err").unwrap_or(f64::NAN),
            largest_spanning: read_attr_f64(&g, "largest_spanning").unwrap_or(f64::NAN),
            r_edges: v("r_edges")?,
            r: v("r")?,
            g: v("g")?,
            g_err: v("g_err")?,
            // absent in files written before the jackknife was kept: eta keeps its fit error
            g_jackknife: match g.dataset("g_jackknife") {
                Ok(d) => {
                    let a: ndarray::Array2<f64> = d.read_2d().map_err(&e)?;
                    a.outer_iter().map(|row| row.to_vec()).collect()
                }
                Err(_) => Vec::new(),
            },
            dg_df: match g.dataset("dg_df") {
                Ok(d) => d.read_raw().map_err(&e)?,
                Err(_) => Vec::new(),
            },
            g_estimator: read_attr_str(&g, "g_estimator").unwrap_or_default(),
        });
    }
    Ok(out)
}

/// Read `/snapshot` back (None when the file has none).
pub fn read_snapshot(path: &Path) -> Result<Option<crate::reduce::critical::Snapshot>> {
    let e = h5err(path);
    let file = open_finished(path).map_err(&e)?;
    let Ok(g) = file.group("snapshot") else {
        return Ok(None);
    };
    let cell: Vec<f64> = g.dataset("cell").and_then(|d| d.read_raw()).map_err(&e)?;
    let pos: ndarray::Array2<f64> = g
        .dataset("positions")
        .and_then(|d| d.read_2d())
        .map_err(&e)?;
    let ij: ndarray::Array2<u32> = g
        .dataset("bond_nodes")
        .and_then(|d| d.read_2d())
        .map_err(&e)?;
    let img: ndarray::Array2<i64> = g
        .dataset("bond_images")
        .and_then(|d| d.read_2d())
        .map_err(&e)?;
    let force: Vec<f64> = g
        .dataset("bond_force")
        .and_then(|d| d.read_raw())
        .map_err(&e)?;
    let thresholds: Vec<f64> = g
        .dataset("thresholds")
        .and_then(|d| d.read_raw())
        .map_err(&e)?;
    let kept_from: Option<Vec<f64>> = g.dataset("kept_from").and_then(|d| d.read_raw()).ok();
    let unit = read_unit(&g, path)?;
    let roots: ndarray::Array2<u32> = g
        .dataset("cluster_root")
        .and_then(|d| d.read_2d())
        .map_err(&e)?;
    let largest: Vec<u32> = g
        .dataset("largest_root")
        .and_then(|d| d.read_raw())
        .map_err(&e)?;
    if cell.len() != 5 || thresholds.len() != 3 || roots.nrows() != 3 || largest.len() != 3 {
        return Err(Error::input(
            path,
            "/snapshot has unexpected shapes (see docs/results-h5.md)",
        ));
    }
    let bonds = (0..force.len())
        .map(|b| crate::frame::network::Bond {
            i: ij[[b, 0]],
            j: ij[[b, 1]],
            image: [img[[b, 0]], img[[b, 1]]],
            force: force[b],
        })
        .collect();
    Ok(Some(crate::reduce::critical::Snapshot {
        key: GroupKey {
            n_particles: read_attr_f64(&g, "n_particles").unwrap_or(0.0) as usize,
            rate: read_attr_f64(&g, "rate"),
            phi: None,
            kn: None,
        },
        timestep: read_attr_f64(&g, "timestep").unwrap_or(0.0) as i64,
        cell: crate::cell::Cell::tilted([cell[0], cell[1]], cell[2], cell[3], cell[4]),
        positions: pos.rows().into_iter().map(|r| [r[0], r[1]]).collect(),
        radii: g.dataset("radii").and_then(|d| d.read_raw()).map_err(&e)?,
        bonds,
        thresholds: [thresholds[0], thresholds[1], thresholds[2]],
        // older files: the force units, where a bond is kept from the threshold
        unit,
        kept_from: match kept_from.as_deref() {
            Some(&[a, b, c]) => [a, b, c],
            _ => [thresholds[0], thresholds[1], thresholds[2]],
        },
        roots: [
            roots.row(0).to_vec(),
            roots.row(1).to_vec(),
            roots.row(2).to_vec(),
        ],
        largest_root: [largest[0], largest[1], largest[2]],
    }))
}

/// Write `results.h5` atomically with the groups and their per-run extras, plus
/// free-form metadata attributes; `extend` may add more (fits, g(r), snapshots).
pub fn write_results(
    dest: &Path,
    groups: &[GroupCurves],
    extras: &[Vec<RunExtras>],
    metadata: &[(&str, String)],
    extend: impl FnOnce(&hdf5::File) -> hdf5::Result<()>,
) -> Result<PathBuf> {
    let staged = Staged::new(dest);
    {
        let e = h5err(staged.path());
        // Strong close: closing the file closes every object in it, so no handle keeps
        // the file (and its lock) open after this block.
        let file = hdf5::File::with_options()
            .with_fapl(|fapl| fapl.fclose_degree(hdf5::file::FileCloseDegree::Strong))
            .create(staged.path())
            .map_err(&e)?;
        attr_str(
            &file,
            "layout",
            "shearperc results v1; see docs/results-h5.md",
        )
        .map_err(&e)?;
        for (k, v) in metadata {
            attr_str(&file, k, v).map_err(&e)?;
        }
        let g = file.create_group("groups").map_err(&e)?;
        for (i, grp) in groups.iter().enumerate() {
            write_group(
                &g,
                &format!("g{i:03}"),
                grp,
                extras.get(i).map(|v| &v[..]).unwrap_or(&[]),
            )
            .map_err(&e)?;
        }
        extend(&file).map_err(&e)?;
        file.flush().map_err(&e)?;
        file.close().map_err(&e)?;
    }
    staged.commit()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frame::observables::FrameObservables;

    #[test]
    fn results_h5_round_trip() {
        let dir = tempfile::tempdir().unwrap();
        let mut f = FrameObservables::with_len(2);
        f.wrap_x = vec![true, false];
        f.largest = vec![7, 3];
        f.chi_sum = vec![1.5, 2.5];
        let runs = vec![RunSums::from_frames(
            "a".into(),
            &[f.clone(), f.clone(), f],
            2,
            2,
        )];
        let g = GroupCurves {
            key: GroupKey {
                n_particles: 10,
                rate: Some(1e-3),
                phi: None,
                kn: Some(1.0),
            },
            thresholds: vec![0.1, 0.2],
            threshold_unit: Default::default(),
            runs,
        };
        let path = dir.path().join("results.h5");
        write_results(
            &path,
            std::slice::from_ref(&g),
            &[],
            &[("command", "test".into())],
            |_| Ok(()),
        )
        .unwrap();
        let back = read_groups(&path).unwrap();
        assert_eq!(back, vec![g]);
        // No partial files left behind.
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    }
}

#[cfg(test)]
mod locking_tests {
    use super::*;
    use crate::frame::observables::FrameObservables;

    /// A finished file is readable while another process-level handle still holds
    /// HDF5's lock on it (CI once saw "unable to lock file, errno = 11" there).
    #[test]
    fn finished_files_read_while_a_locked_handle_is_open() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("results.h5");
        let runs = vec![RunSums::from_frames(
            "a".into(),
            &[FrameObservables::with_len(1)],
            1,
            1,
        )];
        let g = GroupCurves {
            key: GroupKey {
                n_particles: 4,
                rate: None,
                phi: None,
                kn: None,
            },
            thresholds: vec![0.5],
            threshold_unit: Default::default(),
            runs,
        };
        write_results(&path, std::slice::from_ref(&g), &[], &[], |_| Ok(())).unwrap();
        // Another descriptor of the same file taking an exclusive flock, as a writer's
        // handle being released does.
        let holder = std::fs::File::open(&path).unwrap();
        use std::os::fd::AsRawFd;
        extern "C" {
            fn flock(fd: i32, operation: i32) -> i32;
        }
        const LOCK_EX: i32 = 2;
        assert_eq!(unsafe { flock(holder.as_raw_fd(), LOCK_EX) }, 0);
        assert_eq!(read_groups(&path).unwrap(), vec![g]);
        drop(holder);
    }
}

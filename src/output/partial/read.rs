//! Reading a partial back: the seal first, then the schema, completeness, and every dataset's shape and values.

use super::{get_str, h5, Partial, RunIdentity, SCHEMA, SCHEMA_VERSION};
use crate::cell::Cell;
use crate::error::{Error, Result};
use crate::frame::correlation::RunPairCounts;
use crate::frame::correlation::{RadialBins, ThresholdPairCounts};
use crate::frame::observables::FrameObservables;
use crate::frame::percolation::SIZE_BINS;
use crate::frame::rigidity::SpanningClusterRigidity;
use crate::frame::sweep::RunData;
use crate::frame::{Contact, Frame};
use crate::output::seal::{self, Seal};
use crate::read::dump::Run;
use crate::read::run_json::RunConfig;
use crate::reduce::runs::{RunResult, SweepSpec};
use ndarray::Array2;
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// Read a partial: its seal is checked first (before libhdf5 parses anything), then its
/// schema, completeness, and every dataset's shape and values against the frame and
/// threshold counts and against physics (`read_body`). Unfinished files, other
/// schemas and versions, and any inconsistency are refused, naming the file and the
/// dataset.
pub fn read(path: &Path) -> Result<Partial> {
    let seal = seal::verify(path)?;
    let file_size = std::fs::metadata(path)
        .map_err(|e| Error::io(path, e))?
        .len();
    let file = crate::output::results_h5::open_finished(path)
        .map_err(|e| Error::input(path, format!("not a readable partial result (HDF5: {e})")))?;
    let schema = get_str(&file, "schema").unwrap_or_default();
    if schema != SCHEMA {
        return Err(Error::input(
            path,
            format!("not a shearperc partial result (schema {schema:?}, expected {SCHEMA:?})"),
        ));
    }
    let version = file
        .attr("schema_version")
        .and_then(|a| a.read_scalar::<u32>())
        .map_err(h5(path))?;
    if version != SCHEMA_VERSION {
        return Err(Error::input(
            path,
            format!(
                "partial schema version {version}, this shearperc reads version {SCHEMA_VERSION}: \
                 remake it from its run with this version"
            ),
        ));
    }
    if file
        .attr("complete")
        .and_then(|a| a.read_scalar::<u8>())
        .ok()
        != Some(1)
    {
        return Err(Error::input(
            path,
            "unfinished partial (its writer stopped before the end): remake it",
        ));
    }
    let reader = Datasets {
        path,
        file_size,
        spans_above: false,
    };
    let mut partial = read_body(&reader, &file)?;
    partial.seal = seal;
    Ok(partial)
}

fn parse_json<T: for<'de> Deserialize<'de>>(path: &Path, what: &str, text: &str) -> Result<T> {
    serde_json::from_str(text)
        .map_err(|e| Error::input(path, format!("partial: invalid {what} attribute: {e}")))
}

/// Datasets of one partial, read only after their shape is checked: against the shape
/// the frame and threshold counts demand, and against what a file of this size can hold
/// (so that no allocation is sized by a damaged header).
/// P_s is exact from f*: a frame spans at threshold t exactly when t <= f*, and then
/// (only then) its largest spanning cluster is not empty. `what` names the clusters
/// ("" connected, "rigid ") in the refusal.
fn spanning_agrees_with_first_spanning_force(
    r: &Datasets,
    what: &str,
    frames: &[FrameObservables],
    first_spanning_force: &[f64],
    grid: &[f64],
) -> Result<()> {
    for (i, (obs, f)) in frames.iter().zip(first_spanning_force).enumerate() {
        for (t, &th) in grid.iter().enumerate() {
            let spans = obs.wrap_x[t] || obs.wrap_y[t];
            let spanning = if r.spans_above { *f <= th } else { *f >= th };
            if spans != spanning || spans != (obs.largest_wrap[t] > 0) {
                return Err(r.bad(format_args!(
                    "frame {i}, threshold {th}: the {what}wrap flags (spanning: {spans}), the largest spanning {what}cluster ({}) and the first spanning force ({f}) disagree",
                    obs.largest_wrap[t]
                )));
            }
        }
    }
    Ok(())
}

#[derive(Clone, Copy)]
struct Datasets<'a> {
    path: &'a Path,
    file_size: u64,
    /// Frames span above their first spanning threshold (the rank unit, P_s rising
    /// with q) rather than below it: the direction of the checks that follow it.
    spans_above: bool,
}

impl Datasets<'_> {
    fn bad(&self, what: impl std::fmt::Display) -> Error {
        Error::input(self.path, format!("partial: {what}"))
    }

    fn h5(&self, name: &str) -> impl Fn(hdf5::Error) -> Error + '_ {
        let name = name.to_string();
        move |e| self.bad(format_args!("dataset `{name}`: HDF5: {e}"))
    }

    /// The dataset `name` of `loc` (its full name for messages), after checking that
    /// its shape is `expected` (None: any length in that axis) and that it fits the file.
    fn dataset<T: hdf5::H5Type>(
        &self,
        loc: &hdf5::Group,
        name: &str,
        expected: &[Option<usize>],
        meaning: &str,
    ) -> Result<(hdf5::Dataset, String, Vec<usize>)> {
        let full = format!("{}/{name}", loc.name().trim_end_matches('/'));
        let full = full.trim_start_matches('/').to_string();
        let ds = loc
            .dataset(name)
            .map_err(|_| self.bad(format_args!("dataset `{full}` is missing ({meaning})")))?;
        let shape = ds.shape();
        let fits = shape.len() == expected.len()
            && shape
                .iter()
                .zip(expected)
                .all(|(s, e)| e.is_none_or(|e| *s == e));
        if !fits {
            let want: Vec<String> = expected
                .iter()
                .map(|e| e.map_or("any".to_string(), |e| e.to_string()))
                .collect();
            return Err(self.bad(format_args!(
                "dataset `{full}` has shape {shape:?}, expected [{}] ({meaning})",
                want.join(", ")
            )));
        }
        // deflate expands at most ~1000x: a dataset that claims more than that of the
        // whole file is a damaged header, not data
        let bytes = shape
            .iter()
            .try_fold(std::mem::size_of::<T>() as u64, |b, &s| {
                b.checked_mul(s as u64)
            });
        let limit = self.file_size.saturating_mul(2048).saturating_add(1 << 20);
        if bytes.is_none_or(|b| b > limit) {
            return Err(self.bad(format_args!(
                "dataset `{full}` claims shape {shape:?}, more than a file of {} bytes can hold",
                self.file_size
            )));
        }
        Ok((ds, full, shape))
    }

    fn vec<T: hdf5::H5Type>(
        &self,
        loc: &hdf5::Group,
        name: &str,
        len: Option<usize>,
        meaning: &str,
    ) -> Result<(Vec<T>, String)> {
        let (ds, full, _) = self.dataset::<T>(loc, name, &[len], meaning)?;
        let v = ds.read_raw::<T>().map_err(self.h5(&full))?;
        Ok((v, full))
    }

    /// A matrix of counts: its shape `(rows, cols)` checked, every value finite and
    /// >= 0.
    fn count_matrix(
        &self,
        loc: &hdf5::Group,
        name: &str,
        (rows, cols): (usize, usize),
        meaning: &str,
    ) -> Result<Array2<f64>> {
        let (m, full) = self.mat::<f64>(loc, name, Some(rows), Some(cols), meaning)?;
        self.values(&full, m.iter().copied(), "a finite count >= 0", |v| {
            v.is_finite() && v >= 0.0
        })?;
        Ok(m)
    }

    fn mat<T: hdf5::H5Type>(
        &self,
        loc: &hdf5::Group,
        name: &str,
        rows: Option<usize>,
        cols: Option<usize>,
        meaning: &str,
    ) -> Result<(Array2<T>, String)> {
        let (ds, full, _) = self.dataset::<T>(loc, name, &[rows, cols], meaning)?;
        let v = ds.read_2d::<T>().map_err(self.h5(&full))?;
        Ok((v, full))
    }

    fn attr<T: hdf5::H5Type>(&self, loc: &hdf5::Location, name: &str) -> Result<T> {
        loc.attr(name)
            .and_then(|a| a.read_scalar::<T>())
            .map_err(|e| self.bad(format_args!("attribute `{name}`: HDF5: {e}")))
    }

    fn str_attr(&self, loc: &hdf5::Location, name: &str) -> Result<String> {
        get_str(loc, name).map_err(|e| self.bad(format_args!("attribute `{name}`: HDF5: {e}")))
    }

    /// The optional dataset `first_spanning_kept_fraction` of `loc` (partials written
    /// before it lack it): one per frame, a fraction in (0, 1] exactly where the
    /// matching first spanning force `fsf` is not NaN.
    fn kept_fractions(&self, loc: &hdf5::Group, fsf: &[f64]) -> Result<Option<Vec<Option<f64>>>> {
        let name = "first_spanning_kept_fraction";
        if loc.dataset(name).is_err() {
            return Ok(None);
        }
        let per_frame = "one per frame (the length of `timesteps`)";
        let (q, full) = self.vec::<f64>(loc, name, Some(fsf.len()), per_frame)?;
        if let Some((i, (q, f))) = q.iter().zip(fsf).enumerate().find(|(_, (q, f))| {
            q.is_nan() != f.is_nan() || !(q.is_nan() || (**q > 0.0 && **q <= 1.0))
        }) {
            return Err(self.bad(format_args!(
                "dataset `{full}`: frame {i}: kept fraction {q} with first spanning force {f}; expected a fraction in (0, 1] where the frame spans, NaN where it never does"
            )));
        }
        Ok(Some(
            q.into_iter().map(|q| (!q.is_nan()).then_some(q)).collect(),
        ))
    }

    /// The dataset `first_spanning_force` of `loc`: one per frame, each a finite
    /// threshold >= 0 or NaN (never spans).
    fn first_spanning_forces(&self, loc: &hdf5::Group, frames: usize) -> Result<Vec<f64>> {
        let (f, full) = self.vec::<f64>(
            loc,
            "first_spanning_force",
            Some(frames),
            "one per frame (the length of `timesteps`)",
        )?;
        self.values(
            &full,
            f.iter().copied(),
            "a finite threshold >= 0, or NaN (never spans)",
            |v| v.is_nan() || (v.is_finite() && v >= 0.0),
        )?;
        Ok(f)
    }

    fn values<T: Copy + std::fmt::Debug>(
        &self,
        full: &str,
        values: impl IntoIterator<Item = T>,
        rule: &str,
        ok: impl Fn(T) -> bool,
    ) -> Result<()> {
        match values.into_iter().enumerate().find(|(_, v)| !ok(*v)) {
            None => Ok(()),
            Some((i, v)) => Err(self.bad(format_args!(
                "dataset `{full}`: value {v:?} at index {i}; expected {rule}"
            ))),
        }
    }
}

/// What a partial records of the rigid clusters (`rigid_frames`); the per-frame
/// series are None in partials written before they were recorded.
#[derive(Default)]
struct RigidRecords {
    frames: Vec<FrameObservables>,
    first_spanning_force: Option<Vec<Option<f64>>>,
    first_spanning_kept: Option<Vec<Option<f64>>>,
    spanning_cluster: Option<Vec<Option<SpanningClusterRigidity>>>,
}

/// The group `rigid_frames`, checked: the observables as the connected ones; the rigid
/// f* agreeing with the wrap flags and q* with it; the spanning force cluster present
/// exactly where the connected f* (`fsf`) is, with at most N particles and its rigid
/// fractions in (0, 1] (the largest rigid cluster) and [0, 1] (rigid clusters of >= 3).
fn read_rigid(
    r: &Datasets,
    g: &hdf5::Group,
    frames: usize,
    k: usize,
    n_particles: usize,
    grid: &[f64],
    fsf: &[f64],
) -> Result<RigidRecords> {
    let obs = read_observables(r, g, frames, k, n_particles, false)?;
    let (first_spanning_force, first_spanning_kept) = match g.dataset("first_spanning_force") {
        Ok(_) => {
            let f = r.first_spanning_forces(g, frames)?;
            spanning_agrees_with_first_spanning_force(r, "rigid ", &obs, &f, grid)?;
            let kept = r.kept_fractions(g, &f)?;
            (
                Some(f.into_iter().map(|f| (!f.is_nan()).then_some(f)).collect()),
                kept,
            )
        }
        Err(_) => (None, None),
    };
    let spanning_cluster = match g.dataset("spanning_cluster_particles") {
        Ok(_) => {
            let per_frame = "one per frame (the length of `timesteps`)";
            let (particles, full) =
                r.vec::<u32>(g, "spanning_cluster_particles", Some(frames), per_frame)?;
            if let Some((i, (p, f))) = particles
                .iter()
                .zip(fsf)
                .enumerate()
                .find(|(_, (p, f))| (**p == 0) != f.is_nan() || **p as usize > n_particles)
            {
                return Err(r.bad(format_args!(
                    "dataset `{full}`: frame {i}: {p} particles with first spanning force {f}; expected 1 to N = {n_particles} where the frame spans, 0 where it never does"
                )));
            }
            let fraction = |name: &str, low: f64| -> Result<Vec<f64>> {
                let (v, full) = r.vec::<f64>(g, name, Some(frames), per_frame)?;
                if let Some((i, (v, p))) =
                    v.iter().zip(&particles).enumerate().find(|(_, (v, p))| {
                        v.is_nan() != (**p == 0) || !(v.is_nan() || (**v >= low && **v <= 1.0))
                    })
                {
                    return Err(r.bad(format_args!(
                        "dataset `{full}`: frame {i}: fraction {v} of a spanning cluster of {p} particles; expected a fraction in {} where the frame spans, NaN where it never does",
                        if low == 0.0 { "[0, 1]" } else { "(0, 1]" }
                    )));
                }
                Ok(v)
            };
            let largest = fraction("spanning_cluster_largest_rigid_fraction", f64::MIN_POSITIVE)?;
            let rigid = fraction("spanning_cluster_rigid_fraction", 0.0)?;
            Some(
                particles
                    .iter()
                    .zip(largest.iter().zip(&rigid))
                    .map(|(&particles, (&largest_rigid_fraction, &rigid_fraction))| {
                        (particles > 0).then_some(SpanningClusterRigidity {
                            particles,
                            largest_rigid_fraction,
                            rigid_fraction,
                        })
                    })
                    .collect(),
            )
        }
        Err(_) => None,
    };
    Ok(RigidRecords {
        frames: obs,
        first_spanning_force,
        first_spanning_kept,
        spanning_cluster,
    })
}

/// The per-frame observables of one group (`frames` or `rigid_frames`), each checked:
/// flags 0 or 1, 0 <= largest_wrap <= largest <= N, largest not growing as the
/// threshold rises (a higher threshold keeps a subset of the bonds; in the rank unit a
/// superset, so not shrinking), 0 <= chi <= N^2,
/// and, when the clusters `partition` the nodes (connected clusters; rigid clusters
/// share nodes), N - largest <= chi <= (N - largest)^2.
fn read_observables(
    r: &Datasets,
    g: &hdf5::Group,
    frames: usize,
    k: usize,
    n: usize,
    partition: bool,
) -> Result<Vec<FrameObservables>> {
    let (f, k) = (Some(frames), Some(k));
    let flag = |name: &str| -> Result<Array2<u8>> {
        let (a, full) = r.mat::<u8>(g, name, f, k, OBSERVABLE_SHAPE)?;
        r.values(&full, a.iter().copied(), "0 or 1", |v| v <= 1)?;
        Ok(a)
    };
    let (wx, wy, wb) = (flag("wrap_x")?, flag("wrap_y")?, flag("wrap_both")?);
    let largest = read_largest(r, g, (f, k), n)?;
    let (largest_wrap, full_w) = r.mat::<u32>(g, "largest_wrap", f, k, OBSERVABLE_SHAPE)?;
    if let Some(((i, t), v)) = largest_wrap
        .indexed_iter()
        .find(|((i, t), &v)| v > largest[[*i, *t]])
    {
        return Err(r.bad(format_args!(
            "dataset `{full_w}`: frame {i}, threshold {t}: largest spanning cluster {v} > largest cluster {}",
            largest[[i, t]]
        )));
    }
    let chi = read_chi(r, g, (f, k), n, &largest, partition)?;
    let chi_ns = read_chi_ns(r, g, (f, k), &chi)?;
    Ok((0..frames)
        .map(|i| FrameObservables {
            wrap_x: wx.row(i).iter().map(|&v| v != 0).collect(),
            wrap_y: wy.row(i).iter().map(|&v| v != 0).collect(),
            wrap_both: wb.row(i).iter().map(|&v| v != 0).collect(),
            largest: largest.row(i).to_vec(),
            largest_wrap: largest_wrap.row(i).to_vec(),
            chi_sum: chi.row(i).to_vec(),
            chi_ns_sum: chi_ns.as_ref().map_or(Vec::new(), |a| a.row(i).to_vec()),
        })
        .collect())
}

/// Frames x thresholds: the shape every observable dataset has.
type Shape = (Option<usize>, Option<usize>);

/// What that shape means, for the refusals.
const OBSERVABLE_SHAPE: &str = "frames x thresholds";

/// `largest`: cluster sizes at most N, never growing with the threshold (shrinking
/// in the rank unit, where a higher q keeps more bonds).
fn read_largest(r: &Datasets, g: &hdf5::Group, (f, k): Shape, n: usize) -> Result<Array2<u32>> {
    let (largest, full_l) = r.mat::<u32>(g, "largest", f, k, OBSERVABLE_SHAPE)?;
    r.values(
        &full_l,
        largest.iter().copied(),
        &format!("a cluster size <= N = {n}"),
        |v| v as usize <= n,
    )?;
    for (i, row) in largest.rows().into_iter().enumerate() {
        // in the rank unit a higher q keeps more bonds
        let against = |a: u32, b: u32| if r.spans_above { b < a } else { b > a };
        if let Some(t) = (1..row.len()).find(|&t| against(row[t - 1], row[t])) {
            return Err(r.bad(format_args!(
                "dataset `{full_l}`: frame {i}: the largest cluster goes from {} to {} between thresholds {} and {t}; a higher threshold keeps {} bonds",
                row[t - 1],
                row[t],
                t - 1,
                if r.spans_above { "more (the rank unit)" } else { "fewer" }
            )));
        }
    }
    Ok(largest)
}

/// `chi_sum`: finite, at most N^2, and where the clusters partition the nodes
/// (`partition`), between m and m^2 for the m = N - largest nodes outside the largest.
fn read_chi(
    r: &Datasets,
    g: &hdf5::Group,
    (f, k): Shape,
    n: usize,
    largest: &Array2<u32>,
    partition: bool,
) -> Result<Array2<f64>> {
    let n2 = (n as f64) * (n as f64);
    let bound = format!("finite, between 0 and N^2 = {n2}");
    let (chi, full_c) = r.mat::<f64>(g, "chi_sum", f, k, OBSERVABLE_SHAPE)?;
    r.values(&full_c, chi.iter().copied(), &bound, |v| {
        (0.0..=n2).contains(&v)
    })?;
    if partition {
        // connected clusters partition the N nodes: the clusters other than the largest
        // hold the rest, m = N - largest nodes, so m <= sum s^2 <= m^2
        if let Some(((i, t), v)) = chi.indexed_iter().find(|((i, t), &v)| {
            let m = (n - largest[[*i, *t]] as usize) as f64;
            !(m..=m * m).contains(&v)
        }) {
            return Err(r.bad(format_args!(
                "dataset `{full_c}`: frame {i}, threshold {t}: {v}; expected between N - largest and (N - largest)^2 (largest {})",
                largest[[i, t]]
            )));
        }
    }
    Ok(chi)
}

/// `chi_ns_sum` where present (partials older than it lack it): the same sum without
/// isolated nodes, between 0 and chi_sum.
fn read_chi_ns(
    r: &Datasets,
    g: &hdf5::Group,
    (f, k): Shape,
    chi: &Array2<f64>,
) -> Result<Option<Array2<f64>>> {
    Ok(match g.dataset("chi_ns_sum") {
        Ok(_) => {
            let (a, full) = r.mat::<f64>(g, "chi_ns_sum", f, k, OBSERVABLE_SHAPE)?;
            // the same sum without isolated nodes: between 0 and chi_sum
            if let Some(((i, t), v)) = a
                .indexed_iter()
                .find(|((i, t), &v)| !(0.0..=chi[[*i, *t]]).contains(&v))
            {
                return Err(r.bad(format_args!(
                    "dataset `{full}`: frame {i}, threshold {t}: {v}; expected between 0 and chi_sum ({})",
                    chi[[i, t]]
                )));
            }
            Some(a)
        }
        Err(_) => None,
    })
}

/// Largest N a partial may claim (node indices are u32).
const MAX_PARTICLES: u64 = u32::MAX as u64;

fn read_body(r: &Datasets, file: &hdf5::File) -> Result<Partial> {
    let path = r.path;
    let options: SweepSpec = parse_json(path, "options", &r.str_attr(file, "options")?)?;
    let r = &Datasets {
        spans_above: options.settings.threshold_unit.spans_above(),
        ..*r
    };
    let identity: RunIdentity = parse_json(path, "identity", &r.str_attr(file, "identity")?)?;
    let truncations = parse_json(path, "truncations", &r.str_attr(file, "truncations")?)?;
    let grid = read_grid(r, file, &options)?;
    let k = grid.len();
    let (n_particles, config, run_json) = read_particle_count(r, file)?;
    let root = file.as_group().map_err(r.h5("/"))?;
    let PerFrame {
        timesteps,
        fsf,
        kept,
        bonds,
        mean_force,
        size_histogram,
    } = read_per_frame(r, &root, k, n_particles)?;
    let frames = timesteps.len();
    let group = |name: &str| file.group(name).ok();
    let frame_obs = read_observables(
        r,
        &group("frames").ok_or_else(|| r.bad("group `frames` is missing"))?,
        frames,
        k,
        n_particles,
        true,
    )?;
    spanning_agrees_with_first_spanning_force(r, "", &frame_obs, &fsf, &grid)?;
    let rigid = match group("rigid_frames") {
        Some(g) => read_rigid(r, &g, frames, k, n_particles, &grid, &fsf)?,
        None if options.settings.rigidity => {
            return Err(r.bad("group `rigid_frames` is missing, but the options say --rigidity"))
        }
        None => RigidRecords::default(),
    };
    let pair_counts = match group("pair_counts") {
        Some(g) => Some(read_pair_counts(r, &g, frames, k, n_particles)?),
        None => None,
    };
    let data = RunData {
        n_particles,
        timesteps,
        frames: frame_obs,
        first_spanning_force: fsf
            .into_iter()
            .map(|f| (!f.is_nan()).then_some(f))
            .collect(),
        first_spanning_kept: kept,
        bonds,
        mean_force,
        truncations,
        size_histogram,
        rigid_frames: rigid.frames,
        rigid_first_spanning_force: rigid.first_spanning_force,
        rigid_first_spanning_kept: rigid.first_spanning_kept,
        spanning_cluster_rigidity: rigid.spanning_cluster,
        pair_counts,
        discarded_frames: 0,
        late_frames_dropped: 0,
    };
    let run = read_run(r, file, config, run_json)?;
    let first_frame = match group("first_frame") {
        Some(g) => Some(read_frame(r, &g, n_particles)?),
        None => None,
    };
    Ok(Partial {
        path: path.to_path_buf(),
        result: RunResult::new(&run, data),
        options,
        identity,
        first_frame,
        seal: Seal::Unsealed,
    })
}

/// The run the partial was swept from: its directory and dumps as recorded, the
/// run.json it had then, and whether its DONE marker existed (absent: not recorded).
fn read_run(
    r: &Datasets,
    file: &hdf5::File,
    config: Option<RunConfig>,
    run_json: String,
) -> Result<Run> {
    Ok(Run {
        dir: PathBuf::from(r.str_attr(file, "run")?),
        atoms: PathBuf::from(r.str_attr(file, "atoms")?),
        pairs: PathBuf::from(r.str_attr(file, "pairs")?),
        config,
        run_json,
        done: file
            .attr("done")
            .and_then(|a| a.read_scalar::<u8>())
            .ok()
            .map(|v| v != 0),
    })
}

/// The threshold grid: the options' (finite, strictly ascending) and the `thresholds`
/// dataset, which must agree bit for bit.
fn read_grid(r: &Datasets, file: &hdf5::File, options: &SweepSpec) -> Result<Vec<f64>> {
    let k = options.thresholds.len();
    let grid: Vec<f64> = options
        .thresholds
        .iter()
        .map(|&b| f64::from_bits(b))
        .collect();
    if k == 0 || grid.iter().any(|t| !t.is_finite()) || grid.windows(2).any(|w| w[0] >= w[1]) {
        return Err(r.bad("the options' threshold grid must be finite and strictly ascending"));
    }
    let (thresholds, full) = r.vec::<f64>(file, "thresholds", Some(k), "the options' grid")?;
    if thresholds
        .iter()
        .map(|t| t.to_bits())
        .ne(options.thresholds.iter().copied())
    {
        return Err(r.bad(format_args!(
            "dataset `{full}` differs from the options' threshold grid"
        )));
    }
    Ok(grid)
}

/// N (from 1 to MAX_PARTICLES) and the run.json the run had when it was swept (parsed,
/// and its text), which must agree on it.
fn read_particle_count(
    r: &Datasets,
    file: &hdf5::File,
) -> Result<(usize, Option<RunConfig>, String)> {
    let path = r.path;
    let n64 = r.attr::<u64>(file, "n_particles")?;
    if !(1..=MAX_PARTICLES).contains(&n64) {
        return Err(r.bad(format_args!(
            "attribute `n_particles` = {n64}; expected a particle count from 1 to {MAX_PARTICLES}"
        )));
    }
    let n_particles = n64 as usize;
    let run_json = r.str_attr(file, "run_json")?;
    // the run.json the run had when it was swept, checked as any run.json is; its
    // errors name the attribute as `FILE/run_json:LINE`
    let config = if run_json.trim().is_empty() {
        None
    } else {
        Some(RunConfig::parse(&path.join("run_json"), &run_json)?)
    };
    if let Some(planned) = config.as_ref().and_then(|c| c.n_particles) {
        if planned as u64 != n64 {
            return Err(r.bad(format_args!(
                "attribute `n_particles` = {n64}, but its run.json says {planned}"
            )));
        }
    }
    Ok((n_particles, config, run_json))
}

/// The root's per-frame datasets.
struct PerFrame {
    timesteps: Vec<i64>,
    /// f* per frame, NaN where the frame never spans.
    fsf: Vec<f64>,
    kept: Option<Vec<Option<f64>>>,
    bonds: Vec<u32>,
    mean_force: Vec<f64>,
    size_histogram: Vec<[f64; SIZE_BINS]>,
}

/// Timesteps (strictly increasing), f* and its kept fraction, bonds (at most 16 N),
/// mean forces (finite, >= 0) and the size histogram (thresholds x log2 bins).
fn read_per_frame(
    r: &Datasets,
    root: &hdf5::Group,
    k: usize,
    n_particles: usize,
) -> Result<PerFrame> {
    let (timesteps, full) = r.vec::<i64>(root, "timesteps", None, "one per frame")?;
    if let Some(w) = timesteps.windows(2).position(|w| w[0] >= w[1]) {
        return Err(r.bad(format_args!(
            "dataset `{full}`: timestep {} at frame {} is followed by {}; expected strictly increasing timesteps",
            timesteps[w],
            w,
            timesteps[w + 1]
        )));
    }
    let frames = timesteps.len();
    let per_frame = "one per frame (the length of `timesteps`)";
    let fsf = r.first_spanning_forces(root, frames)?;
    let kept = r.kept_fractions(root, &fsf)?;
    let (bonds, full) = r.vec::<u32>(root, "bonds", Some(frames), per_frame)?;
    let max_bonds = 16 * n_particles as u64;
    r.values(
        &full,
        bonds.iter().copied(),
        &format!("at most 16 N = {max_bonds} contacts"),
        |v| v as u64 <= max_bonds,
    )?;
    let (mean_force, full) = r.vec::<f64>(root, "mean_force", Some(frames), per_frame)?;
    r.values(
        &full,
        mean_force.iter().copied(),
        "a finite mean force >= 0",
        |v| v.is_finite() && v >= 0.0,
    )?;
    let hist = r.count_matrix(
        root,
        "size_histogram",
        (k, SIZE_BINS),
        "thresholds x log2 size bins",
    )?;
    let size_histogram = hist
        .rows()
        .into_iter()
        .map(|row| {
            let mut a = [0.0; SIZE_BINS];
            for (x, v) in a.iter_mut().zip(row) {
                *x = *v;
            }
            a
        })
        .collect();
    Ok(PerFrame {
        timesteps,
        fsf,
        kept,
        bonds,
        mean_force,
        size_histogram,
    })
}

/// g(r) pair counts: bins [1, L/8] non-decreasing, one block per `block_frames`
/// frames, counts finite and >= 0, connected pairs never more than pairs.
fn read_pair_counts(
    r: &Datasets,
    g: &hdf5::Group,
    frames: usize,
    k: usize,
    n: usize,
) -> Result<RunPairCounts> {
    let block_frames = r.attr::<u64>(g, "block_frames")? as usize;
    let references = r.attr::<u64>(g, "references")? as usize;
    if block_frames == 0 || !(1..=n).contains(&references) {
        return Err(r.bad(format_args!(
            "group `pair_counts`: block_frames {block_frames} and references {references}; expected block_frames >= 1 and 1 <= references <= N = {n}"
        )));
    }
    let (edges, full) = r.vec::<f64>(g, "r_edges", None, "radial bin edges")?;
    if edges.len() < 2
        || edges.iter().any(|e| !e.is_finite() || *e < 0.0)
        || edges.windows(2).any(|w| w[0] > w[1])
    {
        // (non-decreasing: a cell of side 8 has L/8 = 1, the first edge, so its bins are empty)
        return Err(r.bad(format_args!(
            "dataset `{full}`: {} edges; expected at least 2 finite, non-negative, non-decreasing radii",
            edges.len()
        )));
    }
    let nb = edges.len() - 1;
    let blocks = frames.div_ceil(block_frames);
    let pairs = r.count_matrix(g, "pairs", (blocks, nb), "blocks of frames x radial bins")?;
    let (connected, full) = r.mat::<f64>(
        g,
        "connected",
        Some(blocks),
        Some(k * nb),
        "blocks x (thresholds x radial bins)",
    )?;
    if let Some(((i, c), v)) = connected
        .indexed_iter()
        .find(|((i, c), &v)| !(v.is_finite() && v >= 0.0 && v <= pairs[[*i, c % nb]]))
    {
        return Err(r.bad(format_args!(
            "dataset `{full}`: block {i}, column {c}: {v} connected pairs; expected a finite count between 0 and the bin's {} pairs",
            pairs[[i, c % nb]]
        )));
    }
    Ok(RunPairCounts {
        block_frames,
        references,
        blocks: pairs
            .rows()
            .into_iter()
            .zip(connected.rows())
            .map(|(p, c)| ThresholdPairCounts {
                pairs: p.to_vec(),
                connected: c.to_vec(),
            })
            .collect(),
        bins: RadialBins { edges },
    })
}

/// The first frame (Fig. 1): N particles with finite positions and positive radii,
/// contacts between particles of this frame with finite forces, a cell of positive size.
fn read_frame(r: &Datasets, g: &hdf5::Group, n: usize) -> Result<Frame> {
    let (c, full) = r.vec::<f64>(g, "cell", Some(5), "xlo, ylo, Lx, Ly, xy")?;
    if c.iter().any(|v| !v.is_finite()) || c[2] <= 0.0 || c[3] <= 0.0 {
        return Err(r.bad(format_args!(
            "dataset `{full}` = {c:?}; expected finite numbers with Lx, Ly > 0"
        )));
    }
    let (ids, _) = r.vec::<u64>(g, "ids", Some(n), "one per particle")?;
    let (positions, full) = r.mat::<f64>(g, "positions", Some(n), Some(2), "particles x (x, y)")?;
    r.values(
        &full,
        positions.iter().copied(),
        "a finite coordinate",
        f64::is_finite,
    )?;
    let radii = match g.dataset("radii") {
        Ok(_) => {
            let (v, full) = r.vec::<f64>(g, "radii", Some(n), "one per particle")?;
            r.values(&full, v.iter().copied(), "a finite radius > 0", |x| {
                x.is_finite() && x > 0.0
            })?;
            Some(v)
        }
        Err(_) => None,
    };
    let (nodes, full) = r.mat::<u32>(g, "contact_nodes", None, Some(2), "contacts x (i, j)")?;
    r.values(
        &full,
        nodes.iter().copied(),
        &format!("a particle index below N = {n}"),
        |v| (v as usize) < n,
    )?;
    let (forces, full) =
        r.vec::<f64>(g, "contact_forces", Some(nodes.nrows()), "one per contact")?;
    r.values(
        &full,
        forces.iter().copied(),
        "a finite force",
        f64::is_finite,
    )?;
    Ok(Frame {
        timestep: r.attr::<i64>(g, "timestep")?,
        cell: Cell::tilted([c[0], c[1]], c[2], c[3], c[4]),
        ids,
        positions: positions.rows().into_iter().map(|r| [r[0], r[1]]).collect(),
        radii,
        contacts: nodes
            .rows()
            .into_iter()
            .zip(forces)
            .map(|(n, force)| Contact {
                i: n[0],
                j: n[1],
                force,
            })
            .collect(),
    })
}

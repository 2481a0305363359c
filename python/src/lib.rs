//! `shearperc._core`: the compiled half of the Python package `shearperc`. Every
//! function here is a thin conversion between numpy arrays / Python values and the
//! `shearperc` library, which stays the one engine (the command line calls the same
//! functions). The Python face, with its docstrings, is `python/shearperc/__init__.py`.
//!
//! Units are the library's: lengths in the small-particle diameter d0, forces in
//! Kn d0 (or whatever unit the caller's forces carry: the sweep only orders them).

use numpy::{PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::exceptions::{PyFileNotFoundError, PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use shearperc::cell::Cell;
use shearperc::frame::observables::FrameObservables;
use shearperc::frame::pass::FrameAnalysis;
use shearperc::frame::sweep::Sweep;
use shearperc::frame::thresholds::ThresholdUnit;
use shearperc::frame::{Contact, Frame};
use std::path::PathBuf;

/// A library error as a Python exception: a missing file is a `FileNotFoundError`,
/// other I/O an `OSError`, bad input a `ValueError` (its message names the file and
/// line where there is one).
fn py_err(e: shearperc::error::Error) -> PyErr {
    use shearperc::error::Error;
    match &e {
        Error::Io { source, .. } if source.kind() == std::io::ErrorKind::NotFound => {
            PyFileNotFoundError::new_err(e.to_string())
        }
        Error::Io { .. } => PyOSError::new_err(e.to_string()),
        Error::Invalid(_) | Error::Input { .. } | Error::Parse { .. } => {
            PyValueError::new_err(e.to_string())
        }
    }
}

fn value_err(m: impl Into<String>) -> PyErr {
    PyValueError::new_err(m.into())
}

/// The pair dump's column roles from a spec (None: run.json's map).
fn columns_of(spec: Option<&str>) -> PyResult<Option<shearperc::read::dump::PairColumns>> {
    spec.map(shearperc::read::dump::PairColumns::parse)
        .transpose()
        .map_err(py_err)
}

fn unit_of(unit: &str) -> PyResult<ThresholdUnit> {
    unit.parse::<ThresholdUnit>().map_err(value_err)
}

/// NaN for "never" (numpy has no None in a float array).
fn or_nan(v: Option<f64>) -> f64 {
    v.unwrap_or(f64::NAN)
}

/// The periodic cell from `(lx, ly)` or `(lx, ly, xy)`, xy being LAMMPS's tilt
/// (a length: the x component of the edge b), not freud's dimensionless one.
fn cell_of(cell: &[f64]) -> PyResult<Cell> {
    let (lx, ly, xy) = match *cell {
        [lx, ly] => (lx, ly, 0.0),
        [lx, ly, xy] => (lx, ly, xy),
        _ => {
            return Err(value_err(format!(
                "box: expected (lx, ly) or (lx, ly, xy), got {} numbers",
                cell.len()
            )))
        }
    };
    if !(lx > 0.0 && ly > 0.0 && lx.is_finite() && ly.is_finite() && xy.is_finite()) {
        return Err(value_err(format!(
            "box: expected finite lx > 0, ly > 0 and xy, got lx = {lx}, ly = {ly}, xy = {xy}"
        )));
    }
    Ok(Cell::tilted([0.0, 0.0], lx, ly, xy))
}

/// One frame as the library sees it, from the caller's arrays (validated: every error
/// names the row and what was expected).
fn frame_of(
    positions: &PyReadonlyArray2<f64>,
    radii: Option<&PyReadonlyArray1<f64>>,
    cell: Cell,
    pairs: &PyReadonlyArray2<i64>,
    forces: &PyReadonlyArray1<f64>,
) -> PyResult<Frame> {
    let pos = positions.as_array();
    if pos.ncols() != 2 {
        return Err(value_err(format!(
            "positions: expected shape (N, 2), got (N, {})",
            pos.ncols()
        )));
    }
    let n = pos.nrows();
    if n > u32::MAX as usize {
        return Err(value_err(format!("positions: {n} particles is too many")));
    }
    let positions: Vec<[f64; 2]> = pos.rows().into_iter().map(|r| [r[0], r[1]]).collect();
    if let Some(k) = positions
        .iter()
        .position(|p| !(p[0].is_finite() && p[1].is_finite()))
    {
        return Err(value_err(format!(
            "positions: row {k} is {:?}, expected finite coordinates",
            positions[k]
        )));
    }
    let radii = match radii {
        None => None,
        Some(r) => {
            let r = r.as_array().to_vec();
            if r.len() != n {
                return Err(value_err(format!(
                    "radii: expected {n} values (one per particle), got {}",
                    r.len()
                )));
            }
            Some(r)
        }
    };
    let pairs = pairs.as_array();
    let forces = forces.as_array();
    if pairs.ncols() != 2 {
        return Err(value_err(format!(
            "pairs: expected shape (M, 2) of particle indices, got (M, {})",
            pairs.ncols()
        )));
    }
    if forces.len() != pairs.nrows() {
        return Err(value_err(format!(
            "forces: expected {} values (one per pair), got {}",
            pairs.nrows(),
            forces.len()
        )));
    }
    let mut contacts = Vec::with_capacity(pairs.nrows());
    for (k, (p, &force)) in pairs.rows().into_iter().zip(forces.iter()).enumerate() {
        let (i, j) = (p[0], p[1]);
        let valid = |x: i64| x >= 0 && (x as u64) < n as u64;
        if !valid(i) || !valid(j) {
            return Err(value_err(format!(
                "pairs: row {k} is ({i}, {j}), expected particle indices in 0..{n}"
            )));
        }
        if i == j {
            return Err(value_err(format!(
                "pairs: row {k} joins particle {i} to itself"
            )));
        }
        if !force.is_finite() {
            return Err(value_err(format!(
                "forces: row {k} is {force}, expected a finite force"
            )));
        }
        contacts.push(Contact {
            i: i as u32,
            j: j as u32,
            force,
        });
    }
    Ok(Frame {
        timestep: 0,
        cell,
        ids: (1..=n as u64).collect(),
        positions,
        radii,
        contacts,
    })
}

/// Per-threshold observables of one frame (connected or rigid clusters, `n`
/// particles) as numpy arrays in `d`.
fn put_observables(
    py: Python<'_>,
    d: &Bound<'_, PyDict>,
    o: &FrameObservables,
    n: usize,
) -> PyResult<()> {
    let spans: Vec<bool> = o
        .wrap_x
        .iter()
        .zip(&o.wrap_y)
        .map(|(x, y)| *x || *y)
        .collect();
    d.set_item("spans", PyArray1::from_vec(py, spans))?;
    d.set_item("wrap_x", PyArray1::from_slice(py, &o.wrap_x))?;
    d.set_item("wrap_y", PyArray1::from_slice(py, &o.wrap_y))?;
    d.set_item("wrap_both", PyArray1::from_slice(py, &o.wrap_both))?;
    d.set_item("largest", PyArray1::from_slice(py, &o.largest))?;
    d.set_item(
        "largest_spanning",
        PyArray1::from_slice(py, &o.largest_wrap),
    )?;
    let per_n = |v: &[u32]| v.iter().map(|&s| s as f64 / n as f64).collect::<Vec<_>>();
    d.set_item("p_inf", PyArray1::from_vec(py, per_n(&o.largest_wrap)))?;
    d.set_item("p_max", PyArray1::from_vec(py, per_n(&o.largest)))?;
    d.set_item("chi_sum", PyArray1::from_slice(py, &o.chi_sum))?;
    if !o.chi_ns_sum.is_empty() {
        d.set_item("chi_ns_sum", PyArray1::from_slice(py, &o.chi_ns_sum))?;
    }
    Ok(())
}

/// The wrapping threshold sweep of one frame (see `shearperc.sweep`).
#[pyfunction]
#[pyo3(signature = (positions, radii, cell, pairs, forces, thresholds, unit, rigidity))]
#[allow(clippy::too_many_arguments)]
fn sweep<'py>(
    py: Python<'py>,
    positions: PyReadonlyArray2<'py, f64>,
    radii: Option<PyReadonlyArray1<'py, f64>>,
    cell: Vec<f64>,
    pairs: PyReadonlyArray2<'py, i64>,
    forces: PyReadonlyArray1<'py, f64>,
    thresholds: Vec<f64>,
    unit: &str,
    rigidity: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let unit = unit_of(unit)?;
    let cell = cell_of(&cell)?;
    if let Some(k) = thresholds.iter().position(|t| !t.is_finite()) {
        return Err(value_err(format!(
            "thresholds: value {k} is {}, expected finite numbers",
            thresholds[k]
        )));
    }
    if let Some(k) = thresholds.windows(2).position(|w| w[0] >= w[1]) {
        return Err(value_err(format!(
            "thresholds: expected strictly ascending values, but value {} ({}) >= value {} ({})",
            k,
            thresholds[k],
            k + 1,
            thresholds[k + 1]
        )));
    }
    let frame = frame_of(&positions, radii.as_ref(), cell, &pairs, &forces)?;
    let n = frame.n_particles();
    let packing_fraction = frame.packing_fraction();
    let out = py
        .detach(|| {
            Sweep {
                thresholds: &thresholds,
                rigidity,
                pair_counts: None,
                unit,
            }
            .analyze(&frame)
        })
        .map_err(py_err)?;
    let d = PyDict::new(py);
    d.set_item("thresholds", PyArray1::from_slice(py, &thresholds))?;
    d.set_item("threshold_unit", unit.as_str())?;
    d.set_item("n_particles", n)?;
    d.set_item("bonds", out.bonds)?;
    d.set_item("mean_force", out.mean_force)?;
    d.set_item("packing_fraction", packing_fraction)?;
    d.set_item("first_spanning", or_nan(out.first_spanning_force))?;
    d.set_item("first_spanning_kept", or_nan(out.first_spanning_kept))?;
    put_observables(py, &d, &out.observables, n)?;
    if let Some(rigid) = &out.rigid {
        let r = PyDict::new(py);
        r.set_item("first_spanning", or_nan(out.rigid_first_spanning_force))?;
        r.set_item("first_spanning_kept", or_nan(out.rigid_first_spanning_kept))?;
        put_observables(py, &r, rigid, n)?;
        d.set_item("rigid", r)?;
    }
    Ok(d)
}

/// Frames x thresholds of one per-frame record.
fn per_frame<'py, T: numpy::Element + Copy>(
    py: Python<'py>,
    frames: &[FrameObservables],
    field: impl Fn(&FrameObservables) -> &[T],
) -> PyResult<Bound<'py, PyArray2<T>>> {
    let rows: Vec<Vec<T>> = frames.iter().map(|f| field(f).to_vec()).collect();
    if rows.is_empty() {
        return Ok(PyArray2::from_owned_array(
            py,
            numpy::ndarray::Array2::<T>::from_shape_fn((0, 0), |_| unreachable!()),
        ));
    }
    PyArray2::from_vec2(py, &rows).map_err(|e| PyRuntimeError::new_err(e.to_string()))
}

fn put_per_frame(
    py: Python<'_>,
    d: &Bound<'_, PyDict>,
    frames: &[FrameObservables],
) -> PyResult<()> {
    d.set_item("wrap_x", per_frame(py, frames, |f| &f.wrap_x)?)?;
    d.set_item("wrap_y", per_frame(py, frames, |f| &f.wrap_y)?)?;
    d.set_item("wrap_both", per_frame(py, frames, |f| &f.wrap_both)?)?;
    d.set_item("largest", per_frame(py, frames, |f| &f.largest)?)?;
    d.set_item(
        "largest_spanning",
        per_frame(py, frames, |f| &f.largest_wrap)?,
    )?;
    d.set_item("chi_sum", per_frame(py, frames, |f| &f.chi_sum)?)?;
    Ok(())
}

fn options_per_frame(v: &Option<Vec<Option<f64>>>, frames: usize) -> Vec<f64> {
    match v {
        Some(v) => v.iter().map(|x| or_nan(*x)).collect(),
        None => vec![f64::NAN; frames],
    }
}

fn json_value(v: &impl serde::Serialize) -> PyResult<String> {
    serde_json::to_string(v).map_err(|e| PyRuntimeError::new_err(e.to_string()))
}

/// A partial result file (`*.partial.h5`) read back, per frame (see
/// `shearperc.read_partial`). Nested records come as JSON strings under `*_json`.
#[pyfunction]
fn read_partial<'py>(py: Python<'py>, path: PathBuf) -> PyResult<Bound<'py, PyDict>> {
    let p = py
        .detach(|| shearperc::output::partial::read(&path))
        .map_err(py_err)?;
    let data = &p.result.data;
    let frames = data.frames.len();
    let d = PyDict::new(py);
    d.set_item("path", p.path.to_string_lossy().into_owned())?;
    d.set_item("run", p.result.run.dir.to_string_lossy().into_owned())?;
    d.set_item("key_json", json_value(&p.result.key)?)?;
    d.set_item("config_json", json_value(&p.result.run.config)?)?;
    d.set_item("complete", p.result.run.done)?;
    let seal = match &p.seal {
        shearperc::output::seal::Seal::Verified { .. } => "verified",
        shearperc::output::seal::Seal::Unsealed => "unsealed",
    };
    d.set_item("seal", seal)?;
    d.set_item("threshold_unit", p.options.settings.threshold_unit.as_str())?;
    d.set_item("rigidity", p.options.settings.rigidity)?;
    d.set_item("thresholds", PyArray1::from_vec(py, p.thresholds()))?;
    d.set_item("n_particles", data.n_particles)?;
    d.set_item("timesteps", PyArray1::from_slice(py, &data.timesteps))?;
    d.set_item("bonds", PyArray1::from_slice(py, &data.bonds))?;
    d.set_item("mean_force", PyArray1::from_slice(py, &data.mean_force))?;
    let first: Vec<f64> = data
        .first_spanning_force
        .iter()
        .map(|x| or_nan(*x))
        .collect();
    d.set_item("first_spanning", PyArray1::from_vec(py, first))?;
    d.set_item(
        "first_spanning_kept",
        PyArray1::from_vec(py, options_per_frame(&data.first_spanning_kept, frames)),
    )?;
    put_per_frame(py, &d, &data.frames)?;
    if !data.rigid_frames.is_empty() {
        let r = PyDict::new(py);
        r.set_item(
            "first_spanning",
            PyArray1::from_vec(
                py,
                options_per_frame(&data.rigid_first_spanning_force, frames),
            ),
        )?;
        r.set_item(
            "first_spanning_kept",
            PyArray1::from_vec(
                py,
                options_per_frame(&data.rigid_first_spanning_kept, frames),
            ),
        )?;
        put_per_frame(py, &r, &data.rigid_frames)?;
        d.set_item("rigid", r)?;
    }
    Ok(d)
}

/// Every group of a `results.h5` (see `shearperc.read_results`): its key, grid, frame
/// count, and the ensemble curves with their standard errors.
#[pyfunction]
fn read_results<'py>(py: Python<'py>, path: PathBuf) -> PyResult<Vec<Bound<'py, PyDict>>> {
    let groups = py
        .detach(|| shearperc::output::results_h5::read_groups(&path))
        .map_err(py_err)?;
    let mut out = Vec::with_capacity(groups.len());
    for g in &groups {
        let d = PyDict::new(py);
        d.set_item("n_particles", g.key.n_particles)?;
        d.set_item("rate", g.key.rate)?;
        d.set_item("phi", g.key.phi)?;
        d.set_item("kn", g.key.kn)?;
        d.set_item("threshold_unit", g.threshold_unit.as_str())?;
        d.set_item("runs", g.runs.len())?;
        d.set_item("frames", g.frames())?;
        d.set_item("thresholds", PyArray1::from_slice(py, &g.thresholds))?;
        let (means, errors) = (g.means(), g.errors());
        let curves = PyDict::new(py);
        let errs = PyDict::new(py);
        for ((name, m), (_, e)) in means.named().into_iter().zip(errors.named()) {
            curves.set_item(name, PyArray1::from_slice(py, m))?;
            errs.set_item(name, PyArray1::from_slice(py, e))?;
        }
        d.set_item("curves", curves)?;
        d.set_item("errors", errs)?;
        out.push(d);
    }
    Ok(out)
}

/// `shearperc-analyze` as a call (see `shearperc.analyze`): the same stages and files.
#[pyfunction]
#[pyo3(signature = (inputs, out, thresholds, threshold_unit, rigidity, figures, fit, critical, per_frame, cache, discard_strain, max_frames, allow_incomplete, pair_columns, threshold_count, pilot_frames, block_frames, bootstrap))]
#[allow(clippy::too_many_arguments)]
fn analyze<'py>(
    py: Python<'py>,
    inputs: Vec<PathBuf>,
    out: PathBuf,
    thresholds: Option<String>,
    threshold_unit: &str,
    rigidity: bool,
    figures: bool,
    fit: bool,
    critical: bool,
    per_frame: bool,
    cache: bool,
    discard_strain: Option<f64>,
    max_frames: Option<usize>,
    allow_incomplete: bool,
    pair_columns: Option<String>,
    threshold_count: Option<usize>,
    pilot_frames: Option<usize>,
    block_frames: Option<usize>,
    bootstrap: Option<usize>,
) -> PyResult<Bound<'py, PyDict>> {
    use shearperc::analyze::AnalyzeOptions;
    use shearperc::frame::thresholds::MAX_THRESHOLDS;
    let defaults = AnalyzeOptions::default();
    if let Some(n) = threshold_count.filter(|n| !(1..=MAX_THRESHOLDS).contains(n)) {
        return Err(value_err(format!(
            "threshold_count {n}: the grid needs between 1 and {MAX_THRESHOLDS} thresholds"
        )));
    }
    if bootstrap == Some(0) {
        return Err(value_err("bootstrap 0: the fits' errors need replicates"));
    }
    let options = AnalyzeOptions {
        command: format!(
            "shearperc.analyze (Python) {}",
            inputs
                .iter()
                .map(|p| p.to_string_lossy().into_owned())
                .collect::<Vec<_>>()
                .join(" ")
        ),
        inputs,
        out,
        thresholds: thresholds
            .as_deref()
            .map(shearperc::frame::thresholds::parse_thresholds)
            .transpose()
            .map_err(py_err)?,
        threshold_unit: unit_of(threshold_unit)?,
        rigidity,
        figures,
        fit: if fit {
            defaults
                .fit
                .map(|f| shearperc::reduce::scaling::exponents::FitOptions {
                    bootstrap: bootstrap.unwrap_or(f.bootstrap),
                    ..f
                })
        } else {
            None
        },
        pair_columns: columns_of(pair_columns.as_deref())?,
        threshold_count: threshold_count.unwrap_or(defaults.threshold_count),
        pilot_frames: pilot_frames.unwrap_or(defaults.pilot_frames),
        block_frames,
        critical: if critical {
            defaults.critical.clone()
        } else {
            None
        },
        per_frame,
        cache,
        discard_strain,
        max_frames,
        allow_incomplete,
        ..defaults
    };
    let outcome = py
        .detach(|| shearperc::analyze::analyze(&options, &shearperc::analyze::Quiet))
        .map_err(py_err)?;
    let d = PyDict::new(py);
    d.set_item("out", options.out.to_string_lossy().into_owned())?;
    d.set_item("runs", outcome.runs.len())?;
    d.set_item("groups", outcome.groups.len())?;
    let written: Vec<String> = outcome
        .written
        .iter()
        .map(|p| p.to_string_lossy().into_owned())
        .collect();
    d.set_item("written", written)?;
    d.set_item("warnings", outcome.warnings.clone())?;
    Ok(d)
}

/// The frames of a run directory, read by the library's dump reader (see
/// `shearperc.read_frames`): one dict per frame, in file order.
#[pyclass(unsendable)]
struct Frames {
    frames: shearperc::read::dump::RunFrames,
}

#[pymethods]
impl Frames {
    fn __iter__(slf: PyRef<'_, Self>) -> PyRef<'_, Self> {
        slf
    }

    fn __next__<'py>(&mut self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        let Some(frame) = self.frames.next() else {
            return Ok(None);
        };
        let frame = frame.map_err(py_err)?;
        let d = PyDict::new(py);
        d.set_item("timestep", frame.timestep)?;
        d.set_item("ids", PyArray1::from_slice(py, &frame.ids))?;
        let positions: Vec<Vec<f64>> = frame.positions.iter().map(|p| p.to_vec()).collect();
        let positions = if positions.is_empty() {
            PyArray2::from_owned_array(py, numpy::ndarray::Array2::zeros((0, 2)))
        } else {
            PyArray2::from_vec2(py, &positions)
                .map_err(|e| PyRuntimeError::new_err(e.to_string()))?
        };
        d.set_item("positions", positions)?;
        match &frame.radii {
            Some(r) => d.set_item("radii", PyArray1::from_slice(py, r))?,
            None => d.set_item("radii", py.None())?,
        }
        let c = &frame.cell;
        d.set_item("box", (c.lx, c.ly, c.xy))?;
        d.set_item("origin", (c.origin[0], c.origin[1]))?;
        let pairs: Vec<i64> = frame
            .contacts
            .iter()
            .flat_map(|k| [k.i as i64, k.j as i64])
            .collect();
        let pairs = numpy::ndarray::Array2::from_shape_vec((frame.contacts.len(), 2), pairs)
            .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
        d.set_item("pairs", PyArray2::from_owned_array(py, pairs))?;
        let forces: Vec<f64> = frame.contacts.iter().map(|k| k.force).collect();
        d.set_item("forces", PyArray1::from_vec(py, forces))?;
        Ok(Some(d))
    }
}

/// The frames of the run in `path` (atoms.dump[.gz|.zst] and pairs.dump[...]).
#[pyfunction]
#[pyo3(signature = (path, pair_columns))]
fn read_frames(path: PathBuf, pair_columns: Option<String>) -> PyResult<Frames> {
    let columns = columns_of(pair_columns.as_deref())?;
    let run = shearperc::read::dump::Run::open(&path).map_err(py_err)?;
    let frames = run.frames(columns.as_ref()).map_err(py_err)?;
    Ok(Frames { frames })
}

/// The compiled module.
#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(sweep, m)?)?;
    m.add_function(wrap_pyfunction!(read_partial, m)?)?;
    m.add_function(wrap_pyfunction!(read_results, m)?)?;
    m.add_function(wrap_pyfunction!(analyze, m)?)?;
    m.add_function(wrap_pyfunction!(read_frames, m)?)?;
    m.add_class::<Frames>()?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}

"""shearperc in Python: force-network percolation of sheared 2D granular packings.

The same Rust library as the command line (``shearperc-analyze``) does every
computation; this module converts numpy arrays in and out.

- ``sweep(positions, radii, box, pairs, forces, thresholds)``: the threshold sweep
  of one frame of any 2D contact network in a periodic (possibly sheared) cell:
  which clusters wrap along x and y, P_inf, P_max, the chi sum, the first spanning
  threshold. Arrays from any source: your own MD code, HOOMD, a dump we do not read.
- ``read_results(path)``: the groups of a ``results.h5`` (curves and errors).
- ``read_partial(path)``: one run's per-frame record from a ``*.partial.h5``.
- ``analyze(inputs, out, ...)``: ``shearperc-analyze`` as a call; same files.
- ``read_frames(run_dir)``: the frames of LAMMPS dumps as arrays, by the library's
  reader (plain, gz, zstd), ready for ``sweep(**frame_args(frame))`` or your own code.
- ``to_xarray(group_or_partial)``: the above as an ``xarray.Dataset`` (needs xarray).

Units are the library's (SPEC): lengths in the small-particle diameter d0, forces in
Kn d0. The sweep only orders forces, so any force unit works in ``sweep``.
"""

import errno as _errno
import json as _json
import os as _os

import numpy as _np

from . import _core

__version__ = _core.__version__

__all__ = ["sweep", "read_frames", "frame_args", "read_results", "read_partial", "analyze",
           "to_xarray"]


def sweep(positions, radii, box, pairs, forces, thresholds, *, unit="force",
          rigidity=False):
    """The wrapping threshold sweep of one frame.

    Parameters
    ----------
    positions : (N, 2) array of float
        Particle centres, any periodic image.
    radii : (N,) array of float or None
        Radii; only used for the reported packing fraction.
    box : (lx, ly) or (lx, ly, xy)
        The periodic cell: edges a = (lx, 0) and b = (xy, ly). ``xy`` is LAMMPS's tilt
        (a length), not freud's dimensionless ``xy``; freud users pass ``xy * ly``.
    pairs : (M, 2) array of int
        The contacts, by 0-based particle index (row of ``positions``), each pair once.
        Only contacts with force > 0 are bonds of the force network.
    forces : (M,) array of float
        Normal force of each contact (repulsive > 0).
    thresholds : 1-D array of float, strictly ascending
        In ``unit``: "force" (bonds with f >= f_t are kept), "mean-force" (f / <f>, the
        mean over this frame's bonds), or "rank" (q, the fraction of bonds kept, the
        strongest first).
    rigidity : bool
        Also the rigid clusters (the (2,3) pebble game), under key "rigid".

    Returns
    -------
    dict
        Per threshold (arrays of len(thresholds)): "spans" (some cluster wraps along x
        or y: this frame's P_s), "wrap_x", "wrap_y", "wrap_both" (one cluster wraps
        both ways), "largest" and "largest_spanning" (sizes, in particles), "p_max" and
        "p_inf" (the same over N), "chi_sum" (sum of s^2 over clusters but one largest),
        "chi_ns_sum" (the same without isolated particles). Per frame: "first_spanning"
        (the largest threshold at which it spans, in ``unit``; NaN if never),
        "first_spanning_kept" (the fraction of bonds kept there), "bonds",
        "mean_force", "n_particles", "packing_fraction" (None without radii).
    """
    positions = _np.ascontiguousarray(positions, dtype=_np.float64)
    if radii is not None:
        radii = _np.ascontiguousarray(radii, dtype=_np.float64)
    pairs = _np.asarray(pairs)
    if pairs.size and not _np.issubdtype(pairs.dtype, _np.integer):
        raise ValueError(f"pairs: expected integer particle indices, got dtype {pairs.dtype}")
    pairs = _np.ascontiguousarray(pairs.reshape(-1, 2) if pairs.size == 0 else pairs,
                                  dtype=_np.int64)
    forces = _np.ascontiguousarray(forces, dtype=_np.float64).reshape(-1)
    thresholds = [float(t) for t in _np.atleast_1d(_np.asarray(thresholds, dtype=float))]
    box = [float(v) for v in box]
    return _core.sweep(positions, radii, box, pairs, forces, thresholds, unit,
                       bool(rigidity))


def _existing(path):
    """`path` as a string, or FileNotFoundError naming it (HDF5's own message is long)."""
    path = _os.fspath(path)
    if not _os.path.exists(path):
        raise FileNotFoundError(_errno.ENOENT, "no such file", path)
    return str(path)


def _columns_spec(pair_columns):
    """A pair-column map as the command line's spec ("id1=A,id2=B,force=C"), from a
    dict or a spec; None stays None (run.json's map)."""
    if isinstance(pair_columns, dict):
        return ",".join(f"{role}={name}" for role, name in pair_columns.items())
    return pair_columns


def read_frames(run_dir, *, pair_columns=None):
    """The frames of a run directory (atoms.dump and pairs.dump, plain, gz or zst), in
    file order, read by the library's reader (the one ``analyze`` uses). Each frame is a
    dict: "timestep", "ids" (LAMMPS ids, ascending; row k of the arrays is particle
    ids[k]), "positions" (N, 2), "radii" (or None), "box" (lx, ly, xy), "origin",
    "pairs" (M, 2 row indices) and "forces" (M,): each touching pair once. A dump that
    ends mid-frame stops the iteration at the last whole frame.

    ``pair_columns``: as in ``analyze`` (default: run.json's map)."""
    return _core.read_frames(_existing(run_dir), _columns_spec(pair_columns))


def frame_args(frame):
    """The arguments of ``sweep`` from a ``read_frames`` frame (before thresholds)."""
    return (frame["positions"], frame["radii"], frame["box"], frame["pairs"], frame["forces"])


def read_results(path):
    """The groups of a ``results.h5``, one dict each.

    Keys: "n_particles", "rate", "phi", "kn" (None where not known), "threshold_unit",
    "runs", "frames", "thresholds", "curves" and "errors" (dicts of arrays over the
    thresholds: P_s, R_x, R_y, R_both, P_inf, P_max, chi, chi_ns; errors are standard
    errors from the spread of the resampling units, 0 with a single unit).
    ``pandas.DataFrame(group["curves"], index=group["thresholds"])`` gives a table.
    """
    return _core.read_results(_existing(path))


def read_partial(path):
    """One run's per-frame record from a partial result (``*.partial.h5``).

    Keys: "thresholds", "threshold_unit", "n_particles", "timesteps", and per frame
    "first_spanning" (NaN: never spans), "first_spanning_kept", "bonds", "mean_force";
    frames x thresholds arrays "wrap_x", "wrap_y", "wrap_both", "largest",
    "largest_spanning", "chi_sum"; "rigid" (the same for rigid clusters) when the
    partial has them; "key", "config" (run.json), "complete", "seal", "path", "run".
    """
    d = _core.read_partial(_existing(path))
    d["key"] = _json.loads(d.pop("key_json"))
    d["config"] = _json.loads(d.pop("config_json"))
    return d


def analyze(inputs, out, *, thresholds=None, threshold_unit="force", rigidity=False,
            figures=True, fit=True, critical=True, per_frame=False, cache=True,
            discard_strain=None, max_frames=None, allow_incomplete=False, pair_columns=None,
            threshold_count=None, pilot_frames=None, block_frames=None, bootstrap=None):
    """``shearperc-analyze INPUTS --out OUT`` as a call: the same stages, the same files.

    ``inputs``: run directories, partials or trees of them (a path or a list).
    ``thresholds``: None (chosen from pilot frames), a spec string as on the command
    line ("lin:0.005:0.02:31" or "0.01,0.012"), or a sequence of numbers.
    ``pair_columns``: the pair dump's column roles, a spec string
    ("id1=c_prl[1],id2=c_prl[2],force=c_pl[2]") or a dict {"id1": ..., "id2": ...,
    "force": ...} (default: run.json's map). The other options are the command line's,
    None for its default (``fit=False`` is ``--no-fit``, ``critical=False`` is
    ``--no-critical``, ``cache=False`` is ``--no-cache``). Returns a dict: "out",
    "runs", "groups", "written" (paths), "warnings".
    """
    if isinstance(inputs, (str, bytes)) or hasattr(inputs, "__fspath__"):
        inputs = [inputs]
    inputs = [str(p) for p in inputs]
    if thresholds is not None and not isinstance(thresholds, str):
        thresholds = ",".join(repr(float(t)) for t in thresholds)
    return _core.analyze(inputs, str(out), thresholds, threshold_unit, bool(rigidity),
                         bool(figures), bool(fit), bool(critical), bool(per_frame),
                         bool(cache), discard_strain, max_frames, bool(allow_incomplete),
                         _columns_spec(pair_columns), threshold_count, pilot_frames,
                         block_frames, bootstrap)


def to_xarray(record):
    """A ``read_results`` group or a ``read_partial`` record as an ``xarray.Dataset``
    (dimension "threshold", and "frame" for a partial). Needs xarray installed."""
    try:
        import xarray as xr
    except ImportError as e:  # pragma: no cover - depends on the environment
        raise ImportError("to_xarray needs xarray: pip install xarray") from e
    coords = {"threshold": record["thresholds"]}
    attrs = {k: v for k, v in record.items()
             if isinstance(v, (str, int, float, bool)) and v is not None}
    if "curves" in record:
        data = {k: ("threshold", v) for k, v in record["curves"].items()}
        data.update({f"{k}_error": ("threshold", v) for k, v in record["errors"].items()})
        return xr.Dataset(data, coords=coords, attrs=attrs)
    coords["frame"] = _np.arange(len(record["timesteps"]))
    data = {}
    for k, v in record.items():
        if isinstance(v, _np.ndarray) and v.ndim == 2:
            data[k] = (("frame", "threshold"), v)
        elif isinstance(v, _np.ndarray) and v.ndim == 1 and k != "thresholds":
            data[k] = ("frame", v)
    return xr.Dataset(data, coords=coords, attrs=attrs)

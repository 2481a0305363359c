"""The Python module against truth that is not its own:

- the command line on a real LAMMPS run (data_small), bit for bit: the per-frame sweep
  of arrays parsed here from the dump text (not by our reader) equals per_frame.csv,
  and ``analyze`` writes the same curves.csv as ``shearperc-analyze``;
- networkx's connected components, and a winding check written here, on random
  contact networks in a sheared periodic cell;
- ``read_partial`` / ``read_results`` give back what the command line wrote.

Run by tests/python_module.rs (``make test``) after ``make python``; the analyzer binary
comes from $SHEARPERC_ANALYZE (default target/release/shearperc-analyze).
"""

import csv
import gzip
import os
import subprocess
import sys
from pathlib import Path

import networkx as nx
import numpy as np
import pytest

import shearperc

ROOT = Path(__file__).resolve().parents[2]
RUN = ROOT / "data_small" / "N256_rate1e-3"
GRID = "lin:0.002:0.03:15"
ANALYZE = os.environ.get("SHEARPERC_ANALYZE", str(ROOT / "target/release/shearperc-analyze"))


def cli(*args):
    out = subprocess.run([ANALYZE, *map(str, args)], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    return out


def frames_of_dump(path):
    """(timestep, bounds lines, column names, rows) of every frame of a LAMMPS text dump."""
    with gzip.open(path, "rt") as f:
        lines = f.read().split("\n")
    k = 0
    while k < len(lines) and lines[k].startswith("ITEM: TIMESTEP"):
        step = int(lines[k + 1])
        count = int(lines[k + 3])
        bounds = [list(map(float, lines[k + 5 + i].split())) for i in range(3)]
        columns = lines[k + 8].split()[2:]
        rows = [lines[k + 9 + i].split() for i in range(count)]
        yield step, bounds, columns, rows
        k += 9 + count


def lammps_cell(bounds):
    """(lx, ly, xy) from a triclinic 'BOX BOUNDS xy xz yz' block: the stored x bounds
    are the bounding box, xlo_bound = xlo + min(0, xy), xhi_bound = xhi + max(0, xy)."""
    (xlo_b, xhi_b, xy), (ylo, yhi, _), _ = bounds
    xlo = xlo_b - min(0.0, xy)
    xhi = xhi_b - max(0.0, xy)
    return (xhi - xlo, yhi - ylo, xy)


def frames_of_run(run):
    """Positions, radii, cell, pairs and forces of every frame of a run, by the column
    roles its run.json names (force = c_pl[2], ids c_prl[1], c_prl[2])."""
    atoms = frames_of_dump(run / "atoms.dump.gz")
    pairs = frames_of_dump(run / "pairs.dump.gz")
    for (step, bounds, acol, arows), (pstep, _, pcol, prows) in zip(atoms, pairs):
        assert step == pstep
        ids = np.array([int(r[acol.index("id")]) for r in arows])
        order = np.argsort(ids)
        node = {int(ids[k]): n for n, k in enumerate(order)}
        pos = np.array([[float(r[acol.index("x")]), float(r[acol.index("y")])] for r in arows])[order]
        radii = np.array([float(r[acol.index("radius")]) for r in arows])[order]
        i1, i2, fc = pcol.index("c_prl[1]"), pcol.index("c_prl[2]"), pcol.index("c_pl[2]")
        ij = np.array([[node[int(float(r[i1]))], node[int(float(r[i2]))]] for r in prows]).reshape(-1, 2)
        forces = np.array([float(r[fc]) for r in prows])
        yield step, pos, radii, lammps_cell(bounds), ij, forces


def read_csv(path):
    with open(path) as f:
        return list(csv.DictReader(f))


@pytest.fixture(scope="module")
def cli_out(tmp_path_factory):
    out = tmp_path_factory.mktemp("cli")
    cli(RUN, "--out", out, "--thresholds", GRID, "--per-frame", "--no-figures", "--no-fit",
        "--no-critical", "--no-cache")
    return out


def test_sweep_equals_the_command_line_frame_by_frame(cli_out):
    rows = read_csv(cli_out / "per_frame.csv")
    thresholds = sorted({float(r["f_t"]) for r in rows})
    by_step = {}
    for r in rows:
        by_step.setdefault(int(r["timestep"]), []).append(r)
    frames = 0
    for step, pos, radii, cell, ij, forces in frames_of_run(RUN):
        got = shearperc.sweep(pos, radii, cell, ij, forces, thresholds)
        want = sorted(by_step[step], key=lambda r: float(r["f_t"]))
        for k, r in enumerate(want):
            assert got["wrap_x"][k] == bool(int(r["wrap_x"])), (step, k)
            assert got["wrap_y"][k] == bool(int(r["wrap_y"])), (step, k)
            assert got["wrap_both"][k] == bool(int(r["wrap_both"])), (step, k)
            assert got["largest"][k] == int(r["largest"]), (step, k)
            assert got["largest_spanning"][k] == int(r["largest_wrap"]), (step, k)
            assert got["chi_sum"][k] == float(r["chi_sum"]), (step, k)
        first = want[0]["first_spanning_force"]
        if first in ("", "nan", "NaN"):
            assert np.isnan(got["first_spanning"])
        else:
            assert got["first_spanning"] == float(first), step
        assert got["packing_fraction"] == pytest.approx(0.86, abs=0.01)
        frames += 1
    assert frames == len(by_step) == 50


def test_read_frames_gives_the_dumps_arrays():
    # the library's reader against this file's own parse of the dump text
    ours = shearperc.read_frames(RUN)
    count = 0
    for (step, pos, radii, cell, ij, forces), frame in zip(frames_of_run(RUN), ours):
        assert frame["timestep"] == step
        assert np.array_equal(frame["positions"], pos) and np.array_equal(frame["radii"], radii)
        assert frame["box"] == pytest.approx(cell, rel=1e-15, abs=1e-12)
        assert np.array_equal(frame["pairs"], ij) and np.array_equal(frame["forces"], forces)
        count += 1
    assert count == 50 and next(ours, None) is None
    first = next(iter(shearperc.read_frames(RUN)))
    thresholds = [0.01, 0.015]
    direct = shearperc.sweep(*shearperc.frame_args(first), thresholds)
    step, pos, radii, cell, ij, forces = next(frames_of_run(RUN))
    again = shearperc.sweep(pos, radii, cell, ij, forces, thresholds)
    assert list(direct["largest"]) == list(again["largest"])
    with pytest.raises(FileNotFoundError):
        shearperc.read_frames("/nowhere")


def test_analyze_writes_what_the_command_line_writes(cli_out, tmp_path):
    result = shearperc.analyze(RUN, tmp_path, thresholds=GRID, per_frame=True, figures=False,
                               fit=False, critical=False, cache=False)
    assert result["runs"] == 1 and result["groups"] == 1
    for name in ("curves.csv", "per_frame.csv"):
        assert (tmp_path / name).read_bytes() == (cli_out / name).read_bytes(), name
    # the same grid as numbers (the CLI's own, read back: numpy's linspace differs from
    # the library's in the last bit of some points)
    grid = [float(r["f_t"]) for r in read_csv(cli_out / "curves.csv")]
    again = shearperc.analyze([RUN], tmp_path / "b", thresholds=grid, figures=False,
                              fit=False, critical=False, cache=False)
    assert Path(again["out"], "curves.csv").read_bytes() == (cli_out / "curves.csv").read_bytes()
    # run.json's column map given by hand (as for dumps without run.json) changes nothing
    columns = {"id1": "c_prl[1]", "id2": "c_prl[2]", "force": "c_pl[2]"}
    by_hand = shearperc.analyze(RUN, tmp_path / "c", thresholds=GRID, figures=False, fit=False,
                                critical=False, cache=False, pair_columns=columns)
    assert Path(by_hand["out"], "curves.csv").read_bytes() == (cli_out / "curves.csv").read_bytes()
    with pytest.raises(ValueError, match="three different columns"):
        shearperc.analyze(RUN, tmp_path / "d", pair_columns="id1=a,id2=a,force=f")
    with pytest.raises(ValueError, match="threshold_count 0"):
        shearperc.analyze(RUN, tmp_path / "e", threshold_count=0)


def test_read_results_gives_back_curves_csv(cli_out):
    (group,) = shearperc.read_results(cli_out / "results.h5")
    rows = read_csv(cli_out / "curves.csv")
    assert group["n_particles"] == 256 and group["rate"] == 0.001 and group["frames"] == 50
    assert list(group["thresholds"]) == [float(r["f_t"]) for r in rows]
    for name in ("P_s", "R_x", "R_y", "R_both", "P_inf", "P_max", "chi"):
        assert list(group["curves"][name]) == [float(r[name]) for r in rows], name
        assert list(group["errors"][name]) == [float(r[name + "_err"]) for r in rows], name
    xr = pytest.importorskip("xarray")
    ds = shearperc.to_xarray(group)
    assert isinstance(ds, xr.Dataset) and float(ds["P_s"].sel(threshold=0.002)) == 1.0


def test_read_partial_gives_back_the_frames(cli_out, tmp_path):
    partial = tmp_path / "run.partial.h5"
    cli(RUN, "--partial", partial, "--thresholds", GRID, "--no-cache", "--rigidity")
    p = shearperc.read_partial(partial)
    assert p["threshold_unit"] == "force" and p["seal"] == "verified" and p["complete"]
    assert p["key"]["n_particles"] == 256 and p["config"]["rate"] == 0.001
    rows = read_csv(cli_out / "per_frame.csv")
    n_t = len(p["thresholds"])
    assert p["largest"].shape == (50, n_t) and p["rigid"]["largest"].shape == (50, n_t)
    assert [int(r["largest"]) for r in rows] == list(p["largest"].reshape(-1))
    assert [float(r["chi_sum"]) for r in rows] == list(p["chi_sum"].reshape(-1))
    # the rigid clusters of the partial are those of the module's sweep of the same frame
    step, pos, radii, cell, ij, forces = next(frames_of_run(RUN))
    got = shearperc.sweep(pos, radii, cell, ij, forces, p["thresholds"], rigidity=True)
    assert step == p["timesteps"][0]
    assert list(got["rigid"]["largest"]) == list(p["rigid"]["largest"][0])
    assert list(got["rigid"]["wrap_x"]) == list(p["rigid"]["wrap_x"][0])


# --- random networks in a sheared periodic cell, against networkx and a winding check


def random_network(seed, n=400, lx=20.0, ly=22.0, xy=5.0, reach=1.6):
    """Random points in the cell (edges a = (lx, 0), b = (xy, ly)) and random contacts
    among pairs closer than `reach` (minimum image), forces exponential."""
    rng = np.random.default_rng(seed)
    frac = rng.random((n, 2))
    pos = frac[:, :1] * [lx, 0.0] + frac[:, 1:] * [xy, ly]
    pos += rng.integers(-2, 3, (n, 1)) * [lx, 0.0]  # any image
    pairs, images = [], []
    for i in range(n):
        d = pos - pos[i]
        q = -np.round(d[:, 1] / ly)
        dx = d[:, 0] + q * xy
        p = -np.round(dx / lx)
        v = np.stack([dx + p * lx, d[:, 1] + q * ly], axis=1)
        for j in np.nonzero((np.hypot(v[:, 0], v[:, 1]) < reach) & (np.arange(n) > i))[0]:
            if rng.random() < 0.8:
                pairs.append((i, j))
                images.append((p[j], q[j]))
    forces = rng.exponential(1.0, len(pairs))
    forces[rng.random(len(pairs)) < 0.05] = 0.0  # contacts that do not push
    return pos, (lx, ly, xy), np.array(pairs), np.array(images, dtype=int), forces


def observed(n, pairs, images, keep):
    """Clusters by networkx, windings by a spanning tree of each: wraps_y if a cycle has
    q != 0, wraps_x if its windings hold a pure-a one (SPEC 3)."""
    g = nx.Graph()
    g.add_nodes_from(range(n))
    offset = {}
    for (i, j), (p, q), k in zip(pairs, images, keep):
        if k:
            g.add_edge(i, j)
            offset[(i, j)], offset[(j, i)] = (p, q), (-p, -q)
    largest, spanning_sizes, any_x, any_y, any_both = 0, [0], False, False, False
    sizes = []
    for comp in nx.connected_components(g):
        sizes.append(len(comp))
        start = next(iter(comp))
        at = {start: (0, 0)}
        for u, v in nx.bfs_edges(g, start):
            p, q = offset[(u, v)]
            at[v] = (at[u][0] + p, at[u][1] + q)
        windings = set()
        for u, v in g.subgraph(comp).edges():
            p, q = offset[(u, v)]
            w = (at[u][0] + p - at[v][0], at[u][1] + q - at[v][1])
            if w != (0, 0):
                windings.add(w)
        wy = any(q != 0 for _, q in windings)
        wx = any(q == 0 for _, q in windings) or any(
            a[0] * b[1] - a[1] * b[0] != 0 for a in windings for b in windings)
        if wx or wy:
            spanning_sizes.append(len(comp))
        any_x |= wx
        any_y |= wy
        any_both |= wx and wy
    sizes.sort(reverse=True)
    chi = sum(s * s for s in sizes[1:])
    chi_ns = sum(s * s for s in sizes[1:] if s > 1)
    return dict(wrap_x=any_x, wrap_y=any_y, wrap_both=any_both, largest=sizes[0],
                largest_spanning=max(spanning_sizes), chi_sum=chi, chi_ns_sum=chi_ns)


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_sweep_agrees_with_networkx_on_random_sheared_networks(seed):
    pos, cell, pairs, images, forces = random_network(seed)
    thresholds = np.quantile(forces[forces > 0], np.linspace(0.02, 0.98, 25))
    got = shearperc.sweep(pos, None, cell, pairs, forces, thresholds)
    assert got["bonds"] == int((forces > 0).sum())
    spans_somewhere = False
    for k, t in enumerate(thresholds):
        want = observed(len(pos), pairs, images, (forces >= t) & (forces > 0))
        for name, value in want.items():
            assert got[name][k] == value, (seed, k, name)
        spans_somewhere |= want["wrap_x"] or want["wrap_y"]
    assert spans_somewhere and not got["spans"][-1]  # the test sees both sides
    # first spanning force: the network spans with the bonds >= it, not with those above
    f = got["first_spanning"]
    keep_at = lambda above: (forces > 0) & ((forces > f) if above else (forces >= f))
    at, above = (observed(len(pos), pairs, images, keep_at(b)) for b in (False, True))
    assert (at["wrap_x"] or at["wrap_y"]) and not (above["wrap_x"] or above["wrap_y"])
    # relabelling the particles and reordering the contacts changes nothing
    perm = np.random.default_rng(seed).permutation(len(pos))
    inverse = np.argsort(perm)
    order = np.random.default_rng(seed + 1).permutation(len(pairs))
    again = shearperc.sweep(pos[perm], None, cell, inverse[pairs[order]][:, ::-1],
                            forces[order], thresholds)
    for name in ("spans", "wrap_x", "wrap_y", "wrap_both", "largest", "largest_spanning",
                 "chi_sum"):
        assert list(again[name]) == list(got[name]), name


def test_rank_unit_keeps_the_strongest_fraction():
    pos, cell, pairs, images, forces = random_network(4)
    q = np.array([0.2, 0.5, 0.8])
    got = shearperc.sweep(pos, None, cell, pairs, forces, q, unit="rank")
    strongest_first = np.sort(forces[forces > 0])[::-1]
    for k, qk in enumerate(q):
        kept = int(np.floor(qk * len(strongest_first)))
        t = strongest_first[kept - 1]
        want = observed(len(pos), pairs, images, (forces >= t) & (forces > 0))
        assert got["largest"][k] == want["largest"], k


def test_bad_input_is_named():
    pos = np.zeros((3, 2))
    with pytest.raises(ValueError, match="row 1 is \\(2, 3\\), expected particle indices in 0..3"):
        shearperc.sweep(pos, None, (5, 5), [[0, 1], [2, 3]], [1.0, 1.0], [0.5])
    with pytest.raises(ValueError, match="forces: expected 2 values"):
        shearperc.sweep(pos, None, (5, 5), [[0, 1], [1, 2]], [1.0], [0.5])
    with pytest.raises(ValueError, match="box"):
        shearperc.sweep(pos, None, (5, -1), [[0, 1]], [1.0], [0.5])
    with pytest.raises(ValueError, match="threshold unit|unit"):
        shearperc.sweep(pos, None, (5, 5), [[0, 1]], [1.0], [0.5], unit="newton")
    with pytest.raises(FileNotFoundError, match="nowhere.h5"):
        shearperc.read_results("/nowhere.h5")


def test_the_documented_example_runs(tmp_path):
    example = ROOT / "docs" / "python_example.py"
    out = subprocess.run([sys.executable, str(example), str(tmp_path)], capture_output=True,
                         text=True, env={**os.environ, "SHEARPERC_ANALYZE": ANALYZE})
    assert out.returncode == 0, out.stderr
    assert "f_c" in out.stdout

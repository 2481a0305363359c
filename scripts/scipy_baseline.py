#!/usr/bin/env python3
"""Straightforward per-threshold baseline for shearperc's percolation sweep.

For each frame and each threshold f_t: build the bond graph {f >= f_t} with
scipy.sparse, label clusters with scipy.sparse.csgraph.connected_components, embed
each cluster by a breadth-first tree (node offsets in lattice images), and read the
windings of the non-tree bonds. Wrapping follows SPEC section 3 (wraps_y: a winding
with q != 0; wraps_x: two independent windings or one with q == 0).

It shares no code with the Rust implementation; the benchmark runs both on the same
dumps and asserts identical curves. Usage:

    scipy_baseline.py RUN_DIR --thresholds T1,T2,... [--max-frames K] [--out curves.csv]
                      [--components-only]

--components-only: P_max and chi alone (connected components per threshold, no
wrapping), the peer that OVITO's cluster analysis matches (scripts/ovito_peer.py).
"""
import argparse, gzip, itertools, json, os, sys, time
import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components, breadth_first_order


def open_dump(path):
    with open(path, "rb") as f:
        magic = f.read(2)
    return gzip.open(path, "rt") if magic == b"\x1f\x8b" else open(path, "rt")


try:
    import io
    import pandas as _pd

    def parse_block(text, n, ncols):
        """n rows of ncols numbers: pandas' C reader where installed (the fastest text
        parser a Python user has at hand), else numpy's."""
        if n == 0:
            return np.zeros((0, ncols))
        return _pd.read_csv(io.StringIO(text), sep=r"\s+", header=None,
                            dtype=np.float64).to_numpy()[:, :ncols]
except ImportError:
    def parse_block(text, n, ncols):
        return np.fromstring(text, dtype=np.float64, sep=" ").reshape(n, ncols)


def frames(path):
    """Yield (timestep, cell(xlo, ylo, lx, ly, xy), columns, rows as 2D float array)."""
    with open_dump(path) as f:
        while True:
            line = f.readline()
            if not line:
                return
            if not line.strip():
                continue
            assert line.startswith("ITEM: TIMESTEP"), line
            ts = int(f.readline())
            f.readline()
            n = int(f.readline())
            box = f.readline().split()
            tri = "xy" in box
            b = [list(map(float, f.readline().split())) for _ in range(3)]
            xy = b[0][2] if tri else 0.0
            xlo = b[0][0] - min(0.0, xy)
            xhi = b[0][1] - max(0.0, xy)
            cols = f.readline().split()[2:]
            # the block's rows at once, parsed in C (parse_block: pandas, else numpy;
            # np.loadtxt is several times slower, and the peers should not lose on reading)
            text = "".join(itertools.islice(f, n))
            data = parse_block(text, n, len(cols))
            yield ts, (xlo, b[1][0], xhi - xlo, b[1][1] - b[1][0], xy), cols, data


def minimum_image_shift(d, cell):
    """Integer (p, q) with d + p a + q b shortest (same rule as the Cell type)."""
    _, _, lx, ly, xy = cell
    q = -np.round(d[:, 1] / ly)
    x = d[:, 0] + q * xy
    p = -np.round(x / lx)
    best = np.stack([x + p * lx, d[:, 1] + q * ly], axis=1)
    r2 = (best ** 2).sum(1)
    bp, bq = p.copy(), q.copy()
    base = best.copy()
    for dq in (-1, 0, 1):
        for dp in (-1, 0, 1):
            if dp == 0 and dq == 0:
                continue
            c = base + np.array([dp * lx + dq * xy, dq * ly])
            c2 = (c ** 2).sum(1)
            better = c2 < r2 * (1 - 1e-12)
            r2 = np.where(better, c2, r2)
            bp = np.where(better, p + dp, bp)
            bq = np.where(better, q + dq, bq)
    return np.stack([bp, bq], axis=1).astype(np.int64)


def frame_observables(n, i, j, img, f, thresholds):
    out = []
    for t in thresholds:
        sel = f >= t
        bi, bj, bs = i[sel], j[sel], img[sel]
        g = coo_matrix((np.ones(len(bi)), (bi, bj)), shape=(n, n))
        ncomp, label = connected_components(g, directed=False)
        sizes = np.bincount(label, minlength=ncomp)
        # Embed each component by BFS over the symmetric graph with signed images.
        off = np.zeros((n, 2), dtype=np.int64)
        adj = {}
        for a, b, s in zip(bi.tolist(), bj.tolist(), bs.tolist()):
            adj.setdefault(a, []).append((b, s[0], s[1]))
            adj.setdefault(b, []).append((a, -s[0], -s[1]))
        seen = np.zeros(n, dtype=bool)
        gs = (g + g.T).tocsr()
        for root in range(n):
            if seen[root] or root not in adj:
                seen[root] = True
                continue
            order, pred = breadth_first_order(gs, root, directed=False, return_predecessors=True)
            seen[order] = True
            for node in order[1:]:
                pr = pred[node]
                # the image from pr to node: any bond between them with that parent (first found)
                for nb, p, q in adj[pr]:
                    if nb == node:
                        off[node] = off[pr] + (p, q)
                        break
        w = off[bi] + bs - off[bj]
        rank = np.zeros(ncomp, dtype=np.int64)
        first = np.zeros((ncomp, 2), dtype=np.int64)
        for k in np.nonzero((w != 0).any(1))[0]:
            c = label[bi[k]]
            if rank[c] == 0:
                rank[c], first[c] = 1, w[k]
            elif rank[c] == 1 and first[c][0] * w[k][1] - first[c][1] * w[k][0] != 0:
                rank[c] = 2
        wy = (rank == 2) | ((rank == 1) & (first[:, 1] != 0))
        wx = (rank == 2) | ((rank == 1) & (first[:, 1] == 0))
        spans = rank >= 1
        largest = int(sizes.max()) if n else 0
        lw = int(sizes[spans].max()) if spans.any() else 0
        chi = float((sizes.astype(np.float64) ** 2).sum() - largest ** 2)
        out.append((bool(wx.any()), bool(wy.any()), bool((rank == 2).any()), largest, lw, chi))
    return out


def components(n, i, j, f, thresholds):
    """P_max and chi sums of one frame at every threshold: connected components only
    (no wrapping), the peer of the issue-30 table (what OVITO's cluster analysis gives)."""
    out = []
    for t in thresholds:
        sel = f >= t
        g = coo_matrix((np.ones(int(sel.sum())), (i[sel], j[sel])), shape=(n, n))
        _, label = connected_components(g, directed=False)
        sizes = np.bincount(label).astype(np.float64)
        largest = sizes.max()
        out.append((largest, (sizes ** 2).sum() - largest ** 2))
    return out


def network_frames(run, max_frames=None):
    """Per frame of a run's dumps: (n, node i, node j, force, positions by node, cell),
    the contacts with f > 0 only, nodes the particles sorted by id."""
    cfg = json.load(open(os.path.join(run, "run.json"))) if os.path.exists(os.path.join(run, "run.json")) else {}
    cmap = cfg.get("columns", {}).get("pairs", {"id1": "id1", "id2": "id2", "force": "force"})
    pick = lambda stem: next(os.path.join(run, n) for n in (stem + ".dump", stem + ".dump.gz") if os.path.exists(os.path.join(run, n)))
    nframes = 0
    for (ta, cell, ca, da), (tp, _, cp, dp) in zip(frames(pick("atoms")), frames(pick("pairs"))):
        assert ta == tp
        if max_frames is not None and nframes >= max_frames:
            return
        xcol, ycol = (ca.index("x"), ca.index("y")) if "x" in ca else (ca.index("xu"), ca.index("yu"))
        order = np.argsort(da[:, ca.index("id")], kind="stable")
        ids = da[order, ca.index("id")].astype(np.int64)
        pos = da[order][:, [xcol, ycol]]
        # node of each contact's ids: a search in the sorted ids (vectorised), checked
        id1 = dp[:, cp.index(cmap["id1"])].astype(np.int64)
        id2 = dp[:, cp.index(cmap["id2"])].astype(np.int64)
        i = np.minimum(np.searchsorted(ids, id1), len(ids) - 1)
        j = np.minimum(np.searchsorted(ids, id2), len(ids) - 1)
        assert (ids[i] == id1).all() and (ids[j] == id2).all(), "a contact names an unknown id"
        f = dp[:, cp.index(cmap["force"])]
        keep = f > 0
        yield len(ids), i[keep], j[keep], f[keep], pos, cell
        nframes += 1


def write_components(out, thresholds, sums, nframes, n_particles):
    out.write("f_t,frames,P_max,chi\n")
    for k, t in enumerate(thresholds):
        largest, chi = (float(v) / nframes for v in sums[k])
        out.write(",".join([repr(t), str(nframes), repr(largest / n_particles), repr(chi / n_particles)]) + "\n")


def peer_arguments(doc, extra=lambda ap: None):
    """The arguments every peer takes (RUN --thresholds [--max-frames] [--out]), and its
    sorted thresholds."""
    ap = argparse.ArgumentParser(description=doc.splitlines()[0])
    ap.add_argument("run")
    ap.add_argument("--thresholds", required=True)
    ap.add_argument("--max-frames", type=int, default=None)
    ap.add_argument("--out", default="-")
    extra(ap)
    a = ap.parse_args()
    return a, sorted(float(x) for x in a.thresholds.split(","))


def main():
    a, thresholds = peer_arguments(__doc__, lambda ap: ap.add_argument(
        "--components-only", action="store_true",
        help="P_max and chi only (connected components, no wrapping)"))
    start = time.time()
    sums = None
    nframes = 0
    n_particles = 0
    for n, i, j, f, pos, cell in network_frames(a.run, a.max_frames):
        n_particles = n
        if a.components_only:
            arr = np.array(components(n, i, j, f, thresholds), dtype=np.float64)
        else:
            img = minimum_image_shift(pos[j] - pos[i], cell)
            obs = frame_observables(n, i, j, img, f, thresholds)
            arr = np.array([[o[0] or o[1], o[0], o[1], o[2], o[3], o[4], o[5]] for o in obs], dtype=np.float64)
        sums = arr if sums is None else sums + arr
        nframes += 1
    seconds = time.time() - start
    out = sys.stdout if a.out == "-" else open(a.out, "w")
    if a.components_only:
        write_components(out, thresholds, sums, nframes, n_particles)
    else:
        out.write("f_t,frames,P_s,R_x,R_y,R_both,P_inf,P_max,chi\n")
        for k, t in enumerate(thresholds):
            s = [float(v) for v in sums[k] / nframes]
            vals = [s[0], s[1], s[2], s[3], s[5] / n_particles, s[4] / n_particles, s[6] / n_particles]
            out.write(",".join([repr(t), str(nframes)] + [repr(v) for v in vals]) + "\n")
    sys.stderr.write(f"scipy baseline: {nframes} frames x {len(thresholds)} thresholds in {seconds:.2f} s\n")


if __name__ == "__main__":
    main()

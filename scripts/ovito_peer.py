#!/usr/bin/env python3
"""OVITO as a peer of shearperc's sweep (issue 30): per frame and threshold, the bonds
with force < f_t deleted (ExpressionSelectionModifier + DeleteSelectedModifier on bonds)
and OVITO's ClusterAnalysisModifier (neighbor mode Bonding) on the rest; P_max and chi
from the cluster sizes. The dumps are read by scripts/scipy_baseline.py's reader (OVITO's
own importer does not map a dump local's atom ids onto bonds), so the reading costs the
same as the scipy peer's. Usage (in a venv with `ovito`, e.g. target/venv-ovito):

    ovito_peer.py RUN_DIR --thresholds T1,T2,... [--max-frames K] [--out curves.csv]
"""
import os
import sys
import time

import numpy as np
from ovito.data import DataCollection
from ovito.modifiers import (ClusterAnalysisModifier, DeleteSelectedModifier,
                             ExpressionSelectionModifier)

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from scipy_baseline import network_frames, peer_arguments, write_components  # noqa: E402


def frame_components(n, i, j, f, pos, cell, thresholds):
    _, _, lx, ly, xy = cell
    data = DataCollection()
    data.create_cell(np.array([[lx, xy, 0.0, 0.0], [0.0, ly, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0]]),
                     pbc=(True, True, False))
    particles = data.create_particles(count=n)
    particles.create_property("Position", data=np.column_stack([pos, np.zeros(n)]))
    bonds = particles.create_bonds(count=len(i))
    bonds.create_property("Topology", data=np.column_stack([i, j]))
    bonds.create_property("Force", data=f)
    out = []
    for t in thresholds:
        d = data.clone()
        d.apply(ExpressionSelectionModifier(operate_on="bonds", expression=f"Force < {t!r}"))
        d.apply(DeleteSelectedModifier(operate_on={"bonds"}))
        d.apply(ClusterAnalysisModifier(neighbor_mode=ClusterAnalysisModifier.NeighborMode.Bonding))
        sizes = np.bincount(np.asarray(d.particles["Cluster"])).astype(np.float64)
        largest = sizes.max()
        out.append((largest, (sizes ** 2).sum() - largest ** 2))
    return out


def main():
    a, thresholds = peer_arguments(__doc__)
    start = time.time()
    sums, nframes, n_particles = None, 0, 0
    for n, i, j, f, pos, cell in network_frames(a.run, a.max_frames):
        n_particles = n
        arr = np.array(frame_components(n, i, j, f, pos, cell, thresholds), dtype=np.float64)
        sums = arr if sums is None else sums + arr
        nframes += 1
    out = sys.stdout if a.out == "-" else open(a.out, "w")
    write_components(out, thresholds, sums, nframes, n_particles)
    sys.stderr.write(f"ovito peer: {nframes} frames x {len(thresholds)} thresholds in {time.time() - start:.2f} s\n")


if __name__ == "__main__":
    main()

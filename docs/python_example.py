"""shearperc from Python, in the order a notebook would go (run by `make test`:
python/tests/test_shearperc.py). Usage: python docs/python_example.py [OUT_DIR]

1. one frame of your own contact network -> the wrapping sweep;
2. LAMMPS runs -> shearperc.analyze -> results.h5 -> pandas / xarray.
"""

import sys
import tempfile
from pathlib import Path

import numpy as np

import shearperc

root = Path(__file__).resolve().parents[1]
out = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(tempfile.mkdtemp())

# 1. Arrays from anywhere (your MD code, HOOMD, freud's neighbour list): a triangular
#    lattice of 40 x 40 particles in a sheared cell, every neighbour pair a contact with
#    a random force. Indices are 0-based rows of `positions`; the box is (lx, ly, xy)
#    with xy LAMMPS's tilt (a length).
n_side = 40
rng = np.random.default_rng(7)
i, j = np.meshgrid(np.arange(n_side), np.arange(n_side), indexing="ij")
positions = np.stack([i + 0.5 * j, j * np.sqrt(3) / 2], axis=-1).reshape(-1, 2)
box = (n_side, n_side * np.sqrt(3) / 2, n_side / 2)  # tilt n/2: the lattice's own shear
index = lambda a, b: (a % n_side) * n_side + (b % n_side)
pairs = np.array([(index(a, b), index(a + da, b + db))
                  for a in range(n_side) for b in range(n_side)
                  for da, db in ((1, 0), (0, 1), (-1, 1))])
forces = rng.exponential(1.0, len(pairs))
q = np.linspace(0.2, 0.5, 31)  # kept fraction of bonds, strongest first
frame = shearperc.sweep(positions, None, box, pairs, forces, q, unit="rank")
print(f"one frame: {frame['bonds']} bonds, spans first at q* = {frame['first_spanning']:.4f} "
      f"(triangular bond percolation: 2 sin(pi/18) = {2 * np.sin(np.pi / 18):.4f})")

# 2. The committed LAMMPS runs through the same engine as `shearperc-analyze`.
runs = [root / "data_small" / name for name in ("N256_rate1e-3", "N512_rate1e-3")]
result = shearperc.analyze(runs, out / "analysis", thresholds="lin:0.004:0.024:21",
                           figures=False, fit=False, critical=False)
print(f"analyze: {result['runs']} runs, {result['groups']} groups, "
      f"{len(result['written'])} files in {result['out']}")
for group in shearperc.read_results(out / "analysis" / "results.h5"):
    t, p_s = group["thresholds"], group["curves"]["P_s"]
    # P_s falls with f_t: f_c as the threshold where it crosses 1/2 (linear between points)
    k = int(np.argmax(p_s < 0.5))
    f_c = t[k - 1] + (0.5 - p_s[k - 1]) * (t[k] - t[k - 1]) / (p_s[k] - p_s[k - 1])
    print(f"N = {group['n_particles']}, rate {group['rate']}: {group['frames']} frames, "
          f"P_s = 1/2 at f_c = {f_c:.5f}")
    try:
        import pandas as pd
        table = pd.DataFrame(group["curves"], index=pd.Index(t, name="f_t"))
        print(table[["P_s", "P_inf", "chi"]].iloc[::5].to_string())
    except ImportError:
        pass
try:
    ds = shearperc.to_xarray(group)
    print(ds)
except ImportError:
    print("(xarray not installed: skipped to_xarray)")

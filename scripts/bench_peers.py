#!/usr/bin/env python3
"""Issue 30's table: the analyzer through its binary (`--no-cache` always) against the
read limit (`wc -l`, `gzip -dc | wc -l`, `zstd -dc | wc -l` on the same files) and
against two peers computing the same P_max and chi per threshold (scipy's connected
components, scripts/scipy_baseline.py --components-only; OVITO's cluster analysis,
scripts/ovito_peer.py), whose numbers are checked against ours (relative 1e-12).

Cases: the L = 160 square lattice as plain dumps (`shearperc lattice`, N = 25600),
40 and 200 frames, thresholds lin:0.3:0.7:41; and a real LAMMPS run (--real DIR,
default runs/slow-end/N8192/rate1e-5/r00 when present), its first --real-frames frames
cut as plain, gz and zst (scripts/bench_read_data.py), on its rate's committed grid
(results/.../rate*/thresholds-force.txt; the analyzer's automatic grid where there is none).

    scripts/bench_peers.py [--reps 3] [--pause-lmp] [--real DIR] [--real-frames 100] [--skip-lattice]
                           [--out TABLE.md]

Wall seconds, best of --reps (process start included; the analyzer on its default
threads, 2 here). --pause-lmp: SIGSTOP every `lmp` while timing and SIGCONT at the end
(an idle machine beside a running campaign). Peers run where their venvs are
(target/py with scipy and pandas; target/venv-ovito with ovito, pandas and scipy: the OVITO peer reads the dumps with the scipy baseline's reader), else "skipped".
`make bench-peers` runs this.
"""
import argparse
import atexit
import csv
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
os.chdir(ROOT)
ANALYZE = os.environ.get("ANALYZE", "target/release/shearperc-analyze")
SHEARPERC = os.environ.get("SHEARPERC", "target/release/shearperc")
WORK = "target/bench-work/peers"
SCIPY_PY = "target/py/bin/python"
OVITO_PY = "target/venv-ovito/bin/python"


def has(python, modules):
    return os.path.exists(python) and subprocess.run(
        [python, "-c", f"import {modules}"], capture_output=True).returncode == 0


def best(cmd, reps, fresh=None):
    """Best wall seconds of `reps` runs of cmd (a list, or a string for sh -c); `fresh`:
    a directory removed before each run (the analyzer's --out)."""
    t = float("inf")
    for _ in range(reps):
        if fresh:
            shutil.rmtree(fresh, ignore_errors=True)
        t0 = time.perf_counter()
        subprocess.run(cmd, shell=isinstance(cmd, str), check=True,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        t = min(t, time.perf_counter() - t0)
    return t


def dumps(run):
    return [os.path.join(run, f) for f in sorted(os.listdir(run))
            if f.startswith(("atoms.dump", "pairs.dump"))]


def reference(run):
    files = " ".join(f"'{f}'" for f in dumps(run))
    if files.count(".gz'"):
        return f"gzip -dc {files} | wc -l > /dev/null", "gzip -dc \\| wc -l"
    if files.count(".zst'"):
        return f"zstd -q -dc {files} | wc -l > /dev/null", "zstd -dc \\| wc -l"
    return f"wc -l {files} > /dev/null", "wc -l"


def read_curves(path, columns):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return [[float(r[c]) for c in columns] for r in rows]


def agree(a, b):
    return len(a) == len(b) and all(
        abs(x - y) <= 1e-12 * max(1.0, abs(x)) for ra, rb in zip(a, b) for x, y in zip(ra, rb))


def lattice(frames):
    run = f"{WORK}/lattice-L160-F{frames}"
    if not os.path.exists(f"{run}/pairs.dump"):
        subprocess.run([SHEARPERC, "lattice", "--l", "160", "--frames", str(frames), "--out", run],
                       check=True, stdout=subprocess.DEVNULL)
    return run


def real_variants(src, frames):
    out = f"{WORK}/real-{os.path.basename(os.path.dirname(os.path.dirname(src)))}-F{frames}"
    if not os.path.exists(f"{out}/zst"):
        subprocess.run([sys.executable, "scripts/bench_read_data.py", src, out, str(frames)], check=True,
                       stdout=subprocess.DEVNULL)
    return [f"{out}/plain", f"{out}/gz", f"{out}/zst"]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--reps", type=int, default=3)
    ap.add_argument("--pause-lmp", action="store_true")
    ap.add_argument("--real", default="runs/slow-end/N8192/rate1e-5/r00")
    ap.add_argument("--real-frames", type=int, default=100)
    ap.add_argument("--out", default=None)
    ap.add_argument("--skip-lattice", action="store_true",
                    help="only the real-dump rows (the lattice rows take a few minutes more)")
    a = ap.parse_args()
    os.makedirs(WORK, exist_ok=True)

    cases = []  # (name, run dir, thresholds)
    # the peers get the thresholds of our curves.csv, so every tool sweeps the same grid
    for frames in () if a.skip_lattice else (40, 200):
        cases.append((f"lattice L=160, {frames} frames", lattice(frames), "lin:0.3:0.7:41"))
    if os.path.exists(os.path.join(a.real, "DONE")):
        # a campaign run ROOT/N*/rate*/r*: its rate's grid is RESULTS/rate*/thresholds-force.txt
        rate_run = os.path.dirname(a.real.rstrip("/"))
        root = os.path.dirname(os.path.dirname(rate_run))
        grid_file = os.path.join(root.replace("runs", "results", 1), os.path.basename(rate_run),
                                 "thresholds-force.txt")
        real_grid = open(grid_file).read().strip() if os.path.exists(grid_file) else None
        for v in real_variants(a.real, a.real_frames):
            fmt = os.path.basename(v)
            name = f"{a.real} first {a.real_frames} frames, {fmt}"
            cases.append((name, v, real_grid))
    else:
        print(f"(no real-dump row: {a.real} is not a finished run)", file=sys.stderr)

    paused = []
    if a.pause_lmp:
        pids = subprocess.run(["pgrep", "-x", "lmp"], capture_output=True, text=True).stdout.split()
        paused = [int(p) for p in pids]

        def resume(*_):
            for p in paused:
                try:
                    os.kill(p, signal.SIGCONT)
                except ProcessLookupError:
                    pass
        atexit.register(resume)
        signal.signal(signal.SIGTERM, lambda *x: sys.exit(1))
        signal.signal(signal.SIGINT, lambda *x: sys.exit(1))
        for p in paused:
            os.kill(p, signal.SIGSTOP)
        time.sleep(2)
    scipy_ok = has(SCIPY_PY, "scipy, numpy")
    ovito_ok = has(OVITO_PY, "ovito, numpy")
    lines = [
        f"Measured {time.strftime('%Y-%m-%d %H:%M')}, load average {os.getloadavg()[0]:.2f} at the start"
        + (f", {len(paused)} lmp paused" if paused else "") + f"; best of {a.reps}, wall seconds, `--no-cache`.",
        "",
        "| case | MB | reference | ref (s) | bare (s) | `--no-figures` (s) | defaults (s) | scipy (s) | OVITO (s) "
        "| bare / ref | defaults / bare | scipy / defaults | OVITO / defaults | P_max, chi |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    print("\n".join(lines), flush=True)
    for name, run, thresholds in cases:
        mb = sum(os.path.getsize(f) for f in dumps(run)) / 1e6
        ref_cmd, ref_name = reference(run)
        t_ref = best(ref_cmd, a.reps)
        out = tempfile.mkdtemp(prefix="bench-peers-")
        grid_args = ["--thresholds", thresholds] if thresholds else []
        common = [ANALYZE, run] + grid_args + ["--no-cache", "--quiet"]
        t_bare = best(common + ["--out", f"{out}/bare", "--no-critical", "--no-figures"], a.reps, f"{out}/bare")
        t_nofig = best(common + ["--out", f"{out}/nofig", "--no-figures"], a.reps, f"{out}/nofig")
        t_def = best(common + ["--out", f"{out}/def"], a.reps, f"{out}/def")
        ours = read_curves(f"{out}/bare/curves.csv", ["f_t", "P_max", "chi"])
        ts = ",".join(repr(r[0]) for r in ours)
        peer_cells, checks = [], []
        plain_or_gz = not any(f.endswith(".zst") for f in dumps(run))
        for label, ok, python, script, extra in [
            ("scipy", scipy_ok, SCIPY_PY, "scripts/scipy_baseline.py", ["--components-only"]),
            ("OVITO", ovito_ok, OVITO_PY, "scripts/ovito_peer.py", []),
        ]:
            if not ok or not plain_or_gz:
                peer_cells.append(None)
                continue
            csv_out = f"{out}/{label}.csv"
            cmd = [python, script, run, "--thresholds", ts, "--out", csv_out] + extra
            t0 = time.perf_counter()
            subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            t = time.perf_counter() - t0
            if t < 20 and a.reps > 1:
                t = min(t, best(cmd, a.reps - 1))
            peer_cells.append(t)
            checks.append(f"{label} {'identical' if agree(read_curves(csv_out, ['f_t', 'P_max', 'chi']), ours) else 'DIFFERENT'}")
        cell = lambda t: "skipped" if t is None else f"{t:.2f}"
        ratio = lambda t: "-" if t is None else f"{t / t_def:.1f}x"
        row = (f"| {name} | {mb:.0f} | `{ref_name}` | {t_ref:.3f} | {t_bare:.2f} | {t_nofig:.2f} | {t_def:.2f} | "
               f"{cell(peer_cells[0])} | {cell(peer_cells[1])} | {t_bare / t_ref:.1f}x | {t_def / t_bare:.2f}x | "
               f"{ratio(peer_cells[0])} | {ratio(peer_cells[1])} | {', '.join(checks) or '-'} |")
        lines.append(row)
        print(row, flush=True)
        shutil.rmtree(out, ignore_errors=True)
    notes = []
    if not scipy_ok:
        notes.append("scipy skipped: no scipy in target/py (target/py/bin/pip install scipy pandas)")
    if not ovito_ok:
        notes.append("OVITO skipped: no target/venv-ovito (python3 -m venv target/venv-ovito && "
                     "target/venv-ovito/bin/pip install ovito pandas scipy)")
    notes.append("peers read plain and gz dumps only (zst rows: -)")
    print("\n" + "\n".join(notes))
    if a.out:
        with open(a.out, "w") as f:
            f.write("\n".join(lines + [""] + notes) + "\n")


if __name__ == "__main__":
    main()

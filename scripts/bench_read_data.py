#!/usr/bin/env python3
"""Cut a reading benchmark run from a finished run (e.g. a campaign run in runs/):
its first FRAMES frames as OUT/plain (text), OUT/gz (gzip -1) and OUT/zst (zstd -3,
the level of LAMMPS' dump */zstd), each a complete run directory (run.json planning
exactly those frames, in.lmp, DONE), for `cargo bench --bench read` and
scripts/bench_read.sh.

    scripts/bench_read_data.py RUN_DIR OUT_DIR FRAMES
e.g. scripts/bench_read_data.py runs/rate-law/N16384/rate2e-4/r00 target/bench-work/n16384 60

Benchmark data only: the analyzer takes these as complete runs, but `shearperc check`
calls them corrupt (run.json's compression and step plan still describe the source run).
"""
import gzip
import json
import os
import shutil
import subprocess
import sys

src, dst, k = sys.argv[1], sys.argv[2], int(sys.argv[3])


def open_text(stem):
    for ext, opener in [(".dump", open), (".dump.gz", gzip.open)]:
        if os.path.exists(f"{src}/{stem}{ext}"):
            return opener(f"{src}/{stem}{ext}", "rb")
    sys.exit(f"{src}: no {stem}.dump or {stem}.dump.gz")


os.makedirs(f"{dst}/plain", exist_ok=True)
steps = []
for stem in ["atoms", "pairs"]:
    n = 0
    with open_text(stem) as f, open(f"{dst}/plain/{stem}.dump", "wb") as out:
        prev = b""
        for line in f:
            if line.startswith(b"ITEM: TIMESTEP"):
                n += 1
                if n > k:
                    break
            if stem == "atoms" and prev.startswith(b"ITEM: TIMESTEP"):
                steps.append(int(line))
            out.write(line)
            prev = line
    if n < k:
        sys.exit(f"{src}: {stem} has only {n} frames, fewer than {k}")


def plan_frames(o):
    """run.json with `configs` set to the frames cut, wherever the grid keeps it."""
    if isinstance(o, dict):
        for key in o:
            if key == "configs":
                o[key] = k
            else:
                plan_frames(o[key])
    elif isinstance(o, list):
        for v in o:
            plan_frames(v)


for fmt, ext, cmd in [("plain", "", None), ("gz", ".gz", ["gzip", "-1", "-c"]),
                      ("zst", ".zst", ["zstd", "-3", "-q", "-c"])]:
    os.makedirs(f"{dst}/{fmt}", exist_ok=True)
    if cmd:
        for stem in ["atoms", "pairs"]:
            with open(f"{dst}/{fmt}/{stem}.dump{ext}", "wb") as out:
                subprocess.run(cmd + [f"{dst}/plain/{stem}.dump"], stdout=out, check=True)
    run = json.load(open(f"{src}/run.json"))
    plan_frames(run)
    json.dump(run, open(f"{dst}/{fmt}/run.json", "w"), indent=2)
    shutil.copy(f"{src}/in.lmp", f"{dst}/{fmt}/in.lmp")
    files = {f"{s}.dump{ext}": os.path.getsize(f"{dst}/{fmt}/{s}.dump{ext}")
             for s in ["atoms", "pairs"]}
    done = {"frames": len(steps), "first_step": steps[0], "last_step": steps[-1],
            "steps_between": steps[1] - steps[0] if len(steps) > 1 else 0,
            "files": files, "checked_by": "scripts/bench_read_data.py"}
    json.dump(done, open(f"{dst}/{fmt}/DONE", "w"), indent=2)
print(f"{dst}: {len(steps)} frames as plain, gz and zst")

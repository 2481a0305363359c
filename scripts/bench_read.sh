#!/bin/bash
# Reading throughput of shearperc-analyze on plain, gz and zstd dumps, beside `wc -l`,
# `gzip -dc | wc -l` and `zstd -dc | wc -l` on the same files, in one run (issue 10 D).
# The same options as the throughput rows of benches/analyze.rs (a fixed threshold grid,
# no critical pass, no fits, no figures, no cache), but through the binary, so that two
# builds (before and after a change) are timed side by side on the same loaded machine.
#
#   scripts/bench_read.sh BIN [WORK]     WORK: target/bench-work (as benches/analyze.rs
#                                        makes it: WORK/RUN/{plain,gz,zst}, gz = gzip -1,
#                                        zst = zstd -3 of the plain dumps)
# Prints a Markdown table; best of 3 wall seconds each (process start included), and
# the CPU seconds (user + system) of the 1-thread runs, less sensitive to a loaded machine.
set -euo pipefail
bin=$1
work=${2:-target/bench-work}
best() { # "wall cpu": best of 3 runs of "$@" (cpu = user + system of the children)
  python3 - "$@" <<'PY'
import resource, subprocess, sys, time
wall = cpu = float("inf")
for _ in range(3):
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN); t0 = time.perf_counter()
    subprocess.run(sys.argv[1:], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=True)
    t1 = time.perf_counter(); r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    wall = min(wall, t1 - t0)
    cpu = min(cpu, r1.ru_utime - r0.ru_utime + r1.ru_stime - r0.ru_stime)
print(wall, cpu)
PY
}
echo "| run | N | frames | contacts | format | MB | reference wall (s) | ours 1 thr wall (s) | CPU (s) | MB/s | contacts/s | ours 2 thr wall (s) | MB/s | ratio 1 thr / ref | ratio 2 thr / ref |"
echo "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
for run in "$work"/n*; do
  name=$(basename "$run")
  pilot=$(mktemp -d)
  "$bin" "$run/plain" --out "$pilot" --max-frames 20 --no-critical --no-figures --no-fit --no-cache > /dev/null 2>&1 || true
  grid=$(python3 -c "import json; print(','.join(repr(t) for t in json.load(open('$pilot/summary.json'))['thresholds']))")
  rm -rf "$pilot"
  for fmt in plain gz zst; do
    dir=$run/$fmt
    a=$(ls "$dir"/atoms.dump*); p=$(ls "$dir"/pairs.dump*)
    case $fmt in
      plain) ref=(sh -c "wc -l '$a' '$p'") ;;
      gz) ref=(sh -c "gzip -dc '$a' '$p' | wc -l") ;;
      zst) ref=(sh -c "zstd -q -dc '$a' '$p' | wc -l") ;;
    esac
    t_ref=$(best "${ref[@]}")
    out=$(mktemp -d)
    t1=$(best "$bin" "$dir" --out "$out/o" --thresholds "$grid" --no-critical --no-figures --no-fit --no-cache --threads 1)
    t2=$(best "$bin" "$dir" --out "$out/o" --thresholds "$grid" --no-critical --no-figures --no-fit --no-cache --threads 2)
    python3 - "$out/o/summary.json" "$name" "$fmt" "$a" "$p" "$t_ref" "$t1" "$t2" <<'PY'
import json, os, sys
s, name, fmt, a, p, tr, t1, t2 = sys.argv[1:]
d = json.load(open(s))
tr = float(tr.split()[0]); (t1, c1), t2 = map(float, t1.split()), float(t2.split()[0])
mb = (os.path.getsize(a) + os.path.getsize(p)) / 1e6
c = d["contacts"]; n = d["groups"][0]["n_particles"]
print(f"| {name} | {n} | {d['frames']} | {c} | {fmt} | {mb:.1f} | {tr:.3f} | {t1:.3f} | {c1:.3f} | {mb/t1:.0f} | {c/t1:.2e} | {t2:.3f} | {mb/t2:.0f} | {t1/tr:.1f} | {t2/tr:.1f} |")
PY
    rm -rf "$out"
  done
done

#!/usr/bin/env bash
# Speed against error on granular data: analyze the same runs with the first K frames
# of every run, for several K, and tabulate f_c and nu (with bootstrap errors) against
# the analysis' CPU seconds. Usage: frames_vs_error.sh RUNS_DIR OUT_DIR K1 K2 ...
set -euo pipefail
runs=$1; out=$2; shift 2
mkdir -p "$out"
for k in "$@"; do
  /usr/bin/time -f "%U %S" -o "$out/time-$k" target/release/shearperc-analyze "$runs" --out "$out/frames-$k" \
    --max-frames "$k" --no-figures --no-critical --no-cache -q --bootstrap 100 2>/dev/null
done
python3 - "$out" "$@" <<'PY'
import csv, sys, os
out, ks = sys.argv[1], sys.argv[2:]
print("| frames per run | CPU s | rate | f_c | nu | beta | gamma |")
print("|---|---|---|---|---|---|---|")
for k in ks:
    user, sys_t = map(float, open(os.path.join(out, f"time-{k}")).read().split()[-2:])
    path = os.path.join(out, f"frames-{k}", "exponents.csv")
    if not os.path.exists(path):
        print(f"| {k} | {user + sys_t:.1f} | – | no fit | | | |")
        continue
    for r in csv.DictReader(open(path)):
        f = lambda n: f"{float(r[n]):.4g} ± {float(r[n + '_err']):.2g}" if r[n] else "–"
        print(f"| {k} | {user + sys_t:.1f} | {r['rate']} | {f('f_c')} | {f('nu')} | {f('beta')} | {f('gamma')} |")
PY

#!/usr/bin/env bash
# Throughput of the sampling stage at a slow rate (issue 26 A, item 3): the same steady
# state (scripts/slow_cost_study.sh's N = 2048 restart at strain 1, rate 1e-5) run for
# STEPS steps of shear with dumps every STEPS/2 steps, in variants of
#   - the neighbour list: skin (0.3 our default, 0.1, 0.2, 0.5) and how often it is
#     checked (every 1 step, our default, or every 5 and 10 steps),
#   - the parallel layout: 1 rank, 2 MPI ranks, 2 OpenMP threads (-sf omp, needs a
#     LAMMPS with OPENMP: the current stable from the Python package index),
#   - the LAMMPS build: Debian's (29 Sep 2021) and the current stable
#     (LMP_CURRENT: its lmp, e.g. target/venv-lammps/bin/lmp from
#     `python3 -m venv target/venv-lammps && target/venv-lammps/bin/pip install
#     lammps==2025.7.22.4.0 mpich`).
# Prints atom-steps per second of wall time and per CPU-second, neighbour-list builds
# and "dangerous builds" (a dangerous build means an interaction may have been missed:
# that variant is not admissible whatever its speed). Run on an idle machine: the
# wall-time numbers of the parallel variants mean nothing otherwise.
#
#   scripts/slow_throughput.sh [STUDY_OUT] [STEPS]
set -euo pipefail
cd "$(dirname "$0")/.."
study=${1:-bench/slow-cost}
steps=${2:-20000}
bin=${SHEARPERC:-target/release/shearperc}
steady="$study/N2048/steady"
[ -f "$steady/restart.lmp" ] || { echo "no steady state in $steady: run scripts/slow_cost_study.sh first" >&2; exit 2; }
out="$study/throughput"
mkdir -p "$out"
s0=$(python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['plan']['first_frame_step'])" "$steady/run.json")
sd=$(python3 -c "import sys; print('%.17g' % (int(sys.argv[1])*1e-5*0.05))" "$s0")
sb=$(python3 -c "import sys; print('%.17g' % (int(sys.argv[1])/2*1e-5*0.05))" "$steps")
echo "# $(date -u +%FT%TZ) $(uptime)"
echo "| variant | LAMMPS | layout | skin | check every | steps | wall s | atom-steps/s (wall) | atom-steps per CPU-s | neighbour builds | dangerous |"
echo "|---|---|---|---|---|---|---|---|---|---|---|"
variant() {
  local name=$1 lmp=$2 layout=$3 skin=$4 every=$5 dir="$out/$1"
  rm -rf "$dir"
  "$bin" deck --n 2048 --rate 1e-5 --seed 11 --dt 0.05 --strain-discard "$sd" --strain-between "$sb" \
    --configs 3 --out "$dir" > /dev/null
  cp "$steady/restart.lmp" "$dir/restart.lmp"
  sed -i "s/^neighbor        0.3 bin/neighbor        $skin bin/; s/^neigh_modify    delay 0 every 1 check yes/neigh_modify    delay 0 every $every check yes/" "$dir/in.lmp"
  grep -q "^neighbor        $skin bin" "$dir/in.lmp" || { echo "could not set the skin in $dir/in.lmp" >&2; exit 1; }
  local cmd=("$lmp")
  case "$layout" in
    mpi2) cmd=(mpirun --allow-run-as-root -np 2 "$lmp") ;;
    # the current stable's wheel is linked against the mpich wheel: its own launcher
    mpi2-mpich) cmd=("$(dirname "$lmp")/mpiexec" -n 2 "$lmp") ;;
    omp2) cmd=(env OMP_NUM_THREADS=2 "$lmp" -sf omp -pk omp 2) ;;
  esac
  (cd "$dir" && "${cmd[@]}" -log none -in in.lmp > lmp.out 2>&1) || { echo "| $name | failed: see $dir/lmp.out |"; return 0; }
  python3 - "$dir/log.lammps" "$name" "$(basename "$lmp")" "$layout" "$skin" "$every" <<'PY'
import re, sys
log, name, lmp, layout, skin, every = sys.argv[1:]
text = open(log).read()
# the last run is the sampling after the restart
loops = re.findall(r"Loop time of ([0-9.e+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms.*?([0-9.]+)% CPU use with (\d+) MPI tasks x (\d+) OpenMP", text, re.S)
builds = re.findall(r"Neighbor list builds = (\d+)", text)
danger = re.findall(r"Dangerous builds = (\d+)", text)
wall = sum(float(l[0]) for l in loops)
steps = sum(int(l[2]) for l in loops)
atoms = int(loops[-1][3])
cpu = sum(float(l[0]) * int(l[5]) * int(l[6]) * float(l[4]) / 100 for l in loops)
nb = sum(int(b) for b in builds)
dg = sum(int(d) for d in danger)
print(f"| {name} | {lmp} | {layout} | {skin} | {every} | {steps} | {wall:.2f} | {atoms*steps/wall:.3g} | {atoms*steps/cpu:.3g} | {nb} | {dg} |")
PY
}
lmp_debian=$(command -v lmp)
variant baseline "$lmp_debian" serial 0.3 1
variant skin0.1 "$lmp_debian" serial 0.1 1
variant skin0.2 "$lmp_debian" serial 0.2 1
variant skin0.5 "$lmp_debian" serial 0.5 1
variant every5 "$lmp_debian" serial 0.3 5
variant every10 "$lmp_debian" serial 0.3 10
variant skin0.2-every5 "$lmp_debian" serial 0.2 5
variant mpi2 "$lmp_debian" mpi2 0.3 1
if [ -n "${LMP_CURRENT:-}" ] && [ -x "$LMP_CURRENT" ]; then
  variant current "$LMP_CURRENT" serial 0.3 1
  variant current-skin0.2-every5 "$LMP_CURRENT" serial 0.2 5
  variant current-omp2 "$LMP_CURRENT" omp2 0.3 1
  variant current-mpi2 "$LMP_CURRENT" mpi2-mpich 0.3 1
else
  echo "(LMP_CURRENT not set: the current-stable rows are left out)"
fi
echo "# $(date -u +%FT%TZ) $(uptime)"

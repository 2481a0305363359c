#!/usr/bin/env bash
# Cost per independent frame at slow shear rates (issue 26 A), items 1 and 2:
# the timestep dt and the frame spacing, measured on real LAMMPS runs.
#
#   scripts/slow_cost_study.sh [OUT] [STAGE...]      (default OUT: bench/slow-cost)
#
# Design (so the study stays within ~3 CPU-hours):
# - One steady state per N: a run of our deck at the study's rate and dt = 0.05 through
#   strain 1 (the deck's usual discard), which leaves restart.lmp at that strain.
# - Branches: for each dt a deck of the same N and rate whose restart.lmp is a copy of
#   that steady state, so the branch resumes from it (the deck re-issues `timestep ${dt}`
#   and `fix deform` after read_restart) and only samples. Every branch starts from the
#   same configuration, so their differences are measured with correlated noise (more
#   sensitive than independent runs), and the start-up strain is paid once, not per dt.
#   The branch's strain_discard is chosen so that its first frame is the restart's step:
#   the deck counts strain as rate*dt*step, and the restart's step was taken at dt = 0.05,
#   so a branch's run.json strain is shifted by a constant (the study never cuts by
#   strain). Say so wherever its strains are quoted.
# - Frames 1/(4 Ly) apart (a quarter of the paper's spacing), so that subsampling every
#   k-th frame gives tau_int and independent frames per CPU-hour against the spacing.
# - Runs under `nice`, one LAMMPS rank each, with `shearperc run` (lock, resume, DONE).
#
# Stages (all by default, in this order; each resumes, a finished run is skipped):
#   n2048   steady state + dt 0.02, 0.05, 0.1, 0.2, strain 2 of frames each
#   n4096   steady state + dt 0.05, 0.1, 0.2, strain 1 of frames each (0.05 the reference
#           there; 0.02 at N = 2048 already checks 0.05); DTS="0.05 0.2" for fewer
#   analyze per-frame tables (scripts/slow_cost_study.py) and the report OUT/REPORT.md
# JOBS (default 2): branches run at once.
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-bench/slow-cost}
shift || true
stages=("$@")
[ ${#stages[@]} -gt 0 ] || stages=(n2048 n4096 analyze)
bin=${SHEARPERC:-target/release/shearperc}
analyze=${ANALYZE:-target/release/shearperc-analyze}
rate=${RATE:-1e-5}
jobs=${JOBS:-2}
mkdir -p "$out"

log() { echo "# $(date -u +%FT%TZ) $*" | tee -a "$out/study.log"; }

# box side for N disks at phi 0.86 (R = 0.5, 0.7, half each), as the deck computes it
box_side() { python3 -c "import math,sys; n=int(sys.argv[1]); print(math.sqrt(((n//2)*math.pi*0.25+(n-n//2)*math.pi*0.49)/0.86))" "$1"; }

# steady N: the deck through strain 1 at dt 0.05, one frame; leaves restart.lmp there
steady() {
  local n=$1 dir="$out/N$1/steady"
  if [ ! -f "$dir/DONE" ]; then
    [ -f "$dir/run.json" ] || "$bin" deck --n "$n" --rate "$rate" --seed 11 --dt 0.05 \
      --strain-discard 1 --configs 1 --compression gzip --out "$dir" > /dev/null
    log "steady N=$n start"
    # another call of this script may be running it: wait for its DONE
    until nice -n 19 "$bin" run "$dir" > "$dir/run.out.$$" 2>&1; do
      grep -q "locked by another process" "$dir/run.out.$$" || { cat "$dir/run.out.$$" >&2; exit 1; }
      sleep 30
    done
    log "steady N=$n done"
  fi
}

# branch N DT STRAIN: frames 1/(4 Ly) apart over STRAIN, from the steady state
branch() {
  local n=$1 dt=$2 strain=$3 steady="$out/N$1/steady" dir="$out/N$1/dt$2"
  [ -f "$dir/DONE" ] && return 0
  local l s0 sd sb configs
  l=$(box_side "$n")
  s0=$(python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['plan']['first_frame_step'])" "$steady/run.json")
  # first frame at the restart's step: strain_discard = s0 * rate * dt (%.17g)
  sd=$(python3 -c "import sys; print('%.17g' % (int(sys.argv[1])*float(sys.argv[2])*float(sys.argv[3])))" "$s0" "$rate" "$dt")
  sb=$(python3 -c "import sys; print('%.17g' % (1/(4*float(sys.argv[1]))))" "$l")
  configs=$(python3 -c "import math,sys; print(int(math.floor(float(sys.argv[1])*4*float(sys.argv[2]))))" "$strain" "$l")
  if [ ! -f "$dir/run.json" ]; then
    "$bin" deck --n "$n" --rate "$rate" --seed 11 --dt "$dt" --strain-discard "$sd" \
      --strain-between "$sb" --configs "$configs" --compression gzip --restart-every 40 \
      --out "$dir" > /dev/null
    cp "$steady/restart.lmp" "$dir/restart.lmp"
    log "branch N=$n dt=$dt: $configs frames 1/(4 Ly) apart from step $s0"
  fi
  log "branch N=$n dt=$dt start"
  # a run another process holds (an earlier call of this script) is left to it
  if nice -n 19 "$bin" run "$dir" > "$dir/run.out.$$" 2>&1; then
    log "branch N=$n dt=$dt: $(tail -1 "$dir/run.out.$$")"
  else
    log "branch N=$n dt=$dt not finished here: $(tail -1 "$dir/run.out.$$")"
  fi
}

# run branches JOBS at a time
branches() {
  local n=$1 strain=$2; shift 2
  for dt in "$@"; do
    branch "$n" "$dt" "$strain" &
    # at most JOBS at once: wait for whichever ends first
    while [ "$(jobs -rp | wc -l)" -ge "$jobs" ]; do wait -n || true; done
  done
  wait
}

for stage in "${stages[@]}"; do
  case "$stage" in
    # DTS overrides the timesteps of the branches
    n2048) steady 2048; branches 2048 2 ${DTS:-0.02 0.05 0.1 0.2} ;;
    n4096) steady 4096; branches 4096 1 ${DTS:-0.05 0.1 0.2} ;;
    analyze)
      for d in "$out"/N*/dt*; do
        [ -f "$d/DONE" ] || continue
        # one threshold: per_frame.csv then has one row per frame with its first spanning force
        [ -f "$d/analysis/per_frame.csv" ] || nice -n 19 "$analyze" "$d" --out "$d/analysis" \
          --thresholds 0.01 --per-frame --no-fit --no-critical --no-figures --no-cache > "$d/analysis.log" 2>&1
      done
      python3 scripts/slow_cost_study.py "$out" > "$out/REPORT.md"
      log "report: $out/REPORT.md" ;;
    *) echo "slow_cost_study: unknown stage $stage" >&2; exit 2 ;;
  esac
done

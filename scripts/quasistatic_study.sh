#!/usr/bin/env bash
# Issue 26 item A4: is a quasistatic (QS) producer cheaper per independent frame than
# MD at rate 1e-5, dt 0.2 (about 550 independent frames per CPU-hour at N = 2048,
# docs/slow-cost.md)? Measured on real LAMMPS runs; the numbers are in docs/slow-cost.md.
#
#   scripts/quasistatic_study.sh [OUT] [STAGE...]        (default OUT: bench/quasistatic)
#
# Stages (default: md md-more md-fast qs analyze; each skips what is finished):
#   md       in.shear at N = 2048, rate 1e-5, dt 0.2, seed 11: the steady state (strain 1,
#            the deck's discard; leaves restart.lmp there) and, resumed from it, MD_CONFIGS
#            (default 100) frames 1/Ly apart (the comparison MD)
#   md-more  MD_CONFIGS more MD frames from the end of md's sample
#   md-fast  the same deck at FAST_RATE (1e-4) and FAST_DT (0.05), its
#            own steady state and MD_CONFIGS frames: the rate trend of the observables
#   qs       lammps_inputs/in.quasistatic from that same steady state, one branch per
#            entry of QS_BRANCHES ("NAME:dgamma:ftol:min_style:configs[:end]", space separated;
#            ":end" starts from the end of md's sample instead of the steady state):
#            affine step dgamma, minimisation to max |F component| < ftol, frames 1/Ly apart
#   analyze  the analyzer's per_frame.csv of every run, then scripts/quasistatic_study.py
#            (cost, force evaluations, tau_int of f*, independent frames per CPU-hour,
#            observables against MD) into OUT/REPORT.md
# About 0.55 CPU-hour at N = 2048 in all (2026-12-25). The runs of docs/slow-cost.md made md's
# steady state and sample as one deck (configs 100, restart-every 200: the same plan), which
# the deck's resume makes the same frames as this stage's two.
# Every LAMMPS process runs under `nice -n 10`, one rank. Costs are CPU-seconds of the
# whole lmp process (getrusage via /usr/bin/time, user + sys), also the LAMMPS loop times.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
out=${1:-bench/quasistatic}
shift || true
stages=("$@")
[ ${#stages[@]} -gt 0 ] || stages=(md md-more md-fast qs analyze)
bin=${SHEARPERC:-target/release/shearperc}
analyze=${ANALYZE:-target/release/shearperc-analyze}
lmp=${LMP:-lmp}
n=${N:-2048}
md_configs=${MD_CONFIGS:-100}
# the branches of docs/slow-cost.md (2026-12-25)
branches=${QS_BRANCHES:-"cg_dg1e-3_f1e-5:1e-3:1e-5:cg:50 cg_dg3e-3_f1e-5:3e-3:1e-5:cg:50 \
cg_dg1e-4_f1e-5:1e-4:1e-5:cg:5 cg_dg1e-3_f1e-6:1e-3:1e-6:cg:5 fire_dg1e-3_f1e-5:1e-3:1e-5:fire:3 \
cg_dg1e-3_f1e-5_end:1e-3:1e-5:cg:100:end cg_dg3e-3_f1e-5_end:3e-3:1e-5:cg:100:end"}
mkdir -p "$out"
out=$(cd "$out" && pwd)

log() { echo "# $(date -u +%FT%TZ) $*" | tee -a "$out/study.log"; }

# the conservative part of gran/hooke (kn = 1): E = xi^2/2, F = xi for r < d_ij
table() {
  python3 - "$1" <<'EOF'
import sys
n = 2001
lines = []
for name, d in (("C11", 1.0), ("C12", 1.2), ("C22", 1.4)):
    lo = 0.3 * d
    lines.append(f"{name}\nN {n} R {lo!r} {d!r}\n")
    for i in range(n):
        r = lo + (d - lo) * i / (n - 1)
        xi = d - r
        lines.append(f"{i + 1} {r:.17g} {0.5 * xi * xi:.17g} {xi:.17g}")
    lines.append("")
open(sys.argv[1], "w").write("\n".join(lines) + "\n")
EOF
}

# `shearperc run DIR` under nice, its CPU and wall seconds in DIR/time.txt, between two
# log lines "NAME start[ NOTE]" and "NAME done"
timed_run() {
  local dir=$1 name=$2 note=${3:-}
  log "$name start${note:+ $note}"
  nice -n 10 /usr/bin/time -f "%U %S %e" -o "$dir/time.txt" "$bin" run "$dir" > "$dir/run.out" 2>&1
  log "$name done"
}

# an MD sample of MD_CONFIGS frames in DIR, resumed from FROM's restart.lmp: the deck with
# start-up strain DISCARD resumes at FROM's last step (its first frame)
md_resumed() {
  local dir=$1 from=$2 discard=$3 name=$4 note=${5:-}
  [ -f "$dir/DONE" ] && return 0
  if [ ! -f "$dir/run.json" ]; then
    "$bin" deck --n "$n" --rate 1e-5 --seed 11 --dt 0.2 --strain-discard "$discard" \
      --configs "$md_configs" --compression gzip --restart-every 1000 --out "$dir" > /dev/null
    cp "$from/restart.lmp" "$dir/restart.lmp"
  fi
  timed_run "$dir" "$name" "$note"
}

md() {
  local steady="$out/md/steady"
  if [ ! -f "$steady/DONE" ]; then
    [ -f "$steady/run.json" ] || "$bin" deck --n "$n" --rate 1e-5 --seed 11 --dt 0.2 \
      --strain-discard 1 --configs 1 --compression gzip --out "$steady" > /dev/null
    timed_run "$steady" "md steady"
  fi
  md_resumed "$out/md/sample" "$steady" 1 "md sample" "($md_configs frames)"
}

# a second MD sample of MD_CONFIGS frames, resumed from the end of the first (its first
# frame is the first sample's last): more frames for tau_int
md_more() {
  local first="$out/md/sample" dir="$out/md/sample2" s0 sd=
  [ -f "$dir/DONE" ] && return 0
  if [ ! -f "$dir/run.json" ]; then
    s0=$(python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['plan']['last_frame_step'])" "$first/run.json")
    sd=$(python3 -c "import sys; print('%.17g' % (int(sys.argv[1]) * 1e-5 * 0.2))" "$s0")
  fi
  md_resumed "$dir" "$first" "$sd" "md sample2"
}

# a faster MD for the rate trend of the observables (default rate 1e-4 at the campaign's
# dt 0.05): its own steady state (strain 1) and MD_CONFIGS frames in one deck
md_fast() {
  local rate=${FAST_RATE:-1e-4} dt=${FAST_DT:-0.05} dir
  dir="$out/md/rate$rate"
  [ -f "$dir/DONE" ] && return 0
  [ -f "$dir/run.json" ] || "$bin" deck --n "$n" --rate "$rate" --seed 11 --dt "$dt" \
    --strain-discard 1 --configs "$md_configs" --compression gzip --out "$dir" > /dev/null
  timed_run "$dir" "md rate $rate"
}

# run.json for the analyzer: strain = rate * dt * step with rate = dgamma, dt = 1
qs_run_json() {
  python3 - "$1" "$2" "$3" "$4" "$5" <<'EOF'
import json, math, sys, re
d, dgamma, ftol, style, configs = sys.argv[1], float(sys.argv[2]), float(sys.argv[3]), sys.argv[4], int(sys.argv[5])
md = json.load(open(d + "/../../md/steady/run.json"))
plan = open(d + "/log.lammps").read() if False else None
ly = md["box_ly"]
sb = round((1 / ly) / dgamma)
run = {k: md[k] for k in ("n_particles", "phi", "seed", "kn", "atom_columns", "radii", "box_lx", "box_ly", "columns")}
run.update({
    "rate": dgamma, "dt": 1.0, "gamma_n": 0.0, "configs": configs, "compression": "none",
    "quasistatic": {"dgamma": dgamma, "ftol_max_component": ftol, "min_style": style,
                    "steps_between": sb, "first_frame_step": sb, "last_frame_step": sb * configs},
    "files": {"atoms": "atoms.dump", "pairs": "pairs.dump", "log": "log.lammps", "done": "DONE"},
    "timestep_origin": "step k = k affine steps of dgamma from the MD steady state; strain = rate * dt * step",
})
json.dump(run, open(d + "/run.json", "w"), indent=2)
EOF
}

qs() {
  local spec name dgamma ftol style configs start dir restart
  for spec in $branches; do
    IFS=: read -r name dgamma ftol style configs start <<< "$spec"
    restart="$out/md/steady/restart.lmp"
    [ "${start:-}" = end ] && restart="$out/md/sample/restart.lmp"
    dir="$out/qs/$name"
    [ -f "$dir/DONE" ] && continue
    mkdir -p "$dir"
    cp "$restart" "$dir/restart.lmp"
    table "$dir/qs.table"
    rm -rf "$dir/frames" "$dir/log.lammps" "$dir/ASSEMBLED"
    qs_run_json "$dir" "$dgamma" "$ftol" "$style" "$configs"
    log "qs $name start: dgamma $dgamma ftol $ftol $style, $configs frames from $restart"
    (cd "$dir" && nice -n 10 /usr/bin/time -f "%U %S %e" -o time.txt "$lmp" -log none -screen none \
      -var dgamma "$dgamma" -var ftol "$ftol" -var min_style "$style" -var configs "$configs" \
      -in "$root/lammps_inputs/in.quasistatic" > lmp.out 2>&1)
    [ -f "$dir/ASSEMBLED" ] && touch "$dir/DONE"
    log "qs $name done: $(cat "$dir/time.txt" | tail -1) (user sys wall s)"
  done
}

analyze_all() {
  local d
  for d in "$out"/md/sample* "$out"/md/rate* "$out"/qs/*; do
    [ -f "$d/DONE" ] || continue
    [ -f "$d/analysis/per_frame.csv" ] || nice -n 10 "$analyze" "$d" --out "$d/analysis" \
      --thresholds 0.01 --per-frame --no-fit --no-critical --no-figures --no-cache --threads 1 -q \
      > "$d/analysis.log" 2>&1
  done
  python3 scripts/quasistatic_study.py "$out" > "$out/REPORT.md"
  log "report: $out/REPORT.md"
}

for stage in "${stages[@]}"; do
  case "$stage" in
    md) md ;;
    md-fast) md_fast ;;
    md-more) md_more ;;
    qs) qs ;;
    analyze) analyze_all ;;
    *) echo "quasistatic_study: unknown stage $stage" >&2; exit 2 ;;
  esac
done

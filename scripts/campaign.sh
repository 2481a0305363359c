#!/usr/bin/env bash
# The data campaign (issues 14-15): run a grid of LAMMPS runs locally, resumably, and turn
# each finished run into a small committed result under results/.../N*/rate*/r*/:
# analysis.partial.h5 (the per-run partial result that `shearperc-analyze` merges),
# run.json and in.lmp (enough to regenerate the dumps bit for bit with the same LAMMPS
# build and one rank), and log.lammps.gz (the measured cost and rank count). Dumps stay in runs/ and are never committed.
#
#   scripts/campaign.sh [--grid sweeps/rate-law.json] [--jobs K] [--commit] [--simulate-only]
#                       [--partials-only] [--delete-dumps] [--list]
#
# - A run whose analysis.partial.h5 is in results/ is skipped: a fresh clone continues
#   from what is committed. An interrupted run resumes from its restart file.
# - Order: the grid's phases in order; inside a phase realization by realization over all
#   its sizes, so an interruption leaves the most complete size sets.
# - Seeds: 1 + 2 * (POSIX cksum of the run name "N{n}/rate{rate}/r{rr}" mod 2^29), so a
#   run's seed does not depend on which other runs the grid lists.
# - LAMMPS runs under `nice`, so that builds and tests on the same machine keep their speed.
# - Three partials per run, one per threshold unit: analysis.partial.h5 (absolute force),
#   analysis-mean-force.partial.h5 (f / the frame's mean contact force) and
#   analysis-rank.partial.h5 (q, the fraction of the frame's contacts kept; a run
#   committed before it gets it from its dumps while they are here). Each rate's
#   grid is made once from its first finished run (a pilot: the median m and spread s of
#   the per-frame first spanning forces; points every s/30 within m +- 1.5 s, every s/3
#   out to m +- 6 s) and committed as results/.../rate*/thresholds-UNIT.txt, so every
#   run of that rate, on any machine, shares it.
# - --commit: git-commit each finished run's results directory at once (under a lock).
# - A phase's "dt" (default: the deck's, 0.05): the timestep (docs/slow-cost.md: 0.2 for
#   rates <= 1e-5). A phase's "rigidity": true adds the rigid clusters (`--rigidity`) to
#   its partials, and its thresholds then cover the rigid transition too (the pilot's
#   rigid first spanning forces, gridded the same way, joined to the connected grid).
# - A phase's "ranks" (default 1): MPI ranks of its runs (`shearperc run --ranks`). A run on
#   more than one rank waits for the running jobs and runs alone (docs/producer.md: 2 ranks
#   are 2.1-2.7x one rank at N >= 32768 on this machine).
# - --partials-only: make the partials of runs already simulated (DONE), simulate none.
# - --delete-dumps: once a run's partials are written (and committed, with --commit),
#   delete its dumps with `shearperc prune`, which first verifies that the partials hold
#   every frame of exactly those dumps. Default: keep them (~5 GB per N = 65536 run;
#   re-analyzing with new options needs them).
# - Progress: each run's frames against its plan with an ETA (`shearperc run`, one line a
#   minute in runs/.../r*.campaign.log), and after every run the whole campaign's ETA
#   (`shearperc check RUNS_ROOT --jobs K`: what is left at the speed measured here).
# - ANALYZE=path and SHEARPERC=path override the analyzer and the producer binaries (a
#   campaign that runs for hours beside development pins a copy of both).
set -euo pipefail
cd "$(dirname "$0")/.."

grid=sweeps/rate-law.json
jobs=1
commit=0
simulate_only=0
partials_only=0
list_only=0
delete_dumps=0
while [ $# -gt 0 ]; do
  case "$1" in
    --grid) grid="$2"; shift 2 ;;
    --grid=*) grid="${1#*=}"; shift ;;
    --jobs) jobs="$2"; shift 2 ;;
    --jobs=*) jobs="${1#*=}"; shift ;;
    --commit) commit=1; shift ;;
    --simulate-only) simulate_only=1; shift ;;
    --partials-only) partials_only=1; shift ;;
    --list) list_only=1; shift ;;
    --delete-dumps) delete_dumps=1; shift ;;
    -h|--help) sed -n '2,43p' "$0"; exit 0 ;;
    *) echo "campaign: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
[ -f "$grid" ] || { echo "campaign: no grid file $grid" >&2; exit 2; }

shearperc=${SHEARPERC:-target/release/shearperc}
analyze=${ANALYZE:-target/release/shearperc-analyze}
[ -x "$shearperc" ] && [ -x "$analyze" ] || { echo "campaign: build first (make build)" >&2; exit 2; }

# name n rate realization configs runs_dir results_dir, one line per run, in campaign order
expand() {
  python3 - "$grid" <<'PY'
import json, sys
g = json.load(open(sys.argv[1]))
def rust_e(x):
    # Rust's `{:e}` for the run directory names (1e-3, 4e-4, 2.5e-4)
    m, e = f"{x:.15e}".split("e")
    m = m.rstrip("0").rstrip(".")
    return f"{m}e{int(e)}"
seen = set()  # a phase may repeat an earlier one with more realizations
for phase in g["phases"]:
    for r in range(phase["realizations"]):
        for rate in phase["rates"]:
            for n in phase["n_particles"]:
                name = f"N{n}/rate{rust_e(rate)}/r{r:02d}"
                if name in seen:
                    continue
                seen.add(name)
                print(name, n, repr(rate), r, phase["configs"],
                      g["runs_root"] + "/" + name, g["results_root"] + "/" + name,
                      phase.get("ranks", 1), phase.get("dt", "default"),
                      1 if phase.get("rigidity", False) else 0)
PY
}

seed_of() { # POSIX cksum of the run name, folded into LAMMPS's positive 32-bit range
  local crc
  crc=$(printf '%s' "$1" | cksum | cut -d' ' -f1)
  echo $((1 + 2 * (crc % 536870912)))
}

supports_partial() { "$analyze" --help 2>/dev/null | grep -q -- '--partial'; }

units="force mean-force rank"
partial_name() { if [ "$1" = force ]; then echo analysis.partial.h5; else echo "analysis-$1.partial.h5"; fi; }

# The grid of one rate and unit: made from the pilot run (the first finished run of that
# rate) once, then read from the committed file.
grid_of() {
  local rate_dir=$1 unit=$2 pilot=$3 rigidity=${4:-0} file="$1/thresholds-$2.txt"
  mkdir -p "$rate_dir"
  # two runs of a new rate may finish together: one makes the grid, the other waits
  # for it and reads it (they used to write the same file at once)
  exec 8>"$rate_dir/.thresholds-$unit.lock"
  flock 8
  if [ ! -s "$file" ]; then
    local tmp
    tmp=$(mktemp -d)
    local rigid_flag=()
    [ "$rigidity" = 1 ] && rigid_flag=(--rigidity)
    "$analyze" "$pilot" --out "$tmp" --thresholds 1 --threshold-unit "$unit" --per-frame \
      "${rigid_flag[@]}" --no-critical --no-figures --no-fit --no-cache --quiet 2>/dev/null
    python3 - "$tmp/per_frame.csv" > "$tmp/grid.txt" <<'PY'
import csv, statistics, sys
rows = list(csv.DictReader(open(sys.argv[1])))
def steps(a, b, d):
    out, k = [], 0
    while a + k * d <= b * (1 + 1e-12):
        out.append(a + k * d); k += 1
    return out
def grid(column):
    f = sorted(float(r[column]) for r in rows if r.get(column))
    m, s = statistics.median(f), statistics.pstdev(f)
    return steps(m - 6 * s, m - 1.5 * s - s / 6, s / 3) + steps(m - 1.5 * s, m + 1.5 * s, s / 30) \
        + steps(m + 1.5 * s + s / 3, m + 6 * s, s / 3)
g = grid("first_spanning_force")
if rows and "rigid_first_spanning_force" in rows[0]:
    g += grid("rigid_first_spanning_force")
g = sorted(set(float("%.6g" % x) for x in g if x > 0))
print(",".join(repr(x) for x in g))
PY
    mv "$tmp/grid.txt" "$file"
    rm -rf "$tmp"
    echo "campaign: grid of $rate_dir ($unit) from the pilot $pilot: $(tr ',' '\n' < "$file" | wc -l) thresholds" >&2
  fi
  flock -u 8
  exec 8>&-
  cat "$file"
}

make_partials() {
  local name=$1 dir=$2 res=$3 rigidity=${4:-0}
  # results/<campaign>/rate<r>: one grid per rate, shared by every N
  local rate_dir
  rate_dir="${res%/N*/rate*/r*}/$(basename "$(dirname "$res")")"
  mkdir -p "$res"
  for unit in $units; do
    local p
    p="$res/$(partial_name "$unit")"
    [ -f "$p" ] && continue
    local rigid_flag=()
    [ "$rigidity" = 1 ] && rigid_flag=(--rigidity)
    "$analyze" "$dir" --partial "$p" --thresholds "$(grid_of "$rate_dir" "$unit" "$dir" "$rigidity")" \
      --threshold-unit "$unit" --critical-block-frames 50 "${rigid_flag[@]}" --quiet >/dev/null
  done
  cp "$dir/run.json" "$dir/in.lmp" "$res/"
  # LAMMPS' log (gzipped, ~20 kB): the measured cost ("Loop time of T on P procs") and
  # the rank count of every segment
  [ -f "$dir/log.lammps" ] && gzip -9c "$dir/log.lammps" > "$res/log.lammps.gz"
  if [ "$commit" = 1 ]; then
    (
      flock 9
      git add "$res" "$rate_dir"/thresholds-*.txt &&
        git commit -q -m "campaign: $name partial results (force, mean-force and rank units), run.json, in.lmp" -- "$res" "$rate_dir"
    ) 9>".git/campaign.lock"
  fi
  echo "campaign: $name: partials written to $res ($(du -sh "$res" | cut -f1))"
  if [ "$delete_dumps" = 1 ]; then
    "$shearperc" prune "$dir" --partials "$res" | sed "s|^|campaign: |"
  fi
}

all_partials() {
  local res=$1
  for unit in $units; do [ -f "$res/$(partial_name "$unit")" ] || return 1; done
}

# A run committed before one of the units was made (the rank unit, issue 27) gets the
# missing partials from its dumps, when they are still here; it is never re-simulated
# for them.
committed() {
  local name=$1 dir=$2 res=$3 rigidity=$4
  [ -f "$res/$(partial_name force)" ] || return 1
  all_partials "$res" && { echo "campaign: $name: partials committed, skipped"; return 0; }
  if [ -f "$dir/DONE" ] && supports_partial; then
    echo "campaign: $name: committed; the partials of the units it lacks, from its dumps"
    make_partials "$name" "$dir" "$res" "$rigidity"
  else
    echo "campaign: $name: committed without every unit's partial, and its dumps are gone; skipped"
  fi
  return 0
}

# The deck of a run still to simulate (kept if written before: a run resumes from it).
write_deck() {
  local name=$1 n=$2 rate=$3 configs=$4 dir=$5 dt=${6:-default}
  [ -f "$dir/run.json" ] && return 0
  local dt_flag=()
  [ "$dt" = default ] || dt_flag=(--dt "$dt")
  "$shearperc" deck --n "$n" --rate "$rate" --seed "$(seed_of "$name")" --configs "$configs" \
    "${dt_flag[@]}" --gzip --out "$dir" >/dev/null
}

# The whole campaign's ETA (`shearperc check`: atom-steps left at the speed LAMMPS
# measured on this campaign's finished runs, over --jobs).
eta() {
  { "$shearperc" check "$runs_root" --jobs "$jobs" 2>/dev/null || true; } | tail -1 | sed 's/^/campaign: /'
}

one_run() {
  local name=$1 n=$2 rate=$3 configs=$5 dir=$6 res=$7 ranks=${8:-1} dt=${9:-default} rigidity=${10:-0}
  committed "$name" "$dir" "$res" "$rigidity" && return 0
  if [ "$partials_only" = 1 ]; then
    [ -f "$dir/DONE" ] || return 0
  else
    write_deck "$name" "$n" "$rate" "$configs" "$dir" "$dt"
    local t0=$SECONDS
    nice -n 10 "$shearperc" run "$dir" --ranks "$ranks" > "$dir.campaign.log" 2>&1 || {
      echo "campaign: $name: LAMMPS failed, see $dir.campaign.log" >&2; return 1; }
    echo "campaign: $name: simulated ($((SECONDS - t0)) s wall this time)"
    [ "$simulate_only" = 1 ] && return 0
  fi
  if ! supports_partial; then
    echo "campaign: $name: this shearperc-analyze cannot write partials yet; dumps kept in $dir"
    return 0
  fi
  make_partials "$name" "$dir" "$res" "$rigidity"
  eta
}

if [ "$list_only" = 1 ]; then
  expand | while read -r name n rate r configs dir res ranks dt rigidity; do
    state=pending
    [ -f "$dir/DONE" ] && state=simulated
    [ -f "$res/$(partial_name force)" ] && state="committed (without every unit's partial)"
    all_partials "$res" && state=committed
    echo "$name seed=$(seed_of "$name") configs=$configs ranks=$ranks dt=$dt rigidity=$rigidity $state"
  done
  exit 0
fi

runs_root=$(python3 -c 'import json, sys; print(json.load(open(sys.argv[1]))["runs_root"])' "$grid")
# Every deck still to run is written first, so that `shearperc check` (the ETA after
# every run) sees the whole campaign, not only the runs begun.
if [ "$partials_only" = 0 ]; then
  while read -r name n rate r configs dir res ranks dt rigidity; do
    [ -f "$res/$(partial_name force)" ] || write_deck "$name" "$n" "$rate" "$configs" "$dir" "$dt"
  done < <(expand)
fi
eta

failed=0
running=0
while read -r line; do
  # shellcheck disable=SC2086
  set -- $line
  if all_partials "$7" || { [ -f "$7/$(partial_name force)" ] && [ ! -f "$6/DONE" ]; }; then
    committed "$1" "$6" "$7" "${10:-0}"
    continue
  fi
  if [ "${8:-1}" -gt 1 ]; then
    # a run on several ranks runs alone: MPI ranks that share a core with another job
    # spin in their polling loops and lose far more than the core's share
    while [ "$running" -gt 0 ]; do
      wait -n || failed=1
      running=$((running - 1))
    done
    # in the background and waited for, so that set -e holds inside it as for the others
    # shellcheck disable=SC2086
    one_run $line &
    wait "$!" || failed=1
    continue
  fi
  # shellcheck disable=SC2086
  one_run $line &
  running=$((running + 1))
  if [ "$running" -ge "$jobs" ]; then
    wait -n || failed=1
    running=$((running - 1))
  fi
done < <(expand)
while [ "$running" -gt 0 ]; do
  wait -n || failed=1
  running=$((running - 1))
done
exit "$failed"

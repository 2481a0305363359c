#!/usr/bin/env bash
# Speed of the generated deck at N = 2048, rate 1e-3 (the most frequent frames of the
# paper's grid: one every 380 steps): three decks with the same 20140 shear steps,
#   nodump: strain 1.007 discarded, 1 frame at the end;
#   plain:  strain 0.513 discarded, then 27 frames 1/Ly apart (atoms.dump, pairs.dump);
#   gzip:   the same with --compression gzip;
#   zstd:   the same with --compression zstd (LAMMPS' custom/zstd, local/zstd).
# DENSE=1: the cost of compression where it matters most, many frames in a short strain:
#   strain 0.1 discarded, then CONFIGS (default 300) frames 0.002 apart (40 steps), as
#   `make bench-data`; cases plain gzip zstd (CASES overrides the list of cases).
# Reports wall seconds of the whole lmp process, its CPU seconds (user + sys, with the
# gzip/cat children it waits for: less sensitive to a shared machine than wall time),
# the LAMMPS loop times of relaxation and shear, and shear atom-steps per CPU second
# (CPU time minus the relaxation loops). Usage: scripts/bench_producer.sh [OUTDIR] [REPEATS].
# Quote the load with the numbers: the machine may be shared.
set -euo pipefail
out=${1:-bench/producer}
repeats=${2:-3}
bin=${SHEARPERC:-target/release/shearperc}
mkdir -p "$out"
echo "# $(date -u +%FT%TZ) load: $(uptime | sed 's/.*average: //')"
echo "# case repeat wall_s cpu_s relax_loop_s shear_loop_s shear_atom_steps_per_cpu_s load1"
dense=${DENSE:-0}
configs=${CONFIGS:-300}
cases=${CASES:-$([ "$dense" = 1 ] && echo "plain gzip zstd" || echo "nodump plain gzip zstd")}
for rep in $(seq 1 "$repeats"); do
  for case in $cases; do
    dir="$out/$case"
    rm -rf "$dir"
    case $case in
      nodump) args=(--strain-discard 1.007 --configs 1) ;;
      plain) args=(--strain-discard 0.513 --configs 27) ;;
      gzip) args=(--strain-discard 0.513 --configs 27 --compression gzip) ;;
      zstd) args=(--strain-discard 0.513 --configs 27 --compression zstd) ;;
    esac
    if [ "$dense" = 1 ]; then
      args=(--strain-discard 0.1 --strain-between 0.002 --configs "$configs" --compression "${case/plain/none}")
    fi
    "$bin" deck --n 2048 --rate 1e-3 --seed 3 "${args[@]}" --out "$dir" > /dev/null
    (cd "$dir" && /usr/bin/time -f "%e %U %S" -o time.txt lmp -log none -in in.lmp > lmp.out)
    read -r wall user sys < "$dir/time.txt"
    awk -v c="$case" -v r="$rep" -v wall="$wall" -v cpu="$(echo "$user + $sys" | bc)" -v load="$(cut -d' ' -f1 /proc/loadavg)" '
      /^Loop time of/ {n++; if (n <= 2) relax += $4; else { shear += $4; steps += $9 } }
      END { printf "%s %s %.3f %.3f %.3f %.3f %.4g %s\n", c, r, wall, cpu, relax, shear, steps*2048/(cpu - relax), load }' \
      "$dir/log.lammps"
    [ "$dense" = 1 ] && echo "#   $case bytes: $(du -cb "$dir"/atoms.dump* "$dir"/pairs.dump* | tail -1 | cut -f1)"
  done
done
echo "# $(date -u +%FT%TZ) load: $(uptime | sed 's/.*average: //')"

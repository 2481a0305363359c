#!/usr/bin/env bash
# Speed of the shear deck (no dumps) by N, MPI ranks, launcher and neighbour/communication
# settings: the measurements behind the ranks the sweep picks (issue 15).
#
#   scripts/mpi_speed.sh [OUTDIR]            # env: SIZES="16384 32768 65536" CASES="..."
#
# Each case builds the deck at rate 1e-3 and runs it with a short relaxation (400 capped +
# 400 damped steps instead of 400 + 2000: the shear stage's speed does not depend on how
# well the packing relaxed) and 2000 shear steps (strain 0.1), no frames. It prints the
# shear stage's loop time, LAMMPS' "% CPU use", wall atom-steps/s (steps * N / loop time)
# and the speed-up against the 1-rank case of the same N. Cases:
#   serial        lmp, 1 rank (the reference)
#   mpirun2       mpirun --allow-run-as-root -np 2 lmp
#   srun2         srun --mpi=pmix -n 2 lmp (only when SLURM_CONF points at a live cluster)
#   skin0.2 / skin0.5   neighbor skin 0.2 or 0.5 d0 instead of 0.3, 1 rank
#   every2        neigh_modify every 2 check yes, 1 rank
#   newtonoff     newton off, 1 rank
#   sort100       atom_modify sort 100 0.0 (spatial sort every 100 steps instead of 1000)
#   commcut       comm_modify vel yes cutoff 3.0 with 2 ranks (a wider ghost shell)
#   pair1         two serial lmp of the same deck at once (what `--jobs 2` does): the speed
#                 of one of them; the machine's throughput is twice that
# The machine must be quiet: pause other jobs (kill -STOP) and quote the load.
set -euo pipefail
out=${1:-bench/mpi}
sizes=${SIZES:-16384 32768 65536}
cases=${CASES:-serial mpirun2 srun2 skin0.2 skin0.5 every2 newtonoff sort100 commcut}
bin=${SHEARPERC:-target/release/shearperc}
mkdir -p "$out"

# edit DIR CASE: the case's change to in.lmp (lines after `neigh_modify`)
edit() {
  local f="$1/in.lmp"
  case "$2" in
    skin0.2) sed -i 's/^neighbor        0.3 bin/neighbor        0.2 bin/' "$f" ;;
    skin0.5) sed -i 's/^neighbor        0.3 bin/neighbor        0.5 bin/' "$f" ;;
    every2) sed -i 's/^neigh_modify    delay 0 every 1 check yes/neigh_modify    delay 0 every 2 check yes/' "$f" ;;
    newtonoff) sed -i 's/^units           lj/units           lj\nnewton          off/' "$f" ;;
    sort100) sed -i 's/^atom_style      sphere.*/&\natom_modify     sort 100 0.0/' "$f" ;;
    commcut) sed -i 's/^comm_modify     vel yes/comm_modify     vel yes cutoff 3.0/' "$f" ;;
  esac
}

launch() { # CASE: the command line that starts lmp
  case "$1" in
    mpirun2|commcut) echo "mpirun --allow-run-as-root -np 2 lmp" ;;
    srun2) echo "srun --mpi=pmix -n 2 -c 1 lmp" ;;
    *) echo "lmp" ;;
  esac
}

echo "# N case ranks shear_steps loop_s cpu_pct wall_atom_steps_per_s speedup_vs_serial load1"
for n in $sizes; do
  ref=""
  for c in $cases; do
    if [ "$c" = srun2 ] && ! { [ -n "${SLURM_CONF:-}" ] && sinfo -h >/dev/null 2>&1; }; then
      echo "# N=$n srun2 skipped: no live SLURM (set SLURM_CONF)"; continue
    fi
    dir="$out/N$n-$c"
    rm -rf "$dir"
    "$bin" deck --n "$n" --rate 1e-3 --seed 3 --strain-discard 0.1 --configs 1 --out "$dir" > /dev/null
    edit "$dir" "$c"
    load=$(cut -d' ' -f1 /proc/loadavg)
    if [ "$c" = pair1 ]; then # a twin of the deck, run alongside
      rm -rf "$dir-twin" && cp -r "$dir" "$dir-twin"
      (cd "$dir-twin" && lmp -log none -var relax_damped_steps 400 -in in.lmp > lmp.out 2>&1) &
    fi
    # shellcheck disable=SC2046
    (cd "$dir" && $(launch "$c") -log none -var relax_damped_steps 400 -in in.lmp > lmp.out 2>&1)
    wait
    rm -rf "$dir-twin"
    ranks=$(grep -o 'on [0-9]* procs' "$dir/log.lammps" | head -1 | cut -d' ' -f2)
    line=$(awk '/^Loop time of/ {k++; t[k] = $4; s[k] = $9}
      /CPU use with/ {c[k] = $1 + 0}
      END { printf "%d %.3f %.0f", s[3], t[3], c[3] }' "$dir/log.lammps")
    read -r steps loop cpu <<< "$line"
    speed=$(awk -v s="$steps" -v n="$n" -v t="$loop" 'BEGIN { printf "%.4g", s * n / t }')
    [ "$c" = serial ] && ref=$speed
    up=$(awk -v a="$speed" -v b="${ref:-0}" 'BEGIN { if (b > 0) printf "%.2f", a / b; else print "-" }')
    echo "$n $c $ranks $steps $loop $cpu $speed $up $load"
    rm -f "$dir"/*.dump* "$dir"/restart*
  done
done

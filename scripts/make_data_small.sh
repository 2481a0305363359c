#!/usr/bin/env bash
# Regenerate data_small/: three real runs of the generated deck, gzipped, with their
# run.json and log.lammps (about 3.5 MB in all). Takes a few minutes on one core.
set -euo pipefail
cd "$(dirname "$0")/.."
bin=target/release/shearperc
out=data_small
mkdir -p "$out"
make_run() { # name n rate configs seed
  local dir="$out/$1"
  rm -rf "$dir"
  "$bin" deck --n "$2" --rate "$3" --configs "$4" --seed "$5" --gzip --out "$dir"
  "$bin" run "$dir"
  rm -f "$dir/restart.lmp" "$dir/lmp.out" "$dir/lock"   # only for resuming and running
}
make_run N256_rate1e-3 256 1e-3 50 11
make_run N512_rate1e-3 512 1e-3 50 13
make_run N256_rate1e-4 256 1e-4 30 17
du -sh "$out"/*

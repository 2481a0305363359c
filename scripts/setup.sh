#!/usr/bin/env bash
# Set up a Debian 12 machine for shearperc, idempotently:
#   - LAMMPS (Debian's `lammps`: lmp), MPI (openmpi-bin), HDF5 headers and pkg-config
#     (for the hdf5 crate), installed with apt only when something is missing;
#   - the Rust build (cargo build --release);
#   - a Python venv, target/py, with networkx (the network-export test) and what the
#     Python module needs to be built and tested (numpy, maturin, pytest, xarray):
#     `make python` builds the module into it (scripts/python_module.sh).
# Rust itself (>= 1.85) must already be installed (rustup); Debian's rustc is too old.
set -euo pipefail
cd "$(dirname "$0")/.."
# --lammps current: also the current stable LAMMPS from the Python package index
# (lammps 2025.7.22.4 with the mpich wheel its lmp is linked against) in the venv
# target/venv-lammps, when missing; `shearperc run --lmp target/venv-lammps/bin/lmp`
lammps_current=0
for arg in "$@"; do
  case "$arg" in
    --lammps=current|current) lammps_current=1 ;;
    --lammps) ;;
    *) echo "setup: unknown argument $arg (expected --lammps current)" >&2; exit 2 ;;
  esac
done

missing=()
command -v lmp >/dev/null 2>&1 || missing+=(lammps)
command -v mpirun >/dev/null 2>&1 || missing+=(openmpi-bin)
command -v pkg-config >/dev/null 2>&1 || missing+=(pkg-config)
if ! command -v pkg-config >/dev/null 2>&1 || ! pkg-config --exists hdf5 2>/dev/null; then
  dpkg -s libhdf5-dev >/dev/null 2>&1 || missing+=(libhdf5-dev)
fi
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  sudo=""
  [ "$(id -u)" -ne 0 ] && sudo="sudo"
  $sudo apt-get update
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y lammps libhdf5-dev pkg-config openmpi-bin
else
  echo "setup: lammps, openmpi-bin, pkg-config, libhdf5-dev already present"
fi
echo "setup: $(lmp -h | grep -m1 'Massively Parallel Simulator' | sed 's/.*Simulator - //') ($(command -v lmp))"

if ! command -v cargo >/dev/null 2>&1; then
  echo "setup: cargo not found: install Rust >= 1.85 with rustup (https://rustup.rs), then rerun" >&2
  exit 1
fi
cargo build --release
# A venv of the project's (target/py): networkx for the test that reads `shearperc
# network`'s GraphML with it (tests/network_export.rs); numpy, maturin, pytest and
# xarray (with pandas) to build and test the Python module (tests/python_module.rs)
if ! target/py/bin/python -c "import networkx, numpy, maturin, pytest, xarray" >/dev/null 2>&1; then
  echo "setup: installing networkx, numpy, maturin, pytest, xarray into target/py"
  [ -x target/py/bin/python ] || python3 -m venv target/py
  target/py/bin/pip install -q networkx numpy "maturin>=1.5,<2" pytest xarray
fi
if [ "$lammps_current" = 1 ] && ! target/venv-lammps/bin/lmp -h >/dev/null 2>&1; then
  echo "setup: installing the current stable LAMMPS into target/venv-lammps"
  python3 -m venv target/venv-lammps
  target/venv-lammps/bin/pip install -q lammps==2025.7.22.4.0 mpich
fi
echo "setup: done"

#!/usr/bin/env bash
# Build the Python module (python/: pyo3, one abi3 wheel for CPython >= 3.9) with maturin
# into target/wheels/ and install it into the project's venv target/py (which
# scripts/setup.sh makes, with numpy, maturin, pytest, networkx and xarray).
# `make python` runs this; then: target/py/bin/python -c "import shearperc".
# Any other venv: pip install target/wheels/shearperc-*.whl
set -euo pipefail
cd "$(dirname "$0")/.."
py=target/py/bin/python
if ! "$py" -c "import maturin, numpy" >/dev/null 2>&1; then
  echo "python_module: target/py lacks maturin or numpy; run scripts/setup.sh first" >&2
  exit 1
fi
# linux (not manylinux): the wheel links the system's libhdf5, so it is for this machine
# and its like, not for PyPI.
target/py/bin/maturin build --quiet --release -m python/Cargo.toml -i "$py" \
  --compatibility linux --out target/wheels
wheel=$(ls -t target/wheels/shearperc-*.whl | head -1)
target/py/bin/pip install --quiet --force-reinstall --no-deps "$wheel"
echo "python_module: installed $wheel into target/py"

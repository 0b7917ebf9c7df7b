#!/usr/bin/env bash
# CI for the Python package (asmc-py, issue 13): a virtual environment with pinned maturin,
# pytest, numpy and dask[distributed]; the package installed from the repository with one pip
# command (maturin builds the abi3 wheel in release mode, sharing the workspace's target dir
# and Cargo.lock). .ci/run then runs the Python tests with pytest from this environment
# ($CARGO_TARGET_DIR/ci-python-venv).
set -euo pipefail
cd "$(dirname "$0")/.."
export CARGO_TERM_COLOR=never
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$PWD/target}"
command -v python3 >/dev/null || { echo "python3 not found: install Python >= 3.9 with venv and pip"; exit 1; }

venv="$CARGO_TARGET_DIR/ci-python-venv"
echo "== python: venv $venv"
python3 -m venv "$venv"
export PATH="$venv/bin:$PATH"  # the maturin build backend runs the `maturin` executable
"$venv/bin/python" -m pip install --quiet --disable-pip-version-check \
  "maturin==1.16.0" "pytest==9.2.0" "numpy==2.4.6" "dask[distributed]==2026.11.0"

echo "== python: the programs the tests compare with"
cargo build --release --quiet --example formation --example table1

echo "== python: pip install ./asmc-py"
started=$(date +%s)
"$venv/bin/python" -m pip install --quiet --disable-pip-version-check --no-build-isolation ./asmc-py
echo "asmc-py built and installed in $(( $(date +%s) - started )) s"

#!/usr/bin/env bash
# Times the same closed loop in python-control, plain numpy + scipy, ce150's Python simulate and
# the Rust CLI (benches/compare.py). Not part of the test command: it takes about a minute.
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-python3}
venv=.venv-bench
[ -x "$venv/bin/python" ] || "$PY" -m venv "$venv"
"$venv/bin/pip" install --quiet --upgrade pip
[ -x .venv/bin/maturin ] || { "$PY" -m venv .venv; .venv/bin/pip install --quiet "maturin>=1.5,<2"; }
.venv/bin/maturin build --release --quiet --out target/wheels
"$venv/bin/pip" install --quiet --force-reinstall "$(ls target/wheels/ce150-*.whl)" control scipy
cargo build --quiet --release -p ce150-sim
CE150_SIM_BIN="$PWD/target/release/ce150-sim" "$venv/bin/python" benches/compare.py

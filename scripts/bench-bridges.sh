#!/usr/bin/env bash
# Times the Python bridges (benches/control_gym.py): python-control's input_output_response on
# the Rust step against the same plant in Python, and a Gymnasium step. Not part of the test
# command: it takes about a minute.
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-python3}
venv=.venv-bench
[ -x "$venv/bin/python" ] || "$PY" -m venv "$venv"
"$venv/bin/pip" install --quiet --upgrade pip
[ -x .venv/bin/maturin ] || { "$PY" -m venv .venv; .venv/bin/pip install --quiet "maturin>=1.5,<2"; }
.venv/bin/maturin build --release --quiet --out target/wheels
"$venv/bin/pip" install --quiet --force-reinstall "$(ls target/wheels/ce150-*.whl)[control,gym]"
"$venv/bin/python" benches/control_gym.py

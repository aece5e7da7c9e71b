#!/usr/bin/env bash
# Builds the abi3 wheel with maturin, installs it into a fresh virtual environment and runs the
# stub check and pytest there. Everything comes from PyPI into venvs inside the repository
# (ignored by git), nothing from the machine's own site-packages.
set -euo pipefail
cd "$(dirname "$0")/.."

PY=${PYTHON:-python3}
BUILD_VENV=.venv
TEST_VENV=.venv-test

if [ ! -x "$BUILD_VENV/bin/maturin" ]; then
    "$PY" -m venv "$BUILD_VENV"
    "$BUILD_VENV/bin/pip" install --quiet --upgrade pip
    "$BUILD_VENV/bin/pip" install --quiet "maturin>=1.5,<2"
fi

echo "== wheel"
rm -rf target/wheels
"$BUILD_VENV/bin/maturin" build --release --quiet --out target/wheels
wheel=$(ls target/wheels/ce150-*.whl)

echo "== fresh venv: install $wheel"
rm -rf "$TEST_VENV"
"$PY" -m venv "$TEST_VENV"
"$TEST_VENV/bin/pip" install --quiet --upgrade pip
"$TEST_VENV/bin/pip" install --quiet "$wheel[test]"

# The CLI the Python results are compared against.
cargo build --release --quiet -p ce150-sim
export CE150_SIM_BIN="$PWD/target/release/ce150-sim"

echo "== stubtest"
"$TEST_VENV/bin/python" -m mypy.stubtest ce150._native --allowlist python/stubtest-allowlist.txt

echo "== ruff and mypy --strict"
bash scripts/check-python-lint.sh "$TEST_VENV"

echo "== pytest"
# Run from outside the source tree so `import ce150` is the installed wheel.
(cd python/tests && "../../$TEST_VENV/bin/python" -m pytest -q -p no:cacheprovider .)

echo "== soak, 10 simulated minutes (the 24-hour run: python scripts/soak.py)"
"$TEST_VENV/bin/python" scripts/soak.py --hours 0.16667 --period 120 --check

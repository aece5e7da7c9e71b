#!/usr/bin/env bash
# Lints the Python package with the tools the `test` extra installs: ruff (rules and format, as
# configured in pyproject.toml) on python/ce150 and python/tests, and mypy --strict on
# python/ce150 (numpy's own type information comes from the venv's numpy).
#
# Usage: scripts/check-python-lint.sh [VENV]   (a path relative to the repository root or
# absolute; default .venv-test, the one scripts/test-python.sh makes). Exits non-zero on any
# finding.
set -euo pipefail
cd "$(dirname "$0")/.."

VENV=${1:-.venv-test}
for tool in ruff mypy; do
    if [ ! -x "$VENV/bin/$tool" ]; then
        echo "check-python-lint: no $tool in $VENV (install the package with its [test] extra)" >&2
        exit 2
    fi
done

status=0
echo "== ruff check"
"$VENV/bin/ruff" check python/ce150 python/tests || status=1
echo "== ruff format --check"
"$VENV/bin/ruff" format --check python/ce150 python/tests || status=1
echo "== mypy --strict"
"$VENV/bin/mypy" --strict python/ce150 || status=1
exit $status

#!/usr/bin/env bash
# The whole test suite, from a fresh machine (Python 3.11 + pip + a C compiler):
# sets up .venv, installs ivpc with its dev tools, runs the C solver tests (plain and under
# ASan/UBSan), ruff, mypy and pytest. This is the README's test command; .ci/run calls it.
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-python3}
if [ ! -x .venv/bin/python ]; then
  "$PY" -m venv .venv
fi
.venv/bin/python -m pip install -q --upgrade pip
.venv/bin/python -m pip install -q -e '.[dev]'
if [ -f solver_c/Makefile ]; then
  make -C solver_c test
fi
.venv/bin/ruff check ivpc tests benchmarks
.venv/bin/mypy
.venv/bin/python -m pytest "$@"

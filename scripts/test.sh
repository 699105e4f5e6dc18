#!/usr/bin/env bash
# The whole test suite, from a fresh machine (Python 3.11 + pip + a C compiler):
# sets up .venv, installs ivpc with its dev tools, runs the C solver tests (plain and under
# ASan/UBSan), ruff, mypy, the import contracts (import-linter), the dependency check (deptry)
# and pytest. This is the README's test command; .ci/run calls it.
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-python3}
if [ ! -x .venv/bin/python ]; then
  "$PY" -m venv .venv
fi
.venv/bin/python -m pip install -q --upgrade pip -c constraints.txt
# constraints.txt: the exact versions this suite was run green with (scripts/lock.sh makes it).
.venv/bin/python -m pip install -q -e '.[dev]' -c constraints.txt
# Graphviz's `dot` renders `ivpc modes` / `ivpc graph` SVG and PNG; rsvg-convert proves the SVG is
# valid. Installed only where we may (apt-get as root); elsewhere the tests needing them skip.
if { ! command -v dot >/dev/null || ! command -v rsvg-convert >/dev/null; } \
  && command -v apt-get >/dev/null && [ "$(id -u)" = 0 ]; then
  apt-get install -y -q graphviz librsvg2-bin >/dev/null \
    || { apt-get update -q >/dev/null && apt-get install -y -q graphviz librsvg2-bin >/dev/null; } \
    || echo "note: could not install graphviz/librsvg2-bin; the SVG/PNG tests will skip" >&2
fi
# Debian's Chromium runs the browser tests of `ivpc view` (tests/view), driven headless by the
# playwright package with executable_path=/usr/bin/chromium (Playwright's own browser download is
# never used). Installed only where we may; elsewhere those tests skip and say why.
if ! command -v chromium >/dev/null && command -v apt-get >/dev/null && [ "$(id -u)" = 0 ]; then
  apt-get install -y -q chromium >/dev/null \
    || { apt-get update -q >/dev/null && apt-get install -y -q chromium >/dev/null; } \
    || echo "note: could not install chromium; the browser tests of ivpc view will skip" >&2
fi
if [ -f solver_c/Makefile ]; then
  make -C solver_c test
fi
# The VS Code extension (editors/vscode): strict TypeScript build and its activation tests, with the
# machine's node/npm (npm ci installs the versions of its package-lock.json). Skipped without npm.
if command -v npm >/dev/null; then
  if (cd editors/vscode && npm ci --no-audit --no-fund --loglevel=error >/dev/null); then
    (cd editors/vscode && npm run --silent lint && npm test --silent 2>&1 | grep -E '^# (tests|pass|fail)')
  else
    echo "note: npm ci failed (no registry?); the VS Code extension was not built" >&2
  fi
fi
.venv/bin/ruff check ivpc tests benchmarks
.venv/bin/mypy
# The layering of docs/architecture.md ([tool.importlinter] in pyproject.toml).
contracts=$(.venv/bin/lint-imports --no-cache 2>&1) || { echo "$contracts"; exit 1; }
# Declared dependencies equal to imported ones ([tool.deptry]): ivpc/ and benchmarks/ against the
# runtime dependencies, then tests/ against everything declared (its own helper modules are local).
.venv/bin/deptry .
.venv/bin/deptry tests --exclude '\.venv|\.git' --ignore DEP002,DEP004 --known-first-party ivpc \
  $(find tests -name '*.py' -exec basename {} .py \; | sort -u | sed 's/^/--known-first-party /')
.venv/bin/python -m pytest --hypothesis-profile=seeded "$@"

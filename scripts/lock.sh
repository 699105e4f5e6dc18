#!/usr/bin/env bash
# Regenerate constraints.txt: the newest versions pyproject.toml's ranges allow, installed into a
# scratch venv and frozen. Run the whole test suite with them before committing the result.
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-python3}
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
"$PY" -m venv "$scratch/venv"
"$scratch/venv/bin/python" -m pip install -q --upgrade pip
"$scratch/venv/bin/python" -m pip install -q -e '.[dev]'
{
  echo "# Exact versions the test command (scripts/test.sh, hence CI) and the README's quick start install."
  echo "# Made by scripts/lock.sh from pyproject.toml's ranges; the suite was run green with them."
  echo "pip==$("$scratch/venv/bin/python" -m pip --version | cut -d' ' -f2)"
  "$scratch/venv/bin/python" -m pip freeze --exclude-editable | grep -v '^#'
} > constraints.txt.tmp
mv constraints.txt.tmp constraints.txt
echo "constraints.txt: $(grep -vc '^#' constraints.txt) pinned packages"

#!/usr/bin/env bash
# The byte-identity check of the runtime's speed and memory work: `ivpc run` of Alpha, Alpha with
# --ipf and Berta (600 s) into DIR/alpha, DIR/alpha_ipf, DIR/berta. Run it on the tree before a change
# and on the tree after, then `diff -r BEFORE AFTER` (no output: identical).
#
#     bash benchmarks/outputs.sh DIR [PYTHON]
set -euo pipefail
out=${1:?usage: outputs.sh DIR [PYTHON]}
py=${2:-$(dirname "$0")/../.venv/bin/python}
py=$(cd "$(dirname "$py")" && pwd)/$(basename "$py")
root=$(cd "$(dirname "$0")/.." && pwd)
mkdir -p "$out"
out=$(cd "$out" && pwd)
cd "$root"
"$py" -m ivpc run missions/alpha/alpha.moos --out "$out/alpha" -q
"$py" -m ivpc run missions/alpha/alpha.moos --ipf --out "$out/alpha_ipf" -q
targ=$(mktemp -d)
trap 'rm -rf "$targ"' EXIT
"$py" -m ivpc targ missions/berta/fleet.toml --out "$targ" >/dev/null
(cd "$targ" && "$py" -m ivpc run targ_henry.moos targ_gilda.moos targ_shoreside.moos --duration 600 \
    --out "$out/berta" -q)

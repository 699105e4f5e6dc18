"""Measure expansion + parse over ../shared/corpus and the start-up time of `ivpc --help`.

Prints files per second, the median and p95 time per file (nsplug expansion when the file needs
it, then the .moos/.bhv parse through the source map), the time of the first file (grammar
construction included), and the median wall time of `ivpc --help` in a fresh process.
Targets (docs/parse.md): median under 20 ms per file, `ivpc --help` under 300 ms.

Usage: .venv/bin/python benchmarks/parse.py [--repeat N] [CORPUS_DIR]
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def corpus_files(root: Path) -> list[Path]:
    return sorted(p for p in root.rglob("*") if p.suffix in (".moos", ".bhv") and "nsplug-expected" not in p.parts)


def percentile(values: list[float], q: float) -> float:
    ordered = sorted(values)
    index = min(int(round(q * (len(ordered) - 1))), len(ordered) - 1)
    return ordered[index]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("corpus", nargs="?", default=str(ROOT.parent / "shared" / "corpus"))
    ap.add_argument("--repeat", type=int, default=3, help="passes over the corpus (the best time per file is kept)")
    args = ap.parse_args()
    root = Path(args.corpus)
    files = corpus_files(root)
    if not files:
        print(f"no .moos/.bhv files under {root}", file=sys.stderr)
        return 2

    t0 = time.perf_counter()
    from ivpc.grammar.load import load_file

    import_ms = (time.perf_counter() - t0) * 1000
    t0 = time.perf_counter()
    load_file(str(files[0]))
    first_ms = (time.perf_counter() - t0) * 1000

    best: dict[Path, float] = {}
    total_start = time.perf_counter()
    for _ in range(args.repeat):
        for path in files:
            t = time.perf_counter()
            load_file(str(path))
            elapsed = time.perf_counter() - t
            best[path] = min(best.get(path, elapsed), elapsed)
    total = time.perf_counter() - total_start
    per_file = [v * 1000 for v in best.values()]
    slowest = max(best, key=lambda p: best[p])

    help_ms: list[float] = []
    for _ in range(5):
        t = time.perf_counter()
        subprocess.run([sys.executable, "-m", "ivpc", "--help"], capture_output=True, check=False)
        help_ms.append((time.perf_counter() - t) * 1000)

    print(f"files:               {len(files)} ({args.repeat} passes)")
    print(f"import ivpc.grammar: {import_ms:.1f} ms")
    print(f"first file:          {first_ms:.1f} ms (grammar construction included)")
    print(f"files per second:    {len(files) * args.repeat / total:.1f}")
    print(f"median per file:     {statistics.median(per_file):.2f} ms (target < 20 ms)")
    print(f"p95 per file:        {percentile(per_file, 0.95):.2f} ms")
    print(f"slowest file:        {best[slowest] * 1000:.2f} ms ({slowest.relative_to(root)})")
    print(f"ivpc --help:         {statistics.median(help_ms):.1f} ms median of 5 (target < 300 ms)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

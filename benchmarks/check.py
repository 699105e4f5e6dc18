"""Time `ivpc check` over ../shared/corpus: total, and p50/p95 per file, for the parse + schema +
structural rules and for the semantic (Z3) pass separately; and `ivpc check --help` start-up.

Usage: .venv/bin/python benchmarks/check.py [CORPUS_DIR]
Targets (issues 3 and 4): p95 under 100 ms per file without the semantic pass, p95 of the
semantic pass under 200 ms per file with the per-query Z3 limit never reached (M090 count and the
slowest single query are printed), `ivpc check --help` under 300 ms.
"""

from __future__ import annotations

import os
import statistics
import subprocess
import sys
import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import ivpc.checker.smt.decide as smt_decide
from ivpc.checker.engine import CheckOptions, check_paths, clear_load_cache
from ivpc.checker.targets import collect_targets

ROOT = Path(__file__).resolve().parent.parent
REPEAT = 3


def _percentile(values: list[float], q: float) -> float:
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, int(round(q * (len(ordered) - 1))))]


def _time_each(targets: list[Path], semantic: bool, repeat: int) -> tuple[list[float], int]:
    """Seconds per file, the best of `repeat` passes over the corpus (noise only ever adds time;
    Z3's timing also depends on what the process solved before), and how many M090 (solver gave
    up) findings the last pass had."""
    best = [float("inf")] * len(targets)
    gave_up = 0
    for _ in range(repeat):
        gave_up = 0
        for i, t in enumerate(targets):
            clear_load_cache()  # each file as a fresh `ivpc check FILE` would see it
            start = time.perf_counter()
            result = check_paths([str(t)], CheckOptions(semantic=semantic))
            best[i] = min(best[i], time.perf_counter() - start)
            gave_up += sum(1 for d in result.diagnostics if d.code == "M090")
    return best, gave_up


def _timed_queries() -> list[float]:
    """Wrap the checker's one solver choke point to record each query's seconds."""
    durations: list[float] = []
    original = smt_decide._check_scoped

    def timed(
        solver: Any, formulas: Sequence[Any], rlimit: int, tracked: Mapping[str, Any] | None = None
    ) -> smt_decide.Answer:
        start = time.perf_counter()
        try:
            return original(solver, formulas, rlimit, tracked)
        finally:
            durations.append(time.perf_counter() - start)

    smt_decide._check_scoped = timed
    return durations


def main() -> None:
    corpus = Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT.parent / "shared" / "corpus"
    if not corpus.is_dir():
        sys.exit(f"benchmarks/check.py: {corpus} not found (pass the corpus folder)")
    targets = collect_targets([str(corpus)])
    check_paths([str(targets[0])], CheckOptions())  # warm imports (lark grammars, z3)
    base, _ = _time_each(targets, semantic=False, repeat=REPEAT)
    queries = _timed_queries()
    full, gave_up = _time_each(targets, semantic=True, repeat=REPEAT)
    semantic = [max(f - b, 0.0) for f, b in zip(full, base, strict=True)]
    print(f"files checked: {len(targets)} (entry points; their includes and behavior files with them); "
          f"per file the best of {REPEAT} passes")
    for label, times in (("parse+schema+structural", base), ("semantic pass (Z3)", semantic), ("total", full)):
        ms = [t * 1000 for t in times]
        print(
            f"{label:<26} total {sum(times):7.2f} s   p50 {statistics.median(ms):7.1f} ms   "
            f"p95 {_percentile(ms, 0.95):7.1f} ms   max {max(ms):7.1f} ms"
        )
    limit = smt_decide.SolverConfig()
    print(
        f"Z3 queries                 {len(queries) // REPEAT} a pass, slowest {max(queries, default=0) * 1000:.1f} ms "
        f"(per-query rlimit {limit.rlimit:,}, wall-clock guard {limit.timeout_ms} ms); solver gave up (M090): {gave_up}"
    )
    help_ms = _median_run([sys.executable, "-m", "ivpc", "check", "--help"])
    bare_ms = _median_run([sys.executable, "-c", "pass"])
    print(
        f"ivpc check --help          median {help_ms:7.1f} ms over 7 runs "
        f"(bare python start-up {bare_ms:.1f} ms, so ivpc adds {help_ms - bare_ms:.1f} ms; "
        f"ratio {help_ms / bare_ms:.1f}x)"
    )


def _median_run(command: list[str]) -> float:
    runs = []
    for _ in range(7):
        start = time.perf_counter()
        subprocess.run(command, capture_output=True, check=True, env={**os.environ})
        runs.append(time.perf_counter() - start)
    return statistics.median(runs) * 1000


if __name__ == "__main__":
    main()

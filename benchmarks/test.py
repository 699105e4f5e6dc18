"""Graded missions per minute of `ivpc test missions/` with one job and with every core, and the
scaling ratio. Prints measured numbers; asserts nothing (but says when a grade was not the expected
one).

    .venv/bin/python benchmarks/test.py [--repeat N] [PATH ...]

Each measurement runs every case found under PATH (default: the repository's missions/) through
`ivpc.commands.test.run_cases`, as `ivpc test -j N` does; the best of N repeats is kept.
"""

from __future__ import annotations

import argparse
import os
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

from ivpc.commands.test import Case, CaseResult, discover, run_cases  # noqa: E402


def _measure(cases: list[Case], jobs: int, repeat: int) -> tuple[float, list[CaseResult]]:
    best = float("inf")
    results: list[CaseResult] = []
    for _ in range(repeat):
        start = time.perf_counter()
        results = run_cases(cases, jobs, None, 3600.0)
        best = min(best, time.perf_counter() - start)
    return best, results


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("paths", nargs="*", default=[os.path.join(ROOT, "missions")])
    parser.add_argument("--repeat", type=int, default=1)
    args = parser.parse_args()
    cases = discover(args.paths)
    if isinstance(cases, str) or not cases:
        print(cases or "no self-grading mission found", file=sys.stderr)
        return 2
    cores = os.cpu_count() or 1
    mission_time = 0.0
    print(f"{len(cases)} cases under {' '.join(os.path.relpath(p) for p in args.paths)}; {cores} cores")
    per_minute: dict[int, float] = {}
    for jobs in sorted({1, cores}):
        wall, results = _measure(cases, jobs, args.repeat)
        per_minute[jobs] = len(cases) / wall * 60.0
        mission_time = sum(r.mission_time for r in results)
        wrong = [r.case.label for r in results if not r.ok]
        note = f"; NOT AS EXPECTED: {', '.join(wrong)}" if wrong else ""
        print(f"-j {jobs}: {wall:.1f} s wall, {per_minute[jobs]:.1f} graded missions per minute, "
              f"{mission_time / wall:.0f} s of mission time per wall second{note}")
    if cores > 1:
        print(f"scaling, {cores} cores vs 1: {per_minute[cores] / per_minute[1]:.2f}x")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

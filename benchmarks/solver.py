"""Solver speed on ../shared/ivp-problems: ours, a numpy brute force, and upstream's recorded time.

    .venv/bin/python benchmarks/solver.py [--reps N] [--numpy-reps N] [--only TEXT] [--method auto|bnb|dense]

For every problem: our solve time is the median of N solves timed in C around `ivp_solve` (the
problem is parsed and packed once, before timing; the time includes everything the solver does
from the packed arrays: validation, planning, weighting, cell tables and search). The numpy brute
force paints every piece onto the full grid and takes the argmax (pre-built arrays, best of a
few runs). `upstream_us` is the real IvP solver's median time recorded in solutions.jsonl on this
machine class. Prints, per set and k, the medians and the ratios upstream/ours and numpy/ours.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from collections import defaultdict
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from ivpc.runtime.ipf import read_ipp  # noqa: E402
from ivpc.runtime.ivpfunction import IvPFunction  # noqa: E402
from ivpc.runtime.solver import Method, Solver  # noqa: E402

PROBLEMS = ROOT.parent / "shared" / "ivp-problems"


def numpy_brute_force(shape: tuple[int, ...], functions: list[IvPFunction]) -> tuple[float, int]:
    """Dense evaluation with numpy: per function, every piece written into its box."""
    axes = [np.arange(n, dtype=np.float64) for n in shape]
    total = np.zeros(shape)
    for f in functions:
        values = np.full(shape, -np.inf)
        coef = f.coef * f.pwt
        for p in range(f.pieces):
            box = tuple(slice(int(f.lo[p, d]), int(f.hi[p, d]) + 1) for d in range(len(shape)))
            v: npt.NDArray[np.float64] = np.full(tuple(s.stop - s.start for s in box), coef[p, -1])
            for d, s in enumerate(box):
                reshape = [1] * len(shape)
                reshape[d] = s.stop - s.start
                v = v + coef[p, d] * axes[d][s].reshape(reshape)
            np.maximum(values[box], v, out=values[box])
        total += values
    at = int(np.argmax(total))
    return float(total.ravel()[at]), at


def dump(records: list[dict[str, Any]], folder: Path) -> int:
    """Each problem as text for solver_c/tests/run_problems.c (after addOF; weights separate)."""
    folder.mkdir(parents=True, exist_ok=True)
    for record in records:
        read = read_ipp(PROBLEMS / record["file"])
        assert read.problem is not None, record["file"]
        solver = Solver(read.problem.domain, read.problem.functions)
        lines = [f"{read.problem.domain.size} {len(solver.functions)} "
                 + " ".join(str(v.points) for v in read.problem.domain.vars)]
        for f in solver.functions:
            lines.append(f"{f.pieces} {f.pwt!r}")
            coef = f.coef if f.degree == 1 else np.concatenate([np.zeros_like(f.coef[:, :-1]), f.coef[:, -1:]], axis=1)
            for p in range(f.pieces):
                lines.append(" ".join([*(str(int(x)) for x in f.lo[p]), *(str(int(x)) for x in f.hi[p]),
                                       *(repr(float(x)) for x in coef[p])]))
        expected = [record["best_value"]]
        if record.get("strtod_parse_changes_best"):
            expected.append(record["strtod_best_value"])
        lines.append(f"{len(expected)} " + " ".join(repr(float(x)) for x in expected))
        lines.append(f"{int(bool(record['unique']))} " + " ".join(str(i) for i in record["argmax_index"]))
        (folder / (record["file"].removesuffix(".ipp") + ".txt")).write_text("\n".join(lines) + "\n")
    print(f"wrote {len(records)} problem(s) to {folder}")
    return 0


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--reps", type=int, default=21, help="solves per problem (median taken)")
    parser.add_argument("--numpy-reps", type=int, default=2, help="numpy runs per problem (best taken); 0 = skip")
    parser.add_argument("--only", default="", help="only problems whose file name contains this")
    parser.add_argument("--method", default="auto", choices=("auto", "bnb", "dense"))
    parser.add_argument("--dump", metavar="DIR", help="write each problem, packed, for solver_c's run_problems and stop")
    args = parser.parse_args()
    if not (PROBLEMS / "solutions.jsonl").exists():
        print(f"no problems at {PROBLEMS}", file=sys.stderr)
        return 2
    records = [json.loads(line) for line in open(PROBLEMS / "solutions.jsonl")]
    records = [r for r in records if args.only in r["file"]]
    groups: dict[tuple[str, int], list[tuple[float, float, float, float, float]]] = defaultdict(list)
    slower: list[tuple[str, float, float]] = []
    wrong = 0
    method: Method = args.method
    if args.dump:
        return dump(records, Path(args.dump))
    for record in records:
        read = read_ipp(PROBLEMS / record["file"])
        assert read.problem is not None, record["file"]
        solver = Solver(read.problem.domain, read.problem.functions)
        solver.solve(method=method)  # warm the workspace and caches
        result = solver.solve(method=method, reps=args.reps)
        ours = statistics.median(result.times_ns) / 1000.0
        # a helm iteration seeds with the previous decision; an unchanged optimum is the best case
        seeded = statistics.median(solver.solve(result.index or None, method=method, reps=args.reps).times_ns) / 1000.0
        tolerance = 1e-9 * max(1.0, abs(record["best_value"]))
        if abs(result.value - record["best_value"]) > tolerance and not (
            record.get("strtod_parse_changes_best") and abs(result.value - record["strtod_best_value"]) <= tolerance
        ):
            wrong += 1
        brute = float("nan")
        if args.numpy_reps > 0:
            shape = tuple(v.points for v in read.problem.domain.vars)
            times = []
            for _ in range(args.numpy_reps):
                t0 = time.perf_counter()
                numpy_brute_force(shape, solver.functions)
                times.append((time.perf_counter() - t0) * 1e6)
            brute = min(times)
        groups[(record["set"], record["k_or_dim"])].append(
            (ours, brute, record["upstream_us"], seeded, record.get("numpy_brute_us", float("nan")))
        )
        if ours > record["upstream_us"]:
            slower.append((record["file"], ours, record["upstream_us"]))

    label = {"helm2d": "2-D helm", "helm3d": "3-D helm", "random": "random (k_or_dim = dim)"}
    print("medians per set; numpy = our numpy brute force here, numpy rec = the one recorded in solutions.jsonl;")
    print("seeded = ours with the optimum as seed (a helm iteration whose decision did not change)\n")
    print(f"{'set':<24} {'k':>3} {'n':>3} {'ours us':>9} {'seeded us':>9} {'numpy us':>10} {'numpy rec':>10} "
          f"{'upstream us':>12} {'up/ours':>8} {'numpy/ours':>10}")
    for (name, k), rows in sorted(groups.items()):
        ours = statistics.median(r[0] for r in rows)
        brute = statistics.median(r[1] for r in rows)
        upstream = statistics.median(r[2] for r in rows)
        seeded = statistics.median(r[3] for r in rows)
        recorded = statistics.median(r[4] for r in rows)
        print(f"{label.get(name, name):<24} {k:>3} {len(rows):>3} {ours:>9.2f} {seeded:>9.2f} {brute:>10.1f} "
              f"{recorded:>10.1f} {upstream:>12.1f} {upstream / ours:>7.1f}x {brute / ours:>9.1f}x")
    print(f"\n{len(records) - wrong}/{len(records)} optimal; {len(slower)} problem(s) slower than upstream's median"
          + (":" if slower else ""))
    for file, ours, upstream in slower[:20]:
        print(f"  {file}: {ours:.2f} us vs {upstream:.2f} us")
    return 0 if wrong == 0 else 1


if __name__ == "__main__":
    sys.exit(main())

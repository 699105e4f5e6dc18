"""`ivpc solve FILE.ipp [--json]`: solve an IvP problem file with the C solver.

Prints the optimum (values and grid indices), its weighted value, the pieces of each function
and the solve time (measured in C around the solve call, parsing excluded). `--json` prints one
object with `best_value`, `argmax_index`, `argmax_value`, `pieces`, `solve_us`, ... (the fields
shared/tools/ivp-problems reads).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
from typing import TYPE_CHECKING

from ivpc.cli import EXIT_INPUT_ERRORS, EXIT_OK, EXIT_USAGE
from ivpc.commands._options import parse_args

if TYPE_CHECKING:
    from ivpc.diagnostics import Diagnostic


def _parse_seed(text: str) -> list[int]:
    try:
        return [int(part) for part in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"'{text}' is not a comma-separated list of grid indices") from None


def run(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(prog="ivpc solve", description="Solve an IvP problem file (.ipp).")
    parser.add_argument("file", help="the .ipp problem file")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument("--method", choices=("auto", "bnb", "dense"), default="auto",
                        help="branch and bound, dense evaluation, or let the solver choose (default)")
    parser.add_argument("--seed", type=_parse_seed, default=None, metavar="I,J,..",
                        help="grid indices of a starting point (e.g. the previous decision)")
    parser.add_argument("--reps", type=int, default=1, help="solve this many times and report the median time")
    parser.add_argument("--exact-numbers", action="store_true",
                        help="read coefficients correctly rounded instead of the way the helm's decoder does")
    outcome = parse_args(parser, argv)
    if isinstance(outcome, int):
        return outcome
    args = outcome
    if args.reps < 1:
        print("ivpc solve: --reps must be at least 1", file=sys.stderr)
        return EXIT_USAGE
    if not os.path.isfile(args.file):
        print(f"ivpc solve: cannot read '{args.file}': no such file", file=sys.stderr)
        return EXIT_USAGE

    from ivpc.diagnostics import has_errors
    from ivpc.runtime.ipf import read_ipp
    from ivpc.runtime.solver import Solver

    read = read_ipp(args.file, exact_numbers=args.exact_numbers)
    if read.problem is None or has_errors(read.diagnostics):
        _report_diagnostics(read.diagnostics, as_json=args.json, file=args.file)
        return EXIT_INPUT_ERRORS
    problem = read.problem
    try:
        solver = Solver(problem.domain, problem.functions)
    except ValueError as exc:  # functions not over the problem grid: parse_ipp reports R803 first
        print(f"ivpc solve: {exc}", file=sys.stderr)
        return EXIT_INPUT_ERRORS
    if args.seed is not None:
        if len(args.seed) != problem.domain.size or not all(
            0 <= i < v.points for i, v in zip(args.seed, problem.domain.vars, strict=False)
        ):
            print(f"ivpc solve: --seed needs {problem.domain.size} grid indices inside the domain", file=sys.stderr)
            return EXIT_USAGE
    try:
        result = solver.solve(args.seed, method=args.method, reps=args.reps)
    except ValueError as exc:  # the C solver refused the problem (e.g. more than 16 variables)
        print(f"ivpc solve: {exc}", file=sys.stderr)
        return EXIT_INPUT_ERRORS
    solve_us = statistics.median(result.times_ns) / 1000.0
    pieces = [f.pieces for f in problem.functions]
    used = solver.pieces_per_function
    if args.json:
        out: dict[str, object] = {
            "file": args.file,
            "found": result.found,
            "best_value": result.value if result.found else None,
            "argmax_index": list(result.index) if result.found else None,
            "argmax_value": list(result.point) if result.found else None,
            "argmax": result.as_dict(problem.domain) if result.found else None,
            "domain": [{"name": v.name, "low": v.low, "high": v.high, "points": v.points} for v in problem.domain.vars],
            "pieces": pieces,
            "functions_solved": len(used),
            "solve_us": solve_us,
            "method": result.method,
            "nodes": result.nodes,
            "leaves": result.leaves,
            "cells": result.cells,
            "cells_searched": result.cells_searched,
            "diagnostics": [d.model_dump(mode="json") for d in read.diagnostics],
        }
        print(json.dumps(out))
        return EXIT_OK
    _report_diagnostics(read.diagnostics, as_json=False, file=args.file)
    names = ", ".join(f"{v.name}[{v.points}]" for v in problem.domain.vars)
    print(f"problem:  {args.file}: {len(pieces)} function(s) over {names}")
    if result.found:
        point = "  ".join(f"{v.name}={x:g}" for v, x in zip(problem.domain.vars, result.point, strict=True))
        print(f"optimum:  {point}   (index {', '.join(str(i) for i in result.index)})")
        print(f"value:    {result.value:.10g}")
    elif not used:
        print("optimum:  none: the problem has no function with a positive priority weight")
    else:
        print("optimum:  none: no grid point is covered by every function")
    dropped = len(pieces) - len(used)
    note = f" ({dropped} with priority weight <= 0 dropped)" if dropped else ""
    print(f"pieces:   {', '.join(str(n) for n in pieces)} (total {sum(pieces)}){note}")
    cells = f", {result.cells_searched}/{result.cells} cells" if result.method == "bnb" else ""
    reps = f", median of {args.reps}" if args.reps > 1 else ""
    print(f"solve:    {solve_us:.1f} us ({result.method}, {result.nodes} nodes, {result.leaves} leaves{cells}{reps})")
    return EXIT_OK


def _report_diagnostics(found: list[Diagnostic], *, as_json: bool, file: str) -> None:
    if as_json:
        print(json.dumps({"file": file, "found": False, "diagnostics": [d.model_dump(mode="json") for d in found]}))
        return
    if not found:
        return
    from ivpc.report import make_console, print_diagnostics

    print_diagnostics(make_console(sys.stderr), found)

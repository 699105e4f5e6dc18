"""Every problem in ../shared/ivp-problems: our optimum equals the upstream solver's recorded one."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest
from conftest import shared_path

from ivpc.runtime.ipf import read_ipp
from ivpc.runtime.solver import Solver


def _close(a: float, b: float) -> bool:
    return abs(a - b) <= 1e-9 * max(1.0, abs(b))


def _solutions() -> tuple[Path, list[dict[str, Any]]]:
    folder = shared_path("ivp-problems")
    with open(folder / "solutions.jsonl") as f:
        return folder, [json.loads(line) for line in f if line.strip()]


def test_every_shared_problem_reaches_the_recorded_optimum() -> None:
    folder, solutions = _solutions()
    assert solutions, "solutions.jsonl is empty"
    mismatches = []
    for record in solutions:
        read = read_ipp(folder / record["file"])
        assert read.problem is not None, (record["file"], [str(d) for d in read.diagnostics])
        solver = Solver(read.problem.domain, read.problem.functions)
        for method in ("auto", "bnb") if record["n_points"] > 200_000 else ("auto", "bnb", "dense"):
            result = solver.solve(method=method)  # type: ignore[arg-type]
            ok = result.found and (
                _close(result.value, record["best_value"])
                or (record.get("strtod_parse_changes_best") and _close(result.value, record["strtod_best_value"]))
            )
            if ok and record["unique"] and list(result.index) != record["argmax_index"]:
                ok = False
            if not ok:
                mismatches.append((record["file"], method, result.value, result.index, record["best_value"],
                                   record["argmax_index"]))
    assert not mismatches, mismatches[:5]


def test_exact_number_parsing_reaches_the_strtod_optimum() -> None:
    folder, solutions = _solutions()
    changed = [r for r in solutions if r.get("strtod_parse_changes_best")]
    if not changed:
        pytest.skip("no problem in the set is sensitive to the number parser")
    for record in changed:
        exact = read_ipp(folder / record["file"], exact_numbers=True).problem
        helm = read_ipp(folder / record["file"]).problem
        assert exact is not None and helm is not None
        exact_value = Solver(exact.domain, exact.functions).solve().value
        helm_value = Solver(helm.domain, helm.functions).solve().value
        assert _close(exact_value, record["strtod_best_value"])
        assert _close(helm_value, record["best_value"])


def test_solve_command_json_on_a_shared_problem() -> None:
    folder, solutions = _solutions()
    record = next(r for r in solutions if r["unique"] and r["k"] == 5)
    p = subprocess.run(
        [sys.executable, "-m", "ivpc", "solve", "--json", str(folder / record["file"])],
        capture_output=True, text=True, check=False,
    )
    assert p.returncode == 0, p.stderr
    out = json.loads(p.stdout)
    assert _close(out["best_value"], record["best_value"])
    assert out["argmax_index"] == record["argmax_index"]
    assert out["pieces"] and sum(out["pieces"]) == record["pieces_total"]
    assert out["solve_us"] > 0


def test_solve_command_text_output(tmp_path: Path) -> None:
    problem = tmp_path / "two.ipp"
    problem.write_text(
        "# worked example 2 (shared/notes/ipf-format.md 5.2)\n"
        "domain = x,-5,5,11:y,0,2.5,6\n"
        "ipf = H,0,,2,3,1,12.5,D,x;-5;5;11:y;0;2.5;6,G,3,1,F,0,4,0,5,1.5,-0.25,12.,5,10,0,2,-2.1235,0,40.,"
        "X4,10,3,5,0.0000,3.,-7.5\n"
        "ipf = H,5,plane,2,1,1,100,D,x;-5;5;11:y;0;2.5;6,G,10,5,F,0,10,0,5,-1.,2.,5.\n"
    )
    p = subprocess.run([sys.executable, "-m", "ivpc", "solve", str(problem)], capture_output=True, text=True,
                       check=False)
    assert p.returncode == 0, p.stderr
    assert "x=-5  y=2.5" in p.stdout and "1634.375" in p.stdout
    assert "pieces:   3, 1 (total 4)" in p.stdout


def test_solve_command_reports_bad_lines_with_their_location(tmp_path: Path) -> None:
    problem = tmp_path / "bad.ipp"
    problem.write_text("domain = x,0,9,10\nipf = H,0,,1,2,1,100,D,x;0;9;10,G,9,F,0,9,0,1.\n")
    p = subprocess.run([sys.executable, "-m", "ivpc", "solve", str(problem)], capture_output=True, text=True,
                       check=False)
    assert p.returncode == 1
    assert f"{problem}:2:1" in p.stderr and "R801" in p.stderr
    missing = subprocess.run([sys.executable, "-m", "ivpc", "solve", str(tmp_path / "nope.ipp")],
                             capture_output=True, text=True, check=False)
    assert missing.returncode == 2 and "Traceback" not in missing.stderr

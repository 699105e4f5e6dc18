"""Requirements (STL robustness with rtamt) and `--search falsify`, on two vehicles whose tracks
cross closer than 2 m only when abe's heading is within about a degree and a half of 90
(tests/data/sweep): random sampling with the budget misses the band, the cross-entropy search
finds it, and its counterexample replays under `ivpc run` with the same robustness, to the digit."""

from __future__ import annotations

import csv
import json
import math
import shlex
from pathlib import Path

import pytest

from ivpc.cli import main
from ivpc.runtime.moosdb import Message
from ivpc.runtime.runner import CommunityRecord, RunResult
from ivpc.sweep.requirements import Requirement, check_formula, parse_require, robustness, signal_names

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT / "tests" / "data" / "sweep"
MISSION = [str(DATA / "abe.moos"), str(DATA / "ben.moos")]
SEARCH = ["--vary", "abe/hdg.heading=uniform(0,360)", "--duration", "65", "--poke", "0:MOOS_MANUAL_OVERRIDE=false",
          "--require", "safe=always (min_range >= 2)", "--search", "falsify", "--budget", "24", "--batch", "8",
          "--seed", "1", "-j", "2", "--quiet"]


def _rows(path: Path) -> list[dict[str, str]]:
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def _vehicle(name: str, xs: list[float]) -> CommunityRecord:
    record = CommunityRecord(name, has_helm=True, has_trajectory=True)
    record.trajectory = [(float(t), x, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, "") for t, x in enumerate(xs)]
    return record


def test_robustness_of_range_and_variable_signals() -> None:
    a = _vehicle("a", [0.0] * 5)
    b = _vehicle("b", [10.0, 8.0, 4.0, 6.0, 9.0])  # 4 m apart at t=2
    a.messages = [Message("MISSION", "pending", "app", 0.0, "a"), Message("DONE", "false", "app", 0.0, "a"),
                  Message("DONE", "true", "app", 3.0, "a"), Message("SPEED", 1.5, "app", 0.5, "a")]
    result = RunResult(4.0, "duration", False, [a, b], [])
    assert robustness(result, Requirement("r", "always (min_range >= 3)")) == (1.0, "")
    assert robustness(result, Requirement("r", "always (range_a_b >= 5)")) == (-1.0, "")
    # rtamt's `==` has robustness -|x - y|: 0 when it holds (satisfied), negative when it never does
    assert robustness(result, Requirement("r", "eventually[0,4] (DONE == 1)")) == (0.0, "")
    assert robustness(result, Requirement("r", "eventually[0,2] (DONE == 1)")) == (-1.0, "")
    assert robustness(result, Requirement("r", "always (a__SPEED <= 2)")) == (0.5, "")
    value, why = robustness(result, Requirement("r", "always (NOPE > 1)"))
    assert math.isnan(value) and "no signal `NOPE`" in why


def test_requirement_text() -> None:
    assert parse_require("safe=always (x >= 10)", 1) == ("safe", "always (x >= 10)")
    assert parse_require("always (x >= 10)", 3) == ("r3", "always (x >= 10)")
    assert signal_names("eventually[0,600] (MISSION == 1) and always (min_range >= 10)") == ["MISSION", "min_range"]
    assert check_formula("always (x >= ") is not None and check_formula("always (x >= 1)") is None


def test_random_sampling_misses_the_unsafe_band_and_the_cross_entropy_search_finds_it(tmp_path: Path) -> None:
    assert main(["sweep", *MISSION, *SEARCH, "--method", "random", "--no-plots", "--out", str(tmp_path / "random")]) == 0
    random_rows = _rows(tmp_path / "random" / "results.csv")
    assert len(random_rows) == 24 and all(r["status"] == "ok" for r in random_rows)
    assert all(r["satisfied"] == "1.0" for r in random_rows)
    assert not (tmp_path / "random" / "counterexamples").exists()

    out = tmp_path / "ce"
    assert main(["sweep", *MISSION, *SEARCH, "--method", "ce", "--out", str(out)]) == 0
    rows = _rows(out / "results.csv")
    assert len(rows) == 24
    violations = [r for r in rows if r["satisfied"] == "0.0"]
    assert violations, [r["abe/hdg.heading"] for r in rows]
    assert all(abs(float(r["abe/hdg.heading"]) - 90) < 3 for r in violations)
    assert (out / "plots" / "tracks.png").stat().st_size > 0 and (out / "plots" / "robustness.png").exists()

    # the worst counterexample replays under ivpc run with the same robustness, to the last digit
    worst = min(violations, key=lambda r: float(r["req:safe"]))
    folder = out / "counterexamples" / f"run_{worst['run']}"
    facts = json.loads((folder / "counterexample.json").read_text())
    assert facts["robustness"]["safe"] == float(worst["req:safe"]) and facts["seed"] == int(worst["seed"])
    command = facts["command"]
    assert command[:3] == ["ivpc", "run", "plan.json"] and shlex.join(command) in (folder / "reproduce.sh").read_text()
    args = [str(folder / "plan.json") if a == "plan.json" else str(folder / "run") if a == "run" else a
            for a in command[2:]]
    import contextlib
    import io

    printed = io.StringIO()
    with contextlib.redirect_stdout(printed):
        assert main(["run", *args, "--quiet"]) == 0
    assert f"requirement safe: robustness {worst['req:safe']} (violated)" in printed.getvalue()


@pytest.mark.parametrize("method", ["anneal", "tpe", "cmaes"])
def test_every_search_method_spends_its_budget_and_records_each_run(tmp_path: Path, method: str) -> None:
    if method != "anneal":
        pytest.importorskip("optuna", reason="the optuna extra is not installed")
    args = [a if a != "24" else "6" for a in SEARCH]
    assert main(["sweep", *MISSION, *args, "--batch", "3", "--method", method, "--duration", "20", "-j", "1", "--no-plots",
                 "--out", str(tmp_path / method)]) == 0
    rows = _rows(tmp_path / method / "results.csv")
    assert [int(r["run"]) for r in rows] == list(range(6)) and all(r["req:safe"] for r in rows)
    assert len({r["abe/hdg.heading"] for r in rows}) == 6


def test_a_search_needs_a_requirement_and_no_macro(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["sweep", *MISSION, "--vary", "abe/hdg.heading=uniform(0,360)", "--search", "falsify"]) == 1
    assert "needs a requirement" in capsys.readouterr().err
    assert main(["sweep", *MISSION, "--vary", "-D:X=1,2", "--require", "always (min_range > 1)",
                 "--search", "falsify"]) == 1
    assert "a macro cannot be searched" in capsys.readouterr().err
    assert main(["sweep", *MISSION, "--vary", "abe/hdg.heading=1", "--require", "always (min_range >"]) == 1
    assert "does not parse" in capsys.readouterr().err

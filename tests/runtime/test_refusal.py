"""`ivpc run` refuses exactly what real MOOS-IvP refuses at launch (and what the runtime cannot run),
and `ivpc compile` refuses exactly what `ivpc run` refuses, with the same diagnostics. Everything
else runs, and the run shows what the check predicted. Each case is a small mission of our own,
modelled on a distribution mission the real helm drives (scripts/dist_missions.py)."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from ivpc.cli import main

MOOS = """ServerHost = localhost
ServerPort = 9000
Community  = alpha
LatOrigin  = 43.825300
LongOrigin = -70.330400

ProcessConfig = ANTLER
{
  Run = MOOSDB        @ NewConsole = false
  Run = uSimMarine    @ NewConsole = false
  Run = pMarinePID    @ NewConsole = false
  Run = pHelmIvP      @ NewConsole = false
  Run = pNodeReporter @ NewConsole = false
}

ProcessConfig = uSimMarine
{
  AppTick   = 4
  START_POS = 0,0
  PREFIX    = NAV
}

ProcessConfig = pMarinePID
{
  AppTick       = 20
  DEPTH_CONTROL = false
  YAW_PID_KP    = 1.2
  YAW_PID_KD    = 0.0
  YAW_PID_KI    = 0.3
  YAW_PID_INTEGRAL_LIMIT = 0.07
  SPEED_PID_KP  = 1.0
  SPEED_PID_KD  = 0.0
  SPEED_PID_KI  = 0.0
  SPEED_PID_INTEGRAL_LIMIT = 0.07
  MAXRUDDER     = 100
  MAXTHRUST     = 100
  SPEED_FACTOR  = 20
}

ProcessConfig = pHelmIvP
{
  AppTick   = 4
  behaviors = m.bhv
  domain    = course:0:359:360
  domain    = speed:0:4:21
}

ProcessConfig = pNodeReporter
{
  AppTick       = 2
  CommsTick     = {commstick}
  platform_type = kayak
}
"""

BHV_HEAD = "initialize DEPLOY = true\ninitialize RETURN = false\ninitialize MOOS_MANUAL_OVERRIDE = false\n"


def _mission(tmp_path: Path, bhv: str, commstick: str = "4") -> Path:
    (tmp_path / "m.bhv").write_text(BHV_HEAD + bhv)
    moos = tmp_path / "m.moos"
    moos.write_text(MOOS.replace("{commstick}", commstick))
    return moos


def _run(moos: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str], seconds: str = "30") -> tuple[int, str]:
    code = main(["run", str(moos), "--duration", seconds, "--no-plot", "--out", str(tmp_path / "out")])
    captured = capsys.readouterr()
    return code, captured.out + captured.err


def _compile(moos: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> tuple[int, str]:
    code = main(["compile", str(moos), "-o", str(tmp_path / "plan.json")])
    return code, capsys.readouterr().err


def _diagnostic_lines(text: str) -> list[str]:
    return sorted(line for line in text.splitlines() if re.search(r": (error|warning|info): .*\[[A-Z]\d{3}\]$", line))


WAYPOINT = """
Behavior = BHV_Waypoint
{{
  name      = survey
  condition = DEPLOY = true
  speed     = 2
  {line}
}}
"""


def test_a_kind_the_runtime_lacks_is_refused_by_compile_and_run_alike(tmp_path: Path,
                                                                       capsys: pytest.CaptureFixture[str]) -> None:
    # BHV_RubberBand is a behavior of today's helm (check: info S002) that ivpc's runtime does not have.
    moos = _mission(tmp_path, WAYPOINT.format(line="points = 0,0:20,0")
                    + "\nBehavior = BHV_RubberBand\n{\n  name = band\n  condition = DEPLOY = true\n}\n")
    compiled, compile_text = _compile(moos, tmp_path, capsys)
    ran, run_text = _run(moos, tmp_path, capsys)
    assert (compiled, ran) == (1, 1)
    assert not (tmp_path / "plan.json").exists() and not (tmp_path / "out").exists()
    assert "[R001]" in run_text
    assert _diagnostic_lines(compile_text) == _diagnostic_lines(run_text)


def test_compile_and_run_refuse_a_helm_malconfig_with_the_same_diagnostic(tmp_path: Path,
                                                                          capsys: pytest.CaptureFixture[str]) -> None:
    # Today's helm refuses `point = 10,-20,heading=90` (a heading after a plain x,y).
    moos = _mission(tmp_path, WAYPOINT.format(line="point = 10,-20,heading=90"))
    compiled, compile_text = _compile(moos, tmp_path, capsys)
    ran, run_text = _run(moos, tmp_path, capsys)
    assert (compiled, ran) == (1, 1)
    assert "m.bhv:10:" in run_text and "[S019]" in run_text  # the true line of the point
    assert _diagnostic_lines(compile_text) == _diagnostic_lines(run_text)


@pytest.mark.parametrize("line", ["point = x=20,y=0,heading=180", "point = x=20, y=0, hdg=90"])
def test_a_point_with_a_heading_runs(tmp_path: Path, capsys: pytest.CaptureFixture[str], line: str) -> None:
    # ufld_convoy's `point = $(START_POS)` with START_POS = x=..,y=..,heading=..: the helm ignores the heading.
    moos = _mission(tmp_path, WAYPOINT.format(line=line))
    ran, text = _run(moos, tmp_path, capsys)
    assert ran == 0, text
    vehicle = json.loads((tmp_path / "out" / "summary.json").read_text())["vehicles"]["alpha"]
    # It went to (20,0) and the waypoint completed there.
    assert vehicle["final"]["x"] > 15 and abs(vehicle["final"]["y"]) < 5, vehicle["final"]
    assert [c["to"] for c in vehicle["behavior_states"]] == ["active", "removed"]


def test_an_oval_loiter_runs_and_a_malformed_oval_is_refused(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    # m3_casar's `polygon = oval: x=..,y=..,rad=..,len=..,ang=..`.
    loiter = ("\nBehavior = BHV_Loiter\n{{\n  name = loiter\n  condition = DEPLOY = true\n  speed = 2\n"
              "  polygon = oval: x=0,y=-40, rad=15, {length}, ang=64\n}}\n")
    moos = _mission(tmp_path, loiter.format(length="len=80"))
    ran, text = _run(moos, tmp_path, capsys)
    assert ran == 0, text
    final = json.loads((tmp_path / "out" / "summary.json").read_text())["vehicles"]["alpha"]["final"]
    assert final["speed"] > 1  # loitering, not all-stopped
    moos = _mission(tmp_path, loiter.format(length="len=20"))  # shorter than two radii: no polygon
    ran, text = _run(moos, tmp_path, capsys)
    assert ran == 1 and "[S021]" in text


def test_an_empty_comms_tick_runs(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    # m4_dingo's pNodeReporter has `CommsTick =`: MOOS drops the line (P008) and the app runs.
    moos = _mission(tmp_path, WAYPOINT.format(line="points = 0,0:20,0"), commstick="")
    ran, text = _run(moos, tmp_path, capsys)
    assert ran == 0 and "[P008]" in text and "[S010]" not in text


def test_a_reachable_all_stop_runs_and_the_summary_shows_it(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    # Like m7_golf: a speed-only behavior runs while nothing decides course. The real helm launches,
    # posts IVPHELM_ALLSTOP = MissingDecVars:course and the vehicle does not move.
    bhv = ("\nBehavior = BHV_ConstantSpeed\n{\n  name = const_speed\n  condition = DEPLOY = true\n  speed = 1\n"
           "  duration = no-time-limit\n}\n" + WAYPOINT.format(line="points = 0,0:20,0").replace(
               "DEPLOY = true", "RETURN = true"))
    moos = _mission(tmp_path, bhv)
    # A warning (docs/check.md#severities): the helm runs it, and RETURN may still be poked true,
    # when survey decides course; M105 is an error only where no behavior can ever decide it.
    assert main(["check", str(moos)]) == 0
    assert re.search(r"warning: when DEPLOY = true, .*'const_speed' runs .*\[M105\]", capsys.readouterr().out)
    compiled, _ = _compile(moos, tmp_path, capsys)
    ran, text = _run(moos, tmp_path, capsys)
    assert (compiled, ran) == (0, 0), text
    assert "MissingDecVars:course" in text  # the all-stop M105 predicted, in the summary
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert any(a["reason"] == "MissingDecVars:course" for a in summary["vehicles"]["alpha"]["allstops"])

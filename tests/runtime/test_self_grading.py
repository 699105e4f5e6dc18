"""Missions that grade themselves: the grade in `ivpc run` (summary, summary.json, --expect, the
report file, uMayFinish's stop) and `ivpc test` over the self-grading suite in missions/graded."""

from __future__ import annotations

import json
import shutil
import xml.etree.ElementTree as ElementTree
from pathlib import Path

import pytest

from ivpc.cli import main
from ivpc.commands.test import Case, discover, run_case
from ivpc.runtime.evaluation import run_evaluation
from ivpc.runtime.runner import RunOptions, run_missions

ROOT = Path(__file__).resolve().parents[2]
GRADED = ROOT / "missions" / "graded"
WAYPOINT = GRADED / "waypoint"


def test_the_run_stops_once_evaluated_and_reports_the_grade(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "out"
    assert main(["run", str(WAYPOINT / "waypoint.moos"), "--no-plot", "--out", str(out), "--expect", "pass"]) == 0
    text = capsys.readouterr().out
    assert "stopped: mission evaluated" in text
    assert "grade: pass" in text and "the lead condition MISSION=complete held" in text
    summary = json.loads((out / "summary.json").read_text())
    assert summary["grade"] == "pass"
    evaluation = summary["evaluation"]["waypoint"]
    assert evaluation["deciding_condition"]["condition"] == "MISSION=complete"
    assert summary["end_time"] == evaluation["time"] < 200  # the run ended at the evaluation
    # the report file, in the app's format: pre-report part ("" + two blanks), then the columns
    report = (out / "results.txt").read_text()
    assert report == "  " + evaluation["report_line"] + "\n"
    assert evaluation["report_columns"][1:] == ["mhash=" + evaluation["report_columns"][1][6:], "result=pass",
                                                "form=graded_waypoint"]
    assert not (WAYPOINT / "results.txt").exists()  # never written beside the mission unless asked


def test_expect_makes_a_different_grade_exit_1(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code = main(["run", str(WAYPOINT / "waypoint.moos"), "-q", "--no-plot", "--out", str(tmp_path), "--expect", "fail"])
    assert code == 1
    assert "expected fail, but the mission graded pass" in capsys.readouterr().err


def test_expect_without_an_evaluator_exits_1(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    alpha = ROOT / "missions" / "alpha" / "alpha.moos"
    code = main(["run", str(alpha), "-q", "--no-plot", "--duration", "5", "--out", str(tmp_path), "--expect", "pass"])
    assert code == 1
    assert "has no evaluator" in capsys.readouterr().err


def test_append_report_appends_beside_the_mission(tmp_path: Path) -> None:
    mission = tmp_path / "m"
    shutil.copytree(WAYPOINT, mission)
    for _ in range(2):
        assert main(["run", str(mission / "waypoint.moos"), "-q", "--no-plot", "--out", str(tmp_path / "o"),
                     "--append-report"]) == 0
    lines = (mission / "results.txt").read_text().splitlines()
    assert len(lines) == 2 and lines[0] == lines[1] and "result=pass" in lines[0]


def test_the_grade_is_the_same_on_every_rerun_with_the_seed() -> None:
    case = Case(str(WAYPOINT / "waypoint.moos"), expect="fail", patches=(str(WAYPOINT / "too_soon.xmoos"),), seed=3)
    first, second = run_case(case, None, 600.0), run_case(case, None, 600.0)
    assert first.grade == second.grade == "fail" and first.ok
    assert first.report_lines == second.report_lines and first.mission_time == second.mission_time
    assert first.evaluation == second.evaluation


def test_run_evaluation_is_the_plain_value_a_sweep_reads() -> None:
    result, diags = run_missions([str(WAYPOINT / "waypoint.moos")], RunOptions(limit=600.0))
    assert result is not None, [d.message for d in diags]
    value = run_evaluation(result.evaluations)
    assert value.grade == "pass" and value.passed
    assert value.metrics["passed"] == 1.0 and value.metrics["evaluated_at"] == result.end_time
    assert 30.0 < value.metrics["waypoint.x"] < 45.0  # a numeric report column `x=...`
    assert run_evaluation([]).grade is None and run_evaluation([]).metrics == {}


def test_ivpc_test_runs_the_graded_suite(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    junit = tmp_path / "junit.xml"
    assert main(["test", str(GRADED), "-j", "2", "--junit", str(junit)]) == 0
    out = capsys.readouterr().out
    families = {"waypoint", "loiter", "stationkeep", "depth", "contacts", "timer"}
    assert all(f"graded/{name}/" in out for name in families)
    suite = ElementTree.parse(junit).getroot()
    cases = suite.findall("testcase")
    assert len(cases) == int(suite.get("tests", "0")) >= len(families) + 2
    assert suite.get("failures") == "0" and suite.get("errors") == "0"
    failing = [c for c in cases if "too_soon.xmoos" in c.get("name", "")]
    assert len(failing) == 1 and "grade: fail" in (failing[0].findtext("system-out") or "")
    rows = [line.split() for line in out.splitlines() if line.startswith("missions/") or "graded/" in line.split(" ")[0]]
    assert rows and all(row[-1] == "ok" for row in rows)


def test_ivpc_test_exits_1_on_an_unexpected_grade(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    suite = tmp_path / "suite"
    shutil.copytree(WAYPOINT, suite)
    (suite / "ivpc.toml").write_text('[[test.cases]]\nmission = "waypoint.moos"\npatches = ["too_soon.xmoos"]\n')
    junit = tmp_path / "j.xml"
    assert main(["test", str(suite), "-j", "1", "--junit", str(junit)]) == 1
    out = capsys.readouterr().out
    assert "WRONG GRADE" in out and "expected pass, got fail" in out
    failure = ElementTree.parse(junit).getroot().find("testcase/failure")
    assert failure is not None and failure.get("message") == "expected pass, got fail"


def test_discovery(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["test", str(tmp_path)]) == 2
    assert "no self-grading mission" in capsys.readouterr().err
    (tmp_path / "ivpc.toml").write_text('[[test.cases]]\nmision = "x.moos"\n')
    assert main(["test", str(tmp_path)]) == 2
    assert "ivpc.toml:2" in capsys.readouterr().err
    (tmp_path / "ivpc.toml").unlink()
    template = tmp_path / "meta_vehicle.moos"
    template.write_text("ProcessConfig = pMissionEval\n{\n  lead_condition = A = 1\n}\n")
    (tmp_path / "launch.sh").write_text("#!/bin/bash\n")
    (tmp_path / "plain.moos").write_text("ProcessConfig = ANTLER\n{\n}\n")
    found = discover([str(tmp_path)])
    assert isinstance(found, list) and [Path(c.mission).name for c in found] == ["launch.sh"]
    found = discover([str(GRADED)])
    assert isinstance(found, list)
    assert sorted(c.variation for c in found if "waypoint" in c.mission) == ["-", "slow.xbhv", "too_soon.xmoos"]


def test_duration_still_bounds_a_graded_run(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["run", str(WAYPOINT / "waypoint.moos"), "--no-plot", "--duration", "20", "--out", str(tmp_path)]) == 0
    assert "grade: pending" in capsys.readouterr().out
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["stop_reason"] == "duration" and summary["end_time"] == 20.0
    decided = summary["evaluation"]["waypoint"]["deciding_condition"]
    assert (decided["kind"], decided["condition"]) == ("waiting", "MISSION=complete")
    # the pre-report part went out when the mission hash arrived; no report line without a grade
    assert (tmp_path / "results.txt").read_text() == "  "


def test_a_fleet_file_whose_template_has_an_evaluator_is_a_case(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    moos = (WAYPOINT / "waypoint.moos").read_text()
    moos = moos.replace("Community    = waypoint", "Community    = $(VNAME)")
    (tmp_path / "meta_vehicle.moos").write_text(moos.replace("Behaviors  = waypoint.bhv", "Behaviors  = targ_$(VNAME).bhv"))
    shutil.copy(WAYPOINT / "waypoint.bhv", tmp_path / "meta_vehicle.bhv")
    (tmp_path / "fleet.toml").write_text('version = 1\n\n[vehicle]\ntemplates = ["meta_vehicle.moos", "meta_vehicle.bhv"]\n'
                                         '\n[[vehicles]]\nname = "abe"\n')
    found = discover([str(tmp_path)])
    assert isinstance(found, list) and [Path(c.mission).name for c in found] == ["fleet.toml"]
    assert main(["test", str(tmp_path), "-j", "1"]) == 0
    assert "fleet.toml" in capsys.readouterr().out
    assert not (tmp_path / "targ_abe.moos").exists()  # the targ files are made in the case's scratch folder

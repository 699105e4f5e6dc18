"""The compiled plan: `ivpc compile` output, its schema and version, and refusing bad missions."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from ivpc.cli import main
from ivpc.grammar.load import load_mission
from ivpc.runtime.plan import (
    PLAN_SCHEMA_VERSION,
    CompiledPlan,
    compile_plan,
    load_plan,
    plan_json_schema,
    plan_to_json,
)

ROOT = Path(__file__).resolve().parents[2]
ALPHA = ROOT / "missions" / "alpha" / "alpha.moos"


def test_alpha_plan_round_trips_and_matches_its_schema(tmp_path: Path) -> None:
    jsonschema = pytest.importorskip("jsonschema")
    mission, _ = load_mission(str(ALPHA))
    assert mission is not None
    plan, diags = compile_plan([mission], frozenset({"usimmarine", "pmarinepid", "pnodereporter"}))
    assert plan is not None and not [d for d in diags if d.severity.value == "error"]
    community = plan.communities[0]
    assert community.name == "alpha"
    statuses = {a.name: a.status for a in community.apps}
    assert statuses == {"MOOSDB": "database", "uSimMarine": "simulated", "pNodeReporter": "simulated",
                        "pMarinePID": "simulated", "pMarineViewer": "not-simulated", "pHelmIvP": "helm",
                        "pLogger": "not-simulated"}
    ticks = {a.name: a.app_tick for a in community.apps}
    assert ticks["uSimMarine"] == 10 and ticks["pHelmIvP"] == 4 and ticks["pMarinePID"] == 20
    assert [(b.name, b.kind) for b in community.behaviors] == [("waypt_survey", "BHV_Waypoint"),
                                                               ("waypt_return", "BHV_Waypoint")]
    text = plan_to_json(plan)
    data = json.loads(text)
    jsonschema.validate(data, plan_json_schema())
    path = tmp_path / "plan.json"
    path.write_text(text)
    loaded, load_diags = load_plan(str(path))
    assert load_diags == [] and loaded == plan


def test_plans_of_another_version_or_shape_are_refused(tmp_path: Path) -> None:
    old = tmp_path / "old.json"
    old.write_text(json.dumps({"schema_version": PLAN_SCHEMA_VERSION + 1, "communities": []}))
    plan, diags = load_plan(str(old))
    assert plan is None and diags[0].code == "R151" and "version" in diags[0].message
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"schema_version": PLAN_SCHEMA_VERSION, "communities": [{"name": 3}]}))
    plan, diags = load_plan(str(bad))
    assert plan is None and diags[0].code == "R151" and "communities" in diags[0].message
    junk = tmp_path / "junk.json"
    junk.write_text("{not json")
    assert load_plan(str(junk))[0] is None
    assert CompiledPlan().schema_version == PLAN_SCHEMA_VERSION


def test_compile_writes_a_plan_that_runs_like_the_mission(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    plan_file = tmp_path / "plan.json"
    assert main(["compile", str(ALPHA), "-o", str(plan_file)]) == 0
    assert json.loads(plan_file.read_text())["schema_version"] == PLAN_SCHEMA_VERSION
    assert main(["run", str(plan_file), "--duration", "30", "--out", str(tmp_path / "a"), "-q", "--no-plot"]) == 0
    assert main(["run", str(ALPHA), "--duration", "30", "--out", str(tmp_path / "b"), "-q", "--no-plot"]) == 0
    assert (tmp_path / "a" / "run.alog").read_bytes() == (tmp_path / "b" / "run.alog").read_bytes()


def test_a_mission_with_check_errors_is_refused(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    (tmp_path / "m.bhv").write_text("Behavior = BHV_Waypoint\n{\n  name = w\n  speed = fast\n  points = 0,0:10,10\n}\n")
    moos = tmp_path / "m.moos"
    moos.write_text("Community = m\nProcessConfig = ANTLER\n{\n  Run = MOOSDB @ NewConsole = false\n"
                    "  Run = pHelmIvP @ NewConsole = false\n}\nProcessConfig = pHelmIvP\n{\n  Behaviors = m.bhv\n"
                    "  Domain = course:0:359:360\n  Domain = speed:0:4:21\n}\n")
    out = tmp_path / "out"
    assert main(["compile", str(moos), "-o", str(tmp_path / "p.json")]) == 1
    assert not (tmp_path / "p.json").exists()
    assert main(["run", str(moos), "--out", str(out)]) == 1
    assert not out.exists()
    err = capsys.readouterr().err
    assert "speed" in err and "m.bhv:4" in err


def test_usage_errors(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["run", str(tmp_path / "missing.moos")]) == 2
    assert main(["run", str(ALPHA), "--poke", "soon:DEPLOY=true"]) == 2
    assert main(["run", str(ALPHA), "--until", "((A = 1) and"]) == 2
    assert main(["compile", "--schema"]) == 0
    assert json.loads(capsys.readouterr().out)["title"] == "CompiledPlan"


def test_a_behavior_file_is_pointed_at_its_mission(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["run", str(ALPHA.with_suffix(".bhv"))]) == 2
    err = capsys.readouterr().err
    assert "a behavior file does not run by itself" in err and str(ALPHA) in err


def test_a_mission_that_launches_nothing_does_not_run(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    moos = tmp_path / "notes.moos"
    moos.write_text("ServerHost = localhost\nServerPort = 9000\nCommunity = notes\nProcessConfig = ANTLER\n{\n"
                    "  Run = MOOSDB @ NewConsole = false\n  Run = pMarineViewer @ NewConsole = false\n}\n")
    out = tmp_path / "out"
    assert main(["run", str(moos), "--out", str(out)]) == 1
    assert not out.exists()
    assert "[R154]" in capsys.readouterr().err


def test_apps_the_runtime_does_not_know_are_listed_and_warned_about(tmp_path: Path) -> None:
    moos = tmp_path / "m.moos"
    moos.write_text("Community = m\nProcessConfig = ANTLER\n{\n  Run = MOOSDB @ NewConsole = false\n"
                    "  Run = uSimCurrent @ NewConsole = false\n  Run = pLogger @ NewConsole = false\n"
                    "  Run = pShare @ NewConsole = false\n}\nProcessConfig = uSimCurrent\n{\n  AppTick = 2\n}\n")
    mission, _ = load_mission(str(moos))
    assert mission is not None
    plan, diags = compile_plan([mission], frozenset())
    assert plan is not None
    apps = {a.name: (a.status, a.app_tick) for a in plan.communities[0].apps}
    assert apps == {"MOOSDB": ("database", 4.0), "uSimCurrent": ("not-simulated", 2.0),
                    "pLogger": ("not-simulated", 4.0), "pShare": ("bridge", 4.0)}
    # the logger is skipped silently; the unknown simulator gets a warning at its Run line
    assert [(d.code, d.span.line if d.span else 0) for d in diags] == [("R150", 5)]
    assert "uSimCurrent" in diags[0].message

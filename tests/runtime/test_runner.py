"""The mission runner with small fake apps: pokes, routes between communities, stop conditions,
interruption and determinism. (The seed missions with the real apps are in tests/missions.)"""

from __future__ import annotations

import math
import random
from pathlib import Path
from typing import Any

import pytest

from ivpc.grammar.load import load_mission
from ivpc.grammar.logic import parse_behavior_condition
from ivpc.ir.models import Mission, ProcessConfig
from ivpc.runtime.moosdb import Message, MoosApp
from ivpc.runtime.outputs import alog_text
from ivpc.runtime.plan import CompiledPlan, compile_plan
from ivpc.runtime.runner import Poke, Runner, RunOptions, RunResult, merge_pokes, parse_poke, typed_value


class FakeNav(MoosApp):
    """A vehicle that drives east at `SPEED` from `START_X,START_Y` and reports NODE_REPORT_LOCAL
    every tick; it posts ECHO_<var> for every mail it gets on the variables in `ECHO`."""

    def __init__(self, block: ProcessConfig, community: str) -> None:
        tick = float(block.get("apptick")[0].value) if block.get("apptick") else 10.0
        super().__init__(block.app, tick)
        self.community = community
        self.x = float(block.get("start_x")[0].value) if block.get("start_x") else 0.0
        self.y = float(block.get("start_y")[0].value) if block.get("start_y") else 0.0
        self.speed = float(block.get("speed")[0].value) if block.get("speed") else 0.0
        self.echo = [p.value for p in block.get("echo")]
        self.interrupt_at = float(block.get("interrupt_at")[0].value) if block.get("interrupt_at") else math.inf
        self.last = 0.0

    def on_startup(self) -> None:
        for var in self.echo:
            self.register(var)

    def on_new_mail(self, mail: list[Message]) -> None:
        for message in mail:
            self.notify(f"ECHO_{message.var}", f"{message.value}@{message.community}")

    def iterate(self) -> None:
        now = self.now()
        if now >= self.interrupt_at:
            raise KeyboardInterrupt
        self.x += self.speed * (now - self.last)
        self.last = now
        self.notify("NAV_X", self.x)
        self.notify("NAV_Y", self.y)
        self.notify("NAV_SPEED", self.speed)
        self.notify("NAV_HEADING", 90.0)
        self.notify("NODE_REPORT_LOCAL", f"NAME={self.community},X={self.x:.2f},Y={self.y:.2f}")


def fake_factory(block: ProcessConfig, community: str, rng: random.Random, /, *, origin: Any = None) -> MoosApp:
    return FakeNav(block, community)


def LOOKUP(program: str) -> Any:  # noqa: N802  (the runner's factory lookup, case-insensitive)
    return {"ufakenav": fake_factory}.get(program.lower())
SIMULATED = frozenset({"ufakenav"})


def _moos(tmp_path: Path, name: str, body: str, apps: tuple[str, ...] = ("uFakeNav",)) -> Mission:
    runs = "\n".join(f"  Run = {app} @ NewConsole = false" for app in ("MOOSDB", *apps))
    path = tmp_path / f"{name}.moos"
    path.write_text(f"Community = {name}\n\nProcessConfig = ANTLER\n{{\n{runs}\n}}\n\n{body}\n")
    mission, diags = load_mission(str(path))
    assert mission is not None, diags
    return mission


def _plan(*missions: Mission) -> CompiledPlan:
    plan, diags = compile_plan(missions, SIMULATED)
    assert plan is not None, diags
    return plan


def _run(plan: CompiledPlan, **options: Any) -> RunResult:
    runner, diags = Runner.build(plan, RunOptions(**options), LOOKUP)
    assert runner is not None, [d.message for d in diags]
    return runner.run()


def _values(result: RunResult, community: str, var: str) -> list[tuple[float, object, str]]:
    return [(m.time, m.value, m.community) for m in result.community(community).messages if m.var == var]


NAV_BLOCK = "ProcessConfig = uFakeNav\n{{\n  AppTick = 10\n  START_X = {x}\n  SPEED = {speed}\n{extra}}}\n"


def _nav(x: float = 0, speed: float = 0, extra: str = "") -> str:
    return NAV_BLOCK.format(x=x, speed=speed, extra=extra)


# ------------------------------------------------------------------------------------ pokes


def test_poke_syntax_and_typing() -> None:
    assert parse_poke("5:DEPLOY=true") == Poke(5.0, "DEPLOY", "true")
    assert parse_poke("0:henry/RETURN=true") == Poke(0.0, "RETURN", "true", "henry")
    assert parse_poke("2.5:SPEED=3") == Poke(2.5, "SPEED", 3.0)
    assert parse_poke('1:LABEL="42"') == Poke(1.0, "LABEL", "42")
    for bad in ("DEPLOY=true", "x:DEPLOY=true", "-1:A=1", "3:=1", "3:A"):
        assert isinstance(parse_poke(bad), str), bad
    assert typed_value(" 1e3 ") == 1000.0 and typed_value("true") == "true"


def test_a_caller_poke_replaces_the_default_of_the_same_variable_and_time() -> None:
    defaults = [Poke(0.0, "DEPLOY", "true", "a"), Poke(0.0, "RETURN", "false", "a")]
    merged = merge_pokes(defaults, [Poke(0.0, "DEPLOY", "false", "a"), Poke(9.0, "RETURN", "true", "a")])
    assert [(p.time, p.var, p.value) for p in merged] == [(0.0, "RETURN", "false"), (0.0, "DEPLOY", "false"),
                                                          (9.0, "RETURN", "true")]


def test_the_viewer_deploy_button_is_pressed_at_time_zero(tmp_path: Path) -> None:
    viewer = ("ProcessConfig = pMarineViewer\n{\n  BUTTON_ONE = DEPLOY # DEPLOY=true\n"
              "  BUTTON_ONE = MOOS_MANUAL_OVERRIDE=false # RETURN=false\n  BUTTON_TWO = RETURN # RETURN=true\n"
              "  BUTTON_THREE = GO # SPEED=2 # LABEL=\"7\"\n}\n")
    mission = _moos(tmp_path, "alpha", _nav() + viewer, apps=("uFakeNav", "pMarineViewer"))
    plan = _plan(mission)
    assert [a.status for a in plan.communities[0].apps] == ["database", "simulated", "not-simulated"]
    result = _run(plan, duration=1.0)
    pokes = [(m.var, m.value) for m in result.community("alpha").messages if m.source == "uPokeDB"]
    assert pokes == [("DEPLOY", "true"), ("MOOS_MANUAL_OVERRIDE", "false"), ("RETURN", "false")]
    assert result.community("alpha").not_simulated == ["pMarineViewer"]
    # --no-deploy equivalent, and a poke of our own later on
    quiet = _run(plan, duration=3.0, default_pokes=False, pokes=(Poke(2.0, "RETURN", "true"),))
    posted = [(m.time, m.var, m.value) for m in quiet.community("alpha").messages if m.source == "uPokeDB"]
    assert posted == [(2.0, "RETURN", "true")]


# ------------------------------------------------------------------------------------ routes


def _pshare(listen: int, outputs: list[str]) -> str:
    lines = "\n".join(f"  output = {o}" for o in outputs)
    return f"ProcessConfig = pShare\n{{\n  input = route=localhost:{listen}\n{lines}\n}}\n"


def test_pshare_routes_node_reports_between_vehicles_under_the_destination_name(tmp_path: Path) -> None:
    a = _moos(tmp_path, "henry", _nav(0, 1.0) + _pshare(9301, [
        "src_name=NODE_REPORT_LOCAL, dest_name=NODE_REPORT, route=localhost:9302"]), ("uFakeNav", "pShare"))
    b = _moos(tmp_path, "gilda", _nav(80, 0, "  ECHO = NODE_REPORT\n") + _pshare(9302, [
        "NODE_REPORT_LOCAL->NODE_REPORT:localhost:9301"]), ("uFakeNav", "pShare"))
    plan = _plan(a, b)
    assert {(r.source, r.src_var, r.dest_var, r.targets) for r in plan.routes} == {
        ("henry", "NODE_REPORT_LOCAL", "NODE_REPORT", ("gilda",)),
        ("gilda", "NODE_REPORT_LOCAL", "NODE_REPORT", ("henry",))}
    result = _run(plan, duration=2.0)
    at_gilda = _values(result, "gilda", "NODE_REPORT")
    assert at_gilda and all(c == "henry" for _, _, c in at_gilda)
    assert any("NAME=henry" in str(v) for _, v, _ in at_gilda)
    # what a gilda app receives is what henry posted, with the community it came from
    echoes = _values(result, "gilda", "ECHO_NODE_REPORT")
    assert echoes and all(str(v).endswith("@henry") for _, v, _ in echoes)
    # a bridged post is not bridged back
    assert all(c == "gilda" for _, _, c in _values(result, "henry", "NODE_REPORT"))


def test_a_route_nobody_listens_on_is_a_warning(tmp_path: Path) -> None:
    a = _moos(tmp_path, "henry", _nav() + _pshare(9301, ["src_name=X, route=localhost:9999"]), ("uFakeNav", "pShare"))
    b = _moos(tmp_path, "gilda", _nav() + _pshare(9302, []), ("uFakeNav", "pShare"))
    plan, diags = compile_plan([a, b], SIMULATED)
    assert plan is not None and not plan.routes
    assert [d.code for d in diags] == ["R153"] and "9999" in diags[0].message


def test_two_communities_with_one_name_are_refused(tmp_path: Path) -> None:
    a = _moos(tmp_path, "henry", _nav())
    plan, diags = compile_plan([a, a], SIMULATED)
    assert plan is None and [d.code for d in diags] == ["R152"]


def test_shore_broker_bridges_all_posts_and_node_comms_limits_range(tmp_path: Path) -> None:
    shore_body = ("ProcessConfig = uFldShoreBroker\n{\n  qbridge = DEPLOY, RETURN\n  bridge = src=UP_LOITER_$V, alias=UP_LOITER\n}\n"
                  "ProcessConfig = uFldNodeComms\n{\n  comms_range = 50\n  min_msg_interval = 1\n}\n")
    shore = _moos(tmp_path, "shoreside", shore_body, ("uFldShoreBroker", "uFldNodeComms"))
    vehicles = [
        _moos(tmp_path, "v1", _nav(0, 0, "  ECHO = DEPLOY\n  ECHO = UP_LOITER\n"), ("uFakeNav", "uFldNodeBroker")),
        _moos(tmp_path, "v2", _nav(30, 0), ("uFakeNav", "uFldNodeBroker")),
        _moos(tmp_path, "v3", _nav(200, 0), ("uFakeNav", "uFldNodeBroker")),
    ]
    plan = _plan(*vehicles, shore)
    pokes = (Poke(1.0, "DEPLOY_ALL", "true", "shoreside"), Poke(1.0, "UP_LOITER_V1", "center=1,2", "shoreside"),
             Poke(1.0, "RETURN_V2", "true", "shoreside"))
    result = _run(plan, duration=6.0, pokes=pokes)
    for name in ("v1", "v2", "v3"):
        assert [v for _, v, _ in _values(result, name, "DEPLOY")] == ["true"]
    assert [v for _, v, _ in _values(result, "v1", "UP_LOITER")] == ["center=1,2"]
    assert _values(result, "v2", "UP_LOITER") == []
    assert [v for _, v, _ in _values(result, "v2", "RETURN")] == ["true"] and _values(result, "v1", "RETURN") == []
    assert [v for _, v, _ in _values(result, "v1", "ECHO_DEPLOY")] == ["true@shoreside"]
    # node reports: every vehicle's reaches the shoreside; v1 and v2 (30 m apart) hear each other
    # at most once a second; v3 (200 m away) hears nobody and nobody hears it
    senders = {c for _, _, c in _values(result, "shoreside", "NODE_REPORT")}
    assert senders == {"v1", "v2", "v3"}
    heard_by_v1 = _values(result, "v1", "NODE_REPORT")
    assert heard_by_v1 and {c for _, _, c in heard_by_v1} == {"v2"}
    times = [t for t, _, _ in heard_by_v1]
    assert all(b - a >= 1.0 - 1e-9 for a, b in zip(times, times[1:], strict=False))
    assert len(times) >= 4
    assert _values(result, "v3", "NODE_REPORT") == []


# ------------------------------------------------------------------------------------ stopping


def test_until_duration_and_interrupt(tmp_path: Path) -> None:
    mission = _moos(tmp_path, "alpha", _nav(0, 2.0))
    plan = _plan(mission)
    until, _ = parse_behavior_condition("NAV_X >= 20")
    stopped = _run(plan, until=until)
    assert stopped.stop_reason.startswith("until") and 10.0 <= stopped.end_time <= 10.5
    timed = _run(plan, duration=7.3)
    assert timed.end_time == pytest.approx(7.3) and timed.stop_reason == "duration"
    assert max(m.time for m in timed.community("alpha").messages) <= 7.3
    limited = _run(plan, limit=4.0)
    assert limited.stop_reason == "limit" and limited.end_time == pytest.approx(4.0)

    broken = _plan(_moos(tmp_path, "beta", _nav(0, 1.0, "  INTERRUPT_AT = 3\n")))
    interrupted = _run(broken, duration=100.0)
    assert interrupted.interrupted and interrupted.end_time < 4.0
    text = alog_text(interrupted, "beta.moos")
    rows = [line for line in text.splitlines() if not line.startswith("%")]
    assert rows and all(len(r.split()) >= 4 for r in rows)
    assert max(float(r.split()[0]) for r in rows) < 3.0 + 1e-9


def test_runs_are_deterministic(tmp_path: Path) -> None:
    a = _moos(tmp_path, "henry", _nav(0, 1.3) + _pshare(9301, ["src_name=NODE_REPORT_LOCAL, dest_name=NODE_REPORT, route=localhost:9302"]),
              ("uFakeNav", "pShare"))
    b = _moos(tmp_path, "gilda", _nav(5, 0.7) + _pshare(9302, ["src_name=NODE_REPORT_LOCAL, dest_name=NODE_REPORT, route=localhost:9301"]),
              ("uFakeNav", "pShare"))
    plan = _plan(a, b)
    first = alog_text(_run(plan, duration=20.0, seed=3), "x.moos")
    second = alog_text(_run(plan, duration=20.0, seed=3), "x.moos")
    assert first == second and len(first.splitlines()) > 500


def test_an_unsupported_behavior_is_an_error_naming_it(tmp_path: Path) -> None:
    (tmp_path / "m.bhv").write_text("Behavior = BHV_Teleport\n{\n  name = beam\n}\n")
    body = "ProcessConfig = pHelmIvP\n{\n  Behaviors = m.bhv\n  Domain = course:0:359:360\n  Domain = speed:0:4:21\n}\n"
    mission = _moos(tmp_path, "alpha", body, ("pHelmIvP",))
    runner, diags = Runner.build(_plan(mission), RunOptions(duration=1.0), LOOKUP)
    assert runner is None
    assert any(d.severity.value == "error" and "BHV_Teleport" in d.message for d in diags)


def test_default_stop_waits_until_every_vehicle_is_idle_and_stopped(tmp_path: Path) -> None:
    # A helm with nothing to do after deploying: all-stop not clear, speed 0 -> stops after settling.
    (tmp_path / "m.bhv").write_text(
        "initialize DEPLOY = false\nBehavior = BHV_ConstantSpeed\n{\n  name = go\n  condition = DEPLOY = true\n"
        "  duration = 4\n  speed = 1\n}\n"
        "Behavior = BHV_ConstantHeading\n{\n  name = east\n  condition = DEPLOY = true\n  duration = 4\n"
        "  heading = 90\n}\n")
    body = ("ProcessConfig = pHelmIvP\n{\n  Behaviors = m.bhv\n  Domain = course:0:359:360\n  Domain = speed:0:4:21\n}\n"
            + _nav(0, 0) + "ProcessConfig = pMarineViewer\n{\n  BUTTON_ONE = DEPLOY # DEPLOY=true # MOOS_MANUAL_OVERIDE=false\n}\n")
    mission = _moos(tmp_path, "alpha", body, ("uFakeNav", "pHelmIvP", "pMarineViewer"))
    result = _run(_plan(mission), limit=600.0)
    assert result.stop_reason == "every vehicle idle and stopped"
    assert result.end_time < 60.0
    record = result.community("alpha")
    assert [s.value for s in record.allstops][:1] == ["clear"]
    assert any(c.behavior == "go" and c.state == "active" for c in record.behavior_states)


def test_ctrl_c_keeps_a_valid_shorter_log(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                          capsys: pytest.CaptureFixture[str]) -> None:
    import json

    from ivpc.cli import EXIT_INTERRUPTED, main
    from ivpc.runtime.alog import parse_alog
    from ivpc.runtime.moosdb import Scheduler

    alpha = Path(__file__).resolve().parents[2] / "missions" / "alpha" / "alpha.moos"
    original = Scheduler.run_until

    def interrupted_at_50(self: Scheduler, end_time: float, **kwargs: Any) -> None:
        if end_time > 50.0:
            raise KeyboardInterrupt  # the user presses Ctrl-C 50 s into the mission
        original(self, end_time, **kwargs)

    monkeypatch.setattr(Scheduler, "run_until", interrupted_at_50)
    out = tmp_path / "out"
    assert main(["run", str(alpha), "--out", str(out), "-q", "--no-plot"]) == EXIT_INTERRUPTED
    logstart, rows = parse_alog((out / "run.alog").read_text())
    assert logstart == 0.0 and rows
    assert 49.0 <= max(r.time for r in rows) <= 50.0
    assert {"NAV_X", "DESIRED_SPEED"} <= {r.var for r in rows}
    summary = json.loads((out / "summary.json").read_text())
    assert summary["interrupted"] is True and summary["stop_reason"] == "interrupted"
    assert (out / "alpha.csv").read_text().count("\n") > 400

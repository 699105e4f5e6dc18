"""The shipped missions' app blocks build through the registry, cleanly, and the chain drives a vehicle."""

from __future__ import annotations

import random
from pathlib import Path

import pytest

from ivpc.geometry import GeoOrigin
from ivpc.grammar.load import load_file
from ivpc.grammar.moos_parser import parse_moos
from ivpc.ir.models import MoosFile
from ivpc.runtime.apps import (
    build_registered_apps,
    entry_for,
    factory_for,
    known_apps,
    mission_origin,
)
from ivpc.runtime.apps.base import SimApp
from ivpc.runtime.apps.timer_script import TimerScript
from ivpc.runtime.moosdb import Message, MoosApp, Scheduler

MISSIONS = Path(__file__).resolve().parents[3] / "missions"
PLAIN = ["alpha/alpha.moos", "bravo/bravo.moos", "charlie/charlie.moos", "delta/delta.moos", "echo/echo.moos",
         "berta/meta_shoreside.moos"]


def load(relative: str) -> MoosFile:
    moos, diagnostics = load_file(str(MISSIONS / relative))
    assert isinstance(moos, MoosFile), diagnostics
    return moos


def origin_of(moos: MoosFile) -> GeoOrigin | None:
    lat, lon = moos.global_value("LatOrigin"), moos.global_value("LongOrigin")
    return None if lat is None or lon is None else GeoOrigin(float(lat.value), float(lon.value))


@pytest.mark.parametrize("relative", PLAIN)
def test_every_simulated_app_block_builds_without_problems(relative: str) -> None:
    moos = load(relative)
    community = moos.global_value("Community")
    built = []
    for block in moos.blocks:
        factory = factory_for(block.app)
        if factory is None:
            continue
        app = factory(block, community.value if community else "", random.Random(0), origin=origin_of(moos))
        assert isinstance(app, SimApp), app
        assert app.config_problems == [], [p.diagnostic(block).message for p in app.config_problems]
        built.append(block.app)
    assert built


def test_registry_names_are_case_insensitive_with_versioned_aliases() -> None:
    assert set(known_apps()) == {"uSimMarine", "pMarinePID", "pNodeReporter", "uTimerScript", "pBasicContactMgr",
                                 "pMissionEval", "pMissionHash", "pAutoPoke", "pEchoVar", "uFldCollisionDetect",
                                 "pSpoofNode", "pObstacleMgr", "uFldObstacleSim", "pContactMgrV20"}
    for name in ("usimmarine", "uSimMarineV22", "/opt/moos-ivp/bin/pMarinePIDV22", "PNODEREPORTER"):
        assert entry_for(name) is not None, name
    assert factory_for("pHelmIvP") is None and factory_for("pMarineViewer") is None


def test_delta_gps_timer_reads_its_listing() -> None:
    moos = load("delta/delta.moos")
    block = moos.block("uTimerScript")
    assert block is not None
    factory = factory_for("uTimerScript")
    assert factory is not None
    timer = factory(block, "dudley", random.Random(0))
    assert isinstance(timer, TimerScript)
    cfg = timer.config
    assert (cfg.reset_max, cfg.reset_time, cfg.upon_awake, cfg.delay_start) == (None, "all-posted", "restart", (20.0, 120.0))
    assert [c.text for c in cfg.conditions] == ["NAV_DEPTH<0.2"]


class Helm(MoosApp):
    def __init__(self) -> None:
        super().__init__("pHelmIvP", 4.0)

    def iterate(self) -> None:
        t = self.now()
        self.notify("IVPHELM_ENGAGED", "ENGAGED")
        self.notify("DESIRED_HEADING", 90.0 if t < 60 else 0.0)
        self.notify("DESIRED_SPEED", 2.0)


def test_alpha_chain_follows_the_desired_heading_and_speed() -> None:
    moos = load("alpha/alpha.moos")
    sched = Scheduler()
    sched.add(Helm())
    for name in ("pMarinePID", "uSimMarine", "pNodeReporter"):
        block = moos.block(name)
        assert block is not None
        factory = factory_for(name)
        assert factory is not None
        app = factory(block, "alpha", random.Random(0), origin=origin_of(moos))
        assert isinstance(app, MoosApp)
        sched.add(app)
    sched.start()
    # The PID starts overridden: lift it, as the viewer's DEPLOY button does.
    sched.db.publish(Message("MOOS_MANUAL_OVERIDE", "false", "pMarineViewer", 0.0))
    sched.run_until(59.0)
    heading, speed = sched.db.value("NAV_HEADING"), sched.db.value("NAV_SPEED")
    assert isinstance(heading, float) and isinstance(speed, float)
    assert abs(heading - 90.0) < 1.0 and speed == pytest.approx(2.0, abs=0.02)
    sched.run_until(120.0)
    heading = sched.db.value("NAV_HEADING")
    assert isinstance(heading, float) and min(heading, 360 - heading) < 1.0
    report = str(sched.db.value("NODE_REPORT_LOCAL"))
    assert report.startswith("NAME=alpha,TYPE=KAYAK,") and "MODE=ENGAGED" in report


def test_build_registered_apps_follows_the_antler_block() -> None:
    moos = load("delta/delta.moos")
    apps, diagnostics = build_registered_apps(moos, random.Random(0))
    assert diagnostics == []
    # Launch order of delta.moos, without the helm, viewer and logger.
    assert [a.name for a in apps] == ["uSimMarine", "pNodeReporter", "pMarinePID", "uTimerScript"]
    assert mission_origin(moos) == GeoOrigin(43.8253, -70.3304)


def test_build_registered_apps_reports_missing_blocks_and_refusals_at_their_lines() -> None:
    text = """Community = alpha
ProcessConfig = ANTLER
{
  Run = MOOSDB @ NewConsole = false
  Run = uSimMarine @ NewConsole = false ~ sim_one
  Run = pMarinePID @ NewConsole = false
}
ProcessConfig = pMarinePID
{
  YAW_PID_KP = 0.5
  START = x
}
"""
    moos, _ = parse_moos(text, path="m.moos")
    apps, diagnostics = build_registered_apps(moos, random.Random(0))
    assert [a.name for a in apps] == ["sim_one"]
    assert [(d.code, d.span.line if d.span else None) for d in diagnostics] == [("R103", 5), ("R101", 8)]
    assert "sim_one" in diagnostics[0].message and "YAW_PID_KD" in diagnostics[1].message

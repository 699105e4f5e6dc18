"""pNodeReporter: NODE_REPORT_LOCAL in the manual's exact format, helm mode fields, and the parser."""

from __future__ import annotations

import pytest
from app_helpers import build
from hypothesis import given
from hypothesis import strategies as st

from ivpc.geometry import GeoOrigin
from ivpc.runtime.apps.node_reporter import parse_node_report
from ivpc.runtime.moosdb import Message, MoosApp, Scheduler

FOREST_LAKE = GeoOrigin(43.825300, -70.330400)


class HelmStub(MoosApp):
    def __init__(self, posts: list[tuple[str, str]]) -> None:
        super().__init__("pHelmIvP", 4.0)
        self.posts = posts

    def iterate(self) -> None:
        for var, value in self.posts:
            self.notify(var, value)


def community(helm_posts: list[tuple[str, str]] | None, reporter_body: str = "PLATFORM_TYPE = KAYAK\nPLATFORM_LENGTH = 4",
              origin: GeoOrigin | None = FOREST_LAKE) -> Scheduler:
    sched = Scheduler()
    sched.add(build("uSimMarine", "AppTick = 10\nSTART_X = 0\nSTART_Y = 0\nSTART_HEADING = 180\nPREFIX = NAV",
                    origin=origin))
    if helm_posts is not None:
        sched.add(HelmStub(helm_posts))
    sched.add(build("pNodeReporter", "AppTick = 2\n" + reporter_body, origin=origin))
    return sched


def test_report_matches_the_manuals_example_format() -> None:
    sched = community([("IVPHELM_ENGAGED", "DISENGAGED"), ("IVPHELM_ALLSTOP", "ManualOverride")])
    sched.run_until(0.5)
    # Seed L8678-8680, with simulated times.
    assert sched.db.value("NODE_REPORT_LOCAL") == (
        "NAME=alpha,TYPE=KAYAK,MOOSDB_TIME=0.50,UTC_TIME=0.50,X=0.00,Y=0.00,LAT=43.825300,LON=-70.330400,"
        "SPD=0.00,HDG=180.00,YAW=180.00000,DEPTH=0.00,LENGTH=4.0,MODE=DISENGAGED,ALLSTOP=ManualOverride")


def test_engaged_helm_mode_comes_from_the_summary_and_clear_allstop_is_left_out() -> None:
    sched = community([("IVPHELM_ENGAGED", "ENGAGED"), ("IVPHELM_ALLSTOP", "clear"),
                       ("IVPHELM_SUMMARY", "iter=3,utc_time=1.00,modes=MODE@ACTIVE:LOITERING,halted=false")])
    sched.run_until(1.0)
    report = sched.db.value("NODE_REPORT_LOCAL")
    assert isinstance(report, str) and report.endswith(",LENGTH=4.0,MODE=ACTIVE:LOITERING")


def test_engaged_helm_without_modes_reports_engaged() -> None:
    sched = community([("IVPHELM_ENGAGED", "ENGAGED"), ("IVPHELM_SUMMARY", "iter=1,modes=none")])
    sched.run_until(1.0)
    assert str(sched.db.value("NODE_REPORT_LOCAL")).endswith("MODE=ENGAGED")


def test_no_helm_ever_after_the_threshold() -> None:
    sched = community(None)
    sched.run_until(5.0)
    assert str(sched.db.value("NODE_REPORT_LOCAL")).endswith("MODE=DISENGAGED")
    sched.run_until(6.0)
    assert str(sched.db.value("NODE_REPORT_LOCAL")).endswith("MODE=NOHELM-EVER")


def test_without_an_origin_lat_lon_are_left_out_and_output_is_configurable() -> None:
    sched = community([("IVPHELM_ENGAGED", "ENGAGED")], "NODE_REPORT_OUTPUT = MY_REPORT", origin=None)
    sched.run_until(0.0)
    report = str(sched.db.value("MY_REPORT"))
    assert "LAT=" not in report and report.startswith("NAME=alpha,TYPE=unknown,")
    assert ",LENGTH=0.0," in report


def test_report_follows_the_vehicle() -> None:
    sched = community([("IVPHELM_ENGAGED", "ENGAGED")])
    sched.start()
    sched.db.publish(Message("DESIRED_THRUST", 60.0, "test", 0.0))
    sched.run_until(20.0)
    record = parse_node_report(str(sched.db.value("NODE_REPORT_LOCAL")))
    y = sched.db.value("NAV_Y")
    assert record is not None and isinstance(y, float)
    assert record.y == pytest.approx(y, abs=0.005) and record.y < -40.0
    assert record.speed == pytest.approx(3.0, abs=0.01) and record.heading == pytest.approx(180.0)


def test_parser_reads_the_manual_examples_and_the_2011_variant() -> None:
    uuv = parse_node_report("NAME=alpha, TYPE=UUV,MOOSDB_TIME=39.01,UTC_TIME=1252348077.59,X=51.71,Y=-35.50,"
                            "LAT=43.824981,LON=-70.329755,SPD=2.00,HDG=118.85,YAW=118.84754,DEPTH=4.63,LENGTH=3.8,"
                            "MODE=SURVEYING")
    assert uuv is not None
    assert (uuv.name, uuv.type, uuv.x, uuv.y, uuv.speed, uuv.heading, uuv.depth, uuv.length, uuv.mode) == (
        "alpha", "UUV", 51.71, -35.5, 2.0, 118.85, 4.63, 3.8, "SURVEYING")
    assert uuv.time == 1252348077.59
    poke = parse_node_report("NAME=bravo,TYPE=glider,X=100,Y=-90,HDG=88,SPD=1.0,UTC_TIME=NOW,DEPTH=92,LENGTH=8")
    assert poke is not None and (poke.x, poke.heading, poke.depth, poke.time) == (100.0, 88.0, 92.0, None)
    old = parse_node_report("name=gus,x=1,y=2,speed=1.5,heading=45,dep=3,time=10,len=5")
    assert old is not None and (old.speed, old.heading, old.depth, old.time, old.length) == (1.5, 45.0, 3.0, 10.0, 5.0)
    assert parse_node_report("X=1,Y=2") is None
    assert parse_node_report("NAME=a,SPD=1") is None


@given(x=st.floats(-1e4, 1e4), y=st.floats(-1e4, 1e4), spd=st.floats(0, 10), hdg=st.floats(0, 359.99),
       dep=st.floats(0, 500))
def test_reports_parse_back_to_the_published_values(x: float, y: float, spd: float, hdg: float, dep: float) -> None:
    sched = Scheduler()
    reporter = build("pNodeReporter", "PLATFORM_TYPE = UUV")
    sched.add(reporter)
    sched.start()
    for var, value in (("NAV_X", x), ("NAV_Y", y), ("NAV_SPEED", spd), ("NAV_HEADING", hdg), ("NAV_DEPTH", dep)):
        sched.db.publish(Message(var, value, "sim", 0.0))
    sched.run_until(0.0)
    record = parse_node_report(str(sched.db.value("NODE_REPORT_LOCAL")))
    assert record is not None and record.name == "alpha"
    assert record.x == pytest.approx(x, abs=0.005) and record.y == pytest.approx(y, abs=0.005)
    assert record.speed == pytest.approx(spd, abs=0.005) and record.depth == pytest.approx(dep, abs=0.005)
    assert min(abs(record.heading - hdg), 360 - abs(record.heading - hdg)) <= 0.005

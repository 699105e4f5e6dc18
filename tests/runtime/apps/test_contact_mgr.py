"""pBasicContactMgr: alerts on entering the alert range (or by CPA), templating, resolution, lists."""

from __future__ import annotations

import math

import pytest
from app_helpers import build, problems_of
from hypothesis import given, settings
from hypothesis import strategies as st

from ivpc.runtime.apps.contact_mgr import ContactMgr, cpa_distance
from ivpc.runtime.moosdb import Message, MoosApp, Scheduler

BERTA = """AppTick = 2
ALERT_RANGE     = 55
ALERT_CPA_RANGE = 70
CONTACT_MAX_AGE = 3600
DISPLAY_RADII   = false
ALERT = var=CONTACT_INFO, val="name=avd_$[VNAME] # contact=$[VNAME]"
"""


class Traffic(MoosApp):
    """Ownship parked at the origin; contacts reported along straight tracks: name -> (x0, y0, hdg, spd)."""

    def __init__(self, tracks: dict[str, tuple[float, float, float, float]], own: tuple[float, float, float, float]
                 = (0.0, 0.0, 0.0, 0.0)) -> None:
        super().__init__("traffic", 2.0)
        self.tracks = tracks
        self.own = own

    def iterate(self) -> None:
        t = self.now()
        ox, oy, oh, os = self.own
        self.notify("NAV_X", ox + os * math.sin(math.radians(oh)) * t)
        self.notify("NAV_Y", oy + os * math.cos(math.radians(oh)) * t)
        self.notify("NAV_HEADING", oh)
        self.notify("NAV_SPEED", os)
        for name, (x0, y0, hdg, spd) in self.tracks.items():
            x = x0 + spd * math.sin(math.radians(hdg)) * t
            y = y0 + spd * math.cos(math.radians(hdg)) * t
            self.notify("NODE_REPORT", f"NAME={name},TYPE=KAYAK,X={x:.2f},Y={y:.2f},SPD={spd:.2f},HDG={hdg:.2f},"
                                       f"DEPTH=0.00,UTC_TIME={t:.2f}")


def community(body: str, traffic: Traffic, community_name: str = "henry") -> tuple[Scheduler, list[Message]]:
    sched = Scheduler()
    sched.add(traffic)
    sched.add(build("pBasicContactMgr", body, community=community_name))
    posts: list[Message] = []
    sched.db.observers.append(lambda m: posts.append(m) if m.source == "pBasicContactMgr" else None)
    return sched, posts


def alerts(posts: list[Message], var: str = "CONTACT_INFO") -> list[tuple[float, str | float]]:
    return [(m.time, m.value) for m in posts if m.var == var]


def test_alert_fires_once_when_the_contact_enters_the_alert_range() -> None:
    # gilda closes from the east at 2 m/s; with ALERT_CPA_TIME 0 the CPA test is the range test.
    sched, posts = community(BERTA, Traffic({"gilda": (100.0, 0.0, 270.0, 2.0)}))
    sched.run_until(40.0)
    fired = alerts(posts)
    # Range 100 - 2t < 55 first at t = 23 (the manager ticks at 2 Hz).
    assert fired == [(23.0, "name=avd_gilda#contact=gilda")]
    assert sched.db.value("CONTACTS_ALERTED") == "gilda"


def test_cpa_alert_for_a_closing_contact_but_not_an_opening_one() -> None:
    body = BERTA + "ALERT_CPA_TIME = 30\n"
    closing, posts = community(body, Traffic({"closing": (65.0, 0.0, 270.0, 1.0)}))
    closing.run_until(1.0)
    # At 65 m (inside the 70 m CPA range) and closing: CPA within 30 s is below 55 m.
    assert alerts(posts) == [(0.0, "name=avd_closing#contact=closing")]
    opening, posts = community(body, Traffic({"opening": (65.0, 0.0, 90.0, 1.0)}))
    opening.run_until(5.0)
    assert alerts(posts) == []
    outside, posts = community(body, Traffic({"far": (75.0, 0.0, 270.0, 0.1)}))
    outside.run_until(1.0)
    assert alerts(posts) == []  # beyond the CPA range: only the plain range test applies


def test_var_templating_and_macros() -> None:
    body = BERTA.replace('ALERT = var=CONTACT_INFO, val="name=avd_$[VNAME] # contact=$[VNAME]"',
                         'ALERT = var=ALERT_$[VTYPE], val="$[VNAME],$[X],$[Y],$[HDG],$[SPD],$[DEP],$[UTIME]"')
    sched, posts = community(body, Traffic({"gus": (0.0, 50.0, 180.0, 1.5)}))
    sched.run_until(0.0)
    assert alerts(posts, "ALERT_KAYAK") == [(0.0, "gus,0,50,180,1.5,0,0")]


def test_resolved_contact_returns_to_unalerted_and_alerts_again() -> None:
    sched, posts = community(BERTA, Traffic({"gilda": (40.0, 0.0, 0.0, 0.0)}))
    sched.run_until(2.0)
    assert len(alerts(posts)) == 1
    assert sched.db.value("CONTACTS_ALERTED") == "gilda"
    sched.db.publish(Message("CONTACT_RESOLVED", "gilda", "pHelmIvP", 2.0))
    sched.run_until(2.5)
    # Still inside 55 m: alerted again at the next tick after resolution.
    assert alerts(posts)[-1] == (2.5, "name=avd_gilda#contact=gilda") and len(alerts(posts)) == 2
    mgr = next(a for a in sched.apps if isinstance(a, ContactMgr))
    assert (2.5, "Resolved: gilda") in mgr.alert_log


def test_resolution_far_away_then_reapproach() -> None:
    """Berta M3: the avoid behavior resolves beyond 75 m; a later approach within 55 m re-alerts."""
    sched, posts = community(BERTA, Traffic({"gilda": (50.0, -200.0, 0.0, 2.0)}))
    sched.run_until(150.0)  # passes by ownship around t=100
    assert len(alerts(posts)) == 1
    sched.db.publish(Message("CONTACT_RESOLVED", "gilda", "pHelmIvP", 150.0))
    sched.run_until(160.0)
    assert sched.db.value("CONTACTS_UNALERTED") == "gilda" and len(alerts(posts)) == 1


def test_lists_are_posted_only_on_change_and_recap_format() -> None:
    sched, posts = community(BERTA, Traffic({"delta": (300.0, 0.0, 0.0, 0.0), "gus": (0.0, 40.0, 0.0, 0.0)}))
    sched.run_until(10.0)
    lists = [(m.var, m.value) for m in posts if m.var in ("CONTACTS_LIST", "CONTACTS_ALERTED", "CONTACTS_UNALERTED")]
    # delta is reported first, then gus; gus alerts at once.
    assert lists == [("CONTACTS_LIST", "delta,gus"), ("CONTACTS_ALERTED", "gus"), ("CONTACTS_UNALERTED", "delta")]
    assert sched.db.value("CONTACTS_RECAP") == "name=delta,age=0.0,range=300.0 # name=gus,age=0.0,range=40.0"


def test_ownship_reports_are_ignored_and_old_contacts_retire() -> None:
    body = BERTA.replace("CONTACT_MAX_AGE = 3600", "CONTACT_MAX_AGE = 5")
    sched, posts = community(body, Traffic({"henry": (10.0, 0.0, 0.0, 0.0), "gilda": (500.0, 0.0, 0.0, 0.0)}))
    sched.run_until(3.0)
    assert sched.db.value("CONTACTS_LIST") == "gilda" and alerts(posts) == []
    traffic = sched.apps[0]
    assert isinstance(traffic, Traffic)
    traffic.tracks = {}
    sched.run_until(9.0)
    assert sched.db.value("CONTACTS_RETIRED") == "gilda"
    assert sched.db.value("CONTACTS_LIST") == ""


def test_default_ranges_are_a_kilometre() -> None:
    sched, posts = community('ALERT = var=HELLO, val=$[VNAME]', Traffic({"far": (990.0, 0.0, 0.0, 0.0)}))
    sched.run_until(0.0)
    assert alerts(posts, "HELLO") == [(0.0, "far")]


def test_per_alert_ranges() -> None:
    # Two alerts need two ids: lines with the same id (or none) make one alert, as in today's app.
    body = ("ALERT_RANGE = 100\nALERT = id=near, var=NEAR, val=$[VNAME], alert_range=20\n"
            "ALERT = id=mid, var=MID, val=$[VNAME]")
    sched, posts = community(body, Traffic({"c": (50.0, 0.0, 0.0, 0.0)}))
    sched.run_until(1.0)
    assert alerts(posts, "MID") == [(0.0, "c")] and alerts(posts, "NEAR") == []


def test_display_radii_posts_two_polygons() -> None:
    sched, posts = community(BERTA.replace("DISPLAY_RADII   = false", "DISPLAY_RADII = true"), Traffic({}))
    sched.run_until(0.0)
    polygons = [str(m.value) for m in posts if m.var == "VIEW_POLYGON"]
    assert len(polygons) == 2 and polygons[0].endswith("label=henry_alert_range")


def test_cpa_distance() -> None:
    assert cpa_distance((0, 0, 0, 0), (100, 0, 270, 2), 30) == pytest.approx(40.0)
    assert cpa_distance((0, 0, 0, 0), (100, 0, 270, 2), 100) == pytest.approx(0.0)
    assert cpa_distance((0, 0, 0, 0), (100, 0, 90, 2), 100) == pytest.approx(100.0)
    assert cpa_distance((0, 0, 90, 1), (100, 10, 270, 1), 100) == pytest.approx(10.0)


def test_bad_alert_is_dropped() -> None:
    problems = problems_of("pBasicContactMgr", "ALERT = val=x\nALERT = var=A, val=b, alert_range=near\nALERT_RANGE = far")
    assert [p.code.code for p in problems] == ["R102", "R102", "R100"]


@settings(max_examples=60, deadline=None)
@given(own=st.tuples(st.floats(-500, 500), st.floats(-500, 500), st.floats(0, 360), st.floats(0, 5)),
       other=st.tuples(st.floats(-500, 500), st.floats(-500, 500), st.floats(0, 360), st.floats(0, 5)),
       horizon=st.floats(0, 120))
def test_cpa_distance_is_the_minimum_over_sampled_times(own: tuple[float, float, float, float],
                                                         other: tuple[float, float, float, float], horizon: float) -> None:
    def gap(t: float) -> float:
        ox = own[0] + own[3] * math.sin(math.radians(own[2])) * t
        oy = own[1] + own[3] * math.cos(math.radians(own[2])) * t
        cx = other[0] + other[3] * math.sin(math.radians(other[2])) * t
        cy = other[1] + other[3] * math.cos(math.radians(other[2])) * t
        return math.hypot(cx - ox, cy - oy)

    sampled = min(gap(horizon * k / 2000) for k in range(2001))
    cpa = cpa_distance(own, other, horizon)
    assert cpa <= sampled + 1e-6
    assert cpa >= sampled - 10.0 * horizon / 2000 - 1e-6  # the grid misses the minimum by at most one step


def test_each_alert_fires_once_at_its_own_range() -> None:
    # Two alerts need two ids: lines with the same id (or none) make one alert, as in today's app.
    body = ("ALERT_RANGE = 100\nALERT = id=near, var=NEAR, val=$[VNAME], alert_range=20\n"
            "ALERT = id=mid, var=MID, val=$[VNAME]")
    sched, posts = community(body, Traffic({"c": (60.0, 0.0, 270.0, 2.0)}))
    sched.run_until(40.0)
    # MID at once (60 m < 100 m); NEAR when the range drops below 20 m (t > 20); each once.
    assert alerts(posts, "MID") == [(0.0, "c")]
    assert alerts(posts, "NEAR") == [(20.5, "c")]

"""pContactMgrV20: alerts by id (block lines and the helm's BCM_ALERT_REQUEST), on and off flags by
range and CPA, hold for the helm, retirement, summaries."""

from __future__ import annotations

from app_helpers import build, problems_of
from test_contact_mgr import Traffic

from ivpc.runtime.apps.contact_mgr_v20 import AlertSpec, ContactMgrV20, add_alert
from ivpc.runtime.moosdb import Message, Scheduler

BLOCK = """AppTick = 2
alert = id=avd, var=CONTACT_INFO, val="name=avd_$[VNAME] # contact=$[VNAME]"
alert = id=avd, alert_range=55, cpa_range=70, off_flag=RESOLVED=$[VNAME]
"""


def community(body: str, traffic: Traffic, name: str = "henry") -> tuple[Scheduler, list[Message]]:
    sched = Scheduler()
    sched.add(traffic)
    sched.add(build("pContactMgrV20", body, community=name))
    posts: list[Message] = []
    sched.db.observers.append(lambda m: posts.append(m) if m.source == "pContactMgrV20" else None)
    return sched, posts


def values(posts: list[Message], var: str) -> list[tuple[float, str | float]]:
    return [(m.time, m.value) for m in posts if m.var == var]


def test_alert_on_entering_the_range_and_off_flag_on_leaving_it() -> None:
    # gilda passes 30 m east of ownship, southbound at 2 m/s: closest at t=50.
    sched, posts = community(BLOCK, Traffic({"gilda": (30.0, 100.0, 180.0, 2.0)}))
    sched.run_until(120.0)
    on = values(posts, "CONTACT_INFO")
    assert [v for _, v in on] == ["name=avd_gilda#contact=gilda"]
    # Inside cpa_range (70 m) with a CPA of 30 m < alert_range: on as soon as the range is below 70
    # (sqrt(30^2 + (100 - 2t)^2) < 70 from t = 18.4; the manager ticks at 2 Hz).
    assert on[0][0] == 18.5
    off = values(posts, "RESOLVED")
    # Off once both the range and the CPA exceed alert_range (opening: the CPA is the present range,
    # sqrt(30^2 + (2t - 100)^2) > 55 from t = 73.05).
    assert off == [(73.5, "gilda")]


def test_range_alert_without_a_closing_cpa() -> None:
    # Opening at 1 m/s from 50 m: inside alert_range at once; off when the range (= the CPA) passes 55.
    sched, posts = community(BLOCK, Traffic({"gus": (0.0, 50.0, 0.0, 1.0)}))
    sched.run_until(30.0)
    assert values(posts, "CONTACT_INFO") == [(0.0, "name=avd_gus#contact=gus")]
    assert [t for t, _ in values(posts, "RESOLVED")] == [5.5]


def test_no_alert_far_away_or_when_the_cpa_stays_wide() -> None:
    sched, posts = community(BLOCK, Traffic({"far": (0.0, 65.0, 90.0, 2.0)}))
    sched.run_until(10.0)  # inside 70 m but crossing ahead and opening: CPA 65 m > 55
    assert values(posts, "CONTACT_INFO") == []


def test_an_alert_without_a_range_never_fires() -> None:
    body = 'alert = id=avd, var=CONTACT_INFO, val="name=$[VNAME]"\n'
    sched, posts = community(body, Traffic({"gus": (0.0, 10.0, 0.0, 0.0)}))
    sched.run_until(5.0)
    assert values(posts, "CONTACT_INFO") == []


def test_the_helm_asks_for_its_alert() -> None:
    """A colregs template's BCM_ALERT_REQUEST adds the alert the block did not have."""
    sched, posts = community("AppTick = 2\n", Traffic({"gilda": (0.0, 50.0, 180.0, 1.0)}))
    sched.run_until(0.0)
    sched.db.publish(Message("BCM_ALERT_REQUEST", "id=avdcol_, on_flag=CONTACT_INFO=name=$[VNAME] # contact=$[VNAME],"
                                                  "alert_range=60, cpa_range=70", "pHelmIvP", 0.0))
    sched.run_until(2.0)
    assert values(posts, "CONTACT_INFO") == [(0.5, "name=gilda # contact=gilda")]
    assert sched.db.value("CONTACTS_ALERTED") == "(gilda,avdcol_)"
    assert sched.db.value("CONTACTS_COUNT") == 1.0


def test_hold_alerts_until_the_helm_drives() -> None:
    body = BLOCK + "hold_alerts_for_helm = true\n"
    sched, posts = community(body, Traffic({"gus": (0.0, 20.0, 0.0, 0.0)}))
    sched.run_until(5.0)
    assert values(posts, "CONTACT_INFO") == []
    sched.db.publish(Message("IVPHELM_STATE", "DRIVE", "pHelmIvP", 5.0))
    sched.run_until(6.0)
    assert len(values(posts, "CONTACT_INFO")) == 1


def test_ranges_adjust_each_other_and_lines_merge_by_id() -> None:
    alerts: dict[str, AlertSpec] = {}
    assert add_alert(alerts, "id=a, cpa_range=50") is None
    assert add_alert(alerts, "id=a, alert_range=80") is None  # raises cpa_range to 80
    assert (alerts["a"].alert_range, alerts["a"].cpa_range) == (80.0, 80.0)
    assert add_alert(alerts, "id=a, cpa_range=30") is None  # lowers alert_range to 30
    assert (alerts["a"].alert_range, alerts["a"].cpa_range) == (30.0, 30.0)
    assert add_alert(alerts, "id=a, var=X, val=1, on_flag=X=1") is None
    assert alerts["a"].on_flags == [("X", "1")]  # the same flag twice is kept once
    assert add_alert(alerts, "id=a, action=disable") is None and alerts["a"].disabled
    assert add_alert(alerts, "id=a, colour=red") == "unhandled alert config component: colour"


def test_a_stale_contact_is_retired() -> None:
    class Once(Traffic):
        def iterate(self) -> None:
            if self.now() < 1.0:
                super().iterate()

    sched, posts = community(BLOCK + "contact_max_age = 10\n", Once({"gus": (0.0, 20.0, 0.0, 0.0)}))
    sched.run_until(15.0)
    assert sched.db.value("CONTACTS_RETIRED") == "gus" and sched.db.value("CONTACTS_LIST") == ""
    mgr = next(a for a in sched.apps if isinstance(a, ContactMgrV20))
    assert mgr.contacts == {}


def test_bad_alert_and_decay_lines_are_reported() -> None:
    problems = problems_of("pContactMgrV20", "alert = id=a, colour=red\ndecay = 30\n")
    assert [p.message for p in problems][0] == "alert: unhandled alert config component: colour"
    assert problems[1].message.startswith("`decay = 30`") and "the default 15,30 is used" in problems[1].message

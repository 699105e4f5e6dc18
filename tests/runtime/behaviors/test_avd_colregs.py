"""BHV_AvdColregsV17/V19/V22 in scripted encounters: the COLREGS mode each geometry gets, the
manoeuvre the function prefers, the weight by range, completion, and what the behavior posts.

Ownship starts at 0,0 heading north; the contact is placed and moved by the test. Closed loops
move ownship each second along the best decision of the behavior's function plus a transit
preference (hold the starting course and speed, weight 50, as a waypoint behavior would pull); the
contact keeps its course.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from ivpc.runtime.behaviors.avd_colregs import AvdColregsV17, AvdColregsV19, AvdColregsV22, mode_index
from ivpc.runtime.coupler import evaluate_on_grid
from ivpc.runtime.ivpfunction import IvPFunction

from .conftest import FakeHelm, best_point

BASE = {"contact": "henry", "pwt_outer_dist": "100", "pwt_inner_dist": "50", "completed_dist": "120",
        "min_util_cpa_dist": "10", "max_util_cpa_dist": "30", "post_per_contact_info": "true"}


def _first(make, contact, own=(0.0, 0.0, 0.0, 2.0), cls=AvdColregsV22, **params):
    bhv, helm = make(cls, {**BASE, **params})
    helm.nav(own[0], own[1], heading=own[2], speed=own[3])
    helm.contact("henry", *contact[:2], heading=contact[2], speed=contact[3])
    return bhv, helm, helm.step(bhv)


def _relative(course: float, reference: float) -> float:
    """course - reference in (-180, 180]: > 0 is a turn to starboard."""
    return (course - reference + 180.0) % 360.0 - 180.0


def _with_transit(function: IvPFunction, course: float, speed: float) -> tuple[float, float]:
    """The best (course, speed) of the behavior's function plus a transit preference of weight 50."""
    grid, _ = evaluate_on_grid(function)
    crs_var, spd_var = function.domain.vars
    courses = np.array([crs_var.value(i) for i in range(crs_var.points)])
    speeds = np.array([spd_var.value(i) for i in range(spd_var.points)])
    off = np.abs((courses - course + 180.0) % 360.0 - 180.0)
    pref = (100 - 100 * off / 180)[:, None] * 0.8 + (100 - 25 * np.abs(speeds - speed))[None, :] * 0.2
    total = function.pwt * np.nan_to_num(grid) + 50 * pref
    i, j = np.unravel_index(int(np.argmax(total)), total.shape)
    return float(courses[i]), float(speeds[j])


def _closed_loop(bhv, helm: FakeHelm, own, contact, seconds: int):
    """Ownship follows the best decision; returns (ranges, modes, decisions, done_at)."""
    ox, oy, oh, ov = own
    transit = (oh, ov)
    cx, cy, ch, cv = contact
    ranges, modes, decisions = [], [], []
    done_at = None
    for t in range(seconds):
        helm.nav(ox, oy, heading=oh, speed=ov)
        helm.contact("henry", cx, cy, heading=ch, speed=cv)
        step = helm.step(bhv)
        modes.append(f"{bhv.avoid_mode}:{bhv.avoid_submode}")
        if step.completed:
            done_at = t
            break
        if step.function is not None:
            oh, ov = _with_transit(step.function, *transit)
            decisions.append((modes[-1], oh, ov))
        else:
            oh, ov = transit
        ox += ov * math.sin(math.radians(oh))
        oy += ov * math.cos(math.radians(oh))
        cx += cv * math.sin(math.radians(ch))
        cy += cv * math.cos(math.radians(ch))
        ranges.append(math.dist((ox, oy), (cx, cy)))
    return ranges, modes, decisions, done_at


# --- which rule each encounter gets -----------------------------------------------------------


@pytest.mark.parametrize(("contact", "own", "mode", "submode"), [
    ((0, 90, 180, 2), (0, 0, 0, 2), "headon", "none"),              # rule 14: bow to bow
    ((60, 60, 270, 2), (0, 0, 0, 2), "giveway", "stern"),           # rule 15/16: contact on starboard
    ((-60, 60, 90, 2), (0, 0, 0, 2), "standon", "stern"),           # rule 17: contact on port, crosses behind
    ((0, 40, 0, 1), (0, 0, 0, 3), "overtaking", "port"),            # rule 13: ownship overtakes
    ((-5, 40, 0, 1), (0, 0, 0, 3), "overtaking", "starboard"),      # ... contact a little to port
    ((0, -40, 0, 3), (0, 0, 0, 1), "standon_ot", "port"),           # rule 13/17: ownship is overtaken
    ((90, 0, 180, 2), (0, 0, 0, 2), "cpa", "none"),                 # abeam, opening: no rule, plain CPA
])
def test_each_encounter_gets_its_colregs_mode(make, contact, own, mode, submode) -> None:
    bhv, _, step = _first(make, contact, own)
    assert (bhv.avoid_mode, bhv.avoid_submode) == (mode, submode)
    assert step.last("COLREGS_AVOID_MODE_HENRY") == (mode if submode == "none" else f"{mode}:{submode}")
    assert step.last("COLREGS_AVOID_IX_HENRY") == mode_index(mode, submode)
    assert step.function is not None and step.errors == []


def test_head_on_turns_to_starboard(make) -> None:
    _, _, step = _first(make, (0, 90, 180, 2))
    assert step.function is not None
    decision = best_point(step.function)
    assert 20 <= _relative(decision["course"], 0.0) <= 180  # a clear turn to starboard, never to port


def test_head_on_closed_loop_passes_port_to_port_and_completes(make) -> None:
    bhv, helm = make(AvdColregsV22, BASE)
    ranges, modes, decisions, done_at = _closed_loop(bhv, helm, (0, 0, 0, 2), (0, 90, 180, 2), 200)
    assert modes[0] == "headon:none"
    assert min(ranges) > 10  # never inside the collision distance
    headon = [c for mode, c, _ in decisions if mode == "headon:none"]
    assert len(headon) >= 10
    assert all(_relative(c, 0.0) > 0 for c in headon[:10])  # it turns to starboard, never to port
    assert done_at is not None and ranges[-1] >= 1.1 * 120 - 5  # completes beyond 1.1 x completed_dist


def test_give_way_passes_astern_of_the_contact(make) -> None:
    """Contact on the starboard bow crossing right to left: ownship keeps out of its way and, if it
    crosses the contact's track at all, crosses astern of it."""
    bhv, helm = make(AvdColregsV22, BASE)
    own, contact = (0.0, 0.0, 0.0, 2.0), (60.0, 60.0, 270.0, 2.0)
    ranges, modes, decisions, _ = _closed_loop(bhv, helm, own, contact, 120)
    assert modes[0] == "giveway:stern"
    assert min(ranges) > 10
    # Ownship never goes ahead of the contact: replay both tracks and check, at each instant ownship
    # is north of the contact's track (y=60), that the contact is already west of it.
    ox, oy = 0.0, 0.0
    cx = 60.0
    for _, course, speed in decisions:
        ox += speed * math.sin(math.radians(course))
        oy += speed * math.cos(math.radians(course))
        cx -= 2.0
        if oy >= 60.0:
            assert cx < ox, "ownship crossed the contact's track ahead of it"


def test_stand_on_holds_course_and_speed(make) -> None:
    bhv, helm, step = _first(make, (-60, 60, 90, 2))
    assert step.function is not None
    decision = best_point(step.function)
    assert abs(_relative(decision["course"], 0.0)) <= 2 and decision["speed"] == pytest.approx(2.0, abs=0.21)
    assert (bhv.osh_orig_standon, bhv.spd_orig_standon) == (0.0, 2.0)  # what it holds: the course on entering


def test_stand_on_in_extremis_takes_action(make) -> None:
    """Inside max_util_cpa_dist with a present CPA below min_util_cpa_dist, stand-on is in extremis:
    the function is plain CPA avoidance, which no longer prefers holding course."""
    bhv, _, step = _first(make, (-20, 20, 90, 2))
    assert (bhv.avoid_mode, bhv.avoid_submode) == ("standon", "inextremis")
    assert step.function is not None
    decision = best_point(step.function)
    assert (abs(_relative(decision["course"], 0.0)) > 5) or decision["speed"] != pytest.approx(2.0, abs=0.21)


def test_overtaking_never_runs_into_the_slower_contact(make, util) -> None:
    for contact, submode in (((0, 40, 0, 1), "port"), ((-5, 40, 0, 1), "starboard")):
        bhv, helm, step = _first(make, contact, (0, 0, 0, 3))
        assert step.function is not None
        assert util(step.function, course=0, speed=3) == pytest.approx(0, abs=1e-6)  # holding course at full speed collides
        assert util(step.function, course=0, speed=1) == pytest.approx(100)  # falling in behind it is all clear
        bhv, helm = make(AvdColregsV22, BASE)
        ranges, modes, _, _ = _closed_loop(bhv, helm, (0, 0, 0, 3), contact, 60)
        assert min(ranges) > 10
        assert {m for m in modes if m.startswith("overtaking")} == {f"overtaking:{submode}"}


def test_headon_only_makes_the_other_rules_plain_cpa(make) -> None:
    bhv, _, _ = _first(make, (60, 60, 270, 2), headon_only="true")
    assert bhv.avoid_mode == "cpa"
    bhv, _, _ = _first(make, (0, 90, 180, 2), headon_only="true")
    assert bhv.avoid_mode == "headon"


def test_v17_cannot_build_its_give_way_function(make) -> None:
    """Today's V17 passes AOF_R16 a parameter it refuses: BHV_ERROR, no function (the helm all-stops)."""
    bhv, _, step = _first(make, (60, 60, 270, 2), cls=AvdColregsV17)
    assert bhv.avoid_mode == "giveway"
    assert step.function is None
    assert any(e.startswith("Unable to init AOF_R16") for e in step.errors)
    _, _, step = _first(make, (60, 60, 270, 2), cls=AvdColregsV19)
    assert step.function is not None and step.errors == []


# --- weight, completion -----------------------------------------------------------------------


@pytest.mark.parametrize(("y", "relevance"), [(40, 1.0), (50, 1.0), (75, 0.5), (100, 0.0), (110, 0.0)])
def test_weight_is_graded_between_inner_and_outer_range(make, y, relevance) -> None:
    _, _, step = _first(make, (0, y, 180, 2))
    assert step.last("COL22_RELEVANCE_HENRY") == pytest.approx(relevance)
    if relevance == 0:
        assert step.function is None
    else:
        assert step.function is not None and step.function.pwt == pytest.approx(100 * relevance)


def test_completion_range_per_version(make) -> None:
    for cls, y, done in ((AvdColregsV22, 131, False), (AvdColregsV22, 133, True),
                         (AvdColregsV17, 119, False), (AvdColregsV17, 121, True)):
        _, _, step = _first(make, (0, y, 0, 2), cls=cls)
        assert step.completed is done, (cls.KIND, y)


def test_exit_filter_completes_on_a_filtered_contact(make) -> None:
    bhv, helm = make(AvdColregsV22, {**BASE, "match_group": "red", "exit_on_filter_group": "true"})
    helm.nav(0, 0, heading=0, speed=2)
    helm.contact("henry", 0, 90, heading=180, speed=2)
    helm.set(HENRY_NAV_GROUP="blue")
    assert helm.step(bhv).completed


# --- posts -------------------------------------------------------------------------------------


def test_template_asks_the_contact_manager_for_alerts(make) -> None:
    bhv, helm = make(AvdColregsV22, {"pwt_outer_dist": "80", "completed_dist": "100", "match_type": "kayak"},
                     name="avdcol_")
    bhv.templating, bhv.updates_var = "spawn", "CONTACT_INFO"  # as the engine sets them from the block
    helm.nav(0, 0, heading=0, speed=2)
    step = helm.step(bhv, runnable=False)
    request = step.last("BCM_ALERT_REQUEST")
    assert isinstance(request, str)
    assert request.startswith("id=avdcol_, on_flag=CONTACT_INFO=name=$[VNAME] # contact=$[VNAME],")
    assert "alert_range=80" in request and "cpa_range=100" in request and "match_type=kayak" in request
    bhv, helm = make(AvdColregsV22, {"contact": "henry"}, name="avdcol_henry")
    bhv.templating, bhv.updates_var, bhv.spawned = "spawn", "CONTACT_INFO", True
    helm.nav(0, 0)
    assert helm.step(bhv, runnable=False).last("BCM_ALERT_REQUEST") is None  # an instance spawned later: none
    bhv, helm = make(AvdColregsV22, {"no_alert_request": "true"})
    bhv.templating, bhv.updates_var = "spawn", "CONTACT_INFO"
    helm.nav(0, 0)
    assert helm.step(bhv, runnable=False).last("BCM_ALERT_REQUEST") is None


def test_versions_post_their_own_status(make) -> None:
    _, _, v19 = _first(make, (0, 90, 180, 2), cls=AvdColregsV19, post_per_contact_info="false")
    assert v19.last("COL19_RELEVANCE") == pytest.approx(0.2)  # range 90 between inner 50 and outer 100
    assert v19.last("AVD_INFO") == "V19 CN:henry  Mode:headon:none"
    assert any(var == "VIEW_SEGLIST" for var, _ in v19.posts)
    _, _, v22 = _first(make, (0, 90, 180, 2), post_per_contact_info="false")
    assert v22.last("COL22_RELEVANCE_HENRY") is None  # V22 posts per-contact info only when asked
    assert v22.last("AVD_INFO") is None

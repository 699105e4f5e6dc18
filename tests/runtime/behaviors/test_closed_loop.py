"""Behaviors in a closed loop: each step the IvP solver combines their functions, a point-mass
vehicle follows the decision exactly, and the outcome is what a user would see on the map."""

from __future__ import annotations

import math

from ivpc.runtime.behavior import Behavior
from ivpc.runtime.behaviors._common import project
from ivpc.runtime.behaviors.avoid_collision import AvoidCollision
from ivpc.runtime.behaviors.loiter import Loiter
from ivpc.runtime.behaviors.station_keep import StationKeep
from ivpc.runtime.behaviors.waypoint import Waypoint
from ivpc.runtime.coupler import expand_to_domain
from ivpc.runtime.ivpfunction import DomainVar, IvPDomain
from ivpc.runtime.solver import Solver
from ivpc.runtime.zaic import BuildError

from .conftest import FakeHelm, configure

DOMAIN = IvPDomain((DomainVar("course", 0.0, 359.0, 360), DomainVar("speed", 0.0, 4.0, 21)))


def _build(helm: FakeHelm, cls: type[Behavior], name: str, params: dict[str, str], pwt: float = 100.0) -> Behavior:
    bhv = cls(helm, DOMAIN.sub(cls.DOMAIN_NEEDS) or DOMAIN)
    bhv.name, bhv.pwt = name, pwt
    configure(bhv, params)
    return bhv


def fly(behaviors: list[Behavior], helm: FakeHelm, start: tuple[float, float], seconds: int,
        contact: tuple[float, float, float, float] | None = None, dt: float = 1.0):
    """Returns the ownship track and the contact track (if any)."""
    x, y = start
    heading, speed = 0.0, 0.0
    track, contact_track = [], []
    for step in range(seconds):
        helm.nav(x, y, heading=heading, speed=speed)
        if contact is not None:
            cx, cy = project(contact[0], contact[1], contact[2], contact[3] * step * dt)
            helm.contact("henry", cx, cy, heading=contact[2], speed=contact[3])
            contact_track.append((cx, cy))
        functions = []
        for bhv in behaviors:
            result = helm.step(bhv, dt=0.0)
            if result.function is not None:
                full = expand_to_domain(result.function, DOMAIN)
                assert not isinstance(full, BuildError)
                functions.append(full)
        helm.time += dt
        if helm.completions:
            break  # the engine retires a completed (non-perpetual) behavior
        if functions:
            decision = Solver(DOMAIN, functions).solve()
            heading, speed = decision.point
        else:
            speed = 0.0
        x, y = project(x, y, heading, speed * dt)
        track.append((x, y))
    return track, contact_track


def test_waypoint_survey_visits_every_point_and_completes() -> None:
    helm = FakeHelm()
    points = [(0.0, 100.0), (100.0, 100.0), (100.0, 0.0), (0.0, 0.0)]
    waypoint = _build(helm, Waypoint, "survey", {"points": ":".join(f"{x:g},{y:g}" for x, y in points),
                                                 "speed": "2", "capture_radius": "5", "slip_radius": "10"})
    track, _ = fly([waypoint], helm, (0.0, -20.0), 400)
    for px, py in points:
        assert min(math.dist(p, (px, py)) for p in track) < 10.0
    assert helm.completions == 1 and len(track) < 400


def test_head_on_encounter_is_avoided() -> None:
    def encounter(with_avoidance: bool) -> float:
        helm = FakeHelm()
        behaviors = [_build(helm, Waypoint, "transit", {"points": "0,400", "speed": "2", "capture_radius": "5"})]
        if with_avoidance:
            behaviors.append(_build(helm, AvoidCollision, "avd_henry", {
                "contact": "henry", "pwt_inner_dist": "30", "pwt_outer_dist": "120", "min_util_cpa_dist": "10",
                "max_util_cpa_dist": "40", "pwt_grade": "linear", "time_on_leg": "60"}, pwt=300.0))
        track, contact_track = fly(behaviors, helm, (0.0, 0.0), 120, contact=(0.0, 300.0, 180.0, 2.0))
        return min(math.dist(a, b) for a, b in zip(track, contact_track, strict=True))

    assert encounter(False) < 5.0
    assert encounter(True) > 20.0


def test_station_keep_converges_inside_the_inner_radius() -> None:
    helm = FakeHelm()
    station = _build(helm, StationKeep, "station", {"station_pt": "50,-80", "inner_radius": "4",
                                                   "outer_radius": "15"})
    track, _ = fly([station], helm, (0.0, 0.0), 120)
    assert all(math.dist(p, (50.0, -80.0)) < 6.0 for p in track[-20:])


def test_loiter_circulates_clockwise_around_the_polygon() -> None:
    helm = FakeHelm()
    loiter = _build(helm, Loiter, "loiter", {"polygon": "format=radial, x=0, y=0, radius=60, pts=8",
                                             "speed": "2", "capture_radius": "5", "slip_radius": "12"})
    track, _ = fly([loiter], helm, (0.0, -200.0), 700)
    # after acquisition the bearing from the centre keeps increasing (clockwise) round the loop
    bearings = [math.degrees(math.atan2(x, y)) % 360 for x, y in track[200:]]
    steps = [(b - a + 540) % 360 - 180 for a, b in zip(bearings, bearings[1:], strict=False)]
    assert sum(steps) > 360  # at least one full clockwise lap
    assert sum(1 for s in steps if s < -1) < len(steps) / 20
    assert all(40 < math.hypot(x, y) < 80 for x, y in track[200:])

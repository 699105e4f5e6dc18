"""BHV_LegRun, BHV_ZigZag, BHV_FixedTurn and BHV_HSLine driven by scripted navigation.

A small closed loop (`fly`): each step the behavior's function is solved, and a vehicle that turns
at most `turn_rate` degrees a second at the chosen speed follows the decision. The turn paths of
LegRun are compared with the real MOOS-IvP's (tests/data/legrun_turns.json, computed by today's
lib_bhvutil/lib_turngeo on the same parameters).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import pytest

from ivpc.runtime.behavior import Behavior
from ivpc.runtime.behaviors._common import angle180, project
from ivpc.runtime.behaviors.fixed_turn import FixedTurn
from ivpc.runtime.behaviors.hs_line import HSLine
from ivpc.runtime.behaviors.leg_run import LegRun, LegShape
from ivpc.runtime.behaviors.zig_zag import ZigZag
from ivpc.runtime.coupler import expand_to_domain
from ivpc.runtime.ivpfunction import DomainVar, IvPDomain
from ivpc.runtime.solver import Solver
from ivpc.runtime.zaic import BuildError

from .conftest import FakeHelm, Step, configure

DOMAIN = IvPDomain((DomainVar("course", 0.0, 359.0, 360), DomainVar("speed", 0.0, 4.0, 21)))
TURNS = Path(__file__).resolve().parents[2] / "data" / "legrun_turns.json"


@dataclass
class Flight:
    helm: FakeHelm
    behavior: Behavior
    track: list[tuple[float, float, float]] = field(default_factory=list)
    steps: list[Step] = field(default_factory=list)
    modes: list[str] = field(default_factory=list)  # LegRun's mode after each step

    def values(self, var: str) -> list[object]:
        return [v for step in self.steps for v in step.values(var)]

    def flags(self) -> list[str]:
        return [f for step in self.steps for f in step.flags]


def build(cls: type[Behavior], params: dict[str, str]) -> tuple[Behavior, FakeHelm]:
    helm = FakeHelm()
    sub = DOMAIN.sub(cls.DOMAIN_NEEDS) if cls.DOMAIN_NEEDS else DOMAIN
    assert sub is not None
    behavior = cls(helm, sub)
    behavior.name = "bhv"
    configure(behavior, params)
    behavior.on_set_param_complete()
    return behavior, helm


def fly(cls: type[Behavior], params: dict[str, str], start: tuple[float, float], seconds: int, *,
        heading: float = 0.0, speed: float = 0.0, turn_rate: float = 1000.0, stop_on_complete: bool = True) -> Flight:
    behavior, helm = build(cls, params)
    flight = Flight(helm, behavior)
    x, y = start
    for _ in range(seconds):
        helm.nav(x, y, heading=heading, speed=speed)
        step = helm.step(behavior)
        flight.steps.append(step)
        flight.modes.append(str(getattr(behavior, "mode", "")))
        assert not step.errors, step.errors
        if step.completed and stop_on_complete:
            break
        if step.function is not None:
            full = expand_to_domain(step.function, DOMAIN)
            assert not isinstance(full, BuildError)
            wanted, speed = Solver(DOMAIN, [full]).solve().point
            change = angle180(wanted - heading)
            heading = (heading + max(-turn_rate, min(turn_rate, change))) % 360
        else:
            speed = 0.0
        x, y = project(x, y, heading, speed)
        flight.track.append((x, y, heading))
    return flight


# ---------------------------------------------------------------------------------------------
# LegRun

LEG = {"p1": "0,-50", "p2": "100,-50", "turn_rad": "15", "speed": "2", "capture_radius": "3", "slip_radius": "10"}


@pytest.mark.parametrize("case", json.loads(TURNS.read_text())["cases"], ids=lambda c: f"{c['params']['p1']}")
def test_turn_paths_are_those_of_the_real_legrun(case: dict[str, object]) -> None:
    behavior, _ = build(LegRun, case["params"])  # type: ignore[arg-type]
    assert isinstance(behavior, LegRun)
    for which in (1, 2):
        ours = behavior.shape.turn(which)
        theirs = case[f"turn{which}"]
        assert isinstance(theirs, list) and len(ours) == len(theirs)
        for (x, y), (rx, ry) in zip(ours, theirs, strict=True):
            assert x == pytest.approx(rx, abs=1e-6) and y == pytest.approx(ry, abs=1e-6)


def test_runs_the_leg_back_and_forth_turning_outside_each_end() -> None:
    flight = fly(LegRun, LEG, (50.0, -40.0), 600, turn_rate=20.0)
    modes = [m for m in flight.values("LR_MODE")]
    assert modes[:5] == ["leg1", "turn1", "leg2", "turn2", "leg1"]
    xs = [x for x, _, _ in flight.track]
    # The turns loop beyond the ends (about 2.7 radii for a zero-width lane switch), then come back.
    assert min(xs) < -30 and max(xs) > 130
    # On the legs after the first turn the vehicle holds the line between the ends.
    first_turn = flight.modes.index("turn1")
    on_legs = [abs(y + 50) for (x, y, _), mode in zip(flight.track[first_turn:], flight.modes[first_turn:], strict=False)
               if 20 < x < 80 and mode.startswith("leg")]
    assert on_legs and max(on_legs) < 3.0
    flags = flight.flags()
    assert flags.count("leg_endflag") >= 3 and flags.count("turn_endflag") >= 2
    assert flags.index("leg1_endflag") < flags.index("turn1_endflag") < flags.index("leg2_endflag")


def test_endflags_after_the_laps_without_completing_and_starts_over() -> None:
    flight = fly(LegRun, {**LEG, "repeat": "1"}, (50.0, -50.0), 900, turn_rate=20.0)
    flags = flight.flags()
    first_end = flags.index("endflag")
    # Two laps (four leg ends, the last with the endflags) and the behavior keeps running.
    assert flags[:first_end].count("leg_endflag") == 4
    assert not any(step.completed for step in flight.steps)
    assert flags.count("endflag") >= 2


@pytest.mark.parametrize(("mode", "first"), [("fixed", "leg1"), ("close_turn", "leg2"), ("far_turn", "leg1")])
def test_init_leg_mode_picks_the_first_leg(mode: str, first: str) -> None:
    flight = fly(LegRun, {**LEG, "init_leg_mode": mode}, (95.0, -45.0), 2)
    assert flight.values("LR_MODE")[0] == first


def test_resume_mode_is_an_error_when_it_starts() -> None:
    behavior, helm = build(LegRun, {**LEG, "init_leg_mode": "resume"})
    helm.nav(0, 0)
    step = helm.step(behavior)
    assert step.errors == ["Bad init leg direction, check init_leg_mode param."] and step.function is None


def test_leg_speeds_apply_from_the_leg_after_the_first() -> None:
    flight = fly(LegRun, {**LEG, "leg_spds": "1, 3"}, (50.0, -50.0), 700, turn_rate=20.0)
    speeds: list[tuple[int, object]] = []
    modes: list[str] = []
    for step in flight.steps:
        mode = step.last("LR_MODE")
        if mode is not None:
            modes.append(str(mode))
        if modes and modes[-1].startswith("leg"):
            speeds.append((len(modes), step.last("LR_NOW_SPD")))
    by_leg: dict[int, set[object]] = {}
    for leg, speed in speeds:
        by_leg.setdefault(leg, set()).add(speed)
    legs = sorted(by_leg)
    assert by_leg[legs[0]] == {2.0}  # the first leg runs at `speed`
    assert by_leg[legs[1]] - {2.0} == {1.0} and by_leg[legs[2]] - {1.0} == {3.0}
    assert 2.0 in by_leg[legs[3]]  # the schedule exhausted: back to `speed`


def test_an_unset_leg_run_warns_and_does_nothing() -> None:
    behavior, helm = build(LegRun, {"p1": "0,0", "p2": "50,0", "speed": "2"})
    assert helm.warnings == ["Invalid or unset legrun"]
    helm.nav(0, 0)
    assert helm.step(behavior).function is None


def test_changing_the_leg_needs_a_leg() -> None:
    behavior, _ = build(LegRun, {"turn_rad": "10"})
    assert behavior.set_param("shift_pt", "10,10") is not None
    assert behavior.set_param("leg_ang", "45") is not None
    behavior, _ = build(LegRun, LEG)
    assert behavior.set_param("shift_pt", "50,50") is None
    assert isinstance(behavior, LegRun) and behavior.shape.centre() == pytest.approx((50.0, 50.0))


def _shape(**settings: object) -> LegShape:
    shape = LegShape()
    shape.p1, shape.p2, shape.radius = (0.0, 0.0), (100.0, 0.0), [15.0, 15.0]
    for name, value in settings.items():
        setattr(shape, name, value)
    return shape


def test_turn_direction_and_bias_shape_the_turn() -> None:
    # Heading west out of p1, a port turn first swings away to starboard (north), then loops round.
    assert _shape().turn(1)[1][1] > 0
    assert _shape(dirs=["star", "star"]).turn(1)[1][1] < 0
    # The loop is centred on the leg's line; a bias of +/-100 moves it wholly to one side.
    plain = [y for _, y in _shape().turn(1)]
    assert min(plain) == pytest.approx(-15.0) and max(plain) == pytest.approx(15.0)
    north = [y for _, y in _shape(bias=[100.0, 0.0]).turn(1)]
    south = [y for _, y in _shape(bias=[-100.0, 0.0]).turn(1)]
    assert min(north) > -0.1 and max(north) > 29 and max(south) < 0.1 and min(south) < -29
    # An extension starts the turn further out and ends it back at p1.
    extended = _shape(ext=[20.0, 0.0]).turn(1)
    assert extended[0] == (0.0, 0.0) and extended[-1] == (0.0, 0.0)
    assert min(x for x, _ in extended) < min(x for x, _ in _shape().turn(1)) - 19


# ---------------------------------------------------------------------------------------------
# ZigZag

ZIG = {"speed": "2", "stem_hdg": "90", "zig_angle": "30", "hdg_thresh": "2", "max_zig_legs": "4"}


def test_zigzag_alternates_sides_about_the_stem_and_completes() -> None:
    flight = fly(ZigZag, ZIG, (0.0, 0.0), 400, heading=90.0, turn_rate=5.0)
    assert flight.steps[-1].completed
    headings = [round(h) for _, _, h in flight.track]
    # Port first (stem - 30), then starboard (stem + 30), alternating.
    assert 60 in headings and 120 in headings
    assert headings.index(60) < headings.index(120)
    assert flight.flags().count("zigflag") == 5  # max_zig_legs + 1 legs end before completion
    assert flight.flags().count("zagflag") == 2
    starts = [f for f in flight.flags() if f in ("portflag", "starflag")]
    assert starts[:4] == ["portflag", "starflag", "portflag", "starflag"]
    # The vehicle made way along the stem (east).
    assert flight.track[-1][0] > 50


def test_zigzag_fierce_asks_past_the_current_heading() -> None:
    behavior, helm = build(ZigZag, {**ZIG, "fierce_zigging": "true", "delta_heading": "40"})
    helm.nav(0, 0, heading=90, speed=2)
    step = helm.step(behavior)
    assert isinstance(behavior, ZigZag) and behavior.req_hdg == 50.0 and step.function is not None


def test_zigzag_stem_on_active_takes_the_heading() -> None:
    behavior, helm = build(ZigZag, {**ZIG, "stem_on_active": "true"})
    helm.nav(0, 0, heading=200, speed=2)
    helm.step(behavior)
    assert isinstance(behavior, ZigZag) and behavior.stem_hdg == 200.0 and behavior.set_hdg == 170.0


def test_zigzag_max_stem_odo_completes() -> None:
    flight = fly(ZigZag, {**ZIG, "max_zig_legs": "50", "max_stem_odo": "60"}, (0.0, 0.0), 400, heading=90.0,
                 turn_rate=5.0)
    assert flight.steps[-1].completed and 55 < flight.track[-1][0] < 70


# ---------------------------------------------------------------------------------------------
# FixedTurn


def test_fixed_turn_turns_the_fix_and_reports_the_radius() -> None:
    flight = fly(FixedTurn, {"fix_turn": "360", "speed": "2", "mod_hdg": "30"}, (0.0, 0.0), 200, heading=270.0,
                 speed=2.0, turn_rate=10.0)
    assert flight.steps[-1].completed
    assert len(flight.steps) == 39  # 36 steps of 10 degrees, 2 more for the step across north, then done
    assert min(y for _, y, _ in flight.track) < -15  # a port turn from west goes south
    report = str(flight.values("FT_REPORT")[-1])
    fields = dict(part.split("=") for part in report.split(","))
    # 2 m/s at 10 degrees/s: a radius of 2 / (10 * pi / 180) = 11.5 m.
    assert float(fields["avg_rad"]) == pytest.approx(11.46, abs=1.0)
    assert fields["spd"] == "2"


def test_fixed_turn_counts_a_port_step_across_north_as_starboard() -> None:
    """Today's FixedTurn decides a change's side by `heading > previous` (or a drop of more than
    180): a port turn from 0 to 350 counts as 10 degrees to starboard, so the turn goes on 20
    degrees longer than asked."""
    flight = fly(FixedTurn, {"fix_turn": "90", "mod_hdg": "30"}, (0.0, 0.0), 100, heading=20.0, speed=1.0,
                 turn_rate=10.0)
    assert flight.steps[-1].completed
    assert flight.track[-1][2] == pytest.approx(270.0)  # 20 -> 270 is 110 degrees: 90 and the 20 miscounted


def test_fixed_turn_timeout_completes_early() -> None:
    flight = fly(FixedTurn, {"fix_turn": "350", "timeout": "5", "turn_dir": "star"}, (0.0, 0.0), 60, speed=1.0,
                 turn_rate=5.0)
    assert flight.steps[-1].completed and len(flight.steps) <= 8
    assert max(x for x, _, _ in flight.track) > 0  # starboard from north goes east


def test_fixed_turn_schedule_alternates_and_posts_its_flags() -> None:
    behavior, helm = build(FixedTurn, {"fix_turn": "90", "turn_spec": "tdir=port,flag=TURNED=port",
                                       "schedule_repeat": "true"})
    configure(behavior, {"turn_spec": "tdir=star, mhdg=45, flag=TURNED=star"})
    assert isinstance(behavior, FixedTurn) and len(behavior.turns) == 2
    assert behavior.turn_dir() == "port"
    behavior.turn_index = 1
    assert behavior.turn_dir() == "star" and behavior.turn_mod_hdg() == 45.0
    behavior.turn_index = 0
    heading = 0.0
    posted = []
    for _ in range(40):
        helm.nav(0, 0, heading=heading, speed=1)
        step = helm.step(behavior)
        posted += step.values("TURNED")
        if step.completed:
            behavior.reset_state()  # as a perpetual behavior does
        heading = (heading - 20 if behavior.turn_dir() == "port" else heading + 20) % 360
    assert posted[:2] == ["port", "star"]


def test_fixed_turn_auto_speed_keeps_the_stem_speed() -> None:
    behavior, helm = build(FixedTurn, {"fix_turn": "90", "speed": "auto"})
    helm.nav(0, 0, heading=0, speed=1.7)
    helm.step(behavior)
    assert isinstance(behavior, FixedTurn) and behavior.turn_speed() == 1.7


def test_fixed_turn_stale_navigation_is_an_error() -> None:
    behavior, helm = build(FixedTurn, {"fix_turn": "90"})
    helm.nav(0, 0)
    helm.time += 10
    step = helm.step(behavior)
    assert step.errors and "stale" in step.errors[0]


# ---------------------------------------------------------------------------------------------
# HSLine


def test_hsline_draws_the_desired_heading_scaled_by_the_largest_speed() -> None:
    behavior, helm = build(HSLine, {"time_on_leg": "10"})
    helm.set(DESIRED_HEADING=90.0, DESIRED_SPEED=2.0, NAV_X=5.0, NAV_Y=5.0)
    first = helm.step(behavior)
    assert first.function is None
    assert first.last("VIEW_SEGLIST") == "pts={5,5:25,5},label=_bhv,active=true"
    helm.set(DESIRED_SPEED=1.0)
    second = helm.step(behavior)
    # Half the largest speed seen: 1 m/s * 0.5 * 10 s = 5 m.
    assert second.last("VIEW_SEGLIST") == "pts={5,5:10,5},label=_bhv,active=true"
    idle = helm.step(behavior, runnable=False)
    assert idle.last("VIEW_SEGLIST") == "pts={5,5:10,5},label=_bhv,active=false"


def test_hsline_warns_for_each_missing_input() -> None:
    behavior, helm = build(HSLine, {})
    step = helm.step(behavior)
    assert sorted(step.warnings) == sorted(f"No {v} info in the info_buffer" for v in
                                           ("DESIRED_HEADING", "DESIRED_SPEED", "NAV_X", "NAV_Y"))
    assert math.isclose(len(step.values("VIEW_SEGLIST")), 1)

"""Helm semantics, observed the way a user sees them: the posts of a helm run against scripted mail.

The behaviors here are test doubles (the real ones live in ivpc.runtime.behaviors): `BHV_Steer`
asks for a heading and a speed, completes when its `finish_var` reads `done`, and can be told to
produce nothing (`produce = false`) or to post a fixed status each iteration.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import ClassVar

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ivpc.diagnostics import Severity
from ivpc.grammar.bhv_parser import parse_bhv
from ivpc.ir.evaluate import iterate_modes
from ivpc.runtime.behavior import Behavior, HelmServices, Pose
from ivpc.runtime.coupler import couple, expand_to_domain
from ivpc.runtime.helm import DEFAULT_DOMAIN, Helm, HelmConfig
from ivpc.runtime.helm_script import HelmRun, Script, ScriptPost, helm_from_bhv_text, parse_script, run_helm
from ivpc.runtime.ivpfunction import DomainVar, IvPDomain, IvPFunction
from ivpc.runtime.moosdb import Message
from ivpc.runtime.zaic import BuildError, PeakComponent, zaic_peak


class Steer(Behavior):
    KIND = "BHV_Steer"
    DOMAIN_NEEDS: ClassVar[tuple[str, ...]] = ("course", "speed")

    def __init__(self, helm: HelmServices, domain: IvPDomain) -> None:
        super().__init__(helm, domain)
        self.heading = 90.0
        self.speed = 2.0
        self.finish_var = ""
        self.produce = True
        self.status = ""
        self.calls: list[str] = []

    def set_param(self, name: str, value: str) -> str | None:
        try:
            if name == "heading":
                self.heading = float(value)
            elif name == "speed":
                self.speed = float(value)
            elif name == "finish_var":
                self.finish_var = value
            elif name == "produce":
                self.produce = value.lower() == "true"
            elif name == "status":
                self.status = value
            elif name == "contact":
                self.status = "contact=" + value
            else:
                return super().set_param(name, value)
        except ValueError:
            return f"`{value}` is not a number"
        return None

    def info_vars(self) -> tuple[str, ...]:
        return (self.finish_var,) if self.finish_var else ()

    def on_idle_state(self) -> None:
        self.calls.append("idle")

    def on_idle_to_run_state(self) -> None:
        self.calls.append("idle->run")

    def on_run_to_idle_state(self) -> None:
        self.calls.append("run->idle")

    def on_complete_state(self) -> None:
        self.calls.append("complete")

    def on_run_state(self) -> IvPFunction | None:
        self.calls.append("run")
        if self.status:
            self.post("STEER_STATUS", self.status)
        if self.finish_var and self.get_string(self.finish_var) == "done":
            self.set_complete()
            return None
        if not self.produce:
            return None
        course = zaic_peak(self.domain, "course", [PeakComponent(self.heading, 0, 180, 0, 0, 100)], wrap=True)
        speed = zaic_peak(self.domain, "speed", [PeakComponent(self.speed, 0, 2, 0, 0, 100)])
        assert not isinstance(course, BuildError) and not isinstance(speed, BuildError)
        both = couple(course, speed)
        assert not isinstance(both, BuildError)
        return both


class CourseOnly(Steer):
    KIND = "BHV_CourseOnly"
    DOMAIN_NEEDS = ("course",)

    def on_run_state(self) -> IvPFunction | None:
        course = zaic_peak(self.domain, "course", [PeakComponent(self.heading, 0, 180, 0, 0, 100)], wrap=True)
        assert not isinstance(course, BuildError)
        return course


class DepthKeeper(Steer):
    KIND = "BHV_Depth"
    DOMAIN_NEEDS = ("depth",)


class Faulty(Steer):
    KIND = "BHV_Faulty"

    def on_run_state(self) -> IvPFunction | None:
        self.error("no ownship position")
        return None


REGISTRY: dict[str, type[Behavior]] = {c.KIND: c for c in (Steer, CourseOnly, DepthKeeper, Faulty)}
NAV = [{"t": 0, "nav": {"x": 0, "y": 0, "heading": 0, "speed": 0}}]
ENGAGE = [{"t": 0, "var": "MOOS_MANUAL_OVERIDE", "value": "false"}]


def run(text: str, posts: Sequence[dict[str, object]], until: float, config: HelmConfig | None = None) -> tuple[Helm, HelmRun]:
    helm, diags = helm_from_bhv_text(text, config, REGISTRY)
    assert not [d for d in diags if d.severity is Severity.ERROR], diags
    script, problems = parse_script(list(posts))
    assert script is not None, problems
    return helm, run_helm(helm, script, until)


def posts_of(result: HelmRun, var: str) -> list[tuple[float, str | float]]:
    return [(m.time, m.value) for m in result.messages if m.var == var and m.source == "pHelmIvP"]


def iteration_posts(result: HelmRun, t: float) -> list[Message]:
    return [m for m in result.messages if m.time == t and m.source == "pHelmIvP"]


STEER = """
initialize DEPLOY = false
Behavior = BHV_Steer
{
  name = steer
  condition = DEPLOY = true
  heading = 45
  speed = 2
  idleflag = S_IDLE = yes
  inactiveflag = S_ACTIVE = no
  runflag = S_RUNNING = yes
  activeflag = S_ACTIVE = yes
  runxflag = S_RUNX = tick
  endflag = S_DONE = true
  finish_var = FINISH
}
"""


# ------------------------------------------------------------------------------------ decisions


def test_decision_is_posted_as_desired_heading_and_speed_every_iteration() -> None:
    _, result = run(STEER, NAV + ENGAGE + [{"t": 0, "var": "DEPLOY", "value": "true"}], 3.0)
    heading = posts_of(result, "DESIRED_HEADING")
    speed = posts_of(result, "DESIRED_SPEED")
    # No decision in the first second; then every iteration (4 Hz), unfiltered.
    assert [t for t, _ in heading] == [1.0, 1.25, 1.5, 1.75, 2.0, 2.25, 2.5, 2.75, 3.0]
    assert {v for _, v in heading} == {45.0}
    assert {v for _, v in speed} == {2.0}
    assert posts_of(result, "DESIRED_COURSE") == []


def test_the_domain_is_posted_in_reverse_file_order_once() -> None:
    _, result = run(STEER, NAV, 1.0)
    assert posts_of(result, "IVPHELM_DOMAIN") == [(0.0, "speed,0,4,21:course,0,359,360")]


@settings(max_examples=60, deadline=None)
@given(st.integers(1, 6), st.integers(0, 2**31 - 1))
def test_aligning_a_function_to_the_problem_domain_matches_expand_to_domain(pieces: int, seed: int) -> None:
    """Oracle: the builders' general `expand_to_domain`; the helm's cached permutation must agree."""
    rng = np.random.default_rng(seed)
    own = IvPDomain((DomainVar("course", 0, 359, 360), DomainVar("speed", 0, 4, 21)))
    lo = np.stack([rng.integers(0, 300, pieces), rng.integers(0, 15, pieces)], axis=1).astype(np.int32)
    hi = lo + np.stack([rng.integers(0, 59, pieces), rng.integers(0, 5, pieces)], axis=1).astype(np.int32)
    grid = None if seed % 2 else (int(rng.integers(1, 360)), int(rng.integers(1, 21)))
    f = IvPFunction(domain=own, lo=lo, hi=hi, coef=rng.normal(size=(pieces, 3)), grid=grid)
    helm, _ = helm_from_bhv_text("", None, REGISTRY)
    mine = helm._align(f, DEFAULT_DOMAIN)
    theirs = expand_to_domain(f, DEFAULT_DOMAIN)
    assert isinstance(mine, IvPFunction) and isinstance(theirs, IvPFunction)
    assert mine.domain == theirs.domain
    assert np.array_equal(mine.lo, theirs.lo) and np.array_equal(mine.hi, theirs.hi)
    assert np.array_equal(mine.coef, theirs.coef)
    assert mine.grid == theirs.grid


def test_two_behaviors_are_summed_with_their_priority_weights() -> None:
    text = """
Behavior = BHV_Steer
{
  name = east
  pwt = 100
  heading = 90
}
Behavior = BHV_Steer
{
  name = north
  pwt = 300
  heading = 0
}
"""
    _, result = run(text, NAV + ENGAGE, 1.5)
    # The heavier behavior wins; both peaks are linear ramps, so the optimum is at its summit.
    assert {v for _, v in posts_of(result, "DESIRED_HEADING")} == {0.0}
    assert posts_of(result, "IVPHELM_IPF_CNT")[-1] == (1.5, 2.0)


# ------------------------------------------------------------------------------------ flags


def test_flags_are_posted_per_state_as_todays_helm_posts_them() -> None:
    script = NAV + ENGAGE + [
        {"t": 2.0, "var": "DEPLOY", "value": "true"},
        {"t": 3.0, "var": "DEPLOY", "value": "false"},
        {"t": 4.0, "var": "DEPLOY", "value": "true"},
        {"t": 5.0, "var": "FINISH", "value": "done"},
    ]
    _, result = run(STEER, script, 6.0)
    assert posts_of(result, "S_IDLE") == [(1.0, "yes"), (3.0, "yes")]
    assert posts_of(result, "S_RUNNING") == [(2.0, "yes"), (4.0, "yes")]
    assert posts_of(result, "S_ACTIVE") == [(1.0, "no"), (2.0, "yes"), (3.0, "no"), (4.0, "yes"), (5.0, "no")]
    # runxflags: every running iteration, never filtered.
    runx = [t for t, _ in posts_of(result, "S_RUNX")]
    assert runx == [2.0, 2.25, 2.5, 2.75, 4.0, 4.25, 4.5, 4.75, 5.0]
    assert posts_of(result, "S_DONE") == [(5.0, "true")]


def test_state_and_priority_weight_posts_follow_the_run_state() -> None:
    script = NAV + ENGAGE + [{"t": 2.0, "var": "DEPLOY", "value": "true"}, {"t": 3.0, "var": "FINISH", "value": "done"}]
    _, result = run(STEER, script, 4.0)
    assert posts_of(result, "STATE_BHV_STEER") == [(1.0, 0.0), (2.0, 2.0), (3.0, 3.0)]
    assert posts_of(result, "PWT_BHV_STEER") == [(1.0, 0.0), (2.0, 100.0), (3.0, 0.0)]


def test_hooks_are_called_in_the_seed_order() -> None:
    script = NAV + ENGAGE + [
        {"t": 1.25, "var": "DEPLOY", "value": "true"},
        {"t": 1.75, "var": "DEPLOY", "value": "false"},
        {"t": 2.25, "var": "DEPLOY", "value": "true"},
        {"t": 2.5, "var": "FINISH", "value": "done"},
    ]
    helm, _ = helm_from_bhv_text(STEER, None, REGISTRY)
    bhv = helm.slots[0].behavior  # kept: the helm drops the behavior when it dies
    assert isinstance(bhv, Steer)
    parsed, _ = parse_script(script)
    assert parsed is not None
    run_helm(helm, parsed, 3.0)
    assert bhv.calls == [
        "idle", "idle->run", "run", "run", "run->idle", "idle", "idle", "idle->run", "run", "run", "complete",
    ]
    assert helm.slots == []


def test_flag_with_an_if_clause_posts_only_when_it_holds() -> None:
    text = """
Behavior = BHV_Steer
{
  name = steer
  condition = DEPLOY = true
  endflag = REPORT = sent [if] MODE_OK = yes
  endflag = ALWAYS = sent
  finish_var = FINISH
}
"""
    script = NAV + ENGAGE + [{"t": 0, "var": "DEPLOY", "value": "true"}, {"t": 2.0, "var": "FINISH", "value": "done"}]
    _, result = run(text, script, 3.0)
    assert posts_of(result, "ALWAYS") == [(2.0, "sent")]
    assert posts_of(result, "REPORT") == []
    script2 = script + [{"t": 0, "var": "MODE_OK", "value": "yes"}]
    _, result2 = run(text, script2, 3.0)
    assert posts_of(result2, "REPORT") == [(2.0, "sent")]


def test_numeric_flag_values_are_posted_as_doubles() -> None:
    text = "Behavior = BHV_Steer\n{\n  name = s\n  runflag = COUNT = 3\n  runflag = LABEL = three\n}\n"
    _, result = run(text, NAV + ENGAGE, 1.0)
    assert posts_of(result, "COUNT") == [(1.0, 3.0)]
    assert posts_of(result, "LABEL") == [(1.0, "three")]


# ------------------------------------------------------------------------------------ duplication filter


STATUS = """
Behavior = BHV_Steer
{
  name = steer
  status = same-every-time
  post_mapping = SILENCED,SILENT
}
"""


def test_duplication_filter_drops_repeats_until_helm_map_clear() -> None:
    script = NAV + ENGAGE + [{"t": 2.0, "var": "HELM_MAP_CLEAR", "value": "now"}]
    _, result = run(STATUS, script, 3.0)
    assert [t for t, _ in posts_of(result, "STEER_STATUS")] == [1.0, 2.0]


def test_helm_map_clear_is_honoured_at_most_every_two_seconds() -> None:
    script = NAV + ENGAGE + [
        {"t": 2.0, "var": "HELM_MAP_CLEAR", "value": "a"},
        {"t": 2.5, "var": "HELM_MAP_CLEAR", "value": "b"},
    ]
    _, result = run(STATUS, script, 5.0)
    # The second request waits until 2 s after the first clearing.
    assert [t for t, _ in posts_of(result, "STEER_STATUS")] == [1.0, 2.0, 4.0]


def test_a_changed_value_passes_the_filter() -> None:
    text = STATUS.replace("status = same-every-time", "status = first")
    script = NAV + ENGAGE + [{"t": 2.0, "var": "STEER_UPD", "value": "status=second"}]
    text = text.replace("name = steer", "name = steer\n  updates = STEER_UPD")
    _, result = run(text, script, 3.0)
    assert posts_of(result, "STEER_STATUS") == [(1.0, "first"), (2.0, "second")]


def test_post_mapping_renames_and_silences() -> None:
    text = """
Behavior = BHV_Steer
{
  name = steer
  status = x
  post_mapping = STEER_STATUS,RENAMED
  runflag = NOISE = 1
  post_mapping = NOISE,SILENT
}
"""
    _, result = run(text, NAV + ENGAGE, 1.5)
    assert posts_of(result, "STEER_STATUS") == []
    assert posts_of(result, "RENAMED") == [(1.0, "x")]
    assert posts_of(result, "NOISE") == []


def test_repeatable_posts_and_decisions_are_exempt_from_the_filter() -> None:
    class Chatty(Steer):
        KIND = "BHV_Chatty"

        def on_run_state(self) -> IvPFunction | None:
            self.post("LOUD", "same", repeatable=True)
            self.post("KEYED", "same", key="repeatable")
            self.post("QUIET", "same")
            return super().on_run_state()

    helm, diags = helm_from_bhv_text("Behavior = BHV_Chatty\n{\n  name = c\n}\n", None, {"BHV_Chatty": Chatty})
    assert not diags
    script, _ = parse_script(NAV + ENGAGE)
    assert script is not None
    result = run_helm(helm, script, 2.0)
    assert len(posts_of(result, "LOUD")) == 5
    assert len(posts_of(result, "KEYED")) == 5
    assert len(posts_of(result, "QUIET")) == 1
    assert len(posts_of(result, "DESIRED_HEADING")) == 5


# ------------------------------------------------------------------------------------ updates and spawning


TWO_UPDATED = """
Behavior = BHV_Steer
{
  name = alpha
  updates = STEER_UPDATES
  status = a0
}
Behavior = BHV_Steer
{
  name = bravo
  updates = STEER_UPDATES
  status = b0
}
"""


def test_updates_without_a_name_reach_every_behavior_of_that_variable() -> None:
    script = NAV + ENGAGE + [{"t": 2.0, "var": "STEER_UPDATES", "value": "status = all"}]
    _, result = run(TWO_UPDATED, script, 2.0)
    assert [v for t, v in posts_of(result, "STEER_STATUS") if t == 2.0] == ["all", "all"]


def test_updates_with_a_name_reach_only_that_behavior() -> None:
    script = NAV + ENGAGE + [{"t": 2.0, "var": "STEER_UPDATES", "value": "name=bravo # status=only-b"}]
    helm, result = run(TWO_UPDATED, script, 2.0)
    assert [v for t, v in posts_of(result, "STEER_STATUS") if t == 2.0] == ["only-b"]
    counts = {s.name: (s.upd_ok, s.upd_total) for s in helm.slots}
    assert counts == {"alpha": (0, 0), "bravo": (1, 1)}


def test_a_faulty_update_is_skipped_with_a_warning() -> None:
    script = NAV + ENGAGE + [{"t": 2.0, "var": "STEER_UPDATES", "value": "name=alpha # speed=fast # status=ok"}]
    helm, result = run(TWO_UPDATED, script, 2.0)
    warnings = [v for _, v in posts_of(result, "BHV_WARNING")]
    assert warnings == ["Faulty update for behavior: alpha. Bad parameter(s): speed. `fast` is not a number"]
    assert {s.name: (s.upd_ok, s.upd_total) for s in helm.slots}["alpha"] == (0, 1)


def test_the_same_update_string_twice_is_applied_once() -> None:
    script = NAV + ENGAGE + [
        {"t": 2.0, "var": "STEER_UPDATES", "value": "name=alpha # status=x"},
        {"t": 2.5, "var": "STEER_UPDATES", "value": "name=alpha # status=x"},
    ]
    helm, _ = run(TWO_UPDATED, script, 3.0)
    assert {s.name: s.upd_total for s in helm.slots}["alpha"] == 1


BERTA = """
Behavior = BHV_Steer
{
  name = avd
  pwt = 200
  updates = CONTACT_INFO
  templating = spawn
  endflag = CONTACT_RESOLVED = done
  finish_var = RESOLVE
  heading = 180
}
Behavior = BHV_Steer
{
  name = transit
  heading = 90
}
"""


def life_events(result: HelmRun) -> list[dict[str, str]]:
    out = []
    for _, text in posts_of(result, "IVPHELM_LIFE_EVENT"):
        assert isinstance(text, str)
        out.append(dict(part.split("=", 1) for part in text.split(",", 5)))
    return out


def test_berta_pattern_spawn_die_when_complete_and_respawn_with_the_same_name() -> None:
    script = NAV + ENGAGE + [
        {"t": 2.0, "var": "CONTACT_INFO", "value": "name=avd_henry # contact=henry"},
        {"t": 3.0, "var": "RESOLVE", "value": "done"},
        {"t": 3.5, "var": "RESOLVE", "value": "not-yet"},
        {"t": 4.0, "var": "CONTACT_INFO", "value": "name=avd_henry # contact=henry2"},
    ]
    helm, result = run(BERTA, script, 5.0)
    events = [(e["event"], e["bname"], e["seed"]) for e in life_events(result)]
    assert events == [
        ("spawn", "transit", "helm startup"),
        ("spawn", "avd_henry", "name=avd_henry # contact=henry"),
        ("death", "avd_henry", "name=avd_henry # contact=henry"),
        ("spawn", "avd_henry", "name=avd_henry # contact=henry2"),
    ]
    # While spawned (pwt 200 vs 100), the spawned behavior steers.
    heading = dict(posts_of(result, "DESIRED_HEADING"))
    assert heading[1.75] == 90.0 and heading[2.0] == 180.0 and heading[3.0] == 90.0 and heading[4.0] == 180.0
    assert posts_of(result, "CONTACT_RESOLVED") == [(3.0, "done")]
    assert sorted(s.name for s in helm.slots) == ["avd_henry", "transit"]
    assert [v for t, v in posts_of(result, "STEER_STATUS")] == ["contact=henry", "contact=henry2"]


def test_a_spawn_with_a_bad_parameter_is_aborted() -> None:
    script = NAV + ENGAGE + [{"t": 2.0, "var": "CONTACT_INFO", "value": "name=avd_x # foo=bar"}]
    helm, result = run(BERTA, script, 2.5)
    events = life_events(result)
    assert [(e["event"], e["bname"], e["btype"]) for e in events][-1] == ("abort", "", "BHV_Steer")
    assert any("Failed to spawn avd_x" in str(v) for _, v in posts_of(result, "BHV_WARNING"))
    assert [s.name for s in helm.slots] == ["transit"]


ECHO = """
Behavior = BHV_Steer
{
  name = bng
  templating = clone
  updates = BEARING_POINT
  produce = false
  status = template
}
"""


def test_echo_pattern_clone_keeps_the_template_and_spawns_named_copies() -> None:
    script = NAV + ENGAGE + [
        {"t": 2.0, "var": "BEARING_POINT", "value": "name=bng_b # status=b"},
        {"t": 3.0, "var": "BEARING_POINT", "value": "status=everyone"},
    ]
    helm, result = run(ECHO, script, 3.0)
    assert sorted(s.name for s in helm.slots) == ["bng", "bng_b"]
    at_three = sorted(str(v) for t, v in posts_of(result, "STEER_STATUS") if t == 3.0)
    assert at_three == ["everyone", "everyone"]
    assert [e["bname"] for e in life_events(result) if e["event"] == "spawn"] == ["bng", "bng_b"]


def test_an_update_naming_the_template_updates_it_rather_than_spawning() -> None:
    script = NAV + ENGAGE + [{"t": 2.0, "var": "BEARING_POINT", "value": "name=bng # status=t2"}]
    helm, result = run(ECHO, script, 2.5)
    assert [s.name for s in helm.slots] == ["bng"]
    assert (2.0, "t2") in posts_of(result, "STEER_STATUS")


# ------------------------------------------------------------------------------------ duration


def test_duration_completes_the_behavior_and_posts_remaining_time() -> None:
    text = """
Behavior = BHV_Steer
{
  name = timed
  condition = DEPLOY = true
  duration = 12
  duration_status = LEFT
  endflag = TIMED_OUT = true
}
"""
    script = NAV + ENGAGE + [{"t": 2.0, "var": "DEPLOY", "value": "true"}]
    helm, result = run(text, script, 16.0)
    assert posts_of(result, "TIMED_OUT") == [(14.0, "true")]
    left = dict(posts_of(result, "LEFT"))
    # Whole seconds while >= 10 s remain (filtered: one post per new value), then two decimals.
    assert [v for t, v in sorted(left.items()) if t < 4.0] == [12.0, 11.0, 10.0]
    assert left[12.25] == 1.75 and left[13.75] == 0.25  # two decimals below 10 s
    assert helm.slots == []
    assert [e["event"] for e in life_events(result)] == ["spawn", "death"]


def test_duration_idle_decay_false_stops_the_clock_while_idle() -> None:
    text = """
Behavior = BHV_Steer
{
  name = timed
  condition = DEPLOY = true
  duration = 4
  duration_idle_decay = false
  endflag = TIMED_OUT = true
}
"""
    script = NAV + ENGAGE + [
        {"t": 1.0, "var": "DEPLOY", "value": "true"},
        {"t": 2.0, "var": "DEPLOY", "value": "false"},
        {"t": 5.0, "var": "DEPLOY", "value": "true"},
    ]
    _, result = run(text, script, 10.0)
    # 1 s running, 3 s idle (clock stopped), then the remaining 3 s.
    assert posts_of(result, "TIMED_OUT") == [(8.0, "true")]
    decaying = text.replace("duration_idle_decay = false", "duration_idle_decay = true")
    _, result2 = run(decaying, script, 10.0)
    assert posts_of(result2, "TIMED_OUT") == [(5.0, "true")]


def test_duration_reset_restarts_the_clock_on_a_new_matching_post() -> None:
    text = """
Behavior = BHV_Steer
{
  name = timed
  duration = 3
  duration_reset = TIMER_RESET = true
  endflag = TIMED_OUT = true
}
"""
    script = NAV + ENGAGE + [{"t": 3.0, "var": "TIMER_RESET", "value": "true"}]
    _, result = run(text, script, 8.0)
    assert posts_of(result, "TIMED_OUT") == [(6.0, "true")]


def test_perpetual_duration_posts_endflags_each_time_and_the_behavior_lives_on() -> None:
    text = """
Behavior = BHV_Steer
{
  name = timed
  duration = 2
  perpetual = true
  endflag = LAP = done
}
"""
    helm, result = run(text, NAV + ENGAGE, 9.0)
    laps = [t for t, _ in posts_of(result, "LAP")]
    assert laps == [3.0, 5.25, 7.5]
    assert [s.name for s in helm.slots] == ["timed"]


# ------------------------------------------------------------------------------------ nostarve, null domain


def test_nostarve_stale_variable_halts_the_helm() -> None:
    text = "Behavior = BHV_Steer\n{\n  name = s\n  nostarve = GPS_FIX, 1.5\n}\n"
    script = NAV + ENGAGE + [{"t": 0.5, "var": "GPS_FIX", "value": 1}]
    _, result = run(text, script, 2.5)
    assert posts_of(result, "IVPHELM_ALLSTOP")[-1] == (2.25, "BehaviorError")
    assert any("GPS_FIX" in str(v) for _, v in posts_of(result, "BHV_ERROR"))
    assert {v for t, v in posts_of(result, "DESIRED_HEADING") if t <= 1.75} == {90.0}


def test_a_behavior_needing_a_variable_the_helm_lacks_reports_a_null_domain() -> None:
    text = "Behavior = BHV_Depth\n{\n  name = deep\n}\n"
    _, result = run(text, NAV + ENGAGE, 1.25)
    assert posts_of(result, "BHV_ERROR")[0] == (1.0, "deep: Null IvPDomain given to Behavior")
    assert posts_of(result, "IVPHELM_ALLSTOP")[-1][1] == "BehaviorError"


# ------------------------------------------------------------------------------------ all-stop


def test_nothing_to_do_is_tolerated_for_one_iteration_then_zeroes_the_outputs() -> None:
    text = "Behavior = BHV_Steer\n{\n  name = s\n  produce = false\n}\n"
    _, result = run(text, NAV + ENGAGE, 2.0)
    first = [(m.var, m.value) for m in iteration_posts(result, 1.0) if m.var.startswith(("IVPHELM_ALLSTOP", "DESIRED"))]
    second = [(m.var, m.value) for m in iteration_posts(result, 1.25) if m.var.startswith(("IVPHELM_ALLSTOP", "DESIRED"))]
    third = [(m.var, m.value) for m in iteration_posts(result, 1.5) if m.var.startswith(("IVPHELM_ALLSTOP", "DESIRED"))]
    assert first == [("IVPHELM_ALLSTOP", "NothingToDo")]
    assert second == [("IVPHELM_ALLSTOP", "NothingToDo"), ("DESIRED_SPEED", 0.0), ("DESIRED_HEADING", 0.0)]
    assert third == []


def test_missing_decision_variables_post_bhv_error_then_the_all_stop() -> None:
    text = "Behavior = BHV_CourseOnly\n{\n  name = c\n  heading = 10\n}\n"
    _, result = run(text, NAV + ENGAGE, 1.25)
    seen = [(m.var, m.value) for m in iteration_posts(result, 1.25) if m.var in ("BHV_ERROR", "IVPHELM_ALLSTOP")
            or m.var.startswith("DESIRED")]
    assert seen == [("BHV_ERROR", "MissingDecVars:speed"), ("IVPHELM_ALLSTOP", "MissingDecVars:speed"),
                    ("DESIRED_SPEED", 0.0), ("DESIRED_HEADING", 0.0)]


def test_an_optional_variable_may_go_undecided() -> None:
    text = "Behavior = BHV_CourseOnly\n{\n  name = c\n  heading = 10\n}\n"
    domain = IvPDomain((DomainVar("speed", 0, 4, 21, optional=True), DomainVar("course", 0, 359, 360)))
    _, result = run(text, NAV + ENGAGE, 1.25, HelmConfig(domain=domain))
    assert posts_of(result, "DESIRED_HEADING") == [(1.0, 10.0), (1.25, 10.0)]
    assert posts_of(result, "DESIRED_SPEED") == []
    assert posts_of(result, "IVPHELM_ALLSTOP")[-1] == (0.0, "clear")


def test_behavior_error_halts_with_behavior_error() -> None:
    text = "Behavior = BHV_Faulty\n{\n  name = f\n}\nBehavior = BHV_Steer\n{\n  name = g\n}\n"
    _, result = run(text, NAV + ENGAGE, 1.25)
    at_one = [(m.var, m.value) for m in iteration_posts(result, 1.0) if m.var in ("BHV_ERROR", "IVPHELM_ALLSTOP")]
    assert at_one == [("BHV_ERROR", "f: no ownship position"), ("IVPHELM_ALLSTOP", "BehaviorError")]
    assert posts_of(result, "DESIRED_HEADING") == [(1.0, 0.0)]


def test_disengage_on_allstop_drops_control() -> None:
    text = "Behavior = BHV_Steer\n{\n  name = s\n  produce = false\n}\n"
    config = HelmConfig(domain=DEFAULT_DOMAIN, disengage_on_allstop=True)
    helm, result = run(text, NAV + ENGAGE, 2.0, config)
    assert not helm.engaged
    assert posts_of(result, "IVPHELM_ENGAGED")[-1][1] == "DISENGAGED"


# ------------------------------------------------------------------------------------ engagement


def test_startup_is_disengaged_with_manual_override_and_zeroed_outputs() -> None:
    _, result = run(STEER, NAV, 2.0)
    assert posts_of(result, "IVPHELM_ENGAGED")[0] == (0.0, "DISENGAGED")
    assert posts_of(result, "IVPHELM_ALLSTOP") == [(0.0, "ManualOverride")]
    assert posts_of(result, "DESIRED_HEADING") == [(0.0, 0.0)]
    assert posts_of(result, "IVPHELM_SUMMARY") == []  # no iteration ran


def test_engagement_transitions_through_both_override_spellings() -> None:
    script = NAV + [
        {"t": 1.0, "var": "MOOS_MANUAL_OVERIDE", "value": "FALSE"},
        {"t": 3.0, "var": "MOOS_MANUAL_OVERRIDE", "value": "true"},
        {"t": 4.0, "var": "MOOS_MANUAL_OVERRIDE", "value": "false"},
    ]
    _, result = run(STEER.replace("condition = DEPLOY = true", ""), script, 5.0)
    states = [(t, v) for t, v in posts_of(result, "IVPHELM_ENGAGED")]
    assert [v for t, v in states if t in (0.0, 1.0, 3.0, 4.0)] == ["DISENGAGED", "ENGAGED", "DISENGAGED", "ENGAGED"]
    allstops = [v for _, v in posts_of(result, "IVPHELM_ALLSTOP")]
    assert allstops == ["ManualOverride", "clear", "ManualOverride", "clear"]


def test_allow_disengage_false_keeps_control() -> None:
    script = NAV + ENGAGE + [{"t": 2.0, "var": "MOOS_MANUAL_OVERIDE", "value": "true"}]
    config = HelmConfig(domain=DEFAULT_DOMAIN, allow_disengage=False)
    helm, result = run(STEER.replace("condition = DEPLOY = true", ""), script, 3.0, config)
    assert helm.engaged
    assert len(posts_of(result, "DESIRED_HEADING")) == 9


def test_start_engaged_and_the_other_override_variable() -> None:
    config = HelmConfig(domain=DEFAULT_DOMAIN, start_engaged=True, other_override_var="JOYSTICK")
    script = NAV + [{"t": 2.0, "var": "JOYSTICK", "value": "true"}]
    helm, result = run(STEER.replace("condition = DEPLOY = true", ""), script, 3.0, config)
    assert posts_of(result, "IVPHELM_ENGAGED")[0] == (0.0, "ENGAGED")
    assert not helm.engaged
    assert [t for t, _ in posts_of(result, "DESIRED_HEADING") if _ != 0.0] == [1.0, 1.25, 1.5, 1.75]


def test_the_helm_waits_for_a_navigation_solution() -> None:
    script = ENGAGE + [{"t": 2.0, "nav": {"x": 0, "y": 0, "heading": 0, "speed": 0}}]
    _, result = run(STEER.replace("condition = DEPLOY = true", ""), script, 2.5)
    assert [t for t, _ in posts_of(result, "DESIRED_HEADING")] == [2.0, 2.25, 2.5]


# ------------------------------------------------------------------------------------ initialize, modes


def test_initialize_posts_at_startup_and_initialize_underscore_only_when_unknown() -> None:
    text = "initialize A = 1, B = hello\ninitialize_ C = later\ninitialize_ D = kept\n" + STEER
    script = NAV + [{"t": 0, "var": "D", "value": "from-outside"}]
    _, result = run(text, script, 1.0)
    assert posts_of(result, "A") == [(0.0, 1.0)]
    assert posts_of(result, "B") == [(0.0, "hello")]
    assert posts_of(result, "C") == [(0.25, "later")]  # after the helm saw its own IVPHELM_ENGAGED
    assert posts_of(result, "D") == []


MODES = """
initialize DEPLOY = false
initialize RETURN = false
set MODE = ACTIVE {
  DEPLOY = true
} INACTIVE
set MODE = SURVEYING {
  MODE = ACTIVE
  RETURN != true
} RETURNING
Behavior = BHV_Steer
{
  name = survey
  condition = MODE == SURVEYING
  heading = 90
}
Behavior = BHV_Steer
{
  name = home
  condition = MODE == RETURNING
  heading = 270
}
"""


def test_modes_are_posted_on_change_and_drive_the_behaviors() -> None:
    script = NAV + ENGAGE + [{"t": 2.0, "var": "DEPLOY", "value": "true"}, {"t": 3.0, "var": "RETURN", "value": "true"}]
    _, result = run(MODES, script, 4.0)
    assert posts_of(result, "MODE") == [(1.0, "INACTIVE"), (2.0, "ACTIVE:SURVEYING"), (3.0, "ACTIVE:RETURNING")]
    heading = dict(posts_of(result, "DESIRED_HEADING"))
    assert heading[2.0] == 90.0 and heading[3.0] == 270.0
    _, cleared = run(MODES, script + [{"t": 3.5, "var": "HELM_MAP_CLEAR", "value": "x"}], 4.0)
    assert posts_of(cleared, "MODE")[-1] == (3.5, "ACTIVE:RETURNING")
    assert posts_of(result, "IVPHELM_MODESET") == [(0.0, "MODE#---,ACTIVE#---,INACTIVE#ACTIVE,SURVEYING#ACTIVE,RETURNING")]


@settings(max_examples=30, deadline=None)
@given(st.lists(st.tuples(st.sampled_from(["DEPLOY", "RETURN"]), st.sampled_from(["true", "false", "TRUE"])),
                min_size=1, max_size=6))
def test_the_helm_mode_equals_the_shared_evaluator(changes: list[tuple[str, str]]) -> None:
    """Oracle: ivpc.ir.evaluate.iterate_modes (the evaluator the checker's Z3 encoding is tested against)."""
    bhv, _ = parse_bhv(MODES, path="<modes>.bhv")
    script = NAV + ENGAGE + [{"t": 1.0 + k, "var": var, "value": value} for k, (var, value) in enumerate(changes)]
    _, result = run(MODES, script, 1.0 + len(changes))
    values: dict[str, str | float] = {"DEPLOY": "false", "RETURN": "false"}
    posted = dict(posts_of(result, "MODE"))
    current: str | float | None = None
    for k, (var, value) in enumerate(changes):
        values[var] = value
        values = iterate_modes(bhv.modes, values)
        mode_now = [v for t, v in sorted(posted.items()) if t <= 1.0 + k][-1]
        current = values["MODE"]
        assert mode_now == current


# ------------------------------------------------------------------------------------ summary, determinism, config errors


def test_summary_is_journaled() -> None:
    script = NAV + ENGAGE + [{"t": 0, "var": "DEPLOY", "value": "true"}]
    _, result = run(STEER, script, 1.5)
    summaries = [str(v) for _, v in posts_of(result, "IVPHELM_SUMMARY")]
    assert summaries[0].startswith("iter=1,utc_time=1.00,ofnum=1,")
    assert "var=course:45.0" in summaries[0] and "active_bhvs=steer$0.0$100.00$" in summaries[0]
    # Later summaries carry only what changed (the time in state of the active behavior).
    assert summaries[1].startswith("iter=2,utc_time=1.25,active_bhvs=steer$0.2$")
    assert "var=course" not in summaries[1]


def test_bhv_ipf_is_posted_in_packets_with_iteration_and_name() -> None:
    script = NAV + ENGAGE + [{"t": 0, "var": "DEPLOY", "value": "true"}]
    _, result = run(STEER, script, 1.0)
    packets = [str(v) for _, v in posts_of(result, "BHV_IPF")]
    assert packets and all(p.startswith("P,steer^1,") for p in packets)
    assert "1:steer" in "".join(p.split(",", 4)[4] for p in packets)


def test_runs_are_deterministic() -> None:
    script = NAV + ENGAGE + [{"t": 2.0, "var": "CONTACT_INFO", "value": "name=avd_henry # contact=henry"},
                             {"t": 3.0, "var": "RESOLVE", "value": "done"}]
    first = run(BERTA, script, 5.0)[1].messages
    second = run(BERTA, script, 5.0)[1].messages
    assert first == second


def test_configuration_errors_are_diagnostics_not_exceptions() -> None:
    text = """
Behavior = BHV_Nope
{
  name = a
}
Behavior = BHV_Steer
{
  name = wpt
  speed = fast
}
Behavior = BHV_Steer
{
  name = loiter
}
Behavior = BHV_Steer
{
  name = loiter_b
}
"""
    _, diags = helm_from_bhv_text(text, None, REGISTRY)
    codes = sorted(d.code for d in diags)
    assert codes == ["R001", "R002", "R004"]
    r002 = next(d for d in diags if d.code == "R002")
    assert r002.span is not None and r002.span.line == 9 and "fast" in r002.message


def test_unused_script_helpers_keep_their_contract() -> None:
    assert Script((ScriptPost(3.0, "A", "x"),)).end_time == 13.0
    assert Script((), until=4.0).end_time == 4.0
    bad, diags = parse_script([{"t": 0, "var": "A"}])
    assert bad is None and diags[0].code == "R010"


GENERIC_LINES = st.sampled_from([
    "condition = DEPLOY = true", "condition = (A < 3) and (B != x)", "condition = MODE == X:Y", "condition = ((",
    "duration = 2", "duration = -5", "duration = no-time-limit", "duration_status = LEFT", "duration_reset = R=1",
    "duration_reset = nonsense", "duration_idle_decay = false", "duration_idle_decay = maybe", "perpetual = true",
    "perpetual = TRUE", "nostarve = NAV_X, 2", "nostarve = 5", "post_mapping = STEER_STATUS,SILENT",
    "post_mapping = a b", "updates = UPD", "endflag = DONE = $[NAME]", "endflag = clearall", "runflag = X",
    "activeflag = N = 5 [if] A = 1", "idleflag = I = \"quoted\"", "pwt = 0", "pwt = -1", "priority = 50",
    "templating = clone", "templating = spawn", "status = s", "heading = abc", "speed = 9", "produce = false",
    "finish_var = FIN",
])
MAIL = st.tuples(
    st.sampled_from([0.0, 0.5, 1.0, 1.25, 2.0, 3.0]),
    st.sampled_from(["DEPLOY", "A", "B", "MODE", "UPD", "FIN", "R", "HELM_MAP_CLEAR", "MOOS_MANUAL_OVERRIDE", "NAV_X"]),
    st.sampled_from(["true", "false", "done", "1", 1.0, 7.5, "name=steer # status=u", "name=other # speed=1",
                     "name=n2 # heading=x", "status=v # bad", "X:Y"]),
)


@settings(max_examples=60, deadline=None)
@given(st.lists(GENERIC_LINES, max_size=8), st.lists(MAIL, max_size=10))
def test_no_configuration_or_mail_makes_the_helm_raise(lines: list[str], mail: list[tuple[float, str, str | float]]) -> None:
    text = "Behavior = BHV_Steer\n{\n  name = steer\n" + "".join(f"  {line}\n" for line in lines) + "}\n"
    helm, diags = helm_from_bhv_text(text, None, REGISTRY)
    if any(d.severity is Severity.ERROR for d in diags):
        assert all(d.span is not None for d in diags if d.code == "R002")
        return
    posts = NAV + ENGAGE + [{"t": t, "var": var, "value": value} for t, var, value in mail]
    script, problems = parse_script(posts)
    assert script is not None, problems
    result = run_helm(helm, script, 4.0)
    assert all(isinstance(m.value, (str, float)) for m in result.messages)


class Reader(Steer):
    """Records what the info-buffer services return on each running iteration."""

    KIND = "BHV_Reader"
    seen: ClassVar[list[tuple[float, object, object, object, object]]] = []

    def info_vars(self) -> tuple[str, ...]:
        return ("SENSOR",)

    def on_run_state(self) -> IvPFunction | None:
        contact = self.contact("henry")
        Reader.seen.append((self.now(), self.get_all("SENSOR"), self.time_since("SENSOR"), self.ownship(),
                            None if contact is None else (contact.x, contact.y, contact.speed, contact.heading)))
        return super().on_run_state()


def test_info_buffer_services_give_all_values_time_since_ownship_and_contacts() -> None:
    Reader.seen = []
    helm, diags = helm_from_bhv_text("Behavior = BHV_Reader\n{\n  name = r\n}\n", None, {"BHV_Reader": Reader})
    assert not diags
    posts = [{"t": 0, "nav": {"x": 5, "y": -3, "heading": 90, "speed": 1.5}}] + ENGAGE + [
        {"t": 1.1, "var": "SENSOR", "value": 1.0},
        {"t": 1.2, "var": "SENSOR", "value": 2.0},
        {"t": 1.3, "var": "NODE_REPORT", "value": "NAME=henry,X=10,Y=20,SPD=1,HDG=45,DEP=0,TIME=1.3"},
    ]
    script, _ = parse_script(posts)
    assert script is not None
    run_helm(helm, script, 1.75)
    by_time = {t: rest for t, *rest in Reader.seen}
    assert by_time[1.0][0] == [] and by_time[1.0][1] is None and by_time[1.0][3] is None
    # Both values posted since the last iteration, oldest first; 0.05 s since the last one.
    assert by_time[1.25][0] == [1.0, 2.0]
    assert by_time[1.25][1] == pytest.approx(0.05)
    assert by_time[1.5][0] == [] and by_time[1.5][1] == pytest.approx(0.3)
    pose = by_time[1.5][2]
    assert isinstance(pose, Pose)
    assert (pose.x, pose.y, pose.heading, pose.speed, pose.missing) == (5.0, -3.0, 90.0, 1.5, ("NAV_DEPTH",))
    assert by_time[1.5][3] == (10.0, 20.0, 1.0, 45.0)


class Cycler(Steer):
    """Accepts `cycleflag` / `wptflags` and posts them when told to by the `CYCLE` variable."""

    KIND = "BHV_Cycler"

    def set_param(self, name: str, value: str) -> str | None:
        if name in ("cycleflag", "wptflags"):
            return None
        return super().set_param(name, value)

    def on_run_state(self) -> IvPFunction | None:
        if self.get_string("CYCLE") == "now":
            self.post_flags("cycleflags", repeatable=True)  # as BHV_Waypoint posts its cycle flags
            self.post_flags("wpt_flag")
        return super().on_run_state()

    def info_vars(self) -> tuple[str, ...]:
        return ("CYCLE",)


def test_behavior_specific_flags_are_posted_on_request() -> None:
    text = """
Behavior = BHV_Cycler
{
  name = c
  cycleflag = CYCLED = yes
  cycleflag = CYCLE_COUNT = 1 [if] COUNTING = on
  wptflags = WPT_HIT = true
}
"""
    helm, diags = helm_from_bhv_text(text, None, {"BHV_Cycler": Cycler})
    assert not diags
    script, _ = parse_script(NAV + ENGAGE + [{"t": 1.5, "var": "CYCLE", "value": "now"}])
    assert script is not None
    result = run_helm(helm, script, 1.75)
    assert posts_of(result, "CYCLED") == [(1.5, "yes"), (1.75, "yes")]  # repeatable
    # Not repeatable (today's IvPBehavior::postFlags default): the helm's duplication filter drops
    # the second, unchanged post.
    assert posts_of(result, "WPT_HIT") == [(1.5, "true")]
    assert posts_of(result, "CYCLE_COUNT") == []


def test_a_spawned_name_gets_the_template_prefix_and_short_name_updates_still_reach_it() -> None:
    """Today's helm prefixes a spawn name with the template's name unless it already starts with it."""
    script = NAV + ENGAGE + [
        {"t": 2.0, "var": "CONTACT_INFO", "value": "name=gilda # contact=gilda"},
        {"t": 3.0, "var": "CONTACT_INFO", "value": "name=gilda # status=updated"},
        {"t": 3.5, "var": "CONTACT_INFO", "value": "name=gilda # contact=again"},
    ]
    helm, result = run(BERTA, script, 4.0)
    assert [e["bname"] for e in life_events(result) if e["event"] == "spawn"] == ["transit", "avdgilda"]
    assert [v for _, v in posts_of(result, "STEER_STATUS")] == ["contact=gilda", "updated", "contact=again"]
    assert sorted(s.name for s in helm.slots) == ["avdgilda", "transit"]


class Scripted(Steer):
    """Posts, on its k-th running iteration, the k-th value of a class-level plan under two keys."""

    KIND = "BHV_Scripted"
    plan: ClassVar[list[str]] = []

    def on_run_state(self) -> IvPFunction | None:
        k = len([c for c in self.calls if c == "run"])
        self.calls.append("run")
        if k < len(Scripted.plan):
            self.post("PLAN", Scripted.plan[k])
            self.post("PLAN", Scripted.plan[k], key="other")
        return None


@settings(max_examples=40, deadline=None)
@given(st.lists(st.sampled_from(["a", "b", "c"]), min_size=1, max_size=12), st.sets(st.integers(0, 11), max_size=3))
def test_duplication_filter_matches_its_oracle(plan: list[str], clears: set[int]) -> None:
    """Oracle: a post goes out iff its value differs from the last one that went out under the
    same (behavior, variable, key), the memory being emptied by HELM_MAP_CLEAR (at most every 2 s)."""
    Scripted.plan = plan
    helm, diags = helm_from_bhv_text("Behavior = BHV_Scripted\n{\n  name = s\n}\n", None, {"BHV_Scripted": Scripted})
    assert not diags
    first = 1.0
    posts = NAV + ENGAGE + [{"t": first + 0.25 * k, "var": "HELM_MAP_CLEAR", "value": f"c{k}"} for k in sorted(clears)]
    script, _ = parse_script(posts)
    assert script is not None
    result = run_helm(helm, script, first + 0.25 * (len(plan) - 1))
    expected: list[tuple[float, str]] = []
    memory: dict[str, str] = {}
    pending, last_clear = False, None
    for k, value in enumerate(plan):
        t = first + 0.25 * k
        pending = pending or k in clears
        if pending and (last_clear is None or t - last_clear >= 2.0):
            memory.clear()
            pending, last_clear = False, t
        for key in ("", "other"):
            if memory.get(key) != value:
                memory[key] = value
                expected.append((t, value))
    assert posts_of(result, "PLAN") == expected

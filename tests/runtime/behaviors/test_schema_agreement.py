"""The runtime behaviors and the checker's schema tables agree on parameter names and messages.

(Tests may import the checker; the runtime itself may not, so this is where the two are held
together.)"""

from __future__ import annotations

import pytest

from ivpc.diagnostics import Severity
from ivpc.runtime.behaviors import BEHAVIORS
from ivpc.runtime.helm import HelmConfig
from ivpc.runtime.helm_script import HelmRun, helm_from_bhv_text, parse_script, run_helm
from ivpc.runtime.ivpfunction import DomainVar, IvPDomain
from ivpc.schemas.behaviors import BEHAVIOR_SCHEMAS, GENERAL, parse_behavior_param

DOMAIN = IvPDomain((DomainVar("course", 0, 359, 360), DomainVar("speed", 0, 4, 21), DomainVar("depth", 0, 100, 101)))
GENERAL_NAMES = {n for spec in GENERAL for n in (spec.name, *spec.aliases)}


class _NoHelm:
    def __getattr__(self, name: str) -> object:
        raise AssertionError(f"set_param must not call the helm ({name})")


def _fresh(kind: str):
    cls = BEHAVIORS[kind]
    sub = DOMAIN.sub(cls.DOMAIN_NEEDS) if cls.DOMAIN_NEEDS else DOMAIN
    return cls(_NoHelm(), sub)


def _names(kind: str) -> list[str]:
    schema = BEHAVIOR_SCHEMAS[kind]
    names = {n for spec in schema.params for n in (spec.name, *spec.aliases, *spec.deprecated)} - GENERAL_NAMES
    # The schema's `_flags` helper derives `breached_poly__flag` (two underscores) from
    # `breached_poly_flag`: a typo of the table, not a name anyone writes.
    return sorted(n for n in names if "__" not in n)


@pytest.mark.parametrize("kind", sorted(BEHAVIORS))
def test_every_schema_parameter_is_known_to_the_runtime(kind: str) -> None:
    unknown = [n for n in _names(kind) if "is not a parameter" in (_fresh(kind).set_param(n, "1") or "")]
    assert unknown == [], f"{kind}: the runtime does not know {unknown}"


@pytest.mark.parametrize("kind", sorted(BEHAVIORS))
def test_unknown_parameter_message_matches_the_checker(kind: str) -> None:
    _, checker = parse_behavior_param(kind, "no_such_param", "1")
    assert _fresh(kind).set_param("no_such_param", "1") == checker


SAMPLES = ("1", "-1", "0", "150", "abc", "true", "yes", "forever", "best", "present_position", "1,2", "3,1",
           "x=1,y=2", "0,0:10,0:10,10", "0,0:50,20:100,0:100,100:0,100", "A=b", "", "lots")


# Values whose fate depends on the behavior's state or on the helm's domain, which a lone value
# does not show: today's LegRun refuses a change of a leg or radius not set yet (the checker's
# constraints see the whole block) and a speed above the helm's speed domain (M102 sees the domain).
STATEFUL = {("BHV_LegRun", name) for name in (
    "leg_ang", "leg_ang_mod", "leg_len_mod", "shift_pt", "turn1_rad_mod", "turn2_rad_mod", "turn_rad_mod",
    "turn1_ext_mod", "turn2_ext_mod", "turn_ext_mod", "speed", "leg_spds")}


@pytest.mark.parametrize("kind", sorted(BEHAVIORS))
def test_runtime_accepts_and_rejects_values_exactly_as_the_checker(kind: str) -> None:
    differences = []
    for spec in BEHAVIOR_SCHEMAS[kind].params:
        if spec.name in GENERAL_NAMES or (kind, spec.name) in STATEFUL:
            continue
        for value in SAMPLES:
            _, checker = parse_behavior_param(kind, spec.name, value)
            runtime = _fresh(kind).set_param(spec.name, value)
            if runtime != checker:
                differences.append((spec.name, value, checker, runtime))
    assert differences == []


# ------------------------------------------------------------------------------------ in a run


def _run_updates(bhv: str, update_var: str, updates: list[tuple[float, str]], until: float) -> HelmRun:
    helm, diags = helm_from_bhv_text(bhv, HelmConfig(domain=IvPDomain(DOMAIN.vars[:2])))
    assert not [d for d in diags if d.severity is Severity.ERROR], diags
    posts: list[dict[str, object]] = [{"t": 0, "nav": {"x": 0, "y": 0, "heading": 0, "speed": 1, "depth": 10}},
                                      {"t": 0, "var": "MOOS_MANUAL_OVERIDE", "value": "false"}]
    posts += [{"t": t, "var": update_var, "value": text} for t, text in updates]
    script, problems = parse_script(posts)
    assert script is not None, problems
    return run_helm(helm, script, until)


def _decisions(result: HelmRun, var: str) -> list[tuple[float, object]]:
    return [(m.time, m.value) for m in result.messages if m.var == var and m.source == "pHelmIvP"]


def test_values_todays_helm_clips_are_clipped_in_a_run_too() -> None:
    """`speed = -3` is clipped to 0 by today's ConstantSpeed (vclip_min): accepted in an `updates`
    post (no faulty-update warning) and the helm then asks for speed 0."""
    bhv = """
Behavior = BHV_ConstantSpeed
{
  name     = cs
  duration = no-time-limit
  updates  = CS_UPDATES
  speed    = 2
}
Behavior = BHV_ConstantHeading
{
  name     = ch
  duration = no-time-limit
  heading  = 90
}
"""
    result = _run_updates(bhv, "CS_UPDATES", [(3.0, "speed = -3 # summitdelta = 150")], 6.0)
    speeds = _decisions(result, "DESIRED_SPEED")
    assert [v for t, v in speeds if t < 3.0][-1] == pytest.approx(2.0)
    assert [v for t, v in speeds if t > 3.5][-1] == pytest.approx(0.0)
    assert not [v for _, v in _decisions(result, "BHV_WARNING") if "Faulty update" in str(v)]


def test_keywords_and_list_forms_todays_helm_takes_work_in_a_run() -> None:
    """`hibernation_radius = off`, a `x=..,y=..,heading=..` station point, and (PeriodicSurface)
    `ascent_speed = current` with `acomms_mark_variable = VAR,5,10`: the helm builds and runs."""
    bhv = """
Behavior = BHV_StationKeep
{
  name               = station
  station_pt         = x=20, y=-20, heading=180
  hibernation_radius = off
  updates            = SK_UPDATES
}
Behavior = BHV_PeriodicSurface
{
  name                 = surface
  period               = 300
  ascent_speed         = current
  acomms_mark_variable = ACOMMS_MARK,5,10
}
"""
    result = _run_updates(bhv, "SK_UPDATES", [(2.0, "station_pt = 40,-40 # swing_time = 100")], 4.0)
    assert _decisions(result, "DESIRED_HEADING")
    assert not [v for _, v in _decisions(result, "BHV_WARNING") if "Faulty update" in str(v)]

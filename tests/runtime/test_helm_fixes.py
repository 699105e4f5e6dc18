"""Helm engine fixes asked for by the behaviors: default durations, vehicle name and spawned flag,
`clearall` for behavior flags, the behavior's reason in "Faulty update" warnings, and the
`_flag` aliases of the parameter schema."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace
from typing import ClassVar

from ivpc.diagnostics import Severity
from ivpc.runtime.behavior import Behavior, HelmServices
from ivpc.runtime.helm import DEFAULT_DOMAIN, Helm, HelmConfig
from ivpc.runtime.helm_script import HelmRun, helm_from_bhv_text, parse_script, run_helm
from ivpc.runtime.ivpfunction import IvPDomain, IvPFunction
from ivpc.runtime.zaic import PeakComponent, zaic_peak
from ivpc.schemas.behaviors import BEHAVIOR_SCHEMAS

NAV = [{"t": 0, "nav": {"x": 0, "y": 0, "heading": 0, "speed": 0}}]
ENGAGE = [{"t": 0, "var": "MOOS_MANUAL_OVERIDE", "value": "false"}]
SEEN: list[tuple[str, str, bool]] = []


class Recorder(Behavior):
    """Records what it was told about itself; steers north at 1 m/s."""

    KIND = "BHV_Recorder"
    DOMAIN_NEEDS: ClassVar[tuple[str, ...]] = ("course",)

    def __init__(self, helm: HelmServices, domain: IvPDomain) -> None:
        super().__init__(helm, domain)

    def set_param(self, name: str, value: str) -> str | None:
        return None if name == "note" else super().set_param(name, value)

    def on_helm_start(self) -> None:
        SEEN.append((self.name, self.vehicle_name(), self.spawned))

    def on_run_state(self) -> IvPFunction | None:
        built = zaic_peak(self.domain, "course", [PeakComponent(0, 0, 180, 0, 0, 100)], wrap=True)
        assert isinstance(built, IvPFunction)
        return built


class Momentary(Recorder):
    """A kind whose default duration is 0, as ConstantSpeed/Heading/Depth declare."""

    KIND = "BHV_Momentary"
    DEFAULT_DURATION: ClassVar[float | None] = 0.0


REGISTRY: dict[str, type[Behavior]] = {c.KIND: c for c in (Recorder, Momentary)}


def run(text: str, posts: Sequence[dict[str, object]], until: float, *, community: str = "",
        builtin: bool = False) -> tuple[Helm, HelmRun]:
    """Run the helm on `text` with this file's test kinds, or with the runtime's own (`builtin`)."""
    config = replace(HelmConfig(domain=DEFAULT_DOMAIN), community=community)
    helm, diags = helm_from_bhv_text(text, config, None if builtin else REGISTRY)
    assert not [d for d in diags if d.severity is Severity.ERROR], diags
    script, problems = parse_script(list(posts))
    assert script is not None, problems
    return helm, run_helm(helm, script, until)


def states(result: HelmRun, name: str) -> list[float]:
    return [float(m.value) for m in result.messages if m.var == f"STATE_BHV_{name.upper()}"]


def test_a_kind_with_default_duration_zero_completes_on_its_first_running_iteration() -> None:
    text = "Behavior = BHV_Momentary\n{\n  name = once\n  endflag = ONCE_DONE = true\n}\n"
    helm, result = run(text, NAV + ENGAGE, 3.0)
    assert result.values("ONCE_DONE") == ["true"]
    assert states(result, "once")[-1] == 3.0  # complete
    assert not helm.slots


def test_a_configured_duration_overrides_the_kinds_default() -> None:
    text = "Behavior = BHV_Momentary\n{\n  name = kept\n  duration = no-time-limit\n}\n"
    helm, result = run(text, NAV + ENGAGE, 3.0)
    assert [s.name for s in helm.slots] == ["kept"]
    assert set(states(result, "kept")) == {2.0}  # active on every iteration
    assert result.values("DESIRED_HEADING")[-1] == 0.0


def test_the_constant_behaviors_complete_at_once_without_a_duration() -> None:
    text = "Behavior = BHV_ConstantSpeed\n{\n  name = cs\n  speed = 1.5\n  endflag = CS_DONE = true\n}\n"
    helm, result = run(text, NAV + ENGAGE, 3.0, builtin=True)
    assert result.values("CS_DONE") == ["true"]
    assert not helm.slots


def test_behaviors_know_the_vehicle_name_and_whether_they_were_spawned() -> None:
    SEEN.clear()
    text = ("Behavior = BHV_Recorder\n{\n  name = fixed\n}\n"
            "Behavior = BHV_Recorder\n{\n  name = tmpl_\n  templating = spawn\n  updates = MAKE\n}\n")
    script = NAV + ENGAGE + [{"t": 2.0, "var": "MAKE", "value": "name=one # note=x"}]
    run(text, script, 3.0, community="henry")
    # The spawn template itself gets onHelmStart at startup too (BehaviorSet builds it to check it,
    # calls onHelmStart, then drops it), so its startup posts (an OBM_ALERT_REQUEST) are made.
    assert SEEN == [("fixed", "henry", False), ("tmpl_", "henry", False), ("tmpl_one", "henry", True)]


def test_clearall_empties_a_behavior_flag_list() -> None:
    text = """
Behavior = BHV_Waypoint
{
  name = w
  speed = 2
  points = 0,3
  radius = 5
  wptflag = OLD_ARRIVAL = true
  wptflag = clearall
  wptflag = NEW_ARRIVAL = true
}
"""
    _, result = run(text, NAV + ENGAGE, 3.0, builtin=True)
    assert result.values("NEW_ARRIVAL") == ["true"]
    assert result.values("OLD_ARRIVAL") == []


def test_a_faulty_update_warning_says_why_the_value_is_bad() -> None:
    text = "Behavior = BHV_Waypoint\n{\n  name = w\n  speed = 2\n  points = 0,50\n  updates = WPT_UPDATES\n}\n"
    script = NAV + ENGAGE + [{"t": 2.0, "var": "WPT_UPDATES", "value": "speed=fast"}]
    _, result = run(text, script, 2.5, builtin=True)
    warnings = [str(v) for v in result.values("BHV_WARNING") if "Faulty update" in str(v)]
    assert len(warnings) == 1
    assert warnings[0].startswith("Faulty update for behavior: w. Bad parameter(s): speed.")
    assert "fast" in warnings[0].split("Bad parameter(s): speed.", 1)[1]


def test_flag_parameters_spelled_with_flag_get_no_double_underscore_alias() -> None:
    for schema in BEHAVIOR_SCHEMAS.values():
        for spec in schema.params:
            assert not any("__" in alias for alias in spec.aliases), (schema, spec.name, spec.aliases)
    op_region = {spec.name: spec for spec in BEHAVIOR_SCHEMAS["BHV_OpRegion"].params}
    assert op_region["breached_poly_flag"].aliases == ()
    # Behavior-specific flags take their one spelling only (today's BHV_Waypoint::setParam reads
    # `cycleflag`, never `cycle_flag`); the general ones also take the `_flag` spelling.
    waypoint = {spec.name: spec for spec in BEHAVIOR_SCHEMAS["BHV_Waypoint"].params}
    assert waypoint["cycleflag"].aliases == ()
    assert "end_flag" in waypoint["endflag"].aliases

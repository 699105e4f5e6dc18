"""BHV_TestFailure, BHV_PModelView and BHV_AbortToPoint in the helm engine, driven by a script."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace

from ivpc.diagnostics import Diagnostic, Severity
from ivpc.runtime.helm import DEFAULT_DOMAIN, Helm, HelmConfig
from ivpc.runtime.helm_script import HelmRun, helm_from_bhv_text, parse_script, run_helm

NAV = [{"t": 0, "nav": {"x": 0, "y": 0, "heading": 0, "speed": 1}}]
ENGAGE = [{"t": 0, "var": "MOOS_MANUAL_OVERIDE", "value": "false"}]


def helm_of(text: str, **config: object) -> tuple[Helm, list[Diagnostic]]:
    return helm_from_bhv_text(text, replace(HelmConfig(domain=DEFAULT_DOMAIN), community="abe", **config), None)


def run(text: str, until: float, posts: Sequence[dict[str, object]] = (), **config: object) -> tuple[Helm, HelmRun]:
    helm, diags = helm_of(text, **config)
    assert not [d for d in diags if d.severity is Severity.ERROR], diags
    script, problems = parse_script([*NAV, *ENGAGE, *posts])
    assert script is not None, problems
    return helm, run_helm(helm, script, until)


STEER = "Behavior = BHV_ConstantHeading\n{\n  name = hdg\n  heading = 90\n  duration = no-time-limit\n}\n" \
        "Behavior = BHV_ConstantSpeed\n{\n  name = spd\n  speed = 1\n  duration = no-time-limit\n}\n"


def test_test_failure_crash_stops_the_helm_for_good() -> None:
    text = STEER + "Behavior = BHV_TestFailure\n{\n  name = tf\n  duration = 5\n}\n"
    helm, result = run(text, 20.0)
    assert helm.failure is not None and helm.failure.startswith("crash at t=")
    crashed = float(helm.failure.split("t=")[1].split()[0])
    assert 5.0 <= crashed <= 7.0
    decisions = [m.time for m in result.helm_posts() if m.var == "DESIRED_HEADING"]
    assert decisions and max(decisions) <= crashed  # no decision after the crash


def test_test_failure_hang_pauses_the_helm_for_its_seconds_times_the_warp() -> None:
    text = STEER + "Behavior = BHV_TestFailure\n{\n  name = tf\n  duration = 5\n  failure_type = hang,3\n}\n"
    helm, result = run(text, 30.0, time_warp=2.0)
    assert helm.failure is not None and helm.failure.startswith("hang of 3 s")
    times = sorted({m.time for m in result.helm_posts() if m.var == "DESIRED_HEADING"})
    gaps = [b - a for a, b in zip(times, times[1:], strict=False)]
    assert max(gaps) >= 6.0 - 0.5  # 3 wall seconds at warp 2
    assert times[-1] > 25.0  # and then it iterates again


def test_pmodel_view_draws_the_desired_heading_while_running() -> None:
    text = STEER + "Behavior = BHV_PModelView\n{\n  name = pmv\n  condition = VIEW = true\n}\n"
    _, result = run(text, 10.0, [{"t": 0, "var": "VIEW", "value": "true"}, {"t": 6, "var": "VIEW", "value": "false"}])
    drawn = [m for m in result.helm_posts() if m.var == "VIEW_SEGLR"]
    assert drawn and all("label=abe_seglr" in str(m.value) for m in drawn)
    active = [m for m in drawn if "active=false" not in str(m.value)]
    assert active and all("ray=90.0" in str(m.value) for m in active[1:])  # the helm's desired heading
    assert "active=false" in str(drawn[-1].value) and drawn[-1].time >= 6.0  # erased when it stops running


def test_abort_to_point_needs_a_behavior_directory() -> None:
    text = "Behavior = BHV_AbortToPoint\n{\n  name = abort\n  point = 0,100\n  speed = 1.5\n}\n"
    _, diags = helm_of(text)
    assert [d.code for d in diags if d.severity is Severity.ERROR] == ["R008"]
    helm, result = run(text, 6.0, behavior_dirs=("/opt/lib",))
    headings = [m.value for m in result.helm_posts() if m.var == "DESIRED_HEADING"]
    speeds = [m.value for m in result.helm_posts() if m.var == "DESIRED_SPEED"]
    assert headings and all(abs(float(h)) < 2 or abs(float(h) - 360) < 2 for h in headings)  # north, to 0,100
    assert speeds and abs(float(speeds[-1]) - 1.5) < 0.21

"""The schemas over the real missions of ../shared/corpus: no false diagnostics on working missions,
today's full parameter inventory known, and the corpus's intentional geometry defects found."""

from __future__ import annotations

import collections
import re
from pathlib import Path

from conftest import shared_path

from ivpc.checker.config import CheckConfig
from ivpc.checker.engine import app_params_rule
from ivpc.checker.params import check_behavior_params
from ivpc.diagnostics import Diagnostic
from ivpc.grammar.load import load_file
from ivpc.ir.models import BehaviorFile, MoosFile, Param
from ivpc.schemas.behaviors import BEHAVIOR_SCHEMAS


def _unexpanded(param: Param) -> bool:
    return "$(" in param.value or "%(" in param.value


def _check_file(path: Path) -> list[Diagnostic]:
    loaded, _ = load_file(str(path))
    out: list[Diagnostic] = []
    if isinstance(loaded, BehaviorFile):
        for behavior in loaded.behaviors:
            out += check_behavior_params(behavior.type, behavior.params, span=behavior.span, unknown_values=_unexpanded)
    elif isinstance(loaded, MoosFile):
        # The engine's entry point: globals are required of mission-like files only (not of
        # plug_*.moos fragments or an app's example config snippet).
        out += app_params_rule(loaded, CheckConfig(), _unexpanded)
    return out


def test_no_diagnostics_on_the_real_missions() -> None:
    """Minicourse and monte-carlo missions are real, working missions: nothing but the info that a
    behavior type of today's helm is not modelled may appear, and the refusal of the monte-carlo
    missions' BHV_AvoidObstacleV21 (S008: written for a helm before V21 was deprecated; today's
    helm goes MALCONFIG on it, checked with the real helm)."""
    corpus = shared_path("corpus")
    files = sorted([*corpus.glob("moos-ivp-*/**/*.bhv"), *corpus.glob("moos-ivp-*/**/*.moos")])
    assert len(files) > 50
    behaviors_seen = 0
    found: list[str] = []
    for path in files:
        for diag in _check_file(path):
            deprecated = diag.code == "S008" and "BHV_AvoidObstacleV21" in diag.message and "monte-carlo" in str(path)
            if diag.code != "S002" and not deprecated:
                found.append(str(diag))
        loaded, _ = load_file(str(path))
        if isinstance(loaded, BehaviorFile):
            behaviors_seen += sum(1 for b in loaded.behaviors if b.type in BEHAVIOR_SCHEMAS)
    assert behaviors_seen > 100  # the check really looked at modelled behaviors
    assert found == []


def test_todays_parameter_inventory_is_known() -> None:
    """all_behaviors.bhv lists every parameter of every behavior of today's helm (with dummy values):
    no name of a modelled behavior may be unknown. The value findings are what today's helm does
    with the dummy values, listed here with why each is one (the 0 values of time_on_leg,
    capture_delta and memory_time, once errors, are accepted by today's helm)."""
    path = shared_path("corpus", "language-server-examples", "all_behaviors.bhv")
    diags = _check_file(path)
    # BHV_AvoidObstacleV24's turn-model names are commented out of today's setParam: the real helm
    # refuses each of them (checked with the oracle), and says what to use instead.
    refused = sorted(str(d.data.get("parameter")) for d in diags if d.code == "S001")
    assert refused == ["radius", "spoke_degs", "turn_model_degs", "turn_radius"]
    assert all("pmgen" in (d.hint or "") for d in diags if d.code == "S001")
    findings = collections.Counter((d.code, str(d.data.get("parameter", "")), d.severity.value)
                                   for d in diags if d.code != "S002")
    assert findings == {
        # Refused by today's helm (an error; setParam returns false): `strict_ignore = example` is not a
        # boolean, `cnflag = EXAMPLE_FLAG = true` has no range/event tag, `decay = 5` is one number where
        # the helm needs `start,end`, `acomms_mark_variable = EXAMPLE_VAR` lacks the interval and max time,
        # `end_spd = 1.2` lacks `slow_dist=`/`stop_dist=`, `velocity_filter = example` has no speeds.
        ("S012", "strict_ignore", "error"): 6,
        ("S015", "cnflag", "error"): 6,
        ("S018", "decay", "error"): 6,
        ("S025", "velocity_filter", "error"): 1,
        ("S018", "acomms_mark_variable", "error"): 1,
        ("S018", "end_spd", "error"): 1,
        # Accepted, not as written (a warning): `toggle` flips a boolean; `greedy_tour = example` and
        # bearing-line components that are not `colour:number` are ignored; `center_assign = example`
        # and `x/ycenter_assign = example` leave the centre where it is.
        ("S012", "bearing_line_label_show", "warning"): 6,
        ("S012", "greedy_tour", "warning"): 2,
        ("S018", "bearing_lines", "warning"): 12,
        ("S019", "center_assign", "warning"): 1,
        ("S001", "radius", "error"): 1,
        ("S001", "spoke_degs", "error"): 1,
        ("S001", "turn_model_degs", "error"): 1,
        ("S001", "turn_radius", "error"): 1,
        # AvoidObstacleV24 `allowable_ttc = true`: read with atof, so 0.
        ("S010", "allowable_ttc", "warning"): 1,
        ("S010", "xcenter_assign", "warning"): 1,
        ("S010", "ycenter_assign", "warning"): 1,
        # PeriodicSpeed's zaic_*/period_* names, accepted but marked deprecated in today's source.
        ("S005", "basewidth", "warning"): 2,
        ("S005", "peakwidth", "warning"): 2,
        ("S005", "summit_delta", "warning"): 1,
        # `points` and its alias `polygon` both set: only the last applies.
        ("S006", "points", "warning"): 1,
        # Today's LegRun, ZigZag, FixedTurn: placeholder `example` where LegRun reads a point (p1, p2 and
        # their old names vx1, vx2, which draw S005 too) or a leg; `turn_spec = ..., turn=180, dir=port`
        # (180 is no direction, `dir` no turn field); ZigZag hints other than its four.
        ("S019", "p1", "error"): 2,
        ("S019", "p2", "error"): 2,
        ("S005", "p1", "warning"): 1,
        ("S005", "p2", "warning"): 1,
        ("S025", "leg", "error"): 1,
        ("S018", "turn_spec", "error"): 1,
        ("S018", "visual_hints", "error"): 1,
        # BHV_TestFailure `failure_type = kayak` (accepted, no effect) and, as the behavior can complete
        # (duration), the crash it causes; BHV_Convoy's 1 m ranges, which rng_safety spreads.
        ("S013", "failure_type", "warning"): 1,
        ("S041", "", "warning"): 2,
    }


def test_geometry_fixture_defects_fire_exactly_on_the_bad_lines() -> None:
    """geometry_diagnostics_observe.bhv marks its lines `// Good:` / `// Bad:`; in modelled behaviors,
    every bad geometry line gets S019-S022 and no good line does."""
    path = shared_path("corpus", "language-server-examples", "geometry_diagnostics_observe.bhv")
    lines = path.read_text().splitlines()
    marker: dict[int, str] = {}
    current = ""
    kind = ""
    for number, line in enumerate(lines, start=1):
        text = line.strip()
        m = re.match(r"Behavior\s*=\s*(\S+)", text)
        if m:
            kind = m.group(1)
        if text.startswith("//"):
            current = "bad" if "Bad" in text else "good" if ("Good" in text or "Skipped" in text) else current
        elif not text:
            current = ""
        elif "=" in text and current and kind in BEHAVIOR_SCHEMAS:
            marker[number] = current
    # `xpoints` takes special words and point lists ivpc does not model: its "bad" line is not checked.
    marker = {n: m for n, m in marker.items() if not lines[n - 1].strip().startswith("xpoints")}
    geometry_lines = {d.span.line for d in _check_file(path)
                      if d.code in ("S019", "S020", "S021", "S022") and d.span is not None}
    bad = {n for n, m in marker.items() if m == "bad"}
    good = {n for n, m in marker.items() if m == "good"}
    assert len(bad) >= 8 and len(good) >= 6
    assert geometry_lines == bad
    assert not geometry_lines & good

"""The schemas over the real missions of ../shared/corpus: no false diagnostics on working missions,
today's full parameter inventory known, and the corpus's intentional geometry defects found."""

from __future__ import annotations

import collections
import re
from pathlib import Path

from conftest import shared_path

from ivpc.checker.params import MOOS_RULES, check_behavior_params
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
        [moos_rule] = MOOS_RULES
        out += moos_rule(loaded, None, _unexpanded)
    return out


def test_no_diagnostics_on_the_real_missions() -> None:
    """Minicourse and monte-carlo missions are real, working missions: nothing but the info that a
    behavior type of today's helm is not modelled may appear."""
    corpus = shared_path("corpus")
    files = sorted([*corpus.glob("moos-ivp-*/**/*.bhv"), *corpus.glob("moos-ivp-*/**/*.moos")])
    assert len(files) > 50
    behaviors_seen = 0
    found: list[str] = []
    for path in files:
        for diag in _check_file(path):
            if diag.code != "S002":
                found.append(str(diag))
        loaded, _ = load_file(str(path))
        if isinstance(loaded, BehaviorFile):
            behaviors_seen += sum(1 for b in loaded.behaviors if b.type in BEHAVIOR_SCHEMAS)
    assert behaviors_seen > 100  # the check really looked at modelled behaviors
    assert found == []


def test_todays_parameter_inventory_is_known() -> None:
    """all_behaviors.bhv lists every parameter of every behavior of today's helm (with dummy values):
    no name of a modelled behavior may be unknown. The value findings are genuine defects of the
    dummy values, listed here with why each is one."""
    path = shared_path("corpus", "language-server-examples", "all_behaviors.bhv")
    diags = _check_file(path)
    assert not [d for d in diags if d.code == "S001"]
    findings = collections.Counter((d.code, str(d.data.get("parameter", ""))) for d in diags if d.code != "S002")
    assert findings == {
        # `templating = false` is not clone/spawn/disallow: the helm ignores it (upstream-parsing §3.6).
        # time_on_leg 0 gives a zero-length CPA leg; the manual's values are 15-60 s (L5616-5625).
        ("S014", "time_on_leg"): 4,
        # capture/arrival delta 0 can never be met by |depth - target| < delta (L5191-5237).
        # (once as `capture_delta`, once through its alias `arrival_delta`).
        ("S014", "capture_delta"): 2,
        # memory_time 0 keeps no heading history (L5238-5290).
        ("S014", "memory_time"): 1,
        # `example` is not a point or a number.
        ("S019", "center_assign"): 1,
        ("S010", "xcenter_assign"): 1,
        ("S010", "ycenter_assign"): 1,
        # `points` and its alias `polygon` both set: only the last applies.
        ("S006", "points"): 1,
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

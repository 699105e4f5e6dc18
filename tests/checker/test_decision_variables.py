"""Issue 4, rule 5: MissingDecVars and NothingToDo, with witnesses replayed through the evaluator."""

from __future__ import annotations

import shutil
from pathlib import Path

from ivpc.checker.engine import CheckOptions, check_paths
from ivpc.diagnostics import Diagnostic, Severity, has_errors
from ivpc.grammar.load import load_file
from ivpc.ir.evaluate import all_hold, evaluate_modes, iterate_modes
from ivpc.ir.models import BehaviorFile

DELTA = Path(__file__).resolve().parents[2] / "missions" / "delta"


def _delta_with(tmp_path: Path, bhv_name: str) -> Path:
    target = tmp_path / "delta"
    shutil.copytree(DELTA, target)
    moos = target / "delta.moos"
    text = moos.read_text()
    lines = [
        f"  behaviors = {bhv_name}" if line.strip().lower().startswith("behaviors") else line for line in text.split("\n")
    ]
    moos.write_text("\n".join(lines))
    return target


def test_delta_without_depth_behavior_in_a_reachable_mode_gets_missing_dec_vars(tmp_path: Path) -> None:
    mission = _delta_with(tmp_path, "delta_missing_depth.bhv")
    result = check_paths([str(mission / "delta.moos")], CheckOptions())
    [finding] = [d for d in result.diagnostics if d.code == "M105"]
    assert finding.data["variable"] == "depth"
    assert "MissingDecVars:depth" in finding.message
    modes = finding.data["modes"]
    assert isinstance(modes, dict) and modes["MODE"] in ("ACTIVE:SURVEYING", "ACTIVE:RETURNING")
    # The witness replays: in that situation a behavior runs and none decides depth.
    bhv, _ = load_file(str(mission / "delta_missing_depth.bhv"))
    assert isinstance(bhv, BehaviorFile)
    witness = finding.data["witness"]
    assert isinstance(witness, dict)
    values = iterate_modes(bhv.modes, witness)
    assert evaluate_modes(bhv.modes, witness) == modes
    running = [b for b in bhv.behaviors if all_hold(b.conditions, values)]
    assert running and not any(b.type in ("BHV_ConstantDepth", "BHV_PeriodicSurface") for b in running)


def test_delta_as_published_decides_depth_everywhere(tmp_path: Path) -> None:
    result = check_paths([str(DELTA / "delta.moos")], CheckOptions())
    assert [d for d in result.diagnostics if d.code in ("M105", "M106")] == []


# ---- issue 12: what the helm does decides the severity; witnesses use values writers post ----

CASES = Path(__file__).resolve().parent / "defects"


def _mission(tmp_path: Path, bhv: str, *, depth: bool = False, buttons: str = "") -> list[Diagnostic]:
    """A one-vehicle mission: the M101 case's .moos (course and speed, `depth` on request) with
    `bhv` as its behavior file and extra viewer button lines."""
    moos = (CASES / "M101_domain_lacks_depth" / "bad" / "m.moos").read_text()
    if depth:
        moos = moos.replace("  domain     = speed:0:4:21\n", "  domain     = speed:0:4:21\n  domain     = depth:0:100:101\n")
    if buttons:
        moos = moos.replace("  button_two = RETURN # RETURN=true\n", f"  button_two = RETURN # RETURN=true\n{buttons}")
    (tmp_path / "m.moos").write_text(moos)
    (tmp_path / "m.bhv").write_text(bhv)
    return check_paths([str(tmp_path / "m.moos")], CheckOptions()).diagnostics


WAYPOINT = """
Behavior = BHV_Waypoint
{
  name      = survey
  condition = DEPLOY = true
  speed     = 2
  points    = 60,-40 : 60,-160
}
"""


def test_null_domain_behavior_that_can_run_is_an_error_with_its_witness(tmp_path: Path) -> None:
    bhv = "initialize DEPLOY = false\n" + WAYPOINT + """
Behavior = BHV_ConstantDepth
{
  name      = hold_depth
  condition = HOLD = true
  depth     = 10
  duration  = no-time-limit
}
"""
    diagnostics = _mission(tmp_path, bhv, buttons="  button_three = HOLD # HOLD=true\n")
    [finding] = [d for d in diagnostics if d.code == "M101"]
    assert finding.severity is Severity.ERROR
    assert finding.data["witness"] == {"HOLD": "true"}


def test_null_domain_behavior_that_never_runs_gets_the_never_runs_finding_instead(tmp_path: Path) -> None:
    # HOLD is only ever posted `false` (and the button posts `false` too): hold_depth never runs,
    # so its null domain never shows; the helm does not refuse the mission for it.
    bhv = "initialize DEPLOY = false\n" + WAYPOINT + """
Behavior = BHV_ConstantDepth
{
  name      = hold_depth
  condition = HOLD = true
  depth     = 10
  duration  = no-time-limit
  endflag   = HOLD = false
}
"""
    diagnostics = _mission(tmp_path, bhv, buttons="  button_three = RELEASE # HOLD=false\n")
    assert [d.code for d in diagnostics if d.code in ("M101", "M020", "M022")] == ["M022"]
    [never] = [d for d in diagnostics if d.code == "M022"]
    assert never.severity is Severity.WARNING and never.hint is not None and "only ever `false`" in never.hint
    assert not has_errors(diagnostics)


def test_missing_decision_the_mission_passes_through_is_a_warning(tmp_path: Path) -> None:
    # Deployed, depth is held, but nothing decides course until SURVEY is posted (m7_golf's henry):
    # the helm posts MissingDecVars:course and keeps driving; `ivpc run` must not refuse.
    bhv = """
initialize DEPLOY = false
initialize SURVEY = false
Behavior = BHV_ConstantDepth
{
  name      = hold_depth
  condition = DEPLOY = true
  depth     = 10
  duration  = no-time-limit
}
Behavior = BHV_Waypoint
{
  name      = survey
  condition = DEPLOY = true
  condition = SURVEY = true
  speed     = 2
  points    = 60,-40 : 60,-160
  endflag   = SURVEY = false
}
"""
    diagnostics = _mission(tmp_path, bhv, depth=True, buttons="  button_three = SURVEY # SURVEY=true\n")
    findings = [d for d in diagnostics if d.code == "M105"]
    assert sorted(str(d.data["variable"]) for d in findings) == ["course", "speed"]
    for finding in findings:
        assert finding.severity is Severity.WARNING and finding.data["ever_decided"] is True
        assert finding.data["witness"] == {"DEPLOY": "true"}
    assert not has_errors(diagnostics)


def test_missing_decision_no_behavior_can_ever_make_is_an_error(tmp_path: Path) -> None:
    # Only speed is ever decided on a course/speed helm: the vehicle never moves in any run.
    bhv = """
initialize DEPLOY = false
Behavior = BHV_ConstantSpeed
{
  name      = cruise
  condition = DEPLOY = true
  speed     = 2
  duration  = no-time-limit
}
"""
    diagnostics = _mission(tmp_path, bhv)
    [finding] = [d for d in diagnostics if d.code == "M105"]
    assert finding.severity is Severity.ERROR and finding.data["ever_decided"] is False
    assert "never moves" in finding.message

"""Issue 4, rule 5: MissingDecVars and NothingToDo, with witnesses replayed through the evaluator."""

from __future__ import annotations

import shutil
from pathlib import Path

from ivpc.checker.engine import CheckOptions, check_paths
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

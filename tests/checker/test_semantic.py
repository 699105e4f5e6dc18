"""Semantic rules M001-M099 on small .bhv fixtures (today's helm semantics, proved with Z3)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from ivpc.checker.semantic import check_semantics
from ivpc.checker.smt.analysis import ModeAnalysis
from ivpc.diagnostics import Diagnostic
from ivpc.grammar.bhv_parser import parse_bhv
from ivpc.ir.evaluate import all_hold, evaluate_modes, iterate_modes

ROOT = Path(__file__).resolve().parents[2]


def run(text: str) -> list[Diagnostic]:
    bhv, diagnostics = parse_bhv(text, path="fixture.bhv")
    assert not [d for d in diagnostics if d.severity == "error"], diagnostics
    return check_semantics(bhv)


def codes(diagnostics: list[Diagnostic]) -> list[str]:
    return sorted(d.code for d in diagnostics)


BRAVO_MODES = """
initialize DEPLOY = false
initialize RETURN = false

set MODE = ACTIVE {
  DEPLOY = true
} INACTIVE

set MODE = SURVEYING {
  MODE = ACTIVE
  RETURN != true
} RETURNING
"""


def behavior(name: str, *conditions: str) -> str:
    lines = "\n".join(f"  condition = {c}" for c in conditions)
    return f"\nBehavior = BHV_ConstantSpeed\n{{\n  name = {name}\n{lines}\n  speed = 1\n}}\n"


def test_clean_hierarchy_has_no_findings() -> None:
    text = BRAVO_MODES + behavior("survey", "MODE == SURVEYING") + behavior("ret", "MODE == RETURNING")
    assert run(text) == []


FIGURE14 = """
Set MODE = Alpha {
  MISSION = SURVEYING
}

Set MODE = Bravo {
  MISSION = LOITERING
} Charlie

Set MODE = Delta {
  MODE = Alpha
  SITE = Archipelagos
} Echo

Set MODE = Foxtrot {
  MODE = Charlie
  VIDEO = Streaming
} Golf
"""


def test_figure14_later_top_level_else_overwrites_alpha() -> None:
    diagnostics = run(FIGURE14)
    overwritten = [d for d in diagnostics if d.code == "M002"]
    assert len(overwritten) == 1
    finding = overwritten[0]
    assert finding.data["value"] == "Alpha" and finding.data["overwritten_by"] == ["Bravo", "Foxtrot"]
    assert "Charlie" in finding.message and "manual" in finding.message
    assert finding.span is not None and finding.span.line == 2
    assert [r.span.line for r in finding.related][:1] == [6]
    unreachable = sorted(str(d.data["value"]) for d in diagnostics if d.code == "M001")
    assert unreachable == ["Alpha:Delta", "Alpha:Echo"]


def test_figure14_mission_file_reports_every_alpha_node() -> None:
    path = ROOT / "missions" / "examples" / "figure14.bhv"
    bhv, _ = parse_bhv(path.read_text(), path=str(path))
    diagnostics = check_semantics(bhv)
    dead = sorted(str(d.data["value"]) for d in diagnostics if d.code in ("M001", "M002"))
    assert dead == ["Alpha", "Alpha:Delta", "Alpha:Echo", "Sierra", "Tango"]
    assert "M011" in codes(diagnostics)  # `Set Mode` vs `MODE`
    never = {d.message.split("`")[1] for d in diagnostics if d.code == "M022"}
    assert never == {"MODE == Delta", "MODE = Alpha:Echo", "MODE == Sierra", "MODE == Tango"}


def test_corrected_figure14_is_clean_and_witnesses_reach_their_modes() -> None:
    path = ROOT / "missions" / "examples" / "figure14_corrected.bhv"
    bhv, _ = parse_bhv(path.read_text(), path=str(path))
    assert [d.code for d in check_semantics(bhv)] == []
    analysis = ModeAnalysis(list(bhv.modes))
    reached = analysis.reachable["MODE"]
    assert set(reached) >= {"Alpha:Delta", "Alpha:Echo", "Alpha:Echo:Sierra", "Bravo", "Charlie:Golf"}
    for value, witness in reached.items():
        values = {k: v for k, v in witness.items() if isinstance(v, str | float)}
        assert evaluate_modes(bhv.modes, values)["MODE"] == value, (value, witness)


def test_shadowed_sibling() -> None:
    text = """
set MODE = ACTIVE {
  DEPLOY = true
} INACTIVE

set MODE = RETURNING {
  MODE = ACTIVE
  RETURN = true
}

set MODE = DOCKING {
  MODE = ACTIVE
  RETURN = true
  DOCK = true
}
"""
    diagnostics = run(text)
    assert codes(diagnostics) == ["M003"]
    assert "RETURNING" in diagnostics[0].message and diagnostics[0].span is not None
    assert diagnostics[0].span.line == 11


def test_contradictory_entry_is_unreachable() -> None:
    text = """
set MODE = ACTIVE {
  DEPLOY = true
} INACTIVE

set MODE = BROKEN {
  MODE = ACTIVE
  SPEED > 5
  SPEED < 2
}
"""
    diagnostics = run(text)
    assert codes(diagnostics) == ["M001"]
    assert diagnostics[0].data["value"] == "ACTIVE:BROKEN"


def test_undeclared_mode_value_with_did_you_mean() -> None:
    diagnostics = run(BRAVO_MODES + behavior("survey", "MODE == SURVEYNG"))
    found = [d for d in diagnostics if d.code == "M010"]
    assert len(found) == 1 and found[0].hint == "did you mean `SURVEYING`?"
    assert "M022" in codes(diagnostics)  # and it can never hold


def test_exact_match_on_a_child_mode_is_always_false() -> None:
    diagnostics = run(BRAVO_MODES + behavior("survey", "MODE = SURVEYING"))
    assert codes(diagnostics) == ["M010", "M022"]
    m022 = next(d for d in diagnostics if d.code == "M022")
    assert m022.hint is not None and "MODE == SURVEYING" in m022.hint


def test_behavior_never_runs_names_the_conflicting_conditions() -> None:
    diagnostics = run(BRAVO_MODES + behavior("both", "MODE == SURVEYING", "MODE == RETURNING", "DEPLOY = true"))
    assert codes(diagnostics) == ["M020"]
    message = diagnostics[0].message
    assert "MODE == SURVEYING" in message and "MODE == RETURNING" in message
    assert "DEPLOY = true" not in message  # not part of the core


def test_always_true_condition() -> None:
    diagnostics = run(BRAVO_MODES + behavior("b", "(DEPLOY = true) or !(DEPLOY = true)"))
    assert codes(diagnostics) == ["M021"]


def test_case_divergence_from_the_manual() -> None:
    text = "initialize DEPLOY = true\n" + behavior("b", "DEPLOY = TRUE") + behavior("c", "DEPLOY = true")
    diagnostics = run(text)
    assert codes(diagnostics) == ["M030"]
    assert diagnostics[0].span is not None and diagnostics[0].span.line == 6
    m030 = next(d for d in diagnostics if d.code == "M030")
    assert m030.hint == "write `true`"


@pytest.mark.parametrize("mission", ["alpha/alpha.bhv", "bravo/bravo.bhv", "charlie/charlie.bhv"])
def test_shipped_missions_are_clean(mission: str) -> None:
    path = ROOT / "missions" / mission
    bhv, _ = parse_bhv(path.read_text(), path=str(path))
    assert [str(d) for d in check_semantics(bhv)] == []


def test_z3_is_not_imported_at_start_up() -> None:
    code = (
        "import sys, ivpc.cli, ivpc.checker.semantic, ivpc.checker.mission_rules, ivpc.checker.smt, "
        "ivpc.ir.evaluate; print('z3' in sys.modules)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_unparsed_condition_gives_no_claims() -> None:
    # An unexpanded nsplug macro on the left is a parse error (reported by the parser); the
    # semantic rules must not conclude "unreachable" from it.
    text = """
set MODE = ACTIVE {
  DEPLOY = true
} INACTIVE

set MODE = PLAN {
  MODE = ACTIVE
  $(PATH_FOUND_VAR) != true
}
"""
    bhv, diagnostics = parse_bhv(text, path="fixture.bhv")
    assert any(d.code.startswith("P1") for d in diagnostics)
    assert check_semantics(bhv) == []


def test_witnesses_are_minimal_and_follow_todays_semantics() -> None:
    bhv, _ = parse_bhv(BRAVO_MODES + behavior("survey", "MODE == SURVEYING"), path="fixture.bhv")
    reached = ModeAnalysis(list(bhv.modes)).reachable["MODE"]
    # RETURN never posted: `RETURN != true` is false, so the else value RETURNING applies.
    assert reached["ACTIVE:RETURNING"] == {"DEPLOY": "true"}
    survey = reached["ACTIVE:SURVEYING"]
    assert survey == {"DEPLOY": "true", "RETURN": "false"}  # familiar values, not the solver's
    assert reached["INACTIVE"] == {}


@pytest.mark.parametrize("mission", ["bravo/bravo.bhv", "charlie/charlie.bhv", "examples/figure14_corrected.bhv"])
def test_every_behavior_of_a_clean_mission_has_a_witness_that_runs_it(mission: str) -> None:
    path = ROOT / "missions" / mission
    bhv, _ = parse_bhv(path.read_text(), path=str(path))
    analysis = ModeAnalysis(list(bhv.modes))
    for b in bhv.behaviors:
        witness = analysis.behavior_witness(b)
        assert isinstance(witness, dict), b.name
        values = {k: v for k, v in witness.items() if isinstance(v, str | float)}
        assert all_hold(b.conditions, iterate_modes(bhv.modes, values)), (b.name, witness)


def test_nested_relation_is_reported_once_by_the_parser() -> None:
    bhv, parse_diagnostics = parse_bhv("initialize A = 1\n" + behavior("b", "A = 1 || B = 2"), path="fixture.bhv")
    assert "P120" in [d.code for d in parse_diagnostics]
    assert check_semantics(bhv) == []


def test_mode_value_in_other_case_names_the_manuals_reading() -> None:
    diagnostics = run(BRAVO_MODES + behavior("survey", "MODE == Surveying"))
    m010 = next(d for d in diagnostics if d.code == "M010")
    assert m010.hint is not None and m010.hint.startswith("did you mean `SURVEYING`?")
    assert "case-insensitive" in m010.hint


def test_child_declared_before_its_parent_is_overwritten_by_the_parent() -> None:
    text = """
set MODE = SURVEYING {
  MODE = ACTIVE
  RETURN != true
}

set MODE = ACTIVE {
  DEPLOY = true
} INACTIVE
"""
    diagnostics = run(text)
    assert codes(diagnostics) == ["M002"]
    assert "declared after its child" in diagnostics[0].message
    assert "`ACTIVE` or its else value `INACTIVE`" in diagnostics[0].message


BOOT_MODES = """
initialize DEPLOY = false
initialize MODE = BOOT

set MODE = READY {
  MODE = BOOT
  DEPLOY = true
}
"""


def test_initialized_mode_value_is_a_previous_value() -> None:
    # The helm's first iteration reads MODE = BOOT from `initialize`, so the entry fires.
    text = BOOT_MODES + behavior("go", "MODE == READY")
    assert run(text) == []
    bhv, _ = parse_bhv(text, path="fixture.bhv")
    assert evaluate_modes(list(bhv.modes), {"MODE": "BOOT", "DEPLOY": "true"}) == {"MODE": "BOOT:READY"}


def test_mode_value_a_flag_posts_counts_as_declared() -> None:
    text = BOOT_MODES.replace("initialize MODE = BOOT\n", "") + behavior("go", "MODE == READY").replace(
        "  speed = 1", "  speed = 1\n  endflag = MODE = BOOT"
    )
    assert "M010" not in codes(run(text))  # BOOT is posted by the endflag
    assert "M001" not in codes(run(text))


def test_mode_variable_written_with_an_unknown_value_is_left_free() -> None:
    text = BOOT_MODES.replace("initialize MODE = BOOT\n", "") + behavior("go", "MODE == READY").replace(
        "  speed = 1", "  speed = 1\n  endflag = MODE = $[OWNSHIP]"
    )
    found = codes(run(text))
    assert "M001" not in found and "M010" not in found


def test_uninitialized_parent_value_is_still_unreachable() -> None:
    text = BOOT_MODES.replace("initialize MODE = BOOT\n", "") + behavior("go", "MODE == READY")
    assert "M001" in codes(run(text))
